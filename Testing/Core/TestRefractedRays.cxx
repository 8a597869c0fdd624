// RefractedRayTracer: rays bent by the index field, against closed forms of the ray
// equation (uniform gradient, plates, the Luneburg lens), the straight-ray core in the
// weak-gradient limit, and the robustness rules (lattice rays, block interfaces, overlaps,
// holes, purity). Light runs along -z in view coordinates.
#include "RefractedRays.h"
#include "CoreTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <functional>
#include <string>
#include <thread>
#include <vector>

using flowimaging::CellKind;
using flowimaging::CellTets;
using flowimaging::Mesh;
using flowimaging::RayStatus;
using flowimaging::RefractedRay;
using flowimaging::RefractedRayTracer;
using flowimaging::TetChord;

namespace
{
using flowimaging_test::Box;
using flowimaging_test::ExplicitCells;
using flowimaging_test::Structured;
using flowimaging_test::WarpedLattice;
using Real = long double; // the references' precision (64-bit mantissa on x86)

std::vector<double> Lattice(const int n[3], const Box& box, double warp = 0.0)
{
  return WarpedLattice(n, box, warp);
}

// Explicit Kuhn tetrahedra (6 per lattice cube, all sharing the cube's main diagonal, so
// that neighbouring cubes split their faces alike).
ExplicitCells Kuhn(const int n[3])
{
  ExplicitCells u;
  for (int k = 0; k + 1 < n[2]; ++k)
    for (int j = 0; j + 1 < n[1]; ++j)
      for (int i = 0; i + 1 < n[0]; ++i)
      {
        std::int64_t b[8];
        for (int c = 0; c < 8; ++c)
          b[c] = (i + (c & 1)) + std::int64_t(n[0]) * ((j + ((c >> 1) & 1)) + std::int64_t(n[1]) * (k + (c >> 2)));
        const int axes[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
          { 2, 1, 0 } };
        for (const auto& a : axes)
        {
          const int b0 = 1 << a[0], b1 = b0 | (1 << a[1]);
          u.Add(CellKind::Tetra, { b[0], b[b0], b[b1], b[7] });
        }
      }
  return u;
}

RefractedRayTracer BuildTracer(const std::vector<Mesh>& meshes, double n0)
{
  RefractedRayTracer tracer(meshes, n0);
  std::string error;
  EXPECT_TRUE(tracer.Build(flowimaging::RunSerially, &error)) << error;
  return tracer;
}

RefractedRay TraceOne(const RefractedRayTracer& tracer, double s, double t)
{
  RefractedRay ray;
  tracer.Trace(s, t, ray);
  return ray;
}

// Distance of point f from the line x + lambda d (d unit).
double LineDistance(const double* x, const double* d, const double* f)
{
  const double w[3] = { f[0] - x[0], f[1] - x[1], f[2] - x[2] };
  const double c[3] = { w[1] * d[2] - w[2] * d[1], w[2] * d[0] - w[0] * d[2], w[0] * d[1] - w[1] * d[0] };
  return std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
}

// ---- 1. Uniform gradient ----------------------------------------------------------------

// The ray in the linear field n = n0 + dn(r), dn = kappa (q . (r - c)), |q| = 1, through the
// slab z in [z0, z1] (entered at normal incidence, so unbent at the top), computed here
// independently of the tracer: the closed form in exponentials, in long double,
//   n(tau) = al e^{G tau} + be e^{-G tau},  al, be = (n00 +- a / G) / 2,  a = g . p0,
//   r(tau) = r0 + p0 tau + (n00 (cosh - 1) / G^2 + a (sinh - G tau) / G^3) g,
// the bottom crossing by bisection, Snell's law at the bottom as conservation of the
// tangential momentum (n0 t_xy = p_xy), the integrals of n and n^2 in exponentials.
struct SlabReference
{
  double Exit[3], Direction[3], PathExcess, LengthExcess;
};

SlabReference UniformSlab(double n0, double kappa, const double q[3], const double c[3], double z0,
  double z1, double s, double t, double zExit, double zEntry)
{
  const Real g[3] = { Real(kappa) * q[0], Real(kappa) * q[1], Real(kappa) * q[2] };
  const Real G = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  const Real r0[3] = { s, t, z1 };
  const Real n00 = n0 + (g[0] * (r0[0] - c[0]) + g[1] * (r0[1] - c[1]) + g[2] * (r0[2] - c[2]));
  const Real p0[3] = { 0, 0, -n00 };
  const Real a = g[2] * p0[2];
  auto at = [&](Real tau, Real* r, Real* p) {
    const Real x = G * tau, ch = std::cosh(x), sh = std::sinh(x);
    const Real C = (ch - 1) / (G * G), D = (sh - x) / (G * G * G), S = sh / G;
    for (int i = 0; i < 3; ++i)
    {
      r[i] = r0[i] + p0[i] * tau + (n00 * C + a * D) * g[i];
      p[i] = p0[i] + (n00 * S + a * C) * g[i];
    }
  };
  Real lo = 0, hi = 4 * (z1 - z0) / n00;
  for (int it = 0; it < 200; ++it)
  {
    const Real mid = (lo + hi) / 2;
    Real r[3], p[3];
    at(mid, r, p);
    (r[2] > z0 ? lo : hi) = mid;
  }
  const Real tau = (lo + hi) / 2;
  Real r[3], p[3];
  at(tau, r, p);
  r[2] = z0;
  const Real tx = p[0] / n0, ty = p[1] / n0, tz = -std::sqrt(1 - tx * tx - ty * ty);
  const Real lambda = (zExit - r[2]) / tz;
  SlabReference ref;
  ref.Exit[0] = double(r[0] + lambda * tx);
  ref.Exit[1] = double(r[1] + lambda * ty);
  ref.Exit[2] = double(zExit);
  ref.Direction[0] = double(tx);
  ref.Direction[1] = double(ty);
  ref.Direction[2] = double(tz);
  const Real al = (n00 + a / G) / 2, be = (n00 - a / G) / 2;
  const Real e1 = std::exp(G * tau), em1 = std::exp(-G * tau);
  const Real intN = (al * (e1 - 1) + be * (1 - em1)) / G;
  const Real intN2 = al * al * (e1 * e1 - 1) / (2 * G) + 2 * al * be * tau + be * be * (1 - em1 * em1) / (2 * G);
  ref.PathExcess = double(intN2 - n0 * intN);
  ref.LengthExcess = double((zEntry - z1) + intN + lambda - (Real(zEntry) - Real(zExit)));
  return ref;
}

struct GradientCase
{
  const char* Name;
  bool Tilted; // gradient along (1, 0.5, 0.7) instead of s
  double Warp; // lattice warp (0: a box of cuboids)
  bool Tets;   // explicit Kuhn tetrahedra instead of structured hexahedra
};

TEST(RefractedRays, UniformGradientSlabMatchesClosedForm)
{
  const double n0 = 1.0003, kappa = 0.08;
  const Box box{ { 0, 0, 0 }, { 1, 1, 1.2 } };
  const double c[3] = { 0.5, 0.5, 0.6 };
  const int n[3] = { 6, 5, 7 };
  const GradientCase cases[] = { { "cuboids, gradient along s", false, 0.0, false },
    { "warped hexahedra, tilted gradient", true, 0.04, false },
    { "Kuhn tetrahedra, tilted gradient", true, 0.0, true } };
  for (const GradientCase& gc : cases)
  {
    double q[3] = { 1, 0, 0 };
    if (gc.Tilted)
    {
      const double l = std::sqrt(1 + 0.25 + 0.49);
      q[0] = 1 / l;
      q[1] = 0.5 / l;
      q[2] = 0.7 / l;
    }
    const std::vector<double> x = Lattice(n, box, gc.Warp);
    std::vector<double> dn(x.size() / 3);
    for (std::size_t p = 0; p < dn.size(); ++p)
      dn[p] = kappa * (q[0] * (x[3 * p] - c[0]) + q[1] * (x[3 * p + 1] - c[1]) + q[2] * (x[3 * p + 2] - c[2]));
    const ExplicitCells kuhn = Kuhn(n);
    std::vector<Mesh> meshes{ gc.Tets ? kuhn.Make(x, dn, 1) : Structured(n, x, dn, 1) };
    const RefractedRayTracer tracer = BuildTracer(meshes, n0);
    const double rays[][2] = { { 0.3, 0.45 }, { 0.62, 0.71 }, { 0.47, 0.2 } };
    for (const auto& sT : rays)
    {
      const RefractedRay ray = TraceOne(tracer, sT[0], sT[1]);
      const SlabReference ref = UniformSlab(n0, kappa, q, c, box.Lo[2], box.Hi[2], sT[0], sT[1],
        tracer.GetZExit(), tracer.GetZEntry());
      SCOPED_TRACE(std::string(gc.Name) + " at s = " + std::to_string(sT[0]));
      ASSERT_EQ(ray.Status, RayStatus::Passed);
      EXPECT_GT(ray.Tets, 6);
      // Rounding only: every tet holds the exact linear field and the exact path, so the
      // sums of a few dozen pieces err by a few ulps (measured: directions 1.1e-16, exits
      // 3.3e-16, excesses 3.3e-15 relative, of path excesses 1e-3 to 2e-2 and length
      // excesses 1.3e-3 to 1.9e-3). 1e-13 leaves a margin of 30 for other compilers.
      for (int i = 0; i < 3; ++i)
      {
        EXPECT_NEAR(ray.Direction[i], ref.Direction[i], 1e-13);
        EXPECT_NEAR(ray.Exit[i], ref.Exit[i], 1e-13 * (1.0 + std::fabs(ref.Exit[i])));
      }
      EXPECT_NEAR(ray.PathExcess, ref.PathExcess, 1e-13 * std::fabs(ref.PathExcess));
      EXPECT_NEAR(ray.LengthExcess, ref.LengthExcess, 1e-13 * std::fabs(ref.LengthExcess));
      EXPECT_GT(std::fabs(ref.Direction[0]), 0.05); // the field does bend the ray
    }
  }
}

// ---- 2. Snell's law at planar interfaces ------------------------------------------------

// Layers of cells between the planes z = k h + sigma x (cell data: dn per layer), the
// interfaces oblique to the rays. Structured sheared hexahedra (planar faces) or Kuhn
// tetrahedra of the same lattice.
struct Plate
{
  int N[3];
  double Sigma, H;
  std::vector<double> X;
  std::vector<double> CellDn;
  ExplicitCells Tets;
  std::vector<double> TetDn;
  Mesh Make(bool tets) const
  {
    Mesh m = tets ? this->Tets.Make(this->X, this->TetDn, 1) : Structured(this->N, this->X, this->CellDn, 1);
    m.PointValues = nullptr;
    m.CellValues = tets ? this->TetDn.data() : this->CellDn.data();
    return m;
  }
};

Plate MakePlate(double sigma, const std::vector<double>& layerDn)
{
  Plate p;
  const int layers = int(layerDn.size());
  p.N[0] = 5;
  p.N[1] = 4;
  p.N[2] = layers + 1;
  p.Sigma = sigma;
  p.H = 0.25;
  for (int k = 0; k < p.N[2]; ++k)
    for (int j = 0; j < p.N[1]; ++j)
      for (int i = 0; i < p.N[0]; ++i)
      {
        const double x = i / double(p.N[0] - 1), y = j / double(p.N[1] - 1);
        p.X.insert(p.X.end(), { x, y, k * p.H + sigma * x });
      }
  for (int k = 0; k < layers; ++k)
    for (int c = 0; c < (p.N[0] - 1) * (p.N[1] - 1); ++c)
      p.CellDn.push_back(layerDn[std::size_t(k)]);
  p.Tets = Kuhn(p.N);
  for (int k = 0; k < layers; ++k)
    for (int c = 0; c < 6 * (p.N[0] - 1) * (p.N[1] - 1); ++c)
      p.TetDn.push_back(layerDn[std::size_t(k)]);
  return p;
}

TEST(RefractedRays, SnellAtObliqueInterfacesShiftsLikeAPlate)
{
  // Planes z = k h + sigma x, unit normal m = (-sigma, 0, 1) / sqrt(1 + sigma^2). Snell's
  // law as conservation of the tangential momentum: in layer i the direction is
  // t_i = (n0 / n_i) t0_tan - sqrt(1 - (n0 / n_i)^2 |t0_tan|^2) m, computed here layer by
  // layer, independently of the tracer's formula.
  const double n0 = 1.0, sigma = std::tan(flowimaging_test::kPi / 6);
  const std::vector<double> layers = { 0.1, 0.1, 0.35, 0.35 }; // bottom to top
  const Plate plate = MakePlate(sigma, layers);
  for (const bool tets : { false, true })
  {
    std::vector<Mesh> meshes{ plate.Make(tets) };
    const RefractedRayTracer tracer = BuildTracer(meshes, n0);
    EXPECT_GT(tracer.GetNumberOfJumpFaces(), 0);
    const double s = 0.45, t = 0.4;
    const RefractedRay ray = TraceOne(tracer, s, t);
    SCOPED_TRACE(tets ? "Kuhn tetrahedra" : "sheared hexahedra");
    ASSERT_EQ(ray.Status, RayStatus::Passed);

    const Real l = std::sqrt(1 + Real(sigma) * sigma);
    const Real m[3] = { -sigma / l, 0, 1 / l };
    const Real t0[3] = { 0, 0, -1 };
    const Real c0 = t0[2] * m[2];
    const Real tan0[3] = { t0[0] - c0 * m[0], t0[1] - c0 * m[1], t0[2] - c0 * m[2] };
    const Real tan2 = tan0[0] * tan0[0] + tan0[2] * tan0[2];
    // Entry on the top plane, then layer by layer down to the bottom plane.
    const int top = int(layers.size());
    Real r[3] = { s, t, top * plate.H + sigma * s };
    Real path = 0, length = tracer.GetZEntry() - r[2];
    for (int layer = top - 1; layer >= 0; --layer)
    {
      const Real ni = n0 + layers[std::size_t(layer)];
      const Real e = n0 / ni, cn = std::sqrt(1 - e * e * tan2);
      const Real d[3] = { e * tan0[0] - cn * m[0], e * tan0[1] - cn * m[1], e * tan0[2] - cn * m[2] };
      const Real zc = layer * plate.H;
      const Real lambda = (zc + sigma * r[0] - r[2]) / (d[2] - sigma * d[0]);
      for (int i = 0; i < 3; ++i)
        r[i] += lambda * d[i];
      path += (ni - n0) * lambda;
      length += lambda;
    }
    // Out of the bottom plane: back to t0, straight down to the exit plane.
    const Real lambda = r[2] - tracer.GetZExit();
    length += lambda - (Real(tracer.GetZEntry()) - tracer.GetZExit());
    // Rounding only (straight pieces, three refractions; measured below 1.2e-16): 1e-13
    // of the unit sizes.
    EXPECT_NEAR(ray.Direction[0], 0.0, 1e-14);
    EXPECT_NEAR(ray.Direction[1], 0.0, 1e-14);
    EXPECT_NEAR(ray.Exit[0], double(r[0]), 1e-13);
    EXPECT_NEAR(ray.Exit[1], t, 1e-13);
    EXPECT_GT(std::fabs(ray.Exit[0] - s), 0.05); // the plate shifts the ray
    EXPECT_NEAR(ray.PathExcess, double(path), 1e-13);
    EXPECT_NEAR(ray.LengthExcess, double(length), 1e-13);
  }

  // Total internal reflection at the lower interface: n = 1.35 above, 0.4 below. With
  // incidence 30 degrees from the ambient, 0.5 / 0.4 > 1. The ray leaves through the top
  // plane mirrored about it: t0 - 2 (t0 . m) m, heading up.
  const std::vector<double> tir = { -0.6, -0.6, 0.35, 0.35 };
  const Plate mirror = MakePlate(sigma, tir);
  for (const bool tets : { false, true })
  {
    std::vector<Mesh> meshes{ mirror.Make(tets) };
    const RefractedRayTracer tracer = BuildTracer(meshes, n0);
    const RefractedRay ray = TraceOne(tracer, 0.7, 0.4);
    SCOPED_TRACE(tets ? "Kuhn tetrahedra" : "sheared hexahedra");
    EXPECT_EQ(ray.Status, RayStatus::Reflected);
    const double l = std::sqrt(1 + sigma * sigma);
    const double m[3] = { -sigma / l, 0, 1 / l };
    const double c = -m[2];
    const double want[3] = { 0 - 2 * c * m[0], 0, -1 - 2 * c * m[2] };
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(ray.Direction[i], want[i], 1e-14);
    EXPECT_GT(ray.Direction[2], 0.0);
    // Where it left the data: on the top plane.
    EXPECT_NEAR(ray.Exit[2], 1.0 + sigma * ray.Exit[0], 1e-14);
  }
}

// ---- 3. Weak gradients: the straight-ray limit ------------------------------------------

// The straight-ray OPD of the same tetrahedra (DecomposeCell with the tracer's quantum,
// then TetChord per tet with its weight): the reference the filter's straight model
// integrates.
struct StraightOpd
{
  std::vector<TetChord> Chords;
  std::vector<double> Weights;
  std::vector<double> Values; // kept alive for the chords
  double operator()(double s, double t) const
  {
    double sum = 0.0;
    for (std::size_t k = 0; k < this->Chords.size(); ++k)
    {
      const double* b = this->Chords[k].Bounds();
      if (s < b[0] || s > b[1] || t < b[2] || t > b[3])
        continue;
      double v = 0.0;
      this->Chords[k].Integrate(s, t, this->Weights[k], &v);
      sum += v;
    }
    return sum;
  }
};

StraightOpd MakeStraightOpd(const int n[3], const std::vector<double>& x, const std::vector<double>& dn, double quantum)
{
  StraightOpd o;
  const int cells = (n[0] - 1) * (n[1] - 1) * (n[2] - 1);
  o.Chords.reserve(std::size_t(12 * cells));
  o.Values.reserve(std::size_t(12 * cells * 4));
  CellTets cell;
  for (int c = 0; c < cells; ++c)
  {
    std::int64_t ids[8];
    flowimaging::StructuredHexPoints(n, c, ids);
    const double* pts[8];
    const double* vals[8];
    for (int k = 0; k < 8; ++k)
    {
      pts[k] = &x[std::size_t(3 * ids[k])];
      vals[k] = &dn[std::size_t(ids[k])];
    }
    if (!flowimaging::DecomposeCell(CellKind::Hexahedron, pts, vals, 1, cell, quantum))
      continue;
    for (int t = 0; t < cell.NumberOfTets; ++t)
    {
      const double* p[4];
      const double* f[4];
      for (int k = 0; k < 4; ++k)
      {
        p[k] = cell.Points[cell.Tets[t][k]];
        o.Values.push_back(cell.Values[cell.Tets[t][k]][0]);
      }
      for (int k = 0; k < 4; ++k)
        f[k] = &o.Values[o.Values.size() - 4 + std::size_t(k)];
      TetChord chord;
      chord.Setup(p, f, 1);
      o.Chords.push_back(chord);
      o.Weights.push_back(cell.Weights[t]);
    }
  }
  return o;
}

TEST(RefractedRays, WeakGradientDeflectionIsTheStraightOpdGradient)
{
  const double n0 = 1.0;
  const Box box{ { -1, -1, -1 }, { 1, 1, 1 } };
  const int n[3] = { 9, 9, 9 };
  const std::vector<double> x = Lattice(n, box, 0.05);
  const double centre[3] = { 0.1, -0.05, 0.02 }, sigma = 0.35;
  const double quantum = RefractedRayTracer::DiagonalQuantumFor(2.0);
  const double rays[][2] = { { 0.23, 0.11 }, { -0.17, 0.26 }, { 0.05, -0.31 } };
  double errDir[2][3], errPath[2][3], slope[3];
  const double amplitudes[2] = { 1e-3, 2e-3 };
  for (int ai = 0; ai < 2; ++ai)
  {
    const double amp = amplitudes[ai];
    std::vector<double> dn(x.size() / 3);
    for (std::size_t p = 0; p < dn.size(); ++p)
    {
      double r2 = 0;
      for (int i = 0; i < 3; ++i)
        r2 += (x[3 * p + i] - centre[i]) * (x[3 * p + i] - centre[i]);
      dn[p] = amp * std::exp(-r2 / (sigma * sigma));
    }
    std::vector<Mesh> meshes{ Structured(n, x, dn, 1) };
    RefractedRayTracer tracer(meshes, n0);
    tracer.SetDiagonalQuantum(quantum);
    std::string error;
    ASSERT_TRUE(tracer.Build(flowimaging::RunSerially, &error)) << error;
    const StraightOpd opd = MakeStraightOpd(n, x, dn, quantum);
    for (int r = 0; r < 3; ++r)
    {
      const double s = rays[r][0], t = rays[r][1];
      const RefractedRay ray = TraceOne(tracer, s, t);
      ASSERT_EQ(ray.Status, RayStatus::Passed);
      // Central differences at h = 1e-6 (cells of 0.25: the ray pair stays in one piece of
      // the piecewise-smooth OPD; rounding 1e-16 x 1e-3 / 1e-6 = 1e-13, far below A^2).
      const double h = 1e-6;
      const double ds = (opd(s + h, t) - opd(s - h, t)) / (2 * h);
      const double dt = (opd(s, t + h) - opd(s, t - h)) / (2 * h);
      const double straight = opd(s, t);
      errDir[ai][r] = std::hypot(n0 * ray.Direction[0] - ds, n0 * ray.Direction[1] - dt);
      errPath[ai][r] = std::fabs(ray.PathExcess - straight);
      if (ai == 0)
        slope[r] = std::hypot(ds, dt);
      EXPECT_GT(straight, 0.1 * amp);
    }
  }
  for (int r = 0; r < 3; ++r)
  {
    SCOPED_TRACE("ray " + std::to_string(r));
    // The deflection is O(A) (1.1e-3 to 1.5e-3 here), the differences O(A^2): measured
    // 0.37 to 0.90 A^2 (deflection) and 0.16 to 0.37 A^2 (path), bounded by 2 A^2, and
    // growing as A^2 (measured ratios 3.97 to 4.01 for a doubled amplitude; [3.5, 4.5]
    // allows the O(A^3) terms).
    EXPECT_GT(slope[r], 2e-4);
    EXPECT_LT(errDir[0][r], 2 * amplitudes[0] * amplitudes[0]);
    EXPECT_LT(errPath[0][r], 2 * amplitudes[0] * amplitudes[0]);
    EXPECT_GT(errDir[1][r] / errDir[0][r], 3.5);
    EXPECT_LT(errDir[1][r] / errDir[0][r], 4.5);
    EXPECT_GT(errPath[1][r] / errPath[0][r], 3.5);
    EXPECT_LT(errPath[1][r] / errPath[0][r], 4.5);
  }
}

// ---- 4. The Luneburg lens ----------------------------------------------------------------

// n^2 = 2 - r^2 / R^2 in the ball r < R (n0 = 1 outside) focuses parallel rays on the
// opposite point of the sphere: (0, 0, -R) for light along -z. Point data on a box of
// N^3 hexahedra, dn = 0 outside the ball.
// Root mean square and largest distance of the exit lines from the focus, over 200 rays
// of impact parameters 0.1 R to 0.75 R at golden-angle azimuths.
void LuneburgFocusError(int cells, double& rms, double& worst)
{
  const double R = 1.0;
  const Box box{ { -1.05, -1.05, -1.05 }, { 1.05, 1.05, 1.05 } };
  const int n[3] = { cells + 1, cells + 1, cells + 1 };
  const std::vector<double> x = Lattice(n, box);
  std::vector<double> dn(x.size() / 3);
  for (std::size_t p = 0; p < dn.size(); ++p)
  {
    const double r2 = (x[3 * p] * x[3 * p] + x[3 * p + 1] * x[3 * p + 1] + x[3 * p + 2] * x[3 * p + 2]) / (R * R);
    dn[p] = r2 < 1.0 ? std::sqrt(2.0 - r2) - 1.0 : 0.0;
  }
  std::vector<Mesh> meshes{ Structured(n, x, dn, 1) };
  const RefractedRayTracer tracer = BuildTracer(meshes, 1.0);
  const double focus[3] = { 0, 0, -R };
  double sum = 0.0;
  worst = 0.0;
  const int count = 200;
  for (int r = 0; r < count; ++r)
  {
    const double b = R * (0.1 + 0.65 * (r + 0.5) / count), phi = 2.39996322972865332 * r;
    const RefractedRay ray = TraceOne(tracer, b * std::cos(phi), b * std::sin(phi));
    EXPECT_EQ(ray.Status, RayStatus::Passed);
    const double e = LineDistance(ray.Exit, ray.Direction, focus);
    sum += e * e;
    worst = std::max(worst, e);
  }
  rms = std::sqrt(sum / count);
}

TEST(RefractedRays, LuneburgLensFocusesOnTheOppositePoint)
{
  double rms16, worst16, rms32, worst32;
  LuneburgFocusError(16, rms16, worst16);
  LuneburgFocusError(32, rms32, worst32);
  std::printf("Luneburg focus error (RMS, max): N = 16: %.3e, %.3e; N = 32: %.3e, %.3e; ratio %.2f\n",
    rms16, worst16, rms32, worst32, rms16 / rms32);
  // Measured: RMS 2.77e-2 and 1.23e-2 R (largest 9.1e-2, 3.5e-2), a ratio of 2.26 per
  // halving (2.27, 2.16, 2.09 for 12 -> 24, 20 -> 40, 24 -> 48): first order, the order of
  // the interpolant's error at the rim, where n has a kink (dn/dr = -1/R inside, 0
  // outside) that the linear interpolant smears over a cell. Bounds: the measured values
  // with a margin of 1.5, and a ratio above 1.8 (first order, with the spread above).
  EXPECT_LT(rms16, 0.042);
  EXPECT_LT(rms32, 0.019);
  EXPECT_LT(worst32, 0.053);
  EXPECT_GT(rms16 / rms32, 1.8);
}

// ---- 5. Robustness -----------------------------------------------------------------------

TEST(RefractedRays, LatticeRaysThroughEdgesAndVerticesPassStraight)
{
  const double n0 = 1.0003;
  const int n[3] = { 5, 5, 5 };
  const Box box{ { 0, 0, 0 }, { 4, 4, 4 } };
  const std::vector<double> x = Lattice(n, box);
  const std::vector<double> dn(x.size() / 3, 0.0);
  const ExplicitCells kuhn = Kuhn(n);
  for (const bool tets : { false, true })
  {
    std::vector<Mesh> meshes{ tets ? kuhn.Make(x, dn, 1) : Structured(n, x, dn, 1) };
    const RefractedRayTracer tracer = BuildTracer(meshes, n0);
    EXPECT_EQ(tracer.GetNumberOfTets(), tets ? 6 * 64 : 12 * 64);
    EXPECT_EQ(tracer.GetNumberOfBoundaryFaces(), 2 * 6 * 16);
    int inside = 0;
    for (int i = 0; i <= 8; ++i)
      for (int j = 0; j <= 8; ++j)
      {
        const double s = 0.5 * i, t = 0.5 * j;
        const RefractedRay ray = TraceOne(tracer, s, t);
        SCOPED_TRACE(std::string(tets ? "tets" : "hexahedra") + " s = " + std::to_string(s) +
          " t = " + std::to_string(t));
        ASSERT_EQ(ray.Status, RayStatus::Passed);
        EXPECT_EQ(ray.PathExcess, 0.0);
        EXPECT_EQ(ray.LengthExcess, 0.0);
        EXPECT_EQ(ray.MaxDrift, 0.0);
        EXPECT_EQ(ray.Exit[0], s);
        EXPECT_EQ(ray.Exit[1], t);
        EXPECT_EQ(ray.Exit[2], tracer.GetZExit());
        EXPECT_EQ(ray.Direction[2], -1.0);
        if (s < 4 && t < 4)
        {
          // Inside (the perturbation (delta, delta^2) puts s = 4 or t = 4 outside): the
          // ray crosses the whole depth, at least one tet per cell layer.
          EXPECT_GE(ray.Tets, 4);
          ++inside;
        }
      }
    EXPECT_EQ(inside, 64);
  }
}

TEST(RefractedRays, MissingRayPassesUnchanged)
{
  const int n[3] = { 3, 3, 3 };
  const Box box{ { 0, 0, 0 }, { 1, 1, 1 } };
  const std::vector<double> x = Lattice(n, box);
  const std::vector<double> dn(x.size() / 3, 0.2);
  std::vector<Mesh> meshes{ Structured(n, x, dn, 1) };
  const RefractedRayTracer tracer = BuildTracer(meshes, 1.0);
  const RefractedRay ray = TraceOne(tracer, 1.5, 0.5);
  EXPECT_EQ(ray.Status, RayStatus::Passed);
  EXPECT_EQ(ray.Tets, 0);
  EXPECT_EQ(ray.PathExcess, 0.0);
  EXPECT_EQ(ray.LengthExcess, 0.0);
  EXPECT_EQ(ray.Exit[0], 1.5);
  EXPECT_EQ(ray.Exit[1], 0.5);
  EXPECT_EQ(ray.Exit[2], tracer.GetZExit());
  EXPECT_GT(tracer.GetZEntry(), 1.0);
  EXPECT_LT(tracer.GetZExit(), 0.0);
  // A uniform excess with normal incidence at the top and bottom: only the path excess.
  const RefractedRay through = TraceOne(tracer, 0.3, 0.6);
  EXPECT_EQ(through.Status, RayStatus::Passed);
  EXPECT_NEAR(through.PathExcess, 0.2, 1e-15);
  EXPECT_EQ(through.Direction[2], -1.0);
}

// The same cells twice (e.g. ghost copies not marked as such): their faces lie on top of
// each other's, left unconnected and counted; one copy has none.
TEST(RefractedRays, CellsGivenTwiceAreCounted)
{
  const int n[3] = { 3, 3, 3 };
  const Box box{ { 0, 0, 0 }, { 1, 1, 1 } };
  const std::vector<double> x = Lattice(n, box);
  const std::vector<double> dn(x.size() / 3, 0.0);
  const std::vector<Mesh> once{ Structured(n, x, dn, 1) };
  EXPECT_EQ(BuildTracer(once, 1.0).GetNumberOfCrowdedFaces(), 0);
  const std::vector<Mesh> twice{ Structured(n, x, dn, 1), Structured(n, x, dn, 1) };
  // Every interior face is now held by four tetrahedra (two copies of each side).
  EXPECT_GT(BuildTracer(twice, 1.0).GetNumberOfCrowdedFaces(), 0);
}

// A linear field on [0, 4] x [0, 2] x [0, 2] as one block, two blocks sharing x = 2, and
// two overlapping blocks of different lattices: the path is the same analytic curve.
TEST(RefractedRays, BlockInterfacesAndOverlapsLoseNoRay)
{
  const double n0 = 1.0, kappa = 0.06;
  auto field = [kappa](const double* p) { return kappa * (p[0] + 0.3 * p[1] + 0.2 * p[2]); };
  auto valuesOf = [&](const std::vector<double>& x) {
    std::vector<double> v(x.size() / 3);
    for (std::size_t p = 0; p < v.size(); ++p)
      v[p] = field(&x[3 * p]);
    return v;
  };
  const int nAll[3] = { 9, 5, 5 }, nHalf[3] = { 5, 5, 5 };
  const std::vector<double> xAll = Lattice(nAll, Box{ { 0, 0, 0 }, { 4, 2, 2 } });
  const std::vector<double> xLeft = Lattice(nHalf, Box{ { 0, 0, 0 }, { 2, 2, 2 } });
  const std::vector<double> xRight = Lattice(nHalf, Box{ { 2, 0, 0 }, { 4, 2, 2 } });
  const int nA[3] = { 6, 5, 5 }, nB[3] = { 8, 6, 7 };
  const std::vector<double> xA = Lattice(nA, Box{ { 0, 0, 0 }, { 2.4, 2, 2 } });
  const std::vector<double> xB = Lattice(nB, Box{ { 1.7, 0, 0 }, { 4, 2, 2 } }, 0.03);
  const std::vector<double> vAll = valuesOf(xAll), vLeft = valuesOf(xLeft), vRight = valuesOf(xRight),
                            vA = valuesOf(xA), vB = valuesOf(xB);
  std::vector<Mesh> one{ Structured(nAll, xAll, vAll, 1) };
  std::vector<Mesh> two{ Structured(nHalf, xLeft, vLeft, 1), Structured(nHalf, xRight, vRight, 1) };
  two[1].Block = 1;
  std::vector<Mesh> overlap{ Structured(nA, xA, vA, 1), Structured(nB, xB, vB, 1) };
  overlap[1].Block = 1;
  const RefractedRayTracer tOne = BuildTracer(one, n0), tTwo = BuildTracer(two, n0),
                           tOverlap = BuildTracer(overlap, n0);
  EXPECT_EQ(tTwo.GetNumberOfBoundaryFaces(), tOne.GetNumberOfBoundaryFaces());
  EXPECT_EQ(tTwo.GetNumberOfJumpFaces(), 0);
  const double rays[][2] = { { 1.93, 0.7 }, { 1.97, 1.31 }, { 2.2, 0.9 }, { 0.5, 0.5 }, { 3.6, 1.5 } };
  for (const auto& r : rays)
  {
    SCOPED_TRACE("s = " + std::to_string(r[0]));
    const RefractedRay a = TraceOne(tOne, r[0], r[1]);
    const RefractedRay b = TraceOne(tTwo, r[0], r[1]);
    const RefractedRay c = TraceOne(tOverlap, r[0], r[1]);
    ASSERT_EQ(a.Status, RayStatus::Passed);
    ASSERT_EQ(b.Status, RayStatus::Passed);
    ASSERT_EQ(c.Status, RayStatus::Passed);
    EXPECT_EQ(b.Tets, a.Tets);
    // Shared interface: the same tets, the same path (measured: the same bits; 1e-14
    // allows a different order of the same sums). Overlap: another decomposition of the
    // same linear field, the same analytic curve, rounding over other pieces and one
    // index "jump" of rounding size (measured at most 8.9e-16): 1e-13.
    for (int i = 0; i < 3; ++i)
    {
      EXPECT_NEAR(b.Exit[i], a.Exit[i], 1e-14);
      EXPECT_NEAR(b.Direction[i], a.Direction[i], 1e-14);
      EXPECT_NEAR(c.Exit[i], a.Exit[i], 1e-13);
      EXPECT_NEAR(c.Direction[i], a.Direction[i], 1e-13);
    }
    EXPECT_NEAR(b.PathExcess, a.PathExcess, 1e-14);
    EXPECT_NEAR(c.PathExcess, a.PathExcess, 1e-13);
    EXPECT_NEAR(c.LengthExcess, a.LengthExcess, 1e-13);
  }
  // The first two rays cross x = 2 (bent towards +s by the gradient).
  EXPECT_GT(TraceOne(tOne, 1.93, 0.7).Exit[0], 2.02);
}

TEST(RefractedRays, RayLeavesThroughAHoleAndReenters)
{
  // 4^3 unit cells with dn = 0.01 per cell, the cell (1, 1, 1) blanked. Vertical rays meet
  // the horizontal faces at normal incidence: unbent, the path excess is dn times the
  // length inside cells (3 through the hole, 4 elsewhere).
  const int n[3] = { 5, 5, 5 };
  const std::vector<double> x = Lattice(n, Box{ { 0, 0, 0 }, { 4, 4, 4 } });
  const std::vector<double> dn(64, 0.01);
  std::vector<std::uint8_t> skip(64, 0);
  skip[1 + 4 * (1 + 4 * 1)] = 1;
  Mesh m = Structured(n, x, dn, 1);
  m.PointValues = nullptr;
  m.CellValues = dn.data();
  m.CellSkip = skip.data();
  std::vector<Mesh> meshes{ m };
  const RefractedRayTracer tracer = BuildTracer(meshes, 1.0);
  EXPECT_EQ(tracer.GetNumberOfSkippedCells(), 1);
  EXPECT_EQ(tracer.GetNumberOfTets(), 12 * 63);
  const RefractedRay hole = TraceOne(tracer, 1.3, 1.6);
  const RefractedRay full = TraceOne(tracer, 2.3, 1.6);
  ASSERT_EQ(hole.Status, RayStatus::Passed);
  ASSERT_EQ(full.Status, RayStatus::Passed);
  EXPECT_NEAR(hole.PathExcess, 0.03, 1e-15);
  EXPECT_NEAR(full.PathExcess, 0.04, 1e-15);
  EXPECT_EQ(hole.Direction[2], -1.0);
  EXPECT_EQ(hole.Exit[0], 1.3);
  EXPECT_EQ(hole.LengthExcess, 0.0);
  EXPECT_LT(hole.Tets, full.Tets);

  // With a gradient the ray leaves the data at an angle and re-enters bent back: an
  // oblique hole (a skipped cell in a linear point field) against the same ray traced in
  // the linear field where the hole holds n0 instead. Only the path inside cells counts.
  const int nf[3] = { 5, 5, 5 };
  std::vector<double> lin(x.size() / 3);
  for (std::size_t p = 0; p < lin.size(); ++p)
    lin[p] = 0.05 * x[3 * p];
  Mesh lm = Structured(nf, x, lin, 1);
  lm.CellSkip = skip.data();
  std::vector<Mesh> holed{ lm };
  const RefractedRayTracer tHoled = BuildTracer(holed, 1.0);
  const RefractedRay bent = TraceOne(tHoled, 1.45, 1.5);
  ASSERT_EQ(bent.Status, RayStatus::Passed);
  EXPECT_GT(bent.Tets, 0);
  // Through the hole the ray is straight: its direction at the exit differs from the
  // hole-free trace, and the path excess is smaller (no excess over the hole's length).
  Mesh whole = Structured(nf, x, lin, 1);
  std::vector<Mesh> filled{ whole };
  const RefractedRayTracer tFilled = BuildTracer(filled, 1.0);
  const RefractedRay straight = TraceOne(tFilled, 1.45, 1.5);
  EXPECT_LT(bent.PathExcess, straight.PathExcess - 0.05);
  EXPECT_GT(bent.Tets + 12, straight.Tets / 2);
}

// Rays lying in the diagonal planes of hexahedra (the planes through a vertical edge and
// the centroid, faces of the tets) in a strong smooth field. Where both tets beside such a
// face bend the ray back to it (a ridge of the interpolant), bounces would shrink without
// end; they become slides along the face. No ray may be stuck. Each is compared with the
// rays moved off the plane by 1e-9 on either side: where the ridge face ends, a ray goes on
// into one of the tets beside the face's edge (the off-plane rays as the phase of their
// oscillation has it), and the paths then differ by about the jump of the interpolant's
// gradient times a cell (measured up to 2.5e-3 against deflections of 5e-2): the in-plane
// ray must agree with the nearer of the two within 5e-3, and cost at most twice their tets.
TEST(RefractedRays, RaysInFacePlanesAreNotStuck)
{
  const int n[3] = { 9, 9, 9 };
  const std::vector<double> x = Lattice(n, Box{ { -1, -1, -1 }, { 1, 1, 1 } });
  std::vector<double> dn(x.size() / 3);
  for (std::size_t p = 0; p < dn.size(); ++p)
  {
    const double r2 = x[3 * p] * x[3 * p] + x[3 * p + 1] * x[3 * p + 1] + x[3 * p + 2] * x[3 * p + 2];
    dn[p] = 0.2 * std::exp(-r2 / 0.3);
  }
  std::vector<Mesh> meshes{ Structured(n, x, dn, 1) };
  const RefractedRayTracer tracer = BuildTracer(meshes, 1.0);
  int traced = 0;
  double worst = 0.0;
  for (int i = 1; i < 7; ++i)
    for (int j = 1; j < 7; ++j)
      for (const double u : { 0.03, 0.07, 0.11 })
      {
        const double s = -1 + 0.25 * i + u, t = -1 + 0.25 * j + u;
        const RefractedRay ray = TraceOne(tracer, s, t);
        const RefractedRay left = TraceOne(tracer, s + 1e-9, t - 1e-9);
        const RefractedRay right = TraceOne(tracer, s - 1e-9, t + 1e-9);
        SCOPED_TRACE("s = " + std::to_string(s) + " t = " + std::to_string(t));
        ASSERT_EQ(ray.Status, RayStatus::Passed);
        ASSERT_EQ(left.Status, RayStatus::Passed);
        ASSERT_EQ(right.Status, RayStatus::Passed);
        double dl = 0, dr = 0;
        for (int c = 0; c < 3; ++c)
        {
          dl = std::max(dl, std::fabs(ray.Direction[c] - left.Direction[c]));
          dr = std::max(dr, std::fabs(ray.Direction[c] - right.Direction[c]));
        }
        EXPECT_LT(std::min(dl, dr), 5e-3);
        EXPECT_LE(ray.Tets, 2 * std::max(left.Tets, right.Tets));
        worst = std::max(worst, std::min(dl, dr));
        ++traced;
      }
  EXPECT_EQ(traced, 108);
  std::printf("Rays in face planes: largest difference from the nearer off-plane ray %.2e\n", worst);
}

// The filter's image data: 41^3 points over [-1, 1]^3 at -1 + 0.05 i (origin + i spacing,
// as VTK computes them), seen along (0, 0, -1) (view coordinates s = x, t = y, z = -z),
// the quad diagonals chosen from the world coordinates (ChooseDiagonals, the filter's
// quantum). Rays on the lattice s, t = -0.8 + 0.05 a run exactly along vertical edges, in
// the face planes x = s and y = t, through a vertex at every layer.
struct ImageDataScene
{
  static constexpr int Points = 41;
  int N[3] = { Points, Points, Points };
  std::vector<double> World, View;
  std::vector<std::uint8_t> Diagonals;
  ImageDataScene()
  {
    for (int k = 0; k < Points; ++k)
      for (int j = 0; j < Points; ++j)
        for (int i = 0; i < Points; ++i)
        {
          const double w[3] = { -1.0 + i * 0.05, -1.0 + j * 0.05, -1.0 + k * 0.05 };
          this->World.insert(this->World.end(), { w[0], w[1], w[2] });
          this->View.insert(this->View.end(), { w[0], w[1], -w[2] });
        }
    const double quantum = RefractedRayTracer::DiagonalQuantumFor(2.0);
    const int cells = (Points - 1) * (Points - 1) * (Points - 1);
    for (int c = 0; c < cells; ++c)
    {
      std::int64_t ids[8];
      flowimaging::StructuredHexPoints(this->N, c, ids);
      const double* p[8];
      for (int v = 0; v < 8; ++v)
        p[v] = &this->World[std::size_t(3 * ids[v])];
      this->Diagonals.push_back(
        std::uint8_t(flowimaging::ChooseDiagonals(CellKind::Hexahedron, p, quantum)));
    }
  }
  Mesh Make(const std::vector<double>& dn) const
  {
    Mesh m = Structured(this->N, this->View, dn, 1);
    m.CellDiagonals = this->Diagonals.data();
    return m;
  }
  static double Lattice(int a) { return -0.8 + a * 0.05; }
};

// A weak Gaussian (the filter's phantom: dn = K / 2 exp(-|x|^2 / 0.09), n0 = 1 + K) on the
// image data, traced along the lattice: every ray runs down a vertical edge, in the face
// planes x = s and y = t, through a vertex at every layer. The planes x = 0 and y = 0 are
// ridges of the interpolant (the tetrahedra coned to the cells' centroids on both sides
// bend a ray back to them) and their line x = y = 0 a ridge line: rays there were handed
// between the tetrahedra around an edge without end. No ray may be stuck, and each must
// leave about as the ray moved off its edge by (1e-9, 1e-9) does. Not to rounding: at an
// edge the interpolant's gradient takes a different value in each tetrahedron around it,
// so the exit direction of the piecewise linear field jumps across lattice lines (rays
// on either side of x = -0.05 at t = 0.4 leave 4.4e-6 apart however close to it), and the
// moved rays lie in the diagonal planes x - y = s - t, faces of the tetrahedra as well.
// Measured: differences of 6.7e-5 of the largest deflection (median), 3.3e-4 (90 %), at
// most 2.9e-2, about the jump of the gradient times a cell; at most 5.3 times the moved
// rays' tetrahedra (slides along ridge lines end at each vertex).
TEST(RefractedRays, ImageDataLatticeRaysInAGaussianAreNotStuck)
{
  const double K = 2.26e-4;
  const ImageDataScene scene;
  std::vector<double> dn(scene.World.size() / 3);
  for (std::size_t p = 0; p < dn.size(); ++p)
  {
    const double* w = &scene.World[3 * p];
    dn[p] = K * 0.5 * std::exp(-(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) / 0.09);
  }
  std::vector<Mesh> meshes{ scene.Make(dn) };
  const RefractedRayTracer tracer = BuildTracer(meshes, 1.0 + K);
  EXPECT_EQ(tracer.GetNumberOfTets(), 12 * 40 * 40 * 40);
  const int rays = 33;
  std::vector<RefractedRay> on(rays * rays), off(rays * rays);
  int stuck = 0;
  double largest = 0.0;
  for (int a = 0; a < rays; ++a)
    for (int b = 0; b < rays; ++b)
    {
      const double s = ImageDataScene::Lattice(a), t = ImageDataScene::Lattice(b);
      RefractedRay& ray = on[std::size_t(a * rays + b)];
      RefractedRay& moved = off[std::size_t(a * rays + b)];
      tracer.Trace(s, t, ray);
      tracer.Trace(s + 1e-9, t + 1e-9, moved);
      stuck += ray.Status == RayStatus::Stuck ? 1 : 0;
      stuck += moved.Status == RayStatus::Stuck ? 1 : 0;
      largest = std::max(largest, std::hypot(moved.Direction[0], moved.Direction[1]));
    }
  EXPECT_EQ(stuck, 0);
  EXPECT_GT(largest, 1e-4);
  std::vector<double> differences;
  for (int a = 0; a < rays; ++a)
    for (int b = 0; b < rays; ++b)
    {
      const RefractedRay& ray = on[std::size_t(a * rays + b)];
      const RefractedRay& moved = off[std::size_t(a * rays + b)];
      SCOPED_TRACE("s = " + std::to_string(ImageDataScene::Lattice(a)) +
        " t = " + std::to_string(ImageDataScene::Lattice(b)));
      EXPECT_EQ(ray.Status, RayStatus::Passed);
      EXPECT_EQ(moved.Status, RayStatus::Passed);
      double e = 0.0;
      for (int c = 0; c < 3; ++c)
        e = std::max(e, std::fabs(ray.Direction[c] - moved.Direction[c]));
      EXPECT_LT(e, 0.05 * largest);
      EXPECT_LE(ray.Tets, 8 * moved.Tets);
      differences.push_back(e / largest);
    }
  std::sort(differences.begin(), differences.end());
  const double median = differences[differences.size() / 2];
  std::printf("Image-data Gaussian: largest deflection %.3e; lattice rays against the moved ones: "
              "median %.2e, 90 %% %.2e, largest %.2e of it\n",
    largest, median, differences[differences.size() * 9 / 10], differences.back());
  EXPECT_LT(median, 1e-3);
}

// A linear field dn = G t on the same image data, exact for the interpolant: rays on the
// lattice (in the face planes x = s, which the gradient keeps them in, along edges and
// through vertices) and moved off it by (1e-9, 1e-9) follow the closed form of test 1 to
// rounding (measured: directions within 6.1e-16; normals of faces holding the gradient
// that are rounding must not count as curvature).
TEST(RefractedRays, ImageDataLatticeRaysInALinearFieldMatchClosedForm)
{
  const double n0 = 1.0, G = 0.05;
  const ImageDataScene scene;
  std::vector<double> dn(scene.World.size() / 3);
  for (std::size_t p = 0; p < dn.size(); ++p)
    dn[p] = G * scene.View[3 * p + 1];
  std::vector<Mesh> meshes{ scene.Make(dn) };
  const RefractedRayTracer tracer = BuildTracer(meshes, n0);
  const double q[3] = { 0, 1, 0 }, c[3] = { 0, 0, 0 };
  const int rays = 33;
  double worst = 0.0;
  for (int a = 0; a < rays; ++a)
    for (int b = 0; b < rays; ++b)
      for (const double shift : { 0.0, 1e-9 })
      {
        const double s = ImageDataScene::Lattice(a) + shift, t = ImageDataScene::Lattice(b) + shift;
        const RefractedRay ray = TraceOne(tracer, s, t);
        SCOPED_TRACE("s = " + std::to_string(s) + " t = " + std::to_string(t));
        ASSERT_EQ(ray.Status, RayStatus::Passed);
        const SlabReference ref =
          UniformSlab(n0, G, q, c, -1.0, 1.0, s, t, tracer.GetZExit(), tracer.GetZEntry());
        for (int i = 0; i < 3; ++i)
        {
          EXPECT_NEAR(ray.Direction[i], ref.Direction[i], 1e-13);
          worst = std::max(worst, std::fabs(ray.Direction[i] - ref.Direction[i]));
        }
        EXPECT_GT(ref.Direction[1], 0.05);
      }
  std::printf("Image-data linear field: largest direction error %.2e\n", worst);
}

// ---- 6. Purity ----------------------------------------------------------------------------

bool SameBits(const RefractedRay& a, const RefractedRay& b)
{
  return std::memcmp(a.Exit, b.Exit, sizeof a.Exit) == 0 &&
    std::memcmp(a.Direction, b.Direction, sizeof a.Direction) == 0 &&
    std::memcmp(&a.PathExcess, &b.PathExcess, sizeof(double)) == 0 &&
    std::memcmp(&a.LengthExcess, &b.LengthExcess, sizeof(double)) == 0 &&
    std::memcmp(&a.MaxDrift, &b.MaxDrift, sizeof(double)) == 0 && a.Tets == b.Tets && a.Status == b.Status;
}

TEST(RefractedRays, TracesDoNotDependOnOrderOrThreads)
{
  const int n[3] = { 11, 11, 11 };
  const std::vector<double> x = Lattice(n, Box{ { -1, -1, -1 }, { 1, 1, 1 } }, 0.05);
  std::vector<double> dn(x.size() / 3);
  for (std::size_t p = 0; p < dn.size(); ++p)
  {
    const double r2 = x[3 * p] * x[3 * p] + x[3 * p + 1] * x[3 * p + 1] + x[3 * p + 2] * x[3 * p + 2];
    dn[p] = 0.2 * std::exp(-r2 / 0.2);
  }
  std::vector<Mesh> meshes{ Structured(n, x, dn, 1) };
  const RefractedRayTracer serial = BuildTracer(meshes, 1.0);
  // Build on four threads, in small ranges.
  flowimaging::RangeRunner threads = [](std::int64_t count, std::int64_t,
                                       const std::function<void(std::int64_t, std::int64_t)>& fn) {
    std::vector<std::thread> pool;
    const std::int64_t chunk = 97;
    for (int w = 0; w < 4; ++w)
      pool.emplace_back([&, w] {
        for (std::int64_t b = w * chunk; b < count; b += 4 * chunk)
          fn(b, std::min(count, b + chunk));
      });
    for (std::thread& th : pool)
      th.join();
  };
  RefractedRayTracer parallel(meshes, 1.0);
  std::string error;
  ASSERT_TRUE(parallel.Build(threads, &error)) << error;
  std::vector<std::array<double, 2>> rays;
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < 24; ++j)
      rays.push_back({ -1.1 + 2.2 * (i + 0.37) / 24, -1.1 + 2.2 * (j + 0.61) / 24 });
  std::vector<RefractedRay> forward(rays.size()), backward(rays.size()), threaded(rays.size());
  for (std::size_t r = 0; r < rays.size(); ++r)
    serial.Trace(rays[r][0], rays[r][1], forward[r]);
  for (std::size_t r = rays.size(); r-- > 0;)
    serial.Trace(rays[r][0], rays[r][1], backward[r]);
  {
    std::vector<std::thread> pool;
    for (int w = 0; w < 3; ++w)
      pool.emplace_back([&, w] {
        for (std::size_t r = std::size_t(w); r < rays.size(); r += 3)
          parallel.Trace(rays[r][0], rays[r][1], threaded[r]);
      });
    for (std::thread& th : pool)
      th.join();
  }
  int bent = 0;
  for (std::size_t r = 0; r < rays.size(); ++r)
  {
    EXPECT_TRUE(SameBits(forward[r], backward[r])) << r;
    EXPECT_TRUE(SameBits(forward[r], threaded[r])) << r;
    EXPECT_NE(forward[r].Status, RayStatus::Stuck);
    bent += forward[r].MaxDrift > 1e-4 ? 1 : 0;
  }
  EXPECT_GT(bent, 100);
}

// The costs the header states, on 40^3 warped hexahedra (768000 tetrahedra) in a Gaussian
// of the filter's strength: the memory per tetrahedron (asserted: at most 100 bytes), the
// Build time (serial and on two threads) and the CPU time per tetrahedron crossed (printed;
// timings assert nothing).
TEST(RefractedRays, CostsOnHexahedra)
{
  const int n[3] = { 41, 41, 41 };
  const std::vector<double> x = Lattice(n, Box{ { -1, -1, -1 }, { 1, 1, 1 } }, 0.05);
  std::vector<double> dn(x.size() / 3);
  for (std::size_t p = 0; p < dn.size(); ++p)
  {
    const double r2 = x[3 * p] * x[3 * p] + x[3 * p + 1] * x[3 * p + 1] + x[3 * p + 2] * x[3 * p + 2];
    dn[p] = 2.26e-4 * std::exp(-r2 / 0.2);
  }
  std::vector<Mesh> meshes{ Structured(n, x, dn, 1) };
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a) {
    return std::chrono::duration<double>(Clock::now() - a).count();
  };
  const Clock::time_point t0 = Clock::now();
  const RefractedRayTracer tracer = BuildTracer(meshes, 1.0);
  const double serial = seconds(t0);
  flowimaging::RangeRunner two = [](std::int64_t count, std::int64_t grain,
                                   const std::function<void(std::int64_t, std::int64_t)>& fn) {
    std::vector<std::thread> pool;
    const std::int64_t chunk = std::max<std::int64_t>(grain, (count + 1) / 2);
    for (int w = 0; w < 2; ++w)
      pool.emplace_back([&, w] {
        for (std::int64_t b = w * chunk; b < count; b += 2 * chunk)
          fn(b, std::min(count, b + chunk));
      });
    for (std::thread& th : pool)
      th.join();
  };
  RefractedRayTracer threaded(meshes, 1.0);
  std::string error;
  const Clock::time_point t1 = Clock::now();
  ASSERT_TRUE(threaded.Build(two, &error)) << error;
  const double parallel = seconds(t1);
  const double bytes = double(tracer.GetMemoryBytes()) / double(tracer.GetNumberOfTets());
  EXPECT_LE(bytes, 100.0);
  const int rays = 160;
  std::int64_t crossed = 0;
  const std::clock_t c0 = std::clock();
  for (int a = 0; a < rays; ++a)
    for (int b = 0; b < rays; ++b)
    {
      RefractedRay ray;
      tracer.Trace(-0.9 + 1.8 * (a + 0.37) / rays, -0.9 + 1.8 * (b + 0.61) / rays, ray);
      crossed += ray.Tets;
      EXPECT_NE(ray.Status, RayStatus::Stuck);
    }
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("40^3 hexahedra, %lld tetrahedra: %.1f bytes per tetrahedron, Build %.3f s serial, "
              "%.3f s on 2 threads; %.1f tetrahedra per ray, %.1f ns per crossing\n",
    static_cast<long long>(tracer.GetNumberOfTets()), bytes, serial, parallel,
    double(crossed) / (rays * rays), 1e9 * cpu / double(crossed));
}

} // namespace
