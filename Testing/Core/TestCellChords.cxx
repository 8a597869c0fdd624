// CellChords: single-cell chords and exact line integrals against closed forms and an
// independent convex-polyhedron clipper (Documentation/physics.md section 5).
#include "CellChords.h"
#include "ImagePlane.h"
#include "Numerics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <map>
#include <random>
#include <vector>

using flowimaging::CellKind;
using flowimaging::CellTets;
using flowimaging::DecomposeCell;
using flowimaging::TetChord;

namespace
{
struct Vec
{
  double x[3];
};

// Chord and integrals of one cell along the ray (s, t) of view coordinates, through the
// public API: DecomposeCell then TetChord for every tet, with the tets' weights.
// `quadratic`: vals hold the gradients after the values (CellTets::Quadratic).
double CellChord(CellKind kind, const std::vector<Vec>& pts, const std::vector<const double*>& vals,
  int nq, double s, double t, double* integral, bool* decomposed = nullptr, bool* met = nullptr,
  bool quadratic = false)
{
  std::vector<const double*> p(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k)
    p[k] = pts[k].x;
  CellTets cell;
  const bool ok = DecomposeCell(kind, p.data(), vals.data(), nq, cell, 0.0, -1, quadratic);
  if (decomposed)
    *decomposed = ok;
  for (int q = 0; q < nq; ++q)
    integral[q] = 0.0;
  if (!ok)
    return 0.0;
  double chord = 0.0;
  TetChord tet;
  for (int k = 0; k < cell.NumberOfTets; ++k)
  {
    const int* v = cell.Tets[k];
    const double* tp[4] = { cell.Points[v[0]], cell.Points[v[1]], cell.Points[v[2]],
      cell.Points[v[3]] };
    const double* tf[4] = { cell.Values[v[0]], cell.Values[v[1]], cell.Values[v[2]],
      cell.Values[v[3]] };
    tet.Setup(tp, tf, nq, quadratic);
    const double c = tet.Integrate(s, t, cell.Weights[k], integral);
    if (met && c != 0.0)
      *met = true; // (some tet holds a chord)
    chord += cell.Weights[k] * c;
  }
  return chord;
}

// Half-space n.x <= c.
struct Plane
{
  double N[3];
  double C;
};

// Independent reference: planes of a convex polyhedron from its faces (any orientation)
// and an interior point.
std::vector<Plane> ConvexPlanes(
  const std::vector<Vec>& pts, const std::vector<std::vector<int>>& faces)
{
  double centre[3] = { 0, 0, 0 };
  for (const Vec& p : pts)
    for (int i = 0; i < 3; ++i)
      centre[i] += p.x[i] / pts.size();
  std::vector<Plane> planes;
  for (const auto& f : faces)
  {
    const double* a = pts[f[0]].x;
    const double* b = pts[f[1]].x;
    const double* c = pts[f[2]].x;
    const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    Plane pl;
    pl.N[0] = u[1] * v[2] - u[2] * v[1];
    pl.N[1] = u[2] * v[0] - u[0] * v[2];
    pl.N[2] = u[0] * v[1] - u[1] * v[0];
    pl.C = pl.N[0] * a[0] + pl.N[1] * a[1] + pl.N[2] * a[2];
    if (pl.N[0] * centre[0] + pl.N[1] * centre[1] + pl.N[2] * centre[2] > pl.C)
    {
      for (double& n : pl.N)
        n = -n;
      pl.C = -pl.C;
    }
    planes.push_back(pl);
  }
  return planes;
}

// Parameter interval [z0, z1] of the line o + z d inside the planes; false if empty.
bool ClipLine(const std::vector<Plane>& planes, const double o[3], const double d[3], double& z0,
  double& z1)
{
  z0 = -1e300;
  z1 = 1e300;
  for (const Plane& pl : planes)
  {
    const double no = pl.N[0] * o[0] + pl.N[1] * o[1] + pl.N[2] * o[2];
    const double nd = pl.N[0] * d[0] + pl.N[1] * d[1] + pl.N[2] * d[2];
    if (nd > 0)
      z1 = std::min(z1, (pl.C - no) / nd);
    else if (nd < 0)
      z0 = std::max(z0, (pl.C - no) / nd);
    else if (no > pl.C)
      return false;
  }
  return z1 > z0;
}

const std::vector<std::vector<int>> kTetFaces = { { 1, 2, 3 }, { 0, 2, 3 }, { 0, 1, 3 },
  { 0, 1, 2 } };
const std::vector<std::vector<int>> kHexFaces = { { 0, 4, 7, 3 }, { 1, 2, 6, 5 }, { 0, 1, 5, 4 },
  { 3, 7, 6, 2 }, { 0, 3, 2, 1 }, { 4, 5, 6, 7 } };

std::vector<Vec> UnitCubeHex()
{
  return { { { 0, 0, 0 } }, { { 1, 0, 0 } }, { { 1, 1, 0 } }, { { 0, 1, 0 } }, { { 0, 0, 1 } },
    { { 1, 0, 1 } }, { { 1, 1, 1 } }, { { 0, 1, 1 } } };
}

// Linear field a + g.x at every vertex: values stored in `store`, pointers returned.
std::vector<const double*> LinearValues(const std::vector<Vec>& pts, const double a,
  const double g[3], std::vector<double>& store, int nq = 1)
{
  store.assign(pts.size() * nq, 0.0);
  std::vector<const double*> vals(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k)
  {
    const double f = a + g[0] * pts[k].x[0] + g[1] * pts[k].x[1] + g[2] * pts[k].x[2];
    for (int q = 0; q < nq; ++q)
      store[k * nq + q] = (q + 1) * f;
    vals[k] = &store[k * nq];
  }
  return vals;
}

double SixVolume(const double* a, const double* b, const double* c, const double* d)
{
  const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double w[3] = { d[0] - a[0], d[1] - a[1], d[2] - a[2] };
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
    u[2] * (v[0] * w[1] - v[1] * w[0]);
}
} // namespace

TEST(CellChords, NumberOfVertices)
{
  EXPECT_EQ(flowimaging::NumberOfVertices(CellKind::Tetra), 4);
  EXPECT_EQ(flowimaging::NumberOfVertices(CellKind::Pyramid), 5);
  EXPECT_EQ(flowimaging::NumberOfVertices(CellKind::Wedge), 6);
  EXPECT_EQ(flowimaging::NumberOfVertices(CellKind::Hexahedron), 8);
  EXPECT_EQ(flowimaging::NumberOfVertices(CellKind::Voxel), 8);
  EXPECT_EQ(flowimaging::NumberOfVertices(static_cast<CellKind>(5)), 0); // VTK triangle
}

TEST(CellChords, UnitRightTetChordAndLinearIntegral)
{
  const double p[4][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
  const double a = 0.7, b = -1.3, c = 2.1, d = 0.4;
  double f[4][2];
  for (int k = 0; k < 4; ++k)
  {
    f[k][0] = a + b * p[k][0] + c * p[k][1] + d * p[k][2];
    f[k][1] = 1.0;
  }
  const double* pp[4] = { p[0], p[1], p[2], p[3] };
  const double* ff[4] = { f[0], f[1], f[2], f[3] };
  TetChord tet;
  tet.Setup(pp, ff, 2);
  EXPECT_EQ(tet.Bounds()[0], 0.0);
  EXPECT_EQ(tet.Bounds()[1], 1.0);
  EXPECT_EQ(tet.Bounds()[2], 0.0);
  EXPECT_EQ(tet.Bounds()[3], 1.0);

  double integral[2] = { 0, 0 };
  const double chord = tet.Integrate(0.2, 0.3, 1.0, integral);
  EXPECT_NEAR(chord, 0.5, 1e-15);
  // int_0^{0.5} (a + b s + c t + d z) dz
  EXPECT_NEAR(integral[0], 0.5 * (a + b * 0.2 + c * 0.3) + d * 0.125, 1e-14);
  EXPECT_NEAR(integral[1], 0.5, 1e-15);

  // Weight scales the integral (not the returned chord) and integrals accumulate.
  const double chord2 = tet.Integrate(0.2, 0.3, -2.0, integral);
  EXPECT_NEAR(chord2, 0.5, 1e-15);
  EXPECT_NEAR(integral[1], 0.5 - 1.0, 1e-15);

  // Random interior rays: chord 1 - s - t; misses give 0 and add nothing.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int n = 0; n < 500; ++n)
  {
    const double s = 1.4 * uni(rng) - 0.2, t = 1.4 * uni(rng) - 0.2;
    double in[2] = { 0, 0 };
    const double ch = tet.Integrate(s, t, 1.0, in);
    const double L = 1.0 - s - t;
    if (s > 1e-12 && t > 1e-12 && L > 1e-12)
    {
      EXPECT_NEAR(ch, L, 1e-14);
      EXPECT_NEAR(in[0], L * (a + b * s + c * t) + d * 0.5 * L * L, 1e-13);
      EXPECT_NEAR(in[1], L, 1e-14);
    }
    else if (s < -1e-12 || t < -1e-12 || L < -1e-12)
    {
      EXPECT_EQ(ch, 0.0);
      EXPECT_EQ(in[0], 0.0);
      EXPECT_EQ(in[1], 0.0);
    }
  }
}

TEST(CellChords, TetTieRulesOnTheBoundary)
{
  // The ray is treated as moved by (delta, delta^2), delta -> 0+ (CellChords.h).
  const double p[4][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
  const double one[1] = { 1.0 };
  const double* pp[4] = { p[0], p[1], p[2], p[3] };
  const double* ff[4] = { one, one, one, one };
  TetChord tet;
  tet.Setup(pp, ff, 1);
  double in[1] = { 0 };
  EXPECT_NEAR(tet.Integrate(0.0, 0.25, 1.0, in), 0.75, 1e-15); // face s = 0: moved inside
  EXPECT_NEAR(tet.Integrate(0.25, 0.0, 1.0, in), 0.75, 1e-15); // edge t = 0: moved inside
  EXPECT_NEAR(tet.Integrate(0.0, 0.0, 1.0, in), 1.0, 1e-15);   // vertex: moved inside
  EXPECT_EQ(tet.Integrate(0.5, 0.5, 1.0, in), 0.0);            // s + t = 1: moved outside
  EXPECT_EQ(tet.Integrate(0.0, 1.0, 1.0, in), 0.0);            // vertex (0, 1): outside
  EXPECT_EQ(tet.Integrate(1.0, 0.0, 1.0, in), 0.0);            // vertex (1, 0): outside
}

TEST(CellChords, TetChordIndependentOfVertexOrder)
{
  const double base[4][3] = { { 0.1, 0.2, -0.3 }, { 1.2, 0.1, 0.4 }, { 0.3, 1.1, 0.2 },
    { 0.5, 0.4, 1.3 } };
  const double one[1] = { 1.0 };
  int perm[4] = { 0, 1, 2, 3 };
  double reference = -1.0;
  do
  {
    const double* pp[4] = { base[perm[0]], base[perm[1]], base[perm[2]], base[perm[3]] };
    const double* ff[4] = { one, one, one, one };
    TetChord tet;
    tet.Setup(pp, ff, 1);
    double in[1] = { 0 };
    const double ch = tet.Integrate(0.45, 0.5, 1.0, in);
    EXPECT_GT(ch, 0.0);
    if (reference < 0)
      reference = ch;
    EXPECT_NEAR(ch, reference, 1e-14);
    EXPECT_NEAR(in[0], ch, 1e-15);
  } while (std::next_permutation(perm, perm + 4));
}

TEST(CellChords, ObliqueViewTetAgainstWorldClipping)
{
  // A world-space tet seen along random directions: TetChord on the view coordinates
  // against clipping the world ray c + s u + t v + z d by the tet's four half-spaces.
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const std::vector<Vec> world = { { { 0.1, -0.2, 0.0 } }, { { 1.1, 0.3, -0.2 } },
    { { -0.3, 0.9, 0.4 } }, { { 0.2, 0.1, 1.2 } } };
  const double a = 0.3, g[3] = { 1.5, -0.7, 2.2 };
  const auto planes = ConvexPlanes(world, kTetFaces);
  int hitsSeen = 0;
  for (int view = 0; view < 20; ++view)
  {
    flowimaging::ImagePlane plane;
    const double d[3] = { uni(rng), uni(rng), uni(rng) }, up[3] = { uni(rng), uni(rng), uni(rng) };
    const double c[3] = { 0.3 * uni(rng), 0.3 * uni(rng), 0.3 * uni(rng) };
    ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
    double stz[4][3], f[4];
    for (int k = 0; k < 4; ++k)
    {
      plane.ToView(world[k].x, stz[k]);
      f[k] = a + g[0] * world[k].x[0] + g[1] * world[k].x[1] + g[2] * world[k].x[2];
    }
    const double* pp[4] = { stz[0], stz[1], stz[2], stz[3] };
    const double* ff[4] = { &f[0], &f[1], &f[2], &f[3] };
    TetChord tet;
    tet.Setup(pp, ff, 1);
    for (int n = 0; n < 100; ++n)
    {
      const double s = 1.2 * uni(rng), t = 1.2 * uni(rng);
      double in[1] = { 0 };
      const double ch = tet.Integrate(s, t, 1.0, in);
      double o[3], z0, z1;
      for (int i = 0; i < 3; ++i)
        o[i] = c[i] + s * plane.Right()[i] + t * plane.Up()[i];
      if (ClipLine(planes, o, plane.Direction(), z0, z1))
      {
        ++hitsSeen;
        EXPECT_NEAR(ch, z1 - z0, 1e-12);
        const double zm = 0.5 * (z0 + z1);
        double fm = a;
        for (int i = 0; i < 3; ++i)
          fm += g[i] * (o[i] + zm * plane.Direction()[i]);
        EXPECT_NEAR(in[0], (z1 - z0) * fm, 1e-11);
      }
      else
        EXPECT_NEAR(ch, 0.0, 1e-12);
    }
  }
  EXPECT_GT(hitsSeen, 200);
}

TEST(CellChords, KuhnCubeTetsCoverEveryRayOnce)
{
  // The six Kuhn tets of the unit cube, rays on a 1/8 lattice (through vertices, edges,
  // face diagonals and the body diagonal): summed chords are exactly 1 inside
  // [0,1) x [0,1) (tie rule) and 0 elsewhere, never 0 or 2 inside.
  const double corner[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 1, 1, 0 }, { 0, 0, 1 },
    { 1, 0, 1 }, { 0, 1, 1 }, { 1, 1, 1 } };
  const int axes[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
    { 2, 1, 0 } };
  const double one[1] = { 1.0 };
  std::vector<TetChord> tets(6);
  for (int k = 0; k < 6; ++k)
  {
    const int b0 = 1 << axes[k][0], b1 = b0 | (1 << axes[k][1]);
    const double* pp[4] = { corner[0], corner[b0], corner[b1], corner[7] };
    const double* ff[4] = { one, one, one, one };
    tets[k].Setup(pp, ff, 1);
  }
  for (int i = -2; i <= 10; ++i)
    for (int j = -2; j <= 10; ++j)
    {
      const double s = i / 8.0, t = j / 8.0;
      double sum = 0.0, in[1] = { 0 };
      for (const TetChord& tet : tets)
        sum += tet.Integrate(s, t, 1.0, in);
      const bool inside = s >= 0 && s < 1 && t >= 0 && t < 1;
      EXPECT_NEAR(sum, inside ? 1.0 : 0.0, 1e-15) << "s=" << s << " t=" << t;
      EXPECT_NEAR(in[0], sum, 1e-15);
    }
}

TEST(CellChords, DecompositionsHaveTheCellsVolume)
{
  // Sum over the tets of weight * |volume| is the cell volume (independent closed forms);
  // convex cells have all weights +1.
  struct Case
  {
    CellKind Kind;
    std::vector<Vec> Points;
    int Tets;
    double Volume;
  };
  const std::vector<Case> cases = {
    { CellKind::Tetra, { { { 0, 0, 0 } }, { { 1, 0, 0 } }, { { 0, 1, 0 } }, { { 0, 0, 1 } } }, 1,
      1.0 / 6 },
    { CellKind::Pyramid,
      { { { 0, 0, 0 } }, { { 1, 0, 0 } }, { { 1, 1, 0 } }, { { 0, 1, 0 } }, { { 0.5, 0.5, 1 } } },
      2, 1.0 / 3 },
    { CellKind::Wedge,
      { { { 0, 0, 0 } }, { { 0, 1, 0 } }, { { 1, 0, 0 } }, { { 0, 0, 2 } }, { { 0, 1, 2 } },
        { { 1, 0, 2 } } },
      8, 1.0 },
    { CellKind::Hexahedron, UnitCubeHex(), 12, 1.0 },
    { CellKind::Voxel,
      { { { 0, 0, 0 } }, { { 2, 0, 0 } }, { { 0, 1, 0 } }, { { 2, 1, 0 } }, { { 0, 0, 1 } },
        { { 2, 0, 1 } }, { { 0, 1, 1 } }, { { 2, 1, 1 } } },
      12, 2.0 },
  };
  for (const Case& cs : cases)
  {
    std::vector<double> store(cs.Points.size());
    std::vector<const double*> vals(cs.Points.size());
    for (std::size_t k = 0; k < cs.Points.size(); ++k)
    {
      store[k] = double(k);
      vals[k] = &store[k];
    }
    std::vector<const double*> p(cs.Points.size());
    for (std::size_t k = 0; k < p.size(); ++k)
      p[k] = cs.Points[k].x;
    CellTets cell;
    ASSERT_TRUE(DecomposeCell(cs.Kind, p.data(), vals.data(), 1, cell)) << int(cs.Kind);
    EXPECT_EQ(cell.NumberOfTets, cs.Tets) << int(cs.Kind);
    double volume = 0.0;
    for (int t = 0; t < cell.NumberOfTets; ++t)
    {
      const int* v = cell.Tets[t];
      EXPECT_EQ(cell.Weights[t], 1.0);
      volume += cell.Weights[t] *
        std::fabs(SixVolume(cell.Points[v[0]], cell.Points[v[1]], cell.Points[v[2]],
          cell.Points[v[3]])) /
        6.0;
    }
    EXPECT_NEAR(volume, cs.Volume, 1e-14) << int(cs.Kind);
    if (cs.Tets > 2)
    {
      // Centroid value is the mean of the vertex values.
      const double mean = (cs.Points.size() - 1) / 2.0;
      EXPECT_NEAR(cell.CentroidValues[0], mean, 1e-14);
    }
  }
}

TEST(CellChords, UnitCubeHexAndVoxel)
{
  const std::vector<Vec> hex = UnitCubeHex();
  // Voxel order: x fastest, then y, then z.
  const std::vector<Vec> voxel = { { { 0, 0, 0 } }, { { 1, 0, 0 } }, { { 0, 1, 0 } },
    { { 1, 1, 0 } }, { { 0, 0, 1 } }, { { 1, 0, 1 } }, { { 0, 1, 1 } }, { { 1, 1, 1 } } };
  const double a = -0.4, g[3] = { 0.9, 1.7, -2.3 };
  std::vector<double> hs, vs;
  const auto hv = LinearValues(hex, a, g, hs, 2);
  const auto vv = LinearValues(voxel, a, g, vs, 2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int n = 0; n < 300; ++n)
  {
    // Include the exact centre ray (through the centroid vertex of all 12 tets).
    const double s = n == 0 ? 0.5 : uni(rng), t = n == 0 ? 0.5 : uni(rng);
    const double exact = a + g[0] * s + g[1] * t + g[2] * 0.5; // f at the chord midpoint
    double in[2];
    EXPECT_NEAR(CellChord(CellKind::Hexahedron, hex, hv, 2, s, t, in), 1.0, 1e-14);
    EXPECT_NEAR(in[0], exact, 1e-13);
    EXPECT_NEAR(in[1], 2 * exact, 1e-13);
    EXPECT_NEAR(CellChord(CellKind::Voxel, voxel, vv, 2, s, t, in), 1.0, 1e-14);
    EXPECT_NEAR(in[0], exact, 1e-13);
  }
  double in[2];
  EXPECT_EQ(CellChord(CellKind::Hexahedron, hex, hv, 2, 1.5, 0.5, in), 0.0);
  EXPECT_EQ(in[0], 0.0);
  EXPECT_EQ(CellChord(CellKind::Voxel, voxel, vv, 2, 0.5, -0.01, in), 0.0);
}

TEST(CellChords, ParallelepipedHexAgainstClipping)
{
  // An affine image of the unit cube (planar faces, convex) in view coordinates, with a
  // linear field: exact chords and integrals everywhere, including boundary-grazing rays.
  const double A[3][3] = { { 1.2, 0.3, -0.4 }, { -0.2, 0.9, 0.5 }, { 0.35, -0.6, 1.1 } };
  const double shift[3] = { 0.1, -0.2, 0.3 };
  std::vector<Vec> pts = UnitCubeHex();
  for (Vec& p : pts)
  {
    const Vec q = p;
    for (int i = 0; i < 3; ++i)
      p.x[i] = shift[i] + A[i][0] * q.x[0] + A[i][1] * q.x[1] + A[i][2] * q.x[2];
  }
  const double a = 1.0, g[3] = { -0.3, 0.8, 1.9 };
  std::vector<double> store;
  const auto vals = LinearValues(pts, a, g, store);
  const auto planes = ConvexPlanes(pts, kHexFaces);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 2.0);
  int hits = 0;
  for (int n = 0; n < 1000; ++n)
  {
    const double s = uni(rng), t = uni(rng);
    double in[1];
    const double ch = CellChord(CellKind::Hexahedron, pts, vals, 1, s, t, in);
    const double o[3] = { s, t, 0 }, d[3] = { 0, 0, 1 };
    double z0, z1;
    if (ClipLine(planes, o, d, z0, z1))
    {
      ++hits;
      EXPECT_NEAR(ch, z1 - z0, 1e-13);
      EXPECT_NEAR(in[0], (z1 - z0) * (a + g[0] * s + g[1] * t + g[2] * 0.5 * (z0 + z1)), 1e-12);
    }
    else
      EXPECT_NEAR(ch, 0.0, 1e-13);
  }
  EXPECT_GT(hits, 200);
}

TEST(CellChords, WedgeChords)
{
  const double one = 1.0;
  // Upright: triangle (0,0), (1,0), (0,1) in (s, t), z in [0, 2]: chord 2 inside.
  {
    const std::vector<Vec> w = { { { 0, 0, 0 } }, { { 1, 0, 0 } }, { { 0, 1, 0 } },
      { { 0, 0, 2 } }, { { 1, 0, 2 } }, { { 0, 1, 2 } } };
    const std::vector<const double*> v(6, &one);
    double in[1];
    EXPECT_NEAR(CellChord(CellKind::Wedge, w, v, 1, 0.2, 0.3, in), 2.0, 1e-14);
    EXPECT_NEAR(in[0], 2.0, 1e-14);
    EXPECT_NEAR(CellChord(CellKind::Wedge, w, v, 1, 0.6, 0.39, in), 2.0, 1e-14);
    EXPECT_NEAR(CellChord(CellKind::Wedge, w, v, 1, 0.6, 0.41, in), 0.0, 1e-14);
  }
  // Lying on its side: triangle (0,0), (1,0), (0,1) in (s, z), extruded along t in
  // [0, 1]: chord 1 - s.
  {
    const std::vector<Vec> w = { { { 0, 0, 0 } }, { { 1, 0, 0 } }, { { 0, 0, 1 } },
      { { 0, 1, 0 } }, { { 1, 1, 0 } }, { { 0, 1, 1 } } };
    const double a = 0.5, g[3] = { 1.0, -2.0, 3.0 };
    std::vector<double> store;
    const auto vals = LinearValues(w, a, g, store);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int n = 0; n < 200; ++n)
    {
      const double s = uni(rng), t = uni(rng);
      double in[1];
      const double L = 1.0 - s;
      EXPECT_NEAR(CellChord(CellKind::Wedge, w, vals, 1, s, t, in), L, 1e-14);
      EXPECT_NEAR(in[0], L * (a + g[0] * s + g[1] * t + g[2] * 0.5 * L), 1e-13);
    }
  }
}

TEST(CellChords, PyramidChords)
{
  // Square base [0,1]^2 at z = 0, apex (0.5, 0.5, 1): chord 1 - 2 max(|s-.5|, |t-.5|).
  const std::vector<Vec> p = { { { 0, 0, 0 } }, { { 1, 0, 0 } }, { { 1, 1, 0 } }, { { 0, 1, 0 } },
    { { 0.5, 0.5, 1 } } };
  const double a = 0.25, g[3] = { 2.0, 1.0, -1.5 };
  std::vector<double> store;
  const auto vals = LinearValues(p, a, g, store);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> uni(-0.1, 1.1);
  for (int n = 0; n < 300; ++n)
  {
    const double s = n == 0 ? 0.5 : uni(rng), t = n == 0 ? 0.5 : uni(rng);
    const double L = std::max(0.0, 1.0 - 2.0 * std::max(std::fabs(s - 0.5), std::fabs(t - 0.5)));
    double in[1];
    EXPECT_NEAR(CellChord(CellKind::Pyramid, p, vals, 1, s, t, in), L, 1e-14) << s << " " << t;
    EXPECT_NEAR(in[0], L * (a + g[0] * s + g[1] * t + g[2] * 0.5 * L), 1e-13);
  }
  // Pyramid on its side: base in the plane s = 0, apex at s = 1: chord along z of the
  // cross-section at s is a square of half-width (1 - s)/2 around (t, z) = (.5, .5).
  const std::vector<Vec> side = { { { 0, 0, 0 } }, { { 0, 1, 0 } }, { { 0, 1, 1 } },
    { { 0, 0, 1 } }, { { 1, 0.5, 0.5 } } };
  const double one = 1.0;
  const std::vector<const double*> ones(5, &one);
  for (int n = 0; n < 200; ++n)
  {
    const double s = uni(rng), t = uni(rng);
    const double h = 0.5 * (1.0 - s);
    const double L = (s > 0 && s < 1 && std::fabs(t - 0.5) < h) ? 2.0 * h : 0.0;
    double in[1];
    EXPECT_NEAR(CellChord(CellKind::Pyramid, side, ones, 1, s, t, in), L, 1e-14);
  }
}

TEST(CellChords, CellDataGivesValueTimesChord)
{
  const std::vector<Vec> hex = UnitCubeHex();
  const double cellValue[3] = { 2.5, -1.0, 0.0 };
  const std::vector<const double*> vals(8, cellValue);
  std::vector<Vec> tilted = hex;
  for (Vec& p : tilted)
    p.x[2] += 0.3 * p.x[0] - 0.2 * p.x[1]; // shear: chord still 1 along z
  double in[3];
  EXPECT_NEAR(CellChord(CellKind::Hexahedron, tilted, vals, 3, 0.37, 0.81, in), 1.0, 1e-14);
  EXPECT_NEAR(in[0], 2.5, 1e-14);
  EXPECT_NEAR(in[1], -1.0, 1e-14);
  EXPECT_EQ(in[2], 0.0);
  const std::vector<Vec> tet = { { { 0, 0, 0 } }, { { 2, 0, 0 } }, { { 0, 2, 0 } },
    { { 0, 0, 2 } } };
  const std::vector<const double*> tv(4, cellValue);
  const double ch = CellChord(CellKind::Tetra, tet, tv, 3, 0.5, 0.25, in);
  EXPECT_NEAR(ch, 1.25, 1e-14);
  EXPECT_NEAR(in[0], 2.5 * 1.25, 1e-14);
  EXPECT_NEAR(in[1], -1.25, 1e-14);
}

TEST(CellChords, NonStarShapedHexUsesSignedTets)
{
  // Unit cube whose bottom quad is folded up along the diagonal 0-2 to z = 0.9: the cell
  // is the region between the folded bottom z = 0.9 (1 - |s - t|) and the top z = 1, so
  // its chord is 0.1 + 0.9 |s - t|. The centroid (z = 0.725) lies below the fold, outside
  // the cell: some tets of the centroid cone are inverted and must be subtracted.
  std::vector<Vec> pts = UnitCubeHex();
  pts[0].x[2] = 0.9;
  pts[2].x[2] = 0.9;
  const double one = 1.0;
  const std::vector<const double*> vals(8, &one);
  std::vector<const double*> p(8);
  for (int k = 0; k < 8; ++k)
    p[k] = pts[k].x;
  CellTets cell;
  ASSERT_TRUE(DecomposeCell(CellKind::Hexahedron, p.data(), vals.data(), 1, cell));
  double volume = 0.0;
  int negative = 0;
  for (int t = 0; t < cell.NumberOfTets; ++t)
  {
    const int* v = cell.Tets[t];
    const double six =
      SixVolume(cell.Points[v[0]], cell.Points[v[1]], cell.Points[v[2]], cell.Points[v[3]]);
    volume += cell.Weights[t] * std::fabs(six) / 6.0;
    negative += cell.Weights[t] < 0;
  }
  EXPECT_GT(negative, 0);
  EXPECT_NEAR(volume, 0.1 + 0.9 / 3.0, 1e-14);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int n = 0; n < 300; ++n)
  {
    const double s = uni(rng), t = uni(rng);
    double in[1];
    const double ch = CellChord(CellKind::Hexahedron, pts, vals, 1, s, t, in);
    EXPECT_NEAR(ch, 0.1 + 0.9 * std::fabs(s - t), 1e-13) << s << " " << t;
    EXPECT_NEAR(in[0], ch, 1e-13);
  }
}

TEST(CellChords, DegenerateCells)
{
  const double one = 1.0;
  const std::vector<const double*> vals(8, &one);
  double in[1];
  bool ok = true;
  // Flat sheet: top face on the bottom face.
  {
    std::vector<Vec> pts = UnitCubeHex();
    for (int k = 4; k < 8; ++k)
      pts[k] = pts[k - 4];
    EXPECT_EQ(CellChord(CellKind::Hexahedron, pts, vals, 1, 0.5, 0.5, in, &ok), 0.0);
    EXPECT_FALSE(ok);
    // A tilted flat sheet (rounding-level volume): finite, ~zero chords.
    for (Vec& p : pts)
      p.x[2] = 0.3 * p.x[0] + 0.7 * p.x[1] + 0.1;
    for (int n = 0; n < 50; ++n)
    {
      const double ch = CellChord(CellKind::Hexahedron, pts, vals, 1, 0.02 * n, 0.5, in);
      EXPECT_TRUE(std::isfinite(ch));
      EXPECT_TRUE(std::isfinite(in[0]));
      EXPECT_NEAR(ch, 0.0, 1e-12);
    }
  }
  // Everything on one point.
  {
    const std::vector<Vec> pts(8, Vec{ { 0.5, 0.5, 0.5 } });
    EXPECT_EQ(CellChord(CellKind::Hexahedron, pts, vals, 1, 0.5, 0.5, in, &ok), 0.0);
    EXPECT_FALSE(ok);
  }
  // Hex with 3 == 0 and 7 == 4: the face x = 0 collapses to an edge and the cell is the
  // wedge over the triangle (0,0), (1,0), (1,1): chord 1 where t < s.
  {
    std::vector<Vec> pts = UnitCubeHex();
    pts[3] = pts[0];
    pts[7] = pts[4];
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int n = 0; n < 300; ++n)
    {
      const double s = uni(rng), t = uni(rng);
      const double ch = CellChord(CellKind::Hexahedron, pts, vals, 1, s, t, in, &ok);
      EXPECT_TRUE(ok);
      EXPECT_NEAR(ch, t < s ? 1.0 : 0.0, 1e-13) << s << " " << t;
      EXPECT_NEAR(in[0], ch, 1e-13);
    }
  }
  // Hex collapsed to a pyramid (top face to one point over the base centre).
  {
    std::vector<Vec> pts = UnitCubeHex();
    for (int k = 4; k < 8; ++k)
      pts[k] = Vec{ { 0.5, 0.5, 1.0 } };
    std::mt19937 rng(10);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int n = 0; n < 300; ++n)
    {
      const double s = uni(rng), t = uni(rng);
      const double L = 1.0 - 2.0 * std::max(std::fabs(s - 0.5), std::fabs(t - 0.5));
      EXPECT_NEAR(CellChord(CellKind::Hexahedron, pts, vals, 1, s, t, in), L, 1e-13);
    }
  }
  // Zero-volume tets: coplanar (horizontal and tilted) and with repeated points.
  {
    const std::vector<std::vector<Vec>> flats = {
      { { { 0, 0, 0 } }, { { 1, 0, 0 } }, { { 0, 1, 0 } }, { { 0.3, 0.3, 0 } } },
      { { { 0, 0, 0 } }, { { 1, 0, 0.5 } }, { { 0, 1, 0.25 } }, { { 1, 1, 0.75 } } },
      { { { 0, 0, 0 } }, { { 1, 0, 0 } }, { { 0, 1, 0 } }, { { 0, 1, 0 } } },
      { { { 0, 0, 0 } }, { { 0, 0, 1 } }, { { 1, 1, 0 } }, { { 1, 1, 1 } } }, // vertical
      { { { 0.2, 0.2, 0 } }, { { 0.2, 0.2, 0 } }, { { 0.2, 0.2, 0 } }, { { 0.2, 0.2, 1 } } },
    };
    for (const auto& pts : flats)
    {
      EXPECT_EQ(CellChord(CellKind::Tetra, pts, vals, 1, 0.2, 0.2, in, &ok), 0.0);
      EXPECT_FALSE(ok);
      const double* pp[4] = { pts[0].x, pts[1].x, pts[2].x, pts[3].x };
      const double* ff[4] = { &one, &one, &one, &one };
      TetChord tet;
      tet.Setup(pp, ff, 1);
      for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 20; ++j)
        {
          double acc[1] = { 0 };
          const double ch = tet.Integrate(0.05 * i, 0.05 * j, 1.0, acc);
          EXPECT_TRUE(std::isfinite(ch) && std::isfinite(acc[0]));
          EXPECT_NEAR(ch, 0.0, 1e-14);
        }
    }
  }
}

// CellSweep integrates all tets of a cell at once, sharing their edges and faces; it must
// add to every ray exactly what TetChord::Integrate of each tet adds (the same bits), with
// the edge and face tests vectorised or not, and its row span must hold every ray that
// meets a tet.
// Cells for the sweep tests: a cube, a voxel, 12 warped hexahedra (4 far from convex), a
// wedge, a pyramid, a tet and 3 degenerate hexahedra.
struct SweepCase
{
  CellKind Kind;
  std::vector<Vec> Points;
};

std::vector<SweepCase> SweepCases(std::mt19937& rng)
{
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  using Case = SweepCase;
  std::vector<Case> cases;
  const std::vector<Vec> cube = UnitCubeHex();
  cases.push_back({ CellKind::Hexahedron, cube });
  cases.push_back({ CellKind::Voxel,
    { cube[0], cube[1], cube[3], cube[2], cube[4], cube[5], cube[7], cube[6] } });
  for (int n = 0; n < 12; ++n) // warped hexahedra, some far from convex
  {
    std::vector<Vec> pts = cube;
    const double amplitude = n < 8 ? 0.25 : 0.6;
    for (Vec& p : pts)
      for (double& x : p.x)
        x += amplitude * (uni(rng) - 0.5);
    cases.push_back({ CellKind::Hexahedron, pts });
  }
  cases.push_back({ CellKind::Wedge,
    { { { 0, 0, 0 } }, { { 1, 0, 0.1 } }, { { 0, 1, 0 } }, { { 0.1, 0, 1 } }, { { 1, 0.2, 1 } },
      { { 0, 1, 1.2 } } } });
  cases.push_back({ CellKind::Pyramid,
    { { { 0, 0, 0 } }, { { 1, 0, 0.2 } }, { { 1, 1, 0 } }, { { 0, 1, 0.1 } }, { { 0.4, 0.6, 1 } } } });
  cases.push_back(
    { CellKind::Tetra, { { { 0, 0, 0 } }, { { 1, 0, 0.3 } }, { { 0.2, 1, 0 } }, { { 0.5, 0.4, 1 } } } });
  {
    std::vector<Vec> pts = cube; // face x = 0 collapsed to an edge
    pts[3] = pts[0];
    pts[7] = pts[4];
    cases.push_back({ CellKind::Hexahedron, pts });
    pts = cube; // top face collapsed to a point
    for (int k = 4; k < 8; ++k)
      pts[k] = Vec{ { 0.5, 0.5, 1.0 } };
    cases.push_back({ CellKind::Hexahedron, pts });
    pts = cube; // a tilted sheet of rounding-level volume
    for (int k = 4; k < 8; ++k)
      pts[k] = pts[k - 4];
    for (Vec& p : pts)
      p.x[2] = 0.3 * p.x[0] + 0.7 * p.x[1] + 0.1;
    pts[6].x[2] += 1e-15;
    cases.push_back({ CellKind::Hexahedron, pts });
  }
  return cases;
}

// A sweep case decomposed with random values (nq per vertex, in [-0.3, 0.7)), which it
// holds.
// `quadratic`: random gradients after the values too (the quadratic interpolant), half of
// the cells with one vertex's value jumped by 1 (so that the limiter acts on some edges),
// a quarter with a shock-flagged vertex.
struct RandomValuedCell
{
  std::vector<double> Store;
  std::vector<const double*> Values; // per vertex, into Store
  CellTets Cell;

  bool Decompose(const SweepCase& cs, int nq, std::mt19937& rng, bool quadratic = false)
  {
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    const std::size_t per = std::size_t(quadratic ? flowimaging::QuadraticValuesPerPoint(nq) : nq);
    this->Store.resize(cs.Points.size() * per);
    for (double& v : this->Store)
      v = uni(rng) - 0.3;
    if (quadratic)
    {
      for (std::size_t k = 0; k < cs.Points.size(); ++k)
        this->Store[k * per + 4 * std::size_t(nq)] = 0.0;
      if (uni(rng) < 0.5)
        this->Store[0] += 1.0;
      if (uni(rng) < 0.25)
        this->Store[per + 4 * std::size_t(nq)] = 1.0;
    }
    std::vector<const double*> p(cs.Points.size());
    this->Values.resize(cs.Points.size());
    for (std::size_t k = 0; k < cs.Points.size(); ++k)
    {
      p[k] = cs.Points[k].x;
      this->Values[k] = &this->Store[k * per];
    }
    return DecomposeCell(cs.Kind, p.data(), this->Values.data(), nq, this->Cell, 0.0, -1, quadratic);
  }
};

// visit(cs, nq, cell) for every sweep case that decomposes, with random values of each of
// `counts` quantities, for the linear and (`quadratic`) the quadratic interpolant.
template <typename Visit>
void ForEachRandomValuedCell(
  std::mt19937& rng, std::initializer_list<int> counts, Visit&& visit, bool quadratic = true)
{
  for (const SweepCase& cs : SweepCases(rng))
    for (int nq : counts)
      for (const bool quad : { false, true })
      {
        if (quad && !quadratic)
          continue;
        RandomValuedCell valued;
        if (valued.Decompose(cs, nq, rng, quad))
          visit(cs, nq, valued.Cell);
      }
}

// A cell's sweep adds what TetChord::Integrate of its tets adds: the same hit tests (so the
// same rays meet it) and sums equal to rounding (crossings from the faces' planes), and its
// SSE2 and portable loops the same bits.
TEST(CellChords, CellSweepAddsWhatItsTetsAdd)
{
  using flowimaging::CellSweep;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const std::vector<SweepCase> cases = SweepCases(rng);
  const std::vector<Vec> cube = UnitCubeHex();

  int compared = 0, hitRays = 0, faceForm = 0, linearCells = 0;
  double worst = 0.0;
  for (const SweepCase& cs : cases)
    for (int nq : { 1, 4, 8 })
      for (const bool quadratic : { false, true })
    {
      RandomValuedCell valued;
      if (!valued.Decompose(cs, nq, rng, quadratic))
        continue;
      const CellTets& cell = valued.Cell;
      // Rays: random ones, through every vertex, and along the rows of the vertices.
      std::vector<std::pair<double, double>> rays;
      for (int n = 0; n < 400; ++n)
        rays.emplace_back(1.6 * uni(rng) - 0.3, 1.6 * uni(rng) - 0.3);
      for (const Vec& a : cs.Points)
      {
        rays.emplace_back(a.x[0], a.x[1]);
        for (const Vec& b : cs.Points)
          rays.emplace_back(0.5 * (a.x[0] + b.x[0]), a.x[1]);
      }
      std::vector<double> first(rays.size() * nq); // the SSE2 pass's sums
      for (const bool vectorised : { true, false })
      {
        CellSweep sweep;
        sweep.SetVectorised(vectorised);
        ASSERT_TRUE(sweep.Setup(cell, nq));
        // (Quadratic cells keep the chords; most linear ones are summed in face form.)
        EXPECT_TRUE(!quadratic || !sweep.InFaceForm());
        faceForm += sweep.InFaceForm();
        linearCells += !quadratic;
        for (std::size_t r = 0; r < rays.size(); ++r)
        {
          const auto& ray = rays[r];
          double expected[flowimaging::kMaxQuantities] = {};
          double got[flowimaging::kMaxQuantities] = {};
          bool met = false;
          CellChord(cs.Kind, cs.Points, valued.Values, nq, ray.first, ray.second, expected, nullptr,
            &met, quadratic);
          double sLo, sHi;
          const bool row = sweep.BeginRow(ray.second, sLo, sHi);
          sweep.AddRay(ray.first, got);
          if (met)
          {
            ++hitRays;
            EXPECT_TRUE(row && sLo <= ray.first && ray.first <= sHi)
              << ray.first << " " << ray.second << " kind " << int(cs.Kind);
          }
          // (Crossings from the faces' planes: equal to TetChord's to rounding; unit
          // cells, values below 1.)
          for (int q = 0; q < nq; ++q)
          {
            worst = std::max(worst, std::fabs(got[q] - expected[q]));
            EXPECT_NEAR(got[q], expected[q], 1e-14)
              << " kind " << int(cs.Kind) << " ray " << ray.first << " " << ray.second
              << " nq " << nq << " vec " << vectorised << " quadratic " << quadratic;
          }
          // The SSE2 and the portable loop: the same bits.
          if (vectorised)
            std::memcpy(&first[r * nq], got, sizeof(double) * nq);
          else
            EXPECT_EQ(std::memcmp(&first[r * nq], got, sizeof(double) * nq), 0);
          ++compared;
        }
      }
    }
  EXPECT_GT(compared, 20000);
  EXPECT_GT(hitRays, 5000);
  EXPECT_GT(faceForm, linearCells / 2);
  EXPECT_LT(faceForm, linearCells); // (the collapsed cells' slivers keep the chords)
  std::printf("[ measured ] cell sweeps against their tets: largest difference %.3g; %d of %d "
              "linear cells in face form\n", worst, faceForm, linearCells);

  // Tets that are no decomposition of one cell (every vertex triple of 9 points a face)
  // hold more distinct faces than the sweep keeps: Setup says so.
  CellTets scattered;
  std::vector<const double*> p(8), vals(8);
  for (int k = 0; k < 8; ++k)
  {
    p[k] = cube[k].x;
    vals[k] = cube[k].x;
  }
  ASSERT_TRUE(DecomposeCell(CellKind::Hexahedron, p.data(), vals.data(), 1, scattered));
  const int quads[12][4] = { { 0, 1, 2, 3 }, { 4, 5, 6, 7 }, { 0, 2, 4, 6 }, { 1, 3, 5, 7 },
    { 0, 5, 2, 8 }, { 1, 6, 3, 8 }, { 2, 7, 0, 4 }, { 3, 4, 1, 8 }, { 0, 6, 5, 8 },
    { 1, 7, 4, 2 }, { 2, 8, 7, 5 }, { 3, 6, 8, 0 } };
  for (int t = 0; t < 12; ++t)
    for (int k = 0; k < 4; ++k)
      scattered.Tets[t][k] = quads[t][k];
  CellSweep sweep;
  EXPECT_FALSE(sweep.Setup(scattered, 1));
}

// The rasterised row adds, ray by ray, the bits that Sample adds: on rows and columns
// through every vertex (exact ties on edges and vertices), at random rows, on rows of pixel
// centres through the vertices and on a random one.
TEST(CellChords, CellSweepRowAddsWhatItsRaysAddBitForBit)
{
  using flowimaging::CellSweep;
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int rows = 0, hits = 0;
  ForEachRandomValuedCell(rng, { 1, 3, 8 }, [&](const SweepCase& cs, int nq, const CellTets& cell) {
   // (Three variants: the face form, the chords that quadratic cells and slivers keep,
   // and fixed-step sampling of the chords.)
   for (const int variant : { 0, 1, 2 })
   {
    const bool faceForm = variant == 0;
    CellSweep sweep;
    sweep.SetFaceForm(faceForm);
    sweep.SetFixedStep(variant == 2 ? 0.037 : 0.0);
    ASSERT_TRUE(sweep.Setup(cell, nq));
    EXPECT_TRUE(faceForm || !sweep.InFaceForm());
    std::vector<double> ts;
    for (int n = 0; n < 30; ++n)
      ts.push_back(1.6 * uni(rng) - 0.3);
    for (const Vec& a : cs.Points)
    {
      ts.push_back(a.x[1]);
      for (const Vec& b : cs.Points)
        ts.push_back(0.5 * (a.x[1] + b.x[1]));
    }
    // Rows of evenly spaced pixel centres (as ImagePlane::PixelS computes them): two that
    // hold 0, 0.5 and 1 exactly, one of a random width and resolution.
    std::vector<std::vector<double>> grids(3);
    for (int i = 0; i <= 24; ++i)
      grids[0].push_back(-0.25 + i / 16.0);
    for (int i = 0; i < 96; ++i)
      grids[1].push_back(-0.5 * 3.0 + (i + 0.5) * 3.0 / 96);
    const double width = 1.5 + uni(rng);
    const int columns = 20 + int(40 * uni(rng));
    for (int i = 0; i < columns; ++i)
      grids[2].push_back(0.5 - 0.5 * width + (i + 0.5) * width / columns);
    for (const double t : ts)
      for (const auto& grid : grids)
      {
        const int n = int(grid.size());
        std::vector<double> expected(std::size_t(n) * nq, 0.0), got(expected.size(), 0.0);
        double sLo, sHi;
        sweep.BeginRow(t, sLo, sHi);
        for (int i = 0; i < n; ++i)
          sweep.AddRay(grid[i], &expected[std::size_t(i) * nq]);
        sweep.AddRow(grid.data(), n, got.data());
        for (std::size_t k = 0; k < got.size(); ++k)
        {
          hits += expected[k] != 0.0;
          EXPECT_EQ(std::memcmp(&expected[k], &got[k], sizeof(double)), 0)
            << expected[k] << " " << got[k] << " kind " << int(cs.Kind) << " row " << t
            << " ray " << grid[k / nq] << " nq " << nq << " variant " << variant;
        }
        ++rows;
      }
   }
  });
  EXPECT_GT(rows, 15000);
  EXPECT_GT(hits, 60000);
}

// Fixed step through the sweep samples what its tets sample (TetChord::IntegrateFixedStep,
// the reference of the paper's method), to rounding: the same chords and lattice depths
// (their crossings computed differently, so a lattice depth within rounding of a face
// could fall on either side: none does on these rays), for several steps, and its sums
// do not depend on the face form setting (it keeps the chords).
TEST(CellChords, CellSweepFixedStepSamplesAsItsTets)
{
  using flowimaging::CellSweep;
  std::mt19937 rng(57);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int compared = 0, sampled = 0;
  double worst = 0.0;
  ForEachRandomValuedCell(rng, { 1, 3 }, [&](const SweepCase& cs, int nq, const CellTets& cell) {
    std::vector<const double*> p(cs.Points.size());
    for (std::size_t k = 0; k < cs.Points.size(); ++k)
      p[k] = cs.Points[k].x;
    for (const double step : { 0.013, 0.0977, 0.37 })
    {
      CellSweep sweep, chords;
      sweep.SetFixedStep(step);
      chords.SetFixedStep(step);
      chords.SetFaceForm(false);
      ASSERT_TRUE(sweep.Setup(cell, nq) && chords.Setup(cell, nq));
      EXPECT_FALSE(sweep.InFaceForm());
      for (int r = 0; r < 150; ++r)
      {
        const double s = 1.6 * uni(rng) - 0.3, t = 1.6 * uni(rng) - 0.3;
        double expected[flowimaging::kMaxQuantities] = {}, got[flowimaging::kMaxQuantities] = {};
        double other[flowimaging::kMaxQuantities] = {};
        for (int k = 0; k < cell.NumberOfTets; ++k)
        {
          const int* v = cell.Tets[k];
          const double* tp[4] = { cell.Points[v[0]], cell.Points[v[1]], cell.Points[v[2]],
            cell.Points[v[3]] };
          const double* tf[4] = { cell.Values[v[0]], cell.Values[v[1]], cell.Values[v[2]],
            cell.Values[v[3]] };
          TetChord tet;
          tet.Setup(tp, tf, nq);
          tet.IntegrateFixedStep(s, t, cell.Weights[k], step, expected);
        }
        sweep.BeginRow(t);
        sweep.AddRay(s, got);
        chords.BeginRow(t);
        chords.AddRay(s, other);
        for (int q = 0; q < nq; ++q)
        {
          worst = std::max(worst, std::fabs(got[q] - expected[q]));
          EXPECT_NEAR(got[q], expected[q], 1e-13) << "kind " << int(cs.Kind) << " step " << step
                                                  << " ray " << s << " " << t;
          EXPECT_EQ(got[q], other[q]);
          sampled += expected[q] != 0.0;
        }
        ++compared;
      }
    }
  }, false);
  EXPECT_GT(compared, 10000);
  EXPECT_GT(sampled, 3000);
  std::printf("[ measured ] fixed step, sweep against its tets: largest difference %.3g\n", worst);

  // Lattice depths on faces: two unit cubes stacked along z, step 0.1 (depths k 0.1 on
  // their shared face z = 1 and on z = 0), a linear field: the two cells' samples are those
  // of the column [0, 2), each depth once: step sum_{k=0}^{19} f(0.1 k).
  const std::vector<Vec> lower = UnitCubeHex();
  std::vector<Vec> upper = lower;
  for (Vec& v : upper)
    v.x[2] += 1.0;
  const double g[3] = { 0.2, -0.3, 0.7 };
  for (int r = 0; r < 40; ++r)
  {
    const double s = 0.05 + 0.0225 * r, t = 0.93 - 0.021 * r;
    double sum = 0.0;
    const std::vector<Vec>* cubes[2] = { &lower, &upper };
    for (const std::vector<Vec>* cube : cubes)
    {
      std::vector<double> store;
      std::vector<const double*> vals = LinearValues(*cube, 0.5, g, store);
      std::vector<const double*> p(cube->size());
      for (std::size_t k = 0; k < cube->size(); ++k)
        p[k] = (*cube)[k].x;
      CellTets cell;
      ASSERT_TRUE(DecomposeCell(CellKind::Hexahedron, p.data(), vals.data(), 1, cell));
      CellSweep sweep;
      sweep.SetFixedStep(0.1);
      ASSERT_TRUE(sweep.Setup(cell, 1));
      sweep.BeginRow(t);
      sweep.AddRay(s, &sum);
    }
    double expected = 0.0;
    for (int k = 0; k < 20; ++k)
      expected += 0.1 * (0.5 + g[0] * s + g[1] * t + g[2] * (0.1 * k));
    EXPECT_NEAR(sum, expected, 1e-13) << "ray " << s << " " << t;
  }
}

// The face form at the extremes: its terms are products of depths relative to the cell's
// middle Z0, so a cell far from the origin along the rays, at any scale, with a large
// constant in its field (whose entry and exit terms cancel), integrates as exactly as its
// chords; a flattened cell (tets with large barycentric slopes along z) keeps the chords.
// Against the closed form of a linear field through a parallelepiped: L f(midpoint).
TEST(CellChords, FaceFormIsExactAtExtremes)
{
  using flowimaging::CellSweep;
  const std::vector<Vec> cube = UnitCubeHex();
  const double g[3] = { 0.3, -0.7, 0.45 };
  double worst = 0.0;
  int checked = 0;
  for (const double scale : { 1e-9, 1.0, 1e9 })
    for (const double offset : { 0.0, 1e5, -3e7 })
      for (const double constant : { 0.0, 1e4 })
      {
        // A sheared, tilted parallelepiped (its faces planar: the tets' chords sum to the
        // cell's exactly) at depth offset * scale.
        std::vector<Vec> pts = cube;
        for (Vec& v : pts)
        {
          const double x = v.x[0], y = v.x[1], z = v.x[2];
          v.x[0] = scale * (x + 0.2 * z);
          v.x[1] = scale * (y - 0.1 * z + 0.15 * x);
          v.x[2] = scale * (z + 0.3 * x + 0.2 * y + offset);
        }
        // f = constant + g . (x / scale): its range does not depend on the scale.
        std::vector<double> store(pts.size());
        std::vector<const double*> vals(pts.size());
        std::vector<const double*> p(pts.size());
        for (std::size_t k = 0; k < pts.size(); ++k)
        {
          store[k] = constant + (g[0] * pts[k].x[0] + g[1] * pts[k].x[1] +
                                  g[2] * (pts[k].x[2] - scale * offset)) / scale;
          vals[k] = &store[k];
          p[k] = pts[k].x;
        }
        CellTets cell;
        ASSERT_TRUE(DecomposeCell(CellKind::Hexahedron, p.data(), vals.data(), 1, cell));
        CellSweep sweep, chords;
        chords.SetFaceForm(false);
        ASSERT_TRUE(sweep.Setup(cell, 1) && chords.Setup(cell, 1));
        EXPECT_TRUE(sweep.InFaceForm());
        EXPECT_FALSE(chords.InFaceForm());
        for (int r = 0; r < 50; ++r)
        {
          const double u = 0.3 + 0.011 * r, w = 0.55 - 0.007 * r;
          // The ray (s, t) = scale (u, w) through the parallelepiped x = A (a, b, c):
          // solve for the parameter range along z in closed form (the map is affine).
          const double s = scale * u, t = scale * w;
          // x = a + 0.2 c = u, y = b - 0.1 c + 0.15 a = w; a, b in [0, 1], c in [0, 1].
          double cLo = 0.0, cHi = 1.0;
          // a = u - 0.2 c in [0, 1]; b = w + 0.1 c - 0.15 (u - 0.2 c) = w - 0.15 u + 0.13 c.
          auto clip = [&](double value, double slope) { // value + slope c in [0, 1]
            const double c0 = (0.0 - value) / slope, c1 = (1.0 - value) / slope;
            cLo = std::max(cLo, std::min(c0, c1));
            cHi = std::min(cHi, std::max(c0, c1));
          };
          clip(u, -0.2);
          clip(w - 0.15 * u, 0.13);
          if (!(cHi > cLo + 1e-9))
            continue;
          auto depth = [&](double c) { // z / scale - offset at (u, w, c)
            const double a = u - 0.2 * c, b = w - 0.15 * u + 0.13 * c;
            return c + 0.3 * a + 0.2 * b;
          };
          const double z0 = depth(cLo), z1 = depth(cHi);
          const double fMid = constant + g[0] * u + g[1] * w + g[2] * 0.5 * (z0 + z1);
          const double exact = scale * (z1 - z0) * fMid;
          double got = 0.0, byChords = 0.0;
          sweep.BeginRow(t);
          sweep.AddRay(s, &got);
          chords.BeginRow(t);
          chords.AddRay(s, &byChords);
          // (The vertices' depths are rounded to eps |offset| scale: the cell differs from
          // the exact parallelepiped by that much, for both forms.)
          const double error = std::fabs(got - exact) / (std::fabs(exact) + scale);
          const double chordError = std::fabs(byChords - exact) / (std::fabs(exact) + scale);
          const double bound = 64.0 * flowimaging::kEps * (1.0 + std::fabs(offset));
          worst = std::max(worst, error / bound);
          EXPECT_LT(error, bound) << "scale " << scale << " offset " << offset << " constant "
                                  << constant << " ray " << u << " " << w << " chords' error "
                                  << chordError;
          EXPECT_LT(chordError, bound);
          ++checked;
        }
      }
  EXPECT_GT(checked, 500);
  std::printf("[ measured ] face form at extremes: largest relative error %.3g of "
              "64 eps (1 + |offset|)\n", worst);

  // A cell flattened to a sheet 1e-7 thick across the rays: its barycentric slopes along z
  // are 1e7, but over a depth of 1e-7 (H sum |d lambda / dz| of order one): face form. The
  // same sheet tilted against the rays has the same slopes over a depth of order one
  // (rounding of c_t, about eps 1e7, times z'^2): the chords.
  std::vector<Vec> flat = cube;
  for (Vec& v : flat)
    v.x[2] = 1e-7 * v.x[2];
  std::vector<Vec> sliver = cube;
  for (Vec& v : sliver)
    v.x[2] = 1e-7 * v.x[2] + 0.2 * v.x[0] + 0.1 * v.x[1];
  for (const auto* shape : { &flat, &sliver })
  {
    std::vector<double> store;
    std::vector<const double*> vals = LinearValues(*shape, 0.5, g, store);
    std::vector<const double*> p(shape->size());
    for (std::size_t k = 0; k < shape->size(); ++k)
      p[k] = (*shape)[k].x;
    CellTets cell;
    ASSERT_TRUE(DecomposeCell(CellKind::Hexahedron, p.data(), vals.data(), 1, cell));
    CellSweep sweep;
    ASSERT_TRUE(sweep.Setup(cell, 1));
    EXPECT_EQ(sweep.InFaceForm(), shape == &flat);
  }
}

// The per-ray path sets up a face only when a ray first crosses it, and finds the faces a
// ray crosses without their orientations (the signs of the face's edge cycle agree).
// With every face set up beforehand it uses the orientations: both must meet the same
// faces and tets and add the same bits, on rays through vertices and edges (exact ties)
// and on collapsed and edge-on cells. Each lazy sum comes from a sweep set up afresh for
// its ray, so that every ray is the first one.
TEST(CellChords, CellSweepFacesSetUpOnFirstCrossingAddTheSameBits)
{
  using flowimaging::CellSweep;
  std::mt19937 rng(47);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int rays = 0, hits = 0;
  ForEachRandomValuedCell(rng, { 1, 3 }, [&](const SweepCase& cs, int nq, const CellTets& cell) {
   for (const bool faceForm : { true, false }) // (both forms, as the rows' test)
   {
    CellSweep eager;
    eager.SetFaceForm(faceForm);
    ASSERT_TRUE(eager.Setup(cell, nq));
    eager.SetupAllFaces();
    // Rays through the vertices, through midpoints of vertex pairs, and at random.
    std::vector<double> ss, ts;
    for (const Vec& a : cs.Points)
      for (const Vec& b : cs.Points)
      {
        ss.push_back(0.5 * (a.x[0] + b.x[0]));
        ts.push_back(0.5 * (a.x[1] + b.x[1]));
      }
    for (int n = 0; n < 40; ++n)
    {
      ss.push_back(1.6 * uni(rng) - 0.3);
      ts.push_back(1.6 * uni(rng) - 0.3);
    }
    for (const double t : ts)
    {
      eager.BeginRow(t);
      for (const double s : ss)
      {
        CellSweep lazy;
        lazy.SetFaceForm(faceForm);
        ASSERT_TRUE(lazy.Setup(cell, nq));
        lazy.BeginRow(t);
        std::vector<double> expected(std::size_t(nq), 0.0), got(std::size_t(nq), 0.0);
        eager.AddRay(s, expected.data());
        lazy.AddRay(s, got.data());
        for (int q = 0; q < nq; ++q)
        {
          hits += expected[std::size_t(q)] != 0.0;
          EXPECT_EQ(std::memcmp(&expected[std::size_t(q)], &got[std::size_t(q)], sizeof(double)), 0)
            << expected[std::size_t(q)] << " " << got[std::size_t(q)] << " kind "
            << int(cs.Kind) << " ray " << s << " " << t;
        }
        ++rays;
      }
    }
   }
  });
  EXPECT_GT(rays, 100000);
  EXPECT_GT(hits, 40000);
}

// CellSweep derives a cell's edges and faces once per decomposition pattern and reuses
// them for every cell of the pattern. Its premise: cells of one pattern have the same tet
// vertex lists. Its result: a sweep that has met many cells adds, bit for bit, what a
// sweep of the same cell with no pattern (edges and faces found afresh) adds.
TEST(CellChords, CellSweepPatternsReuseTheirTopology)
{
  using flowimaging::CellSweep;
  std::mt19937 rng(71);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::map<int, std::vector<int>> tetsOf; // pattern -> its first cell's tet vertex lists
  CellSweep reused;
  int compared = 0, hits = 0;
  for (int round = 0; round < 20; ++round)
    for (const SweepCase& cs : SweepCases(rng))
    {
      RandomValuedCell valued;
      if (!valued.Decompose(cs, 2, rng))
        continue;
      const CellTets& cell = valued.Cell;
      ASSERT_GE(cell.Pattern, 0);
      ASSERT_LT(cell.Pattern, flowimaging::kCellPatterns);
      std::vector<int> tets(&cell.Tets[0][0], &cell.Tets[0][0] + 4 * cell.NumberOfTets);
      const auto seen = tetsOf.emplace(cell.Pattern, tets);
      EXPECT_EQ(seen.first->second, tets) << "pattern " << cell.Pattern;
      CellTets fresh = cell;
      fresh.Pattern = -1;
      CellSweep alone;
      ASSERT_TRUE(reused.Setup(cell, 2));
      ASSERT_TRUE(alone.Setup(fresh, 2));
      for (int r = 0; r < 40; ++r)
      {
        const double s = 1.6 * uni(rng) - 0.3, t = 1.6 * uni(rng) - 0.3;
        double a[2] = { 0, 0 }, b[2] = { 0, 0 }, sLo, sHi;
        reused.BeginRow(t, sLo, sHi);
        alone.BeginRow(t, sLo, sHi);
        reused.AddRay(s, a);
        alone.AddRay(s, b);
        hits += a[0] != 0.0;
        EXPECT_EQ(std::memcmp(a, b, sizeof(a)), 0) << "pattern " << cell.Pattern;
        ++compared;
      }
    }
  EXPECT_GT(tetsOf.size(), 10u);
  EXPECT_GT(hits, compared / 10);
}

// Diagonals chosen from world coordinates (ChooseDiagonals) make the decomposition, hence
// the interpolant and its volume integral, the same for every view: a warped lattice of
// hexahedra with a non-linear field, seen through six rotations, integrates to the same
// value to rounding; diagonals chosen from the view coordinates change it.
TEST(CellChords, WorldDiagonalsMakeTheInterpolantViewIndependent)
{
  constexpr int n = 7; // points per axis
  std::vector<Vec> world;
  std::vector<double> f;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const double x = double(i) / (n - 1), y = double(j) / (n - 1), z = double(k) / (n - 1);
        const double w = 0.06 * std::sin(3.1 * x + 1.3 * y) * std::cos(2.3 * z - 0.4 * x);
        world.push_back(Vec{ { x + w, y - 0.7 * w, z + 0.4 * w } });
        f.push_back(std::exp(-4.0 * ((x - 0.4) * (x - 0.4) + y * y)) + 0.3 * z * z);
      }
  auto index = [](int i, int j, int k) { return i + n * (j + n * k); };
  // Rotations about three axes by pairs of angles, plus a translation.
  std::vector<std::array<double, 9>> rotations;
  for (int a = 0; a < 6; ++a)
  {
    const double u = 0.37 + 0.91 * a, v = 1.1 - 0.53 * a, w = 0.2 * a * a;
    const double cu = std::cos(u), su = std::sin(u), cv = std::cos(v), sv = std::sin(v),
                 cw = std::cos(w), sw = std::sin(w);
    // Rz(u) Ry(v) Rx(w)
    rotations.push_back({ cu * cv, cu * sv * sw - su * cw, cu * sv * cw + su * sw, su * cv,
      su * sv * sw + cu * cw, su * sv * cw - cu * sw, -sv, cv * sw, cv * cw });
  }
  const double worldQuantum = std::ldexp(1.0, -24);
  auto integral = [&](const std::array<double, 9>& r, bool worldDiagonals) {
    std::vector<Vec> view(world.size());
    for (std::size_t p = 0; p < world.size(); ++p)
      for (int a = 0; a < 3; ++a)
        view[p].x[a] = r[3 * a] * world[p].x[0] + r[3 * a + 1] * world[p].x[1] +
          r[3 * a + 2] * world[p].x[2] + 0.25 * (a + 1);
    double sum = 0.0;
    for (int k = 0; k + 1 < n; ++k)
      for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i)
        {
          const int ids[8] = { index(i, j, k), index(i + 1, j, k), index(i + 1, j + 1, k),
            index(i, j + 1, k), index(i, j, k + 1), index(i + 1, j, k + 1),
            index(i + 1, j + 1, k + 1), index(i, j + 1, k + 1) };
          const double* wp[8];
          const double* vp[8];
          const double* vals[8];
          for (int m = 0; m < 8; ++m)
          {
            wp[m] = world[std::size_t(ids[m])].x;
            vp[m] = view[std::size_t(ids[m])].x;
            vals[m] = &f[std::size_t(ids[m])];
          }
          const int diagonals =
            worldDiagonals ? flowimaging::ChooseDiagonals(CellKind::Hexahedron, wp, worldQuantum) : -1;
          CellTets cell;
          EXPECT_TRUE(DecomposeCell(CellKind::Hexahedron, vp, vals, 1, cell, 0.0, diagonals));
          double total = 0.0;
          for (int t = 0; t < cell.NumberOfTets; ++t)
            total += cell.Dets[t];
          for (int t = 0; t < cell.NumberOfTets; ++t)
          {
            double mean = 0.0;
            for (int m = 0; m < 4; ++m)
              mean += 0.25 * cell.Values[cell.Tets[t][m]][0];
            sum += (total > 0.0 ? 1.0 : -1.0) * cell.Dets[t] / 6.0 * mean;
          }
        }
    return sum;
  };
  const double reference = integral(rotations[0], true);
  double worst = 0.0, viewWorst = 0.0;
  const double viewReference = integral(rotations[0], false);
  for (const auto& r : rotations)
  {
    worst = std::max(worst, std::fabs(integral(r, true) - reference) / std::fabs(reference));
    viewWorst =
      std::max(viewWorst, std::fabs(integral(r, false) - viewReference) / std::fabs(viewReference));
  }
  EXPECT_LE(worst, 1e-13);
  EXPECT_GT(viewWorst, 1e-7); // (the test can tell the two apart)
  std::printf("relative spread over 6 views: world diagonals %.2e, view diagonals %.2e\n", worst,
    viewWorst);
}

TEST(CellChords, RejectsUnknownKindAndTooManyQuantities)
{
  const std::vector<Vec> hex = UnitCubeHex();
  std::vector<const double*> p(8);
  for (int k = 0; k < 8; ++k)
    p[k] = hex[k].x;
  double v[flowimaging::kMaxQuantities + 1] = {};
  const std::vector<const double*> vals(8, v);
  CellTets cell;
  EXPECT_FALSE(DecomposeCell(static_cast<CellKind>(42), p.data(), vals.data(), 1, cell));
  EXPECT_FALSE(DecomposeCell(
    CellKind::Hexahedron, p.data(), vals.data(), flowimaging::kMaxQuantities + 1, cell));
  EXPECT_TRUE(DecomposeCell(
    CellKind::Hexahedron, p.data(), vals.data(), flowimaging::kMaxQuantities, cell));
}

// Fixed step: the lattice sum's closed form against a brute-force loop over lattice depths,
// with half-open pieces (a depth on a piece's end belongs to the next piece).
TEST(CellChords, LatticeSumEqualsBruteForce)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-3.0, 3.0);
  for (int n = 0; n < 2000; ++n)
  {
    const double step = n % 7 == 0 ? 0.25 : 0.01 + 0.3 * (uni(rng) + 3.0) / 6.0;
    double lo = uni(rng), hi = uni(rng);
    if (lo > hi)
      std::swap(lo, hi);
    // Pieces: the whole chord, and a sub-piece; every 7th case on lattice depths exactly.
    double a = lo + 0.3 * (hi - lo), b = lo + 0.8 * (hi - lo);
    if (n % 7 == 0)
    {
      lo = std::floor(lo / step) * step;
      a = std::ceil(a / step) * step;
    }
    const double fLo = uni(rng), fHi = uni(rng);
    for (const auto& piece : { std::make_pair(lo, hi), std::make_pair(a, b) })
    {
      double count = 0.0, sum = 0.0;
      for (double k = std::ceil(piece.first / step); k * step < piece.second; ++k)
      {
        const double z = k * step;
        if (z < piece.first)
          continue;
        count += 1.0;
        sum += hi > lo ? fLo + (fHi - fLo) * (z - lo) / (hi - lo) : fLo;
      }
      double offset = 0.0;
      const double m = flowimaging::LatticeSum(lo, hi, piece.first, piece.second, step, &offset);
      ASSERT_EQ(m, count) << "piece [" << piece.first << ", " << piece.second << ") step " << step;
      const double closed = m * fLo + (hi > lo ? (fHi - fLo) * offset / (hi - lo) : 0.0);
      EXPECT_NEAR(closed, sum, 1e-11 * (1.0 + std::fabs(sum)));
    }
  }
  double offset = 1.0;
  EXPECT_EQ(flowimaging::LatticeSum(0.0, 1.0, 0.0, 1.0, 0.0, &offset), 0.0); // no step
  EXPECT_EQ(offset, 0.0);
  EXPECT_EQ(flowimaging::LatticeSum(0.0, 1.0, 0.5, 0.5, 0.1, &offset), 0.0); // empty piece
}

// The quadratic term of a chord, (z - lo)(z - hi): its fixed-step lattice sum and its exact
// integral over pieces, against brute force and Simpson's rule (exact for a quadratic).
TEST(CellChords, QuadraticTermSumsEqualBruteForce)
{
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> uni(-3.0, 3.0);
  for (int n = 0; n < 2000; ++n)
  {
    const double step = 0.01 + 0.3 * (uni(rng) + 3.0) / 6.0;
    double lo = uni(rng), hi = uni(rng);
    if (lo > hi)
      std::swap(lo, hi);
    const double a = lo + 0.3 * (hi - lo), b = lo + 0.8 * (hi - lo);
    auto term = [&](double z) { return (z - lo) * (z - hi); };
    for (const auto& piece : { std::make_pair(lo, hi), std::make_pair(a, b) })
    {
      double sum = 0.0;
      for (double k = std::ceil(piece.first / step); k * step < piece.second; ++k)
        if (k * step >= piece.first)
          sum += term(k * step);
      EXPECT_NEAR(flowimaging::LatticeQuadraticSum(lo, hi, piece.first, piece.second, step), sum,
        1e-10 * (1.0 + std::fabs(sum)));
      const double x = piece.first, y = piece.second;
      const double simpson = (y - x) / 6.0 * (term(x) + 4.0 * term(0.5 * (x + y)) + term(y));
      EXPECT_NEAR(flowimaging::QuadraticPieceIntegral(lo, hi, x, y), simpson,
        1e-12 * (1.0 + std::fabs(simpson)));
    }
  }
  EXPECT_EQ(flowimaging::LatticeQuadraticSum(0.0, 1.0, 0.0, 1.0, 0.0), 0.0); // no step
  EXPECT_NEAR(flowimaging::QuadraticPieceIntegral(1.0, 3.0, 1.0, 3.0), -8.0 / 6.0, 1e-15);
}

// The quadratic interpolant's edge midpoints: the Hermite midpoint of the ends' values and
// gradients, exact for a quadratic along the edge, the same bits from either end.
TEST(CellChords, EdgeMidpointCorrectionIsHermite)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int n = 0; n < 500; ++n)
  {
    double xa[3], xb[3], b[3], c[3][3];
    for (int i = 0; i < 3; ++i)
    {
      xa[i] = uni(rng);
      xb[i] = uni(rng);
      b[i] = uni(rng);
      for (int j = 0; j <= i; ++j)
        c[i][j] = c[j][i] = uni(rng);
    }
    auto field = [&](const double* x, double* g) {
      double f = 0.3;
      for (int i = 0; i < 3; ++i)
      {
        double cx = 0.0;
        for (int j = 0; j < 3; ++j)
          cx += c[i][j] * x[j];
        f += b[i] * x[i] + x[i] * cx;
        g[i] = b[i] + 2.0 * cx;
      }
      return f;
    };
    double ga[3], gb[3], gm[3], xm[3];
    for (int i = 0; i < 3; ++i)
      xm[i] = 0.5 * (xa[i] + xb[i]);
    const double fa = field(xa, ga), fb = field(xb, gb), fm = field(xm, gm);
    const double d = flowimaging::EdgeMidpointCorrection(ga, gb, xa, xb);
    EXPECT_NEAR(d, fm - 0.5 * (fa + fb), 1e-14);
    EXPECT_EQ(d, flowimaging::EdgeMidpointCorrection(gb, ga, xb, xa));
  }
}

// The limiter: a cell whose vertices are all shock-flagged integrates its linear
// interpolant, bit for bit (as the linear cell's chords: quadratic cells never take the
// face form), whatever its gradients; one flagged vertex changes the sums.
TEST(CellChords, ShockFlaggedCellsAreLinear)
{
  using flowimaging::CellSweep;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int compared = 0, changed = 0;
  for (const SweepCase& cs : SweepCases(rng))
  {
    const int nq = 2, per = flowimaging::QuadraticValuesPerPoint(nq);
    std::vector<double> store(cs.Points.size() * std::size_t(per));
    for (double& v : store)
      v = uni(rng) - 0.3;
    std::vector<double> linearStore;
    std::vector<const double*> p, quad, lin, one;
    std::vector<double> oneStore(store);
    for (std::size_t k = 0; k < cs.Points.size(); ++k)
    {
      store[k * per + 4 * nq] = 1.0;
      oneStore[k * per + 4 * nq] = k == 0 ? 1.0 : 0.0;
      linearStore.insert(linearStore.end(), store.begin() + k * per, store.begin() + k * per + nq);
    }
    for (std::size_t k = 0; k < cs.Points.size(); ++k)
    {
      p.push_back(cs.Points[k].x);
      quad.push_back(&store[k * per]);
      one.push_back(&oneStore[k * per]);
      lin.push_back(&linearStore[k * nq]);
    }
    CellTets qc, lc, oc;
    if (!DecomposeCell(cs.Kind, p.data(), quad.data(), nq, qc, 0.0, -1, true))
      continue;
    ASSERT_TRUE(DecomposeCell(cs.Kind, p.data(), lin.data(), nq, lc));
    ASSERT_TRUE(DecomposeCell(cs.Kind, p.data(), one.data(), nq, oc, 0.0, -1, true));
    CellSweep qs, ls, os;
    ls.SetFaceForm(false);
    ASSERT_TRUE(qs.Setup(qc, nq) && ls.Setup(lc, nq) && os.Setup(oc, nq));
    EXPECT_FALSE(qs.InFaceForm() || ls.InFaceForm() || os.InFaceForm());
    for (int r = 0; r < 200; ++r)
    {
      const double s = 1.6 * uni(rng) - 0.3, t = 1.6 * uni(rng) - 0.3;
      double a[2] = { 0, 0 }, b[2] = { 0, 0 }, c[2] = { 0, 0 };
      qs.BeginRow(t);
      ls.BeginRow(t);
      os.BeginRow(t);
      qs.AddRay(s, a);
      ls.AddRay(s, b);
      os.AddRay(s, c);
      EXPECT_EQ(std::memcmp(a, b, sizeof(a)), 0) << "kind " << int(cs.Kind);
      ++compared;
      changed += c[0] != b[0] || c[1] != b[1];
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(changed, 100);
}

// Fixed step through a unit cube hex with a linear field: step * (sum of f at the lattice
// depths in the chord); as the step shrinks the sum tends to the exact integral, and
// lattice depths on internal faces of the hex's tetrahedra are sampled once.
TEST(CellChords, FixedStepSamplesEveryLatticeDepthOnce)
{
  const std::vector<Vec> hex = UnitCubeHex();
  const double a = 0.7, g[3] = { 0.9, 1.7, -2.3 };
  std::vector<double> storage;
  const auto vals = LinearValues(hex, a, g, storage, 1);
  std::vector<const double*> p(hex.size());
  for (std::size_t k = 0; k < hex.size(); ++k)
    p[k] = hex[k].x;
  CellTets cell;
  ASSERT_TRUE(DecomposeCell(CellKind::Hexahedron, p.data(), vals.data(), 1, cell));
  // Rays through the centre (where all 12 tets meet) and elsewhere.
  for (const auto& ray : { std::make_pair(0.5, 0.5), std::make_pair(0.31, 0.77) })
    for (const double step : { 0.125, 0.1, 1.0 / 64 })
    {
      double sampled = 0.0;
      for (int t = 0; t < cell.NumberOfTets; ++t)
      {
        TetChord tet;
        const double* tp[4];
        const double* tf[4];
        for (int v = 0; v < 4; ++v)
        {
          tp[v] = cell.Points[cell.Tets[t][v]];
          tf[v] = cell.Values[cell.Tets[t][v]];
        }
        tet.Setup(tp, tf, 1);
        tet.IntegrateFixedStep(ray.first, ray.second, cell.Weights[t], step, &sampled);
      }
      // The chord is z in [0, 1]: lattice depths k step in [0, 1).
      double expected = 0.0;
      for (int k = 0; k * step < 1.0 - 1e-12; ++k)
        expected += step * (a + g[0] * ray.first + g[1] * ray.second + g[2] * k * step);
      EXPECT_NEAR(sampled, expected, 1e-12) << "step " << step;
    }
}
