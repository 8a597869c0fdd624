// DisplayRange: the colour range rule of Filters/Core/DisplayRange.h against values worked
// out by hand from its definition (v = a[floor(199 m / 200)] of the sorted |values|).
#include "DisplayRange.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using flowimaging::DisplayRange;
using flowimaging::IntensityScale;
using flowimaging::OpticalMode;

namespace
{
using Range = std::array<double, 2>;

Range Of(const std::vector<double>& v, OpticalMode mode,
  IntensityScale scale = IntensityScale::Relative)
{
  return DisplayRange(v.size(), v.data(), mode, scale);
}

// 1, -2, 3, -4, ..., +-n, shuffled: magnitudes 1..n in no particular order.
std::vector<double> AlternatingRamp(int n)
{
  std::vector<double> v;
  for (int i = 1; i <= n; ++i)
    v.push_back(i % 2 ? double(i) : -double(i));
  std::mt19937 random(7);
  std::shuffle(v.begin(), v.end(), random);
  return v;
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
} // namespace

TEST(DisplayRange, SymmetricPercentileIndex)
{
  // m = 400: k = floor(199 * 400 / 200) = 398, a[398] = 399 (not the maximum 400; a 99th
  // percentile would give a[396] = 397, linear interpolation 398.005).
  EXPECT_EQ(Of(AlternatingRamp(400), OpticalMode::Schlieren), (Range{ -399.0, 399.0 }));
  EXPECT_EQ(Of(AlternatingRamp(400), OpticalMode::Shadowgraph), (Range{ -399.0, 399.0 }));
  // m = 2000: k = 1990, a[1990] = 1991. m = 1999: k = floor(1989.005) = 1989, a = 1990.
  EXPECT_EQ(Of(AlternatingRamp(2000), OpticalMode::Schlieren), (Range{ -1991.0, 1991.0 }));
  EXPECT_EQ(Of(AlternatingRamp(1999), OpticalMode::Schlieren), (Range{ -1990.0, 1990.0 }));
  // m = 200: k = 199, the largest magnitude; m <= 200: always the largest.
  EXPECT_EQ(Of(AlternatingRamp(200), OpticalMode::Schlieren), (Range{ -200.0, 200.0 }));
  EXPECT_EQ(Of(AlternatingRamp(201), OpticalMode::Schlieren), (Range{ -200.0, 200.0 }));
  EXPECT_EQ(Of({ -3.0, 0.5, 2.0 }, OpticalMode::Schlieren), (Range{ -3.0, 3.0 }));
  EXPECT_EQ(Of({ -0.25 }, OpticalMode::Shadowgraph), (Range{ -0.25, 0.25 }));
}

TEST(DisplayRange, SymmetricRangeOfMostlyZeroImage)
{
  // 399 zeros and one 5: k = 398 picks a zero, so v falls back to 1.
  std::vector<double> v(400, 0.0);
  v[123] = 5.0;
  EXPECT_EQ(Of(v, OpticalMode::Schlieren), (Range{ -1.0, 1.0 }));
  // 397 zeros and three 5s: a[398] = 5.
  v[7] = -5.0;
  v[300] = 5.0;
  EXPECT_EQ(Of(v, OpticalMode::Schlieren), (Range{ -5.0, 5.0 }));
}

TEST(DisplayRange, AllZeroAndEmptyImages)
{
  const std::vector<double> zeros(48 * 40, 0.0);
  EXPECT_EQ(Of(zeros, OpticalMode::Schlieren), (Range{ -1.0, 1.0 }));
  EXPECT_EQ(Of(zeros, OpticalMode::Shadowgraph), (Range{ -1.0, 1.0 }));
  EXPECT_EQ(Of(zeros, OpticalMode::OpticalPathDifference), (Range{ 0.0, 1.0 }));
  EXPECT_EQ(Of(zeros, OpticalMode::Interferogram), (Range{ 0.0, 1.0 }));
  EXPECT_EQ(Of({}, OpticalMode::Schlieren), (Range{ -1.0, 1.0 }));
  EXPECT_EQ(Of({}, OpticalMode::OpticalPathDifference), (Range{ 0.0, 1.0 }));
}

TEST(DisplayRange, InterferogramIsZeroToOne)
{
  for (IntensityScale scale : { IntensityScale::Relative, IntensityScale::Physical })
  {
    EXPECT_EQ(Of({ 0.2, 0.7, 0.9 }, OpticalMode::Interferogram, scale), (Range{ 0.0, 1.0 }));
    EXPECT_EQ(Of({ -3.0, 8.0 }, OpticalMode::Interferogram, scale), (Range{ 0.0, 1.0 }));
  }
}

TEST(DisplayRange, DataRangeOtherwise)
{
  const std::vector<double> v = { 1.25, 0.5, 3.0, 0.75, 2.0 };
  EXPECT_EQ(Of(v, OpticalMode::OpticalPathDifference), (Range{ 0.5, 3.0 }));
  EXPECT_EQ(Of(v, OpticalMode::OpticalPathDifference, IntensityScale::Physical),
    (Range{ 0.5, 3.0 }));
  EXPECT_EQ(Of(v, OpticalMode::Schlieren, IntensityScale::Physical), (Range{ 0.5, 3.0 }));
  EXPECT_EQ(Of(v, OpticalMode::Shadowgraph, IntensityScale::Physical), (Range{ 0.5, 3.0 }));
  // Physical scale: no symmetric range, even for signed values.
  EXPECT_EQ(Of({ -2.0, 1.0 }, OpticalMode::Schlieren, IntensityScale::Physical),
    (Range{ -2.0, 1.0 }));
}

TEST(DisplayRange, FlatDataRange)
{
  const std::vector<double> flat(12, 2.5);
  EXPECT_EQ(Of(flat, OpticalMode::OpticalPathDifference), (Range{ 2.5, 3.5 }));
  EXPECT_EQ(Of(std::vector<double>(6, 1.0), OpticalMode::Schlieren, IntensityScale::Physical),
    (Range{ 1.0, 2.0 }));
  EXPECT_EQ(Of({ -4.0 }, OpticalMode::Shadowgraph, IntensityScale::Physical),
    (Range{ -4.0, -3.0 }));
}

TEST(DisplayRange, NonFiniteValuesAreLeftOut)
{
  // Finite magnitudes 1, 2, 3 (m = 3, k = 2): v = 3, whatever NaN and inf would sort as.
  const std::vector<double> v = { kNaN, 1.0, kInf, -2.0, -kInf, 3.0 };
  EXPECT_EQ(Of(v, OpticalMode::Schlieren), (Range{ -3.0, 3.0 }));
  EXPECT_EQ(Of(v, OpticalMode::OpticalPathDifference), (Range{ -2.0, 3.0 }));
  const std::vector<double> none = { kNaN, kInf, -kInf };
  EXPECT_EQ(Of(none, OpticalMode::Shadowgraph), (Range{ -1.0, 1.0 }));
  EXPECT_EQ(Of(none, OpticalMode::OpticalPathDifference), (Range{ 0.0, 1.0 }));
}

TEST(DisplayRange, LeavesTheValuesAsTheyAre)
{
  const std::vector<double> v = AlternatingRamp(400);
  const std::vector<double> copy = v;
  Of(v, OpticalMode::Schlieren);
  EXPECT_EQ(v, copy);
}

TEST(DisplayRange, SymmetricPercentileOverManyMagnitudes)
{
  // Values spread over many binades (subnormals, -0, tiny and huge ones, repeats) against
  // the order statistic of a sorted copy, computed here.
  std::mt19937 random(11);
  std::uniform_real_distribution<double> mantissa(1.0, 2.0);
  std::uniform_int_distribution<int> exponent(-1074, 1000);
  for (int n : { 1, 7, 200, 201, 1000, 4099 })
  {
    std::vector<double> v;
    for (int i = 0; i < n; ++i)
    {
      const double x = std::ldexp(mantissa(random), exponent(random)) * (i % 3 ? 1.0 : -1.0);
      v.push_back(i % 17 == 5 ? -0.0 : i % 13 == 4 && !v.empty() ? -v.back() : x);
    }
    std::vector<double> sorted;
    for (double x : v)
      sorted.push_back(std::fabs(x));
    std::sort(sorted.begin(), sorted.end());
    const double expected = sorted[sorted.size() * 199 / 200];
    const double want = expected > 0.0 ? expected : 1.0;
    EXPECT_EQ(Of(v, OpticalMode::Schlieren), (Range{ -want, want })) << n;
  }
}
