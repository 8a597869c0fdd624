#include "AxisymmetricIntegration.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace flowimaging
{
namespace
{
// Footprints reach this fraction of a pixel beyond the ring's box: a ray just inside the
// box's edge (a tangent ring) must not be lost to the rounding of the pixel index.
constexpr double kFootprintMargin = 1e-6;
// Footprints narrower than this many columns skip the row spans.
constexpr int kNarrowFootprint = 6;

// The plane coordinates of pixel column i and row j: ImagePlane's PixelS and PixelT in the
// form (i - (n - 1) / 2) w, whose index factor is exact and odd about the image's centre,
// so that pixels mirrored through the centre have coordinates of opposite sign bit for bit
// (a side view centred on the axis then sees every ring at +-rho with the same bits, and
// the column profiles integrate such a pair of rays once).
double CentredS(const ImagePlane& plane, int i)
{
  return (i - 0.5 * (plane.GetNx() - 1)) * plane.PixelWidth();
}
double CentredT(const ImagePlane& plane, int j)
{
  return (j - 0.5 * (plane.GetNy() - 1)) * plane.PixelHeight();
}

// The natural log of x > 0 for the column profiles, in a form that vectorises (no table,
// no branch): x = 2^k m with m in [sqrt(1/2), sqrt(2)) from the bits, and
// log m = f - f^2/2 + s (f^2/2 + R(s^2)), f = m - 1, s = f / (2 + f), with the minimax
// polynomial R of fdlibm's e_log.c (error below 1 ulp against glibc's log on 2e6 samples
// over 1e-304 to 1e304); k ln 2 in two parts. Arguments below the smallest normal
// double are taken as it (the profiles multiply such logs by rho^2 < 1e-600).
inline double ProfileLog(double x)
{
  x = x > DBL_MIN ? x : DBL_MIN;
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const std::uint64_t t = bits - 0x3fe6a09e667f3bcdULL; // the bits of sqrt(1/2)
  const std::uint64_t mbits = bits - (t & 0xfff0000000000000ULL);
  double m;
  std::memcpy(&m, &mbits, sizeof m);
  // k as a double without an int64 conversion: k + 2048 in the mantissa of 2^52.
  const std::uint64_t kbits = 0x4330000000000000ULL | (((t >> 52) + 2048) & 0xfffULL);
  double k;
  std::memcpy(&k, &kbits, sizeof k);
  k -= 4503599627370496.0 + 2048.0;
  const double f = m - 1.0, hfsq = 0.5 * f * f, s = f / (2.0 + f), z = s * s, w = z * z;
  const double t1 = w * (3.999999999940941908e-01 + w * (2.222219843214978396e-01 +
                          w * 1.531383769920937332e-01));
  const double t2 = z * (6.666666666666735130e-01 + w * (2.857142874366239149e-01 +
                          w * (1.818357216161805012e-01 + w * 1.479819860511658591e-01)));
  return s * (hfsq + t2 + t1) + k * 1.90821492927058770002e-10 - hfsq + f +
    k * 6.93147180369123816490e-01;
}

// Clones of the profiles' inner loops for wider vector units, chosen at load time (GCC on
// x86-64 Linux): the same operations, rounded alike (this file is compiled without
// contraction into fused multiply-adds: CoreSources.cmake).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define FLOWIMAGING_VECTOR_CLONES                                                           \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"), noinline))
#else
#define FLOWIMAGING_VECTOR_CLONES
#endif

// What every profile kernel takes of an end of radius re and a ray at w = rho < re:
// u = sqrt(re^2 - rho^2), L' = ln((u + re) / rho) (logw = ln rho, 0 for rho = 0, where
// L' only ever comes multiplied by rho or rho^2, or on a triangle anchored on the axis)
// and rho^2 L'; one function, so that the field's terms have the same bits in every kernel.
struct EndTerms
{
  double U, L, W2L;
};
inline EndTerms ProfileTerms(double w, double re, double logw)
{
  const double u = std::sqrt((re - w) * (re + w));
  const double l = ProfileLog(u + re) - logw;
  return { u, l, w * w * l };
}

// One end of radius re adds to the n rays of distance value[k] < re from the axis
// (IntegrateBands' column profiles): u P, and with Q != 0 also rho^2 Q ln((u + re) / rho).
FLOWIMAGING_VECTOR_CLONES
void AddProfileEnd(const double* __restrict value, const double* __restrict logValue,
  double* __restrict acc, std::size_t n, double re, double pe, double qe)
{
  if (qe == 0.0)
  {
    for (std::size_t k = 0; k < n; ++k)
    {
      const double w = value[k];
      acc[k] += std::sqrt((re - w) * (re + w)) * pe;
    }
    return;
  }
  for (std::size_t k = 0; k < n; ++k)
  {
    const EndTerms e = ProfileTerms(value[k], re, logValue[k]);
    acc[k] += e.U * pe + e.W2L * qe;
  }
}
// The same with the deflections' parts: c = { r_e, the field's u and rho^2 L' coefficients,
// G1's u and rho^2 L' coefficients, G2's u and L' coefficients } (IntegrateColumns).
FLOWIMAGING_VECTOR_CLONES
void AddProfileEndDeflections(const double* __restrict value,
  const double* __restrict logValue, double* __restrict field, double* __restrict g1,
  double* __restrict g2, std::size_t n, const double* __restrict c)
{
  const double re = c[0];
  for (std::size_t k = 0; k < n; ++k)
  {
    const EndTerms e = ProfileTerms(value[k], re, logValue[k]);
    field[k] += e.U * c[1] + e.W2L * c[2]; // (AddProfileEnd's, bit for bit)
    g1[k] += e.U * c[3] + e.W2L * c[4];
    g2[k] += e.U * c[5] + e.L * c[6];
  }
}
// atan(y / x) for y, x >= 0, not both 0, in a form that vectorises: the ratio of the
// smaller to the larger, t in [0, 1], halved in angle three times by
// atan(t) = 2 atan(t / (1 + sqrt(1 + t^2))) to t <= tan(pi / 32) < 0.099, where the odd
// series to t^19 leaves less than 1e-21 of t; pi / 2 minus it where y > x.
inline double ProfileAtan(double y, double x)
{
  const bool swap = y > x;
  double t = (swap ? x : y) / (swap ? y : x);
  for (int h = 0; h < 3; ++h)
    t = t / (1.0 + std::sqrt(1.0 + t * t));
  const double z = t * t;
  double p = -1.0 / 19.0;
  p = p * z + 1.0 / 17.0;
  p = p * z - 1.0 / 15.0;
  p = p * z + 1.0 / 13.0;
  p = p * z - 1.0 / 11.0;
  p = p * z + 1.0 / 9.0;
  p = p * z - 1.0 / 7.0;
  p = p * z + 1.0 / 5.0;
  p = p * z - 1.0 / 3.0;
  const double angle = 8.0 * (t + t * z * p);
  return swap ? 1.5707963267948966 - angle : angle;
}

// The same with the Laplacian: c = { r_e, the field's u and rho^2 L' coefficients, the
// Laplacian's u, rho^2 L', L' and rho atan(u / rho) coefficients } (IntegrateColumns).
FLOWIMAGING_VECTOR_CLONES
void AddProfileEndLaplacian(const double* __restrict value, const double* __restrict logValue,
  double* __restrict field, double* __restrict lap, std::size_t n, const double* __restrict c)
{
  const double re = c[0];
  for (std::size_t k = 0; k < n; ++k)
  {
    const double w = value[k];
    const EndTerms e = ProfileTerms(w, re, logValue[k]);
    field[k] += e.U * c[1] + e.W2L * c[2]; // (AddProfileEnd's, bit for bit)
    lap[k] += e.U * c[3] + e.W2L * c[4] + e.L * c[5] + w * ProfileAtan(e.U, w) * c[6];
  }
}
} // namespace

AxisymmetricIntegrator::AxisymmetricIntegrator(const ImagePlane& plane,
  const double axisOrigin[3], const double axisDirection[3],
  const std::vector<RevolvedTriangle>& triangles)
  : Plane(plane)
  , Triangles(triangles)
{
  for (int c = 0; c < 3; ++c)
  {
    this->AxisOrigin[c] = axisOrigin[c];
    this->AxisDirection[c] = axisDirection[c];
  }
  this->Footprints.assign(4 * triangles.size(), 0);
  const double* d = plane.Direction();
  const double* a = this->AxisDirection;
  this->Dx = d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
  double k2 = 0.0;
  for (int c = 0; c < 3; ++c)
    k2 += (d[c] - this->Dx * a[c]) * (d[c] - this->Dx * a[c]);
  this->K2 = k2;
  this->G = this->Dx != 0 ? std::sqrt(k2) / std::fabs(this->Dx) : HUGE_VAL;
}

void AxisymmetricIntegrator::SetGradients(
  const std::vector<RevolvedGradient>* gradients, bool laplacian)
{
  this->Gradients = gradients;
  this->View = MakeGradientView(this->Plane.Right(), this->Plane.Up(), this->Plane.Direction(),
    this->AxisDirection, laplacian);
  this->Quantities = gradients ? 1 + this->View.NumberOfValues() : 1;
}

AxisymmetricIntegrator::RowFrame AxisymmetricIntegrator::MakeRowFrame(int j) const
{
  // q(s) = c + t v + s u - o; q_perp(s) = Q0 + s U (components across the axis).
  const double* a = this->AxisDirection;
  const double* c = this->Plane.Center();
  const double* u = this->Plane.Right();
  const double* v = this->Plane.Up();
  const double* d = this->Plane.Direction();
  const double t = CentredT(this->Plane, j);
  double q0[3], dp[3], qp[3], up[3];
  for (int k = 0; k < 3; ++k)
    q0[k] = c[k] + t * v[k] - this->AxisOrigin[k];
  const double x0 = q0[0] * a[0] + q0[1] * a[1] + q0[2] * a[2];
  const double au = u[0] * a[0] + u[1] * a[1] + u[2] * a[2];
  for (int k = 0; k < 3; ++k)
  {
    qp[k] = q0[k] - x0 * a[k];
    up[k] = u[k] - au * a[k];
    dp[k] = d[k] - this->Dx * a[k];
  }
  auto tripleA = [&](const double* p) { // ((p x d_perp) . a)
    return (p[1] * dp[2] - p[2] * dp[1]) * a[0] + (p[2] * dp[0] - p[0] * dp[2]) * a[1] +
      (p[0] * dp[1] - p[1] * dp[0]) * a[2];
  };
  const double k = std::sqrt(this->K2);
  RowFrame row;
  row.Sigma0 = tripleA(qp) / k;
  row.Sigma1 = tripleA(up) / k;
  // x_c = x(q) - (q_perp . d_perp) Dx / K2.
  const double qd = qp[0] * dp[0] + qp[1] * dp[1] + qp[2] * dp[2];
  const double ud = up[0] * dp[0] + up[1] * dp[1] + up[2] * dp[2];
  row.Xi0 = x0 - qd * this->Dx / this->K2;
  row.Xi1 = au - ud * this->Dx / this->K2;
  return row;
}

namespace
{
// The interval of s in [lo, hi] where A s^2 + 2 B s + C <= 0 (A >= 0), widened by `pad`;
// false when empty.
bool SubLevel(double A, double B, double C, double lo, double hi, double pad, double& l, double& h)
{
  if (!(lo <= hi))
    return false;
  double s0 = -HUGE_VAL, s1 = HUGE_VAL;
  if (A > 0)
  {
    const double disc = B * B - A * C;
    if (disc < 0)
      return false;
    const double q = -(B + std::copysign(std::sqrt(disc), B));
    double r0 = q / A, r1 = q != 0 ? C / q : r0;
    if (r0 > r1)
      std::swap(r0, r1);
    s0 = r0;
    s1 = r1;
  }
  else if (B != 0)
  {
    // 2 B s + C <= 0
    const double r = -C / (2 * B);
    (B > 0 ? s1 : s0) = r;
  }
  else if (C > 0)
    return false;
  l = std::max(lo, s0 - pad);
  h = std::min(hi, s1 + pad);
  return l <= h;
}

// The s-range where the affine x_c(s) = xi0 + xi1 s lies in [a, b] (+-inf for no bound).
void AffineRange(double xi0, double xi1, double a, double b, double& lo, double& hi)
{
  if (xi1 == 0)
  {
    const bool in = xi0 >= a && xi0 <= b;
    lo = in ? -HUGE_VAL : HUGE_VAL;
    hi = in ? HUGE_VAL : -HUGE_VAL;
    return;
  }
  const double sa = (a - xi0) / xi1, sb = (b - xi0) / xi1;
  lo = std::min(sa, sb);
  hi = std::max(sa, sb);
}
} // namespace

int AxisymmetricIntegrator::RowSpans(const RowFrame& row, const RevolvedTriangle& tri, int spans[4]) const
{
  // In s, with sigma = S0 + S1 s, x_c = X0 + X1 s and g = K / |Dx|: the ray passes within
  // R of the axis while x in [XMin, XMax] iff sigma^2 + g^2 dist(x_c, [XMin, XMax])^2 <= R^2
  // (the chord |tau| <= sqrt(R^2 - rho^2) / K spans x_c +- |Dx| that): a convex condition,
  // solved on the three pieces of dist (x_c below, inside, above the range). It passes
  // through the hole when the radius it has at both ends, r_X^2 = sigma^2 + g^2 (X - x_c)^2,
  // is below RMin (r along the trace is convex: its maximum is at an end).
  const double pad = 1e-3 * this->Plane.PixelWidth() + 1e-9 * (std::fabs(row.Xi0) +
    std::fabs(row.Sigma0) + tri.RMax + std::fabs(tri.XMin) + std::fabs(tri.XMax));
  const double S0 = row.Sigma0, S1 = row.Sigma1, X0 = row.Xi0, X1 = row.Xi1;
  const double R2 = tri.RMax * tri.RMax;
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  auto merge = [&](double l, double h) {
    lo = std::min(lo, l);
    hi = std::max(hi, h);
  };
  double l, h, plo, phi;
  // Inside the x range: sigma^2 <= R^2.
  AffineRange(X0, X1, tri.XMin, tri.XMax, plo, phi);
  if (SubLevel(S1 * S1, S0 * S1, S0 * S0 - R2, plo - pad, phi + pad, pad, l, h))
    merge(l, h);
  if (std::isfinite(this->G))
  {
    const double g2 = this->G * this->G;
    // Below it (x_c < XMin) and above it (x_c > XMax): sigma^2 + g^2 (X - x_c)^2 <= R^2.
    for (int side = 0; side < 2; ++side)
    {
      const double X = side == 0 ? tri.XMin : tri.XMax;
      AffineRange(X0, X1, side == 0 ? -HUGE_VAL : tri.XMax, side == 0 ? tri.XMin : HUGE_VAL,
        plo, phi);
      const double e0 = X0 - X;
      if (SubLevel(S1 * S1 + g2 * X1 * X1, S0 * S1 + g2 * X1 * e0, S0 * S0 + g2 * e0 * e0 - R2,
            plo - pad, phi + pad, pad, l, h))
        merge(l, h);
    }
  }
  int n = 0;
  auto column = [&](double s0, double s1) {
    const double i0 = std::ceil(this->Plane.ColumnOf(s0));
    const double i1 = std::floor(this->Plane.ColumnOf(s1));
    const int nx = this->Plane.GetNx();
    if (!(i1 >= 0 && i0 <= nx - 1 && i0 <= i1))
      return;
    spans[2 * n] = int(std::max(0.0, i0));
    spans[2 * n + 1] = int(std::min(double(nx - 1), i1));
    ++n;
  };
  if (!(lo <= hi))
    return 0;
  // The hole (oblique views): r_XMin and r_XMax both below RMin.
  double hl = HUGE_VAL, hh = -HUGE_VAL;
  if (std::isfinite(this->G) && tri.RMin > 0)
  {
    const double g2 = this->G * this->G, m2 = tri.RMin * tri.RMin;
    double al, ah, bl, bh;
    const double ea = X0 - tri.XMin, eb = X0 - tri.XMax;
    if (SubLevel(S1 * S1 + g2 * X1 * X1, S0 * S1 + g2 * X1 * ea, S0 * S0 + g2 * ea * ea - m2,
          -HUGE_VAL, HUGE_VAL, -pad, al, ah) &&
      SubLevel(S1 * S1 + g2 * X1 * X1, S0 * S1 + g2 * X1 * eb, S0 * S0 + g2 * eb * eb - m2,
        -HUGE_VAL, HUGE_VAL, -pad, bl, bh))
    {
      hl = std::max(al, bl);
      hh = std::min(ah, bh);
    }
  }
  if (hl < hh && hl > lo && hh < hi)
  {
    // Columns strictly left of the hole, then strictly right of it.
    column(lo, std::nextafter(hl, -HUGE_VAL));
    column(std::nextafter(hh, HUGE_VAL), hi);
  }
  else
    column(lo, hi);
  return n;
}

bool AxisymmetricIntegrator::PixelRay(int i, int j, AxisRay& ray) const
{
  // Ray (s, t): c + s u + t v + z d (physics.md section 1).
  const double s = CentredS(this->Plane, i), t = CentredT(this->Plane, j);
  const double* c = this->Plane.Center();
  const double* u = this->Plane.Right();
  const double* v = this->Plane.Up();
  const double p[3] = { c[0] + s * u[0] + t * v[0], c[1] + s * u[1] + t * v[1],
    c[2] + s * u[2] + t * v[2] };
  return MakeAxisRay(p, this->Plane.Direction(), this->AxisOrigin, this->AxisDirection, ray);
}

void AxisymmetricIntegrator::ComputeFootprints(std::int64_t begin, std::int64_t end)
{
  const double* a = this->AxisDirection;
  const double* u = this->Plane.Right();
  const double* v = this->Plane.Up();
  const double au = a[0] * u[0] + a[1] * u[1] + a[2] * u[2];
  const double av = a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
  // A circle of radius R about the axis spans R sqrt(1 - (a.u)^2) along u.
  const double spreadS = std::sqrt(std::max(0.0, 1.0 - au * au));
  const double spreadT = std::sqrt(std::max(0.0, 1.0 - av * av));
  const int nx = this->Plane.GetNx(), ny = this->Plane.GetNy();
  for (std::int64_t k = begin; k < end; ++k)
  {
    const RevolvedTriangle& tri = this->Triangles[std::size_t(k)];
    std::int32_t* f = &this->Footprints[4 * std::size_t(k)];
    f[0] = 1;
    f[1] = 0;
    f[2] = 1;
    f[3] = 0;
    if (tri.F0 == 0 && tri.Fx == 0 && tri.Fr == 0 &&
      (!this->Gradients || IsZeroGradient((*this->Gradients)[std::size_t(k)])))
      continue;
    double smin = 0, smax = 0, tmin = 0, tmax = 0;
    for (int e = 0; e < 2; ++e)
    {
      const double x = e == 0 ? tri.XMin : tri.XMax;
      const double w[3] = { this->AxisOrigin[0] + x * a[0], this->AxisOrigin[1] + x * a[1],
        this->AxisOrigin[2] + x * a[2] };
      double stz[3];
      this->Plane.ToView(w, stz);
      smin = e == 0 ? stz[0] : std::min(smin, stz[0]);
      smax = e == 0 ? stz[0] : std::max(smax, stz[0]);
      tmin = e == 0 ? stz[1] : std::min(tmin, stz[1]);
      tmax = e == 0 ? stz[1] : std::max(tmax, stz[1]);
    }
    smin -= tri.RMax * spreadS;
    smax += tri.RMax * spreadS;
    tmin -= tri.RMax * spreadT;
    tmax += tri.RMax * spreadT;
    const double i0 = std::ceil(this->Plane.ColumnOf(smin) - kFootprintMargin);
    const double i1 = std::floor(this->Plane.ColumnOf(smax) + kFootprintMargin);
    const double j0 = std::ceil(this->Plane.RowOf(tmin) - kFootprintMargin);
    const double j1 = std::floor(this->Plane.RowOf(tmax) + kFootprintMargin);
    if (!(i1 >= 0 && j1 >= 0 && i0 <= nx - 1 && j0 <= ny - 1 && i0 <= i1 && j0 <= j1))
      continue;
    f[0] = std::int32_t(std::max(0.0, i0));
    f[1] = std::int32_t(std::min(double(nx - 1), i1));
    f[2] = std::int32_t(std::max(0.0, j0));
    f[3] = std::int32_t(std::min(double(ny - 1), j1));
  }
}

std::int64_t AxisymmetricIntegrator::GetTrianglesUsed() const
{
  std::int64_t used = 0;
  for (std::size_t k = 0; k < this->Triangles.size(); ++k)
    used += this->Footprints[4 * k] <= this->Footprints[4 * k + 1] ? 1 : 0;
  return used;
}

void AxisymmetricIntegrator::PrepareColumns()
{
  this->SideColumns = false;
  this->ColumnStart.clear();
  this->ColumnTriangles.clear();
  // Every ray of a column has the same Xc, bit for bit, when d . a is exactly 0 (MakeAxisRay:
  // Xc = x0 + t* Dx) and x0 = (p - o) . a never sees the row: p = c + s u + t v adds t v[k]
  // = 0 to every component the axis has.
  const double* a = this->AxisDirection;
  const double* v = this->Plane.Up();
  bool across = this->Dx == 0.0 && this->K2 > 1e-24;
  for (int k = 0; k < 3; ++k)
    across = across && (a[k] == 0.0 || v[k] == 0.0);
  if (!across)
    return;
  // The triangles of every column (counting sort of the footprints' column ranges).
  const int nx = this->Plane.GetNx();
  this->ColumnStart.assign(std::size_t(nx) + 1, 0);
  const std::size_t n = this->Triangles.size();
  for (std::size_t k = 0; k < n; ++k)
  {
    const std::int32_t* f = &this->Footprints[4 * k];
    for (int i = f[0]; i <= f[1]; ++i)
      ++this->ColumnStart[std::size_t(i) + 1];
  }
  for (int i = 0; i < nx; ++i)
    this->ColumnStart[std::size_t(i) + 1] += this->ColumnStart[std::size_t(i)];
  this->ColumnTriangles.resize(std::size_t(this->ColumnStart.back()));
  std::vector<std::int64_t> fill(this->ColumnStart.begin(), this->ColumnStart.end() - 1);
  for (std::size_t k = 0; k < n; ++k)
  {
    const std::int32_t* f = &this->Footprints[4 * k];
    for (int i = f[0]; i <= f[1]; ++i)
      this->ColumnTriangles[std::size_t(fill[std::size_t(i)]++)] = std::int64_t(k);
  }
  this->SideColumns = true;
}

void AxisymmetricIntegrator::IntegrateColumns(int begin, int end, double* sums) const
{
  const int nx = this->Plane.GetNx(), ny = this->Plane.GetNy();
  const std::size_t nq = std::size_t(this->Quantities);
  // The profiles carry the field and, with gradients, the deflections or the Laplacian.
  const bool deflections = this->Gradients && !this->View.Laplacian;
  const bool laplacian = this->Gradients && this->View.Laplacian;
  const double k2 = this->K2;
  // An end's coefficients, +- (upper / lower end of a segment) the segment's (physics.md
  // section 11, side views; HalfPieceGradient's with Dx = 0), over the moments of the piece
  // M0 = int dtau, M1 = int r dtau, J0 = int dtau / r, E0 = rho^2 int dtau / r^2 and
  // E2 = rho^2 int dtau / r^3, whose primitives in u = K tau = sqrt(r^2 - rho^2) are
  // u, (u r + rho^2 L') / 2, L', rho atan(u / rho) and u / r (over K), L' = ln((u + r) / rho):
  //   the field f = alpha + beta r: alpha M0 + beta M1 (c[0] = alpha, c[1] = beta);
  //   the deflection along an image axis W, 2 (W.a G1 + Sigma W.c G2), with
  //     G1 = int g_x = C0 M0 + C1 M1 (C0 = g_x at r = 0 on the line, C1 = dg_x/dr) and
  //     G2 = int g_r / r = P J0 + Grr M0 (g_r = P + Grr r on the line)
  //     (c[2..5] = C0, C1, Grr, P);
  //   the Laplacian across the rays K2 (h0 M0 + h2 M1) + K2 (q0 E0 + q2 rho^2 J0) + P J0
  //     - K2 P E2 + Grr (M0 - K2 E0), h and q the interpolated h_xx and h_rr = h0 + h2 r
  //     on the line (c[2..7] = h0, h2, q0, q2, Grr, P).
  struct End
  {
    double R;
    double C[8];
  };
  std::vector<End> ends;
  std::vector<double> rho(static_cast<std::size_t>(ny)), sigma(static_cast<std::size_t>(ny));
  std::vector<std::array<double, 8>> coefficients; // R, then the kernel's, per end
  std::vector<int> order(static_cast<std::size_t>(ny)), slot(static_cast<std::size_t>(ny));
  std::vector<double> value, logValue, acc[3];
  for (int unit = begin; unit < end; ++unit)
    for (int i = unit * kRowsPerBand; i < std::min(nx, (unit + 1) * kRowsPerBand); ++i)
    {
      // The column's rays: one Xc (PrepareColumns), K the same for all.
      AxisRay first;
      if (!this->PixelRay(i, 0, first))
        continue;
      const double xc = first.Xc;
      // 1. Every triangle's segment of the line x = Xc, as its two ends.
      ends.clear();
      for (std::int64_t c = this->ColumnStart[std::size_t(i)];
           c < this->ColumnStart[std::size_t(i) + 1]; ++c)
      {
        const std::size_t k = std::size_t(this->ColumnTriangles[std::size_t(c)]);
        SideSegment seg;
        if (!SideViewSegment(xc, this->Triangles[k], seg))
          continue;
        End top = { seg.RHi, { seg.Alpha, seg.Beta, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 } };
        if (this->Gradients)
        {
          const RevolvedGradient& g = (*this->Gradients)[k];
          const double grr = g.Grr, pr = g.Gr0 + g.Grx * (xc - g.XB) - g.Grr * g.RB;
          if (deflections)
          {
            top.C[2] = g.Gx0 + g.Gxx * (xc - g.XA) - g.Gxr * g.RA;
            top.C[3] = g.Gxr;
            top.C[4] = grr;
            top.C[5] = pr;
          }
          else
          {
            top.C[2] = g.H[0][0] + g.H[0][1] * (xc - g.XA) - g.H[0][2] * g.RA;
            top.C[3] = g.H[0][2];
            top.C[4] = g.H[2][0] + g.H[2][1] * (xc - g.XA) - g.H[2][2] * g.RA;
            top.C[5] = g.H[2][2];
            top.C[6] = grr;
            top.C[7] = pr;
          }
        }
        End bottom = { seg.RLo, {} };
        for (int m = 0; m < 8; ++m)
          bottom.C[m] = -top.C[m];
        ends.push_back(top);
        ends.push_back(bottom);
      }
      if (ends.empty())
        continue;
      // 2. The ends from the outermost in, those of equal radius merged (in the order they
      //    came: the triangles' order), as the kernels' coefficients of u, rho^2 L', L',
      //    rho atan(u / rho) (u / r folded into u's).
      std::stable_sort(ends.begin(), ends.end(), [](const End& x, const End& y) { return x.R > y.R; });
      coefficients.clear();
      for (std::size_t e = 0; e < ends.size();)
      {
        const double re = ends[e].R;
        double c[8] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
        std::size_t f = e;
        for (; f < ends.size() && ends[f].R == re; ++f)
          for (int m = 0; m < 8; ++m)
            c[m] += ends[f].C[m];
        e = f;
        bool zero = true;
        for (int m = 0; m < 8; ++m)
          zero = zero && c[m] == 0.0;
        if (zero)
          continue;
        std::array<double, 8> out = { re, c[0] + 0.5 * c[1] * re, 0.5 * c[1], 0.0, 0.0, 0.0, 0.0, 0.0 };
        if (deflections)
        {
          out[3] = c[2] + 0.5 * c[3] * re; // G1: u
          out[4] = 0.5 * c[3];             // G1: rho^2 L'
          out[5] = c[4];                   // G2: u
          out[6] = c[5];                   // G2: L'
        }
        else if (laplacian)
        {
          // u: K2 h0 + K2 h2 r / 2 + Grr - K2 P / r; rho^2 L': K2 h2 / 2 + K2 q2; L': P;
          // rho atan(u / rho): K2 (q0 - Grr).
          out[3] = k2 * c[2] + 0.5 * k2 * c[3] * re + c[6] - (re > 0 ? k2 * c[7] / re : 0.0);
          out[4] = 0.5 * k2 * c[3] + k2 * c[5];
          out[5] = c[7];
          out[6] = k2 * (c[4] - c[6]);
        }
        coefficients.push_back(out);
      }
  // 3. The column's distinct rho, increasing, each integrated once.
      for (int j = 0; j < ny; ++j)
      {
        AxisRay ray;
        const bool valid = this->PixelRay(i, j, ray);
        rho[std::size_t(j)] = valid ? ray.Rho : HUGE_VAL;
        sigma[std::size_t(j)] = ray.Sigma;
        order[std::size_t(j)] = j;
      }
      std::sort(order.begin(), order.end(), [&](int x, int y) {
        return rho[std::size_t(x)] < rho[std::size_t(y)] || (rho[std::size_t(x)] == rho[std::size_t(y)] && x < y);
      });
      value.clear();
      for (const int j : order)
      {
        const double v = rho[std::size_t(j)];
        if (value.empty() || value.back() != v)
          value.push_back(v);
        slot[std::size_t(j)] = int(value.size()) - 1;
      }
      const std::size_t m = value.size();
      logValue.resize(m);
      for (std::size_t k = 0; k < m; ++k)
        logValue[k] = value[k] > 0 ? std::log(value[k]) : 0.0; // (see ProfileTerms)
      for (int a = 0; a < (deflections ? 3 : laplacian ? 2 : 1); ++a)
        acc[a].assign(m, 0.0);
      // 4. Each end adds to the rays inside it (rho < r_e: a prefix, shrinking inwards).
      std::size_t inside = m;
      for (const std::array<double, 8>& c : coefficients)
      {
        const double re = c[0];
        while (inside > 0 && !(value[inside - 1] < re))
          --inside;
        if (deflections)
          AddProfileEndDeflections(value.data(), logValue.data(), acc[0].data(), acc[1].data(),
            acc[2].data(), inside, c.data());
        else if (laplacian)
          AddProfileEndLaplacian(value.data(), logValue.data(), acc[0].data(), acc[1].data(),
            inside, c.data());
        else
          AddProfileEnd(value.data(), logValue.data(), acc[0].data(), inside, re, c[1], c[2]);
      }
      // 5. Twice (in and out), over K (exactly 1 in the common side view: skipped).
      const double scale = first.K == 1.0 ? 2.0 : 2.0 / first.K;
      for (int j = 0; j < ny; ++j)
      {
        if (rho[std::size_t(j)] == HUGE_VAL)
          continue;
        const std::size_t k = std::size_t(slot[std::size_t(j)]);
        double* out = sums + (std::size_t(j) * nx + i) * nq;
        out[0] += scale * acc[0][k];
        if (laplacian)
          out[1] += scale * acc[1][k];
        if (!deflections)
          continue;
        // The ray's own Sigma (+-rho); on the axis (Sigma = 0) G2's term is 0, as
        // HalfPieceGradient's Times makes it (G2 there holds no finite J0).
        const double g1 = scale * acc[1][k], g2 = scale * acc[2][k], sg = sigma[std::size_t(j)];
        out[1] += this->View.Ua * g1 + (sg != 0.0 ? sg * this->View.Uc * g2 : 0.0);
        out[2] += this->View.Va * g1 + (sg != 0.0 ? sg * this->View.Vc * g2 : 0.0);
      }
    }
}

void AxisymmetricIntegrator::IntegrateBands(int begin, int end, double* sums) const
{
  if (this->SideColumns)
    this->IntegrateColumns(begin, end, sums);
  else
    this->IntegrateRows(begin, end, sums);
}

void AxisymmetricIntegrator::IntegrateRows(int begin, int end, double* sums) const
{
  const int nx = this->Plane.GetNx(), ny = this->Plane.GetNy();
  std::vector<AxisRay> rays(std::size_t(nx) * kRowsPerBand);
  std::vector<unsigned char> valid(rays.size());
  std::vector<RowFrame> frames(kRowsPerBand);
  std::vector<unsigned char> sideColumn(static_cast<std::size_t>(nx));
  const int nq = this->Quantities;
  double values[4] = { 0.0, 0.0, 0.0, 0.0 };
  for (int band = begin; band < end; ++band)
  {
    const int j0 = band * kRowsPerBand, j1 = std::min(ny, j0 + kRowsPerBand) - 1;
    // The band's rays in the axis frame, once, and its rows' frames.
    for (int j = j0; j <= j1; ++j)
      frames[std::size_t(j - j0)] = this->MakeRowFrame(j);
    for (int j = j0; j <= j1; ++j)
      for (int i = 0; i < nx; ++i)
      {
        const std::size_t r = std::size_t(j - j0) * nx + i;
        valid[r] = this->PixelRay(i, j, rays[r]) ? 1 : 0;
      }
    // Columns whose rays are side views of one Xc (a side view with the axis along the
    // image's rows): their triangles' segments of the line x = Xc are shared by the rows.
    for (int i = 0; i < nx; ++i)
    {
      bool same = true;
      for (int j = j0; j <= j1 && same; ++j)
      {
        const AxisRay& ray = rays[std::size_t(j - j0) * nx + i];
        const AxisRay& top = rays[std::size_t(i)];
        same = valid[std::size_t(j - j0) * nx + i] && ray.Dx == 0 && ray.Xc == top.Xc;
      }
      sideColumn[std::size_t(i)] = same ? 1 : 0;
    }
    // Triangles in increasing order: every pixel sums them in the same order.
    for (std::size_t k = 0; k < this->Triangles.size(); ++k)
    {
      const std::int32_t* f = &this->Footprints[4 * k];
      if (f[0] > f[1] || f[3] < j0 || f[2] > j1)
        continue;
      const RevolvedTriangle& tri = this->Triangles[k];
      const RevolvedGradient* grad = this->Gradients ? &(*this->Gradients)[k] : nullptr;
      const int ja = std::max(j0, int(f[2])), jb = std::min(j1, int(f[3]));
      // (Such a ring's footprint is its projection: no row spans to take.)
      bool columns = true;
      for (int i = f[0]; i <= f[1] && columns; ++i)
        columns = sideColumn[std::size_t(i)] != 0;
      if (columns)
      {
        // The segment once per column; the same bits as IntegrateRevolvedTriangle, which
        // takes this path for every side-view ray.
        for (int i = f[0]; i <= f[1]; ++i)
        {
          SideSegment seg;
          if (!SideViewSegment(rays[std::size_t(i)].Xc, tri, seg))
            continue;
          for (int j = ja; j <= jb; ++j)
          {
            const std::size_t r = std::size_t(j - j0) * nx + i;
            if (rays[r].Rho > tri.RMax)
              continue;
            if (!grad)
            {
              sums[std::size_t(j) * nx + i] += SideViewIntegral(rays[r], seg);
              continue;
            }
            SideViewQuantities(rays[r], seg, grad, this->View, values);
            double* out = sums + (std::size_t(j) * nx + i) * nq;
            for (int q = 0; q < nq; ++q)
              out[q] += values[q];
          }
        }
        continue;
      }
      for (int j = ja; j <= jb; ++j)
      {
        // Footprints a few columns wide (side views) are taken whole: the spans would cost
        // more than the rays they save.
        int spans[4] = { f[0], f[1], 0, -1 };
        const int n = f[1] - f[0] < kNarrowFootprint
          ? 1
          : this->RowSpans(frames[std::size_t(j - j0)], tri, spans);
        for (int m = 0; m < n; ++m)
          for (int i = std::max(spans[2 * m], int(f[0])); i <= std::min(spans[2 * m + 1], int(f[1])); ++i)
          {
            const std::size_t r = std::size_t(j - j0) * nx + i;
            if (!valid[r])
              continue;
            if (!grad)
            {
              sums[std::size_t(j) * nx + i] += IntegrateRevolvedTriangle(rays[r], tri);
              continue;
            }
            IntegrateRevolvedQuantities(rays[r], tri, grad, this->View, values);
            double* out = sums + (std::size_t(j) * nx + i) * nq;
            for (int q = 0; q < nq; ++q)
              out[q] += values[q];
          }
      }
    }
  }
}

} // namespace flowimaging
