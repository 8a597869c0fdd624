// Numerics: the small floating-point helpers the core's kernels share (rounding unit,
// NaN-ignoring minimum and maximum, the tetrahedron determinant and its rounding bound).
// VTK-free.
#ifndef flowimaging_Numerics_h
#define flowimaging_Numerics_h

#include <cmath>
#include <initializer_list>

namespace flowimaging
{

/// The unit roundoff of double precision, eps = 2^-53.
constexpr double kEps = 1.1102230246251565e-16;

/// std::fmin and std::fmax (a NaN argument is ignored) as inline comparisons: without
/// -ffast-math they are library calls, which cost more than the box tests around them.
inline double FMin(double a, double b) { return (a < b || b != b) ? a : b; }
inline double FMax(double a, double b) { return (a > b || b != b) ? a : b; }

/// Six times the signed volume of tet (a, b, c, d) (3 coordinates each).
inline double Det(const double* a, const double* b, const double* c, const double* d)
{
  const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double w[3] = { d[0] - a[0], d[1] - a[1], d[2] - a[2] };
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
    u[2] * (v[0] * w[1] - v[1] * w[0]);
}

/// Rounding bound of Det(a, b, c, d): a 3x3 determinant of differences has a relative
/// rounding error below ~ 16 eps (|row|^3), |row| the largest L1 extent from a.
inline double DetBound(const double* a, const double* b, const double* c, const double* d)
{
  double scale = 0.0;
  for (const double* q : { b, c, d })
  {
    const double extent = std::fabs(q[0] - a[0]) + std::fabs(q[1] - a[1]) + std::fabs(q[2] - a[2]);
    scale = extent > scale ? extent : scale;
  }
  return 16.0 * kEps * scale * scale * scale;
}

} // namespace flowimaging
#endif
