#include "Derivatives.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace flowimaging
{
namespace
{
// d/d(index) of samples f(k) = at(k), k in [0, n), at index k, using only samples for
// which ok(m) holds: second-order central, else second-order one-sided, else first-order
// one-sided, else zero. With every sample usable: central inside, second-order one-sided
// at the ends, first-order for n == 2.
template <typename F, typename V>
double IndexDerivative(F at, V ok, int k, int n)
{
  const bool left1 = k >= 1 && ok(k - 1), right1 = k + 1 < n && ok(k + 1);
  if (left1 && right1)
    return 0.5 * (at(k + 1) - at(k - 1));
  if (right1 && k + 2 < n && ok(k + 2))
    return 0.5 * (-3.0 * at(k) + 4.0 * at(k + 1) - at(k + 2));
  if (left1 && k >= 2 && ok(k - 2))
    return 0.5 * (3.0 * at(k) - 4.0 * at(k - 1) + at(k - 2));
  if (right1)
    return at(k + 1) - at(k);
  if (left1)
    return at(k) - at(k - 1);
  return 0.0;
}

template <typename F>
double IndexDerivative(F at, int k, int n)
{
  return IndexDerivative(at, [](int) { return true; }, k, n);
}

// Fourth order: the derivative at k of the quartic through five consecutive samples
// [w, w + 4] holding k, the window as central as the ends allow (w = k - 2 inside), all of
// them usable; else IndexDerivative's second-order stencils. Weights (times 12) for k at
// offset 0 .. 4 of the window:
//   (-25, 48, -36, 16, -3), (-3, -10, 18, -6, 1), (1, -8, 0, 8, -1),
//   (-1, 6, -18, 10, 3), (3, -16, 36, -48, 25).
template <typename F, typename V>
double IndexDerivative4(F at, V ok, int k, int n)
{
  static constexpr double kWeights[5][5] = { { -25, 48, -36, 16, -3 }, { -3, -10, 18, -6, 1 },
    { 1, -8, 0, 8, -1 }, { -1, 6, -18, 10, 3 }, { 3, -16, 36, -48, 25 } };
  if (n < 5)
    return IndexDerivative(at, ok, k, n);
  const int w = std::min(std::max(k - 2, 0), n - 5);
  for (int m = w; m < w + 5; ++m)
    if (!ok(m))
      return IndexDerivative(at, ok, k, n);
  const double* c = kWeights[k - w];
  double sum = 0.0;
  for (int m = 0; m < 5; ++m)
    sum += c[m] * at(w + m);
  return sum / 12.0;
}

// Solve the symmetric or general 3x3 system A x = b by Cramer's rule; false if singular
// relative to the scale of A.
bool Solve3(const double a[3][3], const double b[3], double x[3])
{
  const double c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
  const double c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
  const double c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
  const double det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
  double scale = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    double row = 0.0;
    for (int j = 0; j < 3; ++j)
      row += a[i][j] * a[i][j];
    scale = std::max(scale, row);
  }
  // Relative determinant below ~1e-13 of |A|^3: the system is singular to working accuracy.
  constexpr double relativeSingular = 1e-13;
  if (!(std::fabs(det) > relativeSingular * scale * std::sqrt(scale))) // (|A|^3 = scale^1.5)
    return false;
  const double inv = 1.0 / det;
  const double c10 = a[0][2] * a[2][1] - a[0][1] * a[2][2];
  const double c11 = a[0][0] * a[2][2] - a[0][2] * a[2][0];
  const double c12 = a[0][1] * a[2][0] - a[0][0] * a[2][1];
  const double c20 = a[0][1] * a[1][2] - a[0][2] * a[1][1];
  const double c21 = a[0][2] * a[1][0] - a[0][0] * a[1][2];
  const double c22 = a[0][0] * a[1][1] - a[0][1] * a[1][0];
  // x = adj(A) b / det, adj(A)[i][j] = cofactor[j][i]
  x[0] = (c00 * b[0] + c10 * b[1] + c20 * b[2]) * inv;
  x[1] = (c01 * b[0] + c11 * b[1] + c21 * b[2]) * inv;
  x[2] = (c02 * b[0] + c12 * b[1] + c22 * b[2]) * inv;
  return true;
}

// A point's gradient, the solution of a x = b, written to out[0..2]; zero where the system
// is singular. Returns 1 for a singular system, else 0 (the callers count them).
int StoreGradient(const double a[3][3], const double b[3], double* out)
{
  double g[3];
  const bool solved = Solve3(a, b, g);
  for (int i = 0; i < 3; ++i)
    out[i] = solved ? g[i] : 0.0;
  return solved ? 0 : 1;
}
} // namespace

std::int64_t StructuredGradient(const int dims[3], const double* points, const double* values,
  int stride, int offset, double* grad, int gradStride, int gradOffset,
  const std::uint8_t* pointUsable, int order, const std::uint8_t* secondOrder)
{
  auto derivative = [](bool fourth, auto at, auto ok, int k, int n) {
    return fourth ? IndexDerivative4(at, ok, k, n) : IndexDerivative(at, ok, k, n);
  };
  const std::int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  const std::int64_t step[3] = { 1, nx, nx * ny };
  std::int64_t singular = 0;
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i)
      {
        const std::int64_t p = i + nx * (j + ny * k);
        const std::int64_t idx[3] = { i, j, k };
        const bool fourth = order >= 4 && !(secondOrder && secondOrder[p]);
        // Rows of J^T: (x_xi), (x_eta), (x_zeta); right-hand side (f_xi, f_eta, f_zeta).
        double jt[3][3], rhs[3];
        for (int d = 0; d < 3; ++d)
        {
          const std::int64_t base = p - idx[d] * step[d];
          const int n = dims[d];
          // Coordinates and values take the same stencil (the chain rule needs it).
          auto usable = [&](int m) {
            return !pointUsable || pointUsable[base + m * step[d]] != 0;
          };
          for (int c = 0; c < 3; ++c)
            jt[d][c] = derivative(fourth,
              [&](int m) { return points[3 * (base + m * step[d]) + c]; }, usable, int(idx[d]), n);
          rhs[d] = derivative(fourth,
            [&](int m) { return values[(base + m * step[d]) * stride + offset]; }, usable,
            int(idx[d]), n);
        }
        singular += StoreGradient(jt, rhs, grad + p * gradStride + gradOffset);
      }
  return singular;
}

void BuildPointNeighbors(std::int64_t numberOfPoints, std::int64_t numberOfCells,
  const std::int64_t* offsets, const std::int64_t* connectivity,
  std::vector<std::int64_t>& neighborOffsets, std::vector<std::int64_t>& neighbors)
{
  // Point -> cells, then the union of those cells' points.
  std::vector<std::int64_t> cellOffsets(std::size_t(numberOfPoints) + 1, 0);
  for (std::int64_t c = 0; c < numberOfCells; ++c)
    for (std::int64_t k = offsets[c]; k < offsets[c + 1]; ++k)
      ++cellOffsets[connectivity[k] + 1];
  for (std::int64_t p = 0; p < numberOfPoints; ++p)
    cellOffsets[p + 1] += cellOffsets[p];
  std::vector<std::int64_t> cells(std::size_t(cellOffsets[numberOfPoints]));
  std::vector<std::int64_t> fill(cellOffsets.begin(), cellOffsets.end() - 1);
  for (std::int64_t c = 0; c < numberOfCells; ++c)
    for (std::int64_t k = offsets[c]; k < offsets[c + 1]; ++k)
      cells[fill[connectivity[k]]++] = c;

  neighborOffsets.assign(std::size_t(numberOfPoints) + 1, 0);
  neighbors.clear();
  std::vector<std::int64_t> local;
  for (std::int64_t p = 0; p < numberOfPoints; ++p)
  {
    local.clear();
    for (std::int64_t m = cellOffsets[p]; m < cellOffsets[p + 1]; ++m)
    {
      const std::int64_t c = cells[m];
      for (std::int64_t k = offsets[c]; k < offsets[c + 1]; ++k)
        if (connectivity[k] != p)
          local.push_back(connectivity[k]);
    }
    std::sort(local.begin(), local.end());
    local.erase(std::unique(local.begin(), local.end()), local.end());
    neighbors.insert(neighbors.end(), local.begin(), local.end());
    neighborOffsets[p + 1] = std::int64_t(neighbors.size());
  }
}

namespace
{
using FaceList = std::vector<std::vector<int>>;

// Faces of each kind (local vertex numbers, VTK order), for counting their uses; null for
// other kinds.
const FaceList* FacesOf(std::uint8_t kind)
{
  static const FaceList tetra = { { 0, 1, 2 }, { 0, 1, 3 }, { 1, 2, 3 }, { 0, 2, 3 } };
  static const FaceList voxel = { { 0, 2, 6, 4 }, { 1, 3, 7, 5 }, { 0, 1, 5, 4 },
    { 2, 3, 7, 6 }, { 0, 1, 3, 2 }, { 4, 5, 7, 6 } };
  static const FaceList hexahedron = { { 0, 4, 7, 3 }, { 1, 2, 6, 5 }, { 0, 1, 5, 4 },
    { 3, 7, 6, 2 }, { 0, 3, 2, 1 }, { 4, 5, 6, 7 } };
  static const FaceList wedge = { { 0, 1, 2 }, { 3, 5, 4 }, { 0, 3, 4, 1 }, { 1, 4, 5, 2 },
    { 2, 5, 3, 0 } };
  static const FaceList pyramid = { { 0, 3, 2, 1 }, { 0, 1, 4 }, { 1, 2, 4 }, { 2, 3, 4 },
    { 3, 0, 4 } };
  switch (kind)
  {
    case 10:
      return &tetra;
    case 11:
      return &voxel;
    case 12:
      return &hexahedron;
    case 13:
      return &wedge;
    case 14:
      return &pyramid;
    default:
      return nullptr;
  }
}

// 1 for every point of a boundary face (a face that only one cell uses).
std::vector<char> BoundaryPoints(std::int64_t numberOfPoints, std::int64_t numberOfCells,
  const std::int64_t* offsets, const std::int64_t* connectivity, const std::uint8_t* kinds)
{
  // Face key: its sorted point ids (a fourth id of -1 for triangles).
  std::vector<std::array<std::int64_t, 4>> faces;
  for (std::int64_t c = 0; c < numberOfCells; ++c)
  {
    const FaceList* list = FacesOf(kinds[c]);
    if (!list)
      continue;
    const std::int64_t* ids = connectivity + offsets[c];
    for (const auto& face : *list)
    {
      std::array<std::int64_t, 4> key = { -1, -1, -1, -1 };
      for (std::size_t k = 0; k < face.size(); ++k)
        key[k] = ids[face[k]];
      std::sort(key.begin(), key.begin() + face.size());
      faces.push_back(key);
    }
  }
  std::sort(faces.begin(), faces.end());
  std::vector<char> marked(std::size_t(numberOfPoints), 0);
  for (std::size_t f = 0; f < faces.size();)
  {
    std::size_t g = f + 1;
    while (g < faces.size() && faces[g] == faces[f])
      ++g;
    if (g - f == 1)
      for (std::int64_t id : faces[f])
        if (id >= 0)
          marked[std::size_t(id)] = 1;
    f = g;
  }
  return marked;
}
} // namespace

std::vector<std::int64_t> BoundaryLayerCells(std::int64_t numberOfPoints,
  std::int64_t numberOfCells, const std::int64_t* offsets, const std::int64_t* connectivity,
  const std::uint8_t* kinds, int layers)
{
  std::vector<char> marked =
    BoundaryPoints(numberOfPoints, numberOfCells, offsets, connectivity, kinds);
  // Grow layer by layer: cells with a marked point join, and mark all their points.
  std::vector<char> inLayer(std::size_t(numberOfCells), 0);
  for (int layer = 0; layer < layers; ++layer)
  {
    std::vector<std::int64_t> joined;
    for (std::int64_t c = 0; c < numberOfCells; ++c)
    {
      if (inLayer[std::size_t(c)])
        continue;
      for (std::int64_t k = offsets[c]; k < offsets[c + 1]; ++k)
        if (marked[std::size_t(connectivity[k])])
        {
          joined.push_back(c);
          break;
        }
    }
    for (std::int64_t c : joined)
    {
      inLayer[std::size_t(c)] = 1;
      for (std::int64_t k = offsets[c]; k < offsets[c + 1]; ++k)
        marked[std::size_t(connectivity[k])] = 1;
    }
  }
  std::vector<std::int64_t> cells;
  for (std::int64_t c = 0; c < numberOfCells; ++c)
    if (inLayer[std::size_t(c)])
      cells.push_back(c);
  return cells;
}

std::int64_t UnstructuredGradient(std::int64_t numberOfPoints, const double* points,
  const double* values, int stride, int offset, const std::int64_t* neighborOffsets,
  const std::int64_t* neighbors, double* grad, int gradStride, int gradOffset)
{
  std::int64_t singular = 0;
  for (std::int64_t p = 0; p < numberOfPoints; ++p)
  {
    // Normal equations of min sum w |f_k - f_p - g.(x_k - x_p)|^2, w = 1/|x_k - x_p|^2.
    double a[3][3] = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } }, b[3] = { 0, 0, 0 };
    const double* xp = points + 3 * p;
    const double fp = values[p * stride + offset];
    for (std::int64_t m = neighborOffsets[p]; m < neighborOffsets[p + 1]; ++m)
    {
      const std::int64_t q = neighbors[m];
      const double dx[3] = { points[3 * q] - xp[0], points[3 * q + 1] - xp[1],
        points[3 * q + 2] - xp[2] };
      const double r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
      if (!(r2 > 0.0))
        continue;
      const double w = 1.0 / r2;
      const double df = values[q * stride + offset] - fp;
      for (int i = 0; i < 3; ++i)
      {
        for (int j = 0; j < 3; ++j)
          a[i][j] += w * dx[i] * dx[j];
        b[i] += w * dx[i] * df;
      }
    }
    singular += StoreGradient(a, b, grad + p * gradStride + gradOffset);
  }
  return singular;
}

bool MeridianGradient(double x, double r, double f, const double* neighbours, std::size_t count,
  double gradient[2], bool odd)
{
  // Normal equations of min sum w |f_k - f - g.(dx, dr)|^2, w = 1/(dx^2 + dr^2).
  const bool axis = r == 0;
  double axx = 0.0, axr = 0.0, arr = 0.0, bx = 0.0, br = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < count; ++k)
  {
    const double* q = neighbours + 3 * k;
    const double dx = q[0] - x, dr = q[1] - r, df = q[2] - f;
    const double d2 = dx * dx + dr * dr;
    if (!(d2 > 0.0))
      continue;
    const double w = 1.0 / d2;
    // (On the axis with the mirror image: dx dr cancels, and of dx df and dr df the one of
    // the field's parity (dx df even, dr df odd) doubles while the other cancels; the
    // factor 2 is common to the equations and drops out.)
    axx += w * dx * dx;
    arr += w * dr * dr;
    bx += w * dx * df;
    br += w * dr * df;
    scale += w * d2;
    if (!axis)
      axr += w * dx * dr;
  }
  gradient[0] = gradient[1] = 0.0;
  constexpr double relativeSingular = 1e-13;
  if (axis)
  {
    const double a = odd ? arr : axx;
    if (!(a > relativeSingular * scale))
      return false;
    gradient[odd ? 1 : 0] = (odd ? br : bx) / a;
    return true;
  }
  const double det = axx * arr - axr * axr;
  if (!(det > relativeSingular * scale * scale))
    return false;
  gradient[0] = (bx * arr - br * axr) / det;
  gradient[1] = (axx * br - axr * bx) / det;
  return true;
}

void ImageDerivatives(int nx, int ny, double ds, double dt, const double* image,
  double* dImageDs, double* dImageDt, double* laplacian, int strideS, int strideT)
{
  ImageDerivativeRows(
    nx, ny, ds, dt, image, 0, ny, dImageDs, dImageDt, laplacian, strideS, strideT);
}

void ImageDerivativeRows(int nx, int ny, double ds, double dt, const double* image,
  int rowBegin, int rowEnd, double* dImageDs, double* dImageDt, double* laplacian,
  int strideS, int strideT)
{
  strideS = strideS < 1 ? 1 : strideS;
  strideT = strideT < 1 ? 1 : strideT;
  // Second derivative of samples at(k), k in [0, n), spacing 1: central in the interior,
  // second-order one-sided (2, -5, 4, -1) at the ends, zero when n < 3.
  auto second = [](auto at, int k, int n) {
    if (n < 3)
      return 0.0;
    if (n == 3)
      return at(0) - 2.0 * at(1) + at(2);
    if (k == 0)
      return 2.0 * at(0) - 5.0 * at(1) + 4.0 * at(2) - at(3);
    if (k == n - 1)
      return 2.0 * at(n - 1) - 5.0 * at(n - 2) + 4.0 * at(n - 3) - at(n - 4);
    return at(k - 1) - 2.0 * at(k) + at(k + 1);
  };
  for (int j = rowBegin; j < rowEnd; ++j)
    for (int i = 0; i < nx; ++i)
    {
      const std::size_t p = std::size_t(j - rowBegin) * nx + i;
      auto row = [&](int m) { return image[std::size_t(j) * nx + m]; };
      auto col = [&](int m) { return image[std::size_t(m) * nx + i]; };
      // Central differences over the stride where it fits:
      //   f' ~ (f(+k) - f(-k)) / (2 k h),  f'' ~ (f(+k) - 2 f(0) + f(-k)) / (k h)^2.
      const int ks = strideS, kt = strideT;
      const bool wideS = ks > 1 && i - ks >= 0 && i + ks < nx;
      const bool wideT = kt > 1 && j - kt >= 0 && j + kt < ny;
      if (dImageDs)
        dImageDs[p] = wideS ? (row(i + ks) - row(i - ks)) / (2.0 * ks * ds)
                            : IndexDerivative(row, i, nx) / ds;
      if (dImageDt)
        dImageDt[p] = wideT ? (col(j + kt) - col(j - kt)) / (2.0 * kt * dt)
                            : IndexDerivative(col, j, ny) / dt;
      if (laplacian)
      {
        const double d2s = wideS
          ? (row(i + ks) - 2.0 * row(i) + row(i - ks)) / (double(ks) * ks * ds * ds)
          : second(row, i, nx) / (ds * ds);
        const double d2t = wideT
          ? (col(j + kt) - 2.0 * col(j) + col(j - kt)) / (double(kt) * kt * dt * dt)
          : second(col, j, ny) / (dt * dt);
        laplacian[p] = d2s + d2t;
      }
    }
}

} // namespace flowimaging
