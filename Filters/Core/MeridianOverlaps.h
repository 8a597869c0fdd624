// MeridianOverlaps: overlapping 2-D pieces of an axisymmetric scene counted once
// (Documentation/overlaps.md, section "Axisymmetric pieces"). VTK-free, no MPI.
//
// A point of the meridian half-plane stands for a circle of the solid of revolution, so two
// blocks that cover the same part of the plane overlap in 3-D along every ray that crosses
// it. The overlap rule decides per point of the plane, as it decides per stretch of ray in
// 3-D: where triangles of different blocks overlap, the winner keeps the region and the
// loser is clipped to the rest, exactly (its linear field restricted to pieces of itself).
// After that every point of the plane is covered once, and the integration needs nothing
// more: the rays through the revolved pieces are exact as before.
//
// Phases (the caller exchanges the records between ranks):
//   1. BlockBoxes: the (x, r) box of every block (key) of this rank's triangles.
//   2. OverlapCandidates: the triangles whose box overlaps, with positive area, the box of
//      a block of another key (from any rank): only those can overlap another block.
//   3. AppendCandidateRecords: their geometry, key and cell measure, kCandidateRecord
//      doubles each, for every rank.
//   4. ResolveMeridianOverlaps: every candidate of this rank loses the parts of itself that
//      winning records of other blocks cover. The winners are subtracted in a canonical
//      order (key, then coordinates), so the pieces do not depend on how the blocks are
//      spread over ranks.
#ifndef flowimaging_MeridianOverlaps_h
#define flowimaging_MeridianOverlaps_h

#include "RevolvedChords.h"

#include <cstdint>
#include <vector>

namespace flowimaging
{

/// Which of two overlapping blocks keeps the overlap.
enum class MeridianRule
{
  FinestCell, // the cell of smaller revolved volume; ties to the smaller key
  BlockOrder  // the smaller key (the earlier block)
};

/// A triangle's block and its 2-D cell's measure: the revolved volume / 2 pi, that is
/// the cell's integral of r dA (every triangle of a cell carries its cell's measure).
struct MeridianOwner
{
  std::int64_t Key = 0;
  double Measure = 0.0;
};

/// Whether a cell (keyA, measureA) wins an overlap against (keyB, measureB) of another
/// block. Cells of one key never overlap each other for the rule.
bool WinsOverlap(MeridianRule rule, std::int64_t keyA, double measureA, std::int64_t keyB,
  double measureB);

/// A block's (x, r) box.
struct MeridianBox
{
  std::int64_t Key = 0;
  double XMin = 0.0, XMax = 0.0, RMin = 0.0, RMax = 0.0;
};

/// Phase 1: the box of every key among `owners` (one per triangle), in increasing key.
std::vector<MeridianBox> BlockBoxes(
  const std::vector<RevolvedTriangle>& triangles, const std::vector<MeridianOwner>& owners);

/// Phase 2: the triangles whose box overlaps with positive area the box of a block of
/// another key among `boxes` (all ranks' boxes; the same key may come from several ranks).
std::vector<std::int64_t> OverlapCandidates(const std::vector<RevolvedTriangle>& triangles,
  const std::vector<MeridianOwner>& owners, const std::vector<MeridianBox>& boxes);

/// Phase 3: appends x0, r0, x1, r1, x2, r2, key, measure of every candidate to `records`.
constexpr int kCandidateRecord = 8;
void AppendCandidateRecords(const std::vector<RevolvedTriangle>& triangles,
  const std::vector<MeridianOwner>& owners, const std::vector<std::int64_t>& candidates,
  std::vector<double>& records);

/// What ResolveMeridianOverlaps did on this rank.
struct MeridianOverlapStats
{
  std::int64_t Clipped = 0; // triangles that lost part of themselves
  std::int64_t Removed = 0; // triangles that lost all of themselves
  std::int64_t Pieces = 0;  // triangles that replace the clipped ones
};

/// Phase 4: `records` holds the candidates of every rank (this rank's among them; any
/// order). Every triangle listed in `candidates` is replaced by the pieces of itself that
/// no record of another key that wins over it (WinsOverlap) covers: convex pieces, fanned
/// into triangles carrying the triangle's linear field and, with `gradients` (one per
/// triangle), its derivatives. Pieces of area below 2^-40 of their triangle's are dropped
/// (rounding slivers along the winners' edges). `triangles`, `owners` and `gradients` are
/// rebuilt in the same order, each clipped triangle's pieces in its place.
MeridianOverlapStats ResolveMeridianOverlaps(MeridianRule rule, const std::vector<double>& records,
  const std::vector<std::int64_t>& candidates, std::vector<RevolvedTriangle>& triangles,
  std::vector<MeridianOwner>& owners, std::vector<RevolvedGradient>* gradients);

/// A convex polygon of the meridian plane, counter-clockwise (x, r) pairs.
using MeridianPolygon = std::vector<double>;

/// Twice the signed area of a polygon (positive counter-clockwise).
double PolygonArea2(const MeridianPolygon& polygon);

/// The parts of the convex `polygon` outside the triangle `w` (x0, r0, x1, r1, x2, r2, any
/// orientation), as convex polygons appended to `out`: the polygon cut by each of the
/// triangle's edge lines in turn, the part beyond the line kept, the rest cut by the next.
/// Parts of twice the area at most `minArea2` are left out. Returns false (nothing
/// appended) when the polygon and the triangle overlap by at most that: then the polygon
/// is untouched.
bool SubtractTriangle(const MeridianPolygon& polygon, const double w[6], double minArea2,
  std::vector<MeridianPolygon>& out);

} // namespace flowimaging
#endif
