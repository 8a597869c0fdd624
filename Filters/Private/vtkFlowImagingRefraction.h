// vtkFlowImagingRefraction: RayModel 'Refracted' on the VTK side (Documentation/physics.md
// section 12). VTK-side helper of vtkFlowImagingFilter, not wrapped.
//
// Phases:
//   1. GatherCellsOnRoot: every rank's cells that are not skipped travel to rank 0 as
//      cell records (a bent ray may cross any rank's cells; rank 0 holds them all).
//   2. RefractedLattice::TraceRows: rank 0 traces the lattice of rays through
//      Core/RefractedRays on the filter's threads, row by row; per node it keeps where the
//      ray lands on the plane of the image to be formed, its exit slopes and its optical
//      path difference referred to the image plane.
//   3. RefractedLattice::FormImages: the arrays of the ray grid (the plane's rays: cells
//      of the lattice) from the nodes, and the physical images by Core/RayMapping's
//      exact splat of the lattice triangles.
#ifndef vtkFlowImagingRefraction_h
#define vtkFlowImagingRefraction_h

#include "CellRecords.h"
#include "vtkFlowImagingExtract.h"
#include "HugePages.h"
#include "ImagePlane.h"
#include "Optics.h"
#include "RayIntegration.h"
#include "RayMapping.h"

#include <cstdint>
#include <vector>

namespace flowimaging
{
class RefractedRayTracer;
}

namespace flowimaging_vtk
{
class Parallel;

/// A collective: this rank's cells that are not skipped (one value, n - n0, per point or
/// per cell) sent to rank 0 as cell records; on rank 0 `remote` receives the other ranks'
/// cells as one block (RecordsToBlock; no cells elsewhere, and on one rank). Adds the
/// bytes this rank sent to *bytesSent.
void GatherCellsOnRoot(const Parallel& par, const flowimaging::ImagePlane& plane,
  const std::vector<flowimaging::Mesh>& meshes, bool onPoints, BlockRecords& remote,
  double* bytesSent);

/// What the images of refracted rays need beyond the tracer.
struct RefractionSettings
{
  flowimaging::OpticsSettings Optics; // mode, scale and the instruments' constants
  double AmbientIndex = 1.0;          // n0
};

/// The arrays of the ray grid (ImagePlane's Nx x Ny rays, row-major) and the measures.
struct RefractedImages
{
  flowimaging::HugeVector<double> Opd, EpsS, EpsT, Laplacian, Fringe, Intensity;
  flowimaging::HugeVector<double> Red, Green, Blue; // the colour filter's
  double MaxDrift = 0.0;     // largest distance of a ray from its straight line (length)
  double MaxExitAngle = 0.0; // rad, over the rays that went on
  double MaxSlope = 0.0;     // the largest |exit slope| (tan of the angle)
  double Reflected = 0.0, Stuck = 0.0; // rays (RayStatus Reflected, Stuck)
  double Crossings = 0.0;    // tetrahedra crossed, summed over the rays
  double Rays = 0.0;         // the lattice's rays
  double LightSource = 0.0, LightOutside = 0.0; // splat totals (0 without a splat)
};

/// The lattice of (Nx + 1) x (Ny + 1) rays at the corners of the plane's ray cells.
class RefractedLattice
{
public:
  RefractedLattice(const flowimaging::ImagePlane& plane, const flowimaging::RefractedRayTracer& tracer,
    const RefractionSettings& settings);

  int GetNumberOfRows() const { return this->Nb; }
  /// Trace the lattice rows [begin, end) (thread-safe for disjoint rows).
  void TraceRows(int begin, int end);
  /// After every row: the arrays and measures (on the filter's threads).
  void FormImages(RefractedImages& out) const;

  /// The plane the image of the mode is formed on, as a depth z along the view: the
  /// shadowgraph's screen at -ScreenDistance (towards the camera), else the image plane.
  double TargetDepth() const;

private:
  // The lattice's landing points on the target plane, with per-node weights (or null).
  flowimaging::RayLattice Landing(const double* weight) const;

  const flowimaging::ImagePlane& Plane;
  const flowimaging::RefractedRayTracer& Tracer;
  RefractionSettings Settings;
  int Na = 0, Nb = 0;
  double DS = 0.0, DT = 0.0;
  // Per node (b * Na + a): landing point on the target plane, OPD referred to the image
  // plane, exit slopes (ds/dz, dt/dz along the light), and whether it went on.
  flowimaging::HugeVector<double> X, Y, Opd, SlopeS, SlopeT;
  std::vector<std::uint8_t> Passed;
  // Per row: the largest drift and exit slope, tetrahedra crossed, rays reflected/stuck.
  std::vector<double> RowDrift, RowSlope, RowCrossings, RowReflected, RowStuck;
};

} // namespace flowimaging_vtk
#endif
