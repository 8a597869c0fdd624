#include "RayIntegration.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

PixelRect PixelRange(const ImagePlane& plane, double smin, double smax, double tmin, double tmax)
{
  PixelRect f;
  if (!std::isfinite(smin + smax + tmin + tmax))
    return f;
  const int nx = plane.GetNx(), ny = plane.GetNy();
  auto clampIndex = [](double x, int limit) {
    if (!(x > -1.0))
      return -1;
    if (x > double(limit))
      return limit;
    return int(x);
  };
  f.I0 = std::max(0, clampIndex(std::ceil(plane.ColumnOf(smin) - kPixelSlack), nx));
  f.I1 = std::min(nx, clampIndex(std::floor(plane.ColumnOf(smax) + kPixelSlack), nx) + 1);
  f.J0 = std::max(0, clampIndex(std::ceil(plane.RowOf(tmin) - kPixelSlack), ny));
  f.J1 = std::min(ny, clampIndex(std::floor(plane.RowOf(tmax) + kPixelSlack), ny) + 1);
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
    const std::int64_t n = m.Dims[0] > 0
      ? std::int64_t(std::max(m.Dims[0] - 1, 0)) * std::max(m.Dims[1] - 1, 0) *
        std::max(m.Dims[2] - 1, 0)
      : m.NumberOfCells;
    this->MeshOffsets.push_back(this->MeshOffsets.back() + n);
  }
  this->TotalCells = this->MeshOffsets.back();
  // Quad diagonals from coordinates quantised to 2^-24 of the image size (a power of two,
  // so that scaling the scene by powers of two keeps it exact): far coarser than the
  // rounding of coordinates (translations, scales, 1e-9 rad view rotations), far finer
  // than any cell that matters.
  const double size = std::max(plane.GetWidth(), plane.GetHeight());
  this->DiagonalQuantum = size > 0 && std::isfinite(size) ? std::ldexp(1.0, std::ilogb(size) - 24) : 0.0;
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
  const Mesh& m = this->Meshes[mi];
  std::int64_t ids[8];
  int n = 0;
  if (m.Dims[0] > 0)
  {
    const std::int64_t nx = m.Dims[0], ny = m.Dims[1];
    const std::int64_t cx = nx - 1, cy = ny - 1;
    const std::int64_t i = c % cx, j = (c / cx) % cy, k = c / (cx * cy);
    const std::int64_t p = i + nx * (j + ny * k);
    const std::int64_t sj = nx, sk = nx * ny;
    const std::int64_t hex[8] = { p, p + 1, p + 1 + sj, p + sj, p + sk, p + 1 + sk,
      p + 1 + sj + sk, p + sj + sk };
    std::copy(hex, hex + 8, ids);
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
  {
    if (ids[k] < 0 || ids[k] >= m.NumberOfPoints)
      return 0;
    points[k] = m.Points + 3 * ids[k];
    values[k] = m.PointValues ? m.PointValues + std::size_t(this->Nq) * ids[k]
                              : m.CellValues + std::size_t(this->Nq) * c;
  }
  return n;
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
    const int n = this->GetCell(g, kind, pts, vals);
    if (n == 0)
    {
      this->Status[g] = Collapsed;
      continue;
    }
    // Empty-space skipping: where n = n0 at every vertex the cell adds nothing.
    bool allZero = true;
    for (int k = 0; k < n && allZero; ++k)
      for (int q = 0; q < this->Nq; ++q)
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
      smin = std::fmin(smin, pts[k][0]);
      smax = std::fmax(smax, pts[k][0]);
      tmin = std::fmin(tmin, pts[k][1]);
      tmax = std::fmax(tmax, pts[k][1]);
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

void RayIntegrator::IntegrateRegion(int r, double* image) const
{
  const PixelRect& region = this->Regions.GetRegion(r);
  const int nx = this->Plane.GetNx();
  CellTets cell;
  TetChord tet;
  for (const std::int64_t* it = this->Regions.CellsBegin(r); it != this->Regions.CellsEnd(r); ++it)
  {
    CellKind kind;
    const double* pts[8];
    const double* vals[8];
    if (this->GetCell(*it, kind, pts, vals) == 0)
      continue;
    if (!DecomposeCell(kind, pts, vals, this->Nq, cell, this->DiagonalQuantum))
      continue;
    const PixelRect& f = this->Footprints[*it];
    const int i0 = std::max(f.I0, region.I0), i1 = std::min(f.I1, region.I1);
    const int j0 = std::max(f.J0, region.J0), j1 = std::min(f.J1, region.J1);
    for (int t = 0; t < cell.NumberOfTets; ++t)
    {
      const int* v = cell.Tets[t];
      const double* p[4] = { cell.Points[v[0]], cell.Points[v[1]], cell.Points[v[2]],
        cell.Points[v[3]] };
      const double* fv[4] = { cell.Values[v[0]], cell.Values[v[1]], cell.Values[v[2]],
        cell.Values[v[3]] };
      tet.Setup(p, fv, this->Nq);
      const double* box = tet.Bounds();
      // Pixel range of this tet inside the cell's footprint and the region.
      const PixelRect tr = PixelRange(this->Plane, box[0], box[1], box[2], box[3]);
      const int ti0 = std::max(i0, tr.I0), ti1 = std::min(i1, tr.I1);
      const int tj0 = std::max(j0, tr.J0), tj1 = std::min(j1, tr.J1);
      for (int j = tj0; j < tj1; ++j)
      {
        const double tt = this->Plane.PixelT(j);
        // Span of the projected tet on this row: the projection is the convex hull of the
        // four vertices, whose edges are among the six vertex pairs, so the row meets it
        // between the smallest and largest crossing of those segments (widened by the
        // slack of PixelRange); the exact inside tests decide.
        double sLo = std::numeric_limits<double>::infinity(), sHi = -sLo;
        for (int a = 0; a < 4; ++a)
          for (int b = a + 1; b < 4; ++b)
          {
            const double ta = p[a][1] - tt, tb = p[b][1] - tt;
            if (ta * tb > 0.0)
              continue;
            if (ta == tb)
            {
              sLo = std::fmin(sLo, std::fmin(p[a][0], p[b][0]));
              sHi = std::fmax(sHi, std::fmax(p[a][0], p[b][0]));
              continue;
            }
            const double sx = p[a][0] + ta / (ta - tb) * (p[b][0] - p[a][0]);
            sLo = std::fmin(sLo, sx);
            sHi = std::fmax(sHi, sx);
          }
        if (!(sLo <= sHi))
          continue;
        const PixelRect span = PixelRange(this->Plane, sLo, sHi, tt, tt);
        const int ri0 = std::max(ti0, span.I0), ri1 = std::min(ti1, span.I1);
        double* row = image + (std::size_t(j) * nx) * this->Nq;
        for (int i = ri0; i < ri1; ++i)
          tet.Sample(this->Plane.PixelS(i), tt, cell.Weights[t], row + std::size_t(i) * this->Nq);
      }
    }
  }
}

} // namespace flowimaging
