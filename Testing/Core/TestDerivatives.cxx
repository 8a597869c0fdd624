// Derivatives: field-space point gradients (structured and unstructured) and image-space
// derivative stencils, against closed forms and convergence rates.
#include "Derivatives.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

using flowimaging::BuildPointNeighbors;
using flowimaging::ImageDerivatives;
using flowimaging::ImageDerivativeRows;
using flowimaging::StructuredGradient;
using flowimaging::UnstructuredGradient;

namespace
{
constexpr double kPi = 3.14159265358979323846;

// A smooth, N-independent curvilinear map of the unit cube (sheared and bent), sampled on
// n[0] x n[1] x n[2] points.
std::vector<double> CurvedGrid(const int n[3], double amplitude)
{
  std::vector<double> x;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        const double a = double(i) / (n[0] - 1), b = double(j) / (n[1] - 1), c = double(k) / (n[2] - 1);
        x.push_back(1.2 * a + 0.3 * b + amplitude * std::sin(kPi * b) * std::cos(c));
        x.push_back(0.9 * b - 0.2 * c + amplitude * std::sin(2 * a + c));
        x.push_back(c + 0.25 * a + amplitude * std::cos(kPi * a) * std::sin(b));
      }
  return x;
}
} // namespace

TEST(Derivatives, StructuredGradientExactForLinearFieldOnWarpedGrid)
{
  const double g[3] = { 1.5, -2.25, 0.75 }, a = 3.0;
  for (const auto& dims : { std::vector<int>{ 9, 8, 7 }, std::vector<int>{ 2, 5, 3 },
         std::vector<int>{ 3, 2, 2 } })
  {
    const int n[3] = { dims[0], dims[1], dims[2] };
    const std::vector<double> x = CurvedGrid(n, 0.15);
    const std::int64_t np = std::int64_t(x.size() / 3);
    // Values interleaved: stride 3, the field at offset 1, garbage elsewhere.
    std::vector<double> values(3 * np, 1e30);
    for (std::int64_t p = 0; p < np; ++p)
      values[3 * p + 1] = a + g[0] * x[3 * p] + g[1] * x[3 * p + 1] + g[2] * x[3 * p + 2];
    // Output with stride 5 at offset 2: the other slots must stay untouched.
    std::vector<double> grad(5 * np, -7.0);
    EXPECT_EQ(StructuredGradient(n, x.data(), values.data(), 3, 1, grad.data(), 5, 2), 0);
    for (std::int64_t p = 0; p < np; ++p)
    {
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(grad[5 * p + 2 + c], g[c], 1e-12) << "point " << p << " dims " << n[0] << n[1] << n[2];
      EXPECT_EQ(grad[5 * p], -7.0);
      EXPECT_EQ(grad[5 * p + 1], -7.0);
    }
  }
}

TEST(Derivatives, StructuredGradientIsSecondOrder)
{
  // f = sin(2x) cos(y) exp(z/2) on the curved grid; max error over all points (boundary
  // one-sided stencils included) must fall by ~4 per halving of the spacing.
  auto f = [](const double* x) { return std::sin(2 * x[0]) * std::cos(x[1]) * std::exp(0.5 * x[2]); };
  auto grad = [](const double* x, double* g) {
    g[0] = 2 * std::cos(2 * x[0]) * std::cos(x[1]) * std::exp(0.5 * x[2]);
    g[1] = -std::sin(2 * x[0]) * std::sin(x[1]) * std::exp(0.5 * x[2]);
    g[2] = 0.5 * std::sin(2 * x[0]) * std::cos(x[1]) * std::exp(0.5 * x[2]);
  };
  std::vector<double> errors;
  for (int m : { 9, 17, 33 })
  {
    const int n[3] = { m, m, m };
    const std::vector<double> x = CurvedGrid(n, 0.1);
    const std::int64_t np = std::int64_t(x.size() / 3);
    std::vector<double> values(np), out(3 * np);
    for (std::int64_t p = 0; p < np; ++p)
      values[p] = f(&x[3 * p]);
    ASSERT_EQ(StructuredGradient(n, x.data(), values.data(), 1, 0, out.data(), 3, 0), 0);
    double err = 0;
    for (std::int64_t p = 0; p < np; ++p)
    {
      double g[3];
      grad(&x[3 * p], g);
      for (int c = 0; c < 3; ++c)
        err = std::max(err, std::fabs(out[3 * p + c] - g[c]));
    }
    errors.push_back(err);
  }
  EXPECT_LT(errors[0], 0.3);
  for (int k = 0; k + 1 < int(errors.size()); ++k)
  {
    const double ratio = errors[k] / errors[k + 1];
    EXPECT_GT(ratio, 3.3) << "errors " << errors[k] << " -> " << errors[k + 1];
    EXPECT_LT(ratio, 5.0) << "errors " << errors[k] << " -> " << errors[k + 1];
  }
}

TEST(Derivatives, StructuredGradientCollapsedBlockGivesZeroAndCount)
{
  // Two coincident k-planes: every Jacobian is singular.
  const int n[3] = { 3, 4, 2 };
  std::vector<double> x;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 3; ++i)
        x.insert(x.end(), { double(i), 0.5 * j, 0.0 });
  std::vector<double> values(24);
  for (int p = 0; p < 24; ++p)
    values[p] = x[3 * p] + 2 * x[3 * p + 1];
  std::vector<double> grad(72, 5.0);
  EXPECT_EQ(StructuredGradient(n, x.data(), values.data(), 1, 0, grad.data(), 3, 0), 24);
  for (double g : grad)
    EXPECT_EQ(g, 0.0);
}

TEST(Derivatives, StructuredGradientSingularityTestIsScaleAware)
{
  // Tiny (1e-6) cells and strongly stretched (1 x 1e-3 x 1e-3) cells are not collapsed:
  // the gradient of a linear field is still exact.
  const double g[3] = { 2.0, -3.0, 0.5 };
  for (const auto& h : { std::vector<double>{ 1e-6, 1e-6, 1e-6 }, std::vector<double>{ 1.0, 1e-3, 1e-3 },
         std::vector<double>{ 1e-4, 1.0, 1e3 } })
  {
    const int n[3] = { 4, 3, 5 };
    std::vector<double> x, values;
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i)
        {
          const double p[3] = { h[0] * (i + 0.1 * j), h[1] * j, h[2] * (k + 0.2 * i) };
          x.insert(x.end(), p, p + 3);
          values.push_back(g[0] * p[0] + g[1] * p[1] + g[2] * p[2]);
        }
    std::vector<double> grad(x.size());
    EXPECT_EQ(StructuredGradient(n, x.data(), values.data(), 1, 0, grad.data(), 3, 0), 0)
      << h[0] << " " << h[1] << " " << h[2];
    for (std::size_t p = 0; p < grad.size(); ++p)
      EXPECT_NEAR(grad[p], g[p % 3], 1e-8 * std::fabs(g[p % 3]));
  }
}

namespace
{
// Kuhn (Freudenthal) tetrahedra of an m^3-point lattice of spacing h, optionally
// jittered.
struct TetMesh
{
  std::int64_t NumberOfPoints = 0;
  std::vector<double> Points;
  std::vector<std::int64_t> Offsets{ 0 }, Connectivity;
  TetMesh(int m, double h, double jitter, unsigned seed)
  {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    for (int k = 0; k < m; ++k)
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i)
          this->Points.insert(this->Points.end(), { h * i + jitter * h * uni(rng),
            h * j + jitter * h * uni(rng), h * k + jitter * h * uni(rng) });
    this->NumberOfPoints = std::int64_t(m) * m * m;
    const int axes[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
      { 2, 1, 0 } };
    for (int k = 0; k + 1 < m; ++k)
      for (int j = 0; j + 1 < m; ++j)
        for (int i = 0; i + 1 < m; ++i)
        {
          std::int64_t b[8];
          for (int c = 0; c < 8; ++c)
            b[c] = (i + (c & 1)) + std::int64_t(m) * ((j + ((c >> 1) & 1)) + std::int64_t(m) * (k + (c >> 2)));
          for (const auto& a : axes)
          {
            const int b0 = 1 << a[0], b1 = b0 | (1 << a[1]);
            this->Connectivity.insert(this->Connectivity.end(), { b[0], b[b0], b[b1], b[7] });
            this->Offsets.push_back(std::int64_t(this->Connectivity.size()));
          }
        }
  }
  std::int64_t NumberOfCells() const { return std::int64_t(this->Offsets.size()) - 1; }
};
} // namespace

TEST(Derivatives, BuildPointNeighborsByHand)
{
  // Two tets sharing face (1, 2, 3), a triangle (3, 4, 5) and an isolated point 6.
  const std::vector<std::int64_t> offsets = { 0, 4, 8, 11 };
  const std::vector<std::int64_t> conn = { 0, 1, 2, 3, 4, 3, 2, 1, 3, 4, 5 };
  std::vector<std::int64_t> no, nb;
  BuildPointNeighbors(7, 3, offsets.data(), conn.data(), no, nb);
  ASSERT_EQ(no.size(), 8u);
  auto list = [&](int p) { return std::vector<std::int64_t>(nb.begin() + no[p], nb.begin() + no[p + 1]); };
  EXPECT_EQ(list(0), (std::vector<std::int64_t>{ 1, 2, 3 }));
  EXPECT_EQ(list(1), (std::vector<std::int64_t>{ 0, 2, 3, 4 }));
  EXPECT_EQ(list(2), (std::vector<std::int64_t>{ 0, 1, 3, 4 }));
  EXPECT_EQ(list(3), (std::vector<std::int64_t>{ 0, 1, 2, 4, 5 }));
  EXPECT_EQ(list(4), (std::vector<std::int64_t>{ 1, 2, 3, 5 }));
  EXPECT_EQ(list(5), (std::vector<std::int64_t>{ 3, 4 }));
  EXPECT_TRUE(list(6).empty());
}

TEST(Derivatives, UnstructuredGradientExactForLinearFieldOnTetMesh)
{
  const TetMesh mesh(6, 0.2, 0.2, 99);
  std::vector<std::int64_t> no, nb;
  BuildPointNeighbors(mesh.NumberOfPoints, mesh.NumberOfCells(), mesh.Offsets.data(),
    mesh.Connectivity.data(), no, nb);
  const double g[3] = { -0.5, 2.0, 1.25 };
  std::vector<double> values(2 * mesh.NumberOfPoints, -1e20);
  for (std::int64_t p = 0; p < mesh.NumberOfPoints; ++p)
  {
    const double* x = &mesh.Points[3 * p];
    values[2 * p] = 4.0 + g[0] * x[0] + g[1] * x[1] + g[2] * x[2];
  }
  std::vector<double> grad(4 * mesh.NumberOfPoints, 9.0);
  EXPECT_EQ(UnstructuredGradient(mesh.NumberOfPoints, mesh.Points.data(), values.data(), 2, 0,
              no.data(), nb.data(), grad.data(), 4, 1),
    0);
  for (std::int64_t p = 0; p < mesh.NumberOfPoints; ++p)
  {
    EXPECT_EQ(grad[4 * p], 9.0);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(grad[4 * p + 1 + c], g[c], 1e-11) << "point " << p;
  }
}

TEST(Derivatives, UnstructuredGradientExactForQuadraticOnSymmetricStencil)
{
  // The Kuhn lattice's neighbourhood of an interior point is centrally symmetric
  // (+-e_i, +-(e_i + e_j), +-(1,1,1)), so the weighted least-squares gradient of a
  // quadratic is exact there.
  const double h = 0.25;
  const int m = 5;
  const TetMesh mesh(m, h, 0.0, 1);
  std::vector<std::int64_t> no, nb;
  BuildPointNeighbors(mesh.NumberOfPoints, mesh.NumberOfCells(), mesh.Offsets.data(),
    mesh.Connectivity.data(), no, nb);
  auto f = [](const double* x) {
    return 1 + x[0] - 2 * x[1] + 3 * x[0] * x[0] - x[1] * x[2] + 2 * x[2] * x[2] + 0.5 * x[0] * x[1];
  };
  std::vector<double> values(mesh.NumberOfPoints), grad(3 * mesh.NumberOfPoints);
  for (std::int64_t p = 0; p < mesh.NumberOfPoints; ++p)
    values[p] = f(&mesh.Points[3 * p]);
  ASSERT_EQ(UnstructuredGradient(mesh.NumberOfPoints, mesh.Points.data(), values.data(), 1, 0,
              no.data(), nb.data(), grad.data(), 3, 0),
    0);
  int interior = 0;
  for (int k = 1; k + 1 < m; ++k)
    for (int j = 1; j + 1 < m; ++j)
      for (int i = 1; i + 1 < m; ++i)
      {
        const std::int64_t p = i + m * (j + m * k);
        EXPECT_EQ(no[p + 1] - no[p], 14); // Freudenthal star
        const double* x = &mesh.Points[3 * p];
        const double exact[3] = { 1 + 6 * x[0] + 0.5 * x[1], -2 - x[2] + 0.5 * x[0], -x[1] + 4 * x[2] };
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(grad[3 * p + c], exact[c], 1e-12) << i << j << k;
        ++interior;
      }
  EXPECT_EQ(interior, 27);
}

TEST(Derivatives, UnstructuredGradientRankDeficientNeighbourhoods)
{
  // Points on a line (2-point cells) and an isolated point: zero gradient, counted.
  const std::vector<double> x = { 0, 0, 0, 1, 1, 0, 2, 2, 0, 5, 5, 5 };
  const std::vector<std::int64_t> offsets = { 0, 2, 4 }, conn = { 0, 1, 1, 2 };
  std::vector<std::int64_t> no, nb;
  BuildPointNeighbors(4, 2, offsets.data(), conn.data(), no, nb);
  const std::vector<double> values = { 0, 1, 2, 3 };
  std::vector<double> grad(12, 8.0);
  EXPECT_EQ(UnstructuredGradient(4, x.data(), values.data(), 1, 0, no.data(), nb.data(),
              grad.data(), 3, 0),
    4);
  for (double g : grad)
    EXPECT_EQ(g, 0.0);
}

TEST(Derivatives, ImageDerivativesExactForQuadratics)
{
  // f = a + b s + c t + d s^2 + e t^2 + g s t on pixel centres s = s0 + i ds, t = t0 + j dt.
  const double a = 0.5, b = -1.0, c = 2.0, d = 1.5, e = -0.75, g = 0.25;
  const double s0 = -0.3, t0 = 0.7;
  for (const auto& size : { std::vector<int>{ 7, 5 }, std::vector<int>{ 3, 4 }, std::vector<int>{ 4, 3 },
         std::vector<int>{ 3, 3 } })
  {
    const int nx = size[0], ny = size[1];
    const double ds = 0.5, dt = 0.25;
    std::vector<double> image(nx * ny), fs(nx * ny), ft(nx * ny), lap(nx * ny);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
      {
        const double s = s0 + i * ds, t = t0 + j * dt;
        image[j * nx + i] = a + b * s + c * t + d * s * s + e * t * t + g * s * t;
      }
    ImageDerivatives(nx, ny, ds, dt, image.data(), fs.data(), ft.data(), lap.data());
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
      {
        const double s = s0 + i * ds, t = t0 + j * dt;
        const int p = j * nx + i;
        EXPECT_NEAR(fs[p], b + 2 * d * s + g * t, 1e-12) << nx << "x" << ny << " " << i << "," << j;
        EXPECT_NEAR(ft[p], c + 2 * e * t + g * s, 1e-12) << nx << "x" << ny << " " << i << "," << j;
        EXPECT_NEAR(lap[p], 2 * d + 2 * e, 1e-11) << nx << "x" << ny << " " << i << "," << j;
      }
  }
}

TEST(Derivatives, ImageDerivativeRowsInBandsAreTheImagesDerivatives)
{
  // A quadratic image made a band of rows at a time (bands at the image's edges, of one
  // row, and across the stencils' reach, stride 1 and 2): each band's rows carry the
  // closed-form derivatives and the very values of the whole image's call.
  const double b = -1.0, c = 2.0, d = 1.5, e = -0.75, g = 0.25;
  const int nx = 9, ny = 7;
  const double ds = 0.5, dt = 0.25;
  std::vector<double> image(nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
    {
      const double s = i * ds, t = j * dt;
      image[j * nx + i] = 0.5 + b * s + c * t + d * s * s + e * t * t + g * s * t;
    }
  for (int stride : { 1, 2 })
  {
    std::vector<double> fs(nx * ny), ft(nx * ny), lap(nx * ny);
    ImageDerivatives(nx, ny, ds, dt, image.data(), fs.data(), ft.data(), lap.data(), stride, stride);
    const int cuts[] = { 0, 2, 3, 7 };
    for (int band = 0; band < 3; ++band)
    {
      const int j0 = cuts[band], j1 = cuts[band + 1];
      std::vector<double> bs((j1 - j0) * nx), bt(bs.size()), bl(bs.size());
      ImageDerivativeRows(nx, ny, ds, dt, image.data(), j0, j1, bs.data(), bt.data(), bl.data(),
        stride, stride);
      for (int j = j0; j < j1; ++j)
        for (int i = 0; i < nx; ++i)
        {
          const int p = j * nx + i, q = (j - j0) * nx + i;
          const double s = i * ds, t = j * dt;
          EXPECT_NEAR(bs[q], b + 2 * d * s + g * t, 1e-12) << stride << " " << i << "," << j;
          EXPECT_NEAR(bt[q], c + 2 * e * t + g * s, 1e-12) << stride << " " << i << "," << j;
          EXPECT_NEAR(bl[q], 2 * d + 2 * e, 1e-11) << stride << " " << i << "," << j;
          EXPECT_EQ(bs[q], fs[p]);
          EXPECT_EQ(bt[q], ft[p]);
          EXPECT_EQ(bl[q], lap[p]);
        }
    }
  }
}

TEST(Derivatives, ImageLaplacianOfRadiusSquaredIsFour)
{
  const int nx = 9, ny = 6;
  const double ds = 0.1, dt = 0.3;
  std::vector<double> image(nx * ny), lap(nx * ny, -1.0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
    {
      const double s = -0.4 + i * ds, t = -0.75 + j * dt;
      image[j * nx + i] = s * s + t * t;
    }
  ImageDerivatives(nx, ny, ds, dt, image.data(), nullptr, nullptr, lap.data());
  for (double l : lap)
    EXPECT_NEAR(l, 4.0, 1e-11);
}

TEST(Derivatives, ImageLaplacianExactForCubics)
{
  // The interior 3-point second difference and the one-sided (2, -5, 4, -1) edge stencil
  // are exact for cubics: lap (s^3 - 2 t^3 + s^2 t) = 6 s - 12 t + 2 t.
  const int nx = 6, ny = 5;
  const double ds = 0.25, dt = 0.5;
  std::vector<double> image(nx * ny), lap(nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
    {
      const double s = 0.1 + i * ds, t = -0.6 + j * dt;
      image[j * nx + i] = s * s * s - 2 * t * t * t + s * s * t;
    }
  ImageDerivatives(nx, ny, ds, dt, image.data(), nullptr, nullptr, lap.data());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
    {
      const double s = 0.1 + i * ds, t = -0.6 + j * dt;
      EXPECT_NEAR(lap[j * nx + i], 6 * s - 12 * t + 2 * t, 1e-11) << i << "," << j;
    }
}

TEST(Derivatives, ImageDerivativesThinImages)
{
  // One pixel along t: no t derivative; two pixels along s: first-order difference
  // (exact for linear), no second derivative along s.
  const double ds = 0.5, dt = 1.0;
  {
    const int nx = 5, ny = 1;
    std::vector<double> image(nx), fs(nx), ft(nx, 3.0), lap(nx);
    for (int i = 0; i < nx; ++i)
      image[i] = (i * ds) * (i * ds);
    ImageDerivatives(nx, ny, ds, dt, image.data(), fs.data(), ft.data(), lap.data());
    for (int i = 0; i < nx; ++i)
    {
      EXPECT_NEAR(fs[i], 2 * i * ds, 1e-12);
      EXPECT_EQ(ft[i], 0.0);
      EXPECT_NEAR(lap[i], 2.0, 1e-12);
    }
  }
  {
    const int nx = 2, ny = 4;
    std::vector<double> image(nx * ny), fs(nx * ny), ft(nx * ny), lap(nx * ny);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        image[j * nx + i] = 3.0 * i * ds - 2.0 * j * dt + (j * dt) * (j * dt);
    ImageDerivatives(nx, ny, ds, dt, image.data(), fs.data(), ft.data(), lap.data());
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
      {
        EXPECT_NEAR(fs[j * nx + i], 3.0, 1e-12);
        EXPECT_NEAR(ft[j * nx + i], -2.0 + 2 * j * dt, 1e-12);
        EXPECT_NEAR(lap[j * nx + i], 2.0, 1e-12);
      }
  }
  {
    const double one = 7.0;
    double fs = 1, ft = 1, lap = 1;
    ImageDerivatives(1, 1, ds, dt, &one, &fs, &ft, &lap);
    EXPECT_EQ(fs, 0.0);
    EXPECT_EQ(ft, 0.0);
    EXPECT_EQ(lap, 0.0);
  }
}

TEST(Derivatives, ImageLaplacianIsSecondOrderForSmoothImages)
{
  // The Gaussian OPD of Documentation/physics.md section 8:
  // lap = OPD (4 r^2 / sigma^4 - 4 / sigma^2).
  const double sigma = 0.3;
  std::vector<double> errors;
  for (int n : { 33, 65, 129 })
  {
    const double h = 2.0 / (n - 1);
    std::vector<double> image(n * n), lap(n * n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const double s = -1 + i * h, t = -1 + j * h;
        image[j * n + i] = std::exp(-(s * s + t * t) / (sigma * sigma));
      }
    ImageDerivatives(n, n, h, h, image.data(), nullptr, nullptr, lap.data());
    double err = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const double s = -1 + i * h, t = -1 + j * h, r2 = s * s + t * t;
        const double exact = image[j * n + i] * (4 * r2 / std::pow(sigma, 4) - 4 / (sigma * sigma));
        err = std::max(err, std::fabs(lap[j * n + i] - exact));
      }
    errors.push_back(err);
  }
  EXPECT_GT(errors[0] / errors[1], 3.3);
  EXPECT_LT(errors[0] / errors[1], 5.0);
  EXPECT_GT(errors[1] / errors[2], 3.3);
  EXPECT_LT(errors[1] / errors[2], 5.0);
}
