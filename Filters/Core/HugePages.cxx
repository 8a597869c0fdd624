#include "HugePages.h"

#include <cstdint>

// Mapped blocks where the system maps anonymous memory, except under AddressSanitizer
// (which watches operator new's blocks, not mappings).
#if defined(__linux__) && !defined(__SANITIZE_ADDRESS__)
#include <sys/mman.h>
#define FLOWIMAGING_MAPPED_BLOCKS 1
#endif

namespace flowimaging
{
namespace
{
// Every block starts with a header of kHeader bytes (keeping the data 64-byte aligned):
// the length of the mapping (0: the block came from operator new).
constexpr std::size_t kHeader = 64;
constexpr std::size_t kSmallPage = 4096;
constexpr std::uintptr_t kHugePage = std::uintptr_t(2) << 20;
}

void* HugeAlloc(std::size_t bytes)
{
  if (bytes > ~std::size_t(0) - kHeader - kSmallPage)
    throw std::bad_alloc();
#if defined(FLOWIMAGING_MAPPED_BLOCKS)
  if (bytes >= kHugeArrayBytes)
  {
    // The mapping starts on a 2 MiB boundary (mapped with room to spare, the spare ends
    // unmapped), so that all of it but its last part can take huge pages.
    const std::size_t length = (bytes + kHeader + kSmallPage - 1) & ~(kSmallPage - 1);
    const std::size_t spare = std::size_t(kHugePage) - kSmallPage;
    void* mapped =
      mmap(nullptr, length + spare, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapped == MAP_FAILED)
      throw std::bad_alloc();
    const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(mapped);
    const std::uintptr_t start = (at + kHugePage - 1) & ~(kHugePage - 1);
    const std::size_t head = std::size_t(start - at);
    if (head > 0)
      munmap(mapped, head);
    if (spare > head)
      munmap(reinterpret_cast<void*>(start + length), spare - head);
    void* base = reinterpret_cast<void*>(start);
#if defined(MADV_HUGEPAGE)
    // (A request: where it is refused, ordinary pages remain.)
    const std::size_t huge = length & ~(std::size_t(kHugePage) - 1);
    if (huge > 0)
      madvise(base, huge, MADV_HUGEPAGE);
#endif
    *static_cast<std::size_t*>(base) = length;
    return static_cast<char*>(base) + kHeader;
  }
#endif
  void* base = ::operator new(bytes + kHeader, std::align_val_t(kHeader));
  *static_cast<std::size_t*>(base) = 0;
  return static_cast<char*>(base) + kHeader;
}

namespace
{
thread_local const void* gReleasing = nullptr;
}

bool HugeReleasing(const void* block) noexcept
{
  return block && block == gReleasing;
}

void HugeSetReleasing(const void* block) noexcept
{
  gReleasing = block;
}

void HugeFree(void* block)
{
  if (!block)
    return;
  void* base = static_cast<char*>(block) - kHeader;
  const std::size_t length = *static_cast<std::size_t*>(base);
#if defined(FLOWIMAGING_MAPPED_BLOCKS)
  if (length > 0)
  {
    munmap(base, length);
    return;
  }
#endif
  ::operator delete(base, std::align_val_t(kHeader));
}

} // namespace flowimaging
