#include "vtkFlowImagingScene.h"

#include "vtkFlowImagingParallel.h"

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCellTypes.h>
#include <vtkDataArray.h>
#include <vtkDataSet.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkGenericCell.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkMath.h>
#include <vtkMatrix3x3.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkRectilinearGrid.h>
#include <vtkStructuredGrid.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <cmath>

namespace flowimaging_vtk
{
namespace
{
// The flat axis of a structured 2-D data set (one point along it, more along the two
// others), else -1.
int FlatAxis(vtkDataSet* ds)
{
  int extent[6];
  if (!StructuredExtent(ds, extent))
    return -1;
  int flat = -1, spread = 0;
  for (int a = 0; a < 3; ++a)
  {
    if (extent[2 * a + 1] == extent[2 * a])
      flat = a;
    else if (extent[2 * a + 1] > extent[2 * a])
      ++spread;
  }
  return spread == 2 ? flat : -1;
}

// This leaf's cells by dimension: 2-D and 3-D.
void CountCells(vtkDataSet* ds, double& cells2D, double& cells3D)
{
  int extent[6];
  if (StructuredExtent(ds, extent))
  {
    int spread = 0;
    for (int a = 0; a < 3; ++a)
      spread += extent[2 * a + 1] > extent[2 * a] ? 1 : 0;
    (spread == 3 ? cells3D : cells2D) += spread >= 2 ? double(ds->GetNumberOfCells()) : 0.0;
    return;
  }
  for (vtkIdType c = 0; c < ds->GetNumberOfCells(); ++c)
  {
    const int dimension = vtkCellTypes::GetDimension(static_cast<unsigned char>(ds->GetCellType(c)));
    cells2D += dimension == 2 ? 1.0 : 0.0;
    cells3D += dimension == 3 ? 1.0 : 0.0;
  }
}

// Point p of the extruded lattice of `dims` (the flat axis `axis` now of 2 points): the
// 2-D grid's point it copies, and its layer (0 or 1).
vtkIdType LatticeSource(vtkIdType p, const int dims[3], int axis, int& layer)
{
  const vtkIdType ijk[3] = { p % dims[0], (p / dims[0]) % dims[1],
    p / (vtkIdType(dims[0]) * dims[1]) };
  vtkIdType old = 0, stride = 1;
  for (int a = 0; a < 3; ++a)
  {
    old += (a == axis ? 0 : ijk[a]) * stride;
    stride *= a == axis ? 1 : dims[a];
  }
  layer = int(ijk[axis]);
  return old;
}

// A copy of `in`'s point arrays for the points of the extruded lattice.
void CopyLatticePointData(vtkDataSet* in, vtkDataSet* out, const int dims[3], int axis)
{
  vtkPointData* from = in->GetPointData();
  vtkPointData* to = out->GetPointData();
  const vtkIdType n = out->GetNumberOfPoints();
  to->CopyAllocate(from, n);
  int layer;
  for (vtkIdType p = 0; p < n; ++p)
    to->CopyData(from, LatticeSource(p, dims, axis, layer), p);
}

// Structured 2-D grids: the same kind with two point layers along the flat axis, the
// second one `span` along `direction` (image data and rectilinear grids: along their
// flat axis, parallel to it). Cell order is unchanged, so cell arrays pass as they are.
vtkSmartPointer<vtkDataSet> ExtrudeStructured(
  vtkDataSet* in, int axis, const double direction[3], double span)
{
  int extent[6];
  StructuredExtent(in, extent);
  extent[2 * axis + 1] = extent[2 * axis] + 1;
  int dims[3];
  for (int a = 0; a < 3; ++a)
    dims[a] = extent[2 * a + 1] - extent[2 * a] + 1;
  vtkSmartPointer<vtkDataSet> out;
  if (auto* image = vtkImageData::SafeDownCast(in))
  {
    auto extruded = vtkSmartPointer<vtkImageData>::New();
    double spacing[3], origin[3];
    image->GetSpacing(spacing);
    image->GetOrigin(origin);
    // The flat layer keeps its place: origin + M (index * spacing) along the axis.
    const double shift = extent[2 * axis] * (spacing[axis] - span);
    vtkMatrix3x3* m = image->GetDirectionMatrix();
    for (int a = 0; a < 3; ++a)
      origin[a] += m->GetElement(a, axis) * shift;
    spacing[axis] = span;
    extruded->SetDirectionMatrix(m);
    extruded->SetOrigin(origin);
    extruded->SetSpacing(spacing);
    extruded->SetExtent(extent);
    out = extruded;
  }
  else if (auto* rectilinear = vtkRectilinearGrid::SafeDownCast(in))
  {
    auto extruded = vtkSmartPointer<vtkRectilinearGrid>::New();
    extruded->SetExtent(extent);
    vtkDataArray* coordinates[3] = { rectilinear->GetXCoordinates(),
      rectilinear->GetYCoordinates(), rectilinear->GetZCoordinates() };
    vtkNew<vtkDoubleArray> layers;
    layers->SetNumberOfTuples(2);
    layers->SetValue(0, coordinates[axis]->GetComponent(0, 0));
    layers->SetValue(1, coordinates[axis]->GetComponent(0, 0) + span);
    coordinates[axis] = layers;
    extruded->SetXCoordinates(coordinates[0]);
    extruded->SetYCoordinates(coordinates[1]);
    extruded->SetZCoordinates(coordinates[2]);
    out = extruded;
  }
  else
  {
    auto* grid = vtkStructuredGrid::SafeDownCast(in);
    auto extruded = vtkSmartPointer<vtkStructuredGrid>::New();
    extruded->SetExtent(extent);
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    const vtkIdType n = vtkIdType(dims[0]) * dims[1] * dims[2];
    points->SetNumberOfPoints(n);
    for (vtkIdType p = 0; p < n; ++p)
    {
      int layer;
      double x[3];
      grid->GetPoint(LatticeSource(p, dims, axis, layer), x);
      for (int a = 0; a < 3; ++a)
        x[a] += layer * span * direction[a];
      points->SetPoint(p, x);
    }
    extruded->SetPoints(points);
    out = extruded;
  }
  CopyLatticePointData(in, out, dims, axis);
  out->GetCellData()->PassData(in->GetCellData());
  out->GetFieldData()->PassData(in->GetFieldData());
  return out;
}

// (a - o) x (b - o)
void Cross(const double o[3], const double a[3], const double b[3], double n[3])
{
  const double u[3] = { a[0] - o[0], a[1] - o[1], a[2] - o[2] };
  const double v[3] = { b[0] - o[0], b[1] - o[1], b[2] - o[2] };
  vtkMath::Cross(u, v, n);
}

// Any other data set: an unstructured grid of 2n points (point p and p + n, `span`
// along `direction`) and one wedge per triangle, one hexahedron per quad or pixel, the
// wedges of the triangulation of other 2-D cells, each positively oriented by VTK's
// conventions; points and lines as they are.
vtkSmartPointer<vtkDataSet> ExtrudeUnstructured(
  vtkDataSet* in, const double direction[3], double span)
{
  auto out = vtkSmartPointer<vtkUnstructuredGrid>::New();
  const vtkIdType n = in->GetNumberOfPoints();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(2 * n);
  for (vtkIdType p = 0; p < n; ++p)
  {
    double x[3];
    in->GetPoint(p, x);
    points->SetPoint(p, x);
    for (int a = 0; a < 3; ++a)
      x[a] += span * direction[a];
    points->SetPoint(p + n, x);
  }
  out->SetPoints(points);
  vtkPointData* pointsFrom = in->GetPointData();
  out->GetPointData()->CopyAllocate(pointsFrom, 2 * n);
  for (vtkIdType p = 0; p < n; ++p)
  {
    out->GetPointData()->CopyData(pointsFrom, p, p);
    out->GetPointData()->CopyData(pointsFrom, p, p + n);
  }
  vtkCellData* cellsFrom = in->GetCellData();
  vtkCellData* cellsTo = out->GetCellData();
  cellsTo->CopyAllocate(cellsFrom, in->GetNumberOfCells());
  out->Allocate(in->GetNumberOfCells());
  vtkNew<vtkGenericCell> cell;
  vtkNew<vtkIdList> ids, triangles;
  vtkNew<vtkPoints> trianglePoints;
  auto add = [&](int type, const vtkIdType* base, int count, vtkIdType source) {
    vtkIdType prism[8];
    for (int v = 0; v < count; ++v)
    {
      prism[v] = base[v];
      prism[v + count] = base[v] + n;
    }
    cellsTo->CopyData(cellsFrom, source, out->InsertNextCell(type, 2 * count, prism));
  };
  // The base's normal along the span: a hexahedron's base (0, 1, 2, 3) turns towards its
  // top, a wedge's base (0, 1, 2) away from it.
  auto along = [&](const vtkIdType* base, int count) {
    double p0[3], p1[3], p2[3], normal[3];
    points->GetPoint(base[0], p0);
    points->GetPoint(base[1], p1);
    points->GetPoint(base[count - 1], p2);
    Cross(p0, p1, p2, normal);
    return vtkMath::Dot(normal, direction);
  };
  for (vtkIdType c = 0; c < in->GetNumberOfCells(); ++c)
  {
    const int type = in->GetCellType(c);
    in->GetCellPoints(c, ids);
    if (vtkCellTypes::GetDimension(static_cast<unsigned char>(type)) != 2)
    {
      cellsTo->CopyData(cellsFrom, c, out->InsertNextCell(type, ids));
      continue;
    }
    if (type == VTK_QUAD || type == VTK_PIXEL)
    {
      vtkIdType q[4] = { ids->GetId(0), ids->GetId(1), ids->GetId(type == VTK_PIXEL ? 3 : 2),
        ids->GetId(type == VTK_PIXEL ? 2 : 3) };
      if (along(q, 4) < 0)
        std::swap(q[1], q[3]);
      add(VTK_HEXAHEDRON, q, 4, c);
      continue;
    }
    if (type == VTK_TRIANGLE)
      triangles->DeepCopy(ids);
    else
    {
      in->GetCell(c, cell);
      cell->Triangulate(0, triangles, trianglePoints);
    }
    for (vtkIdType t = 0; t + 2 < triangles->GetNumberOfIds(); t += 3)
    {
      vtkIdType tri[3] = { triangles->GetId(t), triangles->GetId(t + 1),
        triangles->GetId(t + 2) };
      if (along(tri, 3) > 0)
        std::swap(tri[1], tri[2]);
      add(VTK_WEDGE, tri, 3, c);
    }
  }
  out->GetFieldData()->PassData(in->GetFieldData());
  return out;
}
} // namespace

PlaneFit FitPlane(const Parallel& par, const std::vector<Leaf>& leaves, const double bounds[6])
{
  PlaneFit fit;
  const double shift[3] = { 0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]),
    0.5 * (bounds[4] + bounds[5]) };
  // Moments about the bounds' centre: count, sums, second moments (xx, yy, zz, xy, yz, zx).
  std::vector<double> moments(10, 0.0);
  for (const Leaf& leaf : leaves)
  {
    CountCells(leaf.Data, fit.Cells2D, fit.Cells3D);
    for (vtkIdType p = 0; p < leaf.Data->GetNumberOfPoints(); ++p)
    {
      double x[3];
      leaf.Data->GetPoint(p, x);
      for (int a = 0; a < 3; ++a)
        x[a] -= shift[a];
      const double m[10] = { 1.0, x[0], x[1], x[2], x[0] * x[0], x[1] * x[1], x[2] * x[2],
        x[0] * x[1], x[1] * x[2], x[2] * x[0] };
      for (int k = 0; k < 10; ++k)
        moments[std::size_t(k)] += m[k];
    }
  }
  par.AllSum(moments);
  par.AllSum({ &fit.Cells2D, &fit.Cells3D });
  const double count = std::max(moments[0], 1.0);
  const double mean[3] = { moments[1] / count, moments[2] / count, moments[3] / count };
  double row0[3], row1[3], row2[3];
  double* covariance[3] = { row0, row1, row2 };
  const int pair[3][3] = { { 4, 7, 9 }, { 7, 5, 8 }, { 9, 8, 6 } };
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      covariance[a][b] = moments[std::size_t(pair[a][b])] / count - mean[a] * mean[b];
  double values[3], col0[3], col1[3], col2[3];
  double* vectors[3] = { col0, col1, col2 };
  vtkMath::Jacobi(covariance, values, vectors); // eigenvalues in decreasing order
  int largest = 0;
  for (int a = 0; a < 3; ++a)
  {
    fit.Normal[a] = vectors[a][2];
    if (std::abs(fit.Normal[a]) > std::abs(fit.Normal[largest]))
      largest = a;
  }
  vtkMath::Normalize(fit.Normal);
  const double sign = fit.Normal[largest] < 0 ? -1.0 : 1.0;
  for (int a = 0; a < 3; ++a)
  {
    fit.Normal[a] *= sign;
    fit.Origin[a] = shift[a] + mean[a];
  }
  for (const Leaf& leaf : leaves)
    for (vtkIdType p = 0; p < leaf.Data->GetNumberOfPoints(); ++p)
    {
      double x[3];
      leaf.Data->GetPoint(p, x);
      const double r[3] = { x[0] - fit.Origin[0], x[1] - fit.Origin[1], x[2] - fit.Origin[2] };
      fit.MaxDistance = std::max(fit.MaxDistance, std::abs(vtkMath::Dot(r, fit.Normal)));
    }
  par.AllMax({ &fit.MaxDistance });
  // The shadow of a box along the unit normal: each face pair's area times |n_axis|.
  const double e[3] = { bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4] };
  fit.ShadowArea = e[1] * e[2] * std::abs(fit.Normal[0]) + e[2] * e[0] * std::abs(fit.Normal[1]) +
    e[0] * e[1] * std::abs(fit.Normal[2]);
  return fit;
}

std::vector<vtkSmartPointer<vtkDataSet>> ExtrudeLeaves(
  std::vector<Leaf>& leaves, const double direction[3], double span)
{
  std::vector<vtkSmartPointer<vtkDataSet>> made;
  for (Leaf& leaf : leaves)
  {
    const int axis = FlatAxis(leaf.Data);
    int extent[6];
    if (StructuredExtent(leaf.Data, extent) && axis < 0)
      continue; // a structured line or point: no 2-D cells to extrude
    made.push_back(axis >= 0 ? ExtrudeStructured(leaf.Data, axis, direction, span)
                             : ExtrudeUnstructured(leaf.Data, direction, span));
    leaf.Data = made.back();
  }
  return made;
}

std::vector<vtkSmartPointer<vtkDataSet>> ExtrusionCache::Extrude(
  std::vector<Leaf>& leaves, const double direction[3], double span)
{
  std::vector<std::uint64_t> key = LeavesKey(leaves);
  AppendNumbersKey(direction, 3, key);
  AppendNumbersKey(&span, 1, key);
  this->ReusedLeaves = key == this->Input && !this->Storage.empty();
  if (!this->ReusedLeaves)
  {
    this->Storage = ExtrudeLeaves(leaves, direction, span);
    this->Leaves = leaves;
    this->Input = std::move(key);
  }
  leaves = this->Leaves;
  return this->Storage;
}

void ExtrusionCache::Clear()
{
  this->Input.clear();
  this->Leaves.clear();
  this->Storage.clear();
}

void SceneInstance::AddMirror(const double origin[3], const double normal[3], double tolerance)
{
  Mirror m;
  for (int a = 0; a < 3; ++a)
  {
    m.Origin[a] = origin[a];
    m.Normal[a] = normal[a];
  }
  m.Tolerance = tolerance;
  this->Mirrors.push_back(m);
}

void SceneInstance::SetRotation(const double origin[3], const double axis[3], double angle)
{
  // Rodrigues: R = cos(a) I + sin(a) [k]x + (1 - cos(a)) k k^T, k the unit axis.
  const double c = std::cos(angle), s = std::sin(angle);
  const double cross[3][3] = { { 0.0, -axis[2], axis[1] }, { axis[2], 0.0, -axis[0] },
    { -axis[1], axis[0], 0.0 } };
  for (int i = 0; i < 3; ++i)
  {
    this->AxisOrigin[i] = origin[i];
    for (int j = 0; j < 3; ++j)
      this->Rotation[i][j] = (i == j ? c : 0.0) + s * cross[i][j] + (1.0 - c) * axis[i] * axis[j];
  }
  this->Rotated = angle != 0.0;
}

void SceneInstance::Map(const double x[3], double y[3]) const
{
  double p[3] = { x[0], x[1], x[2] };
  for (const Mirror& m : this->Mirrors)
  {
    // p' = p - 2 ((p - o) . n) n; a point on the plane (to its tolerance) stays exactly.
    const double h = (p[0] - m.Origin[0]) * m.Normal[0] + (p[1] - m.Origin[1]) * m.Normal[1] +
      (p[2] - m.Origin[2]) * m.Normal[2];
    if (std::abs(h) <= m.Tolerance)
      continue;
    for (int a = 0; a < 3; ++a)
      p[a] -= 2.0 * h * m.Normal[a];
  }
  if (this->Rotated)
  {
    // p' = o + R (p - o)
    const double r[3] = { p[0] - this->AxisOrigin[0], p[1] - this->AxisOrigin[1],
      p[2] - this->AxisOrigin[2] };
    for (int a = 0; a < 3; ++a)
      p[a] = this->AxisOrigin[a] +
        (this->Rotation[a][0] * r[0] + this->Rotation[a][1] * r[1] + this->Rotation[a][2] * r[2]);
  }
  if (this->Lattice > 0)
    for (double& c : p) // exact: the quantum is a power of two
      c = std::nearbyint(c / this->Lattice) * this->Lattice;
  y[0] = p[0];
  y[1] = p[1];
  y[2] = p[2];
}

void SceneInstance::MapVector(const double v[3], double y[3]) const
{
  double p[3] = { v[0], v[1], v[2] };
  for (const Mirror& m : this->Mirrors)
  {
    // (I - 2 n n^T) v
    const double h = p[0] * m.Normal[0] + p[1] * m.Normal[1] + p[2] * m.Normal[2];
    for (int a = 0; a < 3; ++a)
      p[a] -= 2.0 * h * m.Normal[a];
  }
  for (int a = 0; a < 3; ++a)
    y[a] = this->Rotated
      ? this->Rotation[a][0] * p[0] + this->Rotation[a][1] * p[1] + this->Rotation[a][2] * p[2]
      : p[a];
}

void SceneInstance::UnmapVector(const double v[3], double y[3]) const
{
  // A = R M_k ... M_1 with symmetric mirrors M_i: A^T = M_1 ... M_k R^T.
  double p[3] = { v[0], v[1], v[2] };
  if (this->Rotated)
    for (int a = 0; a < 3; ++a)
      p[a] =
        this->Rotation[0][a] * v[0] + this->Rotation[1][a] * v[1] + this->Rotation[2][a] * v[2];
  for (auto m = this->Mirrors.rbegin(); m != this->Mirrors.rend(); ++m)
  {
    const double h = p[0] * m->Normal[0] + p[1] * m->Normal[1] + p[2] * m->Normal[2];
    for (int a = 0; a < 3; ++a)
      p[a] -= 2.0 * h * m->Normal[a];
  }
  y[0] = p[0];
  y[1] = p[1];
  y[2] = p[2];
}

SceneInstance SceneInstance::Inverse() const
{
  // R^-1 = R^T about the same axis point.
  SceneInstance back;
  back.Rotated = this->Rotated;
  for (int i = 0; i < 3; ++i)
  {
    back.AxisOrigin[i] = this->AxisOrigin[i];
    for (int j = 0; j < 3; ++j)
      back.Rotation[i][j] = this->Rotation[j][i];
  }
  return back;
}

void SceneInstance::Matrix(double m[12]) const
{
  // Columns of A are the images of the unit vectors; b is the image of the origin, taken
  // without the planes' tolerance (the map of points far from every plane).
  for (int j = 0; j < 3; ++j)
  {
    double e[3] = { 0.0, 0.0, 0.0 }, col[3];
    e[j] = 1.0;
    this->MapVector(e, col);
    for (int i = 0; i < 3; ++i)
      m[3 * i + j] = col[i];
  }
  SceneInstance exact = *this;
  exact.Lattice = 0.0;
  for (Mirror& mirror : exact.Mirrors)
    mirror.Tolerance = -1.0;
  const double zero[3] = { 0.0, 0.0, 0.0 };
  exact.Map(zero, m + 9);
}

void SceneInstance::AppendKey(std::vector<std::uint64_t>& key) const
{
  key.push_back(std::uint64_t(this->Mirrors.size()));
  for (const Mirror& m : this->Mirrors)
  {
    AppendNumbersKey(m.Origin, 3, key);
    AppendNumbersKey(m.Normal, 3, key);
    AppendNumbersKey(&m.Tolerance, 1, key);
  }
  AppendNumbersKey(&this->Lattice, 1, key);
  key.push_back(this->Rotated ? 1 : 0);
  if (this->Rotated)
  {
    AppendNumbersKey(this->AxisOrigin, 3, key);
    AppendNumbersKey(&this->Rotation[0][0], 9, key);
  }
}

std::vector<SceneInstance> MakeSceneInstances(const std::vector<double>& planes, int copies,
  const double axisOrigin[3], const double axisDirection[3], double tolerance, double lattice)
{
  const int k = int(planes.size() / 6);
  std::vector<SceneInstance> instances;
  for (int copy = 0; copy < std::max(copies, 1); ++copy)
    for (int subset = 0; subset < (1 << k); ++subset)
    {
      SceneInstance instance;
      for (int p = 0; p < k; ++p)
        if (subset & (1 << p))
        {
          const double* plane = &planes[6 * std::size_t(p)];
          instance.AddMirror(plane, plane + 3, tolerance);
        }
      // 2 pi k / N about the axis
      if (copy > 0)
        instance.SetRotation(axisOrigin, axisDirection, 2.0 * vtkMath::Pi() * copy / copies);
      if (copies > 1)
        instance.SetLattice(lattice);
      instances.push_back(instance);
    }
  return instances;
}

} // namespace flowimaging_vtk
