#include "RefractedRays.h"

#include "Numerics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

namespace flowimaging
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int64_t kMaxIndex = std::numeric_limits<std::int32_t>::max();
// Bounces off a face shorter than this fraction of the tetrahedron's size become slides
// along it (header comment): dropping the normal speed of such a bounce turns the ray by
// at most half this fraction of the jump of the interpolant's normal gradient times the
// size (below its discretisation error), and a ray on a ridge needs no more than about
// its inverse in steps per cell.
constexpr double kMicroBounce = 1e-2;
// Consecutive pieces shorter than kMicroBounce of their tetrahedra after which a ray near
// an edge is taken as held on it (header comment, "Ridges"): more than the tetrahedra
// around any vertex of a hexahedral decomposition (48), which a tie walk may visit.
constexpr int kTrapPieces = 128;

// Face k of a positively oriented tetrahedron (det(P1 - P0, P2 - P0, P3 - P0) > 0) is
// opposite vertex k; its vertices in this order run anticlockwise seen from outside, so
// that (b - a) x (c - a) is the outward normal.
constexpr int kFaceVertex[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };
// The permutations of a face's three positions: the first three even (cyclic), the last
// three odd. A face stores which of them puts its outward triple in canonical order.
constexpr int kPerm[6][3] = { { 0, 1, 2 }, { 1, 2, 0 }, { 2, 0, 1 }, { 0, 2, 1 }, { 2, 1, 0 },
  { 1, 0, 2 } };

// Lexicographic order of positions (exact comparisons; -0 equals +0).
inline bool Before(const double* a, const double* b)
{
  if (a[0] != b[0])
    return a[0] < b[0];
  if (a[1] != b[1])
    return a[1] < b[1];
  return a[2] < b[2];
}

// The permutation (index into kPerm) that sorts x[0..2] into canonical order.
int CanonicalPermutation(const double* const x[3])
{
  int o[3] = { 0, 1, 2 };
  if (Before(x[o[1]], x[o[0]]))
    std::swap(o[0], o[1]);
  if (Before(x[o[2]], x[o[1]]))
    std::swap(o[1], o[2]);
  if (Before(x[o[1]], x[o[0]]))
    std::swap(o[0], o[1]);
  for (int p = 0; p < 6; ++p)
    if (kPerm[p][0] == o[0] && kPerm[p][1] == o[1] && kPerm[p][2] == o[2])
      return p;
  return 0;
}

inline double Dot(const double* a, const double* b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

inline void Cross(const double* a, const double* b, double* out)
{
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

// ---- The closed-form kernels of the path in a linear field (header comment). ----------
//
// With X = G tau: S = tau sh1(X), C = tau^2 ch2(X), D = tau^3 sh3(X), cosh X = 1 + X^2
// ch2(X), sh1 = sinh X / X, ch2 = (cosh X - 1) / X^2, sh3 = (sinh X - X) / X^3. Below
// X = 1 their Taylor series (terms 1 / (2j + 1)!, 1 / (2j + 2)!, 1 / (2j + 3)!) are summed
// to the last j before the first term below 1e-17 of the sum: j < 3 up to X = 6e-3
// (X^6 / 7! <= 1e-17), j < 5 up to 0.115, j < 7 up to 0.447, j < 10 up to 1 (1 / 21!);
// above 1 the closed forms lose at most a factor 7 (sh3 at X = 1) to cancellation.
constexpr int kSeriesTerms = 10;
constexpr int kFactorials = 2 * kSeriesTerms + 10;
struct InverseFactorials
{
  double V[kFactorials];
  constexpr InverseFactorials()
    : V()
  {
    V[0] = 1.0;
    for (int k = 1; k < kFactorials; ++k)
      V[k] = V[k - 1] / k;
  }
};
constexpr InverseFactorials kInvFact;

struct Kernels
{
  double S, C, D;
};

inline Kernels Evaluate(double g, double tau)
{
  Kernels k;
  const double x = g * tau;
  if (x < 1.0)
  {
    const double x2 = x * x;
    if (x <= 6e-3)
    {
      // The common case (G tau ~ 1e-5 .. 1e-3), unrolled: j < 3.
      const double sh1 = kInvFact.V[1] + x2 * (kInvFact.V[3] + x2 * kInvFact.V[5]);
      const double ch2 = kInvFact.V[2] + x2 * (kInvFact.V[4] + x2 * kInvFact.V[6]);
      const double sh3 = kInvFact.V[3] + x2 * (kInvFact.V[5] + x2 * kInvFact.V[7]);
      k.S = tau * sh1;
      k.C = tau * tau * ch2;
      k.D = tau * tau * tau * sh3;
      return k;
    }
    const int terms = x <= 0.115 ? 5 : (x <= 0.447 ? 7 : kSeriesTerms);
    double sh1 = 0.0, ch2 = 0.0, sh3 = 0.0;
    for (int j = terms - 1; j >= 0; --j)
    {
      sh1 = sh1 * x2 + kInvFact.V[2 * j + 1];
      ch2 = ch2 * x2 + kInvFact.V[2 * j + 2];
      sh3 = sh3 * x2 + kInvFact.V[2 * j + 3];
    }
    k.S = tau * sh1;
    k.C = tau * tau * ch2;
    k.D = tau * tau * tau * sh3;
  }
  else
  {
    const double sh = std::sinh(x), ch = std::cosh(x);
    k.S = sh / g;
    k.C = (ch - 1.0) / (g * g);
    k.D = (sh - x) / (g * g * g);
  }
  return k;
}

// (sinh y - y) / y^3 (series below 1, as above). Its sum exceeds 1/6, so j < n terms
// suffice while y^(2n) / (2n + 3)! <= 1e-17 / 6: n = 3 up to y = 9.1e-3, 5 up to 0.159,
// 7 up to 0.588, 9 up to 1.28 (the pieces of a path have y = 2 G tau ~ 1e-5 .. 1e-3).
inline double Sh3(double y)
{
  if (y < 1.0)
  {
    const double y2 = y * y;
    if (y <= 9e-3)
      return kInvFact.V[3] + y2 * (kInvFact.V[5] + y2 * kInvFact.V[7]);
    const int terms = y <= 0.15 ? 5 : (y <= 0.58 ? 7 : 9);
    double s = 0.0;
    for (int j = terms - 1; j >= 0; --j)
      s = s * y2 + kInvFact.V[2 * j + 3];
    return s;
  }
  return (std::sinh(y) - y) / (y * y * y);
}

// q5(X) = (sinh 2X / 4 - 2 sinh X + 3X / 2) / X^5 = sum_{j >= 2} (2^(2j-1) - 2) X^(2j-4) /
// (2j + 1)!, so that int_0^tau C^2 = tau^5 q5(G tau). The series below X = 1, its terms
// c_i X^(2i) summed while the first left out is below 1e-17 of c_0 (the sum exceeds c_0):
// 3 terms up to X = 5.8e-3, 5 up to 0.0977, 7 up to 0.352, 11 up to 1.26 (14 are
// tabulated); above 1, the closed form loses at most 1.6 digits (at X = 1) to cancellation.
constexpr int kQ5Terms = 14;
struct Q5Coefficients
{
  double V[kQ5Terms];
  constexpr Q5Coefficients()
    : V()
  {
    for (int i = 0; i < kQ5Terms; ++i)
    {
      const int j = i + 2;
      double pow2 = 1.0;
      for (int e = 0; e < 2 * j - 1; ++e)
        pow2 *= 2.0;
      double fact = 1.0;
      for (int e = 2; e <= 2 * j + 1; ++e)
        fact *= e;
      V[i] = (pow2 - 2.0) / fact;
    }
  }
};
constexpr Q5Coefficients kQ5;

inline double Q5(double x)
{
  if (x < 1.0)
  {
    const double x2 = x * x;
    if (x <= 5.8e-3)
      return kQ5.V[0] + x2 * (kQ5.V[1] + x2 * kQ5.V[2]);
    const int terms = x <= 0.097 ? 5 : (x <= 0.35 ? 7 : 11);
    double s = 0.0;
    for (int i = terms - 1; i >= 0; --i)
      s = s * x2 + kQ5.V[i];
    return s;
  }
  const double x5 = x * x * x * x * x;
  return (0.25 * std::sinh(2.0 * x) - 2.0 * std::sinh(x) + 1.5 * x) / x5;
}

// 1 + dz for a unit direction d: the length excess per unit length of a straight line
// (dx^2 + dy^2) / (1 - dz) when heading down, without cancellation.
inline double Bend(const double* d)
{
  return d[2] <= 0.0 ? (d[0] * d[0] + d[1] * d[1]) / (1.0 - d[2]) : 1.0 + d[2];
}

// Snell's law at a face of unit normal m (pointing from medium 1 into medium 2): t (any
// length) is the direction, dn21 = n2 - n1 computed from the excesses (no cancellation
// against n0). Returns false on total internal reflection, with `out` the mirrored
// direction; `out` is a unit vector either way.
bool Refract(const double* t, const double* m, double n1, double n2, double dn21, double* out)
{
  const double len = std::sqrt(Dot(t, t));
  double u[3] = { t[0] / len, t[1] / len, t[2] / len };
  const double ci = Dot(u, m);
  if (!(ci > 0.0)) // grazing (or rounding): the ray runs along the face, unbent
  {
    std::copy(u, u + 3, out);
    return true;
  }
  const double tan[3] = { u[0] - ci * m[0], u[1] - ci * m[1], u[2] - ci * m[2] };
  const double s2 = Dot(tan, tan);
  const double eta = n1 / n2;
  // c_t^2 = 1 - eta^2 sin_i^2 = c_i^2 + (1 - eta^2) sin_i^2, 1 - eta^2 = (n2 - n1)(n2 + n1) / n2^2.
  const double ct2 = ci * ci + dn21 * (n1 + n2) / (n2 * n2) * s2;
  bool refracted = true;
  if (ct2 < 0.0)
  {
    for (int i = 0; i < 3; ++i)
      out[i] = u[i] - 2.0 * ci * m[i];
    refracted = false;
  }
  else
  {
    const double ct = std::sqrt(ct2);
    for (int i = 0; i < 3; ++i)
      out[i] = eta * tan[i] + ct * m[i];
  }
  const double l = std::sqrt(Dot(out, out));
  for (int i = 0; i < 3; ++i)
    out[i] /= l;
  return refracted;
}

// The order of exits from a tetrahedron (header comment, "Robustness"): the straight
// parameter -d / v of a face, with exact ties (d = 0) resolved by the perturbation
// (delta, delta^2) of the ray in (s, t): d = m_s delta + m_t delta^2, compared by its
// coefficients. A face the ray lies in, perturbed outside it, comes first (-inf).
struct ExitKey
{
  double Real, E1, E2;
  bool operator<(const ExitKey& o) const
  {
    if (this->Real != o.Real)
      return this->Real < o.Real;
    if (this->E1 != o.E1)
      return this->E1 < o.E1;
    return this->E2 < o.E2;
  }
};

// Key of a face with offset d = m.(r - A), rate v = m.p, normal m and curvature c (the
// sign of f'' = n m.g; 0 for straight lines): whether it is an exit at all (immediately,
// or straight ahead). A ray lying in the face (d = v = 0) perturbed inside it that curves
// out of it (c > 0) leaves after tau ~ sqrt(delta), later than the straight ties
// (tau ~ delta): key (0, inf, -m_s / c).
inline bool FaceKey(double d, double v, const double* m, double c, bool perturbed, ExitKey& key,
  bool& immediate)
{
  immediate = false;
  if (d == 0.0)
  {
    if (v > 0.0)
    {
      key = { 0.0, -m[0] / v, -m[1] / v };
      immediate = true;
      return true;
    }
    if (v == 0.0 && perturbed && (m[0] > 0.0 || (m[0] == 0.0 && m[1] > 0.0)))
    {
      key = { -kInf, 0.0, 0.0 };
      immediate = true;
      return true;
    }
    if (v == 0.0 && c > 0.0)
    {
      key = { 0.0, kInf, -m[0] / c };
      immediate = true;
      return true;
    }
    return false;
  }
  if (!(v > 0.0))
    return false;
  key = { -d / v, 0.0, 0.0 };
  immediate = d > 0.0;
  return true;
}

// Slab clipping of the line o + lambda d against a box.
inline bool ClipToBox(const double* lo, const double* hi, const double* o, const double* d,
  double& l0, double& l1)
{
  for (int i = 0; i < 3; ++i)
  {
    if (d[i] == 0.0)
    {
      if (o[i] < lo[i] || o[i] > hi[i])
        return false;
      continue;
    }
    double a = (lo[i] - o[i]) / d[i], b = (hi[i] - o[i]) / d[i];
    if (a > b)
      std::swap(a, b);
    l0 = std::max(l0, a);
    l1 = std::min(l1, b);
  }
  return l0 <= l1;
}

// Decompose cell c of mesh m as RayIntegrator::Decompose does, and name each of its tets'
// local vertices (< nv) by its mesh point id in loc[]. Returns nv, 0 when the cell cannot
// be decomposed. Cell data: the values handed to DecomposeCell are the vertices' local
// numbers (the geometry does not depend on values), so that each vertex is known by the
// pointer DecomposeCell keeps.
int DecomposeMeshCell(const Mesh& m, std::int64_t c, double quantum, CellTets& cell, std::int64_t loc[8])
{
  CellKind kind;
  std::int64_t ids[8];
  const int n = MeshCellVertices(m, c, kind, ids);
  if (n == 0)
    return 0;
  const double* pts[8];
  const double* vals[8];
  double local[8];
  for (int k = 0; k < n; ++k)
  {
    pts[k] = m.Points + 3 * ids[k];
    local[k] = k;
    vals[k] = m.PointValues ? m.PointValues + std::size_t(m.ValuesPerPoint()) * ids[k] : &local[k];
  }
  // Linear point data: quantity 0's centroid value is the same bits for any number of
  // quantities (each quantity is averaged on its own), so one is passed; the quadratic
  // interpolant needs the layout of all of them (gradients and shock flags).
  const bool quadratic = m.Quadratic && m.PointValues;
  const int nq = quadratic ? m.NumberOfQuantities : 1;
  const int diagonals =
    m.CellDiagonals && m.CellDiagonals[c] != kViewDiagonals ? int(m.CellDiagonals[c]) : -1;
  if (!DecomposeCell(kind, pts, vals, nq, cell, quantum, diagonals, quadratic))
    return 0;
  for (int j = 0; j < n; ++j)
  {
    loc[j] = -1;
    for (int k = 0; k < n; ++k)
      if (cell.Values[j] == vals[k])
      {
        loc[j] = ids[k];
        break;
      }
    if (loc[j] < 0)
      return 0;
  }
  return n;
}

// A 64-bit hash of a face's canonical positions (9 coordinates, -0 taken as +0).
inline std::uint64_t FaceHash(const double* const x[3])
{
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  for (int v = 0; v < 3; ++v)
    for (int i = 0; i < 3; ++i)
    {
      const double c = x[v][i] + 0.0; // -0 + 0 = +0
      std::uint64_t bits;
      std::memcpy(&bits, &c, sizeof bits);
      h ^= bits + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
      h *= 0xff51afd7ed558ccdull;
      h ^= h >> 33;
    }
  return h;
}
} // namespace

void RunSerially(std::int64_t n, std::int64_t, const std::function<void(std::int64_t, std::int64_t)>& fn)
{
  if (n > 0)
    fn(0, n);
}

double RefractedRayTracer::DiagonalQuantumFor(double size)
{
  return size > 0 && std::isfinite(size) ? std::ldexp(1.0, std::ilogb(size) - 24) : 0.0;
}

RefractedRayTracer::RefractedRayTracer(const std::vector<Mesh>& meshes, double ambientIndex)
  : Meshes(meshes)
  , AmbientIndex(ambientIndex)
{
}

std::int64_t RefractedRayTracer::GetNumberOfTets() const
{
  return std::int64_t(this->Tets.size());
}

std::int64_t RefractedRayTracer::GetNumberOfBoundaryFaces() const
{
  return std::int64_t(this->Boundary.size());
}

std::size_t RefractedRayTracer::GetMemoryBytes() const
{
  return this->Tets.capacity() * sizeof(Tet) + this->Gradients.capacity() * sizeof(Gradient) +
    this->Points.capacity() * sizeof(double) +
    this->PointDn.capacity() * sizeof(double) + this->CellDn.capacity() * sizeof(double) +
    this->Boundary.capacity() * sizeof(BoundaryFace) +
    (this->TetStart.capacity() + this->FaceStart.capacity()) * sizeof(std::int64_t) +
    (this->TetBins.capacity() + this->FaceBins.capacity()) * sizeof(std::int32_t);
}

// A tetrahedron's face planes and gradient, per step of a ray.
struct RefractedRayTracer::Geometry
{
  const double* P[4];
  const double* A[4]; // canonical first vertex of each face
  const double* FV[4][3]; // each face's vertices in canonical order
  bool Odd[4];        // the canonical order runs clockwise seen from outside
  double M[4][3];     // outward normals (twice the face areas)
  double F0;          // dn at vertex 0
  double G[3] = { 0, 0, 0 };
  double GNorm = 0.0;
  bool Cell = false;
  double Value(const double* r) const
  {
    if (this->GNorm == 0.0)
      return this->F0;
    return this->F0 +
      (this->G[0] * (r[0] - this->P[0][0]) + this->G[1] * (r[1] - this->P[0][1]) +
        this->G[2] * (r[2] - this->P[0][2]));
  }
};

// ---- Build ------------------------------------------------------------------------------

bool RefractedRayTracer::Build(const RangeRunner& run, std::string* error)
{
  auto fail = [error](const char* why) {
    if (error)
      *error = why;
    return false;
  };
  this->Tets.clear();
  this->Gradients.clear();
  this->Boundary.clear();
  this->JumpFaces = this->SkippedCells = this->CollapsedCells = 0;
  if (!(this->AmbientIndex > 0.0) || !std::isfinite(this->AmbientIndex))
    return fail("the ambient index must be positive and finite");
  const RangeRunner runner = run ? run : RangeRunner(RunSerially);

  // Global numbering of the meshes' cells and points.
  const std::size_t nm = this->Meshes.size();
  std::vector<std::int64_t> cellOffset(nm + 1, 0), pointOffset(nm + 1, 0);
  for (std::size_t mi = 0; mi < nm; ++mi)
  {
    const Mesh& m = this->Meshes[mi];
    const std::int64_t cells = m.Dims[0] > 0
      ? std::int64_t(std::max(m.Dims[0] - 1, 0)) * std::max(m.Dims[1] - 1, 0) * std::max(m.Dims[2] - 1, 0)
      : m.NumberOfCells;
    cellOffset[mi + 1] = cellOffset[mi] + cells;
    pointOffset[mi + 1] = pointOffset[mi] + m.NumberOfPoints;
  }
  const std::int64_t totalCells = cellOffset[nm], meshPoints = pointOffset[nm];
  if (totalCells > kMaxIndex || meshPoints > kMaxIndex)
    return fail("too many cells or points to index with 32 bits");

  // Default quantum: RayIntegrator's for the smallest centred image holding the data.
  double quantum = this->DiagonalQuantum;
  if (!(quantum > 0.0))
  {
    double extent = 0.0;
    for (const Mesh& m : this->Meshes)
      for (std::int64_t p = 0; p < m.NumberOfPoints; ++p)
        extent = std::max({ extent, std::fabs(m.Points[3 * p]), std::fabs(m.Points[3 * p + 1]) });
    quantum = DiagonalQuantumFor(2.0 * extent);
  }

  auto locate = [&cellOffset](std::int64_t g, int& mi, std::int64_t& c) {
    mi = int(std::upper_bound(cellOffset.begin(), cellOffset.end(), g) - cellOffset.begin()) - 1;
    c = g - cellOffset[mi];
  };
  constexpr std::int64_t kCellGrain = 1024;

  // Phase 1a: tets kept per cell (0: skipped or collapsed) and whether it has a centroid.
  // 255 marks a skipped cell.
  std::vector<std::uint8_t> kept(std::size_t(totalCells), 0), centroid(std::size_t(totalCells), 0);
  runner(totalCells, kCellGrain, [&](std::int64_t begin, std::int64_t end) {
    CellTets cell;
    std::int64_t loc[8];
    for (std::int64_t g = begin; g < end; ++g)
    {
      int mi;
      std::int64_t c;
      locate(g, mi, c);
      const Mesh& m = this->Meshes[std::size_t(mi)];
      if (m.CellSkip && m.CellSkip[c])
      {
        kept[g] = 255;
        continue;
      }
      const int nv = DecomposeMeshCell(m, c, quantum, cell, loc);
      if (nv == 0)
        continue;
      int count = 0;
      for (int t = 0; t < cell.NumberOfTets; ++t)
        count += cell.Undecided[t] ? 0 : 1;
      kept[g] = std::uint8_t(count);
      centroid[g] = count > 0 && cell.NumberOfPoints > nv ? 1 : 0;
    }
  });

  std::vector<std::int64_t> tetOffset(std::size_t(totalCells) + 1, 0);
  std::vector<std::int64_t> centroidId(std::size_t(totalCells), -1);
  std::int64_t points = meshPoints;
  for (std::int64_t g = 0; g < totalCells; ++g)
  {
    const int k = kept[g] == 255 ? 0 : kept[g];
    this->SkippedCells += kept[g] == 255 ? 1 : 0;
    this->CollapsedCells += kept[g] == 0 ? 1 : 0;
    tetOffset[g + 1] = tetOffset[g] + k;
    if (centroid[g])
      centroidId[g] = points++;
  }
  const std::int64_t totalTets = tetOffset[std::size_t(totalCells)];
  if (totalTets == 0)
    return fail("the scene holds no tetrahedron");
  if (totalTets > kMaxIndex || points > kMaxIndex)
    return fail("too many tetrahedra or points to index with 32 bits");

  // Points and values: every mesh's points (copied), then the centroids.
  this->Points.assign(std::size_t(3 * points), 0.0);
  this->PointDn.assign(std::size_t(points), 0.0);
  this->CellDn.assign(std::size_t(totalCells), 0.0);
  for (std::size_t mi = 0; mi < nm; ++mi)
  {
    const Mesh& m = this->Meshes[mi];
    std::copy(m.Points, m.Points + 3 * m.NumberOfPoints, this->Points.begin() + 3 * pointOffset[mi]);
    if (m.PointValues)
      for (std::int64_t p = 0; p < m.NumberOfPoints; ++p)
        this->PointDn[std::size_t(pointOffset[mi] + p)] = m.PointValues[std::size_t(m.ValuesPerPoint()) * p];
    else if (m.CellValues)
      for (std::int64_t c = 0; c < cellOffset[mi + 1] - cellOffset[mi]; ++c)
        this->CellDn[std::size_t(cellOffset[mi] + c)] = m.CellValues[std::size_t(m.NumberOfQuantities) * c];
  }

  // Phase 1b: the tets themselves, positively oriented, with global vertex ids.
  this->Tets.assign(std::size_t(totalTets), Tet());
  runner(totalCells, kCellGrain, [&](std::int64_t begin, std::int64_t end) {
    CellTets cell;
    std::int64_t loc[8];
    for (std::int64_t g = begin; g < end; ++g)
    {
      if (kept[g] == 0 || kept[g] == 255)
        continue;
      int mi;
      std::int64_t c;
      locate(g, mi, c);
      const Mesh& m = this->Meshes[std::size_t(mi)];
      const int nv = DecomposeMeshCell(m, c, quantum, cell, loc);
      std::int64_t ids[kMaxCellVertices];
      for (int k = 0; k < nv; ++k)
        ids[k] = pointOffset[mi] + loc[k];
      if (centroid[g])
      {
        const std::int64_t id = centroidId[g];
        ids[nv] = id;
        std::copy(cell.Points[nv], cell.Points[nv] + 3, this->Points.begin() + 3 * id);
        this->PointDn[std::size_t(id)] = m.PointValues ? cell.CentroidValues[0] : 0.0;
      }
      std::int64_t out = tetOffset[g];
      for (int t = 0; t < cell.NumberOfTets; ++t)
      {
        if (cell.Undecided[t])
          continue;
        Tet& tet = this->Tets[std::size_t(out++)];
        for (int k = 0; k < 4; ++k)
        {
          tet.V[k] = std::int32_t(ids[cell.Tets[t][k]]);
          tet.N[k] = -1;
        }
        if (cell.Dets[t] < 0.0)
          std::swap(tet.V[2], tet.V[3]);
        tet.Value = m.PointValues ? -1 : std::int32_t(g);
        tet.Bits = 0;
      }
    }
  });
  kept.clear();
  kept.shrink_to_fit();
  centroid.clear();
  centroid.shrink_to_fit();

  // Phase 2: canonical face orders and keys (parallel), then matching (serial sort).
  struct FaceEntry
  {
    std::uint64_t Hash;
    std::int64_t Face; // 4 tet + k
    bool operator<(const FaceEntry& o) const
    {
      return this->Hash != o.Hash ? this->Hash < o.Hash : this->Face < o.Face;
    }
  };
  std::vector<FaceEntry> faces(std::size_t(4 * totalTets));
  this->Gradients.assign(std::size_t(totalTets), Gradient());
  const double* pts = this->Points.data();
  runner(totalTets, 4096, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t t = begin; t < end; ++t)
    {
      Tet& tet = this->Tets[std::size_t(t)];
      std::uint32_t bits = 0;
      for (int k = 0; k < 4; ++k)
      {
        const double* x[3];
        for (int i = 0; i < 3; ++i)
          x[i] = pts + 3 * std::int64_t(tet.V[kFaceVertex[k][i]]);
        const int p = CanonicalPermutation(x);
        bits |= std::uint32_t(p) << (12 + 3 * k);
        const double* sorted[3] = { x[kPerm[p][0]], x[kPerm[p][1]], x[kPerm[p][2]] };
        faces[std::size_t(4 * t + k)] = { FaceHash(sorted), 4 * t + k };
      }
      tet.Bits = bits;
      // The gradient, from the face normals of the canonical orders (as they were
      // computed per visit before it was stored).
      Geometry geo;
      this->LoadPlanes(tet, geo);
      this->ComputeGradient(tet, geo, this->Gradients[std::size_t(t)]);
    }
  });
  // Sorted by (hash, face): an LSD radix sort of the hashes, 11 bits a pass (6 passes;
  // 2048 counters and as many write streams stay in cache), stable, over entries made in
  // increasing face order, so that equal hashes keep that order: the order std::sort
  // gives, in linear passes instead of n log n compares (the sort was a quarter of Build).
  {
    constexpr int kDigitBits = 11;
    constexpr std::size_t kBuckets = std::size_t(1) << kDigitBits;
    std::vector<FaceEntry> scratch(faces.size());
    std::vector<std::size_t> count(kBuckets);
    for (int shift = 0; shift < 64; shift += kDigitBits)
    {
      std::fill(count.begin(), count.end(), 0);
      for (const FaceEntry& e : faces)
        ++count[std::size_t(e.Hash >> shift) & (kBuckets - 1)];
      std::size_t sum = 0;
      for (std::size_t& c : count)
      {
        const std::size_t n = c;
        c = sum;
        sum += n;
      }
      for (const FaceEntry& e : faces)
        scratch[count[std::size_t(e.Hash >> shift) & (kBuckets - 1)]++] = e;
      faces.swap(scratch);
    }
  }

  // Canonical vertex j (0..2) of face f = 4 t + k: its local vertex in tet t.
  auto canonicalLocal = [this](std::int64_t f, int j) {
    const Tet& tet = this->Tets[std::size_t(f / 4)];
    const int k = int(f % 4);
    const int p = int((tet.Bits >> (12 + 3 * k)) & 7u);
    return kFaceVertex[k][kPerm[p][j]];
  };
  auto sameKey = [&](std::int64_t f, std::int64_t g) {
    for (int j = 0; j < 3; ++j)
    {
      const double* a = pts + 3 * std::int64_t(this->Tets[std::size_t(f / 4)].V[canonicalLocal(f, j)]);
      const double* b = pts + 3 * std::int64_t(this->Tets[std::size_t(g / 4)].V[canonicalLocal(g, j)]);
      if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2])
        return false;
    }
    return true;
  };
  auto valueAt = [this](const Tet& tet, int local) {
    return tet.Value >= 0 ? this->CellDn[std::size_t(tet.Value)] : this->PointDn[std::size_t(tet.V[local])];
  };
  auto odd = [this](std::int64_t f) {
    return ((this->Tets[std::size_t(f / 4)].Bits >> (12 + 3 * (f % 4))) & 7u) >= 3u;
  };
  std::vector<std::int64_t> group;
  std::vector<char> done;
  auto connect = [&](std::int64_t f, std::int64_t g) {
    if (odd(f) == odd(g))
      return;
    Tet& tf = this->Tets[std::size_t(f / 4)];
    Tet& tg = this->Tets[std::size_t(g / 4)];
    const int kf = int(f % 4), kg = int(g % 4);
    tf.N[kf] = std::int32_t(g / 4);
    tg.N[kg] = std::int32_t(f / 4);
    tf.Bits |= std::uint32_t(kg) << (2 * kf);
    tg.Bits |= std::uint32_t(kf) << (2 * kg);
    bool jump = false;
    for (int c = 0; c < 3; ++c)
      jump = jump || valueAt(tf, canonicalLocal(f, c)) != valueAt(tg, canonicalLocal(g, c));
    if (jump)
    {
      tf.Bits |= 1u << (8 + kf);
      tg.Bits |= 1u << (8 + kg);
      ++this->JumpFaces;
    }
  };
  for (std::size_t i = 0; i < faces.size();)
  {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].Hash == faces[i].Hash)
      ++j;
    // Within a run of equal hashes, faces of equal keys; a key held by two tets on
    // opposite sides (opposite parities of their canonical orders) connects them. Runs of
    // one (boundary) and two (an interior face) are nearly all of them.
    if (j == i + 2)
    {
      if (sameKey(faces[i].Face, faces[i + 1].Face))
        connect(faces[i].Face, faces[i + 1].Face);
    }
    else if (j > i + 2)
    {
      done.assign(j - i, 0);
      for (std::size_t a = i; a < j; ++a)
      {
        if (done[a - i])
          continue;
        group.clear();
        for (std::size_t b = a; b < j; ++b)
          if (!done[b - i] && sameKey(faces[a].Face, faces[b].Face))
          {
            group.push_back(faces[b].Face);
            done[b - i] = 1;
          }
        if (group.size() == 2)
          connect(group[0], group[1]);
        else if (group.size() > 2)
          this->CrowdedFaces += std::int64_t(group.size());
      }
    }
    i = j;
  }
  faces.clear();
  faces.shrink_to_fit();

  // Boundary faces, with their canonical vertices and outward sign.
  for (std::int64_t t = 0; t < totalTets; ++t)
  {
    const Tet& tet = this->Tets[std::size_t(t)];
    for (int k = 0; k < 4; ++k)
    {
      if (tet.N[k] >= 0)
        continue;
      BoundaryFace b;
      b.Tet = std::int32_t(t);
      b.Face = k;
      for (int j = 0; j < 3; ++j)
        b.V[j] = tet.V[canonicalLocal(4 * t + k, j)];
      b.Sign = ((tet.Bits >> (12 + 3 * k)) & 7u) >= 3u ? -1 : 1;
      this->Boundary.push_back(b);
    }
  }

  if (std::int64_t(this->Boundary.size()) > kMaxIndex)
    return fail("too many boundary faces to index with 32 bits");

  // Phase 3: bounding box, entry and exit planes, voxel grid.
  for (int i = 0; i < 3; ++i)
  {
    this->Lo[i] = kInf;
    this->Hi[i] = -kInf;
  }
  for (const Tet& tet : this->Tets)
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 3; ++i)
      {
        const double x = pts[3 * std::int64_t(tet.V[k]) + i];
        this->Lo[i] = std::min(this->Lo[i], x);
        this->Hi[i] = std::max(this->Hi[i], x);
      }
  double extent[3];
  for (int i = 0; i < 3; ++i)
    extent[i] = this->Hi[i] - this->Lo[i];
  this->Diagonal = std::sqrt(Dot(extent, extent));
  if (!(this->Diagonal > 0.0) || !std::isfinite(this->Diagonal))
    return fail("the tetrahedra's bounding box is empty or not finite");
  const double zMargin = 1e-3 * this->Diagonal +
    64.0 * 2.0 * kEps * std::max(std::fabs(this->Lo[2]), std::fabs(this->Hi[2]));
  this->ZEntry = this->Hi[2] + zMargin;
  this->ZExit = this->Lo[2] - zMargin;
  this->ReentryDistance = 1e-13 * this->Diagonal;

  // Voxels of about equal sides, about totalTets / kTetsPerVoxel of them (at most 2^24,
  // at most 1024 a side); flat extents count as 1e-3 of the diagonal for the sizing.
  const double target = std::min(std::max(double(totalTets) / kTetsPerVoxel, 1.0), double(1 << 24));
  double sized[3];
  for (int i = 0; i < 3; ++i)
    sized[i] = std::max(extent[i], 1e-3 * this->Diagonal);
  const double side = std::cbrt(sized[0] * sized[1] * sized[2] / target);
  std::int64_t voxels = 1;
  for (int i = 0; i < 3; ++i)
  {
    this->Dims[i] = int(std::min(std::max(std::lround(extent[i] / side), 1l), 1024l));
    this->VoxelSize[i] = extent[i] / this->Dims[i];
    this->InvVoxel[i] = this->VoxelSize[i] > 0.0 ? 1.0 / this->VoxelSize[i] : 0.0;
    voxels *= this->Dims[i];
  }
  const double widen = 1e-10 * this->Diagonal;
  auto voxelRange = [this, widen](const double* lo, const double* hi, int a[3], int b[3]) {
    const double l[3] = { lo[0] - widen, lo[1] - widen, lo[2] - widen };
    const double h[3] = { hi[0] + widen, hi[1] + widen, hi[2] + widen };
    this->VoxelOf(l, a);
    this->VoxelOf(h, b);
  };
  // Counting sort of (voxel, item) pairs into CSR lists.
  auto bin = [&](std::int64_t items, auto&& box, std::vector<std::int64_t>& start,
               std::vector<std::int32_t>& list) {
    start.assign(std::size_t(voxels) + 1, 0);
    for (int pass = 0; pass < 2; ++pass)
    {
      if (pass == 1)
      {
        for (std::int64_t v = 0; v < voxels; ++v)
          start[std::size_t(v + 1)] += start[std::size_t(v)];
        list.assign(std::size_t(start[std::size_t(voxels)]), 0);
      }
      std::vector<std::int64_t> cursor;
      if (pass == 1)
        cursor.assign(start.begin(), start.end() - 1);
      for (std::int64_t it = 0; it < items; ++it)
      {
        double lo[3], hi[3];
        box(it, lo, hi);
        int a[3], b[3];
        voxelRange(lo, hi, a, b);
        for (int z = a[2]; z <= b[2]; ++z)
          for (int y = a[1]; y <= b[1]; ++y)
            for (int x = a[0]; x <= b[0]; ++x)
            {
              const std::int64_t v = x + std::int64_t(this->Dims[0]) * (y + std::int64_t(this->Dims[1]) * z);
              if (pass == 0)
                ++start[std::size_t(v + 1)];
              else
                list[std::size_t(cursor[std::size_t(v)]++)] = std::int32_t(it);
            }
      }
    }
  };
  auto boxOf = [pts](const std::int32_t* ids, int n, double* lo, double* hi) {
    for (int i = 0; i < 3; ++i)
    {
      lo[i] = kInf;
      hi[i] = -kInf;
    }
    for (int v = 0; v < n; ++v)
      for (int i = 0; i < 3; ++i)
      {
        lo[i] = std::min(lo[i], pts[3 * std::int64_t(ids[v]) + i]);
        hi[i] = std::max(hi[i], pts[3 * std::int64_t(ids[v]) + i]);
      }
  };
  bin(totalTets, [&](std::int64_t t, double* lo, double* hi) { boxOf(this->Tets[std::size_t(t)].V, 4, lo, hi); },
    this->TetStart, this->TetBins);
  bin(std::int64_t(this->Boundary.size()),
    [&](std::int64_t f, double* lo, double* hi) { boxOf(this->Boundary[std::size_t(f)].V, 3, lo, hi); },
    this->FaceStart, this->FaceBins);

  std::int64_t occupied = 0;
  for (std::int64_t v = 0; v < voxels; ++v)
    occupied += this->TetStart[std::size_t(v + 1)] > this->TetStart[std::size_t(v)] ? 1 : 0;
  const double meanPerVoxel = double(this->TetBins.size()) / double(std::max<std::int64_t>(occupied, 1));
  this->MaxSteps = 1024 +
    std::int64_t(8.0 * (this->Dims[0] + this->Dims[1] + this->Dims[2]) * std::ceil(meanPerVoxel));
  if (error)
    error->clear();
  return true;
}

void RefractedRayTracer::VoxelOf(const double x[3], int idx[3]) const
{
  for (int i = 0; i < 3; ++i)
  {
    const double u = std::floor((x[i] - this->Lo[i]) * this->InvVoxel[i]);
    idx[i] = u < 0.0 ? 0 : (u >= this->Dims[i] - 1 ? this->Dims[i] - 1 : int(u));
  }
}

// ---- Trace ------------------------------------------------------------------------------

struct RefractedRayTracer::Hit
{
  double Lambda;
  std::int32_t Face; // index into Boundary
};

struct RefractedRayTracer::PathState
{
  double R[3]; // position
  double P[3]; // momentum, |P| = n
  double Dn;   // n - n0 where the last piece ended
  double Path = 0.0, Length = 0.0, Drift = 0.0; // Drift: squared
  bool Curved = false; // turned at this point by the curvature (header comment, "Robustness")
  double S, T; // the ray's (s, t)
};

void RefractedRayTracer::LoadPlanes(const Tet& tet, Geometry& geo) const
{
  const double* pts = this->Points.data();
  for (int v = 0; v < 4; ++v)
    geo.P[v] = pts + 3 * std::int64_t(tet.V[v]);
  geo.Cell = tet.Value >= 0;
  geo.F0 = geo.Cell ? this->CellDn[std::size_t(tet.Value)] : this->PointDn[std::size_t(tet.V[0])];
  for (int k = 0; k < 4; ++k)
  {
    const int p = int((tet.Bits >> (12 + 3 * k)) & 7u);
    const double* a = geo.P[kFaceVertex[k][kPerm[p][0]]];
    const double* b = geo.P[kFaceVertex[k][kPerm[p][1]]];
    const double* c = geo.P[kFaceVertex[k][kPerm[p][2]]];
    const double ab[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    const double ac[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    Cross(ab, ac, geo.M[k]);
    if (p >= 3)
      for (int i = 0; i < 3; ++i)
        geo.M[k][i] = -geo.M[k][i];
    geo.A[k] = a;
    geo.FV[k][0] = a;
    geo.FV[k][1] = b;
    geo.FV[k][2] = c;
    geo.Odd[k] = p >= 3;
  }
}

void RefractedRayTracer::ComputeGradient(const Tet& tet, const Geometry& geo, Gradient& out) const
{
  out = Gradient();
  if (geo.Cell)
    return;
  double f[4];
  for (int v = 0; v < 4; ++v)
    f[v] = this->PointDn[std::size_t(tet.V[v])];
  if (f[1] == f[0] && f[2] == f[0] && f[3] == f[0])
    return;
  // grad lambda_k = -M_k / det (det = 6 volume), so g = -sum_k (F_k - F_0) M_k / det.
  const double det = Det(geo.P[0], geo.P[1], geo.P[2], geo.P[3]);
  for (int i = 0; i < 3; ++i)
  {
    double s = 0.0;
    for (int k = 1; k < 4; ++k)
      s += (f[k] - f[0]) * geo.M[k][i];
    out.G[i] = -s / det;
  }
  out.Norm = std::sqrt(Dot(out.G, out.G));
}

void RefractedRayTracer::LoadGeometry(std::int32_t id, Geometry& geo) const
{
  this->LoadPlanes(this->Tets[std::size_t(id)], geo);
  const Gradient& g = this->Gradients[std::size_t(id)];
  geo.G[0] = g.G[0];
  geo.G[1] = g.G[1];
  geo.G[2] = g.G[2];
  geo.GNorm = g.Norm;
}

// m.(r - A) of face k for r within rounding of its plane, evaluated again from the face's
// vertex nearest to r (canonical order on ties) with the normal of the edges from it, so
// that a point on a vertex, or on an edge along an axis, gives exactly 0 (header comment,
// "Robustness"). The choice depends only on r and the face's positions: both tetrahedra
// of a face get exact negatives.
static double RefinedOffset(const double* const fv[3], bool odd, const double* r)
{
  int j = 0;
  double best = kInf;
  for (int i = 0; i < 3; ++i)
  {
    const double w[3] = { r[0] - fv[i][0], r[1] - fv[i][1], r[2] - fv[i][2] };
    const double l = Dot(w, w);
    if (l < best)
    {
      best = l;
      j = i;
    }
  }
  const double* v = fv[j];
  const double* w1 = fv[(j + 1) % 3];
  const double* w2 = fv[(j + 2) % 3];
  const double e1[3] = { w1[0] - v[0], w1[1] - v[1], w1[2] - v[2] };
  const double e2[3] = { w2[0] - v[0], w2[1] - v[1], w2[2] - v[2] };
  double m[3];
  Cross(e1, e2, m);
  const double rel[3] = { r[0] - v[0], r[1] - v[1], r[2] - v[2] };
  const double d = Dot(m, rel);
  return odd ? -d : d;
}

// The largest angle (rad) between the momentum and a face or edge that a slide along it
// takes as running along it: a ray held at a ridge meets it at angles of the order of its
// curvature over one short piece, far below this; a ray arriving across it, far above.
constexpr double kSlideAngle = 1e-4;

// One piece of path through a tetrahedron (header comment, "Inside a tetrahedron" and
// "The exit"): from st.R (on face `entry`, or inside when entry < 0) to the exit face,
// updating the position, momentum, excess at the end and the sums. False when the piece
// cannot be traced (a non-positive index, no exit found).
bool RefractedRayTracer::StepThrough(const Geometry& geo, int entry, bool slide, int edge,
  PathState& st, int& exitFace, bool& microBounce) const
{
  microBounce = false;
  const double dn0 = geo.Value(st.R);
  const double n00 = this->AmbientIndex + dn0;
  double p0[3] = { st.P[0], st.P[1], st.P[2] };
  double gs[3] = { geo.G[0], geo.G[1], geo.G[2] };
  double gn = geo.GNorm;
  // A slide only follows a face or an edge the ray already runs along: where the part of
  // the momentum it would remove is more than kSlideAngle of it, the ray is not held
  // there (it reached the face or edge at an angle) and takes an ordinary piece.
  const double pp = Dot(p0, p0);
  if (slide && edge >= 0)
  {
    double e[3];
    Cross(geo.M[entry], geo.M[edge], e);
    const double ee = Dot(e, e);
    const double pe = ee > 0.0 ? Dot(p0, e) : 0.0;
    if (!(pe * pe >= (1.0 - kSlideAngle * kSlideAngle) * pp * ee))
      edge = -1;
  }
  if (slide && edge < 0)
  {
    const double* m = geo.M[entry];
    const double pm = Dot(p0, m);
    if (!(pm * pm <= kSlideAngle * kSlideAngle * pp * Dot(m, m)))
      slide = false;
  }
  if (slide && edge >= 0)
  {
    // Sliding along the edge shared by the entry face and face `edge` (header comment):
    // the momentum and the gradient reduced to their parts along it (the gradient's is
    // the same in every tetrahedron holding the edge), so that the path follows it.
    double e[3];
    Cross(geo.M[entry], geo.M[edge], e);
    const double ee = Dot(e, e);
    if (!(ee > 0.0))
      return false;
    const double pe = Dot(p0, e) / ee, ge = Dot(gs, e) / ee;
    for (int i = 0; i < 3; ++i)
    {
      p0[i] = pe * e[i];
      gs[i] = ge * e[i];
    }
    gn = std::sqrt(Dot(gs, gs));
  }
  else if (slide)
  {
    // Sliding along the entry face (header comment): the normal parts of the momentum
    // and of the gradient removed, so that the path stays in the face's plane.
    const double* m = geo.M[entry];
    const double mm = Dot(m, m);
    const double pn = Dot(p0, m) / mm, gnn = Dot(gs, m) / mm;
    for (int i = 0; i < 3; ++i)
    {
      p0[i] -= pn * m[i];
      gs[i] -= gnn * m[i];
    }
    gn = std::sqrt(Dot(gs, gs));
  }
  const double plen = std::sqrt(Dot(p0, p0));
  if (!(n00 > 0.0) || !(plen > 0.0) || !std::isfinite(n00 + plen))
    return false;
  const double scale = n00 / plen;
  for (int i = 0; i < 3; ++i)
    p0[i] *= scale;
  const double* g = gs;
  const double a = Dot(g, p0);

  double d[4], v[4], mg[4];
  for (int k = 0; k < 4; ++k)
  {
    const double rel[3] = { st.R[0] - geo.A[k][0], st.R[1] - geo.A[k][1], st.R[2] - geo.A[k][2] };
    d[k] = k == entry || k == edge ? 0.0 : Dot(geo.M[k], rel);
    // Within rounding of the plane (of the normal, computed from the canonical first
    // vertex): evaluated again from the nearest vertex, where ties are exact.
    if (d[k] != 0.0 &&
      std::fabs(d[k]) <= 32.0 * kEps *
          (std::fabs(geo.M[k][0]) + std::fabs(geo.M[k][1]) + std::fabs(geo.M[k][2])) *
          (std::fabs(rel[0]) + std::fabs(rel[1]) + std::fabs(rel[2])))
      d[k] = RefinedOffset(geo.FV[k], geo.Odd[k], st.R);
    v[k] = Dot(geo.M[k], p0);
    mg[k] = Dot(geo.M[k], g);
  }
  // The curvature of a face the ray lies in (d = v = 0), for the tie rules: a normal
  // gradient below 1e-12 of |m| |g| is rounding (of the tetrahedron's gradient, or of a
  // slide's projection) whose sign is unknown, so it counts as zero (it would bend the
  // path out of the face by 1e-12 of |g| tau^2, below rounding).
  auto curvature = [&](int k) {
    return mg[k] * mg[k] <= 1e-24 * Dot(geo.M[k], geo.M[k]) * geo.GNorm * geo.GNorm ? 0.0 : mg[k];
  };

  // Exits by the straight order: immediate ones (already crossed, or tied), and, for the
  // straight line, the first ahead.
  int face = -1, immediateFace = -1;
  ExitKey best{ kInf, 0, 0 }, bestImmediate{ kInf, 0, 0 };
  for (int k = 0; k < 4; ++k)
  {
    if (k == edge)
      continue;
    ExitKey key;
    bool immediate;
    if (k == entry)
    {
      // Lying in the entry face, curving back out of it: a bounce of length 0 (the
      // straight tie rules do not apply to the face just crossed).
      if (slide || v[k] != 0.0 || !(curvature(k) > 0.0))
        continue;
      key = { 0.0, kInf, -geo.M[k][0] / mg[k] };
      immediate = true;
    }
    else if (gn > 0.0 && d[k] < 0.0)
      continue; // never an immediate exit, and the straight order is not used when curved
    else if (!FaceKey(d[k], v[k], geo.M[k], d[k] == 0.0 && v[k] == 0.0 ? curvature(k) : 0.0,
               !st.Curved, key, immediate))
      continue;
    if (immediate && (immediateFace < 0 || key < bestImmediate))
    {
      bestImmediate = key;
      immediateFace = k;
    }
    if (face < 0 || key < best)
    {
      best = key;
      face = k;
    }
  }
  double tau = 0.0;
  if (immediateFace >= 0)
  {
    face = immediateFace;
    tau = 0.0;
    if (bestImmediate.E1 == kInf)
      st.Curved = true;
  }
  else if (gn == 0.0)
  {
    if (face < 0)
      return false;
    tau = std::max(best.Real, 0.0);
  }
  else
  {
    // f_k(tau) = d + v tau + w C + u D, f_k' = v + w S + u C, w = n00 m.g, u = a m.g;
    // h >= |f_k''| = |m.g| n(tau), n(tau) = n00 (1 + G^2 C) + a S, bounds what a Newton
    // step from tau leaves.
    const double g2n = gn * gn;
    auto f = [&](int k, double x, double& fp, double& h) {
      const Kernels ker = Evaluate(gn, x);
      const double w = n00 * mg[k], u = a * mg[k];
      fp = v[k] + w * ker.S + u * ker.C;
      h = std::fabs(mg[k]) * (n00 * (1.0 + g2n * ker.C) + std::fabs(a) * ker.S);
      return d[k] + v[k] * x + w * ker.C + u * ker.D;
    };
    // A Newton step of length `step` from a point of slope fp lands within h step^2 /
    // (2 fp) of the root (Taylor with the remainder bounded by h): below half an ulp of
    // `next` (kEps is the unit roundoff), the iteration has nothing left to gain and the
    // evaluation that would show it is skipped.
    auto settled = [](double h, double step, double fp, double next) {
      return h * step * step <= kEps * fp * next;
    };
    double bestTau = kInf;
    face = -1;
    bool convex[4];
    for (int k = 0; k < 4; ++k)
      convex[k] = (d[k] == 0.0 && v[k] == 0.0 ? curvature(k) : mg[k]) > 0.0 && k != edge &&
        (k != entry || (v[k] < 0.0 && !slide));
    // The first root of the quadratic part d + v tau + w tau^2 / 2 of f (C = tau^2 / 2 +
    // O(X^2), D = O(tau^3)): within a relative O(G tau)^2 (and the cubic term) of the
    // root where G tau is small, the start of the searches below and the order they take
    // the faces in (the likely exit first, so that the others are mostly ruled out by
    // bounds). Without cancellation: w d >= 0 for concave faces (d < 0 < v: d >= 0 was an
    // immediate exit), the discriminant at least v^2 for convex ones (d <= 0). 0 where it
    // has no root (concave: the search starts at 0) or the face is not a quadratic
    // candidate; kInf for faces that are no candidates at all.
    double start[4];
    bool concave[4];
    for (int k = 0; k < 4; ++k)
    {
      start[k] = kInf;
      concave[k] = k != entry && k != edge && !(mg[k] > 0.0) && v[k] > 0.0;
      const double w = n00 * mg[k];
      if (concave[k])
      {
        const double disc = v[k] * v[k] - 2.0 * w * d[k];
        start[k] = disc >= 0.0 ? -2.0 * d[k] / (v[k] + std::sqrt(disc)) : 0.0;
      }
      else if (convex[k] && mg[k] > 0.0 && !(d[k] > 0.0))
      {
        const double root = std::sqrt(v[k] * v[k] - 2.0 * w * d[k]);
        start[k] = v[k] >= 0.0 ? -2.0 * d[k] / (v[k] + root) : (root - v[k]) / w;
        if (!(start[k] > 0.0) || !(gn * start[k] < 1.0))
          start[k] = 0.0; // left to the general search below
      }
      else if (convex[k])
        start[k] = 0.0;
    }
    // Concave (and flat) faces: Newton from the left, increasing to the first root. The
    // straight estimate -d / v is a lower bound (f lies below its tangent at 0): a face
    // whose estimate is past the best exit is not crossed first. The quadratic start is
    // on the left when f < 0 and f' > 0 there (the concave f rises to its peak; below it,
    // f < 0 lies left of its first root); f >= 0 with f' > 0 is on the rise past the
    // first root, and the tangent's root lies left of it (the tangent lies above f).
    // Otherwise, from tau = 0.
    auto solveConcave = [&](int k) {
      if (!(-d[k] < bestTau * v[k]))
        return;
      double x = 0.0, fp = v[k], fx = d[k], h = std::fabs(mg[k]) * n00;
      bool found = false;
      const double x0 = start[k];
      if (x0 > 0.0)
      {
        double fp0, h0;
        const double f0 = f(k, x0, fp0, h0);
        if (fp0 > 0.0 && f0 < 0.0 && std::isfinite(f0))
        {
          x = x0;
          fx = f0;
          fp = fp0;
          h = h0;
        }
        else if (fp0 > 0.0 && f0 >= 0.0 && std::isfinite(f0))
        {
          const double x1 = x0 - f0 / fp0;
          if (x1 > 0.0)
          {
            double fp1, h1;
            const double f1 = f(k, x1, fp1, h1);
            if (f1 == 0.0)
            {
              x = x1;
              found = true;
            }
            else if (f1 < 0.0 && fp1 > 0.0)
            {
              x = x1;
              fx = f1;
              fp = fp1;
              h = h1;
            }
          }
        }
      }
      for (int it = 0; it < 100 && !found; ++it)
      {
        if (!(fp > 0.0))
          break;
        const double step = fx / fp;
        const double next = x - step;
        if (!(next > x))
        {
          found = true;
          break;
        }
        if (next >= bestTau)
          break;
        if (settled(h, step, fp, next))
        {
          x = next;
          found = true;
          break;
        }
        x = next;
        fx = f(k, x, fp, h);
        if (fx >= 0.0)
        {
          found = true;
          break;
        }
      }
      if (found && x < bestTau)
      {
        bestTau = x;
        face = k;
      }
    };
    // Convex faces with d <= 0: f < 0 just after 0 and f'' > 0, so f crosses zero once
    // ahead, rising. f(best exit) <= 0 rules the face out (f < 0 up to there). A point
    // with f > 0 is past the root; from one with f <= 0 and f' > 0 the Newton step lands
    // past it (f lies above its tangents); from there Newton decreases monotonically to
    // the root. A face that fails these checks is left to the general search below.
    auto solveConvex = [&](int k) {
      double x = start[k], fp, h;
      if (bestTau < x)
        x = bestTau;
      double fx = f(k, x, fp, h);
      if (!std::isfinite(fx) || !std::isfinite(fp))
        return;
      bool found = false;
      if (!(fx > 0.0))
      {
        if (x == bestTau)
        {
          convex[k] = false; // inside up to the best exit: not crossed first
          return;
        }
        if (!(fp > 0.0))
          return;
        const double step = fx / fp;
        x -= step;
        if (fx == 0.0 || settled(h, step, fp, x))
          found = true;
        else
        {
          fx = f(k, x, fp, h);
          found = !(fx > 0.0); // the root, within rounding
        }
      }
      for (int it = 0; it < 100 && !found; ++it)
      {
        if (!(fp > 0.0))
          break;
        const double step = fx / fp;
        const double next = x - step;
        if (!(next < x))
        {
          found = true;
          break;
        }
        if (settled(h, step, fp, next))
        {
          x = next;
          found = true;
          break;
        }
        x = next;
        fx = f(k, x, fp, h);
        found = fx <= 0.0 || it == 99;
      }
      if (!found)
        return;
      convex[k] = false;
      if (x >= 0.0 && x < bestTau)
      {
        bestTau = x;
        face = k;
      }
    };
    auto solve = [&](int k) {
      if (concave[k])
        solveConcave(k);
      else if (convex[k] && start[k] > 0.0)
        solveConvex(k);
      else if (convex[k] && bestTau < kInf)
      {
        // No quadratic start (the entry face curving back, G tau >= 1 at the estimate):
        // inside up to the best exit (f < 0 on [0, best], convex) rules it out.
        double fp, h;
        if (!(f(k, bestTau, fp, h) > 0.0))
          convex[k] = false;
      }
    };
    // The face of the earliest quadratic root first, then the others.
    int first = -1;
    for (int k = 0; k < 4; ++k)
      if (start[k] > 0.0 && start[k] < kInf && (first < 0 || start[k] < start[first]))
        first = k;
    if (first >= 0)
      solve(first);
    for (int k = 0; k < 4; ++k)
      if (k != first)
        solve(k);
    bool anyConvex = false;
    for (int k = 0; k < 4; ++k)
      anyConvex = anyConvex || convex[k];
    double size = 0.0;
    for (int k = 1; k < 4 && anyConvex; ++k)
      for (int i = 0; i < 3; ++i)
        size = std::max(size, std::fabs(geo.P[k][i] - geo.P[0][i]));
    double right = size / n00;
    for (int k = 0; k < 4 && anyConvex; ++k)
      if (k != entry && k != edge && v[k] > 0.0 && -d[k] / v[k] > 0.0)
        right = std::min(right, -d[k] / v[k]);
    for (int it = 0; it < 200 && anyConvex && right < bestTau; ++it)
    {
      bool out = false;
      for (int k = 0; k < 4 && !out; ++k)
      {
        if (!convex[k])
          continue;
        double fp, h;
        const double fx = f(k, right, fp, h);
        if (!std::isfinite(fx))
          return false;
        out = fx > 0.0;
      }
      if (out)
        break;
      right *= 2.0;
      if (!(gn * right < 700.0)) // cosh overflows beyond: no crossing within reach
        break;
    }
    right = std::min(right, bestTau);
    for (int k = 0; k < 4; ++k)
    {
      if (!convex[k])
        continue;
      double x = right;
      bool tangent = false;
      if (k != entry && v[k] > 0.0 && -d[k] / v[k] <= x)
      {
        x = std::max(-d[k] / v[k], 0.0);
        tangent = true;
      }
      double fp, h;
      double fx = f(k, x, fp, h);
      if (!std::isfinite(fx) || !std::isfinite(fp))
        return false;
      bool found = false;
      if (!(fx > 0.0))
      {
        // Inside at the start: past the straight estimate only by rounding (the root is
        // there), else inside on all of [0, right] (convex) and no earlier exit.
        if (!tangent)
          continue;
        found = true;
      }
      // (A double root, the ray tangent to the face where it curves out, converges only
      // linearly: after the last iteration x is still an upper bound, within 2^-100 of x.)
      for (int it = 0; it < 100 && !found; ++it)
      {
        if (!(fp > 0.0))
          break; // left of its minimum: never crossed from inside (outside all along)
        const double next = x - fx / fp;
        if (!(next < x))
        {
          found = true;
          break;
        }
        x = next;
        fx = f(k, x, fp, h);
        found = fx <= 0.0 || it == 99;
      }
      if (found && x >= 0.0 && x < bestTau)
      {
        bestTau = x;
        face = k;
      }
    }
    if (face < 0)
      return false;
    tau = bestTau;
  }

  // The state at tau (header comment's closed forms).
  const Kernels ker = Evaluate(gn, tau);
  const double cr = n00 * ker.C + a * ker.D, cp = n00 * ker.S + a * ker.C;
  const double g2 = gn * gn;
  double pz = p0[2] + n00; // n00 + p0z without cancellation
  if (p0[2] < 0.0)
    pz = (p0[0] * p0[0] + p0[1] * p0[1]) / (n00 - p0[2]);
  double path = n00 * dn0 * tau;
  double length = pz * tau;
  if (gn > 0.0)
  {
    const double x = gn * tau;
    const double intDelta = n00 * g2 * ker.D + a * ker.C;
    const double intDelta2 = n00 * n00 * g2 * g2 * tau * tau * tau * tau * tau * Q5(x) +
      n00 * a * g2 * ker.C * ker.C + a * a * 2.0 * tau * tau * tau * Sh3(2.0 * x);
    path += (n00 + dn0) * intDelta + intDelta2;
    const double b = g[0] * p0[0] + g[1] * p0[1] + g[2] * pz;
    length += ker.D * (n00 * (g[0] * g[0] + g[1] * g[1]) + g[2] * b) + ker.C * b;
  }
  for (int i = 0; i < 3; ++i)
  {
    st.R[i] += p0[i] * tau + cr * g[i];
    st.P[i] = p0[i] + cp * g[i];
  }
  st.Dn = dn0 + n00 * g2 * ker.C + a * ker.S;
  st.Path += path;
  st.Length += length;
  // The squared drift (Trace takes the root of the largest): no hypot per piece.
  const double ds = st.R[0] - st.S, dt = st.R[1] - st.T;
  st.Drift = std::max(st.Drift, ds * ds + dt * dt);
  if (tau > 0.0)
    st.Curved = false;
  exitFace = face;
  // A bounce off the entry face shorter than kMicroBounce of the tetrahedron's size
  // (|M| is twice a face's area): the ray rides a ridge of the interpolant (both sides
  // bend it back to the face) with a vanishing normal speed; the caller slides it instead.
  // A slide as short: it left at once through another face (an edge of two ridges).
  if ((face == entry || slide) && gn > 0.0)
  {
    double area2 = 0.0;
    for (int k = 0; k < 4; ++k)
      area2 = std::max(area2, std::sqrt(Dot(geo.M[k], geo.M[k])));
    microBounce = n00 * tau < kMicroBounce * std::sqrt(area2);
  }
  return true;
}

bool RefractedRayTracer::NextEntry(
  const double o[3], const double dir[3], double lambdaMin, Hit& hit) const
{
  const double widen = 1e-10 * this->Diagonal;
  const double lo[3] = { this->Lo[0] - widen, this->Lo[1] - widen, this->Lo[2] - widen };
  const double hi[3] = { this->Hi[0] + widen, this->Hi[1] + widen, this->Hi[2] + widen };
  double l0 = lambdaMin, l1 = kInf;
  if (!ClipToBox(lo, hi, o, dir, l0, l1))
    return false;
  const double q[3] = { o[0] + l0 * dir[0], o[1] + l0 * dir[1], o[2] + l0 * dir[2] };
  int idx[3];
  this->VoxelOf(q, idx);
  int step[3];
  double tMax[3], tDelta[3];
  for (int i = 0; i < 3; ++i)
  {
    if (dir[i] > 0.0)
    {
      step[i] = 1;
      tMax[i] = (this->Lo[i] + (idx[i] + 1) * this->VoxelSize[i] - o[i]) / dir[i];
      tDelta[i] = this->VoxelSize[i] / dir[i];
    }
    else if (dir[i] < 0.0)
    {
      step[i] = -1;
      tMax[i] = (this->Lo[i] + idx[i] * this->VoxelSize[i] - o[i]) / dir[i];
      tDelta[i] = -this->VoxelSize[i] / dir[i];
    }
    else
    {
      step[i] = 0;
      tMax[i] = kInf;
      tDelta[i] = kInf;
    }
  }
  // Watertight ray/triangle test (Woop, Benthin & Wald 2013): shear so that the ray runs
  // along the axis kz; edge functions of the sheared vertices, ties (zero) counted as
  // hits. An edge shared by two faces gives exactly opposite values in both.
  int kz = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(dir[i]) > std::fabs(dir[kz]))
      kz = i;
  int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
  if (dir[kz] < 0.0)
    std::swap(kx, ky);
  const double sx = dir[kx] / dir[kz], sy = dir[ky] / dir[kz], sz = 1.0 / dir[kz];
  const double* pts = this->Points.data();
  double best = kInf;
  std::int32_t bestFace = -1;
  for (int guard = 0; guard < 4 * (this->Dims[0] + this->Dims[1] + this->Dims[2]) + 8; ++guard)
  {
    const std::int64_t vox = idx[0] + std::int64_t(this->Dims[0]) * (idx[1] + std::int64_t(this->Dims[1]) * idx[2]);
    for (std::int64_t e = this->FaceStart[std::size_t(vox)]; e < this->FaceStart[std::size_t(vox + 1)]; ++e)
    {
      const std::int32_t fi = this->FaceBins[std::size_t(e)];
      const BoundaryFace& bf = this->Boundary[std::size_t(fi)];
      const double* va = pts + 3 * std::int64_t(bf.V[0]);
      const double* vb = pts + 3 * std::int64_t(bf.V[1]);
      const double* vc = pts + 3 * std::int64_t(bf.V[2]);
      // Front-facing only: the ray crosses the face into its tetrahedron.
      const double ab[3] = { vb[0] - va[0], vb[1] - va[1], vb[2] - va[2] };
      const double ac[3] = { vc[0] - va[0], vc[1] - va[1], vc[2] - va[2] };
      double m[3];
      Cross(ab, ac, m);
      if (!(bf.Sign * Dot(m, dir) < 0.0))
        continue;
      const double A[3] = { va[0] - o[0], va[1] - o[1], va[2] - o[2] };
      const double B[3] = { vb[0] - o[0], vb[1] - o[1], vb[2] - o[2] };
      const double C[3] = { vc[0] - o[0], vc[1] - o[1], vc[2] - o[2] };
      const double ax = A[kx] - sx * A[kz], ay = A[ky] - sy * A[kz];
      const double bx = B[kx] - sx * B[kz], by = B[ky] - sy * B[kz];
      const double cx = C[kx] - sx * C[kz], cy = C[ky] - sy * C[kz];
      const double U = cx * by - cy * bx;
      const double V = ax * cy - ay * cx;
      const double W = bx * ay - by * ax;
      if ((U < 0.0 || V < 0.0 || W < 0.0) && (U > 0.0 || V > 0.0 || W > 0.0))
        continue;
      const double det = U + V + W;
      if (det == 0.0)
        continue;
      const double lambda = (U * sz * A[kz] + V * sz * B[kz] + W * sz * C[kz]) / det;
      if (!(lambda > lambdaMin))
        continue;
      if (lambda < best || (lambda == best && fi < bestFace))
      {
        best = lambda;
        bestFace = fi;
      }
    }
    const double exitLambda = std::min({ tMax[0], tMax[1], tMax[2] });
    if (best <= exitLambda || exitLambda > l1)
      break;
    const int axis = tMax[0] <= tMax[1] ? (tMax[0] <= tMax[2] ? 0 : 2) : (tMax[1] <= tMax[2] ? 1 : 2);
    idx[axis] += step[axis];
    if (idx[axis] < 0 || idx[axis] >= this->Dims[axis])
      break;
    tMax[axis] += tDelta[axis];
  }
  if (bestFace < 0)
    return false;
  hit.Lambda = best;
  hit.Face = bestFace;
  return true;
}

std::int32_t RefractedRayTracer::Locate(const double r[3], const double p[3], std::int32_t exclude) const
{
  for (int i = 0; i < 3; ++i)
    if (!(r[i] >= this->Lo[i] - 1e-10 * this->Diagonal && r[i] <= this->Hi[i] + 1e-10 * this->Diagonal))
      return -1;
  int idx[3];
  this->VoxelOf(r, idx);
  const std::int64_t vox = idx[0] + std::int64_t(this->Dims[0]) * (idx[1] + std::int64_t(this->Dims[1]) * idx[2]);
  const double plen = std::sqrt(Dot(p, p));
  const double rsize = std::max({ std::fabs(r[0]), std::fabs(r[1]), std::fabs(r[2]) });
  const double* pts = this->Points.data();
  std::int32_t best = -1;
  double bestAdvance = 0.0;
  Geometry geo;
  for (std::int64_t e = this->TetStart[std::size_t(vox)]; e < this->TetStart[std::size_t(vox + 1)]; ++e)
  {
    const std::int32_t id = this->TetBins[std::size_t(e)];
    if (id == exclude)
      continue;
    const Tet& tet = this->Tets[std::size_t(id)];
    double lo[3] = { kInf, kInf, kInf }, hi[3] = { -kInf, -kInf, -kInf };
    for (int v = 0; v < 4; ++v)
      for (int i = 0; i < 3; ++i)
      {
        lo[i] = std::min(lo[i], pts[3 * std::int64_t(tet.V[v]) + i]);
        hi[i] = std::max(hi[i], pts[3 * std::int64_t(tet.V[v]) + i]);
      }
    const double size = std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] });
    const double tol = 1e-12 * (size + rsize);
    if (r[0] < lo[0] - tol || r[0] > hi[0] + tol || r[1] < lo[1] - tol || r[1] > hi[1] + tol ||
      r[2] < lo[2] - tol || r[2] > hi[2] + tol)
      continue;
    this->LoadGeometry(id, geo);
    bool inside = true, immediate = false;
    double advance = kInf;
    for (int k = 0; k < 4 && inside && !immediate; ++k)
    {
      const double rel[3] = { r[0] - geo.A[k][0], r[1] - geo.A[k][1], r[2] - geo.A[k][2] };
      const double d = Dot(geo.M[k], rel);
      const double m = std::sqrt(Dot(geo.M[k], geo.M[k]));
      inside = d <= tol * m;
      // The straight exit order of StepThrough: a tet the ray would leave at once (by the
      // tie rules too: perturbed outside a face it lies in) does not take it on.
      ExitKey key;
      if (FaceKey(d, Dot(geo.M[k], p), geo.M[k], 0.0, true, key, immediate) && !immediate)
        advance = std::min(advance, key.Real);
    }
    // The straight advance inside it, as a length: at least 1e-9 of its size.
    if (!inside || immediate || !(advance * plen > 1e-9 * size) || !(advance * plen > bestAdvance))
      continue;
    best = id;
    bestAdvance = advance * plen;
  }
  return best;
}

void RefractedRayTracer::Trace(double s, double t, RefractedRay& ray) const
{
  ray = RefractedRay();
  const double n0 = this->AmbientIndex;
  PathState st;
  st.S = s;
  st.T = t;
  st.R[0] = s;
  st.R[1] = t;
  st.R[2] = this->ZEntry;
  double dir[3] = { 0.0, 0.0, -1.0 };
  st.P[0] = st.P[1] = 0.0;
  st.P[2] = -n0;
  st.Dn = 0.0;
  bool outside = true, slide = false;
  int edge = -1;
  // The last slide: its tetrahedron, face, exit face, whether it was short, its step
  // (header comment, "Ridges"); pieces shorter than kMicroBounce in a row.
  std::int32_t slideTet = -1;
  int slideFace = -1, slideExit = -1;
  bool slideShort = false;
  std::int64_t slideStep = 0;
  int shortPieces = 0;
  double lambdaMin = 0.0;
  std::int32_t cur = -1;
  int entry = -1;
  std::int32_t tets = 0;
  Geometry geo, other;
  RayStatus status = RayStatus::Passed;
  bool done = false;
  for (std::int64_t steps = 0; !done; ++steps)
  {
    if (steps >= this->MaxSteps)
    {
      status = RayStatus::Stuck;
      break;
    }
    if (outside)
    {
      Hit hit;
      if (this->Tets.empty() || !this->NextEntry(st.R, dir, lambdaMin, hit))
      {
        if (dir[2] < 0.0)
        {
          const double lambda = (this->ZExit - st.R[2]) / dir[2];
          st.Length += lambda * Bend(dir);
          st.R[0] += lambda * dir[0];
          st.R[1] += lambda * dir[1];
          st.R[2] = this->ZExit; // on the plane by definition (R + lambda dir rounds)
          status = RayStatus::Passed;
        }
        else
          status = RayStatus::Reflected;
        break;
      }
      st.Length += hit.Lambda * Bend(dir);
      for (int i = 0; i < 3; ++i)
        st.R[i] += hit.Lambda * dir[i];
      const BoundaryFace& bf = this->Boundary[std::size_t(hit.Face)];
      this->LoadGeometry(bf.Tet, geo);
      const double dn2 = geo.Value(st.R);
      const double* m = geo.M[bf.Face];
      const double ml = std::sqrt(Dot(m, m));
      const double inward[3] = { -m[0] / ml, -m[1] / ml, -m[2] / ml };
      double out[3];
      if (dn2 != 0.0 && !Refract(dir, inward, n0, n0 + dn2, dn2, out))
      {
        std::copy(out, out + 3, dir); // reflected off the data
        lambdaMin = this->ReentryDistance;
        continue;
      }
      if (dn2 != 0.0)
        std::copy(out, out + 3, dir);
      for (int i = 0; i < 3; ++i)
        st.P[i] = (n0 + dn2) * dir[i];
      cur = bf.Tet;
      entry = bf.Face;
      outside = false;
      st.Curved = false;
      continue;
    }

    this->LoadGeometry(cur, geo);
    int k = -1;
    bool micro = false;
    if (slide)
    {
      slideTet = cur;
      slideFace = entry;
      slideStep = steps;
    }
    const bool wasSliding = slide;
    const double start[3] = { st.R[0], st.R[1], st.R[2] };
    const bool ok = this->StepThrough(geo, entry, slide, edge, st, k, micro);
    if (wasSliding)
    {
      slideExit = k;
      slideShort = micro;
      micro = false;
    }
    slide = false;
    edge = -1;
    if (!ok)
    {
      status = RayStatus::Stuck;
      break;
    }
    ++tets;
    const Tet& tet = this->Tets[std::size_t(cur)];
    // Pieces shorter than kMicroBounce of their tetrahedra in a row (only a varying
    // field holds a ray).
    double extent = 0.0;
    if (geo.GNorm > 0.0)
    {
      double advance = 0.0;
      for (int i = 0; i < 3; ++i)
      {
        advance = std::max(advance, std::fabs(st.R[i] - start[i]));
        for (int v = 1; v < 4; ++v)
          extent = std::max(extent, std::fabs(geo.P[v][i] - geo.P[0][i]));
      }
      shortPieces = advance < kMicroBounce * extent ? shortPieces + 1 : 0;
    }
    else
      shortPieces = 0;
    if (shortPieces >= kTrapPieces)
    {
      // Held near an edge (a ridge line the ray circles in ever shorter pieces): slide
      // along the edge of this tetrahedron within kMicroBounce of its size, the one most
      // along the momentum, from where the last piece ended.
      int best[2] = { -1, -1 };
      double bestAlign = -1.0;
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b)
        {
          const double e[3] = { geo.P[b][0] - geo.P[a][0], geo.P[b][1] - geo.P[a][1],
            geo.P[b][2] - geo.P[a][2] };
          const double w[3] = { st.R[0] - geo.P[a][0], st.R[1] - geo.P[a][1],
            st.R[2] - geo.P[a][2] };
          double c[3];
          Cross(w, e, c);
          const double ee = Dot(e, e);
          if (!(Dot(c, c) <= kMicroBounce * kMicroBounce * extent * extent * ee))
            continue;
          const double pe = Dot(st.P, e);
          const double align = pe * pe / ee;
          if (align > bestAlign)
          {
            bestAlign = align;
            best[0] = a;
            best[1] = b;
          }
        }
      if (best[0] >= 0)
      {
        // The faces holding edge (a, b) are those opposite the other two vertices.
        int f[2], n = 0;
        for (int v = 0; v < 4; ++v)
          if (v != best[0] && v != best[1])
            f[n++] = v;
        entry = f[0];
        edge = f[1];
        slide = true;
        shortPieces = 0;
        continue;
      }
    }
    if (micro && tet.N[k] >= 0 && !((tet.Bits >> (8 + k)) & 1u))
    {
      // A micro bounce on a ridge (the tetrahedron across the face, where the index is
      // continuous, bends the ray back too): slide along the face there. On a slope (the
      // other side bends it on, away from the face) the ray simply crosses below.
      const int across = int((tet.Bits >> (2 * k)) & 3u);
      this->LoadGeometry(tet.N[k], other);
      if (Dot(other.M[across], other.G) > 0.0)
      {
        // Back to the tetrahedron of the last slide, which left it at once (a short
        // piece) by another face, on either of these faces: the ray is held on the edge
        // of the two (a ridge line of the interpolant); it slides along that edge.
        if (tet.N[k] == slideTet && slideShort && slideFace != slideExit &&
          steps - slideStep <= 8 && (across == slideFace || across == slideExit))
          edge = across == slideFace ? slideExit : slideFace;
        entry = across;
        cur = tet.N[k];
        slide = true;
        continue;
      }
    }
    const double n1 = n0 + st.Dn;
    std::int32_t next = tet.N[k];
    int nextEntry = next >= 0 ? int((tet.Bits >> (2 * k)) & 3u) : -1;
    bool jump = next >= 0 && ((tet.Bits >> (8 + k)) & 1u);
    if (next < 0)
    {
      // A boundary face: into another tetrahedron there (overlap, non-conforming block,
      // re-entrant corner), else out of the data.
      next = this->Locate(st.R, st.P, cur);
      nextEntry = -1;
      jump = true;
    }
    double dn2 = 0.0;
    if (next >= 0 && jump)
    {
      this->LoadGeometry(next, other);
      dn2 = other.Value(st.R);
    }
    if (jump && dn2 != st.Dn)
    {
      double out[3];
      const double n2 = n0 + dn2;
      if (!(n2 > 0.0))
      {
        status = RayStatus::Stuck;
        break;
      }
      // (The unit normal only here: a root and three divisions that most steps, inside a
      // continuous field, do not need.)
      const double* m = geo.M[k];
      const double ml = std::sqrt(Dot(m, m));
      const double outward[3] = { m[0] / ml, m[1] / ml, m[2] / ml };
      if (!Refract(st.P, outward, n1, n2, dn2 - st.Dn, out))
      {
        // Total internal reflection: back into this tetrahedron through face k.
        for (int i = 0; i < 3; ++i)
          st.P[i] = n1 * out[i];
        entry = k;
        continue;
      }
      for (int i = 0; i < 3; ++i)
        st.P[i] = n2 * out[i];
      st.Dn = dn2;
    }
    if (next >= 0)
    {
      cur = next;
      entry = nextEntry;
      continue;
    }
    // Out of the data, straight on in n0.
    const double pl = std::sqrt(Dot(st.P, st.P));
    for (int i = 0; i < 3; ++i)
      dir[i] = st.P[i] / pl;
    outside = true;
    lambdaMin = this->ReentryDistance;
    cur = -1;
  }
  for (int i = 0; i < 3; ++i)
  {
    ray.Exit[i] = st.R[i];
    ray.Direction[i] = dir[i];
  }
  if (status == RayStatus::Stuck && !outside)
  {
    const double pl = std::sqrt(Dot(st.P, st.P));
    for (int i = 0; i < 3; ++i)
      ray.Direction[i] = st.P[i] / pl;
  }
  ray.PathExcess = st.Path;
  ray.LengthExcess = st.Length;
  ray.MaxDrift = std::sqrt(st.Drift);
  ray.Tets = tets;
  ray.Status = status;
}

} // namespace flowimaging
