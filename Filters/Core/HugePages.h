// HugePages: memory for the large arrays of an update (images, point records, footprints),
// backed by transparent huge pages (2 MiB) where the system offers them on request.
// VTK-free.
//
// Why: an image or a block's point records are tens of megabytes, written afresh on every
// update. With 4 KiB pages each update faults in thousands of pages (on a virtual machine
// each fault is expensive), and the per-cell gathers from the point arrays miss the TLB.
// Linux's "madvise" mode of transparent huge pages (Debian's default) gives 2 MiB pages
// only to ranges that ask. Asking through malloc's memory does not work reliably (malloc
// serves large blocks from reused or heap memory), so blocks of kHugeArrayBytes or more are
// mapped afresh, with huge pages asked for over their 2 MiB-aligned part (the ends keep
// ordinary pages, so no memory is wasted on rounding). Elsewhere (another system, huge
// pages off) the request is a no-op and only the page size differs.
#ifndef flowimaging_HugePages_h
#define flowimaging_HugePages_h

#include <cstddef>
#include <new>
#include <type_traits>
#include <vector>

namespace flowimaging
{

/// Blocks from this size on are mapped afresh and asked to have huge pages (bytes).
constexpr std::size_t kHugeArrayBytes = std::size_t(4) << 20;

/// `bytes` of memory aligned to 64 bytes (contents unspecified; std::bad_alloc when none is
/// left), released by HugeFree: mapped with huge pages from kHugeArrayBytes on, else from
/// operator new. Thread safe.
void* HugeAlloc(std::size_t bytes);
/// Releases a block of HugeAlloc (null: nothing). Its signature is that of a C free
/// function, so arrays that take ownership of a block (VTK's SetArrayFreeFunction) can.
void HugeFree(void* block);

/// Whether `block` is being handed out of its vector (HugeRelease) on this thread: then
/// its allocator does not free it.
bool HugeReleasing(const void* block) noexcept;
/// Marks `block` (null: none) as being handed out on this thread (HugeRelease).
void HugeSetReleasing(const void* block) noexcept;

/// A std::allocator that takes its memory from HugeAlloc.
template <typename T>
struct HugeAllocator
{
  using value_type = T;
  HugeAllocator() = default;
  template <typename U>
  HugeAllocator(const HugeAllocator<U>&) noexcept
  {
  }
  T* allocate(std::size_t n) { return static_cast<T*>(HugeAlloc(n * sizeof(T))); }
  void deallocate(T* p, std::size_t) noexcept
  {
    if (!HugeReleasing(p))
      HugeFree(p);
  }
  template <typename U>
  bool operator==(const HugeAllocator<U>&) const noexcept
  {
    return true;
  }
  template <typename U>
  bool operator!=(const HugeAllocator<U>&) const noexcept
  {
    return false;
  }
};

/// A vector for the large arrays of an update.
template <typename T>
using HugeVector = std::vector<T, HugeAllocator<T>>;

/// Takes the block out of `v`, which is left empty, for an owner that frees it with
/// HugeFree (e.g. a VTK array, through SetArrayFreeFunction): its data, v.size() values
/// (null when v holds no block).
template <typename T>
T* HugeRelease(HugeVector<T>& v)
{
  static_assert(std::is_trivially_destructible<T>::value, "the values outlive the vector");
  if (v.capacity() == 0)
    return nullptr;
  T* data = v.data();
  HugeSetReleasing(data);
  HugeVector<T>().swap(v); // (the temporary's deallocate leaves the block alone)
  HugeSetReleasing(nullptr);
  return data;
}

} // namespace flowimaging
#endif
