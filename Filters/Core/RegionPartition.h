// RegionPartition: the paper's voxel regions. Cells are binned by their footprint on the
// image plane into regular (rectangular) regions of the image that hold about equal work;
// a region is the unit of work for a thread (and, later, for an MPI rank). VTK-free.
#ifndef flowimaging_RegionPartition_h
#define flowimaging_RegionPartition_h

#include "HugePages.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace flowimaging
{

/// Half-open rectangle of pixel indices [I0, I1) x [J0, J1).
struct PixelRect
{
  int I0 = 0, I1 = 0, J0 = 0, J1 = 0;
  bool Empty() const { return this->I1 <= this->I0 || this->J1 <= this->J0; }
  std::int64_t Area() const
  {
    return this->Empty() ? 0 : std::int64_t(this->I1 - this->I0) * (this->J1 - this->J0);
  }
  /// The pixels of both rectangles (empty when they share none).
  PixelRect Intersect(const PixelRect& other) const
  {
    PixelRect r;
    r.I0 = std::max(this->I0, other.I0);
    r.I1 = std::min(this->I1, other.I1);
    r.J0 = std::max(this->J0, other.J0);
    r.J1 = std::min(this->J1, other.J1);
    return r;
  }
};

/// The cells' footprints as the partition reads them: a view of any vector of them.
struct PixelRects
{
  const PixelRect* Data = nullptr;
  std::size_t Count = 0;
  template <typename Allocator>
  PixelRects(const std::vector<PixelRect, Allocator>& rects) // (implicit: a view)
    : Data(rects.data())
    , Count(rects.size())
  {
  }
  std::size_t size() const { return this->Count; }
  const PixelRect& operator[](std::size_t c) const { return this->Data[c]; }
  const PixelRect* begin() const { return this->Data; }
  const PixelRect* end() const { return this->Data + this->Count; }
};

/// Balanced regions and the cells binned into them.
class RegionPartition
{
public:
  /// Work of a cell: its footprint's pixel count plus a fixed set-up cost, in units of one
  /// pixel sample (decomposing a hexahedron costs about as much as a dozen samples).
  static constexpr double kCellSetupCost = 12.0;

  /// Cut the nx x ny image into up to `count` rectangles of about equal work by recursive
  /// bisection: each rectangle is split across its longer side where the work of the
  /// cells whose footprint centres lie on either side is in proportion to the number of
  /// regions each side receives. A rectangle one pixel thick is not split further, so
  /// fewer regions result when the image has fewer pixels than regions asked for.
  /// `footprints[c]` is cell c's pixel rectangle (empty for cells not integrated).
  void Balance(int nx, int ny, PixelRects footprints, int count);

  /// Work of each pixel of an nx x ny image (j nx + i): every cell's work (footprint pixel
  /// count plus kCellSetupCost) at its footprint's centre pixel. Work maps of several
  /// processes add up to the map of all their cells.
  static HugeVector<double> SplatWork(int nx, int ny, PixelRects footprints);

  /// Balance as above, from a work map (SplatWork), inside the rectangle `within`.
  void BalanceWork(int nx, int ny, const double* work, const PixelRect& within, int count);

  /// Use the given regions (for instance one rank's share of a global partition).
  void SetRegions(const std::vector<PixelRect>& regions) { this->Regions = regions; }
  const std::vector<PixelRect>& GetRegions() const { return this->Regions; }

  /// Work of a rectangle in a work map (the sum over its pixels).
  static double WorkOf(int nx, const double* work, const PixelRect& rect);

  /// Bin every cell into each region its footprint overlaps (CSR lists, cell indices in
  /// increasing order within each region, so per-pixel sums run in the same order
  /// whatever the number of regions).
  void Bin(PixelRects footprints);

  int GetNumberOfRegions() const { return static_cast<int>(this->Regions.size()); }
  const PixelRect& GetRegion(int r) const { return this->Regions[r]; }
  /// Cells of region r: [CellsBegin(r), CellsEnd(r)).
  const std::int64_t* CellsBegin(int r) const { return this->Items.data() + this->Offsets[r]; }
  const std::int64_t* CellsEnd(int r) const { return this->Items.data() + this->Offsets[r + 1]; }
  /// Estimated work of region r (same units as kCellSetupCost).
  double GetWork(int r) const { return this->Work[r]; }

private:
  std::vector<PixelRect> Regions;
  std::vector<double> Work;
  std::vector<std::int64_t> Offsets;
  std::vector<std::int64_t> Items;
};

} // namespace flowimaging
#endif
