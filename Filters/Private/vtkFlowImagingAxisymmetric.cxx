#include "vtkFlowImagingAxisymmetric.h"

#include "vtkFlowImagingGhosts.h"
#include "vtkFlowImagingParallel.h"
#include "vtkFlowImagingScene.h"

#include <vtkCellData.h>
#include <vtkDataSet.h>
#include <vtkGenericCell.h>
#include <vtkIdList.h>
#include <vtkMath.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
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

bool RevolveLeaves(const std::vector<Leaf>& leaves, const ExtractSettings& settings,
  const MeridianFrame& frame, std::vector<flowimaging::RevolvedTriangle>& triangles,
  RevolvedCounts& counts, std::string& error)
{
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
    // Every point in the meridian frame: x along the axis, r across it (clamped at 0:
    // points within the tolerance across the axis lie on it).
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
    vtkUnsignedCharArray* ghosts = ds->GetCellGhostArray();
    // One triangle (a, b, c) of cell `c`.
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
  }
  return true;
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
