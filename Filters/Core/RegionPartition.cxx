#include "RegionPartition.h"

#include <algorithm>
#include <cmath>

namespace flowimaging
{
namespace
{
// Every cell's work (footprint pixel count plus kCellSetupCost) handed to add(i, j, work)
// at its footprint's centre pixel (i, j), in cell order.
template <typename Add>
void SplatCells(PixelRects footprints, Add&& add)
{
  for (const PixelRect& f : footprints)
    if (!f.Empty())
      add((f.I0 + f.I1 - 1) / 2, (f.J0 + f.J1 - 1) / 2,
        double(f.Area()) + RegionPartition::kCellSetupCost);
}

// Summed-area table of a work map: region sums in O(1).
struct WorkTable
{
  int Nx, Ny;
  HugeVector<double> Sum; // (Nx + 1) x (Ny + 1)

  // From a work map (work[j nx + i] is pixel (i, j)'s work).
  WorkTable(int nx, int ny, const double* work)
    : Nx(nx)
    , Ny(ny)
    , Sum(std::size_t(nx + 1) * (ny + 1), 0.0)
  {
    for (int j = 1; j <= ny; ++j)
      for (int i = 1; i <= nx; ++i)
        this->At(i, j) = work[std::size_t(j - 1) * nx + (i - 1)];
    this->Accumulate();
  }
  // From footprints, splatted into the table itself (no work map of its own: SplatWork's
  // sums, in the same order, so the same bits).
  WorkTable(int nx, int ny, PixelRects footprints)
    : Nx(nx)
    , Ny(ny)
    , Sum(std::size_t(nx + 1) * (ny + 1), 0.0)
  {
    SplatCells(footprints, [this](int i, int j, double work) { this->At(i + 1, j + 1) += work; });
    this->Accumulate();
  }
  // The work at (i, j), i, j >= 1, becomes the sum over pixels [0, i) x [0, j).
  void Accumulate()
  {
    for (int j = 1; j <= this->Ny; ++j)
      for (int i = 1; i <= this->Nx; ++i)
        this->At(i, j) = this->At(i, j) + this->At(i - 1, j) + this->At(i, j - 1) -
          this->At(i - 1, j - 1);
  }
  double& At(int i, int j) { return this->Sum[std::size_t(j) * (this->Nx + 1) + i]; }
  double Get(int i, int j) const { return this->Sum[std::size_t(j) * (this->Nx + 1) + i]; }
  double Of(const PixelRect& r) const
  {
    return this->Get(r.I1, r.J1) - this->Get(r.I0, r.J1) - this->Get(r.I1, r.J0) +
      this->Get(r.I0, r.J0);
  }
};

void Split(const WorkTable& table, const PixelRect& rect, int count, std::vector<PixelRect>& out)
{
  const bool alongI = (rect.I1 - rect.I0) >= (rect.J1 - rect.J0);
  const int lo = alongI ? rect.I0 : rect.J0, hi = alongI ? rect.I1 : rect.J1;
  if (count <= 1 || hi - lo < 2)
  {
    out.push_back(rect);
    return;
  }
  const int left = count / 2;
  const double total = table.Of(rect);
  const double target = total * left / count;
  auto leftPart = [&](int cut) {
    PixelRect r = rect;
    (alongI ? r.I1 : r.J1) = cut;
    return r;
  };
  // Smallest cut whose left part holds at least the target work (work is monotone in cut).
  int a = lo + 1, b = hi - 1;
  while (a < b)
  {
    const int mid = (a + b) / 2;
    if (table.Of(leftPart(mid)) >= target)
      b = mid;
    else
      a = mid + 1;
  }
  int cut = a;
  // The cut before may be closer to the target.
  if (cut > lo + 1 &&
    std::fabs(table.Of(leftPart(cut - 1)) - target) < std::fabs(table.Of(leftPart(cut)) - target))
    --cut;
  PixelRect first = leftPart(cut), second = rect;
  (alongI ? second.I0 : second.J0) = cut;
  Split(table, first, left, out);
  Split(table, second, count - left, out);
}
} // namespace

HugeVector<double> RegionPartition::SplatWork(int nx, int ny, PixelRects footprints)
{
  HugeVector<double> work(std::size_t(nx) * ny, 0.0);
  SplatCells(footprints, [&](int i, int j, double w) { work[std::size_t(j) * nx + i] += w; });
  return work;
}

double RegionPartition::WorkOf(int nx, const double* work, const PixelRect& rect)
{
  double sum = 0.0;
  for (int j = rect.J0; j < rect.J1; ++j)
    for (int i = rect.I0; i < rect.I1; ++i)
      sum += work[std::size_t(j) * nx + i];
  return sum;
}

void RegionPartition::BalanceWork(
  int nx, int ny, const double* work, const PixelRect& within, int count)
{
  this->Regions.clear();
  if (within.Empty())
    return;
  const WorkTable table(nx, ny, work);
  Split(table, within, std::max(1, count), this->Regions);
}

void RegionPartition::Balance(int nx, int ny, PixelRects footprints, int count)
{
  PixelRect whole;
  whole.I1 = nx;
  whole.J1 = ny;
  this->Regions.clear();
  if (whole.Empty())
    return;
  const WorkTable table(nx, ny, footprints);
  Split(table, whole, std::max(1, count), this->Regions);
}

void RegionPartition::Bin(PixelRects footprints)
{
  const int nr = this->GetNumberOfRegions();
  this->Offsets.assign(std::size_t(nr) + 1, 0);
  this->Work.assign(std::size_t(nr), 0.0);
  // Two passes: count, then fill, region by region in increasing cell order.
  for (int pass = 0; pass < 2; ++pass)
  {
    std::vector<std::int64_t> fill;
    if (pass == 1)
    {
      for (int r = 0; r < nr; ++r)
        this->Offsets[r + 1] += this->Offsets[r];
      this->Items.assign(std::size_t(this->Offsets[nr]), 0);
      fill.assign(this->Offsets.begin(), this->Offsets.end() - 1);
    }
    for (std::size_t c = 0; c < footprints.size(); ++c)
    {
      const PixelRect& f = footprints[c];
      if (f.Empty())
        continue;
      for (int r = 0; r < nr; ++r)
      {
        const PixelRect o = f.Intersect(this->Regions[r]);
        if (o.Empty())
          continue;
        if (pass == 0)
        {
          ++this->Offsets[r + 1];
          this->Work[r] += double(o.Area()) + kCellSetupCost;
        }
        else
          this->Items[fill[r]++] = std::int64_t(c);
      }
    }
  }
}

} // namespace flowimaging
