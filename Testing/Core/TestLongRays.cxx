// Long rays and stretched cells: a ray through 2e5 cells loses nothing to summation, and
// cells over six decades of size stay watertight (each tolerance derived beside its check).
#include "ExtremeCaseSupport.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace flowimaging_test;

// ---- 2. A 2e5-cell ray ---------------------------------------------------------------

TEST(LongRays, TwoHundredThousandCellRayHasNoSummationLoss)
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

TEST(LongRays, GeometricStretchingOverSixDecadesIsWatertight)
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
