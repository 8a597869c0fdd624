// Field-space derivatives of axisymmetric scenes (Documentation/physics.md section 11): the
// 2-D point gradients of the meridian field (Derivatives.h, MeridianGradient) and the
// closed-form integrals of the revolved gradient field's deflections and Laplacian across
// the rays (RevolvedChords.h), against quadratures along the ray in world coordinates of
// the same interpolant (its 3-D field and Jacobian evaluated point by point), near the axis
// (Rho = 1e-9 and 0), at tangency, on short pieces and for nearly axial views; on meshes,
// against the closed forms of fields whose gradients the interpolant holds exactly.
#include "AxisymmetricIntegration.h"
#include "Derivatives.h"
#include "ImagePlane.h"
#include "RevolvedChords.h"

#include "RevolvedTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

using flowimaging::AxisRay;
using flowimaging::GradientView;
using flowimaging::RevolvedGradient;
using flowimaging::RevolvedTriangle;

namespace
{
using revolved_testing::Cross;
using revolved_testing::Dot;
using revolved_testing::InsidePlain;
using revolved_testing::Meridian;
using revolved_testing::Normalize;

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
struct Gauss
{
  std::vector<double> X, W;
  explicit Gauss(int n)
  {
    for (int i = 0; i < n; ++i)
    {
      double x = std::cos(3.14159265358979323846 * (i + 0.75) / (n + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it)
      {
        double p0 = 1.0, p1 = x;
        for (int k = 2; k <= n; ++k)
        {
          const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1);
        const double dx = p1 / dp;
        x -= dx;
        if (std::fabs(dx) < 1e-17)
          break;
      }
      X.push_back(x);
      W.push_back(2.0 / ((1 - x * x) * dp * dp));
    }
  }
};
const Gauss& Gauss20()
{
  static const Gauss g(20);
  return g;
}

double GaussOn(const std::function<double(double)>& g, double a, double b)
{
  const Gauss& q = Gauss20();
  double sum = 0.0;
  for (std::size_t k = 0; k < q.X.size(); ++k)
    sum += q.W[k] * g(0.5 * (a + b) + 0.5 * (b - a) * q.X[k]);
  return 0.5 * (b - a) * sum;
}

// Composite Gauss on [a, b], graded geometrically towards `toward` (a or b: the end nearest
// the axis, where near-axis integrands vary on the scale of Rho): 80 subintervals halving
// towards it, each of 20 points, so any feature wider than 2^-80 of the interval is resolved.
double Graded(const std::function<double(double)>& g, double a, double b, bool towardA)
{
  if (!(b > a))
    return 0.0;
  double sum = 0.0, far = towardA ? b : a;
  double len = b - a;
  for (int k = 0; k < 80; ++k)
  {
    len *= 0.5;
    const double near = towardA ? a + len : b - len;
    sum += towardA ? GaussOn(g, near, far) : GaussOn(g, far, near);
    far = near;
  }
  sum += towardA ? GaussOn(g, a, far) : GaussOn(g, far, b);
  return sum;
}

// A ray in world coordinates through the axis frame.
struct WorldRay : revolved_testing::AxisFrame
{
  double P0[3], D[3], Up[3], Right[3];
};

// The linear interpolant of vertex values v on the triangle, independently of the core:
// barycentric coordinates.
struct Linear
{
  double C0, Cx, Cr; // v = C0 + Cx x + Cr r
  Linear(const double X[3], const double R[3], const double v[3])
  {
    const double det = (X[1] - X[0]) * (R[2] - R[0]) - (R[1] - R[0]) * (X[2] - X[0]);
    Cx = ((v[1] - v[0]) * (R[2] - R[0]) - (v[2] - v[0]) * (R[1] - R[0])) / det;
    Cr = ((X[1] - X[0]) * (v[2] - v[0]) - (X[2] - X[0]) * (v[1] - v[0])) / det;
    C0 = v[0] - Cx * X[0] - Cr * R[0];
  }
  double operator()(double x, double r) const { return C0 + Cx * x + Cr * r; }
};

// The revolved gradient field G(p) = g_x a + g_r e_r of the interpolated vertex gradients
// (gr taken as 0 at vertices on the axis) and the revolved Hessian of the interpolated second
// derivatives (h_xr taken as 0 on the axis),
//   M = h_xx a a^T + h_xr (a e_r^T + e_r a^T) + h_rr e_r e_r^T + (g_r / r)(I - a a^T - e_r e_r^T),
// evaluated at a world point.
struct RevolvedField
{
  WorldRay W;
  Linear Gx, Gr, Hxx, Hxr, Hrr;
  RevolvedField(const WorldRay& w, const double X[3], const double R[3], const double gx[3],
    const double gr[3], const double h[9])
    : W(w)
    , Gx(X, R, gx)
    , Gr(X, R, Zeroed(R, gr).data())
    , Hxx(X, R, Column(h, 0, R, false).data())
    , Hxr(X, R, Column(h, 1, R, true).data())
    , Hrr(X, R, Column(h, 2, R, false).data())
  {
  }
  static std::vector<double> Zeroed(const double R[3], const double gr[3])
  {
    return { R[0] == 0 ? 0.0 : gr[0], R[1] == 0 ? 0.0 : gr[1], R[2] == 0 ? 0.0 : gr[2] };
  }
  static std::vector<double> Column(const double h[9], int k, const double R[3], bool odd)
  {
    std::vector<double> v(3);
    for (int i = 0; i < 3; ++i)
      v[i] = odd && R[i] == 0 ? 0.0 : h[3 * i + k];
    return v;
  }
  void At(const double p[3], double G[3], double M[3][3]) const
  {
    double x, r, er[3];
    Meridian(W, p, x, r, er);
    const double gx = Gx(x, r), gr = Gr(x, r);
    const double hxx = Hxx(x, r), hxr = Hxr(x, r), hrr = Hrr(x, r);
    const double* a = W.Axis;
    for (int c = 0; c < 3; ++c)
    {
      G[c] = gx * a[c] + gr * er[c];
      if (M)
        for (int j = 0; j < 3; ++j)
          M[c][j] = hxx * a[c] * a[j] + hxr * (a[c] * er[j] + er[c] * a[j]) + hrr * er[c] * er[j] +
            (gr / r) * ((c == j ? 1.0 : 0.0) - a[c] * a[j] - er[c] * er[j]);
    }
  }
};

// The reference integrals along the world ray through the ring of the triangle: U.G, V.G
// and tr((I - d d^T) M), each over the inside intervals (found by sampling and bisection),
// split at the closest approach to the axis and graded towards it.
struct ReferenceResult
{
  double Values[3] = { 0.0, 0.0, 0.0 }; // U.G, V.G, Laplacian
  double Scale[3] = { 0.0, 0.0, 0.0 };  // the integrals of their absolute values
  double Length = 0.0;
};

ReferenceResult Reference(const WorldRay& w, const double X[3], const double R[3],
  const double gx[3], const double gr[3], const double h[9], int samples = 100000)
{
  const RevolvedField field(w, X, R, gx, gr, h);
  auto point = [&](double t, double p[3]) {
    for (int c = 0; c < 3; ++c)
      p[c] = w.P0[c] + t * w.D[c];
  };
  auto inside = [&](double t) {
    double p[3], x, r, er[3];
    point(t, p);
    Meridian(w, p, x, r, er);
    return InsidePlain(X, R, x, r);
  };
  // The range: within RMax of the axis and within the triangle's x range.
  const double rmax = std::max({ R[0], R[1], R[2] });
  double q[3];
  for (int c = 0; c < 3; ++c)
    q[c] = w.P0[c] - w.Origin[c];
  const double dx = Dot(w.D, w.Axis), qx = Dot(q, w.Axis);
  double dp[3], qp[3];
  for (int c = 0; c < 3; ++c)
  {
    dp[c] = w.D[c] - dx * w.Axis[c];
    qp[c] = q[c] - qx * w.Axis[c];
  }
  const double k2 = Dot(dp, dp);
  const double tstar = -Dot(qp, dp) / k2;
  const double half = std::sqrt(rmax * rmax / k2) * 1.01 + 1e-9;
  double lo = tstar - half, hi = tstar + half;
  if (dx != 0)
  {
    const double xmin = std::min({ X[0], X[1], X[2] }), xmax = std::max({ X[0], X[1], X[2] });
    const double ta = (xmin - qx) / dx, tb = (xmax - qx) / dx;
    const double pad = 0.01 * std::fabs(tb - ta) + 1e-9;
    lo = std::max(lo, std::min(ta, tb) - pad);
    hi = std::min(hi, std::max(ta, tb) + pad);
  }
  ReferenceResult out;
  if (!(hi > lo))
    return out;
  double U[3], V[3];
  for (int c = 0; c < 3; ++c)
  {
    U[c] = w.Right[c];
    V[c] = w.Up[c];
  }
  auto integrand = [&](int which, double t, bool absolute) {
    double p[3], G[3], J[3][3];
    point(t, p);
    field.At(p, G, which == 2 ? J : nullptr);
    double v;
    if (which == 0)
      v = Dot(U, G);
    else if (which == 1)
      v = Dot(V, G);
    else
    {
      // tr((I - d d^T) M) = sum_c M_cc - d^T M d.
      v = J[0][0] + J[1][1] + J[2][2];
      for (int c = 0; c < 3; ++c)
        for (int j = 0; j < 3; ++j)
          v -= w.D[c] * J[c][j] * w.D[j];
    }
    return absolute ? std::fabs(v) : v;
  };
  auto add = [&](double a, double b) {
    out.Length += b - a;
    for (int which = 0; which < 3; ++which)
      for (int absolute = 0; absolute < 2; ++absolute)
      {
        auto g = [&](double t) { return integrand(which, t, absolute != 0); };
        double v;
        if (a < tstar && tstar < b)
          v = Graded(g, a, tstar, false) + Graded(g, tstar, b, true);
        else if (b <= tstar)
          v = Graded(g, a, b, false);
        else
          v = Graded(g, a, b, true);
        (absolute ? out.Scale : out.Values)[which] += v;
      }
  };
  revolved_testing::InsidePieces(0.5 * (lo + hi), 0.5 * (hi - lo), samples, inside, add);
  return out;
}

// A view: direction d, and the image axes up (v) and right (u = d x v), as the filter's
// image plane makes them.
void MakeView(const double direction[3], const double upHint[3], WorldRay& w)
{
  for (int c = 0; c < 3; ++c)
    w.D[c] = direction[c];
  Normalize(w.D);
  const double dv = Dot(upHint, w.D);
  for (int c = 0; c < 3; ++c)
    w.Up[c] = upHint[c] - dv * w.D[c];
  Normalize(w.Up);
  Cross(w.D, w.Up, w.Right);
}

// The core's derivative integrals for one ring.
void Core(const WorldRay& w, const double X[3], const double R[3], const double gx[3],
  const double gr[3], const double h[9], bool laplacian, double out[2])
{
  RevolvedTriangle tri;
  const double zero[3] = { 0.0, 0.0, 0.0 };
  ASSERT_TRUE(flowimaging::SetRevolvedTriangle(tri, X, R, zero, false));
  RevolvedGradient grad;
  flowimaging::SetRevolvedGradient(grad, tri, gx, gr, h);
  const GradientView view = flowimaging::MakeGradientView(w.Right, w.Up, w.D, w.Axis, laplacian);
  AxisRay ray;
  ASSERT_TRUE(flowimaging::MakeAxisRay(w.P0, w.D, w.Origin, w.Axis, ray));
  double values[3];
  flowimaging::IntegrateRevolvedQuantities(ray, tri, &grad, view, values);
  out[0] = values[1];
  out[1] = laplacian ? 0.0 : values[2];
}
} // namespace

// The moments of the closed forms over half pieces against graded Gauss quadrature: long
// and short pieces, from the closest approach and away from it, near the axis and far,
// side, oblique and nearly axial views (K = 1.4e-3).
TEST(RevolvedGradients, HalfPieceMomentsAgainstQuadrature)
{
  for (const double rho : { 0.0, 1e-12, 1e-9, 1e-6, 0.3, 2.0 })
    for (const double dx : { 0.0, 0.6, 0.999, 0.999999 })
    {
      AxisRay ray;
      ray.Dx = dx;
      ray.K2 = (1 - dx) * (1 + dx);
      ray.K = std::sqrt(ray.K2);
      ray.Rho = rho;
      ray.Rho2 = rho * rho;
      for (const auto& piece : std::vector<std::pair<double, double>>{ { 0.0, 0.5 },
             { 0.0, 3.0 }, { 0.3, 0.30001 }, { 1e-3, 2.0 }, { 5.0, 5.0 + 1e-9 },
             { 1e-7, 1e-7 + 1e-15 }, { 0.2, 0.9 } })
      {
        const double a = piece.first, b = piece.second;
        double m[7];
        flowimaging::HalfPieceMoments(ray, a, b, m);
        // int s^p rho^q / r^e: (p, q, e) for each moment.
        static const int kinds[7][3] = { { 0, 0, 1 }, { 1, 0, 1 }, { 2, 0, 1 }, { 0, 2, 2 },
          { 1, 2, 2 }, { 0, 2, 3 }, { 1, 2, 3 } };
        for (int k = 0; k < 7; ++k)
        {
          if (k == 0 && rho == 0 && a == 0)
          {
            EXPECT_TRUE(std::isinf(m[0])); // int 1/(K s) from 0
            continue;
          }
          auto g = [&](double s) {
            const double r = std::sqrt(rho * rho + ray.K2 * s * s);
            return std::pow(s, kinds[k][0]) * std::pow(rho, kinds[k][1]) / std::pow(r, kinds[k][2]);
          };
          const double ref = Graded(g, a, b, true);
          EXPECT_NEAR(m[k], ref, 4e-14 * std::fabs(ref) + 1e-300)
            << "moment " << k << ", rho " << rho << " dx " << dx << " [" << a << ", " << b << "]";
        }
      }
    }
}

// The Hessian of a solid of revolution n(p) = f(x, r), the reference's form
//   f_xx a a^T + f_xr (a e_r^T + e_r a^T) + f_rr e_r e_r^T + (f_r / r)(I - a a^T - e_r e_r^T),
// against second differences of n in 3-D, for f = exp(-2 (x - 0.1)^2 - 3 r^2).
TEST(RevolvedGradients, HessianOfRevolutionMatchesDifferences)
{
  WorldRay w;
  w.Origin[1] = 0.2;
  w.Axis[0] = 0.8;
  w.Axis[1] = 0.6;
  auto f = [](double x, double r) { return std::exp(-2 * (x - 0.1) * (x - 0.1) - 3 * r * r); };
  auto n = [&](const double p[3]) {
    double x, r, er[3];
    Meridian(w, p, x, r, er);
    return f(x, r);
  };
  const double points[3][3] = { { 0.3, 0.6, 0.4 }, { -0.1, 0.4, -0.3 }, { 0.2, 0.35, 0.05 } };
  for (const auto& p : points)
  {
    double x, r, er[3];
    Meridian(w, p, x, r, er);
    const double v = f(x, r), fr = -6 * r * v;
    const double fxx = (16 * (x - 0.1) * (x - 0.1) - 4) * v, fxr = 24 * (x - 0.1) * r * v;
    const double frr = (36 * r * r - 6) * v;
    // The field of one triangle holding the point, its vertex data those of f's derivatives
    // made constant (the interpolant of constants is the constant).
    const double X[3] = { x - 1, x + 1, x }, R[3] = { r - 0.5, r - 0.5, r + 1 };
    const double gx[3] = { 0, 0, 0 }, gr[3] = { fr, fr, fr };
    const double h[9] = { fxx, fxr, frr, fxx, fxr, frr, fxx, fxr, frr };
    const RevolvedField field(w, X, R, gx, gr, h);
    double G[3], M[3][3];
    field.At(p, G, M);
    const double step = 1e-4;
    for (int c = 0; c < 3; ++c)
      for (int j = 0; j < 3; ++j)
      {
        double pp[3], pm[3], mp[3], mm[3];
        for (int k = 0; k < 3; ++k)
        {
          const double ec = k == c ? step : 0.0, ej = k == j ? step : 0.0;
          pp[k] = p[k] + ec + ej;
          pm[k] = p[k] + ec - ej;
          mp[k] = p[k] - ec + ej;
          mm[k] = p[k] - ec - ej;
        }
        const double fd = (n(pp) - n(pm) - n(mp) + n(mm)) / (4 * step * step);
        EXPECT_NEAR(M[c][j], fd, 2e-6) << "component " << c << j;
      }
  }
}

// One ring, random triangles (on the axis by a vertex or an edge, or off it), random vertex
// gradients, rays from the side, oblique, steep and nearly axial, at distances from the axis
// down to 1e-9 and 0: the closed forms against the quadrature of the same revolved field
// along the ray in world coordinates.
TEST(RevolvedGradients, PieceIntegralsAgainstQuadrature)
{
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  WorldRay w;
  double e1[3], e2[3];
  revolved_testing::TiltedAxis(w, e1, e2);
  int tested = 0, nearAxis = 0, axial = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 240; ++trial)
  {
    // Every sixth triangle has an edge on the axis, every sixth (other) a vertex on it.
    const int onAxis = trial % 6 == 0 ? 2 : (trial % 6 == 3 ? 1 : 0);
    const double X[3] = { u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5 };
    const double R[3] = { onAxis >= 1 ? 0.0 : u(rng), onAxis == 2 ? 0.0 : 0.05 + u(rng),
      0.05 + u(rng) };
    const double area = (X[1] - X[0]) * (R[2] - R[0]) - (R[1] - R[0]) * (X[2] - X[0]);
    if (std::fabs(area) < 0.05)
      continue;
    const double gx[3] = { u(rng) - 0.3, 2 * u(rng) - 1, u(rng) };
    const double gr[3] = { onAxis >= 1 ? 0.0 : u(rng) - 0.5, onAxis == 2 ? 0.0 : 2 * u(rng) - 1,
      u(rng) - 0.2 };
    double h[9];
    for (double& v : h)
      v = 2 * u(rng) - 1;
    // View: side, oblique (0.7 rad off across), steep (1.45) or nearly axial (1e-3 rad
    // from the axis).
    const int kind = trial % 4;
    const double angle = kind == 0 ? 0.0 : (kind == 1 ? 0.7 : (kind == 2 ? 1.45 : 1.5697963));
    const double phi = 6.283185307179586 * u(rng);
    double d[3];
    for (int c = 0; c < 3; ++c)
      d[c] = std::cos(angle) * (std::cos(phi) * e1[c] + std::sin(phi) * e2[c]) +
        std::sin(angle) * w.Axis[c];
    const double upHint[3] = { 0.3, 1.0, -0.2 };
    MakeView(d, upHint, w);
    // A ray at distance rho from the axis: 1e-9 every fifth time, 0 every seventh.
    const double rho = trial % 7 == 0 ? 0.0 : (trial % 5 == 0 ? 1e-9 * (0.5 + u(rng)) : 1.1 * u(rng));
    const double along = u(rng) - 0.5;
    double across[3];
    Cross(w.D, w.Axis, across);
    Normalize(across);
    const double side = u(rng) < 0.5 ? -1.0 : 1.0;
    for (int c = 0; c < 3; ++c)
      w.P0[c] = w.Origin[c] + along * w.Axis[c] + side * rho * across[c] + 3.0 * w.D[c];
    const ReferenceResult ref = Reference(w, X, R, gx, gr, h);
    double defl[2], lap[2];
    Core(w, X, R, gx, gr, h, false, defl);
    Core(w, X, R, gx, gr, h, true, lap);
    const double got[3] = { defl[0], defl[1], lap[0] };
    for (int k = 0; k < 3; ++k)
    {
      const double err = std::fabs(got[k] - ref.Values[k]) / (1e-300 + ref.Scale[k]);
      if (ref.Scale[k] > 1e-6)
        worst = std::max(worst, err);
      // (Measured: up to 8e-12 of the scale where it exceeds 1e-6; 3e-11 of scales of 1e-9,
      // 1e-19 absolute: nearly axial views through an axis vertex, whose chords are
      // themselves found to a few 1e-12.)
      EXPECT_NEAR(got[k], ref.Values[k], 3e-11 * ref.Scale[k] + 1e-14)
        << "trial " << trial << " quantity " << k << " rho " << rho << " view " << kind
        << " axis vertices " << onAxis;
    }
    if (ref.Length > 0)
    {
      ++tested;
      nearAxis += rho < 1e-8 ? 1 : 0;
      axial += kind == 3 ? 1 : 0;
    }
  }
  EXPECT_GT(tested, 60);
  EXPECT_GT(nearAxis, 10);
  EXPECT_GT(axial, 10);
  std::printf("revolved gradients: %d rays (%d near the axis, %d nearly axial), largest error "
              "%.3g of the integral of |integrand| (where above 1e-6)\n", tested, nearAxis, axial,
    worst);
}

// Short pieces and tangent rays: on a piece [t, t + h] with h down to 1e-10 t, the closed
// forms equal h times the integrand at the midpoint to rounding of the integrand (nothing
// cancels); a ray grazing a cylindrical edge at Rho = R (1 - delta) against the quadrature.
TEST(RevolvedGradients, ShortPiecesAndTangentRays)
{
  RevolvedGradient g;
  g.Gx0 = 0.4;
  g.Gxx = -1.3;
  g.Gxr = 0.8;
  g.XA = 0.1;
  g.RA = 0.2;
  g.Gr0 = 0.3;
  g.Grx = 0.9;
  g.Grr = -0.6;
  g.XB = -0.2;
  g.RB = 0.5;
  const double hs[3][3] = { { 0.7, -0.4, 1.2 }, { -0.3, 0.5, 0.9 }, { 1.1, 0.2, -0.8 } };
  for (int k = 0; k < 3; ++k)
    for (int m = 0; m < 3; ++m)
      g.H[k][m] = hs[k][m];
  for (const double rho : { 1e-9, 0.05, 0.7 })
    for (const double dx : { 0.0, 0.5, 0.99 })
      for (const double t : { 1e-6, 0.02, 0.6 })
        for (const double h : { 1e-4, 1e-7, 1e-10 })
        {
          AxisRay ray;
          ray.Xc = 0.15;
          ray.Dx = dx;
          ray.K2 = (1 - dx) * (1 + dx);
          ray.K = std::sqrt(ray.K2);
          ray.Rho = rho;
          ray.Rho2 = rho * rho;
          ray.Sigma = -rho;
          GradientView view;
          view.Ua = 0.3;
          view.Va = -0.5;
          view.Uc = 0.7;
          view.Vc = 0.2;
          // The integrands at tau, directly from the revolved field along the ray.
          auto integrand = [&](double tau, int which) {
            const double x = ray.Xc + ray.Dx * tau, r = std::sqrt(rho * rho + ray.K2 * tau * tau);
            const double gx = g.Gx0 + g.Gxx * (x - g.XA) + g.Gxr * (r - g.RA);
            const double gr = g.Gr0 + g.Grx * (x - g.XB) + g.Grr * (r - g.RB);
            const double de = ray.K2 * tau / r; // d . e_r
            if (which < 2)
            {
              const double wa = which == 0 ? view.Ua : view.Va, wc = which == 0 ? view.Uc : view.Vc;
              return wa * gx + gr * (ray.Sigma * wc - ray.Dx * wa * tau) / r;
            }
            // tr((I - d d^T) M): a^T W a = K2, a^T W e_r = -Dx d.e_r, e_r^T W e_r =
            // 1 - (d.e_r)^2, tr(W (I - a a^T - e_r e_r^T)) = Dx^2 + (d.e_r)^2.
            double hv[3];
            for (int k = 0; k < 3; ++k)
              hv[k] = g.H[k][0] + g.H[k][1] * (x - g.XA) + g.H[k][2] * (r - g.RA);
            return hv[0] * ray.K2 - 2 * hv[1] * ray.Dx * de + hv[2] * (1 - de * de) +
              gr / r * (ray.Dx * ray.Dx + de * de);
          };
          for (int which = 0; which < 3; ++which)
          {
            view.Laplacian = which == 2;
            double out[2] = { 0.0, 0.0 };
            const double a = t, b = t + h * t;
            flowimaging::GradientPieceIntegrals(ray, a, b, g, view, out);
            auto f = [&](double tau) { return integrand(tau, which); };
            const double ref = GaussOn(f, a, b);
            const double got = out[which == 1 ? 1 : 0];
            // Rounding: a few eps of the terms' magnitudes (about the integrand's scale,
            // |g| (1 + 1/r) h), relative to the piece.
            const double scale = (b - a) * (6.0 + 3.0 / std::sqrt(rho * rho + ray.K2 * a * a));
            EXPECT_NEAR(got, ref, 1e-13 * scale)
              << "quantity " << which << " rho " << rho << " dx " << dx << " t " << t << " h " << h;
          }
        }
  // Tangent rays: the ring of the rectangle [0, 1] x [0.3, 0.75] (two triangles) grazed at
  // Rho = R (1 - delta) by an oblique ray: against the world quadrature.
  const double Rt = 0.75;
  const double X1[3] = { 0.0, 1.0, 1.0 }, R1[3] = { 0.3, 0.3, Rt };
  const double X2[3] = { 0.0, 1.0, 0.0 }, R2[3] = { 0.3, Rt, Rt };
  const double gx1[3] = { 0.5, -0.2, 0.9 }, gr1[3] = { 0.3, 1.1, -0.7 };
  const double gx2[3] = { 0.5, 0.9, 0.1 }, gr2[3] = { 0.3, -0.7, 0.4 };
  const double h1[9] = { 0.2, -0.5, 0.8, 1.0, 0.3, -0.2, -0.6, 0.4, 0.1 };
  const double h2[9] = { 0.2, -0.5, 0.8, -0.6, 0.4, 0.1, 0.7, -0.9, 0.5 };
  for (const double delta : { 1e-4, 1e-7, 1e-10 })
  {
    WorldRay w;
    double d[3] = { 0.1, 0.0, -1.0 };
    const double upHint[3] = { 0.0, 1.0, 0.0 };
    MakeView(d, upHint, w);
    const double rho = Rt * (1 - delta);
    for (int c = 0; c < 3; ++c)
      w.P0[c] = (c == 0 ? 0.45 : 0.0) + (c == 1 ? rho : 0.0) - 2.0 * w.D[c];
    double got[3] = { 0, 0, 0 }, ref[3] = { 0, 0, 0 }, scale[3] = { 0, 0, 0 };
    for (int t = 0; t < 2; ++t)
    {
      const double* X = t == 0 ? X1 : X2;
      const double* R = t == 0 ? R1 : R2;
      const double* gx = t == 0 ? gx1 : gx2;
      const double* gr = t == 0 ? gr1 : gr2;
      const double* h = t == 0 ? h1 : h2;
      const ReferenceResult r = Reference(w, X, R, gx, gr, h, 400000);
      double defl[2], lap[2];
      Core(w, X, R, gx, gr, h, false, defl);
      Core(w, X, R, gx, gr, h, true, lap);
      const double c[3] = { defl[0], defl[1], lap[0] };
      for (int k = 0; k < 3; ++k)
      {
        got[k] += c[k];
        ref[k] += r.Values[k];
        scale[k] += r.Scale[k];
      }
    }
    // The chord is 2 R sqrt(2 delta) / K; its ends are found to about 4e-8 of it (as the
    // chords of the tangent rays of TestRevolvedChords), and the ray's distance from the axis
    // carries the rounding of its world coordinates, which changes the chord by eps / delta
    // of it, the geometry's own conditioning; the integrands are below 5.
    const double chord = 2 * Rt * std::sqrt(2 * delta);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(got[k], ref[k], 1e-10 * scale[k] + 5 * chord * (4e-8 + 8 * 2.2e-16 / delta) + 1e-14)
        << "tangent, delta " << delta << " quantity " << k;
  }
}

// On a mesh: fields whose gradients and second derivatives the linear interpolants hold
// exactly give closed forms for every ray. f = x^2 + r^2 = |p - o|^2 has G = 2 (p - o): int U.G =
// 2 int U.(p - o) over the chord and the Laplacian across the rays 4 per unit length;
// f = x^2 (G = 2 x a): 2 K^2 per unit length; f = r^2 (G = 2 p_perp): 2 (2 - K^2). The
// chords are those of the cylinder [x0, x1] x [0, R]; rays through the axis, near it, through
// lattice vertices, oblique and nearly axial.
TEST(RevolvedGradients, QuadraticFieldsOnAMesh)
{
  const int nx = 9, nr = 7;
  const double x0 = -0.5, x1 = 0.5, R = 0.6;
  std::vector<double> px, pr;
  for (int j = 0; j < nr; ++j)
    for (int i = 0; i < nx; ++i)
    {
      px.push_back(x0 + (x1 - x0) * i / (nx - 1));
      pr.push_back(R * j / (nr - 1));
    }
  struct Field
  {
    double Cx, Cr; // f = Cx x^2 + Cr r^2: g = (2 Cx x, 2 Cr r)
  };
  for (const Field fld : { Field{ 1.0, 1.0 }, Field{ 1.0, 0.0 }, Field{ 0.0, 1.0 } })
  {
    std::vector<RevolvedTriangle> tris;
    std::vector<RevolvedGradient> grads;
    for (int j = 0; j + 1 < nr; ++j)
      for (int i = 0; i + 1 < nx; ++i)
      {
        const int a = i + nx * j, b = a + 1, c = a + 1 + nx, e = a + nx;
        const int t[2][3] = { { a, b, c }, { a, c, e } };
        for (const auto& k : t)
        {
          const double X[3] = { px[k[0]], px[k[1]], px[k[2]] };
          const double Rr[3] = { pr[k[0]], pr[k[1]], pr[k[2]] };
          const double zero[3] = { 0.0, 0.0, 0.0 };
          const double gx[3] = { 2 * fld.Cx * X[0], 2 * fld.Cx * X[1], 2 * fld.Cx * X[2] };
          const double gr[3] = { 2 * fld.Cr * Rr[0], 2 * fld.Cr * Rr[1], 2 * fld.Cr * Rr[2] };
          RevolvedTriangle tri;
          ASSERT_TRUE(flowimaging::SetRevolvedTriangle(tri, X, Rr, zero, false));
          const double h[9] = { 2 * fld.Cx, 0.0, 2 * fld.Cr, 2 * fld.Cx, 0.0, 2 * fld.Cr,
            2 * fld.Cx, 0.0, 2 * fld.Cr };
          RevolvedGradient g;
          flowimaging::SetRevolvedGradient(g, tri, gx, gr, h);
          tris.push_back(tri);
          grads.push_back(g);
        }
      }
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double worst = 0.0;
    int count = 0;
    for (int k = 0; k < 300; ++k)
    {
      WorldRay w;
      double d[3];
      if (k % 5 == 4)
      {
        // Nearly axial: 1e-3 rad from the axis.
        const double phi = 0.9 * k;
        d[0] = std::cos(1e-3);
        d[1] = std::sin(1e-3) * std::cos(phi);
        d[2] = std::sin(1e-3) * std::sin(phi);
      }
      else
      {
        d[0] = k % 5 == 0 ? 0.0 : u(rng);
        d[1] = u(rng);
        d[2] = u(rng);
      }
      const double upHint[3] = { 0.2, 0.5, 1.0 };
      MakeView(d, upHint, w);
      // Through a lattice vertex turned about the axis, through the axis, or near it.
      const int i = k % nx, j = (k / nx) % nr;
      const double phi = 0.37 * k;
      double p0[3] = { px[i + nx * j], pr[i + nx * j] * std::cos(phi), pr[i + nx * j] * std::sin(phi) };
      if (k % 3 == 1)
      {
        double across[3];
        Cross(w.D, w.Axis, across);
        Normalize(across);
        const double rho = k % 2 == 0 ? 0.0 : 1e-9;
        p0[0] = 0.1 * u(rng);
        for (int c = 0; c < 3; ++c)
          p0[c] = (c == 0 ? p0[0] : 0.0) + rho * across[c];
      }
      AxisRay ray;
      ASSERT_TRUE(flowimaging::MakeAxisRay(p0, w.D, w.Origin, w.Axis, ray));
      double defl[2] = { 0.0, 0.0 }, lap = 0.0;
      for (std::size_t t = 0; t < tris.size(); ++t)
      {
        double v[3];
        const GradientView vd = flowimaging::MakeGradientView(w.Right, w.Up, w.D, w.Axis, false);
        flowimaging::IntegrateRevolvedQuantities(ray, tris[t], &grads[t], vd, v);
        defl[0] += v[1];
        defl[1] += v[2];
        const GradientView vl = flowimaging::MakeGradientView(w.Right, w.Up, w.D, w.Axis, true);
        flowimaging::IntegrateRevolvedQuantities(ray, tris[t], &grads[t], vl, v);
        lap += v[1];
      }
      // The chord of the cylinder in t along p0 + t d: r(t) <= R and x(t) in the range
      // ((x0, x1] for side views, the tie rule).
      const double k2 = ray.K2;
      const double qd = p0[1] * w.D[1] + p0[2] * w.D[2];
      const double qq = p0[1] * p0[1] + p0[2] * p0[2];
      const double disc = qd * qd - k2 * (qq - R * R);
      double lo = 0.0, hi = 0.0;
      if (disc > 0)
      {
        lo = (-qd - std::sqrt(disc)) / k2;
        hi = (-qd + std::sqrt(disc)) / k2;
        if (w.D[0] != 0)
        {
          const double ta = (x0 - p0[0]) / w.D[0], tb = (x1 - p0[0]) / w.D[0];
          lo = std::max(lo, std::min(ta, tb));
          hi = std::min(hi, std::max(ta, tb));
        }
        else if (!(p0[0] > x0 && p0[0] <= x1))
          hi = lo;
      }
      const double len = std::max(0.0, hi - lo);
      // int W . G dt = 2 sum_c C_c W_c int p_c dt, C = (Cx, Cr, Cr) (o = 0, a = x).
      auto deflection = [&](const double W[3]) {
        if (!(len > 0))
          return 0.0;
        const double C[3] = { fld.Cx, fld.Cr, fld.Cr };
        double sum = 0.0;
        for (int c = 0; c < 3; ++c)
          sum += C[c] * W[c] * (len * p0[c] + 0.5 * (hi - lo) * (hi + lo) * w.D[c]);
        return 2 * sum;
      };
      double expected[3];
      expected[0] = deflection(w.Right);
      expected[1] = deflection(w.Up);
      expected[2] = len * (2 * fld.Cx * k2 + 2 * fld.Cr * (2 - k2));
      const double got[3] = { defl[0], defl[1], lap };
      for (int q = 0; q < 3; ++q)
      {
        const double err = std::fabs(got[q] - expected[q]);
        worst = std::max(worst, err);
        EXPECT_NEAR(got[q], expected[q], 1e-11 * (1 + len / ray.K))
          << "field " << fld.Cx << " " << fld.Cr << " ray " << k << " quantity " << q
          << " rho " << ray.Rho << " K " << ray.K;
      }
      count += len > 0 ? 1 : 0;
    }
    EXPECT_GT(count, 150);
    std::printf("quadratic field %g x^2 + %g r^2 on a mesh: %d rays, largest error %.3g\n",
      fld.Cx, fld.Cr, count, worst);
  }
}

// Point gradients of the meridian field: exact for linear fields off the axis; on the
// axis d/dr = 0 and d/dx exact for a + b x + c r^2 + e r^4 (even in r) on a stencil symmetric
// in x; second order on a lattice for a Gaussian at interior and axis points; a degenerate
// neighbourhood gives false and zero.
TEST(RevolvedGradients, MeridianGradient)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial)
  {
    const double x = u(rng), r = 0.5 + 0.4 * u(rng), f0 = u(rng), gx = u(rng), gr = u(rng);
    std::vector<double> nb;
    for (int k = 0; k < 3 + trial % 5; ++k)
    {
      const double qx = x + 0.1 * u(rng), qr = r + 0.1 * u(rng);
      nb.insert(nb.end(), { qx, qr, f0 + gx * (qx - x) + gr * (qr - r) });
    }
    double g[2];
    ASSERT_TRUE(flowimaging::MeridianGradient(x, r, f0, nb.data(), nb.size() / 3, g));
    EXPECT_NEAR(g[0], gx, 1e-12);
    EXPECT_NEAR(g[1], gr, 1e-12);
  }
  {
    const double h = 0.1;
    auto f = [](double x, double r) { return 1.0 + 0.7 * x + 2.0 * r * r - 3.0 * r * r * r * r; };
    std::vector<double> nb;
    for (const double dx : { -h, 0.0, h })
      for (const double dr : { 0.0, h })
        if (dx != 0 || dr != 0)
          nb.insert(nb.end(), { 0.3 + dx, dr, f(0.3 + dx, dr) });
    double g[2];
    ASSERT_TRUE(flowimaging::MeridianGradient(0.3, 0.0, f(0.3, 0.0), nb.data(), nb.size() / 3, g));
    EXPECT_NEAR(g[0], 0.7, 1e-13);
    EXPECT_EQ(g[1], 0.0);
  }
  // Second order: the Gaussian exp(-((x - 0.1)^2 + r^2) / 0.09) on lattices of spacing h,
  // the 8 neighbours of the quads around (0.2, 0.2) and (0.2, 0): errors x1/4 per halving.
  auto gauss = [](double x, double r) { return std::exp(-((x - 0.1) * (x - 0.1) + r * r) / 0.09); };
  double previous[2] = { 0.0, 0.0 };
  for (const double h : { 0.04, 0.02, 0.01 })
    for (int at = 0; at < 2; ++at)
    {
      const double x = 0.2, r = at == 0 ? 0.2 : 0.0;
      std::vector<double> nb;
      for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j)
          if ((i != 0 || j != 0) && r + j * h >= 0)
            nb.insert(nb.end(), { x + i * h, r + j * h, gauss(x + i * h, r + j * h) });
      double g[2];
      ASSERT_TRUE(flowimaging::MeridianGradient(x, r, gauss(x, r), nb.data(), nb.size() / 3, g));
      const double ex = -2 * (x - 0.1) / 0.09 * gauss(x, r), er = -2 * r / 0.09 * gauss(x, r);
      const double err = std::hypot(g[0] - ex, g[1] - er);
      if (previous[at] > 0)
      {
        const double ratio = previous[at] / err;
        EXPECT_GT(ratio, 3.5) << (at == 0 ? "interior" : "axis") << " point, h " << h;
        EXPECT_LT(ratio, 4.5) << (at == 0 ? "interior" : "axis") << " point, h " << h;
      }
      if (at == 1)
        EXPECT_EQ(g[1], 0.0);
      previous[at] = err;
    }
  // Degenerate: neighbours on one line through the point (off the axis), none across it
  // on the axis.
  const double line[6] = { 0.1, 0.6, 1.0, 0.2, 0.7, 2.0 };
  double g[2] = { 9.0, 9.0 };
  EXPECT_FALSE(flowimaging::MeridianGradient(0.0, 0.5, 0.0, line, 2, g));
  EXPECT_EQ(g[0], 0.0);
  EXPECT_EQ(g[1], 0.0);
  const double above[3] = { 0.0, 0.3, 1.0 };
  EXPECT_FALSE(flowimaging::MeridianGradient(0.0, 0.0, 0.0, above, 1, g));
}

// The whole-image driver with gradients: the field's quantity is the image without them
// (bit for bit), every quantity the per-ray sum of IntegrateRevolvedQuantities over the
// triangles in order (bitwise: footprints hold every ray, zero-field triangles with
// gradients included), whatever the split of the bands between threads. With column
// profiles (PrepareColumns, the side view) the field's quantity is the profiles' (the
// image without gradients, bit for bit, and the per-ray sums to rounding); so are the
// derivatives (the per-ray sums to rounding).
TEST(AxisymmetricIntegration, GradientsBandsAndSplitsAgree)
{
  std::vector<RevolvedTriangle> tris;
  std::vector<RevolvedGradient> grads;
  revolved_testing::ForEachLatticeTriangle([&](int i, const double* X, const double* R) {
    double f[3], gx[3], gr[3];
    for (int v = 0; v < 3; ++v)
    {
      // Zero field on the first column of cells (their gradients are not).
      f[v] = i == 0 ? 0.0 : 1.0 + X[v] - 0.5 * R[v] * R[v];
      gx[v] = 1.0 + 0.3 * X[v];
      gr[v] = -R[v] + 0.2 * X[v];
    }
    RevolvedTriangle tri;
    ASSERT_TRUE(flowimaging::SetRevolvedTriangle(tri, X, R, f, false));
    double h[9];
    for (int v = 0; v < 3; ++v)
    {
      h[3 * v] = 0.3;
      h[3 * v + 1] = 0.1 * X[v];
      h[3 * v + 2] = -1.0 + R[v];
    }
    RevolvedGradient g;
    flowimaging::SetRevolvedGradient(g, tri, gx, gr, h);
    tris.push_back(tri);
    grads.push_back(g);
  });
  const double views[5][3] = { { 0.0, 0.0, -1.0 }, { 0.0, 0.6, -0.8 }, { 0.2, 0.1, -1.0 },
    { 1.5, -0.4, -1.0 }, { 6.0, 0.3, -1.0 } };
  for (const bool columns : { false, true })
  for (const bool laplacian : { false, true })
    for (const auto& d : views)
    {
      flowimaging::ImagePlane plane;
      std::string error;
      const double up[3] = { 0.0, 1.0, 0.0 }, c[3] = { 0.05, 0.0, 0.0 };
      ASSERT_TRUE(plane.SetView(d, up, c, &error));
      const int nxs = 41, nys = 37;
      ASSERT_TRUE(plane.SetImage(1.5, 1.3, nxs, nys, &error));
      const double origin[3] = { 0.0, 0.0, 0.0 }, axis[3] = { 1.0, 0.0, 0.0 };
      flowimaging::AxisymmetricIntegrator plain(plane, origin, axis, tris);
      plain.ComputeFootprints(0, std::int64_t(tris.size()));
      flowimaging::AxisymmetricIntegrator integrator(plane, origin, axis, tris);
      integrator.SetGradients(&grads, laplacian);
      const int nq = integrator.GetNumberOfQuantities();
      ASSERT_EQ(nq, laplacian ? 2 : 3);
      integrator.ComputeFootprints(0, 10);
      integrator.ComputeFootprints(10, std::int64_t(tris.size()));
      EXPECT_EQ(integrator.GetTrianglesUsed(), std::int64_t(tris.size()));
      EXPECT_LT(plain.GetTrianglesUsed(), std::int64_t(tris.size()));
      if (columns)
      {
        plain.PrepareColumns();
        integrator.PrepareColumns();
        EXPECT_EQ(integrator.IntegratesColumns(), d[0] == 0.0); // across the x axis
      }
      const bool profiles = integrator.IntegratesColumns();
      const int bands = integrator.GetNumberOfBands();
      const int plainBands = plain.GetNumberOfBands();
      const std::size_t rays = std::size_t(nxs) * nys;
      std::vector<double> alone(rays, 0.0), whole(rays * nq, 0.0), split(whole.size(), 0.0);
      plain.IntegrateBands(0, plainBands, alone.data());
      integrator.IntegrateBands(0, bands, whole.data());
      for (int b = bands - 1; b >= 0; --b)
        integrator.IntegrateBands(b, b + 1, split.data());
      const GradientView view = flowimaging::MakeGradientView(
        plane.Right(), plane.Up(), plane.Direction(), axis, laplacian);
      int mismatches = 0;
      double total = 0.0, worst = 0.0, top = 0.0, worstD = 0.0, topD = 0.0;
      const bool profileDeflections = profiles;
      for (int j = 0; j < nys; ++j)
        for (int i = 0; i < nxs; ++i)
        {
          AxisRay ray;
          ASSERT_TRUE(integrator.PixelRay(i, j, ray));
          double direct[3] = { 0.0, 0.0, 0.0 };
          for (std::size_t t = 0; t < tris.size(); ++t)
          {
            double v[3];
            flowimaging::IntegrateRevolvedQuantities(ray, tris[t], &grads[t], view, v);
            for (int q = 0; q < nq; ++q)
              direct[q] += v[q];
          }
          const std::size_t p = std::size_t(j) * nxs + i;
          mismatches += whole[p * nq] != alone[p] || split[p * nq] != alone[p] ? 1 : 0;
          for (int q = profiles ? 1 : 0; q < nq; ++q)
          {
            if (profileDeflections)
            {
              mismatches += whole[p * nq + q] != split[p * nq + q] ? 1 : 0;
              worstD = std::max(worstD, std::fabs(whole[p * nq + q] - direct[q]));
              topD = std::max(topD, std::fabs(direct[q]));
              continue;
            }
            mismatches += whole[p * nq + q] != direct[q] || split[p * nq + q] != direct[q] ? 1 : 0;
          }
          worst = std::max(worst, std::fabs(whole[p * nq] - direct[0]));
          top = std::max(top, std::fabs(direct[0]));
          total += std::fabs(direct[1]);
        }
      EXPECT_EQ(mismatches, 0) << "view " << d[0] << " " << d[1] << " " << d[2] << " laplacian "
                               << laplacian << " columns " << columns;
      EXPECT_LE(worst, (profiles ? 1e-14 : 0.0) * top);
      EXPECT_LE(worstD, 1e-13 * topD) << "derivatives of the column profiles";
      if (profiles)
        std::printf("column profiles%s: field %.2g of %.3g, derivatives %.2g of %.3g\n",
          laplacian ? " (Laplacian)" : " (deflections)", worst, top, worstD, topD);
      EXPECT_GT(total, 0.0);
    }
}
