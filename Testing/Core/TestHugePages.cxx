// HugePages: the large arrays' allocator (HugeAlloc, HugeFree, HugeVector).
#include "HugePages.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

using flowimaging::HugeAlloc;
using flowimaging::HugeFree;
using flowimaging::HugeVector;
using flowimaging::kHugeArrayBytes;

TEST(HugePages, BlocksOfEverySizeHoldWhatIsWrittenAndAreAligned)
{
  // Small blocks (operator new) and large ones (mapped), either side of the threshold and
  // not multiples of a page: 64-byte aligned, every byte writable and read back.
  for (std::size_t bytes : { std::size_t(1), std::size_t(4096), kHugeArrayBytes - 8,
         kHugeArrayBytes, kHugeArrayBytes + 12345, 3 * kHugeArrayBytes + 7 })
  {
    auto* block = static_cast<unsigned char*>(HugeAlloc(bytes));
    ASSERT_NE(block, nullptr) << bytes;
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(block) % 64, 0u) << bytes;
    for (std::size_t i = 0; i < bytes; ++i)
      block[i] = static_cast<unsigned char>(i * 7 + 3);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < bytes; ++i)
      wrong += block[i] != static_cast<unsigned char>(i * 7 + 3);
    EXPECT_EQ(wrong, 0u) << bytes;
    HugeFree(block);
  }
  HugeFree(nullptr); // (nothing)
}

TEST(HugePages, HugeVectorBehavesAsAVector)
{
  // A large vector filled, grown, copied and moved holds the values a std::vector holds.
  const std::size_t n = kHugeArrayBytes / sizeof(double) + 1001;
  HugeVector<double> v(n, 0.5);
  std::vector<double> reference(n, 0.5);
  std::iota(v.begin() + 10, v.end(), 1.0);
  std::iota(reference.begin() + 10, reference.end(), 1.0);
  v.resize(2 * n, -1.0);
  reference.resize(2 * n, -1.0);
  HugeVector<double> copy(v);
  HugeVector<double> moved(std::move(copy));
  ASSERT_EQ(moved.size(), reference.size());
  EXPECT_TRUE(std::equal(moved.begin(), moved.end(), reference.begin()));
  moved = HugeVector<double>(); // released
  EXPECT_TRUE(moved.empty());
  EXPECT_TRUE(std::equal(v.begin(), v.end(), reference.begin()));
}
