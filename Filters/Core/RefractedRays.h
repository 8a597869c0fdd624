// RefractedRays: rays bent by the refractive-index field, traced cell to cell through the
// scene's tetrahedra (RayModel 'Refracted', Documentation/physics.md section 12). VTK-free.
//
// Light runs along -z in view coordinates. A ray enters at (s, t, ZEntry) travelling along
// (0, 0, -1) in the ambient index n0, and is traced until its straight last line crosses
// z = ZExit. Index n = n0 + dn, dn = value 0 of each Mesh's points (linear on every
// tetrahedron) or cells (constant on every cell).
//
// Phases of Build:
//   1. Decomposition (on the RangeRunner, twice: count, then fill). Every cell not marked
//      in CellSkip is split by DecomposeCell with the call RayIntegrator makes: its
//      CellDiagonals when given, else diagonals chosen from view coordinates quantised to
//      the diagonal quantum (SetDiagonalQuantum), the mesh's quadratic flag and values, so
//      that the tetrahedra and their vertex values (the centroid value of hexahedra and
//      wedges included) are the ones the straight-ray path integrates. Tetrahedra whose
//      orientation is below rounding (DecomposeCell's Undecided) hold no volume and are
//      dropped; the others are stored positively oriented. Only the linear interpolant of
//      the vertex values is traced (a quadratic mesh's bubbles are not).
//   2. Connection (keys and each tetrahedron's gradient on the RangeRunner, a radix sort of
//      the keys and the matching serial). Each face is keyed
//      by the sorted triple of its vertex positions (bit-exact, -0 = +0); a key held by
//      exactly two tetrahedra on opposite sides connects them, in one cell, across cells and
//      across blocks (whose interfaces have bit-equal view coordinates). Other faces are
//      boundary faces. A connected face whose two sides' vertex values differ (cell data,
//      blocks with different values) is flagged as an index jump.
//   3. Voxelisation (serial). A uniform grid over the tetrahedra's bounding box, of about
//      one voxel per kTetsPerVoxel tetrahedra, bins every tetrahedron and every boundary
//      face by its bounding box widened by 1e-10 of the box's diagonal (more than the
//      rounding of the grid walk, far less than any cell).
//
// Trace, per ray, a state machine:
//   Outside: a straight line in n0. The voxels along it are walked (3-D DDA) and the
//     boundary faces binned there tested (Woop, Benthin & Wald's watertight ray/triangle
//     test, the vertices in canonical order, ties counted as hits) for the nearest one the
//     ray crosses inwards; none: the ray goes on to ZExit (Passed) or, heading up, ends
//     where it left the data (Reflected).
//   Inside a tetrahedron with entry point r0 and momentum p0 (|p0| = n(r0), restored at
//     every tetrahedron against rounding), with the gradient g of its linear n (G = |g|):
//     with dr/dtau = p the ray equation d/ds (n dr/ds) = grad n becomes r'' = n g, whose
//     solution, with a = g.p0, n00 = n(r0), X = G tau, is
//       r(tau) = r0 + p0 tau + (n00 C + a D) g,     p(tau) = p0 + (n00 S + a C) g,
//       n(tau) = n00 cosh X + a S,
//       S = sinh X / G,  C = (cosh X - 1) / G^2,  D = (sinh X - X) / G^3
//     (S' = cosh X, C' = S, D' = C: r'' = (n00 cosh X + a S) g = n g, and |p|^2 - n^2 is
//     conserved), each as tau^k times a power series in X^2 below X = 1 (no cancellation,
//     G = 0 gives the straight line exactly). Along the piece, ds = n dtau:
//       int ds          = n00 S + a C,
//       int (n - n0) ds = n00 dn0 tau + (n00 + dn0)(n00 G^2 D + a C)
//                         + n00^2 G^4 int C^2 + n00 a G^2 C^2 + a^2 int S^2,
//       int S^2 = 2 tau^3 sh3(2X),  int C^2 = tau^5 q5(X)  (sh3 = (sinh y - y)/y^3,
//       q5 = (sinh 2X / 4 - 2 sinh X + 3X/2) / X^5, both as series below 1),
//       int ds + dz     = (n00 + p0z) tau + D (n00 (gx^2 + gy^2) + gz b) + C b,
//       b = gx p0x + gy p0y + gz (p0z + n00),  n00 + p0z = (p0x^2 + p0y^2) / (n00 - p0z),
//     so the path excess int (n - n0) ds and the length excess int ds - (z drop) are sums
//     of small positive-scaled terms, never differences of large ones (the straight lines
//     outside add L (dx^2 + dy^2) / (1 - dz) to the length excess).
//   The exit: face k of the tetrahedron (outward normal m_k from its canonical vertex
//     order, so the two tetrahedra of a face compute m and m.(r - A) as exact negatives)
//     is crossed where f_k(tau) = d + v tau + w C + u D = 0, d = m.(r0 - A), v = m.p0,
//     w = n00 m.g, u = a m.g. Inside the tetrahedron n > 0, so f_k'' = n (m.g) keeps one
//     sign: f_k is convex or concave, and the first crossing from inside to outside is
//     found by Newton iterations that converge monotonically: from the left for concave
//     faces, from the right for convex ones. Each starts at the first root of the
//     quadratic part d + v tau + w tau^2 / 2 (within a relative O(G tau)^2 of the root;
//     G tau is 1e-5 .. 1e-3 in most cells), taken only where the checks put it on the
//     iteration's side: concave, f < 0 < f' there (else f >= 0 < f': one Newton step lands
//     left of the root, the tangent lying above f); convex (d <= 0: one root ahead),
//     f > 0 there (else from f <= 0 < f' one step lands past it). A face whose start fails
//     them searches as before: concave from tau = 0, convex from the face's straight
//     estimate -d / v (past the root by convexity) or the tetrahedron's crossing time
//     doubled until the path is outside. The face of the earliest quadratic root is solved
//     first; the others are ruled out without iterating where a bound puts them past the
//     best exit found (concave: the straight estimate, a lower bound; convex: f <= 0 at the
//     best exit, the entry face curving back included). An iteration stops when a step's
//     Taylor bound |f''| step^2 / (2 f') is below half an ulp of the iterate (|f''| <=
//     |m.g| (n00 cosh X + |a| S)), or when an iterate makes no progress (a double root, a
//     path tangent to a face, after 100 iterations, still an upper bound): 4.1
//     evaluations of the kernels per piece, the state at its end included, measured on the
//     Gaussian of the test CostsOnHexahedra. The entry face is a convex candidate only (the
//     path curving back out of it, d = 0 exactly, v < 0); a path lying in it (v = 0)
//     that curves out of it bounces at tau = 0 (a tie, below). G = 0 takes tau = -d / v
//     directly.
//   Ridges: where the interpolant's gradients on both sides of a face bend the ray back to
//     it, a ray (nearly) in the face's plane would bounce between the two tetrahedra in
//     ever shorter pieces. A bounce off the entry face shorter than 1e-2 of the
//     tetrahedron's size, with the tetrahedron across bending the ray back as well, is
//     replaced by a slide: the next piece, in the tetrahedron across, drops the normal
//     parts of p and g, so that the path follows the face (with the gradient along it,
//     which both sides share: the sliding motion of the ridge) to its next face. The
//     direction changes by at most half that fraction of the normal gradient's jump times
//     the size, below the interpolant's own error; where the face ends, the ray goes on
//     into one of the tetrahedra beside its edge, as rays off the plane do.
//     Where two ridges meet (a ridge line: x = y = 0 of a centred phantom on a lattice),
//     a ray on their edge is handed around it without end. Two signs of it end in a
//     slide along the edge, the momentum and gradient reduced to their parts along it
//     (the gradient's is the same in every tetrahedron holding the edge, the sliding
//     motion there): a slide that leaves its tetrahedron at once (shorter than that
//     fraction) through another face, followed within 8 steps by a slide in the same
//     tetrahedron on either face; or 128 pieces in a row shorter than that fraction of
//     their tetrahedra (more than a tie walk visits around a vertex), which slides along
//     the edge of the last tetrahedron nearer than that fraction of its size, the one
//     most along the momentum. The slide ends at the edge's far vertex.
//   Robustness: faces already crossed (d >= 0, v > 0) are left at tau = 0; exact ties
//     (d = 0 on lattices, rays through edges and vertices or lying in a face) are broken as
//     if the ray were moved by an infinitesimal (delta, delta^2) in (s, t), the same rule
//     for both tetrahedra of a face, so a ray in a face plane leaves on the side that
//     perturbation gives and a ray through a vertex walks the tetrahedra around it. An
//     offset d within 32 ulps of |m|_1 |r - A|_1 (a point on the face's plane, off its
//     first vertex) is evaluated again from the face's vertex nearest r with the normal
//     of the edges from it, both chosen from positions only: a vertex, or a point of an
//     axis-aligned edge, gives d = 0 exactly in both tetrahedra. A ray lying in a face
//     (d = v = 0) whose path curves out of it (m.g > 0; below 1e-12 of |m| |g| m.g is
//     rounding and counts as 0) leaves at tau = 0 too, after the straight ties (it
//     leaves at tau ~ sqrt(delta), they at tau ~ delta), ordered by -m_s / m.g; once
//     turned so at a point the ray is no longer where the perturbation put it, and until
//     it moves on, faces it lies in are left only by curvature (the walk follows the
//     gradient around an edge or vertex, not back to the perturbed side).
//   Index jumps (a flagged face, a boundary face, entering from outside, wherever the two
//     sides' n at the point differ): vector Snell's
//     law with the unit normal m of the face, pointing into the second medium, t the unit
//     direction, c_i = t.m, eta = n1 / n2,
//       c_t^2 = c_i^2 + (1 - eta^2) |t - c_i m|^2,  (1 - eta^2) = (n2 - n1)(n2 + n1) / n2^2,
//       t' = eta (t - c_i m) + c_t m  (normalised),  p = n2 t',
//     total internal reflection (c_t^2 < 0): t' = t - 2 c_i m, the ray stays on its side.
//   Leaving through a boundary face: the tetrahedra binned at the point (point location,
//     all face distances below 1e-12 of the tetrahedron's and the point's size) are tested;
//     one the ray enters (other than the one it left, not left at once by the tie rules,
//     with a straight advance of at least 1e-9 of its size: an overlapping or
//     non-conforming block, a re-entrant corner) takes
//     it on, refracted if its n differs; otherwise the ray refracts into n0 and goes on
//     straight, possibly re-entering the data later (concave data, holes). Boundary faces
//     nearer than 1e-13 of the data's diagonal are not re-entered.
//   Step limit: the steps of a ray (tetrahedra crossed, entries, reflections) may not
//     exceed 1024 + 8 (Nx + Ny + Nz) (mean tetrahedra per occupied voxel), eight times what
//     a straight ray through the grid can meet; beyond it the ray ends Stuck, as it does
//     where n <= 0 or no exit is found (Exit is then where it stopped).
//   ZEntry and ZExit lie 1e-3 of the data's diagonal plus 64 ulps of the largest |z|
//     beyond its z range (never rounded onto it).
//   MaxDrift is sampled where the ray leaves each tetrahedron.
//
// Memory: 40 bytes per tetrahedron (4 int32 vertex ids, 4 int32 neighbours, an int32 value
// slot, 32 bits of face bits) and 32 for its gradient and its norm (computed once in
// Build: the costliest part of a tetrahedron's geometry, which the rays visiting it would
// recompute each time), 32 per point (coordinates and dn, the cells' centroids included:
// about 5 bytes per tetrahedron on hexahedra), 8 per cell (the cell values), 4 per voxel
// entry (about 4 to 5 entries per tetrahedron), 24 per boundary face, plus 16 per voxel:
// 96.4 bytes per tetrahedron measured on 40^3 hexahedra (GetMemoryBytes; 64.4 without the
// gradients). Build holds 16 bytes per face (64 per tetrahedron) more while it connects
// the faces, twice that during their sort. Indices are int32: more than 2^31 - 1 points,
// tetrahedra or boundary faces are refused. The face planes are not stored: 96 bytes per
// tetrahedron, or 48 per face shared, for a cross product per face per visit.
//
// Cost (one core, -O3, 40^3 warped hexahedra, 768000 tetrahedra, the Gaussian of the test
// CostsOnHexahedra): Build 0.78 s, of which the face keys and gradients (on the
// RangeRunner) 0.23 s, the serial radix sort 0.13 s, the serial matching of the faces (its
// random access to the tetrahedra) 0.2 s and the binning 0.07 s; tracing 154 ns per
// tetrahedron crossed (175 before the stored gradients, the quadratic starts and the
// pruned searches). The bundled blunt fin (450000 tetrahedra, 109 crossed per ray), two
// threads: 138 CPU ns per crossing at 1025^2 rays (a 1024^2 shadowgraph: 16 s of CPU,
// 8.3 s wall; 173 ns and 10.2 s before), and a repeated update's Build with the
// extraction 0.34 s (0.27 s before: the phases that allocate, 1b and keys, take 0.14 s
// more though their work grew by 0.01 s, first touches of memory that the allocator had
// given back to the system on the machine measured, since Build now also allocates 14 MB
// of gradients and a 29 MB sort scratch; the sort itself 0.13 -> 0.10 s). What bounds it is the instruction count: about 2050 instructions per crossing
// (callgrind, the Gaussian above), 13 per ns at 154 ns, several per cycle, so few memory
// stalls. The piece itself takes 1520 of them (its exit search with 4 evaluations of the
// kernels, and the per-face offsets, rates, tie checks and classification before it,
// most of that; the state at the exit and the path integrals the rest), the face planes
// per visit (4 cross products) 260, the walk between tetrahedra 120, spread over many
// lines (none above 6 %).
//
// Threading: Build runs its per-cell and per-tetrahedron loops on the RangeRunner and its
// results do not depend on how they are split. Trace is const, allocates nothing and
// reads only what Build made: any number of threads may trace at once, and a ray's
// result does not depend on which other rays are traced or in which order.
#ifndef flowimaging_RefractedRays_h
#define flowimaging_RefractedRays_h

#include "RayIntegration.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace flowimaging
{

/// How a traced ray ended.
enum class RayStatus : std::uint8_t
{
  Passed = 0,    // left the data heading on (Direction[2] < 0) and crossed the exit plane
  Reflected = 1, // turned back (total internal reflection, or bent past 90 degrees): it
                 // never reaches the exit plane; Exit and Direction are where it left the data
  Stuck = 2      // the step limit was reached (a tracing failure, counted and reported)
};

/// One traced ray. Light runs towards the camera, against the view direction: in view
/// coordinates (s, t, z) it enters travelling along -z through (S, T, ZEntry).
struct RefractedRay
{
  double Exit[3] = { 0, 0, 0 };      // where its last straight line crosses z = ZExit
  double Direction[3] = { 0, 0, -1 }; // unit direction of that line
  double PathExcess = 0.0;   // integral of (n - n0) ds along the path, entry plane to Exit
  double LengthExcess = 0.0; // geometric path length, entry plane to Exit, minus (ZEntry - ZExit)
                             // (Reflected and Stuck rays: minus (ZEntry - Exit[2]))
  double MaxDrift = 0.0;     // largest distance of the path from the straight line (S, T),
                             // sampled where it leaves each tetrahedron
  std::int32_t Tets = 0;     // tetrahedra crossed
  RayStatus Status = RayStatus::Passed;
};

/// Runs fn(begin, end) over [0, n) in ranges of about `grain`, possibly on several threads
/// (the filter passes vtkSMPTools); the default runs it serially.
using RangeRunner = std::function<void(std::int64_t n, std::int64_t grain,
  const std::function<void(std::int64_t begin, std::int64_t end)>& fn)>;
void RunSerially(std::int64_t n, std::int64_t grain,
  const std::function<void(std::int64_t, std::int64_t)>& fn);

class RefractedRayTracer
{
public:
  /// `meshes` in view coordinates (as RayIntegrator takes them); value 0 of each point
  /// (or cell) is the excess n - n0, `ambientIndex` = n0 > 0 the index outside the data.
  /// Cells marked in CellSkip are left out; CellDiagonals, when given, choose the
  /// hexahedra's tetrahedra as the straight-ray path does. Point and cell values: the
  /// interpolant is linear on each tetrahedron, or constant on each cell (index jumps at
  /// faces, refracted by Snell's law). `meshes` must outlive the tracer.
  RefractedRayTracer(const std::vector<Mesh>& meshes, double ambientIndex);

  /// The quantum DecomposeCell quantises view coordinates to where a cell has no
  /// CellDiagonals (RayIntegrator: DiagonalQuantumFor(max(image width, height))). Set it
  /// before Build; 0 (the default) takes DiagonalQuantumFor(the width of the smallest
  /// centred image holding the data).
  void SetDiagonalQuantum(double quantum) { this->DiagonalQuantum = quantum; }
  /// 2^(ilogb(size) - 24), RayIntegrator's quantum for an image of that size (0 for a size
  /// that is not positive and finite).
  static double DiagonalQuantumFor(double size);

  /// Decompose, connect and bin the tetrahedra. Returns false (and says why) when the
  /// scene holds no tetrahedron or is too large to index.
  bool Build(const RangeRunner& run, std::string* error);

  /// The planes rays enter and leave by (beyond the data's z range).
  double GetZEntry() const { return this->ZEntry; }
  double GetZExit() const { return this->ZExit; }

  /// Trace the ray entering at (s, t). Thread-safe after Build.
  void Trace(double s, double t, RefractedRay& ray) const;

  std::int64_t GetNumberOfTets() const;
  std::int64_t GetNumberOfBoundaryFaces() const;
  /// Tetrahedron faces whose three vertices more than one other tetrahedron's face also
  /// has: cells that overlap exactly (the same cells twice, e.g. ghost copies not marked as
  /// such). They are left unconnected, as boundary faces, so rays cross them by point
  /// location, slowly, and may end Stuck.
  std::int64_t GetNumberOfCrowdedFaces() const { return this->CrowdedFaces; }
  /// Connected faces flagged as index jumps (each counted once).
  std::int64_t GetNumberOfJumpFaces() const { return this->JumpFaces; }
  /// Cells left out: marked in CellSkip, or of unknown kind or zero volume.
  std::int64_t GetNumberOfSkippedCells() const { return this->SkippedCells; }
  std::int64_t GetNumberOfCollapsedCells() const { return this->CollapsedCells; }
  /// The voxel grid's dimensions and the step limit of a ray (header comment).
  const int* GetVoxelDimensions() const { return this->Dims; }
  std::int64_t GetMaximumSteps() const { return this->MaxSteps; }
  /// Bytes held after Build (tetrahedra, points, values, voxel bins, boundary faces).
  std::size_t GetMemoryBytes() const;

  /// Tetrahedra per voxel the grid aims at (header comment).
  static constexpr double kTetsPerVoxel = 32.0;

private:
  // A tetrahedron: vertex ids into Points (positively oriented), the tetrahedron across
  // each face (face k opposite vertex k; -1: a boundary face), Value (cell data: the
  // cell's index into CellDn; point data: -1, the values are PointDn of the vertices) and
  // Bits: per face k the neighbour's face (bits 2k, 2k+1), an index jump (bit 8 + k), and
  // the permutation putting the face's outward vertex triple in canonical order (bits
  // 12 + 3k .. 14 + 3k).
  struct Tet
  {
    std::int32_t V[4];
    std::int32_t N[4];
    std::int32_t Value;
    std::uint32_t Bits;
  };
  // The gradient of a tetrahedron's linear dn and its norm (zero for cell data and
  // constant values), computed once in Build: it is the costliest part of a tetrahedron's
  // geometry (a determinant, a division, a root) and each is visited by many rays.
  struct Gradient
  {
    double G[3] = { 0, 0, 0 };
    double Norm = 0.0;
  };
  // A boundary face: its tetrahedron and face, and its vertices in canonical order with
  // the sign turning their cross product into the outward normal.
  struct BoundaryFace
  {
    std::int32_t Tet, Face;
    std::int32_t V[3];
    std::int32_t Sign;
  };
  struct Geometry;    // a tetrahedron's planes and gradient, per step of a ray
  struct Hit;         // a boundary face crossed from outside
  struct PathState;   // a ray's position, momentum and sums

  void LoadPlanes(const Tet& tet, Geometry& geo) const;
  void ComputeGradient(const Tet& tet, const Geometry& geo, Gradient& out) const;
  void LoadGeometry(std::int32_t tet, Geometry& geo) const;
  bool NextEntry(const double origin[3], const double dir[3], double lambdaMin, Hit& hit) const;
  std::int32_t Locate(const double r[3], const double p[3], std::int32_t exclude) const;
  void VoxelOf(const double x[3], int idx[3]) const;
  bool StepThrough(const Geometry& geo, int entry, bool slide, int edge, PathState& ray,
    int& exitFace, bool& microBounce) const;

  const std::vector<Mesh>& Meshes;
  double AmbientIndex = 1.0;
  double ZEntry = 0.0, ZExit = 0.0;
  double DiagonalQuantum = 0.0;

  std::vector<double> Points;  // 3 per point: every mesh's points, then the centroids
  std::vector<double> PointDn; // dn per point (point data; 0 elsewhere)
  std::vector<double> CellDn;  // dn per global cell (cell data; 0 elsewhere)
  std::vector<Tet> Tets;
  std::vector<Gradient> Gradients; // per tetrahedron
  std::vector<BoundaryFace> Boundary;
  std::int64_t CrowdedFaces = 0;
  std::int64_t JumpFaces = 0, SkippedCells = 0, CollapsedCells = 0;

  // The voxel grid: origin, dimensions, voxel size and its inverse; per voxel the range
  // of its tetrahedra in TetBins and of its boundary faces (indices into Boundary) in
  // FaceBins.
  double Lo[3] = { 0, 0, 0 }, Hi[3] = { 0, 0, 0 };
  int Dims[3] = { 0, 0, 0 };
  double VoxelSize[3] = { 0, 0, 0 }, InvVoxel[3] = { 0, 0, 0 };
  std::vector<std::int64_t> TetStart, FaceStart;
  std::vector<std::int32_t> TetBins, FaceBins;
  double Diagonal = 0.0;       // of the bounding box
  double ReentryDistance = 0.0; // boundary faces nearer than this are not re-entered
  std::int64_t MaxSteps = 0;
};

} // namespace flowimaging
#endif
