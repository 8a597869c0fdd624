// OverlapResolution: where cells of different blocks cover the same stretch of a ray
// (overset grids, fringe regions), exactly one of them contributes
// (Documentation/physics.md section 6). VTK-free.
//
// Three parts:
//   OverlapBins  finds the cells that may overlap a cell of another block: a uniform grid
//                of bins over the boxes where blocks' bounding boxes intersect, each bin
//                remembering which block's cell boxes touched it. A cell whose box touches
//                a bin touched by another block is a candidate; any two cells of different
//                blocks that share a point are both candidates (the bin holding that point
//                is touched by both). Every other cell can be added to its rays directly.
//   CellsDisjoint proves two cells apart: no tetrahedron of one overlaps a tetrahedron of
//                the other (separating-axis test). Candidates proven apart from every cell
//                of another block whose box overlaps theirs leave the candidate path: the
//                cells on either side of a conforming block interface (blocks that share
//                their interface points, whose warped cells' boxes overlap across it).
//   ResolveRay   takes the segments that candidate cells contribute to one ray (one per
//                tetrahedron crossed: depths of entry and exit and the interpolant's values
//                there) and integrates, over every elementary interval between consecutive
//                segment end points, only the segments of the block that wins it:
//                  'Finest Cell'  the block whose covering cell has the smallest volume
//                                 (the overset convention; ties: the earlier block);
//                  'Block Order'  the earliest block;
//                  'Count All'    no resolution (every segment counts).
//                Coverage counts oriented weights (a block covers an interval as often
//                as its segments' weights add up to there), so that rays exactly along
//                edges shared by several blocks, where chords of +1 and -1 of different
//                blocks meet, are resolved only where the total coverage reaches two.
//                A partly won segment is clipped: the interpolant is linear along it, so
//                  int_a^b f dz = (b - a) (f(a) + f(b)) / 2,
//                  f(z) = f0 + (f1 - f0) (z - z0) / (z1 - z0),
//                is exact; a wholly won segment adds (z1 - z0)(f0 + f1)/2 as the direct
//                path does. All segments of the winning block that cover an interval add
//                (within one block the decomposition already counts every point once).
#ifndef flowimaging_OverlapResolution_h
#define flowimaging_OverlapResolution_h

#include "CellChords.h"
#include "Numerics.h"

#include <cstdint>
#include <vector>

namespace flowimaging
{

/// Who contributes where valid cells of different blocks overlap (values as the filter's
/// OverlapRule property).
enum class OverlapRule : int
{
  FinestCell = 0,
  BlockOrder = 1,
  CountAll = 2
};

/// The names users see: "Finest Cell", "Block Order", "Count All".
const char* OverlapRuleName(OverlapRule rule);

/// A uniform grid of bins over an axis-aligned box (xmin, xmax, ymin, ymax, zmin, zmax):
/// which bins a cell's box touches.
class BinGrid
{
public:
  /// About `bins` (>= 1, at most 2^24) cubic bins over `box`'s positive extents.
  void Setup(const double box[6], std::int64_t bins);
  std::size_t NumberOfBins() const
  {
    return std::size_t(this->Dims[0]) * this->Dims[1] * this->Dims[2];
  }
  /// Calls visit(bin index) for every bin that box `cell` touches (none outside the grid).
  template <typename Visit>
  void ForEachBin(const double cell[6], Visit&& visit) const
  {
    int lo[3], hi[3];
    if (!this->Range(cell, lo, hi))
      return;
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
      {
        const std::size_t row = (std::size_t(k) * this->Dims[1] + j) * this->Dims[0];
        for (int i = lo[0]; i <= hi[0]; ++i)
          visit(row + std::size_t(i));
      }
  }

private:
  bool Range(const double cell[6], int lo[3], int hi[3]) const;
  double Origin[3] = { 0, 0, 0 };
  double InverseStep[3] = { 0, 0, 0 };
  int Dims[3] = { 0, 0, 0 };
};

/// Candidate detection over axis-aligned boxes (xmin, xmax, ymin, ymax, zmin, zmax).
class OverlapBins
{
public:
  /// A grid of about `bins` (>= 1) bins over `box`, all untouched.
  void Setup(const double box[6], std::int64_t bins);
  /// Record that a cell of block `block` (>= 0) has bounding box `cell`.
  void Mark(const double cell[6], int block);
  /// Whether a bin touched by `cell` was also touched by a block other than `block`.
  bool Shared(const double cell[6], int block) const;

private:
  BinGrid Grid;
  std::vector<std::int32_t> Owner; // -1 untouched, b one block, -2 several blocks
};

class RayIntegrator;

/// Which cells the candidate search takes: those that rays of this image meet (footprints
/// holding a pixel centre), or all that some view could integrate (neither skipped nor
/// collapsed: RayIntegrator::IsSearchable), whose flags then hold for every view of the
/// same cells.
enum class CandidateCells
{
  Imaged,
  All
};

/// The candidate search (RayIntegrator::FindOverlapCandidates): one flag per global cell
/// of `integrator` (after its footprints), set for the cells taken (`which`) that may
/// overlap a cell taken of another block along some ray; empty when no two blocks' boxes
/// of such cells overlap in volume. Blocks' boxes, then the cells reaching into a common
/// box of two blocks, then those sharing bins with another block's, then separation
/// proofs (CellsDisjoint) of their box-overlapping pairs, on the integrator's threads
/// (RunRanges). Flags only ever go from 0 to 1, so the result does not depend on the
/// threads. `overlapTolerance`: overlaps shorter than this (a length) are rounding; the
/// proofs use it, or 32 eps of the scene's largest coordinate where that is larger, and
/// `usedTolerance` (if given) receives what they used. Searching all cells, each of the
/// two is first raised to a power of two (PowerOfTwoAbove), so that views of the same
/// cells whose image sizes differ by less than that step use the same tolerance.
std::vector<std::uint8_t> OverlapCandidates(const RayIntegrator& integrator,
  double overlapTolerance, CandidateCells which = CandidateCells::Imaged,
  double* usedTolerance = nullptr);

/// The smallest power of two not below x > 0 (x itself when it is one; 0 for x <= 0 or
/// NaN, x for +inf).
double PowerOfTwoAbove(double x);

/// Whether two boxes intersect with positive volume beyond `tolerance` in each axis;
/// `intersection` receives the common box.
bool BoxesOverlap(const double a[6], const double b[6], double tolerance, double intersection[6]);

/// Whether the interiors of two decomposed cells (DecomposeCell) are disjoint to within
/// `tolerance` (a length): for every pair of their tetrahedra, one from each, a plane is
/// found with the one on one side and the other on the other side, up to an overlap of
/// `tolerance` across it. The planes tried are the separating-axis theorem's for convex
/// polyhedra (the eight face planes of the pair, then planes parallel to one edge of each),
/// which is complete: two tetrahedra whose overlap along every direction exceeds the
/// tolerance are reported as overlapping. Conservative: degenerate tetrahedra whose axes
/// vanish are never proven apart. Cells sharing a face, an edge or a vertex of a conforming
/// decomposition are apart (the shared face's plane, or another, separates each pair).
bool CellsDisjoint(const CellTets& a, const CellTets& b, double tolerance);

/// A decomposed cell's tetrahedra prepared for separation tests: per tetrahedron its
/// vertices and box (PrepareSeparation), and, once a test first needs them, its face
/// normals (with their L1 norms and the tetrahedron's own extent along each) and edge
/// vectors: computed once per cell instead of once per pair of tetrahedra, and only for
/// the tetrahedra whose boxes meet the other cell's. CellsDisjoint on prepared cells
/// decides as the one above (the same axes, the same arithmetic).
struct SeparationTets
{
  struct Tet
  {
    const double* P[4]; // into the CellTets, which must outlive this
    double Box[6];
    bool Axes = false;   // Normal, Norm, Lo, Hi and Edge are set
    double Normal[4][3]; // of the face opposite vertex k
    double Norm[4];
    double Lo[4], Hi[4];
    double Edge[6][3];
  };
  int NumberOfTets = 0;
  double Box[6]; // the union of the tetrahedra's boxes
  Tet Tets[kMaxTetsPerCell];
};
void PrepareSeparation(const CellTets& cell, SeparationTets& out);
bool CellsDisjoint(SeparationTets& a, SeparationTets& b, double tolerance);

/// One stretch of one ray inside one tetrahedron of a candidate cell.
struct RaySegment
{
  double Z0, Z1;      // depths of entry and exit (any order: ResolveRay orients them)
  double Weight;      // orientation of the tetrahedron in its cell (+1, -1)
  double CellVolume;  // volume of the cell ('Finest Cell' priority)
  std::int64_t Block; // the block's order key ('Block Order' priority; identity)
  std::int32_t Pixel; // the ray (a pixel index of the caller's)
  std::int32_t Value; // index of its values: 2 nq doubles, f at Z0 then f at Z1
};

/// What resolution found on one ray.
struct OverlapSummary
{
  double Length = 0.0;         // length of the ray covered by more than one block
  std::int64_t Stretches = 0;  // maximal stretches covered by more than one block
};

/// Scratch space of ResolveRay, reused between rays (one per thread).
struct ResolveScratch
{
  std::vector<double> Breaks;
  std::vector<int> First, Last;
  std::vector<std::int64_t> Winner, Blocks;
  std::vector<double> WinnerVolume, Total, Net, BlockVolume;
};

/// Integrate the `count` segments of one ray (`segments` in any order; their values in
/// `values` at segment.Value * 2 * nq) under `rule`, adding to integral[0..nq).
/// Stretches covered by several blocks that are shorter than `tolerance` (rounding where
/// non-matching faces of two blocks touch) are resolved but not reported in `summary`.
/// `step` > 0: pieces are integrated by the fixed-step lattice sum (LatticeSum) instead of
/// exactly. `curvatures` (optional, nq per segment at segment.Value * nq): the quadratic
/// interpolant's c of f(z) = linear + c (z - Z0)(z - Z1) along each segment
/// (TetChord::Cross), integrated with the linear part (QuadraticPieceIntegral,
/// LatticeQuadraticSum).
void ResolveRay(OverlapRule rule, const RaySegment* const* segments, int count,
  const double* values, int nq, double tolerance, double* integral, OverlapSummary& summary,
  ResolveScratch& scratch, double step = 0.0, const double* curvatures = nullptr);

} // namespace flowimaging
#endif
