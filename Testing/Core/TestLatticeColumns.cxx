// LatticeColumns: a structured block seen along a lattice axis, folded into one layer of
// column sums, images as the block does (the exact kernel on every cell is the reference).
#include "LatticeColumns.h"

#include "CoreTestSupport.h"
#include "ImagePlane.h"
#include "RayIntegration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using flowimaging::FoldedLattice;
using flowimaging::FoldLatticeColumns;
using flowimaging::ImagePlane;
using flowimaging::Mesh;
using flowimaging_test::Integrate;
using flowimaging_test::Structured;
using flowimaging_test::ToView;

namespace
{
// An n[0] x n[1] x n[2] lattice whose columns along `axis` are straight and evenly spaced
// (each cell a translate of its column's first), warped across them; point p at world x.
std::vector<double> Columns(const int n[3], int axis, double warp)
{
  std::vector<double> x(3 * std::size_t(n[0]) * n[1] * n[2]);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        const int idx[3] = { i, j, k };
        const int b = (axis + 1) % 3, c = (axis + 2) % 3;
        const double u = double(idx[b]) / (n[b] - 1), v = double(idx[c]) / (n[c] - 1);
        double* p = &x[3 * (i + std::size_t(n[0]) * (j + std::size_t(n[1]) * k))];
        p[b] = u + warp * std::sin(3.0 * v + 1.0) * u * (1 - u);
        p[c] = v + warp * std::cos(2.0 * u) * v * (1 - v);
        p[axis] = 0.25 * idx[axis] + 0.1 * std::sin(4.0 * u + v); // a wavy first layer
      }
  return x;
}

double MaxAbs(const std::vector<double>& v)
{
  double m = 0.0;
  for (double x : v)
    m = std::max(m, std::fabs(x));
  return m;
}
} // namespace

TEST(LatticeColumns, FoldedBlockImagesAsTheBlockAlongEachAxis)
{
  // Along each lattice axis, point and cell data, two quantities of random values: the
  // folded layer's image equals the whole block's to rounding, with (n - 1) x fewer cells.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const int n[3] = { 7, 6, 9 };
  for (int axis = 0; axis < 3; ++axis)
    for (bool onPoints : { true, false })
    {
      const std::vector<double> world = Columns(n, axis, 0.15);
      double d[3] = { 0, 0, 0 }, up[3] = { 0, 0, 0 };
      d[axis] = -1.0;
      up[(axis + 1) % 3] = 1.0;
      const double centre[3] = { 0.5, 0.5, 0.5 };
      ImagePlane plane;
      ASSERT_TRUE(plane.SetView(d, up, centre, nullptr));
      ASSERT_TRUE(plane.SetImage(1.3, 1.1, 53, 47, nullptr));
      const std::vector<double> view = ToView(plane, world);
      const std::size_t points = world.size() / 3;
      const std::size_t cells = std::size_t(n[0] - 1) * (n[1] - 1) * (n[2] - 1);
      std::vector<double> values(2 * (onPoints ? points : cells));
      for (double& v : values)
        v = uni(rng);
      Mesh whole = Structured(n, view, values, 2);
      if (!onPoints)
      {
        whole.PointValues = nullptr;
        whole.CellValues = values.data();
      }
      const std::vector<double> expected = Integrate(plane, { whole }, 2);

      FoldedLattice folded;
      ASSERT_TRUE(FoldLatticeColumns(n, view.data(), values.data(), 2, onPoints, nullptr, folded))
        << axis;
      EXPECT_EQ(folded.Axis, axis);
      EXPECT_EQ(folded.Layers, n[axis] - 1);
      std::vector<double> fp(folded.Points.begin(), folded.Points.end());
      std::vector<double> fv(folded.Values.begin(), folded.Values.end());
      Mesh slab = Structured(folded.Dims, fp, fv, 2);
      if (!onPoints)
      {
        slab.PointValues = nullptr;
        slab.CellValues = fv.data();
      }
      const std::vector<double> got = Integrate(plane, { slab }, 2);
      ASSERT_EQ(got.size(), expected.size());
      const double scale = MaxAbs(expected);
      EXPECT_GT(scale, 0.1);
      double worst = 0.0;
      for (std::size_t p = 0; p < got.size(); ++p)
        worst = std::max(worst, std::fabs(got[p] - expected[p]));
      EXPECT_LE(worst, 1e-13 * scale) << "axis " << axis << (onPoints ? " points" : " cells");
    }
}

TEST(LatticeColumns, RefusesWhatIsNotATranslatedColumn)
{
  const int n[3] = { 4, 5, 6 };
  std::vector<double> world = Columns(n, 2, 0.1);
  const double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 }, centre[3] = { 0.5, 0.5, 0.5 };
  ImagePlane plane;
  ASSERT_TRUE(plane.SetView(d, up, centre, nullptr));
  const std::vector<double> values(world.size() / 3, 1.0);
  FoldedLattice folded;
  ASSERT_TRUE(FoldLatticeColumns(n, ToView(plane, world).data(), values.data(), 1, true, nullptr, folded));
  // A column bent by an ulp across the rays, an uneven layer, a slanted view, diagonals
  // that change along a column: each refused.
  std::vector<double> bent = ToView(plane, world);
  bent[3 * (1 + 4 * (2 + 5 * 3))] = std::nextafter(bent[3 * (1 + 4 * (2 + 5 * 3))], 9.0);
  EXPECT_FALSE(FoldLatticeColumns(n, bent.data(), values.data(), 1, true, nullptr, folded));
  EXPECT_EQ(folded.Axis, -1);
  std::vector<double> uneven = ToView(plane, world);
  uneven[3 * (2 + 4 * (1 + 5 * 4)) + 2] += 1e-6;
  EXPECT_FALSE(FoldLatticeColumns(n, uneven.data(), values.data(), 1, true, nullptr, folded));
  const double slanted[3] = { 0.01, 0, -1 };
  ImagePlane tilted;
  ASSERT_TRUE(tilted.SetView(slanted, up, centre, nullptr));
  EXPECT_FALSE(FoldLatticeColumns(n, ToView(tilted, world).data(), values.data(), 1, true, nullptr, folded));
  std::vector<std::uint8_t> diagonals(3 * 4 * 5, 0);
  EXPECT_TRUE(FoldLatticeColumns(n, ToView(plane, world).data(), values.data(), 1, true, diagonals.data(), folded));
  diagonals[1 + 3 * (2 + 4 * 3)] = 1;
  EXPECT_FALSE(FoldLatticeColumns(n, ToView(plane, world).data(), values.data(), 1, true, diagonals.data(), folded));
}
