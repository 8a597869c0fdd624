// vtkFlowImagingExtract: turning VTK data sets into the core's records (flowimaging::Mesh).
// VTK-side helper of vtkFlowImagingFilter; not wrapped, not part of the public API.
//
// For every leaf data set: points to view coordinates, the refractive-index excess
//   dn = K rho - K0 rho0,   K = sum_i K_i a_i (species) or K0
// (Documentation/physics.md section 2)
// at points or cells, optional field-space derivatives of dn (point data only), cell
// connectivity in core kinds (other 3-D cells through their VTK triangulation into tets),
// and the cells to skip (vtkGhostType DUPLICATECELL, HIDDENCELL or REFINEDCELL).
#ifndef vtkFlowImagingExtract_h
#define vtkFlowImagingExtract_h

#include "HugePages.h"
#include "ImagePlane.h"
#include "RayIntegration.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <vtkType.h> // for vtkIdType

class vtkDataObject;
class vtkDataSet;
class vtkDataSetAttributes;

namespace flowimaging_vtk
{
class SceneInstance;

/// Which derivatives of dn to integrate in the field, after dn itself.
enum class FieldDerivatives
{
  None,        // quantities: dn
  Deflection,  // quantities: dn, d(dn)/ds, d(dn)/dt
  Laplacian    // quantities: dn, d2(dn)/ds2 + d2(dn)/dt2
};

/// Where each quantity sits among the NumberOfQuantities values of a point or cell, and
/// among the integrated sums of a ray.
enum QuantityIndex : int
{
  QuantityDn = 0,         // dn = n - n0, every mode
  QuantityDnDs = 1,       // d(dn)/ds (Deflection)
  QuantityDnDt = 2,       // d(dn)/dt (Deflection)
  QuantityLaplacianDn = 1 // d2(dn)/ds2 + d2(dn)/dt2 (Laplacian)
};

/// What a data set's geometry is made of, as a key for the caches the filter keeps between
/// updates: its kind, sizes and extent, its points or coordinates (by object and
/// modification time) or an image's origin, spacing and orientation, and an unstructured
/// grid's cells (by object and modification time), appended to `key`. The data set itself
/// may be a new object on every update (ParaView passes its sources' outputs on as shallow
/// copies); the arrays it holds are not, unless the data changed.
void AppendGeometryKey(vtkDataSet* ds, std::vector<std::uint64_t>& key);

/// The bits of n doubles appended to `key` (settings that a kept result depends on).
void AppendNumbersKey(const double* v, int n, std::vector<std::uint64_t>& key);

/// Every point and cell array of a data set (by object and modification time), appended to
/// `key` (with AppendGeometryKey: all that a data set is made of).
void AppendArraysKey(vtkDataSet* ds, std::vector<std::uint64_t>& key);

/// Per-block results that do not depend on the view, which the filter keeps from one
/// update to the next under a key of what they are made of (AppendGeometryKey and more):
/// a new view of the same data reuses them.
template <typename T>
class BlockCache
{
public:
  /// Forget every block's result.
  void Clear() { this->Entries.clear(); }
  /// Forget the blocks the last update did not use, and start the next update.
  void Prune()
  {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < this->Entries.size(); ++i)
      if (this->Entries[i].Used)
      {
        this->Entries[i].Used = false;
        if (kept != i)
          this->Entries[kept] = std::move(this->Entries[i]);
        ++kept;
      }
    this->Entries.resize(kept);
  }
  /// The result stored for `key` (marked used), or null.
  const T* Find(const std::vector<std::uint64_t>& key)
  {
    for (Entry& e : this->Entries)
      if (e.Key == key)
      {
        e.Used = true;
        return &e.Value;
      }
    return nullptr;
  }
  void Store(std::vector<std::uint64_t> key, T value)
  {
    this->Entries.push_back({ std::move(key), std::move(value), true });
  }

private:
  struct Entry
  {
    std::vector<std::uint64_t> Key;
    T Value;
    bool Used;
  };
  std::vector<Entry> Entries;
};

/// The quad diagonals of a block's cells (flowimaging::ChooseDiagonals from world
/// coordinates): they depend on its world geometry and cells alone.
using DiagonalCache = BlockCache<std::vector<std::uint8_t>>;

/// Field-space derivatives of dn on a structured block in world coordinates, per point:
/// the gradient g (3 values), or for the Laplacian the symmetric part of d(g_c)/dx_j (6
/// values: xx, xy, xz, yy, yz, zz), or for the quadratic interpolant with derivatives both
/// (9 values: g, then the 6); and the points whose gradient could not be
/// reconstructed. They depend on the block's geometry,
/// arrays and density settings, not on the view; the view's axes are applied per update.
struct WorldDerivatives
{
  std::vector<double> Values;
  int PerPoint = 3;
  std::int64_t Singular = 0;
  // Quadratic interpolant: per point, whether the shock sensor found a jump within the
  // reach of its quantities' gradients' stencils (second-order differences there, and
  // the interpolant's shock flag; see vtkFlowImagingExtract.cxx).
  std::vector<std::uint8_t> Shock;
};
using DerivativeCache = BlockCache<WorldDerivatives>;

/// Arrays of point values of an earlier update, for the next one to fill again: a new view
/// of the same data writes into memory it already holds (no fresh pages to fault in, no
/// zeroing of arrays that are written whole).
class ValueBuffers
{
public:
  /// A buffer of `size` values (contents unspecified): the smallest kept one that holds
  /// them, else a new one.
  flowimaging::HugeVector<double> Take(std::size_t size);
  /// Keep `buffer` for a later Take.
  void Give(flowimaging::HugeVector<double>&& buffer);
  /// At the end of an update: release the buffers of earlier updates that this one did
  /// not take; those given during it serve the next.
  void Retire()
  {
    this->Kept = std::move(this->Given);
    this->Given.clear();
  }
  void Clear()
  {
    this->Kept.clear();
    this->Given.clear();
  }

private:
  std::vector<flowimaging::HugeVector<double>> Kept, Given;
};

struct ExtractSettings
{
  const flowimaging::ImagePlane* Plane = nullptr;
  std::string DensityName;
  bool DensityOnPoints = true;
  double GladstoneDale = 2.26e-4; // K0, m^3/kg (and K when no species)
  double ReferenceDensity = 0.0;  // rho0
  std::vector<std::pair<std::string, double>> Species; // (mass-fraction array, K_i)
  FieldDerivatives Derivatives = FieldDerivatives::None;
  // The quadratic interpolant (point data): every quantity's gradient in view coordinates
  // follows the quantities of each point (flowimaging::Mesh::Quadratic).
  bool Quadratic = false;
  // Quad diagonals are chosen from world coordinates quantised to this length
  // (flowimaging::ChooseDiagonals), so that the imaged interpolant is the same for every
  // view: the input's size over 2^24, rounded down to a power of two.
  double DiagonalQuantum = 0.0;
  // Where the diagonals and the structured blocks' world derivatives of earlier updates
  // are kept (may be null).
  DiagonalCache* Diagonals = nullptr;
  DerivativeCache* WorldGradients = nullptr;
  // Where the point-value arrays come from (may be null: new ones).
  ValueBuffers* Buffers = nullptr;
  // The scene instance the block is seen through (vtkFlowImagingScene.h; null: the data
  // as they are): points, quad diagonals and derivatives are those of the mapped block.
  const SceneInstance* Instance = nullptr;

  /// How many times the quadratic interpolant's data differentiate n: its gradients are
  /// those of every quantity, so grad(dn) (1), the Hessian for the deflections (2), the
  /// Laplacian's gradient (3).
  int DerivativeLevels() const
  {
    return this->Derivatives == FieldDerivatives::None ? 1
      : this->Derivatives == FieldDerivatives::Deflection ? 2
                                                           : 3;
  }

  /// Layers of ghost cells the derivatives need across interfaces: 2 (the gradient
  /// applied twice, second order); for the quadratic interpolant two per level of its
  /// fourth-order (five-point) stencils: 2, 4 or 6.
  int GhostLayers() const { return this->Quadratic ? 2 * this->DerivativeLevels() : 2; }

  int NumberOfQuantities() const
  {
    return 1 +
      (this->Derivatives == FieldDerivatives::Deflection ? QuantityDnDt
          : this->Derivatives == FieldDerivatives::Laplacian ? QuantityLaplacianDn
                                                            : QuantityDn);
  }
};

/// One leaf of the input: a data set with its name and its place in the input.
struct Leaf
{
  vtkDataSet* Data;
  std::string Name;
  std::int64_t Order; // flat index in the composite input: the block's identity and priority
};

/// All that a list of leaves is made of, leaf by leaf: its place (Leaf::Order), geometry
/// and arrays (AppendGeometryKey, AppendArraysKey). Equal keys: the same data.
std::vector<std::uint64_t> LeavesKey(const std::vector<Leaf>& leaves);

/// The data-set leaves of a data set or composite data set (null nodes left out), in
/// flat-index order; unnamed blocks are called "block <flat index>", a lone data set
/// "input".
std::vector<Leaf> CollectLeaves(vtkDataObject* input);

/// dn = K rho - K0 rho0 (physics.md section 2; species: K = sum_i K_i a_i) for the n tuples
/// of `attributes` (the point or cell data of block `blockName`, as
/// settings.DensityOnPoints says); false, with a message naming the block, when the
/// density or a mass fraction is missing, not a numeric scalar, or not finite.
bool RefractiveExcess(vtkDataSetAttributes* attributes, vtkIdType n, const std::string& blockName,
  const ExtractSettings& settings, std::vector<double>& dn, std::string& error);

/// The point extent of a structured data set (image data, rectilinear or curvilinear
/// grid); false for any other kind.
bool StructuredExtent(vtkDataSet* ds, int extent[6]);

/// Counts over the extracted blocks.
struct ExtractCounts
{
  std::int64_t Cells3D = 0;          // 3-D cells found
  std::int64_t CellsLowerDimension = 0; // 0-, 1-, 2-D cells (no volume, ignored)
  std::int64_t CellsGhost = 0;       // cells of kSkippedCells (vtkFlowImagingGhosts.h)
  std::int64_t GenericCells = 0;     // 3-D cells integrated through their triangulation
  std::int64_t SingularGradients = 0; // points whose gradient could not be reconstructed
  std::int64_t ReusedDiagonals = 0;   // blocks whose quad diagonals came from the cache
  std::int64_t ReusedDerivatives = 0; // structured blocks whose world derivatives did
};

/// The core records of one block (owning storage; AsMesh() points into it).
struct BlockRecords
{
  flowimaging::HugeVector<double> Points; // view coordinates
  flowimaging::HugeVector<double> Values; // NumberOfQuantities per point or cell
  std::vector<std::int64_t> Offsets;
  std::vector<std::int64_t> Connectivity;
  std::vector<std::uint8_t> Kinds;
  std::vector<std::uint8_t> Skip;    // per cell: never integrated
  std::vector<std::uint8_t> Blanked; // per cell: blanked (no data for gradients); may be empty
  std::vector<std::int64_t> CellBlocks; // per cell: block key (cells from records); may be empty
  std::vector<std::uint8_t> Diagonals;  // per cell: quad diagonals from world coordinates
  int Dims[3] = { 0, 0, 0 };
  bool OnPoints = true;
  int NumberOfQuantities = 1;
  bool Quadratic = false; // Values hold each quantity's gradient after the quantities
  bool DerivativesPending = false; // field-space derivatives still to compute
  // An instance of another block (ExtractSettings::Instance): its cells, skip flags and
  // dimensions are those of `Original`, and so are its values when Values is empty (no
  // derivatives); Points, Diagonals and derivatives along the image axes are its own.
  const BlockRecords* Original = nullptr;

  /// The records that hold the cells: Original, or this block.
  const BlockRecords& Cells() const { return this->Original ? *this->Original : *this; }
  flowimaging::Mesh AsMesh() const;
};

/// The cells within `layers` (ExtractSettings::GhostLayers) of an unstructured
/// block's boundary, as records (kind, n, n x 3 coordinates, n values of dn) appended to
/// `out`: what other blocks and ranks need to differentiate across the boundary.
/// Structured blocks add nothing (their ghost layers come from vtkGhostCellsGenerator).
void AppendBoundaryLayers(const BlockRecords& block, int layers, std::vector<double>& out);

/// Field-space derivatives of dn for a block that ExtractBlock left pending (an
/// unstructured one; structured blocks differentiate in ExtractBlock): least squares over
/// the block's cells plus the `halo` records (AppendBoundaryLayers of every block and
/// rank) that share points with it, in view coordinates.
void AddFieldDerivatives(BlockRecords& block, const ExtractSettings& settings,
  const std::vector<double>* halo, ExtractCounts& counts);

/// The block of cells held by a sequence of cell records (flowimaging::DecodeCellRecords:
/// every cell with its own points and its block key in CellBlocks).
void RecordsToBlock(const std::vector<double>& records, bool onPoints, int nq, bool quadratic,
  BlockRecords& out);

/// Extract one leaf: view coordinates, dn, and its field-space derivatives for a
/// structured block (unstructured blocks are left DerivativesPending for
/// AddFieldDerivatives, which needs the cells around their boundary). With `original`
/// (the same leaf extracted as it is, settings.Instance set): the leaf's instance, which
/// shares the original's cells and values and holds only what the map changes (points,
/// quad diagonals from the mapped world coordinates, derivatives). Returns false with
/// `error` set for a block the filter must refuse
/// (density missing, not numeric or not one component; non-finite density or species
/// values; species array missing). A block without 3-D cells returns true with no cells.
bool ExtractBlock(vtkDataSet* block, const std::string& blockName, const ExtractSettings& settings,
  BlockRecords& out, ExtractCounts& counts, std::string& error,
  const BlockRecords* original = nullptr);

} // namespace flowimaging_vtk
#endif
