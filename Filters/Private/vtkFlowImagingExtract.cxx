#include "vtkFlowImagingExtract.h"

#include "Derivatives.h"

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCellTypes.h>
#include <vtkDataArray.h>
#include <vtkDataSet.h>
#include <vtkDataSetAttributes.h>
#include <vtkGenericCell.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkRectilinearGrid.h>
#include <vtkStructuredGrid.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <cmath>
#include <sstream>

namespace flowimaging_vtk
{
using flowimaging::CellKind;

flowimaging::Mesh BlockRecords::AsMesh() const
{
  flowimaging::Mesh m;
  m.Points = this->Points.data();
  m.NumberOfPoints = std::int64_t(this->Points.size() / 3);
  m.NumberOfQuantities = this->NumberOfQuantities;
  if (this->Dims[0] > 0)
  {
    for (int k = 0; k < 3; ++k)
      m.Dims[k] = this->Dims[k];
  }
  else
  {
    m.Offsets = this->Offsets.data();
    m.Connectivity = this->Connectivity.data();
    m.Kinds = this->Kinds.data();
    m.NumberOfCells = std::int64_t(this->Kinds.size());
  }
  (this->OnPoints ? m.PointValues : m.CellValues) = this->Values.data();
  m.CellSkip = this->Skip.empty() ? nullptr : this->Skip.data();
  return m;
}

namespace
{
bool StructuredDims(vtkDataSet* ds, int dims[3])
{
  if (auto* img = vtkImageData::SafeDownCast(ds))
    img->GetDimensions(dims);
  else if (auto* rg = vtkRectilinearGrid::SafeDownCast(ds))
    rg->GetDimensions(dims);
  else if (auto* sg = vtkStructuredGrid::SafeDownCast(ds))
    sg->GetDimensions(dims);
  else
    return false;
  return true;
}

// Direct core kind of a linear 3-D VTK cell type, or 0.
std::uint8_t CoreKind(int vtkType)
{
  switch (vtkType)
  {
    case VTK_TETRA:
    case VTK_VOXEL:
    case VTK_HEXAHEDRON:
    case VTK_WEDGE:
    case VTK_PYRAMID:
      return std::uint8_t(vtkType);
    default:
      return 0;
  }
}

// dn = K rho - K0 rho0 for every tuple of one association; false on bad input.
bool RefractiveExcess(vtkDataSetAttributes* attributes, vtkIdType n, const std::string& blockName,
  const ExtractSettings& settings, std::vector<double>& dn, std::string& error)
{
  std::ostringstream msg;
  const char* where = settings.DensityOnPoints ? "point" : "cell";
  vtkAbstractArray* abstract = attributes->GetAbstractArray(settings.DensityName.c_str());
  if (!abstract)
  {
    msg << "density array '" << settings.DensityName << "' (" << where
        << " data) is missing in block '" << blockName << "'";
    error = msg.str();
    return false;
  }
  vtkDataArray* rho = vtkDataArray::SafeDownCast(abstract);
  if (!rho)
  {
    msg << "density array '" << settings.DensityName << "' in block '" << blockName
        << "' is not numeric";
    error = msg.str();
    return false;
  }
  if (rho->GetNumberOfComponents() != 1)
  {
    msg << "density array '" << settings.DensityName << "' in block '" << blockName << "' has "
        << rho->GetNumberOfComponents() << " components; a scalar is required";
    error = msg.str();
    return false;
  }
  std::vector<vtkDataArray*> fractions;
  for (const auto& species : settings.Species)
  {
    vtkDataArray* a = attributes->GetArray(species.first.c_str());
    if (!a || a->GetNumberOfComponents() != 1)
    {
      msg << "mass-fraction array '" << species.first << "' (" << where
          << " data, one numeric component) is missing in block '" << blockName << "'";
      error = msg.str();
      return false;
    }
    fractions.push_back(a);
  }
  dn.resize(std::size_t(n));
  const double base = settings.GladstoneDale * settings.ReferenceDensity; // n0 - 1
  vtkIdType bad = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    double k = settings.GladstoneDale;
    if (!fractions.empty())
    {
      // eq. (2.8): K = sum_i K_i a_i
      k = 0.0;
      for (std::size_t s = 0; s < fractions.size(); ++s)
        k += settings.Species[s].second * fractions[s]->GetComponent(i, 0);
    }
    // eqs. (2.7), (2.9): n - n0 = K rho - K0 rho0
    const double value = k * rho->GetComponent(i, 0) - base;
    if (!std::isfinite(value))
      ++bad;
    dn[std::size_t(i)] = value;
  }
  if (bad > 0)
  {
    msg << "block '" << blockName << "' has " << bad << " " << where
        << " values where density" << (fractions.empty() ? "" : " or a mass fraction")
        << " is NaN or infinite; fix or remove them (e.g. with the Threshold filter) first";
    error = msg.str();
    return false;
  }
  return true;
}
} // namespace

void AppendCellRecord(const flowimaging::RayIntegrator& integrator, std::int64_t g,
  bool onPoints, int nq, std::vector<double>& out)
{
  CellKind kind;
  const double* points[8];
  const double* values[8];
  const int n = integrator.GetCell(g, kind, points, values);
  if (n == 0)
    return;
  out.push_back(double(static_cast<int>(kind)));
  out.push_back(double(n));
  for (int k = 0; k < n; ++k)
    out.insert(out.end(), points[k], points[k] + 3);
  for (int k = 0; k < (onPoints ? n : 1); ++k)
    out.insert(out.end(), values[k], values[k] + nq);
}

void RecordsToBlock(const std::vector<double>& records, bool onPoints, int nq, BlockRecords& out)
{
  out = BlockRecords();
  out.OnPoints = onPoints;
  out.NumberOfQuantities = nq;
  out.Offsets.push_back(0);
  std::size_t at = 0;
  while (at + 2 <= records.size())
  {
    const int kind = int(records[at]);
    const int n = int(records[at + 1]);
    const std::size_t size = 2 + std::size_t(3 * n) + std::size_t(nq) * (onPoints ? n : 1);
    if (n <= 0 || n > 8 || at + size > records.size())
      break; // malformed tail: cannot happen with AppendCellRecord's records
    const std::int64_t first = std::int64_t(out.Points.size() / 3);
    out.Points.insert(out.Points.end(), records.begin() + std::ptrdiff_t(at + 2),
      records.begin() + std::ptrdiff_t(at + 2 + 3 * n));
    out.Values.insert(out.Values.end(), records.begin() + std::ptrdiff_t(at + 2 + 3 * n),
      records.begin() + std::ptrdiff_t(at + size));
    for (int k = 0; k < n; ++k)
      out.Connectivity.push_back(first + k);
    out.Offsets.push_back(std::int64_t(out.Connectivity.size()));
    out.Kinds.push_back(std::uint8_t(kind));
    at += size;
  }
}

bool ExtractBlock(vtkDataSet* block, const std::string& blockName, const ExtractSettings& settings,
  BlockRecords& out, ExtractCounts& counts, std::string& error)
{
  const vtkIdType numPoints = block->GetNumberOfPoints();
  const vtkIdType numCells = block->GetNumberOfCells();
  out = BlockRecords();
  out.OnPoints = settings.DensityOnPoints;
  out.NumberOfQuantities = settings.NumberOfQuantities();
  if (numPoints == 0 || numCells == 0)
    return true;

  // Cells: structured blocks keep implicit hexahedra; others become explicit core cells.
  std::vector<vtkIdType> sourceCell; // original cell of each explicit core cell
  int dims[3];
  const bool structured = StructuredDims(block, dims);
  if (structured)
  {
    if (dims[0] < 2 || dims[1] < 2 || dims[2] < 2)
    {
      counts.CellsLowerDimension += numCells;
      return true;
    }
    for (int k = 0; k < 3; ++k)
      out.Dims[k] = dims[k];
    counts.Cells3D += numCells;
  }
  else
  {
    vtkNew<vtkGenericCell> cell;
    vtkNew<vtkIdList> ids;
    vtkNew<vtkIdList> tetIds;
    vtkNew<vtkPoints> tetPoints;
    out.Offsets.push_back(0);
    auto* ug = vtkUnstructuredGrid::SafeDownCast(block);
    for (vtkIdType c = 0; c < numCells; ++c)
    {
      const int type = block->GetCellType(c);
      if (vtkCellTypes::GetDimension(type) != 3)
      {
        ++counts.CellsLowerDimension;
        continue;
      }
      ++counts.Cells3D;
      const std::uint8_t kind = CoreKind(type);
      if (kind != 0)
      {
        if (ug)
        {
          vtkIdType npts;
          const vtkIdType* pts;
          ug->GetCellPoints(c, npts, pts);
          out.Connectivity.insert(out.Connectivity.end(), pts, pts + npts);
        }
        else
        {
          block->GetCellPoints(c, ids);
          for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k)
            out.Connectivity.push_back(ids->GetId(k));
        }
        out.Kinds.push_back(kind);
        out.Offsets.push_back(std::int64_t(out.Connectivity.size()));
        sourceCell.push_back(c);
        continue;
      }
      // Generic path: VTK's own triangulation of the cell into tetrahedra.
      ++counts.GenericCells;
      block->GetCell(c, cell);
      tetIds->Reset();
      tetPoints->Reset();
      cell->Triangulate(0, tetIds, tetPoints);
      for (vtkIdType k = 0; k + 3 < tetIds->GetNumberOfIds(); k += 4)
      {
        for (int v = 0; v < 4; ++v)
          out.Connectivity.push_back(tetIds->GetId(k + v));
        out.Kinds.push_back(std::uint8_t(CellKind::Tetra));
        out.Offsets.push_back(std::int64_t(out.Connectivity.size()));
        sourceCell.push_back(c);
      }
    }
    if (out.Kinds.empty())
      return true;
  }

  // Points in view coordinates.
  out.Points.resize(std::size_t(3 * numPoints));
  for (vtkIdType p = 0; p < numPoints; ++p)
  {
    double x[3];
    block->GetPoint(p, x);
    settings.Plane->ToView(x, &out.Points[std::size_t(3 * p)]);
  }

  // Cells to skip: ghosts from parallel readers and filters, blanked cells.
  if (vtkUnsignedCharArray* ghosts = block->GetCellGhostArray())
  {
    const unsigned char mask =
      vtkDataSetAttributes::DUPLICATECELL | vtkDataSetAttributes::HIDDENCELL;
    const std::size_t n = structured ? std::size_t(numCells) : sourceCell.size();
    out.Skip.assign(n, 0);
    for (std::size_t c = 0; c < n; ++c)
    {
      const vtkIdType src = structured ? vtkIdType(c) : sourceCell[c];
      if (ghosts->GetValue(src) & mask)
        out.Skip[c] = 1;
    }
    for (std::size_t c = 0; c < std::size_t(numCells); ++c)
      if (ghosts->GetValue(vtkIdType(c)) & mask)
        ++counts.CellsGhost;
  }

  // Refractive-index excess and its field-space derivatives.
  std::vector<double> dn;
  vtkDataSetAttributes* attributes = settings.DensityOnPoints
    ? static_cast<vtkDataSetAttributes*>(block->GetPointData())
    : static_cast<vtkDataSetAttributes*>(block->GetCellData());
  if (!RefractiveExcess(attributes, settings.DensityOnPoints ? numPoints : numCells, blockName,
        settings, dn, error))
    return false;

  const int nq = out.NumberOfQuantities;
  if (!settings.DensityOnPoints)
  {
    // Cell data: constant per cell; explicit core cells take their source cell's value.
    const std::size_t n = structured ? std::size_t(numCells) : sourceCell.size();
    out.Values.resize(n);
    for (std::size_t c = 0; c < n; ++c)
      out.Values[c] = dn[structured ? c : std::size_t(sourceCell[c])];
    return true;
  }

  out.Values.assign(std::size_t(numPoints) * nq, 0.0);
  for (vtkIdType p = 0; p < numPoints; ++p)
    out.Values[std::size_t(p) * nq] = dn[std::size_t(p)];
  if (settings.Derivatives == FieldDerivatives::None)
    return true;

  // Gradient operator on this block: structured differences or least squares.
  std::vector<std::int64_t> nbrOffsets, nbrs;
  if (!structured)
    flowimaging::BuildPointNeighbors(numPoints, std::int64_t(out.Kinds.size()),
      out.Offsets.data(), out.Connectivity.data(), nbrOffsets, nbrs);
  auto gradient = [&](const double* values, int stride, int offset, double* grad) {
    counts.SingularGradients += structured
      ? flowimaging::StructuredGradient(out.Dims, out.Points.data(), values, stride, offset,
          grad, 3, 0)
      : flowimaging::UnstructuredGradient(numPoints, out.Points.data(), values, stride, offset,
          nbrOffsets.data(), nbrs.data(), grad, 3, 0);
  };

  // grad(dn) in view coordinates (s, t, z).
  std::vector<double> g(std::size_t(3 * numPoints));
  gradient(dn.data(), 1, 0, g.data());
  if (settings.Derivatives == FieldDerivatives::Deflection)
  {
    // eqs. (2.2)-(2.3): integrands d(dn)/ds and d(dn)/dt.
    for (vtkIdType p = 0; p < numPoints; ++p)
    {
      out.Values[std::size_t(p) * nq + 1] = g[std::size_t(3 * p)];
      out.Values[std::size_t(p) * nq + 2] = g[std::size_t(3 * p + 1)];
    }
    return true;
  }
  // eq. (2.1): integrand d2(dn)/ds2 + d2(dn)/dt2, the gradient applied twice.
  std::vector<double> hs(std::size_t(3 * numPoints)), ht(std::size_t(3 * numPoints));
  gradient(g.data(), 3, 0, hs.data());
  gradient(g.data(), 3, 1, ht.data());
  for (vtkIdType p = 0; p < numPoints; ++p)
    out.Values[std::size_t(p) * nq + 1] = hs[std::size_t(3 * p)] + ht[std::size_t(3 * p + 1)];
  return true;
}

} // namespace flowimaging_vtk
