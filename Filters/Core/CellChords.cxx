#include "CellChords.h"

#include <cmath>
#include <initializer_list>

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
bool DiagonalLess(const double* p, const double* q, double quantum)
{
  if (quantum > 0.0)
    for (int i = 0; i < 3; ++i)
    {
      // Bins centred on multiples of the quantum: "round" coordinates (multiples of
      // powers of two, common in generated grids) sit mid-bin, not on a bin boundary.
      const double a = std::floor(p[i] / quantum + 0.5), b = std::floor(q[i] / quantum + 0.5);
      if (a != b)
        return a < b;
    }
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
constexpr double kEps = 1.1102230246251565e-16;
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

// Six times the signed volume of tet (a, b, c, d).
double Det(const double* a, const double* b, const double* c, const double* d)
{
  const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double w[3] = { d[0] - a[0], d[1] - a[1], d[2] - a[2] };
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
    u[2] * (v[0] * w[1] - v[1] * w[0]);
}

// Rounding bound of Det(a, b, c, d): a 3x3 determinant of differences has a relative
// rounding error below ~ 16 eps (|row|^3), |row| the largest L1 extent from a.
double DetBound(const double* a, const double* b, const double* c, const double* d)
{
  double scale = 0.0;
  for (const double* q : { b, c, d })
  {
    const double extent = std::fabs(q[0] - a[0]) + std::fabs(q[1] - a[1]) + std::fabs(q[2] - a[2]);
    scale = extent > scale ? extent : scale;
  }
  return 16.0 * kEps * scale * scale * scale;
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
  double Quantum;

  void Triangle(int a, int b, int c)
  {
    int* tet = this->Out.Tets[this->Out.NumberOfTets++];
    tet[0] = a;
    tet[1] = b;
    tet[2] = c;
    tet[3] = this->Centroid;
  }

  // Quad (a, b, c, d) in cyclic order, split along the diagonal from its canonical
  // smallest vertex; both triangles keep the quad's orientation.
  void Quad(int a, int b, int c, int d)
  {
    const int q[4] = { a, b, c, d };
    int m = 0;
    for (int k = 1; k < 4; ++k)
      if (DiagonalLess(this->Out.Points[q[k]], this->Out.Points[q[m]], this->Quantum))
        m = k;
    if (m == 0 || m == 2)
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
} // namespace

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

bool DecomposeCell(CellKind kind, const double* const points[], const double* const values[],
  int nq, CellTets& out, double quantum)
{
  const int nv = NumberOfVertices(kind);
  if (nv == 0 || nq < 0 || nq > kMaxQuantities)
    return false;
  // A voxel is a hexahedron with vertices 2 <-> 3 and 6 <-> 7 exchanged.
  static const int voxelToHex[8] = { 0, 1, 3, 2, 4, 5, 7, 6 };
  for (int k = 0; k < nv; ++k)
  {
    const int src = kind == CellKind::Voxel ? voxelToHex[k] : k;
    out.Points[k][0] = points[src][0];
    out.Points[k][1] = points[src][1];
    out.Points[k][2] = points[src][2];
    out.Values[k] = values[src];
  }
  out.NumberOfTets = 0;

  if (kind == CellKind::Tetra)
  {
    out.Tets[0][0] = 0;
    out.Tets[0][1] = 1;
    out.Tets[0][2] = 2;
    out.Tets[0][3] = 3;
    out.NumberOfTets = 1;
  }
  else if (kind == CellKind::Pyramid)
  {
    // Base quad 0-1-2-3, apex 4: two tets sharing the base diagonal.
    int m = 0;
    for (int k = 1; k < 4; ++k)
      if (DiagonalLess(out.Points[k], out.Points[m], quantum))
        m = k;
    const int a = (m == 0 || m == 2) ? 0 : 1;
    const int tets[2][4] = { { a, a + 1, a + 2, 4 }, { a, a + 2, (a + 3) % 4, 4 } };
    for (int t = 0; t < 2; ++t)
      for (int k = 0; k < 4; ++k)
        out.Tets[t][k] = tets[t][k];
    out.NumberOfTets = 2;
  }
  else
  {
    // Cone the triangulated boundary to the centroid (vertex index nv).
    double* c = out.Points[nv];
    c[0] = c[1] = c[2] = 0.0;
    for (int q = 0; q < nq; ++q)
      out.CentroidValues[q] = 0.0;
    for (int k = 0; k < nv; ++k)
    {
      for (int i = 0; i < 3; ++i)
        c[i] += out.Points[k][i];
      for (int q = 0; q < nq; ++q)
        out.CentroidValues[q] += out.Values[k][q];
    }
    for (int i = 0; i < 3; ++i)
      c[i] /= nv;
    for (int q = 0; q < nq; ++q)
      out.CentroidValues[q] /= nv;
    out.Values[nv] = out.CentroidValues;

    Builder builder{ out, nv, quantum };
    if (kind == CellKind::Wedge)
    {
      for (const auto& tri : kWedgeTriangles)
        builder.Triangle(tri[0], tri[1], tri[2]);
      for (const auto& quad : kWedgeQuads)
        builder.Quad(quad[0], quad[1], quad[2], quad[3]);
    }
    else
    {
      for (const auto& quad : kHexFaces)
        builder.Quad(quad[0], quad[1], quad[2], quad[3]);
    }
  }

  // Orientation of each tet relative to the whole cell.
  double dets[kMaxTetsPerCell];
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
    out.Weights[t] = (undecided || dets[t] * total >= 0.0) ? 1.0 : -1.0;
  }
  out.Volume = std::fabs(total) / 6.0;
  return true;
}

void TetChord::Setup(const double* const p[4], const double* const f[4], int nq)
{
  this->Nq = nq;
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

  // Canonical rank of each vertex (ties between coincident vertices by local index).
  int rank[4];
  for (int a = 0; a < 4; ++a)
  {
    rank[a] = 0;
    for (int b = 0; b < 4; ++b)
      if (b != a && (Less(this->P[b], this->P[a]) ||
                      (b < a && !Less(this->P[a], this->P[b]) && !Less(this->P[b], this->P[a]))))
        ++rank[a];
  }

  // Edges, each evaluated in its canonical direction (smaller rank first).
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
    {
      Edge& e = this->Edges[EdgeIndex(a, b)];
      const bool forward = rank[a] < rank[b];
      e.From = forward ? a : b;
      e.To = forward ? b : a;
      e.Flip = forward ? 1 : -1;
      e.Ds = this->P[e.To][0] - this->P[e.From][0];
      e.Dt = this->P[e.To][1] - this->P[e.From][1];
      // Sign of the edge function at a point moved by (delta, delta^2), delta -> 0+:
      // E changes by Ds*delta^2 - Dt*delta.
      e.Tie = e.Dt != 0.0 ? (e.Dt > 0.0 ? -1 : 1) : (e.Ds != 0.0 ? (e.Ds > 0.0 ? 1 : -1) : 0);
    }

  // The tet's orientation, once: the sign of det(P0, P1, P2, P3), undecided within its
  // rounding bound (a sliver; DecomposeCell's weights use the same test).
  const double tetDet = Det(this->P[0], this->P[1], this->P[2], this->P[3]);
  const bool tetUndecided =
    std::fabs(tetDet) <= DetBound(this->P[0], this->P[1], this->P[2], this->P[3]);

  // Faces: face k is opposite vertex k, its vertices taken in canonical order.
  for (int k = 0; k < 4; ++k)
  {
    int v[3], n = 0;
    for (int i = 0; i < 4; ++i)
      if (i != k)
        v[n++] = i;
    // sort the three by rank
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        if (rank[v[j]] < rank[v[i]])
        {
          const int tmp = v[i];
          v[i] = v[j];
          v[j] = tmp;
        }
    Face& face = this->Faces[k];
    face.A = v[0];
    face.B = v[1];
    face.C = v[2];
    auto edgeOf = [&](int x, int y, int& edge, int& sign) {
      const int lo = x < y ? x : y, hi = x < y ? y : x;
      edge = EdgeIndex(lo, hi);
      // Value of the edge function for the direction x -> y, from the canonical one.
      const int localDir = x < y ? 1 : -1;
      sign = localDir * this->Edges[edge].Flip;
    };
    edgeOf(face.A, face.B, face.EdgeAB, face.SignAB);
    edgeOf(face.B, face.C, face.EdgeBC, face.SignBC);
    edgeOf(face.C, face.A, face.EdgeCA, face.SignCA);
    const double* a = this->P[face.A];
    const double* b = this->P[face.B];
    const double* c = this->P[face.C];
    face.Orientation = OrientSign(a, b, c[0], c[1], b[0] - a[0], b[1] - a[1], face.Area2);
    // Inside: SignXY * sign(edge XY) == Orientation for the three edges, i.e. each edge's
    // sign is Orientation * SignXY.
    face.Factor[0] = double(face.Orientation * face.SignBC);
    face.Factor[1] = double(face.Orientation * face.SignCA);
    face.Factor[2] = double(face.Orientation * face.SignAB);
    face.EdgeMask = 0;
    face.Want = face.Orientation == 0 ? 1u << 6 : 0u;
    const int faceEdges[3] = { face.EdgeAB, face.EdgeBC, face.EdgeCA };
    const int faceSigns[3] = { face.SignAB, face.SignBC, face.SignCA };
    for (int i = 0; i < 3 && face.Orientation != 0; ++i)
    {
      face.EdgeMask |= 1u << faceEdges[i];
      if (face.Orientation * faceSigns[i] > 0)
        face.Want |= 1u << faceEdges[i];
    }
    // Entry or exit: the tet lies on the +z side of an entry face, i.e. the inward normal
    // has a positive z component: sign(Area2) * sign(det(B - A, C - A, P_k - A)) > 0.
    // Undecided when the determinant is within its rounding error (a sliver tet).
    // det(A, B, C, P_k) is the tet's determinant times the parity of the permutation
    // (A, B, C, k) of (0, 1, 2, 3).
    const int order[4] = { face.A, face.B, face.C, k };
    int inversions = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        inversions += order[j] < order[i];
    const bool positive = (tetDet > 0.0) == (inversions % 2 == 0);
    face.Entry = (face.Orientation == 0 || tetUndecided)
      ? 0
      : (positive == (face.Orientation > 0) ? 1 : -1);
    // Thin in projection (a sliver, or a face seen nearly edge-on): barycentric weights
    // from normalised edge functions lose their digits there (their error is about
    // eps / relative area, and moves the crossing anywhere in the face, also along its
    // long edge, where the depth varies most). Such faces are crossed by "edge and height"
    // weights instead (see Cross): exact along the longest projected edge, ill conditioned
    // only across it, where the face's depth varies least. Both rules depend only on the
    // face, so both tets of a shared face agree. Threshold: relative area 1e-2, where the
    // normalised weights' depth error (eps / relative area x the face's depth range) is
    // ~100 eps of it; edge and height weights cost more (about a division and a dozen
    // products per crossing), so well-shaped faces keep the cheaper rule.
    const int verts[3] = { face.A, face.B, face.C };
    double longest = -1.0;
    for (int e = 0; e < 3; ++e)
    {
      const double* p0 = this->P[verts[e]];
      const double* p1 = this->P[verts[(e + 1) % 3]];
      const double len2 = (p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]);
      if (len2 > longest)
      {
        longest = len2;
        face.LongWeight = e;
        face.LongWeightTo = (e + 1) % 3;
      }
    }
    constexpr double kThinRelativeArea = 1e-2;
    face.Thin = std::fabs(face.Area2) <= kThinRelativeArea * longest;
  }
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
  unsigned positive = 0; // bit e: edge e's effective sign is +1
  for (int e = 0; e < 6; ++e)
  {
    const Edge& edge = this->Edges[e];
    const int exact =
      OrientSign(this->P[edge.From], this->P[edge.To], s, t, edge.Ds, edge.Dt, value[e]);
    positive |= unsigned((exact != 0 ? exact : edge.Tie) > 0) << e;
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
    const Face& face = this->Faces[k];
    if ((positive & face.EdgeMask) != face.Want)
      continue;
    // Barycentric weights: lambda_C = orient(A, B, x) / orient(A, B, C), and cyclically.
    // The exact signs put x inside; rounding may still leave tiny values of the wrong
    // sign (slivers seen edge-on), so they are clamped to the face and normalised by their
    // sum (equal to orient(A, B, C) in exact arithmetic). The result depends only on the
    // face and the ray, so both cells of a shared face compute the same depth.
    double* lam = lamHit[hits];
    if (face.Thin)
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
      // from the face's canonical vertices and canonical edge values, so both tets of a
      // face compute the same crossing bit for bit and chords telescope.
      // Each weight is taken from the nearer end of the edge (mu and 1 - mu, phi and
      // 1 - phi as separate projections; orient(A, B, x) and orient(A, B, C) about the end
      // nearer x and C), so that a crossing near a short edge of a needle keeps its
      // position along that edge to relative rounding.
      const int from = face.LongWeight, to = face.LongWeightTo, opp = 3 - from - to;
      const int ids[3] = { face.A, face.B, face.C };
      const double* pa = this->P[ids[from]];
      const double* pb = this->P[ids[to]];
      const double* pc = this->P[ids[opp]];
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
    else
    {
      // Unnormalised weights: l_v = orient of the edge opposite v at x = lambda_v |Area2|.
      const double l[3] = { face.Factor[0] * value[face.EdgeBC],
        face.Factor[1] * value[face.EdgeCA], face.Factor[2] * value[face.EdgeAB] };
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
    zHit[hits] =
      lam[0] * this->P[face.A][2] + lam[1] * this->P[face.B][2] + lam[2] * this->P[face.C][2];
    faceHit[hits] = k;
    entries += face.Entry > 0;
    exits += face.Entry < 0;
    ++hits;
  }
  if (hits < 2)
    return false;
  int near = -1, far = -1;
  if (hits == 2 && entries == 1 && exits == 1)
  {
    near = this->Faces[faceHit[0]].Entry > 0 ? 0 : 1;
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
  const Face& fn = this->Faces[faceHit[near]];
  const Face& ff = this->Faces[faceHit[far]];
  nearHit.F[0] = this->F[fn.A];
  nearHit.F[1] = this->F[fn.B];
  nearHit.F[2] = this->F[fn.C];
  farHit.F[0] = this->F[ff.A];
  farHit.F[1] = this->F[ff.B];
  farHit.F[2] = this->F[ff.C];
  return true;
}

bool TetChord::Cross(
  double s, double t, double& zNear, double& zFar, double* fNearOut, double* fFarOut) const
{
  Hit hn, hf;
  if (!this->Hits(s, t, hn, hf))
    return false;
  zNear = hn.Z;
  zFar = hf.Z;
  Interpolate(this->Nq, hn, fNearOut);
  Interpolate(this->Nq, hf, fFarOut);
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

double TetChord::Sample(double s, double t, double weight, double* integral) const
{
  Hit hn, hf;
  if (!this->Hits(s, t, hn, hf))
    return 0.0;
  // Linear interpolant along the chord: int f dz = chord * (f_near + f_far) / 2, with
  // f_near and f_far as Cross gives them (the same operations, so the same bits).
  const double chord = hf.Z - hn.Z;
  AddChord(this->Nq, 0.5 * chord * weight, hn, hf, integral);
  return chord;
}

double TetChord::SampleFixed(
  double s, double t, double weight, double step, double* integral) const
{
  double zNear, zFar, fNear[kMaxQuantities], fFar[kMaxQuantities];
  if (!this->Cross(s, t, zNear, zFar, fNear, fFar))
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
    for (int q = 0; q < this->Nq; ++q)
      integral[q] += scale * (m * fLo[q] + (fHi[q] - fLo[q]) * slope);
  }
  return zFar - zNear;
}

double LatticeSum(double lo, double hi, double a, double b, double step, double* sumOffset)
{
  *sumOffset = 0.0;
  if (!(step > 0.0) || !(b > a) || !(hi > lo))
    return 0.0;
  const double k0 = std::ceil(a / step), k1 = std::ceil(b / step);
  const double m = k1 - k0;
  if (!(m > 0.0))
    return 0.0;
  *sumOffset = step * (k0 * m + 0.5 * m * (m - 1.0)) - m * lo;
  return m;
}

} // namespace flowimaging
