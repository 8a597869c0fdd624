// Scale invariance of the core: far from the origin (a translation by 1e6) and at tiny and
// huge scales the image, and field-space gradients, are those of the untranslated, unscaled
// object to the rounding of the inputs (each tolerance derived beside its check).
#include "ExtremeCaseSupport.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace flowimaging_test;

// ---- 1. Far from the origin, tiny and huge scales -----------------------------------

TEST(ScaleInvariance, TranslationByOneMillionGivesTheSameImage)
{
  // The same warped object, its linear field attached to it, translated by 1e6 along each
  // axis, with the image centre translated alike. World coordinates near 1e6 carry an
  // absolute rounding of half an ulp, 2^-34 ~ 5.8e-11; the view coordinates (x - c).u
  // therefore move by at most ~3e-10 (two roundings and the dot product), i.e. ~1.5e-10
  // of the object's size 2. Chords and the linear integral move by a few times that:
  // tolerance 1e-8 relative (the goal is 1e-6).
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  const double origin[3] = { 0, 0, 0 };
  const std::vector<double> values = OneAndLinear(world, origin);
  std::mt19937 rng(1001);
  double worst = 0.0;
  const double shifts[2][3] = { { 1e6, 1e6, 1e6 }, { -1e6, 1e6, -1e6 } };
  for (const auto& shift : shifts)
  {
    std::vector<double> moved(world);
    for (std::size_t p = 0; p < moved.size(); ++p)
      moved[p] += shift[p % 3];
    for (int trial = 0; trial < 5; ++trial)
    {
      double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 };
      if (trial > 0)
        RandomView(rng, d, up);
      std::uniform_real_distribution<double> uni(-0.1, 0.1);
      const double c0[3] = { uni(rng), uni(rng), uni(rng) };
      const double c1[3] = { c0[0] + shift[0], c0[1] + shift[1], c0[2] + shift[2] };
      ImagePlane p0, p1;
      ASSERT_TRUE(p0.SetView(d, up, c0, nullptr));
      ASSERT_TRUE(p1.SetView(d, up, c1, nullptr));
      const double b[6] = { kBox.Lo[0], kBox.Hi[0], kBox.Lo[1], kBox.Hi[1], kBox.Lo[2], kBox.Hi[2] };
      double w, h;
      p0.FitBounds(b, &w, &h);
      ASSERT_TRUE(p0.SetImage(1.05 * w, 1.05 * h, 41, 37, nullptr));
      ASSERT_TRUE(p1.SetImage(1.05 * w, 1.05 * h, 41, 37, nullptr));
      const auto v0 = ToView(p0, world), v1 = ToView(p1, moved);
      const auto i0 = Integrate(p0, { Structured(kDims, v0, values, 2) }, 2, 3);
      const auto i1 = Integrate(p1, { Structured(kDims, v1, values, 2) }, 2, 4);
      for (int q = 0; q < 2; ++q)
      {
        const double e = MaxRelDiff(i1, i0, 2, q);
        worst = std::max(worst, e);
        EXPECT_LE(e, 1e-8) << "quantity " << q << " trial " << trial;
      }
      // And against the closed form of the translated box (no loss of the object).
      std::vector<double> expected;
      Box movedBox = kBox;
      for (int c = 0; c < 3; ++c)
      {
        movedBox.Lo[c] += shift[c];
        movedBox.Hi[c] += shift[c];
      }
      int inside = 0;
      BoxImage(p1, movedBox, shift, expected, &inside);
      EXPECT_GT(inside, 41 * 37 / 4);
      for (int q = 0; q < 2; ++q)
        EXPECT_LE(MaxRelDiff(i1, expected, 2, q), 1e-8) << "closed form, quantity " << q;
    }
  }
  std::cout << "[ measured ] translation by 1e6: max relative image difference " << worst
            << std::endl;
}

TEST(ScaleInvariance, TranslatedFieldSpaceGradientsAreUnchanged)
{
  // Field-space gradients are taken in view coordinates (relative to the image centre),
  // so a translated grid must give the same gradients and Laplacians. Quadratic field
  // f = x^2 - 2 y z + 0.5 z^2 + x y in object coordinates. Point positions move by
  // ~3e-10 (above) against spacings of ~0.2: differences of coordinates carry 1.5e-9
  // relative error, second differences twice that: tolerance 1e-7 relative to the largest
  // value (the Laplacian uses the gradient of the gradient).
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  auto field = [](const double* x) {
    return x[0] * x[0] - 2 * x[1] * x[2] + 0.5 * x[2] * x[2] + x[0] * x[1];
  };
  const std::int64_t np = std::int64_t(world.size() / 3);
  std::vector<double> f(np);
  for (std::int64_t p = 0; p < np; ++p)
    f[p] = field(&world[3 * p]);
  const double shift[3] = { 1e6, -1e6, 1e6 };
  std::vector<double> moved(world);
  for (std::size_t p = 0; p < moved.size(); ++p)
    moved[p] += shift[p % 3];
  std::mt19937 rng(1002);
  double d[3], up[3];
  RandomView(rng, d, up);
  const double c0[3] = { 0.05, -0.02, 0.01 };
  const double c1[3] = { c0[0] + shift[0], c0[1] + shift[1], c0[2] + shift[2] };
  ImagePlane p0, p1;
  ASSERT_TRUE(p0.SetView(d, up, c0, nullptr));
  ASSERT_TRUE(p1.SetView(d, up, c1, nullptr));
  const auto v0 = ToView(p0, world), v1 = ToView(p1, moved);
  std::vector<double> g0(3 * np), g1(3 * np), h0(3 * np), h1(3 * np);
  EXPECT_EQ(StructuredGradient(kDims, v0.data(), f.data(), 1, 0, g0.data(), 3, 0), 0);
  EXPECT_EQ(StructuredGradient(kDims, v1.data(), f.data(), 1, 0, g1.data(), 3, 0), 0);
  EXPECT_EQ(StructuredGradient(kDims, v0.data(), g0.data(), 3, 0, h0.data(), 3, 0), 0);
  EXPECT_EQ(StructuredGradient(kDims, v1.data(), g1.data(), 3, 0, h1.data(), 3, 0), 0);
  const double eg = MaxRelDiff(g1, g0, 1, 0), eh = MaxRelDiff(h1, h0, 1, 0);
  EXPECT_LE(eg, 1e-7);
  EXPECT_LE(eh, 1e-7);
  std::cout << "[ measured ] translation by 1e6: gradient " << eg << ", second derivative " << eh
            << std::endl;
}

TEST(ScaleInvariance, ScaledCoordinatesScaleTheImageExactly)
{
  // Coordinates, image centre and image size multiplied by a: every chord and every
  // integral of (unchanged) point values scales by a. For a = 1e-6 and 1e6 each scaled
  // coordinate carries one relative rounding (eps/2); nothing else changes, so images
  // agree to a few eps relative: tolerance 1e-12 (the goal is 1e-9). Gradients scale
  // by 1/a and second derivatives by 1/a^2, to the same tolerance. For powers of two
  // (2^-20, 2^20, 2^-60, 2^60) every operation of the core is exact under the scaling
  // (no absolute threshold anywhere): images and gradients must be bitwise a times,
  // resp. 1/a times, the unscaled ones.
  const std::vector<double> world = WarpedLattice(kDims, kBox, 0.05);
  const double origin[3] = { 0, 0, 0 };
  const std::vector<double> values = OneAndLinear(world, origin);
  const std::int64_t np = std::int64_t(world.size() / 3);
  std::vector<double> f(np);
  for (std::int64_t p = 0; p < np; ++p)
  {
    const double* x = &world[3 * p];
    f[p] = std::exp(-(x[0] * x[0] + 2 * x[1] * x[1] + 0.5 * x[2] * x[2]));
  }
  std::mt19937 rng(1003);
  double worst = 0.0;
  for (int trial = 0; trial < 3; ++trial)
  {
    double d[3] = { 0, 0, -1 }, up[3] = { 0, 1, 0 };
    if (trial > 0)
      RandomView(rng, d, up);
    const double c0[3] = { 0.03, -0.07, 0.02 };
    ImagePlane p0;
    ASSERT_TRUE(p0.SetView(d, up, c0, nullptr));
    ASSERT_TRUE(p0.SetImage(2.9, 2.7, 39, 35, nullptr));
    const auto v0 = ToView(p0, world);
    const auto i0 = Integrate(p0, { Structured(kDims, v0, values, 2) }, 2, 2);
    std::vector<double> g0(3 * np), h0(3 * np);
    StructuredGradient(kDims, v0.data(), f.data(), 1, 0, g0.data(), 3, 0);
    StructuredGradient(kDims, v0.data(), g0.data(), 3, 1, h0.data(), 3, 0);
    for (const double a : { 1e-6, 1e6, std::ldexp(1.0, -20), std::ldexp(1.0, 20),
           std::ldexp(1.0, -60), std::ldexp(1.0, 60) })
    {
      int exponent = 0;
      const bool power = std::frexp(a, &exponent) == 0.5;
      std::vector<double> scaled(world);
      for (double& x : scaled)
        x *= a;
      const double c1[3] = { a * c0[0], a * c0[1], a * c0[2] };
      ImagePlane p1;
      ASSERT_TRUE(p1.SetView(d, up, c1, nullptr));
      ASSERT_TRUE(p1.SetImage(a * 2.9, a * 2.7, 39, 35, nullptr));
      const auto v1 = ToView(p1, scaled);
      const auto i1 = Integrate(p1, { Structured(kDims, v1, values, 2) }, 2, 5);
      std::vector<double> g1(3 * np), h1(3 * np);
      EXPECT_EQ(StructuredGradient(kDims, v1.data(), f.data(), 1, 0, g1.data(), 3, 0), 0);
      EXPECT_EQ(StructuredGradient(kDims, v1.data(), g1.data(), 3, 1, h1.data(), 3, 0), 0);
      const std::string what = "a = " + std::to_string(a) + " trial " + std::to_string(trial);
      if (power)
      {
        int wrong = 0;
        for (std::size_t p = 0; p < i0.size(); ++p)
          wrong += i1[p] != a * i0[p];
        for (std::size_t p = 0; p < g0.size(); ++p)
          wrong += (g1[p] != g0[p] / a) + (h1[p] != h0[p] / (a * a));
        EXPECT_EQ(wrong, 0) << "bitwise scaling, " << what;
      }
      else
      {
        for (int q = 0; q < 2; ++q)
        {
          const double e = MaxRelDiff(i1, i0, 2, q, 1.0 / a);
          worst = std::max(worst, e);
          EXPECT_LE(e, 1e-12) << "image quantity " << q << ", " << what;
        }
        const double eg = MaxRelDiff(g1, g0, 1, 0, a), eh = MaxRelDiff(h1, h0, 1, 0, a * a);
        worst = std::max(worst, std::max(eg, eh));
        EXPECT_LE(eg, 1e-12) << "gradient, " << what;
        EXPECT_LE(eh, 1e-12) << "second derivative, " << what;
      }
    }
  }
  std::cout << "[ measured ] scales 1e-6 and 1e6: max relative difference " << worst << std::endl;
}
