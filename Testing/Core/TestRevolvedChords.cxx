// RevolvedChords and AxisymmetricIntegration: chords through the solids of revolution of
// meridian triangles (Documentation/physics.md section 11) against an independent
// quadrature along the ray in world coordinates, near the axis, at tangency, for short
// chords, and watertightness over meshes (a constant field integrates to the exact chord of
// the revolved outline, rays through shared vertices and along shared edges included).
#include "AxisymmetricIntegration.h"
#include "ImagePlane.h"
#include "RevolvedChords.h"

#include "RevolvedTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

using flowimaging::AxisRay;
using flowimaging::RevolvedTriangle;

namespace
{
using World = revolved_testing::AxisFrame;
using revolved_testing::InsidePlain;
using revolved_testing::Meridian;
using revolved_testing::Normalize;

// Adaptive Simpson on [a, b].
double Simpson(const std::function<double(double)>& g, double a, double b, double fa, double fm,
  double fb, double whole, double tol, int depth)
{
  const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  const double flm = g(lm), frm = g(rm);
  const double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
  if (depth <= 0 || std::fabs(left + right - whole) <= 15 * tol)
    return left + right + (left + right - whole) / 15;
  return Simpson(g, a, m, fa, flm, fm, left, tol / 2, depth - 1) +
    Simpson(g, m, b, fm, frm, fb, right, tol / 2, depth - 1);
}

double Adaptive(const std::function<double(double)>& g, double a, double b, double tol)
{
  const double fa = g(a), fb = g(b), fm = g(0.5 * (a + b));
  return Simpson(g, a, b, fa, fm, fb, (b - a) / 6 * (fa + 4 * fm + fb), tol, 40);
}

// The reference: the ray p0 + t d sampled in world coordinates over a range that holds the
// ring, the inside/outside changes located by sampling and bisection, and the field
// integrated over every inside interval by adaptive Simpson (split at the closest
// approach to the axis, where r(t) has its kink on rays through the axis).
double Reference(const World& w, const double p0[3], const double d[3], const double X[3],
  const double R[3], const double f[3], double* length = nullptr, int samples = 200000)
{
  auto at = [&](double t, double& x, double& r) {
    const double p[3] = { p0[0] + t * d[0], p0[1] + t * d[1], p0[2] + t * d[2] };
    Meridian(w, p, x, r);
  };
  auto inside = [&](double t) {
    double x, r;
    at(t, x, r);
    return InsidePlain(X, R, x, r);
  };
  // Linear field from the vertex values (independent solve).
  const double det = (X[1] - X[0]) * (R[2] - R[0]) - (R[1] - R[0]) * (X[2] - X[0]);
  const double bx = ((f[1] - f[0]) * (R[2] - R[0]) - (f[2] - f[0]) * (R[1] - R[0])) / det;
  const double br = ((X[1] - X[0]) * (f[2] - f[0]) - (X[2] - X[0]) * (f[1] - f[0])) / det;
  auto field = [&](double t) {
    double x, r;
    at(t, x, r);
    return f[0] + bx * (x - X[0]) + br * (r - R[0]);
  };
  // The range: the ray within RMax of the axis (t* the closest approach).
  const double rmax = std::max({ R[0], R[1], R[2] });
  double q[3];
  for (int c = 0; c < 3; ++c)
    q[c] = p0[c] - w.Origin[c];
  const double dx = d[0] * w.Axis[0] + d[1] * w.Axis[1] + d[2] * w.Axis[2];
  double dp[3], qp[3];
  const double qx = q[0] * w.Axis[0] + q[1] * w.Axis[1] + q[2] * w.Axis[2];
  for (int c = 0; c < 3; ++c)
  {
    dp[c] = d[c] - dx * w.Axis[c];
    qp[c] = q[c] - qx * w.Axis[c];
  }
  const double k2 = dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2];
  const double tstar = -(qp[0] * dp[0] + qp[1] * dp[1] + qp[2] * dp[2]) / k2;
  const double half = std::sqrt(rmax * rmax / k2) * 1.01 + 1e-9;
  double sum = 0.0, len = 0.0;
  auto add = [&](double a, double b) {
    len += b - a;
    if (a < tstar && tstar < b)
      sum += Adaptive(field, a, tstar, 1e-16) + Adaptive(field, tstar, b, 1e-16);
    else
      sum += Adaptive(field, a, b, 1e-16);
  };
  revolved_testing::InsidePieces(tstar, half, samples, inside, add);
  if (length)
    *length = len;
  return sum;
}

double Core(const World& w, const double p0[3], const double d[3], const double X[3],
  const double R[3], const double f[3], double* length = nullptr)
{
  RevolvedTriangle tri;
  flowimaging::SetRevolvedTriangle(tri, X, R, f, false);
  AxisRay ray;
  EXPECT_TRUE(flowimaging::MakeAxisRay(p0, d, w.Origin, w.Axis, ray));
  return flowimaging::IntegrateRevolvedTriangle(ray, tri, length);
}
} // namespace

// The closed form of int r dtau against quadrature: long and short pieces, either side
// of the closest approach, near the axis and far from it, near-axial and side views.
TEST(RevolvedChords, RadiusIntegralAgainstQuadrature)
{
  for (const double rho : { 0.0, 1e-12, 1e-6, 0.3, 2.0 })
    for (const double dx : { 0.0, 0.6, 0.999 })
    {
      AxisRay ray;
      ray.Dx = dx;
      ray.K2 = 1 - dx * dx;
      ray.K = std::sqrt(ray.K2);
      ray.Rho = rho;
      ray.Rho2 = rho * rho;
      for (const auto& piece : std::vector<std::pair<double, double>>{ { -1.0, 2.0 },
             { 0.0, 0.5 }, { 0.3, 0.30001 }, { -2.0, -1.9 }, { 5.0, 5.0 + 1e-9 } })
      {
        const double a = piece.first, b = piece.second;
        auto g = [&](double t) { return std::sqrt(rho * rho + ray.K2 * t * t); };
        double ref = 0.0;
        if (a < 0 && b > 0)
          ref = Adaptive(g, a, 0.0, 1e-18) + Adaptive(g, 0.0, b, 1e-18);
        else
          ref = Adaptive(g, a, b, 1e-18);
        const double got = flowimaging::RadiusIntegral(ray, a, b);
        EXPECT_NEAR(got, ref, 1e-13 * std::fabs(ref) + 1e-300)
          << "rho " << rho << " dx " << dx << " [" << a << ", " << b << "]";
      }
    }
}

// One ring, random triangles and rays (side, oblique, near the axis), against the
// quadrature of the same interpolant along the ray in world coordinates.
TEST(RevolvedChords, TriangleAgainstQuadrature)
{
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  World w;
  double e1[3], e2[3]; // two unit vectors across the axis
  revolved_testing::TiltedAxis(w, e1, e2);
  int tested = 0;
  for (int trial = 0; trial < 300; ++trial)
  {
    const double X[3] = { u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5 };
    const double R[3] = { trial % 5 == 0 ? 0.0 : u(rng), u(rng), 0.05 + u(rng) };
    const double area = (X[1] - X[0]) * (R[2] - R[0]) - (R[1] - R[0]) * (X[2] - X[0]);
    if (std::fabs(area) < 0.05)
      continue;
    const double f[3] = { u(rng) - 0.3, u(rng), 2 * u(rng) };
    // View: side (d across the axis), oblique, or steep (60 to 85 degrees from across).
    const int kind = trial % 3;
    const double angle = kind == 0 ? 0.0 : (kind == 1 ? 0.7 : 1.45);
    const double phi = 6.283185307179586 * u(rng);
    double d[3];
    for (int c = 0; c < 3; ++c)
      d[c] = std::cos(angle) * (std::cos(phi) * e1[c] + std::sin(phi) * e2[c]) +
        std::sin(angle) * w.Axis[c];
    Normalize(d);
    // A ray passing at distance rho from the axis (near the axis every fourth time).
    const double rho = trial % 4 == 0 ? 1e-9 * u(rng) : 1.2 * u(rng);
    const double along = u(rng) - 0.5;
    double across[3] = { d[1] * w.Axis[2] - d[2] * w.Axis[1], d[2] * w.Axis[0] - d[0] * w.Axis[2],
      d[0] * w.Axis[1] - d[1] * w.Axis[0] };
    Normalize(across);
    double p0[3];
    for (int c = 0; c < 3; ++c)
      p0[c] = w.Origin[c] + along * w.Axis[c] + rho * across[c] + 3.0 * d[c];
    double lref = 0.0, lgot = 0.0;
    const double ref = Reference(w, p0, d, X, R, f, &lref);
    const double got = Core(w, p0, d, X, R, f, &lgot);
    EXPECT_NEAR(got, ref, 2e-10 * (1 + std::fabs(ref))) << "trial " << trial;
    EXPECT_NEAR(lgot, lref, 2e-10 * (1 + lref)) << "trial " << trial;
    tested += lref > 0 ? 1 : 0;
  }
  EXPECT_GT(tested, 80); // most rays hit their ring
}

// A ring with a cylindrical edge r = R seen from the side: rays tangent to the cylinder,
// just inside it and through the axis; the chord 2 sqrt(R^2 - rho^2) in closed form.
TEST(RevolvedChords, TangentAndAxisRays)
{
  World w;
  const double R = 0.75;
  // The rectangle [0, 1] x [0, R] as two triangles, constant field 1.
  const double X1[3] = { 0.0, 1.0, 1.0 }, R1[3] = { 0.0, 0.0, R };
  const double X2[3] = { 0.0, 1.0, 0.0 }, R2[3] = { 0.0, R, R };
  const double one[3] = { 1.0, 1.0, 1.0 };
  const double d[3] = { 0.0, 0.0, -1.0 };
  for (const double rho : { 0.0, 1e-300, 1e-12, 0.4, R * (1 - 1e-8), R * (1 - 1e-14), R,
         R * (1 + 1e-14) })
  {
    const double p0[3] = { 0.37, rho, 2.0 };
    const double got = Core(w, p0, d, X1, R1, one) + Core(w, p0, d, X2, R2, one);
    const double exact = rho < R ? 2 * std::sqrt((R - rho) * (R + rho)) : 0.0;
    EXPECT_NEAR(got, exact, 1e-14 + 4e-8 * std::sqrt(R * R - std::min(rho, R) * std::min(rho, R)))
      << "rho " << rho;
  }
  // The same obliquely (the general path: edge quadratics, pieces, midpoint tests): a ray
  // at distance rho of the axis, K = |d_perp|, inside the cylinder over 2 sqrt(R^2 - rho^2)
  // / K of its length, which stays within x in [0, 1] here.
  for (const double rho : { 0.0, 1e-300, 1e-12, 0.4, R * (1 - 1e-8), R * (1 - 1e-14), R,
         R * (1 + 1e-14) })
  {
    double dob[3] = { 0.1, 0.0, -1.0 };
    const double n = std::sqrt(dob[0] * dob[0] + dob[2] * dob[2]);
    dob[0] /= n;
    dob[2] /= n;
    const double k = std::fabs(dob[2]);
    const double p0[3] = { 0.45 - 2.0 * dob[0], rho, -2.0 * dob[2] };
    double l1 = 0.0, l2 = 0.0;
    const double got = Core(w, p0, dob, X1, R1, one, &l1) + Core(w, p0, dob, X2, R2, one, &l2);
    const double exact = rho < R ? 2 * std::sqrt((R - rho) * (R + rho)) / k : 0.0;
    EXPECT_NEAR(got, exact, 1e-14 + 4e-8 * std::sqrt(R * R - std::min(rho, R) * std::min(rho, R)))
      << "oblique, rho " << rho;
    EXPECT_NEAR(l1 + l2, exact, 1e-14 + 4e-8 * exact) << "oblique length, rho " << rho;
  }
  // The field f = r (c = 1): through the axis, int |y| over the chord = R^2 (two halves).
  const double fr1[3] = { R1[0], R1[1], R1[2] }, fr2[3] = { R2[0], R2[1], R2[2] };
  const double p0[3] = { 0.37, 0.0, 2.0 };
  EXPECT_NEAR(Core(w, p0, d, X1, R1, fr1) + Core(w, p0, d, X2, R2, fr2), R * R, 1e-14);
  // rho = 1e-7: int sqrt(rho^2 + t^2) over [-L, L], L = sqrt(R^2 - rho^2), closed form.
  const double rho = 1e-7, L = std::sqrt(R * R - rho * rho);
  const double q0[3] = { 0.37, rho, 2.0 };
  const double exact = L * R + rho * rho * std::asinh(L / rho);
  EXPECT_NEAR(Core(w, q0, d, X1, R1, fr1) + Core(w, q0, d, X2, R2, fr2), exact, 2e-15);
}

// Watertight: a lattice of the rectangle [x0, x1] x [0, R], its interior points jittered,
// split into triangles, carries a constant field; every ray integrates the constant over the
// exact chord of the cylinder, also through lattice vertices (rho = a lattice radius, Xc a
// lattice x) and along vertical edges (side views in the plane of a disc).
TEST(RevolvedChords, WatertightMesh)
{
  const int nx = 9, nr = 7;
  const double x0 = -0.5, x1 = 0.5, R = 0.6;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<double> px, pr;
  for (int j = 0; j < nr; ++j)
    for (int i = 0; i < nx; ++i)
    {
      double x = x0 + (x1 - x0) * i / (nx - 1), r = R * j / (nr - 1);
      const bool interior = i > 0 && i < nx - 1 && j > 0 && j < nr - 1;
      // Half the interior points move (the other half keep vertical and horizontal edges).
      if (interior && (i + j) % 2 == 0)
      {
        x += jitter(rng) * (x1 - x0) / (nx - 1);
        r += jitter(rng) * R / (nr - 1);
      }
      px.push_back(x);
      pr.push_back(r);
    }
  std::vector<RevolvedTriangle> tris;
  for (int j = 0; j + 1 < nr; ++j)
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int a = i + nx * j, b = a + 1, c = a + 1 + nx, e = a + nx;
      const bool flip = (i + j) % 2 == 1;
      const int t[2][3] = { { a, b, flip ? e : c }, { flip ? b : a, c, e } };
      for (const auto& k : t)
      {
        const double X[3] = { px[k[0]], px[k[1]], px[k[2]] };
        const double Rr[3] = { pr[k[0]], pr[k[1]], pr[k[2]] };
        const double one[3] = { 1.0, 1.0, 1.0 };
        RevolvedTriangle tri;
        ASSERT_TRUE(flowimaging::SetRevolvedTriangle(tri, X, Rr, one, true));
        tris.push_back(tri);
      }
    }
  World w;
  auto chord = [&](const AxisRay& ray) {
    // Exact: {tau : x(tau) in [x0, x1]} and {tau : r(tau) <= R}.
    if (ray.Rho >= R)
      return 0.0;
    const double half = std::sqrt((R - ray.Rho) * (R + ray.Rho) / ray.K2);
    double lo = -half, hi = half;
    if (ray.Dx != 0)
    {
      const double a = (x0 - ray.Xc) / ray.Dx, b = (x1 - ray.Xc) / ray.Dx;
      lo = std::max(lo, std::min(a, b));
      hi = std::min(hi, std::max(a, b));
    }
    else if (ray.Xc <= x0 || ray.Xc > x1)
      return 0.0; // (x0, x1]: the tie rule gives a ray in the plane x = x0 of the ring's left
                  // end to no triangle (they lie right of it), one in x = x1 to those left of it
    return std::max(0.0, hi - lo);
  };
  int count = 0;
  double worst = 0.0;
  auto check = [&](const double p0[3], const double d[3], const std::string& what) {
    AxisRay ray;
    ASSERT_TRUE(flowimaging::MakeAxisRay(p0, d, w.Origin, w.Axis, ray));
    double sum = 0.0;
    for (const RevolvedTriangle& tri : tris)
      sum += flowimaging::IntegrateRevolvedTriangle(ray, tri);
    const double exact = chord(ray);
    worst = std::max(worst, std::fabs(sum - exact));
    EXPECT_NEAR(sum, exact, 1e-12) << what;
    ++count;
  };
  const double side[3] = { 0.0, 0.0, -1.0 };
  // Side views: through every lattice column (along vertical edges, in a disc's plane) and
  // every lattice radius (through vertices), and between them.
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < nr; ++j)
    {
      const double xs = x0 + (x1 - x0) * i / (nx - 1);
      const double p0[3] = { xs, R * j / (nr - 1), 1.0 };
      check(p0, side, "side view through lattice vertex " + std::to_string(i) + "," + std::to_string(j));
      const double p1[3] = { xs + 0.013, 0.37 * R * j / (nr - 1) + 0.01, 1.0 };
      check(p1, side, "side view between vertices");
    }
  // Oblique views through the same points: the rays cross the end discs and vertical edges.
  std::mt19937 rays(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 400; ++k)
  {
    double d[3] = { u(rays), u(rays), u(rays) };
    Normalize(d);
    if (std::fabs(d[0]) > 0.95)
      continue;
    const int i = k % nx, j = (k / nx) % nr;
    // A ray through the 3-D point of the lattice vertex (i, j) turned about the axis.
    const double phi = 0.37 * k;
    const double p0[3] = { px[i + nx * j], pr[i + nx * j] * std::cos(phi),
      pr[i + nx * j] * std::sin(phi) };
    check(p0, d, "oblique ray through vertex " + std::to_string(i) + "," + std::to_string(j));
  }
  EXPECT_GT(count, 300);
  std::printf("watertight mesh: %d rays, largest |sum - exact chord| %.3g\n", count, worst);
}

namespace
{
// Phase 2 over all units at once (whole) and unit by unit in reverse order (split).
void WholeAndSplit(const flowimaging::AxisymmetricIntegrator& integrator, std::size_t pixels,
  std::vector<double>& whole, std::vector<double>& split)
{
  const int units = integrator.GetNumberOfBands();
  whole.assign(pixels, 0.0);
  split.assign(pixels, 0.0);
  integrator.IntegrateBands(0, units, whole.data());
  for (int b = units - 1; b >= 0; --b)
    integrator.IntegrateBands(b, b + 1, split.data());
}

// The per-ray sum of IntegrateRevolvedTriangle over `tris` for pixel (i, j) (NaN, and a
// failure, when the pixel has no ray).
double DirectSum(const flowimaging::AxisymmetricIntegrator& integrator,
  const std::vector<RevolvedTriangle>& tris, int i, int j)
{
  flowimaging::AxisRay ray;
  if (!integrator.PixelRay(i, j, ray))
  {
    ADD_FAILURE() << "no ray for pixel " << i << ", " << j;
    return std::nan("");
  }
  double direct = 0.0;
  for (const RevolvedTriangle& tri : tris)
    direct += flowimaging::IntegrateRevolvedTriangle(ray, tri);
  return direct;
}
} // namespace

// The whole-image driver: the image is the per-ray sum over the triangles (bitwise: the
// footprints and row spans hold every ray with a non-zero chord), the same whatever the
// split of its bands between threads. A lattice of rings near and far from the axis, seen
// from the side, obliquely and steeply (rings project to thin elliptical bands there).
TEST(AxisymmetricIntegration, BandsAndThreadSplitsAgree)
{
  std::vector<RevolvedTriangle> tris;
  revolved_testing::ForEachLatticeTriangle([&](int, const double* X, const double* R) {
    double f[3];
    for (int v = 0; v < 3; ++v)
      f[v] = 1.0 + X[v] - 0.5 * R[v] * R[v];
    RevolvedTriangle tri;
    ASSERT_TRUE(flowimaging::SetRevolvedTriangle(tri, X, R, f, false));
    tris.push_back(tri);
  });
  const double views[4][3] = { { 0.0, 0.0, -1.0 }, { 0.2, 0.1, -1.0 }, { 1.5, -0.4, -1.0 },
    { 6.0, 0.3, -1.0 } };
  for (const auto& d : views)
  {
    flowimaging::ImagePlane plane;
    std::string error;
    const double up[3] = { 0.0, 1.0, 0.0 }, c[3] = { 0.05, 0.0, 0.0 };
    ASSERT_TRUE(plane.SetView(d, up, c, &error));
    const int nxs = 53, nys = 47;
    ASSERT_TRUE(plane.SetImage(1.5, 1.3, nxs, nys, &error));
    const double origin[3] = { 0.0, 0.0, 0.0 }, axis[3] = { 1.0, 0.0, 0.0 };
    flowimaging::AxisymmetricIntegrator integrator(plane, origin, axis, tris);
    integrator.ComputeFootprints(0, 10);
    integrator.ComputeFootprints(10, std::int64_t(tris.size()));
    EXPECT_EQ(integrator.GetTrianglesUsed(), std::int64_t(tris.size()));
    std::vector<double> whole, split;
    WholeAndSplit(integrator, std::size_t(nxs) * nys, whole, split);
    double total = 0.0;
    int mismatches = 0;
    for (int j = 0; j < nys; ++j)
      for (int i = 0; i < nxs; ++i)
      {
        const double direct = DirectSum(integrator, tris, i, j);
        const std::size_t p = std::size_t(j) * nxs + i;
        mismatches += whole[p] != direct || split[p] != direct ? 1 : 0;
        total += direct;
      }
    EXPECT_EQ(mismatches, 0) << "view " << d[0] << " " << d[1] << " " << d[2];
    EXPECT_GT(total, 0.0);
  }
}

// Column profiles (PrepareColumns): a side view across the axis integrates whole columns by
// the ends of their segments; the image equals the per-ray sums of IntegrateRevolvedTriangle
// to rounding, point and cell data, for any split of the columns between threads (bitwise),
// and a view in which the axis does not run along the rows keeps the bands.
TEST(AxisymmetricIntegration, ColumnProfilesAgreeWithRays)
{
  for (const bool constant : { false, true })
  {
    std::vector<RevolvedTriangle> tris;
    int k = 0;
    revolved_testing::ForEachLatticeTriangle([&](int, const double* X, const double* R) {
      double f[3];
      for (int v = 0; v < 3; ++v)
        f[v] = constant ? 1.0 + 0.25 * (k % 5) : 1.0 + X[v] - 0.5 * R[v] * R[v];
      ++k;
      RevolvedTriangle tri;
      ASSERT_TRUE(flowimaging::SetRevolvedTriangle(tri, X, R, f, constant));
      tris.push_back(tri);
    });
    // Across the axis with the axis along the rows (columns), also along a direction whose
    // |d_perp| is 1 only to rounding (K != 1 may be), and with the axis tilted in the image
    // (bands).
    const double ups[3][3] = { { 0.0, 1.0, 0.0 }, { 0.0, 1.0, 0.0 }, { 0.3, 1.0, 0.0 } };
    const double dirs[3][3] = { { 0.0, 0.0, -1.0 }, { 0.0, 0.6, -0.8 }, { 0.0, 0.0, -1.0 } };
    for (int u = 0; u < 3; ++u)
    {
      flowimaging::ImagePlane plane;
      std::string error;
      const double* d = dirs[u];
      const double c[3] = { 0.05, 0.0, 0.0 };
      ASSERT_TRUE(plane.SetView(d, ups[u], c, &error));
      const int nxs = 53, nys = 48; // even: rows in pairs at +-rho
      ASSERT_TRUE(plane.SetImage(1.5, 1.3, nxs, nys, &error));
      const double origin[3] = { 0.0, 0.0, 0.0 }, axis[3] = { 1.0, 0.0, 0.0 };
      flowimaging::AxisymmetricIntegrator integrator(plane, origin, axis, tris);
      integrator.ComputeFootprints(0, std::int64_t(tris.size()));
      integrator.PrepareColumns();
      EXPECT_EQ(integrator.IntegratesColumns(), u < 2);
      std::vector<double> whole, split;
      WholeAndSplit(integrator, std::size_t(nxs) * nys, whole, split);
      double worst = 0.0, top = 0.0;
      int mismatches = 0;
      for (int j = 0; j < nys; ++j)
        for (int i = 0; i < nxs; ++i)
        {
          const double direct = DirectSum(integrator, tris, i, j);
          const std::size_t p = std::size_t(j) * nxs + i;
          worst = std::max(worst, std::fabs(whole[p] - direct));
          top = std::max(top, std::fabs(direct));
          mismatches += whole[p] != split[p] ? 1 : 0;
        }
      EXPECT_EQ(mismatches, 0);
      EXPECT_GT(top, 0.1);
      EXPECT_LE(worst, 1e-14 * top) << (constant ? "cell data" : "point data") << ", up " << u;
      std::printf("%s, %s: largest |profile - per-ray sum| %.2g of %.3g\n",
        constant ? "cell data" : "point data", u < 2 ? "columns" : "bands", worst, top);
    }
  }
}
