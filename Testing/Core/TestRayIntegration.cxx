// RayIntegrator: watertightness and exactness of whole-mesh line integrals, against an
// independent slab-method ray/box intersection (Documentation/physics.md sections 1 and 5).
#include "RayIntegration.h"
#include "CoreTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

using flowimaging::CellKind;
using flowimaging::ImagePlane;
using flowimaging::IntegrationCounts;
using flowimaging::Mesh;
using flowimaging::RayIntegrator;

namespace
{
using flowimaging_test::Box;
using flowimaging_test::Integrate;
using flowimaging_test::kPi;
using flowimaging_test::Slab;
using flowimaging_test::Structured;
using flowimaging_test::ToView;
using flowimaging_test::WarpedLattice;




// Quantities per point: 1 and the linear field f(x) = kA + kG.x.
constexpr double kA = 0.75;
constexpr double kG[3] = { 0.5, -1.25, 2.0 };
double Linear(const double* x)
{
  return kA + kG[0] * x[0] + kG[1] * x[1] + kG[2] * x[2];
}
std::vector<double> OneAndLinear(const std::vector<double>& world)
{
  std::vector<double> v(2 * (world.size() / 3));
  for (std::size_t p = 0; p < world.size() / 3; ++p)
  {
    v[2 * p] = 1.0;
    v[2 * p + 1] = Linear(&world[3 * p]);
  }
  return v;
}


struct Unstructured : flowimaging_test::ExplicitCells
{
  std::vector<double> World;
};

enum class Split
{
  Kuhn,       // 6 tets per cube
  HexVoxel,   // alternating explicit hexahedra and voxels
  Wedges,     // 2 wedges per cube
  Pyramids,   // 6 pyramids per cube around an extra centre point
  HexPyramid, // alternating hexahedra and 6-pyramid cubes
};

// Explicit cells over the lattice points.
Unstructured Explicit(const int n[3], const std::vector<double>& lattice, Split split)
{
  Unstructured u;
  u.World = lattice;
  for (int k = 0; k + 1 < n[2]; ++k)
    for (int j = 0; j + 1 < n[1]; ++j)
      for (int i = 0; i + 1 < n[0]; ++i)
      {
        std::int64_t b[8]; // corner by bits (x, y, z)
        for (int c = 0; c < 8; ++c)
          b[c] = (i + (c & 1)) + std::int64_t(n[0]) * ((j + ((c >> 1) & 1)) + std::int64_t(n[1]) * (k + (c >> 2)));
        const bool odd = (i + j + k) % 2 == 1;
        Split kind = split;
        if (split == Split::HexPyramid)
          kind = odd ? Split::Pyramids : Split::HexVoxel;
        if (kind == Split::Kuhn)
        {
          const int axes[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
            { 2, 1, 0 } };
          for (const auto& a : axes)
          {
            const int b0 = 1 << a[0], b1 = b0 | (1 << a[1]);
            u.Add(CellKind::Tetra, { b[0], b[b0], b[b1], b[7] });
          }
        }
        else if (kind == Split::HexVoxel)
        {
          if (odd && split == Split::HexVoxel)
            u.Add(CellKind::Voxel, { b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7] });
          else
            u.Add(CellKind::Hexahedron, { b[0], b[1], b[3], b[2], b[4], b[5], b[7], b[6] });
        }
        else if (kind == Split::Wedges)
        {
          u.Add(CellKind::Wedge, { b[0], b[1], b[3], b[4], b[5], b[7] });
          u.Add(CellKind::Wedge, { b[0], b[3], b[2], b[4], b[7], b[6] });
        }
        else
        {
          const std::int64_t centre = std::int64_t(u.World.size() / 3);
          for (int c = 0; c < 3; ++c)
          {
            double sum = 0;
            for (int m = 0; m < 8; ++m)
              sum += lattice[3 * b[m] + c];
            u.World.push_back(sum / 8);
          }
          // The six faces (cyclic order), each the base of a pyramid with apex `centre`.
          const int faces[6][4] = { { 0, 2, 6, 4 }, { 1, 5, 7, 3 }, { 0, 4, 5, 1 }, { 2, 3, 7, 6 },
            { 0, 1, 3, 2 }, { 4, 6, 7, 5 } };
          for (const auto& f : faces)
            u.Add(CellKind::Pyramid, { b[f[0]], b[f[1]], b[f[2]], b[f[3]], centre });
        }
      }
  return u;
}


// Check every pixel: quantity 0 against the path length through the box and quantity 1
// against the exact integral of the linear field (length x value at the midpoint).
void ExpectBoxImage(const ImagePlane& plane, const Box& box, const std::vector<double>& image,
  double tol, const std::string& what, int* inside = nullptr)
{
  int hits = 0;
  for (int j = 0; j < plane.GetNy(); ++j)
    for (int i = 0; i < plane.GetNx(); ++i)
    {
      const double s = plane.PixelS(i), t = plane.PixelT(j);
      double o[3];
      for (int c = 0; c < 3; ++c)
        o[c] = plane.Center()[c] + s * plane.Right()[c] + t * plane.Up()[c];
      double z0 = 0, z1 = 0;
      double L = 0, F = 0;
      if (Slab(box, o, plane.Direction(), z0, z1))
      {
        L = z1 - z0;
        double mid[3];
        for (int c = 0; c < 3; ++c)
          mid[c] = o[c] + 0.5 * (z0 + z1) * plane.Direction()[c];
        F = L * Linear(mid);
        ++hits;
      }
      const double* px = &image[2 * (std::size_t(j) * plane.GetNx() + i)];
      ASSERT_TRUE(std::isfinite(px[0]) && std::isfinite(px[1])) << what;
      EXPECT_NEAR(px[0], L, tol) << what << " pixel " << i << "," << j;
      EXPECT_NEAR(px[1], F, 10 * tol) << what << " pixel " << i << "," << j;
    }
  if (inside)
    *inside = hits;
}

const Box kBox = { { -1.0, -0.8, -0.5 }, { 1.2, 0.9, 0.7 } };
const int kDims[3] = { 12, 10, 9 };

// An image of nx x ny generic pixel centres covering the projection of the box, with a
// random image centre.
void GenericImage(ImagePlane& plane, const Box& box, std::mt19937& rng, int nx, int ny)
{
  const double b[6] = { box.Lo[0], box.Hi[0], box.Lo[1], box.Hi[1], box.Lo[2], box.Hi[2] };
  double w, h;
  plane.FitBounds(b, &w, &h);
  std::uniform_real_distribution<double> uni(0.97, 1.13);
  ASSERT_TRUE(plane.SetImage(w * uni(rng), h * uni(rng), nx, ny, nullptr));
}

void RandomView(ImagePlane& plane, std::mt19937& rng)
{
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  double d[3], up[3], c[3];
  for (int k = 0; k < 3; ++k)
  {
    d[k] = uni(rng);
    up[k] = uni(rng);
    c[k] = 0.1 * uni(rng);
  }
  ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
}
} // namespace

TEST(RayIntegration, WarpedStructuredGridDefaultViewIsWatertight)
{
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  const std::vector<double> values = OneAndLinear(world);
  std::mt19937 rng(17);
  for (int trial = 0; trial < 3; ++trial)
  {
    ImagePlane plane;
    std::uniform_real_distribution<double> uni(-0.05, 0.05);
    const double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 };
    const double c[3] = { 0.1 + uni(rng), 0.05 + uni(rng), uni(rng) };
    ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
    GenericImage(plane, kBox, rng, 41, 37);
    const std::vector<double> view = ToView(plane, world);
    const std::vector<Mesh> meshes = { Structured(kDims, view, values, 2) };
    IntegrationCounts counts;
    const auto image = Integrate(plane, meshes, 2, 1, &counts);
    EXPECT_EQ(counts.CellsUsed, 11 * 9 * 8);
    EXPECT_EQ(counts.CellsCollapsed, 0);
    int inside = 0;
    ExpectBoxImage(plane, kBox, image, 1e-12, "default view", &inside);
    EXPECT_GT(inside, 41 * 37 / 2);
  }
}

TEST(RayIntegration, WarpedStructuredGridObliqueViewsAreWatertight)
{
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  const std::vector<double> values = OneAndLinear(world);
  std::mt19937 rng(4242);
  for (int trial = 0; trial < 8; ++trial)
  {
    ImagePlane plane;
    RandomView(plane, rng);
    GenericImage(plane, kBox, rng, 37, 33);
    const std::vector<double> view = ToView(plane, world);
    const std::vector<Mesh> meshes = { Structured(kDims, view, values, 2) };
    const auto image = Integrate(plane, meshes, 2, 4);
    int inside = 0;
    ExpectBoxImage(plane, kBox, image, 1e-12, "oblique view " + std::to_string(trial), &inside);
    EXPECT_GT(inside, 37 * 33 / 4);
  }
}

TEST(RayIntegration, SinglePixelRandomRays)
{
  // One ray per image: place it anywhere by moving the image centre.
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  const std::vector<double> values = OneAndLinear(world);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int n = 0; n < 60; ++n)
  {
    ImagePlane plane;
    RandomView(plane, rng);
    const double c[3] = { kBox.Lo[0] + (kBox.Hi[0] - kBox.Lo[0]) * uni(rng),
      kBox.Lo[1] + (kBox.Hi[1] - kBox.Lo[1]) * uni(rng),
      kBox.Lo[2] + (kBox.Hi[2] - kBox.Lo[2]) * uni(rng) };
    double d[3], up[3];
    for (int k = 0; k < 3; ++k)
    {
      d[k] = plane.Direction()[k];
      up[k] = plane.Up()[k];
    }
    ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
    ASSERT_TRUE(plane.SetImage(0.01, 0.01, 1, 1, nullptr));
    const std::vector<double> view = ToView(plane, world);
    const std::vector<Mesh> meshes = { Structured(kDims, view, values, 2) };
    const auto image = Integrate(plane, meshes, 2);
    int inside = 0;
    ExpectBoxImage(plane, kBox, image, 1e-12, "single ray " + std::to_string(n), &inside);
    EXPECT_EQ(inside, 1); // the centre lies inside the box
  }
}

TEST(RayIntegration, RaysThroughAndNextToProjectedVertices)
{
  // Oblique rays exactly through interior mesh vertices (image centre on the vertex, so
  // its view coordinates are exactly (0, 0, 0)) and within 1e-15 of them: hexahedra and
  // tets, where many faces, edges and tets meet.
  const int n[3] = { 7, 6, 5 };
  const std::vector<double> world = WarpedLattice(n, kBox, 0.05);
  const std::vector<double> values = OneAndLinear(world);
  const Unstructured tets = Explicit(n, world, Split::Kuhn);
  std::mt19937 rng(555);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(1, 3);
  int rays = 0;
  for (int trial = 0; trial < 40; ++trial)
  {
    ImagePlane plane;
    RandomView(plane, rng);
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    const std::size_t p = i + std::size_t(n[0]) * (j + std::size_t(n[1]) * k);
    double c[3] = { world[3 * p], world[3 * p + 1], world[3 * p + 2] };
    if (trial % 2 == 1)
      for (double& x : c)
        x += 1e-15 * uni(rng);
    double d[3], up[3];
    for (int q = 0; q < 3; ++q)
    {
      d[q] = plane.Direction()[q];
      up[q] = plane.Up()[q];
    }
    ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
    ASSERT_TRUE(plane.SetImage(1e-3, 1e-3, 1, 1, nullptr));
    const std::vector<double> view = ToView(plane, world);
    ExpectBoxImage(plane, kBox, Integrate(plane, { Structured(n, view, values, 2) }, 2), 1e-12,
      "hexahedra, vertex ray " + std::to_string(trial));
    ExpectBoxImage(plane, kBox, Integrate(plane, { tets.Make(view, values, 2) }, 2), 1e-12,
      "tets, vertex ray " + std::to_string(trial));
    ++rays;
  }
  EXPECT_EQ(rays, 40);
}

namespace
{
// Uniform axis-aligned grid with binary-exact coordinates: spacing 0.25 over
// [-1, 1] x [-0.75, 0.75] x [-0.5, 0.5].
const Box kExactBox = { { -1.0, -0.75, -0.5 }, { 1.0, 0.75, 0.5 } };
const int kExactDims[3] = { 9, 7, 5 };

// Axis-aligned views: the six axis directions with two up vectors each.
std::vector<ImagePlane> AxisViews()
{
  std::vector<ImagePlane> planes;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2)
      for (int upChoice = 1; upChoice <= 2; ++upChoice)
      {
        double d[3] = { 0, 0, 0 }, up[3] = { 0, 0, 0 };
        const double c[3] = { 0, 0, 0 };
        d[axis] = sign;
        up[(axis + upChoice) % 3] = upChoice == 1 ? 1.0 : -1.0;
        ImagePlane plane;
        EXPECT_TRUE(plane.SetView(d, up, c, nullptr));
        // Pixel centres at every multiple of 0.125 in [-1.25, 1.25]: on grid lines, on
        // vertices, on cell and face centres (where the hexahedra's centroids and face
        // diagonals project), on the box boundary and outside it.
        EXPECT_TRUE(plane.SetImage(21 * 0.125, 21 * 0.125, 21, 21, nullptr));
        planes.push_back(plane);
      }
  return planes;
}

// Expected image of the exact box for an axis view: the depth where the ray moved by
// (delta, delta^2) lies inside the projected box, i.e. s in [smin, smax), t in [tmin, tmax).
void ExpectExactBoxImage(const ImagePlane& plane, const std::vector<double>& image,
  const std::string& what)
{
  double smin = 1e9, smax = -1e9, tmin = 1e9, tmax = -1e9, zmin = 1e9, zmax = -1e9;
  for (int corner = 0; corner < 8; ++corner)
  {
    const double x[3] = { corner & 1 ? kExactBox.Hi[0] : kExactBox.Lo[0],
      corner & 2 ? kExactBox.Hi[1] : kExactBox.Lo[1], corner & 4 ? kExactBox.Hi[2] : kExactBox.Lo[2] };
    double stz[3];
    plane.ToView(x, stz);
    smin = std::min(smin, stz[0]);
    smax = std::max(smax, stz[0]);
    tmin = std::min(tmin, stz[1]);
    tmax = std::max(tmax, stz[1]);
    zmin = std::min(zmin, stz[2]);
    zmax = std::max(zmax, stz[2]);
  }
  const double depth = zmax - zmin;
  int wrong = 0;
  for (int j = 0; j < plane.GetNy(); ++j)
    for (int i = 0; i < plane.GetNx(); ++i)
    {
      const double s = plane.PixelS(i), t = plane.PixelT(j);
      ASSERT_EQ(s, -1.25 + 0.125 * i); // the pixel centres are binary-exact
      const bool in = s >= smin && s < smax && t >= tmin && t < tmax;
      const double got = image[2 * (std::size_t(j) * plane.GetNx() + i)];
      const double expected = in ? depth : 0.0;
      if (!(std::fabs(got - expected) <= 1e-12 * depth))
      {
        if (++wrong <= 10)
          ADD_FAILURE() << what << ": pixel (" << i << "," << j << ") s=" << s << " t=" << t
                        << " got " << got << " expected " << expected;
      }
    }
  EXPECT_EQ(wrong, 0) << what;
}
} // namespace

TEST(RayIntegration, ExactGridLinesVerticesAndFacesStructured)
{
  const std::vector<double> world = WarpedLattice(kExactDims, kExactBox, 0.0);
  const std::vector<double> values = OneAndLinear(world);
  int v = 0;
  for (const ImagePlane& plane : AxisViews())
  {
    const std::vector<double> view = ToView(plane, world);
    const std::vector<Mesh> meshes = { Structured(kExactDims, view, values, 2) };
    ExpectExactBoxImage(plane, Integrate(plane, meshes, 2, 3), "structured view " + std::to_string(v++));
  }
}

TEST(RayIntegration, ExactGridLinesExplicitCells)
{
  const std::vector<double> lattice = WarpedLattice(kExactDims, kExactBox, 0.0);
  const struct
  {
    Split Kind;
    const char* Name;
  } splits[] = { { Split::Kuhn, "tets" }, { Split::HexVoxel, "hex/voxel" },
    { Split::Wedges, "wedges" }, { Split::Pyramids, "pyramids" },
    { Split::HexPyramid, "hex+pyramids" } };
  for (const auto& split : splits)
  {
    const Unstructured u = Explicit(kExactDims, lattice, split.Kind);
    const std::vector<double> values = OneAndLinear(u.World);
    int v = 0;
    for (const ImagePlane& plane : AxisViews())
    {
      const std::vector<double> view = ToView(plane, u.World);
      const std::vector<Mesh> meshes = { u.Make(view, values, 2) };
      ExpectExactBoxImage(plane, Integrate(plane, meshes, 2, 2),
        std::string(split.Name) + " view " + std::to_string(v++));
    }
  }
}

TEST(RayIntegration, GridLinesOnRoundedPixelCentres)
{
  // Pixel sizes that are not binary fractions (ColumnOf(PixelS(i)) != i in the last bit
  // for some i), with grid lines placed bitwise on pixel centres (every 4th column and
  // every 3rd row), or one ulp to their right/above. The rays on or next to the grid
  // lines must still be counted exactly once.
  ImagePlane plane;
  ASSERT_TRUE(plane.SetImage(0.7, 1.3, 49, 37, nullptr));
  int rounded = 0;
  for (int i = 0; i < 49; ++i)
    rounded += plane.ColumnOf(plane.PixelS(i)) != double(i);
  ASSERT_GT(rounded, 0); // the case this test is about
  const int n[3] = { 12, 12, 4 };
  const double zs[4] = { -0.3, -0.1, 0.05, 0.4 };
  for (int shifted = 0; shifted < 2; ++shifted)
  {
    auto gx = [&](int i) {
      const double s = plane.PixelS(2 + 4 * i);
      return shifted ? std::nextafter(s, 1e9) : s;
    };
    auto gy = [&](int j) {
      const double t = plane.PixelT(1 + 3 * j);
      return shifted ? std::nextafter(t, 1e9) : t;
    };
    std::vector<double> world;
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i)
          world.insert(world.end(), { gx(i), gy(j), zs[k] });
    const double xmin = gx(0), xmax = gx(n[0] - 1), ymin = gy(0), ymax = gy(n[1] - 1);
    const std::vector<double> view = ToView(plane, world);
    const std::vector<double> values = OneAndLinear(world);
    const Unstructured tets = Explicit(n, world, Split::Kuhn);
    const std::vector<double> tetValues = OneAndLinear(tets.World);
    const std::vector<std::vector<double>> images = {
      Integrate(plane, { Structured(n, view, values, 2) }, 2, 3),
      Integrate(plane, { tets.Make(view, tetValues, 2) }, 2, 5),
    };
    for (std::size_t m = 0; m < images.size(); ++m)
    {
      int wrong = 0;
      for (int j = 0; j < 37; ++j)
        for (int i = 0; i < 49; ++i)
        {
          const double s = plane.PixelS(i), t = plane.PixelT(j);
          const bool in = s >= xmin && s < xmax && t >= ymin && t < ymax;
          const double got = images[m][2 * (j * 49 + i)];
          if (!(std::fabs(got - (in ? 0.7 : 0.0)) <= 1e-12))
          {
            if (++wrong <= 10)
              ADD_FAILURE() << (m ? "tets" : "hexahedra") << (shifted ? ", shifted" : "")
                            << ": pixel (" << i << "," << j << ") got " << got;
          }
        }
      EXPECT_EQ(wrong, 0);
    }
  }
}

TEST(RayIntegration, WarpedExplicitMeshesAreWatertight)
{
  const int n[3] = { 7, 6, 5 };
  const std::vector<double> lattice = WarpedLattice(n, kBox, 0.05);
  std::mt19937 rng(77);
  const struct
  {
    Split Kind;
    const char* Name;
    std::int64_t CellsPerCube;
  } splits[] = { { Split::Kuhn, "tets", 6 }, { Split::HexVoxel, "hex/voxel", 1 },
    { Split::Wedges, "wedges", 2 }, { Split::Pyramids, "pyramids", 6 },
    { Split::HexPyramid, "hex+pyramids", -1 } };
  for (const auto& split : splits)
  {
    const Unstructured u = Explicit(n, lattice, split.Kind);
    if (split.CellsPerCube > 0)
      ASSERT_EQ(std::int64_t(u.Kinds.size()), split.CellsPerCube * 6 * 5 * 4);
    else // 60 hexahedra and 60 cubes of 6 pyramids
      ASSERT_EQ(std::int64_t(u.Kinds.size()), 60 + 6 * 60);
    const std::vector<double> values = OneAndLinear(u.World);
    for (int trial = 0; trial < 4; ++trial)
    {
      ImagePlane plane;
      if (trial > 0) // default view first
        RandomView(plane, rng);
      GenericImage(plane, kBox, rng, 29, 27);
      const std::vector<double> view = ToView(plane, u.World);
      const std::vector<Mesh> meshes = { u.Make(view, values, 2) };
      IntegrationCounts counts;
      const auto image = Integrate(plane, meshes, 2, 3, &counts);
      EXPECT_EQ(counts.CellsUsed, std::int64_t(u.Kinds.size()));
      ExpectBoxImage(plane, kBox, image, 1e-12,
        std::string(split.Name) + " trial " + std::to_string(trial));
    }
  }
}

TEST(RayIntegration, TwoBlocksSharingAFaceEqualOneBlock)
{
  // Split the lattice at i = 5 into two structured blocks that share the plane of points
  // i = 5 (the interface is parallel to the rays in the default view, and pixel centres
  // are placed on it).
  const int n[3] = { 12, 10, 9 };
  std::vector<double> world = WarpedLattice(n, kBox, 0.05);
  const int cut = 5;
  const double xCut = world[3 * cut]; // on the boundary: not warped
  for (std::size_t p = cut; p < world.size() / 3; p += n[0])
    world[3 * p] = xCut; // make the interface the plane x = xCut
  const int na[3] = { cut + 1, n[1], n[2] }, nb[3] = { n[0] - cut, n[1], n[2] };
  auto sub = [&](int i0, const int m[3]) {
    std::vector<double> x;
    for (int k = 0; k < m[2]; ++k)
      for (int j = 0; j < m[1]; ++j)
        for (int i = 0; i < m[0]; ++i)
        {
          const std::size_t p = (i0 + i) + std::size_t(n[0]) * (j + std::size_t(n[1]) * k);
          x.insert(x.end(), &world[3 * p], &world[3 * p + 3]);
        }
    return x;
  };
  const std::vector<double> wa = sub(0, na), wb = sub(cut, nb);
  const std::vector<double> v0 = OneAndLinear(world), va = OneAndLinear(wa), vb = OneAndLinear(wb);
  std::mt19937 rng(31);
  for (int trial = 0; trial < 5; ++trial)
  {
    ImagePlane plane;
    if (trial == 0)
    {
      // Default view centred on the interface: pixel column i = 10 (s = 0 exactly) lies on
      // x = xCut.
      const double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 };
      const double c[3] = { xCut, 0.0, 0.0 };
      ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
      ASSERT_TRUE(plane.SetImage(21 * 0.125, 2.0, 21, 19, nullptr));
      ASSERT_EQ(plane.PixelS(10), 0.0);
    }
    else
    {
      RandomView(plane, rng);
      GenericImage(plane, kBox, rng, 31, 29);
    }
    const auto view0 = ToView(plane, world), viewA = ToView(plane, wa), viewB = ToView(plane, wb);
    const std::vector<Mesh> one = { Structured(n, view0, v0, 2) };
    // Between them an empty explicit mesh and a structured one of a single point layer
    // (no cells): the global cell numbering must skip both.
    Mesh emptyExplicit;
    const int flat[3] = { 4, 4, 1 };
    Mesh emptyStructured = Structured(flat, viewA, va, 2);
    const std::vector<Mesh> two = { Structured(na, viewA, va, 2), emptyExplicit, emptyStructured,
      Structured(nb, viewB, vb, 2) };
    const auto image1 = Integrate(plane, one, 2, 2);
    const auto image2 = Integrate(plane, two, 2, 5);
    ASSERT_EQ(image1.size(), image2.size());
    for (std::size_t p = 0; p < image1.size(); ++p)
      EXPECT_NEAR(image1[p], image2[p], 1e-12) << "trial " << trial << " value " << p;
    ExpectBoxImage(plane, kBox, image2, 1e-12, "two blocks, trial " + std::to_string(trial));
  }
}

TEST(RayIntegration, CellDataIsPiecewiseConstant)
{
  // Exact grid, default view, one value per k-layer of cells: integral = sum v_k dz_k.
  const std::vector<double> world = WarpedLattice(kExactDims, kExactBox, 0.0);
  const int cx = kExactDims[0] - 1, cy = kExactDims[1] - 1, cz = kExactDims[2] - 1;
  std::vector<double> cellValues(std::size_t(cx) * cy * cz);
  const double layer[4] = { 1.5, -0.5, 3.0, 0.25 };
  for (int k = 0; k < cz; ++k)
    for (int j = 0; j < cy; ++j)
      for (int i = 0; i < cx; ++i)
        cellValues[i + cx * (j + cy * k)] = layer[k] * (i % 2 == 0 ? 1.0 : 2.0);
  ImagePlane plane;
  ASSERT_TRUE(plane.SetImage(2.25, 1.75, 9, 7, nullptr)); // pixel centres on grid lines
  const std::vector<double> view = ToView(plane, world);
  Mesh m;
  m.Points = view.data();
  m.NumberOfPoints = std::int64_t(view.size() / 3);
  for (int k = 0; k < 3; ++k)
    m.Dims[k] = kExactDims[k];
  // Two quantities per cell: (v, -2 v).
  std::vector<double> cellValues2(2 * cellValues.size());
  for (std::size_t c = 0; c < cellValues.size(); ++c)
  {
    cellValues2[2 * c] = cellValues[c];
    cellValues2[2 * c + 1] = -2 * cellValues[c];
  }
  m.NumberOfQuantities = 2;
  m.CellValues = cellValues2.data();
  const std::vector<Mesh> meshes = { m };
  const auto image = Integrate(plane, meshes, 2, 2);
  const double layerSum = 0.25 * (1.5 - 0.5 + 3.0 + 0.25);
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < 9; ++i)
    {
      // s = -1 + 0.25 i: the ray on x = -1 + 0.25 i belongs to the cell on its right
      // (tie rule); s = 1 (i = 8) is outside. t = -0.75 + 0.25 j likewise, t = 0.75 out.
      const double expected = (i < 8 && j < 6) ? layerSum * (i % 2 == 0 ? 1.0 : 2.0) : 0.0;
      EXPECT_NEAR(image[2 * (j * 9 + i)], expected, 1e-13) << i << "," << j;
      EXPECT_NEAR(image[2 * (j * 9 + i) + 1], -2 * expected, 1e-13) << i << "," << j;
    }
}

TEST(RayIntegration, SkippedEmptyAndInvalidCells)
{
  const std::vector<double> world = WarpedLattice(kExactDims, kExactBox, 0.0);
  std::vector<double> values = OneAndLinear(world);
  ImagePlane plane;
  ASSERT_TRUE(plane.SetImage(2.0, 1.5, 16, 12, nullptr)); // pixel centres inside cells
  const std::vector<double> view = ToView(plane, world);
  const int cx = 8, cy = 6, cz = 4;
  // Skip the whole k = 1 layer (thickness 0.25).
  std::vector<std::uint8_t> skip(cx * cy * cz, 0);
  for (int c = cx * cy; c < 2 * cx * cy; ++c)
    skip[c] = 1;
  Mesh m = Structured(kExactDims, view, values, 2);
  m.CellSkip = skip.data();
  IntegrationCounts counts;
  auto image = Integrate(plane, { m }, 2, 3, &counts);
  EXPECT_EQ(counts.CellsSkipped, cx * cy);
  EXPECT_EQ(counts.CellsUsed, cx * cy * (cz - 1));
  for (int p = 0; p < 16 * 12; ++p)
    EXPECT_NEAR(image[2 * p], 0.75, 1e-13);

  // All-zero quantities in the top point layer make the top cell layer empty only where
  // every vertex is zero: zero the points of k = 4 and k = 3 -> cell layer 3 is empty.
  std::vector<double> zeroed = values;
  for (int k = 3; k < 5; ++k)
    for (int p = 0; p < 9 * 7; ++p)
    {
      zeroed[2 * (k * 63 + p)] = 0.0;
      zeroed[2 * (k * 63 + p) + 1] = 0.0;
    }
  Mesh mz = Structured(kExactDims, view, zeroed, 2);
  image = Integrate(plane, { mz }, 2, 1, &counts);
  EXPECT_EQ(counts.CellsEmpty, cx * cy);
  EXPECT_EQ(counts.CellsUsed, cx * cy * (cz - 1));
  // Layer 2 has values 1 at k = 2 and 0 at k = 3: integral 0.25 / 2 of quantity 0.
  for (int p = 0; p < 16 * 12; ++p)
    EXPECT_NEAR(image[2 * p], 0.5 + 0.125, 1e-13);

  // Only quantity 0 zero: the cells still add quantity 1 (not empty).
  std::vector<double> half = values;
  for (std::size_t p = 0; p < half.size(); p += 2)
    half[p] = 0.0;
  image = Integrate(plane, { Structured(kExactDims, view, half, 2) }, 2, 2, &counts);
  EXPECT_EQ(counts.CellsEmpty, 0);
  EXPECT_EQ(counts.CellsUsed, cx * cy * cz);
  for (int j = 0; j < 12; ++j)
    for (int i = 0; i < 16; ++i)
    {
      // Default view: the ray is the line (s, t) = (x, y) through z in [-0.5, 0.5].
      const double x[3] = { plane.PixelS(i), plane.PixelT(j), 0.0 };
      EXPECT_EQ(image[2 * (j * 16 + i)], 0.0);
      EXPECT_NEAR(image[2 * (j * 16 + i) + 1], Linear(x), 1e-13);
    }

  // Explicit cells with a bad point id, a wrong vertex count and an unknown kind are
  // counted as collapsed and ignored.
  Unstructured u = Explicit(kExactDims, world, Split::HexVoxel);
  const std::size_t good = u.Kinds.size();
  u.Add(CellKind::Tetra, { 0, 1, 9, std::int64_t(world.size() / 3) });    // id out of range
  u.Add(CellKind::Tetra, { 0, 1, 9 });                                    // too few ids
  u.Add(static_cast<CellKind>(7), { 0, 1, 10, 9 });                       // VTK polygon
  u.Add(CellKind::Hexahedron, { 0, 1, 10, 9, 0, 1, 10, 9 });              // flat sheet
  const std::vector<double> uv = OneAndLinear(u.World);
  image = Integrate(plane, { u.Make(view, uv, 2) }, 2, 2, &counts);
  EXPECT_EQ(counts.CellsUsed + counts.CellsCollapsed, std::int64_t(good) + 4);
  EXPECT_GE(counts.CellsCollapsed, 3);
  for (int p = 0; p < 16 * 12; ++p)
  {
    EXPECT_NEAR(image[2 * p], 1.0, 1e-13);
    EXPECT_TRUE(std::isfinite(image[2 * p + 1]));
  }
}

TEST(RayIntegration, CollapsedLayerChangesNothing)
{
  // The same box with and without a doubled k-plane (a layer of zero-volume cells).
  const int n[3] = { 8, 7, 6 };
  const std::vector<double> world = WarpedLattice(n, kBox, 0.04);
  const int dup = 3;
  const int m[3] = { n[0], n[1], n[2] + 1 };
  std::vector<double> doubled;
  for (int k = 0; k < m[2]; ++k)
  {
    const int src = k <= dup ? k : k - 1;
    doubled.insert(doubled.end(), world.begin() + 3 * std::size_t(n[0]) * n[1] * src,
      world.begin() + 3 * std::size_t(n[0]) * n[1] * (src + 1));
  }
  const auto v0 = OneAndLinear(world), v1 = OneAndLinear(doubled);
  std::mt19937 rng(123);
  for (int trial = 0; trial < 4; ++trial)
  {
    ImagePlane plane;
    if (trial > 0)
      RandomView(plane, rng);
    GenericImage(plane, kBox, rng, 33, 31);
    const auto view0 = ToView(plane, world), view1 = ToView(plane, doubled);
    IntegrationCounts counts;
    const auto image0 = Integrate(plane, { Structured(n, view0, v0, 2) }, 2, 2);
    const auto image1 = Integrate(plane, { Structured(m, view1, v1, 2) }, 2, 3, &counts);
    EXPECT_EQ(counts.CellsUsed + counts.CellsCollapsed, 7 * 6 * 6);
    for (std::size_t p = 0; p < image0.size(); ++p)
    {
      ASSERT_TRUE(std::isfinite(image1[p]));
      EXPECT_NEAR(image1[p], image0[p], 1e-12) << "trial " << trial << " value " << p;
    }
    ExpectBoxImage(plane, kBox, image1, 1e-12, "collapsed layer, trial " + std::to_string(trial));
  }
}

TEST(RayIntegration, DegenerateHexahedraGiveFiniteImages)
{
  // A structured grid whose i = 3 and i = 4 columns of points coincide in the lower half
  // (cells collapsed to wedges and sheets) and whose j = 2 plane is pinched onto j = 3.
  const int n[3] = { 8, 7, 6 };
  std::vector<double> world = WarpedLattice(n, kBox, 0.0);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
    {
      const std::size_t p3 = 3 + std::size_t(n[0]) * (j + std::size_t(n[1]) * k);
      if (k <= 2)
        for (int c = 0; c < 3; ++c)
          world[3 * (p3 + 1) + c] = world[3 * p3 + c];
      if (j == 2)
        for (int i = 0; i < n[0]; ++i)
        {
          const std::size_t p = i + std::size_t(n[0]) * (j + std::size_t(n[1]) * k);
          for (int c = 0; c < 3; ++c)
            world[3 * p + c] = world[3 * (p + n[0]) + c];
        }
    }
  const auto values = OneAndLinear(world);
  std::mt19937 rng(8);
  for (int trial = 0; trial < 4; ++trial)
  {
    ImagePlane plane;
    if (trial > 0)
      RandomView(plane, rng);
    GenericImage(plane, kBox, rng, 31, 29);
    const auto view = ToView(plane, world);
    const auto image = Integrate(plane, { Structured(n, view, values, 2) }, 2, 4);
    for (double x : image)
      ASSERT_TRUE(std::isfinite(x));
    // The collapsed cells hold no volume: the union is still the box.
    ExpectBoxImage(plane, kBox, image, 1e-12, "degenerate, trial " + std::to_string(trial));
  }
}

TEST(RayIntegration, NonFiniteAndFarAwayCellsAreHarmless)
{
  // Cells with a NaN vertex, outside the image and very far outside it, next to a unit
  // cube hexahedron: only the cube contributes.
  Unstructured u;
  u.World = { 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, // cube
    std::numeric_limits<double>::quiet_NaN(), 0, 0, 50, 50, 0, 51, 50, 0, 50, 51, 0, 50, 50, 1,
    -1e18, -1e18, 0, -1e18 + 1e6, -1e18, 0, -1e18, -1e18 + 1e6, 0, -1e18, -1e18, 1e6 };
  u.Add(CellKind::Hexahedron, { 0, 1, 2, 3, 4, 5, 6, 7 });
  u.Add(CellKind::Tetra, { 8, 1, 2, 4 });     // NaN vertex
  u.Add(CellKind::Tetra, { 9, 10, 11, 12 });  // outside the image
  u.Add(CellKind::Tetra, { 13, 14, 15, 16 }); // very far outside the image
  u.Add(CellKind::Pyramid, { 0, 1, 2, 8, 6 }); // NaN vertex
  const std::vector<double> values(2 * (u.World.size() / 3), 1.0);
  ImagePlane plane;
  const double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 }, c[3] = { 0.5, 0.5, 0 };
  ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
  ASSERT_TRUE(plane.SetImage(2.0, 2.0, 8, 8, nullptr));
  const auto view = ToView(plane, u.World);
  const auto image = Integrate(plane, { u.Make(view, values, 2) }, 2, 3);
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i)
    {
      const double s = plane.PixelS(i), t = plane.PixelT(j);
      const bool in = s > -0.5 && s < 0.5 && t > -0.5 && t < 0.5;
      const double got = image[2 * (j * 8 + i)];
      ASSERT_TRUE(std::isfinite(got));
      if (!in)
        EXPECT_EQ(got, 0.0) << i << "," << j;
      else
        EXPECT_NEAR(got, 1.0, 1e-13) << i << "," << j;
    }
}

TEST(RayIntegration, FootprintsInChunksGiveTheSameImage)
{
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  const auto values = OneAndLinear(world);
  std::mt19937 rng(2);
  ImagePlane plane;
  RandomView(plane, rng);
  GenericImage(plane, kBox, rng, 25, 23);
  const auto view = ToView(plane, world);
  const std::vector<Mesh> meshes = { Structured(kDims, view, values, 2) };
  const auto reference = Integrate(plane, meshes, 2, 1);
  RayIntegrator integrator(plane, meshes, 2);
  const std::int64_t n = integrator.GetNumberOfCells();
  ASSERT_EQ(n, 11 * 9 * 8);
  // Ranges in reverse order, of uneven sizes.
  std::vector<std::int64_t> cuts = { 0, 1, 17, 400, 401, 777, n };
  for (std::size_t k = cuts.size() - 1; k > 0; --k)
    integrator.ComputeFootprints(cuts[k - 1], cuts[k]);
  integrator.Partition(6);
  std::vector<double> image(reference.size(), 0.0);
  for (int r = integrator.GetPartition().GetNumberOfRegions() - 1; r >= 0; --r)
    integrator.IntegrateRegion(r, image.data());
  for (std::size_t p = 0; p < image.size(); ++p)
    EXPECT_EQ(image[p], reference[p]) << p;
}

TEST(RayIntegration, ThreadsOnDisjointRangesAndRegions)
{
  // The phases are documented thread-safe for disjoint cell ranges and distinct regions:
  // 4 threads must give the serial image bit for bit.
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  const auto values = OneAndLinear(world);
  std::mt19937 rng(64);
  ImagePlane plane;
  RandomView(plane, rng);
  GenericImage(plane, kBox, rng, 45, 41);
  const auto view = ToView(plane, world);
  const std::vector<Mesh> meshes = { Structured(kDims, view, values, 2) };
  const auto reference = Integrate(plane, meshes, 2, 8);
  RayIntegrator integrator(plane, meshes, 2);
  const std::int64_t n = integrator.GetNumberOfCells();
  const int nt = 4;
  {
    std::vector<std::thread> threads;
    for (int t = 0; t < nt; ++t)
      threads.emplace_back([&, t] { integrator.ComputeFootprints(n * t / nt, n * (t + 1) / nt); });
    for (auto& th : threads)
      th.join();
  }
  integrator.Partition(8);
  std::vector<double> image(reference.size(), 0.0);
  {
    std::vector<std::thread> threads;
    for (int t = 0; t < nt; ++t)
      threads.emplace_back([&, t] {
        for (int r = t; r < integrator.GetPartition().GetNumberOfRegions(); r += nt)
          integrator.IntegrateRegion(r, image.data());
      });
    for (auto& th : threads)
      th.join();
  }
  for (std::size_t p = 0; p < image.size(); ++p)
    ASSERT_EQ(image[p], reference[p]) << p;
}

TEST(RayIntegration, InvertedCellOrientationGivesTheSameImage)
{
  // Reversing the i direction mirrors every hexahedron (negative volume in VTK order):
  // the integrals must not change sign or size.
  Box mirrored = kBox;
  std::swap(mirrored.Lo[0], mirrored.Hi[0]);
  const std::vector<double> world = WarpedLattice(kDims, mirrored, 0.05);
  const auto values = OneAndLinear(world);
  std::mt19937 rng(65);
  for (int trial = 0; trial < 3; ++trial)
  {
    ImagePlane plane;
    if (trial > 0)
      RandomView(plane, rng);
    GenericImage(plane, kBox, rng, 27, 25);
    const auto view = ToView(plane, world);
    ExpectBoxImage(plane, kBox, Integrate(plane, { Structured(kDims, view, values, 2) }, 2, 2),
      1e-12, "mirrored, trial " + std::to_string(trial));
    const Unstructured u = Explicit(kDims, world, Split::Wedges);
    ExpectBoxImage(plane, kBox, Integrate(plane, { u.Make(view, values, 2) }, 2, 2), 1e-12,
      "mirrored wedges, trial " + std::to_string(trial));
  }
}

namespace
{
// A quadratic field in world coordinates, q(x) = a + b.x + x^T C x (C symmetric), and its
// exact integral along o + z d over [z0, z1]: q(z) = q(o) + beta z + gamma z^2 with
// beta = (b + 2 C o).d and gamma = d^T C d.
constexpr double kQa = 0.4;
constexpr double kQb[3] = { 0.3, -0.7, 0.45 };
constexpr double kQc[3][3] = { { 0.8, -0.3, 0.25 }, { -0.3, -0.5, 0.6 }, { 0.25, 0.6, 0.35 } };
double Quadratic(const double* x, double* gradient = nullptr)
{
  double q = kQa;
  for (int i = 0; i < 3; ++i)
  {
    q += kQb[i] * x[i];
    double cx = 0.0;
    for (int j = 0; j < 3; ++j)
      cx += kQc[i][j] * x[j];
    q += x[i] * cx;
    if (gradient)
      gradient[i] = kQb[i] + 2.0 * cx;
  }
  return q;
}
double QuadraticAlong(const double* o, const double* d, double z0, double z1)
{
  double g[3];
  const double q0 = Quadratic(o, g);
  double beta = 0.0, gamma = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    beta += g[i] * d[i];
    for (int j = 0; j < 3; ++j)
      gamma += d[i] * kQc[i][j] * d[j];
  }
  return q0 * (z1 - z0) + beta * (z1 * z1 - z0 * z0) / 2 + gamma * (z1 * z1 * z1 - z0 * z0 * z0) / 3;
}
// Per point, for Mesh::Quadratic with two quantities (1 and q): the values, then their
// gradients in the view's coordinates (s, t, z), then the shock flag (none).
std::vector<double> OneAndQuadratic(const ImagePlane& plane, const std::vector<double>& world)
{
  std::vector<double> v;
  for (std::size_t p = 0; p < world.size() / 3; ++p)
  {
    double g[3];
    const double q = Quadratic(&world[3 * p], g);
    const double* axes[3] = { plane.Right(), plane.Up(), plane.Direction() };
    v.insert(v.end(), { 1.0, q, 0.0, 0.0, 0.0 });
    for (const double* a : axes)
      v.push_back(g[0] * a[0] + g[1] * a[1] + g[2] * a[2]);
    v.push_back(0.0); // no shock
  }
  return v;
}

// Every pixel: quantity 0 the path length through the box, quantity 1 the exact integral of
// the quadratic field (step 0), or its fixed-step sum over the lattice depths k step in the
// chord.
void ExpectQuadraticBoxImage(const ImagePlane& plane, const Box& box,
  const std::vector<double>& image, double tol, const std::string& what, double step = 0.0)
{
  int hits = 0;
  for (int j = 0; j < plane.GetNy(); ++j)
    for (int i = 0; i < plane.GetNx(); ++i)
    {
      double o[3];
      for (int c = 0; c < 3; ++c)
        o[c] = plane.Center()[c] + plane.PixelS(i) * plane.Right()[c] + plane.PixelT(j) * plane.Up()[c];
      double z0 = 0, z1 = 0, L = 0, F = 0;
      if (Slab(box, o, plane.Direction(), z0, z1))
      {
        ++hits;
        if (step == 0.0)
        {
          L = z1 - z0;
          F = QuadraticAlong(o, plane.Direction(), z0, z1);
        }
        else
          for (double k = std::ceil(z0 / step); k * step < z1; ++k)
          {
            double x[3];
            for (int c = 0; c < 3; ++c)
              x[c] = o[c] + k * step * plane.Direction()[c];
            L += step;
            F += step * Quadratic(x);
          }
      }
      const double* px = &image[2 * (std::size_t(j) * plane.GetNx() + i)];
      EXPECT_NEAR(px[0], L, tol) << what << " pixel " << i << "," << j;
      EXPECT_NEAR(px[1], F, 10 * tol) << what << " pixel " << i << "," << j;
    }
  EXPECT_GT(hits, plane.GetNx() * plane.GetNy() / 4) << what;
}
} // namespace

// The quadratic interpolant reproduces quadratic fields: every tet's edge midpoints from
// the Hermite data of its ends, and the centroid's estimate, are exact for them, so the
// image is the exact line integral to rounding, through warped structured and explicit
// meshes of every cell kind, from oblique views, on rows of rays (wide images) and ray by
// ray (narrow ones), exactly and at fixed steps.
TEST(RayIntegration, QuadraticInterpolantReproducesQuadraticFields)
{
  const int n[3] = { 7, 6, 5 };
  const std::vector<double> lattice = WarpedLattice(n, kBox, 0.05);
  std::mt19937 rng(2718);
  const Split splits[] = { Split::Kuhn, Split::HexVoxel, Split::Wedges, Split::Pyramids,
    Split::HexPyramid };
  for (int trial = 0; trial < 6; ++trial)
  {
    ImagePlane plane;
    if (trial > 0)
      RandomView(plane, rng);
    const int pixels = trial % 2 == 0 ? 53 : 9; // rows of rays, or ray by ray
    GenericImage(plane, kBox, rng, pixels, pixels + 2);
    const std::string what = "trial " + std::to_string(trial);
    {
      const std::vector<double> view = ToView(plane, lattice);
      const std::vector<double> values = OneAndQuadratic(plane, lattice);
      Mesh mesh = Structured(n, view, values, 2);
      mesh.Quadratic = true;
      ExpectQuadraticBoxImage(plane, kBox, Integrate(plane, { mesh }, 2, 3), 1e-12, what + " structured");
      const std::vector<Mesh> meshes = { mesh };
      RayIntegrator integrator(plane, meshes, 2);
      const double step = 0.037;
      integrator.SetFixedStep(step);
      integrator.ComputeFootprints(0, integrator.GetNumberOfCells());
      integrator.Partition(2);
      std::vector<double> image(std::size_t(plane.GetNx()) * plane.GetNy() * 2, 0.0);
      for (int r = 0; r < integrator.GetPartition().GetNumberOfRegions(); ++r)
        integrator.IntegrateRegion(r, image.data());
      ExpectQuadraticBoxImage(plane, kBox, image, 1e-12, what + " fixed step", step);
    }
    for (const Split split : splits)
    {
      const Unstructured u = Explicit(n, lattice, split);
      const std::vector<double> view = ToView(plane, u.World);
      const std::vector<double> values = OneAndQuadratic(plane, u.World);
      Mesh mesh = u.Make(view, values, 2);
      mesh.Quadratic = true;
      ExpectQuadraticBoxImage(plane, kBox, Integrate(plane, { mesh }, 2, 2), 1e-12,
        what + " split " + std::to_string(int(split)));
    }
  }
}
