// Optics: the instrument models of Documentation/physics.md section 4.
#include "Optics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

using flowimaging::FringeNumber;
using flowimaging::Intensity;
using flowimaging::IntensityScale;
using flowimaging::KnifeEdgeDeflection;
using flowimaging::OpticalMode;
using flowimaging::OpticsSettings;

namespace
{
constexpr double kPi = 3.14159265358979323846;
}

TEST(Optics, FringeNumber)
{
  OpticsSettings o;
  o.Wavelength = 500e-9;
  // Infinite fringe: F = OPD / lambda.
  EXPECT_NEAR(FringeNumber(o, 0.3, -0.2, 1.25e-6), 2.5, 1e-12);
  // Vertical reference fringes: F = 2 eps s / lambda + OPD / lambda.
  o.FringeTilt = 1e-4;
  EXPECT_NEAR(FringeNumber(o, 0.01, 0.5, 1e-6), (2 * 1e-4 * 0.01 + 1e-6) / 500e-9, 1e-9);
  EXPECT_NEAR(FringeNumber(o, 0.01, 0.5, 1e-6), 6.0, 1e-9);
  EXPECT_NEAR(FringeNumber(o, -0.01, 0.5, 0.0), -4.0, 1e-9);
  // Horizontal reference fringes use t.
  o.HorizontalFringes = true;
  EXPECT_NEAR(FringeNumber(o, 0.01, 0.02, 1e-6), (2 * 1e-4 * 0.02 + 1e-6) / 500e-9, 1e-9);
  EXPECT_NEAR(FringeNumber(o, 0.01, 0.02, 1e-6), 10.0, 1e-9);
}

TEST(Optics, InterferogramIsCosSquared)
{
  OpticsSettings o;
  o.Mode = OpticalMode::Interferogram;
  o.Wavelength = 600e-9;
  for (IntensityScale scale : { IntensityScale::Relative, IntensityScale::Physical })
  {
    o.Scale = scale;
    o.FringeTilt = 0.0;
    EXPECT_NEAR(Intensity(o, 0.1, 0.1, 0.0, 1, 1, 1), 1.0, 1e-15);         // F = 0
    EXPECT_NEAR(Intensity(o, 0.1, 0.1, 300e-9, 1, 1, 1), 0.0, 1e-15);      // F = 1/2
    EXPECT_NEAR(Intensity(o, 0.1, 0.1, 600e-9, 1, 1, 1), 1.0, 1e-15);      // F = 1
    EXPECT_NEAR(Intensity(o, 0.1, 0.1, 150e-9, 1, 1, 1), 0.5, 1e-15);      // F = 1/4
    EXPECT_NEAR(Intensity(o, 0.1, 0.1, 100e-9, 1, 1, 1), 0.75, 1e-14);     // F = 1/6
    const double opd = 0.37e-6;
    const double c = std::cos(kPi * opd / o.Wavelength);
    EXPECT_NEAR(Intensity(o, 0, 0, opd, 0, 0, 0), c * c, 1e-14);
    // Finite fringe: a dark fringe where 2 eps s / lambda = 1/2.
    o.FringeTilt = 2e-5;
    const double sDark = 0.5 * o.Wavelength / (2 * o.FringeTilt);
    EXPECT_NEAR(Intensity(o, sDark, 0.3, 0.0, 0, 0, 0), 0.0, 1e-14);
    EXPECT_NEAR(Intensity(o, 2 * sDark, 0.3, 0.0, 0, 0, 0), 1.0, 1e-14);
    o.HorizontalFringes = true;
    EXPECT_NEAR(Intensity(o, 0.3, sDark, 0.0, 0, 0, 0), 0.0, 1e-14);
    EXPECT_NEAR(Intensity(o, sDark, 0.0, 0.0, 0, 0, 0), 1.0, 1e-14);
    o.HorizontalFringes = false;
  }
}

TEST(Optics, KnifeEdgeAngle)
{
  OpticsSettings o;
  const double es = 3e-4, et = -1e-4;
  o.KnifeEdgeAngle = 0.0; // vertical edge: d/ds
  EXPECT_NEAR(KnifeEdgeDeflection(o, es, et), es, 1e-18);
  o.KnifeEdgeAngle = 90.0; // horizontal edge: d/dt
  EXPECT_NEAR(KnifeEdgeDeflection(o, es, et), et, 1e-18);
  o.KnifeEdgeAngle = 45.0;
  EXPECT_NEAR(KnifeEdgeDeflection(o, es, et), (es + et) / std::sqrt(2.0), 1e-18);
  o.KnifeEdgeAngle = 180.0;
  EXPECT_NEAR(KnifeEdgeDeflection(o, es, et), -es, 1e-18);
  o.KnifeEdgeAngle = -30.0;
  EXPECT_NEAR(KnifeEdgeDeflection(o, es, et), std::sqrt(3.0) / 2 * es - 0.5 * et, 1e-18);

  // Relative schlieren is the knife-edge component itself.
  o.Mode = OpticalMode::Schlieren;
  o.Scale = IntensityScale::Relative;
  o.KnifeEdgeAngle = 90.0;
  EXPECT_NEAR(Intensity(o, 0, 0, 1.0, es, et, 5.0), et, 1e-18);
  o.KnifeEdgeAngle = 0.0;
  EXPECT_NEAR(Intensity(o, 0, 0, 1.0, es, et, 5.0), es, 1e-18);
}

TEST(Optics, PhysicalSchlierenClamps)
{
  OpticsSettings o;
  o.Mode = OpticalMode::Schlieren;
  o.Scale = IntensityScale::Physical;
  o.FocalLength = 2.0;
  o.SourceImageHeight = 3e-3;
  o.CutoffHeight = 1e-3;
  o.KnifeEdgeAngle = 0.0;
  ASSERT_TRUE(o.Validate(nullptr));
  // Linear range: 1 + f e / a.
  EXPECT_NEAR(Intensity(o, 0, 0, 0, 0.0, 9.0, 0), 1.0, 1e-15);
  EXPECT_NEAR(Intensity(o, 0, 0, 0, 2.5e-4, 0.0, 0), 1.5, 1e-12);
  EXPECT_NEAR(Intensity(o, 0, 0, 0, -2.5e-4, 0.0, 0), 0.5, 1e-12);
  EXPECT_NEAR(Intensity(o, 0, 0, 0, 9.0e-4, 0.0, 0), 2.8, 1e-12);
  // Upper clamp h / a = 3 (the whole source image passes), lower clamp 0 (fully cut).
  EXPECT_NEAR(Intensity(o, 0, 0, 0, 1.0e-3, 0.0, 0), 3.0, 1e-12);
  EXPECT_EQ(Intensity(o, 0, 0, 0, 5.0e-3, 0.0, 0), 3.0);
  EXPECT_EQ(Intensity(o, 0, 0, 0, -5.0e-4, 0.0, 0), 0.0);
  EXPECT_EQ(Intensity(o, 0, 0, 0, -1.0, 0.0, 0), 0.0);
  // With a horizontal knife edge only eps_t counts.
  o.KnifeEdgeAngle = 90.0;
  EXPECT_NEAR(Intensity(o, 0, 0, 0, 1.0, 2.5e-4, 0), 1.5, 1e-12);
}

TEST(Optics, ShadowgraphAndOpd)
{
  OpticsSettings o;
  o.Mode = OpticalMode::Shadowgraph;
  o.Scale = IntensityScale::Relative;
  EXPECT_EQ(Intensity(o, 0.1, 0.2, 1e-6, 1e-3, 2e-3, -4.5), -4.5);
  o.Scale = IntensityScale::Physical;
  o.ScreenDistance = 0.5;
  EXPECT_NEAR(Intensity(o, 0.1, 0.2, 1e-6, 1e-3, 2e-3, 0.2), 1.0 - 0.5 * 0.2, 1e-15);
  EXPECT_NEAR(Intensity(o, 0.1, 0.2, 1e-6, 1e-3, 2e-3, -0.4), 1.2, 1e-15);
  EXPECT_EQ(Intensity(o, 0.1, 0.2, 1e-6, 1e-3, 2e-3, 0.0), 1.0);

  o.Mode = OpticalMode::OpticalPathDifference;
  for (IntensityScale scale : { IntensityScale::Relative, IntensityScale::Physical })
  {
    o.Scale = scale;
    EXPECT_EQ(Intensity(o, 0.1, 0.2, 1.5e-6, 1e-3, 2e-3, 7.0), 1.5e-6);
  }
}

TEST(Optics, ValidateDefaultsAndRejections)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::string error;
  for (OpticalMode mode : { OpticalMode::Shadowgraph, OpticalMode::Schlieren,
         OpticalMode::Interferogram, OpticalMode::OpticalPathDifference })
    for (IntensityScale scale : { IntensityScale::Relative, IntensityScale::Physical })
    {
      OpticsSettings o;
      o.Mode = mode;
      o.Scale = scale;
      EXPECT_TRUE(o.Validate(&error)) << error;
    }

  auto rejects = [&](const OpticsSettings& o, const char* what) {
    error.clear();
    EXPECT_FALSE(o.Validate(&error)) << what;
    EXPECT_FALSE(error.empty()) << what;
    EXPECT_FALSE(o.Validate(nullptr)) << what;
  };

  OpticsSettings interf;
  interf.Mode = OpticalMode::Interferogram;
  for (double bad : { 0.0, -632.8e-9, nan, inf })
  {
    OpticsSettings o = interf;
    o.Wavelength = bad;
    rejects(o, "wavelength");
  }
  {
    OpticsSettings o = interf;
    o.FringeTilt = nan;
    rejects(o, "fringe tilt");
  }

  OpticsSettings schl;
  schl.Mode = OpticalMode::Schlieren;
  schl.Scale = IntensityScale::Physical;
  for (double bad : { 0.0, -1.0, nan, inf })
  {
    OpticsSettings o = schl;
    o.FocalLength = bad;
    rejects(o, "focal length");
    o = schl;
    o.SourceImageHeight = bad;
    rejects(o, "source image height");
    o = schl;
    o.CutoffHeight = bad;
    rejects(o, "cutoff height");
  }
  {
    OpticsSettings o = schl;
    o.SourceImageHeight = 1e-3;
    o.CutoffHeight = 1.5e-3; // a > h
    rejects(o, "a > h");
    o.KnifeEdgeAngle = nan;
    o.CutoffHeight = 0.5e-3;
    rejects(o, "knife-edge angle");
  }
  {
    // Relative schlieren does not use the optical system.
    OpticsSettings o = schl;
    o.Scale = IntensityScale::Relative;
    o.FocalLength = 0.0;
    o.CutoffHeight = 5.0;
    EXPECT_TRUE(o.Validate(nullptr));
  }

  OpticsSettings shadow;
  shadow.Mode = OpticalMode::Shadowgraph;
  shadow.Scale = IntensityScale::Physical;
  for (double bad : { 0.0, -0.5, nan, inf })
  {
    OpticsSettings o = shadow;
    o.ScreenDistance = bad;
    rejects(o, "screen distance");
    o.Scale = IntensityScale::Relative; // not used by the relative image
    EXPECT_TRUE(o.Validate(nullptr));
  }
}

TEST(Optics, MeasureValidityIsTheLargestHypotOfEveryRay)
{
  // Deflections spread over magnitudes, with near-ties of the largest (equal up to an ulp
  // or two in s^2 + t^2, but not in hypot), and the non-finite cases: the measure equals
  // hypot's maximum over every ray, bit for bit, and the contrast the largest |L lap|.
  std::vector<double> s, t, lap;
  std::uint64_t state = 12345;
  auto uniform = [&state]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) * 0x1.0p-53;
  };
  for (int i = 0; i < 5000; ++i)
  {
    const double m = std::ldexp(uniform(), -int(40 * uniform()));
    const double a = 6.283185307179586 * uniform();
    s.push_back(m * std::cos(a));
    t.push_back(m * std::sin(a));
    lap.push_back((uniform() - 0.5) * 1e3);
  }
  const double big = 0.75;
  for (int k = 0; k < 8; ++k) // near-ties of the largest
  {
    s.push_back(std::nextafter(big, k % 2 ? 1.0 : 0.0) * std::cos(0.1 * k));
    t.push_back(big * std::sin(0.1 * k));
    lap.push_back(0.0);
  }
  auto brute = [](const std::vector<double>& s, const std::vector<double>& t) {
    double m = 0.0;
    for (std::size_t p = 0; p < s.size(); ++p)
      m = std::fmax(m, std::hypot(s[p], t[p]));
    return m;
  };
  double largestLap = 0.0;
  for (double l : lap)
    largestLap = std::fmax(largestLap, std::fabs(2.0 * l));
  const flowimaging::ModelValidity v =
    flowimaging::MeasureValidity(s.size(), s.data(), t.data(), lap.data(), 3.0, 2.0);
  EXPECT_EQ(v.MaxDeflection, brute(s, t));
  EXPECT_EQ(v.MaxDisplacement, brute(s, t) * 3.0);
  EXPECT_EQ(v.MaxShadowgraphContrast, largestLap);
  // An infinite or NaN deflection: hypot's own rules (hypot(NaN, inf) = inf).
  for (double bad : { std::numeric_limits<double>::infinity(), std::nan("") })
  {
    std::vector<double> s2 = s, t2 = t;
    s2[17] = bad;
    t2[17] = std::numeric_limits<double>::infinity();
    const flowimaging::ModelValidity w =
      flowimaging::MeasureValidity(s2.size(), s2.data(), t2.data(), nullptr, 1.0, 0.0);
    EXPECT_EQ(w.MaxDeflection, brute(s2, t2)) << bad;
  }
}
