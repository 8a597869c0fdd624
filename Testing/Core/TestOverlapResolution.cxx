// OverlapResolution and the overlap path of RayIntegrator: per-ray priority of blocks with
// exact clipping, against hand-computed integrals and closed forms
// (Documentation/physics.md section 6).
#include "OverlapResolution.h"
#include "RayIntegration.h"
#include "CoreTestSupport.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

using flowimaging::ImagePlane;
using flowimaging::Mesh;
using flowimaging::OverlapBins;
using flowimaging::OverlapRule;
using flowimaging::OverlapSummary;
using flowimaging::RayIntegrator;
using flowimaging::RaySegment;
using flowimaging::ResolveScratch;

namespace
{
using flowimaging_test::kPi;
using flowimaging_test::Structured;
using flowimaging_test::ToView;

RaySegment Segment(double z0, double z1, double volume, std::int64_t block, int value,
  double weight = 1.0)
{
  RaySegment s;
  s.Z0 = z0;
  s.Z1 = z1;
  s.Weight = weight;
  s.CellVolume = volume;
  s.Block = block;
  s.Pixel = 0;
  s.Value = value;
  return s;
}

double Resolve(OverlapRule rule, const std::vector<RaySegment>& segments,
  const std::vector<double>& values, OverlapSummary* summary = nullptr, double tolerance = 1e-12)
{
  std::vector<const RaySegment*> order;
  for (const RaySegment& s : segments)
    order.push_back(&s);
  ResolveScratch scratch;
  OverlapSummary local;
  double integral = 0.0;
  flowimaging::ResolveRay(rule, order.data(), int(order.size()), values.data(), 1, tolerance,
    &integral, summary ? *summary : local, scratch);
  return integral;
}
}

// Block 0: [0, 2] with f = 1 -> 3 (linear, f(z) = 1 + z); block 1: [1, 4] with f = 10
// constant, finer cells. Integrals by hand:
//   block 0 on [0, 2]: 2 (1 + 3)/2 = 4;  on [0, 1]: 1 (1 + 2)/2 = 1.5;
//   block 1 on [1, 4]: 30;  on [2, 4]: 20.
TEST(OverlapResolution, PriorityRulesAndExactClipping)
{
  const std::vector<RaySegment> segments = { Segment(0, 2, 8.0, 0, 0), Segment(1, 4, 1.0, 1, 1) };
  const std::vector<double> values = { 1, 3, 10, 10 };
  OverlapSummary summary;
  // Finest cell: block 1 (volume 1) wins [1, 2]: block 0 keeps [0, 1].
  EXPECT_DOUBLE_EQ(Resolve(OverlapRule::FinestCell, segments, values, &summary), 1.5 + 30.0);
  EXPECT_DOUBLE_EQ(summary.Length, 1.0);
  EXPECT_EQ(summary.Stretches, 1);
  // Block order: block 0 wins [1, 2]: block 1 keeps [2, 4].
  EXPECT_DOUBLE_EQ(Resolve(OverlapRule::BlockOrder, segments, values), 4.0 + 20.0);
  // Count all: both whole, and the overlap still measured.
  OverlapSummary all;
  EXPECT_DOUBLE_EQ(Resolve(OverlapRule::CountAll, segments, values, &all), 34.0);
  EXPECT_DOUBLE_EQ(all.Length, 1.0);
  // Equal volumes: the earlier block wins (as under block order).
  const std::vector<RaySegment> tie = { Segment(0, 2, 1.0, 3, 0), Segment(1, 4, 1.0, 5, 1) };
  EXPECT_DOUBLE_EQ(Resolve(OverlapRule::FinestCell, tie, values), 24.0);
}

// A reversed chord (a sliver's exit before its entry) carries its sign through clipping:
// the same segment given end to end integrates identically.
TEST(OverlapResolution, ReversedChordsKeepTheirSign)
{
  const std::vector<double> values = { 1, 3, 10, 10 };
  const std::vector<double> swapped = { 3, 1, 10, 10 };
  const std::vector<RaySegment> forward = { Segment(0, 2, 8.0, 0, 0), Segment(1, 4, 1.0, 1, 1) };
  const std::vector<RaySegment> backward = { Segment(2, 0, 8.0, 0, 0, -1.0),
    Segment(1, 4, 1.0, 1, 1) };
  for (OverlapRule rule : { OverlapRule::FinestCell, OverlapRule::BlockOrder, OverlapRule::CountAll })
    EXPECT_DOUBLE_EQ(Resolve(rule, forward, values), Resolve(rule, backward, swapped));
}

// Segments that only touch (a shared face) are not an overlap; a block's own consecutive
// segments all count; a stretch shorter than the tolerance is not reported.
TEST(OverlapResolution, TouchingBlocksAndOwnSegments)
{
  const std::vector<double> values = { 1, 2, 2, 3, 3, 4 };
  const std::vector<RaySegment> touching = { Segment(0, 1, 1.0, 0, 0), Segment(1, 2, 1.0, 0, 1),
    Segment(2, 3, 1.0, 1, 2) };
  OverlapSummary summary;
  EXPECT_DOUBLE_EQ(Resolve(OverlapRule::FinestCell, touching, values, &summary), 1.5 + 2.5 + 3.5);
  EXPECT_EQ(summary.Stretches, 0);
  EXPECT_EQ(summary.Length, 0.0);
  // Rounding-sized overlap of 1e-15 at the interface: resolved, not reported.
  const std::vector<RaySegment> rounding = { Segment(0, 1, 1.0, 0, 0), Segment(1, 2 + 1e-15, 1.0, 0, 1),
    Segment(2, 3, 1.0, 1, 2) };
  OverlapSummary tiny;
  EXPECT_NEAR(Resolve(OverlapRule::FinestCell, rounding, values, &tiny, 1e-9), 7.5, 1e-13);
  EXPECT_EQ(tiny.Stretches, 0);
}

// Three blocks nested along the ray: finest wins in the middle, and two separate
// overlap stretches are counted.
TEST(OverlapResolution, NestedBlocksGiveTwoStretches)
{
  // Coarse block 0 on [0, 10] (f = 1), fine block 1 on [2, 4] (f = 5), fine block 2 on
  // [6, 7] (f = 7).
  const std::vector<double> values = { 1, 1, 5, 5, 7, 7 };
  const std::vector<RaySegment> segments = { Segment(0, 10, 100.0, 0, 0), Segment(2, 4, 1.0, 1, 1),
    Segment(6, 7, 0.5, 2, 2) };
  OverlapSummary summary;
  EXPECT_DOUBLE_EQ(Resolve(OverlapRule::FinestCell, segments, values, &summary),
    (10.0 - 3.0) * 1.0 + 2.0 * 5.0 + 1.0 * 7.0);
  EXPECT_EQ(summary.Stretches, 2);
  EXPECT_DOUBLE_EQ(summary.Length, 3.0);
  EXPECT_DOUBLE_EQ(Resolve(OverlapRule::BlockOrder, segments, values), 10.0);
}

TEST(OverlapResolution, BinsFindCellsSharingSpaceWithAnotherBlock)
{
  const double region[6] = { 0, 1, 0, 1, 0, 1 };
  OverlapBins bins;
  bins.Setup(region, 1000);
  const double a[6] = { 0.0, 0.3, 0.0, 0.3, 0.0, 0.3 };   // block 0
  const double b[6] = { 0.25, 0.5, 0.25, 0.5, 0.25, 0.5 }; // block 1, overlaps a
  const double c[6] = { 0.8, 0.9, 0.8, 0.9, 0.8, 0.9 };   // block 0, alone
  const double outside[6] = { 2, 3, 2, 3, 2, 3 };
  bins.Mark(a, 0);
  bins.Mark(b, 1);
  bins.Mark(c, 0);
  bins.Mark(outside, 1);
  EXPECT_TRUE(bins.Shared(a, 0));
  EXPECT_TRUE(bins.Shared(b, 1));
  EXPECT_FALSE(bins.Shared(c, 0));
  EXPECT_FALSE(bins.Shared(outside, 1));
  double common[6];
  EXPECT_TRUE(flowimaging::BoxesOverlap(a, b, 1e-12, common));
  EXPECT_DOUBLE_EQ(common[0], 0.25);
  EXPECT_DOUBLE_EQ(common[1], 0.3);
  const double touching[6] = { 0.3, 0.6, 0.0, 0.3, 0.0, 0.3 };
  EXPECT_FALSE(flowimaging::BoxesOverlap(a, touching, 1e-12, common));
}

namespace
{
// A lattice of n^3 points over the cube of half-size h about `centre`, rotated by `angle`
// about the axis (1, 1, 0)/sqrt(2) (world coordinates).
std::vector<double> RotatedCube(int n, const double centre[3], double h, double angle)
{
  const double a[3] = { 1 / std::sqrt(2.0), 1 / std::sqrt(2.0), 0 };
  const double c = std::cos(angle), s = std::sin(angle);
  std::vector<double> x;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const double p[3] = { h * (2.0 * i / (n - 1) - 1), h * (2.0 * j / (n - 1) - 1),
          h * (2.0 * k / (n - 1) - 1) };
        // Rodrigues: p c + (a x p) s + a (a.p)(1 - c)
        const double ap = a[0] * p[0] + a[1] * p[1] + a[2] * p[2];
        const double cr[3] = { a[1] * p[2] - a[2] * p[1], a[2] * p[0] - a[0] * p[2],
          a[0] * p[1] - a[1] * p[0] };
        for (int d = 0; d < 3; ++d)
          x.push_back(centre[d] + p[d] * c + cr[d] * s + a[d] * ap * (1 - c));
      }
  return x;
}

// Values per point (view coordinates v): quantity 0 the linear field
// f = 1 + 0.3 s - 0.2 t + 0.5 z, quantity 1 the constant 1 (path length).
std::vector<double> LinearField(const std::vector<double>& view)
{
  std::vector<double> f;
  for (std::size_t p = 0; p < view.size() / 3; ++p)
  {
    f.push_back(1 + 0.3 * view[3 * p] - 0.2 * view[3 * p + 1] + 0.5 * view[3 * p + 2]);
    f.push_back(1.0);
  }
  return f;
}

struct OversetScene
{
  ImagePlane Plane;
  std::vector<double> CoarseView, FineView, CoarseValues, FineValues;
  int CoarseDims[3] = { 9, 9, 9 };
  int FineDims[3] = { 13, 13, 13 };
  double CentreZ = 0.0; // view depth of the coarse cube's centre

  OversetScene()
  {
    // Default view along -z: the axis-aligned coarse cube [-1, 1]^3 spans 2 along every ray.
    const double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 }, c[3] = { 0.05, -0.02, 0.3 };
    this->Plane.SetView(d, up, c, nullptr);
    this->Plane.SetImage(2.5, 2.5, 40, 40, nullptr);
    const double zero[3] = { 0, 0, 0 };
    const std::vector<double> coarse = RotatedCube(9, zero, 1.0, 0.0);
    // The fine cube: rotated by 0.5 rad, so that none of its faces matches a coarse face.
    const double centre[3] = { 0.1, -0.15, 0.05 };
    const std::vector<double> fine = RotatedCube(13, centre, 0.45, 0.5);
    this->CoarseView = ToView(this->Plane, coarse);
    this->FineView = ToView(this->Plane, fine);
    this->CoarseValues = LinearField(this->CoarseView);
    this->FineValues = LinearField(this->FineView);
    double cz[3];
    this->Plane.ToView(zero, cz);
    this->CentreZ = cz[2];
  }

  std::vector<Mesh> Meshes(std::int64_t fineBlock, std::int64_t coarseBlock) const
  {
    Mesh fine = Structured(this->FineDims, this->FineView, this->FineValues, 2);
    Mesh coarse = Structured(this->CoarseDims, this->CoarseView, this->CoarseValues, 2);
    fine.Block = fineBlock;
    coarse.Block = coarseBlock;
    return { fine, coarse };
  }
};

struct Result
{
  std::vector<double> Image, Overlap;
  OverlapSummary Summary;
  std::int64_t Candidates = 0;
};

// visit(s, t, p, hit) for every pixel of the scene's image: its ray (s, t), its index p, and
// whether the ray crosses the coarse cube [-1, 1]^3 (2 long along it).
template <typename Visit>
void ForEachPixel(const ImagePlane& plane, Visit&& visit)
{
  for (int j = 0; j < plane.GetNy(); ++j)
    for (int i = 0; i < plane.GetNx(); ++i)
    {
      const double s = plane.PixelS(i), t = plane.PixelT(j);
      const std::size_t p = std::size_t(j) * plane.GetNx() + i;
      visit(s, t, p, std::fabs(s + plane.Center()[0]) < 1 && std::fabs(t + plane.Center()[1]) < 1);
    }
}

Result IntegrateScene(const ImagePlane& plane, const std::vector<Mesh>& meshes, OverlapRule rule,
  int regions = 1, bool summarise = true, double step = 0.0,
  RayIntegrator::OverlapProofs* kept = nullptr, std::int64_t* imaged = nullptr)
{
  RayIntegrator integrator(plane, meshes, 2);
  integrator.SetOverlapRule(rule);
  integrator.SetFixedStep(step);
  integrator.ComputeFootprints(0, integrator.GetNumberOfCells());
  integrator.FindOverlapCandidates(summarise, kept);
  Result out;
  out.Candidates = integrator.GetCounts().OverlapCandidates;
  if (imaged)
  {
    *imaged = 0;
    for (std::int64_t g = 0; g < integrator.GetNumberOfCells(); ++g)
      *imaged += integrator.IsImaged(g) ? 1 : 0;
  }
  integrator.Partition(regions);
  const std::size_t pixels = std::size_t(plane.GetNx()) * plane.GetNy();
  out.Image.assign(2 * pixels, 0.0);
  out.Overlap.assign(pixels, 0.0);
  for (int r = 0; r < integrator.GetPartition().GetNumberOfRegions(); ++r)
  {
    const OverlapSummary s = integrator.IntegrateRegion(r, out.Image.data(), out.Overlap.data());
    out.Summary.Length += s.Length;
    out.Summary.Stretches += s.Stretches;
  }
  return out;
}
}

// A fine rotated cube inside a coarse cube, a linear field (represented exactly by both
// grids): 'Finest Cell' and 'Block Order' give the closed form 2 (1 + 0.3 s - 0.2 t +
// 0.5 zc) to rounding, so every partly covered chord was clipped exactly; 'Count All'
// adds the fine cube's own integral; the overlap length of a ray is the path length
// through the fine cube.
TEST(OverlapResolution, FineCubeInCoarseCubeLinearFieldIsExact)
{
  const OversetScene scene;
  const ImagePlane& plane = scene.Plane;
  const Result finest = IntegrateScene(plane, scene.Meshes(0, 1), OverlapRule::FinestCell);
  const Result order = IntegrateScene(plane, scene.Meshes(0, 1), OverlapRule::BlockOrder);
  const Result coarseFirst = IntegrateScene(plane, scene.Meshes(1, 0), OverlapRule::BlockOrder);
  const Result all = IntegrateScene(plane, scene.Meshes(0, 1), OverlapRule::CountAll);
  const std::vector<Mesh> fineMesh = { scene.Meshes(0, 1)[0] };
  const std::vector<double> fineOnly = flowimaging_test::Integrate(plane, fineMesh, 2);
  EXPECT_GT(finest.Candidates, 12 * 12 * 12); // every fine cell and coarse ones around
  EXPECT_GT(finest.Summary.Stretches, 100);
  double worst = 0.0, worstAll = 0.0, worstLength = 0.0, maxExtra = 0.0;
  int inside = 0;
  ForEachPixel(plane, [&](double s, double t, std::size_t p, bool hit) {
    const double exact = hit ? 2.0 * (1 + 0.3 * s - 0.2 * t + 0.5 * scene.CentreZ) : 0.0;
    worst = std::fmax(worst, std::fabs(finest.Image[2 * p] - exact));
    worst = std::fmax(worst, std::fabs(order.Image[2 * p] - exact));
    worst = std::fmax(worst, std::fabs(coarseFirst.Image[2 * p] - exact));
    worstAll = std::fmax(worstAll, std::fabs(all.Image[2 * p] - exact - fineOnly[2 * p]));
    worstLength = std::fmax(worstLength, std::fabs(finest.Overlap[p] - fineOnly[2 * p + 1]));
    maxExtra = std::fmax(maxExtra, fineOnly[2 * p]);
    inside += fineOnly[2 * p + 1] > 0;
  });
  EXPECT_GT(inside, 100);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worstAll, 1e-12);
  EXPECT_LT(worstLength, 1e-12);
  EXPECT_GT(maxExtra, 0.5); // so 'Count All' is visibly wrong
}

// With a curved field each grid's interpolant differs: 'Finest Cell' takes the fine one
// inside the fine cube, 'Block Order' with the coarse cube first takes the coarse one:
// so the two images differ where rays cross the fine cube, and only there.
// The candidate search over every cell, kept from one view, serves another view of the
// same cells: a cropped view along -z keeps it, an oblique view with an image size of the
// same power of two takes it and gets the candidates and the image (bit for bit) that
// its own search gives. That it took it shows with every cell flagged (the overlap path
// for all of them: the same image to rounding); a view whose image size is four times
// larger (another tolerance) searches again.
TEST(OverlapResolution, KeptProofsServeOtherViewsOfTheSameCells)
{
  const double zero[3] = { 0, 0, 0 }, centre[3] = { 0.1, -0.15, 0.05 };
  const std::vector<double> coarse = RotatedCube(9, zero, 1.0, 0.0);
  const std::vector<double> fine = RotatedCube(13, centre, 0.45, 0.5);
  struct View
  {
    ImagePlane Plane;
    std::vector<double> Coarse, Fine, CoarseValues, FineValues;
    std::vector<Mesh> Meshes() const
    {
      const int cd[3] = { 9, 9, 9 }, fd[3] = { 13, 13, 13 };
      Mesh f = Structured(fd, this->Fine, this->FineValues, 2);
      Mesh c = Structured(cd, this->Coarse, this->CoarseValues, 2);
      f.Block = 0;
      c.Block = 1;
      return { f, c };
    }
  };
  auto view = [&](View& v, const double d[3], const double up[3], const double c[3], double size,
                int n) {
    v.Plane.SetView(d, up, c, nullptr);
    v.Plane.SetImage(size, size, n, n, nullptr);
    v.Coarse = ToView(v.Plane, coarse);
    v.Fine = ToView(v.Plane, fine);
    v.CoarseValues = LinearField(v.Coarse);
    v.FineValues = LinearField(v.Fine);
  };
  const double down[3] = { 0, 0, -1 }, oblique[3] = { 0.4, -0.3, -1 }, up[3] = { 0, 1, 0 };
  const double cropCentre[3] = { 0.3, 0.2, 0.0 }, middle[3] = { 0.05, -0.02, 0.3 };
  // Image sizes 0.8 and 0.9: overlap tolerances 0.8e-9 and 0.9e-9, both under 2^-30.
  View a, b, c;
  view(a, down, up, cropCentre, 0.8, 32);
  view(b, oblique, up, middle, 0.9, 40);
  view(c, oblique, up, middle, 3.6, 40);
  RayIntegrator::OverlapProofs kept;
  std::int64_t imagedA = 0, imagedB = 0;
  const Result inA = IntegrateScene(a.Plane, a.Meshes(), OverlapRule::FinestCell, 1, true, 0.0,
    &kept, &imagedA);
  const std::int64_t cells = 8 * 8 * 8 + 12 * 12 * 12;
  ASSERT_EQ(kept.Flags.size(), std::size_t(cells));
  EXPECT_EQ(kept.Tolerance, std::ldexp(1.0, -30));
  std::int64_t flagged = 0;
  for (const std::uint8_t f : kept.Flags)
  {
    EXPECT_TRUE(f & 2u); // every cell searched
    flagged += f & 1u;
  }
  // The crop images part of the cells; the search flagged more than it images.
  EXPECT_LT(imagedA, cells);
  EXPECT_GT(inA.Candidates, 100);
  EXPECT_GT(flagged, inA.Candidates);

  RayIntegrator::OverlapProofs ownB;
  const Result freshB = IntegrateScene(b.Plane, b.Meshes(), OverlapRule::FinestCell, 1, true, 0.0,
    &ownB, &imagedB);
  const Result keptB =
    IntegrateScene(b.Plane, b.Meshes(), OverlapRule::FinestCell, 1, true, 0.0, &kept);
  EXPECT_EQ(ownB.Flags, kept.Flags);
  EXPECT_EQ(keptB.Candidates, freshB.Candidates);
  EXPECT_EQ(keptB.Image, freshB.Image);
  EXPECT_EQ(keptB.Overlap, freshB.Overlap);

  // Every cell flagged: taken (every imaged cell a candidate), the same image to rounding.
  RayIntegrator::OverlapProofs all = kept;
  for (std::uint8_t& f : all.Flags)
    f |= 1u;
  const Result allB = IntegrateScene(b.Plane, b.Meshes(), OverlapRule::FinestCell, 1, true, 0.0, &all);
  EXPECT_EQ(allB.Candidates, imagedB);
  double peak = 0.0, worst = 0.0;
  for (std::size_t p = 0; p < allB.Image.size(); ++p)
  {
    peak = std::fmax(peak, std::fabs(freshB.Image[p]));
    worst = std::fmax(worst, std::fabs(allB.Image[p] - freshB.Image[p]));
  }
  EXPECT_GT(peak, 1.0);
  EXPECT_LT(worst, 1e-13 * peak);

  // A four times larger image (tolerance 3.6e-9, under 2^-28): searched again.
  RayIntegrator::OverlapProofs ownC;
  const Result freshC =
    IntegrateScene(c.Plane, c.Meshes(), OverlapRule::FinestCell, 1, true, 0.0, &ownC);
  const Result againC = IntegrateScene(c.Plane, c.Meshes(), OverlapRule::FinestCell, 1, true, 0.0, &all);
  EXPECT_EQ(all.Tolerance, std::ldexp(1.0, -28));
  EXPECT_EQ(all.Flags, ownC.Flags);
  EXPECT_EQ(againC.Candidates, freshC.Candidates);
  EXPECT_EQ(againC.Image, freshC.Image);
}

TEST(OverlapResolution, RulesDifferOnlyWhereGridsOverlap)
{
  OversetScene scene;
  auto curved = [](std::vector<double>& values, const std::vector<double>& view) {
    for (std::size_t p = 0; p < view.size() / 3; ++p)
    {
      const double r2 = view[3 * p] * view[3 * p] + view[3 * p + 1] * view[3 * p + 1] +
        (view[3 * p + 2] - 0.0) * (view[3 * p + 2] - 0.0);
      values[2 * p] = std::exp(-r2);
    }
  };
  curved(scene.CoarseValues, scene.CoarseView);
  curved(scene.FineValues, scene.FineView);
  const Result finest = IntegrateScene(scene.Plane, scene.Meshes(0, 1), OverlapRule::FinestCell);
  const Result coarse = IntegrateScene(scene.Plane, scene.Meshes(1, 0), OverlapRule::BlockOrder);
  double differsOutside = 0.0, differsInside = 0.0;
  for (std::size_t p = 0; p < finest.Overlap.size(); ++p)
  {
    const double d = std::fabs(finest.Image[2 * p] - coarse.Image[2 * p]);
    (finest.Overlap[p] > 0 ? differsInside : differsOutside) =
      std::fmax(finest.Overlap[p] > 0 ? differsInside : differsOutside, d);
  }
  EXPECT_LT(differsOutside, 1e-13);
  EXPECT_GT(differsInside, 1e-4);
}

// The image does not depend on the number of regions (bitwise), with candidates in play.
TEST(OverlapResolution, ImageIndependentOfRegions)
{
  const OversetScene scene;
  const Result one = IntegrateScene(scene.Plane, scene.Meshes(0, 1), OverlapRule::FinestCell, 1);
  for (int regions : { 3, 7, 16 })
  {
    const Result many = IntegrateScene(scene.Plane, scene.Meshes(0, 1), OverlapRule::FinestCell, regions);
    EXPECT_EQ(one.Image, many.Image) << regions << " regions";
    EXPECT_EQ(one.Overlap, many.Overlap) << regions << " regions";
    EXPECT_EQ(one.Summary.Stretches, many.Summary.Stretches);
  }
}

// Blocks that only share a face (or lie apart) pay nothing: no candidates when their
// boxes touch without overlapping in volume.
TEST(OverlapResolution, AxisAlignedBlocksSharingAFaceHaveNoCandidates)
{
  ImagePlane plane;
  const double d[3] = { 0.2, -0.3, -1 }, up[3] = { 0, 1, 0 }, c[3] = { 0, 0, 0 };
  plane.SetView(d, up, c, nullptr);
  plane.SetImage(4, 4, 16, 16, nullptr);
  const double left[3] = { -0.5, 0, 0 }, right[3] = { 0.5, 0, 0 };
  const std::vector<double> a = ToView(plane, RotatedCube(5, left, 0.5, 0.0));
  const std::vector<double> b = ToView(plane, RotatedCube(5, right, 0.5, 0.0));
  const std::vector<double> fa = LinearField(a), fb = LinearField(b);
  const int n[3] = { 5, 5, 5 };
  Mesh ma = Structured(n, a, fa, 2), mb = Structured(n, b, fb, 2);
  ma.Block = 0;
  mb.Block = 1;
  // View coordinates are rotated: the boxes of the two cubes overlap in view space, so
  // the cells near the shared face are candidates; resolution must find only touching
  // segments there and count nothing.
  const Result r = IntegrateScene(plane, { ma, mb }, OverlapRule::FinestCell);
  EXPECT_EQ(r.Summary.Stretches, 0);
  EXPECT_EQ(r.Summary.Length, 0.0);
  const Result plain = IntegrateScene(plane, { ma, mb }, OverlapRule::CountAll, 1, false);
  EXPECT_EQ(plain.Candidates, 0);
  double diff = 0.0;
  for (std::size_t p = 0; p < r.Image.size(); ++p)
    diff = std::fmax(diff, std::fabs(r.Image[p] - plain.Image[p]));
  EXPECT_LT(diff, 1e-13);
  // In a view aligned with the cubes, their boxes only touch: no candidates at all.
  ImagePlane aligned;
  const double dz[3] = { 0, 0, -1 };
  aligned.SetView(dz, up, c, nullptr);
  aligned.SetImage(4, 4, 16, 16, nullptr);
  const std::vector<double> a2 = ToView(aligned, RotatedCube(5, left, 0.5, 0.0));
  const std::vector<double> b2 = ToView(aligned, RotatedCube(5, right, 0.5, 0.0));
  const std::vector<double> fa2 = LinearField(a2), fb2 = LinearField(b2);
  Mesh ma2 = Structured(n, a2, fa2, 2), mb2 = Structured(n, b2, fb2, 2);
  ma2.Block = 0;
  mb2.Block = 1;
  EXPECT_EQ(IntegrateScene(aligned, { ma2, mb2 }, OverlapRule::FinestCell).Candidates, 0);
}

// The fixed-step method through resolved overlaps: every lattice depth of a ray is sampled
// once, from the winning block, so with a linear field (which both grids represent
// exactly) the image is step * sum of f over the lattice depths inside the coarse cube.
TEST(OverlapResolution, FixedStepSamplesResolvedOverlapsOnce)
{
  const OversetScene scene;
  const ImagePlane& plane = scene.Plane;
  // No lattice depth on a face of the cubes (0.3 +- 1 and 0.3 +- 0.25 k are far from
  // multiples of 0.047), so the expected sum below has no rounding ambiguity.
  const double step = 0.047;
  const Result finest =
    IntegrateScene(plane, scene.Meshes(0, 1), OverlapRule::FinestCell, 3, true, step);
  const Result all = IntegrateScene(plane, scene.Meshes(0, 1), OverlapRule::CountAll, 3, true, step);
  double worst = 0.0, extra = 0.0;
  for (int j = 0; j < plane.GetNy(); ++j)
    for (int i = 0; i < plane.GetNx(); ++i)
    {
      const double s = plane.PixelS(i), t = plane.PixelT(j);
      const std::size_t p = std::size_t(j) * plane.GetNx() + i;
      if (!(std::fabs(s + plane.Center()[0]) < 1 && std::fabs(t + plane.Center()[1]) < 1))
        continue;
      double expected = 0.0;
      for (double k = std::ceil((scene.CentreZ - 1) / step); k * step < scene.CentreZ + 1; ++k)
        expected += step * (1 + 0.3 * s - 0.2 * t + 0.5 * k * step);
      worst = std::fmax(worst, std::fabs(finest.Image[2 * p] - expected));
      extra = std::fmax(extra, all.Image[2 * p] - expected);
    }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(extra, 0.5); // counting all samples the fine cube twice
}

namespace
{
// Points of a warped lattice over [-1, 1] x [-0.6, 0.6] x [-0.5, 0.5] with nx x ny x nz
// points, columns [i0, i1] only, the whole lattice's point (i, j, k) moved by a smooth
// warp (the same for every column range, so that two ranges sharing column i agree on it
// bit for bit), shifted along x by `shift`.
std::vector<double> WarpedColumns(int nx, int ny, int nz, int i0, int i1, double shift)
{
  std::vector<double> x;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = i0; i <= i1; ++i)
      {
        const double u = -1.0 + 2.0 * i / (nx - 1), v = -0.6 + 1.2 * j / (ny - 1),
                     w = -0.5 + 1.0 * k / (nz - 1);
        x.push_back(u + 0.06 * std::sin(kPi * v) * std::cos(kPi * w) + shift);
        x.push_back(v + 0.05 * std::sin(kPi * u) * std::sin(kPi * w));
        x.push_back(w + 0.04 * std::cos(kPi * u) * std::sin(kPi * v));
      }
  return x;
}
}

// Two warped blocks that share their interface points (a conforming interface): their
// cells' boxes overlap across it in an oblique view, yet no cell is a candidate (each
// pair is proven apart), and the image equals that of the same lattice as one block.
// Shifted so that the blocks overlap by a thin slab (1e-4, far above the tolerance), the
// cells along it are candidates again and resolution finds the overlap.
TEST(OverlapResolution, ConformingWarpedBlocksAreProvenApart)
{
  ImagePlane plane;
  const double d[3] = { 0.35, -0.25, -1 }, up[3] = { 0, 1, 0 }, c[3] = { 0, 0, 0 };
  plane.SetView(d, up, c, nullptr);
  plane.SetImage(2.6, 2.0, 48, 40, nullptr);
  const int nx = 11, ny = 7, nz = 6, mid = 5;
  const std::vector<double> whole = ToView(plane, WarpedColumns(nx, ny, nz, 0, nx - 1, 0.0));
  const std::vector<double> left = ToView(plane, WarpedColumns(nx, ny, nz, 0, mid, 0.0));
  const std::vector<double> right = ToView(plane, WarpedColumns(nx, ny, nz, mid, nx - 1, 0.0));
  const std::vector<double> fw = LinearField(whole), fl = LinearField(left), fr = LinearField(right);
  const int nw[3] = { nx, ny, nz }, nl[3] = { mid + 1, ny, nz }, nr[3] = { nx - mid, ny, nz };
  Mesh mw = Structured(nw, whole, fw, 2), ml = Structured(nl, left, fl, 2),
       mr = Structured(nr, right, fr, 2);
  ml.Block = 0;
  mr.Block = 1;
  const Result one = IntegrateScene(plane, { mw }, OverlapRule::FinestCell);
  const Result two = IntegrateScene(plane, { ml, mr }, OverlapRule::FinestCell);
  // The bins alone would mark the cells next to the interface: their boxes do overlap.
  int boxPairs = 0;
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
    {
      double bl[6], br[6], common[6];
      for (int a = 0; a < 3; ++a)
      {
        bl[2 * a] = br[2 * a] = 1e300;
        bl[2 * a + 1] = br[2 * a + 1] = -1e300;
      }
      for (int dk = 0; dk < 2; ++dk)
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di)
          {
            const double* pl = &left[3 * ((mid - 1 + di) + (mid + 1) * ((j + dj) + ny * (k + dk)))];
            const double* pr = &right[3 * (di + (nx - mid) * ((j + dj) + ny * (k + dk)))];
            for (int a = 0; a < 3; ++a)
            {
              bl[2 * a] = std::fmin(bl[2 * a], pl[a]);
              bl[2 * a + 1] = std::fmax(bl[2 * a + 1], pl[a]);
              br[2 * a] = std::fmin(br[2 * a], pr[a]);
              br[2 * a + 1] = std::fmax(br[2 * a + 1], pr[a]);
            }
          }
      boxPairs += flowimaging::BoxesOverlap(bl, br, 1e-9, common);
    }
  EXPECT_GT(boxPairs, (ny - 1) * (nz - 1) / 2);
  EXPECT_EQ(two.Candidates, 0);
  EXPECT_EQ(two.Summary.Stretches, 0);
  double worst = 0.0, covered = 0.0;
  for (std::size_t p = 0; p < one.Image.size(); ++p)
  {
    worst = std::fmax(worst, std::fabs(one.Image[p] - two.Image[p]));
    covered = std::fmax(covered, one.Image[p]);
  }
  EXPECT_GT(covered, 1.0);
  EXPECT_LT(worst, 1e-13);

  // The right block moved left by 1e-4: a real (thin) overlap.
  const std::vector<double> moved = ToView(plane, WarpedColumns(nx, ny, nz, mid, nx - 1, -1e-4));
  const std::vector<double> fm = LinearField(moved);
  Mesh mm = Structured(nr, moved, fm, 2);
  mm.Block = 1;
  const Result overlapping = IntegrateScene(plane, { ml, mm }, OverlapRule::FinestCell);
  EXPECT_GE(overlapping.Candidates, 2 * (ny - 1) * (nz - 1));
  EXPECT_GT(overlapping.Summary.Stretches, 100);
}

// CellsDisjoint on single tetrahedra: apart when they share a face, an edge or a vertex,
// or when a plane parallel to an edge of each (no face plane) separates them; not apart
// when they overlap, and not when the overlap is only just above the tolerance.
TEST(OverlapResolution, CellsDisjointSeparatesTetrahedra)
{
  auto tet = [](const double (&p)[4][3]) {
    flowimaging::CellTets c;
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a)
        c.Points[k][a] = p[k][a];
    for (int k = 0; k < 4; ++k)
      c.Tets[0][k] = k;
    c.Weights[0] = 1.0;
    c.NumberOfTets = 1;
    return c;
  };
  const double base[4][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
  const double faceShared[4][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 }, { 1, 1, 1 } };
  const double edgeShared[4][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 1, 1, -0.5 }, { 1, 1, 0.5 } };
  const double vertexShared[4][3] = { { 1, 0, 0 }, { 2, 0, 0 }, { 2, 1, 0 }, { 2, 0, 1 } };
  const double overlapping[4][3] = { { 0.1, 0.1, 0.1 }, { 1, 1, 0 }, { 1, 0, 1 }, { 0, 1, 1 } };
  // Each the hull of two skew segments, a long one on the side facing the other and a
  // short one beyond: A of (-1, 0, 0)-(1, 0, 0) and (0, -+0.01, -1), B of
  // (0, -1, h)-(0, 1, h) and (-+0.01, 0, 1). For h > 0 only the plane z = h/2, parallel to
  // both long edges, separates them: no face plane does. Both are turned by 0.6 rad
  // about (1, 2, 3) so that their boxes overlap and no coordinate plane does either.
  const double crossA0[4][3] = { { -1, 0, 0 }, { 1, 0, 0 }, { 0, -0.01, -1 }, { 0, 0.01, -1 } };
  const double crossB0[4][3] = { { 0, -1, 0.001 }, { 0, 1, 0.001 }, { -0.01, 0, 1 },
    { 0.01, 0, 1 } };
  auto turn = [](const double (&p)[4][3], double lift, double (&out)[4][3]) {
    const double n = std::sqrt(14.0), a[3] = { 1 / n, 2 / n, 3 / n };
    const double c = std::cos(0.6), s = std::sin(0.6);
    for (int k = 0; k < 4; ++k)
    {
      const double q[3] = { p[k][0], p[k][1], p[k][2] + lift };
      const double aq = a[0] * q[0] + a[1] * q[1] + a[2] * q[2];
      const double cr[3] = { a[1] * q[2] - a[2] * q[1], a[2] * q[0] - a[0] * q[2],
        a[0] * q[1] - a[1] * q[0] };
      for (int d = 0; d < 3; ++d)
        out[k][d] = q[d] * c + cr[d] * s + a[d] * aq * (1 - c);
    }
  };
  double crossA[4][3], crossB[4][3], crossC[4][3];
  turn(crossA0, 0.0, crossA);
  turn(crossB0, 0.0, crossB);
  turn(crossB0, -0.002, crossC); // lowered by 0.002: the long edges pass through each other
  EXPECT_TRUE(flowimaging::CellsDisjoint(tet(base), tet(faceShared), 1e-12));
  EXPECT_TRUE(flowimaging::CellsDisjoint(tet(base), tet(edgeShared), 1e-12));
  EXPECT_TRUE(flowimaging::CellsDisjoint(tet(base), tet(vertexShared), 1e-12));
  EXPECT_TRUE(flowimaging::CellsDisjoint(tet(crossA), tet(crossB), 1e-12));
  EXPECT_FALSE(flowimaging::CellsDisjoint(tet(base), tet(overlapping), 1e-12));
  EXPECT_FALSE(flowimaging::CellsDisjoint(tet(crossA), tet(crossC), 1e-12));
  // The face-sharing tet pushed into the base by 1e-6: apart under a tolerance of 1e-5,
  // not under 1e-7.
  double pushed[4][3];
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 3; ++a)
      pushed[k][a] = faceShared[k][a] - 1e-6 / std::sqrt(3.0);
  EXPECT_TRUE(flowimaging::CellsDisjoint(tet(base), tet(pushed), 1e-5));
  EXPECT_FALSE(flowimaging::CellsDisjoint(tet(base), tet(pushed), 1e-7));
}

// The same scene with a quadratic field and the quadratic interpolant, which both grids
// represent exactly: every rule but 'Count All' gives the closed form to rounding, so the
// partly won chords were clipped with their quadratic term (QuadraticPieceIntegral).
TEST(OverlapResolution, FineCubeInCoarseCubeQuadraticFieldIsExact)
{
  OversetScene scene;
  // q = 1 + 0.3 s - 0.2 t + 0.5 z + 0.4 s^2 - 0.3 t z + 0.2 z^2 (view coordinates) and 1,
  // their gradients, no shock flag.
  auto quadratic = [](const std::vector<double>& view) {
    std::vector<double> v;
    for (std::size_t p = 0; p < view.size() / 3; ++p)
    {
      const double s = view[3 * p], t = view[3 * p + 1], z = view[3 * p + 2];
      v.insert(v.end(), { 1 + 0.3 * s - 0.2 * t + 0.5 * z + 0.4 * s * s - 0.3 * t * z + 0.2 * z * z,
        1.0, 0.3 + 0.8 * s, -0.2 - 0.3 * z, 0.5 - 0.3 * t + 0.4 * z, 0.0, 0.0, 0.0, 0.0 });
    }
    return v;
  };
  scene.CoarseValues = quadratic(scene.CoarseView);
  scene.FineValues = quadratic(scene.FineView);
  auto meshes = [&](std::int64_t fineBlock, std::int64_t coarseBlock) {
    std::vector<Mesh> m = scene.Meshes(fineBlock, coarseBlock);
    for (Mesh& mesh : m)
      mesh.Quadratic = true;
    return m;
  };
  const ImagePlane& plane = scene.Plane;
  const Result finest = IntegrateScene(plane, meshes(0, 1), OverlapRule::FinestCell);
  const Result order = IntegrateScene(plane, meshes(1, 0), OverlapRule::BlockOrder);
  EXPECT_GT(finest.Summary.Stretches, 100);
  double worst = 0.0;
  int inside = 0;
  ForEachPixel(plane, [&](double s, double t, std::size_t p, bool hit) {
    // int q dz over z in [zc - 1, zc + 1]: the odd powers of (z - zc) drop out.
    const double zc = scene.CentreZ;
    const double q0 = 1 + 0.3 * s - 0.2 * t + 0.5 * zc + 0.4 * s * s - 0.3 * t * zc + 0.2 * zc * zc;
    const double exact = hit ? 2.0 * q0 + 0.2 * 2.0 / 3.0 : 0.0;
    worst = std::fmax(worst, std::fabs(finest.Image[2 * p] - exact));
    worst = std::fmax(worst, std::fabs(order.Image[2 * p] - exact));
    inside += finest.Overlap[p] > 0;
  });
  EXPECT_GT(inside, 100);
  EXPECT_LT(worst, 1e-12);
}
