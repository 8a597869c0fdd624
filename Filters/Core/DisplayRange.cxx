#include "DisplayRange.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace flowimaging
{

std::array<double, 2> DisplayRange(
  std::size_t n, const double* values, OpticalMode mode, IntensityScale scale)
{
  if (mode == OpticalMode::Interferogram)
    return { 0.0, 1.0 };
  if ((mode == OpticalMode::Schlieren || mode == OpticalMode::Shadowgraph) &&
    scale == IntensityScale::Relative)
  {
    std::vector<double> magnitudes;
    magnitudes.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(values[i]))
        magnitudes.push_back(std::abs(values[i]));
    if (magnitudes.empty())
      return { -1.0, 1.0 };
    const std::size_t k =
      magnitudes.size() * kSymmetricRangeNumerator / kSymmetricRangeDenominator;
    std::nth_element(magnitudes.begin(), magnitudes.begin() + std::ptrdiff_t(k), magnitudes.end());
    const double v = magnitudes[k] > 0.0 ? magnitudes[k] : 1.0;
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
