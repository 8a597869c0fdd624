#include "CellChords.h"

#include <cmath>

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

// Local edge index of the tet edge (a, b), a < b.
int EdgeIndex(int a, int b)
{
  static const int table[4][4] = { { -1, 0, 1, 2 }, { 0, -1, 3, 4 }, { 1, 3, -1, 5 },
    { 2, 4, 5, -1 } };
  return table[a][b];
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

// Boundary faces with outward orientation, VTK vertex order.
const int kHexFaces[6][4] = { { 0, 4, 7, 3 }, { 1, 2, 6, 5 }, { 0, 1, 5, 4 }, { 3, 7, 6, 2 },
  { 0, 3, 2, 1 }, { 4, 5, 6, 7 } };
const int kWedgeTriangles[2][3] = { { 0, 1, 2 }, { 3, 5, 4 } };
const int kWedgeQuads[3][4] = { { 0, 3, 4, 1 }, { 1, 4, 5, 2 }, { 2, 5, 3, 0 } };

struct Builder
{
  CellTets& Out;
  int Centroid;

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
      if (Less(this->Out.Points[q[k]], this->Out.Points[q[m]]))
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
  int nq, CellTets& out)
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
      if (Less(out.Points[k], out.Points[m]))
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

    Builder builder{ out, nv };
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
  for (int t = 0; t < out.NumberOfTets; ++t)
    out.Weights[t] = (dets[t] * total >= 0.0) ? 1.0 : -1.0;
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
    this->Box[0] = std::fmin(this->Box[0], this->P[k][0]);
    this->Box[1] = std::fmax(this->Box[1], this->P[k][0]);
    this->Box[2] = std::fmin(this->Box[2], this->P[k][1]);
    this->Box[3] = std::fmax(this->Box[3], this->P[k][1]);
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
    face.Area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    face.Orientation = face.Area2 > 0.0 ? 1 : (face.Area2 < 0.0 ? -1 : 0);
  }
}

double TetChord::Sample(double s, double t, double weight, double* integral) const
{
  // Canonical edge functions and their effective signs at (s, t).
  double value[6];
  int sign[6];
  for (int e = 0; e < 6; ++e)
  {
    const Edge& edge = this->Edges[e];
    const double* p = this->P[edge.From];
    value[e] = edge.Ds * (t - p[1]) - edge.Dt * (s - p[0]);
    sign[e] = value[e] > 0.0 ? 1 : (value[e] < 0.0 ? -1 : edge.Tie);
  }

  // Faces whose projection holds the ray: depth and barycentric weights of the crossing.
  int hits = 0;
  double zNear = 0.0, zFar = 0.0;
  double lamNear[3] = { 0, 0, 0 }, lamFar[3] = { 0, 0, 0 };
  int faceNear = -1, faceFar = -1;
  for (int k = 0; k < 4; ++k)
  {
    const Face& face = this->Faces[k];
    const int o = face.Orientation;
    if (o == 0)
      continue;
    if (face.SignAB * sign[face.EdgeAB] != o || face.SignBC * sign[face.EdgeBC] != o ||
      face.SignCA * sign[face.EdgeCA] != o)
      continue;
    // lambda_C = orient(A, B, x) / orient(A, B, C), and cyclically.
    const double lam[3] = { face.SignBC * value[face.EdgeBC] / face.Area2,
      face.SignCA * value[face.EdgeCA] / face.Area2, face.SignAB * value[face.EdgeAB] / face.Area2 };
    const double z =
      lam[0] * this->P[face.A][2] + lam[1] * this->P[face.B][2] + lam[2] * this->P[face.C][2];
    if (hits == 0 || z < zNear)
    {
      zNear = z;
      faceNear = k;
      lamNear[0] = lam[0];
      lamNear[1] = lam[1];
      lamNear[2] = lam[2];
    }
    if (hits == 0 || z > zFar)
    {
      zFar = z;
      faceFar = k;
      lamFar[0] = lam[0];
      lamFar[1] = lam[1];
      lamFar[2] = lam[2];
    }
    ++hits;
  }
  if (hits < 2)
    return 0.0;

  // Linear interpolant along the chord: int f dz = chord * (f_near + f_far) / 2.
  const double chord = zFar - zNear;
  const double scale = 0.5 * chord * weight;
  const Face& fn = this->Faces[faceNear];
  const Face& ff = this->Faces[faceFar];
  for (int q = 0; q < this->Nq; ++q)
  {
    const double fNear = lamNear[0] * this->F[fn.A][q] + lamNear[1] * this->F[fn.B][q] +
      lamNear[2] * this->F[fn.C][q];
    const double fFar = lamFar[0] * this->F[ff.A][q] + lamFar[1] * this->F[ff.B][q] +
      lamFar[2] * this->F[ff.C][q];
    integral[q] += scale * (fNear + fFar);
  }
  return chord;
}

} // namespace flowimaging
