// Extremes: numerical stability of the core far from the origin, at tiny and huge scales,
// along very long rays, through cells over six decades of size, and on random (also nearly
// degenerate) cells and meshes. Each tolerance is derived from the rounding of the inputs
// it is about (comments at each check); the looser goal is quoted beside it.
#include "CellChords.h"
#include "Derivatives.h"
#include "ImagePlane.h"
#include "RayIntegration.h"
#include "CoreTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

using flowimaging::CellKind;
using flowimaging::CellTets;
using flowimaging::DecomposeCell;
using flowimaging::ImagePlane;
using flowimaging::IntegrationCounts;
using flowimaging::Mesh;
using flowimaging::RayIntegrator;
using flowimaging::StructuredGradient;
using flowimaging::TetChord;

namespace
{
using flowimaging_test::Box;
using flowimaging_test::Integrate;
using flowimaging_test::kPi;
using flowimaging_test::Slab;
using flowimaging_test::Structured;
using flowimaging_test::ToView;
constexpr double kEps = std::numeric_limits<double>::epsilon(); // 2^-52


std::size_t Index(const int n[3], int i, int j, int k)
{
  return i + std::size_t(n[0]) * (j + std::size_t(n[1]) * k);
}

// n[0] x n[1] x n[2] lattice over `box`, displaced in the interior by a smooth warp that
// vanishes on the boundary (the union of the cells is exactly the box; faces are not
// planar).
std::vector<double> WarpedLattice(const int n[3], const Box& box, double warp)
{
  std::vector<double> x(3 * std::size_t(n[0]) * n[1] * n[2]);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        const double xi[3] = { double(i) / (n[0] - 1), double(j) / (n[1] - 1),
          double(k) / (n[2] - 1) };
        const std::size_t p = Index(n, i, j, k);
        const bool interior =
          i > 0 && i < n[0] - 1 && j > 0 && j < n[1] - 1 && k > 0 && k < n[2] - 1;
        const double bump = std::sin(kPi * xi[0]) * std::sin(kPi * xi[1]) * std::sin(kPi * xi[2]);
        for (int c = 0; c < 3; ++c)
        {
          const double size = box.Hi[c] - box.Lo[c];
          x[3 * p + c] = box.Lo[c] + size * xi[c];
          if (interior)
            x[3 * p + c] += warp * size * bump * std::cos(2 * kPi * xi[(c + 1) % 3] + 1.3 * c);
        }
      }
  return x;
}



using Explicit = flowimaging_test::ExplicitCells;

double SixVolume(const double* a, const double* b, const double* c, const double* d)
{
  const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double w[3] = { d[0] - a[0], d[1] - a[1], d[2] - a[2] };
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
    u[2] * (v[0] * w[1] - v[1] * w[0]);
}

// The six Kuhn tets of every lattice cube (conforming on any lattice, planar faces or
// not), each positively oriented when the lattice is right-handed and not folded.
Explicit KuhnTets(const int n[3])
{
  Explicit u;
  const int axes[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
    { 2, 1, 0 } };
  for (int k = 0; k + 1 < n[2]; ++k)
    for (int j = 0; j + 1 < n[1]; ++j)
      for (int i = 0; i + 1 < n[0]; ++i)
      {
        std::int64_t b[8];
        for (int c = 0; c < 8; ++c)
          b[c] = std::int64_t(Index(n, i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2)));
        for (const auto& a : axes)
        {
          const int b0 = 1 << a[0], b1 = b0 | (1 << a[1]);
          // Orientation of (e_a, e_a + e_b, 1): even permutations positive.
          const bool even = (a[0] == 0 && a[1] == 1) || (a[0] == 1 && a[1] == 2) ||
            (a[0] == 2 && a[1] == 0);
          if (even)
            u.Add(CellKind::Tetra, { b[0], b[b0], b[b1], b[7] });
          else
            u.Add(CellKind::Tetra, { b[0], b[b1], b[b0], b[7] });
        }
      }
  return u;
}


// Quantities per point: 1 and a linear field in coordinates relative to `origin` (so that
// a translated copy of the object carries the same values).
constexpr double kA = 0.75;
constexpr double kG[3] = { 0.5, -1.25, 2.0 };
double Linear(const double* x, const double* origin)
{
  return kA + kG[0] * (x[0] - origin[0]) + kG[1] * (x[1] - origin[1]) + kG[2] * (x[2] - origin[2]);
}
std::vector<double> OneAndLinear(const std::vector<double>& world, const double origin[3])
{
  std::vector<double> v(2 * (world.size() / 3));
  for (std::size_t p = 0; p < world.size() / 3; ++p)
  {
    v[2 * p] = 1.0;
    v[2 * p + 1] = Linear(&world[3 * p], origin);
  }
  return v;
}

// Path length and linear-field integral of every pixel's ray through `box`.
void BoxImage(const ImagePlane& plane, const Box& box, const double origin[3],
  std::vector<double>& expected, int* inside = nullptr)
{
  expected.assign(2 * std::size_t(plane.GetNx()) * plane.GetNy(), 0.0);
  int hits = 0;
  for (int j = 0; j < plane.GetNy(); ++j)
    for (int i = 0; i < plane.GetNx(); ++i)
    {
      double o[3];
      for (int c = 0; c < 3; ++c)
        o[c] = plane.Center()[c] + plane.PixelS(i) * plane.Right()[c] +
          plane.PixelT(j) * plane.Up()[c];
      double z0, z1;
      if (!Slab(box, o, plane.Direction(), z0, z1))
        continue;
      double mid[3];
      for (int c = 0; c < 3; ++c)
        mid[c] = o[c] + 0.5 * (z0 + z1) * plane.Direction()[c];
      const std::size_t p = 2 * (std::size_t(j) * plane.GetNx() + i);
      expected[p] = z1 - z0;
      expected[p + 1] = (z1 - z0) * Linear(mid, origin);
      ++hits;
    }
  if (inside)
    *inside = hits;
}

// max |a - b| / max |b| over quantity q of interleaved images (nq quantities).
double MaxRelDiff(const std::vector<double>& a, const std::vector<double>& b, int nq, int q,
  double scaleA = 1.0)
{
  double num = 0.0, den = 0.0;
  for (std::size_t p = q; p < b.size(); p += nq)
  {
    if (!std::isfinite(a[p]))
      return std::numeric_limits<double>::infinity();
    num = std::max(num, std::fabs(a[p] * scaleA - b[p]));
    den = std::max(den, std::fabs(b[p]));
  }
  return den > 0 ? num / den : num;
}

void RandomView(std::mt19937& rng, double d[3], double up[3])
{
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int k = 0; k < 3; ++k)
  {
    d[k] = uni(rng);
    up[k] = uni(rng);
  }
}

const Box kBox = { { -1.0, -0.8, -0.5 }, { 1.2, 0.9, 0.7 } };
const int kDims[3] = { 12, 10, 9 };
} // namespace

// ---- 1. Far from the origin, tiny and huge scales -----------------------------------

TEST(Extremes, TranslationByOneMillionGivesTheSameImage)
{
  // The same warped object, its linear field attached to it, translated by 1e6 along each
  // axis, with the image centre translated alike. World coordinates near 1e6 carry an
  // absolute rounding of half an ulp, 2^-34 ~ 5.8e-11; the view coordinates (x - c).u
  // therefore move by at most ~3e-10 (two roundings and the dot product), i.e. ~1.5e-10
  // of the object's size 2. Chords and the linear integral move by a few times that:
  // tolerance 1e-8 relative (the goal is 1e-6).
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  const double origin[3] = { 0, 0, 0 };
  const std::vector<double> values = OneAndLinear(world, origin);
  std::mt19937 rng(1001);
  double worst = 0.0;
  const double shifts[2][3] = { { 1e6, 1e6, 1e6 }, { -1e6, 1e6, -1e6 } };
  for (const auto& shift : shifts)
  {
    std::vector<double> moved(world);
    for (std::size_t p = 0; p < moved.size(); ++p)
      moved[p] += shift[p % 3];
    for (int trial = 0; trial < 5; ++trial)
    {
      double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 };
      if (trial > 0)
        RandomView(rng, d, up);
      std::uniform_real_distribution<double> uni(-0.1, 0.1);
      const double c0[3] = { uni(rng), uni(rng), uni(rng) };
      const double c1[3] = { c0[0] + shift[0], c0[1] + shift[1], c0[2] + shift[2] };
      ImagePlane p0, p1;
      ASSERT_TRUE(p0.SetView(d, up, c0, nullptr));
      ASSERT_TRUE(p1.SetView(d, up, c1, nullptr));
      const double b[6] = { kBox.Lo[0], kBox.Hi[0], kBox.Lo[1], kBox.Hi[1], kBox.Lo[2], kBox.Hi[2] };
      double w, h;
      p0.FitBounds(b, &w, &h);
      ASSERT_TRUE(p0.SetImage(1.05 * w, 1.05 * h, 41, 37, nullptr));
      ASSERT_TRUE(p1.SetImage(1.05 * w, 1.05 * h, 41, 37, nullptr));
      const auto v0 = ToView(p0, world), v1 = ToView(p1, moved);
      const auto i0 = Integrate(p0, { Structured(kDims, v0, values, 2) }, 2, 3);
      const auto i1 = Integrate(p1, { Structured(kDims, v1, values, 2) }, 2, 4);
      for (int q = 0; q < 2; ++q)
      {
        const double e = MaxRelDiff(i1, i0, 2, q);
        worst = std::max(worst, e);
        EXPECT_LE(e, 1e-8) << "quantity " << q << " trial " << trial;
      }
      // And against the closed form of the translated box (no loss of the object).
      std::vector<double> expected;
      Box movedBox = kBox;
      for (int c = 0; c < 3; ++c)
      {
        movedBox.Lo[c] += shift[c];
        movedBox.Hi[c] += shift[c];
      }
      int inside = 0;
      BoxImage(p1, movedBox, shift, expected, &inside);
      EXPECT_GT(inside, 41 * 37 / 4);
      for (int q = 0; q < 2; ++q)
        EXPECT_LE(MaxRelDiff(i1, expected, 2, q), 1e-8) << "closed form, quantity " << q;
    }
  }
  std::cout << "[ measured ] translation by 1e6: max relative image difference " << worst
            << std::endl;
}

TEST(Extremes, TranslatedFieldSpaceGradientsAreUnchanged)
{
  // Field-space gradients are taken in view coordinates (relative to the image centre),
  // so a translated grid must give the same gradients and Laplacians. Quadratic field
  // f = x^2 - 2 y z + 0.5 z^2 + x y in object coordinates. Point positions move by
  // ~3e-10 (above) against spacings of ~0.2: differences of coordinates carry 1.5e-9
  // relative error, second differences twice that: tolerance 1e-7 relative to the largest
  // value (the Laplacian uses the gradient of the gradient).
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  auto field = [](const double* x) {
    return x[0] * x[0] - 2 * x[1] * x[2] + 0.5 * x[2] * x[2] + x[0] * x[1];
  };
  const std::int64_t np = std::int64_t(world.size() / 3);
  std::vector<double> f(np);
  for (std::int64_t p = 0; p < np; ++p)
    f[p] = field(&world[3 * p]);
  const double shift[3] = { 1e6, -1e6, 1e6 };
  std::vector<double> moved(world);
  for (std::size_t p = 0; p < moved.size(); ++p)
    moved[p] += shift[p % 3];
  std::mt19937 rng(1002);
  double d[3], up[3];
  RandomView(rng, d, up);
  const double c0[3] = { 0.05, -0.02, 0.01 };
  const double c1[3] = { c0[0] + shift[0], c0[1] + shift[1], c0[2] + shift[2] };
  ImagePlane p0, p1;
  ASSERT_TRUE(p0.SetView(d, up, c0, nullptr));
  ASSERT_TRUE(p1.SetView(d, up, c1, nullptr));
  const auto v0 = ToView(p0, world), v1 = ToView(p1, moved);
  std::vector<double> g0(3 * np), g1(3 * np), h0(3 * np), h1(3 * np);
  EXPECT_EQ(StructuredGradient(kDims, v0.data(), f.data(), 1, 0, g0.data(), 3, 0), 0);
  EXPECT_EQ(StructuredGradient(kDims, v1.data(), f.data(), 1, 0, g1.data(), 3, 0), 0);
  EXPECT_EQ(StructuredGradient(kDims, v0.data(), g0.data(), 3, 0, h0.data(), 3, 0), 0);
  EXPECT_EQ(StructuredGradient(kDims, v1.data(), g1.data(), 3, 0, h1.data(), 3, 0), 0);
  const double eg = MaxRelDiff(g1, g0, 1, 0), eh = MaxRelDiff(h1, h0, 1, 0);
  EXPECT_LE(eg, 1e-7);
  EXPECT_LE(eh, 1e-7);
  std::cout << "[ measured ] translation by 1e6: gradient " << eg << ", second derivative " << eh
            << std::endl;
}

TEST(Extremes, ScaledCoordinatesScaleTheImageExactly)
{
  // Coordinates, image centre and image size multiplied by a: every chord and every
  // integral of (unchanged) point values scales by a. For a = 1e-6 and 1e6 each scaled
  // coordinate carries one relative rounding (eps/2); nothing else changes, so images
  // agree to a few eps relative: tolerance 1e-12 (the goal is 1e-9). Gradients scale
  // by 1/a and second derivatives by 1/a^2, to the same tolerance. For powers of two
  // (2^-20, 2^20, 2^-60, 2^60) every operation of the core is exact under the scaling
  // (no absolute threshold anywhere): images and gradients must be bitwise a times,
  // resp. 1/a times, the unscaled ones.
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  const double origin[3] = { 0, 0, 0 };
  const std::vector<double> values = OneAndLinear(world, origin);
  const std::int64_t np = std::int64_t(world.size() / 3);
  std::vector<double> f(np);
  for (std::int64_t p = 0; p < np; ++p)
  {
    const double* x = &world[3 * p];
    f[p] = std::exp(-(x[0] * x[0] + 2 * x[1] * x[1] + 0.5 * x[2] * x[2]));
  }
  std::mt19937 rng(1003);
  double worst = 0.0;
  for (int trial = 0; trial < 3; ++trial)
  {
    double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 };
    if (trial > 0)
      RandomView(rng, d, up);
    const double c0[3] = { 0.03, -0.07, 0.02 };
    ImagePlane p0;
    ASSERT_TRUE(p0.SetView(d, up, c0, nullptr));
    ASSERT_TRUE(p0.SetImage(2.9, 2.7, 39, 35, nullptr));
    const auto v0 = ToView(p0, world);
    const auto i0 = Integrate(p0, { Structured(kDims, v0, values, 2) }, 2, 2);
    std::vector<double> g0(3 * np), h0(3 * np);
    StructuredGradient(kDims, v0.data(), f.data(), 1, 0, g0.data(), 3, 0);
    StructuredGradient(kDims, v0.data(), g0.data(), 3, 1, h0.data(), 3, 0);
    for (const double a : { 1e-6, 1e6, std::ldexp(1.0, -20), std::ldexp(1.0, 20),
           std::ldexp(1.0, -60), std::ldexp(1.0, 60) })
    {
      int exponent = 0;
      const bool power = std::frexp(a, &exponent) == 0.5;
      std::vector<double> scaled(world);
      for (double& x : scaled)
        x *= a;
      const double c1[3] = { a * c0[0], a * c0[1], a * c0[2] };
      ImagePlane p1;
      ASSERT_TRUE(p1.SetView(d, up, c1, nullptr));
      ASSERT_TRUE(p1.SetImage(a * 2.9, a * 2.7, 39, 35, nullptr));
      const auto v1 = ToView(p1, scaled);
      const auto i1 = Integrate(p1, { Structured(kDims, v1, values, 2) }, 2, 5);
      std::vector<double> g1(3 * np), h1(3 * np);
      EXPECT_EQ(StructuredGradient(kDims, v1.data(), f.data(), 1, 0, g1.data(), 3, 0), 0);
      EXPECT_EQ(StructuredGradient(kDims, v1.data(), g1.data(), 3, 1, h1.data(), 3, 0), 0);
      const std::string what = "a = " + std::to_string(a) + " trial " + std::to_string(trial);
      if (power)
      {
        int wrong = 0;
        for (std::size_t p = 0; p < i0.size(); ++p)
          wrong += i1[p] != a * i0[p];
        for (std::size_t p = 0; p < g0.size(); ++p)
          wrong += (g1[p] != g0[p] / a) + (h1[p] != h0[p] / (a * a));
        EXPECT_EQ(wrong, 0) << "bitwise scaling, " << what;
      }
      else
      {
        for (int q = 0; q < 2; ++q)
        {
          const double e = MaxRelDiff(i1, i0, 2, q, 1.0 / a);
          worst = std::max(worst, e);
          EXPECT_LE(e, 1e-12) << "image quantity " << q << ", " << what;
        }
        const double eg = MaxRelDiff(g1, g0, 1, 0, a), eh = MaxRelDiff(h1, h0, 1, 0, a * a);
        worst = std::max(worst, std::max(eg, eh));
        EXPECT_LE(eg, 1e-12) << "gradient, " << what;
        EXPECT_LE(eh, 1e-12) << "second derivative, " << what;
      }
    }
  }
  std::cout << "[ measured ] scales 1e-6 and 1e6: max relative difference " << worst << std::endl;
}

// ---- 2. A 2e5-cell ray ---------------------------------------------------------------

TEST(Extremes, TwoHundredThousandCellRayHasNoSummationLoss)
{
  // One column of 1 x 1 x 200000 hexahedra (2 x 2 x 200001 points) along the view, a
  // constant value 0.3 and the linear field 0.3 + 0.7 z: OPD = 0.3 x depth and
  // 0.3 depth + 0.35 depth^2. About 6e5 chords of ~1.7e-6 are added per ray; each chord and
  // each addition carries one rounding of eps/2 relative to the running values, so the
  // worst case is ~6e5 eps ~ 1.3e-10 relative and the expected (random-walk) error
  // ~sqrt(6e5) eps ~ 1.7e-13: the goal is 1e-10 relative.
  const int nz = 200000;
  const int n[3] = { 2, 2, nz + 1 };
  // Images (one integration each, every pixel a 2e5-cell ray):
  //  - uniform spacing, 2 x 2 pixels at (-0.5, -0.5), (0, -0.5), (-0.5, 0), (0, 0): a corner
  //    edge, rays in the side faces x = -0.5 and y = -0.5 of every cell (the tie rule
  //    counts them inside), and the axis ray (through every centroid and face-diagonal
  //    crossing);
  //  - random spacing, 3 x 3 generic pixels viewed along +z (reversed traversal).
  struct Shot
  {
    double Dz, Cx, Cy, Size;
    int N;
  };
  const Shot shots[2] = { { -1, -0.25, -0.25, 1.0, 2 }, { 1, 0.0123, -0.0217, 0.9, 3 } };
  double worst = 0.0;
  for (int variant = 0; variant < 2; ++variant)
  {
    // Variant 0: uniform spacing; variant 1: spacings random in [0.5, 1.5] x mean.
    std::vector<double> zs(nz + 1);
    std::mt19937 rng(2000 + variant);
    std::uniform_real_distribution<double> uni(0.5, 1.5);
    zs[0] = 0.0;
    for (int k = 1; k <= nz; ++k)
      zs[k] = variant == 0 ? double(k) / nz : zs[k - 1] + uni(rng) / nz;
    const double depth = zs[nz];
    std::vector<double> world;
    world.reserve(3 * 4 * std::size_t(nz + 1));
    for (int k = 0; k <= nz; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i)
          world.insert(world.end(), { i - 0.5, j - 0.5, zs[k] });
    std::vector<double> values(2 * (world.size() / 3));
    for (std::size_t p = 0; p < world.size() / 3; ++p)
    {
      values[2 * p] = 0.3;
      values[2 * p + 1] = 0.3 + 0.7 * world[3 * p + 2];
    }
    const double exact[2] = { 0.3 * depth, 0.3 * depth + 0.35 * depth * depth };
    {
      const int shot = variant;
      const Shot& sh = shots[shot];
      const double d[3] = { 0, 0, sh.Dz }, up[3] = { 0, 1, 0 };
      const double c[3] = { sh.Cx, sh.Cy, 0.5 * depth };
      ImagePlane plane;
      ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
      ASSERT_TRUE(plane.SetImage(sh.Size, sh.Size, sh.N, sh.N, nullptr));
      const auto view = ToView(plane, world);
      IntegrationCounts counts;
      const auto image = Integrate(plane, { Structured(n, view, values, 2) }, 2, 2, &counts);
      EXPECT_EQ(counts.CellsUsed, nz);
      double err[2] = { 0.0, 0.0 };
      for (int j = 0; j < sh.N; ++j)
        for (int i = 0; i < sh.N; ++i)
        {
          // Every ray of these images lies in the column's half-open cross-section.
          const double* px = &image[2 * (std::size_t(j) * sh.N + i)];
          for (int q = 0; q < 2; ++q)
          {
            const double e = std::fabs(px[q] - exact[q]) / exact[q];
            err[q] = std::max(err[q], e);
            EXPECT_LE(e, 1e-10) << "variant " << variant << " image " << shot << " pixel (" << i
                                << "," << j << ") quantity " << q << ": " << px[q];
          }
        }
      worst = std::max(worst, std::max(err[0], err[1]));
      std::cout << "[ measured ] 2e5-cell rays, variant " << variant << ", image " << shot
                << ": max relative errors " << err[0] << " (constant), " << err[1]
                << " (linear)" << std::endl;
    }
  }
}

// ---- 3. Cells over six decades of size ---------------------------------------------

TEST(Extremes, GeometricStretchingOverSixDecadesIsWatertight)
{
  // Boundary-layer grid: z spacing grows geometrically from 1e-6 at the wall z = -0.5 to
  // 0.1 at z = 0.5 (ratio ~1.11, 110 layers), x and y uniform 0.2, interior points
  // sheared in x by 0.05 z (faces non-planar, union still the box). Oblique and
  // axis-aligned views: every ray's chord sum is the path length through the box and the
  // linear field integrates exactly. Coordinates are O(1), so rounding is ~eps absolute
  // per crossing of ~110 + 10 + 10 cells (x 2-3 tets): tolerance 1e-12 relative.
  // 110 layers, first 1e-6, ratio r with 1e-6 (r^110 - 1) / (r - 1) = 1 (bisection).
  const int layers = 110;
  double rlo = 1.01, rhi = 1.5;
  for (int it = 0; it < 200; ++it)
  {
    const double r = 0.5 * (rlo + rhi);
    (1e-6 * (std::pow(r, layers) - 1) / (r - 1) > 1.0 ? rhi : rlo) = r;
  }
  std::vector<double> zs = { -0.5 };
  double h = 1e-6;
  for (int k = 0; k < layers; ++k, h *= rlo)
    zs.push_back(k + 1 == layers ? 0.5 : zs.back() + h);
  const double hmin = zs[1] - zs[0], hmax = zs[zs.size() - 1] - zs[zs.size() - 2];
  ASSERT_LE(hmin, 1.0001e-6);
  ASSERT_GE(hmax, 0.05);
  const int n[3] = { 11, 11, int(zs.size()) };
  const Box box = { { -1, -1, -0.5 }, { 1, 1, 0.5 } };
  std::vector<double> world;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        double x = -1 + 0.2 * i;
        if (i > 0 && i < n[0] - 1)
          x += 0.05 * zs[k] * std::cos(0.7 * j);
        world.insert(world.end(), { x, -1 + 0.2 * j, zs[k] });
      }
  const double origin[3] = { 0, 0, 0 };
  const auto values = OneAndLinear(world, origin);
  const Explicit tets = KuhnTets(n);
  std::mt19937 rng(3000);
  double worst = 0.0;
  for (int trial = 0; trial < 8; ++trial)
  {
    double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 };
    if (trial == 1)
    {
      d[0] = -1;
      d[2] = 0;
      up[1] = 0;
      up[2] = 1; // along the layers
    }
    else if (trial > 1)
      RandomView(rng, d, up);
    const double c[3] = { 0.01, -0.02, trial == 1 ? -0.4999 : 0.0 };
    ImagePlane plane;
    ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
    if (trial == 1)
      ASSERT_TRUE(plane.SetImage(1.9, 2e-4, 17, 41, nullptr)); // rows inside 1e-6..1e-5 cells
    else
    {
      const double b[6] = { -1, 1, -1, 1, -0.5, 0.5 };
      double w, hh;
      plane.FitBounds(b, &w, &hh);
      ASSERT_TRUE(plane.SetImage(w, hh, 31, 29, nullptr));
    }
    const auto view = ToView(plane, world);
    std::vector<double> expected;
    int inside = 0;
    BoxImage(plane, box, origin, expected, &inside);
    EXPECT_GT(inside, 100);
    const auto hex = Integrate(plane, { Structured(n, view, values, 2) }, 2, 3);
    const auto tet = Integrate(plane, { tets.Make(view, values, 2) }, 2, 3);
    for (int q = 0; q < 2; ++q)
    {
      const double eh = MaxRelDiff(hex, expected, 2, q), et = MaxRelDiff(tet, expected, 2, q);
      worst = std::max(worst, std::max(eh, et));
      EXPECT_LE(eh, 1e-12) << "hexahedra, view " << trial << " quantity " << q;
      EXPECT_LE(et, 1e-12) << "tets, view " << trial << " quantity " << q;
    }
  }
  std::cout << "[ measured ] stretched grid (1e-6 .. " << hmax << "): max relative error "
            << worst << std::endl;
}

// ---- 4 and 6. Degenerate and random cells and meshes (property-based) ----------------
//
// Rounding model for single cells: coordinates of size `extent` are known to eps x extent;
// a crossing depth on a face seen at |n_z| (unit normal) has slope sqrt(1 - n_z^2) / |n_z|,
// so a backward-stable chord is exact to ~eps x extent x (1 + 1 / |n_z|) for any cell,
// however thin. The checks below allow 8 times that.

namespace
{
struct P3
{
  double x[3];
};

double Norm(const double* a)
{
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

std::string Fmt(double x)
{
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", x);
  return buffer;
}

// Worst violation of a property over many cases, for one summarising expectation.
struct Violations
{
  long Count = 0;
  double Worst = 0.0; // largest measured / allowed
  std::string Example;
  void Add(double measured, double allowed, const std::string& what)
  {
    const double ratio = allowed > 0 ? std::fabs(measured) / allowed : std::fabs(measured);
    if (!(std::fabs(measured) <= allowed))
    {
      ++this->Count;
      if (!(ratio <= this->Worst))
      {
        this->Worst = ratio;
        this->Example = what + ": " + Fmt(measured) + " (allowed " + Fmt(allowed) + ")";
      }
    }
  }
};

// Smallest |n_z| of the unit normals of the four faces of a tet.
double MinFaceNz(const P3 p[4])
{
  double nz = 1.0;
  for (int k = 0; k < 4; ++k)
  {
    const double* a = p[(k + 1) % 4].x;
    const double* b = p[(k + 2) % 4].x;
    const double* c = p[(k + 3) % 4].x;
    const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    const double n[3] = { u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
      u[0] * v[1] - u[1] * v[0] };
    const double len = Norm(n);
    nz = std::min(nz, len > 0 ? std::fabs(n[2]) / len : 0.0);
  }
  return nz;
}

double Extent(const P3* p, int n, double* diameter)
{
  double extent = 0.0, diam = 0.0;
  for (int a = 0; a < n; ++a)
  {
    for (int c = 0; c < 3; ++c)
      extent = std::max(extent, std::fabs(p[a].x[c]));
    for (int b = a + 1; b < n; ++b)
    {
      const double e[3] = { p[a].x[0] - p[b].x[0], p[a].x[1] - p[b].x[1], p[a].x[2] - p[b].x[2] };
      diam = std::max(diam, Norm(e));
    }
  }
  if (diameter)
    *diameter = diam;
  return extent;
}

// Chord of one tet along (s, t), with value 1 (integral returned too).
double TetSample(const P3 p[4], double s, double t, double* integral)
{
  static const double one = 1.0;
  const double* pp[4] = { p[0].x, p[1].x, p[2].x, p[3].x };
  const double* ff[4] = { &one, &one, &one, &one };
  TetChord tet;
  tet.Setup(pp, ff, 1);
  return tet.Sample(s, t, 1.0, integral);
}

// Rays for a cell: random positions in its projected box (widened by 10%), its projected
// vertices and edge midpoints (the tie cases).
std::vector<std::pair<double, double>> CellRays(const P3* p, int n, std::mt19937& rng, int random)
{
  double lo[2] = { 1e300, 1e300 }, hi[2] = { -1e300, -1e300 };
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < 2; ++c)
    {
      lo[c] = std::min(lo[c], p[k].x[c]);
      hi[c] = std::max(hi[c], p[k].x[c]);
    }
  std::vector<std::pair<double, double>> rays;
  std::uniform_real_distribution<double> uni(-0.05, 1.05);
  for (int r = 0; r < random; ++r)
    rays.emplace_back(lo[0] + (hi[0] - lo[0]) * uni(rng), lo[1] + (hi[1] - lo[1]) * uni(rng));
  for (int a = 0; a < n; ++a)
  {
    rays.emplace_back(p[a].x[0], p[a].x[1]);
    for (int b = a + 1; b < n; ++b)
      rays.emplace_back(0.5 * (p[a].x[0] + p[b].x[0]), 0.5 * (p[a].x[1] + p[b].x[1]));
  }
  return rays;
}

// Signed chords (sum of weight x tet chord) and the tets' own chords of one hexahedron.
struct HexSampler
{
  CellTets Cell;
  TetChord Tets[flowimaging::kMaxTetsPerCell];
  bool Ok = false;
  explicit HexSampler(const P3 p[8])
  {
    static const double one = 1.0;
    const double* pts[8];
    const double* vals[8];
    for (int k = 0; k < 8; ++k)
    {
      pts[k] = p[k].x;
      vals[k] = &one;
    }
    this->Ok = DecomposeCell(CellKind::Hexahedron, pts, vals, 1, this->Cell);
    for (int t = 0; this->Ok && t < this->Cell.NumberOfTets; ++t)
    {
      const int* v = this->Cell.Tets[t];
      const double* tp[4] = { this->Cell.Points[v[0]], this->Cell.Points[v[1]],
        this->Cell.Points[v[2]], this->Cell.Points[v[3]] };
      const double* tf[4] = { this->Cell.Values[v[0]], this->Cell.Values[v[1]],
        this->Cell.Values[v[2]], this->Cell.Values[v[3]] };
      this->Tets[t].Setup(tp, tf, 1);
    }
  }
  // Returns the signed chord; minTet receives the smallest tet chord, integral the
  // weighted integral of the constant 1.
  double Sample(double s, double t, double& minTet, double& integral) const
  {
    double chord = 0.0, in[1] = { 0.0 };
    minTet = 0.0;
    for (int k = 0; k < this->Cell.NumberOfTets; ++k)
    {
      const double c = this->Tets[k].Sample(s, t, this->Cell.Weights[k], in);
      minTet = std::min(minTet, c);
      chord += this->Cell.Weights[k] * c;
    }
    integral = in[0];
    return chord;
  }
};

const double kCube[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 }, { 0, 0, 1 },
  { 1, 0, 1 }, { 1, 1, 1 }, { 0, 1, 1 } };
} // namespace

TEST(Extremes, RandomTetsMatchClippingAndAreNonNegative)
{
  // 4000 random tets, vertices uniform in [-1, 1]^3, 22 rays each (12 random, 4 through
  // the vertices, 6 through the edge midpoints): chords finite, >= -roundoff, <= the
  // diameter, the integral of 1 equal to the chord; well-shaped tets (6|V| >= 0.05 d^3)
  // agree with clipping the ray by the four half-spaces to 1e-12 d.
  std::mt19937 rng(6000);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Violations finite, negative, longer, integral, clip;
  long rays = 0, compared = 0;
  double worstClip = 0.0;
  for (int n = 0; n < 4000; ++n)
  {
    P3 p[4];
    for (auto& v : p)
      for (double& c : v.x)
        c = uni(rng);
    double diameter;
    const double extent = Extent(p, 4, &diameter);
    const double roundoff = 8 * kEps * extent * (1.0 + 1.0 / std::max(MinFaceNz(p), 1e-6));
    const double six = SixVolume(p[0].x, p[1].x, p[2].x, p[3].x);
    const bool wellShaped = std::fabs(six) >= 0.05 * diameter * diameter * diameter;
    double planeN[4][3], planeC[4];
    for (int k = 0; k < 4; ++k)
    {
      const double* a = p[(k + 1) % 4].x;
      const double* b = p[(k + 2) % 4].x;
      const double* c = p[(k + 3) % 4].x;
      const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
      const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
      double* nrm = planeN[k];
      nrm[0] = u[1] * v[2] - u[2] * v[1];
      nrm[1] = u[2] * v[0] - u[0] * v[2];
      nrm[2] = u[0] * v[1] - u[1] * v[0];
      planeC[k] = nrm[0] * a[0] + nrm[1] * a[1] + nrm[2] * a[2];
      const double* o = p[k].x;
      if (nrm[0] * o[0] + nrm[1] * o[1] + nrm[2] * o[2] > planeC[k])
      {
        for (int i = 0; i < 3; ++i)
          nrm[i] = -nrm[i];
        planeC[k] = -planeC[k];
      }
    }
    for (const auto& ray : CellRays(p, 4, rng, 12))
    {
      double in[1] = { 0.0 };
      const double chord = TetSample(p, ray.first, ray.second, in);
      const std::string what = "tet " + std::to_string(n);
      ++rays;
      finite.Add(std::isfinite(chord) && std::isfinite(in[0]) ? 0.0 : 1.0, 0.0, what);
      negative.Add(std::min(chord, 0.0), roundoff, what);
      longer.Add(std::max(chord - diameter, 0.0), roundoff, what);
      integral.Add(in[0] - chord, 4 * kEps * extent, what);
      if (wellShaped)
      {
        double z0 = -1e300, z1 = 1e300;
        bool empty = false;
        for (int k = 0; k < 4 && !empty; ++k)
        {
          const double no = planeN[k][0] * ray.first + planeN[k][1] * ray.second;
          const double nd = planeN[k][2];
          if (nd > 0)
            z1 = std::min(z1, (planeC[k] - no) / nd);
          else if (nd < 0)
            z0 = std::max(z0, (planeC[k] - no) / nd);
          else if (no > planeC[k])
            empty = true;
        }
        const double expected = (!empty && z1 > z0) ? z1 - z0 : 0.0;
        clip.Add(chord - expected, 1e-12 * diameter, what);
        worstClip = std::max(worstClip, std::fabs(chord - expected) / diameter);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 10000);
  EXPECT_EQ(finite.Count, 0) << finite.Example;
  EXPECT_EQ(negative.Count, 0) << "worst " << negative.Worst << " x roundoff, " << negative.Example;
  EXPECT_EQ(longer.Count, 0) << longer.Example;
  EXPECT_EQ(integral.Count, 0) << integral.Example;
  EXPECT_EQ(clip.Count, 0) << clip.Example;
  std::cout << "[ measured ] " << rays << " rays through random tets, " << compared
            << " against clipping: max |chord - clip| / diameter " << worstClip << std::endl;
}

TEST(Extremes, NearlyFlatTetsHaveTinyNonNegativeChords)
{
  // 4000 nearly degenerate tets: three random vertices, the fourth an affine combination
  // of them (inside or outside their triangle) moved off their plane by 1e-12 x the
  // diameter. A line crosses the slab of thickness delta around the plane over
  // delta / |n_z| at most, so chords lie in [-roundoff, delta / |n_z| + roundoff]
  // (planes seen at |n_z| >= 0.05; roundoff as above).
  std::mt19937 rng(6001);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_real_distribution<double> bary(-0.5, 1.5);
  Violations finite, negative, bound;
  long rays = 0, hit = 0;
  double minChord = 0.0;
  int cases = 0;
  while (cases < 4000)
  {
    P3 p[4];
    for (auto& v : p)
      for (double& c : v.x)
        c = uni(rng);
    const double u[3] = { p[1].x[0] - p[0].x[0], p[1].x[1] - p[0].x[1], p[1].x[2] - p[0].x[2] };
    const double v[3] = { p[2].x[0] - p[0].x[0], p[2].x[1] - p[0].x[1], p[2].x[2] - p[0].x[2] };
    double normal[3] = { u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
      u[0] * v[1] - u[1] * v[0] };
    const double nn = Norm(normal);
    if (!(nn > 1e-2))
      continue;
    for (double& c : normal)
      c /= nn;
    if (std::fabs(normal[2]) < 0.05)
      continue;
    const double b1 = bary(rng), b2 = bary(rng) * (1.0 - b1), b0 = 1.0 - b1 - b2;
    for (int c = 0; c < 3; ++c)
      p[3].x[c] = b0 * p[0].x[c] + b1 * p[1].x[c] + b2 * p[2].x[c];
    double diameter;
    Extent(p, 4, &diameter);
    const double offset = 1e-12 * diameter * (cases % 2 ? 1.0 : -1.0);
    for (int c = 0; c < 3; ++c)
      p[3].x[c] += offset * normal[c];
    const double extent = Extent(p, 4, nullptr);
    const double delta = std::fabs(offset);
    const double roundoff = 8 * kEps * extent * (1.0 + 1.0 / std::max(MinFaceNz(p), 1e-6));
    const std::string what = "tet " + std::to_string(cases);
    for (const auto& ray : CellRays(p, 4, rng, 12))
    {
      double in[1] = { 0.0 };
      const double chord = TetSample(p, ray.first, ray.second, in);
      ++rays;
      hit += chord > 0;
      finite.Add(std::isfinite(chord) && std::isfinite(in[0]) ? 0.0 : 1.0, 0.0, what);
      negative.Add(std::min(chord, 0.0), roundoff, what);
      bound.Add(std::max(chord - delta / std::fabs(normal[2]), 0.0), roundoff, what);
      minChord = std::min(minChord, chord / extent);
    }
    ++cases;
  }
  EXPECT_GT(hit, 10000);
  EXPECT_EQ(finite.Count, 0) << finite.Example;
  EXPECT_EQ(negative.Count, 0) << negative.Count << " of " << rays << " rays; worst "
                               << negative.Worst << " x roundoff, " << negative.Example;
  EXPECT_EQ(bound.Count, 0) << bound.Count << " of " << rays << " rays; worst " << bound.Worst
                            << " x roundoff, " << bound.Example;
  std::cout << "[ measured ] " << rays << " rays through 1e-12-flat tets: min chord / extent "
            << minChord << " (thickness 1e-12 x diameter)" << std::endl;
}

TEST(Extremes, RandomJitteredHexahedraGiveBoundedFiniteChords)
{
  // 2000 hexahedra: the unit cube with every vertex jittered by up to 0.25 (non-planar
  // faces; some tets of the centroid cone inverted), under a random affine map; 36 rays
  // each (8 random, 8 vertices, 28 vertex-pair midpoints). Signed chords are finite,
  // >= -roundoff, <= the diameter, equal the integral of 1; every tet's own chord is
  // >= -roundoff.
  std::mt19937 rng(6100);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Violations finite, negative, negativeTet, longer, integral;
  long rays = 0;
  int negativeWeights = 0;
  for (int n = 0; n < 2000; ++n)
  {
    double A[3][3];
    for (auto& row : A)
      for (double& a : row)
        a = uni(rng);
    for (int i = 0; i < 3; ++i)
      A[i][i] += 1.5;
    P3 p[8];
    for (int k = 0; k < 8; ++k)
    {
      double q[3];
      for (int c = 0; c < 3; ++c)
        q[c] = kCube[k][c] + 0.25 * uni(rng);
      for (int i = 0; i < 3; ++i)
        p[k].x[i] = A[i][0] * q[0] + A[i][1] * q[1] + A[i][2] * q[2];
    }
    double diameter;
    const double extent = Extent(p, 8, &diameter);
    const HexSampler hex(p);
    ASSERT_TRUE(hex.Ok) << "hex " << n;
    double nzMin = 1.0;
    for (int t = 0; t < hex.Cell.NumberOfTets; ++t)
    {
      negativeWeights += hex.Cell.Weights[t] < 0;
      P3 q[4];
      for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 3; ++c)
          q[k].x[c] = hex.Cell.Points[hex.Cell.Tets[t][k]][c];
      nzMin = std::min(nzMin, MinFaceNz(q));
    }
    const double roundoff = 8 * kEps * extent * (1.0 + 1.0 / std::max(nzMin, 1e-6));
    const std::string what = "hex " + std::to_string(n);
    for (const auto& ray : CellRays(p, 8, rng, 8))
    {
      double minTet, in;
      const double chord = hex.Sample(ray.first, ray.second, minTet, in);
      ++rays;
      finite.Add(std::isfinite(chord) && std::isfinite(in) ? 0.0 : 1.0, 0.0, what);
      negative.Add(std::min(chord, 0.0), 2 * roundoff, what);
      negativeTet.Add(minTet, roundoff, what);
      longer.Add(std::max(chord - diameter, 0.0), 2 * roundoff, what);
      integral.Add(in - chord, 16 * kEps * extent, what);
    }
  }
  EXPECT_GT(negativeWeights, 0); // the jitter reaches cells that are not star-shaped
  EXPECT_EQ(finite.Count, 0) << finite.Example;
  EXPECT_EQ(negative.Count, 0) << negative.Example;
  EXPECT_EQ(negativeTet.Count, 0) << negativeTet.Example;
  EXPECT_EQ(longer.Count, 0) << longer.Example;
  EXPECT_EQ(integral.Count, 0) << integral.Example;
  std::cout << "[ measured ] " << rays << " rays through jittered hexahedra, " << negativeWeights
            << " inverted cone tets" << std::endl;
}

TEST(Extremes, NearlyFlatHexahedraHaveTinyNonNegativeChords)
{
  // 1000 nearly degenerate hexahedra: the unit square's bottom vertices at heights in
  // [0, 0.5e-12], the top ones in [1e-12, 1.5e-12] (thin, not tangled), under a random
  // affine map: all eight vertices within 1.5e-12 (relative) of one plane. Its side faces
  // are 1e-12-thin quads. Signed chords and every tet's chord must lie in
  // [-roundoff, delta / |n_z| + roundoff] (delta the measured slab thickness, planes seen
  // at |n_z| >= 0.05).
  std::mt19937 rng(6101);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Violations finite, negative, negativeTet, bound;
  long rays = 0;
  double worstChord = 0.0;
  int cases = 0;
  while (cases < 1000)
  {
    double A[3][3];
    for (auto& row : A)
      for (double& a : row)
        a = uni(rng);
    for (int i = 0; i < 3; ++i)
      A[i][i] += 1.5;
    const double ex[3] = { A[0][0], A[1][0], A[2][0] }, ey[3] = { A[0][1], A[1][1], A[2][1] };
    double normal[3] = { ex[1] * ey[2] - ex[2] * ey[1], ex[2] * ey[0] - ex[0] * ey[2],
      ex[0] * ey[1] - ex[1] * ey[0] };
    const double nn = Norm(normal);
    for (double& c : normal)
      c /= nn;
    if (std::fabs(normal[2]) < 0.05)
      continue;
    P3 p[8];
    for (int k = 0; k < 8; ++k)
    {
      const double q[3] = { kCube[k][0], kCube[k][1],
        1e-12 * ((k >= 4 ? 1.0 : 0.0) + 0.25 * (1.0 + uni(rng))) };
      for (int i = 0; i < 3; ++i)
        p[k].x[i] = A[i][0] * q[0] + A[i][1] * q[1] + A[i][2] * q[2];
    }
    double lo = 1e300, hi = -1e300;
    for (const P3& q : p)
    {
      const double dist = normal[0] * q.x[0] + normal[1] * q.x[1] + normal[2] * q.x[2];
      lo = std::min(lo, dist);
      hi = std::max(hi, dist);
    }
    const double delta = hi - lo;
    const double extent = Extent(p, 8, nullptr);
    const double roundoff = 8 * kEps * extent * (1.0 + 1.0 / std::fabs(normal[2]));
    const HexSampler hex(p);
    ASSERT_TRUE(hex.Ok) << "flat hex " << cases;
    const std::string what = "flat hex " + std::to_string(cases);
    for (const auto& ray : CellRays(p, 8, rng, 8))
    {
      double minTet, in;
      const double chord = hex.Sample(ray.first, ray.second, minTet, in);
      ++rays;
      finite.Add(std::isfinite(chord) && std::isfinite(in) ? 0.0 : 1.0, 0.0, what);
      negative.Add(std::min(chord, 0.0), 2 * roundoff, what);
      negativeTet.Add(minTet, roundoff, what);
      bound.Add(std::max(chord - delta / std::fabs(normal[2]), 0.0), 2 * roundoff, what);
      worstChord = std::max(worstChord, std::fabs(chord) / extent);
    }
    ++cases;
  }
  EXPECT_EQ(finite.Count, 0) << finite.Example;
  EXPECT_EQ(negative.Count, 0) << negative.Count << " of " << rays << " rays; worst "
                               << negative.Worst << " x roundoff, " << negative.Example;
  EXPECT_EQ(negativeTet.Count, 0) << negativeTet.Count << " of " << rays << " rays; worst "
                                  << negativeTet.Worst << " x roundoff, " << negativeTet.Example;
  EXPECT_EQ(bound.Count, 0) << bound.Count << " of " << rays << " rays; worst " << bound.Worst
                            << " x roundoff, " << bound.Example;
  std::cout << "[ measured ] " << rays << " rays through 1.5e-12-flat hexahedra: max |chord| / "
            << "extent " << worstChord << std::endl;
}

TEST(Extremes, NeedleTetChordIsTiny)
{
  // Minimal reproduction of the flat-hexahedron failures: one cone tet of a 1e-12-flat
  // hexahedron (vertices 0 and 2 are the two ends of a side edge, 3.3e-12 apart; vertex 3
  // is the cell's centroid), and a ray exactly through the projected midpoint of its long
  // edge 0-1. Every point of the tet lies within ~1e-12 of the plane through vertices
  // 0, 1, 3, seen at |n_z| ~ 0.5, so the chord is at most a few 1e-12.
  const P3 p[4] = { { { 1.9359320504417361e-14, -2.0966202438415109e-14, 3.3387346772017301e-13 } },
    { { 1.2969848504649575, 0.3312413734783452, -0.59616797287448964 } },
    { { 1.9146403798418733e-13, -2.073561300427308e-13, 3.3020147732406906e-12 } },
    { { 0.75254875251601105, 0.48260339794187912, -0.66035609147436691 } } };
  const double s = 0.6484924252324884, t = 0.16562068673916211;
  double in[1] = { 0.0 };
  const double chord = TetSample(p, s, t, in);
  EXPECT_GE(chord, -1e-14) << "chord " << chord;
  EXPECT_LE(chord, 1e-11) << "chord " << chord;
}

namespace
{
// A random conforming lattice over the box: monotone random spacings along each axis,
// every interior point jittered by up to `jitter` of the local spacing (boundary points
// only along their boundary faces, so the union stays the box), and optionally one
// k-layer and one i-layer nearly collapsed (thickness 1e-12 of the box, x a random factor
// in [1, 2] per point).
std::vector<double> RandomLattice(const int n[3], const Box& box, double jitter, bool slivers,
  std::mt19937& rng)
{
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_real_distribution<double> thin(1.0, 2.0);
  std::vector<std::vector<double>> axis(3);
  for (int c = 0; c < 3; ++c)
  {
    std::vector<double> w(n[c] - 1);
    double sum = 0.0;
    for (double& x : w)
      sum += (x = 1.0 + 0.8 * uni(rng));
    axis[c].push_back(box.Lo[c]);
    double acc = 0.0;
    for (int m = 0; m + 1 < n[c]; ++m)
    {
      acc += w[m];
      axis[c].push_back(m + 2 == n[c] ? box.Hi[c] : box.Lo[c] + (box.Hi[c] - box.Lo[c]) * acc / sum);
    }
  }
  const int flatK = slivers ? 1 + int(rng() % unsigned(n[2] - 2)) : -1;
  const int flatI = slivers ? 1 + int(rng() % unsigned(n[0] - 2)) : -1;
  std::vector<double> x(3 * std::size_t(n[0]) * n[1] * n[2]);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        const int idx[3] = { i, j, k };
        const std::size_t p = Index(n, i, j, k);
        for (int c = 0; c < 3; ++c)
        {
          const int m = idx[c];
          double v = axis[c][m];
          if (m > 0 && m + 1 < n[c])
            v += jitter * std::min(axis[c][m] - axis[c][m - 1], axis[c][m + 1] - axis[c][m]) *
              uni(rng);
          x[3 * p + c] = v;
        }
      }
  if (flatK > 0)
  {
    const double thickness = 1e-12 * (box.Hi[2] - box.Lo[2]);
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        const std::size_t p = Index(n, i, j, flatK), below = Index(n, i, j, flatK - 1);
        x[3 * p] = x[3 * below];
        x[3 * p + 1] = x[3 * below + 1];
        x[3 * p + 2] = x[3 * below + 2] + thickness * thin(rng);
      }
  }
  if (flatI > 0)
  {
    const double thickness = 1e-12 * (box.Hi[0] - box.Lo[0]);
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
      {
        const std::size_t p = Index(n, flatI, j, k), left = Index(n, flatI - 1, j, k);
        x[3 * p] = x[3 * left] + thickness * thin(rng);
        x[3 * p + 1] = x[3 * left + 1];
        x[3 * p + 2] = x[3 * left + 2];
      }
  }
  return x;
}

// Tolerance of a chord sum through a mesh whose union is an axis-aligned box, relative to
// the box size: interior crossing depths cancel pairwise (each is shared by the two tets
// of its face), the two on the box's boundary faces are rounded at ~eps / |d_c| (the
// boundary face normal to axis c seen along d): 64 eps (1 + 1 / min |d_c|), at least 1e-12.
double BoxRayTolerance(const ImagePlane& plane)
{
  const double* d = plane.Direction();
  const double dmin = std::min(std::fabs(d[0]), std::min(std::fabs(d[1]), std::fabs(d[2])));
  return std::max(1e-12, 64 * kEps * (1.0 + 1.0 / std::max(dmin, 1e-9)));
}

bool Folded(const std::vector<double>& world, const Explicit& tets)
{
  for (std::size_t c = 0; c < tets.Kinds.size(); ++c)
  {
    const std::int64_t* v = &tets.Connectivity[4 * c];
    if (!(SixVolume(&world[3 * v[0]], &world[3 * v[1]], &world[3 * v[2]], &world[3 * v[3]]) > 0))
      return true;
  }
  return false;
}
} // namespace

TEST(Extremes, RandomConformingMeshesChordSumsEqualPathLength)
{
  // 120 random conforming meshes of random boxes, as structured hexahedra (non-planar
  // faces) and as Kuhn tets of the same lattice; every other one with a nearly collapsed
  // k-layer and i-layer (1e-12 of the box). Per mesh three random views with 16 x 16
  // generic rays and one ray exactly through a random interior vertex. Per ray: chord sum
  // = path length through the box (slab method), the linear field's integral exact, never
  // NaN, to BoxRayTolerance (1e-12 of the box size unless a box face is seen edge-on).
  std::mt19937 rng(6200);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_int_distribution<int> dim(3, 7);
  const double origin[3] = { 0, 0, 0 };
  // [slivers][vertex ray][kind]
  Violations errors[2][2][2];
  long rays = 0;
  for (int m = 0; m < 120; ++m)
  {
    const int n[3] = { dim(rng), dim(rng), dim(rng) };
    Box box;
    for (int c = 0; c < 3; ++c)
    {
      box.Lo[c] = 0.5 * uni(rng) - 1.0;
      box.Hi[c] = box.Lo[c] + 0.5 + 0.75 * (1.0 + uni(rng));
    }
    double size = 0.0;
    for (int c = 0; c < 3; ++c)
      size = std::max(size, box.Hi[c] - box.Lo[c]);
    double fscale = 0.0; // largest |f| over the box (at a corner)
    for (int corner = 0; corner < 8; ++corner)
    {
      const double x[3] = { corner & 1 ? box.Hi[0] : box.Lo[0], corner & 2 ? box.Hi[1] : box.Lo[1],
        corner & 4 ? box.Hi[2] : box.Lo[2] };
      fscale = std::max(fscale, std::fabs(Linear(x, origin)));
    }
    const int slivers = m % 2;
    const Explicit tets = KuhnTets(n);
    std::vector<double> world;
    // The jitter must not fold the lattice (every Kuhn tet positive): halve it until so.
    for (double jitter = 0.2; world.empty() || Folded(world, tets); jitter *= 0.5)
      world = RandomLattice(n, box, jitter, slivers != 0, rng);
    const auto values = OneAndLinear(world, origin);
    for (int trial = 0; trial < 4; ++trial)
    {
      const int vertexRay = trial == 3;
      double d[3], up[3], c[3];
      RandomView(rng, d, up);
      ImagePlane plane;
      if (!vertexRay)
      {
        for (int k = 0; k < 3; ++k)
          c[k] = 0.5 * (box.Lo[k] + box.Hi[k]) + 0.1 * size * uni(rng);
        ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
        const double b[6] = { box.Lo[0], box.Hi[0], box.Lo[1], box.Hi[1], box.Lo[2], box.Hi[2] };
        double w, h;
        plane.FitBounds(b, &w, &h);
        ASSERT_TRUE(plane.SetImage(w, h, 16, 16, nullptr));
      }
      else
      {
        const int i = 1 + int(rng() % unsigned(n[0] - 2)), j = 1 + int(rng() % unsigned(n[1] - 2)),
                  k = 1 + int(rng() % unsigned(n[2] - 2));
        const std::size_t p = Index(n, i, j, k);
        for (int q = 0; q < 3; ++q)
          c[q] = world[3 * p + q];
        ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
        ASSERT_TRUE(plane.SetImage(1e-3 * size, 1e-3 * size, 1, 1, nullptr));
      }
      const auto view = ToView(plane, world);
      std::vector<double> expected;
      BoxImage(plane, box, origin, expected);
      const std::vector<std::vector<double>> images = {
        Integrate(plane, { Structured(n, view, values, 2) }, 2, 3),
        Integrate(plane, { tets.Make(view, values, 2) }, 2, 2) };
      for (int kind = 0; kind < 2; ++kind)
        for (std::size_t p = 0; p < expected.size(); p += 2)
        {
          const double* got = &images[kind][p];
          const std::string what = "mesh " + std::to_string(m) + " view " +
            std::to_string(trial) + " ray " + std::to_string(p / 2);
          Violations& v = errors[slivers][vertexRay][kind];
          v.Add(std::isfinite(got[0] + got[1]) ? 0.0 : 1e300, 1.0, what + " not finite");
          const double tol = BoxRayTolerance(plane);
          v.Add((got[0] - expected[p]) / size, tol, what + " chord sum");
          v.Add((got[1] - expected[p + 1]) / (size * fscale), tol, what + " integral");
          ++rays;
        }
    }
  }
  const char* kinds[2] = { "hexahedra", "tets" };
  for (int sl = 0; sl < 2; ++sl)
    for (int vr = 0; vr < 2; ++vr)
      for (int kind = 0; kind < 2; ++kind)
      {
        const Violations& v = errors[sl][vr][kind];
        EXPECT_EQ(v.Count, 0) << kinds[kind] << (sl ? ", with 1e-12 layers" : "")
                              << (vr ? ", rays through vertices" : ", generic rays") << ": worst "
                              << v.Worst << " x tolerance, " << v.Example;
      }
  std::cout << "[ measured ] " << rays << " ray cases over 120 random meshes" << std::endl;
}

TEST(Extremes, RaysAlongEdgesOfAThinLayerCountItOnce)
{
  // Mesh-level reproduction of the needle-face defect: a column of 1 x 1 x 3 hexahedra
  // (and its Kuhn tets) over the unit cube whose middle layer has thickness w; single
  // oblique rays exactly through the midpoints of the layer's boundary edges and through
  // its vertices. The chord sum must be the path length through the cube. w = 0 (exactly
  // collapsed: its cells are dropped) and w = 1e-6, 1e-9, 1e-12 (nearly collapsed), to
  // BoxRayTolerance (1e-12 unless a face of the cube is seen nearly edge-on).
  const Box box = { { 0, 0, 0 }, { 1, 1, 1 } };
  const double origin[3] = { 0, 0, 0 };
  const int n[3] = { 2, 2, 4 };
  const Explicit tets = KuhnTets(n);
  for (const double w : { 0.0, 1e-6, 1e-9, 1e-12 })
  {
    const double zs[4] = { 0.0, 0.5, 0.5 + w, 1.0 };
    std::vector<double> world;
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i)
          world.insert(world.end(), { double(i), double(j), zs[k] });
    const auto values = OneAndLinear(world, origin);
    // Ray targets: the 8 vertices of the layer and the midpoints of its 8 horizontal edges.
    std::vector<std::array<double, 3>> targets;
    for (int k = 1; k <= 2; ++k)
      for (int a = 0; a < 4; ++a)
      {
        const double corner[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
        const double* p = corner[a];
        const double* q = corner[(a + 1) % 4];
        targets.push_back({ p[0], p[1], zs[k] });
        targets.push_back({ 0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), zs[k] });
      }
    std::mt19937 rng(6300);
    Violations errors[2];
    double worst[2] = { 0.0, 0.0 };
    for (int trial = 0; trial < 40; ++trial)
      for (const auto& target : targets)
      {
        double d[3], up[3];
        RandomView(rng, d, up);
        ImagePlane plane;
        ASSERT_TRUE(plane.SetView(d, up, target.data(), nullptr));
        ASSERT_TRUE(plane.SetImage(1e-3, 1e-3, 1, 1, nullptr));
        const auto view = ToView(plane, world);
        std::vector<double> expected;
        BoxImage(plane, box, origin, expected);
        const std::vector<std::vector<double>> images = {
          Integrate(plane, { Structured(n, view, values, 2) }, 2, 1),
          Integrate(plane, { tets.Make(view, values, 2) }, 2, 1) };
        for (int kind = 0; kind < 2; ++kind)
        {
          const double e = images[kind][0] - expected[0];
          worst[kind] = std::max(worst[kind], std::fabs(e));
          errors[kind].Add(e, BoxRayTolerance(plane),
            "ray through (" + Fmt(target[0]) + ", " + Fmt(target[1]) + ", " + Fmt(target[2]) +
              ") along d = (" + Fmt(d[0]) + ", " + Fmt(d[1]) + ", " + Fmt(d[2]) + "), up = (" +
              Fmt(up[0]) + ", " + Fmt(up[1]) + ", " + Fmt(up[2]) + "): chord sum " +
              Fmt(images[kind][0]) + ", path length " + Fmt(expected[0]) + ", difference");
        }
      }
    EXPECT_EQ(errors[0].Count, 0) << "w = " << w << ", hexahedra: worst error " << worst[0]
                                  << ", " << errors[0].Example;
    EXPECT_EQ(errors[1].Count, 0) << "w = " << w << ", tets: worst error " << worst[1] << ", "
                                  << errors[1].Example;
    std::cout << "[ measured ] thin layer w = " << w << ": max |chord sum - path length| "
              << worst[0] << " (hexahedra), " << worst[1] << " (tets)" << std::endl;
  }
}

TEST(Extremes, NearlyEdgeOnInternalFaceKeepsTheIntegral)
{
  // Minimal reproduction of the image differences of the translated and scaled phantoms
  // (test_extremes.py, section 1). One hexahedron [0, 1/16] x [1/8, 3/16] x [-1, -15/16]
  // (binary-exact coordinates), default view, a 1.6 x 1.6 image of 64 x 64 pixels: the ray
  // of pixel (33, 38), (s, t) = (0.0375, 0.1625) up to 2e-17, lies in the vertical plane
  // x - y = -1/8 through the cell's bottom and top diagonals and its centroid, i.e. in the
  // internal faces of the 12-tet split, which are seen exactly edge-on. Moving the image
  // centre by (1e-13, 1e-13, 0) keeps the ray in that plane to rounding but makes those
  // faces nearly (not exactly) edge-on. The ray moves by 1e-13 relative to the cell, so
  // the integral of the (continuous) interpolant may change by ~1e-13 x |grad f| x chord:
  // tolerance 1e-9 relative. The chord must stay the cell's depth 1/16.
  const int n[3] = { 2, 2, 2 };
  const double f[8] = { 0.1, 0.9, 0.4, 0.7, 0.2, 0.5, 0.8, 0.3 };
  std::vector<double> world, values;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
      {
        world.insert(world.end(), { 0.0625 * i, 0.125 + 0.0625 * j, -1 + 0.0625 * k });
        values.push_back(1.0);
        values.push_back(f[i + 2 * (j + 2 * k)]);
      }
  double result[2][2];
  for (int v = 0; v < 2; ++v)
  {
    const double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 };
    const double c[3] = { v ? 1e-13 : 0.0, v ? 1e-13 : 0.0, 0.0 };
    ImagePlane plane;
    ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
    ASSERT_TRUE(plane.SetImage(1.6, 1.6, 64, 64, nullptr));
    const auto view = ToView(plane, world);
    const auto image = Integrate(plane, { Structured(n, view, values, 2) }, 2, 1);
    const std::size_t p = 2 * (38 * 64 + 33);
    result[v][0] = image[p];
    result[v][1] = image[p + 1];
  }
  EXPECT_NEAR(result[0][0], 0.0625, 1e-15);
  EXPECT_NEAR(result[1][0], 0.0625, 1e-15);
  const double e = std::fabs(result[1][1] - result[0][1]) / std::fabs(result[0][1]);
  EXPECT_LE(e, 1e-9) << "integral " << Fmt(result[0][1]) << " with the image centre at the "
                     << "origin, " << Fmt(result[1][1]) << " with it at (1e-13, 1e-13, 0)";
  std::cout << "[ measured ] nearly edge-on internal face: relative change " << e << std::endl;
}
