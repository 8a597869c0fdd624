/**
 * @brief   the scene-model phase of vtkFlowImagingFilter: a planar 2-D solution turned
 *          into the one-layer 3-D mesh of its span that the imaging phases integrate, and
 *          the instances of a volume scene (symmetry planes, periodic copies).
 *
 * VTK-side helper of vtkFlowImagingFilter; not wrapped, not part of the public API.
 *
 * Instances (Documentation/physics.md section 10). A half, quarter or sector model stands
 * for the whole object: the data together with its mirror images across up to three
 * symmetry planes (all 2^k combinations) and its rotated copies about an axis. Nothing is
 * copied: a SceneInstance is an affine map x' = A x + b of world coordinates (A
 * orthogonal) through which Extract sees the same leaf once more. A mirror across the
 * plane (o, n) maps p to p - 2 ((p - o) . n) n, and a point within the plane's tolerance
 * (rounding of the data's size) to itself, bit for bit, so that the original and its
 * mirror share the plane's faces exactly (a ray through the plane, or in it, is counted
 * once). An instance applies its mirrors in order, then its rotation. Rotated copies
 * cannot map a sector's side face onto its neighbour's exactly (cos and sin round), so
 * with periodic copies every instance, the data's own included, rounds its points to a
 * lattice far coarser than that rounding (2^-30 of the input's size) and far finer than
 * the cells: the faces the copies share become the same points, bit for bit.
 *
 * A planar 2-D CFD solution stands for a flow that does not vary along the normal of its
 * plane over a span L. Its image along the normal is that of the one-layer mesh made by
 * moving every 2-D cell through L along the rays (Documentation/physics.md section 9):
 * triangles become wedges, quads and pixels hexahedra, other 2-D cells (polygons, strips,
 * higher-order cells) their VTK triangulation's triangles, then wedges; a structured
 * 2-D grid (one point along an axis) becomes a structured grid of two point layers, so
 * that the structured ghost layers and derivatives of the volume scene apply unchanged.
 * Point arrays are copied to both layers, cell arrays (vtkGhostType included) to every
 * cell made from a 2-D cell, so blanking, ghost copies and species come along. Along the
 * span the two layers carry equal values: point gradients have no component along it.
 * Points and lines are kept as they are (the extraction counts and ignores them).
 *
 * Parallel: FitPlane is a collective (every rank calls it, with or without data) and
 * returns the same fit on every rank; ExtrudeLeaves works on this rank's leaves alone,
 * moving every point by the same span vector on every rank, so points shared by pieces
 * of different ranks stay bitwise equal.
 */
#ifndef vtkFlowImagingScene_h
#define vtkFlowImagingScene_h

#include "vtkFlowImagingExtract.h" // for Leaf

#include <vtkSmartPointer.h>

#include <cstdint>
#include <vector>

class vtkDataSet;

namespace flowimaging_vtk
{
class Parallel;

/// One instance of a volume scene: the data seen through mirrors, then a rotation.
class SceneInstance
{
public:
  /// Appends a mirror across the plane through `origin` with unit `normal`; points within
  /// `tolerance` (length) of the plane stay where they are, exactly.
  void AddMirror(const double origin[3], const double normal[3], double tolerance);
  /// Sets the rotation by `angle` (rad) about the axis through `origin` along the unit
  /// `axis` (right-handed), applied after the mirrors.
  void SetRotation(const double origin[3], const double axis[3], double angle);
  /// Rounds the images of points to multiples of `quantum` (a power of two; 0: off), so
  /// that points two instances map to the same place up to rounding (a periodic copy's
  /// side face and its neighbour's) become the same point, bit for bit.
  void SetLattice(double quantum) { this->Lattice = quantum; }
  /// The image x' of the world point x.
  void Map(const double x[3], double y[3]) const;
  /// The image of a vector (a gradient): A v.
  void MapVector(const double v[3], double y[3]) const;
  /// A^T v: the axis whose projection of a world gradient g equals that of A g on v.
  void UnmapVector(const double v[3], double y[3]) const;
  bool IsIdentity() const { return this->Mirrors.empty() && !this->Rotated && this->Lattice == 0; }
  bool HasRotation() const { return this->Rotated; }
  int NumberOfMirrors() const { return int(this->Mirrors.size()); }
  /// The inverse of a rotation without mirrors or lattice (the turn back).
  SceneInstance Inverse() const;
  /// The affine map as 12 numbers: A by rows, then b.
  void Matrix(double m[12]) const;
  /// The map's numbers (mirrors, tolerances, rotation), appended to a cache key.
  void AppendKey(std::vector<std::uint64_t>& key) const;

private:
  struct Mirror
  {
    double Origin[3];
    double Normal[3];
    double Tolerance;
  };
  std::vector<Mirror> Mirrors;
  bool Rotated = false;
  double Lattice = 0.0;
  double AxisOrigin[3] = { 0.0, 0.0, 0.0 };
  double Rotation[3][3] = { { 1.0, 0.0, 0.0 }, { 0.0, 1.0, 0.0 }, { 0.0, 0.0, 1.0 } };
};

/// The instances of a volume scene: for every subset of the `planes` (origin and unit
/// normal, 6 numbers each; subsets in binary order, the empty one first: the data
/// itself) and every k in [0, copies), the data mirrored across the subset's planes, then
/// turned by 2 pi k / copies about the axis through `axisOrigin` along the unit
/// `axisDirection`. Points within `tolerance` of a plane stay on it exactly. With copies,
/// every instance (the data's own too) rounds its points to multiples of `lattice`.
std::vector<SceneInstance> MakeSceneInstances(const std::vector<double>& planes, int copies,
  const double axisOrigin[3], const double axisDirection[3], double tolerance, double lattice);

/// The plane of a planar input, fitted to the points of every rank.
struct PlaneFit
{
  double Normal[3] = { 0.0, 0.0, 1.0 }; // unit; its component of largest magnitude > 0
  double Origin[3] = { 0.0, 0.0, 0.0 }; // the points' mean
  double MaxDistance = 0.0; // of any point from the plane
  double Cells2D = 0.0;     // 2-D cells (polygons, quads, ...; structured 2-D grids)
  double Cells3D = 0.0;     // 3-D cells
  double ShadowArea = 0.0;  // area of the bounding box's shadow on the plane
};

/// The least-squares plane of every rank's points (the normal is the eigenvector of the
/// smallest eigenvalue of their covariance, taken about the centre of the global
/// `bounds`), the largest distance of a point from it and the cells by dimension, over
/// all ranks (collective).
PlaneFit FitPlane(const Parallel& par, const std::vector<Leaf>& leaves, const double bounds[6]);

/// Replaces every leaf by its one-layer extrusion through `span` (> 0) along the unit
/// vector `direction` (see the description above), keeping its name and order; the
/// returned data sets are the new leaves' storage.
std::vector<vtkSmartPointer<vtkDataSet>> ExtrudeLeaves(
  std::vector<Leaf>& leaves, const double direction[3], double span);

/// The extruded leaves of an update, which the filter keeps for the next one: a new view
/// along the same span of the same data (another resolution or optical setting) reuses
/// them, and with them the ghost layers and quad diagonals kept for them. The key is the
/// input leaves (LeavesKey), the direction and the span.
class ExtrusionCache
{
public:
  /// ExtrudeLeaves, or the leaves and storage of the last call when its key is this one's.
  std::vector<vtkSmartPointer<vtkDataSet>> Extrude(
    std::vector<Leaf>& leaves, const double direction[3], double span);
  /// Forget the extruded leaves and release their data.
  void Clear();
  /// Whether the last Extrude took the kept leaves.
  bool Reused() const { return this->ReusedLeaves; }

private:
  std::vector<std::uint64_t> Input;
  std::vector<Leaf> Leaves;
  std::vector<vtkSmartPointer<vtkDataSet>> Storage;
  bool ReusedLeaves = false;
};

} // namespace flowimaging_vtk
#endif
