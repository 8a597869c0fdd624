// MeridianOverlaps: overlapping blocks of the meridian plane clipped so that every point is
// covered once. Checked against point membership computed here (barycentric coordinates,
// not the clipper's line tests), on random triangles, shared edges, identical cells and a
// mesh with a turned patch over it; and the pieces' independence of the records' order.
#include "MeridianOverlaps.h"
#include "RevolvedChords.h"

#include "RevolvedTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using flowimaging::MeridianOwner;
using flowimaging::MeridianPolygon;
using flowimaging::MeridianRule;
using flowimaging::RevolvedTriangle;
using revolved_testing::InsidePlain;

namespace
{
// Whether (x, r) lies in the convex counter-clockwise polygon, by at least `margin` (> 0)
// or at most -margin from every edge line (0: plain test).
int InsidePolygon(const MeridianPolygon& p, double x, double r, double margin)
{
  const std::size_t n = p.size() / 2;
  bool inside = true, near = false;
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::size_t j = (i + 1) % n;
    const double ex = p[2 * j] - p[2 * i], er = p[2 * j + 1] - p[2 * i + 1];
    const double len = std::hypot(ex, er);
    if (len == 0)
      continue;
    const double d = (ex * (r - p[2 * i + 1]) - er * (x - p[2 * i])) / len;
    near = near || std::fabs(d) < margin;
    inside = inside && d >= 0;
  }
  return near ? -1 : (inside ? 1 : 0);
}

// Distance of (x, r) from the nearest edge line of triangle t (x0 r0 x1 r1 x2 r2).
double EdgeDistance(const double* t, double x, double r)
{
  double best = HUGE_VAL;
  for (int e = 0; e < 3; ++e)
  {
    const double* a = t + 2 * e;
    const double* b = t + 2 * ((e + 1) % 3);
    const double ex = b[0] - a[0], er = b[1] - a[1];
    best = std::min(best, std::fabs(ex * (r - a[1]) - er * (x - a[0])) / std::hypot(ex, er));
  }
  return best;
}

bool InTri(const double* t, double x, double r)
{
  const double X[3] = { t[0], t[2], t[4] }, R[3] = { t[1], t[3], t[5] };
  return InsidePlain(X, R, x, r);
}

RevolvedTriangle Make(const double* t, double f0, double fx, double fr)
{
  const double X[3] = { t[0], t[2], t[4] }, R[3] = { t[1], t[3], t[5] };
  double f[3];
  for (int i = 0; i < 3; ++i)
    f[i] = f0 + fx * X[i] + fr * R[i];
  RevolvedTriangle tri;
  EXPECT_TRUE(flowimaging::SetRevolvedTriangle(tri, X, R, f, false));
  return tri;
}
} // namespace

TEST(MeridianOverlaps, Rules)
{
  using flowimaging::WinsOverlap;
  EXPECT_TRUE(WinsOverlap(MeridianRule::FinestCell, 3, 1.0, 1, 2.0));  // smaller cell
  EXPECT_FALSE(WinsOverlap(MeridianRule::FinestCell, 1, 2.0, 3, 1.0));
  EXPECT_TRUE(WinsOverlap(MeridianRule::FinestCell, 1, 1.0, 3, 1.0));  // tie: smaller key
  EXPECT_FALSE(WinsOverlap(MeridianRule::FinestCell, 3, 1.0, 1, 1.0));
  EXPECT_TRUE(WinsOverlap(MeridianRule::BlockOrder, 1, 2.0, 3, 1.0));  // earlier block
  EXPECT_FALSE(WinsOverlap(MeridianRule::BlockOrder, 3, 1.0, 1, 2.0));
  EXPECT_FALSE(WinsOverlap(MeridianRule::FinestCell, 2, 1.0, 2, 5.0)); // one block
  EXPECT_FALSE(WinsOverlap(MeridianRule::BlockOrder, 2, 1.0, 2, 5.0));
}

TEST(MeridianOverlaps, SharedEdgesAndIdenticalCells)
{
  const double a[6] = { 0, 0, 1, 0, 0, 1 };
  const double b[6] = { 1, 0, 1, 1, 0, 1 }; // shares the edge (1, 0)-(0, 1) with a
  MeridianPolygon pa = { 0, 0, 1, 0, 0, 1 };
  std::vector<MeridianPolygon> out;
  EXPECT_FALSE(flowimaging::SubtractTriangle(pa, b, 0.0, out)) << "an edge in common is no overlap";
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(flowimaging::SubtractTriangle(pa, a, 0.0, out)) << "the same cell covers all of it";
  EXPECT_TRUE(out.empty());
  // Clockwise winners work alike.
  const double aw[6] = { 0, 0, 0, 1, 1, 0 };
  EXPECT_TRUE(flowimaging::SubtractTriangle(pa, aw, 0.0, out));
  EXPECT_TRUE(out.empty());
}

TEST(MeridianOverlaps, RandomTrianglesLeaveExactlyTheRest)
{
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int overlapping = 0;
  for (int trial = 0; trial < 300; ++trial)
  {
    double l[6], w[6];
    for (double& v : l)
      v = u(rng);
    for (double& v : w)
      v = 0.6 * u(rng);
    MeridianPolygon pl(l, l + 6);
    if (flowimaging::PolygonArea2(pl) < 0)
      pl = { l[0], l[1], l[4], l[5], l[2], l[3] };
    if (std::fabs(flowimaging::PolygonArea2(pl)) < 1e-3)
      continue;
    std::vector<MeridianPolygon> parts;
    const bool cut = flowimaging::SubtractTriangle(pl, w, 0.0, parts);
    overlapping += cut ? 1 : 0;
    if (!cut)
      parts.assign(1, pl);
    for (const MeridianPolygon& p : parts)
      EXPECT_GT(flowimaging::PolygonArea2(p), 0.0);
    // Sample points: in exactly one part iff in the loser and not in the winner (points
    // within 1e-9 of an edge line of either triangle or of a part left out).
    int checked = 0;
    for (int s = 0; s < 400; ++s)
    {
      const double x = u(rng), r = u(rng);
      if (EdgeDistance(l, x, r) < 1e-9 || EdgeDistance(w, x, r) < 1e-9)
        continue;
      const bool expected = InTri(l, x, r) && !(cut && InTri(w, x, r));
      int count = 0;
      bool near = false;
      for (const MeridianPolygon& p : parts)
      {
        const int in = InsidePolygon(p, x, r, 1e-9);
        near = near || in < 0;
        count += in > 0 ? 1 : 0;
      }
      if (near)
        continue;
      ++checked;
      ASSERT_EQ(count, expected ? 1 : 0) << "trial " << trial << " at (" << x << ", " << r << ")";
    }
    EXPECT_GT(checked, 300);
  }
  EXPECT_GT(overlapping, 50);
}

namespace
{
// A coarse 8 x 4 mesh of [-1, 1] x [0, 1] (block 0) and a patch of 6 x 6 cells over a square of
// side 0.6 turned by 0.3 rad about (0.1, 0.5) (block 1), every triangle with the field
// 2 + 0.5 x - 0.25 r; owners with the cells' integral of r dA.
void TwoBlocks(std::vector<RevolvedTriangle>& triangles, std::vector<MeridianOwner>& owners)
{
  auto quad = [&](const double p[4][2], std::int64_t key) {
    double measure = 0.0;
    const int tris[2][3] = { { 0, 1, 2 }, { 0, 2, 3 } };
    std::vector<RevolvedTriangle> made;
    for (const auto& t : tris)
    {
      const double v[6] = { p[t[0]][0], p[t[0]][1], p[t[1]][0], p[t[1]][1], p[t[2]][0], p[t[2]][1] };
      made.push_back(Make(v, 2.0, 0.5, -0.25));
      const double a2 = (v[2] - v[0]) * (v[5] - v[1]) - (v[3] - v[1]) * (v[4] - v[0]);
      measure += std::fabs(a2) * (v[1] + v[3] + v[5]) / 6.0;
    }
    for (const RevolvedTriangle& t : made)
    {
      triangles.push_back(t);
      owners.push_back({ key, measure });
    }
  };
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 8; ++i)
    {
      const double x0 = -1 + 0.25 * i, r0 = 0.25 * j;
      const double p[4][2] = { { x0, r0 }, { x0 + 0.25, r0 }, { x0 + 0.25, r0 + 0.25 },
        { x0, r0 + 0.25 } };
      quad(p, 0);
    }
  const double c = std::cos(0.3), s = std::sin(0.3);
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i)
    {
      double p[4][2];
      const double corner[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
      for (int k = 0; k < 4; ++k)
      {
        const double a = -0.3 + 0.1 * (i + corner[k][0]), b = -0.3 + 0.1 * (j + corner[k][1]);
        p[k][0] = 0.1 + c * a - s * b;
        p[k][1] = 0.5 + s * a + c * b;
      }
      quad(p, 1);
    }
}

std::vector<double> Records(const std::vector<RevolvedTriangle>& triangles,
  const std::vector<MeridianOwner>& owners, std::vector<std::int64_t>& candidates)
{
  const std::vector<flowimaging::MeridianBox> boxes = flowimaging::BlockBoxes(triangles, owners);
  EXPECT_EQ(boxes.size(), 2u);
  candidates = flowimaging::OverlapCandidates(triangles, owners, boxes);
  std::vector<double> records;
  flowimaging::AppendCandidateRecords(triangles, owners, candidates, records);
  return records;
}
} // namespace

TEST(MeridianOverlaps, ResolvedBlocksCoverThePlaneOnce)
{
  for (const MeridianRule rule : { MeridianRule::FinestCell, MeridianRule::BlockOrder })
  {
    std::vector<RevolvedTriangle> triangles;
    std::vector<MeridianOwner> owners;
    TwoBlocks(triangles, owners);
    const std::vector<RevolvedTriangle> before = triangles;
    std::vector<std::int64_t> candidates;
    const std::vector<double> records = Records(triangles, owners, candidates);
    // The patch's triangles are all candidates; coarse triangles far from it are not.
    EXPECT_LT(candidates.size(), triangles.size());
    const flowimaging::MeridianOverlapStats stats = flowimaging::ResolveMeridianOverlaps(
      rule, records, candidates, triangles, owners, nullptr);
    EXPECT_GT(stats.Clipped, 0);
    ASSERT_EQ(triangles.size(), owners.size());
    // The patch (finer cells) wins under Finest Cell; the coarse block (key 0) under Block Order.
    const std::int64_t winner = rule == MeridianRule::FinestCell ? 1 : 0;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> ux(-1.0, 1.0), ur(0.0, 1.0);
    int checked = 0;
    for (int s = 0; s < 20000; ++s)
    {
      const double x = ux(rng), r = ur(rng);
      // Away from every original edge line by 1e-9 (where the pieces' edges run).
      bool near = false;
      for (const RevolvedTriangle& t : before)
      {
        const double v[6] = { t.X[0], t.R[0], t.X[1], t.R[1], t.X[2], t.R[2] };
        near = near || (InTri(v, x, r) && EdgeDistance(v, x, r) < 1e-9);
      }
      int count = 0;
      double value = 0.0;
      std::int64_t key = -1;
      for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        const RevolvedTriangle& t = triangles[k];
        const double v[6] = { t.X[0], t.R[0], t.X[1], t.R[1], t.X[2], t.R[2] };
        if (!InTri(v, x, r))
          continue;
        near = near || EdgeDistance(v, x, r) < 1e-9;
        ++count;
        value = t.F0 + t.Fx * (x - t.X[0]) + t.Fr * (r - t.R[0]);
        key = owners[k].Key;
      }
      if (near)
        continue;
      ++checked;
      ASSERT_EQ(count, 1) << "(" << x << ", " << r << ")";
      EXPECT_NEAR(value, 2.0 + 0.5 * x - 0.25 * r, 1e-14);
      // Inside the patch's square the winner holds the point.
      const double c = std::cos(0.3), sn = std::sin(0.3);
      const double a = c * (x - 0.1) + sn * (r - 0.5), b = -sn * (x - 0.1) + c * (r - 0.5);
      if (std::fabs(a) < 0.3 && std::fabs(b) < 0.3)
        EXPECT_EQ(key, winner);
    }
    EXPECT_GT(checked, 15000);
  }
}

TEST(MeridianOverlaps, PiecesDoNotDependOnTheRecordsOrder)
{
  std::vector<RevolvedTriangle> a, b;
  std::vector<MeridianOwner> oa, ob;
  TwoBlocks(a, oa);
  TwoBlocks(b, ob);
  std::vector<std::int64_t> candidates;
  std::vector<double> records = Records(a, oa, candidates);
  flowimaging::ResolveMeridianOverlaps(MeridianRule::FinestCell, records, candidates, a, oa, nullptr);
  // The same records in reverse order (as another spread over ranks would send them).
  const std::size_t n = records.size() / flowimaging::kCandidateRecord;
  std::vector<double> reversed;
  for (std::size_t k = n; k-- > 0;)
    reversed.insert(reversed.end(), records.begin() + std::ptrdiff_t(k * flowimaging::kCandidateRecord),
      records.begin() + std::ptrdiff_t((k + 1) * flowimaging::kCandidateRecord));
  flowimaging::ResolveMeridianOverlaps(MeridianRule::FinestCell, reversed, candidates, b, ob, nullptr);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    for (int i = 0; i < 3; ++i)
    {
      EXPECT_EQ(a[k].X[i], b[k].X[i]);
      EXPECT_EQ(a[k].R[i], b[k].R[i]);
    }
}
