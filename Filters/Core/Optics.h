// Optics: from the line integrals of a ray to what the chosen instrument shows
// (Documentation/physics.md section 4; the paper's eqs. 2.1-2.9). VTK-free.
#ifndef flowimaging_Optics_h
#define flowimaging_Optics_h

#include <cstddef>
#include <string>

namespace flowimaging
{

enum class OpticalMode : int
{
  Shadowgraph = 0,
  Schlieren = 1,
  Interferogram = 2,
  OpticalPathDifference = 3,
  BackgroundOrientedSchlieren = 4
};

/// What stops the deflected light in a schlieren system's cutoff plane (Physical scale).
enum class SchlierenCutoff : int
{
  KnifeEdge = 0,    // physics.md section 4: clamp(1 + f eps_theta / a, 0, h / a)
  GradedFilter = 1, // a transmission ramp of width r across the cutoff plane
  ColourFilter = 2  // a circular rainbow filter of radius R_f: hue from the direction
};

enum class IntensityScale : int
{
  Relative = 0, // the paper's proportional integrals
  Physical = 1  // the optical-system models
};

/// The names users see (the filter's enumeration entries and field data): "Shadowgraph",
/// "Schlieren", "Interferogram", "Optical Path Difference", "Background-Oriented
/// Schlieren"; "Relative", "Physical".
const char* OpticalModeName(OpticalMode mode);
const char* IntensityScaleName(IntensityScale scale);

struct OpticsSettings
{
  OpticalMode Mode = OpticalMode::Schlieren;
  IntensityScale Scale = IntensityScale::Relative;
  double Wavelength = 632.8e-9;   // lambda, m
  double FringeTilt = 0.0;        // epsilon, rad (0 = infinite fringe)
  bool HorizontalFringes = false; // 2 epsilon t instead of 2 epsilon s
  double KnifeEdgeAngle = 0.0;    // theta, degrees (0 = vertical edge, d/ds)
  double ScreenDistance = 1.0;    // L, m (shadowgraph, physical)
  double FocalLength = 1.0;       // f, m (schlieren, physical)
  double SourceImageHeight = 2e-3; // h, m (schlieren, physical)
  double CutoffHeight = 1e-3;     // a, m: source-image height left uncut (schlieren, physical)
  SchlierenCutoff Cutoff = SchlierenCutoff::KnifeEdge;
  double GradedFilterWidth = 2e-3;  // r, m: the graded filter's ramp (schlieren, physical)
  double ColourFilterRadius = 1e-3; // R_f, m: the rainbow filter's radius (colour schlieren)

  /// False (with a message) for settings the chosen mode cannot use: non-positive or
  /// non-finite wavelength, screen distance, focal length, heights, or a > h.
  bool Validate(std::string* error) const;
};

/// Interferometry, eq. (2.6): F = 2 eps s / lambda + OPD / lambda (2 eps t for horizontal
/// reference fringes); (s, t) is the ray's position on the image plane, m.
double FringeNumber(const OpticsSettings& o, double s, double t, double opd);

/// Knife-edge component of the deflection: eps_theta = cos(theta) eps_s + sin(theta) eps_t.
double KnifeEdgeDeflection(const OpticsSettings& o, double epsS, double epsT);

/// The pixel value of the chosen mode and scale:
///  interferogram  cos^2(pi F) (both scales);
///  schlieren      relative eps_theta (rad); physical clamp(1 + f eps_theta / a, 0, h / a)
///                 (knife edge), the graded filter's 2 tau(f eps_theta) (RayMapping.h), or
///                 with the colour filter (both scales) the luminance of SchlierenColour;
///  shadowgraph    relative lap OPD (1/m); physical 1 - L lap OPD;
///  OPD            OPD (m, both scales).
double Intensity(const OpticsSettings& o, double s, double t, double opd, double epsS,
  double epsT, double laplacian);

/// Interferogram aliasing: the fraction of pixels of an (nxs/k) x (nys/k) image, sampled by
/// k x k sub-rays each (fringe numbers F on the nxs x nys ray grid, row-major), where the
/// fringes are finer than two samples: |F| changes by more than 1/2 between neighbouring
/// rays along s or t (Nyquist). Supersampling (larger k) lowers it.
/// The colour filter's RGB in [0, 1] for deflections eps_s, eps_t (rad): the rainbow of
/// RayMapping.h at the source image's displacement f (tan eps_s, tan eps_t); white for
/// undisturbed light.
void SchlierenColour(const OpticsSettings& o, double epsS, double epsT, double rgb[3]);
/// Rec. 709 luminance 0.2126 R + 0.7152 G + 0.0722 B: what a monochrome camera records.
double Luminance(const double rgb[3]);
double AliasedPixelFraction(int nxs, int nys, int k, const double* fringe);

/// What the straight-ray and linear-shadowgraph models assume, measured on an image:
/// MaxDeflection = max |eps| (rad); MaxDisplacement = MaxDeflection x depth, the lateral
/// drift of a ray inside the object (same length unit as depth); MaxShadowgraphContrast =
/// max |L lap OPD| (physical shadowgraph valid while << 1).
struct ModelValidity
{
  double MaxDeflection = 0.0;
  double MaxDisplacement = 0.0;
  double MaxShadowgraphContrast = 0.0;
};
ModelValidity MeasureValidity(std::size_t rays, const double* epsS, const double* epsT,
  const double* laplacian, double depth, double screenDistance);

} // namespace flowimaging
#endif
