#include "CellChords.h"

#include "Numerics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace flowimaging
{
namespace
{
// Canonical (lexicographic) order of view-coordinate points.
bool Less(const double* p, const double* q)
{
  if (p[0] != q[0])
    return p[0] < q[0];
  if (p[1] != q[1])
    return p[1] < q[1];
  return p[2] < q[2];
}

// The order that picks quad diagonals: lexicographic on coordinates quantised to
// `quantum` (0: exact), then on the exact coordinates (a strict total order, so the two
// cells of a face always agree). Quantising makes the choice stable when tied vertices
// (symmetric grids) round differently, e.g. far from the origin, at other scales or under
// a tiny rotation of the view; otherwise the interpolant would change on such faces.
// Each vertex's quantised coordinates (`key`) are found once per cell (QuantisedKey);
// DiagonalLess compares them, then the exact coordinates.
// floor(x), without a library call: through a 64-bit integer where |x| < 2^52 (larger
// doubles are integers already; NaN stays NaN).
inline double Floor(double x)
{
  if (!(std::fabs(x) < 4503599627370496.0)) // 2^52
    return x;
  const double t = double(static_cast<std::int64_t>(x)); // x rounded towards zero
  return t - double(t > x);
}

// `scale` is 1 / quantum when that is exact (a power-of-two quantum), else 0: then
// p * scale equals p / quantum bit for bit and costs a product instead of a division.
void QuantisedKey(const double* p, double quantum, double scale, double key[3])
{
  // Bins centred on multiples of the quantum: "round" coordinates (multiples of powers of
  // two, common in generated grids) sit mid-bin, not on a bin boundary. (quantum 0: all
  // keys equal, the exact order decides.)
  for (int i = 0; i < 3; ++i)
    key[i] = quantum > 0.0 ? Floor((scale > 0.0 ? p[i] * scale : p[i] / quantum) + 0.5) : 0.0;
}

// 1 / quantum when it is exact (quantum a positive normal power of two whose inverse is
// normal too), else 0.
double ExactInverse(double quantum)
{
  std::uint64_t bits;
  std::memcpy(&bits, &quantum, sizeof(bits));
  const std::uint64_t exponent = bits >> 52, mantissa = bits & ((std::uint64_t(1) << 52) - 1);
  // (Sign bit clear, exponent neither 0 nor all ones, mantissa 0: +2^(e - 1023); its
  // inverse is normal for e - 1023 in [-1022, 1022].)
  const bool power = mantissa == 0 && exponent >= 1 && exponent <= 2045;
  return power ? 1.0 / quantum : 0.0;
}

bool DiagonalLess(const double* keyP, const double* p, const double* keyQ, const double* q)
{
  for (int i = 0; i < 3; ++i)
    if (keyP[i] != keyQ[i])
      return keyP[i] < keyQ[i];
  return Less(p, q);
}

// Local edge index of the tet edge (a, b), a < b.
int EdgeIndex(int a, int b)
{
  static const int table[4][4] = { { -1, 0, 1, 2 }, { 0, -1, 3, 4 }, { 1, 3, -1, 5 },
    { 2, 4, 5, -1 } };
  return table[a][b];
}

// ---- Exact orientation predicate ---------------------------------------------------
// sign of orient(p, q, x) = (q.s - p.s)(x.t - p.t) - (q.t - p.t)(x.s - p.s), exact for the
// double inputs. A floating-point filter decides almost every case; near zero the value
// is recomputed exactly from error-free transformations (Knuth's TwoSum/TwoDiff, TwoProduct
// by fused multiply-add) summed into a non-overlapping expansion (Shewchuk 1997), whose
// most significant component carries the sign. Exact signs make the tie rules consistent:
// the symbolic perturbation then holds, and every ray meets a shared face from both sides.

// Shewchuk's error bound of the filtered 2-D orientation: (3 + 16 eps) eps, eps = 2^-53.
constexpr double kOrientErrorBound = (3.0 + 16.0 * kEps) * kEps;

inline void TwoSum(double a, double b, double& x, double& y)
{
  x = a + b;
  const double bv = x - a;
  const double av = x - bv;
  y = (a - av) + (b - bv);
}

inline void TwoDiff(double a, double b, double& x, double& y)
{
  x = a - b;
  const double bv = a - x;
  const double av = x + bv;
  y = (a - av) + (bv - b);
}

inline void TwoProduct(double a, double b, double& x, double& y)
{
  x = a * b;
  y = std::fma(a, b, -x);
}

// Exact sign of (a_hi + a_lo)(b_hi + b_lo) - (c_hi + c_lo)(d_hi + d_lo).
int ExactSign(const double a[2], const double b[2], const double c[2], const double d[2])
{
  double terms[16];
  int n = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
    {
      TwoProduct(a[i], b[j], terms[n], terms[n + 1]);
      n += 2;
      TwoProduct(c[i], d[j], terms[n], terms[n + 1]);
      terms[n] = -terms[n];
      terms[n + 1] = -terms[n + 1];
      n += 2;
    }
  // Grow a non-overlapping expansion term by term (zero components dropped).
  double expansion[17];
  int length = 0;
  for (int k = 0; k < n; ++k)
  {
    double q = terms[k];
    int out = 0;
    for (int i = 0; i < length; ++i)
    {
      double sum, err;
      TwoSum(q, expansion[i], sum, err);
      q = sum;
      if (err != 0.0)
        expansion[out++] = err;
    }
    if (q != 0.0)
      expansion[out++] = q;
    length = out;
  }
  for (int i = length - 1; i >= 0; --i)
    if (expansion[i] != 0.0)
      return expansion[i] > 0.0 ? 1 : -1;
  return 0;
}

// Sign of orient(p, q, x), with the floating value `value` computed from the rounded
// differences ds = q.s - p.s, dt = q.t - p.t.
int OrientSign(const double* p, const double* q, double xs, double xt, double ds, double dt,
  double& value)
{
  const double left = ds * (xt - p[1]);
  const double right = dt * (xs - p[0]);
  value = left - right;
  const double bound = kOrientErrorBound * (std::fabs(left) + std::fabs(right));
  if (value > bound)
    return 1;
  if (value < -bound)
    return -1;
  double a[2], b[2], c[2], d[2];
  TwoDiff(q[0], p[0], a[0], a[1]);
  TwoDiff(xt, p[1], b[0], b[1]);
  TwoDiff(q[1], p[1], c[0], c[1]);
  TwoDiff(xs, p[0], d[0], d[1]);
  return ExactSign(a, b, c, d);
}


// Boundary faces with outward orientation, VTK vertex order.
const int kHexFaces[6][4] = { { 0, 4, 7, 3 }, { 1, 2, 6, 5 }, { 0, 1, 5, 4 }, { 3, 7, 6, 2 },
  { 0, 3, 2, 1 }, { 4, 5, 6, 7 } };
const int kWedgeTriangles[2][3] = { { 0, 1, 2 }, { 3, 5, 4 } };
const int kWedgeQuads[3][4] = { { 0, 3, 4, 1 }, { 1, 4, 5, 2 }, { 2, 5, 3, 0 } };

struct Builder
{
  CellTets& Out;
  int Centroid;
  int Diagonals; // bit q: quad q split from its second vertex (ChooseDiagonals)
  int Quads = 0;

  void Triangle(int a, int b, int c)
  {
    int* tet = this->Out.Tets[this->Out.NumberOfTets++];
    tet[0] = a;
    tet[1] = b;
    tet[2] = c;
    tet[3] = this->Centroid;
  }

  // The next quad (a, b, c, d), in cyclic order, split along its diagonal; both triangles
  // keep the quad's orientation.
  void Quad(int a, int b, int c, int d)
  {
    if (!(this->Diagonals >> this->Quads++ & 1))
    {
      this->Triangle(a, b, c);
      this->Triangle(a, c, d);
    }
    else
    {
      this->Triangle(b, c, d);
      this->Triangle(b, d, a);
    }
  }
};

// Bits of quads q[0..n) (vertices in cyclic order) of vertices `p` with quantised keys
// `keys`: bit i is 0 when quad i's canonical smallest vertex is its first or third (split
// along that diagonal), 1 when its second or fourth.
int QuadDiagonals(const double* const p[], const double (*keys)[3], const int (*quads)[4], int n)
{
  int bits = 0;
  for (int i = 0; i < n; ++i)
  {
    const int* q = quads[i];
    int m = 0;
    for (int k = 1; k < 4; ++k)
      if (DiagonalLess(keys[q[k]], p[q[k]], keys[q[m]], p[q[m]]))
        m = k;
    bits |= (m & 1) << i;
  }
  return bits;
}

// A voxel is a hexahedron with vertices 2 <-> 3 and 6 <-> 7 exchanged.
const int kVoxelToHex[8] = { 0, 1, 3, 2, 4, 5, 7, 6 };

// Canonical rank of each of n vertices (ties between coincident vertices by index).
void Ranks(const double (*p)[3], int n, int* rank)
{
#if defined(__SSE2__)
  // Where the first coordinates are all distinct (nearly always), the order is theirs:
  // rank[a] = #{b : s_b < s_a}, counted two vertices a at a time; each s_a equals only
  // itself then (a NaN equals nothing, and goes to the general rule below).
  constexpr int kLanes = (kMaxCellVertices + 1) / 2; // pairs of vertices a
  if (n >= 2 && n <= 2 * kLanes)
  {
    alignas(16) double first[2 * kLanes];
    for (int k = 0; k < 2 * kLanes; ++k)
      first[k] = k < n ? p[k][0] : 0.0;
    __m128i before[kLanes], same[kLanes];
    for (int v = 0; v < kLanes; ++v)
      before[v] = same[v] = _mm_setzero_si128();
    for (int b = 0; b < n; ++b)
    {
      const __m128d sb = _mm_set1_pd(p[b][0]);
      for (int v = 0; v < kLanes; ++v)
      {
        const __m128d sa = _mm_load_pd(first + 2 * v);
        // (A true comparison is all ones, -1 as a 64-bit integer: subtracting counts it.)
        before[v] = _mm_sub_epi64(before[v], _mm_castpd_si128(_mm_cmplt_pd(sb, sa)));
        same[v] = _mm_sub_epi64(same[v], _mm_castpd_si128(_mm_cmpeq_pd(sb, sa)));
      }
    }
    alignas(16) std::int64_t counts[2 * kLanes], equal[2 * kLanes];
    for (int v = 0; v < kLanes; ++v)
    {
      _mm_store_si128(reinterpret_cast<__m128i*>(counts + 2 * v), before[v]);
      _mm_store_si128(reinterpret_cast<__m128i*>(equal + 2 * v), same[v]);
    }
    bool distinct = true;
    for (int a = 0; a < n; ++a)
      distinct = distinct && equal[a] == 1;
    if (distinct)
    {
      for (int a = 0; a < n; ++a)
        rank[a] = int(counts[a]);
      return;
    }
  }
#endif
  // Vertex b comes before a when Less(p[b], p[a]), or when neither is less and b < a:
  // for each pair a < b, b is before a exactly when Less(p[b], p[a]). (Comparisons as
  // integers, not branches: their outcomes are unpredictable.)
  for (int a = 0; a < n; ++a)
    rank[a] = 0;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
    {
      const double* x = p[b];
      const double* y = p[a];
      const int before = int(x[0] < y[0]) |
        (int(x[0] == y[0]) & (int(x[1] < y[1]) | (int(x[1] == y[1]) & int(x[2] < y[2]))));
      rank[a] += before;
      rank[b] += 1 - before;
    }
}

// The local vertices of tet face k (the three other than k) in canonical order, from the
// ranks of the tet's four vertices.
void FaceVertices(int k, const int rank[4], int l[3])
{
  // The three vertices other than k, sorted by their (distinct) ranks: keys rank * 4 +
  // vertex, sorted by minimum and maximum rather than by branches.
  const int i0 = int(k == 0), i1 = 1 + int(k <= 1), i2 = 2 + int(k <= 2);
  const int a = rank[i0] * 4 + i0, b = rank[i1] * 4 + i1, c = rank[i2] * 4 + i2;
  const int lo = std::min(std::min(a, b), c), hi = std::max(std::max(a, b), c);
  const int mid = a + b + c - lo - hi;
  l[0] = lo & 3;
  l[1] = mid & 3;
  l[2] = hi & 3;
}

// The edge between vertices a and b, in its canonical direction (smaller rank first).
void SetupEdge(const double (*p)[3], const int* rank, int a, int b, ChordEdge& e)
{
  const bool forward = rank[a] < rank[b];
  e.From = forward ? a : b;
  e.To = forward ? b : a;
  e.Ds = p[e.To][0] - p[e.From][0];
  e.Dt = p[e.To][1] - p[e.From][1];
  // Sign of the edge function at a point moved by (delta, delta^2), delta -> 0+:
  // E changes by Ds*delta^2 - Dt*delta.
  e.Tie = e.Dt != 0.0 ? (e.Dt > 0.0 ? -1 : 1) : (e.Ds != 0.0 ? (e.Ds > 0.0 ? 1 : -1) : 0);
}

// The face (a, b, c), given in canonical order, whose edges are edgeAB, edgeBC and
// edgeAC (each evaluated canonically: a -> b, b -> c, a -> c).
void SetupFace(const double (*p)[3], int a, int b, int c, int edgeAB, int edgeBC, int edgeAC,
  ChordFace& face)
{
  face.A = a;
  face.B = b;
  face.C = c;
  face.EdgeAB = edgeAB;
  face.EdgeBC = edgeBC;
  face.EdgeAC = edgeAC;
  const double* pa = p[a];
  const double* pb = p[b];
  const double* pc = p[c];
  face.Orientation = OrientSign(pa, pb, pc[0], pc[1], pb[0] - pa[0], pb[1] - pa[1], face.Area2);
  // The ray is inside when orient(A, B, x), orient(B, C, x) and orient(C, A, x) all have
  // the face's orientation; the canonical edge values are orient(A, B, x), orient(B, C, x)
  // and orient(A, C, x) = -orient(C, A, x). So the unnormalised barycentric of A (from the
  // edge BC), of B (from CA) and of C (from AB) is the canonical value times
  // Orientation, -Orientation and Orientation.
  face.Factor[0] = double(face.Orientation);
  face.Factor[1] = double(-face.Orientation);
  face.Factor[2] = double(face.Orientation);
  // (Masks rather than branches: the orientation's sign is unpredictable.)
  const std::uint32_t ab = std::uint32_t(1) << edgeAB, bc = std::uint32_t(1) << edgeBC,
                      ac = std::uint32_t(1) << edgeAC;
  const std::uint32_t flat = std::uint32_t(0) - std::uint32_t(face.Orientation == 0);
  const std::uint32_t plus = std::uint32_t(0) - std::uint32_t(face.Orientation > 0);
  face.EdgeMask = (ab | bc | ac) & ~flat;
  face.Want = (flat & (std::uint32_t(1) << 31)) | (~flat & ((plus & (ab | bc)) | (~plus & ac)));
}

// The face's shape: whether it is thin, and its longest projected edge (after SetupFace).
void SetupFaceShape(const double (*p)[3], ChordFace& face)
{
  // Thin in projection (a sliver, or a face seen nearly edge-on): barycentric weights
  // from normalised edge functions lose their digits there (their error is about
  // eps / relative area, and moves the crossing anywhere in the face, also along its
  // long edge, where the depth varies most). Such faces are crossed by "edge and height"
  // weights instead (see FaceCrossing): exact along the longest projected edge, ill
  // conditioned only across it, where the face's depth varies least. Both rules depend
  // only on the face, so all tets of a shared face agree. Threshold: relative area 1e-2,
  // where the normalised weights' depth error (eps / relative area x the face's depth
  // range) is ~100 eps of it; edge and height weights cost more (about a division and a
  // dozen products per crossing), so well-shaped faces keep the cheaper rule.
  const int verts[3] = { face.A, face.B, face.C };
  double len2[3];
  for (int e = 0; e < 3; ++e)
  {
    const double* p0 = p[verts[e]];
    const double* p1 = p[verts[(e + 1) % 3]];
    len2[e] = (p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]);
  }
  // The first longest edge (selections, not branches).
  const bool second = len2[1] > len2[0];
  const double longest01 = second ? len2[1] : len2[0];
  const bool third = len2[2] > longest01;
  const double longest = third ? len2[2] : longest01;
  face.LongWeight = third ? 2 : int(second);
  face.LongWeightTo = (face.LongWeight + 1) % 3;
  constexpr double kThinRelativeArea = 1e-2;
  face.Thin = std::fabs(face.Area2) <= kThinRelativeArea * longest;
}

// Entry (+1) or exit (-1) of face k of a tet, or 0 when undecided. The tet lies on the +z
// side of an entry face, i.e. the inward normal has a positive z component:
// sign(Area2) * sign(det(B - A, C - A, P_k - A)) > 0, undecided when the determinant is
// within its rounding error (a sliver tet). det(A, B, C, P_k) is the tet's determinant
// times the parity of the permutation (A, B, C, k) of (0, 1, 2, 3) (local indices).
int FaceEntry(double tetDet, bool tetUndecided, int localA, int localB, int localC, int k,
  int orientation)
{
  // Inversions of (A, B, C, k), a permutation of (0, 1, 2, 3): those among A, B and C,
  // plus the 3 - k of them greater than k.
  const int inversions =
    3 - k + int(localA > localB) + int(localA > localC) + int(localB > localC);
  const bool positive = (tetDet > 0.0) == (inversions % 2 == 0);
  return (orientation == 0 || tetUndecided) ? 0 : (positive == (orientation > 0) ? 1 : -1);
}

// Weights lam (of A, B, C) of the crossing of ray (s, t) with a thin face, by the edge
// and height rule.
inline void ThinFaceWeights(
  const ChordFace& face, const double (*p)[3], double s, double t, double lam[3])
{
  // Edge and height. Let (A, B) be the longest projected edge, C the opposite vertex
  // and F = A + phi (B - A) the foot of C on it (phi in [0, 1], as AB is the longest
  // edge). The crossing is x = A + mu (B - A) + lambda_C (C - F): mu, x's position
  // along the edge, is a projection (error ~ eps); lambda_C = orient(A, B, x) /
  // orient(A, B, C), the height ratio, carries the relative error eps |B - A|^2 /
  // |Area2| of a sliver, but moves the crossing only along C - F, across the face,
  // where its depth varies least. lambda_C is clamped to the face's cross-section at
  // mu (all three weights >= 0), so the depth errs by at most eps |B - A| x the depth
  // slope across the face (a sliver) or by its depth across at mu (a face seen
  // edge-on, where the ray does run through a segment of the face). Everything comes
  // from the face's canonical vertices, so all tets of a face compute the same crossing
  // bit for bit and chords telescope.
  // Each weight is taken from the nearer end of the edge (mu and 1 - mu, phi and
  // 1 - phi as separate projections; orient(A, B, x) and orient(A, B, C) about the end
  // nearer x and C), so that a crossing near a short edge of a needle keeps its
  // position along that edge to relative rounding.
  const int from = face.LongWeight, to = face.LongWeightTo, opp = 3 - from - to;
  const int ids[3] = { face.A, face.B, face.C };
  const double* pa = p[ids[from]];
  const double* pb = p[ids[to]];
  const double* pc = p[ids[opp]];
  const double es = pb[0] - pa[0], et = pb[1] - pa[1];
  const double len2 = es * es + et * et;
  double mu = 0.5, muBar = 0.5, phi = 0.5, phiBar = 0.5, lc = 0.0;
  if (len2 > 0.0)
  {
    mu = ((s - pa[0]) * es + (t - pa[1]) * et) / len2;
    muBar = ((pb[0] - s) * es + (pb[1] - t) * et) / len2;
    phi = ((pc[0] - pa[0]) * es + (pc[1] - pa[1]) * et) / len2;
    phiBar = ((pb[0] - pc[0]) * es + (pb[1] - pc[1]) * et) / len2;
    const double* px = mu <= muBar ? pa : pb;
    const double* pe = phi <= phiBar ? pa : pb;
    const double height = es * (t - px[1]) - et * (s - px[0]);
    const double apex = es * (pc[1] - pe[1]) - et * (pc[0] - pe[0]);
    lc = apex != 0.0 ? height / apex : 0.0;
  }
  mu = mu < 0.0 ? 0.0 : (mu > 1.0 ? 1.0 : mu);
  muBar = muBar < 0.0 ? 0.0 : (muBar > 1.0 ? 1.0 : muBar);
  phi = phi < 0.0 ? 0.0 : (phi > 1.0 ? 1.0 : phi);
  phiBar = phiBar < 0.0 ? 0.0 : (phiBar > 1.0 ? 1.0 : phiBar);
  lc = lc > 0.0 ? (lc < 1.0 ? lc : 1.0) : 0.0; // (also maps NaN to 0)
  // Cross-section at mu: weights of B (mu - lambda_C phi) and A (1 - mu - lambda_C
  // (1 - phi)) non-negative.
  if (lc * phi > mu)
    lc = mu / phi;
  if (lc * phiBar > muBar)
    lc = muBar / phiBar;
  const double wb = mu - lc * phi, wa = muBar - lc * phiBar;
  lam[opp] = lc;
  lam[to] = wb > 0.0 ? wb : 0.0;
  lam[from] = wa > 0.0 ? wa : 0.0;
  // (The three sum to 1 to rounding: mu + muBar = 1 and phi + phiBar = 1 exactly in
  // exact arithmetic.)
}

// Weights lam (of A, B, C) of the crossing of ray (s, t) with a well-shaped face, from the
// canonical edge values `value` at (s, t), indexed as the face's edge indices.
inline void BarycentricWeights(const ChordFace& face, const double* value, double lam[3])
{
  // Barycentric weights: lambda_C = orient(A, B, x) / orient(A, B, C), and cyclically.
  // The exact signs put x inside; rounding may still leave tiny values of the wrong
  // sign (slivers seen edge-on), so they are clamped to the face and normalised by their
  // sum (equal to orient(A, B, C) in exact arithmetic). The result depends only on the
  // face and the ray, so all cells of a shared face compute the same depth.
  const double l[3] = { face.Factor[0] * value[face.EdgeBC],
    face.Factor[1] * value[face.EdgeAC], face.Factor[2] * value[face.EdgeAB] };
  // (Comparisons rather than std::fmax, which is a library call without fast-math;
  // the values are finite.)
  lam[0] = l[0] > 0.0 ? l[0] : 0.0;
  lam[1] = l[1] > 0.0 ? l[1] : 0.0;
  lam[2] = l[2] > 0.0 ? l[2] : 0.0;
  const double sum = lam[0] + lam[1] + lam[2];
  if (sum > 0.0)
  {
    lam[0] /= sum;
    lam[1] /= sum;
    lam[2] /= sum;
  }
  else
    lam[0] = lam[1] = lam[2] = 1.0 / 3.0;
}

// Where the ray (s, t) crosses a face that it hits (see ChordFace): barycentric weights
// lam (of A, B, C) and the depth, which it returns. `value` holds the canonical edge
// values at (s, t), indexed as the face's edge indices (unused for thin faces).
inline double FaceCrossing(const ChordFace& face, const double (*p)[3], const double* value,
  double s, double t, double lam[3])
{
  if (face.Thin)
    ThinFaceWeights(face, p, s, t, lam);
  else
    BarycentricWeights(face, value, lam);
  return lam[0] * p[face.A][2] + lam[1] * p[face.B][2] + lam[2] * p[face.C][2];
}

// The quadratic interpolant's bubbles on a face at barycentric weights (la, lb, lc) of its
// canonical vertices A, B, C: out[q] += lb lc dBC + la lc dAC + la lb dAB (dXY = 4 d of
// the edge, per quantity; the face's own edges, so neighbours agree).
inline void AddFaceBubbles(int nq, const double* __restrict dAB, const double* __restrict dBC,
  const double* __restrict dAC, double la, double lb, double lc, double* __restrict out)
{
  const double bc = lb * lc, ac = la * lc, ab = la * lb;
  for (int q = 0; q < nq; ++q)
    out[q] += (bc * dBC[q] + ac * dAC[q]) + ab * dAB[q];
}

// The chord coefficient c of a tet (CellTets::Quadratic) for every quantity, and its bound
// 4 sum |d|: c = sum_edges 4 d_ab (dlambda_a/dz)(dlambda_b/dz), the barycentrics' depth
// derivatives from the tet's vertices: dlambda_k/dz = (z of (p_l - p_0) x (p_m - p_0)) /
// det for (k, l, m) cyclic in (1, 2, 3), and dlambda_0/dz = -(the others' sum).
// `dev(a, b)` gives the 4 d of edge (a, b) (local vertices, a < b) per quantity. Slivers
// whose orientation is undecided keep the linear chord (c = 0).
template <int NQ = 0, typename Dev> // NQ quantities (0: nq)
inline void TetCurvature(const double* const p[4], double det, bool undecided, int nqGiven,
  Dev&& dev, double* curv, double* bound)
{
  const int nq = NQ > 0 ? NQ : nqGiven;
  for (int q = 0; q < nq; ++q)
    curv[q] = bound[q] = 0.0;
  if (undecided || !(det != 0.0))
    return;
  const double u[2] = { p[1][0] - p[0][0], p[1][1] - p[0][1] };
  const double v[2] = { p[2][0] - p[0][0], p[2][1] - p[0][1] };
  const double w[2] = { p[3][0] - p[0][0], p[3][1] - p[0][1] };
  const double inv = 1.0 / det;
  double lz[4];
  lz[1] = (v[0] * w[1] - v[1] * w[0]) * inv;
  lz[2] = (w[0] * u[1] - w[1] * u[0]) * inv;
  lz[3] = (u[0] * v[1] - u[1] * v[0]) * inv;
  lz[0] = -(lz[1] + lz[2] + lz[3]);
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
    {
      const double* d = dev(a, b);
      const double w2 = lz[a] * lz[b];
      for (int q = 0; q < nq; ++q)
      {
        curv[q] += w2 * d[q];
        bound[q] += std::fabs(d[q]);
      }
    }
}

// c L^2 limited to the bound (see TetCurvature), times L / 6: what the quadratic term
// takes from the trapezoid L (f_in + f_out) / 2 over a chord of length L.
inline double ChordCorrection(double curv, double bound, double chord)
{
  // (As min and max: whether a chord is clamped is not predictable.)
  const double cl2 = std::min(std::max(curv * chord * chord, -bound), bound);
  return cl2 * chord * (1.0 / 6.0);
}

// One chord of a CellSweep, added to out[0..nq): scale (f_in + f_out), scale = chord
// weight / 2, less weight c chord^3 / 6 for the quadratic interpolant (curv, bound: the
// tet's). The per-ray and the row paths add the same bits through it.
// With `step` > 0 the chord from zIn to zOut is sampled instead, as
// TetChord::IntegrateFixedStep samples it (linear interpolant): weight step sum f(z_k)
// over the lattice depths in [min, max) of its ends, oriented from zIn.
template <bool Quad>
inline void AddSweepChord(int nq, double weight, double zIn, double zOut,
  const double* __restrict fin, const double* __restrict fout, const double* curv,
  const double* bound, double step, double* __restrict out)
{
  const double chord = zOut - zIn;
  const double scale = 0.5 * chord * weight;
  if (!Quad && step > 0.0)
  {
    const bool forward = zIn <= zOut;
    const double lo = forward ? zIn : zOut, hi = forward ? zOut : zIn;
    const double* __restrict fLo = forward ? fin : fout;
    const double* __restrict fHi = forward ? fout : fin;
    double offset = 0.0;
    const double m = LatticeSum(lo, hi, lo, hi, step, &offset);
    if (m > 0.0)
    {
      const double sampled = (forward ? weight : -weight) * step, slope = offset / (hi - lo);
      for (int q = 0; q < nq; ++q)
        out[q] += sampled * (m * fLo[q] + (fHi[q] - fLo[q]) * slope);
    }
    return;
  }
  if (Quad)
    for (int q = 0; q < nq; ++q)
      out[q] += scale * (fin[q] + fout[q]) - weight * ChordCorrection(curv[q], bound[q], chord);
  else
    for (int q = 0; q < nq; ++q)
      out[q] += scale * (fin[q] + fout[q]);
}
} // namespace

namespace
{
// The Hermite midpoint correction of an edge e = xb - xa from its ends' gradients: the
// slopes along the edge at both ends; the Hermite midpoint of the two ends' values and
// slopes is (fa + fb) / 2 + (sa - sb) / 8. (Swapping the ends negates e and swaps the
// slopes' roles: the same operations on negated terms, the same bits.)
inline double HermiteCorrection(const double* ga, const double* gb, const double* e)
{
  const double sa = ga[0] * e[0] + ga[1] * e[1] + ga[2] * e[2];
  const double sb = gb[0] * e[0] + gb[1] * e[1] + gb[2] * e[2];
  return (sa - sb) * 0.125;
}

// 4 d_ab of every quantity of edge a -> b, or 0 where an end is shock-flagged (fa, fb: the
// ends' values, each followed by its gradients), inlined into the sweeps.
inline void HermiteCorrections(int nq, const double* fa, const double* fb, const double* xa,
  const double* xb, double* out)
{
  if (ShockFlagged(fa, nq) || ShockFlagged(fb, nq))
  {
    for (int q = 0; q < nq; ++q)
      out[q] = 0.0;
    return;
  }
  const double e[3] = { xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2] };
  for (int q = 0; q < nq; ++q)
    out[q] = 4.0 * HermiteCorrection(fa + nq + 3 * q, fb + nq + 3 * q, e);
}
}

double EdgeMidpointCorrection(
  const double* ga, const double* gb, const double* xa, const double* xb)
{
  const double e[3] = { xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2] };
  return HermiteCorrection(ga, gb, e);
}

int NumberOfVertices(CellKind kind)
{
  switch (kind)
  {
    case CellKind::Tetra:
      return 4;
    case CellKind::Pyramid:
      return 5;
    case CellKind::Wedge:
      return 6;
    case CellKind::Voxel:
    case CellKind::Hexahedron:
      return 8;
  }
  return 0;
}

int ChooseDiagonals(CellKind kind, const double* const points[], double quantum)
{
  const int nv = NumberOfVertices(kind);
  if (nv == 0)
    return 0;
  const double* p[8];
  double keys[8][3];
  const double scale = ExactInverse(quantum);
  for (int k = 0; k < nv; ++k)
  {
    p[k] = points[kind == CellKind::Voxel ? kVoxelToHex[k] : k];
    QuantisedKey(p[k], quantum, scale, keys[k]);
  }
  static const int kPyramidBase[1][4] = { { 0, 1, 2, 3 } };
  switch (kind)
  {
    case CellKind::Pyramid:
      return QuadDiagonals(p, keys, kPyramidBase, 1);
    case CellKind::Wedge:
      return QuadDiagonals(p, keys, kWedgeQuads, 3);
    case CellKind::Hexahedron:
    case CellKind::Voxel:
      return QuadDiagonals(p, keys, kHexFaces, 6);
    default:
      return 0;
  }
}

namespace
{
// The centroid of a cell's nv vertices as vertex nv, its values the vertices' mean.
// Quadratic: its gradients the vertices' mean, and its values the Hermite estimate
//   f_c = mean f_i + mean (grad f_i . (c - x_i)) / 2,
// exact for quadratic fields (the mean alone errs by O(h^2) where the field curves), but
// the mean, and the centroid shock-flagged (so its spokes are linear), where a vertex is.
void AddCentroid(CellTets& out, int nv, int nq)
{
  const bool quadratic = out.Quadratic;
  double* c = out.Points[nv];
  // (The sums in locals, each in one register over the vertices in order: written through
  // c and CentroidValues, which the compiler cannot tell apart from the points and values
  // read, every addition would go through memory.)
  double x = 0.0, y = 0.0, z = 0.0;
  for (int k = 0; k < nv; ++k)
  {
    const double* p = out.Points[k];
    x += p[0];
    y += p[1];
    z += p[2];
  }
  c[0] = x / nv;
  c[1] = y / nv;
  c[2] = z / nv;
  for (int q = 0; q < nq; ++q)
  {
    double f = 0.0;
    for (int k = 0; k < nv; ++k)
      f += out.Values[k][q];
    out.CentroidValues[q] = f / nv;
  }
  out.Values[nv] = out.CentroidValues;
  out.NumberOfPoints = nv + 1;
  if (!quadratic)
    return;
  double* grad = out.CentroidValues + nq;
  for (int i = 0; i < 3 * nq; ++i)
    grad[i] = 0.0;
  for (int k = 0; k < nv; ++k)
    for (int i = 0; i < 3 * nq; ++i)
      grad[i] += out.Values[k][nq + i];
  for (int i = 0; i < 3 * nq; ++i)
    grad[i] /= nv;
  bool flagged = false;
  for (int k = 0; k < nv; ++k)
    flagged = flagged || ShockFlagged(out.Values[k], nq);
  out.CentroidValues[4 * nq] = flagged ? 1.0 : 0.0;
  if (flagged)
    return;
  for (int q = 0; q < nq; ++q)
  {
    double hermite = 0.0;
    for (int k = 0; k < nv; ++k)
    {
      const double* g = out.Values[k] + nq + 3 * q;
      hermite += g[0] * (c[0] - out.Points[k][0]) + g[1] * (c[1] - out.Points[k][1]) +
        g[2] * (c[2] - out.Points[k][2]);
    }
    out.CentroidValues[q] += 0.5 * hermite / nv;
  }
}

// Each tet's orientation relative to the whole cell (weights, undecided slivers) and the
// cell's volume; false for a cell whose total volume is zero or not finite.
bool OrientTets(CellTets& out)
{
  // Orientation of each tet relative to the whole cell.
  double* dets = out.Dets;
  double total = 0.0;
  for (int t = 0; t < out.NumberOfTets; ++t)
  {
    const int* v = out.Tets[t];
    dets[t] = Det(out.Points[v[0]], out.Points[v[1]], out.Points[v[2]], out.Points[v[3]]);
    total += dets[t];
  }
  if (!(total != 0.0) || !std::isfinite(total))
    return false;
  // A tet whose determinant is within its rounding error (a sliver of a cell collapsed
  // to a sheet or a rod) has no decidable orientation; its crossings are undecided too
  // (TetChord::Setup uses the same bound), so its chord is the unsigned depth between its
  // nearer and farther crossing, which counts with weight +1: a collapsed cell then adds
  // its (tiny) true chord, never a negative one from noise in the signs.
  for (int t = 0; t < out.NumberOfTets; ++t)
  {
    const int* v = out.Tets[t];
    const bool undecided = std::fabs(dets[t]) <=
      DetBound(out.Points[v[0]], out.Points[v[1]], out.Points[v[2]], out.Points[v[3]]);
    out.Undecided[t] = undecided;
    out.Weights[t] = (undecided || dets[t] * total >= 0.0) ? 1.0 : -1.0;
  }
  out.Volume = std::fabs(total) / 6.0;
  return true;
}
}

bool DecomposeCell(CellKind kind, const double* const points[], const double* const values[],
  int nq, CellTets& out, double quantum, int diagonals, bool quadratic)
{
  out.Quadratic = quadratic;
  const int nv = NumberOfVertices(kind);
  if (nv == 0 || nq < 0 || nq > kMaxQuantities)
    return false;
  const double* p[8];
  for (int k = 0; k < nv; ++k)
  {
    const int src = kind == CellKind::Voxel ? kVoxelToHex[k] : k;
    out.Points[k][0] = points[src][0];
    out.Points[k][1] = points[src][1];
    out.Points[k][2] = points[src][2];
    out.Values[k] = values[src];
    p[k] = points[k];
  }
  if (diagonals < 0)
    diagonals = ChooseDiagonals(kind, p, quantum);
  out.NumberOfTets = 0;
  out.NumberOfPoints = nv;
  out.Pattern = -1;

  if (kind == CellKind::Tetra)
  {
    out.Tets[0][0] = 0;
    out.Tets[0][1] = 1;
    out.Tets[0][2] = 2;
    out.Tets[0][3] = 3;
    out.NumberOfTets = 1;
    out.Pattern = 0;
  }
  else if (kind == CellKind::Pyramid)
  {
    // Base quad 0-1-2-3, apex 4: two tets sharing the base diagonal.
    const int a = diagonals & 1;
    const int tets[2][4] = { { a, a + 1, a + 2, 4 }, { a, a + 2, (a + 3) % 4, 4 } };
    for (int t = 0; t < 2; ++t)
      for (int k = 0; k < 4; ++k)
        out.Tets[t][k] = tets[t][k];
    out.NumberOfTets = 2;
    out.Pattern = 1 + a;
  }
  else
  {
    // Cone the triangulated boundary to the centroid (vertex index nv).
    AddCentroid(out, nv, nq);

    if (kind == CellKind::Wedge)
    {
      diagonals &= 7;
      Builder builder{ out, nv, diagonals };
      for (const auto& tri : kWedgeTriangles)
        builder.Triangle(tri[0], tri[1], tri[2]);
      for (const auto& quad : kWedgeQuads)
        builder.Quad(quad[0], quad[1], quad[2], quad[3]);
      out.Pattern = 3 + diagonals;
    }
    else
    {
      diagonals &= 63;
      Builder builder{ out, nv, diagonals };
      for (const auto& quad : kHexFaces)
        builder.Quad(quad[0], quad[1], quad[2], quad[3]);
      out.Pattern = 3 + 8 + diagonals;
    }
  }

  return OrientTets(out);
}

void TetChord::Setup(const double* const p[4], const double* const f[4], int nq, bool quadratic)
{
  this->Nq = nq;
  this->Quadratic = quadratic;
  for (int k = 0; k < 4; ++k)
  {
    for (int i = 0; i < 3; ++i)
      this->P[k][i] = p[k][i];
    this->F[k] = f[k];
  }
  this->Box[0] = this->Box[1] = this->P[0][0];
  this->Box[2] = this->Box[3] = this->P[0][1];
  for (int k = 1; k < 4; ++k)
  {
    // (Comparisons: std::fmin/fmax are library calls; the coordinates are finite.)
    const double s = this->P[k][0], t = this->P[k][1];
    this->Box[0] = s < this->Box[0] ? s : this->Box[0];
    this->Box[1] = s > this->Box[1] ? s : this->Box[1];
    this->Box[2] = t < this->Box[2] ? t : this->Box[2];
    this->Box[3] = t > this->Box[3] ? t : this->Box[3];
  }

  int rank[4];
  Ranks(this->P, 4, rank);
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      SetupEdge(this->P, rank, a, b, this->Edges[EdgeIndex(a, b)]);

  // The tet's orientation, once: the sign of det(P0, P1, P2, P3), undecided within its
  // rounding bound (a sliver; DecomposeCell's weights use the same test).
  const double tetDet = Det(this->P[0], this->P[1], this->P[2], this->P[3]);
  const bool tetUndecided =
    std::fabs(tetDet) <= DetBound(this->P[0], this->P[1], this->P[2], this->P[3]);

  // Faces: face k is opposite vertex k, its vertices taken in canonical order.
  for (int k = 0; k < 4; ++k)
  {
    int v[3];
    FaceVertices(k, rank, v);
    auto edge = [](int x, int y) { return x < y ? EdgeIndex(x, y) : EdgeIndex(y, x); };
    SetupFace(this->P, v[0], v[1], v[2], edge(v[0], v[1]), edge(v[1], v[2]), edge(v[0], v[2]),
      this->Faces[k]);
    SetupFaceShape(this->P, this->Faces[k]);
    this->Entry[k] =
      FaceEntry(tetDet, tetUndecided, v[0], v[1], v[2], k, this->Faces[k].Orientation);
  }
  if (!quadratic)
    return;
  // Each edge's 4 d in its canonical direction (as CellSweep evaluates it), then the
  // chord coefficient.
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
    {
      const int e = EdgeIndex(a, b);
      const int from = this->Edges[e].From, to = this->Edges[e].To;
      HermiteCorrections(nq, f[from], f[to], this->P[from], this->P[to], this->Dev[e]);
    }
  const double* pts[4] = { this->P[0], this->P[1], this->P[2], this->P[3] };
  TetCurvature(pts, tetDet, tetUndecided, nq,
    [this](int a, int b) { return this->Dev[EdgeIndex(a, b)]; }, this->Curv, this->CurvBound);
}

namespace
{
// out[q] = the interpolant at a hit: its face vertices' values weighted by its barycentric
// weights. The values never overlap the output (__restrict): without it the compiler
// guards these short loops with run-time overlap checks.
inline void Interpolate(int nq, const TetChord::Hit& h, double* __restrict out)
{
  const double* __restrict a = h.F[0];
  const double* __restrict b = h.F[1];
  const double* __restrict c = h.F[2];
  const double la = h.Lam[0], lb = h.Lam[1], lc = h.Lam[2];
  for (int q = 0; q < nq; ++q)
    out[q] = la * a[q] + lb * b[q] + lc * c[q];
}
}

bool TetChord::Hits(double s, double t, Hit& nearHit, Hit& farHit) const
{
  // Canonical edge functions and their effective signs at (s, t).
  double value[6];
  std::uint32_t positive = 0; // bit e: edge e's effective sign is +1
  for (int e = 0; e < 6; ++e)
  {
    const ChordEdge& edge = this->Edges[e];
    const int exact =
      OrientSign(this->P[edge.From], this->P[edge.To], s, t, edge.Ds, edge.Dt, value[e]);
    positive |= std::uint32_t((exact != 0 ? exact : edge.Tie) > 0) << e;
  }

  // Faces whose projection holds the ray: depth and barycentric weights of the crossing.
  // The chord runs from the entry face to the exit face (signed, so that chords telescope
  // exactly along a ray even through slivers); when a face's role is undecided, from the
  // nearer to the farther crossing.
  int hits = 0, entries = 0, exits = 0;
  double zHit[4], lamHit[4][3];
  int faceHit[4];
  for (int k = 0; k < 4; ++k)
  {
    const ChordFace& face = this->Faces[k];
    if ((positive & face.EdgeMask) != face.Want)
      continue;
    zHit[hits] = FaceCrossing(face, this->P, value, s, t, lamHit[hits]);
    faceHit[hits] = k;
    entries += this->Entry[k] > 0;
    exits += this->Entry[k] < 0;
    ++hits;
  }
  if (hits < 2)
    return false;
  int near = -1, far = -1;
  if (hits == 2 && entries == 1 && exits == 1)
  {
    near = this->Entry[faceHit[0]] > 0 ? 0 : 1;
    far = 1 - near;
  }
  else
  {
    near = far = 0;
    for (int h = 1; h < hits; ++h)
    {
      if (zHit[h] < zHit[near])
        near = h;
      if (zHit[h] > zHit[far])
        far = h;
    }
  }
  nearHit.Z = zHit[near];
  farHit.Z = zHit[far];
  for (int i = 0; i < 3; ++i)
  {
    nearHit.Lam[i] = lamHit[near][i];
    farHit.Lam[i] = lamHit[far][i];
  }
  nearHit.Face = faceHit[near];
  farHit.Face = faceHit[far];
  const ChordFace& fn = this->Faces[faceHit[near]];
  const ChordFace& ff = this->Faces[faceHit[far]];
  nearHit.F[0] = this->F[fn.A];
  nearHit.F[1] = this->F[fn.B];
  nearHit.F[2] = this->F[fn.C];
  farHit.F[0] = this->F[ff.A];
  farHit.F[1] = this->F[ff.B];
  farHit.F[2] = this->F[ff.C];
  return true;
}

// The interpolant at a hit, with the quadratic's bubbles of the hit face.
void TetChord::Values(const Hit& h, double* out) const
{
  Interpolate(this->Nq, h, out);
  if (!this->Quadratic)
    return;
  const ChordFace& face = this->Faces[h.Face];
  AddFaceBubbles(this->Nq, this->Dev[face.EdgeAB], this->Dev[face.EdgeBC],
    this->Dev[face.EdgeAC], h.Lam[0], h.Lam[1], h.Lam[2], out);
}

// c of f(z) = linear + c (z - z_near)(z - z_far) along a chord, limited (ChordCorrection).
double TetChord::ChordCurvature(int q, double chord) const
{
  if (!(chord != 0.0))
    return 0.0;
  return ChordCorrection(this->Curv[q], this->CurvBound[q], chord) * 6.0 / (chord * chord * chord);
}

bool TetChord::Cross(double s, double t, double& zNear, double& zFar, double* fNearOut,
  double* fFarOut, double* curvature) const
{
  Hit hn, hf;
  if (!this->Hits(s, t, hn, hf))
    return false;
  zNear = hn.Z;
  zFar = hf.Z;
  this->Values(hn, fNearOut);
  this->Values(hf, fFarOut);
  if (curvature)
    for (int q = 0; q < this->Nq; ++q)
      curvature[q] = this->Quadratic ? this->ChordCurvature(q, zFar - zNear) : 0.0;
  return true;
}

namespace
{
// integral[q] += scale (f_near[q] + f_far[q]), f as Interpolate gives it (the same
// operations, so the same bits), fused so that nothing goes through memory.
inline void AddChord(int nq, double scale, const TetChord::Hit& hn, const TetChord::Hit& hf,
  double* __restrict integral)
{
  const double* __restrict na = hn.F[0];
  const double* __restrict nb = hn.F[1];
  const double* __restrict nc = hn.F[2];
  const double* __restrict fa = hf.F[0];
  const double* __restrict fb = hf.F[1];
  const double* __restrict fc = hf.F[2];
  const double n0 = hn.Lam[0], n1 = hn.Lam[1], n2 = hn.Lam[2];
  const double f0 = hf.Lam[0], f1 = hf.Lam[1], f2 = hf.Lam[2];
  for (int q = 0; q < nq; ++q)
  {
    const double fNear = n0 * na[q] + n1 * nb[q] + n2 * nc[q];
    const double fFar = f0 * fa[q] + f1 * fb[q] + f2 * fc[q];
    integral[q] += scale * (fNear + fFar);
  }
}
}

double TetChord::Integrate(double s, double t, double weight, double* integral) const
{
  Hit hn, hf;
  if (!this->Hits(s, t, hn, hf))
    return 0.0;
  // Linear interpolant along the chord: int f dz = chord * (f_near + f_far) / 2, with
  // f_near and f_far as Cross gives them (the same operations, so the same bits).
  const double chord = hf.Z - hn.Z;
  if (!this->Quadratic)
  {
    AddChord(this->Nq, 0.5 * chord * weight, hn, hf, integral);
    return chord;
  }
  // Quadratic: int f dz = chord (f_near + f_far) / 2 - c chord^3 / 6.
  double fn[kMaxQuantities], ff[kMaxQuantities];
  this->Values(hn, fn);
  this->Values(hf, ff);
  for (int q = 0; q < this->Nq; ++q)
    integral[q] += weight *
      (0.5 * chord * (fn[q] + ff[q]) - ChordCorrection(this->Curv[q], this->CurvBound[q], chord));
  return chord;
}

double TetChord::IntegrateFixedStep(
  double s, double t, double weight, double step, double* integral) const
{
  double zNear, zFar, fNear[kMaxQuantities], fFar[kMaxQuantities], curv[kMaxQuantities];
  if (!this->Cross(s, t, zNear, zFar, fNear, fFar, this->Quadratic ? curv : nullptr))
    return 0.0;
  // Oriented from the nearer depth: a reversed chord (a sliver) samples with the opposite
  // sign, so that lattice points telescope like the exact chords do.
  const bool forward = zNear <= zFar;
  const double lo = forward ? zNear : zFar, hi = forward ? zFar : zNear;
  const double* fLo = forward ? fNear : fFar;
  const double* fHi = forward ? fFar : fNear;
  double offset = 0.0;
  const double m = LatticeSum(lo, hi, lo, hi, step, &offset);
  if (m > 0.0)
  {
    const double scale = (forward ? weight : -weight) * step;
    const double slope = offset / (hi - lo);
    const double squares = this->Quadratic ? LatticeQuadraticSum(lo, hi, lo, hi, step) : 0.0;
    for (int q = 0; q < this->Nq; ++q)
      integral[q] += scale *
        (m * fLo[q] + (fHi[q] - fLo[q]) * slope + (this->Quadratic ? curv[q] * squares : 0.0));
  }
  return zFar - zNear;
}

// ---- CellSweep ---------------------------------------------------------------------
namespace
{
// Index of the lowest set bit of a non-zero mask.
inline int LowestBit(std::uint32_t bits)
{
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_ctz(bits);
#else
  int k = 0;
  for (; !(bits & 1u); bits >>= 1)
    ++k;
  return k;
#endif
}
}

#if defined(__SSE2__)
const bool CellSweep::kHaveSimd = true;
#else
const bool CellSweep::kHaveSimd = false;
#endif

// The edges and faces of the cell's tets, found by their vertices: a pair or triple met
// in several tets becomes one edge or face. Topology.Valid is false when there are more
// than kMaxCellEdges or kMaxCellFaces of them.
void CellSweep::BuildTopology(const CellTets& cell, Topology& topology)
{
  topology.Ready = true;
  topology.Valid = false;
  topology.NumberOfEdges = topology.NumberOfFaces = 0;
  // Edge of vertex pair (a, b), a < b, at edgeOf[a * kMaxCellVertices + b]; face of vertex
  // set {a, b, c} at faceOf[(1 << a) | (1 << b) | (1 << c)]; 0xff: not seen yet.
  std::uint8_t edgeOf[kMaxCellVertices * kMaxCellVertices];
  std::uint8_t faceOf[1 << kMaxCellVertices];
  std::fill(edgeOf, edgeOf + sizeof(edgeOf), std::uint8_t(0xff));
  std::fill(faceOf, faceOf + sizeof(faceOf), std::uint8_t(0xff));
  auto edge = [&](int x, int y) -> int {
    const int lo = x < y ? x : y, hi = x < y ? y : x;
    std::uint8_t& id = edgeOf[lo * kMaxCellVertices + hi];
    if (id == 0xff)
    {
      if (topology.NumberOfEdges == kMaxCellEdges)
        return -1;
      const int n = topology.NumberOfEdges++;
      topology.Edge[n][0] = std::uint8_t(lo);
      topology.Edge[n][1] = std::uint8_t(hi);
      id = std::uint8_t(n);
    }
    return id;
  };
  for (int t = 0; t < cell.NumberOfTets; ++t)
  {
    const int* v = cell.Tets[t];
    topology.TetBits[t] = 0;
    for (int k = 0; k < 4; ++k)
    {
      const int l[3] = { int(k == 0), 1 + int(k <= 1), 2 + int(k <= 2) }; // the others
      std::uint8_t& id = faceOf[(1 << v[l[0]]) | (1 << v[l[1]]) | (1 << v[l[2]])];
      if (id == 0xff)
      {
        if (topology.NumberOfFaces == kMaxCellFaces)
          return;
        const int f = topology.NumberOfFaces++;
        const int opposite[3] = { edge(v[l[1]], v[l[2]]), edge(v[l[0]], v[l[2]]),
          edge(v[l[0]], v[l[1]]) };
        for (int i = 0; i < 3; ++i)
        {
          if (opposite[i] < 0)
            return;
          topology.Face[f][i] = std::uint8_t(v[l[i]]);
          topology.Opposite[f][i] = std::uint8_t(opposite[i]);
        }
        topology.FaceTets[f] = 0;
        // The orientation-free hit test (FacesHit): the cycle F0 -> F1 -> F2 -> F0 of the
        // face's vertices runs along the edges opposite F2, F0 and F1.
        topology.FaceEdges[f] = topology.FaceReversed[f] = 0;
        for (int i = 0; i < 3; ++i)
        {
          const std::uint32_t bit = std::uint32_t(1) << opposite[(i + 2) % 3];
          topology.FaceEdges[f] |= bit;
          if (v[l[i]] > v[l[(i + 1) % 3]])
            topology.FaceReversed[f] |= bit;
        }
        id = std::uint8_t(f);
      }
      topology.TetFace[t][k] = id;
      topology.TetBits[t] |= std::uint32_t(1) << id;
      topology.FaceTets[id] |= std::uint16_t(1u << t);
      for (int i = 0; i < 3; ++i) // where the face's vertices sit in this tet
        for (int m = 0; m < 4; ++m)
          if (v[m] == topology.Face[id][i])
            topology.TetLocal[t][k][i] = std::uint8_t(m);
    }
    // (Every edge of the tet lies on one of its faces: found, not added.)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        topology.TetEdge[t][EdgeIndex(a, b)] = std::uint8_t(edge(v[a], v[b]));
  }
  for (int f = topology.NumberOfFaces; f < kFaceSlots; ++f)
  {
    // (An edge mask of bits no edge has, so that (Q ^ reversed) & mask is neither 0 nor
    // the mask: never hit.)
    topology.FaceEdges[f] = std::uint32_t(3) << 30;
    topology.FaceReversed[f] = std::uint32_t(1) << 31;
  }
  topology.Valid = true;
}

const CellSweep::Topology* CellSweep::TopologyOf(const CellTets& cell)
{
  Topology* topology = &this->Scratch;
  if (cell.Pattern >= 0 && cell.Pattern < kCellPatterns)
  {
    if (this->Topologies.empty())
      this->Topologies.resize(std::size_t(kCellPatterns));
    topology = &this->Topologies[std::size_t(cell.Pattern)];
  }
  if (!topology->Ready || topology == &this->Scratch)
    BuildTopology(cell, *topology);
  return topology->Valid ? topology : nullptr;
}

// Set-up: the cell's vertices ranked once and its edges (from its pattern's topology) put
// in canonical direction by the ranks; each tet keeps its four face ids (in TetChord's
// local order). Faces are set up when a ray first crosses them (SetupFaceAt) or when the
// first row is rasterised (SetupAllFaces): a cell that one or two rays cross needs a few of
// its faces, and the per-ray hit test (FacesHit) needs none of them.
bool CellSweep::Setup(const CellTets& cell, int nq)
{
  this->Cell = &cell;
  this->Nq = nq;
  this->NumberOfEdges = this->NumberOfFaces = 0;
  this->PlaneReady = this->FaceReady = 0;
  this->AllFacesReady = this->RowsReady = false;
  this->EdgeOnFaces = -1;
  this->NumberOfTets = cell.NumberOfTets;
  const int np = cell.NumberOfPoints;
  if (np < 4 || np > kMaxCellVertices || nq < 0 || nq > kMaxQuantities ||
    cell.NumberOfTets < 1 || cell.NumberOfTets > kMaxTetsPerCell)
    return false;
  const Topology* topology = this->TopologyOf(cell);
  this->Topo = topology;
  if (!topology)
    return false;
  int* rank = this->Rank;
  Ranks(cell.Points, np, rank);

  this->NumberOfEdges = topology->NumberOfEdges;
  std::uint32_t forward = 0;
  for (int n = 0; n < this->NumberOfEdges; ++n)
  {
    ChordEdge& e = this->Edges[n];
    SetupEdge(cell.Points, rank, topology->Edge[n][0], topology->Edge[n][1], e);
    forward |= std::uint32_t(e.From == topology->Edge[n][0]) << n;
    this->FromS[n] = cell.Points[e.From][0];
    this->FromT[n] = cell.Points[e.From][1];
    this->Ds[n] = e.Ds;
    this->Dt[n] = e.Dt;
  }
  this->ForwardBits = forward;
  this->NumberOfFaces = topology->NumberOfFaces;
  for (int t = 0; t < cell.NumberOfTets; ++t)
  {
    Tet& tet = this->Tets[t];
    tet.Weight = cell.Weights[t];
    tet.Bits = topology->TetBits[t];
    tet.Known = tet.EntryBits = tet.ExitBits = 0;
    for (int k = 0; k < 4; ++k)
      tet.Faces[k] = topology->TetFace[t][k];
    // (A decided tet's faces all have a role but the edge-on ones, which no ray hits.)
    tet.Decided = !cell.Undecided[t];
  }
  // Unused slots: an edge that is positive everywhere.
  for (int e = this->NumberOfEdges; e < kEdgeSlots; ++e)
  {
    this->FromS[e] = this->FromT[e] = this->Ds[e] = this->Dt[e] = this->InvDt[e] = 0.0;
    this->Left[e] = 1.0;
    this->AbsLeft[e] = 0.0;
  }
  this->Quadratic = cell.Quadratic;
  this->DevReady = this->CurvReady = 0;
  this->CoefReady = this->ZeroFaces = 0;
  this->FaceForm = this->FaceFormAllowed && !(this->Step > 0.0) && this->SetupFaceForm();
  return true;
}

// Whether the cell can be summed in face form (SetFaceForm), with its tets' slopes
// c_t = df/dz = sum_i (f_i - f_0) X_i / D: with e_i = p_i - p_0, D = e_1 . (e_2 x e_3)
// (CellTets::Dets) and X_i the z components of e_2 x e_3, e_3 x e_1, e_1 x e_2 (the
// gradients of the barycentric weights are those vectors over D). Rounding: the face
// terms are of size |c_t| z'^2 with |z'| <= H / 2, against the chords' |f| L, and
// |c_t| H <= (f's range) H sum |X_i| / |D|; the bound on the latter keeps the two alike.
bool CellSweep::SetupFaceForm()
{
  const CellTets& cell = *this->Cell;
  if (cell.Quadratic)
    return false;
  double zLo = cell.Points[0][2], zHi = zLo;
  for (int k = 1; k < cell.NumberOfPoints; ++k)
  {
    const double z = cell.Points[k][2];
    zLo = z < zLo ? z : zLo;
    zHi = z > zHi ? z : zHi;
  }
  const double depth = zHi - zLo;
  this->Z0 = 0.5 * (zLo + zHi);
  const int nq = this->Nq;
  bool ok = std::isfinite(depth);
  for (int t = 0; t < cell.NumberOfTets; ++t)
  {
    const int* v = cell.Tets[t];
    const double* p0 = cell.Points[v[0]];
    const double* p1 = cell.Points[v[1]];
    const double* p2 = cell.Points[v[2]];
    const double* p3 = cell.Points[v[3]];
    const double e1s = p1[0] - p0[0], e1t = p1[1] - p0[1];
    const double e2s = p2[0] - p0[0], e2t = p2[1] - p0[1];
    const double e3s = p3[0] - p0[0], e3t = p3[1] - p0[1];
    const double x1 = e2s * e3t - e2t * e3s;
    const double x2 = e3s * e1t - e3t * e1s;
    const double x3 = e1s * e2t - e1t * e2s;
    const double det = cell.Dets[t];
    ok = ok && !cell.Undecided[t] &&
      depth * (std::fabs(x1) + std::fabs(x2) + std::fabs(x3)) <=
        kFaceFormConditioning * std::fabs(det);
    const double inv = 1.0 / det;
    const double* f0 = cell.Values[v[0]];
    const double* f1 = cell.Values[v[1]];
    const double* f2 = cell.Values[v[2]];
    const double* f3 = cell.Values[v[3]];
    for (int q = 0; q < nq; ++q)
      this->ZSlope[t][q] =
        ((f1[q] - f0[q]) * x1 + (f2[q] - f0[q]) * x2 + (f3[q] - f0[q]) * x3) * inv;
  }
  return ok;
}

// Face f's B_f = b and K_f = -k / 2 from the sums over its tets (b = sum w_t s_tf,
// k = sum w_t s_tf c_t), and whether its terms are all zero.
inline void CellSweep::FinishFaceCoefficients(int f, double b, const double* k) const
{
  this->FaceB[f] = b;
  bool zero = b == 0.0;
  for (int q = 0; q < this->Nq; ++q)
  {
    this->FaceK[f][q] = -0.5 * k[q];
    zero = zero && this->FaceK[f][q] == 0.0;
  }
  this->ZeroFaces = (this->ZeroFaces & ~(std::uint32_t(1) << f)) | (std::uint32_t(zero) << f);
  this->CoefReady |= std::uint32_t(1) << f;
}

// Face f's B_f and K_f (SetFaceForm) from its roles in the cell's tets holding it (known),
// summed in the order of its tets.
void CellSweep::SetupFaceCoefficients(int f) const
{
  const int nq = this->Nq;
  double b = 0.0, k[kMaxQuantities];
  for (int q = 0; q < nq; ++q)
    k[q] = 0.0;
  for (std::uint32_t bits = this->Topo->FaceTets[f]; bits; bits &= bits - 1)
  {
    const int t = LowestBit(bits);
    const double ws = RoleWeight(this->Tets[t], f);
    b += ws;
    for (int q = 0; q < nq; ++q)
      k[q] += ws * this->ZSlope[t][q];
  }
  this->FinishFaceCoefficients(f, b, k);
}

// Every face's B_f and K_f (the rows need them all), tet by tet: each face's sums still
// in the order of its tets, as SetupFaceCoefficients adds them (the same bits), without
// walking each face's tets.
void CellSweep::SetupAllFaceCoefficients() const
{
  const int nq = this->Nq, nf = this->NumberOfFaces;
  double b[kMaxCellFaces], k[kMaxCellFaces][kMaxQuantities];
  for (int f = 0; f < nf; ++f)
  {
    b[f] = 0.0;
    for (int q = 0; q < nq; ++q)
      k[f][q] = 0.0;
  }
  for (int t = 0; t < this->NumberOfTets; ++t)
  {
    const Tet& tet = this->Tets[t];
    for (int j = 0; j < 4; ++j)
    {
      const int f = tet.Faces[j];
      const double ws = RoleWeight(tet, f);
      b[f] += ws;
      for (int q = 0; q < nq; ++q)
        k[f][q] += ws * this->ZSlope[t][q];
    }
  }
  for (int f = 0; f < nf; ++f)
    this->FinishFaceCoefficients(f, b[f], k[f]);
}

namespace
{
// A face's term in face form at depth zp (relative to the cell's Z0): inner faces
// (B_f = 0) K_f zp^2, others (B_f f + K_f zp) zp; the same operations on every path.
template <int NQ>
inline void AddInnerFaceTerm(int nq, double zp, const double* __restrict k, double* __restrict out)
{
  const double zz = zp * zp;
  for (int q = 0; q < (NQ > 0 ? NQ : nq); ++q)
    out[q] += k[q] * zz;
}

template <int NQ>
inline void AddOuterFaceTerm(int nq, double zp, double b, const double* __restrict k,
  const double* __restrict f, double* __restrict out)
{
  for (int q = 0; q < (NQ > 0 ? NQ : nq); ++q)
    out[q] += (b * f[q] + k[q] * zp) * zp;
}
}

// The quadratic interpolant's edge correction of edge n (in its canonical direction, as
// TetChord evaluates it: the same bits in every cell holding the edge), made when a face or
// tet holding it first needs it: a cell that few rays cross needs few of its 26 edges.
inline const double* CellSweep::DevOf(int n) const
{
  if (this->DevReady >> n & 1u)
    return this->Dev[n];
  this->DevReady |= std::uint32_t(1) << n;
  const CellTets& cell = *this->Cell;
  const int from = this->Edges[n].From, to = this->Edges[n].To;
  HermiteCorrections(this->Nq, cell.Values[from], cell.Values[to], cell.Points[from],
    cell.Points[to], this->Dev[n]);
  return this->Dev[n];
}

// Tet t's chord coefficients (TetCurvature), made when it first holds a chord.
template <int NQ>
inline void CellSweep::SetupCurvature(int t) const
{
  if (this->CurvReady >> t & 1u)
    return;
  this->CurvReady |= std::uint32_t(1) << t;
  const CellTets& cell = *this->Cell;
  const int* v = cell.Tets[t];
  const double* p[4] = { cell.Points[v[0]], cell.Points[v[1]], cell.Points[v[2]],
    cell.Points[v[3]] };
  const std::uint8_t* edges = this->Topo->TetEdge[t];
  TetCurvature<NQ>(p, cell.Dets[t], cell.Undecided[t], this->Nq,
    [&](int a, int b) { return this->DevOf(edges[EdgeIndex(a, b)]); }, this->Curv[t],
    this->CurvBound[t]);
}

inline void CellSweep::AddBubbles(
  int f, double la, double lb, double lc, double* __restrict out) const
{
  const double* const* dev = this->FaceDev[f];
  AddFaceBubbles(this->Nq, dev[0], dev[1], dev[2], la, lb, lc, out);
}

// Face f: its vertices in canonical order (positions 0, 1, 2 of Face[f] sorted by rank;
// keys rank * 4 + position, by minimum and maximum rather than by branches), orientation,
// hit mask and edges.
inline void CellSweep::SetupFaceAt(int f) const
{
  const Topology& topology = *this->Topo;
  const int* rank = this->Rank;
  const std::uint8_t* v = topology.Face[f];
  const int x = rank[v[0]] * 4, y = rank[v[1]] * 4 + 1, z = rank[v[2]] * 4 + 2;
  const int lo = std::min(std::min(x, y), z), hi = std::max(std::max(x, y), z);
  const int i0 = lo & 3, i1 = (x + y + z - lo - hi) & 3, i2 = hi & 3;
  std::uint8_t* order = this->FaceOrder[f];
  order[0] = std::uint8_t(i0);
  order[1] = std::uint8_t(i1);
  order[2] = std::uint8_t(i2);
  const std::uint8_t* opposite = topology.Opposite[f];
  SetupFace(this->Cell->Points, v[i0], v[i1], v[i2], opposite[i2], opposite[i0], opposite[i1],
    this->Faces[f]);
  this->FaceReady |= std::uint32_t(1) << f;
}

// The roles (entry or exit) of `faces`, some of tet t's faces, all of them set up.
inline void CellSweep::LearnRoles(Tet& tet, int t, std::uint32_t faces) const
{
  const CellTets& cell = *this->Cell;
  for (int k = 0; k < 4; ++k)
  {
    const int f = tet.Faces[k];
    if (faces != tet.Bits && !(faces >> f & 1u))
      continue;
    const std::uint8_t* local = this->Topo->TetLocal[t][k];
    const std::uint8_t* order = this->FaceOrder[f];
    const int entry = FaceEntry(cell.Dets[t], cell.Undecided[t], local[order[0]],
      local[order[1]], local[order[2]], k, this->Faces[f].Orientation);
    tet.EntryBits |= std::uint32_t(entry > 0) << f;
    tet.ExitBits |= std::uint32_t(entry < 0) << f;
  }
  tet.Known |= faces;
}

// Every face and every tet's entry and exit faces, for the rows.
void CellSweep::SetupAllFaces()
{
  bool edgeOn = false;
  for (int f = 0; f < this->NumberOfFaces; ++f)
  {
    if (!(this->FaceReady >> f & 1u))
      this->SetupFaceAt(f);
    edgeOn |= this->Faces[f].Orientation == 0;
    this->FaceMask[f] = this->Faces[f].EdgeMask;
    this->FaceWant[f] = this->Faces[f].Want;
  }
  for (int f = this->NumberOfFaces; f < kFaceSlots; ++f)
  {
    this->FaceMask[f] = 0;
    this->FaceWant[f] = std::uint32_t(1) << 31;
  }
  for (int t = 0; t < this->NumberOfTets; ++t)
  {
    Tet& tet = this->Tets[t];
    if (tet.Known != tet.Bits)
      this->LearnRoles(tet, t, tet.Bits & ~tet.Known);
  }
  if (this->FaceForm)
    this->SetupAllFaceCoefficients();
  this->EdgeOnFaces = edgeOn ? 1 : 0;
  this->AllFacesReady = true;
}

bool CellSweep::HasEdgeOnFaces()
{
  // A face is edge-on when its projected vertices are collinear: the exact orientation of
  // its vertices in any order is zero.
  if (this->EdgeOnFaces < 0)
  {
    const CellTets& cell = *this->Cell;
    bool edgeOn = false;
    for (int f = 0; f < this->NumberOfFaces && !edgeOn; ++f)
    {
      const std::uint8_t* v = this->Topo->Face[f];
      const double* pa = cell.Points[v[0]];
      const double* pb = cell.Points[v[1]];
      const double* pc = cell.Points[v[2]];
      double area2;
      edgeOn = OrientSign(pa, pb, pc[0], pc[1], pb[0] - pa[0], pb[1] - pa[1], area2) == 0;
    }
    this->EdgeOnFaces = edgeOn ? 1 : 0;
  }
  return this->EdgeOnFaces > 0;
}

// What AddRow needs beyond AddRay, made when a cell's first row is rasterised: each decided
// tet's (entry, exit) face pairs and each face's bounding edges.
void CellSweep::SetupRows()
{
  if (!this->AllFacesReady)
    this->SetupAllFaces();
  for (int e = 0; e < this->NumberOfEdges; ++e)
    this->InvDt[e] = this->Dt[e] != 0.0 ? 1.0 / this->Dt[e] : 0.0;
  for (int t = 0; t < this->NumberOfTets; ++t)
  {
    Tet& tet = this->Tets[t];
    tet.NumberOfPairs = 0;
    for (int a = 0; a < 4 && tet.Decided && !this->FaceForm; ++a)
      for (int b = 0; b < 4; ++b)
        if ((tet.EntryBits >> tet.Faces[a] & 1u) && (tet.ExitBits >> tet.Faces[b] & 1u))
        {
          tet.Pairs[tet.NumberOfPairs][0] = std::uint8_t(tet.Faces[a]);
          tet.Pairs[tet.NumberOfPairs][1] = std::uint8_t(tet.Faces[b]);
          ++tet.NumberOfPairs;
        }
  }
  // Each face's span along a row (AddRowQuantities): an edge that must be positive bounds
  // it from below where its positive side is a suffix of the row (Dt <= 0: the
  // constant-sign edges, Dt = 0, count as suffixes), from above where it is a prefix; an
  // edge that must not be positive the other way round.
  for (int f = 0; f < this->NumberOfFaces; ++f)
  {
    const ChordFace& face = this->Faces[f];
    FaceBound& bound = this->FaceBounds[f];
    const bool want = face.Orientation > 0;
    const int edges[3] = { face.EdgeAB, face.EdgeBC, face.EdgeAC };
    const bool wanted[3] = { want, want, !want };
    for (int k = 0; k < 3; ++k)
    {
      const bool suffix = !(this->Edges[edges[k]].Dt > 0.0);
      bound.Lo[k] = std::uint8_t(suffix == wanted[k] ? edges[k] : kZeroSlot);
      bound.Hi[k] = std::uint8_t(suffix == wanted[k] ? kRaySlot : edges[k]);
    }
    if (face.Orientation == 0) // edge-on: no ray
      bound.Hi[0] = std::uint8_t(kZeroSlot);
  }
  this->RowsReady = true;
}

void CellSweep::BeginRow(double t)
{
  this->RowT = t;
  for (int e = 0; e < this->NumberOfEdges; ++e)
  {
    this->Left[e] = this->Ds[e] * (t - this->FromT[e]);
    this->AbsLeft[e] = std::fabs(this->Left[e]);
  }
}

bool CellSweep::BeginRow(double t, double& sLo, double& sHi)
{
  this->RowT = t;
  // The row meets the projection (the union of the tets' projections, inside the hull of
  // the vertices) between the smallest and largest crossing of the edges; the exact
  // inside tests decide.
  sLo = std::numeric_limits<double>::infinity();
  sHi = -sLo;
  for (int e = 0; e < this->NumberOfEdges; ++e)
  {
    this->Left[e] = this->Ds[e] * (t - this->FromT[e]);
    this->AbsLeft[e] = std::fabs(this->Left[e]);
    const double ta = this->FromT[e] - t, tb = ta + this->Dt[e];
    if (ta * tb > 0.0)
      continue;
    const double sa = this->FromS[e], sb = sa + this->Ds[e];
    if (ta == tb)
    {
      const double lo = sa < sb ? sa : sb, hi = sa < sb ? sb : sa;
      sLo = lo < sLo ? lo : sLo;
      sHi = hi > sHi ? hi : sHi;
      continue;
    }
    const double sx = sa + ta / (ta - tb) * this->Ds[e];
    sLo = sx < sLo ? sx : sLo;
    sHi = sx > sHi ? sx : sHi;
  }
  return sLo <= sHi;
}

// The canonical edge functions at (s, t): OrientSign's floating filter with its row term
// hoisted (the same operations, so the same values). Bit e of `positive`: the filter says
// +1; of `unsure`: it cannot decide (the exact predicate must).
void CellSweep::EdgeSigns(
  double s, double* value, std::uint32_t& positive, std::uint32_t& unsure) const
{
  positive = unsure = 0;
#if defined(__SSE2__)
  if (this->Vectorised)
  {
    const __m128d vs = _mm_set1_pd(s), vk = _mm_set1_pd(kOrientErrorBound);
    const __m128d absMask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
    for (int e = 0; e < this->NumberOfEdges; e += 2)
    {
      const __m128d right =
        _mm_mul_pd(_mm_load_pd(this->Dt + e), _mm_sub_pd(vs, _mm_load_pd(this->FromS + e)));
      const __m128d v = _mm_sub_pd(_mm_load_pd(this->Left + e), right);
      const __m128d bound =
        _mm_mul_pd(vk, _mm_add_pd(_mm_load_pd(this->AbsLeft + e), _mm_and_pd(right, absMask)));
      _mm_storeu_pd(value + e, v);
      positive |= std::uint32_t(_mm_movemask_pd(_mm_cmpgt_pd(v, bound))) << e;
      unsure |= std::uint32_t(_mm_movemask_pd(_mm_cmpngt_pd(_mm_and_pd(v, absMask), bound)))
        << e;
    }
    const std::uint32_t valid = (std::uint32_t(1) << this->NumberOfEdges) - 1;
    positive &= valid;
    unsure &= valid;
    return;
  }
#endif
  for (int e = 0; e < this->NumberOfEdges; ++e)
  {
    const double right = this->Dt[e] * (s - this->FromS[e]);
    const double v = this->Left[e] - right;
    const double bound = kOrientErrorBound * (this->AbsLeft[e] + std::fabs(right));
    value[e] = v;
    positive |= std::uint32_t(v > bound) << e;
    unsure |= std::uint32_t(!(std::fabs(v) > bound)) << e;
  }
}

// Bit f: the edge signs put the ray inside face f's projection. Every edge sign is exact,
// and a zero edge function takes the sign it has at the ray moved by (delta, delta^2),
// delta -> 0+, so the rule reads for a ray in general position: it is inside a triangle
// exactly when the edge functions of the triangle's cycle have one sign, the triangle's
// orientation (no point has the three signs opposite to it, and no point has three equal
// signs about collinear vertices, or about coincident ones, whose zero edge counts as
// negative). So the test needs neither the face's orientation nor its canonical order: the
// canonical sign of an edge is its cycle's sign where the cycle runs from the lower rank
// to the higher, i.e. where the edge's direction (Q = positive ^ ForwardBits) and the
// cycle's (FaceReversed) agree; bits (Q ^ FaceReversed) & FaceEdges all 0 or all 1.
template <bool AllFaces>
inline std::uint32_t CellSweep::FacesHit(std::uint32_t positive) const
{
  if (AllFaces)
  {
    std::uint32_t hit = 0;
#if defined(__SSE2__)
    if (this->Vectorised)
    {
      const __m128i p = _mm_set1_epi32(int(positive));
      for (int f = 0; f < this->NumberOfFaces; f += 4)
      {
        const __m128i mask = _mm_load_si128(reinterpret_cast<const __m128i*>(this->FaceMask + f));
        const __m128i want = _mm_load_si128(reinterpret_cast<const __m128i*>(this->FaceWant + f));
        const __m128i eq = _mm_cmpeq_epi32(_mm_and_si128(p, mask), want);
        hit |= std::uint32_t(_mm_movemask_ps(_mm_castsi128_ps(eq))) << f;
      }
      return hit;
    }
#endif
    for (int f = 0; f < this->NumberOfFaces; ++f)
      hit |= std::uint32_t((positive & this->FaceMask[f]) == this->FaceWant[f]) << f;
    return hit;
  }
  const Topology& topology = *this->Topo;
  const std::uint32_t q = positive ^ this->ForwardBits;
  std::uint32_t hit = 0;
#if defined(__SSE2__)
  if (this->Vectorised)
  {
    const __m128i vq = _mm_set1_epi32(int(q)), zero = _mm_setzero_si128();
    for (int f = 0; f < this->NumberOfFaces; f += 4)
    {
      const __m128i mask =
        _mm_load_si128(reinterpret_cast<const __m128i*>(topology.FaceEdges + f));
      const __m128i reversed =
        _mm_load_si128(reinterpret_cast<const __m128i*>(topology.FaceReversed + f));
      const __m128i x = _mm_and_si128(_mm_xor_si128(vq, reversed), mask);
      const __m128i same = _mm_or_si128(_mm_cmpeq_epi32(x, zero), _mm_cmpeq_epi32(x, mask));
      hit |= std::uint32_t(_mm_movemask_ps(_mm_castsi128_ps(same))) << f;
    }
    return hit & ((std::uint32_t(1) << this->NumberOfFaces) - 1);
  }
#endif
  for (int f = 0; f < this->NumberOfFaces; ++f)
  {
    const std::uint32_t x = (q ^ topology.FaceReversed[f]) & topology.FaceEdges[f];
    hit |= std::uint32_t(x == 0 || x == topology.FaceEdges[f]) << f;
  }
  return hit;
}

void CellSweep::AddRay(double s, double* __restrict integral) const
{
  if (this->AllFacesReady)
    return this->Quadratic ? this->AddRayDispatch<true, true>(s, integral)
                           : this->AddRayDispatch<true, false>(s, integral);
  return this->Quadratic ? this->AddRayDispatch<false, true>(s, integral)
                         : this->AddRayDispatch<false, false>(s, integral);
}

template <bool AllFaces, bool Quad>
void CellSweep::AddRayDispatch(double s, double* __restrict integral) const
{
  // Loops over the quantities unrolled for each count (the hot loop's innermost ones).
  switch (this->Nq)
  {
    case 1:
      return this->AddRayQuantities<1, AllFaces, Quad>(s, integral);
    case 2:
      return this->AddRayQuantities<2, AllFaces, Quad>(s, integral);
    case 3:
      return this->AddRayQuantities<3, AllFaces, Quad>(s, integral);
    case 4:
      return this->AddRayQuantities<4, AllFaces, Quad>(s, integral);
    case 5:
      return this->AddRayQuantities<5, AllFaces, Quad>(s, integral);
    default:
      return this->AddRayQuantities<0, AllFaces, Quad>(s, integral);
  }
}

// (One function of about 100 lines: the per-ray path, whose edge signs, face crossings and
// chords share the ray's arrays on the stack.)
template <int NQ, bool AllFaces, bool Quad>
void CellSweep::AddRayQuantities(double s, double* __restrict integral) const
{
  const CellTets& cell = *this->Cell;
  double value[kEdgeSlots];
  std::uint32_t positive, unsure;
  this->EdgeSigns(s, value, positive, unsure);
  while (unsure)
  {
    const int e = LowestBit(unsure);
    unsure &= unsure - 1;
    if (this->EdgeSignAt(e, s) > 0)
      positive |= std::uint32_t(1) << e;
  }

  // Faces the ray crosses, each once: depth and the interpolant's values there; the tets
  // holding two or more of them.
  const std::uint32_t hit = this->FacesHit<AllFaces>(positive);
  if (hit == 0)
    return;
  if (!Quad && this->FaceForm)
    return this->AddRayFaces<NQ, AllFaces>(s, value, hit, integral);
  double z[kMaxCellFaces];
  double fv[kMaxCellFaces][kMaxQuantities];
  const int nq = NQ > 0 ? NQ : this->Nq;
  std::uint32_t once = 0, twice = 0;
  for (std::uint32_t bits = hit; bits; bits &= bits - 1)
  {
    const int f = LowestBit(bits);
    if (!(this->PlaneReady >> f & 1u))
    {
      if (!AllFaces && !(this->FaceReady >> f & 1u))
        this->SetupFaceAt(f);
      this->SetupPlane(f);
    }
    const ChordFace& face = this->Faces[f];
    double* __restrict out = fv[f];
    if (face.Thin)
    {
      double lam[3];
      z[f] = FaceCrossing(face, cell.Points, value, s, this->RowT, lam);
      const double* __restrict a = cell.Values[face.A];
      const double* __restrict b = cell.Values[face.B];
      const double* __restrict c = cell.Values[face.C];
      for (int q = 0; q < nq; ++q)
        out[q] = lam[0] * a[q] + lam[1] * b[q] + lam[2] * c[q];
      if (Quad)
        this->AddBubbles(f, lam[0], lam[1], lam[2], out);
    }
    else
    {
      // The face's planes, as AddRowQuantities evaluates them (the same operations).
      const FacePlane& plane = this->Planes[f];
      const double dtA = this->RowT - plane.T, ds = s - plane.S;
      z[f] = (plane.Z + plane.Zt * dtA) + plane.Zs * ds;
      for (int q = 0; q < nq; ++q)
        out[q] = (plane.F[q] + plane.Ft[q] * dtA) + plane.Fs[q] * ds;
      if (Quad)
      {
        const double lb = plane.Bt * dtA + plane.Bs * ds, lc = plane.Ct * dtA + plane.Cs * ds;
        this->AddBubbles(f, 1.0 - lb - lc, lb, lc, out);
      }
    }
    twice |= once & this->Topo->FaceTets[f];
    once |= this->Topo->FaceTets[f];
  }

  // Each such tet's chord, in tet order, from its entry to its exit face (TetChord::Hits'
  // rules: when the faces' roles are not one entry and one exit, from the nearer to the
  // farther crossing).
  for (; twice; twice &= twice - 1)
  {
    const int t = LowestBit(twice);
    Tet& tet = this->Tets[t];
    if (!AllFaces)
    {
      const std::uint32_t unknown = hit & tet.Bits & ~tet.Known;
      if (unknown)
        this->LearnRoles(tet, t, unknown);
    }
    const std::uint32_t entry = hit & tet.EntryBits, exit = hit & tet.ExitBits;
    int fn, ff;
    if (entry && exit && (entry & (entry - 1)) == 0 && (exit & (exit - 1)) == 0 &&
      (hit & tet.Bits) == (entry | exit))
    {
      fn = LowestBit(entry);
      ff = LowestBit(exit);
    }
    else
    {
      fn = ff = -1;
      for (int k = 0; k < 4; ++k)
      {
        const int f = tet.Faces[k];
        if (!(hit & (std::uint32_t(1) << f)))
          continue;
        if (fn < 0 || z[f] < z[fn])
          fn = f;
        if (ff < 0 || z[f] > z[ff])
          ff = f;
      }
    }
    if (Quad)
      this->SetupCurvature<NQ>(t);
    AddSweepChord<Quad>(nq, tet.Weight, z[fn], z[ff], fv[fn], fv[ff], this->Curv[t],
      this->CurvBound[t], this->Step, integral);
  }
}

// The face form of AddRayQuantities: each face the ray crosses adds its term, in face order.
template <int NQ, bool AllFaces>
void CellSweep::AddRayFaces(
  double s, const double* value, std::uint32_t hit, double* __restrict integral) const
{
  const CellTets& cell = *this->Cell;
  const int nq = NQ > 0 ? NQ : this->Nq;
  // The cell's sum for the ray, then added to the ray's (as AddRowFaces).
  double sum[kMaxQuantities];
  for (int q = 0; q < nq; ++q)
    sum[q] = 0.0;
  for (std::uint32_t bits = hit; bits; bits &= bits - 1)
  {
    const int f = LowestBit(bits);
    if (!(this->CoefReady >> f & 1u))
    {
      if (!AllFaces)
      {
        if (!(this->FaceReady >> f & 1u))
          this->SetupFaceAt(f);
        for (std::uint32_t tets = this->Topo->FaceTets[f]; tets; tets &= tets - 1)
        {
          const int t = LowestBit(tets);
          Tet& tet = this->Tets[t];
          if (!(tet.Known >> f & 1u))
            this->LearnRoles(tet, t, std::uint32_t(1) << f);
        }
      }
      this->SetupFaceCoefficients(f);
    }
    // (A face whose terms are all zero, as the inner faces of a cell of constant values,
    // would add zeros: sums that start at +0 keep their bits, so it is skipped.)
    if (this->ZeroFaces >> f & 1u)
      continue;
    const double b = this->FaceB[f];
    if (!(this->PlaneReady >> f & 1u))
      this->SetupPlane(f, b != 0.0);
    const ChordFace& face = this->Faces[f];
    const double* __restrict k = this->FaceK[f];
    double fv[kMaxQuantities];
    double zp;
    if (face.Thin)
    {
      double lam[3];
      zp = FaceCrossing(face, cell.Points, value, s, this->RowT, lam) - this->Z0;
      if (b != 0.0)
      {
        const double* __restrict va = cell.Values[face.A];
        const double* __restrict vb = cell.Values[face.B];
        const double* __restrict vc = cell.Values[face.C];
        for (int q = 0; q < nq; ++q)
          fv[q] = lam[0] * va[q] + lam[1] * vb[q] + lam[2] * vc[q];
      }
    }
    else
    {
      // (As AddRowFaces evaluates the planes: the same operations.)
      const FacePlane& plane = this->Planes[f];
      const double dtA = this->RowT - plane.T, ds = s - plane.S;
      zp = (plane.Z + plane.Zt * dtA) + plane.Zs * ds;
      if (b != 0.0)
        for (int q = 0; q < nq; ++q)
          fv[q] = (plane.F[q] + plane.Ft[q] * dtA) + plane.Fs[q] * ds;
    }
    if (b == 0.0)
      AddInnerFaceTerm<NQ>(nq, zp, k, sum);
    else
      AddOuterFaceTerm<NQ>(nq, zp, b, k, fv, sum);
  }
  for (int q = 0; q < nq; ++q)
    integral[q] += sum[q];
}

// The face form of AddRowQuantities' phases 3 and 4: each face hit on the row adds its
// term over its span (pixels receive their faces in face order, as AddRayFaces adds them).
template <int NQ>
void CellSweep::AddRowFaces(
  const double* s, int rays, const int* hitList, int hitFaces, double* __restrict image)
{
  const CellTets& cell = *this->Cell;
  const int nq = NQ > 0 ? NQ : this->Nq;
  const double t = this->RowT;
  // The cell's sums for the row's rays, then added to the image (each ray's as AddRayFaces).
  const std::size_t values = std::size_t(rays) * nq;
  if (this->RowSums.size() < values)
    this->RowSums.resize(values);
  double* __restrict sums = this->RowSums.data();
  std::fill(sums, sums + values, 0.0);
  for (int h = 0; h < hitFaces; ++h)
  {
    const int f = hitList[h];
    if (this->ZeroFaces >> f & 1u) // (as AddRayFaces)
      continue;
    const int lo = this->SpanLo[f], n = this->SpanHi[f] - lo;
    const double b = this->FaceB[f];
    if (!(this->PlaneReady >> f & 1u))
      this->SetupPlane(f, b != 0.0);
    const ChordFace& face = this->Faces[f];
    const double* __restrict k = this->FaceK[f];
    const double* __restrict sr = s + lo;
    double* __restrict out = sums + std::size_t(lo) * nq;
    if (face.Thin)
    {
      const double* __restrict va = cell.Values[face.A];
      const double* __restrict vb = cell.Values[face.B];
      const double* __restrict vc = cell.Values[face.C];
      for (int i = 0; i < n; ++i)
      {
        double lam[3], fv[kMaxQuantities];
        const double zp = FaceCrossing(face, cell.Points, nullptr, sr[i], t, lam) - this->Z0;
        if (b == 0.0)
          AddInnerFaceTerm<NQ>(nq, zp, k, out + std::size_t(i) * nq);
        else
        {
          for (int q = 0; q < nq; ++q)
            fv[q] = lam[0] * va[q] + lam[1] * vb[q] + lam[2] * vc[q];
          AddOuterFaceTerm<NQ>(nq, zp, b, k, fv, out + std::size_t(i) * nq);
        }
      }
      continue;
    }
    const FacePlane& plane = this->Planes[f];
    const double dtA = t - plane.T;
    const double zRow = plane.Z + plane.Zt * dtA, zs = plane.Zs, s0 = plane.S;
    if (b == 0.0)
    {
      for (int i = 0; i < n; ++i)
        AddInnerFaceTerm<NQ>(nq, zRow + zs * (sr[i] - s0), k, out + std::size_t(i) * nq);
      continue;
    }
    double vRow[kMaxQuantities], vs[kMaxQuantities];
    for (int q = 0; q < nq; ++q)
    {
      vRow[q] = plane.F[q] + plane.Ft[q] * dtA;
      vs[q] = plane.Fs[q];
    }
    for (int i = 0; i < n; ++i)
    {
      const double ds = sr[i] - s0;
      double fv[kMaxQuantities];
      for (int q = 0; q < nq; ++q)
        fv[q] = vRow[q] + vs[q] * ds;
      AddOuterFaceTerm<NQ>(nq, zRow + zs * ds, b, k, fv, out + std::size_t(i) * nq);
    }
  }
  for (std::size_t v = 0; v < values; ++v)
    image[v] += sums[v];
}

// ---- CellSweep::AddRow: the row rasterised -------------------------------------------
namespace
{
// x clamped to [0, limit] (NaN: 0), as min/max instructions rather than branches (where
// a crossing falls differs edge to edge, so branches would be mispredicted).
inline double ClampIndex(double x, double limit)
{
#if defined(__SSE2__)
  // (maxsd returns its second operand when either is NaN.)
  const __m128d v = _mm_max_sd(_mm_set_sd(x), _mm_setzero_pd());
  return _mm_cvtsd_f64(_mm_min_sd(v, _mm_set_sd(limit)));
#else
  return x > 0.0 ? (x < limit ? x : limit) : 0.0;
#endif
}
}

// OrientSign's floating filter, the exact predicate where it cannot decide, then the tie.
int CellSweep::EdgeSignAt(int e, double s) const
{
  const ChordEdge& edge = this->Edges[e];
  double value;
  const int exact = OrientSign(
    this->Cell->Points[edge.From], this->Cell->Points[edge.To], s, this->RowT, edge.Ds, edge.Dt, value);
  return exact != 0 ? exact : edge.Tie;
}

// Face f's shape (thin or not), and for a well-shaped face the planes of its depth and
// values over the image plane (see AddRowQuantities): gradients from the edges A->B and
// A->C, divided by twice the projected area. Made when a ray first crosses the face.
void CellSweep::SetupPlane(int f, bool values) const
{
  const CellTets& cell = *this->Cell;
  ChordFace& face = this->Faces[f];
  this->PlaneReady |= std::uint32_t(1) << f;
  SetupFaceShape(cell.Points, face);
  if (this->Quadratic)
  {
    // (Each edge's corrections made once per cell, the face's pointers once per face.)
    this->FaceDev[f][0] = this->DevOf(face.EdgeAB);
    this->FaceDev[f][1] = this->DevOf(face.EdgeBC);
    this->FaceDev[f][2] = this->DevOf(face.EdgeAC);
  }
  if (face.Thin)
    return; // crossed by the edge-and-height rule, no planes
  FacePlane& plane = this->Planes[f];
  const double* pa = cell.Points[face.A];
  const double* pb = cell.Points[face.B];
  const double* pc = cell.Points[face.C];
  const double ds1 = pb[0] - pa[0], dt1 = pb[1] - pa[1];
  const double ds2 = pc[0] - pa[0], dt2 = pc[1] - pa[1];
  const double inv = 1.0 / face.Area2; // (non-zero: the face is not edge-on)
  auto gradient = [&](double va, double vb, double vc, double& gs, double& gt) {
    const double dv1 = vb - va, dv2 = vc - va;
    gs = (dv1 * dt2 - dv2 * dt1) * inv;
    gt = (ds1 * dv2 - ds2 * dv1) * inv;
  };
  plane.S = pa[0];
  plane.T = pa[1];
  // (In face form the depth relative to the cell's Z0.)
  plane.Z = this->FaceForm ? pa[2] - this->Z0 : pa[2];
  gradient(pa[2], pb[2], pc[2], plane.Zs, plane.Zt);
  const double* a = cell.Values[face.A];
  const double* b = cell.Values[face.B];
  const double* c = cell.Values[face.C];
  for (int q = 0; q < (values ? this->Nq : 0); ++q)
  {
    plane.F[q] = a[q];
    gradient(a[q], b[q], c[q], plane.Fs[q], plane.Ft[q]);
  }
  if (this->Quadratic)
  {
    gradient(0.0, 1.0, 0.0, plane.Bs, plane.Bt);
    gradient(0.0, 0.0, 1.0, plane.Cs, plane.Ct);
  }
}

void CellSweep::AddRow(const double* s, int n, double* __restrict image)
{
  return this->Quadratic ? this->AddRowDispatch<true>(s, n, image)
                         : this->AddRowDispatch<false>(s, n, image);
}

template <bool Quad>
void CellSweep::AddRowDispatch(const double* s, int n, double* __restrict image)
{
  switch (this->Nq)
  {
    case 1:
      return this->AddRowQuantities<1, Quad>(s, n, image);
    case 2:
      return this->AddRowQuantities<2, Quad>(s, n, image);
    case 3:
      return this->AddRowQuantities<3, Quad>(s, n, image);
    case 4:
      return this->AddRowQuantities<4, Quad>(s, n, image);
    case 5:
      return this->AddRowQuantities<5, Quad>(s, n, image);
    default:
      return this->AddRowQuantities<0, Quad>(s, n, image);
  }
}

// The same rules and operations as AddRayQuantities, reordered: edges, then faces, then tets
// over the whole row instead of per ray. Each ray still receives its tets' chords in tet
// order, so the sums are the same bits. (One function of four numbered phases, about 290
// lines: the phases hand each other the row's splits, spans and crossings in local arrays;
// it is the kernel's hot loop, measured in Documentation/raster-kernel.md.)
template <int NQ, bool Quad>
void CellSweep::AddRowQuantities(const double* s, int n, double* __restrict image)
{
  if (n <= 0)
    return;
  if (!this->RowsReady)
    this->SetupRows();
  const CellTets& cell = *this->Cell;
  const int nq = NQ > 0 ? NQ : this->Nq;
  const double t = this->RowT;

  // 1. Edges. The exact edge function orient(From, To, (s, t)) = Left - Dt (s - FromS) is
  //    linear in s with slope -Dt (its sign exact in the rounded Dt), and the tie rule
  //    gives a zero the sign it has just right of it, so the effective sign is +1 on
  //    a prefix of the rays (Dt > 0) or on a suffix (Dt < 0), or constant (Dt = 0). Split[e]
  //    is where it changes. The floating zero crossing, as a continuous ray index x, errs
  //    by less than `margin` (rounding of its terms; pixel centres are evenly spaced to a
  //    few ulps of the image size, far below kSplitMargin of their spacing), so where x
  //    lies farther than that from every ray the split is ceil(x); otherwise exact tests on
  //    the rays around it decide.
  constexpr double kSplitMargin = 1e-6; // rays
  int split[kMaxCellEdges + 2];
  split[kZeroSlot] = 0; // (FaceBound's fillers)
  split[kRaySlot] = n;
  const double s0 = s[0];
  const double perRay = n > 1 && s[n - 1] > s0 ? double(n - 1) / (s[n - 1] - s0) : 0.0;
  // The crossings, their margins and the splits they give, for all edges at once (two
  // edges per SSE2 instruction, without branches, over the padded slots); `unsure` marks
  // the edges that the exact tests must decide (a crossing within its margin of a ray, a
  // row of one ray) and those with Dt = 0.
  const int slots = (this->NumberOfEdges + 1) & ~1;
  const double absS0 = std::fabs(s0);
  const double last = double(n - 1), nd = double(n);
  std::uint32_t unsure = 0;
#if defined(__SSE2__)
  {
    const __m128d vs0 = _mm_set1_pd(s0), vper = _mm_set1_pd(perRay), vabs0 = _mm_set1_pd(absS0);
    const __m128d vm0 = _mm_set1_pd(kSplitMargin), v16 = _mm_set1_pd(16.0 * kEps);
    const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0), vn = _mm_set1_pd(nd);
    const __m128d vlast = _mm_set1_pd(last);
    const __m128d absMask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
    for (int e = 0; e < slots; e += 2)
    {
      const __m128d fromS = _mm_load_pd(this->FromS + e);
      const __m128d shift = _mm_mul_pd(_mm_load_pd(this->Left + e), _mm_load_pd(this->InvDt + e));
      const __m128d x = _mm_mul_pd(_mm_sub_pd(_mm_add_pd(fromS, shift), vs0), vper);
      // (Rounding of the terms, each a few eps of its magnitude, and of the rays' spacing.)
      const __m128d terms = _mm_add_pd(
        _mm_add_pd(_mm_and_pd(fromS, absMask), _mm_and_pd(shift, absMask)), vabs0);
      const __m128d margin = _mm_add_pd(vm0,
        _mm_mul_pd(v16, _mm_add_pd(_mm_mul_pd(terms, vper), _mm_and_pd(x, absMask))));
      // k = ceil(x) clamped to [0, n] (NaN: 0; maxpd returns its second operand then); ray
      // k - 1 must lie before the crossing and ray k after it, each by the margin.
      const __m128d clamped = _mm_min_pd(_mm_max_pd(x, zero), vn);
      const __m128i k32 = _mm_cvttpd_epi32(clamped);
      __m128d kd = _mm_cvtepi32_pd(k32);
      const __m128d up = _mm_and_pd(_mm_cmplt_pd(kd, clamped), one);
      kd = _mm_add_pd(kd, up);
      const __m128d before =
        _mm_or_pd(_mm_cmpeq_pd(kd, zero), _mm_cmpgt_pd(_mm_sub_pd(x, _mm_sub_pd(kd, one)), margin));
      const __m128d after = _mm_or_pd(_mm_cmpeq_pd(kd, vn), _mm_cmpgt_pd(_mm_sub_pd(kd, x), margin));
      const __m128d outside = _mm_or_pd(_mm_cmplt_pd(x, _mm_sub_pd(zero, margin)),
        _mm_cmpgt_pd(x, _mm_add_pd(vlast, margin)));
      const __m128d good = _mm_and_pd(_mm_or_pd(_mm_and_pd(before, after), outside),
        _mm_cmpneq_pd(_mm_load_pd(this->Dt + e), zero));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(split + e), _mm_cvttpd_epi32(kd));
      unsure |= std::uint32_t(~_mm_movemask_pd(good) & 3) << e;
    }
  }
#else
  for (int e = 0; e < slots; ++e)
  {
    const double shift = this->Left[e] * this->InvDt[e];
    const double x = (this->FromS[e] + shift - s0) * perRay;
    const double margin = kSplitMargin +
      16.0 * kEps * ((std::fabs(this->FromS[e]) + std::fabs(shift) + absS0) * perRay + std::fabs(x));
    const double clamped = ClampIndex(x, nd);
    int k = int(clamped);
    k += double(k) < clamped;
    const double kd = double(k);
    const bool before = (k == 0) | (x - (kd - 1.0) > margin);
    const bool after = (k == n) | (kd - x > margin);
    const bool outside = (x < -margin) | (x > last + margin);
    split[e] = k;
    unsure |= std::uint32_t(!(((before & after) | outside) && this->Dt[e] != 0.0)) << e;
  }
#endif
  const std::uint32_t edges =
    this->NumberOfEdges < 32 ? (std::uint32_t(1) << this->NumberOfEdges) - 1 : ~std::uint32_t(0);
  unsure = perRay > 0.0 ? unsure & edges : edges;
  split[kZeroSlot] = 0; // (slots past the last edge may have written them)
  split[kRaySlot] = n;
  for (; unsure; unsure &= unsure - 1)
  {
    const int e = LowestBit(unsure);
    const double dt = this->Dt[e];
    // Along a row with Dt = 0 the value is Left, the product of two differences of
    // doubles: its sign is exact; zero takes the tie rule (zero for a zero-length edge:
    // never +1). That edge is +1 on all rays or none, a suffix from 0 or from n.
    if (dt == 0.0)
    {
      const double left = this->Left[e];
      const bool positive = left > 0.0 || (left == 0.0 && this->Edges[e].Tie > 0);
      split[e] = positive ? 0 : n;
      continue;
    }
    // Too close to a ray to tell (or a row of one ray): exact tests on the rays around it,
    // from ceil(x). "Past the change" at ray i: the effective sign is the suffix's.
    int k = split[e];
    const bool rises = dt < 0.0;
    auto past = [&](int i) { return (this->EdgeSignAt(e, s[i]) > 0) == rises; };
    while (k > 0 && past(k - 1))
      --k;
    while (k < n && !past(k))
      ++k;
    split[e] = k;
  }

  // 2. Faces: a face holds the rays where its edges have the signs of its hit test
  //    (ChordFace::Want): AB and BC positive and AC not, or the reverse; an edge-on face
  //    none. Each is an interval, so the face holds a span of rays: from the largest split
  //    of the edges that must be positive on a suffix or not positive on a prefix, to the
  //    smallest split of the others (FaceBounds, from Setup).
  int total = 0, hitFaces = 0;
  int hitList[kMaxCellFaces];
  std::uint32_t hitMask = 0; // bit f: face f holds rays of this row
  for (int f = 0; f < this->NumberOfFaces; ++f)
  {
    const FaceBound& bound = this->FaceBounds[f];
    const int l0 = split[bound.Lo[0]], l1 = split[bound.Lo[1]], l2 = split[bound.Lo[2]];
    const int h0 = split[bound.Hi[0]], h1 = split[bound.Hi[1]], h2 = split[bound.Hi[2]];
    const int l01 = l0 > l1 ? l0 : l1, h01 = h0 < h1 ? h0 : h1;
    const int lo = l01 > l2 ? l01 : l2;
    int hi = h01 < h2 ? h01 : h2;
    hi = hi > lo ? hi : lo;
    this->SpanLo[f] = lo;
    this->SpanHi[f] = hi;
    this->SpanAt[f] = total;
    total += hi - lo;
    hitList[hitFaces] = f;
    hitFaces += hi > lo;
    hitMask |= std::uint32_t(hi > lo) << f;
  }
  if (total == 0)
    return;
  if (!Quad && this->FaceForm)
    return this->AddRowFaces<NQ>(s, n, hitList, hitFaces, image);

  // 3. Crossings: per face, over its span, the depth and the interpolant's values (thin
  //    faces by FaceCrossing's rules, the others from the face's planes).
  if (this->FaceZ.size() < std::size_t(total))
    this->FaceZ.resize(std::size_t(total));
  if (this->FaceF.size() < std::size_t(total) * nq)
    this->FaceF.resize(std::size_t(total) * nq);
  double* __restrict faceZ = this->FaceZ.data();
  double* __restrict faceF = this->FaceF.data();
  for (int h = 0; h < hitFaces; ++h)
  {
    const int f = hitList[h];
    const int lo = this->SpanLo[f], hi = this->SpanHi[f];
    if (!(this->PlaneReady >> f & 1u))
      this->SetupPlane(f);
    const ChordFace& face = this->Faces[f];
    // (Indexed from the span's first ray.)
    double* __restrict z = faceZ + this->SpanAt[f];
    double* __restrict fv = faceF + std::size_t(this->SpanAt[f]) * nq;
    const double* __restrict a = cell.Values[face.A];
    const double* __restrict b = cell.Values[face.B];
    const double* __restrict c = cell.Values[face.C];
    if (face.Thin)
    {
      for (int i = 0; i < hi - lo; ++i)
      {
        double lam[3];
        z[i] = FaceCrossing(face, cell.Points, nullptr, s[lo + i], t, lam);
        for (int q = 0; q < nq; ++q)
          fv[std::size_t(i) * nq + q] = lam[0] * a[q] + lam[1] * b[q] + lam[2] * c[q];
        if (Quad)
          this->AddBubbles(f, lam[0], lam[1], lam[2], fv + std::size_t(i) * nq);
      }
      continue;
    }
    // A well-shaped face: depth and values are linear over it, v = vA + vs (s - sA) +
    // vt (t - tA) with A its canonical first vertex (conditioned by its relative area,
    // above 1e-2 here), so a ray costs one product and two sums per quantity. Everything
    // comes from the face's canonical vertices and the ray, so every cell holding the
    // face computes the same bits and chords telescope.
    const FacePlane& plane = this->Planes[f];
    const double* __restrict sr = s + lo;
    const double dtA = t - plane.T;
    const double zRow = plane.Z + plane.Zt * dtA, zs = plane.Zs;
    double vRow[kMaxQuantities], vs[kMaxQuantities];
    for (int q = 0; q < nq; ++q)
    {
      vRow[q] = plane.F[q] + plane.Ft[q] * dtA;
      vs[q] = plane.Fs[q];
    }
    const double bRow = plane.Bt * dtA, cRow = plane.Ct * dtA;
    for (int i = 0; i < hi - lo; ++i)
    {
      const double ds = sr[i] - plane.S;
      z[i] = zRow + zs * ds;
      double* __restrict out = fv + std::size_t(i) * nq;
      for (int q = 0; q < nq; ++q)
        out[q] = vRow[q] + vs[q] * ds;
      if (Quad)
      {
        // (As AddRayQuantities: the same operations.)
        const double lb = bRow + plane.Bs * ds, lc = cRow + plane.Cs * ds;
        this->AddBubbles(f, 1.0 - lb - lc, lb, lc, out);
      }
    }
  }

  // 4. Tets, in order: over the runs of rays in which the same of its faces are hit, the
  //    chord from the entry to the exit face (when the hit faces are not one entry and one
  //    exit: from the nearer to the farther crossing, ray by ray, as AddRayQuantities).
  // The chords of a run [lo, hi) of rays from face fn to face ff.
  auto addRun = [&](int lo, int hi, int fn, int ff, double weight, int tet) {
    // (Each indexed from the run's first ray.)
    const int on = this->SpanAt[fn] + lo - this->SpanLo[fn];
    const int of = this->SpanAt[ff] + lo - this->SpanLo[ff];
    const double* __restrict zn = faceZ + on;
    const double* __restrict zf = faceZ + of;
    const double* __restrict vn = faceF + std::size_t(on) * nq;
    const double* __restrict vf = faceF + std::size_t(of) * nq;
    double* __restrict run = image + std::size_t(lo) * nq;
    if (Quad)
      this->SetupCurvature<NQ>(tet);
    for (int i = 0; i < hi - lo; ++i)
      AddSweepChord<Quad>(nq, weight, zn[i], zf[i], vn + std::size_t(i) * nq,
        vf + std::size_t(i) * nq, this->Curv[tet], this->CurvBound[tet], this->Step,
        run + std::size_t(i) * nq);
  };
  for (int tt = 0; tt < this->NumberOfTets; ++tt)
  {
    const Tet& tet = this->Tets[tt];
    // A tet holds chords on this row only where two of its faces hold rays of it.
    const std::uint32_t tetHit = tet.Bits & hitMask;
    if ((tetHit & (tetHit - 1)) == 0)
      continue;
    if (tet.Decided)
    {
      if (!(tet.EntryBits & hitMask) || !(tet.ExitBits & hitMask))
        continue;
      // Every face has a role: the exact tests put a ray either outside the tet or inside
      // exactly one entry and one exit face, so the runs are the overlaps of an entry
      // face's span with an exit face's span.
      for (int k = 0; k < tet.NumberOfPairs; ++k)
      {
        const int fn = tet.Pairs[k][0], ff = tet.Pairs[k][1];
        const int lo = this->SpanLo[fn] > this->SpanLo[ff] ? this->SpanLo[fn] : this->SpanLo[ff];
        const int hi = this->SpanHi[fn] < this->SpanHi[ff] ? this->SpanHi[fn] : this->SpanHi[ff];
        if (lo < hi)
          addRun(lo, hi, fn, ff, tet.Weight, tt);
      }
      continue;
    }
    int cut[8];
    int cuts = 0;
    for (int k = 0; k < 4; ++k)
    {
      const int f = tet.Faces[k];
      if (this->SpanLo[f] < this->SpanHi[f])
      {
        cut[cuts++] = this->SpanLo[f];
        cut[cuts++] = this->SpanHi[f];
      }
    }
    if (cuts < 4) // fewer than two faces hit anywhere on the row
      continue;
    for (int x = 1; x < cuts; ++x)
      for (int y = x; y > 0 && cut[y] < cut[y - 1]; --y)
      {
        const int tmp = cut[y];
        cut[y] = cut[y - 1];
        cut[y - 1] = tmp;
      }
    for (int m = 0; m + 1 < cuts; ++m)
    {
      const int lo = cut[m], hi = cut[m + 1];
      if (lo == hi)
        continue;
      std::uint32_t hit = 0;
      int count = 0;
      for (int k = 0; k < 4; ++k)
      {
        const int f = tet.Faces[k];
        if (this->SpanLo[f] <= lo && lo < this->SpanHi[f])
        {
          hit |= std::uint32_t(1) << f;
          ++count;
        }
      }
      if (count < 2)
        continue;
      const std::uint32_t entry = hit & tet.EntryBits, exit = hit & tet.ExitBits;
      const double weight = tet.Weight;
      if (entry && exit && (entry & (entry - 1)) == 0 && (exit & (exit - 1)) == 0 &&
        hit == (entry | exit))
      {
        addRun(lo, hi, LowestBit(entry), LowestBit(exit), weight, tt);
        continue;
      }
      for (int i = lo; i < hi; ++i)
      {
        int fn = -1, ff = -1;
        double znear = 0.0, zfar = 0.0;
        for (int k = 0; k < 4; ++k)
        {
          const int f = tet.Faces[k];
          if (!(hit & (std::uint32_t(1) << f)))
            continue;
          const double zk = faceZ[this->SpanAt[f] + i - this->SpanLo[f]];
          if (fn < 0 || zk < znear)
          {
            fn = f;
            znear = zk;
          }
          if (ff < 0 || zk > zfar)
          {
            ff = f;
            zfar = zk;
          }
        }
        const double* __restrict an =
          faceF + std::size_t(this->SpanAt[fn] + i - this->SpanLo[fn]) * nq;
        const double* __restrict af =
          faceF + std::size_t(this->SpanAt[ff] + i - this->SpanLo[ff]) * nq;
        if (Quad)
          this->SetupCurvature<NQ>(tt);
        AddSweepChord<Quad>(nq, weight, znear, zfar, an, af, this->Curv[tt], this->CurvBound[tt],
          this->Step, image + std::size_t(i) * nq);
      }
    }
  }
}

namespace
{
// The lattice depths k step in [a, b) of the chord [lo, hi]: the first k0 and their number
// m; false for none.
inline bool LatticeDepths(double lo, double hi, double a, double b, double step, double& k0,
  double& m)
{
  if (!(step > 0.0) || !(b > a) || !(hi > lo))
    return false;
  k0 = std::ceil(a / step);
  m = std::ceil(b / step) - k0;
  return m > 0.0;
}
}

double LatticeSum(double lo, double hi, double a, double b, double step, double* sumOffset)
{
  *sumOffset = 0.0;
  double k0, m;
  if (!LatticeDepths(lo, hi, a, b, step, k0, m))
    return 0.0;
  *sumOffset = step * (k0 * m + 0.5 * m * (m - 1.0)) - m * lo;
  return m;
}

double LatticeQuadraticSum(double lo, double hi, double a, double b, double step)
{
  double k0, m;
  if (!LatticeDepths(lo, hi, a, b, step, k0, m))
    return 0.0;
  // (z_k - lo)(z_k - hi) = u_k (u_k - L), u_k = u0 + i step, L = hi - lo:
  //   sum u_k = m u0 + step S1,  sum u_k^2 = m u0^2 + 2 u0 step S1 + step^2 S2,
  //   S1 = m (m - 1) / 2,  S2 = (m - 1) m (2 m - 1) / 6.
  const double u0 = k0 * step - lo, length = hi - lo;
  const double s1 = 0.5 * m * (m - 1.0), s2 = (m - 1.0) * m * (2.0 * m - 1.0) / 6.0;
  const double sumU = m * u0 + step * s1;
  const double sumU2 = m * u0 * u0 + 2.0 * u0 * step * s1 + step * step * s2;
  return sumU2 - length * sumU;
}

double QuadraticPieceIntegral(double lo, double hi, double a, double b)
{
  // int (z - lo)(z - hi) dz over [a, b], in u = z - lo: [u^3 / 3 - L u^2 / 2] from
  // alpha = a - lo to beta = b - lo, L = hi - lo.
  const double alpha = a - lo, beta = b - lo, length = hi - lo;
  return (beta * beta * beta - alpha * alpha * alpha) / 3.0 -
    0.5 * length * (beta * beta - alpha * alpha);
}

} // namespace flowimaging
