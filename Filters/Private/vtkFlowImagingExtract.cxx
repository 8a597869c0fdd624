#include "vtkFlowImagingExtract.h"

#include "CellRecords.h"
#include "Derivatives.h"
#include "HugePages.h"
#include "vtkFlowImagingGhosts.h"
#include "vtkFlowImagingScene.h"
#include "vtkFlowImagingStrategy.h"

#include <algorithm>

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCellTypes.h>
#include <vtkCompositeDataIterator.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkDataSet.h>
#include <vtkDataSetAttributes.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkGenericCell.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkMatrix3x3.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPointSet.h>
#include <vtkPoints.h>
#include <vtkRectilinearGrid.h>
#include <vtkSmartPointer.h>
#include <vtkStructuredGrid.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <unordered_map>

namespace flowimaging_vtk
{
using flowimaging::CellKind;

std::vector<Leaf> CollectLeaves(vtkDataObject* input)
{
  std::vector<Leaf> leaves;
  if (auto* ds = vtkDataSet::SafeDownCast(input))
  {
    leaves.push_back({ ds, "input", 0 });
    return leaves;
  }
  auto* cd = vtkCompositeDataSet::SafeDownCast(input);
  if (!cd)
    return leaves;
  vtkSmartPointer<vtkCompositeDataIterator> it;
  it.TakeReference(cd->NewIterator());
  it->SkipEmptyNodesOn();
  for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
  {
    auto* ds = vtkDataSet::SafeDownCast(it->GetCurrentDataObject());
    if (!ds)
      continue;
    std::string name;
    if (it->HasCurrentMetaData() && it->GetCurrentMetaData()->Has(vtkCompositeDataSet::NAME()))
      name = it->GetCurrentMetaData()->Get(vtkCompositeDataSet::NAME());
    if (name.empty())
      name = "block " + std::to_string(it->GetCurrentFlatIndex());
    leaves.push_back({ ds, name, std::int64_t(it->GetCurrentFlatIndex()) });
  }
  return leaves;
}

flowimaging::HugeVector<double> ValueBuffers::Take(std::size_t size)
{
  // The smallest buffer that holds `size`, of either list.
  std::vector<flowimaging::HugeVector<double>>* from = nullptr;
  std::size_t best = 0;
  for (auto* list : { &this->Kept, &this->Given })
    for (std::size_t i = 0; i < list->size(); ++i)
      if ((*list)[i].capacity() >= size &&
        (!from || (*list)[i].capacity() < (*from)[best].capacity()))
      {
        from = list;
        best = i;
      }
  flowimaging::HugeVector<double> buffer;
  if (from)
  {
    buffer.swap((*from)[best]);
    from->erase(from->begin() + std::ptrdiff_t(best));
  }
  buffer.resize(size);
  return buffer;
}

void ValueBuffers::Give(flowimaging::HugeVector<double>&& buffer)
{
  if (buffer.capacity() > 0)
    this->Given.push_back(std::move(buffer));
}

flowimaging::Mesh BlockRecords::AsMesh() const
{
  flowimaging::Mesh m;
  const BlockRecords& cells = this->Cells(); // an instance shares its original's cells
  m.Points = this->Points.data();
  m.NumberOfPoints = std::int64_t(this->Points.size() / 3);
  m.NumberOfQuantities = this->NumberOfQuantities;
  if (cells.Dims[0] > 0)
  {
    for (int k = 0; k < 3; ++k)
      m.Dims[k] = cells.Dims[k];
  }
  else
  {
    m.Offsets = cells.Offsets.data();
    m.Connectivity = cells.Connectivity.data();
    m.Kinds = cells.Kinds.data();
    m.NumberOfCells = std::int64_t(cells.Kinds.size());
  }
  const BlockRecords& owner = this->Values.empty() ? cells : *this; // whose values
  (this->OnPoints ? m.PointValues : m.CellValues) = owner.Values.data();
  m.Quadratic = owner.Quadratic && this->OnPoints;
  m.CellSkip = cells.Skip.empty() ? nullptr : cells.Skip.data();
  m.CellBlocks = cells.CellBlocks.empty() ? nullptr : cells.CellBlocks.data();
  m.CellDiagonals = this->Diagonals.empty() ? nullptr : this->Diagonals.data();
  return m;
}

bool StructuredExtent(vtkDataSet* ds, int extent[6])
{
  if (auto* image = vtkImageData::SafeDownCast(ds))
    image->GetExtent(extent);
  else if (auto* rectilinear = vtkRectilinearGrid::SafeDownCast(ds))
    rectilinear->GetExtent(extent);
  else if (auto* curvilinear = vtkStructuredGrid::SafeDownCast(ds))
    curvilinear->GetExtent(extent);
  else
    return false;
  return true;
}

namespace
{
bool StructuredDims(vtkDataSet* ds, int dims[3])
{
  int extent[6];
  if (!StructuredExtent(ds, extent))
    return false;
  for (int a = 0; a < 3; ++a)
    dims[a] = extent[2 * a + 1] - extent[2 * a] + 1;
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

} // namespace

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

void RecordsToBlock(const std::vector<double>& records, bool onPoints, int nq, bool quadratic,
  BlockRecords& out)
{
  flowimaging::DecodedCells cells;
  quadratic = quadratic && onPoints;
  flowimaging::DecodeCellRecords(
    records, onPoints, quadratic ? flowimaging::QuadraticValuesPerPoint(nq) : nq, cells);
  out = BlockRecords();
  out.OnPoints = onPoints;
  out.NumberOfQuantities = nq;
  out.Quadratic = quadratic;
  out.Points.assign(cells.Points.begin(), cells.Points.end());
  out.Values.assign(cells.Values.begin(), cells.Values.end());
  out.Offsets = std::move(cells.Offsets);
  out.Connectivity = std::move(cells.Connectivity);
  out.Kinds = std::move(cells.Kinds);
  out.CellBlocks = std::move(cells.CellBlocks);
  out.Diagonals = std::move(cells.Diagonals);
}

namespace
{
// Each cell's quad diagonals (flowimaging::ChooseDiagonals) from the block's world
// coordinates `world` (3 doubles per point), the cells as the core will read them: the
// implicit hexahedra of a structured block (StructuredHexPoints), else its explicit cells.
std::vector<std::uint8_t> WorldDiagonals(
  const BlockRecords& records, const double* world, double quantum)
{
  const BlockRecords& block = records.Cells();
  const bool structured = block.Dims[0] > 0;
  const std::int64_t cells = structured
    ? std::int64_t(block.Dims[0] - 1) * (block.Dims[1] - 1) * (block.Dims[2] - 1)
    : std::int64_t(block.Kinds.size());
  std::vector<std::uint8_t> diagonals(std::size_t(std::max<std::int64_t>(cells, 0)), 0);
  ThreadedFor(0, vtkIdType(cells), 16384, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType c = begin; c < end; ++c)
    {
      const double* p[8];
      CellKind kind = CellKind::Hexahedron;
      if (structured)
      {
        std::int64_t ids[8];
        flowimaging::StructuredHexPoints(block.Dims, c, ids);
        for (int m = 0; m < 8; ++m)
          p[m] = world + 3 * ids[m];
      }
      else
      {
        kind = static_cast<CellKind>(block.Kinds[std::size_t(c)]);
        const std::int64_t first = block.Offsets[std::size_t(c)];
        const int n = int(block.Offsets[std::size_t(c) + 1] - first);
        if (n != flowimaging::NumberOfVertices(kind))
          continue;
        for (int m = 0; m < n; ++m)
          p[m] = world + 3 * block.Connectivity[std::size_t(first + m)];
      }
      diagonals[std::size_t(c)] = std::uint8_t(flowimaging::ChooseDiagonals(kind, p, quantum));
    }
  });
  return diagonals;
}
}

namespace
{
// The explicit core cells of an unstructured block: linear 3-D cells keep their
// connectivity, other 3-D cells become VTK's tetrahedra; sourceCell maps each core cell
// back to its VTK cell. Lower-dimensional cells are counted and dropped.
void ExtractExplicitCells(vtkDataSet* block, vtkIdType numCells, BlockRecords& out,
  ExtractCounts& counts, std::vector<vtkIdType>& sourceCell)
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
}

// The block's world coordinates where it stores them as doubles (3 per point, in place),
// else null.
const double* StoredWorldPoints(vtkDataSet* block, vtkIdType numPoints)
{
  if (auto* pointSet = vtkPointSet::SafeDownCast(block))
    if (auto* stored = vtkDoubleArray::SafeDownCast(
          pointSet->GetPoints() ? pointSet->GetPoints()->GetData() : nullptr))
      return stored->GetNumberOfTuples() == numPoints ? stored->GetPointer(0) : nullptr;
  return nullptr;
}

// Points in view coordinates (on the filter's threads: VTK's GetPoint(id, x) is thread
// safe once first called from one thread); the cells' quad diagonals from the cache, else
// from the world coordinates, read in place where the block stores them as doubles, else
// from a copy.
void ExtractPoints(vtkDataSet* block, vtkIdType numPoints, const ExtractSettings& settings,
  BlockRecords& out, ExtractCounts& counts)
{
  out.Points.resize(std::size_t(3 * numPoints));
  double first[3];
  block->GetPoint(0, first);
  std::vector<std::uint64_t> key;
  const std::vector<std::uint8_t>* known = nullptr;
  const SceneInstance* instance = settings.Instance;
  if (settings.Diagonals)
  {
    AppendGeometryKey(block, key);
    AppendNumbersKey(&settings.DiagonalQuantum, 1, key);
    if (instance) // an instance's diagonals are those of its mapped world coordinates
      instance->AppendKey(key);
    known = settings.Diagonals->Find(key);
  }
  // The points of an instance are the block's mapped ones: x' = A x + b (Map, which keeps
  // points on a symmetry plane exactly), then to view coordinates.
  const double* world = instance ? nullptr : StoredWorldPoints(block, numPoints);
  const bool copyWorld = !world && !known;
  std::vector<double> copy(copyWorld ? std::size_t(3 * numPoints) : 0);
  ThreadedFor(0, numPoints, 16384, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType p = begin; p < end; ++p)
    {
      double x[3];
      block->GetPoint(p, x);
      if (instance)
        instance->Map(x, x);
      settings.Plane->ToView(x, &out.Points[std::size_t(3 * p)]);
      if (copyWorld)
        std::copy(x, x + 3, &copy[std::size_t(3 * p)]);
    }
  });
  if (known)
  {
    out.Diagonals = *known;
    ++counts.ReusedDiagonals;
  }
  else
  {
    out.Diagonals = WorldDiagonals(out, world ? world : copy.data(), settings.DiagonalQuantum);
    if (settings.Diagonals)
      settings.Diagonals->Store(std::move(key), out.Diagonals);
  }
}

// Cells to skip: ghosts from parallel readers and filters, blanked cells.
// Copies of other pieces' cells (DUPLICATECELL), cells blanked by the reader
// (HIDDENCELL: PLOT3D IBLANK holes) and AMR cells covered by finer levels (REFINEDCELL)
// are never integrated. Blanked cells also hold no data for gradients: BlankedCells
// marks them, so that stencils stay on the cells that do.
void ExtractSkipFlags(vtkDataSet* block, bool structured, vtkIdType numCells,
  const std::vector<vtkIdType>& sourceCell, BlockRecords& out, ExtractCounts& counts)
{
  vtkUnsignedCharArray* ghosts = block->GetCellGhostArray();
  if (!ghosts)
    return;
  const unsigned char blank = vtkDataSetAttributes::HIDDENCELL;
  const std::size_t n = structured ? std::size_t(numCells) : sourceCell.size();
  out.Skip.assign(n, 0);
  bool anyBlank = false;
  for (std::size_t c = 0; c < n; ++c)
  {
    const unsigned char g = ghosts->GetValue(structured ? vtkIdType(c) : sourceCell[c]);
    out.Skip[c] = (g & kSkippedCells) ? 1 : 0;
    anyBlank = anyBlank || (g & blank);
  }
  if (anyBlank)
  {
    out.Blanked.assign(n, 0);
    for (std::size_t c = 0; c < n; ++c)
      out.Blanked[c] =
        (ghosts->GetValue(structured ? vtkIdType(c) : sourceCell[c]) & blank) ? 1 : 0;
  }
  for (std::size_t c = 0; c < std::size_t(numCells); ++c)
    if (ghosts->GetValue(vtkIdType(c)) & kSkippedCells)
      ++counts.CellsGhost;
}

void AddStructuredDerivatives(vtkDataSet* block, const ExtractSettings& settings,
  BlockRecords& out, ExtractCounts& counts);

// The refractive-index excess as the block's values, and for point data its field-space
// derivatives (now for a structured block, later for an unstructured one).
bool ExtractValues(vtkDataSet* block, const std::string& blockName, const ExtractSettings& settings,
  bool structured, const std::vector<vtkIdType>& sourceCell, BlockRecords& out,
  ExtractCounts& counts, std::string& error)
{
  const vtkIdType numPoints = block->GetNumberOfPoints();
  const vtkIdType numCells = block->GetNumberOfCells();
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

  const std::size_t size = std::size_t(numPoints) * std::size_t(nq);
  if (settings.Buffers)
  {
    out.Values = settings.Buffers->Take(size);
    std::fill(out.Values.begin(), out.Values.end(), 0.0);
  }
  else
    out.Values.assign(size, 0.0);
  for (vtkIdType p = 0; p < numPoints; ++p)
    out.Values[std::size_t(p) * nq + QuantityDn] = dn[std::size_t(p)];
  if (settings.Derivatives == FieldDerivatives::None && !settings.Quadratic)
    return true;
  // Structured blocks differentiate now (their ghost layers, if any, are in the block);
  // unstructured ones once the cells around their boundary are known (AddFieldDerivatives).
  if (structured)
    AddStructuredDerivatives(block, settings, out, counts);
  else
    out.DerivativesPending = true;
  return true;
}
} // namespace

namespace
{
void AppendObjectKey(vtkObject* o, std::vector<std::uint64_t>& key)
{
  key.push_back(std::uint64_t(reinterpret_cast<std::uintptr_t>(o)));
  key.push_back(o ? std::uint64_t(o->GetMTime()) : 0);
}

}

void AppendNumbersKey(const double* v, int n, std::vector<std::uint64_t>& key)
{
  for (int i = 0; i < n; ++i)
  {
    std::uint64_t bits;
    std::memcpy(&bits, v + i, sizeof(bits));
    key.push_back(bits);
  }
}

void AppendGeometryKey(vtkDataSet* ds, std::vector<std::uint64_t>& key)
{
  key.push_back(std::uint64_t(ds->GetDataObjectType()));
  key.push_back(std::uint64_t(ds->GetNumberOfPoints()));
  key.push_back(std::uint64_t(ds->GetNumberOfCells()));
  int extent[6] = { 0, -1, 0, -1, 0, -1 };
  StructuredExtent(ds, extent);
  for (int e : extent)
    key.push_back(std::uint64_t(std::int64_t(e)));
  if (auto* grid = vtkUnstructuredGrid::SafeDownCast(ds))
  {
    AppendObjectKey(grid->GetCells(), key);
    AppendObjectKey(grid->GetCellTypesArray(), key);
  }
  if (auto* points = vtkPointSet::SafeDownCast(ds))
  {
    AppendObjectKey(points->GetPoints(), key);
    if (points->GetPoints())
      AppendObjectKey(points->GetPoints()->GetData(), key);
  }
  else if (auto* grid = vtkRectilinearGrid::SafeDownCast(ds))
  {
    AppendObjectKey(grid->GetXCoordinates(), key);
    AppendObjectKey(grid->GetYCoordinates(), key);
    AppendObjectKey(grid->GetZCoordinates(), key);
  }
  else if (auto* image = vtkImageData::SafeDownCast(ds))
  {
    AppendNumbersKey(image->GetOrigin(), 3, key);
    AppendNumbersKey(image->GetSpacing(), 3, key);
    AppendNumbersKey(image->GetDirectionMatrix()->GetData(), 9, key);
  }
  else
    AppendObjectKey(ds, key); // (other kinds: the object itself)
}

void AppendArraysKey(vtkDataSet* ds, std::vector<std::uint64_t>& key)
{
  for (vtkFieldData* arrays :
    { static_cast<vtkFieldData*>(ds->GetPointData()), static_cast<vtkFieldData*>(ds->GetCellData()) })
  {
    key.push_back(std::uint64_t(arrays->GetNumberOfArrays()));
    for (int a = 0; a < arrays->GetNumberOfArrays(); ++a)
      AppendObjectKey(arrays->GetAbstractArray(a), key);
  }
}

std::vector<std::uint64_t> LeavesKey(const std::vector<Leaf>& leaves)
{
  std::vector<std::uint64_t> key;
  for (const Leaf& leaf : leaves)
  {
    key.push_back(std::uint64_t(leaf.Order));
    AppendGeometryKey(leaf.Data, key);
    AppendArraysKey(leaf.Data, key);
  }
  return key;
}

bool ExtractBlock(vtkDataSet* block, const std::string& blockName, const ExtractSettings& settings,
  BlockRecords& out, ExtractCounts& counts, std::string& error, const BlockRecords* original)
{
  const vtkIdType numPoints = block->GetNumberOfPoints();
  const vtkIdType numCells = block->GetNumberOfCells();
  out = BlockRecords();
  out.OnPoints = settings.DensityOnPoints;
  out.NumberOfQuantities = settings.NumberOfQuantities();
  if (original)
  {
    // An instance: the original's cells and values seen through the map; its own points,
    // diagonals and (point data with derivatives) values, whose derivatives are those of
    // the mapped field: grad' = A grad, taken along the image axes.
    out.Original = original;
    if (original->Points.empty())
      return true;
    ExtractPoints(block, numPoints, settings, out, counts);
    if (!settings.DensityOnPoints ||
      (settings.Derivatives == FieldDerivatives::None && !settings.Quadratic))
      return true;
    // Its own quantities (the original's, whose derivatives are replaced) before the
    // quadratic interpolant's gradients (the original's may hold its own already).
    const int nq = out.NumberOfQuantities;
    const std::size_t per = std::size_t(
      original->Quadratic ? flowimaging::QuadraticValuesPerPoint(nq) : nq);
    const std::size_t points = original->Values.size() / per;
    out.Values.resize(points * std::size_t(nq));
    for (std::size_t p = 0; p < points; ++p)
      std::copy(original->Values.begin() + std::ptrdiff_t(p * per),
        original->Values.begin() + std::ptrdiff_t(p * per + std::size_t(nq)),
        out.Values.begin() + std::ptrdiff_t(p * std::size_t(nq)));
    if (original->Dims[0] > 0)
      AddStructuredDerivatives(block, settings, out, counts);
    else
      out.DerivativesPending = true;
    return true;
  }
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
    ExtractExplicitCells(block, numCells, out, counts, sourceCell);
    if (out.Kinds.empty())
      return true;
  }
  ExtractPoints(block, numPoints, settings, out, counts);
  ExtractSkipFlags(block, structured, numCells, sourceCell, out, counts);
  return ExtractValues(block, blockName, settings, structured, sourceCell, out, counts, error);
}

void AppendBoundaryLayers(const BlockRecords& records, int layers, std::vector<double>& out)
{
  // An instance: its own points and values on its original's cells.
  const BlockRecords& block = records.Cells();
  if (block.Dims[0] > 0 || !block.OnPoints || block.Kinds.empty())
    return;
  const flowimaging::HugeVector<double>& points = records.Points;
  const flowimaging::HugeVector<double>& values =
    records.Values.empty() ? block.Values : records.Values;
  const std::int64_t numPoints = std::int64_t(points.size() / 3);
  const int nq = block.NumberOfQuantities;
  for (std::int64_t c : flowimaging::BoundaryLayerCells(numPoints, std::int64_t(block.Kinds.size()),
         block.Offsets.data(), block.Connectivity.data(), block.Kinds.data(),
         layers))
  {
    if (!block.Blanked.empty() && block.Blanked[std::size_t(c)])
      continue; // no data for gradients
    const std::int64_t first = block.Offsets[std::size_t(c)];
    const std::int64_t n = block.Offsets[std::size_t(c) + 1] - first;
    out.push_back(double(block.Kinds[std::size_t(c)]));
    out.push_back(double(n));
    for (std::int64_t k = 0; k < n; ++k)
    {
      const double* x = &points[std::size_t(3 * block.Connectivity[std::size_t(first + k)])];
      out.insert(out.end(), x, x + 3);
    }
    for (std::int64_t k = 0; k < n; ++k)
      out.push_back(
        values[std::size_t(block.Connectivity[std::size_t(first + k)]) * nq + QuantityDn]);
  }
}

namespace
{
// Exact coordinates as a hashable key: points shared by two blocks or ranks have bitwise
// identical view coordinates (the same arithmetic on the same world coordinates).
struct PointKey
{
  std::uint64_t Bits[3];
  bool operator==(const PointKey& o) const
  {
    return this->Bits[0] == o.Bits[0] && this->Bits[1] == o.Bits[1] && this->Bits[2] == o.Bits[2];
  }
};
struct PointKeyHash
{
  std::size_t operator()(const PointKey& k) const
  {
    return std::size_t(k.Bits[0] * 0x9E3779B97F4A7C15ull ^ (k.Bits[1] + 0x632BE59BD9B4E019ull) *
        0xC2B2AE3D27D4EB4Full ^ k.Bits[2]);
  }
};
PointKey KeyOf(const double* x)
{
  PointKey key;
  for (int i = 0; i < 3; ++i)
  {
    const double v = x[i] == 0.0 ? 0.0 : x[i]; // -0 and +0 are one point
    std::memcpy(&key.Bits[i], &v, sizeof(double));
  }
  return key;
}
} // namespace

namespace
{
// Cells that hold data for the gradients of an unstructured block: all but the blanked
// ones, appended to offsets (which starts with its leading 0) and connectivity.
void GradientCells(const BlockRecords& records, std::vector<std::int64_t>& offsets,
  std::vector<std::int64_t>& connectivity)
{
  const BlockRecords& out = records.Cells();
  for (std::size_t c = 0; c + 1 < out.Offsets.size(); ++c)
  {
    if (!out.Blanked.empty() && out.Blanked[c])
      continue;
    connectivity.insert(connectivity.end(), out.Connectivity.begin() + out.Offsets[c],
      out.Connectivity.begin() + out.Offsets[c + 1]);
    offsets.push_back(std::int64_t(connectivity.size()));
  }
}

// Structured stencils use only points of cells that are not blanked: 1 for each such point.
std::vector<std::uint8_t> UsablePoints(const BlockRecords& out, std::int64_t numPoints)
{
  std::vector<std::uint8_t> usable(std::size_t(numPoints), 0);
  const std::int64_t nx = out.Dims[0], ny = out.Dims[1], nz = out.Dims[2];
  for (std::int64_t k = 0; k + 1 < nz; ++k)
    for (std::int64_t j = 0; j + 1 < ny; ++j)
      for (std::int64_t i = 0; i + 1 < nx; ++i)
      {
        if (out.Blanked[std::size_t(i + (nx - 1) * (j + (ny - 1) * k))])
          continue;
        for (int corner = 0; corner < 8; ++corner)
          usable[std::size_t((i + (corner & 1)) +
            nx * ((j + ((corner >> 1) & 1)) + ny * (k + ((corner >> 2) & 1))))] = 1;
      }
  return usable;
}

// The key of a structured block's world derivatives: its geometry and arrays, and what
// makes dn of them (density, constants, species) and which derivatives.
std::vector<std::uint64_t> DerivativeKey(vtkDataSet* block, const ExtractSettings& settings)
{
  std::vector<std::uint64_t> key;
  AppendGeometryKey(block, key);
  AppendArraysKey(block, key);
  auto text = [&key](const std::string& t) {
    key.push_back(t.size());
    key.insert(key.end(), t.begin(), t.end());
  };
  text(settings.DensityName);
  AppendNumbersKey(&settings.GladstoneDale, 1, key);
  AppendNumbersKey(&settings.ReferenceDensity, 1, key);
  for (const auto& species : settings.Species)
  {
    text(species.first);
    AppendNumbersKey(&species.second, 1, key);
  }
  key.push_back(std::uint64_t(settings.Derivatives));
  key.push_back(std::uint64_t(settings.Quadratic));
  return key;
}

// The shock sensor of the quadratic interpolant's limiter (Jameson's, on the refractive
// index n - 1 = dn + K0 rho0 = K rho, positive wherever the density is):
//   nu = |v_+ - 2 v + v_-| / (|v_+| + 2 |v| + |v_-|),
// O(h^2 v''/v) where the field is smooth (at most 1.4e-2 for the Gaussian phantom at 24
// points per axis, 1.2e-3 at 80), of the order of the density jump's relative size at a
// shock (0.25 for a ratio of 3). Points whose gradients' stencils see nu above kShockSensor
// are flagged.
constexpr double kShockSensor = 0.02;

// Structured blocks: a point is flagged when a second difference along any index
// direction over its fourth-order stencil's points exceeds the sensor.
std::vector<std::uint8_t> StructuredShockFlags(const BlockRecords& out, const double* values,
  const ExtractSettings& settings, const std::uint8_t* usable)
{
  const int nq = out.NumberOfQuantities;
  const std::int64_t nx = out.Dims[0], ny = out.Dims[1], nz = out.Dims[2];
  const std::int64_t n = nx * ny * nz, step[3] = { 1, nx, nx * ny };
  const double shift = settings.GladstoneDale * settings.ReferenceDensity;
  auto v = [&](std::int64_t p) { return values[std::size_t(p) * std::size_t(nq)] + shift; };
  // Second differences centred at each point, along each direction.
  std::vector<std::uint8_t> rough(std::size_t(n), 0), flags(std::size_t(n), 0);
  const std::int64_t dims[3] = { nx, ny, nz };
  ThreadedFor(0, vtkIdType(n), 16384, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType p = begin; p < end; ++p)
    {
      const std::int64_t idx[3] = { p % nx, (p / nx) % ny, p / (nx * ny) };
      for (int d = 0; d < 3 && !rough[std::size_t(p)]; ++d)
      {
        if (idx[d] == 0 || idx[d] + 1 >= dims[d])
          continue;
        const std::int64_t a = p - step[d], b = p + step[d];
        if (usable && (!usable[a] || !usable[p] || !usable[b]))
          continue;
        const double num = std::fabs(v(b) - 2.0 * v(p) + v(a));
        const double den = std::fabs(v(b)) + 2.0 * std::fabs(v(p)) + std::fabs(v(a));
        rough[std::size_t(p)] = num > kShockSensor * den;
      }
    }
  });
  ThreadedFor(0, vtkIdType(n), 16384, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType p = begin; p < end; ++p)
    {
      // The centres of the second differences over the point's stencil: the five points
      // [w, w + 4] of StructuredGradient's fourth-order window (w = i - 2 inside, shifted
      // to fit at the faces), on blocks of fewer than five points the whole line.
      const std::int64_t idx[3] = { p % nx, (p / nx) % ny, p / (nx * ny) };
      bool any = false;
      for (int d = 0; d < 3 && !any; ++d)
      {
        const std::int64_t w = dims[d] < 5 ? 0 : std::min(std::max(idx[d] - 2, std::int64_t(0)), dims[d] - 5);
        const std::int64_t last = dims[d] < 5 ? dims[d] - 1 : w + 4;
        for (std::int64_t c = w + 1; c < last && !any; ++c)
          any = rough[std::size_t(p + (c - idx[d]) * step[d])] != 0;
      }
      flags[std::size_t(p)] = any;
    }
  });
  return flags;
}

// Flags spread by `points` points along every index direction of a structured block: the
// reach of stencils applied to derivatives (the Hessian: two more, the Laplacian's
// gradient: four more than grad(dn)).
std::vector<std::uint8_t> SpreadFlags(std::vector<std::uint8_t> flags, const int dims3[3], int points)
{
  const std::int64_t dims[3] = { dims3[0], dims3[1], dims3[2] };
  const std::int64_t n = dims[0] * dims[1] * dims[2], step[3] = { 1, dims[0], dims[0] * dims[1] };
  for (int pass = 0; pass < points; ++pass)
    for (int d = 0; d < 3; ++d)
    {
      std::vector<std::uint8_t> next(flags);
      ThreadedFor(0, vtkIdType(n), 16384, [&](vtkIdType begin, vtkIdType end) {
        for (vtkIdType p = begin; p < end; ++p)
        {
          const std::int64_t i = (p / step[d]) % dims[d];
          next[std::size_t(p)] = flags[std::size_t(p)] ||
            (i > 0 && flags[std::size_t(p - step[d])]) ||
            (i + 1 < dims[d] && flags[std::size_t(p + step[d])]);
        }
      });
      flags.swap(next);
    }
  return flags;
}

// How far (points) the shock flags of grad(dn)'s stencils spread for the quantities of
// `settings`: two per further level of differences (ExtractSettings::DerivativeLevels).
int ShockSpread(const ExtractSettings& settings)
{
  return 2 * (settings.DerivativeLevels() - 1);
}

// A structured block's world coordinates (3 per point): its stored points where they are
// doubles, else a copy in `copy`.
const double* WorldPoints(vtkDataSet* block, vtkIdType numPoints, std::vector<double>& copy)
{
  if (const double* world = StoredWorldPoints(block, numPoints))
    return world;
  copy.resize(std::size_t(3 * numPoints));
  ThreadedFor(0, numPoints, 16384, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType p = begin; p < end; ++p)
      block->GetPoint(p, &copy[std::size_t(3 * p)]);
  });
  return copy.data();
}


// The gradient of dn on a structured block, and for the Laplacian the gradient of each of
// its components, in world coordinates (structured differences and the chain rule).
WorldDerivatives StructuredWorldDerivatives(vtkDataSet* block, const ExtractSettings& settings,
  const BlockRecords& records)
{
  const BlockRecords& out = records.Cells(); // an instance: its original's grid
  // (and its own copy of the values, nq per point: the original's may be expanded already)
  const double* values = (records.Values.empty() ? out.Values : records.Values).data();
  const int nq = out.NumberOfQuantities;
  const std::int64_t n = std::int64_t(out.Points.size() / 3);
  std::vector<double> copy;
  const double* world = WorldPoints(block, vtkIdType(n), copy);
  std::vector<std::uint8_t> usable;
  if (!out.Blanked.empty())
    usable = UsablePoints(out, n);
  const std::uint8_t* pointUsable = usable.empty() ? nullptr : usable.data();
  WorldDerivatives d;
  // A point's Jacobian is singular in every pass or in none: the first pass counts them.
  // What is kept: g = grad(dn) for the deflection (its gradient too for the quadratic
  // interpolant) and for the quadratic OPD; the symmetric part S of the second derivatives
  // H_cj = d(g_c)/dx_j for the Laplacian across the rays (and g with it, quadratic).
  const bool laplacian = settings.Derivatives == FieldDerivatives::Laplacian;
  const bool keepG = !laplacian || settings.Quadratic;
  // The quadratic interpolant's data come from fourth-order differences: its midpoints and
  // centroids are only as good as the gradients they are built from.
  const int order = settings.Quadratic ? 4 : 2;
  const bool keepS = laplacian ||
    (settings.Quadratic && settings.Derivatives == FieldDerivatives::Deflection);
  // Next to a jump, second-order differences (as the linear interpolant's data): where
  // grad(dn)'s stencils see one, and two points further for the Hessian's; kept spread
  // for the interpolant's flags and the Laplacian's gradient (ShockSpread).
  std::vector<std::uint8_t> shock, shock2;
  if (settings.Quadratic)
  {
    shock = StructuredShockFlags(out, values, settings, pointUsable);
    d.Shock = shock;
    if (ShockSpread(settings) >= 2)
    {
      shock2 = SpreadFlags(shock, out.Dims, 2);
      d.Shock = SpreadFlags(shock2, out.Dims, ShockSpread(settings) - 2);
    }
  }
  const std::uint8_t* shock0 = shock.empty() ? nullptr : shock.data();
  if (keepG && !keepS)
  {
    d.PerPoint = 3; // grad(dn)
    d.Values.resize(3 * std::size_t(n));
    d.Singular = flowimaging::StructuredGradient(out.Dims, world, values, nq, QuantityDn,
      d.Values.data(), 3, 0, pointUsable, order, shock0);
    return d;
  }
  // S kept as S00, S01, S02, S11, S12, S22 (after g when both are kept).
  std::vector<double> g(3 * std::size_t(n)), h(3 * std::size_t(n));
  d.Singular = flowimaging::StructuredGradient(
    out.Dims, world, values, nq, QuantityDn, g.data(), 3, 0, pointUsable, order, shock0);
  d.PerPoint = keepG ? 9 : 6;
  const std::size_t at = keepG ? 3 : 0, per = std::size_t(d.PerPoint);
  d.Values.assign(per * std::size_t(n), 0.0);
  if (keepG)
    for (std::int64_t p = 0; p < n; ++p)
      for (int c = 0; c < 3; ++c)
        d.Values[per * std::size_t(p) + std::size_t(c)] = g[3 * std::size_t(p) + std::size_t(c)];
  constexpr int kSlot[3][3] = { { 0, 1, 2 }, { 1, 3, 4 }, { 2, 4, 5 } };
  for (int c = 0; c < 3; ++c)
  {
    flowimaging::StructuredGradient(out.Dims, world, g.data(), 3, c, h.data(), 3, 0, pointUsable,
      order, shock2.empty() ? nullptr : shock2.data());
    for (std::int64_t p = 0; p < n; ++p)
      for (int j = 0; j < 3; ++j)
        d.Values[per * std::size_t(p) + at + std::size_t(kSlot[c][j])] +=
          (c == j ? 1.0 : 0.5) * h[3 * std::size_t(p) + std::size_t(j)];
  }
  return d;
}

// The quadratic interpolant's data of a block whose quantities are in place (nq per point):
// each point's quantities followed by their gradients in view coordinates (s, t, z), from
// `gradient(p, q, out)`, which writes quantity q's gradient at point p, and the shock flag
// (flowimaging::QuadraticValuesPerPoint) of `shock` (one per point; empty: none).
template <typename Gradient>
void ExpandForQuadratic(BlockRecords& out, const ExtractSettings& settings,
  const std::vector<std::uint8_t>& shock, Gradient&& gradient)
{
  const int nq = out.NumberOfQuantities, per = flowimaging::QuadraticValuesPerPoint(nq);
  const std::int64_t n = std::int64_t(out.Points.size() / 3);
  const std::size_t size = std::size_t(n) * std::size_t(per);
  flowimaging::HugeVector<double> values =
    settings.Buffers ? settings.Buffers->Take(size) : flowimaging::HugeVector<double>(size);
  ThreadedFor(0, vtkIdType(n), 16384, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType p = begin; p < end; ++p)
    {
      double* dst = values.data() + std::size_t(p) * std::size_t(per);
      const double* src = out.Values.data() + std::size_t(p) * std::size_t(nq);
      std::copy(src, src + nq, dst);
      for (int q = 0; q < nq; ++q)
        gradient(std::int64_t(p), q, dst + nq + 3 * q);
      dst[4 * nq] = !shock.empty() && shock[std::size_t(p)] ? 1.0 : 0.0;
    }
  });
  if (settings.Buffers)
    settings.Buffers->Give(std::move(out.Values));
  out.Values = std::move(values);
  out.Quadratic = true;
}



// A structured block's field-space derivatives along the image axes U (s) and V (t), from
// its world derivatives (kept between updates in settings.WorldGradients):
//   d(dn)/ds = U . g,  d2(dn)/ds2 + d2(dn)/dt2 = sum_cj (U_c U_j + V_c V_j) S_cj,
// S the symmetric part of d(g_c)/dx_j (the weights are symmetric in c and j).
void AddStructuredDerivatives(vtkDataSet* block, const ExtractSettings& settings,
  BlockRecords& out, ExtractCounts& counts)
{
  std::vector<std::uint64_t> key;
  const WorldDerivatives* known = nullptr;
  if (settings.WorldGradients)
  {
    key = DerivativeKey(block, settings);
    known = settings.WorldGradients->Find(key);
  }
  WorldDerivatives computed;
  if (!known)
  {
    computed = StructuredWorldDerivatives(block, settings, out);
    known = &computed;
  }
  else if (!out.Original)
    ++counts.ReusedDerivatives;
  if (!out.Original)
    counts.SingularGradients += known->Singular;
  // An instance's gradient is A g (A the map's linear part): U . (A g) = (A^T U) . g, and
  // its Hessian A H A^T, whose weights sum_cj (U_c U_j + V_c V_j) take A^T U, A^T V.
  double u[3], v[3], dir[3];
  std::copy(settings.Plane->Right(), settings.Plane->Right() + 3, u);
  std::copy(settings.Plane->Up(), settings.Plane->Up() + 3, v);
  std::copy(settings.Plane->Direction(), settings.Plane->Direction() + 3, dir);
  if (settings.Instance)
  {
    settings.Instance->UnmapVector(u, u);
    settings.Instance->UnmapVector(v, v);
    settings.Instance->UnmapVector(dir, dir);
  }
  const BlockRecords& cells = out.Cells(); // an instance: its original's grid and blanking
  const int nq = out.NumberOfQuantities, m = known->PerPoint;
  const std::int64_t n = std::int64_t(out.Points.size() / 3);
  const double* w = known->Values.data();
  double* values = out.Values.data();
  const bool laplacian = settings.Derivatives == FieldDerivatives::Laplacian;
  const bool deflection = settings.Derivatives == FieldDerivatives::Deflection;
  // Where g and S sit among a point's kept values (StructuredWorldDerivatives).
  const int gAt = 0, sAt = m == 9 ? 3 : 0;
  auto dot = [](const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  ThreadedFor(0, vtkIdType(n), 16384, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType p = begin; p < end; ++p)
    {
      const double* g = w + std::size_t(m) * std::size_t(p);
      double* dst = values + std::size_t(nq) * std::size_t(p);
      if (deflection)
      {
        dst[QuantityDnDs] = dot(u, g + gAt);
        dst[QuantityDnDt] = dot(v, g + gAt);
      }
      else if (laplacian)
      {
        // S00, S01, S02, S11, S12, S22: sum_cj (U_c U_j + V_c V_j) S_cj.
        const double* S = g + sAt;
        auto w = [&](int a, int b) { return u[a] * u[b] + v[a] * v[b]; };
        dst[QuantityLaplacianDn] = w(0, 0) * S[0] + w(1, 1) * S[3] + w(2, 2) * S[5] +
          2.0 * (w(0, 1) * S[1] + w(0, 2) * S[2] + w(1, 2) * S[4]);
      }
    }
  });
  if (settings.Quadratic)
  {
    // Gradients in view coordinates: grad(dn) = (U.g, V.g, D.g); of the deflections
    // d(dn)/ds = U.g and d(dn)/dt = V.g, the Hessian's (U.S.A) for A = U, V, D; of the
    // Laplacian across the rays (which depends on the view), the structured gradient of
    // its point values.
    const double* axes[3] = { u, v, dir };
    flowimaging::HugeVector<double> lapGradient;
    if (laplacian)
    {
      std::vector<double> copy;
      const double* world = WorldPoints(block, vtkIdType(n), copy);
      std::vector<std::uint8_t> usable;
      if (!cells.Blanked.empty())
        usable = UsablePoints(cells, n);
      lapGradient = settings.Buffers ? settings.Buffers->Take(3 * std::size_t(n))
                                     : flowimaging::HugeVector<double>(3 * std::size_t(n));
      flowimaging::StructuredGradient(cells.Dims, world, out.Values.data(), nq,
        QuantityLaplacianDn, lapGradient.data(), 3, 0, usable.empty() ? nullptr : usable.data(), 4,
        known->Shock.data());
    }
    const std::vector<std::uint8_t>& shock = known->Shock;
    ExpandForQuadratic(out, settings, shock, [&](std::int64_t p, int q, double* grad) {
      const double* kept = w + std::size_t(m) * std::size_t(p);
      if (q == QuantityDn)
      {
        for (int a = 0; a < 3; ++a)
          grad[a] = dot(axes[a], kept + gAt);
        return;
      }
      if (laplacian)
      {
        for (int a = 0; a < 3; ++a)
          grad[a] = dot(axes[a], &lapGradient[3 * std::size_t(p)]);
        return;
      }
      // Deflection q = 1 (along U) or 2 (along V): S times that axis, on every axis.
      const double* S = kept + sAt;
      const double* e = q == QuantityDnDs ? u : v;
      const double se[3] = { S[0] * e[0] + S[1] * e[1] + S[2] * e[2],
        S[1] * e[0] + S[3] * e[1] + S[4] * e[2], S[2] * e[0] + S[4] * e[1] + S[5] * e[2] };
      for (int a = 0; a < 3; ++a)
        grad[a] = dot(axes[a], se);
    });
    if (settings.Buffers)
      settings.Buffers->Give(std::move(lapGradient));
  }
  if (settings.WorldGradients && known == &computed)
    settings.WorldGradients->Store(std::move(key), std::move(computed));
}

// Joins the halo cells that share points with the block (two layers), merged by exact
// coordinates: new points go to points and dn, the cells to offsets and connectivity.
// Records of halo: kind, n, n x 3 coordinates, n values of dn.
void MergeHalo(const BlockRecords& out, const std::vector<double>& halo, int layers,
  std::vector<double>& points, std::vector<double>& dn, std::vector<std::int64_t>& offsets,
  std::vector<std::int64_t>& connectivity)
{
  const std::int64_t numPoints = std::int64_t(out.Points.size() / 3);
  std::unordered_map<PointKey, std::int64_t, PointKeyHash> ids;
  ids.reserve(std::size_t(numPoints) * 2);
  for (std::int64_t p = 0; p < numPoints; ++p)
    ids.emplace(KeyOf(&out.Points[std::size_t(3 * p)]), p);
  std::vector<std::size_t> starts;
  for (std::size_t at = 0; at + 2 <= halo.size();)
  {
    const std::size_t n = std::size_t(halo[at + 1]);
    starts.push_back(at);
    at += 2 + 4 * n;
  }
  std::vector<char> taken(starts.size(), 0);
  // Two passes: cells touching the block, then cells touching those.
  for (int pass = 0; pass < layers; ++pass)
  {
    std::vector<std::size_t> joined;
    for (std::size_t r = 0; r < starts.size(); ++r)
    {
      if (taken[r])
        continue;
      const std::size_t n = std::size_t(halo[starts[r] + 1]);
      const double* x = halo.data() + starts[r] + 2;
      for (std::size_t k = 0; k < n; ++k)
        if (ids.count(KeyOf(x + 3 * k)))
        {
          joined.push_back(r);
          break;
        }
    }
    for (std::size_t r : joined)
    {
      taken[r] = 1;
      const std::size_t n = std::size_t(halo[starts[r] + 1]);
      const double* x = halo.data() + starts[r] + 2;
      const double* v = x + 3 * n;
      for (std::size_t k = 0; k < n; ++k)
      {
        auto inserted = ids.emplace(KeyOf(x + 3 * k), std::int64_t(points.size() / 3));
        if (inserted.second)
        {
          points.insert(points.end(), x + 3 * k, x + 3 * k + 3);
          dn.push_back(v[k]);
        }
        connectivity.push_back(inserted.first->second);
      }
      offsets.push_back(std::int64_t(connectivity.size()));
    }
  }
}
} // namespace

void AddFieldDerivatives(BlockRecords& out, const ExtractSettings& settings,
  const std::vector<double>* halo, ExtractCounts& counts)
{
  if (!out.DerivativesPending)
    return;
  out.DerivativesPending = false;
  const int nq = out.NumberOfQuantities;
  const std::int64_t numPoints = std::int64_t(out.Points.size() / 3);

  // The point set the gradient operator works on: the block's points and the halo cells
  // of other blocks and ranks (two layers around their boundaries) that share points with
  // it, merged by exact coordinates. Least squares then sees the same neighbours as if all
  // the data were one block on one process.
  std::vector<double> points(out.Points.begin(), out.Points.end());
  std::vector<double> dn(static_cast<std::size_t>(numPoints));
  for (std::int64_t p = 0; p < numPoints; ++p)
    dn[std::size_t(p)] = out.Values[std::size_t(p) * nq + QuantityDn];
  std::vector<std::int64_t> offsets(1, 0), connectivity;
  GradientCells(out, offsets, connectivity);
  if (halo && !halo->empty())
    MergeHalo(out, *halo, settings.GhostLayers(), points, dn, offsets, connectivity);
  const std::int64_t extended = std::int64_t(points.size() / 3);

  // Gradient operator: least squares over the point neighbours.
  std::vector<std::int64_t> nbrOffsets, nbrs;
  flowimaging::BuildPointNeighbors(extended, std::int64_t(offsets.size()) - 1,
    offsets.data(), connectivity.data(), nbrOffsets, nbrs);
  auto gradient = [&](const double* values, int stride, int offset, double* grad) {
    counts.SingularGradients += flowimaging::UnstructuredGradient(extended, points.data(),
      values, stride, offset, nbrOffsets.data(), nbrs.data(), grad, 3, 0);
  };

  // grad(dn) in view coordinates (s, t, z).
  std::vector<double> g(std::size_t(3 * extended));
  gradient(dn.data(), 1, 0, g.data());
  auto copy3 = [](const std::vector<double>& from, std::int64_t p, double* to) {
    std::copy(from.begin() + 3 * p, from.begin() + 3 * p + 3, to);
  };
  // The quadratic interpolant's shock flags: the sensor (kShockSensor) on the deviation of
  // each neighbour from the point's linear extrapolation, |v_n - v - g.(x_n - x)| /
  // (|v_n| + |v|), v = dn + K0 rho0 (O(h^2 v''/v) where smooth), spread over the rings of
  // neighbours that the quantities' gradients reach (one for grad(dn), two for the
  // Hessian, three for the Laplacian's gradient).
  std::vector<std::uint8_t> shock;
  if (settings.Quadratic)
  {
    const double shift = settings.GladstoneDale * settings.ReferenceDensity;
    std::vector<std::uint8_t> ring(std::size_t(extended), 0);
    for (std::int64_t p = 0; p < extended; ++p)
      for (std::int64_t k = nbrOffsets[std::size_t(p)]; k < nbrOffsets[std::size_t(p) + 1]; ++k)
      {
        const std::int64_t q = nbrs[std::size_t(k)];
        const double* x = &points[std::size_t(3 * p)];
        const double* y = &points[std::size_t(3 * q)];
        const double* gp = &g[std::size_t(3 * p)];
        const double vp = dn[std::size_t(p)] + shift, vq = dn[std::size_t(q)] + shift;
        const double linear =
          vp + gp[0] * (y[0] - x[0]) + gp[1] * (y[1] - x[1]) + gp[2] * (y[2] - x[2]);
        if (std::fabs(vq - linear) > kShockSensor * (std::fabs(vq) + std::fabs(vp)))
        {
          ring[std::size_t(p)] = 1;
          break;
        }
      }
    for (int pass = 0; pass < settings.DerivativeLevels(); ++pass)
    {
      std::vector<std::uint8_t> next(ring);
      for (std::int64_t p = 0; p < extended; ++p)
        for (std::int64_t k = nbrOffsets[std::size_t(p)];
             k < nbrOffsets[std::size_t(p) + 1] && !next[std::size_t(p)]; ++k)
          next[std::size_t(p)] = ring[std::size_t(nbrs[std::size_t(k)])];
      ring.swap(next);
    }
    shock.assign(ring.begin(), ring.begin() + numPoints);
  }
  if (settings.Derivatives == FieldDerivatives::None)
  {
    // The quadratic OPD: grad(dn) only.
    ExpandForQuadratic(
      out, settings, shock, [&](std::int64_t p, int, double* grad) { copy3(g, p, grad); });
    return;
  }
  // The gradients of d(dn)/ds and d(dn)/dt (the Laplacian's second derivatives, and the
  // deflections' gradients for the quadratic interpolant).
  std::vector<double> hs, ht;
  if (settings.Derivatives == FieldDerivatives::Laplacian || settings.Quadratic)
  {
    hs.resize(std::size_t(3 * extended));
    ht.resize(std::size_t(3 * extended));
    gradient(g.data(), 3, 0, hs.data());
    gradient(g.data(), 3, 1, ht.data());
  }
  if (settings.Derivatives == FieldDerivatives::Deflection)
  {
    // eqs. (2.2)-(2.3): integrands d(dn)/ds and d(dn)/dt.
    for (std::int64_t p = 0; p < numPoints; ++p)
    {
      out.Values[std::size_t(p) * nq + QuantityDnDs] = g[std::size_t(3 * p)];
      out.Values[std::size_t(p) * nq + QuantityDnDt] = g[std::size_t(3 * p + 1)];
    }
    if (settings.Quadratic)
      ExpandForQuadratic(out, settings, shock, [&](std::int64_t p, int q, double* grad) {
        copy3(q == QuantityDn ? g : q == QuantityDnDs ? hs : ht, p, grad);
      });
    return;
  }
  // eq. (2.1): integrand d2(dn)/ds2 + d2(dn)/dt2, the gradient applied twice (on the
  // extended points too: the quadratic interpolant differentiates it once more).
  std::vector<double> laplacian(static_cast<std::size_t>(extended));
  for (std::int64_t p = 0; p < extended; ++p)
    laplacian[std::size_t(p)] = hs[std::size_t(3 * p)] + ht[std::size_t(3 * p + 1)];
  for (std::int64_t p = 0; p < numPoints; ++p)
    out.Values[std::size_t(p) * nq + QuantityLaplacianDn] = laplacian[std::size_t(p)];
  if (!settings.Quadratic)
    return;
  std::vector<double> gl(std::size_t(3 * extended));
  gradient(laplacian.data(), 1, 0, gl.data());
  ExpandForQuadratic(out, settings, shock, [&](std::int64_t p, int q, double* grad) {
    copy3(q == QuantityDn ? g : gl, p, grad);
  });
}

} // namespace flowimaging_vtk
