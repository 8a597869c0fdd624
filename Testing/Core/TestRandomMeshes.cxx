// Random conforming meshes and thin layers: chord sums equal the path length through the
// meshed box, rays along the edges of a thin layer count it once, and a nearly edge-on
// internal face keeps the integral.
#include "ExtremeCaseSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace flowimaging_test;

namespace
{
// A random conforming lattice over the box: monotone random spacings along each axis,
// every interior point jittered by up to `jitter` of the local spacing (boundary points
// only along their boundary faces, so the union stays the box), and optionally one
// k-layer and one i-layer nearly collapsed (thickness 1e-12 of the box, x a random factor
// in [1, 2] per point).
std::vector<double> RandomLattice(const int n[3], const Box& box, double jitter, bool slivers,
  std::mt19937& rng)
{
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_real_distribution<double> thin(1.0, 2.0);
  std::vector<std::vector<double>> axis(3);
  for (int c = 0; c < 3; ++c)
  {
    std::vector<double> w(n[c] - 1);
    double sum = 0.0;
    for (double& x : w)
      sum += (x = 1.0 + 0.8 * uni(rng));
    axis[c].push_back(box.Lo[c]);
    double acc = 0.0;
    for (int m = 0; m + 1 < n[c]; ++m)
    {
      acc += w[m];
      axis[c].push_back(m + 2 == n[c] ? box.Hi[c] : box.Lo[c] + (box.Hi[c] - box.Lo[c]) * acc / sum);
    }
  }
  const int flatK = slivers ? 1 + int(rng() % unsigned(n[2] - 2)) : -1;
  const int flatI = slivers ? 1 + int(rng() % unsigned(n[0] - 2)) : -1;
  std::vector<double> x(3 * std::size_t(n[0]) * n[1] * n[2]);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        const int idx[3] = { i, j, k };
        const std::size_t p = Index(n, i, j, k);
        for (int c = 0; c < 3; ++c)
        {
          const int m = idx[c];
          double v = axis[c][m];
          if (m > 0 && m + 1 < n[c])
            v += jitter * std::min(axis[c][m] - axis[c][m - 1], axis[c][m + 1] - axis[c][m]) *
              uni(rng);
          x[3 * p + c] = v;
        }
      }
  if (flatK > 0)
  {
    const double thickness = 1e-12 * (box.Hi[2] - box.Lo[2]);
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        const std::size_t p = Index(n, i, j, flatK), below = Index(n, i, j, flatK - 1);
        x[3 * p] = x[3 * below];
        x[3 * p + 1] = x[3 * below + 1];
        x[3 * p + 2] = x[3 * below + 2] + thickness * thin(rng);
      }
  }
  if (flatI > 0)
  {
    const double thickness = 1e-12 * (box.Hi[0] - box.Lo[0]);
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
      {
        const std::size_t p = Index(n, flatI, j, k), left = Index(n, flatI - 1, j, k);
        x[3 * p] = x[3 * left] + thickness * thin(rng);
        x[3 * p + 1] = x[3 * left + 1];
        x[3 * p + 2] = x[3 * left + 2];
      }
  }
  return x;
}

// Tolerance of a chord sum through a mesh whose union is an axis-aligned box, relative to
// the box size: interior crossing depths cancel pairwise (each is shared by the two tets
// of its face), the two on the box's boundary faces are rounded at ~eps / |d_c| (the
// boundary face normal to axis c seen along d): 64 eps (1 + 1 / min |d_c|), at least 1e-12.
double BoxRayTolerance(const ImagePlane& plane)
{
  const double* d = plane.Direction();
  const double dmin = std::min(std::fabs(d[0]), std::min(std::fabs(d[1]), std::fabs(d[2])));
  return std::max(1e-12, 64 * kEps * (1.0 + 1.0 / std::max(dmin, 1e-9)));
}

// The images of the box (path length and linear-field integral per ray) by the closed form
// (expected) and by the core over the n-point lattice `world` as a structured block and as
// its tets (got[0], got[1]; with these numbers of regions).
struct BoxImages
{
  std::vector<double> Expected;
  std::vector<std::vector<double>> Got;
};
BoxImages ImageBox(const ImagePlane& plane, const Box& box, const double origin[3],
  const int n[3], const std::vector<double>& world, const std::vector<double>& values,
  const Explicit& tets, int structuredRegions, int tetRegions)
{
  BoxImages out;
  const auto view = ToView(plane, world);
  BoxImage(plane, box, origin, out.Expected);
  out.Got = { Integrate(plane, { Structured(n, view, values, 2) }, 2, structuredRegions),
    Integrate(plane, { tets.Make(view, values, 2) }, 2, tetRegions) };
  return out;
}

bool Folded(const std::vector<double>& world, const Explicit& tets)
{
  for (std::size_t c = 0; c < tets.Kinds.size(); ++c)
  {
    const std::int64_t* v = &tets.Connectivity[4 * c];
    if (!(SixVolume(&world[3 * v[0]], &world[3 * v[1]], &world[3 * v[2]], &world[3 * v[3]]) > 0))
      return true;
  }
  return false;
}
} // namespace

TEST(RandomMeshes, RandomConformingMeshesChordSumsEqualPathLength)
{
  // 120 random conforming meshes of random boxes, as structured hexahedra (non-planar
  // faces) and as Kuhn tets of the same lattice; every other one with a nearly collapsed
  // k-layer and i-layer (1e-12 of the box). Per mesh three random views with 16 x 16
  // generic rays and one ray exactly through a random interior vertex. Per ray: chord sum
  // = path length through the box (slab method), the linear field's integral exact, never
  // NaN, to BoxRayTolerance (1e-12 of the box size unless a box face is seen edge-on).
  std::mt19937 rng(6200);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_int_distribution<int> dim(3, 7);
  const double origin[3] = { 0, 0, 0 };
  // [slivers][vertex ray][kind]
  Violations errors[2][2][2];
  long rays = 0;
  for (int m = 0; m < 120; ++m)
  {
    const int n[3] = { dim(rng), dim(rng), dim(rng) };
    Box box;
    for (int c = 0; c < 3; ++c)
    {
      box.Lo[c] = 0.5 * uni(rng) - 1.0;
      box.Hi[c] = box.Lo[c] + 0.5 + 0.75 * (1.0 + uni(rng));
    }
    double size = 0.0;
    for (int c = 0; c < 3; ++c)
      size = std::max(size, box.Hi[c] - box.Lo[c]);
    double fscale = 0.0; // largest |f| over the box (at a corner)
    for (int corner = 0; corner < 8; ++corner)
    {
      const double x[3] = { corner & 1 ? box.Hi[0] : box.Lo[0], corner & 2 ? box.Hi[1] : box.Lo[1],
        corner & 4 ? box.Hi[2] : box.Lo[2] };
      fscale = std::max(fscale, std::fabs(Linear(x, origin)));
    }
    const int slivers = m % 2;
    const Explicit tets = KuhnTets(n);
    std::vector<double> world;
    // The jitter must not fold the lattice (every Kuhn tet positive): halve it until so.
    for (double jitter = 0.2; world.empty() || Folded(world, tets); jitter *= 0.5)
      world = RandomLattice(n, box, jitter, slivers != 0, rng);
    const auto values = OneAndLinear(world, origin);
    for (int trial = 0; trial < 4; ++trial)
    {
      const int vertexRay = trial == 3;
      double d[3], up[3], c[3];
      RandomView(rng, d, up);
      ImagePlane plane;
      if (!vertexRay)
      {
        for (int k = 0; k < 3; ++k)
          c[k] = 0.5 * (box.Lo[k] + box.Hi[k]) + 0.1 * size * uni(rng);
        ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
        const double b[6] = { box.Lo[0], box.Hi[0], box.Lo[1], box.Hi[1], box.Lo[2], box.Hi[2] };
        double w, h;
        plane.FitBounds(b, &w, &h);
        ASSERT_TRUE(plane.SetImage(w, h, 16, 16, nullptr));
      }
      else
      {
        const int i = 1 + int(rng() % unsigned(n[0] - 2)), j = 1 + int(rng() % unsigned(n[1] - 2)),
                  k = 1 + int(rng() % unsigned(n[2] - 2));
        const std::size_t p = Index(n, i, j, k);
        for (int q = 0; q < 3; ++q)
          c[q] = world[3 * p + q];
        ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
        ASSERT_TRUE(plane.SetImage(1e-3 * size, 1e-3 * size, 1, 1, nullptr));
      }
      const BoxImages both = ImageBox(plane, box, origin, n, world, values, tets, 3, 2);
      const std::vector<double>& expected = both.Expected;
      const std::vector<std::vector<double>>& images = both.Got;
      for (int kind = 0; kind < 2; ++kind)
        for (std::size_t p = 0; p < expected.size(); p += 2)
        {
          const double* got = &images[kind][p];
          const std::string what = "mesh " + std::to_string(m) + " view " +
            std::to_string(trial) + " ray " + std::to_string(p / 2);
          Violations& v = errors[slivers][vertexRay][kind];
          v.Add(std::isfinite(got[0] + got[1]) ? 0.0 : 1e300, 1.0, what + " not finite");
          const double tol = BoxRayTolerance(plane);
          v.Add((got[0] - expected[p]) / size, tol, what + " chord sum");
          v.Add((got[1] - expected[p + 1]) / (size * fscale), tol, what + " integral");
          ++rays;
        }
    }
  }
  const char* kinds[2] = { "hexahedra", "tets" };
  for (int sl = 0; sl < 2; ++sl)
    for (int vr = 0; vr < 2; ++vr)
      for (int kind = 0; kind < 2; ++kind)
      {
        const Violations& v = errors[sl][vr][kind];
        EXPECT_EQ(v.Count, 0) << kinds[kind] << (sl ? ", with 1e-12 layers" : "")
                              << (vr ? ", rays through vertices" : ", generic rays") << ": worst "
                              << v.Worst << " x tolerance, " << v.Example;
      }
  std::cout << "[ measured ] " << rays << " ray cases over 120 random meshes" << std::endl;
}

TEST(RandomMeshes, RaysAlongEdgesOfAThinLayerCountItOnce)
{
  // Mesh-level reproduction of the needle-face defect: a column of 1 x 1 x 3 hexahedra
  // (and its Kuhn tets) over the unit cube whose middle layer has thickness w; single
  // oblique rays exactly through the midpoints of the layer's boundary edges and through
  // its vertices. The chord sum must be the path length through the cube. w = 0 (exactly
  // collapsed: its cells are dropped) and w = 1e-6, 1e-9, 1e-12 (nearly collapsed), to
  // BoxRayTolerance (1e-12 unless a face of the cube is seen nearly edge-on).
  const Box box = { { 0, 0, 0 }, { 1, 1, 1 } };
  const double origin[3] = { 0, 0, 0 };
  const int n[3] = { 2, 2, 4 };
  const Explicit tets = KuhnTets(n);
  for (const double w : { 0.0, 1e-6, 1e-9, 1e-12 })
  {
    const double zs[4] = { 0.0, 0.5, 0.5 + w, 1.0 };
    std::vector<double> world;
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i)
          world.insert(world.end(), { double(i), double(j), zs[k] });
    const auto values = OneAndLinear(world, origin);
    // Ray targets: the 8 vertices of the layer and the midpoints of its 8 horizontal edges.
    std::vector<std::array<double, 3>> targets;
    for (int k = 1; k <= 2; ++k)
      for (int a = 0; a < 4; ++a)
      {
        const double corner[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
        const double* p = corner[a];
        const double* q = corner[(a + 1) % 4];
        targets.push_back({ p[0], p[1], zs[k] });
        targets.push_back({ 0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), zs[k] });
      }
    std::mt19937 rng(6300);
    Violations errors[2];
    double worst[2] = { 0.0, 0.0 };
    for (int trial = 0; trial < 40; ++trial)
      for (const auto& target : targets)
      {
        double d[3], up[3];
        RandomView(rng, d, up);
        ImagePlane plane;
        ASSERT_TRUE(plane.SetView(d, up, target.data(), nullptr));
        ASSERT_TRUE(plane.SetImage(1e-3, 1e-3, 1, 1, nullptr));
        const BoxImages both = ImageBox(plane, box, origin, n, world, values, tets, 1, 1);
        const std::vector<double>& expected = both.Expected;
        const std::vector<std::vector<double>>& images = both.Got;
        for (int kind = 0; kind < 2; ++kind)
        {
          const double e = images[kind][0] - expected[0];
          worst[kind] = std::max(worst[kind], std::fabs(e));
          errors[kind].Add(e, BoxRayTolerance(plane),
            "ray through (" + Fmt(target[0]) + ", " + Fmt(target[1]) + ", " + Fmt(target[2]) +
              ") along d = (" + Fmt(d[0]) + ", " + Fmt(d[1]) + ", " + Fmt(d[2]) + "), up = (" +
              Fmt(up[0]) + ", " + Fmt(up[1]) + ", " + Fmt(up[2]) + "): chord sum " +
              Fmt(images[kind][0]) + ", path length " + Fmt(expected[0]) + ", difference");
        }
      }
    EXPECT_EQ(errors[0].Count, 0) << "w = " << w << ", hexahedra: worst error " << worst[0]
                                  << ", " << errors[0].Example;
    EXPECT_EQ(errors[1].Count, 0) << "w = " << w << ", tets: worst error " << worst[1] << ", "
                                  << errors[1].Example;
    std::cout << "[ measured ] thin layer w = " << w << ": max |chord sum - path length| "
              << worst[0] << " (hexahedra), " << worst[1] << " (tets)" << std::endl;
  }
}

TEST(RandomMeshes, NearlyEdgeOnInternalFaceKeepsTheIntegral)
{
  // Minimal reproduction of the image differences of the translated and scaled phantoms
  // (test_extremes.py, section 1). One hexahedron [0, 1/16] x [1/8, 3/16] x [-1, -15/16]
  // (binary-exact coordinates), default view, a 1.6 x 1.6 image of 64 x 64 pixels: the ray
  // of pixel (33, 38), (s, t) = (0.0375, 0.1625) up to 2e-17, lies in the vertical plane
  // x - y = -1/8 through the cell's bottom and top diagonals and its centroid, i.e. in the
  // internal faces of the 12-tet split, which are seen exactly edge-on. Moving the image
  // centre by (1e-13, 1e-13, 0) keeps the ray in that plane to rounding but makes those
  // faces nearly (not exactly) edge-on. The ray moves by 1e-13 relative to the cell, so
  // the integral of the (continuous) interpolant may change by ~1e-13 x |grad f| x chord:
  // tolerance 1e-9 relative. The chord must stay the cell's depth 1/16.
  const int n[3] = { 2, 2, 2 };
  const double f[8] = { 0.1, 0.9, 0.4, 0.7, 0.2, 0.5, 0.8, 0.3 };
  std::vector<double> world, values;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
      {
        world.insert(world.end(), { 0.0625 * i, 0.125 + 0.0625 * j, -1 + 0.0625 * k });
        values.push_back(1.0);
        values.push_back(f[i + 2 * (j + 2 * k)]);
      }
  double result[2][2];
  for (int v = 0; v < 2; ++v)
  {
    const double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 };
    const double c[3] = { v ? 1e-13 : 0.0, v ? 1e-13 : 0.0, 0.0 };
    ImagePlane plane;
    ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
    ASSERT_TRUE(plane.SetImage(1.6, 1.6, 64, 64, nullptr));
    const auto view = ToView(plane, world);
    const auto image = Integrate(plane, { Structured(n, view, values, 2) }, 2, 1);
    const std::size_t p = 2 * (38 * 64 + 33);
    result[v][0] = image[p];
    result[v][1] = image[p + 1];
  }
  EXPECT_NEAR(result[0][0], 0.0625, 1e-15);
  EXPECT_NEAR(result[1][0], 0.0625, 1e-15);
  const double e = std::fabs(result[1][1] - result[0][1]) / std::fabs(result[0][1]);
  EXPECT_LE(e, 1e-9) << "integral " << Fmt(result[0][1]) << " with the image centre at the "
                     << "origin, " << Fmt(result[1][1]) << " with it at (1e-13, 1e-13, 0)";
  std::cout << "[ measured ] nearly edge-on internal face: relative change " << e << std::endl;
}
