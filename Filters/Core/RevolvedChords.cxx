#include "RevolvedChords.h"

#include "Numerics.h"

#include <algorithm>
#include <cmath>

namespace flowimaging
{
namespace
{
// Orientation of m against the directed segment p -> q in the (x, r) half-plane:
// positive when m lies to the left. Evaluated with the same operands wherever the same
// canonical edge is met, so both triangles of an edge see the same sign.
inline double Orient(double px, double pr, double qx, double qr, double mx, double mr)
{
  return (qx - px) * (mr - pr) - (qr - pr) * (mx - px);
}

// p before q in the canonical (lexicographic) order of (x, r).
inline bool Before(double px, double pr, double qx, double qr)
{
  return px < qx || (px == qx && pr < qr);
}

// h(tau) = er (x(tau) - x_p) - ex (r(tau) - r_p): the edge line's equation along the trace
// (zero on the line), and its derivative; Newton polishes a root of the squared equation
// with them (a near-double root of the square is a well-conditioned root of h).
inline void LineAlongTrace(const AxisRay& ray, double ex, double er, double w, double rp,
  double tau, double& h, double& dh)
{
  const double r = TraceRadius(ray, tau);
  h = er * (w + ray.Dx * tau) - ex * (r - rp);
  dh = r > 0 ? er * ray.Dx - ex * ray.K2 * tau / r : er * ray.Dx;
}

// The integral of r(tau) = sqrt(Rho^2 + K2 tau^2) over [a, b], 0 <= a <= b. With
// I(tau) = (tau r + (Rho^2 / K) asinh(K tau / Rho)) / 2 the antiderivative,
//   b rb - a ra = (b^2 - a^2)(Rho^2 + K2 (a^2 + b^2)) / (b rb + a ra),
//   asinh(K b / Rho) - asinh(K a / Rho) = log1p(z) (below),
// both free of cancellation for short pieces (b - a small against a), near the axis
// (Rho -> 0: no division by Rho) and for K -> 0 (log1p(K y) / K -> y).
double HalfLineIntegral(const AxisRay& ray, double a, double b, double ra, double rb)
{
  if (!(b > a))
    return 0.0;
  const double diff2 = (b - a) * (b + a); // b^2 - a^2
  const double first = diff2 * (ray.Rho2 + ray.K2 * (a * a + b * b)) / (b * rb + a * ra);
  // asinh(K b / Rho) - asinh(K a / Rho) = log((K b + rb) / (K a + ra)) = log1p(z),
  // z = (K (b - a) + rb - ra) / (K a + ra), rb - ra = K2 (b^2 - a^2) / (ra + rb): a sum
  // of positive terms (one log1p, no asinh of a large argument near the axis).
  const double z = (ray.K * (b - a) + ray.K2 * diff2 / (ra + rb)) / (ray.K * a + ra);
  // (Rho2 / K: exact, and skipped, for K = 1.)
  const double second =
    ray.Rho2 > 0 ? (ray.K == 1.0 ? ray.Rho2 : ray.Rho2 / ray.K) * std::log1p(z) : 0.0;
  return 0.5 * (first + second);
}

// The same with ra = r(a), rb = r(b) computed here.
double HalfLineIntegral(const AxisRay& ray, double a, double b)
{
  return HalfLineIntegral(ray, a, b, TraceRadius(ray, a), TraceRadius(ray, b));
}

// (sinh(D) - D) / D^3 for D >= 0: below 1, where sinh(D) - D cancels, its series
// sum_k D^2k / (2k + 3)! (to 19!: relative error below 1e-16 at D = 1); above, directly
// (sinh(D) - D >= 0.17 sinh(D): a few eps).
double SinhRemainder(double d)
{
  if (d < 1.0)
  {
    static constexpr double c[9] = { 1.0 / 6.0, 1.0 / 120.0, 1.0 / 5040.0, 1.0 / 362880.0,
      1.0 / 39916800.0, 1.0 / 6227020800.0, 1.0 / 1307674368000.0,
      1.0 / 355687428096000.0, 1.0 / 121645100408832000.0 };
    const double q = d * d;
    double sum = c[8];
    for (int k = 7; k >= 0; --k)
      sum = sum * q + c[k];
    return sum;
  }
  return (std::sinh(d) - d) / (d * d * d);
}

// Rays closer to the axis than this fraction of a half piece's far end are taken through
// it (Rho = 0) by the moments of s^2 / r: the difference is of order (Rho / b)^2 log(b / Rho),
// below 1e-270, and Rho^2 terms would underflow.
constexpr double kThroughAxis = 1e-140;

// The moments of the half piece s in [a, b], 0 <= a <= b, r(s) = sqrt(Rho^2 + K2 s^2),
// ra = r(a), rb = r(b), each a sum of non-negative terms (no cancellation for short pieces,
// near the axis or for nearly axial views, K -> 0):
//   j0 = int 1/r = (asinh(K b / Rho) - asinh(K a / Rho)) / K = log1p(z) / K, with
//        HalfLineIntegral's z; *delta = log1p(z) = K j0;
//   j1 = int s/r = (rb - ra) / K2 = (b^2 - a^2) / (ra + rb);
//   j2 = int s^2/r. With u = asinh(K s / Rho), s = (Rho / K) sinh u, r = Rho cosh u:
//        j2 = Rho^2 / (2 K^3) [sinh u cosh u - u]_ua^ub
//           = Rho^2 / (2 K^3) [(cosh S - 1) sinh D + (sinh D - D)],  S = ua + ub, D = ub - ua,
//        two non-negative terms. In r and s, cosh S = (ra rb + K2 a b) / Rho^2 and
//        sinh D = K (b^2 - a^2) / (b ra + a rb), and ra rb - Rho^2 = K2 (Rho^2 (a^2 + b^2) +
//        K2 a^2 b^2) / (ra rb + Rho^2), so the first is (b^2 - a^2) T / 2 with
//          T = [(Rho^2 (a^2 + b^2) + K2 a^2 b^2) / (ra rb + Rho^2) + a b] / (b ra + a rb)
//        (T = 1/K through the axis), the second Rho^2 j0^3 (sinh D - D) / (2 D^3).
// j0 is infinite for Rho = 0 and a = 0 (its coefficients vanish there: see below).
//   *r1 (optional) = int r, HalfLineIntegral's closed form with its log1p(z) from j0.
// Without `withJ2` (its coefficients are 0: side views), j2 is left 0.
void HalfMoments(const AxisRay& ray, double a, double b, double ra, double rb, double& j0,
  double& j1, double& j2, double& delta, double* r1 = nullptr, bool withJ2 = true)
{
  const double diff2 = (b - a) * (b + a);
  const double sum = ra + rb;
  j1 = diff2 / sum;
  const double z = (ray.K * (b - a) + ray.K2 * diff2 / sum) / (ray.K * a + ra);
  delta = std::log1p(z);
  j0 = delta / ray.K;
  if (r1) // (the same operations as HalfLineIntegral: the same bits)
    *r1 = 0.5 * (diff2 * (ray.Rho2 + ray.K2 * (a * a + b * b)) / (b * rb + a * ra) +
      (ray.Rho2 > 0 ? ray.Rho2 / ray.K * delta : 0.0));
  j2 = 0.0;
  if (!withJ2)
    return;
  if (!(ray.Rho > kThroughAxis * b))
  {
    j2 = 0.5 * diff2 / ray.K;
    return;
  }
  const double frac = (ray.Rho2 * (a * a + b * b) + ray.K2 * (a * a) * (b * b)) / (ra * rb + ray.Rho2);
  j2 = 0.5 * diff2 * (frac + a * b) / (b * ra + a * rb) +
    0.5 * ray.Rho2 * (j0 * j0 * j0) * SinhRemainder(delta);
}

// c m, 0 where c = 0 (m may be the infinite int 1/r of a ray through the axis, whose
// coefficients vanish there: see HalfPieceGradient).
inline double Times(double c, double m)
{
  return c != 0 && std::isfinite(m) ? c * m : 0.0;
}

// The moments of the Laplacian's terms over the half piece s in [a, b], 0 <= a <= b, with
// ra = r(a), rb = r(b), j1 = int s/r (HalfMoments): each non-negative and free of
// cancellation (0 at Rho = 0, their limits there but for a = 0, where their coefficients
// vanish):
//   e[0] = Rho^2 int 1/r^2 = (Rho / K)(atan(K b / Rho) - atan(K a / Rho))
//        = (Rho / K) atan(Rho K (b - a) / (Rho^2 + K2 a b));
//   e[1] = Rho^2 int s/r^2 = (Rho^2 / (2 K2)) log(rb^2 / ra^2)
//        = (Rho^2 / (2 K2)) log1p(K2 (b^2 - a^2) / ra^2);
//   e[2] = Rho^2 int 1/r^3 = [s / r]_a^b = (Rho / ra)(Rho / rb)(b^2 - a^2) / (b ra + a rb);
//   e[3] = Rho^2 int s/r^3 = (Rho^2 / K2)(1/ra - 1/rb) = Rho^2 j1 / (ra rb).
void LaplacianMoments(const AxisRay& ray, double a, double b, double ra, double rb, double j1,
  double e[4])
{
  e[0] = e[1] = e[2] = e[3] = 0.0;
  if (!(ray.Rho > 0))
    return;
  const double diff2 = (b - a) * (b + a);
  e[0] = ray.Rho / ray.K * std::atan(ray.Rho * ray.K * (b - a) / (ray.Rho2 + ray.K2 * a * b));
  e[1] = 0.5 * ray.Rho2 / ray.K2 * std::log1p(ray.K2 * diff2 / (ra * ra));
  e[2] = (ray.Rho / ra) * (ray.Rho / rb) * diff2 / (b * ra + a * rb);
  e[3] = (ray.Rho / ra) * (ray.Rho / rb) * j1;
}

// The derivative integrals over the half piece s in [a, b] (0 <= a <= b) of a ray traversed
// as tau = eta s, eta = +-1, dxe = eta Dx, so x = Xc + dxe s (physics.md section 11), added
// to out. Along it r(s) is the same for either eta, p_perp = Sigma w + eta s d_perp
// (w = (d x a) / K), d . e_r = eta K2 s / r, and every interpolated quantity is
// c0 + c1 s + c2 r; g_r = P + Q s + Grr r with P = g_r(Xc, 0), Q = Grx dxe.
// Deflection along an image axis W (W . d = 0): W . e_r = W . p_perp / r =
// (alpha + beta s) / r, alpha = Sigma W . w, beta = -dxe W . a, so
//   int W . G = (W . a) int g_x + P alpha j0 + (P beta + Q alpha) j1 + Q beta j2
//               + Grr (alpha m0 + beta m1).
// Laplacian across the rays, tr((I - d d^T) H) with 1 - (d . e_r)^2 = Dx^2 + K2 Rho^2 / r^2
// and Dx^2 + (d . e_r)^2 = 1 - K2 Rho^2 / r^2:
//   L = K2 h_xx - 2 dxe K2 h_xr s / r + h_rr (Dx^2 + K2 Rho^2 / r^2)
//       + (g_r / r)(1 - K2 Rho^2 / r^2),
// integrated with the moments of HalfMoments and LaplacianMoments:
//   int h = c0 m0 + c1 m1 + c2 int r,  int h s/r = c0 j1 + c1 j2 + c2 m1,
//   int h Rho^2/r^2 = c0 e0 + c1 e1 + c2 Rho^2 j0,
//   int (g_r / r)(1 - K2 Rho^2 / r^2) = P j0 + Q j1 - K2 (P e2 + Q e3) + Grr (m0 - K2 e0).
// Through the axis (Rho = 0, a = 0) j0 is infinite and its coefficients vanish (P = 0:
// g_r is 0 on the axis, and its anchor is the triangle's axis vertex): those terms are 0.
// *radius (optional): int r over the piece, HalfLineIntegral(ray, a, b, ra, rb) bit for bit.
void HalfPieceGradient(const AxisRay& ray, double dxe, double a, double b, double ra, double rb,
  const RevolvedGradient& g, const GradientView& view, double* out, double* radius = nullptr)
{
  if (!(b > a))
    return;
  const double m0 = b - a, m1 = 0.5 * (b - a) * (b + a);
  const double P = g.Gr0 + g.Grx * (ray.Xc - g.XB) - g.Grr * g.RB;
  const double Q = g.Grx * dxe;
  // (j2's coefficients, Q beta and h_xr's c1, carry dxe: none in side views.)
  const bool withJ2 = dxe != 0 && (view.Laplacian ? g.H[1][1] != 0 : Q != 0);
  double j0, j1, j2, delta, r1;
  HalfMoments(ray, a, b, ra, rb, j0, j1, j2, delta, &r1, withJ2);
  if (radius)
    *radius = r1;
  if (view.Laplacian)
  {
    double e[4];
    LaplacianMoments(ray, a, b, ra, rb, j1, e);
    // h_xx, h_xr, h_rr along the trace: c0 + c1 s + c2 r.
    double c[3][3];
    for (int k = 0; k < 3; ++k)
    {
      c[k][0] = g.H[k][0] + g.H[k][1] * (ray.Xc - g.XA) - g.H[k][2] * g.RA;
      c[k][1] = g.H[k][1] * dxe;
      c[k][2] = g.H[k][2];
    }
    const double hxx = c[0][0] * m0 + c[0][1] * m1 + c[0][2] * r1;
    const double hxr = c[1][0] * j1 + c[1][1] * j2 + c[1][2] * m1;
    const double hrr = c[2][0] * m0 + c[2][1] * m1 + c[2][2] * r1;
    const double hrrRho = c[2][0] * e[0] + c[2][1] * e[1] + Times(c[2][2] * ray.Rho2, j0);
    const double gr = Times(P, j0) + Q * j1 - ray.K2 * (P * e[2] + Q * e[3]) +
      g.Grr * (m0 - ray.K2 * e[0]);
    out[0] += ray.K2 * hxx - 2.0 * dxe * ray.K2 * hxr + ray.Dx * ray.Dx * hrr +
      ray.K2 * hrrRho + gr;
    return;
  }
  const double xm = ray.Xc + dxe * (0.5 * (a + b));
  const double gx = m0 * (g.Gx0 + g.Gxx * (xm - g.XA)) + g.Gxr * (r1 - m0 * g.RA);
  for (int w = 0; w < 2; ++w)
  {
    const double wa = w == 0 ? view.Ua : view.Va, wc = w == 0 ? view.Uc : view.Vc;
    const double alpha = ray.Sigma * wc, beta = -dxe * wa;
    out[w] += wa * gx + Times(P * alpha, j0) + (P * beta + Q * alpha) * j1 + Q * beta * j2 +
      g.Grr * (alpha * m0 + beta * m1);
  }
}

// Calls piece(ta, tb, xm, len) for every piece [ta, tb] of the ray inside the triangle
// (phases 1 to 3 of the header; not for side views), xm the piece's mid x, len = tb - ta.
template <typename F>
void ForEachInsidePiece(const AxisRay& ray, const RevolvedTriangle& tri, F&& piece)
{
  // 1. Crossings of every edge, from the edge alone in canonical order.
  double tau[12];
  int n = 0;
  for (int e = 0; e < 3; ++e)
  {
    const int i = tri.Edge[e][0], j = tri.Edge[e][1];
    const double p[2] = { tri.X[i], tri.R[i] }, q[2] = { tri.X[j], tri.R[j] };
    n += EdgeCrossings(ray, p, q, tau + n);
  }
  if (n < 2)
    return;
  // 2. Sorted break points (insertion sort: at most 12).
  for (int a = 1; a < n; ++a)
  {
    const double v = tau[a];
    int b = a - 1;
    for (; b >= 0 && tau[b] > v; --b)
      tau[b + 1] = tau[b];
    tau[b + 1] = v;
  }
  // 3. Every piece inside the triangle (midpoint test).
  for (int a = 0; a + 1 < n; ++a)
  {
    const double ta = tau[a], tb = tau[a + 1];
    if (!(tb > ta))
      continue;
    const double tm = 0.5 * (ta + tb);
    const double xm = ray.Xc + ray.Dx * tm;
    if (!InsideTriangle(tri, xm, TraceRadius(ray, tm)))
      continue;
    piece(ta, tb, xm, tb - ta);
  }
}

// The side view's half piece of `seg`: tau in [ta, tb] >= 0, with r(ta) = *lo, r(tb) = RHi;
// false when the ray misses the segment.
bool SideViewPiece(const AxisRay& ray, const SideSegment& seg, double& ta, double& tb, double& lo)
{
  if (!seg.Valid || !(seg.RHi > ray.Rho))
    return false;
  lo = std::max(seg.RLo, ray.Rho);
  const double rhi = seg.RHi;
  // (Dividing by K2 = 1, the common side view, is exact: skipped, the same bits.)
  const bool unit = ray.K2 == 1.0;
  const double ta2 = (lo - ray.Rho) * (lo + ray.Rho), tb2 = (rhi - ray.Rho) * (rhi + ray.Rho);
  ta = lo > ray.Rho ? std::sqrt(unit ? ta2 : ta2 / ray.K2) : 0.0;
  tb = std::sqrt(unit ? tb2 : tb2 / ray.K2);
  return tb - ta > 0;
}
} // namespace

// A side view (Dx = 0): the trace is the line x = Xc, traversed down to r = Rho at
// tau = 0 and back up, so the ring's chord is twice the piece of tau >= 0 where the line
// is inside the triangle. The line meets the triangle in a segment r in [r_lo, r_hi], its
// ends where the line crosses the non-vertical edges (from each edge alone, canonical
// order, exact at vertices: so neighbours along the line share them bit for bit), with f
// linear in r along it, f = alpha + beta r. In tau = sqrt(r^2 - Rho^2):
//   int f dtau = alpha (tb - ta) + beta int r dtau,  ta, tb the tau of max(r_lo, Rho), r_hi.
// The tie rule of the general pieces becomes: the line owns the triangles with
// XMin < Xc <= XMax (a vertical edge at Xc belongs to the triangle on its left).
bool SideViewSegment(double xc, const RevolvedTriangle& tri, SideSegment& seg)
{
  seg.Valid = false;
  if (!(xc > tri.XMin && xc <= tri.XMax))
    return false;
  double rlo = HUGE_VAL, rhi = -HUGE_VAL;
  for (int e = 0; e < 3; ++e)
  {
    const int i = tri.Edge[e][0], j = tri.Edge[e][1];
    const double px = tri.X[i], pr = tri.R[i], qx = tri.X[j], qr = tri.R[j];
    if (!(px < qx) || xc < px || xc > qx)
      continue; // vertical, or not spanning the line
    const double r = xc == px ? pr : (xc == qx ? qr : pr + (xc - px) * (qr - pr) / (qx - px));
    rlo = std::min(rlo, r);
    rhi = std::max(rhi, r);
  }
  if (!(rhi > rlo))
    return false;
  seg.RLo = rlo;
  seg.RHi = rhi;
  // f along the line: F0 + Fx (Xc - X0) + Fr (r - R0) = Alpha + Beta r.
  seg.Alpha = tri.F0 + tri.Fx * (xc - tri.X[0]) - tri.Fr * tri.R[0];
  seg.Beta = tri.Fr;
  seg.Valid = true;
  return true;
}

double SideViewIntegral(const AxisRay& ray, const SideSegment& seg, double* length)
{
  double ta, tb, lo;
  if (!SideViewPiece(ray, seg, ta, tb, lo))
    return 0.0;
  const double rhi = seg.RHi;
  const double len = tb - ta;
  double sum = seg.Alpha * len;
  if (seg.Beta != 0)
    sum += seg.Beta * HalfLineIntegral(ray, ta, tb, lo, rhi); // r(ta) = lo, r(tb) = r_hi
  if (length)
    *length = 2 * len;
  return 2 * sum;
}

bool MakeAxisRay(const double point[3], const double direction[3], const double axisOrigin[3],
  const double axisDirection[3], AxisRay& ray)
{
  // q = p0 - o = x0 a + q_perp, d = Dx a + d_perp.
  const double* a = axisDirection;
  double q[3], dperp[3], qperp[3];
  for (int c = 0; c < 3; ++c)
    q[c] = point[c] - axisOrigin[c];
  const double x0 = q[0] * a[0] + q[1] * a[1] + q[2] * a[2];
  const double dx = direction[0] * a[0] + direction[1] * a[1] + direction[2] * a[2];
  for (int c = 0; c < 3; ++c)
  {
    qperp[c] = q[c] - x0 * a[c];
    dperp[c] = direction[c] - dx * a[c];
  }
  const double k2 = dperp[0] * dperp[0] + dperp[1] * dperp[1] + dperp[2] * dperp[2];
  if (!(k2 > 1e-24))
    return false;
  // Closest approach to the axis: t* = -(q_perp . d_perp) / K2; there x = x0 + t* Dx and
  // the distance is Rho = |q_perp x d_perp| / K (no cancellation when t* is large).
  const double tstar = -(qperp[0] * dperp[0] + qperp[1] * dperp[1] + qperp[2] * dperp[2]) / k2;
  const double cross[3] = { qperp[1] * dperp[2] - qperp[2] * dperp[1],
    qperp[2] * dperp[0] - qperp[0] * dperp[2], qperp[0] * dperp[1] - qperp[1] * dperp[0] };
  ray.Xc = x0 + tstar * dx;
  // A view across the axis up to rounding of d . a is a side view (x constant along it).
  ray.Dx = std::fabs(dx) <= 4 * kEps ? 0.0 : dx;
  ray.K2 = k2;
  ray.K = std::sqrt(k2);
  ray.Rho = std::sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]) / ray.K;
  ray.Rho2 = ray.Rho * ray.Rho;
  // cross = q_perp x d_perp lies along a: (cross . a) / K = q_perp . (d x a) / K, the
  // closest approach's component along the unit (d x a) / K.
  ray.Sigma = std::copysign(ray.Rho, cross[0] * a[0] + cross[1] * a[1] + cross[2] * a[2]);
  return true;
}

int EdgeCrossings(const AxisRay& ray, const double p[2], const double q[2], double tau[4])
{
  // The segment p + s (q - p), s in [0, 1]; w = Xc - x_p.
  const double ex = q[0] - p[0], er = q[1] - p[1], w = ray.Xc - p[0];
  if (ex == 0)
  {
    // A disc or annulus x = x_p: the ray crosses its plane once (tau = -w / Dx); a side
    // view lying in the plane (w = 0) runs along it, between the radii of its ends.
    if (ray.Dx != 0)
    {
      // (Only where the plane is crossed within the annulus' radii, up to 1e-9 of them.)
      tau[0] = -w / ray.Dx;
      const double r = TraceRadius(ray, tau[0]), tol = 1e-9 * std::fabs(er);
      return r >= std::min(p[1], q[1]) - tol && r <= std::max(p[1], q[1]) + tol ? 1 : 0;
    }
    int n = 0;
    if (w == 0)
      for (const double rv : { p[1], q[1] })
        if (rv >= ray.Rho)
        {
          const double t = std::sqrt((rv - ray.Rho) * (rv + ray.Rho) / ray.K2);
          tau[n++] = -t;
          tau[n++] = t;
        }
    return n;
  }
  // Elsewhere the line is r = (a' + b' tau) / ex along the trace, a' = r_p ex + er w,
  // b' = er Dx; the trace meets it where ex^2 (Rho^2 + K2 tau^2) = (a' + b' tau)^2:
  //   a2 tau^2 + 2 a1 tau + a0 = 0,  a2 = K2 ex^2 - b'^2,  a1 = -a' b',
  //   a0 = ex^2 Rho^2 - a'^2 = (ex Rho - a')(ex Rho + a').
  // (Squaring admits the crossings of the mirror segment r -> -r: extra break points.)
  const double ap = p[1] * ex + er * w, bp = er * ray.Dx;
  const double a2 = ray.K2 * ex * ex - bp * bp, a1 = -ap * bp;
  const double a0 = (ex * ray.Rho - ap) * (ex * ray.Rho + ap);
  int n = 0;
  if (a2 == 0)
  {
    if (a1 == 0)
      return 0;
    tau[n++] = -a0 / (2 * a1);
  }
  else
  {
    const double disc = a1 * a1 - a2 * a0;
    const double scale = a1 * a1 + std::fabs(a2 * a0);
    if (disc < 0)
    {
      // A tangent ray, or two crossings closer than rounding: the double root (a break
      // point; which side the trace is on is decided at the pieces' midpoints).
      if (disc < -16 * kEps * scale)
        return 0;
      tau[n++] = -a1 / a2;
    }
    else
    {
      // The stable pair: qq = -(a1 + sign(a1) sqrt(disc)), roots qq / a2 and a0 / qq.
      const double qq = -(a1 + std::copysign(std::sqrt(disc), a1));
      tau[n++] = qq / a2;
      if (qq != 0)
        tau[n++] = a0 / qq;
      // Near-double roots of the square (a nearly vertical edge, whose mirror segment is
      // close) are found to about sqrt(eps): a Newton step on h, the unsquared equation,
      // restores full accuracy where the crossing is transversal.
      if (disc < 1e-4 * scale)
        for (int k = 0; k < n; ++k)
        {
          double h, dh;
          LineAlongTrace(ray, ex, er, w, p[1], tau[k], h, dh);
          if (dh != 0)
          {
            const double next = tau[k] - h / dh;
            double hn, dhn;
            LineAlongTrace(ray, ex, er, w, p[1], next, hn, dhn);
            if (std::isfinite(next) && std::fabs(hn) < std::fabs(h))
              tau[k] = next;
          }
        }
    }
  }
  // Roots that overflowed (a2 ~ 0: the second root at infinity) are no break points, and
  // neither are those clearly off the segment: the trace there is at an x outside the
  // edge's range (the mirror roots among them: the line has r < 0 there). Dropping them
  // saves pieces; a tolerance of 1e-9 of the edge keeps every crossing of the segment.
  const double tol = 1e-9 * (std::fabs(ex) + std::fabs(er));
  const double xlo = std::min(p[0], q[0]) - tol, xhi = std::max(p[0], q[0]) + tol;
  int kept = 0;
  for (int k = 0; k < n; ++k)
  {
    const double x = ray.Xc + ray.Dx * tau[k];
    if (std::isfinite(tau[k]) && x >= xlo && x <= xhi)
      tau[kept++] = tau[k];
  }
  return kept;
}

double RadiusIntegral(const AxisRay& ray, double ta, double tb)
{
  // r(tau) is even about the closest approach: pieces on either side of it in turn.
  if (!(tb > ta))
    return 0.0;
  if (ta >= 0)
    return HalfLineIntegral(ray, ta, tb);
  if (tb <= 0)
    return HalfLineIntegral(ray, -tb, -ta);
  return HalfLineIntegral(ray, 0.0, -ta) + HalfLineIntegral(ray, 0.0, tb);
}

bool SetRevolvedTriangle(
  RevolvedTriangle& tri, const double x[3], const double r[3], const double f[3], bool constant)
{
  for (int i = 0; i < 3; ++i)
  {
    tri.X[i] = x[i];
    tri.R[i] = r[i];
  }
  tri.XMin = std::min({ x[0], x[1], x[2] });
  tri.XMax = std::max({ x[0], x[1], x[2] });
  tri.RMin = std::min({ r[0], r[1], r[2] });
  tri.RMax = std::max({ r[0], r[1], r[2] });
  // Edge e runs between vertices e and e + 1, opposite vertex e + 2; its canonical
  // direction goes from the lexicographically smaller vertex to the larger one.
  for (int e = 0; e < 3; ++e)
  {
    int i = e, j = (e + 1) % 3;
    const int k = (e + 2) % 3;
    if (!Before(x[i], r[i], x[j], r[j]))
      std::swap(i, j);
    tri.Edge[e][0] = i;
    tri.Edge[e][1] = j;
    tri.Left[e] = Orient(x[i], r[i], x[j], r[j], x[k], r[k]) > 0;
  }
  // Twice the signed area: f = F0 + Fx (x - x0) + Fr (r - r0) by Cramer's rule.
  const double ux = x[1] - x[0], ur = r[1] - r[0], vx = x[2] - x[0], vr = r[2] - r[0];
  const double area2 = ux * vr - ur * vx;
  const double extent = std::max({ std::fabs(ux), std::fabs(ur), std::fabs(vx), std::fabs(vr) });
  const bool degenerate = !(std::fabs(area2) > 8 * kEps * extent * extent);
  if (constant || degenerate)
  {
    tri.F0 = constant ? f[0] : (f[0] + f[1] + f[2]) / 3.0;
    tri.Fx = tri.Fr = 0.0;
    return !degenerate;
  }
  const double df1 = f[1] - f[0], df2 = f[2] - f[0];
  tri.F0 = f[0];
  tri.Fx = (df1 * vr - df2 * ur) / area2;
  tri.Fr = (ux * df2 - vx * df1) / area2;
  return true;
}

bool InsideTriangle(const RevolvedTriangle& tri, double x, double r)
{
  // Inside: on the triangle's side of each canonical edge; on an edge (orientation 0)
  // only when the triangle lies to its left, so a shared edge belongs to one of its two
  // triangles, whichever holds the point (x, r), as computed from the same bits.
  for (int e = 0; e < 3; ++e)
  {
    const int i = tri.Edge[e][0], j = tri.Edge[e][1];
    const double o = Orient(tri.X[i], tri.R[i], tri.X[j], tri.R[j], x, r);
    if (tri.Left[e] ? !(o >= 0) : !(o < 0))
      return false;
  }
  return true;
}

double IntegrateRevolvedTriangle(const AxisRay& ray, const RevolvedTriangle& tri, double* length)
{
  if (length)
    *length = 0.0;
  // The trace stays at r >= Rho.
  if (ray.Rho > tri.RMax)
    return 0.0;
  if (ray.Dx == 0)
  {
    SideSegment seg;
    SideViewSegment(ray.Xc, tri, seg);
    return SideViewIntegral(ray, seg, length);
  }
  // Every inside piece in closed form:
  //    int f = L (F0 + Fx (x(tm) - x0)) + Fr (int r - L r0),  L = tb - ta,  x(tau) linear.
  double sum = 0.0, chord = 0.0;
  ForEachInsidePiece(ray, tri, [&](double ta, double tb, double xm, double len) {
    double piece = len * (tri.F0 + tri.Fx * (xm - tri.X[0]));
    if (tri.Fr != 0)
      piece += tri.Fr * (RadiusIntegral(ray, ta, tb) - len * tri.R[0]);
    sum += piece;
    chord += len;
  });
  if (length)
    *length = chord;
  return sum;
}

void SetRevolvedGradient(RevolvedGradient& grad, const RevolvedTriangle& tri, const double gx[3],
  const double gr[3], const double* h)
{
  // Cramer's rule as SetRevolvedTriangle, about vertex `base`.
  auto linear = [&](int base, const double v[3], double& c0, double& cx, double& cr) {
    const int i = (base + 1) % 3, j = (base + 2) % 3;
    const double ux = tri.X[i] - tri.X[base], ur = tri.R[i] - tri.R[base];
    const double vx = tri.X[j] - tri.X[base], vr = tri.R[j] - tri.R[base];
    const double area2 = ux * vr - ur * vx;
    const double d1 = v[i] - v[base], d2 = v[j] - v[base];
    c0 = v[base];
    cx = (d1 * vr - d2 * ur) / area2;
    cr = (ux * d2 - vx * d1) / area2;
  };
  grad.XA = tri.X[0];
  grad.RA = tri.R[0];
  linear(0, gx, grad.Gx0, grad.Gxx, grad.Gxr);
  for (int k = 0; k < 3; ++k)
  {
    double v[3] = { 0.0, 0.0, 0.0 };
    if (h)
      for (int i = 0; i < 3; ++i)
        v[i] = k == 1 && tri.R[i] == 0 ? 0.0 : h[3 * i + k]; // h_xr = 0 on the axis
    linear(0, v, grad.H[k][0], grad.H[k][1], grad.H[k][2]);
  }
  // g_r: about a vertex on the axis, where its value is 0 (a smooth field of revolution
  // is even in r); with two there g_r = g_c r / r_c, c the third vertex.
  int axis[3], onAxis = 0;
  for (int v = 0; v < 3; ++v)
    if (tri.R[v] == 0)
      axis[onAxis++] = v;
  double g[3] = { gr[0], gr[1], gr[2] };
  for (int k = 0; k < onAxis; ++k)
    g[axis[k]] = 0.0;
  const int base = onAxis > 0 ? axis[0] : 0;
  grad.XB = tri.X[base];
  grad.RB = tri.R[base];
  if (onAxis >= 2)
  {
    const int c = 3 - axis[0] - axis[1];
    grad.Gr0 = 0.0;
    grad.Grx = 0.0;
    grad.Grr = onAxis == 2 && tri.R[c] > 0 ? g[c] / tri.R[c] : 0.0;
    return;
  }
  linear(base, g, grad.Gr0, grad.Grx, grad.Grr);
}

GradientView MakeGradientView(const double right[3], const double up[3],
  const double direction[3], const double axis[3], bool laplacian)
{
  GradientView view;
  view.Laplacian = laplacian;
  const double* a = axis;
  const double* d = direction;
  const double w[3] = { d[1] * a[2] - d[2] * a[1], d[2] * a[0] - d[0] * a[2],
    d[0] * a[1] - d[1] * a[0] };
  const double k = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]); // |d x a| = K
  view.Ua = right[0] * a[0] + right[1] * a[1] + right[2] * a[2];
  view.Va = up[0] * a[0] + up[1] * a[1] + up[2] * a[2];
  if (k > 0)
  {
    view.Uc = (right[0] * w[0] + right[1] * w[1] + right[2] * w[2]) / k;
    view.Vc = (up[0] * w[0] + up[1] * w[1] + up[2] * w[2]) / k;
  }
  return view;
}

void HalfPieceMoments(const AxisRay& ray, double a, double b, double m[7])
{
  double delta;
  const double ra = TraceRadius(ray, a), rb = TraceRadius(ray, b);
  HalfMoments(ray, a, b, ra, rb, m[0], m[1], m[2], delta);
  LaplacianMoments(ray, a, b, ra, rb, m[1], m + 3);
}

void GradientPieceIntegrals(const AxisRay& ray, double ta, double tb,
  const RevolvedGradient& grad, const GradientView& view, double* out, double* radius)
{
  // The halves on either side of the closest approach, each as s = |tau| >= 0, in
  // RadiusIntegral's order (its int r: the same bits).
  double r1 = 0.0, r2 = 0.0;
  if (tb > ta)
  {
    const double ra = TraceRadius(ray, ta), rb = TraceRadius(ray, tb);
    if (ta >= 0)
      HalfPieceGradient(ray, ray.Dx, ta, tb, ra, rb, grad, view, out, &r1);
    else if (tb <= 0)
      HalfPieceGradient(ray, -ray.Dx, -tb, -ta, rb, ra, grad, view, out, &r1);
    else
    {
      const double r0 = TraceRadius(ray, 0.0);
      HalfPieceGradient(ray, -ray.Dx, 0.0, -ta, r0, ra, grad, view, out, &r1);
      HalfPieceGradient(ray, ray.Dx, 0.0, tb, r0, rb, grad, view, out, &r2);
      r1 += r2;
    }
  }
  if (radius)
    *radius = r1;
}

void SideViewQuantities(const AxisRay& ray, const SideSegment& seg, const RevolvedGradient* grad,
  const GradientView& view, double* values)
{
  if (!grad)
  {
    values[0] = SideViewIntegral(ray, seg);
    return;
  }
  const int n = view.NumberOfValues();
  for (int k = 0; k <= n; ++k)
    values[k] = 0.0;
  double ta, tb, lo;
  if (!SideViewPiece(ray, seg, ta, tb, lo))
    return;
  // Dx = 0: both halves alike (the integrands are even in tau), the chord twice the piece.
  // The field's integral is SideViewIntegral's, its int r (r(ta) = lo, r(tb) = RHi) the
  // moments' (the same bits).
  double half[2] = { 0.0, 0.0 }, radius = 0.0;
  HalfPieceGradient(ray, 0.0, ta, tb, lo, seg.RHi, *grad, view, half, &radius);
  double sum = seg.Alpha * (tb - ta);
  if (seg.Beta != 0)
    sum += seg.Beta * radius;
  values[0] = 2 * sum;
  for (int k = 0; k < n; ++k)
    values[1 + k] = 2 * half[k];
}

void IntegrateRevolvedQuantities(const AxisRay& ray, const RevolvedTriangle& tri,
  const RevolvedGradient* grad, const GradientView& view, double* values)
{
  const int n = grad ? view.NumberOfValues() : 0;
  for (int k = 0; k <= n; ++k)
    values[k] = 0.0;
  if (ray.Rho > tri.RMax)
    return;
  if (ray.Dx == 0)
  {
    SideSegment seg;
    SideViewSegment(ray.Xc, tri, seg);
    SideViewQuantities(ray, seg, grad, view, values);
    return;
  }
  // The pieces of IntegrateRevolvedTriangle (its sum in values[0], the same bits).
  // (With gradients, int r comes from their moments: RadiusIntegral's bits.)
  double sum = 0.0;
  ForEachInsidePiece(ray, tri, [&](double ta, double tb, double xm, double len) {
    double radius = 0.0;
    if (grad)
      GradientPieceIntegrals(ray, ta, tb, *grad, view, values + 1, &radius);
    double piece = len * (tri.F0 + tri.Fx * (xm - tri.X[0]));
    if (tri.Fr != 0)
      piece += tri.Fr * ((grad ? radius : RadiusIntegral(ray, ta, tb)) - len * tri.R[0]);
    sum += piece;
  });
  values[0] = sum;
}

} // namespace flowimaging
