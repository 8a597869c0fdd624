#include "Optics.h"

#include "Numerics.h"
#include "RayMapping.h"

#include <algorithm>
#include <cmath>

namespace flowimaging
{

const char* OpticalModeName(OpticalMode mode)
{
  switch (mode)
  {
    case OpticalMode::Shadowgraph:
      return "Shadowgraph";
    case OpticalMode::Schlieren:
      return "Schlieren";
    case OpticalMode::Interferogram:
      return "Interferogram";
    case OpticalMode::BackgroundOrientedSchlieren:
      return "Background-Oriented Schlieren";
    case OpticalMode::OpticalPathDifference:
      break;
  }
  return "Optical Path Difference";
}

const char* IntensityScaleName(IntensityScale scale)
{
  return scale == IntensityScale::Physical ? "Physical" : "Relative";
}
namespace
{
constexpr double kPi = 3.14159265358979323846;
bool PositiveFinite(double x)
{
  return x > 0.0 && std::isfinite(x);
}
}

bool OpticsSettings::Validate(std::string* error) const
{
  auto fail = [error](const char* message) {
    if (error)
      *error = message;
    return false;
  };
  if (this->Mode == OpticalMode::Interferogram)
  {
    if (!PositiveFinite(this->Wavelength))
      return fail("wavelength must be positive and finite (m)");
    if (!std::isfinite(this->FringeTilt))
      return fail("fringe tilt must be finite (rad)");
  }
  if (this->Mode == OpticalMode::Schlieren)
  {
    if (!std::isfinite(this->KnifeEdgeAngle))
      return fail("knife-edge angle must be finite (degrees)");
    if (this->Scale == IntensityScale::Physical)
    {
      if (!PositiveFinite(this->FocalLength))
        return fail("focal length must be positive and finite (m)");
      if (!PositiveFinite(this->SourceImageHeight))
        return fail("source image height must be positive and finite (m)");
      if (!PositiveFinite(this->CutoffHeight) || this->CutoffHeight > this->SourceImageHeight)
        return fail("cutoff height (uncut source image height) must be in (0, source image height]");
      if (this->Cutoff == SchlierenCutoff::GradedFilter && !PositiveFinite(this->GradedFilterWidth))
        return fail("graded filter width must be positive and finite (m)");
    }
    if (this->Cutoff == SchlierenCutoff::ColourFilter)
    {
      if (!PositiveFinite(this->FocalLength))
        return fail("focal length must be positive and finite (m)");
      if (!PositiveFinite(this->ColourFilterRadius))
        return fail("colour filter radius must be positive and finite (m)");
    }
  }
  if (this->Mode == OpticalMode::Shadowgraph && this->Scale == IntensityScale::Physical &&
    !PositiveFinite(this->ScreenDistance))
    return fail("screen distance must be positive and finite (m)");
  return true;
}

double FringeNumber(const OpticsSettings& o, double s, double t, double opd)
{
  const double x = o.HorizontalFringes ? t : s;
  return (2.0 * o.FringeTilt * x + opd) / o.Wavelength;
}

double KnifeEdgeDeflection(const OpticsSettings& o, double epsS, double epsT)
{
  const double theta = o.KnifeEdgeAngle * kPi / 180.0;
  return std::cos(theta) * epsS + std::sin(theta) * epsT;
}

double Intensity(const OpticsSettings& o, double s, double t, double opd, double epsS,
  double epsT, double laplacian)
{
  switch (o.Mode)
  {
    case OpticalMode::Interferogram:
    {
      // eq. (2.4): I ~ cos^2(pi F)
      const double c = std::cos(kPi * FringeNumber(o, s, t, opd));
      return c * c;
    }
    case OpticalMode::Schlieren:
    {
      if (o.Cutoff == SchlierenCutoff::ColourFilter)
      {
        double rgb[3];
        SchlierenColour(o, epsS, epsT, rgb);
        return Luminance(rgb);
      }
      const double e = KnifeEdgeDeflection(o, epsS, epsT);
      if (o.Scale == IntensityScale::Relative)
        return e; // eqs. (2.2)-(2.3)
      // The deflection moves the source image by f e across the cutoff.
      if (o.Cutoff == SchlierenCutoff::GradedFilter)
        return GradedFilterWeightOfDisplacement(
          o.FocalLength * e, o.GradedFilterWidth, o.SourceImageHeight);
      return std::clamp(
        1.0 + o.FocalLength * e / o.CutoffHeight, 0.0, o.SourceImageHeight / o.CutoffHeight);
    }
    case OpticalMode::Shadowgraph:
      // eq. (2.1); physical: linear shadowgraph, valid while |L lap OPD| << 1
      return o.Scale == IntensityScale::Relative ? laplacian : 1.0 - o.ScreenDistance * laplacian;
    case OpticalMode::BackgroundOrientedSchlieren: // (the background's image: the filter's)
    case OpticalMode::OpticalPathDifference:
      return opd;
  }
  return opd;
}

void SchlierenColour(const OpticsSettings& o, double epsS, double epsT, double rgb[3])
{
  RainbowColour(o.FocalLength * std::tan(epsS), o.FocalLength * std::tan(epsT),
    o.ColourFilterRadius, rgb);
}

double Luminance(const double rgb[3])
{
  return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

double AliasedPixelFraction(int nxs, int nys, int k, const double* fringe)
{
  const int nx = nxs / k, ny = nys / k;
  if (nx <= 0 || ny <= 0)
    return 0.0;
  std::size_t aliased = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
    {
      // Neighbouring rays of this pixel's sub-rays (and the next pixel's first one).
      bool bad = false;
      for (int b = 0; b < k && !bad; ++b)
        for (int a = 0; a < k && !bad; ++a)
        {
          const int si = i * k + a, sj = j * k + b;
          const double f = fringe[std::size_t(sj) * nxs + si];
          if (si + 1 < nxs && std::fabs(fringe[std::size_t(sj) * nxs + si + 1] - f) > 0.5)
            bad = true;
          if (sj + 1 < nys && std::fabs(fringe[std::size_t(sj + 1) * nxs + si] - f) > 0.5)
            bad = true;
        }
      aliased += bad ? 1 : 0;
    }
  return double(aliased) / (double(nx) * ny);
}

ModelValidity MeasureValidity(std::size_t rays, const double* epsS, const double* epsT,
  const double* laplacian, double depth, double screenDistance)
{
  ModelValidity v;
  if (epsS && epsT)
  {
    // max hypot(s, t), with hypot (a library call) only where s^2 + t^2 lies within its
    // rounding (a few eps) of the largest sum of squares: no other ray can hold the
    // maximum, so it is the very value of hypot over every ray. Where a value is not
    // finite, hypot over every ray (its rules for infinities and NaN).
    double largest = 0.0;
    bool finite = true;
    for (std::size_t p = 0; p < rays; ++p)
    {
      const double q = epsS[p] * epsS[p] + epsT[p] * epsT[p];
      largest = q > largest ? q : largest;
      finite = finite && std::isfinite(epsS[p]) && std::isfinite(epsT[p]);
    }
    const double floor = finite ? largest * (1.0 - 16.0 * kEps) : 0.0;
    for (std::size_t p = 0; p < rays; ++p)
      if (!finite || epsS[p] * epsS[p] + epsT[p] * epsT[p] >= floor)
        v.MaxDeflection = std::fmax(v.MaxDeflection, std::hypot(epsS[p], epsT[p]));
  }
  if (laplacian)
    for (std::size_t p = 0; p < rays; ++p)
      v.MaxShadowgraphContrast =
        std::fmax(v.MaxShadowgraphContrast, std::fabs(screenDistance * laplacian[p]));
  v.MaxDisplacement = v.MaxDeflection * depth;
  return v;
}

} // namespace flowimaging
