#include "LatticeColumns.h"

#include "Numerics.h"

#include <cmath>
#include <cstddef>

namespace flowimaging
{
namespace
{
// Whether axis a of the block meets FoldLatticeColumns' conditions (header).
bool Foldable(const int dims[3], const double* points, const std::uint8_t* diagonals, int a)
{
  const int n = dims[a];
  if (n < 3) // (two cells at least: one is nothing to fold)
    return false;
  const std::int64_t stride[3] = { 1, dims[0], std::int64_t(dims[0]) * dims[1] };
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  // The depth step of one layer, from the first column; every column must take it.
  const double step = points[3 * stride[a] + 2] - points[2];
  if (!(step != 0.0) || !std::isfinite(step))
    return false;
  for (int ic = 0; ic < dims[c]; ++ic)
    for (int ib = 0; ib < dims[b]; ++ib)
    {
      const double* first = points + 3 * (ib * stride[b] + ic * stride[c]);
      for (int m = 1; m < n; ++m)
      {
        const double* p = first + 3 * m * stride[a];
        if (p[0] != first[0] || p[1] != first[1])
          return false; // not on the same ray, bit for bit
        // Depth m steps on, to the rounding of the coordinates (a few eps of each term).
        const double expected = first[2] + m * step;
        const double tolerance =
          64.0 * kEps * (std::fabs(p[2]) + std::fabs(first[2]) + m * std::fabs(step));
        if (!(std::fabs(p[2] - expected) <= tolerance))
          return false;
      }
    }
  if (diagonals)
  {
    const std::int64_t cells[3] = { dims[0] - 1, dims[1] - 1, dims[2] - 1 };
    const std::int64_t cstride[3] = { 1, cells[0], cells[0] * cells[1] };
    for (std::int64_t ic = 0; ic < cells[c]; ++ic)
      for (std::int64_t ib = 0; ib < cells[b]; ++ib)
      {
        const std::uint8_t* first = diagonals + ib * cstride[b] + ic * cstride[c];
        for (std::int64_t m = 1; m < cells[a]; ++m)
          if (first[m * cstride[a]] != first[0])
            return false;
      }
  }
  return true;
}
} // namespace

bool FoldLatticeColumns(const int dims[3], const double* points, const double* values, int nq,
  bool onPoints, const std::uint8_t* diagonals, FoldedLattice& out)
{
  out = FoldedLattice();
  if (dims[0] < 2 || dims[1] < 2 || dims[2] < 2 || nq < 1)
    return false;
  int a = 0;
  while (a < 3 && !Foldable(dims, points, diagonals, a))
    ++a;
  if (a == 3)
    return false;
  const int b = (a + 1) % 3, c = (a + 2) % 3, n = dims[a];
  out.Axis = a;
  out.Layers = n - 1;
  for (int k = 0; k < 3; ++k)
    out.Dims[k] = k == a ? 2 : dims[k];
  const std::int64_t stride[3] = { 1, dims[0], std::int64_t(dims[0]) * dims[1] };
  const std::int64_t fstride[3] = { 1, out.Dims[0], std::int64_t(out.Dims[0]) * out.Dims[1] };
  const std::size_t folded = std::size_t(out.Dims[0]) * out.Dims[1] * out.Dims[2];
  out.Points.resize(3 * folded);
  // Points: the first two layers as they are.
  for (int layer = 0; layer < 2; ++layer)
    for (int ic = 0; ic < dims[c]; ++ic)
      for (int ib = 0; ib < dims[b]; ++ib)
      {
        const double* p = points + 3 * (ib * stride[b] + ic * stride[c] + layer * stride[a]);
        double* q = out.Points.data() + 3 * (ib * fstride[b] + ic * fstride[c] + layer * fstride[a]);
        q[0] = p[0];
        q[1] = p[1];
        q[2] = p[2];
      }
  if (onPoints)
  {
    // Layer 0's corners: the sum over the column's layers 0 .. n - 2; layer 1's: 1 .. n - 1.
    out.Values.assign(std::size_t(nq) * folded, 0.0);
    for (int layer = 0; layer < 2; ++layer)
      for (int ic = 0; ic < dims[c]; ++ic)
        for (int ib = 0; ib < dims[b]; ++ib)
        {
          double* sum = out.Values.data() +
            std::size_t(nq) * std::size_t(ib * fstride[b] + ic * fstride[c] + layer * fstride[a]);
          for (int m = layer; m < layer + n - 1; ++m)
          {
            const double* v =
              values + std::size_t(nq) * std::size_t(ib * stride[b] + ic * stride[c] + m * stride[a]);
            for (int q = 0; q < nq; ++q)
              sum[q] += v[q];
          }
        }
  }
  const std::int64_t cells[3] = { dims[0] - 1, dims[1] - 1, dims[2] - 1 };
  const std::int64_t cstride[3] = { 1, cells[0], cells[0] * cells[1] };
  const std::int64_t fcells[3] = { out.Dims[0] - 1, out.Dims[1] - 1, out.Dims[2] - 1 };
  const std::int64_t fcstride[3] = { 1, fcells[0], fcells[0] * fcells[1] };
  const std::size_t foldedCells = std::size_t(fcells[0] * fcells[1] * fcells[2]);
  if (!onPoints)
    out.Values.assign(std::size_t(nq) * foldedCells, 0.0);
  if (diagonals)
    out.Diagonals.resize(foldedCells);
  for (std::int64_t ic = 0; ic < cells[c]; ++ic)
    for (std::int64_t ib = 0; ib < cells[b]; ++ib)
    {
      const std::int64_t from = ib * cstride[b] + ic * cstride[c];
      const std::size_t to = std::size_t(ib * fcstride[b] + ic * fcstride[c]);
      if (diagonals)
        out.Diagonals[to] = diagonals[from];
      if (!onPoints)
      {
        double* sum = out.Values.data() + std::size_t(nq) * to;
        for (std::int64_t m = 0; m < cells[a]; ++m)
        {
          const double* v = values + std::size_t(nq) * std::size_t(from + m * cstride[a]);
          for (int q = 0; q < nq; ++q)
            sum[q] += v[q];
        }
      }
    }
  return true;
}

} // namespace flowimaging
