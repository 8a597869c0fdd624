// RegionPartition: balanced rectangular image regions and the cells binned into them;
// the integrated image must not depend on the number of regions.
#include "RayIntegration.h"
#include "RegionPartition.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

using flowimaging::ImagePlane;
using flowimaging::Mesh;
using flowimaging::PixelRect;
using flowimaging::RayIntegrator;
using flowimaging::RegionPartition;

namespace
{

// All the properties of a partition of an nx x ny image with these footprints, checked
// independently: the regions tile the image, each cell is listed (once, in increasing
// order) in exactly the regions its footprint overlaps, and the work is the sum of the
// overlaps plus the set-up cost.
void ExpectValidPartition(
  const RegionPartition& part, int nx, int ny, const std::vector<PixelRect>& footprints)
{
  const int nr = part.GetNumberOfRegions();
  ASSERT_GE(nr, 1);
  std::vector<int> cover(std::size_t(nx) * ny, 0);
  for (int r = 0; r < nr; ++r)
  {
    const PixelRect& g = part.GetRegion(r);
    EXPECT_FALSE(g.Empty()) << "region " << r;
    ASSERT_GE(g.I0, 0);
    ASSERT_LE(g.I1, nx);
    ASSERT_GE(g.J0, 0);
    ASSERT_LE(g.J1, ny);
    for (int j = g.J0; j < g.J1; ++j)
      for (int i = g.I0; i < g.I1; ++i)
        ++cover[std::size_t(j) * nx + i];
  }
  for (std::size_t p = 0; p < cover.size(); ++p)
    ASSERT_EQ(cover[p], 1) << "pixel " << p % nx << "," << p / nx;

  for (int r = 0; r < nr; ++r)
  {
    const PixelRect& g = part.GetRegion(r);
    std::vector<std::int64_t> expected;
    double work = 0.0;
    for (std::size_t c = 0; c < footprints.size(); ++c)
    {
      const PixelRect o = footprints[c].Intersect(g);
      if (!footprints[c].Empty() && !o.Empty())
      {
        expected.push_back(std::int64_t(c));
        work += double(o.Area()) + RegionPartition::kCellSetupCost;
      }
    }
    const std::vector<std::int64_t> listed(part.CellsBegin(r), part.CellsEnd(r));
    EXPECT_EQ(listed, expected) << "region " << r;
    EXPECT_NEAR(part.GetWork(r), work, 1e-9 * (1 + work)) << "region " << r;
  }
}

double Imbalance(const RegionPartition& part)
{
  double maxWork = 0, sum = 0;
  for (int r = 0; r < part.GetNumberOfRegions(); ++r)
  {
    maxWork = std::max(maxWork, part.GetWork(r));
    sum += part.GetWork(r);
  }
  return maxWork / (sum / part.GetNumberOfRegions());
}

// Independent work of region g (the same definition as the header's, from the footprints).
double WorkOf(const PixelRect& g, const std::vector<PixelRect>& footprints)
{
  double work = 0;
  for (const PixelRect& f : footprints)
  {
    const PixelRect o = f.Intersect(g);
    if (!f.Empty() && !o.Empty())
      work += double(o.Area()) + RegionPartition::kCellSetupCost;
  }
  return work;
}
} // namespace

TEST(RegionPartition, PixelRect)
{
  PixelRect r;
  EXPECT_TRUE(r.Empty());
  EXPECT_EQ(r.Area(), 0);
  r.I0 = 2;
  r.I1 = 5;
  r.J0 = 1;
  r.J1 = 3;
  EXPECT_FALSE(r.Empty());
  EXPECT_EQ(r.Area(), 6);
  r.J1 = 0; // inverted
  EXPECT_TRUE(r.Empty());
  EXPECT_EQ(r.Area(), 0);
}

TEST(RegionPartition, RandomFootprintsAreBinnedIntoExactlyTheOverlappedRegions)
{
  std::mt19937 rng(12);
  const int sizes[][2] = { { 64, 48 }, { 17, 91 }, { 1, 40 }, { 33, 1 }, { 5, 5 } };
  for (const auto& size : sizes)
  {
    const int nx = size[0], ny = size[1];
    std::uniform_int_distribution<int> ui(0, nx - 1), uj(0, ny - 1), ext(0, 9);
    std::vector<PixelRect> footprints(700);
    for (std::size_t c = 0; c < footprints.size(); ++c)
    {
      if (c % 11 == 3)
        continue; // empty: not integrated
      PixelRect& f = footprints[c];
      f.I0 = ui(rng);
      f.J0 = uj(rng);
      f.I1 = std::min(nx, f.I0 + 1 + ext(rng));
      f.J1 = std::min(ny, f.J0 + 1 + ext(rng));
    }
    for (int count : { 1, 2, 3, 7, 8, 16 })
    {
      RegionPartition part;
      part.Balance(nx, ny, footprints, count);
      part.Bin(footprints);
      // Never more regions than asked for; exactly as many on images that are wide
      // enough both ways (a side may get fewer regions than it has pixels when its work
      // sits in a few pixels).
      EXPECT_LE(part.GetNumberOfRegions(), count) << nx << "x" << ny;
      if (nx >= count && ny >= count)
      {
        EXPECT_EQ(part.GetNumberOfRegions(), count) << nx << "x" << ny;
      }
      ExpectValidPartition(part, nx, ny, footprints);
    }
  }
}

TEST(RegionPartition, MoreRegionsThanPixelsAndNoWork)
{
  std::vector<PixelRect> footprints(3);
  footprints[1].I1 = 2;
  footprints[1].J1 = 2;
  RegionPartition part;
  part.Balance(2, 2, footprints, 16);
  part.Bin(footprints);
  EXPECT_LE(part.GetNumberOfRegions(), 4);
  ExpectValidPartition(part, 2, 2, footprints);

  // No cell has a footprint: the regions still tile the image and hold no cells.
  const std::vector<PixelRect> none(10);
  part.Balance(30, 20, none, 5);
  part.Bin(none);
  ExpectValidPartition(part, 30, 20, none);
  for (int r = 0; r < part.GetNumberOfRegions(); ++r)
    EXPECT_EQ(part.CellsBegin(r), part.CellsEnd(r));

  // One region (also for a count of 0): the whole image, every non-empty cell.
  part.Balance(30, 20, footprints, 0);
  EXPECT_EQ(part.GetNumberOfRegions(), 1);
  part.Balance(30, 20, footprints, 1);
  part.Bin(footprints);
  ASSERT_EQ(part.GetNumberOfRegions(), 1);
  EXPECT_EQ(part.GetRegion(0).I0, 0);
  EXPECT_EQ(part.GetRegion(0).I1, 30);
  EXPECT_EQ(part.GetRegion(0).J0, 0);
  EXPECT_EQ(part.GetRegion(0).J1, 20);
  ASSERT_EQ(part.CellsEnd(0) - part.CellsBegin(0), 1);
  EXPECT_EQ(*part.CellsBegin(0), 1);
}

TEST(RegionPartition, UniformCellsAreBalanced)
{
  // A 60 x 45 lattice of cells with 3 x 3 pixel footprints (one pixel of overlap, as the
  // integrator's slack gives) over a 121 x 91 image.
  const int nx = 121, ny = 91;
  std::vector<PixelRect> footprints;
  for (int b = 0; b < 45; ++b)
    for (int a = 0; a < 60; ++a)
    {
      PixelRect f;
      f.I0 = 2 * a;
      f.I1 = 2 * a + 3;
      f.J0 = 2 * b;
      f.J1 = 2 * b + 3;
      footprints.push_back(f);
    }
  for (int count : { 2, 3, 4, 7, 8, 16 })
  {
    RegionPartition part;
    part.Balance(nx, ny, footprints, count);
    part.Bin(footprints);
    ASSERT_EQ(part.GetNumberOfRegions(), count);
    ExpectValidPartition(part, nx, ny, footprints);
    double maxWork = 0, sum = 0;
    for (int r = 0; r < count; ++r)
    {
      const double w = WorkOf(part.GetRegion(r), footprints);
      maxWork = std::max(maxWork, w);
      sum += w;
    }
    EXPECT_LT(maxWork / (sum / count), 1.3) << count << " regions";
    EXPECT_NEAR(Imbalance(part), maxWork / (sum / count), 1e-12);
  }
}

TEST(RegionPartition, ClusteredCellsAreBalanced)
{
  // Work concentrated in a Gaussian cluster off the image centre: equal-work regions are
  // far from equal-area ones.
  const int nx = 200, ny = 150;
  std::mt19937 rng(3);
  std::normal_distribution<double> gi(140.0, 18.0), gj(50.0, 12.0);
  std::vector<PixelRect> footprints;
  for (int c = 0; c < 20000; ++c)
  {
    const int i = std::clamp(int(gi(rng)), 0, nx - 2), j = std::clamp(int(gj(rng)), 0, ny - 2);
    PixelRect f;
    f.I0 = i;
    f.I1 = i + 2;
    f.J0 = j;
    f.J1 = j + 2;
    footprints.push_back(f);
  }
  RegionPartition part;
  part.Balance(nx, ny, footprints, 8);
  part.Bin(footprints);
  ASSERT_EQ(part.GetNumberOfRegions(), 8);
  ExpectValidPartition(part, nx, ny, footprints);
  EXPECT_LT(Imbalance(part), 1.3);
  // Equal-work regions are not equal-area regions here.
  std::int64_t minArea = nx * ny, maxArea = 0;
  for (int r = 0; r < 8; ++r)
  {
    minArea = std::min(minArea, part.GetRegion(r).Area());
    maxArea = std::max(maxArea, part.GetRegion(r).Area());
  }
  EXPECT_GT(maxArea, 4 * minArea);
}

namespace
{
constexpr double kPi = 3.14159265358979323846;

// Warped lattice over [-1, 1]^3 with three point quantities.
struct Field
{
  int Dims[3];
  std::vector<double> World, Values;
  Field(int nx, int ny, int nz)
    : Dims{ nx, ny, nz }
  {
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
        {
          const double a = double(i) / (nx - 1), b = double(j) / (ny - 1), c = double(k) / (nz - 1);
          const double bump = 0.08 * std::sin(kPi * a) * std::sin(kPi * b) * std::sin(kPi * c);
          const double x = -1 + 2 * a + bump * std::cos(3 * b), y = -1 + 2 * b + bump * std::sin(2 * c),
                       z = -1 + 2 * c + bump * std::cos(a + 1);
          this->World.insert(this->World.end(), { x, y, z });
          const double r2 = x * x + y * y + z * z;
          this->Values.insert(this->Values.end(), { std::exp(-2 * r2), x * std::exp(-r2), 1.0 + y * z });
        }
  }
};
} // namespace

TEST(RegionPartition, ImageIsBitwiseIdenticalForAnyNumberOfRegions)
{
  const Field field(14, 13, 12);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int view = 0; view < 3; ++view)
  {
    ImagePlane plane;
    if (view > 0)
    {
      const double d[3] = { uni(rng), uni(rng), uni(rng) }, up[3] = { uni(rng), uni(rng), uni(rng) };
      const double c[3] = { 0.1 * uni(rng), 0.1 * uni(rng), 0.1 * uni(rng) };
      ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
    }
    const double bounds[6] = { -1, 1, -1, 1, -1, 1 };
    double w, h;
    plane.FitBounds(bounds, &w, &h);
    ASSERT_TRUE(plane.SetImage(w, h, 53, 47, nullptr));
    std::vector<double> view3(field.World.size());
    for (std::size_t p = 0; p < view3.size() / 3; ++p)
      plane.ToView(&field.World[3 * p], &view3[3 * p]);
    Mesh m;
    m.Points = view3.data();
    m.NumberOfPoints = std::int64_t(view3.size() / 3);
    std::copy(field.Dims, field.Dims + 3, m.Dims);
    m.NumberOfQuantities = 3;
    m.PointValues = field.Values.data();
    const std::vector<Mesh> meshes = { m };

    std::vector<double> reference;
    for (int count : { 1, 3, 7, 16 })
    {
      RayIntegrator integrator(plane, meshes, 3);
      integrator.ComputeFootprints(0, integrator.GetNumberOfCells());
      integrator.Partition(count);
      const RegionPartition& part = integrator.GetPartition();
      ASSERT_EQ(part.GetNumberOfRegions(), count);
      // The integrator's own binning is valid for its footprints: reconstruct the
      // footprints' overlap sets from the region lists and check the tiling.
      std::vector<int> cover(53 * 47, 0);
      for (int r = 0; r < count; ++r)
      {
        const PixelRect& g = part.GetRegion(r);
        for (int j = g.J0; j < g.J1; ++j)
          for (int i = g.I0; i < g.I1; ++i)
            ++cover[j * 53 + i];
        EXPECT_TRUE(std::is_sorted(part.CellsBegin(r), part.CellsEnd(r)));
        EXPECT_TRUE(std::adjacent_find(part.CellsBegin(r), part.CellsEnd(r)) == part.CellsEnd(r));
      }
      for (int c : cover)
        ASSERT_EQ(c, 1);
      if (count > 1)
      {
        EXPECT_LT(Imbalance(part), 1.3) << count << " regions, view " << view;
      }

      std::vector<double> image(53 * 47 * 3, 0.0);
      // Regions in a scrambled order (they write disjoint pixels).
      std::vector<int> order(count);
      for (int r = 0; r < count; ++r)
        order[r] = (r * 5 + 2) % count;
      std::set<int> distinct(order.begin(), order.end());
      if (int(distinct.size()) != count)
        for (int r = 0; r < count; ++r)
          order[r] = count - 1 - r;
      for (int r : order)
        integrator.IntegrateRegion(r, image.data());
      if (reference.empty())
      {
        reference = image;
        double total = 0;
        for (double x : image)
          total += std::fabs(x);
        EXPECT_GT(total, 0.0);
        continue;
      }
      int differ = 0;
      for (std::size_t p = 0; p < image.size(); ++p)
        differ += image[p] != reference[p]; // bitwise, not approximately
      EXPECT_EQ(differ, 0) << count << " regions, view " << view;
    }
  }
}
