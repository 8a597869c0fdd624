#include "OverlapResolution.h"

#include "CellChords.h"
#include "RayIntegration.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <numeric>

namespace flowimaging
{

const char* OverlapRuleName(OverlapRule rule)
{
  switch (rule)
  {
    case OverlapRule::BlockOrder:
      return "Block Order";
    case OverlapRule::CountAll:
      return "Count All";
    case OverlapRule::FinestCell:
      break;
  }
  return "Finest Cell";
}

namespace
{
// At most this many bins (4 bytes each): 64 MiB whatever the scene.
constexpr std::int64_t kMaxBins = std::int64_t(1) << 24;
// Bins per axis: an index must fit an int with room for the product above.
constexpr double kMaxBinsPerAxis = double(1 << 20);
}

namespace
{
// The separating-axis test below: along an axis n, tetrahedra a and b are apart when
// their projections overlap by at most `tolerance` (a length, so the slack scales with
// |n|; |n|_1 >= |n|_2 bounds it). A vanishing or non-finite axis separates nothing.
double AxisNorm(const double n[3])
{
  return std::fabs(n[0]) + std::fabs(n[1]) + std::fabs(n[2]);
}

bool UsableAxis(double norm)
{
  return norm > 0.0 && std::isfinite(norm);
}

// Projection [lo, hi] of a tetrahedron on the axis n.
void Project(const double* const p[4], const double n[3], double& lo, double& hi)
{
  lo = hi = n[0] * p[0][0] + n[1] * p[0][1] + n[2] * p[0][2];
  for (int k = 1; k < 4; ++k)
  {
    const double d = n[0] * p[k][0] + n[1] * p[k][1] + n[2] * p[k][2];
    lo = d < lo ? d : lo;
    hi = d > hi ? d : hi;
  }
}

bool Apart(double aLo, double aHi, double bLo, double bHi, double slack)
{
  return aHi <= bLo + slack || bHi <= aLo + slack;
}

void Cross3(const double u[3], const double v[3], double n[3])
{
  n[0] = u[1] * v[2] - u[2] * v[1];
  n[1] = u[2] * v[0] - u[0] * v[2];
  n[2] = u[0] * v[1] - u[1] * v[0];
}

const int kFaces[4][3] = { { 1, 2, 3 }, { 0, 2, 3 }, { 0, 1, 3 }, { 0, 1, 2 } };
const int kEdges[6][2] = { { 0, 1 }, { 0, 2 }, { 0, 3 }, { 1, 2 }, { 1, 3 }, { 2, 3 } };

// Separating-axis test of two prepared tetrahedra (touching counts as apart): face
// normals of both first (they separate tetrahedra that share a face, and most others),
// then the cross products of an edge of each.
bool TetsDisjoint(const SeparationTets::Tet& a, const SeparationTets::Tet& b, double tolerance)
{
  for (int f = 0; f < 4; ++f)
  {
    double lo, hi;
    if (UsableAxis(a.Norm[f]))
    {
      Project(b.P, a.Normal[f], lo, hi);
      if (Apart(a.Lo[f], a.Hi[f], lo, hi, tolerance * a.Norm[f]))
        return true;
    }
    if (UsableAxis(b.Norm[f]))
    {
      Project(a.P, b.Normal[f], lo, hi);
      if (Apart(lo, hi, b.Lo[f], b.Hi[f], tolerance * b.Norm[f]))
        return true;
    }
  }
  for (const auto& u : a.Edge)
    for (const auto& v : b.Edge)
    {
      double n[3];
      Cross3(u, v, n);
      const double norm = AxisNorm(n);
      if (!UsableAxis(norm))
        continue;
      double aLo, aHi, bLo, bHi;
      Project(a.P, n, aLo, aHi);
      Project(b.P, n, bLo, bHi);
      if (Apart(aLo, aHi, bLo, bHi, tolerance * norm))
        return true;
    }
  return false;
}

// BoxesOverlap without the common box.
bool BoxesMeet(const double a[6], const double b[6], double tolerance)
{
  for (int i = 0; i < 3; ++i)
    if (!(FMin(a[2 * i + 1], b[2 * i + 1]) - FMax(a[2 * i], b[2 * i]) > tolerance))
      return false;
  return true;
}
}

void PrepareSeparation(const CellTets& cell, SeparationTets& out)
{
  out.NumberOfTets = cell.NumberOfTets;
  for (int t = 0; t < cell.NumberOfTets; ++t)
  {
    SeparationTets::Tet& tet = out.Tets[t];
    const double* const* p = tet.P;
    for (int k = 0; k < 4; ++k)
      tet.P[k] = cell.Points[cell.Tets[t][k]];
    for (int i = 0; i < 3; ++i)
    {
      tet.Box[2 * i] = tet.Box[2 * i + 1] = p[0][i];
      for (int k = 1; k < 4; ++k)
      {
        tet.Box[2 * i] = p[k][i] < tet.Box[2 * i] ? p[k][i] : tet.Box[2 * i];
        tet.Box[2 * i + 1] = p[k][i] > tet.Box[2 * i + 1] ? p[k][i] : tet.Box[2 * i + 1];
      }
    }
    tet.Axes = false;
    for (int i = 0; i < 6; i += 2)
    {
      out.Box[i] = t == 0 ? tet.Box[i] : FMin(out.Box[i], tet.Box[i]);
      out.Box[i + 1] = t == 0 ? tet.Box[i + 1] : FMax(out.Box[i + 1], tet.Box[i + 1]);
    }
  }
}

namespace
{
void PrepareAxes(SeparationTets::Tet& tet)
{
  if (tet.Axes)
    return;
  const double* const* p = tet.P;
  for (int f = 0; f < 4; ++f)
  {
    const int* v = kFaces[f];
    const double u[3] = { p[v[1]][0] - p[v[0]][0], p[v[1]][1] - p[v[0]][1],
      p[v[1]][2] - p[v[0]][2] };
    const double w[3] = { p[v[2]][0] - p[v[0]][0], p[v[2]][1] - p[v[0]][1],
      p[v[2]][2] - p[v[0]][2] };
    Cross3(u, w, tet.Normal[f]);
    tet.Norm[f] = AxisNorm(tet.Normal[f]);
    Project(p, tet.Normal[f], tet.Lo[f], tet.Hi[f]);
  }
  for (int e = 0; e < 6; ++e)
    for (int i = 0; i < 3; ++i)
      tet.Edge[e][i] = p[kEdges[e][1]][i] - p[kEdges[e][0]][i];
  tet.Axes = true;
}
}

bool CellsDisjoint(SeparationTets& a, SeparationTets& b, double tolerance)
{
  // Pairs of tetrahedra whose boxes meet (to within the tolerance; the coordinate axes
  // come first). A box that misses the other cell's box misses each of its tetrahedra's,
  // so those are left out first.
  int near[kMaxTetsPerCell];
  int nearB = 0;
  for (int tb = 0; tb < b.NumberOfTets; ++tb)
    if (BoxesMeet(b.Tets[tb].Box, a.Box, tolerance))
      near[nearB++] = tb;
  for (int ta = 0; ta < a.NumberOfTets; ++ta)
  {
    if (!BoxesMeet(a.Tets[ta].Box, b.Box, tolerance))
      continue;
    for (int k = 0; k < nearB; ++k)
    {
      const int tb = near[k];
      if (!BoxesMeet(a.Tets[ta].Box, b.Tets[tb].Box, tolerance))
        continue;
      PrepareAxes(a.Tets[ta]);
      PrepareAxes(b.Tets[tb]);
      if (!TetsDisjoint(a.Tets[ta], b.Tets[tb], tolerance))
        return false;
    }
  }
  return true;
}

bool CellsDisjoint(const CellTets& a, const CellTets& b, double tolerance)
{
  SeparationTets sa, sb;
  PrepareSeparation(a, sa);
  PrepareSeparation(b, sb);
  return CellsDisjoint(sa, sb, tolerance);
}

bool BoxesOverlap(const double a[6], const double b[6], double tolerance, double intersection[6])
{
  for (int i = 0; i < 3; ++i)
  {
    intersection[2 * i] = FMax(a[2 * i], b[2 * i]);
    intersection[2 * i + 1] = FMin(a[2 * i + 1], b[2 * i + 1]);
    if (!(intersection[2 * i + 1] - intersection[2 * i] > tolerance))
      return false;
  }
  return true;
}

void BinGrid::Setup(const double box[6], std::int64_t bins)
{
  bins = std::max<std::int64_t>(1, std::min(bins, kMaxBins));
  // Cubic bins of edge h with about `bins` of them over the box's positive extents.
  double volume = 1.0;
  int axes = 0;
  for (int i = 0; i < 3; ++i)
  {
    const double e = box[2 * i + 1] - box[2 * i];
    if (e > 0.0)
    {
      volume *= e;
      ++axes;
    }
  }
  double h = axes > 0 ? std::pow(volume / double(bins), 1.0 / axes) : 1.0;
  for (;;)
  {
    double product = 1.0;
    for (int i = 0; i < 3; ++i)
    {
      const double e = box[2 * i + 1] - box[2 * i];
      const double n = e > 0.0 ? std::fmin(kMaxBinsPerAxis, std::fmax(1.0, std::ceil(e / h))) : 1.0;
      this->Dims[i] = int(n);
      this->InverseStep[i] = e > 0.0 ? n / e : 0.0;
      this->Origin[i] = box[2 * i];
      product *= n;
    }
    if (product <= double(kMaxBins))
      break;
    h *= 1.25; // rounding up per axis overshot the cap: coarser bins
  }
}

bool BinGrid::Range(const double cell[6], int lo[3], int hi[3]) const
{
  for (int i = 0; i < 3; ++i)
  {
    const double a = (cell[2 * i] - this->Origin[i]) * this->InverseStep[i];
    const double b = (cell[2 * i + 1] - this->Origin[i]) * this->InverseStep[i];
    // Outside the grid (or not a number): no bin.
    if (!(b >= 0.0 && a <= double(this->Dims[i])))
      return false;
    lo[i] = int(std::fmin(std::fmax(std::floor(a), 0.0), double(this->Dims[i] - 1)));
    hi[i] = int(std::fmin(std::fmax(std::floor(b), 0.0), double(this->Dims[i] - 1)));
  }
  return true;
}

void OverlapBins::Setup(const double box[6], std::int64_t bins)
{
  this->Grid.Setup(box, bins);
  this->Owner.assign(this->Grid.NumberOfBins(), -1);
}

void OverlapBins::Mark(const double cell[6], int block)
{
  this->Grid.ForEachBin(cell, [&](std::size_t b) {
    std::int32_t& o = this->Owner[b];
    o = o == -1 ? block : (o == block ? o : -2);
  });
}

bool OverlapBins::Shared(const double cell[6], int block) const
{
  bool shared = false;
  this->Grid.ForEachBin(cell, [&](std::size_t b) {
    const std::int32_t o = this->Owner[b];
    shared = shared || (o != -1 && o != block);
  });
  return shared;
}

namespace
{
constexpr std::int64_t kNoWinner = std::numeric_limits<std::int64_t>::max();

// What ResolveRay adds segments to: their end values (2 nq per segment, f at Z0 then f at
// Z1), the fixed lattice step (0: exact) and the integral (nq values).
struct SegmentAdder
{
  const double* Values;
  int Nq;
  double Step;
  double* Integral;
  const double* Curvatures; // nq per segment, or null (linear)

  // Piece [a, b) of segment s (oriented lo -> hi), exactly or by the fixed-step lattice.
  void AddPiece(const RaySegment& s, double a, double b) const
  {
    const int nq = this->Nq;
    const double* f = this->Values + std::size_t(s.Value) * 2 * nq;
    const bool forward = s.Z0 <= s.Z1;
    const double lo = forward ? s.Z0 : s.Z1, hi = forward ? s.Z1 : s.Z0;
    const double* fLo = forward ? f : f + nq;
    const double* fHi = forward ? f + nq : f;
    const double weight = forward ? s.Weight : -s.Weight;
    if (this->Step > 0.0)
    {
      const double step = this->Step;
      double offset = 0.0;
      const double m = LatticeSum(lo, hi, a, b, step, &offset);
      if (m > 0.0)
      {
        const double squares =
          this->Curvatures ? LatticeQuadraticSum(lo, hi, a, b, step) : 0.0;
        for (int q = 0; q < nq; ++q)
          this->Integral[q] += weight * step *
            (m * fLo[q] + (fHi[q] - fLo[q]) * offset / (hi - lo) +
              (this->Curvatures ? this->Curvature(s, q) * squares : 0.0));
      }
      return;
    }
    const double inverse = 1.0 / (hi - lo);
    const double ua = (a - lo) * inverse, ub = (b - lo) * inverse;
    const double scale = 0.5 * (b - a) * weight;
    const double piece = this->Curvatures ? QuadraticPieceIntegral(lo, hi, a, b) : 0.0;
    for (int q = 0; q < nq; ++q)
    {
      const double fa = fLo[q] + (fHi[q] - fLo[q]) * ua;
      const double fb = fLo[q] + (fHi[q] - fLo[q]) * ub;
      this->Integral[q] += scale * (fa + fb);
      if (this->Curvatures)
        this->Integral[q] += weight * this->Curvature(s, q) * piece;
    }
  }

  // c of segment s (symmetric in its ends: the same for either orientation).
  double Curvature(const RaySegment& s, int q) const
  {
    return this->Curvatures[std::size_t(s.Value) * std::size_t(this->Nq) + std::size_t(q)];
  }

  // The whole segment, as the direct path adds it: chord (f0 + f1) / 2 (signed chord).
  void AddWhole(const RaySegment& s) const
  {
    if (this->Step > 0.0)
    {
      this->AddPiece(s, std::fmin(s.Z0, s.Z1), std::fmax(s.Z0, s.Z1));
      return;
    }
    const int nq = this->Nq;
    const double* f = this->Values + std::size_t(s.Value) * 2 * nq;
    const double chord = s.Z1 - s.Z0;
    const double scale = 0.5 * chord * s.Weight;
    for (int q = 0; q < nq; ++q)
      this->Integral[q] += scale * (f[q] + f[nq + q]);
    if (this->Curvatures) // int c (z - Z0)(z - Z1) dz over the chord = -c chord^3 / 6
      for (int q = 0; q < nq; ++q)
        this->Integral[q] -= s.Weight * this->Curvature(s, q) * chord * chord * chord / 6.0;
  }
};

bool OneBlock(const RaySegment* const* segments, int count)
{
  bool oneBlock = true;
  for (int k = 1; k < count && oneBlock; ++k)
    oneBlock = segments[k]->Block == segments[0]->Block;
  return oneBlock;
}

// Elementary intervals: between consecutive distinct end points of all segments
// (scratch.Breaks); segment k spans intervals [First[k], Last[k]). Returns their number.
int ElementaryIntervals(const RaySegment* const* segments, int count, ResolveScratch& scratch)
{
  std::vector<double>& breaks = scratch.Breaks;
  breaks.clear();
  for (int k = 0; k < count; ++k)
  {
    breaks.push_back(segments[k]->Z0);
    breaks.push_back(segments[k]->Z1);
  }
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  scratch.First.resize(std::size_t(count));
  scratch.Last.resize(std::size_t(count));
  for (int k = 0; k < count; ++k)
  {
    const double lo = std::fmin(segments[k]->Z0, segments[k]->Z1);
    const double hi = std::fmax(segments[k]->Z0, segments[k]->Z1);
    scratch.First[std::size_t(k)] =
      int(std::lower_bound(breaks.begin(), breaks.end(), lo) - breaks.begin());
    scratch.Last[std::size_t(k)] =
      int(std::lower_bound(breaks.begin(), breaks.end(), hi) - breaks.begin());
  }
  return int(breaks.size()) - 1;
}

// The net oriented coverage of block's segments (scratch.Net) and their smallest cell
// volume (scratch.BlockVolume; 0 unless byVolume) on each interval.
void BlockCoverage(const RaySegment* const* segments, int count, std::int64_t block,
  bool byVolume, ResolveScratch& scratch)
{
  std::fill(scratch.Net.begin(), scratch.Net.end(), 0.0);
  std::fill(scratch.BlockVolume.begin(), scratch.BlockVolume.end(),
    std::numeric_limits<double>::infinity());
  for (int k = 0; k < count; ++k)
  {
    const RaySegment& s = *segments[k];
    if (s.Block != block)
      continue;
    const double oriented = s.Z0 <= s.Z1 ? s.Weight : -s.Weight;
    for (int i = scratch.First[std::size_t(k)]; i < scratch.Last[std::size_t(k)]; ++i)
    {
      scratch.Net[std::size_t(i)] += oriented;
      scratch.BlockVolume[std::size_t(i)] =
        std::fmin(scratch.BlockVolume[std::size_t(i)], byVolume ? s.CellVolume : 0.0);
    }
  }
}

// Per interval: how many times the blocks cover it (scratch.Total), and the winner
// (scratch.Winner: smallest (volume, block) for 'Finest Cell', smallest block for 'Block
// Order'; kNoWinner where covered once or not at all). Coverage counts oriented weights:
// block b covers an interval net_b times, the sum of its segments' oriented weights
// there. A ray exactly along an edge or through a vertex shared by several blocks meets
// chords of +1 and -1 in different blocks (the tie rules count such a ray once in total,
// not once per block), so only a total of two or more is an overlap; there the winner is
// chosen among the blocks of positive net, and only it adds.
void ChooseWinners(OverlapRule rule, const RaySegment* const* segments, int count,
  int intervals, ResolveScratch& scratch)
{
  const std::size_t ni = std::size_t(std::max(intervals, 0));
  scratch.Winner.assign(ni, kNoWinner);
  scratch.WinnerVolume.assign(ni, std::numeric_limits<double>::infinity());
  scratch.Total.assign(ni, 0.0);
  scratch.Net.resize(ni);
  scratch.BlockVolume.resize(ni);
  const bool byVolume = rule == OverlapRule::FinestCell;
  scratch.Blocks.clear();
  for (int k = 0; k < count; ++k)
    scratch.Blocks.push_back(segments[k]->Block);
  std::sort(scratch.Blocks.begin(), scratch.Blocks.end());
  scratch.Blocks.erase(
    std::unique(scratch.Blocks.begin(), scratch.Blocks.end()), scratch.Blocks.end());
  for (const std::int64_t block : scratch.Blocks)
  {
    BlockCoverage(segments, count, block, byVolume, scratch);
    for (std::size_t i = 0; i < ni; ++i)
    {
      const double net = std::round(scratch.Net[i]); // weights are +-1
      scratch.Total[i] += net;
      if (net < 1.0)
        continue;
      const double volume = scratch.BlockVolume[i];
      if (volume < scratch.WinnerVolume[i] ||
        (volume == scratch.WinnerVolume[i] && block < scratch.Winner[i]))
      {
        scratch.WinnerVolume[i] = volume;
        scratch.Winner[i] = block;
      }
    }
  }
  // Covered once (or not at all): no resolution, every segment there adds.
  for (std::size_t i = 0; i < ni; ++i)
    if (scratch.Total[i] < 2.0)
      scratch.Winner[i] = kNoWinner;
}

// Report the stretches covered by several blocks (longer than the tolerance).
void ReportStretches(
  const ResolveScratch& scratch, int intervals, double tolerance, OverlapSummary& summary)
{
  const std::vector<double>& breaks = scratch.Breaks;
  bool inStretch = false;
  for (int i = 0; i < intervals; ++i)
  {
    const double length = breaks[std::size_t(i) + 1] - breaks[std::size_t(i)];
    if (scratch.Total[std::size_t(i)] >= 2.0 && length > tolerance)
    {
      summary.Length += length;
      if (!inStretch)
        ++summary.Stretches;
      inStretch = true;
    }
    else if (length > tolerance)
      inStretch = false;
  }
}

// Add what segment s (spanning intervals [first, last)) wins: whole, or clipped to its
// runs of won intervals. Intervals covered once keep all their segments.
void AddWon(const SegmentAdder& adder, const RaySegment& s, int first, int last,
  const ResolveScratch& scratch)
{
  auto wins = [&](int i) {
    const std::int64_t w = scratch.Winner[std::size_t(i)];
    return w == s.Block || w == kNoWinner;
  };
  bool all = true;
  for (int i = first; i < last && all; ++i)
    all = wins(i);
  if (all)
  {
    adder.AddWhole(s);
    return;
  }
  for (int i = first; i < last;)
  {
    if (!wins(i))
    {
      ++i;
      continue;
    }
    int end = i;
    while (end < last && wins(end))
      ++end;
    adder.AddPiece(s, scratch.Breaks[std::size_t(i)], scratch.Breaks[std::size_t(end)]);
    i = end;
  }
}
} // namespace

void ResolveRay(OverlapRule rule, const RaySegment* const* segments, int count,
  const double* values, int nq, double tolerance, double* integral, OverlapSummary& summary,
  ResolveScratch& scratch, double step, const double* curvatures)
{
  const SegmentAdder adder{ values, nq, step, integral, curvatures };
  if (OneBlock(segments, count))
  {
    for (int k = 0; k < count; ++k)
      adder.AddWhole(*segments[k]);
    return;
  }
  const int intervals = ElementaryIntervals(segments, count, scratch);
  ChooseWinners(rule, segments, count, intervals, scratch);
  ReportStretches(scratch, intervals, tolerance, summary);
  for (int k = 0; k < count; ++k)
  {
    if (rule == OverlapRule::CountAll)
      adder.AddWhole(*segments[k]);
    else
      AddWon(adder, *segments[k], scratch.First[std::size_t(k)], scratch.Last[std::size_t(k)],
        scratch);
  }
}


// ---- Candidate search: which cells may overlap a cell of another block ----------------
namespace
{
// Axis-aligned bounding box (xmin, xmax, ymin, ymax, zmin, zmax) of n points.
void CellBox(const double* const pts[], int n, double box[6])
{
  for (int a = 0; a < 3; ++a)
  {
    box[2 * a] = box[2 * a + 1] = pts[0][a];
    for (int k = 1; k < n; ++k)
    {
      box[2 * a] = FMin(box[2 * a], pts[k][a]);
      box[2 * a + 1] = FMax(box[2 * a + 1], pts[k][a]);
    }
  }
}

// Dense index of a block key among the sorted keys.
int KeyIndex(const std::vector<std::int64_t>& keys, std::int64_t key)
{
  return int(std::lower_bound(keys.begin(), keys.end(), key) - keys.begin());
}

// nb empty boxes (+inf, -inf on each axis), 6 doubles each.
std::vector<double> EmptyBoxes(std::size_t nb)
{
  std::vector<double> boxes(6 * nb);
  for (std::size_t b = 0; b < nb; ++b)
    for (int a = 0; a < 3; ++a)
    {
      boxes[6 * b + 2 * a] = std::numeric_limits<double>::infinity();
      boxes[6 * b + 2 * a + 1] = -std::numeric_limits<double>::infinity();
    }
  return boxes;
}

// The scene: the union of the blocks' boxes (those with an imaged cell); zero if none.
void SceneBox(const std::vector<double>& boxes, double scene[6])
{
  for (int i = 0; i < 6; ++i)
    scene[i] = 0.0;
  bool any = false;
  for (std::size_t b = 0; b < boxes.size() / 6; ++b)
  {
    if (!(boxes[6 * b] <= boxes[6 * b + 1]))
      continue; // no imaged cell
    for (int a = 0; a < 3; ++a)
    {
      scene[2 * a] = any ? FMin(scene[2 * a], boxes[6 * b + 2 * a]) : boxes[6 * b + 2 * a];
      scene[2 * a + 1] =
        any ? FMax(scene[2 * a + 1], boxes[6 * b + 2 * a + 1]) : boxes[6 * b + 2 * a + 1];
    }
    any = true;
  }
}

// into = box (first) or the bounding box of into and box.
void Widen(double* into, const double* box, bool first)
{
  for (int i = 0; i < 3; ++i)
  {
    into[2 * i] = first ? box[2 * i] : std::fmin(into[2 * i], box[2 * i]);
    into[2 * i + 1] = first ? box[2 * i + 1] : std::fmax(into[2 * i + 1], box[2 * i + 1]);
  }
}

// Pairs of blocks whose boxes overlap in volume (beyond `tolerance`): cells may overlap
// only inside their common boxes. Each block keeps the common boxes of its pairs in
// common (6 per box; past kMaxCommonBoxes of them, their bounding box), and `region`
// bounds them all. False when no pair overlaps.
bool CommonBoxes(const std::vector<double>& boxes, double tolerance,
  std::vector<std::vector<double>>& common, double region[6])
{
  constexpr std::size_t kMaxCommonBoxes = 16;
  const std::size_t nb = boxes.size() / 6;
  common.assign(nb, std::vector<double>());
  bool overlapping = false;
  for (std::size_t a = 0; a < nb; ++a)
    for (std::size_t b = a + 1; b < nb; ++b)
    {
      double both[6];
      if (!BoxesOverlap(&boxes[6 * a], &boxes[6 * b], tolerance, both))
        continue;
      for (const std::size_t x : { a, b })
        common[x].insert(common[x].end(), both, both + 6);
      Widen(region, both, !overlapping);
      overlapping = true;
    }
  if (!overlapping)
    return false;
  for (std::vector<double>& list : common)
    if (list.size() > 6 * kMaxCommonBoxes)
    {
      for (std::size_t k = 6; k < list.size(); k += 6)
        Widen(list.data(), &list[k], false);
      list.resize(6);
    }
  return true;
}

// The dense block index (in keys) and box of global cell g when it takes part in the
// search (imaged, or with `all` any cell that some view could integrate), else -1.
int ImagedBox(const RayIntegrator& in, const std::vector<std::int64_t>& keys, std::int64_t g,
  bool all, double box[6])
{
  if (!(all ? in.IsSearchable(g) : in.IsImaged(g)))
    return -1;
  CellKind kind;
  const double* pts[8];
  const double* vals[8];
  CellBox(pts, in.GetCell(g, kind, pts, vals), box);
  return KeyIndex(keys, in.GetBlock(g));
}

// Bounding box of each block's imaged cells (6 per dense block index; empty boxes are
// +inf, -inf).
std::vector<double> BlockBoxes(
  const RayIntegrator& in, const std::vector<std::int64_t>& keys, bool all)
{
  std::vector<double> boxes = EmptyBoxes(keys.size());
  std::mutex merge;
  in.ForCellRanges([&](std::int64_t begin, std::int64_t end) {
    std::vector<double> local = EmptyBoxes(keys.size());
    double box[6];
    for (std::int64_t g = begin; g < end; ++g)
    {
      const int b = ImagedBox(in, keys, g, all, box);
      if (b < 0)
        continue;
      double* bb = local.data() + 6 * std::size_t(b);
      for (int a = 0; a < 3; ++a)
      {
        bb[2 * a] = FMin(bb[2 * a], box[2 * a]);
        bb[2 * a + 1] = FMax(bb[2 * a + 1], box[2 * a + 1]);
      }
    }
    const std::lock_guard<std::mutex> lock(merge);
    for (std::size_t i = 0; i < boxes.size(); i += 2)
    {
      boxes[i] = FMin(boxes[i], local[i]);
      boxes[i + 1] = FMax(boxes[i + 1], local[i + 1]);
    }
  });
  return boxes;
}

// The imaged cells that reach into a common box of their block (1 per global cell).
std::vector<char> NearCells(const RayIntegrator& in, const std::vector<std::int64_t>& keys,
  const std::vector<std::vector<double>>& common, bool all)
{
  std::vector<char> near(std::size_t(in.GetNumberOfCells()), 0);
  in.ForCellRanges([&](std::int64_t begin, std::int64_t end) {
    double box[6];
    for (std::int64_t g = begin; g < end; ++g)
    {
      const int b = ImagedBox(in, keys, g, all, box);
      if (b < 0)
        continue;
      const std::vector<double>& list = common[std::size_t(b)];
      for (std::size_t k = 0; k < list.size() && !near[std::size_t(g)]; k += 6)
      {
        const double* c = &list[k];
        near[std::size_t(g)] = !(box[1] < c[0] || box[0] > c[1] || box[3] < c[2] ||
          box[2] > c[3] || box[5] < c[4] || box[4] > c[5]);
      }
    }
  });
  return near;
}

// The near cells, appended to `cells` with their boxes and dense block indices; returns
// those whose bins over `region` a cell of another block shares (indices into `cells`).
std::vector<std::size_t> SharedCells(const RayIntegrator& in, const std::vector<char>& near,
  const std::vector<std::int64_t>& keys, const double region[6], std::vector<std::int64_t>& cells,
  std::vector<double>& cellBoxes, std::vector<int>& cellBlock)
{
  CellKind kind;
  const double* pts[8];
  const double* vals[8];
  double box[6];
  for (std::int64_t g = 0; g < in.GetNumberOfCells(); ++g)
  {
    if (!near[std::size_t(g)])
      continue;
    CellBox(pts, in.GetCell(g, kind, pts, vals), box);
    cells.push_back(g);
    cellBoxes.insert(cellBoxes.end(), box, box + 6);
    cellBlock.push_back(KeyIndex(keys, in.GetBlock(g)));
  }
  // About one bin per such cell: bins then resolve cells of the finer grids.
  OverlapBins bins;
  bins.Setup(region, std::int64_t(cells.size()));
  for (std::size_t c = 0; c < cells.size(); ++c)
    bins.Mark(&cellBoxes[6 * c], cellBlock[c]);
  std::vector<std::size_t> marked;
  for (std::size_t c = 0; c < cells.size(); ++c)
    if (bins.Shared(&cellBoxes[6 * c], cellBlock[c]))
      marked.push_back(c);
  return marked;
}

// Lists of the marked cells (indices into `marked`) touching each of about marked.size()
// bins of grid over the region: bin b's in members[first[b], first[b + 1]).
void MarkedCellLists(const std::vector<double>& cellBoxes, const std::vector<std::size_t>& marked,
  const double region[6], BinGrid& grid, std::vector<std::int64_t>& first,
  std::vector<std::int32_t>& members)
{
  const std::size_t n = marked.size();
  grid.Setup(region, std::int64_t(n));
  first.assign(grid.NumberOfBins() + 1, 0);
  for (std::size_t u = 0; u < n; ++u)
    grid.ForEachBin(&cellBoxes[6 * marked[u]], [&](std::size_t b) { ++first[b + 1]; });
  std::partial_sum(first.begin(), first.end(), first.begin());
  members.resize(std::size_t(first.back()));
  std::vector<std::int64_t> next(first.begin(), first.end() - 1);
  for (std::size_t u = 0; u < n; ++u)
    grid.ForEachBin(&cellBoxes[6 * marked[u]],
      [&](std::size_t b) { members[std::size_t(next[b]++)] = std::int32_t(u); });
}

// Bins say which cells of different blocks come near each other, not which overlap:
// across a conforming interface every cell next to it is marked, as warped cells' boxes
// overlap there although the cells do not. Each marked cell's box-overlapping cells of
// other blocks are found through a grid of cell lists (about one bin per marked cell),
// and every such pair is tested once (CellsDisjoint); a cell stays a candidate only if
// one of its pairs is not proven apart.
// Tolerance (OverlapCandidates): the overlap tolerance (overlaps shorter than it are
// rounding, see ResolveRay), at least 32 eps of the coordinates' magnitude (rounding of
// the separating-axis projections far from the origin).
// Of the `marked` cells (indices into `cells`, with their boxes and dense block indices),
// those not proven apart from every box-overlapping marked cell of another block (1).
std::vector<char> ProveApart(const RayIntegrator& in, const std::vector<std::int64_t>& cells,
  const std::vector<double>& cellBoxes, const std::vector<int>& cellBlock,
  const std::vector<std::size_t>& marked, const double region[6], double tolerance)
{
  const std::size_t n = marked.size();
  if (n == 0)
    return std::vector<char>();
  BinGrid grid;
  std::vector<std::int64_t> first;
  std::vector<std::int32_t> members;
  MarkedCellLists(cellBoxes, marked, region, grid, first, members);

  // Every pair (u, v > u) of different blocks whose boxes overlap, once (`seen` stamps the
  // v already met from u, as a pair shares several bins). Ranges of u run on several
  // threads: a cell is a candidate when any of its pairs is not proven apart, so the flags
  // only ever go from 0 to 1 and the result does not depend on the order (a pair is
  // skipped only when both of its cells are already flagged).
  std::vector<std::atomic<char>> flags(n);
  for (auto& f : flags)
    f.store(0, std::memory_order_relaxed);
  auto prove = [&](std::int64_t begin, std::int64_t end) {
    CellTets cu, cv;
    SeparationTets su, sv;
    std::vector<std::size_t> seen(n, n);
    for (std::size_t u = std::size_t(begin); u < std::size_t(end); ++u)
    {
      const double* bu = &cellBoxes[6 * marked[u]];
      bool decomposed = false, valid = false; // cu holds u (when valid)
      grid.ForEachBin(bu, [&](std::size_t b) {
        for (std::int64_t m = first[b]; m < first[b + 1]; ++m)
        {
          const std::size_t v = std::size_t(members[std::size_t(m)]);
          if (v <= u || seen[v] == u || cellBlock[marked[v]] == cellBlock[marked[u]] ||
            (flags[u].load(std::memory_order_relaxed) && flags[v].load(std::memory_order_relaxed)))
            continue;
          seen[v] = u;
          double common[6];
          if (!BoxesOverlap(bu, &cellBoxes[6 * marked[v]], tolerance, common))
            continue;
          if (!decomposed)
          {
            valid = in.Decompose(cells[marked[u]], cu);
            if (valid)
              PrepareSeparation(cu, su);
            decomposed = true;
          }
          const bool other = valid && in.Decompose(cells[marked[v]], cv);
          if (other)
            PrepareSeparation(cv, sv);
          if (!other || !CellsDisjoint(su, sv, tolerance))
          {
            flags[u].store(1, std::memory_order_relaxed);
            flags[v].store(1, std::memory_order_relaxed);
          }
        }
      });
    }
  };
  // (Chunks of a few thousand cells: each allocates its own stamps, n of them.)
  const std::int64_t grain = std::max<std::int64_t>(1024, std::int64_t(n) / 16);
  in.RunRanges(0, std::int64_t(n), grain, prove);
  std::vector<char> overlapping(n, 0);
  for (std::size_t u = 0; u < n; ++u)
    overlapping[u] = flags[u].load(std::memory_order_relaxed);
  return overlapping;
}
} // namespace

double PowerOfTwoAbove(double x)
{
  if (!(x > 0.0) || !std::isfinite(x))
    return x > 0.0 ? x : 0.0;
  int e;
  const double m = std::frexp(x, &e); // x = m 2^e, m in [0.5, 1)
  return m == 0.5 ? x : std::ldexp(1.0, e);
}

std::vector<std::uint8_t> OverlapCandidates(const RayIntegrator& in, double overlapTolerance,
  CandidateCells which, double* usedTolerance)
{
  const bool all = which == CandidateCells::All;
  if (usedTolerance) // (what the proofs would use, where none are needed)
    *usedTolerance = all ? PowerOfTwoAbove(overlapTolerance) : overlapTolerance;
  // The blocks present (dense indices of their keys), from the meshes.
  const std::vector<std::int64_t> keys = in.BlockKeys();
  if (keys.size() < 2)
    return {};

  // Bounding box of each block's cells that rays meet. (A cell whose footprint holds no
  // pixel centre meets no ray, so no ray can see it overlap another: cropped and small
  // images search only the cells they image; CandidateCells::All searches every cell.)
  // The passes over cells either merge minima and maxima or write one flag per cell, so
  // their results do not depend on how the ranges of cells are split or ordered.
  const std::vector<double> boxes = BlockBoxes(in, keys, all);
  double scene[6];
  SceneBox(boxes, scene);
  // Common boxes beyond rounding of the scene's size.
  const double size = std::fmax(scene[1] - scene[0], std::fmax(scene[3] - scene[2], scene[5] - scene[4]));
  const double boxTolerance = 1e-12 * size;
  double region[6];
  std::vector<std::vector<double>> common; // 6 per common box
  if (!CommonBoxes(boxes, boxTolerance, common, region))
    return {};

  // The cells that reach into a common box of their block, with their boxes; of them,
  // those whose bins another block's cells share (indices into `cells`).
  std::vector<std::int64_t> cells;
  std::vector<double> cellBoxes;
  std::vector<int> cellBlock;
  const std::vector<std::size_t> marked =
    SharedCells(in, NearCells(in, keys, common, all), keys, region, cells, cellBoxes, cellBlock);
  double magnitude = 0.0;
  for (const double x : scene)
    magnitude = std::fmax(magnitude, std::fabs(x));
  const double floor = 32.0 * std::numeric_limits<double>::epsilon() * magnitude;
  const double tolerance = all ? std::fmax(PowerOfTwoAbove(overlapTolerance), PowerOfTwoAbove(floor))
                               : std::fmax(overlapTolerance, floor);
  if (usedTolerance)
    *usedTolerance = tolerance;
  const std::vector<char> notApart =
    ProveApart(in, cells, cellBoxes, cellBlock, marked, region, tolerance);
  std::vector<std::uint8_t> candidate(std::size_t(in.GetNumberOfCells()), 0);
  for (std::size_t u = 0; u < marked.size(); ++u)
    if (notApart[u])
      candidate[std::size_t(cells[marked[u]])] = 1;
  return candidate;
}

} // namespace flowimaging
