#include "vtkFlowImagingGhosts.h"

#include "vtkFlowImagingParallel.h"
#include "vtkFlowImagingScene.h"

#include <vtkCellData.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataSet.h>
#include <vtkGhostCellsGenerator.h>
#include <vtkInformation.h>
#include <vtkMath.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkMultiProcessController.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkStructuredGrid.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cstdint>
#include <utility>

namespace flowimaging_vtk
{
namespace
{
// Structured leaves whose cells are 3-D: image data, rectilinear and curvilinear grids
// with at least two points along every axis (the only structured leaves that give the
// image anything, and the only ones vtkGhostCellsGenerator gets).
bool IsStructured3D(vtkDataSet* ds, int extent[6])
{
  return StructuredExtent(ds, extent) && extent[1] > extent[0] && extent[3] > extent[2] &&
    extent[5] > extent[4];
}

// The cells of a structured piece that are its own, not copies of another piece's
// (vtkGhostType without DUPLICATECELL). Readers and ghost filters wrap their ghost
// layers around the piece, so these cells form a box: OwnedBox gives its point extent.
enum class Owned
{
  All,      // no duplicate cells: the piece as it is
  Box,      // the owned cells fill the sub-extent `box` exactly
  None,     // duplicates only: nothing of the piece's own
  Irregular // the owned cells are not a box: the piece cannot be stripped
};

Owned OwnedBox(vtkDataSet* ds, const int extent[6], int box[6])
{
  std::copy(extent, extent + 6, box);
  vtkUnsignedCharArray* ghosts = ds->GetCellGhostArray();
  const vtkIdType ci = extent[1] - extent[0], cj = extent[3] - extent[2],
                  ck = extent[5] - extent[4];
  if (!ghosts)
    return Owned::All;
  if (ghosts->GetNumberOfValues() != ci * cj * ck)
    return Owned::Irregular;
  vtkIdType lo[3] = { ci, cj, ck }, hi[3] = { -1, -1, -1 }, owned = 0;
  const unsigned char* g = ghosts->GetPointer(0);
  for (vtkIdType k = 0, c = 0; k < ck; ++k)
    for (vtkIdType j = 0; j < cj; ++j)
      for (vtkIdType i = 0; i < ci; ++i, ++c)
        if (!(g[c] & vtkDataSetAttributes::DUPLICATECELL))
        {
          ++owned;
          const vtkIdType ijk[3] = { i, j, k };
          for (int a = 0; a < 3; ++a)
          {
            lo[a] = std::min(lo[a], ijk[a]);
            hi[a] = std::max(hi[a], ijk[a]);
          }
        }
  if (owned == ci * cj * ck)
    return Owned::All;
  if (owned == 0)
    return Owned::None;
  if (owned != (hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1))
    return Owned::Irregular;
  for (int a = 0; a < 3; ++a)
  {
    box[2 * a] = extent[2 * a] + int(lo[a]);
    box[2 * a + 1] = extent[2 * a] + int(hi[a]) + 1; // cell index -> upper point index
  }
  return Owned::Box;
}

// Cells that are pieces' own (not DUPLICATECELL), and the blanked ones among them.
struct OwnedCells
{
  double Owned = 0.0;
  double Blanked = 0.0;

  void Add(vtkDataSet* ds)
  {
    const vtkIdType n = ds ? ds->GetNumberOfCells() : 0;
    vtkUnsignedCharArray* ghosts = ds ? ds->GetCellGhostArray() : nullptr;
    if (!ghosts)
    {
      this->Owned += double(n);
      return;
    }
    for (vtkIdType c = 0; c < n; ++c)
    {
      const unsigned char g = ghosts->GetValue(c);
      if (!(g & vtkDataSetAttributes::DUPLICATECELL))
      {
        this->Owned += 1.0;
        this->Blanked += (g & kBlankedCells) ? 1.0 : 0.0;
      }
    }
  }
  void SumOverRanks(const Parallel& par) { par.AllSum({ &this->Owned, &this->Blanked }); }
  bool operator==(const OwnedCells& o) const
  {
    return this->Owned == o.Owned && this->Blanked == o.Blanked;
  }
};

// vtkGhostCellsGenerator (VTK 9.2) does not always keep HIDDENCELL on the ghost cells it
// copies from other ranks (measured: 38 ghost copies of the 95 hidden cells of the
// blanked overset phantom cut into 3 slabs came as DUPLICATECELL only), and gradients
// would then use blanked values next to piece boundaries. The flags travel instead as a
// plain cell array, which it copies like any other; RestoreBlanking puts them back into a
// new ghost array of the generator's output and removes the carrier.
constexpr const char* kBlankingArray = "vtkFlowImagingBlanking";

void AddBlankingArray(vtkDataSet* piece)
{
  const vtkIdType n = piece->GetNumberOfCells();
  vtkUnsignedCharArray* ghosts = piece->GetCellGhostArray();
  vtkNew<vtkUnsignedCharArray> blanking;
  blanking->SetName(kBlankingArray);
  blanking->SetNumberOfValues(n);
  for (vtkIdType c = 0; c < n; ++c)
    blanking->SetValue(
      c, ghosts ? static_cast<unsigned char>(ghosts->GetValue(c) & kBlankedCells) : 0);
  piece->GetCellData()->AddArray(blanking);
}

void RestoreBlanking(vtkDataSet* ds)
{
  auto* blanking =
    vtkUnsignedCharArray::SafeDownCast(ds->GetCellData()->GetArray(kBlankingArray));
  if (!blanking)
    return;
  const vtkIdType n = ds->GetNumberOfCells();
  vtkUnsignedCharArray* old = ds->GetCellGhostArray();
  // A new array: the output may share its ghost array with the generator's input.
  vtkNew<vtkUnsignedCharArray> ghosts;
  ghosts->SetName(vtkDataSetAttributes::GhostArrayName());
  ghosts->SetNumberOfValues(n);
  for (vtkIdType c = 0; c < n; ++c)
    ghosts->SetValue(
      c, static_cast<unsigned char>((old ? old->GetValue(c) : 0) | blanking->GetValue(c)));
  ds->GetCellData()->RemoveArray(kBlankingArray);
  ds->GetCellData()->AddArray(ghosts); // replaces this data set's vtkGhostType
}
} // namespace

// The leaves sorted for the generator: structured pieces stripped of their own ghost
// cells (with the leaves they came from), and the others, which keep what they have.
struct Ghosts::Split
{
  std::vector<Leaf> Structured;
  std::vector<vtkSmartPointer<vtkDataSet>> Stripped;
  std::vector<Leaf> Others;
  OwnedCells Before;           // owned cells of the stripped pieces, over all ranks
  double IrregularPieces = 0.0; // pieces left out with their own ghost cells
};

Ghosts::Ghosts(const Parallel& par, vtkMultiProcessController* controller, vtkObject* reporter)
  : Par(par)
  , Controller(controller)
  , Reporter(reporter)
{
}

void Ghosts::CountPieces(const std::vector<Leaf>& leaves)
{
  this->Pieces = this->StructuredPieces = 0.0;
  for (const Leaf& leaf : leaves)
    if (leaf.Data->GetNumberOfCells() > 0)
    {
      int extent[6];
      this->Pieces += 1.0;
      this->StructuredPieces += IsStructured3D(leaf.Data, extent) ? 1.0 : 0.0;
    }
  this->Par.AllSum({ &this->Pieces, &this->StructuredPieces });
}

void Ghosts::StripOwnGhosts(const std::vector<Leaf>& leaves, Split& split) const
{
  for (const Leaf& leaf : leaves)
  {
    int extent[6], box[6];
    const Owned owned = leaf.Data->GetNumberOfCells() > 0 && IsStructured3D(leaf.Data, extent)
      ? OwnedBox(leaf.Data, extent, box)
      : Owned::None;
    // Lower-dimensional and empty leaves add nothing to the image; pieces of duplicates
    // only neither. An irregular piece keeps its ghost cells (skipped when integrating):
    // counted once still, with one-sided gradients where it has no ghosts.
    if (owned == Owned::None || owned == Owned::Irregular)
    {
      split.IrregularPieces += owned == Owned::Irregular ? 1.0 : 0.0;
      split.Others.push_back(leaf);
      continue;
    }
    // A copy: cropping and the blanking array change it, never the input.
    vtkSmartPointer<vtkDataSet> piece;
    piece.TakeReference(leaf.Data->NewInstance());
    piece->ShallowCopy(leaf.Data);
    if (owned == Owned::Box)
      piece->Crop(box);
    split.Before.Add(piece);
    split.Structured.push_back(leaf);
    split.Stripped.push_back(piece);
  }
  split.Before.SumOverRanks(this->Par);
  this->Par.AllSum({ &split.IrregularPieces });
  if (split.IrregularPieces > 0 && this->Par.Rank() == 0)
    vtkWarningWithObjectMacro(this->Reporter,
      << split.IrregularPieces
      << " structured pieces have ghost cells that do not wrap a box of their own cells: "
         "they keep them, and get no ghost layers from their neighbours (one-sided "
         "gradients there)");
}

vtkSmartPointer<vtkDataObject> Ghosts::Generate(const Split& split, int layers) const
{
  // Every piece carries the blanking array when any has blanked cells, so that all have
  // the same arrays.
  vtkNew<vtkMultiBlockDataSet> structuredLeaves;
  for (std::size_t b = 0; b < split.Stripped.size(); ++b)
  {
    if (split.Before.Blanked > 0)
      AddBlankingArray(split.Stripped[b]);
    structuredLeaves->SetBlock(static_cast<unsigned int>(b), split.Stripped[b]);
    structuredLeaves->GetMetaData(static_cast<unsigned int>(b))
      ->Set(vtkCompositeDataSet::NAME(), split.Structured[b].Name.c_str());
  }
  vtkNew<vtkGhostCellsGenerator> generator;
  generator->SetController(this->Controller);
  generator->SetInputData(structuredLeaves);
  generator->BuildIfRequiredOff();
  generator->SetNumberOfGhostLayers(layers);
  generator->Update();
  return generator->GetOutputDataObject(0);
}

void GhostCache::Clear()
{
  this->Input.clear();
  this->Leaves.clear();
  this->Replaced.clear();
  this->Generated = nullptr;
}

void Ghosts::AddStructuredLayers(std::vector<Leaf>& leaves, GhostCache* cache, int layers)
{
  // The cached leaves serve when they do on every rank (the generator is a collective).
  std::vector<std::uint64_t> key = LeavesKey(leaves);
  key.push_back(std::uint64_t(layers));
  const bool cached = cache && cache->Generated && cache->Input == key;
  if (this->Par.AllOk(cached))
  {
    // The ghosted leaves, then this update's leaves that got no layers (the objects of
    // the last update may be gone), in the order AddStructuredLayers gives them.
    std::vector<Leaf> result = cache->Leaves;
    for (std::size_t i = 0; i < leaves.size(); ++i)
      if (!cache->Replaced[i])
        result.push_back(leaves[i]);
    leaves = std::move(result);
    this->Generated = cache->Generated;
    this->ReusedLayers = true;
    return;
  }
  if (cache)
    cache->Clear();
  const std::vector<Leaf> input = leaves;
  Split split;
  this->StripOwnGhosts(leaves, split);
  vtkSmartPointer<vtkDataObject> generated = this->Generate(split, layers);
  // Block b of the output is block b of the input, with ghost layers: it keeps the input
  // block's name and order. (A missing block counts no cells: the check below then keeps
  // the input's pieces.)
  auto* ghostedBlocks = vtkMultiBlockDataSet::SafeDownCast(generated);
  std::vector<Leaf> withGhosts;
  OwnedCells after;
  for (std::size_t b = 0; b < split.Structured.size(); ++b)
  {
    const unsigned int block = static_cast<unsigned int>(b);
    auto* ds = ghostedBlocks && block < ghostedBlocks->GetNumberOfBlocks()
      ? vtkDataSet::SafeDownCast(ghostedBlocks->GetBlock(block))
      : nullptr;
    if (ds)
      RestoreBlanking(ds);
    after.Add(ds);
    const Leaf& leaf = split.Structured[b];
    withGhosts.push_back({ ds ? ds : leaf.Data, leaf.Name, leaf.Order });
  }
  // Every cell of the input must come out exactly once as an owned cell, with its
  // blanking: over all ranks, the owned and blanked counts are unchanged. Should the
  // generator ever fail that, every rank keeps the input's pieces as they came (cells
  // counted once, gradients one-sided at interfaces), and says so.
  after.SumOverRanks(this->Par);
  if (after == split.Before)
  {
    this->Generated = generated;
    leaves = std::move(withGhosts);
    leaves.insert(leaves.end(), split.Others.begin(), split.Others.end());
    // (Kept only without warnings, so that every update that builds these leaves warns
    // alike; the irregular-piece count is over all ranks, so all keep or none.)
    if (cache && split.IrregularPieces == 0)
    {
      cache->Input = key;
      cache->Leaves.assign(leaves.begin(), leaves.begin() + split.Structured.size());
      cache->Replaced.clear();
      for (const Leaf& leaf : input)
        cache->Replaced.push_back(std::any_of(split.Structured.begin(), split.Structured.end(),
          [&leaf](const Leaf& s) { return s.Data == leaf.Data; }));
      cache->Generated = generated;
    }
  }
  else if (this->Par.Rank() == 0)
    vtkWarningWithObjectMacro(this->Reporter,
      "ghost layers for field-space derivatives: vtkGhostCellsGenerator returned "
        << after.Owned << " own cells (" << after.Blanked << " blanked) for "
        << split.Before.Owned << " (" << split.Before.Blanked
        << "); using the pieces as they came, with one-sided gradients at block interfaces");
}

namespace
{
// Point id of (i, j, k) in a structured data set of point dimensions `dims`.
vtkIdType PointId(const int dims[3], const int ijk[3])
{
  return ijk[0] + vtkIdType(dims[0]) * (ijk[1] + vtkIdType(dims[1]) * ijk[2]);
}

// Whether every point of the face (axis a, side 0: low, 1: high) of a structured data
// set of point dimensions `dims` lies within `tolerance` of the plane (origin, normal).
bool FaceOnPlane(vtkDataSet* ds, const int dims[3], int a, int side, const double* plane,
  double tolerance)
{
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  for (int q = 0; q < dims[c]; ++q)
    for (int r = 0; r < dims[b]; ++r)
    {
      int ijk[3];
      ijk[a] = side ? dims[a] - 1 : 0;
      ijk[b] = r;
      ijk[c] = q;
      double x[3];
      ds->GetPoint(PointId(dims, ijk), x);
      const double h = (x[0] - plane[0]) * plane[3] + (x[1] - plane[1]) * plane[4] +
        (x[2] - plane[2]) * plane[5];
      if (!(std::abs(h) <= tolerance))
        return false;
    }
  return true;
}

// Whether `turn` takes every point of the low face along axis a onto the point of the
// high face with the same other indices, to within `tolerance`: the block is a periodic
// sector whose copy turned by `turn` continues it through its high face.
bool FacesPeriodic(vtkDataSet* ds, const int dims[3], int a, const SceneInstance& turn,
  double tolerance)
{
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  for (int q = 0; q < dims[c]; ++q)
    for (int r = 0; r < dims[b]; ++r)
    {
      int lo[3], hi[3];
      lo[a] = 0;
      hi[a] = dims[a] - 1;
      lo[b] = hi[b] = r;
      lo[c] = hi[c] = q;
      double x[3], y[3], z[3];
      ds->GetPoint(PointId(dims, lo), x);
      ds->GetPoint(PointId(dims, hi), z);
      turn.Map(x, y);
      if (!(vtkMath::Distance2BetweenPoints(y, z) <= tolerance * tolerance))
        return false;
    }
  return true;
}

// What lies beyond one face of a block: nothing, its mirror image across a plane, or
// (periodic) the cells next to the opposite face, turned onto this one.
struct Beyond
{
  enum Kind
  {
    None,
    Mirror,
    Periodic
  } What = None;
  int Layers = 0;
  SceneInstance Map; // the mirror, or the turn taking the opposite face onto this one
};

// The data set extended along axis a by the layers beyond its low and high faces. Old
// index o along a (o < 0 below the low face, o > n - 1 above the high one) takes the data
// of index Source(o): mirrored, a point 2 f - o about the face f (0 or n - 1), a cell
// 2 f - 1 - o in cell indices; periodic, the point o + (n - 1) (low) or o - (n - 1)
// (high) and the cell likewise, its points through the face's map.
vtkSmartPointer<vtkStructuredGrid> Extend(
  vtkDataSet* ds, const int dims[3], int a, const Beyond& low, const Beyond& high)
{
  int out[3] = { dims[0], dims[1], dims[2] };
  out[a] += low.Layers + high.Layers;
  const int n = dims[a];
  // Source index along a of old point (cell) index o, and the map its points go through.
  auto source = [&](int o, bool cell, const SceneInstance*& map) {
    const int last = cell ? n - 2 : n - 1;
    map = nullptr;
    if (o < 0)
    {
      map = &low.Map;
      return low.What == Beyond::Mirror ? (cell ? -o - 1 : -o) : o + (n - 1);
    }
    if (o > last)
    {
      map = &high.Map;
      return high.What == Beyond::Mirror ? (cell ? 2 * (n - 1) - 1 - o : 2 * (n - 1) - o)
                                         : o - (n - 1);
    }
    return o;
  };
  auto grid = vtkSmartPointer<vtkStructuredGrid>::New();
  grid->SetDimensions(out);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  const vtkIdType np = vtkIdType(out[0]) * out[1] * out[2];
  points->SetNumberOfPoints(np);
  vtkPointData* pdIn = ds->GetPointData();
  vtkPointData* pdOut = grid->GetPointData();
  pdOut->CopyAllocate(pdIn, np);
  for (int k = 0; k < out[2]; ++k)
    for (int j = 0; j < out[1]; ++j)
      for (int i = 0; i < out[0]; ++i)
      {
        int ijk[3] = { i, j, k };
        const SceneInstance* map;
        ijk[a] = source(ijk[a] - low.Layers, false, map);
        const vtkIdType from = PointId(dims, ijk);
        const int to3[3] = { i, j, k };
        const vtkIdType to = PointId(out, to3);
        double x[3];
        ds->GetPoint(from, x);
        if (map)
          map->Map(x, x);
        points->SetPoint(to, x);
        pdOut->CopyData(pdIn, from, to);
      }
  grid->SetPoints(points);
  const int cin[3] = { dims[0] - 1, dims[1] - 1, dims[2] - 1 };
  const int cout[3] = { out[0] - 1, out[1] - 1, out[2] - 1 };
  const vtkIdType nc = vtkIdType(cout[0]) * cout[1] * cout[2];
  vtkCellData* cdIn = ds->GetCellData();
  vtkCellData* cdOut = grid->GetCellData();
  cdOut->CopyAllocate(cdIn, nc);
  std::vector<unsigned char> added(std::size_t(nc), 0);
  for (int k = 0; k < cout[2]; ++k)
    for (int j = 0; j < cout[1]; ++j)
      for (int i = 0; i < cout[0]; ++i)
      {
        int ijk[3] = { i, j, k };
        const SceneInstance* map;
        ijk[a] = source(ijk[a] - low.Layers, true, map);
        const vtkIdType from = PointId(cin, ijk);
        const int to3[3] = { i, j, k };
        const vtkIdType to = PointId(cout, to3);
        cdOut->CopyData(cdIn, from, to);
        added[std::size_t(to)] = map ? 1 : 0;
      }
  // The layers are ghost copies: never integrated (kSkippedCells).
  vtkUnsignedCharArray* ghosts = grid->GetCellGhostArray();
  if (!ghosts)
    ghosts = grid->AllocateCellGhostArray();
  for (vtkIdType c = 0; c < nc; ++c)
    if (added[std::size_t(c)])
      ghosts->SetValue(c, ghosts->GetValue(c) | vtkDataSetAttributes::DUPLICATECELL);
  return grid;
}
} // namespace

std::vector<vtkSmartPointer<vtkDataSet>> AddSymmetryLayers(std::vector<Leaf>& leaves,
  const std::vector<double>& planes, const SceneInstance* turn, double tolerance, int wanted)
{
  std::vector<vtkSmartPointer<vtkDataSet>> storage;
  for (Leaf& leaf : leaves)
  {
    int extent[6];
    if (!IsStructured3D(leaf.Data, extent))
      continue;
    vtkSmartPointer<vtkDataSet> current = leaf.Data;
    // Axis by axis: a periodic pair of faces, else each face on a plane (two
    // perpendicular planes: the corner gets the image mirrored across both).
    for (int a = 0; a < 3; ++a)
    {
      int e[6], dims[3];
      StructuredExtent(current, e);
      for (int k = 0; k < 3; ++k)
        dims[k] = e[2 * k + 1] - e[2 * k] + 1;
      const int layers = std::min(wanted, dims[a] - 1);
      Beyond side[2];
      if (turn && FacesPeriodic(current, dims, a, *turn, tolerance))
      {
        // Beyond the high face: the copy turned by +2 pi / N, whose low face it is;
        // beyond the low face: the copy turned by -2 pi / N.
        side[1].What = side[0].What = Beyond::Periodic;
        side[1].Layers = side[0].Layers = layers;
        side[1].Map = *turn;
        side[0].Map = turn->Inverse();
      }
      else
        for (int f = 0; f < 2; ++f)
          for (std::size_t p = 0; p + 6 <= planes.size(); p += 6)
            if (FaceOnPlane(current, dims, a, f, &planes[p], tolerance))
            {
              side[f].What = Beyond::Mirror;
              side[f].Layers = layers;
              side[f].Map.AddMirror(&planes[p], &planes[p + 3], tolerance);
              break;
            }
      if (side[0].What != Beyond::None || side[1].What != Beyond::None)
        current = Extend(current, dims, a, side[0], side[1]);
    }
    if (current.GetPointer() != leaf.Data)
    {
      leaf.Data = current;
      storage.push_back(current);
    }
  }
  return storage;
}

std::vector<vtkSmartPointer<vtkDataSet>> SymmetryLayerCache::Add(std::vector<Leaf>& leaves,
  const std::vector<double>& planes, const SceneInstance* turn, double tolerance, int layers)
{
  std::vector<std::uint64_t> key = LeavesKey(leaves);
  key.push_back(std::uint64_t(layers));
  AppendNumbersKey(planes.data(), int(planes.size()), key);
  AppendNumbersKey(&tolerance, 1, key);
  key.push_back(turn ? 1 : 0);
  if (turn)
    turn->AppendKey(key);
  this->ReusedLeaves = key == this->Input && this->Extended.size() == leaves.size();
  if (!this->ReusedLeaves)
  {
    // Per leaf, its extension or null (a leaf without a face on a plane stays the input's
    // own data set, which may be a new object on every update).
    const std::vector<Leaf> before = leaves;
    this->Storage = AddSymmetryLayers(leaves, planes, turn, tolerance, layers);
    this->Extended.assign(leaves.size(), nullptr);
    for (std::size_t i = 0; i < leaves.size(); ++i)
      if (leaves[i].Data != before[i].Data)
        this->Extended[i] = leaves[i].Data;
    this->Input = std::move(key);
  }
  for (std::size_t i = 0; i < leaves.size(); ++i)
    if (this->Extended[i])
      leaves[i].Data = this->Extended[i];
  return this->Storage;
}

void SymmetryLayerCache::Clear()
{
  this->Input.clear();
  this->Extended.clear();
  this->Storage.clear();
}

} // namespace flowimaging_vtk
