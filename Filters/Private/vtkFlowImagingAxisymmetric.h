/**
 * @brief   the Axisymmetric scene model of vtkFlowImagingFilter: the meridian plane of a
 *          2-D input checked over all ranks, and its cells turned into the core's revolved
 *          triangles (Core/RevolvedChords.h).
 *
 * VTK-side helper of vtkFlowImagingFilter; not wrapped, not part of the public API.
 *
 * An axisymmetric CFD solution is a 2-D mesh of the meridian half-plane: the plane holding
 * the axis (through AxisOrigin along AxisDirection a), the data on one side of the axis
 * (SU2 and Fluent write z = 0 with r = y >= 0). A point p has x = (p - o) . a along the
 * axis and r = (p - o) . e, e the unit vector of the plane across the axis towards the data
 * (Documentation/physics.md section 11). Every 2-D cell becomes triangles of (x, r) with
 * the linear interpolant of its point values (cell data: its constant): triangles as they
 * are, quads and pixels split along the diagonal through their lexicographically smallest
 * (x, r) vertex (from the data alone; in 2-D neighbours share edges only, so any per-cell
 * rule is conforming), other 2-D cells (polygons, strips, higher-order cells) through
 * their VTK triangulation. Cells marked DUPLICATECELL, HIDDENCELL or REFINEDCELL are
 * skipped; points and lines are counted and ignored.
 *
 * Field Space (MeridianGradients): point gradients of dn on the 2-D mesh, and for the
 * Laplacian their gradients, interpolated on the triangles with f (RevolvedGradient).
 *
 * Parallel: FitMeridian is a collective and returns the same frame on every rank;
 * MeridianGradients is a collective (block-boundary neighbours exchanged); RevolveLeaves
 * works on this rank's leaves alone (the caller agrees on its verdict);
 * ResolveMeridianBlocks is a collective (overlap candidates sent to every rank).
 */
#ifndef vtkFlowImagingAxisymmetric_h
#define vtkFlowImagingAxisymmetric_h

#include "MeridianOverlaps.h"
#include "RevolvedChords.h"
#include "vtkFlowImagingExtract.h" // for Leaf, ExtractSettings

#include <cstdint>
#include <string>
#include <vector>

namespace flowimaging_vtk
{
class Parallel;

/// The meridian plane of an axisymmetric input, over all ranks.
struct MeridianFrame
{
  double AxisOrigin[3] = { 0.0, 0.0, 0.0 };
  double Axis[3] = { 1.0, 0.0, 0.0 };   // unit
  double Radial[3] = { 0.0, 1.0, 0.0 }; // unit, in the plane, across the axis, to the data
  double Normal[3] = { 0.0, 0.0, 1.0 }; // of the fitted plane
  double Size = 0.0;            // the diagonal of the input's bounds
  double MaxDistance = 0.0;     // of a point from the fitted plane
  double AxisTilt = 0.0;        // |a . m|: the axis' angle out of the plane (rad, small)
  double AxisOffset = 0.0;      // the axis' distance from the plane (at AxisOrigin)
  double Cells2D = 0.0, Cells3D = 0.0;
  double RMin = 0.0;            // the smallest signed r of a point (< 0: across the axis)
  double XMin = 0.0, XMax = 0.0, RMax = 0.0; // the meridian box of the points
};

/// The least-squares plane of every rank's points (vtkFlowImagingScene's FitPlane), the
/// axis (unit `axisDirection` through `axisOrigin`) measured against it, the side of the
/// axis the data lie on and their meridian box (collective).
MeridianFrame FitMeridian(const Parallel& par, const std::vector<Leaf>& leaves,
  const double bounds[6], const double axisOrigin[3], const double axisDirection[3]);

/// Counts of RevolveLeaves on this rank.
struct RevolvedCounts
{
  std::int64_t Cells2D = 0;       // 2-D cells turned into triangles
  std::int64_t Triangles = 0;     // triangles made (degenerate ones not included)
  std::int64_t Degenerate = 0;    // triangles of zero area, which add nothing
  std::int64_t Skipped = 0;       // cells of kSkippedCells (vtkFlowImagingGhosts.h)
  std::int64_t LowerDimension = 0; // points and lines
  std::int64_t Generic = 0;       // 2-D cells through their VTK triangulation
};

/// Appends the triangles of every leaf's 2-D cells, in (x, r) of `frame`, with dn of
/// `settings` (density, species, point or cell data; RefractiveExcess) to `triangles`.
/// With `pointGradients` (MeridianGradients' result, 2 or 5 values per point), also every
/// triangle's interpolated derivatives to `gradients`, one per triangle. With `owners`,
/// every triangle's block (Leaf::Order) and its cell's integral of r dA. False, with a
/// message naming the block, on bad data.
bool RevolveLeaves(const std::vector<Leaf>& leaves, const ExtractSettings& settings,
  const MeridianFrame& frame, std::vector<flowimaging::RevolvedTriangle>& triangles,
  RevolvedCounts& counts, std::string& error,
  const std::vector<std::vector<double>>* pointGradients = nullptr,
  std::vector<flowimaging::RevolvedGradient>* gradients = nullptr,
  std::vector<flowimaging::MeridianOwner>* owners = nullptr);

/// What ResolveMeridianBlocks did, over all ranks.
struct MeridianResolution
{
  double Candidates = 0.0; // triangles near another block's box, compared
  double Clipped = 0.0;    // triangles that lost part or all of themselves to other blocks
  double Pieces = 0.0;     // triangles that replace them
};

/// OverlapRule between the blocks of the meridian plane (collective; Core/MeridianOverlaps.h):
/// the blocks' boxes and then the triangles near other blocks' boxes are sent to every
/// rank, and every rank clips its own triangles where winners of any rank cover them.
/// `triangles`, `owners` and (optional) `gradients` are rebuilt; *bytesSent gets the bytes
/// this rank sent.
MeridianResolution ResolveMeridianBlocks(const Parallel& par, flowimaging::MeridianRule rule,
  std::vector<flowimaging::RevolvedTriangle>& triangles,
  std::vector<flowimaging::MeridianOwner>& owners,
  std::vector<flowimaging::RevolvedGradient>* gradients, double* bytesSent);

/// Field-space derivatives (collective; point data; physics.md section 11): per leaf and
/// point (gradients[leaf]; empty for leaves without cells) the gradient (g_x, g_r) of dn and,
/// with `secondDerivatives`, the gradients' symmetrised gradient (h_xx, h_xr, h_rr): 2 or 5
/// values per point. Each by flowimaging::MeridianGradient over the point's neighbours, the
/// points sharing a 2-D cell with it (cells of kBlankedCells, which hold no data, left out;
/// ghost copies of other pieces' cells included); g_r is 0 on the axis, g_r is odd in r and
/// the others even. The 2-D mesh is one mesh across blocks and ranks: points on the
/// boundary of their block (on an edge of one cell only) take the neighbours of every point
/// at the same (x, r) in any block of any rank (exchanged between ranks), and every point's
/// neighbours are taken in the order of their (x, r, values), so a point's derivatives do
/// not depend on how the mesh is cut into blocks or ranks, bit for bit. `singular` gets
/// this rank's points (of cells) whose neighbourhood was degenerate (zero gradient),
/// *bytesSent the bytes sent. False, with a message, on bad data (this rank still takes
/// part in the exchanges).
bool MeridianGradients(const Parallel& par, const std::vector<Leaf>& leaves,
  const ExtractSettings& settings, const MeridianFrame& frame, bool secondDerivatives,
  std::vector<std::vector<double>>& gradients, std::int64_t& singular, double* bytesSent,
  std::string& error);

/// The share of the meridian plane covered more than once by the triangles of all ranks
/// (collective): the samples of a lattice of kOverlapSamples^2 points over the meridian
/// box (offset by the golden section of a spacing, so that lattice data do not put samples
/// on their edges) counted in every triangle that holds them (InsideTriangle's tie rule: a
/// sample on an edge shared by a conforming mesh counts once), over the samples covered
/// at all. 0 for meshes that tile the plane and for blocks resolved by
/// ResolveMeridianBlocks; under OverlapRule COUNT_ALL overlapping blocks (the same region
/// given twice) are counted twice by the integration, and the filter warns.
constexpr int kOverlapSamples = 256;
double MeridianOverlapFraction(const Parallel& par,
  const std::vector<flowimaging::RevolvedTriangle>& triangles, const MeridianFrame& frame);

} // namespace flowimaging_vtk
#endif
