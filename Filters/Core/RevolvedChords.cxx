#include "RevolvedChords.h"

#include "Numerics.h"

#include <algorithm>
#include <cmath>

namespace flowimaging
{
namespace
{
// Orientation of m against the directed segment p -> q in the (x, r) half-plane:
// positive when m lies to the left. Evaluated with the same operands wherever the same
// canonical edge is met, so both triangles of an edge see the same sign.
inline double Orient(double px, double pr, double qx, double qr, double mx, double mr)
{
  return (qx - px) * (mr - pr) - (qr - pr) * (mx - px);
}

// p before q in the canonical (lexicographic) order of (x, r).
inline bool Before(double px, double pr, double qx, double qr)
{
  return px < qx || (px == qx && pr < qr);
}

// h(tau) = er (x(tau) - x_p) - ex (r(tau) - r_p): the edge line's equation along the trace
// (zero on the line), and its derivative; Newton polishes a root of the squared equation
// with them (a near-double root of the square is a well-conditioned root of h).
inline void LineAlongTrace(const AxisRay& ray, double ex, double er, double w, double rp,
  double tau, double& h, double& dh)
{
  const double r = TraceRadius(ray, tau);
  h = er * (w + ray.Dx * tau) - ex * (r - rp);
  dh = r > 0 ? er * ray.Dx - ex * ray.K2 * tau / r : er * ray.Dx;
}

// The integral of r(tau) = sqrt(Rho^2 + K2 tau^2) over [a, b], 0 <= a <= b. With
// I(tau) = (tau r + (Rho^2 / K) asinh(K tau / Rho)) / 2 the antiderivative,
//   b rb - a ra = (b^2 - a^2)(Rho^2 + K2 (a^2 + b^2)) / (b rb + a ra),
//   asinh(K b / Rho) - asinh(K a / Rho) = log1p(z) (below),
// both free of cancellation for short pieces (b - a small against a), near the axis
// (Rho -> 0: no division by Rho) and for K -> 0 (log1p(K y) / K -> y).
double HalfLineIntegral(const AxisRay& ray, double a, double b, double ra, double rb)
{
  if (!(b > a))
    return 0.0;
  const double diff2 = (b - a) * (b + a); // b^2 - a^2
  const double first = diff2 * (ray.Rho2 + ray.K2 * (a * a + b * b)) / (b * rb + a * ra);
  // asinh(K b / Rho) - asinh(K a / Rho) = log((K b + rb) / (K a + ra)) = log1p(z),
  // z = (K (b - a) + rb - ra) / (K a + ra), rb - ra = K2 (b^2 - a^2) / (ra + rb): a sum
  // of positive terms (one log1p, no asinh of a large argument near the axis).
  const double z = (ray.K * (b - a) + ray.K2 * diff2 / (ra + rb)) / (ray.K * a + ra);
  const double second = ray.Rho2 > 0 ? ray.Rho2 / ray.K * std::log1p(z) : 0.0;
  return 0.5 * (first + second);
}

// The same with ra = r(a), rb = r(b) computed here.
double HalfLineIntegral(const AxisRay& ray, double a, double b)
{
  return HalfLineIntegral(ray, a, b, TraceRadius(ray, a), TraceRadius(ray, b));
}
} // namespace

// A side view (Dx = 0): the trace is the line x = Xc, traversed down to r = Rho at
// tau = 0 and back up, so the ring's chord is twice the piece of tau >= 0 where the line
// is inside the triangle. The line meets the triangle in a segment r in [r_lo, r_hi], its
// ends where the line crosses the non-vertical edges (from each edge alone, canonical
// order, exact at vertices: so neighbours along the line share them bit for bit), with f
// linear in r along it, f = alpha + beta r. In tau = sqrt(r^2 - Rho^2):
//   int f dtau = alpha (tb - ta) + beta int r dtau,  ta, tb the tau of max(r_lo, Rho), r_hi.
// The tie rule of the general pieces becomes: the line owns the triangles with
// XMin < Xc <= XMax (a vertical edge at Xc belongs to the triangle on its left).
bool SideViewSegment(double xc, const RevolvedTriangle& tri, SideSegment& seg)
{
  seg.Valid = false;
  if (!(xc > tri.XMin && xc <= tri.XMax))
    return false;
  double rlo = HUGE_VAL, rhi = -HUGE_VAL;
  for (int e = 0; e < 3; ++e)
  {
    const int i = tri.Edge[e][0], j = tri.Edge[e][1];
    const double px = tri.X[i], pr = tri.R[i], qx = tri.X[j], qr = tri.R[j];
    if (!(px < qx) || xc < px || xc > qx)
      continue; // vertical, or not spanning the line
    const double r = xc == px ? pr : (xc == qx ? qr : pr + (xc - px) * (qr - pr) / (qx - px));
    rlo = std::min(rlo, r);
    rhi = std::max(rhi, r);
  }
  if (!(rhi > rlo))
    return false;
  seg.RLo = rlo;
  seg.RHi = rhi;
  // f along the line: F0 + Fx (Xc - X0) + Fr (r - R0) = Alpha + Beta r.
  seg.Alpha = tri.F0 + tri.Fx * (xc - tri.X[0]) - tri.Fr * tri.R[0];
  seg.Beta = tri.Fr;
  seg.Valid = true;
  return true;
}

double SideViewIntegral(const AxisRay& ray, const SideSegment& seg, double* length)
{
  if (!seg.Valid || !(seg.RHi > ray.Rho))
    return 0.0;
  const double lo = std::max(seg.RLo, ray.Rho), rhi = seg.RHi;
  const double ta = lo > ray.Rho ? std::sqrt((lo - ray.Rho) * (lo + ray.Rho) / ray.K2) : 0.0;
  const double tb = std::sqrt((rhi - ray.Rho) * (rhi + ray.Rho) / ray.K2);
  const double len = tb - ta;
  if (!(len > 0))
    return 0.0;
  double sum = seg.Alpha * len;
  if (seg.Beta != 0)
    sum += seg.Beta * HalfLineIntegral(ray, ta, tb, lo, rhi); // r(ta) = lo, r(tb) = r_hi
  if (length)
    *length = 2 * len;
  return 2 * sum;
}

bool MakeAxisRay(const double point[3], const double direction[3], const double axisOrigin[3],
  const double axisDirection[3], AxisRay& ray)
{
  // q = p0 - o = x0 a + q_perp, d = Dx a + d_perp.
  const double* a = axisDirection;
  double q[3], dperp[3], qperp[3];
  for (int c = 0; c < 3; ++c)
    q[c] = point[c] - axisOrigin[c];
  const double x0 = q[0] * a[0] + q[1] * a[1] + q[2] * a[2];
  const double dx = direction[0] * a[0] + direction[1] * a[1] + direction[2] * a[2];
  for (int c = 0; c < 3; ++c)
  {
    qperp[c] = q[c] - x0 * a[c];
    dperp[c] = direction[c] - dx * a[c];
  }
  const double k2 = dperp[0] * dperp[0] + dperp[1] * dperp[1] + dperp[2] * dperp[2];
  if (!(k2 > 1e-24))
    return false;
  // Closest approach to the axis: t* = -(q_perp . d_perp) / K2; there x = x0 + t* Dx and
  // the distance is Rho = |q_perp x d_perp| / K (no cancellation when t* is large).
  const double tstar = -(qperp[0] * dperp[0] + qperp[1] * dperp[1] + qperp[2] * dperp[2]) / k2;
  const double cross[3] = { qperp[1] * dperp[2] - qperp[2] * dperp[1],
    qperp[2] * dperp[0] - qperp[0] * dperp[2], qperp[0] * dperp[1] - qperp[1] * dperp[0] };
  ray.Xc = x0 + tstar * dx;
  // A view across the axis up to rounding of d . a is a side view (x constant along it).
  ray.Dx = std::fabs(dx) <= 4 * kEps ? 0.0 : dx;
  ray.K2 = k2;
  ray.K = std::sqrt(k2);
  ray.Rho = std::sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]) / ray.K;
  ray.Rho2 = ray.Rho * ray.Rho;
  return true;
}

int EdgeCrossings(const AxisRay& ray, const double p[2], const double q[2], double tau[4])
{
  // The segment p + s (q - p), s in [0, 1]; w = Xc - x_p.
  const double ex = q[0] - p[0], er = q[1] - p[1], w = ray.Xc - p[0];
  if (ex == 0)
  {
    // A disc or annulus x = x_p: the ray crosses its plane once (tau = -w / Dx); a side
    // view lying in the plane (w = 0) runs along it, between the radii of its ends.
    if (ray.Dx != 0)
    {
      // (Only where the plane is crossed within the annulus' radii, up to 1e-9 of them.)
      tau[0] = -w / ray.Dx;
      const double r = TraceRadius(ray, tau[0]), tol = 1e-9 * std::fabs(er);
      return r >= std::min(p[1], q[1]) - tol && r <= std::max(p[1], q[1]) + tol ? 1 : 0;
    }
    int n = 0;
    if (w == 0)
      for (const double rv : { p[1], q[1] })
        if (rv >= ray.Rho)
        {
          const double t = std::sqrt((rv - ray.Rho) * (rv + ray.Rho) / ray.K2);
          tau[n++] = -t;
          tau[n++] = t;
        }
    return n;
  }
  // Elsewhere the line is r = (a' + b' tau) / ex along the trace, a' = r_p ex + er w,
  // b' = er Dx; the trace meets it where ex^2 (Rho^2 + K2 tau^2) = (a' + b' tau)^2:
  //   a2 tau^2 + 2 a1 tau + a0 = 0,  a2 = K2 ex^2 - b'^2,  a1 = -a' b',
  //   a0 = ex^2 Rho^2 - a'^2 = (ex Rho - a')(ex Rho + a').
  // (Squaring admits the crossings of the mirror segment r -> -r: extra break points.)
  const double ap = p[1] * ex + er * w, bp = er * ray.Dx;
  const double a2 = ray.K2 * ex * ex - bp * bp, a1 = -ap * bp;
  const double a0 = (ex * ray.Rho - ap) * (ex * ray.Rho + ap);
  int n = 0;
  if (a2 == 0)
  {
    if (a1 == 0)
      return 0;
    tau[n++] = -a0 / (2 * a1);
  }
  else
  {
    const double disc = a1 * a1 - a2 * a0;
    const double scale = a1 * a1 + std::fabs(a2 * a0);
    if (disc < 0)
    {
      // A tangent ray, or two crossings closer than rounding: the double root (a break
      // point; which side the trace is on is decided at the pieces' midpoints).
      if (disc < -16 * kEps * scale)
        return 0;
      tau[n++] = -a1 / a2;
    }
    else
    {
      // The stable pair: qq = -(a1 + sign(a1) sqrt(disc)), roots qq / a2 and a0 / qq.
      const double qq = -(a1 + std::copysign(std::sqrt(disc), a1));
      tau[n++] = qq / a2;
      if (qq != 0)
        tau[n++] = a0 / qq;
      // Near-double roots of the square (a nearly vertical edge, whose mirror segment is
      // close) are found to about sqrt(eps): a Newton step on h, the unsquared equation,
      // restores full accuracy where the crossing is transversal.
      if (disc < 1e-4 * scale)
        for (int k = 0; k < n; ++k)
        {
          double h, dh;
          LineAlongTrace(ray, ex, er, w, p[1], tau[k], h, dh);
          if (dh != 0)
          {
            const double next = tau[k] - h / dh;
            double hn, dhn;
            LineAlongTrace(ray, ex, er, w, p[1], next, hn, dhn);
            if (std::isfinite(next) && std::fabs(hn) < std::fabs(h))
              tau[k] = next;
          }
        }
    }
  }
  // Roots that overflowed (a2 ~ 0: the second root at infinity) are no break points, and
  // neither are those clearly off the segment: the trace there is at an x outside the
  // edge's range (the mirror roots among them: the line has r < 0 there). Dropping them
  // saves pieces; a tolerance of 1e-9 of the edge keeps every crossing of the segment.
  const double tol = 1e-9 * (std::fabs(ex) + std::fabs(er));
  const double xlo = std::min(p[0], q[0]) - tol, xhi = std::max(p[0], q[0]) + tol;
  int kept = 0;
  for (int k = 0; k < n; ++k)
  {
    const double x = ray.Xc + ray.Dx * tau[k];
    if (std::isfinite(tau[k]) && x >= xlo && x <= xhi)
      tau[kept++] = tau[k];
  }
  return kept;
}

double RadiusIntegral(const AxisRay& ray, double ta, double tb)
{
  // r(tau) is even about the closest approach: pieces on either side of it in turn.
  if (!(tb > ta))
    return 0.0;
  if (ta >= 0)
    return HalfLineIntegral(ray, ta, tb);
  if (tb <= 0)
    return HalfLineIntegral(ray, -tb, -ta);
  return HalfLineIntegral(ray, 0.0, -ta) + HalfLineIntegral(ray, 0.0, tb);
}

bool SetRevolvedTriangle(
  RevolvedTriangle& tri, const double x[3], const double r[3], const double f[3], bool constant)
{
  for (int i = 0; i < 3; ++i)
  {
    tri.X[i] = x[i];
    tri.R[i] = r[i];
  }
  tri.XMin = std::min({ x[0], x[1], x[2] });
  tri.XMax = std::max({ x[0], x[1], x[2] });
  tri.RMin = std::min({ r[0], r[1], r[2] });
  tri.RMax = std::max({ r[0], r[1], r[2] });
  // Edge e runs between vertices e and e + 1, opposite vertex e + 2; its canonical
  // direction goes from the lexicographically smaller vertex to the larger one.
  for (int e = 0; e < 3; ++e)
  {
    int i = e, j = (e + 1) % 3;
    const int k = (e + 2) % 3;
    if (!Before(x[i], r[i], x[j], r[j]))
      std::swap(i, j);
    tri.Edge[e][0] = i;
    tri.Edge[e][1] = j;
    tri.Left[e] = Orient(x[i], r[i], x[j], r[j], x[k], r[k]) > 0;
  }
  // Twice the signed area: f = F0 + Fx (x - x0) + Fr (r - r0) by Cramer's rule.
  const double ux = x[1] - x[0], ur = r[1] - r[0], vx = x[2] - x[0], vr = r[2] - r[0];
  const double area2 = ux * vr - ur * vx;
  const double extent = std::max({ std::fabs(ux), std::fabs(ur), std::fabs(vx), std::fabs(vr) });
  const bool degenerate = !(std::fabs(area2) > 8 * kEps * extent * extent);
  if (constant || degenerate)
  {
    tri.F0 = constant ? f[0] : (f[0] + f[1] + f[2]) / 3.0;
    tri.Fx = tri.Fr = 0.0;
    return !degenerate;
  }
  const double df1 = f[1] - f[0], df2 = f[2] - f[0];
  tri.F0 = f[0];
  tri.Fx = (df1 * vr - df2 * ur) / area2;
  tri.Fr = (ux * df2 - vx * df1) / area2;
  return true;
}

bool InsideTriangle(const RevolvedTriangle& tri, double x, double r)
{
  // Inside: on the triangle's side of each canonical edge; on an edge (orientation 0)
  // only when the triangle lies to its left, so a shared edge belongs to one of its two
  // triangles, whichever holds the point (x, r), as computed from the same bits.
  for (int e = 0; e < 3; ++e)
  {
    const int i = tri.Edge[e][0], j = tri.Edge[e][1];
    const double o = Orient(tri.X[i], tri.R[i], tri.X[j], tri.R[j], x, r);
    if (tri.Left[e] ? !(o >= 0) : !(o < 0))
      return false;
  }
  return true;
}

double IntegrateRevolvedTriangle(const AxisRay& ray, const RevolvedTriangle& tri, double* length)
{
  if (length)
    *length = 0.0;
  // The trace stays at r >= Rho.
  if (ray.Rho > tri.RMax)
    return 0.0;
  if (ray.Dx == 0)
  {
    SideSegment seg;
    SideViewSegment(ray.Xc, tri, seg);
    return SideViewIntegral(ray, seg, length);
  }
  // 1. Crossings of every edge, from the edge alone in canonical order.
  double tau[12];
  int n = 0;
  for (int e = 0; e < 3; ++e)
  {
    const int i = tri.Edge[e][0], j = tri.Edge[e][1];
    const double p[2] = { tri.X[i], tri.R[i] }, q[2] = { tri.X[j], tri.R[j] };
    n += EdgeCrossings(ray, p, q, tau + n);
  }
  if (n < 2)
    return 0.0;
  // 2. Sorted break points (insertion sort: at most 12).
  for (int a = 1; a < n; ++a)
  {
    const double v = tau[a];
    int b = a - 1;
    for (; b >= 0 && tau[b] > v; --b)
      tau[b + 1] = tau[b];
    tau[b + 1] = v;
  }
  // 3. Every piece inside the triangle (midpoint test), integrated in closed form:
  //    int f = L (F0 + Fx (x(tm) - x0)) + Fr (int r - L r0),  L = tb - ta,  x(tau) linear.
  double sum = 0.0, chord = 0.0;
  for (int a = 0; a + 1 < n; ++a)
  {
    const double ta = tau[a], tb = tau[a + 1];
    if (!(tb > ta))
      continue;
    const double tm = 0.5 * (ta + tb);
    const double xm = ray.Xc + ray.Dx * tm;
    if (!InsideTriangle(tri, xm, TraceRadius(ray, tm)))
      continue;
    const double len = tb - ta;
    double piece = len * (tri.F0 + tri.Fx * (xm - tri.X[0]));
    if (tri.Fr != 0)
      piece += tri.Fr * (RadiusIntegral(ray, ta, tb) - len * tri.R[0]);
    sum += piece;
    chord += len;
  }
  if (length)
    *length = chord;
  return sum;
}

} // namespace flowimaging
