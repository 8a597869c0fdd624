// ImagePlane: view basis, view coordinates and the pixel <-> plane maps
// (Documentation/physics.md section 1).
#include "ImagePlane.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

using flowimaging::ImagePlane;

namespace
{
double Dot(const double* a, const double* b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
void Cross(const double* a, const double* b, double* c)
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
} // namespace

TEST(ImagePlane, DefaultViewIsThePapersLightPathAlongZ)
{
  ImagePlane plane;
  const double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 }, c[3] = { 0.5, -2.0, 3.0 };
  std::string error;
  ASSERT_TRUE(plane.SetView(d, up, c, &error)) << error;
  EXPECT_DOUBLE_EQ(plane.Right()[0], 1.0);
  EXPECT_DOUBLE_EQ(plane.Right()[1], 0.0);
  EXPECT_DOUBLE_EQ(plane.Right()[2], 0.0);
  EXPECT_DOUBLE_EQ(plane.Up()[1], 1.0);
  EXPECT_DOUBLE_EQ(plane.Direction()[2], -1.0);

  const double x[3] = { 1.75, 4.0, -1.5 };
  double stz[3];
  plane.ToView(x, stz);
  EXPECT_DOUBLE_EQ(stz[0], 1.75 - 0.5);  // s = x - cx
  EXPECT_DOUBLE_EQ(stz[1], 4.0 + 2.0);   // t = y - cy
  EXPECT_DOUBLE_EQ(stz[2], -(-1.5 - 3.0)); // z = -(z - cz)
}

TEST(ImagePlane, DefaultConstructedPlaneHasDefaultView)
{
  const ImagePlane plane;
  const double x[3] = { 0.25, -0.5, 2.0 };
  double stz[3];
  plane.ToView(x, stz);
  EXPECT_EQ(stz[0], 0.25);
  EXPECT_EQ(stz[1], -0.5);
  EXPECT_EQ(stz[2], -2.0);
}

TEST(ImagePlane, ObliqueViewGivesOrthonormalRightHandedBasis)
{
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial)
  {
    const double d[3] = { uni(rng), uni(rng), uni(rng) };
    const double up[3] = { uni(rng), uni(rng), uni(rng) };
    const double c[3] = { 3 * uni(rng), 3 * uni(rng), 3 * uni(rng) };
    ImagePlane plane;
    std::string error;
    ASSERT_TRUE(plane.SetView(d, up, c, &error)) << error;
    const double* D = plane.Direction();
    const double* U = plane.Right();
    const double* V = plane.Up();
    const double dn = std::sqrt(Dot(d, d));
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(D[k], d[k] / dn, 1e-15);
    EXPECT_NEAR(Dot(D, D), 1.0, 1e-14);
    EXPECT_NEAR(Dot(U, U), 1.0, 1e-14);
    EXPECT_NEAR(Dot(V, V), 1.0, 1e-14);
    EXPECT_NEAR(Dot(U, V), 0.0, 1e-14);
    EXPECT_NEAR(Dot(U, D), 0.0, 1e-14);
    EXPECT_NEAR(Dot(V, D), 0.0, 1e-14);
    // u = d x v
    double dxv[3];
    Cross(D, V, dxv);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(U[k], dxv[k], 1e-14);
    // v lies in the plane of (up, d) on the side of up: v.up = |up| sin > 0 and
    // v.(d x up) = 0.
    double dxu[3];
    Cross(d, up, dxu);
    EXPECT_GT(Dot(V, up), 0.0);
    EXPECT_NEAR(Dot(V, dxu), 0.0, 1e-12);
    // ToView against the definition s=(x-c).u, t=(x-c).v, z=(x-c).d and back.
    const double x[3] = { 2 * uni(rng), 2 * uni(rng), 2 * uni(rng) };
    double stz[3];
    plane.ToView(x, stz);
    const double r[3] = { x[0] - c[0], x[1] - c[1], x[2] - c[2] };
    EXPECT_NEAR(stz[0], Dot(r, U), 1e-13);
    EXPECT_NEAR(stz[1], Dot(r, V), 1e-13);
    EXPECT_NEAR(stz[2], Dot(r, D), 1e-13);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(c[k] + stz[0] * U[k] + stz[1] * V[k] + stz[2] * D[k], x[k], 1e-13);
  }
}

TEST(ImagePlane, KnownObliqueView)
{
  // Looking along -x with an up vector tilted towards d: v = z, u = d x v = (-x) x z = y.
  ImagePlane plane;
  const double d[3] = { -2, 0, 0 }, up[3] = { 0.5, 0, 3 }, c[3] = { 0, 0, 0 };
  ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
  EXPECT_NEAR(plane.Right()[0], 0.0, 1e-15);
  EXPECT_NEAR(plane.Right()[1], 1.0, 1e-15);
  EXPECT_NEAR(plane.Right()[2], 0.0, 1e-15);
  EXPECT_NEAR(plane.Up()[2], 1.0, 1e-15);
  EXPECT_NEAR(plane.Up()[1], 0.0, 1e-15);
}

TEST(ImagePlane, ParallelOrDegenerateUpFails)
{
  const double c[3] = { 0, 0, 0 };
  const double d[3] = { 0.3, -0.4, 1.2 };
  const double cases[][3] = { { 0.3, -0.4, 1.2 }, { -0.6, 0.8, -2.4 }, { 0, 0, 0 } };
  for (const auto& up : cases)
  {
    ImagePlane plane;
    std::string error;
    EXPECT_FALSE(plane.SetView(d, up, c, &error));
    EXPECT_FALSE(error.empty());
    // The plane keeps its previous (default) basis.
    EXPECT_EQ(plane.Direction()[2], -1.0);
    EXPECT_FALSE(plane.SetView(d, up, c, nullptr)); // null error pointer is allowed
  }
  {
    ImagePlane plane;
    std::string error;
    const double zero[3] = { 0, 0, 0 }, up[3] = { 0, 1, 0 };
    EXPECT_FALSE(plane.SetView(zero, up, c, &error));
    EXPECT_FALSE(error.empty());
  }
  {
    ImagePlane plane;
    std::string error;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double bad[3] = { 0, nan, 1 }, up[3] = { 0, 1, 0 };
    EXPECT_FALSE(plane.SetView(bad, up, c, &error));
    EXPECT_FALSE(error.empty());
    const double badc[3] = { 0, 0, std::numeric_limits<double>::infinity() };
    const double dd[3] = { 0, 0, -1 };
    EXPECT_FALSE(plane.SetView(dd, up, badc, &error));
  }
  {
    // The documented threshold |sin angle| < 1e-9: 1e-8 rad off parallel is a valid
    // view (v along the small component), 1e-10 rad is not.
    ImagePlane plane;
    const double dd[3] = { 0, 0, -1 }, up[3] = { 1e-8, 0, 1 };
    EXPECT_TRUE(plane.SetView(dd, up, c, nullptr));
    EXPECT_NEAR(plane.Up()[0], 1.0, 1e-12);
    EXPECT_NEAR(plane.Right()[1], -1.0, 1e-12); // u = d x v = (-z) x x = -y
    const double up2[3] = { 1e-10, 0, -1 };
    std::string error;
    EXPECT_FALSE(plane.SetView(dd, up2, c, &error));
    EXPECT_FALSE(error.empty());
  }
}

TEST(ImagePlane, PixelCentresFollowPhysicsSection1)
{
  ImagePlane plane;
  std::string error;
  const double W = 3.0, H = 1.7;
  const int nx = 7, ny = 5;
  ASSERT_TRUE(plane.SetImage(W, H, nx, ny, &error)) << error;
  EXPECT_DOUBLE_EQ(plane.PixelWidth(), W / nx);
  EXPECT_DOUBLE_EQ(plane.PixelHeight(), H / ny);
  for (int i = 0; i < nx; ++i)
  {
    EXPECT_NEAR(plane.PixelS(i), -W / 2 + (i + 0.5) * W / nx, 1e-15);
    EXPECT_NEAR(plane.ColumnOf(plane.PixelS(i)), double(i), 1e-12);
  }
  for (int j = 0; j < ny; ++j)
  {
    EXPECT_NEAR(plane.PixelT(j), -H / 2 + (j + 0.5) * H / ny, 1e-15);
    EXPECT_NEAR(plane.RowOf(plane.PixelT(j)), double(j), 1e-12);
  }
  // Symmetric about the centre; the image edges are at -1/2 and n - 1/2.
  EXPECT_NEAR(plane.PixelS(0), -plane.PixelS(nx - 1), 1e-15);
  EXPECT_NEAR(plane.ColumnOf(-W / 2), -0.5, 1e-15);
  EXPECT_NEAR(plane.ColumnOf(W / 2), nx - 0.5, 1e-12);
  EXPECT_NEAR(plane.RowOf(H / 2), ny - 0.5, 1e-12);
  // Single pixel: its ray is the centre ray.
  ASSERT_TRUE(plane.SetImage(2.0, 5.0, 1, 1, nullptr));
  EXPECT_EQ(plane.PixelS(0), 0.0);
  EXPECT_EQ(plane.PixelT(0), 0.0);
}

TEST(ImagePlane, SetImageRejectsBadSizes)
{
  ImagePlane plane;
  std::string error;
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(plane.SetImage(0.0, 1.0, 4, 4, &error));
  EXPECT_FALSE(error.empty());
  EXPECT_FALSE(plane.SetImage(1.0, -1.0, 4, 4, &error));
  EXPECT_FALSE(plane.SetImage(inf, 1.0, 4, 4, &error));
  EXPECT_FALSE(plane.SetImage(1.0, nan, 4, 4, &error));
  EXPECT_FALSE(plane.SetImage(1.0, 1.0, 0, 4, &error));
  EXPECT_FALSE(plane.SetImage(1.0, 1.0, 4, -2, &error));
  // Failed calls leave the image unchanged.
  EXPECT_EQ(plane.GetNx(), 1);
  EXPECT_EQ(plane.GetWidth(), 1.0);
  EXPECT_TRUE(plane.SetImage(2.0, 3.0, 8, 9, &error));
  EXPECT_EQ(plane.GetNx(), 8);
  EXPECT_EQ(plane.GetNy(), 9);
  EXPECT_EQ(plane.GetWidth(), 2.0);
  EXPECT_EQ(plane.GetHeight(), 3.0);
}

TEST(ImagePlane, FitBoundsDefaultView)
{
  ImagePlane plane;
  const double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 }, c[3] = { 1, 0, 0 };
  ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
  const double bounds[6] = { -1, 2, -3, 0.5, 10, 20 };
  double w = 0, h = 0;
  plane.FitBounds(bounds, &w, &h);
  // s in [-2, 1], t in [-3, 0.5]: W = 2 max|s| = 4, H = 6.
  EXPECT_DOUBLE_EQ(w, 4.0);
  EXPECT_DOUBLE_EQ(h, 6.0);
}

TEST(ImagePlane, FitBoundsObliqueViewHoldsEveryPointOfTheBox)
{
  ImagePlane plane;
  // Looking along -(1,1,0)/sqrt2 with z up: v = z, u = d x v = (-1,1,0)/sqrt2, so the
  // cube [-1,1]^3 centred at 0 projects to max |s| = sqrt2, max |t| = 1.
  const double d[3] = { -1, -1, 0 }, up[3] = { 0, 0, 1 }, c[3] = { 0, 0, 0 };
  ASSERT_TRUE(plane.SetView(d, up, c, nullptr));
  const double bounds[6] = { -1, 1, -1, 1, -1, 1 };
  double w = 0, h = 0;
  plane.FitBounds(bounds, &w, &h);
  EXPECT_NEAR(w, 2 * std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(h, 2.0, 1e-14);

  // Random views and boxes: every sampled box point projects inside, and a corner
  // touches the boundary.
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial)
  {
    const double dd[3] = { uni(rng), uni(rng), uni(rng) };
    const double uu[3] = { uni(rng), uni(rng), uni(rng) };
    const double cc[3] = { uni(rng), uni(rng), uni(rng) };
    ASSERT_TRUE(plane.SetView(dd, uu, cc, nullptr));
    double b[6];
    for (int k = 0; k < 3; ++k)
    {
      const double a0 = 2 * uni(rng), a1 = 2 * uni(rng);
      b[2 * k] = std::fmin(a0, a1);
      b[2 * k + 1] = std::fmax(a0, a1);
    }
    plane.FitBounds(b, &w, &h);
    double maxS = 0, maxT = 0;
    for (int n = 0; n < 200; ++n)
    {
      const double x[3] = { b[0] + (b[1] - b[0]) * (0.5 + 0.5 * uni(rng)),
        b[2] + (b[3] - b[2]) * (0.5 + 0.5 * uni(rng)),
        b[4] + (b[5] - b[4]) * (0.5 + 0.5 * uni(rng)) };
      double stz[3];
      plane.ToView(x, stz);
      EXPECT_LE(std::fabs(stz[0]), 0.5 * w + 1e-12);
      EXPECT_LE(std::fabs(stz[1]), 0.5 * h + 1e-12);
    }
    for (int corner = 0; corner < 8; ++corner)
    {
      const double x[3] = { b[corner & 1], b[2 + ((corner >> 1) & 1)], b[4 + (corner >> 2)] };
      const double r[3] = { x[0] - cc[0], x[1] - cc[1], x[2] - cc[2] };
      maxS = std::fmax(maxS, std::fabs(Dot(r, plane.Right())));
      maxT = std::fmax(maxT, std::fabs(Dot(r, plane.Up())));
    }
    EXPECT_NEAR(w, 2 * maxS, 1e-12);
    EXPECT_NEAR(h, 2 * maxT, 1e-12);
  }
}
