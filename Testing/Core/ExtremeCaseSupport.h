// Shared by the extreme-case tests of the core (scale invariance, long rays and stretched
// cells, degenerate cells, random meshes): warped and Kuhn lattices, a linear test field
// and the exact image of a box through it, relative differences, random views.
#ifndef flowimaging_ExtremeCaseSupport_h
#define flowimaging_ExtremeCaseSupport_h

#include "CellChords.h"
#include "CoreTestSupport.h"
#include "Derivatives.h"
#include "ImagePlane.h"
#include "RayIntegration.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace flowimaging_test
{
using flowimaging::CellKind;
using flowimaging::CellTets;
using flowimaging::DecomposeCell;
using flowimaging::ImagePlane;
using flowimaging::IntegrationCounts;
using flowimaging::Mesh;
using flowimaging::RayIntegrator;
using flowimaging::StructuredGradient;
using flowimaging::TetChord;
constexpr double kEps = std::numeric_limits<double>::epsilon(); // 2^-52

inline std::size_t Index(const int n[3], int i, int j, int k)
{
  return i + std::size_t(n[0]) * (j + std::size_t(n[1]) * k);
}


using Explicit = ExplicitCells;

inline double SixVolume(const double* a, const double* b, const double* c, const double* d)
{
  const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double w[3] = { d[0] - a[0], d[1] - a[1], d[2] - a[2] };
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
    u[2] * (v[0] * w[1] - v[1] * w[0]);
}

// The six Kuhn tets of every lattice cube (conforming on any lattice, planar faces or
// not), each positively oriented when the lattice is right-handed and not folded.
inline Explicit KuhnTets(const int n[3])
{
  Explicit u;
  const int axes[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
    { 2, 1, 0 } };
  for (int k = 0; k + 1 < n[2]; ++k)
    for (int j = 0; j + 1 < n[1]; ++j)
      for (int i = 0; i + 1 < n[0]; ++i)
      {
        std::int64_t b[8];
        for (int c = 0; c < 8; ++c)
          b[c] = std::int64_t(Index(n, i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2)));
        for (const auto& a : axes)
        {
          const int b0 = 1 << a[0], b1 = b0 | (1 << a[1]);
          // Orientation of (e_a, e_a + e_b, 1): even permutations positive.
          const bool even = (a[0] == 0 && a[1] == 1) || (a[0] == 1 && a[1] == 2) ||
            (a[0] == 2 && a[1] == 0);
          if (even)
            u.Add(CellKind::Tetra, { b[0], b[b0], b[b1], b[7] });
          else
            u.Add(CellKind::Tetra, { b[0], b[b1], b[b0], b[7] });
        }
      }
  return u;
}

// Quantities per point: 1 and a linear field in coordinates relative to `origin` (so that
// a translated copy of the object carries the same values).
constexpr double kA = 0.75;
constexpr double kG[3] = { 0.5, -1.25, 2.0 };
inline double Linear(const double* x, const double* origin)
{
  return kA + kG[0] * (x[0] - origin[0]) + kG[1] * (x[1] - origin[1]) + kG[2] * (x[2] - origin[2]);
}
inline std::vector<double> OneAndLinear(const std::vector<double>& world, const double origin[3])
{
  std::vector<double> v(2 * (world.size() / 3));
  for (std::size_t p = 0; p < world.size() / 3; ++p)
  {
    v[2 * p] = 1.0;
    v[2 * p + 1] = Linear(&world[3 * p], origin);
  }
  return v;
}

// Path length and linear-field integral of every pixel's ray through `box`.
inline void BoxImage(const ImagePlane& plane, const Box& box, const double origin[3],
  std::vector<double>& expected, int* inside = nullptr)
{
  expected.assign(2 * std::size_t(plane.GetNx()) * plane.GetNy(), 0.0);
  int hits = 0;
  for (int j = 0; j < plane.GetNy(); ++j)
    for (int i = 0; i < plane.GetNx(); ++i)
    {
      double o[3];
      for (int c = 0; c < 3; ++c)
        o[c] = plane.Center()[c] + plane.PixelS(i) * plane.Right()[c] +
          plane.PixelT(j) * plane.Up()[c];
      double z0, z1;
      if (!Slab(box, o, plane.Direction(), z0, z1))
        continue;
      double mid[3];
      for (int c = 0; c < 3; ++c)
        mid[c] = o[c] + 0.5 * (z0 + z1) * plane.Direction()[c];
      const std::size_t p = 2 * (std::size_t(j) * plane.GetNx() + i);
      expected[p] = z1 - z0;
      expected[p + 1] = (z1 - z0) * Linear(mid, origin);
      ++hits;
    }
  if (inside)
    *inside = hits;
}

// max |a - b| / max |b| over quantity q of interleaved images (nq quantities).
inline double MaxRelDiff(const std::vector<double>& a, const std::vector<double>& b, int nq, int q,
  double scaleA = 1.0)
{
  double num = 0.0, den = 0.0;
  for (std::size_t p = q; p < b.size(); p += nq)
  {
    if (!std::isfinite(a[p]))
      return std::numeric_limits<double>::infinity();
    num = std::max(num, std::fabs(a[p] * scaleA - b[p]));
    den = std::max(den, std::fabs(b[p]));
  }
  return den > 0 ? num / den : num;
}

inline void RandomView(std::mt19937& rng, double d[3], double up[3])
{
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int k = 0; k < 3; ++k)
  {
    d[k] = uni(rng);
    up[k] = uni(rng);
  }
}

const Box kBox = { { -1.0, -0.8, -0.5 }, { 1.2, 0.9, 0.7 } };
const int kDims[3] = { 12, 10, 9 };

// %.17g of x.
inline std::string Fmt(double x)
{
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", x);
  return buffer;
}

// Worst violation of a property over many cases, for one summarising expectation.
struct Violations
{
  long Count = 0;
  double Worst = 0.0; // largest measured / allowed
  std::string Example;
  void Add(double measured, double allowed, const std::string& what)
  {
    const double ratio = allowed > 0 ? std::fabs(measured) / allowed : std::fabs(measured);
    if (!(std::fabs(measured) <= allowed))
    {
      ++this->Count;
      if (!(ratio <= this->Worst))
      {
        this->Worst = ratio;
        this->Example = what + ": " + Fmt(measured) + " (allowed " + Fmt(allowed) + ")";
      }
    }
  }
};
} // namespace flowimaging_test
#endif
