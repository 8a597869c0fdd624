#include "RayIntegration.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>

namespace flowimaging
{
namespace
{
enum Status : std::uint8_t
{
  Used = 0,
  Skipped = 1,
  Empty = 2,
  Collapsed = 3
};

// Pixel centres that may lie in the view-plane box [smin, smax] x [tmin, tmax], widened
// by kPixelSlack pixels on each side so that rounding in the box (a few ulps of the
// coordinates) can never drop a centre that the exact inside tests would claim; clamped to
// the image before any conversion to int so that huge coordinates cannot overflow.
constexpr double kPixelSlack = 1.0 / 64.0;

// (Cell, pixel) pairs of candidate cells that one pass of a region collects at most
// (each gives a segment per tetrahedron crossed, 64 + 16 nq bytes): taller regions are
// resolved in bands of rows, so the segments stay near 25 MB per thread whatever the
// scene. (2^18 pairs per band made them the largest buffer of a 1024^2 image of the
// 4-block reference phantom: 485 MB peak growth against 218 MB with 2^16.)
constexpr double kCandidatePairsPerBand = double(1 << 16);

// Index range [lo, hi) of the pixel centres, out of `count`, whose continuous indices lie
// in [a, b] (widened by kPixelSlack); empty for non-finite input.
inline void IndexRange(double a, double b, int count, int& lo, int& hi)
{
  auto clampIndex = [](double x, int limit) {
    if (!(x > -1.0))
      return -1;
    if (x > double(limit))
      return limit;
    return int(x);
  };
  if (!(a - a == 0.0 && b - b == 0.0)) // (not finite)
  {
    lo = hi = 0;
    return;
  }
  lo = std::max(0, clampIndex(std::ceil(a - kPixelSlack), count));
  hi = std::min(count, clampIndex(std::floor(b + kPixelSlack), count) + 1);
}

PixelRect PixelRange(const ImagePlane& plane, double smin, double smax, double tmin, double tmax)
{
  PixelRect f;
  if (!std::isfinite(smin + smax + tmin + tmax))
    return f;
  IndexRange(plane.ColumnOf(smin), plane.ColumnOf(smax), plane.GetNx(), f.I0, f.I1);
  IndexRange(plane.RowOf(tmin), plane.RowOf(tmax), plane.GetNy(), f.J0, f.J1);
  return f;
}
}

RayIntegrator::RayIntegrator(
  const ImagePlane& plane, const std::vector<Mesh>& meshes, int numberOfQuantities)
  : Plane(plane)
  , Meshes(meshes)
  , Nq(numberOfQuantities)
{
  this->MeshOffsets.reserve(meshes.size() + 1);
  this->MeshOffsets.push_back(0);
  for (const Mesh& m : meshes)
  {
    this->MeshOffsets.push_back(this->MeshOffsets.back() + NumberOfMeshCells(m));
    this->Quadratic = this->Quadratic || (m.Quadratic && m.PointValues);
  }
  this->TotalCells = this->MeshOffsets.back();
  // Quad diagonals from coordinates quantised to 2^-24 of the image size (a power of two,
  // so that scaling the scene by powers of two keeps it exact): far coarser than the
  // rounding of coordinates (translations, scales, 1e-9 rad view rotations), far finer
  // than any cell that matters.
  const double size = std::max(plane.GetWidth(), plane.GetHeight());
  this->DiagonalQuantum = size > 0 && std::isfinite(size) ? std::ldexp(1.0, std::ilogb(size) - 24) : 0.0;
  // Overlaps shorter than 1e-9 of the image size are rounding where non-matching faces of
  // two blocks touch (depths of a few ulps apart), not overset regions worth reporting.
  this->OverlapTolerance = size > 0 && std::isfinite(size) ? 1e-9 * size : 0.0;
  this->Footprints.assign(std::size_t(this->TotalCells), PixelRect());
  this->Status.assign(std::size_t(this->TotalCells), Collapsed);
}

void RayIntegrator::Locate(std::int64_t g, int& mesh, std::int64_t& cell) const
{
  const auto it = std::upper_bound(this->MeshOffsets.begin(), this->MeshOffsets.end(), g);
  mesh = int(it - this->MeshOffsets.begin()) - 1;
  cell = g - this->MeshOffsets[mesh];
}

int RayIntegrator::GetCell(
  std::int64_t g, CellKind& kind, const double* points[8], const double* values[8]) const
{
  int mi;
  std::int64_t c;
  this->Locate(g, mi, c);
  return this->GetMeshCell(mi, c, kind, points, values);
}

int MeshCellVertices(const Mesh& m, std::int64_t c, CellKind& kind, std::int64_t ids[8])
{
  int n = 0;
  if (m.Dims[0] > 0)
  {
    StructuredHexPoints(m.Dims, c, ids);
    kind = CellKind::Hexahedron;
    n = 8;
  }
  else
  {
    kind = static_cast<CellKind>(m.Kinds[c]);
    n = NumberOfVertices(kind);
    if (n == 0 || m.Offsets[c + 1] - m.Offsets[c] != n)
      return 0;
    std::copy(m.Connectivity + m.Offsets[c], m.Connectivity + m.Offsets[c] + n, ids);
  }
  for (int k = 0; k < n; ++k)
    if (ids[k] < 0 || ids[k] >= m.NumberOfPoints)
      return 0;
  return n;
}

int RayIntegrator::GetMeshCell(int mi, std::int64_t c, CellKind& kind, const double* points[8],
  const double* values[8]) const
{
  const Mesh& m = this->Meshes[std::size_t(mi)];
  std::int64_t ids[8];
  const int n = MeshCellVertices(m, c, kind, ids);
  for (int k = 0; k < n; ++k)
  {
    points[k] = m.Points + 3 * ids[k];
    values[k] = m.PointValues ? m.PointValues + std::size_t(m.ValuesPerPoint()) * ids[k]
                              : m.CellValues + std::size_t(this->Nq) * c;
  }
  return n;
}

int RayIntegrator::GetDiagonals(std::int64_t g) const
{
  int mi;
  std::int64_t c;
  this->Locate(g, mi, c);
  return this->MeshDiagonals(mi, c);
}

int RayIntegrator::MeshDiagonals(int mi, std::int64_t c) const
{
  const Mesh& m = this->Meshes[std::size_t(mi)];
  return m.CellDiagonals && m.CellDiagonals[c] != kViewDiagonals ? int(m.CellDiagonals[c]) : -1;
}

bool RayIntegrator::Decompose(std::int64_t g, CellTets& out) const
{
  int mi;
  std::int64_t c;
  this->Locate(g, mi, c);
  CellKind kind;
  const double* pts[8];
  const double* vals[8];
  const Mesh& m = this->Meshes[std::size_t(mi)];
  return this->GetMeshCell(mi, c, kind, pts, vals) != 0 &&
    DecomposeCell(kind, pts, vals, this->Nq, out, this->DiagonalQuantum, this->MeshDiagonals(mi, c),
      m.Quadratic && m.PointValues);
}

void RayIntegrator::ComputeFootprints(std::int64_t begin, std::int64_t end)
{
  for (std::int64_t g = begin; g < end; ++g)
  {
    int mi;
    std::int64_t c;
    this->Locate(g, mi, c);
    const Mesh& m = this->Meshes[mi];
    if (m.CellSkip && m.CellSkip[c])
    {
      this->Status[g] = Skipped;
      continue;
    }
    CellKind kind;
    const double* pts[8];
    const double* vals[8];
    const int n = this->GetMeshCell(mi, c, kind, pts, vals);
    if (n == 0)
    {
      this->Status[g] = Collapsed;
      continue;
    }
    // Empty-space skipping: where n = n0 at every vertex the cell adds nothing (and, for
    // the quadratic interpolant, where the gradients vanish too).
    bool allZero = true;
    const int checked = m.PointValues ? m.ValuesPerPoint() : this->Nq;
    for (int k = 0; k < n && allZero; ++k)
      for (int q = 0; q < checked; ++q)
        if (vals[k][q] != 0.0)
        {
          allZero = false;
          break;
        }
    if (allZero)
    {
      this->Status[g] = Empty;
      continue;
    }
    double smin = pts[0][0], smax = smin, tmin = pts[0][1], tmax = tmin;
    for (int k = 1; k < n; ++k)
    {
      smin = FMin(smin, pts[k][0]);
      smax = FMax(smax, pts[k][0]);
      tmin = FMin(tmin, pts[k][1]);
      tmax = FMax(tmax, pts[k][1]);
    }
    const PixelRect f = PixelRange(this->Plane, smin, smax, tmin, tmax);
    this->Footprints[g] = f;
    this->Status[g] = Used;
  }
}

IntegrationCounts RayIntegrator::GetCounts() const
{
  IntegrationCounts counts;
  for (const std::uint8_t s : this->Status)
  {
    switch (s)
    {
      case Used:
        ++counts.CellsUsed;
        break;
      case Skipped:
        ++counts.CellsSkipped;
        break;
      case Empty:
        ++counts.CellsEmpty;
        break;
      default:
        ++counts.CellsCollapsed;
        break;
    }
  }
  counts.OverlapCandidates = this->Candidates;
  return counts;
}

void RayIntegrator::Partition(int count)
{
  this->Regions.Balance(this->Plane.GetNx(), this->Plane.GetNy(), this->Footprints, count);
  this->Regions.Bin(this->Footprints);
}

void RayIntegrator::Partition(const std::vector<PixelRect>& regions)
{
  this->Regions.SetRegions(regions);
  this->Regions.Bin(this->Footprints);
}

std::int64_t RayIntegrator::GetBlock(std::int64_t g) const
{
  int mi;
  std::int64_t c;
  this->Locate(g, mi, c);
  const Mesh& m = this->Meshes[std::size_t(mi)];
  return m.CellBlocks ? m.CellBlocks[c] : m.Block;
}


std::vector<std::int64_t> RayIntegrator::BlockKeys() const
{
  std::vector<std::int64_t> keys;
  for (std::size_t mi = 0; mi < this->Meshes.size(); ++mi)
  {
    const Mesh& m = this->Meshes[mi];
    if (this->MeshOffsets[mi + 1] == this->MeshOffsets[mi])
      continue;
    if (m.CellBlocks)
      keys.insert(keys.end(), m.CellBlocks, m.CellBlocks + m.NumberOfCells);
    else
      keys.push_back(m.Block);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  }
  return keys;
}

void RayIntegrator::RunRanges(std::int64_t begin, std::int64_t end, std::int64_t grain,
  const std::function<void(std::int64_t, std::int64_t)>& body) const
{
  if (this->Runner)
    this->Runner(begin, end, grain, body);
  else
    body(begin, end);
}

void RayIntegrator::ForCellRanges(
  const std::function<void(std::int64_t, std::int64_t)>& body) const
{
  constexpr std::int64_t kGrain = 16384; // cells per task
  this->RunRanges(0, this->TotalCells, kGrain, body);
}

bool RayIntegrator::IsSearchable(std::int64_t g) const
{
  const std::uint8_t status = this->Status[std::size_t(g)];
  return status == Used || status == Empty;
}

bool RayIntegrator::FindOverlapCandidates(bool summarise, OverlapProofs* kept)
{
  this->Candidate.clear();
  this->Candidates = 0;
  bool served = false;
  if (this->Rule == OverlapRule::CountAll && !summarise)
    return served;
  if (!kept)
    this->Candidate = OverlapCandidates(*this, this->OverlapTolerance);
  else
  {
    constexpr std::uint8_t kMayOverlap = 1, kSearched = 2;
    const std::size_t n = std::size_t(this->TotalCells);
    // The tolerance a search of these cells in this view would use (OverlapCandidates): the
    // overlap tolerance's power of two, unless 32 eps of the largest coordinate exceeds it
    // (bounded here by every point's).
    double magnitude = 0.0;
    for (const Mesh& m : this->Meshes)
      for (std::int64_t i = 0; i < 3 * m.NumberOfPoints; ++i)
      {
        // (A comparison, not std::fmax, a library call; the points are finite.)
        const double a = std::fabs(m.Points[i]);
        magnitude = a > magnitude ? a : magnitude;
      }
    const double tolerance = PowerOfTwoAbove(this->OverlapTolerance);
    bool holds = kept->Flags.size() == n && kept->Tolerance == tolerance &&
      PowerOfTwoAbove(32.0 * std::numeric_limits<double>::epsilon() * magnitude) <= tolerance;
    for (std::size_t g = 0; g < n && holds; ++g)
      holds = !this->IsImaged(std::int64_t(g)) || (kept->Flags[g] & kSearched);
    served = holds && n > 0;
    if (!holds)
    {
      const std::vector<std::uint8_t> found = OverlapCandidates(
        *this, this->OverlapTolerance, CandidateCells::All, &kept->Tolerance);
      kept->Flags.assign(n, 0);
      this->ForCellRanges([&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t g = begin; g < end; ++g)
          kept->Flags[std::size_t(g)] = std::uint8_t(
            (this->IsSearchable(g) ? kSearched : 0) | (!found.empty() && found[std::size_t(g)] ? kMayOverlap : 0));
      });
    }
    this->Candidate.assign(n, 0);
    this->ForCellRanges([&](std::int64_t begin, std::int64_t end) {
      for (std::int64_t g = begin; g < end; ++g)
        this->Candidate[std::size_t(g)] =
          std::uint8_t((kept->Flags[std::size_t(g)] & kMayOverlap) && this->IsImaged(g));
    });
  }
  for (const std::uint8_t c : this->Candidate)
    this->Candidates += c;
  if (this->Candidates == 0)
    this->Candidate.clear();
  return served;
}

namespace
{
// Span [sLo, sHi] of the projected tetrahedron p on the row t = tt; false where the row
// misses it. The projection is the convex hull of the four vertices, whose edges are
// among the six vertex pairs, so the row meets it between the smallest and largest
// crossing of those segments (the caller widens it by the slack of PixelRange); the exact
// inside tests decide.
inline bool RowSpan(const double* const p[4], double tt, double& sLo, double& sHi)
{
  sLo = std::numeric_limits<double>::infinity();
  sHi = -sLo;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
    {
      const double ta = p[a][1] - tt, tb2 = p[b][1] - tt;
      if (ta * tb2 > 0.0)
        continue;
      // (Plain comparisons, not std::fmin/fmax: coordinates are finite here, and
      // this loop runs for every row of every tet.)
      if (ta == tb2)
      {
        const double lo = p[a][0] < p[b][0] ? p[a][0] : p[b][0];
        const double hi = p[a][0] < p[b][0] ? p[b][0] : p[a][0];
        sLo = lo < sLo ? lo : sLo;
        sHi = hi > sHi ? hi : sHi;
        continue;
      }
      const double sx = p[a][0] + ta / (ta - tb2) * (p[b][0] - p[a][0]);
      sLo = sx < sLo ? sx : sLo;
      sHi = sx > sHi ? sx : sHi;
    }
  return sLo <= sHi;
}
} // namespace

// Phase 3 of one region (IntegrateRegion): the pixel centres of its columns, and the
// cell, tetrahedron, sweep and candidate segments that its cells go through in turn.
class RayIntegrator::RegionPass
{
public:
  RegionPass(const RayIntegrator& integrator, int r, double* image)
    : In(integrator)
    , R(r)
    , Region(integrator.Regions.GetRegion(r))
    , Nx(integrator.Plane.GetNx())
    , Nq(integrator.Nq)
    , Image(image)
  {
    // Pixel centres of the region's columns (the same values as ImagePlane::PixelS, looked
    // up rather than recomputed, with a division, for every tet of every pixel).
    this->ColumnS.resize(std::size_t(std::max(this->Region.I1 - this->Region.I0, 0)));
    for (int i = this->Region.I0; i < this->Region.I1; ++i)
      this->ColumnS[std::size_t(i - this->Region.I0)] = integrator.Plane.PixelS(i);
  }

  // Cells of one block where no other block can be: straight into the image. Returns the
  // number of (cell, pixel) pairs of the candidate cells' footprints in the region.
  double IntegrateDirect();
  // Candidate cells: their segments, collected for a band of rows at a time, resolved ray
  // by ray. Within a ray the segments keep the order of the cells (increasing global
  // index) and tets, so the sums do not depend on regions, bands or threads.
  OverlapSummary IntegrateCandidates(double candidatePairs, double* overlapLength);

private:
  double PixelS(int i) const { return this->ColumnS[std::size_t(i - this->Region.I0)]; }
  // Cell g decomposed into Cell (false: it holds no chord).
  bool Decompose(std::int64_t g);
  // Visits every (tet, pixel) of cell g inside rows [rowBegin, rowEnd) of the region whose
  // ray crosses the tet's projection (candidates for the exact inside tests).
  template <typename Visit>
  void ForEachTetPixel(std::int64_t g, int rowBegin, int rowEnd, Visit&& visit);
  // The exact path: all tets of a cell at once, row by row over its footprint.
  void SweepCell(std::int64_t g);
  // The segments of the candidate cells on the rays of rows [rowBegin, rowEnd), with their
  // values, then Start and Order: them sorted by ray (counting sort, stable).
  void CollectSegments(int rowBegin, int rowEnd);

  const RayIntegrator& In;
  const int R;
  const PixelRect& Region;
  const int Nx;
  const int Nq;
  double* const Image;
  std::vector<double> ColumnS;
  CellTets Cell;
  TetChord Tet;
  CellSweep Sweep;
  std::vector<RaySegment> Segments;
  std::vector<double> Values;
  std::vector<double> Curvatures; // quadratic meshes: c per segment and quantity
  std::vector<std::int64_t> Start;
  std::vector<const RaySegment*> Order;
  ResolveScratch Scratch;
};

bool RayIntegrator::RegionPass::Decompose(std::int64_t g)
{
  return this->In.Decompose(g, this->Cell);
}

template <typename Visit>
void RayIntegrator::RegionPass::ForEachTetPixel(
  std::int64_t g, int rowBegin, int rowEnd, Visit&& visit)
{
  if (!this->Decompose(g))
    return;
  const PixelRect& region = this->Region;
  const CellTets& cell = this->Cell;
  const ImagePlane& plane = this->In.Plane;
  const PixelRect& f = this->In.Footprints[std::size_t(g)];
  const int i0 = std::max(f.I0, region.I0), i1 = std::min(f.I1, region.I1);
  const int j0 = std::max({ f.J0, region.J0, rowBegin }), j1 = std::min({ f.J1, region.J1, rowEnd });
  for (int t = 0; t < cell.NumberOfTets; ++t)
  {
    const int* v = cell.Tets[t];
    const double* p[4] = { cell.Points[v[0]], cell.Points[v[1]], cell.Points[v[2]],
      cell.Points[v[3]] };
    // Pixel range of this tet inside the cell's footprint and the region, from its
    // projected box, before the (costlier) set-up: small tets often hold no ray.
    double tb[4] = { p[0][0], p[0][0], p[0][1], p[0][1] };
    for (int k = 1; k < 4; ++k)
    {
      tb[0] = p[k][0] < tb[0] ? p[k][0] : tb[0];
      tb[1] = p[k][0] > tb[1] ? p[k][0] : tb[1];
      tb[2] = p[k][1] < tb[2] ? p[k][1] : tb[2];
      tb[3] = p[k][1] > tb[3] ? p[k][1] : tb[3];
    }
    const PixelRect tr = PixelRange(plane, tb[0], tb[1], tb[2], tb[3]);
    const int ti0 = std::max(i0, tr.I0), ti1 = std::min(i1, tr.I1);
    const int tj0 = std::max(j0, tr.J0), tj1 = std::min(j1, tr.J1);
    if (ti0 >= ti1 || tj0 >= tj1)
      continue;
    const double* fv[4] = { cell.Values[v[0]], cell.Values[v[1]], cell.Values[v[2]],
      cell.Values[v[3]] };
    this->Tet.Setup(p, fv, this->Nq, cell.Quadratic);
    for (int j = tj0; j < tj1; ++j)
    {
      const double tt = plane.PixelT(j);
      double sLo, sHi;
      if (!RowSpan(p, tt, sLo, sHi))
        continue;
      int si0, si1;
      IndexRange(plane.ColumnOf(sLo), plane.ColumnOf(sHi), this->Nx, si0, si1);
      const int ri0 = std::max(ti0, si0), ri1 = std::min(ti1, si1);
      for (int i = ri0; i < ri1; ++i)
        visit(t, i, j, tt);
    }
  }
}

// (CellSweep meets the rays TetChord::Integrate of each tet would, with the same sums to
// rounding.)
void RayIntegrator::RegionPass::SweepCell(std::int64_t g)
{
  if (!this->Decompose(g))
    return;
  const PixelRect& region = this->Region;
  const int nx = this->Nx, nq = this->Nq;
  CellSweep& sweep = this->Sweep;
  const PixelRect& f = this->In.Footprints[std::size_t(g)];
  // The face form (CellSweep::SetFaceForm) for cells whose footprint, all of it (so that
  // the choice does not depend on the regions), holds more than kFaceFormRays pixel
  // centres; its set-up (the tets' slopes, the faces' coefficients) costs more than it
  // saves on fewer rays. (Measured on the 80^3 warped lattice, 2 threads: at 64^2, about
  // one ray per cell, 0.225 s with chords, 0.248 s in face form; at 1024^2 1.42 s against
  // 2.21 s.)
  constexpr double kFaceFormRays = 4;
  sweep.SetFaceForm(double(f.I1 - f.I0) * double(f.J1 - f.J0) > kFaceFormRays);
  // (Fixed Step: the same sweep samples each chord instead; linear cells only, the
  // quadratic ones go through TetChord, IntegrateDirect.)
  sweep.SetFixedStep(this->In.FixedStep);
  if (!sweep.Setup(this->Cell, nq)) // (not for DecomposeCell's kinds): a tet at a time
  {
    const double step = this->In.FixedStep;
    this->ForEachTetPixel(g, region.J0, region.J1, [&](int t, int i, int j, double tt) {
      double* pixel = this->Image + (std::size_t(j) * nx + i) * nq;
      if (step > 0.0)
        this->Tet.IntegrateFixedStep(this->PixelS(i), tt, this->Cell.Weights[t], step, pixel);
      else
        this->Tet.Integrate(this->PixelS(i), tt, this->Cell.Weights[t], pixel);
    });
    return;
  }
  const int i0 = std::max(f.I0, region.I0), i1 = std::min(f.I1, region.I1);
  const int j0 = std::max(f.J0, region.J0), j1 = std::min(f.J1, region.J1);
  if (i0 >= i1)
    return;
  // Cells at least kRowRays columns wide, or kEdgeOnRowRays with a face seen edge-on
  // (views along a grid axis, where rays meet exact ties often): each row rasterised over
  // the footprint's columns (AddRow's exact spans find where the cell is); narrower ones
  // ray by ray over the footprint's columns (the per-ray tests cost less than AddRow's
  // per-row set-up there). Both add the same bits. (Measured with one thread on an 80^3
  // warped lattice: the two equal at 8 columns; on an axis-aligned 120^3 lattice at 2,
  // and the rows 1.35x faster at 4, 2x at 7.)
  constexpr int kRowRays = 8, kEdgeOnRowRays = 3;
  // A cell whose footprint holds few rays gets only the faces they cross set up (the
  // per-ray path does that by itself); one with more than kLazyFaceRays, all of them at
  // once, which costs less per face. (Measured with one thread on an 80^3 warped lattice,
  // oblique view: instructions at 64^2 pixels, under one ray per cell, -27 %; at 128^2,
  // about three rays per cell, -3 %.)
  constexpr int kLazyFaceRays = 8;
  if ((i1 - i0) * (j1 - j0) > kLazyFaceRays)
    sweep.SetupAllFaces();
  const bool rows = i1 - i0 >= kRowRays || (i1 - i0 >= kEdgeOnRowRays && sweep.HasEdgeOnFaces());
  for (int j = j0; j < j1; ++j)
  {
    sweep.BeginRow(this->In.Plane.PixelT(j));
    double* row = this->Image + std::size_t(j) * nx * nq;
    if (rows)
      sweep.AddRow(&this->ColumnS[std::size_t(i0 - region.I0)], i1 - i0, row + std::size_t(i0) * nq);
    else
      for (int i = i0; i < i1; ++i)
        sweep.AddRay(this->PixelS(i), row + std::size_t(i) * nq);
  }
}

double RayIntegrator::RegionPass::IntegrateDirect()
{
  const RayIntegrator& in = this->In;
  const PixelRect& region = this->Region;
  const int nx = this->Nx, nq = this->Nq;
  double candidatePairs = 0.0;
  for (const std::int64_t* it = in.Regions.CellsBegin(this->R); it != in.Regions.CellsEnd(this->R);
       ++it)
  {
    if (in.IsCandidate(*it))
    {
      const PixelRect& f = in.Footprints[std::size_t(*it)];
      candidatePairs += double(std::max(0, std::min(f.I1, region.I1) - std::max(f.I0, region.I0))) *
        double(std::max(0, std::min(f.J1, region.J1) - std::max(f.J0, region.J0)));
      continue;
    }
    if (in.FixedStep > 0.0 && in.Quadratic)
      this->ForEachTetPixel(*it, region.J0, region.J1, [&](int t, int i, int j, double tt) {
        this->Tet.IntegrateFixedStep(this->PixelS(i), tt, this->Cell.Weights[t], in.FixedStep,
          this->Image + (std::size_t(j) * nx + i) * nq);
      });
    else
      this->SweepCell(*it);
  }
  return candidatePairs;
}

void RayIntegrator::RegionPass::CollectSegments(int rowBegin, int rowEnd)
{
  const RayIntegrator& in = this->In;
  const int width = this->Region.I1 - this->Region.I0;
  std::vector<double> fNear(std::size_t(this->Nq)), fFar(std::size_t(this->Nq)),
    curvature(std::size_t(this->Nq));
  this->Segments.clear();
  this->Values.clear();
  this->Curvatures.clear();
  for (const std::int64_t* it = in.Regions.CellsBegin(this->R); it != in.Regions.CellsEnd(this->R);
       ++it)
  {
    if (!in.IsCandidate(*it))
      continue;
    const std::int64_t block = in.GetBlock(*it);
    this->ForEachTetPixel(*it, rowBegin, rowEnd, [&](int t, int i, int j, double tt) {
      RaySegment seg;
      if (!this->Tet.Cross(this->PixelS(i), tt, seg.Z0, seg.Z1, fNear.data(), fFar.data(),
            curvature.data()))
        return;
      seg.Weight = this->Cell.Weights[t];
      seg.CellVolume = this->Cell.Volume;
      seg.Block = block;
      seg.Pixel = std::int32_t((j - rowBegin) * width + (i - this->Region.I0));
      seg.Value = std::int32_t(this->Segments.size());
      this->Segments.push_back(seg);
      this->Values.insert(this->Values.end(), fNear.begin(), fNear.end());
      this->Values.insert(this->Values.end(), fFar.begin(), fFar.end());
      if (in.Quadratic)
        this->Curvatures.insert(this->Curvatures.end(), curvature.begin(), curvature.end());
    });
  }
  // Counting sort by ray, stable.
  const std::size_t pixels = std::size_t(rowEnd - rowBegin) * std::size_t(width);
  this->Start.assign(pixels + 1, 0);
  for (const RaySegment& seg : this->Segments)
    ++this->Start[std::size_t(seg.Pixel) + 1];
  std::partial_sum(this->Start.begin(), this->Start.end(), this->Start.begin());
  this->Order.resize(this->Segments.size());
  std::vector<std::int64_t> next(this->Start.begin(), this->Start.end() - 1);
  for (const RaySegment& seg : this->Segments)
    this->Order[std::size_t(next[std::size_t(seg.Pixel)]++)] = &seg;
}

OverlapSummary RayIntegrator::RegionPass::IntegrateCandidates(
  double candidatePairs, double* overlapLength)
{
  const RayIntegrator& in = this->In;
  const PixelRect& region = this->Region;
  OverlapSummary summary;
  const int rows = region.J1 - region.J0, width = region.I1 - region.I0;
  const int bands = int(std::min<double>(rows, std::ceil(candidatePairs / kCandidatePairsPerBand)));
  for (int band = 0; band < bands; ++band)
  {
    const int rowBegin = region.J0 + int(std::int64_t(rows) * band / bands);
    const int rowEnd = region.J0 + int(std::int64_t(rows) * (band + 1) / bands);
    this->CollectSegments(rowBegin, rowEnd);
    const std::size_t pixels = std::size_t(rowEnd - rowBegin) * std::size_t(width);
    for (std::size_t p = 0; p < pixels; ++p)
    {
      const int count = int(this->Start[p + 1] - this->Start[p]);
      if (count == 0)
        continue;
      const int i = region.I0 + int(p % std::size_t(width));
      const int j = rowBegin + int(p / std::size_t(width));
      const std::size_t pixel = std::size_t(j) * this->Nx + i;
      OverlapSummary ray;
      ResolveRay(in.Rule, this->Order.data() + this->Start[p], count, this->Values.data(),
        this->Nq, in.OverlapTolerance, this->Image + pixel * this->Nq, ray, this->Scratch,
        in.FixedStep, in.Quadratic ? this->Curvatures.data() : nullptr);
      summary.Length += ray.Length;
      summary.Stretches += ray.Stretches;
      if (overlapLength)
        overlapLength[pixel] += ray.Length;
    }
  }
  return summary;
}

OverlapSummary RayIntegrator::IntegrateRegion(int r, double* image, double* overlapLength) const
{
  RegionPass pass(*this, r, image);
  const double candidatePairs = pass.IntegrateDirect();
  if (candidatePairs == 0.0)
    return OverlapSummary();
  return pass.IntegrateCandidates(candidatePairs, overlapLength);
}

} // namespace flowimaging
