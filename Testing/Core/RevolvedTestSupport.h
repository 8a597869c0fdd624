// Helpers shared by the tests of revolved (axisymmetric) rings: the axis frame in world
// coordinates, a world point's meridian coordinates computed in 3-D (independent of the
// core's ray frame), and a plain barycentric inside test.
#ifndef flowimaging_RevolvedTestSupport_h
#define flowimaging_RevolvedTestSupport_h

#include <cmath>

namespace revolved_testing
{
/// The axis through Origin along the unit Axis.
struct AxisFrame
{
  double Origin[3] = { 0.0, 0.0, 0.0 };
  double Axis[3] = { 1.0, 0.0, 0.0 };
};

inline double Dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

inline void Cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

inline void Normalize(double v[3])
{
  const double n = std::sqrt(Dot(v, v));
  for (int c = 0; c < 3; ++c)
    v[c] /= n;
}

/// (x, r) of world point p, and (when er is given) the unit e_r there (0 on the axis).
inline void Meridian(const AxisFrame& w, const double p[3], double& x, double& r, double* er = nullptr)
{
  double q[3];
  for (int c = 0; c < 3; ++c)
    q[c] = p[c] - w.Origin[c];
  x = Dot(q, w.Axis);
  double perp[3];
  for (int c = 0; c < 3; ++c)
    perp[c] = q[c] - x * w.Axis[c];
  r = std::sqrt(Dot(perp, perp));
  if (er)
    for (int c = 0; c < 3; ++c)
      er[c] = r > 0 ? perp[c] / r : 0.0;
}

/// The tests' tilted axis (through (0.2, -0.1, 0.05) along (1, 0.3, -0.2)) set into w, and
/// two unit vectors across it, e1 and e2 = a x e1.
inline void TiltedAxis(AxisFrame& w, double e1[3], double e2[3])
{
  const double origin[3] = { 0.2, -0.1, 0.05 }, axis[3] = { 1.0, 0.3, -0.2 };
  for (int c = 0; c < 3; ++c)
  {
    w.Origin[c] = origin[c];
    w.Axis[c] = axis[c];
  }
  Normalize(w.Axis);
  e1[0] = -w.Axis[1];
  e1[1] = w.Axis[0];
  e1[2] = 0.0;
  Normalize(e1);
  Cross(w.Axis, e1, e2);
}

/// Whether (x, r) lies in the closed triangle of vertices (X[k], R[k]).
inline bool InsidePlain(const double X[3], const double R[3], double x, double r)
{
  const double d = (X[1] - X[0]) * (R[2] - R[0]) - (R[1] - R[0]) * (X[2] - X[0]);
  const double l1 = ((x - X[0]) * (R[2] - R[0]) - (r - R[0]) * (X[2] - X[0])) / d;
  const double l2 = ((X[1] - X[0]) * (r - R[0]) - (R[1] - R[0]) * (x - X[0])) / d;
  return l1 >= 0 && l2 >= 0 && l1 + l2 <= 1;
}
/// visit(i, X, R) for the two triangles of every quad of a 6 x 5 lattice of quads over
/// x in [-0.6, 0.6], r in [0, 0.55] (rings on the axis and off it), i the quad's column.
template <typename Visit>
void ForEachLatticeTriangle(Visit&& visit)
{
  const int nx = 7, nr = 6;
  for (int j = 0; j + 1 < nr; ++j)
    for (int i = 0; i + 1 < nx; ++i)
    {
      const double x0 = -0.6 + 1.2 * i / (nx - 1), x1 = -0.6 + 1.2 * (i + 1) / (nx - 1);
      const double r0 = 0.55 * j / (nr - 1), r1 = 0.55 * (j + 1) / (nr - 1);
      const double X[2][3] = { { x0, x1, x1 }, { x0, x1, x0 } };
      const double R[2][3] = { { r0, r0, r1 }, { r0, r1, r1 } };
      for (int k = 0; k < 2; ++k)
        visit(i, X[k], R[k]);
    }
}

/// The pieces of the ray where inside(t) holds, each passed to add(a, b), over
/// [mid - half, mid + half]: `samples` samples clustered at mid (t = mid + half (u + u^3) / 2,
/// u uniform in [-1, 1]: rings near the axis leave their shortest chords at the closest
/// approach), each change of inside() bisected to rounding.
template <typename Inside, typename Add>
void InsidePieces(double mid, double half, int samples, Inside&& inside, Add&& add)
{
  auto sample = [&](int k) {
    const double v = -1.0 + 2.0 * k / samples;
    return mid + half * 0.5 * (v + v * v * v);
  };
  bool was = inside(sample(0));
  double start = sample(0);
  for (int k = 1; k <= samples; ++k)
  {
    const double t = sample(k);
    const bool now = inside(t);
    if (now != was)
    {
      double a = sample(k - 1), b = t;
      for (int it = 0; it < 200; ++it)
      {
        const double m = 0.5 * (a + b);
        if (m <= a || m >= b)
          break;
        (inside(m) == was ? a : b) = m;
      }
      if (now)
        start = b;
      else
        add(start, a);
      was = now;
    }
  }
  if (was)
    add(start, sample(samples));
}
} // namespace revolved_testing

#endif
