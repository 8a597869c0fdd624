#include "DisplayRange.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace flowimaging
{
namespace
{
// The k-th smallest (0-based) of the m finite |values[i]|, by radix selection on their bit
// patterns (a non-negative double's bits, read as an unsigned integer, order as its
// value): four passes over the values, each fixing 16 more bits of the answer from a
// histogram of the values that share the bits fixed so far. Exact, like sorting, in a
// histogram's memory instead of a copy of the image.
double SelectMagnitude(std::size_t n, const double* values, std::size_t k)
{
  constexpr int kDigitBits = 16;
  std::vector<std::size_t> counts(std::size_t(1) << kDigitBits);
  std::uint64_t prefix = 0;
  for (int shift = 64 - kDigitBits; shift >= 0; shift -= kDigitBits)
  {
    const int fixed = 64 - kDigitBits - shift; // leading bits of the answer known so far
    const std::uint64_t mask = fixed == 0 ? 0 : ~std::uint64_t(0) << (64 - fixed);
    std::fill(counts.begin(), counts.end(), 0);
    for (std::size_t i = 0; i < n; ++i)
    {
      if (!std::isfinite(values[i]))
        continue;
      const double a = std::abs(values[i]);
      std::uint64_t bits;
      std::memcpy(&bits, &a, sizeof(bits));
      if ((bits & mask) == prefix)
        ++counts[std::size_t(bits >> shift) & (counts.size() - 1)];
    }
    std::size_t digit = 0;
    while (k >= counts[digit])
      k -= counts[digit++];
    prefix |= std::uint64_t(digit) << shift;
  }
  double v;
  std::memcpy(&v, &prefix, sizeof(v));
  return v;
}
} // namespace

std::array<double, 2> DisplayRange(
  std::size_t n, const double* values, OpticalMode mode, IntensityScale scale)
{
  if (mode == OpticalMode::Interferogram || mode == OpticalMode::BackgroundOrientedSchlieren)
    return { 0.0, 1.0 };
  if ((mode == OpticalMode::Schlieren || mode == OpticalMode::Shadowgraph) &&
    scale == IntensityScale::Relative)
  {
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i)
      m += std::isfinite(values[i]) ? 1 : 0;
    if (m == 0)
      return { -1.0, 1.0 };
    const std::size_t k = m * kSymmetricRangeNumerator / kSymmetricRangeDenominator;
    const double a = SelectMagnitude(n, values, k);
    const double v = a > 0.0 ? a : 1.0;
    return { -v, v };
  }
  bool any = false;
  double lo = 0.0, hi = 0.0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double x = values[i];
    if (!std::isfinite(x))
      continue;
    lo = any ? std::min(lo, x) : x;
    hi = any ? std::max(hi, x) : x;
    any = true;
  }
  if (!any)
    return { 0.0, 1.0 };
  return { lo, hi > lo ? hi : lo + 1.0 };
}

} // namespace flowimaging
