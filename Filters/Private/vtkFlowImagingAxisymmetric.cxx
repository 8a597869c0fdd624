#include "vtkFlowImagingAxisymmetric.h"

#include "vtkFlowImagingGhosts.h"
#include "vtkFlowImagingParallel.h"
#include "vtkFlowImagingScene.h"
#include "vtkFlowImagingStrategy.h"

#include "Derivatives.h"

#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkCellTypes.h>
#include <vtkDataSet.h>
#include <vtkGenericCell.h>
#include <vtkIdList.h>
#include <vtkMath.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

namespace flowimaging_vtk
{

MeridianFrame FitMeridian(const Parallel& par, const std::vector<Leaf>& leaves,
  const double bounds[6], const double axisOrigin[3], const double axisDirection[3])
{
  MeridianFrame frame;
  const PlaneFit fit = FitPlane(par, leaves, bounds);
  frame.Cells2D = fit.Cells2D;
  frame.Cells3D = fit.Cells3D;
  frame.MaxDistance = fit.MaxDistance;
  const double e[3] = { bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4] };
  frame.Size = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  for (int c = 0; c < 3; ++c)
  {
    frame.AxisOrigin[c] = axisOrigin[c];
    frame.Axis[c] = axisDirection[c];
    frame.Normal[c] = fit.Normal[c];
  }
  // The axis against the plane: its angle out of it and its distance from it.
  frame.AxisTilt = std::abs(vtkMath::Dot(frame.Axis, frame.Normal));
  const double offset[3] = { axisOrigin[0] - fit.Origin[0], axisOrigin[1] - fit.Origin[1],
    axisOrigin[2] - fit.Origin[2] };
  frame.AxisOffset = std::abs(vtkMath::Dot(offset, frame.Normal));
  // Across the axis in the plane: e = m x a (normalised), then turned towards the data.
  vtkMath::Cross(frame.Normal, frame.Axis, frame.Radial);
  if (!(vtkMath::Normalize(frame.Radial) > 0))
    return frame; // the axis along the normal: refused by the caller (AxisTilt = 1)
  double lo[2] = { VTK_DOUBLE_MAX, VTK_DOUBLE_MAX }; // min x, min r
  double hi[2] = { -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX }; // max x, max r
  for (const Leaf& leaf : leaves)
    if (leaf.Data->GetNumberOfCells() > 0)
      for (vtkIdType p = 0; p < leaf.Data->GetNumberOfPoints(); ++p)
      {
        double x[3];
        leaf.Data->GetPoint(p, x);
        const double q[3] = { x[0] - axisOrigin[0], x[1] - axisOrigin[1], x[2] - axisOrigin[2] };
        const double v[2] = { vtkMath::Dot(q, frame.Axis), vtkMath::Dot(q, frame.Radial) };
        for (int k = 0; k < 2; ++k)
        {
          lo[k] = std::min(lo[k], v[k]);
          hi[k] = std::max(hi[k], v[k]);
        }
      }
  par.AllMin(lo, 2);
  par.AllMax(hi, 2);
  // The data's side of the axis: the one reaching farther from it (the same on every rank).
  const bool flip = -lo[1] > hi[1];
  if (flip)
    for (double& c : frame.Radial)
      c = -c;
  frame.XMin = lo[0];
  frame.XMax = hi[0];
  frame.RMin = flip ? -hi[1] : lo[1];
  frame.RMax = flip ? -lo[1] : hi[1];
  return frame;
}

namespace
{
// Every point of `ds` in the meridian frame: x along the axis, r across it (clamped at 0:
// points within the tolerance across the axis lie on it), 2 per point.
void MeridianCoordinates(vtkDataSet* ds, const MeridianFrame& frame, std::vector<double>& xr)
{
  const vtkIdType numPoints = ds->GetNumberOfPoints();
  xr.resize(2 * std::size_t(numPoints));
  for (vtkIdType p = 0; p < numPoints; ++p)
  {
    double x[3];
    ds->GetPoint(p, x);
    const double q[3] = { x[0] - frame.AxisOrigin[0], x[1] - frame.AxisOrigin[1],
      x[2] - frame.AxisOrigin[2] };
    xr[2 * std::size_t(p)] = vtkMath::Dot(q, frame.Axis);
    xr[2 * std::size_t(p) + 1] = std::max(0.0, vtkMath::Dot(q, frame.Radial));
  }
}

// Per leaf: its points' (x, r), the point neighbours of its usable 2-D cells (CSR), which
// points a cell uses, and which lie on the block's boundary.
struct Stencil
{
  std::vector<double> XR;
  std::vector<std::int64_t> Offsets, Neighbours;
  std::vector<char> Used, Boundary;
};

// Builds the stencil of one leaf's 2-D cells (cells of kBlankedCells left out).
void BuildStencil(vtkDataSet* ds, const MeridianFrame& frame, Stencil& st)
{
  const vtkIdType numCells = ds->GetNumberOfCells(), numPoints = ds->GetNumberOfPoints();
  MeridianCoordinates(ds, frame, st.XR);
  vtkUnsignedCharArray* ghosts = ds->GetCellGhostArray();
  vtkNew<vtkIdList> ids;
  vtkNew<vtkGenericCell> cell;
  std::vector<std::int64_t> offsets{ 0 }, connectivity;
  std::vector<std::pair<std::int64_t, std::int64_t>> edges;
  auto edge = [&](vtkIdType a, vtkIdType b) {
    if (a != b)
      edges.emplace_back(std::min<std::int64_t>(a, b), std::max<std::int64_t>(a, b));
  };
  for (vtkIdType c = 0; c < numCells; ++c)
  {
    if (ghosts && (ghosts->GetValue(c) & kBlankedCells))
      continue;
    const int type = ds->GetCellType(c);
    if (vtkCellTypes::GetDimension(static_cast<unsigned char>(type)) != 2)
      continue;
    ds->GetCellPoints(c, ids);
    const vtkIdType n = ids->GetNumberOfIds();
    for (vtkIdType k = 0; k < n; ++k)
      connectivity.push_back(ids->GetId(k));
    offsets.push_back(std::int64_t(connectivity.size()));
    // The cell's edges: around its points (a pixel's run 0, 1, 3, 2), else VTK's.
    if (type == VTK_TRIANGLE || type == VTK_QUAD || type == VTK_POLYGON)
      for (vtkIdType k = 0; k < n; ++k)
        edge(ids->GetId(k), ids->GetId((k + 1) % n));
    else if (type == VTK_PIXEL)
    {
      const vtkIdType v[4] = { ids->GetId(0), ids->GetId(1), ids->GetId(3), ids->GetId(2) };
      for (int k = 0; k < 4; ++k)
        edge(v[k], v[(k + 1) % 4]);
    }
    else
    {
      ds->GetCell(c, cell);
      for (int e = 0; e < cell->GetNumberOfEdges(); ++e)
      {
        vtkCell* line = cell->GetEdge(e);
        edge(line->GetPointId(0), line->GetPointId(line->GetNumberOfPoints() - 1));
      }
    }
  }
  flowimaging::BuildPointNeighbors(numPoints, std::int64_t(offsets.size()) - 1, offsets.data(),
    connectivity.data(), st.Offsets, st.Neighbours);
  st.Used.assign(std::size_t(numPoints), 0);
  for (const std::int64_t id : connectivity)
    st.Used[std::size_t(id)] = 1;
  // Boundary points: on an edge that one cell uses.
  st.Boundary.assign(std::size_t(numPoints), 0);
  std::sort(edges.begin(), edges.end());
  for (std::size_t e = 0; e < edges.size();)
  {
    std::size_t f = e + 1;
    while (f < edges.size() && edges[f] == edges[e])
      ++f;
    if (f - e == 1)
      st.Boundary[std::size_t(edges[e].first)] = st.Boundary[std::size_t(edges[e].second)] = 1;
    e = f;
  }
}

// One pass of least squares over every leaf's points: the gradients of m point fields
// (values[leaf], m per point; field c odd in r when odd[c]) into out[leaf] (2 m per point:
// d/dx, d/dr of each). Boundary points take the neighbours of their namesakes (the same
// (x, r)) in every block and rank: records (x_p, r_p, x_q, r_q, v_q...) exchanged (a
// collective). Every point's neighbours are taken in lexicographic order of (x, r, v...).
// Returns this rank's points of cells whose neighbourhood was degenerate.
std::int64_t LeastSquaresPass(const Parallel& par, const std::vector<Stencil>& stencils,
  const std::vector<std::vector<double>>& values, int m, const bool* odd,
  std::vector<std::vector<double>>& out, double* bytesSent)
{
  const std::size_t width = 4 + std::size_t(m);
  std::vector<double> mine;
  for (std::size_t l = 0; l < stencils.size(); ++l)
  {
    const Stencil& st = stencils[l];
    for (std::size_t p = 0; p < st.Boundary.size(); ++p)
      if (st.Boundary[p])
        for (std::int64_t k = st.Offsets[p]; k < st.Offsets[p + 1]; ++k)
        {
          const std::size_t q = std::size_t(st.Neighbours[std::size_t(k)]);
          mine.insert(mine.end(), { st.XR[2 * p], st.XR[2 * p + 1], st.XR[2 * q], st.XR[2 * q + 1] });
          for (int c = 0; c < m; ++c)
            mine.push_back(values[l][q * m + c]);
        }
  }
  if (par.IsParallel())
  {
    std::vector<std::vector<double>> outgoing(std::size_t(par.Size()), mine);
    const std::vector<double> received = par.Exchange(outgoing, bytesSent);
    mine.insert(mine.end(), received.begin(), received.end());
  }
  // The records sorted, duplicates (one point's neighbour seen by several blocks) removed.
  const std::size_t count = mine.size() / width;
  std::vector<std::size_t> order(count);
  for (std::size_t k = 0; k < count; ++k)
    order[k] = k;
  auto less = [&](std::size_t i, std::size_t j) {
    return std::lexicographical_compare(&mine[i * width], &mine[i * width] + width,
      &mine[j * width], &mine[j * width] + width);
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<double> shared;
  shared.reserve(mine.size());
  for (std::size_t k = 0; k < count; ++k)
    if (k == 0 || less(order[k - 1], order[k]))
      shared.insert(shared.end(), &mine[order[k] * width], &mine[order[k] * width] + width);
  mine = std::vector<double>();
  const std::size_t records = shared.size() / width;
  std::int64_t singular = 0;
  out.assign(stencils.size(), std::vector<double>());
  for (std::size_t l = 0; l < stencils.size(); ++l)
  {
    const Stencil& st = stencils[l];
    const std::size_t numPoints = st.XR.size() / 2;
    if (numPoints == 0)
      continue;
    std::vector<double>& g = out[l];
    g.assign(2 * std::size_t(m) * numPoints, 0.0);
    const double* v = values[l].data();
    std::atomic<std::int64_t> bad(0);
    ThreadedFor(0, vtkIdType(numPoints), 1024, [&](vtkIdType begin, vtkIdType end) {
      std::vector<double> list, flat;
      std::vector<std::size_t> sorted;
      std::int64_t failed = 0;
      const std::size_t rw = 2 + std::size_t(m); // (x, r, v...)
      for (vtkIdType pi = begin; pi < end; ++pi)
      {
        const std::size_t p = std::size_t(pi);
        if (!st.Used[p])
          continue;
        const double xp = st.XR[2 * p], rp = st.XR[2 * p + 1];
        list.clear();
        for (std::int64_t k = st.Offsets[p]; k < st.Offsets[p + 1]; ++k)
        {
          const std::size_t q = std::size_t(st.Neighbours[std::size_t(k)]);
          list.insert(list.end(), { st.XR[2 * q], st.XR[2 * q + 1] });
          list.insert(list.end(), v + q * m, v + q * m + m);
        }
        if (st.Boundary[p])
        {
          // The records of (x_p, r_p): binary search on the first two components.
          std::size_t lo = 0, hi = records;
          while (lo < hi)
          {
            const std::size_t mid = (lo + hi) / 2;
            const double* rec = &shared[mid * width];
            if (rec[0] < xp || (rec[0] == xp && rec[1] < rp))
              lo = mid + 1;
            else
              hi = mid;
          }
          for (; lo < records && shared[lo * width] == xp && shared[lo * width + 1] == rp; ++lo)
            list.insert(list.end(), &shared[lo * width + 2], &shared[lo * width] + width);
        }
        const std::size_t n = list.size() / rw;
        sorted.resize(n);
        for (std::size_t k = 0; k < n; ++k)
          sorted[k] = k;
        auto lt = [&](std::size_t i, std::size_t j) {
          return std::lexicographical_compare(
            &list[i * rw], &list[i * rw] + rw, &list[j * rw], &list[j * rw] + rw);
        };
        std::sort(sorted.begin(), sorted.end(), lt);
        for (int c = 0; c < m; ++c)
        {
          flat.clear();
          for (std::size_t k = 0; k < n; ++k)
            if (k == 0 || lt(sorted[k - 1], sorted[k]))
            {
              const double* rec = &list[sorted[k] * rw];
              flat.insert(flat.end(), { rec[0], rec[1], rec[2 + c] });
            }
          const bool ok = flowimaging::MeridianGradient(
            xp, rp, v[p * m + c], flat.data(), flat.size() / 3, &g[(p * m + c) * 2], odd[c]);
          failed += !ok && c == 0 ? 1 : 0;
        }
      }
      bad += failed; // (a count: the same sum in any order)
    });
    singular += bad.load();
  }
  return singular;
}
} // namespace

bool MeridianGradients(const Parallel& par, const std::vector<Leaf>& leaves,
  const ExtractSettings& settings, const MeridianFrame& frame, bool secondDerivatives,
  std::vector<std::vector<double>>& gradients, std::int64_t& singular, double* bytesSent,
  std::string& error)
{
  std::vector<Stencil> stencils(leaves.size());
  std::vector<std::vector<double>> dn(leaves.size());
  bool ok = true;
  for (std::size_t l = 0; l < leaves.size() && ok; ++l)
  {
    vtkDataSet* ds = leaves[l].Data;
    if (ds->GetNumberOfCells() == 0)
      continue;
    if (!RefractiveExcess(ds->GetPointData(), ds->GetNumberOfPoints(), leaves[l].Name, settings,
          dn[l], error))
      ok = false;
    else
      BuildStencil(ds, frame, stencils[l]);
  }
  if (!ok)
    for (std::size_t l = 0; l < leaves.size(); ++l)
      stencils[l] = Stencil(); // (this rank takes part in the exchanges with nothing)
  // First pass: (g_x, g_r) of dn (even in r); g_r = 0 on the axis.
  const bool even[1] = { false };
  std::vector<std::vector<double>> g;
  singular = LeastSquaresPass(par, stencils, dn, 1, even, g, bytesSent);
  for (std::size_t l = 0; l < leaves.size(); ++l)
    for (std::size_t p = 0; p < stencils[l].XR.size() / 2; ++p)
      if (stencils[l].XR[2 * p + 1] == 0)
        g[l][2 * p + 1] = 0.0;
  if (!secondDerivatives)
  {
    gradients = std::move(g);
    return ok;
  }
  // Second pass: the gradients of g_x (even in r) and g_r (odd), symmetrised:
  // (h_xx, h_xr, h_rr) = (d g_x/dx, (d g_x/dr + d g_r/dx) / 2, d g_r/dr).
  const bool parity[2] = { false, true };
  std::vector<std::vector<double>> h;
  LeastSquaresPass(par, stencils, g, 2, parity, h, bytesSent);
  gradients.assign(leaves.size(), std::vector<double>());
  for (std::size_t l = 0; l < leaves.size(); ++l)
  {
    const std::size_t n = stencils[l].XR.size() / 2;
    std::vector<double>& out = gradients[l];
    out.assign(5 * n, 0.0);
    for (std::size_t p = 0; p < n; ++p)
    {
      const double* gp = &g[l][2 * p];
      const double* hp = &h[l][4 * p]; // d g_x/dx, d g_x/dr, d g_r/dx, d g_r/dr
      out[5 * p] = gp[0];
      out[5 * p + 1] = gp[1];
      out[5 * p + 2] = hp[0];
      out[5 * p + 3] = 0.5 * (hp[1] + hp[2]);
      out[5 * p + 4] = hp[3];
    }
  }
  return ok;
}

bool RevolveLeaves(const std::vector<Leaf>& leaves, const ExtractSettings& settings,
  const MeridianFrame& frame, std::vector<flowimaging::RevolvedTriangle>& triangles,
  RevolvedCounts& counts, std::string& error,
  const std::vector<std::vector<double>>* pointGradients,
  std::vector<flowimaging::RevolvedGradient>* gradients,
  std::vector<flowimaging::MeridianOwner>* owners)
{
  std::vector<vtkIdType> cellOf; // the cell of each of a leaf's triangles
  // Room for two triangles per cell (quads; triangles take one): no regrowth of the
  // vectors, whose elements are large, in the loop.
  std::size_t room = triangles.size();
  for (const Leaf& leaf : leaves)
    room += 2 * std::size_t(leaf.Data->GetNumberOfCells());
  triangles.reserve(room);
  if (gradients)
    gradients->reserve(room);
  if (owners)
    owners->reserve(room);
  vtkNew<vtkIdList> ids;
  vtkNew<vtkIdList> triangleIds;
  vtkNew<vtkPoints> trianglePoints;
  vtkNew<vtkGenericCell> cell;
  std::vector<double> dn, xr;
  for (const Leaf& leaf : leaves)
  {
    vtkDataSet* ds = leaf.Data;
    const vtkIdType numCells = ds->GetNumberOfCells(), numPoints = ds->GetNumberOfPoints();
    if (numCells == 0)
      continue;
    const bool onPoints = settings.DensityOnPoints;
    vtkDataSetAttributes* attributes = onPoints
      ? static_cast<vtkDataSetAttributes*>(ds->GetPointData())
      : static_cast<vtkDataSetAttributes*>(ds->GetCellData());
    if (!RefractiveExcess(attributes, onPoints ? numPoints : numCells, leaf.Name, settings, dn, error))
      return false;
    // Every point in the meridian frame.
    MeridianCoordinates(ds, frame, xr);
    vtkUnsignedCharArray* ghosts = ds->GetCellGhostArray();
    // The leaf's point gradients (Field Space), 2 per point.
    const std::size_t leafIndex = std::size_t(&leaf - leaves.data());
    const std::size_t per = pointGradients && leafIndex < pointGradients->size() && numPoints > 0
      ? (*pointGradients)[leafIndex].size() / std::size_t(numPoints)
      : 0;
    const double* pg = gradients && (per == 2 || per == 5) &&
        (*pointGradients)[leafIndex].size() == per * std::size_t(numPoints)
      ? (*pointGradients)[leafIndex].data()
      : nullptr;
    // One triangle (a, b, c) of cell `c`.
    const std::size_t firstTriangle = owners ? owners->size() : 0;
    cellOf.clear();
    auto add = [&](vtkIdType a, vtkIdType b, vtkIdType c, vtkIdType cellId) {
      const double X[3] = { xr[2 * std::size_t(a)], xr[2 * std::size_t(b)], xr[2 * std::size_t(c)] };
      const double R[3] = { xr[2 * std::size_t(a) + 1], xr[2 * std::size_t(b) + 1],
        xr[2 * std::size_t(c) + 1] };
      const double f[3] = { onPoints ? dn[std::size_t(a)] : dn[std::size_t(cellId)],
        onPoints ? dn[std::size_t(b)] : 0.0, onPoints ? dn[std::size_t(c)] : 0.0 };
      flowimaging::RevolvedTriangle tri;
      if (flowimaging::SetRevolvedTriangle(tri, X, R, f, !onPoints))
      {
        triangles.push_back(tri);
        ++counts.Triangles;
        if (owners)
        {
          // The triangle's integral of r dA, summed over its cell below.
          const double area2 = (X[1] - X[0]) * (R[2] - R[0]) - (R[1] - R[0]) * (X[2] - X[0]);
          owners->push_back({ leaf.Order, std::fabs(area2) * (R[0] + R[1] + R[2]) / 6.0 });
          cellOf.push_back(cellId);
        }
        if (gradients)
        {
          flowimaging::RevolvedGradient g;
          if (pg)
          {
            const double* v[3] = { pg + per * std::size_t(a), pg + per * std::size_t(b),
              pg + per * std::size_t(c) };
            const double gx[3] = { v[0][0], v[1][0], v[2][0] };
            const double gr[3] = { v[0][1], v[1][1], v[2][1] };
            double h[9];
            for (int i = 0; i < 3; ++i)
              for (int k = 0; k < 3; ++k)
                h[3 * i + k] = per == 5 ? v[i][2 + k] : 0.0;
            flowimaging::SetRevolvedGradient(g, tri, gx, gr, h);
          }
          gradients->push_back(g);
        }
      }
      else
        ++counts.Degenerate;
    };
    for (vtkIdType c = 0; c < numCells; ++c)
    {
      if (ghosts && (ghosts->GetValue(c) & kSkippedCells))
      {
        ++counts.Skipped;
        continue;
      }
      const int type = ds->GetCellType(c);
      if (type == VTK_TRIANGLE || type == VTK_QUAD || type == VTK_PIXEL)
      {
        ds->GetCellPoints(c, ids);
        vtkIdType v[4] = { ids->GetId(0), ids->GetId(1), ids->GetId(2), 0 };
        ++counts.Cells2D;
        if (type == VTK_TRIANGLE)
        {
          add(v[0], v[1], v[2], c);
          continue;
        }
        // A pixel's points run 0, 1, 3, 2 around it.
        v[2] = ids->GetId(type == VTK_PIXEL ? 3 : 2);
        v[3] = ids->GetId(type == VTK_PIXEL ? 2 : 3);
        // The diagonal through the smallest vertex in (x, r), lexicographically: a rule
        // of the data alone, the same for every view.
        int k = 0;
        for (int m = 1; m < 4; ++m)
        {
          const double* a = &xr[2 * std::size_t(v[m])];
          const double* b = &xr[2 * std::size_t(v[k])];
          if (a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]))
            k = m;
        }
        add(v[k], v[(k + 1) % 4], v[(k + 2) % 4], c);
        add(v[k], v[(k + 2) % 4], v[(k + 3) % 4], c);
        continue;
      }
      ds->GetCell(c, cell);
      const int dimension = cell->GetCellDimension();
      if (dimension < 2)
      {
        ++counts.LowerDimension;
        continue;
      }
      if (dimension > 2)
        continue; // refused before (FitMeridian counts them)
      // Other 2-D cells: their VTK triangulation (point ids of the data set).
      ++counts.Cells2D;
      ++counts.Generic;
      cell->Triangulate(0, triangleIds, trianglePoints);
      for (vtkIdType t = 0; t + 2 < triangleIds->GetNumberOfIds(); t += 3)
        add(triangleIds->GetId(t), triangleIds->GetId(t + 1), triangleIds->GetId(t + 2), c);
    }
    // Every triangle carries its cell's measure (the rule compares cells, not triangles).
    if (owners)
      for (std::size_t t = 0; t < cellOf.size();)
      {
        std::size_t u = t;
        double sum = 0.0;
        for (; u < cellOf.size() && cellOf[u] == cellOf[t]; ++u)
          sum += (*owners)[firstTriangle + u].Measure;
        for (; t < u; ++t)
          (*owners)[firstTriangle + t].Measure = sum;
      }
  }
  return true;
}

MeridianResolution ResolveMeridianBlocks(const Parallel& par, flowimaging::MeridianRule rule,
  std::vector<flowimaging::RevolvedTriangle>& triangles,
  std::vector<flowimaging::MeridianOwner>& owners,
  std::vector<flowimaging::RevolvedGradient>* gradients, double* bytesSent)
{
  // Every rank sends the same records to every other rank (an all-gather by Exchange).
  auto toAll = [&](const std::vector<double>& mine) {
    std::vector<std::vector<double>> outgoing(std::size_t(par.Size()), mine);
    outgoing[std::size_t(par.Rank())].clear();
    std::vector<double> all = par.Exchange(outgoing, bytesSent);
    all.insert(all.end(), mine.begin(), mine.end());
    return all;
  };
  // 1. The blocks' boxes, 5 numbers each.
  std::vector<double> mine;
  for (const flowimaging::MeridianBox& b : flowimaging::BlockBoxes(triangles, owners))
    mine.insert(mine.end(), { double(b.Key), b.XMin, b.XMax, b.RMin, b.RMax });
  const std::vector<double> all = toAll(mine);
  std::vector<flowimaging::MeridianBox> boxes(all.size() / 5);
  for (std::size_t k = 0; k < boxes.size(); ++k)
    boxes[k] = { std::int64_t(all[5 * k]), all[5 * k + 1], all[5 * k + 2], all[5 * k + 3],
      all[5 * k + 4] };
  // 2., 3. The triangles near another block's box, to every rank.
  const std::vector<std::int64_t> candidates =
    flowimaging::OverlapCandidates(triangles, owners, boxes);
  mine.clear();
  flowimaging::AppendCandidateRecords(triangles, owners, candidates, mine);
  const std::vector<double> records = toAll(mine);
  // 4. This rank's candidates clipped by the winners of every rank.
  const flowimaging::MeridianOverlapStats stats = flowimaging::ResolveMeridianOverlaps(
    rule, records, candidates, triangles, owners, gradients);
  MeridianResolution out;
  out.Candidates = double(candidates.size());
  out.Clipped = double(stats.Clipped);
  out.Pieces = double(stats.Pieces);
  par.AllSum({ &out.Candidates, &out.Clipped, &out.Pieces });
  return out;
}

double MeridianOverlapFraction(const Parallel& par,
  const std::vector<flowimaging::RevolvedTriangle>& triangles, const MeridianFrame& frame)
{
  constexpr int n = kOverlapSamples;
  constexpr double offset = 0.3819660112501051; // 2 - golden ratio
  const double x0 = frame.XMin, dx = (frame.XMax - frame.XMin) / n;
  const double dr = frame.RMax / n;
  std::vector<double> counts(std::size_t(n) * n, 0.0);
  if (dx > 0 && dr > 0)
    for (const flowimaging::RevolvedTriangle& tri : triangles)
    {
      // The samples of the triangle's box: x = x0 + (i + offset) dx, r = (j + offset) dr.
      const int i0 = std::max(0, int(std::ceil((tri.XMin - x0) / dx - offset)));
      const int i1 = std::min(n - 1, int(std::floor((tri.XMax - x0) / dx - offset)));
      const int j0 = std::max(0, int(std::ceil(tri.RMin / dr - offset)));
      const int j1 = std::min(n - 1, int(std::floor(tri.RMax / dr - offset)));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          if (flowimaging::InsideTriangle(tri, x0 + (i + offset) * dx, (j + offset) * dr))
            counts[std::size_t(j) * n + i] += 1.0;
    }
  par.AllSum(counts);
  double covered = 0.0, multiple = 0.0;
  for (const double c : counts)
  {
    covered += c > 0 ? 1.0 : 0.0;
    multiple += c > 1 ? 1.0 : 0.0;
  }
  return covered > 0 ? multiple / covered : 0.0;
}

} // namespace flowimaging_vtk
