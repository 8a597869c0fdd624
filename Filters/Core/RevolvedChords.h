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
// Field-space derivatives (RevolvedGradient, IntegrateRevolvedQuantities): the revolved
// gradient and Hessian of interpolated point derivatives, integrated over the same pieces
// in closed form (moments of tau^k / r^e along the trace).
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
  // Rho with a sign: the closest approach lies at Sigma (d x a) / K from the axis, so that
  // along the ray p - o = x(tau) a + Sigma (d x a) / K + tau d_perp (the gradients' frame).
  double Sigma = 0.0;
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

/// Field-space derivatives (physics.md section 11) on one triangle: the point gradients
/// (g_x, g_r) = (df/dx, df/dr) of the meridian field and, for the Laplacian, the point values
/// of their derivatives (h_xx, h_xr, h_rr) (the gradients' gradients at the points,
/// symmetrised), each interpolated linearly as f is. They stand for the 3-D gradient
/// G = g_x a + g_r e_r (e_r = p_perp / r) and Hessian
///   H = h_xx a a^T + h_xr (a e_r^T + e_r a^T) + h_rr e_r e_r^T + (g_r / r)(I - a a^T - e_r e_r^T)
/// of the solid of revolution. g_r is anchored at a vertex on the axis where the triangle
/// has one (its value there is 0, so g_r / r stays bounded and rays through the axis
/// integrate it exactly).
struct RevolvedGradient
{
  // g_x = Gx0 + Gxx (x - XA) + Gxr (r - RA), (XA, RA) the triangle's vertex 0.
  double Gx0 = 0.0, Gxx = 0.0, Gxr = 0.0, XA = 0.0, RA = 0.0;
  // g_r = Gr0 + Grx (x - XB) + Grr (r - RB), (XB, RB) the anchor vertex.
  double Gr0 = 0.0, Grx = 0.0, Grr = 0.0, XB = 0.0, RB = 0.0;
  // H[k] = { h0, hx, hr }: h = h0 + hx (x - XA) + hr (r - RA) for h_xx, h_xr, h_rr.
  double H[3][3] = { { 0.0, 0.0, 0.0 }, { 0.0, 0.0, 0.0 }, { 0.0, 0.0, 0.0 } };
};

/// Sets up `grad` for `tri` (made by SetRevolvedTriangle, not degenerate) from the vertex
/// gradients gx[i], gr[i] and (optional, else zero) second derivatives h[3 i + k] (h_xx,
/// h_xr, h_rr) of vertex i of tri. A vertex with R = 0 anchors g_r; there gr and h_xr are
/// taken as 0, their values on the axis for a smooth field of revolution (odd in r); with
/// two vertices on the axis g_r = Grr r exactly.
void SetRevolvedGradient(RevolvedGradient& grad, const RevolvedTriangle& tri, const double gx[3],
  const double gr[3], const double* h = nullptr);

/// Whether the triangle's gradients are zero (then it adds nothing to the derivatives).
inline bool IsZeroGradient(const RevolvedGradient& g)
{
  bool zero = g.Gx0 == 0 && g.Gxx == 0 && g.Gxr == 0 && g.Gr0 == 0 && g.Grx == 0 && g.Grr == 0;
  for (const auto& h : g.H)
    zero = zero && h[0] == 0 && h[1] == 0 && h[2] == 0;
  return zero;
}

/// The view's constants for the derivatives: the image axes U (right) and V (up) against
/// the axis a and against (d x a) / K.
struct GradientView
{
  double Ua = 0.0, Va = 0.0; // U . a, V . a
  double Uc = 0.0, Vc = 0.0; // U . (d x a) / K, V . (d x a) / K
  bool Laplacian = false;    // the Laplacian across the rays (else the two deflections)
  int NumberOfValues() const { return this->Laplacian ? 1 : 2; }
};

/// The view constants of image axes `right`, `up`, unit view direction `direction` and unit
/// axis direction `axis` (not parallel to the view).
GradientView MakeGradientView(const double right[3], const double up[3],
  const double direction[3], const double axis[3], bool laplacian);

/// The derivative integrals along the piece [ta, tb] of the ray (inside the triangle whose
/// gradients are `grad`), added to out: the deflections int U.G dtau and int V.G dtau
/// (out[0], out[1]), or the Laplacian across the rays int tr((I - d d^T) H) dtau (out[0]).
/// Closed forms (physics.md section 11), split at the closest approach. *radius (optional)
/// gets RadiusIntegral(ray, ta, tb), bit for bit, from the same moments.
void GradientPieceIntegrals(const AxisRay& ray, double ta, double tb,
  const RevolvedGradient& grad, const GradientView& view, double* out, double* radius = nullptr);

/// The closed-form moments of one half piece s in [a, b], 0 <= a <= b, of the trace
/// r(s) = sqrt(Rho^2 + K2 s^2) (exposed for the tests): m[0..6] = int 1/r, int s/r,
/// int s^2/r, Rho^2 int 1/r^2, Rho^2 int s/r^2, Rho^2 int 1/r^3, Rho^2 int s/r^3.
/// int 1/r is infinite for Rho = 0 and a = 0.
void HalfPieceMoments(const AxisRay& ray, double a, double b, double m[7]);

/// IntegrateRevolvedTriangle with the derivatives: values[0] the integral of f (the same
/// bits as IntegrateRevolvedTriangle), values[1 ..] the view's GradientPieceIntegrals over
/// the same pieces (grad null: values[0] only).
void IntegrateRevolvedQuantities(const AxisRay& ray, const RevolvedTriangle& tri,
  const RevolvedGradient* grad, const GradientView& view, double* values);

/// SideViewIntegral with the derivatives, as IntegrateRevolvedQuantities (the same bits
/// as SideViewIntegral in values[0]).
void SideViewQuantities(const AxisRay& ray, const SideSegment& seg, const RevolvedGradient* grad,
  const GradientView& view, double* values);

} // namespace flowimaging
#endif
