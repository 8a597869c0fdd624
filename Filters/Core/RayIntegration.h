// RayIntegration: exact line integrals of cell interpolants along the rays of an image,
// region by region (Documentation/physics.md sections 3 and 5). VTK-free.
//
// Phases, each callable on disjoint ranges from several threads:
//   1. Footprints: every cell's pixel rectangle on the image plane; cells to skip
//      (blanked or duplicate, or with all quantities zero: they add nothing) get none.
//   2. Regions: RegionPartition cuts the image into regions of equal work and bins cells.
//   3. Integration: each region integrates the chords of its cells for the rays inside it,
//      a cell at a time (CellSweep: its tets' shared edges and faces evaluated once per row
//      of rays for cells at least 8 columns wide, once per ray for narrower ones, with the
//      same bits either way; in face form where the cell allows it, CellSweep::SetFaceForm),
//      exactly or at fixed steps (CellSweep::SetFixedStep; quadratic meshes at fixed steps
//      and overlap candidates a tet at a time, TetChord), with the same hit rules and sums
//      equal to rounding.
//      Regions do not overlap, so threads write disjoint pixels; within a pixel the cells
//      are summed in increasing global cell order, so the image does not depend on the
//      number of regions or threads.
//   Overlaps (OverlapResolution): between phases 1 and 2, FindOverlapCandidates marks the
//      cells that may overlap a cell of another block; in phase 3 those cells hand their
//      per-tetrahedron segments to ResolveRay, one ray at a time, instead of adding them
//      directly. Without candidates (one block, blocks apart, 'Count All') nothing changes.
#ifndef flowimaging_RayIntegration_h
#define flowimaging_RayIntegration_h

#include "CellChords.h"
#include "ImagePlane.h"
#include "OverlapResolution.h"
#include "RegionPartition.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace flowimaging
{

/// Mesh::CellDiagonals of a cell whose diagonals are chosen from the view coordinates.
constexpr std::uint8_t kViewDiagonals = 0xff;

/// The point ids of cell c of a structured block of dims[0] x dims[1] x dims[2] points, in
/// VTK's hexahedron order (Mesh's point and cell numbering).
inline void StructuredHexPoints(const int dims[3], std::int64_t c, std::int64_t ids[8])
{
  const std::int64_t nx = dims[0], ny = dims[1], cx = nx - 1, cy = ny - 1;
  std::int64_t i, j, k;
  // (32-bit divisions where the indices fit: several times cheaper than 64-bit ones, and
  // this runs every time a cell is gathered.)
  if (c >= 0 && c <= 0x7fffffff && cx * cy <= 0x7fffffff)
  {
    const std::uint32_t c32 = std::uint32_t(c), cx32 = std::uint32_t(cx), cy32 = std::uint32_t(cy);
    const std::uint32_t row = c32 / cx32;
    i = c32 - row * cx32;
    j = row % cy32;
    k = row / cy32;
  }
  else
  {
    i = c % cx;
    j = (c / cx) % cy;
    k = c / (cx * cy);
  }
  const std::int64_t p = i + nx * (j + ny * k), sj = nx, sk = nx * ny;
  const std::int64_t hex[8] = { p, p + 1, p + 1 + sj, p + sj, p + sk, p + 1 + sk,
    p + 1 + sj + sk, p + sj + sk };
  for (int v = 0; v < 8; ++v)
    ids[v] = hex[v];
}

/// One block of cells, with its points already in view coordinates (ImagePlane::ToView).
/// Either structured (Dims > 0: implicit hexahedra, point index i + nx (j + ny k), cell
/// index i + (nx-1) (j + (ny-1) k)) or explicit (Offsets/Connectivity/Kinds).
/// Exactly one of PointValues and CellValues is set; each holds NumberOfQuantities values
/// per point or cell (point data: linear on each tet; cell data: constant per cell).
struct Mesh
{
  const double* Points = nullptr;
  std::int64_t NumberOfPoints = 0;
  int Dims[3] = { 0, 0, 0 };

  const std::int64_t* Offsets = nullptr;      // NumberOfCells + 1
  const std::int64_t* Connectivity = nullptr; // point ids
  const std::uint8_t* Kinds = nullptr;        // CellKind per cell
  std::int64_t NumberOfCells = 0;
  int NumberOfQuantities = 0;
  const double* PointValues = nullptr;
  const double* CellValues = nullptr;
  /// The quadratic interpolant (CellTets::Quadratic; point data only): each point's
  /// NumberOfQuantities values are followed by their gradients in view coordinates (3
  /// per quantity) and a shock flag, QuadraticValuesPerPoint values per point.
  bool Quadratic = false;
  /// Values stored per point or cell: NumberOfQuantities, or QuadraticValuesPerPoint.
  int ValuesPerPoint() const
  {
    return this->Quadratic ? QuadraticValuesPerPoint(this->NumberOfQuantities)
                           : this->NumberOfQuantities;
  }
  const std::uint8_t* CellSkip = nullptr; // non-zero: never integrated (blanked, duplicate)
  /// The block's order key: which block a cell belongs to for overlap resolution, and
  /// its priority under 'Block Order' (smaller first). Cells of one key never compete.
  std::int64_t Block = 0;
  /// Per-cell keys instead of Block (cells gathered from several blocks), or null.
  const std::int64_t* CellBlocks = nullptr;
  /// Per cell, the quad diagonals of its decomposition as ChooseDiagonals gives them from
  /// its world coordinates (the imaged interpolant is then the same for every view), or
  /// null (or kViewDiagonals for a cell): chosen from the view coordinates.
  const std::uint8_t* CellDiagonals = nullptr;
};

/// Number of cells of a mesh: (nx-1)(ny-1)(nz-1) structured, else NumberOfCells.
inline std::int64_t NumberOfMeshCells(const Mesh& m)
{
  return m.Dims[0] > 0 ? std::int64_t(m.Dims[0] > 1 ? m.Dims[0] - 1 : 0) *
      (m.Dims[1] > 1 ? m.Dims[1] - 1 : 0) * (m.Dims[2] > 1 ? m.Dims[2] - 1 : 0)
                       : m.NumberOfCells;
}

/// The kind and vertex ids of cell c of a mesh (structured: its hexahedron's 8 points in
/// VTK order), every id checked against NumberOfPoints. Returns the vertex count; 0 for a
/// cell of unknown kind, the wrong number of ids or an id out of range.
int MeshCellVertices(const Mesh& m, std::int64_t c, CellKind& kind, std::int64_t ids[8]);

/// Counts of one integration.
struct IntegrationCounts
{
  std::int64_t CellsUsed = 0;    // cells with a footprint (integrated)
  std::int64_t CellsSkipped = 0; // cells marked by CellSkip
  std::int64_t CellsEmpty = 0;   // cells whose quantities are all zero (nothing to add)
  std::int64_t CellsCollapsed = 0; // zero-volume or unknown cells
  std::int64_t OverlapCandidates = 0; // used cells that may overlap another block's cells
};

class RayIntegrator
{
public:
  /// `plane` and `meshes` must outlive the integrator.
  RayIntegrator(const ImagePlane& plane, const std::vector<Mesh>& meshes, int numberOfQuantities);

  std::int64_t GetNumberOfCells() const { return this->TotalCells; }

  /// Phase 1 over global cells [begin, end). Thread-safe for disjoint ranges.
  void ComputeFootprints(std::int64_t begin, std::int64_t end);
  /// Counts gathered by ComputeFootprints (call after all ranges are done).
  IntegrationCounts GetCounts() const;

  /// Who wins where cells of different blocks overlap (default 'Finest Cell'). Set it
  /// before FindOverlapCandidates.
  void SetOverlapRule(OverlapRule rule) { this->Rule = rule; }
  OverlapRule GetOverlapRule() const { return this->Rule; }
  /// Integration along each chord: exact (step 0, the default), or the paper's fixed-step
  /// sampling with lattice depths z_k = k step in view coordinates (step > 0, length unit;
  /// see LatticeSum). Set it before phase 3.
  void SetFixedStep(double step) { this->FixedStep = step > 0.0 ? step : 0.0; }
  double GetFixedStep() const { return this->FixedStep; }
  /// Runs `body` on disjoint ranges that cover [begin, end), in chunks of about `grain`,
  /// possibly on several threads at once; the integrator's own loops (the separation
  /// proofs of FindOverlapCandidates) go through it. Default: body(begin, end), serially.
  using RangeRunner = std::function<void(std::int64_t begin, std::int64_t end,
    std::int64_t grain, const std::function<void(std::int64_t, std::int64_t)>& body)>;
  void SetRangeRunner(RangeRunner runner) { this->Runner = std::move(runner); }
  /// `body` over [begin, end) through the range runner (serially without one).
  void RunRanges(std::int64_t begin, std::int64_t end, std::int64_t grain,
    const std::function<void(std::int64_t, std::int64_t)>& body) const;
  /// `body` over ranges of all global cells, through the range runner.
  void ForCellRanges(const std::function<void(std::int64_t, std::int64_t)>& body) const;

  /// The candidate search over every cell (CandidateCells::All), kept by the caller for
  /// later integrators of the same cells in other views: per global cell, bit 0 "may
  /// overlap a cell of another block", bit 1 "searched"; and the tolerance its proofs
  /// used. The proofs are of the cells' geometry, not of the view: points seen in another
  /// view move by the rounding of the view transform, a few ulps, far inside the
  /// tolerance. The caller must know that the cells are the same (same meshes, same
  /// numbering, same world geometry).
  struct OverlapProofs
  {
    std::vector<std::uint8_t> Flags; // empty: none yet
    double Tolerance = 0.0;
  };
  /// Between phases 1 and 2: mark the used cells that may overlap a used cell of another
  /// block along some ray (OverlapCandidates; cells whose footprints hold no ray are left
  /// out). Nothing is marked for one block, for blocks whose bounding
  /// boxes do not overlap in volume, or (when `summarise` is false) under 'Count All'.
  /// With `summarise`, 'Count All' also marks them, so that the overlaps are measured.
  /// With `kept`: its flags on the imaged cells where they hold for this integrator (as
  /// many cells, every imaged cell searched, the tolerance that a search in this view would
  /// use: OverlapCandidates with CandidateCells::All); otherwise every cell is searched
  /// and `kept` receives the result. So a search kept from an earlier view gives the
  /// candidates that searching again would give. The candidates can include cells that
  /// overlap only cells this image does not meet (overlap resolution then finds no
  /// stretch covered twice along their rays).
  /// Returns whether `kept` served (no search made; false without cells).
  bool FindOverlapCandidates(bool summarise = false, OverlapProofs* kept = nullptr);
  /// Whether global cell g goes through overlap resolution.
  bool IsCandidate(std::int64_t g) const
  {
    return !this->Candidate.empty() && this->Candidate[std::size_t(g)] != 0;
  }
  /// The block key of global cell g.
  std::int64_t GetBlock(std::int64_t g) const;

  /// Phase 2: `count` regions of equal work.
  void Partition(int count);
  /// Phase 2, with given regions (e.g. a rank's share of a global partition): cells are
  /// binned into them; pixels outside every region are not integrated.
  void Partition(const std::vector<PixelRect>& regions);
  /// Footprints from phase 1 (empty rectangles for cells not integrated).
  const HugeVector<PixelRect>& GetFootprints() const { return this->Footprints; }
  /// Whether global cell g is integrated (has a footprint).
  bool IsUsed(std::int64_t g) const { return this->Status[std::size_t(g)] == 0; }
  /// Whether global cell g is integrated and its footprint holds a pixel centre (some ray
  /// may meet it).
  bool IsImaged(std::int64_t g) const
  {
    return this->IsUsed(g) && !this->Footprints[std::size_t(g)].Empty();
  }
  /// Whether global cell g could be integrated in some view of these cells: neither
  /// skipped (Mesh::CellSkip) nor collapsed (unknown kind or bad ids); used or empty.
  bool IsSearchable(std::int64_t g) const;
  /// The sorted keys of the blocks present in the meshes.
  std::vector<std::int64_t> BlockKeys() const;
  const RegionPartition& GetPartition() const { return this->Regions; }

  /// Phase 3: add the integrals of region r to `image` (Nx * Ny * NumberOfQuantities,
  /// pixel (i, j) at (j Nx + i) NumberOfQuantities), and, when `overlapLength` is given
  /// (Nx * Ny), the length of each ray covered by more than one block. Returns what
  /// overlap resolution found in the region. Thread-safe for distinct regions.
  OverlapSummary IntegrateRegion(int r, double* image, double* overlapLength = nullptr) const;

  /// Gather vertex coordinates and values of global cell g. Returns its kind and vertex
  /// count (0 when the cell cannot be integrated).
  int GetCell(std::int64_t g, CellKind& kind, const double* points[8],
    const double* values[8]) const;
  /// Decompose global cell g (DecomposeCell, with its mesh's CellDiagonals); false when it
  /// cannot be integrated.
  bool Decompose(std::int64_t g, CellTets& out) const;
  /// The quad diagonals of global cell g (Mesh::CellDiagonals), or -1 when its mesh has
  /// none.
  int GetDiagonals(std::int64_t g) const;

private:
  class RegionPass; // phase 3 of one region (IntegrateRegion)

  void Locate(std::int64_t g, int& mesh, std::int64_t& cell) const;
  // GetCell and GetDiagonals of cell c of mesh mi.
  int GetMeshCell(int mi, std::int64_t c, CellKind& kind, const double* points[8],
    const double* values[8]) const;
  int MeshDiagonals(int mi, std::int64_t c) const;
  const ImagePlane& Plane;
  const std::vector<Mesh>& Meshes;
  int Nq;
  std::vector<std::int64_t> MeshOffsets; // first global cell of each mesh
  std::int64_t TotalCells = 0;
  double DiagonalQuantum = 0.0; // see DecomposeCell
  HugeVector<PixelRect> Footprints;
  HugeVector<std::uint8_t> Status; // 0 used, 1 skipped, 2 empty, 3 collapsed
  RegionPartition Regions;
  OverlapRule Rule = OverlapRule::FinestCell;
  double FixedStep = 0.0;
  bool Quadratic = false; // some mesh is (Mesh::Quadratic)
  std::vector<std::uint8_t> Candidate; // empty: no candidates
  std::int64_t Candidates = 0;
  double OverlapTolerance = 0.0; // shorter overlaps are rounding (see ResolveRay)
  RangeRunner Runner;
};

} // namespace flowimaging
#endif
