#include "CellRecords.h"

namespace flowimaging
{

void AppendCellRecord(const RayIntegrator& integrator, std::int64_t g, bool onPoints, int nq,
  std::vector<double>& out)
{
  CellKind kind;
  const double* points[8];
  const double* values[8];
  const int n = integrator.GetCell(g, kind, points, values);
  if (n == 0)
    return;
  out.push_back(double(static_cast<int>(kind)));
  out.push_back(double(n));
  out.push_back(double(integrator.GetBlock(g)));
  out.push_back(double(integrator.GetDiagonals(g)));
  for (int k = 0; k < n; ++k)
    out.insert(out.end(), points[k], points[k] + 3);
  for (int k = 0; k < (onPoints ? n : 1); ++k)
    out.insert(out.end(), values[k], values[k] + nq);
}

std::size_t DecodeCellRecords(
  const std::vector<double>& records, bool onPoints, int nq, DecodedCells& out)
{
  out = DecodedCells();
  out.Offsets.push_back(0);
  std::size_t at = 0;
  while (at + kCellRecordHeader <= records.size())
  {
    const int kind = int(records[at]);
    const int n = int(records[at + 1]);
    const std::size_t values = std::size_t(nq) * std::size_t(onPoints ? n : 1);
    const std::size_t size = kCellRecordHeader + std::size_t(3 * n) + values;
    if (n <= 0 || n > 8 || at + size > records.size())
      break;
    const std::int64_t first = std::int64_t(out.Points.size() / 3);
    out.CellBlocks.push_back(std::int64_t(records[at + 2]));
    const int diagonals = int(records[at + 3]);
    out.Diagonals.push_back(diagonals < 0 ? kViewDiagonals : std::uint8_t(diagonals));
    const auto coordinates = records.begin() + std::ptrdiff_t(at + kCellRecordHeader);
    out.Points.insert(out.Points.end(), coordinates, coordinates + 3 * n);
    out.Values.insert(out.Values.end(), coordinates + 3 * n,
      coordinates + std::ptrdiff_t(3 * n) + std::ptrdiff_t(values));
    for (int k = 0; k < n; ++k)
      out.Connectivity.push_back(first + k);
    out.Offsets.push_back(std::int64_t(out.Connectivity.size()));
    out.Kinds.push_back(std::uint8_t(kind));
    at += size;
  }
  return out.Kinds.size();
}

} // namespace flowimaging
