// RayMapping: the irradiance of ray maps against closed forms (identity, shifts,
// magnification, folds, foci), conservation and thread independence; the schlieren
// cutoffs' limits and colours; the synthetic BOS pattern and displacement.
#include "RayMapping.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

using flowimaging::BackgroundPattern;
using flowimaging::BOSGeometry;
using flowimaging::IrradianceSplatter;
using flowimaging::OpticsSettings;
using flowimaging::RayLattice;
using flowimaging::SplatTotals;

namespace
{
constexpr double kPi = 3.14159265358979323846;

// The lattice of an nx x ny image of size W x H at supersampling k, each node mapped by
// `map` (s, t) -> (X, Y), with optional weights.
struct Lattice
{
  double W, H;
  int Nx, Ny, K;
  std::vector<double> X, Y, Weight;
  RayLattice L;

  Lattice(double w, double h, int nx, int ny, int k,
    const std::function<void(double, double, double*, double*)>& map)
    : W(w)
    , H(h)
    , Nx(nx)
    , Ny(ny)
    , K(k)
  {
    this->L.Na = nx * k + 1;
    this->L.Nb = ny * k + 1;
    this->L.DS = w / (nx * k);
    this->L.DT = h / (ny * k);
    this->X.resize(std::size_t(this->L.Na) * this->L.Nb);
    this->Y.resize(this->X.size());
    for (int b = 0; b < this->L.Nb; ++b)
    {
      for (int a = 0; a < this->L.Na; ++a)
      {
        const std::size_t n = std::size_t(b) * this->L.Na + a;
        map(this->S(a), this->T(b), &this->X[n], &this->Y[n]);
      }
    }
    this->L.X = this->X.data();
    this->L.Y = this->Y.data();
  }
  double S(int a) const { return -0.5 * this->W + a * this->L.DS; }
  double T(int b) const { return -0.5 * this->H + b * this->L.DT; }
  void SetWeights(const std::function<double(double, double)>& w)
  {
    this->Weight.resize(this->X.size());
    for (int b = 0; b < this->L.Nb; ++b)
    {
      for (int a = 0; a < this->L.Na; ++a)
      {
        this->Weight[std::size_t(b) * this->L.Na + a] = w(this->S(a), this->T(b));
      }
    }
    this->L.Weight = this->Weight.data();
  }
};

// Splat all tasks in order; returns the image, and the totals in *totals.
std::vector<double> Splat(const Lattice& l, SplatTotals* totals = nullptr)
{
  IrradianceSplatter splatter(l.L, l.W, l.H, l.Nx, l.Ny);
  std::vector<double> image(std::size_t(l.Nx) * l.Ny, 0.0);
  splatter.SplatTasks(0, splatter.GetNumberOfTasks(), image.data());
  if (totals)
  {
    *totals = splatter.GetTotals();
  }
  return image;
}

double Sum(const std::vector<double>& v)
{
  double s = 0.0;
  for (double x : v)
  {
    s += x;
  }
  return s;
}

void ExpectConserved(const SplatTotals& t, const std::vector<double>& image, double tolerance)
{
  const double scale = std::max(std::fabs(t.Source), 1.0);
  EXPECT_NEAR(t.Inside + t.Outside, t.Source, tolerance * scale);
  EXPECT_NEAR(Sum(image), t.Inside, tolerance * scale);
}

void Identity(double s, double t, double* x, double* y)
{
  *x = s;
  *y = t;
}
} // namespace

// ---- Irradiance ---------------------------------------------------------------------------------

TEST(RayMapping, IdentityMapIsOne)
{
  for (int k = 1; k <= 3; ++k)
  {
    const Lattice l(1.4, 0.37, 7, 13, k, Identity);
    SplatTotals t;
    const std::vector<double> image = Splat(l, &t);
    double worst = 0.0;
    for (double v : image)
    {
      worst = std::max(worst, std::fabs(v - 1.0));
    }
    EXPECT_LE(worst, 1e-13) << "k = " << k;
    EXPECT_NEAR(t.Source, 7.0 * 13.0, 1e-14 * 91.0);
    EXPECT_LE(std::fabs(t.Outside), 1e-12);
    ExpectConserved(t, image, 1e-13);
  }
}

TEST(RayMapping, UniformShiftLosesExactStrips)
{
  // Shift right by sigma DX and down by |tau| DY: column 0 lacks a strip sigma wide, the
  // top row one |tau| high; the strips beyond the right and bottom edges are Outside.
  const int nx = 9, ny = 11;
  const double w = 1.8, h = 1.1, dx = w / nx, dy = h / ny;
  const double sigma = 0.3, tau = -0.45;
  for (int k : { 1, 2 })
  {
    const Lattice l(w, h, nx, ny, k, [&](double s, double t, double* x, double* y) {
      *x = s + sigma * dx;
      *y = t + tau * dy;
    });
    SplatTotals totals;
    const std::vector<double> image = Splat(l, &totals);
    double worst = 0.0;
    for (int j = 0; j < ny; ++j)
    {
      for (int i = 0; i < nx; ++i)
      {
        const double expected = (i == 0 ? 1.0 - sigma : 1.0) * (j == ny - 1 ? 1.0 + tau : 1.0);
        worst = std::max(worst, std::fabs(image[j * nx + i] - expected));
      }
    }
    EXPECT_LE(worst, 1e-12) << "k = " << k;
    EXPECT_NEAR(totals.Outside, nx * ny - (nx - sigma) * (ny + tau), 1e-11);
    ExpectConserved(totals, image, 1e-13);
  }
}

TEST(RayMapping, MagnificationGivesInverseSquare)
{
  const int n = 8;
  // m = 3/4 maps the image onto the central 6 x 6 pixels at 1 / m^2; m = 3/2 spreads it
  // over all pixels at 1 / m^2 and sends the rest outside.
  for (double m : { 0.75, 1.5 })
  {
    const Lattice l(2.0, 2.0, n, n, 2, [&](double s, double t, double* x, double* y) {
      *x = m * s;
      *y = m * t;
    });
    SplatTotals totals;
    const std::vector<double> image = Splat(l, &totals);
    double worst = 0.0;
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        const bool lit = m > 1.0 || (i >= 1 && i <= 6 && j >= 1 && j <= 6);
        worst = std::max(worst, std::fabs(image[j * n + i] - (lit ? 1.0 / (m * m) : 0.0)));
      }
    }
    EXPECT_LE(worst, 1e-12) << "m = " << m;
    EXPECT_NEAR(totals.Source, n * n, 1e-12);
    EXPECT_NEAR(totals.Outside, m > 1.0 ? n * n * (1.0 - 1.0 / (m * m)) : 0.0, 1e-11);
    ExpectConserved(totals, image, 1e-13);
  }
}

TEST(RayMapping, MirrorIsOne)
{
  // X = -s: every triangle folded (negative Jacobian), the irradiance still 1.
  const Lattice l(1.0, 0.6, 10, 6, 2, [](double s, double t, double* x, double* y) {
    *x = -s;
    *y = t;
  });
  SplatTotals totals;
  const std::vector<double> image = Splat(l, &totals);
  for (double v : image)
  {
    EXPECT_NEAR(v, 1.0, 1e-13);
  }
  ExpectConserved(totals, image, 1e-13);
}

TEST(RayMapping, CubicFoldMatchesPreimageLengths)
{
  // X = s - alpha s^3 on s in [-1, 1] folds at s_f = 1 / sqrt(3 alpha): the pixels with
  // |X| < X(1) receive one branch, those between X(1) and X(s_f) three (a caustic at
  // X(s_f)). Pixel value = (1 / DX) x the length of {s : X(s) in the pixel}, the exact
  // integral of |dX/ds|^-1 over the branches (independent of the splatter: bisection on
  // the monotone branches of the cubic).
  const double alpha = 0.5, w = 2.0, h = 0.5;
  const int nx = 64, ny = 4, k = 4;
  auto f = [&](double s) { return s - alpha * s * s * s; };
  const Lattice l(w, h, nx, ny, k, [&](double s, double t, double* x, double* y) {
    *x = f(s);
    *y = t;
  });
  SplatTotals totals;
  const std::vector<double> image = Splat(l, &totals);
  ExpectConserved(totals, image, 1e-12);
  EXPECT_NEAR(totals.Outside, 0.0, 1e-12);

  const double sf = 1.0 / std::sqrt(3.0 * alpha);
  const double branches[3][2] = { { -1.0, -sf }, { -sf, sf }, { sf, 1.0 } };
  // Inverse of f on a monotone branch [a, b] at value v (clamped to the branch's range).
  auto inverse = [&](double a, double b, double v) {
    const double fa = f(a), fb = f(b);
    const bool rising = fb > fa;
    const double lo = std::min(fa, fb), hi = std::max(fa, fb);
    if (v <= lo)
    {
      return rising ? a : b;
    }
    if (v >= hi)
    {
      return rising ? b : a;
    }
    for (int it = 0; it < 200; ++it)
    {
      const double m = 0.5 * (a + b);
      if ((f(m) < v) == rising)
      {
        a = m;
      }
      else
      {
        b = m;
      }
    }
    return 0.5 * (a + b);
  };
  const double dx = w / nx;
  const double single = f(1.0), caustic = f(sf);
  double worstSmooth = 0.0, worstFold = 0.0;
  for (int i = 0; i < nx; ++i)
  {
    const double xa = -0.5 * w + i * dx, xb = xa + dx;
    double length = 0.0;
    for (const auto& br : branches)
    {
      length += std::fabs(inverse(br[0], br[1], xb) - inverse(br[0], br[1], xa));
    }
    const double expected = length / dx;
    for (int j = 0; j < ny; ++j)
    {
      const double error = std::fabs(image[j * nx + i] - expected);
      const bool smooth = std::max(std::fabs(xa), std::fabs(xb)) < single - 0.05;
      if (smooth)
      {
        worstSmooth = std::max(worstSmooth, error / expected);
      }
      else
      {
        worstFold = std::max(worstFold, error);
      }
    }
  }
  // The splatter is exact for the piecewise-linear interpolant of the map on the lattice;
  // the cubic differs from it by ~ alpha |s| DS^2: a relative error ~2e-4 away from the
  // fold, larger (but integrable) in the pixels of the caustic (~3e-3 of a pixel's light).
  EXPECT_LE(worstSmooth, 1e-3);
  EXPECT_LE(worstFold, 1e-2);
  EXPECT_GT(caustic, single);
  // The triply covered pixels hold more than the single-branch density there.
  const int foldPixel = static_cast<int>((0.5 * (single + caustic) + 0.5 * w) / dx);
  EXPECT_GT(image[foldPixel], 2.0);
}

TEST(RayMapping, RankOneMapHasTheProjectedDensity)
{
  // X = s + t, Y = const: every triangle collapses to a segment (rank-1 map), and the
  // exact pushforward is piecewise quadratic: pixel column [xa, xb) receives
  // (area of the source rectangle with xa <= s + t < xb) / (DX DY), all in one row.
  const double w = 1.0, h = 0.5;
  const int nx = 16, ny = 6;
  const double yf = 0.01; // inside row 3
  const Lattice l(w, h, nx, ny, 3, [&](double s, double t, double* x, double* y) {
    *x = s + t;
    *y = yf;
  });
  SplatTotals totals;
  const std::vector<double> image = Splat(l, &totals);
  ExpectConserved(totals, image, 1e-13);
  // Area of {(s, t) in [-w/2, w/2] x [-h/2, h/2] : s + t < c}.
  auto below = [&](double c) {
    // int over t of clamp(c - t + w/2, 0, w), by exact piecewise integration.
    double area = 0.0;
    const int pieces = 2000; // the integrand is piecewise linear: midpoint rule on a fine
    const double dt = h / pieces; // grid plus the exact kinks is not needed at this tolerance
    for (int p = 0; p < pieces; ++p)
    {
      const double t = -0.5 * h + (p + 0.5) * dt;
      area += std::clamp(c - t + 0.5 * w, 0.0, w) * dt;
    }
    return area;
  };
  const double dx = w / nx, dy = h / ny;
  const int row = static_cast<int>((yf + 0.5 * h) / dy);
  for (int i = 0; i < nx; ++i)
  {
    const double xa = -0.5 * w + i * dx;
    const double expected = (below(xa + dx) - below(xa)) / (dx * dy);
    for (int j = 0; j < ny; ++j)
    {
      EXPECT_NEAR(image[j * nx + i], j == row ? expected : 0.0, 1e-6) << i << " " << j;
    }
  }
  // The light beyond |X| = W/2 is outside.
  EXPECT_NEAR(totals.Outside, totals.Source - Sum(image), 1e-13 * totals.Source);
  EXPECT_GT(totals.Outside, 0.0);
}

TEST(RayMapping, FocusPutsAllLightInOnePixel)
{
  const int nx = 8, ny = 10;
  const double w = 0.8, h = 1.0, dx = w / nx, dy = h / ny;
  const double fx = -0.5 * w + 3.5 * dx, fy = -0.5 * h + 2.5 * dy; // centre of pixel (3, 2)
  for (int k : { 1, 3 })
  {
    const Lattice l(w, h, nx, ny, k, [&](double, double, double* x, double* y) {
      *x = fx;
      *y = fy;
    });
    SplatTotals totals;
    const std::vector<double> image = Splat(l, &totals);
    for (int p = 0; p < nx * ny; ++p)
    {
      if (p == 2 * nx + 3)
      {
        EXPECT_NEAR(image[p], nx * ny, 1e-13 * nx * ny); // the pixel's own sum of 2 (k n)^2 terms
      }
      else
      {
        EXPECT_EQ(image[p], 0.0);
      }
    }
    ExpectConserved(totals, image, 1e-13);
  }
  // A line focus (cylindrical lens): every column's light in one row.
  const Lattice line(w, h, nx, ny, 2, [&](double s, double, double* x, double* y) {
    *x = s;
    *y = fy;
  });
  SplatTotals totals;
  const std::vector<double> image = Splat(line, &totals);
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      EXPECT_NEAR(image[j * nx + i], j == 2 ? double(ny) : 0.0, 1e-12);
    }
  }
  // Part of the beam focused, the rest undisturbed: the focus holds at least that part.
  const Lattice part(w, h, nx, ny, 2, [&](double s, double t, double* x, double* y) {
    const bool in = std::fabs(s - 0.1) <= 0.2 + 1e-9 && std::fabs(t + 0.1) <= 0.3 + 1e-9;
    *x = in ? fx : s;
    *y = in ? fy : t;
  });
  const std::vector<double> partImage = Splat(part, &totals);
  ExpectConserved(totals, partImage, 1e-13);
  EXPECT_GE(partImage[2 * nx + 3], (0.4 * 0.6) / (dx * dy) - 1e-9);
}

TEST(RayMapping, LinearWeightsAreIntegratedExactly)
{
  // Identity map, w = c0 + c1 s + c2 t: each pixel = w at its centre; shifted by DX / 4 to
  // the right, pixel i >= 1 = w at the centre of its source cell [s_i - DX/4, s_i+1 - DX/4),
  // pixel 0 = (3/4) w at (s_0 + 3 DX / 8).
  const int nx = 6, ny = 9;
  const double w = 1.2, h = 0.9, dx = w / nx, dy = h / ny;
  auto weight = [](double s, double t) { return 0.3 + 0.5 * s + 0.2 * t; };
  for (double shift : { 0.0, 0.25 })
  {
    Lattice l(w, h, nx, ny, 1, [&](double s, double t, double* x, double* y) {
      *x = s + shift * dx;
      *y = t;
    });
    l.SetWeights(weight);
    SplatTotals totals;
    const std::vector<double> image = Splat(l, &totals);
    for (int j = 0; j < ny; ++j)
    {
      const double t = -0.5 * h + (j + 0.5) * dy;
      for (int i = 0; i < nx; ++i)
      {
        const double s0 = -0.5 * w + i * dx;
        const double expected = i == 0
          ? (1.0 - shift) * weight(s0 + 0.5 * (1.0 - shift) * dx, t)
          : weight(s0 + (0.5 - shift) * dx, t);
        EXPECT_NEAR(image[j * nx + i], expected, 1e-13) << i << " " << j;
      }
    }
    // Source = the mean weight over the image x its area in pixels (w is linear).
    EXPECT_NEAR(totals.Source, weight(0.0, 0.0) * nx * ny, 1e-12);
    ExpectConserved(totals, image, 1e-13);
  }
}

namespace
{
// A strongly folded smooth map (crossed rays and caustics in both directions) with random
// jitter, weights in [0, 1]; optionally a few non-finite landing points.
Lattice FoldedMap(int nx, int ny, int k, double amplitude, bool nonFinite, unsigned seed)
{
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  const double w = 2.0, h = 1.5;
  const double ds = w / (nx * k);
  Lattice l(w, h, nx, ny, k, [&](double s, double t, double* x, double* y) {
    *x = s + amplitude * std::sin(3.0 * s + 2.0 * t) + jitter(rng) * ds;
    *y = t + amplitude * std::cos(2.5 * t - 1.5 * s) + jitter(rng) * ds;
  });
  if (nonFinite)
  {
    l.X[l.X.size() / 3] = std::numeric_limits<double>::quiet_NaN();
    l.Y[l.Y.size() / 2 + 5] = std::numeric_limits<double>::infinity();
  }
  l.SetWeights([&](double s, double t) { return 0.5 + 0.5 * std::sin(5.0 * s * t); });
  return l;
}
}

TEST(RayMapping, ConservationOnRandomAndFoldedMaps)
{
  // Random landing points over 1.6 times the image: scrambled triangles, many long ones.
  {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    const Lattice l(1.0, 1.0, 24, 64, 2, [&](double, double, double* x, double* y) {
      *x = u(rng);
      *y = u(rng);
    });
    IrradianceSplatter splatter(l.L, l.W, l.H, l.Nx, l.Ny);
    EXPECT_GT(splatter.GetNumberOfLongTriangles(), 0u);
    std::vector<double> image(std::size_t(l.Nx) * l.Ny, 0.0);
    splatter.SplatTasks(0, splatter.GetNumberOfTasks(), image.data());
    const SplatTotals t = splatter.GetTotals();
    ExpectConserved(t, image, 1e-12);
    EXPECT_GT(t.Outside, 0.1 * t.Source);
    for (double v : image)
    {
      EXPECT_GE(v, 0.0);
    }
  }
  for (bool nonFinite : { false, true })
  {
    const Lattice l = FoldedMap(40, 30, 2, 0.25, nonFinite, 11);
    SplatTotals t;
    const std::vector<double> image = Splat(l, &t);
    ExpectConserved(t, image, 1e-12);
    EXPECT_GT(t.Outside, 0.0);
  }
}

TEST(RayMapping, ImageIsIndependentOfTheThreads)
{
  const Lattice l = FoldedMap(50, 45, 2, 0.3, true, 3);
  IrradianceSplatter reference(l.L, l.W, l.H, l.Nx, l.Ny);
  const int tasks = reference.GetNumberOfTasks();
  ASSERT_GE(tasks, 5);
  const std::size_t pixels = std::size_t(l.Nx) * l.Ny;
  std::vector<double> serial(pixels, 0.0);
  reference.SplatTasks(0, tasks, serial.data());
  const SplatTotals serialTotals = reference.GetTotals();

  // One task at a time, backwards.
  IrradianceSplatter backwards(l.L, l.W, l.H, l.Nx, l.Ny);
  std::vector<double> image(pixels, 0.0);
  for (int t = tasks - 1; t >= 0; --t)
  {
    backwards.SplatTasks(t, t + 1, image.data());
  }
  EXPECT_EQ(std::memcmp(image.data(), serial.data(), pixels * sizeof(double)), 0);
  // Three threads on uneven ranges.
  IrradianceSplatter threaded(l.L, l.W, l.H, l.Nx, l.Ny);
  std::fill(image.begin(), image.end(), 0.0);
  const int cuts[4] = { 0, 1, tasks / 2 + 1, tasks };
  std::vector<std::thread> threads;
  for (int p = 0; p < 3; ++p)
  {
    threads.emplace_back([&, p] { threaded.SplatTasks(cuts[p], cuts[p + 1], image.data()); });
  }
  for (auto& th : threads)
  {
    th.join();
  }
  EXPECT_EQ(std::memcmp(image.data(), serial.data(), pixels * sizeof(double)), 0);
  const SplatTotals a = backwards.GetTotals(), b = threaded.GetTotals();
  EXPECT_EQ(a.Inside, serialTotals.Inside);
  EXPECT_EQ(b.Inside, serialTotals.Inside);
  EXPECT_EQ(a.Outside, serialTotals.Outside);
  EXPECT_EQ(b.Outside, serialTotals.Outside);
}

TEST(RayMapping, ChannelsMatchSingleRuns)
{
  Lattice l = FoldedMap(30, 20, 2, 0.2, false, 5);
  std::vector<double> r(l.X.size()), g(l.X.size(), 0.25);
  for (std::size_t n = 0; n < r.size(); ++n)
  {
    r[n] = 0.5 + 0.5 * std::cos(0.01 * double(n));
  }
  const double* weights[3] = { r.data(), g.data(), nullptr };
  IrradianceSplatter splatter(l.L, 3, weights, l.W, l.H, l.Nx, l.Ny);
  EXPECT_EQ(splatter.GetNumberOfChannels(), 3);
  const std::size_t pixels = std::size_t(l.Nx) * l.Ny;
  std::vector<std::vector<double>> images(3, std::vector<double>(pixels, 0.0));
  double* out[3] = { images[0].data(), images[1].data(), images[2].data() };
  splatter.SplatChannelTasks(0, splatter.GetNumberOfTasks(), out);
  for (int c = 0; c < 3; ++c)
  {
    l.L.Weight = weights[c];
    SplatTotals single;
    const std::vector<double> one = Splat(l, &single);
    for (std::size_t p = 0; p < pixels; ++p)
    {
      EXPECT_NEAR(images[c][p], one[p], 1e-13);
    }
    const SplatTotals t = splatter.GetTotals(c);
    EXPECT_NEAR(t.Source, single.Source, 1e-12);
    ExpectConserved(t, images[c], 1e-12);
  }
}

TEST(RayMapping, InvalidInputsCarryNoLight)
{
  const Lattice l(1.0, 1.0, 4, 4, 1, Identity);
  IrradianceSplatter noImage(l.L, 1.0, 1.0, 0, 4);
  EXPECT_EQ(noImage.GetNumberOfTasks(), 0);
  RayLattice flat = l.L;
  flat.Na = 1;
  IrradianceSplatter noLattice(flat, 1.0, 1.0, 4, 4);
  EXPECT_EQ(noLattice.GetNumberOfTriangles(), 0);
  std::vector<double> image(16, 0.0);
  noLattice.SplatTasks(0, noLattice.GetNumberOfTasks(), image.data());
  EXPECT_EQ(Sum(image), 0.0);
  EXPECT_EQ(noLattice.GetTotals().Source, 0.0);
  // Lost rays (weight 0 everywhere) carry nothing.
  Lattice dark(1.0, 1.0, 4, 4, 1, Identity);
  dark.SetWeights([](double, double) { return 0.0; });
  SplatTotals t;
  EXPECT_EQ(Sum(Splat(dark, &t)), 0.0);
  EXPECT_EQ(t.Source, 0.0);
}

// ---- Schlieren cutoffs --------------------------------------------------------------------------

TEST(RayMapping, DeflectionAnglesAndCutoffDisplacement)
{
  double es, et;
  const double straight[3] = { 0.0, 0.0, -1.0 };
  EXPECT_TRUE(flowimaging::DeflectionAngles(straight, &es, &et));
  EXPECT_EQ(es, 0.0);
  EXPECT_EQ(et, 0.0);
  // A ray bent by 1e-3 rad towards +s: eps_s = atan(dx / -dz) ~ dx.
  const double e = 1e-3;
  const double bent[3] = { std::sin(e), 0.0, -std::cos(e) };
  EXPECT_TRUE(flowimaging::DeflectionAngles(bent, &es, &et));
  EXPECT_NEAR(es, e, 1e-18);
  EXPECT_NEAR(es, bent[0], 1e-9);
  const double both[3] = { 0.3, -0.2, -2.0 }; // not unit: only the ratios matter
  EXPECT_TRUE(flowimaging::DeflectionAngles(both, &es, &et));
  EXPECT_NEAR(std::tan(es), 0.15, 1e-15);
  EXPECT_NEAR(std::tan(et), -0.1, 1e-15);
  double ds, dt;
  EXPECT_TRUE(flowimaging::CutoffDisplacement(2.0, both, &ds, &dt));
  EXPECT_NEAR(ds, 0.3, 1e-15);
  EXPECT_NEAR(dt, -0.2, 1e-15);
  const double backwards[3] = { 0.0, 0.0, 1.0 };
  EXPECT_FALSE(flowimaging::DeflectionAngles(backwards, &es, &et));
  EXPECT_FALSE(flowimaging::CutoffDisplacement(1.0, backwards, &ds, &dt));
}

TEST(RayMapping, KnifeEdgeLimits)
{
  OpticsSettings o;
  o.FocalLength = 2.0;
  o.SourceImageHeight = 2e-3;
  o.CutoffHeight = 1e-3;
  const double straight[3] = { 0.0, 0.0, -1.0 };
  EXPECT_DOUBLE_EQ(flowimaging::KnifeEdgeWeight(o, straight), 1.0);
  // delta = f tan(eps): half the uncut height gives 1.5; -a cuts all; h - a passes all.
  auto ray = [](double slopeS, double slopeT) {
    return std::vector<double>{ slopeS, slopeT, -1.0 };
  };
  EXPECT_NEAR(flowimaging::KnifeEdgeWeight(o, ray(0.25e-3, 0.0).data()), 1.5, 1e-12);
  EXPECT_EQ(flowimaging::KnifeEdgeWeight(o, ray(-0.5e-3, 0.0).data()), 0.0);
  EXPECT_EQ(flowimaging::KnifeEdgeWeight(o, ray(-1e-2, 0.0).data()), 0.0);
  EXPECT_EQ(flowimaging::KnifeEdgeWeight(o, ray(1e-2, 0.0).data()), 2.0);
  // A vertical edge ignores t; a horizontal one (90 degrees) reads it.
  EXPECT_DOUBLE_EQ(flowimaging::KnifeEdgeWeight(o, ray(0.0, 0.25e-3).data()), 1.0);
  o.KnifeEdgeAngle = 90.0;
  EXPECT_NEAR(flowimaging::KnifeEdgeWeight(o, ray(0.0, 0.25e-3).data()), 1.5, 1e-12);
  // The straight-ray physical schlieren with eps replaced by tan(eps) (the ideal lens), and
  // with eps itself to first order: they differ by f (tan eps - eps) / a ~ f eps^3 / (3 a).
  o.KnifeEdgeAngle = 30.0;
  o.Mode = flowimaging::OpticalMode::Schlieren;
  o.Scale = flowimaging::IntensityScale::Physical;
  const double eS = 1e-4, eT = -2e-4;
  const double d[3] = { std::tan(eS), std::tan(eT), -1.0 };
  EXPECT_NEAR(flowimaging::KnifeEdgeWeight(o, d),
    flowimaging::Intensity(o, 0.0, 0.0, 0.0, std::tan(eS), std::tan(eT), 0.0), 1e-15);
  const double cubic = o.FocalLength * 2.0 * std::pow(2e-4, 3) / 3.0 / o.CutoffHeight;
  EXPECT_NEAR(flowimaging::KnifeEdgeWeight(o, d),
    flowimaging::Intensity(o, 0.0, 0.0, 0.0, eS, eT, 0.0), cubic);
  const double lost[3] = { 0.0, 0.0, 0.5 };
  EXPECT_EQ(flowimaging::KnifeEdgeWeight(o, lost), 0.0);
}

TEST(RayMapping, GradedFilterLimits)
{
  using flowimaging::GradedFilterWeightOfDisplacement;
  const double h = 1e-3;
  for (double r : { h, 2.0 * h, 0.5 * h })
  {
    EXPECT_DOUBLE_EQ(GradedFilterWeightOfDisplacement(0.0, r, h), 1.0);
    EXPECT_EQ(GradedFilterWeightOfDisplacement(-0.5 * (r + h), r, h), 0.0);
    EXPECT_EQ(GradedFilterWeightOfDisplacement(-10.0 * h, r, h), 0.0);
    EXPECT_DOUBLE_EQ(GradedFilterWeightOfDisplacement(0.5 * (r + h), r, h), 2.0);
    EXPECT_DOUBLE_EQ(GradedFilterWeightOfDisplacement(10.0 * h, r, h), 2.0);
    // Antisymmetry, and the independent quadrature of the ramp over the strip.
    for (double d = -1.3 * h; d <= 1.3 * h; d += 0.0731 * h)
    {
      const double wd = GradedFilterWeightOfDisplacement(d, r, h);
      EXPECT_NEAR(wd + GradedFilterWeightOfDisplacement(-d, r, h), 2.0, 1e-12);
      const int n = 20000;
      double tau = 0.0;
      for (int p = 0; p < n; ++p)
      {
        const double x = d - 0.5 * h + (p + 0.5) * h / n;
        tau += std::clamp(0.5 + x / r, 0.0, 1.0) / n;
      }
      EXPECT_NEAR(wd, 2.0 * tau, 1e-7) << "d / h = " << d / h << ", r / h = " << r / h;
    }
  }
  // r = h: w = 1 + 2 d / h - d^2 / h^2 for 0 <= d <= h.
  for (double d : { 0.1e-3, 0.4e-3, 0.9e-3 })
  {
    EXPECT_NEAR(
      GradedFilterWeightOfDisplacement(d, h, h), 1.0 + 2.0 * d / h - d * d / (h * h), 1e-12);
  }
  // r = 2 h: linear while the strip lies on the ramp, |d| <= (r - h) / 2.
  EXPECT_NEAR(GradedFilterWeightOfDisplacement(0.4e-3, 2e-3, h), 1.0 + 2.0 * 0.4e-3 / 2e-3, 1e-12);
  // Point source: 2 clamp(1/2 + d / r, 0, 1).
  EXPECT_NEAR(GradedFilterWeightOfDisplacement(0.3e-3, 1e-3, 0.0), 1.6, 1e-12);
  // Through the optics.
  OpticsSettings o;
  o.FocalLength = 1.0;
  o.SourceImageHeight = h;
  const double ray[3] = { 0.25e-3, 0.0, -1.0 };
  EXPECT_NEAR(flowimaging::GradedFilterWeight(o, 2e-3, ray), 1.25, 1e-12);
}

TEST(RayMapping, RainbowColours)
{
  double rgb[3];
  const double expected[6][3] = { { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 }, { 0, 1, 1 }, { 0, 0, 1 },
    { 1, 0, 1 } };
  const double radius = 2e-3;
  for (int k = 0; k < 6; ++k)
  {
    const double angle = k * kPi / 3.0;
    // Beyond the filter's radius: saturation 1.
    flowimaging::RainbowColour(3e-3 * std::cos(angle), 3e-3 * std::sin(angle), radius, rgb);
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_NEAR(rgb[c], expected[k][c], 1e-12) << "direction " << 60 * k << " channel " << c;
    }
  }
  // Undisturbed: white; half the radius towards +s: half-saturated red.
  flowimaging::RainbowColour(0.0, 0.0, radius, rgb);
  EXPECT_EQ(rgb[0], 1.0);
  EXPECT_EQ(rgb[1], 1.0);
  EXPECT_EQ(rgb[2], 1.0);
  flowimaging::RainbowColour(1e-3, 0.0, radius, rgb);
  EXPECT_NEAR(rgb[0], 1.0, 1e-15);
  EXPECT_NEAR(rgb[1], 0.5, 1e-15);
  EXPECT_NEAR(rgb[2], 0.5, 1e-15);
  // Continuous around the circle (including across 360 -> 0): steps of 0.1 degree move no
  // channel by more than 0.1 / 60 (+ rounding).
  double previous[3];
  flowimaging::RainbowColour(std::cos(-1e-3), std::sin(-1e-3), 0.5, previous);
  for (int step = 0; step <= 3600; ++step)
  {
    const double angle = step * kPi / 1800.0;
    flowimaging::RainbowColour(std::cos(angle), std::sin(angle), 0.5, rgb);
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_LE(std::fabs(rgb[c] - previous[c]), 0.1 / 60.0 + 1e-9);
      previous[c] = rgb[c];
    }
  }
  // Through the optics: f tan(eps) along +t is green-ish (hue 90: (0.5, 1, 0)).
  const double ray[3] = { 0.0, 1e-2, -1.0 };
  flowimaging::ColourSchlierenRGB(1.0, 5e-3, ray, rgb);
  EXPECT_NEAR(rgb[0], 0.5, 1e-12);
  EXPECT_NEAR(rgb[1], 1.0, 1e-12);
  EXPECT_NEAR(rgb[2], 0.0, 1e-12);
  // HSV corner cases: hue modulo 360.
  double a[3], b[3];
  flowimaging::HSVToRGB(-30.0, 0.7, 0.9, a);
  flowimaging::HSVToRGB(330.0, 0.7, 0.9, b);
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_NEAR(a[c], b[c], 1e-14);
  }
}

TEST(RayMapping, RainbowLegend)
{
  const int n = 33;
  std::vector<double> rgb(3 * n * n);
  flowimaging::RainbowLegend(n, rgb.data());
  const int c = (n - 1) / 2;
  auto at = [&](int i, int j, int k) { return rgb[3 * (j * n + i) + k]; };
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_EQ(at(c, c, k), 1.0);   // centre white
    EXPECT_EQ(at(0, 0, k), 0.0);   // corner outside the disc: black
  }
  // Right edge red, top edge (row n - 1, +t) hue 90, left cyan, bottom hue 270.
  EXPECT_GT(at(n - 1, c, 0), 0.99);
  EXPECT_LT(at(n - 1, c, 1), 0.05);
  EXPECT_LT(at(0, c, 0), 0.05);
  EXPECT_GT(at(0, c, 1), 0.99);
  EXPECT_GT(at(0, c, 2), 0.99);
  EXPECT_GT(at(c, n - 1, 1), 0.99);
  EXPECT_LT(at(c, n - 1, 2), 0.05);
  EXPECT_GT(at(c, 0, 2), 0.99);
}

TEST(RayMapping, ColourImageBySplattingChannels)
{
  // A uniform deflection towards +t (hue 90) on a shifted lattice: the splatted colour
  // image is that colour wherever the beam lands whole.
  Lattice l(1.0, 1.0, 8, 8, 1, Identity);
  const double ray[3] = { 0.0, 1e-2, -1.0 };
  double rgb[3];
  flowimaging::ColourSchlierenRGB(1.0, 5e-3, ray, rgb);
  std::vector<std::vector<double>> w(3, std::vector<double>(l.X.size()));
  for (int c = 0; c < 3; ++c)
  {
    std::fill(w[c].begin(), w[c].end(), rgb[c]);
  }
  const double* weights[3] = { w[0].data(), w[1].data(), w[2].data() };
  IrradianceSplatter splatter(l.L, 3, weights, l.W, l.H, l.Nx, l.Ny);
  std::vector<std::vector<double>> images(3, std::vector<double>(64, 0.0));
  double* out[3] = { images[0].data(), images[1].data(), images[2].data() };
  splatter.SplatChannelTasks(0, splatter.GetNumberOfTasks(), out);
  for (int c = 0; c < 3; ++c)
  {
    for (double v : images[c])
    {
      EXPECT_NEAR(v, rgb[c], 1e-13);
    }
  }
}

// ---- Background-oriented schlieren --------------------------------------------------------------

TEST(RayMapping, BackgroundPatternStatistics)
{
  const double d = 1e-3;
  const double coverage = 0.3; // rho A_d
  const double rho = coverage / (kPi * d * d / 8.0);
  const BackgroundPattern pattern(42, d, rho);
  std::string error;
  ASSERT_TRUE(pattern.Validate(&error)) << error;
  EXPECT_DOUBLE_EQ(pattern.GetCellSize(), 1.5 * d);
  // Dots per cell: Poisson(m), m = rho L_c^2: mean and empty fraction within 5 sigma.
  const double m = rho * pattern.GetCellSize() * pattern.GetCellSize();
  const int cells = 200;
  double count = 0.0, empty = 0.0;
  for (int j = -cells / 2; j < cells / 2; ++j)
  {
    for (int i = -cells / 2; i < cells / 2; ++i)
    {
      const int n = pattern.DotsInCell(i, j);
      count += n;
      empty += n == 0 ? 1.0 : 0.0;
    }
  }
  const double nc = double(cells) * cells;
  EXPECT_NEAR(count / nc, m, 5.0 * std::sqrt(m / nc));
  const double p0 = std::exp(-m);
  EXPECT_NEAR(empty / nc, p0, 5.0 * std::sqrt(p0 * (1.0 - p0) / nc));
  // Mean of the unclipped sum over a square of side 150 D on a D/4 grid: rho A_d (1 - e^-18);
  // the standard deviation of an area mean of this shot noise is sqrt(rho / area) A_d
  // (Campbell's theorem, the square much larger than a dot).
  const double side = 150.0 * d, step = 0.25 * d;
  const int n = static_cast<int>(side / step);
  double sum = 0.0, clipped = 0.0;
  for (int j = 0; j < n; ++j)
  {
    for (int i = 0; i < n; ++i)
    {
      const double p = -0.37 * side + (i + 0.5) * step, q = 0.11 * side + (j + 0.5) * step;
      sum += pattern.Sum(p, q);
      clipped += pattern.Value(p, q);
    }
  }
  const double mean = sum / (double(n) * n);
  const double sigma = std::sqrt(rho) * pattern.GetDotArea() / side;
  EXPECT_NEAR(mean, coverage * (1.0 - std::exp(-18.0)), 5.0 * sigma);
  EXPECT_LE(clipped, sum);
  EXPECT_GT(clipped / (double(n) * n), 0.5 * coverage);
  // A dot's peak is 1 and its value at r = D / 2 is e^-2.
  const BackgroundPattern sparse(9, d, 1.0 / (100.0 * d * d));
  double cp = 0.0, cq = 0.0;
  bool found = false;
  for (int i = 0; i < 400 && !found; ++i)
  {
    int neighbours = 0;
    for (int dj = -1; dj <= 1; ++dj)
    {
      for (int di = -1; di <= 1; ++di)
      {
        neighbours += (di || dj) ? sparse.DotsInCell(i + di, dj) : 0;
      }
    }
    if (sparse.DotsInCell(i, 0) == 1 && neighbours == 0)
    {
      sparse.DotCentre(i, 0, 0, &cp, &cq);
      found = true;
    }
  }
  ASSERT_TRUE(found);
  EXPECT_NEAR(sparse.Sum(cp, cq), 1.0, 1e-15);
  EXPECT_NEAR(sparse.Sum(cp + 0.5 * d, cq), std::exp(-2.0), 1e-15);
}

TEST(RayMapping, BackgroundPatternIsDeterministic)
{
  const double d = 2e-3;
  const BackgroundPattern a(123, d, 0.4 / (kPi * d * d / 8.0));
  const BackgroundPattern b(123, d, 0.4 / (kPi * d * d / 8.0));
  const BackgroundPattern other(124, d, 0.4 / (kPi * d * d / 8.0));
  const int n = 2000;
  std::vector<double> forward(n), reverse(n), threaded(n);
  auto point = [&](int r, double* p, double* q) {
    *p = -0.1 + 0.2 * std::fmod(0.6180339887 * r, 1.0);
    *q = -0.1 + 0.2 * std::fmod(0.7548776662 * r, 1.0);
  };
  for (int r = 0; r < n; ++r)
  {
    double p, q;
    point(r, &p, &q);
    forward[r] = a.Value(p, q);
  }
  for (int r = n - 1; r >= 0; --r)
  {
    double p, q;
    point(r, &p, &q);
    reverse[r] = b.Value(p, q);
  }
  std::thread th([&] {
    for (int r = 0; r < n; r += 2)
    {
      double p, q;
      point(r, &p, &q);
      threaded[r] = a.Value(p, q);
    }
  });
  for (int r = 1; r < n; r += 2)
  {
    double p, q;
    point(r, &p, &q);
    threaded[r] = a.Value(p, q);
  }
  th.join();
  EXPECT_EQ(std::memcmp(forward.data(), reverse.data(), n * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(forward.data(), threaded.data(), n * sizeof(double)), 0);
  int differ = 0;
  for (int r = 0; r < n; ++r)
  {
    double p, q;
    point(r, &p, &q);
    differ += other.Value(p, q) != forward[r] ? 1 : 0;
  }
  EXPECT_GT(differ, n / 4);
  // A sub-window rendered alone equals that part of the whole image.
  BOSGeometry g;
  const int nx = 40, ny = 30, k = 2;
  const double w = 0.04, h = 0.03;
  std::vector<double> p(nx * k * ny * k), q(p.size()), whole(nx * ny);
  flowimaging::BOSBackgroundPositions(g, w, h, nx, ny, k, nullptr, nullptr, p.data(), q.data());
  flowimaging::RenderBackground(a, nx, ny, k, p.data(), q.data(), whole.data());
  // Pixels (10..19, 5..14) as a 10 x 10 image of their own samples.
  std::vector<double> sp, sq, part(100);
  for (int b2 = 5 * k; b2 < 15 * k; ++b2)
  {
    for (int a2 = 10 * k; a2 < 20 * k; ++a2)
    {
      sp.push_back(p[b2 * nx * k + a2]);
      sq.push_back(q[b2 * nx * k + a2]);
    }
  }
  flowimaging::RenderBackground(a, 10, 10, k, sp.data(), sq.data(), part.data());
  for (int j = 0; j < 10; ++j)
  {
    for (int i = 0; i < 10; ++i)
    {
      EXPECT_EQ(part[j * 10 + i], whole[(j + 5) * nx + i + 10]);
    }
  }
}

TEST(RayMapping, BOSDisplacement)
{
  BOSGeometry g;
  g.ObjectDistance = 2.0;     // Z_A
  g.BackgroundDistance = 1.0; // Z_D
  g.FocalLength = 0.1;
  std::string error;
  ASSERT_TRUE(g.Validate(&error)) << error;
  EXPECT_DOUBLE_EQ(g.BackgroundMagnification(), 2.0 / 3.0);
  const double eps = 1e-3;
  EXPECT_NEAR(g.ObjectPlaneDisplacement(eps), -(2.0 / 3.0) * std::tan(eps), 1e-18);
  // The sensor relation f Z_D eps / (Z_A + Z_D - f) is the object-plane displacement times
  // the object plane's magnification b / Z_A, b = f (Z_A + Z_D) / (Z_A + Z_D - f).
  const double b = 0.1 * 3.0 / (3.0 - 0.1);
  EXPECT_NEAR(g.SensorDisplacement(eps), g.ObjectPlaneDisplacement(eps) * b / 2.0, 1e-18);
  EXPECT_NEAR(g.SensorDisplacement(eps), -0.1 * 1.0 * std::tan(eps) / 2.9, 1e-18);
  const double es[2] = { eps, -2.0 * eps }, et[2] = { 0.0, 0.5 * eps };
  double di[2], dj[2];
  flowimaging::BOSDisplacementPixels(g, 1e-4, 2e-4, 2, es, et, di, dj);
  EXPECT_NEAR(di[0], -(2.0 / 3.0) * std::tan(eps) / 1e-4, 1e-12);
  EXPECT_NEAR(di[1], (2.0 / 3.0) * std::tan(2.0 * eps) / 1e-4, 1e-12);
  EXPECT_EQ(dj[0], 0.0);
  EXPECT_NEAR(dj[1], -(2.0 / 3.0) * std::tan(0.5 * eps) / 2e-4, 1e-12);
  BOSGeometry bad = g;
  bad.FocalLength = 3.5;
  EXPECT_FALSE(bad.Validate(&error));
}

TEST(RayMapping, BOSUniformDeflectionShiftsThePattern)
{
  BOSGeometry g;
  g.ObjectDistance = 1.5;
  g.BackgroundDistance = 0.5;
  const double d = 0.4e-3;
  const BackgroundPattern pattern(2024, d, 0.5 / (kPi * d * d / 8.0));
  const int nx = 48, ny = 36, k = 3;
  const double w = 0.024, h = 0.018, dx = w / nx, dy = h / ny;
  const std::size_t samples = std::size_t(nx) * k * ny * k;
  std::vector<double> p(samples), q(samples), reference(nx * ny), distorted(nx * ny);
  flowimaging::BOSBackgroundPositions(g, w, h, nx, ny, k, nullptr, nullptr, p.data(), q.data());
  flowimaging::RenderBackground(pattern, nx, ny, k, p.data(), q.data(), reference.data());
  // A deflection that moves the pattern by exactly -3 pixels along s and +2 along t.
  const double m = g.BackgroundMagnification(), zd = g.BackgroundDistance;
  const double epsS = std::atan(3.0 * dx / (m * zd)), epsT = std::atan(-2.0 * dy / (m * zd));
  double di, dj;
  flowimaging::BOSDisplacementPixels(g, dx, dy, 1, &epsS, &epsT, &di, &dj);
  EXPECT_NEAR(di, -3.0, 1e-12);
  EXPECT_NEAR(dj, 2.0, 1e-12);
  std::vector<double> es(samples, epsS), et(samples, epsT);
  flowimaging::BOSBackgroundPositions(g, w, h, nx, ny, k, es.data(), et.data(), p.data(), q.data());
  flowimaging::RenderBackground(pattern, nx, ny, k, p.data(), q.data(), distorted.data());
  // D(x) = R(x - Delta): distorted pixel (i, j) = reference pixel (i + 3, j - 2).
  double worst = 0.0, contrast = 0.0;
  for (int j = 2; j < ny; ++j)
  {
    for (int i = 0; i + 3 < nx; ++i)
    {
      worst = std::max(worst, std::fabs(distorted[j * nx + i] - reference[(j - 2) * nx + i + 3]));
      contrast = std::max(contrast, std::fabs(distorted[j * nx + i] - reference[j * nx + i]));
    }
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_GT(contrast, 0.1); // the shift is visible
  // A non-integer displacement: the distorted image equals the pattern rendered at the
  // shifted sample points (x - Delta) / M.
  const double e2 = 0.37 * dx / (m * zd);
  std::vector<double> es2(samples, e2);
  flowimaging::BOSBackgroundPositions(g, w, h, nx, ny, k, es2.data(), nullptr, p.data(), q.data());
  flowimaging::RenderBackground(pattern, nx, ny, k, p.data(), q.data(), distorted.data());
  const double delta = g.ObjectPlaneDisplacement(e2);
  for (int b = 0; b < ny * k; ++b)
  {
    for (int a = 0; a < nx * k; ++a)
    {
      const double s = -0.5 * w + (a + 0.5) * w / (nx * k), t = -0.5 * h + (b + 0.5) * h / (ny * k);
      p[b * nx * k + a] = (s - delta) / m;
      q[b * nx * k + a] = t / m;
    }
  }
  std::vector<double> shifted(nx * ny);
  flowimaging::RenderBackground(pattern, nx, ny, k, p.data(), q.data(), shifted.data());
  for (int r = 0; r < nx * ny; ++r)
  {
    EXPECT_NEAR(distorted[r], shifted[r], 1e-9);
  }
}

// The camera's aperture: the blur disc of a lens focused on the background, the sunflower
// offsets filling it (mean 0 to O(1/n), mean square radius that of the disc), and the
// aperture's image of a linear deflection field: the mean of a linear function over a
// disc centred on x is its value at x, so away from the border the displacement equals
// the pinhole's, while the brightness (a nonlinear function of the position) does not.
TEST(RayMapping, ApertureAveragesTheDeflectionOverItsDisc)
{
  flowimaging::BOSGeometry g;
  g.ObjectDistance = 1.5;
  g.BackgroundDistance = 0.6;
  g.FocalLength = 0.1;
  EXPECT_DOUBLE_EQ(flowimaging::ApertureBlurDiameter(g, 2.0), 0.05 * 0.6 / 2.1);
  EXPECT_EQ(flowimaging::ApertureBlurDiameter(g, 0.0), 0.0);
  constexpr int n = 32;
  double ds[n], dt[n];
  const double c = 0.4;
  flowimaging::ApertureOffsets(n, c, ds, dt);
  double ms = 0, mt = 0, r2 = 0, rmax = 0;
  for (int i = 0; i < n; ++i)
  {
    ms += ds[i] / n;
    mt += dt[i] / n;
    r2 += (ds[i] * ds[i] + dt[i] * dt[i]) / n;
    rmax = std::max(rmax, std::hypot(ds[i], dt[i]));
  }
  EXPECT_LT(std::hypot(ms, mt), 0.5 * c / n); // O(1/n) of the radius
  EXPECT_NEAR(r2, 0.25 * c * c / 2.0, 1e-12);
  EXPECT_LE(rmax, 0.5 * c);
  // eps linear in s and t over a 24 x 20 grid of rays on a 1.2 x 1.0 image.
  const int nx = 24, ny = 20;
  const double w = 1.2, h = 1.0;
  std::vector<double> es(nx * ny), et(nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
    {
      const double s = -0.5 * w + (i + 0.5) * w / nx, t = -0.5 * h + (j + 0.5) * h / ny;
      es[j * nx + i] = 1e-3 * (0.3 + 0.5 * s - 0.2 * t);
      et[j * nx + i] = 1e-3 * (-0.1 + 0.4 * t + 0.1 * s);
    }
  const flowimaging::BackgroundPattern pattern(5, 0.02, 4.0 / (3.14159 * 0.0004));
  std::vector<double> image(nx * ny), di(nx * ny), dj(nx * ny);
  flowimaging::ApertureOffsets(n, 0.1, ds, dt);
  flowimaging::RenderApertureBackground(g, pattern, w, h, nx, ny, es.data(), et.data(), n, ds,
    dt, w / nx, h / ny, 0, ny, image.data(), di.data(), dj.data());
  std::vector<double> pinI(nx * ny), pinJ(nx * ny);
  flowimaging::BOSDisplacementPixels(g, w / nx, h / ny, nx * ny, es.data(), et.data(),
    pinI.data(), pinJ.data());
  // tan(eps) is linear to 1e-9 relative at eps ~ 1e-3; the spiral's mean offset adds the
  // field's slope times O(c / n).
  double worst = 0, scale = 0;
  for (int j = 2; j < ny - 2; ++j)
    for (int i = 2; i < nx - 2; ++i)
    {
      const int p = j * nx + i;
      worst = std::max({ worst, std::fabs(di[p] - pinI[p]), std::fabs(dj[p] - pinJ[p]) });
      scale = std::max({ scale, std::fabs(pinI[p]), std::fabs(pinJ[p]) });
    }
  EXPECT_LT(worst, 2e-3 * scale);
  // A pinhole-sized aperture (one offset at the centre) is the pinhole.
  const double zero = 0.0;
  flowimaging::RenderApertureBackground(g, pattern, w, h, nx, ny, es.data(), et.data(), 1, &zero,
    &zero, w / nx, h / ny, 0, ny, image.data(), di.data(), dj.data());
  for (int p = 0; p < nx * ny; ++p)
  {
    EXPECT_NEAR(di[p], pinI[p], 1e-12 * scale);
    EXPECT_NEAR(dj[p], pinJ[p], 1e-12 * scale);
  }
}

// A picture as the background: the bilinear sampler is exact on a picture linear in its
// pixel indices (between the outer pixels' centres), repeats the border pixels in the
// outer half pixel, returns every pixel's value at its centre, and is black outside the
// picture's rectangle, at non-finite points and for an invalid picture.
TEST(RayMapping, BackgroundImageSamplerIsBilinear)
{
  const int w = 7, h = 5;
  const double sp = 2.0, sq = 1.2;
  const double a = 0.1, bi = 0.09, bj = 0.07; // value(i, j) = a + bi i + bj j
  std::vector<double> ramp(w * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      ramp[j * w + i] = a + bi * i + bj * j;
  const auto u = [&](double p) { return (p + 0.5 * sp) * w / sp - 0.5; };
  const auto v = [&](double q) { return (q + 0.5 * sq) * h / sq - 0.5; };
  const auto linear = [&](double p, double q) {
    const double uu = std::min(std::max(u(p), 0.0), double(w - 1));
    const double vv = std::min(std::max(v(q), 0.0), double(h - 1));
    return a + bi * uu + bj * vv;
  };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> P(-0.5 * sp, 0.5 * sp), Q(-0.5 * sq, 0.5 * sq);
  double worst = 0.0;
  int interior = 0;
  for (int n = 0; n < 20000; ++n)
  {
    const double p = P(rng), q = Q(rng);
    interior += u(p) > 0 && u(p) < w - 1 && v(q) > 0 && v(q) < h - 1;
    const double got = flowimaging::SampleBackgroundImage(w, h, ramp.data(), sp, sq, p, q);
    worst = std::max(worst, std::fabs(got - linear(p, q)));
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_GT(interior, 10000); // most points between the centres, the rest in the border
  // The rectangle's corners belong to it (the clamped corner pixels); just beyond, black.
  const double corner = a + bi * (w - 1) + bj * (h - 1);
  EXPECT_NEAR(flowimaging::SampleBackgroundImage(w, h, ramp.data(), sp, sq, 0.5 * sp, 0.5 * sq),
    corner, 1e-15);
  EXPECT_NEAR(flowimaging::SampleBackgroundImage(w, h, ramp.data(), sp, sq, -0.5 * sp, -0.5 * sq),
    a, 1e-15);
  const double beyond = 1.0 + 1e-12;
  for (double p : { -0.5 * sp * beyond, 0.5 * sp * beyond, 10.0 })
    EXPECT_EQ(flowimaging::SampleBackgroundImage(w, h, ramp.data(), sp, sq, p, 0.0), 0.0);
  for (double q : { -0.5 * sq * beyond, 0.5 * sq * beyond, -3.0 })
    EXPECT_EQ(flowimaging::SampleBackgroundImage(w, h, ramp.data(), sp, sq, 0.0, q), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(flowimaging::SampleBackgroundImage(w, h, ramp.data(), sp, sq, nan, 0.0), 0.0);
  EXPECT_EQ(flowimaging::SampleBackgroundImage(w, h, ramp.data(), sp, sq, 0.0, inf), 0.0);
  // Any picture: its values at the pixel centres, and the mean of the four neighbours at
  // the middle of four centres.
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<double> noise(w * h);
  for (double& x : noise)
    x = U(rng);
  const double dp = sp / w, dq = sq / h;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
    {
      const double p = -0.5 * sp + (i + 0.5) * dp, q = -0.5 * sq + (j + 0.5) * dq;
      EXPECT_NEAR(flowimaging::SampleBackgroundImage(w, h, noise.data(), sp, sq, p, q),
        noise[j * w + i], 1e-15);
      if (i + 1 < w && j + 1 < h)
      {
        const double mean = 0.25 *
          (noise[j * w + i] + noise[j * w + i + 1] + noise[(j + 1) * w + i] +
            noise[(j + 1) * w + i + 1]);
        EXPECT_NEAR(flowimaging::SampleBackgroundImage(
                      w, h, noise.data(), sp, sq, p + 0.5 * dp, q + 0.5 * dq),
          mean, 1e-15);
      }
    }
  // Row 0 is the bottom: the picture's lowest q.
  EXPECT_NEAR(flowimaging::SampleBackgroundImage(w, h, noise.data(), sp, sq, -0.5 * sp + 0.5 * dp,
                -0.5 * sq + 0.25 * dq),
    noise[0], 1e-15);
  // One pixel: uniform over its rectangle.
  const double one = 0.625;
  EXPECT_EQ(flowimaging::SampleBackgroundImage(1, 1, &one, sp, sq, 0.3, -0.2), one);
  // Invalid pictures are black and refused.
  EXPECT_EQ(flowimaging::SampleBackgroundImage(w, h, nullptr, sp, sq, 0.0, 0.0), 0.0);
  EXPECT_EQ(flowimaging::SampleBackgroundImage(w, h, ramp.data(), 0.0, sq, 0.0, 0.0), 0.0);
  EXPECT_EQ(flowimaging::SampleBackgroundImage(0, h, ramp.data(), sp, sq, 0.0, 0.0), 0.0);
  std::string error;
  EXPECT_TRUE(flowimaging::BackgroundImage(w, h, ramp.data(), sp, sq).Validate(&error));
  EXPECT_FALSE(flowimaging::BackgroundImage(w, h, ramp.data(), -1.0, sq).Validate(&error));
  EXPECT_FALSE(flowimaging::BackgroundImage(w, h, ramp.data(), sp, inf).Validate(&error));
  EXPECT_FALSE(flowimaging::BackgroundImage(0, h, ramp.data(), sp, sq).Validate(&error));
  EXPECT_FALSE(flowimaging::BackgroundImage(w, h, nullptr, sp, sq).Validate(&error));
  EXPECT_FALSE(error.empty());
}

// BOS over a picture linear along p, B = B0 + beta p on the picture: the distorted image
// minus the reference is beta Z_D tan(eps) exactly (P = x / M + Z_D tan(eps)), with the
// pinhole and through the aperture (the disc's mean of tan(eps)), and a pixel is the mean
// of its k x k samples.
TEST(RayMapping, BackgroundImageShowsTheDisplacement)
{
  BOSGeometry g;
  g.ObjectDistance = 1.5;
  g.BackgroundDistance = 0.6;
  g.FocalLength = 0.1;
  const int w = 64, h = 3;
  const double sp = 4.0, sq = 3.0;
  std::vector<double> ramp(w * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      ramp[j * w + i] = double(i) / (w - 1);
  const double beta = (w / sp) / (w - 1); // per unit length of the background plane
  const flowimaging::BackgroundImage picture(w, h, ramp.data(), sp, sq);
  const int nx = 20, ny = 16, k = 2;
  const double width = 1.6, height = 1.2;
  const std::size_t samples = std::size_t(nx) * k * ny * k;
  std::vector<double> p(samples), q(samples), reference(nx * ny), distorted(nx * ny);
  flowimaging::BOSBackgroundPositions(
    g, width, height, nx, ny, k, nullptr, nullptr, p.data(), q.data());
  flowimaging::RenderBackground(picture, nx, ny, k, p.data(), q.data(), reference.data());
  const double m = g.BackgroundMagnification();
  // The reference: the ramp at the pixel centre's x / M (the mean of the samples of a
  // linear function), all inside the picture's linear part.
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
    {
      const double s = -0.5 * width + (i + 0.5) * width / nx;
      const double expected = ((s / m + 0.5 * sp) * w / sp - 0.5) / (w - 1);
      EXPECT_NEAR(reference[j * nx + i], expected, 1e-14);
    }
  std::vector<double> es(samples), et(samples);
  for (std::size_t r = 0; r < samples; ++r)
  {
    es[r] = 1e-3 * std::sin(0.37 * double(r));
    et[r] = 2e-3 * std::cos(0.11 * double(r));
  }
  flowimaging::BOSBackgroundPositions(
    g, width, height, nx, ny, k, es.data(), et.data(), p.data(), q.data());
  flowimaging::RenderBackground(picture, nx, ny, k, p.data(), q.data(), distorted.data());
  const std::size_t ns = std::size_t(nx) * k;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
    {
      double mean = 0.0;
      for (int b = 0; b < k; ++b)
        for (int a = 0; a < k; ++a)
          mean += std::tan(es[(std::size_t(k) * j + b) * ns + std::size_t(k) * i + a]) / (k * k);
      EXPECT_NEAR(distorted[j * nx + i] - reference[j * nx + i],
        beta * g.BackgroundDistance * mean, 1e-14);
    }
  // Through the aperture, on the pixel grid (k = 1): the disc's mean of tan(eps), which is
  // what the displacement (di) holds, -M Z_D mean(tan eps) / pixel.
  std::vector<double> e1(nx * ny), z(nx * ny, 0.0), image(nx * ny), di(nx * ny), dj(nx * ny);
  for (int r = 0; r < nx * ny; ++r)
    e1[r] = 1e-3 * std::sin(0.5 * r) + 4e-4;
  constexpr int n = 32;
  double ds[n], dt[n];
  flowimaging::ApertureOffsets(n, flowimaging::ApertureBlurDiameter(g, 2.0), ds, dt);
  flowimaging::BOSBackgroundPositions(
    g, width, height, nx, ny, 1, nullptr, nullptr, p.data(), q.data());
  flowimaging::RenderBackground(picture, nx, ny, 1, p.data(), q.data(), reference.data());
  flowimaging::RenderApertureBackground(g, picture, width, height, nx, ny, e1.data(), z.data(), n,
    ds, dt, width / nx, height / ny, 0, ny, image.data(), di.data(), dj.data());
  double contrast = 0.0;
  for (int r = 0; r < nx * ny; ++r)
  {
    const double tanMean = -di[r] * (width / nx) / (m * g.BackgroundDistance);
    EXPECT_NEAR(image[r] - reference[r], beta * g.BackgroundDistance * tanMean, 1e-14);
    EXPECT_EQ(dj[r], 0.0);
    contrast = std::max(contrast, std::fabs(image[r] - reference[r]));
  }
  EXPECT_GT(contrast, 1e-5);
}
