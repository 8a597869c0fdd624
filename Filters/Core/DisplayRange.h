// DisplayRange: the colour range an image is shown with. The one definition of the rule:
// the filter writes its result as the field data "DisplayRange"
// (Documentation/interface.md), which the GUI's display defaults on Apply, the Python
// helper flowimaging.display_range/show_image and the batch tool's 8-bit PNGs read.
// VTK-free.
#ifndef flowimaging_DisplayRange_h
#define flowimaging_DisplayRange_h

#include "Optics.h"

#include <array>
#include <cstddef>

namespace flowimaging
{

/// The percentile of |value| that bounds a symmetric range, 99.5, as the fraction
/// 199 / 200 so that the sorted index below is exact integer arithmetic.
constexpr std::size_t kSymmetricRangeNumerator = 199;
constexpr std::size_t kSymmetricRangeDenominator = 200;

/// [lo, hi] for the n image values of `mode` in `scale`:
///
/// - Schlieren and Shadowgraph in the Relative scale: [-v, v], symmetric about 0, with v
///   the 99.5th percentile of |value|, defined as the order statistic
///       v = a[k],  k = floor(199 m / 200)  (0-based, so k <= m - 1),
///   where a[0] <= a[1] <= ... <= a[m - 1] are the m magnitudes |value| sorted ascending
///   (no interpolation between neighbours). v = 1 where that is 0 (an all-zero image) or
///   m = 0.
/// - Interferogram and background-oriented schlieren, either scale: [0, 1], the range of
///   cos^2 and of the background's brightness.
/// - Anything else (the optical path difference; schlieren and shadowgraph in the Physical
///   scale): the data range [min, max], [min, min + 1] where max == min, [0, 1] for m = 0.
///
/// Non-finite values (NaN, +-inf) are left out: m counts the finite values only, so that
/// the result is finite and defined for any input (the filter's images are finite for
/// finite input; the rule does not depend on that).
std::array<double, 2> DisplayRange(
  std::size_t n, const double* values, OpticalMode mode, IntensityScale scale);

} // namespace flowimaging
#endif
