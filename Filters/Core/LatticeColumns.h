// LatticeColumns: a structured block seen along one of its lattice axes, folded into one
// layer of cells that carries the sums of its columns. VTK-free.
//
// Seen along lattice axis a, the cells (i, j, m), m = 0 .. n_a - 2, of one column are
// translates of each other along the rays: every ray that meets one meets all of them at
// the same place, through the same decomposition (the same quad diagonals), and the
// linear interpolant's integral through a cell is linear in its corner values with
// weights that depend on the ray's place and the cell's shape alone. So the column's
// integral is that of its first cell with, at each corner, the sum of that corner's
// values over the column:
//
//   sum_m int_cell(i,j,m) f dz = int_cell(i,j,0) F dz,
//   F(corner at layer 0) = sum_{m=0}^{n_a-2} f(point at layer m),
//   F(corner at layer 1) = sum_{m=1}^{n_a-1} f(point at layer m),
//
// (cell data: each cell of the layer carries its column's sum). The exact kernel then
// integrates (n_a - 1) times fewer cells, with the same exactness; the results differ by
// rounding only (the sums, and the rounding of the translated copies' coordinates).
// Conditions, checked here: every point's image-plane coordinates (s, t) equal, bit for
// bit, those of its column's first point; depths advance by one step per layer to
// rounding; every cell of a column has its first cell's quad diagonals. The caller adds
// those that are not geometry: the linear interpolant (the quadratic one's limiters are
// not linear), exact chords (fixed steps sample each layer at other depths), no cell
// skipped, and nothing else in the scene that could overlap the block.
#ifndef flowimaging_LatticeColumns_h
#define flowimaging_LatticeColumns_h

#include "HugePages.h"

#include <cstdint>
#include <vector>

namespace flowimaging
{

/// A block folded along one lattice axis (FoldLatticeColumns).
struct FoldedLattice
{
  int Axis = -1;         // the lattice axis along the rays
  int Layers = 0;        // cells per column (n_a - 1)
  int Dims[3] = { 0, 0, 0 }; // the folded block's point dimensions (2 along Axis)
  HugeVector<double> Points; // its points, view coordinates (3 per point)
  HugeVector<double> Values; // per point (or cell) its nq column sums
  std::vector<std::uint8_t> Diagonals; // per cell (empty when none were given)
};

/// Folds the structured block of point dimensions `dims` (points in view coordinates,
/// i fastest; `values` nq per point, or per cell when !onPoints; `diagonals` one per cell
/// or null) along the lattice axis the rays follow, into `out`. False, with `out` left
/// empty, when no axis of at least 2 cells meets the conditions above.
bool FoldLatticeColumns(const int dims[3], const double* points, const double* values, int nq,
  bool onPoints, const std::uint8_t* diagonals, FoldedLattice& out);

} // namespace flowimaging
#endif
