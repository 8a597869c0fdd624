// RevolvedChords: exact line integrals through the solid of revolution of a triangle of the
// meridian half-plane (Documentation/physics.md section 11). VTK-free, no 3-D mesh.
//
// An axisymmetric solution is a 2-D field f(x, r) on triangles of the meridian half-plane
// (x along the axis, r >= 0 the distance from it), linear on each triangle:
// f = a + b x + c r. Revolved about the axis, a triangle is a ring whose boundary is made
// of the revolved edges: cones, cylinders (r constant) and discs or annuli (x constant).
//
// A ray p(t) = p0 + t d (d a unit vector not parallel to the axis a) is described in the
// axis frame from its point of closest approach to the axis (tau = 0 there):
//
//     x(tau) = Xc + Dx tau,          r(tau)^2 = Rho^2 + K2 tau^2,
//
// Dx = d.a, K2 = 1 - Dx^2 = |d_perp|^2 > 0, Rho the distance of the ray's line from the
// axis. Its trace in the meridian half-plane, (x(tau), r(tau)), is a hyperbola branch (a
// vertical line x = Xc traversed down to r = Rho and back up for side views, Dx = 0).
//
// Phases of one ray through one triangle (IntegrateRevolvedTriangle):
//   1. Crossings: every edge's crossings with the trace, computed from the edge alone, its
//      vertices in canonical order (lexicographic in (x, r)), so that the two triangles
//      of a shared edge get bit-identical tau values (EdgeCrossings).
//   2. Pieces: the crossings sorted; between two neighbours the trace is inside the
//      triangle or outside it, decided at the piece's midpoint by orientation tests
//      against the canonical edges with a tie rule (a point on an edge belongs to the
//      triangle on the left of the edge's canonical direction), so that a piece running
//      along a shared edge is counted once. Extra crossings (duplicates at a vertex,
//      mirror roots of the squared equation) only split pieces and cannot change the sum.
//   3. Integrals: every inside piece in closed form (RadiusIntegral for the c r term).
// Side views (Dx = 0 to rounding) take a shortcut: the trace is the line x = Xc, which
// meets the triangle in one segment of r (from the non-vertical edges, canonical, exact
// at vertices), traversed twice; the tie rule there is XMin < Xc <= XMax.
// Chords of neighbouring triangles telescope: a ray through a mesh of a constant field
// integrates the constant over the exact chord of the revolved outline.
#ifndef flowimaging_RevolvedChords_h
#define flowimaging_RevolvedChords_h

#include <cmath>

namespace flowimaging
{

/// A ray in the axis frame (see above). Lengths along the ray are tau differences.
struct AxisRay
{
  double Xc = 0.0;  // x at the closest approach to the axis
  double Dx = 0.0;  // d . a
  double K2 = 1.0;  // 1 - Dx^2 = |d_perp|^2
  double K = 1.0;   // sqrt(K2)
  double Rho = 0.0; // distance of the ray's line from the axis (>= 0)
  double Rho2 = 0.0; // Rho^2
};

/// The ray through `point` along the unit `direction`, seen from the axis through
/// `axisOrigin` along the unit `axisDirection`. False (ray untouched) when the direction
/// is parallel to the axis (K2 <= 1e-24).
bool MakeAxisRay(const double point[3], const double direction[3], const double axisOrigin[3],
  const double axisDirection[3], AxisRay& ray);

/// The radius of the trace at tau: sqrt(Rho^2 + K2 tau^2).
inline double TraceRadius(const AxisRay& ray, double tau)
{
  return std::sqrt(ray.Rho2 + ray.K2 * tau * tau);
}

/// The crossings (tau values, at most 4, unsorted) of the ray's trace with the segment
/// from p = (x, r) to q, given in canonical order (p before q lexicographically); also
/// mirror roots and duplicates may be among them (harmless, see above). Returns the count.
int EdgeCrossings(const AxisRay& ray, const double p[2], const double q[2], double tau[4]);

/// Integral of r(tau) = sqrt(Rho^2 + K2 tau^2) over [ta, tb] (ta <= tb), in a form stable
/// for short pieces, pieces near the axis (Rho -> 0) and far from it.
double RadiusIntegral(const AxisRay& ray, double ta, double tb);

/// A triangle of the meridian half-plane with its linear field, ready for rays.
struct RevolvedTriangle
{
  double X[3] = { 0, 0, 0 }, R[3] = { 0, 0, 0 }; // vertices (R >= 0)
  // The field f(x, r) = F0 + Fx (x - X[0]) + Fr (r - R[0]) (cell data: Fx = Fr = 0).
  double F0 = 0.0, Fx = 0.0, Fr = 0.0;
  // Derived by SetRevolvedTriangle: every edge's vertices in canonical order, whether the
  // triangle lies left of that direction, and the bounding box in (x, r).
  int Edge[3][2] = { { 0, 1 }, { 1, 2 }, { 2, 0 } };
  bool Left[3] = { true, true, true };
  double XMin = 0.0, XMax = 0.0, RMin = 0.0, RMax = 0.0;
};

/// Sets up `tri` from its vertices (x[i], r[i]) and values: f[3] at the vertices (linear
/// interpolant) or, with `constant`, f[0] on the whole triangle. False for a degenerate
/// triangle (zero area in rounding), which has no interior and adds nothing.
bool SetRevolvedTriangle(
  RevolvedTriangle& tri, const double x[3], const double r[3], const double f[3], bool constant);

/// Whether the meridian point (x, r) lies inside the triangle, with the tie rule above
/// (points on an edge belong to the triangle left of the edge's canonical direction).
bool InsideTriangle(const RevolvedTriangle& tri, double x, double r);

/// A side view's segment of the line x = Xc through a triangle: r in [RLo, RHi], the
/// field Alpha + Beta r along it (physics.md section 11). The same for every ray of that
/// Xc, so an image column shares it.
struct SideSegment
{
  double RLo = 0.0, RHi = 0.0, Alpha = 0.0, Beta = 0.0;
  bool Valid = false; // the line meets the triangle (XMin < Xc <= XMax, the tie rule)
};
bool SideViewSegment(double xc, const RevolvedTriangle& tri, SideSegment& seg);
/// The ring's integral (and *length) along a side-view ray (Dx = 0) whose Xc made `seg`.
double SideViewIntegral(const AxisRay& ray, const SideSegment& seg, double* length = nullptr);

/// Integral of f along the ray through the ring of `tri`; *length (optional) gets the
/// length of the chords. Exact up to rounding (closed forms).
double IntegrateRevolvedTriangle(
  const AxisRay& ray, const RevolvedTriangle& tri, double* length = nullptr);

} // namespace flowimaging
#endif
