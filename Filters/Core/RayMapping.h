// RayMapping: images formed from where rays land and how they leave the object: the
// irradiance of a refracted ray map (shadowgraphs with crossed rays and caustics), the
// per-ray cutoffs of schlieren systems (knife edge, graded filter, colour filter), and
// synthetic background-oriented schlieren (BOS). VTK-free, MPI-free; raw arrays in and out.
// Sign conventions and the small-angle models are those of Documentation/physics.md
// sections 1, 4, 12 and 13 (light travels along -z of the view coordinates (s, t, z)).
//
// 1. Irradiance by splatting the ray map (IrradianceSplatter)
// -----------------------------------------------------------
// A lattice of Na x Nb rays enters the image plane on a regular grid, spacing (DS, DT);
// ray (a, b) lands at (X, Y) on the target plane. Each lattice cell (a, b)-(a+1, b+1) is
// split by the FIXED diagonal (a, b)-(a+1, b+1) into the triangles
//   T0 = (a, b), (a+1, b), (a+1, b+1)   and   T1 = (a, b), (a+1, b+1), (a, b+1),
// numbered 2 c and 2 c + 1, c = b (Na - 1) + a (the "lattice order"). A triangle's light
// is spread uniformly over its image, the triangle of its three landing points, whatever
// the image's orientation: the map is affine on the triangle, so the irradiance there is
// (source area / image area) = |Jacobian|^-1, and folded triangles (crossed rays) add
// their light like any other; a caustic is the sum of the folds' contributions.
//
// Units: light is counted in the light of one pixel's area of undisturbed beam, so a
// pixel's value is directly I / I0 (1 where nothing is disturbed). With pixel size
// DX = W / nx, DY = H / ny, triangle T with vertex weights w0, w1, w2 carries
//
//   L(T) = (DS DT / 2) / (DX DY) x (w0 + w1 + w2) / 3,
//
// the weight being interpolated linearly over the triangle (barycentric coordinates of
// the source triangle, the same at the image points). Pixel P receives
//
//   L(T, P) = (DS DT / (DX DY)) x integral of w du dv over {(u, v) in T_ref : (x, y) in P},
//
// T_ref = {u, v >= 0, u + v <= 1} the reference triangle (vertex 0 at (0, 0), 1 at
// (1, 0), 2 at (0, 1); DS DT du dv is the source area), x, y and w the affine
// interpolants of the vertices' X, Y and weights. This is the exact area of overlap of the image
// triangle with the pixel, divided by the image triangle's area, computed without ever
// dividing by that area: the triangle is clipped to the pixel rows, then each row piece to
// the pixel columns (Sutherland-Hodgman against axis-aligned lines, the polygon carrying
// its vertices' (u, v, x, y); the cut vertex gets the line's coordinate exactly), and a
// piece's share is its reference area and first moments (shoelace). Degenerate images are
// therefore exact too, with no special case and no tolerance:
//  - a triangle collapsed to a segment (rank-1 map) puts its light on the pixels along
//    the segment with the exact projected (tent-shaped) density of a uniform triangle;
//  - a triangle collapsed to a point (a perfect focus, rank 0) puts all its light in the
//    pixel containing the point.
// Tie rule: pixel (i, j) is the half-open box [s_i, s_i+1) x [t_j, t_j+1),
// s_i = -W/2 + i DX, t_j = -H/2 + j DY; a point exactly on a pixel line belongs to the
// pixel above / right of it, so light focused exactly on the top or right edge of the
// image (t = H/2 or s = W/2) is Outside. (Only measure-zero sets and exact foci feel it.)
//
// Conservation: Source = sum over triangles of L(T) (in lattice order); every triangle's
// pieces partition its reference triangle, so Inside + Outside = Source to rounding,
// independently of the map (random, folded, degenerate). Outside = light landing outside
// the W x H image, plus the light of triangles with a non-finite landing coordinate (not
// deposited anywhere). Triangles whose three weights are all 0 (lost rays) are skipped.
//
// Determinism and threads: the work is split into GetNumberOfTasks() fixed tasks, task b
// owning the pixel rows [RowsPerTask b, RowsPerTask (b + 1)) (and, for the first and last
// tasks, the light below and above the image). The constructor bins the triangles by the
// tasks their row range meets (a counting sort in lattice order, O(triangles), serial);
// each task visits its triangles in lattice order and deposits only into its own rows,
// so every pixel receives its contributions in one fixed order and the image is bitwise
// independent of how the tasks are distributed over threads. Each task keeps its own
// Inside/Outside sums; GetTotals adds them in task order (deterministic as well). The
// totals are compensated (Neumaier) sums, so Source - Inside - Outside measures the
// partition of the triangles (~1e-16 relative), not the accumulation of millions of terms;
// the pixels themselves are plain sums (a pixel of n terms is exact to ~n eps).
// A triangle meeting more than LongSpanTasks tasks is kept in one shared list merged
// into every task (bounded memory for scrambled maps, at the cost of a row-range test per
// task for each such triangle).
//
// Cost: O(triangles + pieces), a piece being a (triangle, pixel) overlap; a triangle
// inside one pixel is deposited whole, without clipping. Memory: 4 bytes per (triangle,
// task met) and per long triangle, 4 more per triangle while the constructor runs, plus
// the caller's arrays. Measured once, single-threaded (Release, -O3, the 2-core
// development machine), 1024 x 1024 image, k = 1 (2.1 M triangles): binning (the
// constructor, serial) ~25 ns per triangle; splatting ~26 ns per triangle for the
// undisturbed map and ~120 ns for a strongly folded one (X = s + 0.15 sin(7 s + 3 t),
// Y = t + 0.15 cos(5 t - 4 s) on a 2 x 2 image: crossed rays everywhere, peak I/I0 ~ 68).
// A scrambled map costs in proportion to the pixels its triangles cover.
//
// Limits: fewer than 2^32 triangles (a lattice below ~46341^2 rays); the weights are
// interpolated linearly, so a cutoff weight that saturates (a knife edge's clamp) is
// resolved to the lattice's spacing, not to the clamp's exact line; landing points are on
// one target plane (the caller propagates rays to it).
//
// 2. Schlieren cutoffs from exit directions (free functions)
// ----------------------------------------------------------
// A ray leaving the object with unit direction (dx, dy, dz), dz < 0 (towards the optics),
// has the deflection angles
//
//   eps_s = atan2(dx, -dz),   eps_t = atan2(dy, -dz)
//
// (the angles of the direction's projections on the (s, z) and (t, z) planes; eps_s ~ dx
// for small angles, positive towards +s, i.e. towards higher n as in physics.md section
// 4). An ideal (distortion-free) lens or mirror of focal length f focuses a parallel
// bundle of that direction at the point of its focal (cutoff) plane
//
//   delta = f (tan eps_s, tan eps_t) = f (dx, dy) / (-dz),
//
// the displacement of the source image; delta = f eps to first order, physics.md's model.
// The cutoffs act on delta (component across an edge at angle theta:
// delta_theta = cos(theta) delta_s + sin(theta) delta_t), giving per-ray weights (1 for
// undisturbed light) or colours for the splatter. A ray with dz >= 0 or a non-finite
// direction does not reach the optics: weight 0, colour black.
//  - Knife edge (the source image a uniform strip of height h, a height a uncut):
//      w = clamp(1 + delta_theta / a, 0, h / a)            (physics.md section 4).
//  - Graded filter: a transmission ramp of width r across the cutoff plane,
//      T(x) = clamp(1/2 + x / r, 0, 1),
//    the undisturbed source image (uniform strip of height h) centred on the ramp's
//    mid-point; the transmitted fraction tau(delta) = (1/h) int_{delta-h/2}^{delta+h/2} T,
//    and w = tau(delta_theta) / tau(0) = 2 tau. Closed form with G the primitive of T,
//    G(x) = 0 (x <= -r/2), (x + r/2)^2 / (2 r) (|x| < r/2), x (x >= r/2):
//      tau = (G(delta + h/2) - G(delta - h/2)) / h.
//    Limits: w = 0 for delta_theta <= -(r + h)/2, 2 for >= (r + h)/2; w = 1 + 2 delta/r
//    exactly while the whole strip lies on the ramp (|delta| <= (r - h)/2, r >= h);
//    for r = h, w = 1 + 2 d/h - d^2/h^2 sign(d) for |d| <= h; w(d) + w(-d) = 2.
//  - Colour (rainbow) filter, circular, radius R_f: hue from the direction of delta,
//    H = atan2(delta_t, delta_s) in [0, 360) degrees (0 = red at +s, 120 = green,
//    240 = blue, counter-clockwise, continuous around the circle), saturation
//    S = min(|delta| / R_f, 1), value V = 1 (undisturbed light white). The source image
//    is taken as a point (its finite size does not blur the colours). HSV -> RGB:
//      C = V S, H' = H / 60, X = C (1 - |H' mod 2 - 1|), m = V - C,
//      (R, G, B) = m + (C, X, 0), (X, C, 0), (0, C, X), (0, X, C), (X, 0, C), (C, 0, X)
//      for H' in [0,1), [1,2), [2,3), [3,4), [4,5), [5,6).
//    A colour image is the splat of the three channels as weights in one pass (the
//    splatter's channel constructor): the geometry is computed once for all channels.
//
// 3. Synthetic background-oriented schlieren (BOS)
// ------------------------------------------------
// Pattern (BackgroundPattern): random dots on the background plane, coordinates (p, q)
// of that plane (length). The plane is cut into square cells of side L_c = 3 D / 2 on a
// fixed lattice anchored at (0, 0); cell (i, j) holds N ~ Poisson(rho L_c^2) dots at
// uniform positions, all drawn from a counter-based hash (SplitMix64 finaliser chain) of
// (seed, i, j, index): the pattern is a pure function of the point, independent of the
// image, its size, the threads and the order of evaluation. Each dot is a Gaussian of
// 1/e^2 diameter D (value exp(-8 r^2 / D^2), truncated at r = 3 D / 2 where it is
// exp(-18) ~ 1.5e-8); its integral, the "dot area", is A_d = pi D^2 / 8. The pattern is
// the sum of the dots clipped to [0, 1]; the unclipped sum has mean rho A_d (1 - e^-18)
// for dot density rho (dots per unit area).
//
// Picture (BackgroundImage, SampleBackgroundImage): instead of the dots, a picture of
// w x h pixels of brightness (luminance in [0, 1]) spread over S_p x S_q (length) of the
// background plane, centred on (0, 0), column i along +p, row j along +q (row 0 at the
// bottom, as in VTK's images). Pixel (i, j) covers [-S_p/2 + i S_p/w, -S_p/2 + (i+1) S_p/w)
// x (the same along q), its value sitting at its centre, pixel coordinates
//   u = (p + S_p/2) w / S_p - 1/2,   v = (q + S_q/2) h / S_q - 1/2
// (pixel (i, j)'s centre at (u, v) = (i, j)). The brightness at (p, q) is the bilinear
// interpolant of the four pixels around (u, v), u and v clamped to [0, w - 1] x [0, h - 1]
// (the outer half pixel repeats the border pixels, as textures clamp to the edge); it is
// exact for a picture linear in i and j between the outer pixels' centres. Outside the
// picture's rectangle, |p| > S_p/2 or |q| > S_q/2 (its edges belong to it), and at
// non-finite points the brightness is 0 (black).
//
// Camera and displacement (BOSGeometry): a pinhole (or the centre of a thin lens) at
// distance Z_A in front of the object plane (the image plane, z = 0), the background at
// Z_D behind it. The camera ray through object-plane point x = (s, t) meets the
// background at x / M without the object, M = Z_A / (Z_A + Z_D) being the magnification
// of background lengths into object-plane lengths; the object deflects it by eps, taken
// at the object plane, changing its slope by tan eps (paraxial), so it meets the
// background at
//
//   P(x) = x / M + Z_D tan(eps(x)).
//
// The distorted image is D(x) = B(P(x)) and the reference R(x) = B(x / M): for a uniform
// deflection D(x) = R(x - Delta) with the apparent displacement of the pattern
//
//   Delta = -M Z_D tan(eps) = -Z_A Z_D tan(eps) / (Z_A + Z_D)   (object-plane length),
//
// (a background seen through a prism moves towards its apex, away from higher n). In
// output pixels of the object-plane grid: Delta_i = Delta_s / DX, Delta_j = Delta_t / DY.
// On the sensor of a lens of focal length f focused on the background (image distance
// b = f (Z_A + Z_D) / (Z_A + Z_D - f), object-plane magnification b / Z_A) this is the
// standard BOS relation |Delta_sensor| = f Z_D tan(eps) / (Z_A + Z_D - f). Rendering:
// each output pixel is the mean of the pattern (or the picture) at the caller's k x k
// sub-pixel samples (BOSBackgroundPositions builds them at the sub-pixel centres). Not
// modelled: the blur of the background by the lens aperture (depth of field), the finite
// dot of the pattern being out of focus, and the perspective of the deflection's position
// inside the object.
#ifndef flowimaging_RayMapping_h
#define flowimaging_RayMapping_h

#include "HugePages.h"
#include "Optics.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace flowimaging
{

/// A lattice of Na x Nb rays, node (a, b) at b * Na + a, entering on a regular grid of the
/// image plane with spacing (DS, DT): the nodes are the corners of the pixels' sub-cells
/// (Na = nx k + 1, Nb = ny k + 1 for supersampling k, node (a, b) entering at
/// s = -W/2 + a DS, t = -H/2 + b DT), so the lattice's cells tile the image. X, Y: where
/// each ray lands on the target plane, in image-plane coordinates (s, t) of the same image
/// (centred, units of length). Weight: the fraction of each ray's light that passes the
/// optical system (1 without a cutoff; 0 for a lost ray), interpolated linearly over each
/// lattice triangle; null means 1 everywhere.
struct RayLattice
{
  int Na = 0, Nb = 0;
  double DS = 0.0, DT = 0.0;
  const double* X = nullptr;
  const double* Y = nullptr;
  const double* Weight = nullptr;
};

/// Light bookkeeping of one splat, in units of the light of one pixel's area.
struct SplatTotals
{
  double Source = 0.0;  // light the lattice carries (after the weights)
  double Inside = 0.0;  // light deposited on the image's pixels
  double Outside = 0.0; // light landing outside the image
};

/// The irradiance of a ray map (section 1 above).
class IrradianceSplatter
{
public:
  /// Pixel rows per task, and the number of tasks beyond which a triangle goes to the
  /// shared list of long triangles.
  static constexpr int RowsPerTask = 8;
  static constexpr int LongSpanTasks = 4;

  /// The target image: width x height (length), nx x ny pixels, centred on (0, 0) as the
  /// ImagePlane's pixels are. Bins the triangles (serial, O(triangles)). Without a valid
  /// image (nx, ny >= 1, W, H positive and finite) there are no tasks; without triangles
  /// (Na or Nb < 2, X or Y null, or 2 (Na-1)(Nb-1) >= 2^32) the lattice carries no light.
  /// The lattice's arrays must outlive the splatter (they are read again by the tasks).
  IrradianceSplatter(const RayLattice& lattice, double width, double height, int nx, int ny);

  /// Several weights per ray splatted in one pass (e.g. the R, G, B of colour schlieren):
  /// channelWeights[c] (Na Nb values, or null for 1) replaces lattice.Weight, which is
  /// ignored; channels >= 1.
  IrradianceSplatter(const RayLattice& lattice, int channels, const double* const* channelWeights,
    double width, double height, int nx, int ny);

  /// Work is split into a fixed number of tasks (independent of the threads), each
  /// writing its own pixels: call SplatTasks over [0, GetNumberOfTasks()) in any ranges
  /// from any threads, each task once. irradiance: nx * ny values I / I0 (1 where the
  /// light is undisturbed), zeroed by the caller before; pixel (i, j) at j * nx + i.
  int GetNumberOfTasks() const;
  void SplatTasks(int begin, int end, double* irradiance) const;
  /// The same for every channel: images[c] is channel c's nx * ny image (null: channel c
  /// is skipped, and its Inside / Outside not kept). SplatTasks is this with channel 0
  /// only. Running a task twice adds its light twice to the image.
  void SplatChannelTasks(int begin, int end, double* const* images) const;

  /// After all tasks: the light totals (of channel 0; of the given channel).
  SplatTotals GetTotals() const;
  SplatTotals GetTotals(int channel) const;

  int GetNumberOfChannels() const { return this->Channels; }
  std::int64_t GetNumberOfTriangles() const { return this->Triangles; }
  /// Triangles in the shared list of long ones (a diagnostic of the map's scrambling).
  std::size_t GetNumberOfLongTriangles() const { return this->LongList.size(); }

private:
  struct Piece;
  void Initialize(const RayLattice& lattice, int channels, const double* const* weights,
    double width, double height, int nx, int ny);
  // Vertices (X, Y, weights) of triangle tri; false when a coordinate is not finite.
  bool LoadTriangle(std::int64_t tri, double x[3], double y[3], double* w, bool* varying,
    bool* dark) const;
  // Rows [r0, r1] and columns [c0, c1] the triangle's box meets (-1 and n: outside).
  void RowRange(const double y[3], int* r0, int* r1) const;
  void ColumnRange(const double* x, int n, int* c0, int* c1) const;
  void SplatTriangle(std::int64_t tri, int task, double* const* images, double* inside,
    double* outside) const;
  void Deposit(const Piece& piece, const double* w, bool varying, double* values) const;

  int Na = 0, Nb = 0;
  const double* X = nullptr;
  const double* Y = nullptr;
  std::vector<const double*> Weights; // one per channel (null: 1)
  int Channels = 1;
  std::int64_t Triangles = 0;
  double InverseCellsPerRow = 0.0; // 1 / (Na - 1)
  double Width = 0.0, Height = 0.0;
  int Nx = 0, Ny = 0;
  double DX = 0.0, DY = 0.0;
  double ColumnsPerLength = 0.0, RowsPerLength = 0.0;
  double LightScale = 0.0; // DS DT / (DX DY): light of a whole source cell, pixel units
  int Tasks = 0;
  std::vector<std::size_t> BandStart;   // Tasks + 1 offsets into BandList
  HugeVector<std::uint32_t> BandList;   // triangles per task, lattice order
  std::vector<std::uint32_t> LongList;  // triangles meeting more than LongSpanTasks tasks
  std::vector<double> SourceLight;      // per channel
  std::vector<double> BinOutside;       // per channel: decided while binning
  mutable std::vector<double> TaskInside, TaskOutside; // Tasks x Channels, one slot each
};

// ---- 2. Schlieren cutoffs ---------------------------------------------------------------

/// Deflection angles eps_s = atan2(dx, -dz), eps_t = atan2(dy, -dz) (rad) of a ray
/// leaving with direction (dx, dy, dz) (any length). False (angles 0) when dz >= 0 or a
/// component is not finite.
bool DeflectionAngles(const double direction[3], double* epsS, double* epsT);

/// Source-image displacement in the cutoff plane, f (tan eps_s, tan eps_t) =
/// f (dx, dy) / (-dz), same length unit as f. False (0, 0) when the ray does not reach
/// the optics (dz >= 0, not finite).
bool CutoffDisplacement(double focalLength, const double direction[3], double* deltaS,
  double* deltaT);

/// Knife edge at o.KnifeEdgeAngle (degrees), focal length o.FocalLength, source image
/// height h = o.SourceImageHeight, uncut height a = o.CutoffHeight:
/// clamp(1 + delta_theta / a, 0, h / a); 0 for a ray that does not reach the optics.
double KnifeEdgeWeight(const OpticsSettings& o, const double direction[3]);
/// The same from the cutoff-plane displacement across the edge.
double KnifeEdgeWeightOfDisplacement(double deltaTheta, double sourceHeight, double cutoffHeight);

/// Graded filter of ramp width r (length in the cutoff plane, > 0) at o.KnifeEdgeAngle,
/// with o.FocalLength and o.SourceImageHeight: 2 tau(delta_theta), in [0, 2]; 0 for a ray
/// that does not reach the optics.
double GradedFilterWeight(const OpticsSettings& o, double rampWidth, const double direction[3]);
/// The same from the displacement across the ramp; sourceHeight 0 gives the point-source
/// limit clamp(1 + 2 delta / r, 0, 2).
double GradedFilterWeightOfDisplacement(double deltaTheta, double rampWidth, double sourceHeight);

/// HSV -> RGB as written above: hue in degrees (any real; taken modulo 360), saturation
/// and value clamped to [0, 1]; rgb in [0, 1].
void HSVToRGB(double hue, double saturation, double value, double rgb[3]);

/// Colour of the rainbow filter of radius filterRadius (length, > 0) for a cutoff-plane
/// displacement (deltaS, deltaT); white for (0, 0).
void RainbowColour(double deltaS, double deltaT, double filterRadius, double rgb[3]);
/// The same for a ray's exit direction through optics of focal length f; black for a ray
/// that does not reach the optics.
void ColourSchlierenRGB(double focalLength, double filterRadius, const double direction[3],
  double rgb[3]);

/// Legend of the rainbow filter: an n x n RGB image (3 n^2 values, pixel (i, j) at
/// 3 (j n + i), row j upwards as in the images), pixel centre (i + 1/2, j + 1/2) mapped to
/// the displacement R_f ((2 i + 1) / n - 1, (2 j + 1) / n - 1): the disc of radius R_f
/// shows RainbowColour, outside it black. Odd n: the centre pixel is white.
void RainbowLegend(int n, double* rgb);

// ---- 3. Background-oriented schlieren ---------------------------------------------------

/// Random-dot background (section 3 above).
class BackgroundPattern
{
public:
  /// dotDiameter: 1/e^2 diameter D (length of the background plane); dotsPerArea: rho.
  BackgroundPattern(std::uint64_t seed, double dotDiameter, double dotsPerArea);

  /// False (with a message) unless D > 0, rho >= 0 (both finite) and rho L_c^2 <= 100.
  bool Validate(std::string* error) const;

  double GetCellSize() const { return this->CellSize; }
  /// A_d = pi D^2 / 8, the integral of one dot.
  double GetDotArea() const;
  /// Number of dots in cell (i, j) (cell [i L_c, (i+1) L_c) x [j L_c, (j+1) L_c)).
  int DotsInCell(std::int64_t i, std::int64_t j) const;
  /// Centre of dot k of cell (i, j).
  void DotCentre(std::int64_t i, std::int64_t j, int k, double* p, double* q) const;

  /// Unclipped sum of the dots at (p, q); 0 where p or q is not finite or beyond 2^52
  /// cells from the origin.
  double Sum(double p, double q) const;
  /// The pattern's brightness: min(Sum, 1).
  double Value(double p, double q) const;

private:
  std::uint64_t Seed = 0;
  double Diameter = 0.0;
  double Density = 0.0;
  double CellSize = 0.0;
  double MeanDotsPerCell = 0.0;
};

/// The brightness at (p, q) of a picture on the background plane (section 3 above):
/// width x height pixels (each >= 1) of values (pixel (i, j) at j * width + i, row 0 at
/// the bottom, i.e. at the lowest q), spread over sizeP x sizeQ (length, > 0) centred on
/// (0, 0): the bilinear interpolant of the pixel centres, clamped to the border pixels
/// within the rectangle, 0 outside it (|p| > sizeP / 2 or |q| > sizeQ / 2), at non-finite
/// points and for an invalid picture (sizes not positive and finite, no values).
double SampleBackgroundImage(int width, int height, const double* values, double sizeP,
  double sizeQ, double p, double q);

/// A picture as the background (section 3 above): SampleBackgroundImage over arrays the
/// caller keeps alive while the picture is used.
class BackgroundImage
{
public:
  BackgroundImage(int width, int height, const double* values, double sizeP, double sizeQ);

  /// False (with a message) unless width, height >= 1, values given and sizeP, sizeQ
  /// positive and finite.
  bool Validate(std::string* error) const;

  int GetWidth() const { return this->Width; }
  int GetHeight() const { return this->Height; }
  double GetSizeP() const { return this->SizeP; }
  double GetSizeQ() const { return this->SizeQ; }
  /// The brightness at (p, q) (SampleBackgroundImage).
  double Value(double p, double q) const;

private:
  int Width = 0, Height = 0;
  const double* Values = nullptr;
  double SizeP = 0.0, SizeQ = 0.0;
};

/// The BOS set-up (section 3 above); lengths in one unit.
struct BOSGeometry
{
  double ObjectDistance = 1.0;     // Z_A: camera pinhole (lens centre) to the object plane
  double BackgroundDistance = 0.5; // Z_D: object plane to the background
  double FocalLength = 0.05;       // f: lens focused on the background (sensor only)

  /// False (with a message) unless Z_A, Z_D > 0 and 0 < f < Z_A + Z_D (finite).
  bool Validate(std::string* error) const;
  /// M = Z_A / (Z_A + Z_D): background lengths into object-plane lengths.
  double BackgroundMagnification() const;
  /// Apparent pattern displacement in object-plane length, -M Z_D tan(eps).
  double ObjectPlaneDisplacement(double eps) const;
  /// The same on the sensor (upright), -f Z_D tan(eps) / (Z_A + Z_D - f).
  double SensorDisplacement(double eps) const;
};

/// Apparent displacement of the pattern in output pixels, for n deflections
/// (epsS, epsT, rad; either may be null for 0): di = -M Z_D tan(eps_s) / pixelWidth,
/// dj = -M Z_D tan(eps_t) / pixelHeight.
void BOSDisplacementPixels(const BOSGeometry& g, double pixelWidth, double pixelHeight,
  std::size_t n, const double* epsS, const double* epsT, double* di, double* dj);

/// Background positions P = x / M + Z_D tan(eps) of the (nx k) x (ny k) sub-pixel centres
/// x = (-W/2 + (a + 1/2) W / (nx k), -H/2 + (b + 1/2) H / (ny k)) of a W x H image, sample
/// (a, b) at b (nx k) + a; eps on the same samples (null: 0, the reference image).
void BOSBackgroundPositions(const BOSGeometry& g, double width, double height, int nx, int ny,
  int k, const double* epsS, const double* epsT, double* p, double* q);

/// Pixel (i, j) of an nx x ny image = the mean of pattern.Value over its k x k samples
/// (sample (a, b) = (k i + u, k j + v) of an (nx k) x (ny k) array p, q, row-major).
void RenderBackground(const BackgroundPattern& pattern, int nx, int ny, int k, const double* p,
  const double* q, double* image);
/// The same with a picture as the background.
void RenderBackground(const BackgroundImage& picture, int nx, int ny, int k, const double* p,
  const double* q, double* image);

/// The camera's aperture. A lens of focal length f (BOSGeometry::FocalLength) and f-number
/// N focused on the background has an entrance pupil of diameter D = f / N at the camera;
/// the rays that image one background point x / M form a cone from the pupil to it, which
/// crosses the image plane over a disc of diameter
///   c = D Z_D / (Z_A + Z_D)
/// about x. Each of those rays is deflected where it crosses, so the camera sees the mean
/// over the disc of B(x / M + Z_D tan eps(x + a)), the flow blurred by the aperture (the
/// background stays sharp). Returns c; 0 for N = 0 (a pinhole).
double ApertureBlurDiameter(const BOSGeometry& g, double fNumber);

/// n points of equal weight filling a disc of the given diameter about (0, 0): a sunflower
/// (Vogel) spiral, point i at radius (diameter / 2) sqrt((i + 1/2) / n) and angle i times
/// the golden angle pi (3 - sqrt 5). Their mean is (0, 0) to O(1/n); their mean square
/// radius is (diameter / 2)^2 / 2, the disc's.
void ApertureOffsets(int n, double diameter, double* ds, double* dt);

/// Rows [j0, j1) of an nx x ny grid of rays at the pixel centres of a W x H image (ray
/// (i, j) at s = -W/2 + (i + 1/2) W / nx, t likewise; deflections epsS, epsT, rad, row-major)
/// seen through the aperture: image = the mean over the n offsets (ds, dt) of
/// pattern.Value(x / M + Z_D tan eps(x + a)), and (di, dj) = the mean of the dots'
/// displacement -M Z_D tan eps(x + a) in pixels of (pixelWidth, pixelHeight), eps bilinear
/// between the rays' (constant beyond the outer rays). The reference background is the
/// pinhole's (BOSBackgroundPositions without eps).
void RenderApertureBackground(const BOSGeometry& g, const BackgroundPattern& pattern,
  double width, double height, int nx, int ny, const double* epsS, const double* epsT, int n,
  const double* ds, const double* dt, double pixelWidth, double pixelHeight, int j0, int j1,
  double* image, double* di, double* dj);
/// The same with a picture as the background.
void RenderApertureBackground(const BOSGeometry& g, const BackgroundImage& picture,
  double width, double height, int nx, int ny, const double* epsS, const double* epsT, int n,
  const double* ds, const double* dt, double pixelWidth, double pixelHeight, int j0, int j1,
  double* image, double* di, double* dj);

} // namespace flowimaging
#endif
