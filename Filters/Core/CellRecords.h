// CellRecords: cells as compact records of doubles, the form in which region partitioning
// sends them between ranks (instead of data sets). VTK-free.
//
// One record: kind (CellKind), vertex count n, block key (a flat index, exact in a
// double), quad diagonals (Mesh::CellDiagonals; -1 for none), n x 3 view coordinates, then
// n x nq point values (point data) or nq cell values (cell data). A cell's record holds all
// that its integration reads, so cells decoded from records integrate as the originals do,
// bit for bit.
#ifndef flowimaging_CellRecords_h
#define flowimaging_CellRecords_h

#include "RayIntegration.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace flowimaging
{

/// Values before a record's coordinates: kind, n, block key, diagonals.
constexpr std::size_t kCellRecordHeader = 4;

/// Append the record of global cell g of `integrator` (nq values per point, or per cell
/// when not `onPoints`; for the quadratic interpolant nq = Mesh::ValuesPerPoint, the
/// gradients with the values) to `out`; nothing for a cell that cannot be integrated.
void AppendCellRecord(const RayIntegrator& integrator, std::int64_t g, bool onPoints, int nq,
  std::vector<double>& out);

/// Cells decoded from records, each with its own points, as the arrays of an explicit Mesh
/// (Offsets starts with 0; CellBlocks and Diagonals one per cell).
struct DecodedCells
{
  std::vector<double> Points;
  std::vector<double> Values;
  std::vector<std::int64_t> Offsets;
  std::vector<std::int64_t> Connectivity;
  std::vector<std::uint8_t> Kinds;
  std::vector<std::int64_t> CellBlocks;
  std::vector<std::uint8_t> Diagonals;
};

/// Decode a sequence of records (AppendCellRecord's, for the same onPoints and nq) into
/// `out` (replaced). A malformed tail (a vertex count outside [1, 8], or a record running
/// past the end) ends the decoding. Returns the number of cells decoded.
std::size_t DecodeCellRecords(
  const std::vector<double>& records, bool onPoints, int nq, DecodedCells& out);

} // namespace flowimaging
#endif
