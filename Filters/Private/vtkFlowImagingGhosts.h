/**
 * @class   flowimaging_vtk::Ghosts
 * @brief   the ghost-layer phase of vtkFlowImagingFilter: layers of ghost cells around
 *          every structured piece, so that field-space derivatives see across block
 *          interfaces and rank boundaries.
 *
 * VTK-side helper of vtkFlowImagingFilter; not wrapped, not part of the public API. The
 * header also holds the vtkGhostType facts every phase of the filter uses: which cells are
 * never integrated (kSkippedCells), which carry no valid data (kBlankedCells), and how
 * many ghost layers derivatives need (kDerivativeGhostLayers).
 *
 * Whatever ghost cells a structured piece comes with are stripped first, and
 * vtkGhostCellsGenerator rebuilds kDerivativeGhostLayers layers for all of them, so that
 * every interface gets the same layers whoever made the pieces: a parallel reader's ghost
 * cells (the PLOT3D reader cuts each block into slabs) lie only inside each block, never
 * across the faces that blocks share; and vtkGhostCellsGenerator (VTK 9.2) builds wrong
 * ghost layers on curvilinear pieces that already carry ghost cells (the owned cells stay,
 * but the new ghost cells' points and values are not those of the cells they copy:
 * measured on the PLOT3D reader's slabs and on the generator's own output). The cells not
 * marked DUPLICATECELL form a box of the piece's extent; the piece cropped to it keeps its
 * point and cell arrays, blanking flags included. Unstructured pieces are left as they
 * are: they exchange their boundary cells after extraction (AppendBoundaryLayers).
 *
 * Parallel: CountPieces and AddStructuredLayers are collectives (every rank calls them,
 * with or without data) and every rank takes the same decisions, from global counts.
 * Warnings are reported by rank 0 only, through the owning filter.
 */
#ifndef vtkFlowImagingGhosts_h
#define vtkFlowImagingGhosts_h

#include "vtkFlowImagingExtract.h" // for Leaf

#include <vtkDataSetAttributes.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>

#include <cstdint>
#include <vector>

class vtkDataObject;
class vtkDataSet;
class vtkMultiProcessController;
class vtkObject;

namespace flowimaging_vtk
{
class Parallel;
class SceneInstance;

/// Cells never integrated: copies of other pieces' cells (DUPLICATECELL), cells blanked by
/// a reader (HIDDENCELL, e.g. PLOT3D IBLANK holes) and AMR cells covered by finer levels
/// (REFINEDCELL).
constexpr unsigned char kSkippedCells = vtkDataSetAttributes::DUPLICATECELL |
  vtkDataSetAttributes::HIDDENCELL | vtkDataSetAttributes::REFINEDCELL;
/// Blanked cells, the skipped cells that are a piece's own: HIDDENCELL or REFINEDCELL.
constexpr unsigned char kBlankedCells =
  vtkDataSetAttributes::HIDDENCELL | vtkDataSetAttributes::REFINEDCELL;
/// Layers of cells around a piece that field-space derivatives need from its neighbours:
/// the Laplacian applies the gradient twice. (The quadratic interpolant's fourth-order
/// derivatives need more: ExtractSettings::GhostLayers.)
constexpr int kDerivativeGhostLayers = 2;

/// The ghosted leaves of an update, which the filter keeps for the next one: a new view
/// of the same input (in the GUI: change the view, Apply) reuses them instead of building
/// the ghost layers again. The key is what the layers are made of, leaf by leaf: its
/// place, geometry and arrays (LeavesKey); any change of the data, or a new time step,
/// builds the layers anew.
class GhostCache
{
public:
  /// Forget the cached leaves and release their data.
  void Clear();

private:
  friend class Ghosts;
  std::vector<std::uint64_t> Input; // what the cached leaves were made from (LeavesKey)
  std::vector<Leaf> Leaves;   // the structured leaves with ghost layers
  std::vector<bool> Replaced; // per input leaf: one of them (else it got no layers)
  vtkSmartPointer<vtkDataObject> Generated; // holds their data
};

/// The structured leaves of an update with their symmetry layers (AddSymmetryLayers),
/// which the filter keeps for the next one; the key is the leaves they were made from
/// (LeavesKey), the planes, the turn and the tolerance.
class SymmetryLayerCache
{
public:
  /// AddSymmetryLayers, or the leaves and storage of the last call when its key is this
  /// one's.
  std::vector<vtkSmartPointer<vtkDataSet>> Add(std::vector<Leaf>& leaves,
    const std::vector<double>& planes, const SceneInstance* turn, double tolerance, int layers);
  /// Forget the leaves and release their data.
  void Clear();
  /// Whether the last Add took the kept leaves.
  bool Reused() const { return this->ReusedLeaves; }

private:
  std::vector<std::uint64_t> Input;
  std::vector<vtkDataSet*> Extended; // per input leaf: its extension (in Storage) or null
  std::vector<vtkSmartPointer<vtkDataSet>> Storage;
  bool ReusedLeaves = false;
};

/// Ghost layers for field-space derivatives where a structured block meets its own
/// instances (Documentation/physics.md section 10), as across a block interface: every
/// 3-D structured leaf with a face on one of the symmetry `planes` (origin and unit
/// normal, 6 numbers each; every point of the face within `tolerance` of the plane), or
/// a pair of opposite faces that `turn` (the periodic copy by +2 pi / N; may be null)
/// takes one onto the other point by point (to `tolerance`), is replaced by a
/// curvilinear copy extended through those faces by `layers` layers: the
/// mirror images of the cells next to a face on a plane, or the cells next to the
/// opposite face turned onto it (point and cell arrays copied from the cells they
/// repeat), marked DUPLICATECELL so that they are never integrated. Structured
/// differences there then see the neighbours the whole object would have. Leaves keep
/// their names and order; the returned data sets are the new leaves' storage. Not a
/// collective: every rank extends its own leaves (a sector or half model split over
/// ranks gets its layers where its own pieces touch the plane or hold both faces).
std::vector<vtkSmartPointer<vtkDataSet>> AddSymmetryLayers(std::vector<Leaf>& leaves,
  const std::vector<double>& planes, const SceneInstance* turn, double tolerance, int layers);

class Ghosts
{
public:
  /// `controller` runs vtkGhostCellsGenerator; `reporter` (the filter) reports warnings.
  Ghosts(const Parallel& par, vtkMultiProcessController* controller, vtkObject* reporter);

  /// Counts the non-empty leaves, and the 3-D structured ones, over all ranks (collective).
  void CountPieces(const std::vector<Leaf>& leaves);
  /// Whether the data come in more than one piece over all ranks (after CountPieces).
  bool SeveralPieces() const { return this->Pieces > 1; }
  /// Whether any rank holds a 3-D structured piece (after CountPieces).
  bool AnyStructured() const { return this->StructuredPieces > 0; }

  /// Replaces every 3-D structured leaf by a copy stripped of its own ghost cells with
  /// `layers` layers from its neighbours (collective), keeping blanking,
  /// names and block order. Should the generator lose or duplicate a cell (the owned and
  /// blanked counts over all ranks change), the leaves stay as they came, with a warning.
  /// `cache` (may be null): the leaves of an earlier call, taken when every rank's input
  /// leaves are the ones they were made from; else replaced by this call's leaves (kept
  /// only when the layers were built without a warning).
  void AddStructuredLayers(std::vector<Leaf>& leaves, GhostCache* cache, int layers);
  /// Whether the last AddStructuredLayers took the cached leaves (the same on every rank).
  bool Reused() const { return this->ReusedLayers; }

private:
  struct Split;
  void StripOwnGhosts(const std::vector<Leaf>& leaves, Split& split) const;
  vtkSmartPointer<vtkDataObject> Generate(const Split& split, int layers) const;

  const Parallel& Par;
  vtkMultiProcessController* Controller;
  vtkObject* Reporter;
  double Pieces = 0.0;
  double StructuredPieces = 0.0;
  bool ReusedLayers = false;
  vtkSmartPointer<vtkDataObject> Generated; // holds the data of the leaves it replaced
};

} // namespace flowimaging_vtk
#endif
