// CellChords: the chord of a straight ray through a cell and the exact integral of the
// cell's interpolant along it (Documentation/physics.md section 5). VTK-free.
//
// Every cell is integrated as a set of tetrahedra on which the interpolant is linear, so
// along a chord it is linear and  int f dz = chord * (f_in + f_out) / 2  exactly.
// Decompositions (vertex numbering as VTK's cell types, which the core adopts):
//   tetra       1 tet;
//   pyramid     2 tets, the base quad split along its diagonal from the canonical
//               smallest vertex;
//   wedge, hex  every quad face split along its diagonal from its canonical smallest
//               vertex, every boundary triangle coned to the cell centroid (value = mean of
//               the vertex values): 8 and 12 tets.
// "Canonical smallest" compares coordinates (quantised, then exact) lexicographically, so
// two cells sharing a face (in one block or in two) split it the same way: the
// decomposition is conforming. The filter compares world coordinates (ChooseDiagonals),
// so the decomposition is the same for every view.
//
// Watertightness. A ray (s, t) meets a tet where (s, t) lies inside the projections of
// two of its faces, one where it enters and one where it leaves. Point-in-triangle tests
// are built from edge functions evaluated for each edge in one canonical direction, with
// exact ties (ray through an edge or vertex) broken as if the ray were moved by an
// infinitesimal (delta, delta^2) in (s, t). Every face is therefore claimed by the same
// rays from both of its cells, and a ray through a shared face, edge or vertex is counted
// once: never zero times, never twice.
//
// Orientation. Tets of one cell carry the sign of their volume relative to the cell's total
// volume, so cells that are not star-shaped from their centroid still integrate to the
// integral over the region their faces enclose. A tet whose volume is below its rounding
// error (a sliver of a cell collapsed to a sheet or a rod) has no decidable orientation:
// it counts with +1 and its chord unsigned (nearer to farther crossing).
//
// Quadratic interpolant (optional). With point gradients, every tet carries the conforming
// piecewise-quadratic field of its vertex values and edge midpoints, each midpoint from
// the Hermite data of its edge's two ends (exact for quadratic fields):
//   f = sum_i f_i lambda_i + sum_edges 4 d_ab lambda_a lambda_b,
//   d_ab = (grad f_a - grad f_b) . (x_b - x_a) / 8,
// and a centroid value f_c = mean f_i + mean (grad f_i . (c - x_i)) / 2 (also exact for
// quadratics; the mean alone errs by O(h^2)). A face's values depend on its own vertices
// and edges, so neighbours agree on shared faces. Along a chord of length L the field is
// quadratic, so with the end values and its second-derivative coefficient c (constant per
// tet: c = sum_edges 4 d_ab (d lambda_a/dz)(d lambda_b/dz))
//   int f dz = L (f_in + f_out) / 2 - c L^3 / 6,
// with |c L^2| <= 4 sum |d_ab| (the bubbles vary by at most that along a chord) enforced,
// so that slivers cannot amplify rounding. Limiter: a point next to a shock carries a flag
// (QuadraticValuesPerPoint: high-order gradients there are no Hermite data of the field);
// every edge with a flagged end keeps the linear midpoint, and every cell with a flagged
// vertex its mean centroid value and linear spokes, so that shocks add no overshoot.
//
// Two implementations of these rules: TetChord, one tet at a time (fixed-step sampling,
// overlap segments, tests), and CellSweep, all tets of a cell at once (the exact path),
// whose shared edges and faces are evaluated once per ray, or once per row of rays when
// the row is rasterised. Both meet the same faces and tets on every ray; their sums agree
// to rounding (their crossings of well-shaped faces are computed differently, below).
//
// Face form (CellSweep, linear cells). With c_t = df/dz on tet t (constant) the chord's
// integral is an antiderivative's difference, w_t [F_t(z_exit) - F_t(z_entry)] with
// F_t(z) = f z' - c_t z'^2 / 2, z' = z - Z0 for any depth Z0 fixed per cell, so the cell's
// sum is one term per face crossed, B_f f z' + K_f z'^2 (CellSweep::SetFaceForm): no entry
// face paired with its exit face, and inner faces (B_f = 0) need no values.
//
// Crossing depths. Where a ray crosses a face, its depth and values come from the face's
// vertices in canonical order and the ray alone, so every tet and cell holding a face
// computes them bit for bit alike and chords telescope along a ray. Well-shaped faces:
// TetChord uses normalised edge-function barycentrics, CellSweep the face's planes of
// depth and values over the image plane (one product and two sums per quantity and ray).
// Thin ones (projected area <= 1e-2 of the longest projected edge squared: slivers,
// needles, faces seen nearly edge-on), in both, "edge and height" weights, exact along the
// longest edge and clamped to the face's cross-section across it, so that the depth errs
// by rounding times the face's depth slope, never by its whole depth range.
#ifndef flowimaging_CellChords_h
#define flowimaging_CellChords_h

#include <cstdint>
#include <vector>

namespace flowimaging
{

/// Cell kinds, numbered as VTK's cell type ids.
enum class CellKind : std::uint8_t
{
  Tetra = 10,
  Voxel = 11,
  Hexahedron = 12,
  Wedge = 13,
  Pyramid = 14
};

/// The most quantities one traversal integrates (OPD, 2 deflections, Laplacian, ...).
constexpr int kMaxQuantities = 8;
/// The most tetrahedra one cell decomposes into (hexahedron: 12).
constexpr int kMaxTetsPerCell = 12;
/// The most vertices of a cell kind above, plus its centroid.
constexpr int kMaxCellVertices = 9;
/// The most distinct edges and faces of one cell's tets (hexahedron: 12 edges, 6 quad
/// diagonals and 8 spokes to the centroid; 12 boundary triangles and 18 inner ones).
constexpr int kMaxCellEdges = 26;
constexpr int kMaxCellFaces = 30;
/// Number of decomposition patterns DecomposeCell produces (CellTets::Pattern): one tet,
/// 2 pyramid splits, 2^3 wedge splits, 2^6 hexahedron splits.
constexpr int kCellPatterns = 1 + 2 + 8 + 64;

/// Number of vertices of a cell kind (0 for an unknown kind).
int NumberOfVertices(CellKind kind);

/// A cell ready to integrate: vertices in view coordinates, their values, and its tets.
struct CellTets
{
  double Points[kMaxCellVertices][3];
  // NumberOfQuantities values per vertex; when Quadratic, followed by their gradients in
  // view coordinates (3 per quantity: value q's at 3 q + 0..2 past the values) and a
  // shock flag (QuadraticValuesPerPoint).
  const double* Values[kMaxCellVertices];
  bool Quadratic = false;
  double CentroidValues[4 * kMaxQuantities + 1];
  int Tets[kMaxTetsPerCell][4];
  double Weights[kMaxTetsPerCell]; // +1 or -1 (orientation relative to the cell)
  int NumberOfTets = 0;
  int NumberOfPoints = 0; // vertices, plus the centroid when the tets use it
  double Dets[kMaxTetsPerCell]; // six times each tet's signed volume (vertex order)
  bool Undecided[kMaxTetsPerCell]; // |Dets| within its rounding bound: orientation unknown
  double Volume = 0.0; // |sum of the tets' signed volumes|: the cell's volume
  // Which of DecomposeCell's kCellPatterns tet lists (a kind and its quad diagonals) the
  // tets are, in [0, kCellPatterns); -1 for tets given otherwise. Cells of one pattern
  // have the same edges and faces, so CellSweep derives them once per pattern.
  int Pattern = -1;
};

/// Decompose a cell. `points[k]` are the view coordinates of its vertices in VTK order,
/// `values[k]` their quantity vectors (for cell data pass the cell's vector for every k).
/// Returns false for an unknown kind or a cell whose total volume is exactly zero (a fully
/// collapsed cell, which holds no chord). Quad diagonals: `diagonals` as ChooseDiagonals
/// gives them (from the cell's world coordinates: the same tets for every view), or, when
/// negative, chosen here from `points` quantised to `quantum` (length, 0 = exact).
/// `quadratic`: each `values[k]` holds the quantities' gradients after them (CellTets::
/// Values), and the cell is integrated with the quadratic interpolant (header comment).
bool DecomposeCell(CellKind kind, const double* const points[], const double* const values[],
  int numberOfQuantities, CellTets& out, double quantum = 0.0, int diagonals = -1,
  bool quadratic = false);

/// Values per point of the quadratic interpolant with nq quantities: the quantities, their
/// gradients (3 each), and a shock flag, non-zero where a shock sensor found a jump next to
/// the point (its gradients are then no Hermite data: every edge holding it keeps the
/// linear midpoint, every cell holding it its mean centroid value and linear spokes).
constexpr int QuadraticValuesPerPoint(int nq) { return 4 * nq + 1; }
inline bool ShockFlagged(const double* values, int nq) { return values[4 * nq] != 0.0; }

/// The quadratic interpolant's midpoint correction d_ab of edge a -> b for one quantity,
/// from its ends' gradients ga, gb (3 each) and positions xa, xb (header comment; the
/// limiter is the callers'). d(a, b) = d(b, a) bit for bit.
double EdgeMidpointCorrection(const double* ga, const double* gb, const double* xa, const double* xb);

/// The quad diagonals DecomposeCell takes for a cell of `kind` with vertices `points` (any
/// coordinates, in VTK order): bit q set when quad q is split from its second vertex, each
/// quad split along the diagonal from its canonical smallest vertex (lexicographic on the
/// coordinates quantised to `quantum`, then exact), so that two cells sharing a face split
/// it alike. Quantising keeps the choice when tied vertices (symmetric grids) round
/// differently. Chosen from world coordinates, with a quantum from the data's size, the
/// decomposition, hence the interpolant the image integrates, does not depend on the view.
int ChooseDiagonals(CellKind kind, const double* const points[], double quantum);

/// Fixed-step sampling (Wu, Le & He's trapezoid rule on a lattice of depths z_k = k step,
/// of the integrand extended by zero outside the cells, which is step * sum f(z_k)) of a
/// linear f, f(lo) = fLo, f(hi) = fHi, over the half-open piece [a, b) of [lo, hi]: every
/// lattice depth of a ray falls in exactly one piece of a partition of the ray into
/// half-open pieces, so shared faces are sampled once. Closed form, O(1) per piece:
///   m = ceil(b/step) - ceil(a/step),  sum z_k = step (k0 m + m (m - 1) / 2),
///   sum f(z_k) = m fLo + (fHi - fLo) (sum z_k - m lo) / (hi - lo).
/// Returns m; *sumZ receives sum (z_k - lo).
double LatticeSum(double lo, double hi, double a, double b, double step, double* sumOffset);

/// sum (z_k - lo)(z_k - hi) over the lattice depths z_k = k step in [a, b) (the fixed-step
/// sum of the quadratic term of a chord, see CellTets::Quadratic), without cancellation:
/// u_k = z_k - lo = u0 + i step, i = 0 .. m - 1.
double LatticeQuadraticSum(double lo, double hi, double a, double b, double step);

/// int_a^b (z - lo)(z - hi) dz: the exact integral of a chord's quadratic term over the
/// piece [a, b] of [lo, hi] (-(hi - lo)^3 / 6 over the whole chord).
double QuadraticPieceIntegral(double lo, double hi, double a, double b);

/// An edge of a projected tet, evaluated in its canonical direction (From before To in
/// the canonical order). Shared by TetChord and CellSweep.
struct ChordEdge
{
  int From, To; // vertex indices
  double Ds, Dt; // To - From in (s, t)
  int Tie;       // effective sign when the edge function is exactly zero
};

/// A face of a tet, with its hit test and crossing rule (see the header comment); it
/// depends only on the face's vertices, so every tet holding the face agrees on it.
/// Shared by TetChord and CellSweep.
struct ChordFace
{
  int A, B, C;                // vertices in canonical order
  int EdgeAB, EdgeBC, EdgeAC; // indices of its edges (each A->B, B->C, A->C canonically)
  double Area2;               // twice the signed projected area (canonical order)
  int Orientation;            // exact sign of Area2; 0 = edge-on face, never hit
  bool Thin;                  // small relative projected area (sliver or nearly edge-on)
  int LongWeight, LongWeightTo; // its longest projected edge, as weight indices (0 A, ...)
  // The hit test as bits: the ray is inside the face's projection when its edge signs
  // (bit e set: edge e's effective sign is +1) masked by EdgeMask equal Want (an edge-on
  // face has a Want that no mask gives).
  std::uint32_t EdgeMask, Want;
  double Factor[3]; // signs turning the edge values opposite A, B, C into unnormalised
                    // barycentrics
};

/// Ray-tetrahedron chord with the tie rules above.
class TetChord
{
public:
  /// Prepare tet (p[0..3], view coordinates) with vertex values f[k][0..nq) (when
  /// `quadratic`, followed by their gradients, as CellTets::Values: the quadratic
  /// interpolant).
  void Setup(const double* const p[4], const double* const f[4], int numberOfQuantities,
    bool quadratic = false);

  /// Integrate along the ray (s, t). Returns the chord length (0 when the ray misses)
  /// and adds chord * (f_in + f_out)/2 * weight to integral[q] for every quantity.
  double Integrate(double s, double t, double weight, double* integral) const;

  /// The crossing of ray (s, t), with the same rules: depths where the chord starts and
  /// ends (zFar < zNear through slivers, so that chords telescope) and the interpolant's
  /// values there (NumberOfQuantities each). `curvature` (optional, NumberOfQuantities)
  /// receives c of f(z) = linear + c (z - zNear)(z - zFar) along the chord (0 for the
  /// linear interpolant). Returns false when the ray misses.
  bool Cross(double s, double t, double& zNear, double& zFar, double* fNear, double* fFar,
    double* curvature = nullptr) const;

  /// The paper's fixed-step quadrature instead of the exact integral: adds
  /// weight * step * sum of f(z_k) over the lattice depths z_k = k step (k integer) that
  /// lie in the chord [z_near, z_far) (oriented; see LatticeSum), for every quantity.
  /// Returns the chord length (0 when the ray misses).
  double IntegrateFixedStep(double s, double t, double weight, double step, double* integral) const;

  /// Projected bounding box (smin, smax, tmin, tmax).
  const double* Bounds() const { return this->Box; }

  /// Where a ray enters or leaves: depth, barycentric weights on the face and its
  /// vertices' values (Cross's rules, before the values are interpolated).
  struct Hit
  {
    double Z;
    double Lam[3];
    const double* F[3];
    int Face; // which of the tet's faces (opposite vertex Face)
  };

private:
  double P[4][3];
  const double* F[4];
  int Nq = 0;
  bool Quadratic = false;
  // Quadratic: 4 d of each edge (EdgeIndex order) per quantity, and per quantity the
  // chord coefficient c and its bound 4 sum |d|.
  double Dev[6][kMaxQuantities];
  double Curv[kMaxQuantities], CurvBound[kMaxQuantities];
  void Values(const Hit& h, double* out) const;
  double ChordCurvature(int q, double chord) const;
  double Box[4];
  ChordEdge Edges[6]; // local vertex pair (a < b) -> EdgeIndex(a, b)
  ChordFace Faces[4]; // face k is opposite vertex k
  int Entry[4];       // face k: +1 the ray enters the tet there, -1 leaves, 0 undecided
  bool Hits(double s, double t, Hit& nearHit, Hit& farHit) const;
};

/// All tets of one cell against the rays of an image row at once: RayIntegrator's exact
/// path. Each edge and face shared by several tets of the cell is set up once and
/// evaluated once per ray, not once per tet holding it (a hexahedron's 12 tets have 72
/// edges and 48 faces, of which 26 and 30 differ). The hit tests and tie rules are
/// TetChord's, so every ray meets the same faces and tets. Crossings of well-shaped faces
/// come from the face's planes of depth and values over the image plane (v = V + Vs (s -
/// S) + Vt (t - T), (S, T) its canonical first vertex; conditioned by the face's relative
/// area, above 1e-2), thin faces cross by TetChord's edge-and-height rule; both depend only
/// on the face and the ray, so every cell holding a face computes the same bits and chords
/// telescope. A cell's sums equal those of TetChord::Integrate of its tets to rounding,
/// summed in face form where that keeps the chords' rounding (SetFaceForm). Rays one at a
/// time (AddRay) or a row at once (AddRow) add the same bits.
class CellSweep
{
public:
  /// Prepare a decomposed cell (it must outlive the sweep's use). Returns false when its
  /// tets hold more distinct edges or faces than kMaxCellEdges / kMaxCellFaces (never for
  /// DecomposeCell's kinds).
  bool Setup(const CellTets& cell, int numberOfQuantities);

  /// Start the row of rays at t, with its span: [sLo, sHi] receives where they may meet
  /// the cell's projection (a superset: every edge crossing of the row lies in it); false
  /// when the row misses the cell.
  bool BeginRow(double t, double& sLo, double& sHi);

  /// Add the cell's integral along the ray (s, t) of the current row to integral[q]: in
  /// face form (SetFaceForm) the cell's sum of its faces' terms, in face order, then added;
  /// otherwise, for every tet in order, weight * chord * (f_in + f_out) / 2 (as
  /// TetChord::Integrate adds it).
  void AddRay(double s, double* __restrict integral) const;

  /// Start the row of rays at t without its span (for AddRow over a known range of rays).
  void BeginRow(double t);

  /// Set up every face of the cell now, for a cell that many rays cross. Otherwise the
  /// per-ray path (AddRay) sets up each face when a ray first crosses it, and AddRow all
  /// of them on its first row; the sums are the same bits either way.
  void SetupAllFaces();

  /// Whether some face of the cell is seen exactly edge-on (views along a grid axis): rays
  /// there meet exact ties often, which cost the per-ray tests far more than AddRow.
  bool HasEdgeOnFaces();

  /// Rasterise the current row (after either BeginRow) over the rays (s[i], t), i in
  /// [0, n): evenly spaced pixel centres (each within 1e-7 of the spacing of s[0] + i
  /// (s[n-1] - s[0]) / (n - 1), as ImagePlane::PixelS gives them for any resolution below
  /// 1e8). Adds to image[i nq + q] what AddRay(s[i]) adds, bit for bit. Along a row an edge
  /// function is linear in s, so its exact sign changes at most once: each edge's change
  /// is found once per row (exact tests next to it only), each face's hit test becomes a
  /// span of rays, and per ray only the faces' terms remain (in face form; with chords,
  /// each tet's pair of entry and exit faces is constant over runs of rays, and per ray
  /// the crossings, a product and two sums per quantity, and the chords remain). It pays
  /// off from rows of about 8 rays (RayIntegrator's choice).
  void AddRow(const double* s, int n, double* __restrict image);

  /// Whether the edge and face tests run two edges and four faces per SSE2 instruction
  /// (default, where the compiler targets SSE2) or one at a time (the portable loop; the
  /// same operations, so the same bits).
  void SetVectorised(bool on) { this->Vectorised = on && kHaveSimd; }
  bool GetVectorised() const { return this->Vectorised; }
  static const bool kHaveSimd;

  /// Whether cells may be summed in face form (default on; takes effect at the next Setup).
  /// A tet t of linear f with slope c_t = df/dz integrates along a chord to
  ///   w_t [F_t(z_exit) - F_t(z_entry)],  F_t(z) = f z' - c_t z'^2 / 2,  z' = z - Z0,
  /// (Z0 any depth fixed per cell: the middle of its depth range), so the cell's integral
  /// is a sum over the faces its rays cross, each face f adding at its own crossing
  ///   B_f f z' + K_f z'^2,  B_f = sum w_t s_tf,  K_f = -1/2 sum w_t s_tf c_t
  /// over the cell's tets holding it (s_tf = +1 where rays leave t, -1 where they enter).
  /// Inside the cell B_f = 0 (the two tets of a face cancel), so an inner face costs its
  /// depth and one product per quantity, and no entry face has to be paired with its exit
  /// face. The same value as the chords' to rounding, where the rounding of c_t z'^2 stays
  /// that of the chords: cells whose tets are all decided, with the linear interpolant and
  /// H sum_i |d lambda_i / dz| <= kFaceFormConditioning for every tet (H the cell's depth
  /// range; slivers have large barycentric slopes); other cells keep the chords.
  void SetFaceForm(bool on) { this->FaceFormAllowed = on; }
  /// Fixed-step sampling instead of the exact integral (step > 0, a length; default 0:
  /// exact; takes effect at the next Setup): each tet's chord, from its entry to its exit
  /// crossing, adds what TetChord::IntegrateFixedStep adds for it, weight step sum f(z_k)
  /// over the lattice depths z_k = k step inside it. Crossings come from the faces alone,
  /// so a lattice depth on a shared face is sampled once. Such cells keep the chords. For
  /// the linear interpolant only: quadratic cells ignore it (RayIntegrator samples those
  /// through TetChord).
  void SetFixedStep(double step) { this->Step = step > 0.0 ? step : 0.0; }
  double GetFixedStep() const { return this->Step; }
  bool GetFaceForm() const { return this->FaceFormAllowed; }
  /// Whether the cell of the last Setup is summed in face form.
  bool InFaceForm() const { return this->FaceForm; }
  static constexpr double kFaceFormConditioning = 64.0;

private:
  static constexpr int kEdgeSlots = 32; // kMaxCellEdges rounded up to whole vectors
  static constexpr int kFaceSlots = 32;
  struct Topology;
  const CellTets* Cell = nullptr;
  const Topology* Topo = nullptr;
  int Nq = 0;
  int NumberOfEdges = 0, NumberOfFaces = 0, NumberOfTets = 0;
  bool Vectorised = kHaveSimd;
  int Rank[kMaxCellVertices]; // canonical rank of each vertex
  ChordEdge Edges[kMaxCellEdges];
  // Bit e: edge e's canonical direction runs from its smaller to its larger vertex index.
  std::uint32_t ForwardBits = 0;
  // The edges' terms as arrays, for the per-ray loop: the From vertex's (s, t), the
  // direction, and per row left = Ds (t - FromT) and its magnitude. Slots past the last
  // edge hold a constant positive edge (Left 1, Dt 0), which decides no face.
  alignas(16) double FromS[kEdgeSlots];
  alignas(16) double FromT[kEdgeSlots];
  alignas(16) double Ds[kEdgeSlots];
  alignas(16) double Dt[kEdgeSlots];
  alignas(16) double InvDt[kEdgeSlots]; // 1 / Dt (0 where Dt = 0)
  alignas(16) double Left[kEdgeSlots];
  alignas(16) double AbsLeft[kEdgeSlots];
  double RowT = 0.0;
  // Faces are set up when first needed: by the per-ray path when a ray first crosses one
  // (SetupFaceAt; its shape, ChordFace::Thin and its longest edge, and its planes by
  // SetupPlane), all at once for rows (SetupAllFaces). Bit f of FaceReady: Faces[f] and
  // FaceOrder[f] are set.
  mutable ChordFace Faces[kMaxCellFaces];
  mutable std::uint8_t FaceOrder[kMaxCellFaces][3]; // positions in Topology::Face, by rank
  mutable std::uint32_t FaceReady = 0;
  bool AllFacesReady = false;
  // With every face set up, the hit tests with the faces' orientations, one comparison a
  // face: the edge signs masked by FaceMask equal FaceWant (ChordFace::EdgeMask, Want).
  alignas(16) std::uint32_t FaceMask[kFaceSlots];
  alignas(16) std::uint32_t FaceWant[kFaceSlots];
  int EdgeOnFaces = -1; // whether a face is seen edge-on; -1: not known yet
  struct Tet
  {
    int Faces[4]; // face k is opposite local vertex k
    std::uint32_t Bits; // 1 << face id of its faces
    // Of its faces whose role is known (Known), those where rays enter and where they
    // leave; all four once the rows are set up.
    std::uint32_t Known, EntryBits, ExitBits;
    double Weight;
    bool Decided; // orientation decided: every face not edge-on an entry or an exit
    int NumberOfPairs; // decided: its (entry face, exit face) pairs (e entries, x exits:
    std::uint8_t Pairs[4][2]; // e x <= 4 as e + x <= 4)
  };
  mutable Tet Tets[kMaxTetsPerCell];
  // A tet's weight with its role for face f (SetFaceForm's s_tf): +w where rays leave
  // the tet through f, -w where they enter it, 0 where no ray crosses f (edge-on).
  static double RoleWeight(const Tet& tet, int f)
  {
    const double role = (tet.ExitBits >> f & 1u) ? 1.0 : (tet.EntryBits >> f & 1u) ? -1.0 : 0.0;
    return tet.Weight * role;
  }
  // The edges and faces of a list of tets and each tet's faces: they depend only on the
  // tets' vertex lists, so they are derived once per pattern (CellTets::Pattern) and
  // reused for every cell of it. Vertices, edges and faces are cell-local indices; faces
  // are numbered as the tets first hold them (tet by tet, face k opposite local vertex k).
  struct Topology
  {
    bool Ready = false, Valid = false;
    int NumberOfEdges = 0, NumberOfFaces = 0;
    std::uint8_t Edge[kMaxCellEdges][2];      // its vertices, the smaller first
    std::uint8_t Face[kMaxCellFaces][3];      // its vertices, in the order first met
    std::uint8_t Opposite[kMaxCellFaces][3];  // the edge opposite Face[f][i]
    // The faces' hit tests without their orientation (see FacesHit): bits of face f's
    // three edges, and of those that its cycle Face[f][0] -> [1] -> [2] -> [0] runs from
    // the larger vertex index to the smaller. Slots past the last face never hit.
    alignas(16) std::uint32_t FaceEdges[kFaceSlots];
    alignas(16) std::uint32_t FaceReversed[kFaceSlots];
    std::uint16_t FaceTets[kMaxCellFaces];    // 1 << tet of the tets holding it
    std::uint8_t TetFace[kMaxTetsPerCell][4]; // the face opposite local vertex k
    std::uint8_t TetLocal[kMaxTetsPerCell][4][3]; // the local index of Face[...][i] in tet
    std::uint32_t TetBits[kMaxTetsPerCell];   // 1 << face id of its faces
    std::uint8_t TetEdge[kMaxTetsPerCell][6]; // its edges (local pairs as TetChord's)
  };
  std::vector<Topology> Topologies; // by pattern, made on first use
  Topology Scratch;                 // for tets without a pattern
  static void BuildTopology(const CellTets& cell, Topology& topology);
  const Topology* TopologyOf(const CellTets& cell);
  void SetupFaceAt(int f) const;
  void LearnRoles(Tet& tet, int t, std::uint32_t faces) const;
  void EdgeSigns(double s, double* value, std::uint32_t& positive, std::uint32_t& unsure) const;
  template <bool AllFaces> // whether every face is set up (SetupAllFaces)
  std::uint32_t FacesHit(std::uint32_t positive) const;
  template <int NQ, bool AllFaces, bool Quad> // NQ quantities (0: NumberOfQuantities)
  void AddRayQuantities(double s, double* __restrict integral) const;
  template <bool AllFaces, bool Quad>
  void AddRayDispatch(double s, double* __restrict integral) const;
  template <bool Quad>
  void AddRowDispatch(const double* s, int n, double* __restrict image);
  // The quadratic interpolant (CellTets::Quadratic): per edge (canonical direction) and
  // quantity its 4 d, per tet and quantity the chord coefficient c and its bound.
  bool Quadratic = false;
  mutable double Dev[kMaxCellEdges][kMaxQuantities];
  mutable double Curv[kMaxTetsPerCell][kMaxQuantities];
  mutable double CurvBound[kMaxTetsPerCell][kMaxQuantities];
  mutable std::uint32_t DevReady = 0, CurvReady = 0; // bit e, t: Dev[e], Curv[t] made
  const double* DevOf(int edge) const;
  template <int NQ> // NQ quantities (0: Nq)
  void SetupCurvature(int tet) const;
  // The bubbles of face f at barycentric weights (la, lb, lc) added to out, from the
  // corrections of its edges AB, BC, AC (FaceDev, resolved by SetupPlane).
  void AddBubbles(int f, double la, double lb, double lc, double* __restrict out) const;
  mutable const double* FaceDev[kMaxCellFaces][3];
  // Effective sign (+1 or -1, 0 only for a zero-length edge) of edge e at (s, RowT).
  int EdgeSignAt(int e, double s) const;
  template <int NQ, bool Quad>
  void AddRowQuantities(const double* s, int n, double* __restrict image);
  // AddRow's scratch: per face the span of rays it holds in the current row and the
  // offset of its crossings in FaceZ (one depth per ray) and FaceF (nq values per ray).
  int SpanLo[kMaxCellFaces], SpanHi[kMaxCellFaces], SpanAt[kMaxCellFaces];
  std::vector<double> FaceZ, FaceF;
  // Depth and values of a well-shaped face as planes over the image plane, v = V + Vs (s - S)
  // + Vt (t - T) with (S, T) its canonical first vertex; set up when a row first hits it.
  struct FacePlane
  {
    double S, T, Z, Zs, Zt;
    double F[kMaxQuantities], Fs[kMaxQuantities], Ft[kMaxQuantities];
    double Bs, Bt, Cs, Ct; // the barycentric weights of B and C (0 at A; quadratic only)
  };
  mutable FacePlane Planes[kMaxCellFaces];
  // The edges that bound a face's span of rays along a row: the span runs from the
  // largest split of its Lo edges to the smallest of its Hi edges, the unused entries
  // filled with kZeroSlot (split 0) and kRaySlot (split n, the row's length).
  static constexpr int kZeroSlot = kMaxCellEdges, kRaySlot = kMaxCellEdges + 1;
  struct FaceBound
  {
    std::uint8_t Lo[3], Hi[3];
  };
  FaceBound FaceBounds[kMaxCellFaces];
  mutable std::uint32_t PlaneReady = 0; // bit f: Faces[f]'s shape (and Planes[f]) set up
  void SetupPlane(int f, bool values = true) const;
  bool RowsReady = false; // Tet::Pairs and FaceBounds are set up
  void SetupRows();
  // The face form (SetFaceForm): each tet's slope of every quantity along z, and per face
  // (made when first crossed, after its roles in its tets) B_f and K_f. Planes of such a
  // cell hold depths relative to Z0, and values only for faces with B_f != 0.
  bool FaceFormAllowed = true, FaceForm = false;
  double Step = 0.0; // SetFixedStep
  double Z0 = 0.0;
  double ZSlope[kMaxTetsPerCell][kMaxQuantities];
  mutable double FaceB[kMaxCellFaces];
  mutable double FaceK[kMaxCellFaces][kMaxQuantities];
  mutable std::uint32_t CoefReady = 0; // bit f: FaceB[f], FaceK[f] and Planes[f] made
  mutable std::uint32_t ZeroFaces = 0; // bit f (made with them): B_f and every K_f zero
  bool SetupFaceForm();
  void SetupFaceCoefficients(int f) const;
  void SetupAllFaceCoefficients() const;
  void FinishFaceCoefficients(int f, double b, const double* k) const;
  template <int NQ, bool AllFaces>
  void AddRayFaces(double s, const double* value, std::uint32_t hit, double* __restrict integral) const;
  template <int NQ>
  void AddRowFaces(const double* s, int rays, const int* hitList, int hitFaces, double* __restrict image);
  std::vector<double> RowSums; // AddRowFaces' scratch: the cell's sums for each ray of a row
};

} // namespace flowimaging
#endif
