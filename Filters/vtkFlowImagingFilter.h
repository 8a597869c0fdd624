/**
 * @class   vtkFlowImagingFilter
 * @brief   Computational flow imaging: synthetic shadowgraph, schlieren, interferogram
 *          and optical-path-difference images of a 3-D density field.
 *
 * vtkFlowImagingFilter is a filter that renders the image a wind tunnel's or ballistic
 * range's optical system would photograph through a CFD solution. It casts one straight
 * ray per pixel (or k x k with Supersampling) through the input along the view direction
 * d and integrates the refractive-index excess n - n0 = K rho - K0 rho0 (Gladstone-Dale,
 * optionally K = sum_i K_i a_i over species) exactly, cell by cell: every cell is split
 * into tetrahedra on which the interpolant of point data is linear (cell data: constant),
 * and the chord integral is evaluated in closed form. Shared faces, edges and vertices are
 * counted once (see CellChords.h). Following Wu, Le & He (2002), cells are binned by their
 * footprint on the image plane into regular regions of about equal work; the regions are
 * integrated in parallel threads (vtkSMPTools).
 *
 * @section FlowImagingInput Input
 *
 * Any vtkDataSet or vtkCompositeDataSet (multiblock, partitioned, AMR) with 3-D cells:
 * image data, rectilinear and curvilinear (structured) grids, unstructured grids of
 * tetrahedra, hexahedra, voxels, wedges and pyramids; other 3-D cells (polyhedra,
 * higher-order cells, ...) through their VTK triangulation. Density as point or cell data
 * (input array 0, see SetInputArrayToProcess; when none is set, the first array named
 * Density, density, rho or RHO, else the active scalars, else the first one-component
 * numeric array). Cells marked in vtkGhostType as DUPLICATECELL (copies of other pieces),
 * HIDDENCELL (blanked, e.g. PLOT3D IBLANK holes) or REFINEDCELL (AMR cells covered by finer
 * levels) are skipped; field-space gradients use no data of blanked cells (one-sided
 * stencils next to a hole). Bad input (no density, non-finite values, no 3-D cells, ...)
 * is refused with an error naming the problem and an empty output. Planar 2-D solutions
 * are imaged with SceneModel PLANAR, axisymmetric ones with AXISYMMETRIC (below).
 *
 * @section FlowImagingPlanar Planar 2-D solutions
 *
 * (Documentation/physics.md section 9.) With SceneModel PLANAR the input is a planar 2-D
 * solution: any 2-D data set or composite of them (triangles, quads, pixels, polygons and
 * other 2-D cells; structured 2-D grids with one point along an axis: image data,
 * rectilinear and curvilinear grids), density as point or cell data, every point within
 * 1e-6 of the input's size of one plane (fitted by least squares over all ranks). It
 * stands for a flow uniform over the span L = SpanLength along the plane's normal m,
 * imaged along m: ViewDirection must be parallel to m (either sign; the error message
 * gives m otherwise). Each ray sees OPD = L (n - n0) at its point of the plane, deflections
 * L grad(n) (the components along the image axes s, t) and the Laplacian L lap(n) (the
 * plane's 2-D Laplacian). Before the ghost layers, the filter moves every 2-D cell
 * through L along the view direction into a one-layer 3-D mesh (triangles -> wedges,
 * quads and pixels -> hexahedra, other 2-D cells -> their triangulation's wedges;
 * structured 2-D grids -> structured grids of two point layers), point and cell arrays
 * (species and vtkGhostType included) copied to both layers, and images that mesh as in
 * VOLUME: every optical mode and setting, both derivative methods (field space: point
 * gradients of the 2-D field, with no component along m; image space: differences of the
 * OPD image), blanking, ghost copies, OverlapRule between overlapping pieces, and the
 * same image on any number of ranks. The imaged interpolant is that of the 3-D cells:
 * on a triangle L times its linear interpolant. On a quad, L times the mean along the
 * span of the hexahedron's 12 tetrahedra coned from its centroid (value: the mean of the
 * 4 corners): with q the ray's offset from the centroid c, rho(q) the quad's gauge about
 * c (1 on its edges), F4 the interpolant of the 4 triangles about c and f_d that of the
 * face split along its diagonal (chosen from world coordinates, see physics.md section
 * 5), OPD / L = rho F4(q) + int_rho^1 [(1 - lam) n_c + lam f_d(c + q / lam)] dlam, a
 * continuous interpolant equal to the edges' linear one on every edge (conforming
 * between neighbouring quads), not piecewise linear inside. Cell data is constant per
 * cell. The mean cell edge of the automatic StepSize and ImageDerivativeScale is
 * (A / N)^(1/2), A the area of the input's bounding box seen along m. The field data
 * records "SceneModel" and "SpanLength".
 *
 * @section FlowImagingAxisymmetric Axisymmetric 2-D solutions
 *
 * (Documentation/physics.md section 11.) With SceneModel AXISYMMETRIC the input is a 2-D
 * solution of the meridian plane: any 2-D data set or composite of them (triangles, quads,
 * pixels, polygons and other 2-D cells; structured 2-D grids; a multiblock of them),
 * density as point or cell data, every point within 1e-6 of the input's size of one plane
 * (fitted over all ranks) that holds the axis through AxisOrigin along AxisDirection a
 * (within 1e-5 rad and 1e-6 of the size), the data on one side of it: x = (p - o) . a
 * along the axis, r >= 0 the distance from it (SU2 and Fluent write z = 0 with r = y >= 0;
 * with the defaults the axis is the x axis). The scene is the solid of revolution of the
 * 2-D field: the field is linear in (x, r) on triangles (quads and pixels split along the
 * diagonal through their lexicographically smallest (x, r) vertex, other 2-D cells
 * through their VTK triangulation; cell data constant per cell), and every ray is
 * integrated exactly through every revolved triangle without a 3-D mesh: its trace in
 * the meridian half-plane, x linear and r^2 quadratic along the ray, crosses each edge
 * (revolved: a cone, cylinder or disc) where a quadratic vanishes, computed from the edge
 * alone so that chords of neighbouring triangles telescope, and the integral of
 * a + b x + c r over each piece has a closed form (asinh). Any ViewDirection not within
 * 1e-6 rad of the axis: side views (across the axis) and oblique ones. OPD and
 * interferograms come from the integral of n - n0; schlieren and shadowgraphs from
 * differences of the OPD image (DerivativeMethod IMAGE_SPACE) or, with FIELD_SPACE (the
 * default), from the point derivatives of the 2-D mesh, revolved and integrated along
 * the rays over the same pieces (physics.md section 11; cell data: image space, as for
 * volumes). Both intensity scales and species apply. Refused with an error
 * and an empty output (every rank alike; the next update works again): 3-D cells, points
 * off the plane, points across the axis beyond 1e-6 of the size (cells straddling it),
 * an axis not in the data's plane, a view along the axis, and the settings it does not
 * support (SymmetryPlanes, PeriodicCopies > 1, IntegrationMethod FIXED_STEP,
 * Interpolation QUADRATIC, ComputeOverlapLength). Cells marked DUPLICATECELL, HIDDENCELL
 * or REFINEDCELL are skipped. Overlapping 2-D pieces (blocks that share layers of cells,
 * overset patches) are counted once: OverlapRule decides per point of the meridian plane,
 * FINEST_CELL for the cell of smaller revolved volume (its integral of r dA; ties to the
 * earlier block), BLOCK_ORDER for the earlier block, and the losing triangles are clipped
 * exactly to what the winners leave (convex pieces, carrying their own linear field and
 * derivatives; slivers below 2^-40 of a triangle's area dropped), before any ray
 * (Core/MeridianOverlaps.h). Only triangles whose boxes overlap another block's box are
 * compared, with the winners of every rank (sent to all). COUNT_ALL counts every block.
 * The filter then measures the share of the covered plane still covered more than once
 * (on a lattice of 256^2 samples, over all ranks), records it as
 * "MeridianOverlapFraction" and warns above 1e-3 (COUNT_ALL with overlapping blocks).
 * Parallel: each rank images its own cells and the partial images are summed on rank 0
 * (ParallelStrategy is always SUM_COMPOSITE; the field data say so); the image is the
 * same on any number of ranks to rounding. The image is fitted to the box of the
 * solid of revolution; the mean cell edge of the automatic ImageDerivativeScale is
 * (A / N)^(1/2), A the area of the meridian box of the data, N the 2-D cells. The field
 * data record "SceneModel" ("Axisymmetric"), "AxisOrigin", "AxisDirection" (unit),
 * "NumberOfRevolvedTriangles" (the triangles integrated, clipped ones' pieces included),
 * "MeridianOverlapFraction", "NumberOfClippedTriangles" and, as for volumes,
 * "OverlapRule" and "NumberOfOverlapCandidateCells" (the triangles compared).
 *
 * @section FlowImagingSymmetry Symmetry planes and periodic sectors
 *
 * (Documentation/physics.md section 10.) A half or quarter model cut at symmetry planes,
 * or one periodic sector of an annulus, is imaged as the whole object it stands for:
 * with SymmetryPlanes (up to 3, all 2^k combinations of mirror images) and
 * PeriodicCopies N (the data turned by 2 pi k / N about the axis AxisOrigin,
 * AxisDirection), the scene is the data together with those instances. The data are not
 * copied: every cell is integrated once per instance in the same pass, the instances
 * sharing its connectivity and values; what is per view anyway (points in view
 * coordinates, derivatives along the image axes) and the quad diagonals (chosen from the
 * instance's world coordinates, so that every instance splits its cells as a grid of the
 * whole object would) exist per instance. Points within 1e-7 of the input's size of a
 * symmetry plane map to themselves exactly, so the original and its mirror share the
 * plane's faces bit for bit: a ray through the plane, or lying in it, is counted once.
 * With PeriodicCopies every instance (the data's own too) rounds its points to
 * multiples of 2^-30 of the input's size (moving them by at most 2^-31 of it; float32
 * coordinates above 1/128 of the size lie on that lattice already), so that the copies'
 * shared side faces, which turns by cos and sin cannot map exactly, are the same points
 * too.
 * An instance that overlaps the data (a plane inside the data, a sector wider than 1/N)
 * is another block for OverlapRule (instance j of a leaf of flat index i has the order
 * key i * instances + j: the data come first), so cells straddling a plane are not
 * counted twice; instances that only touch cost nothing. Field-space derivatives see
 * across a symmetry plane: a structured block with a face on a plane gets the mirror
 * images of its two cell layers next to it as ghost layers, a structured sector whose
 * side faces one turn maps onto each other the cells next to the other side turned onto
 * it, and unstructured blocks take every instance's boundary cells as neighbours
 * (merged by exact coordinates), so a half model gives the full model's image to
 * rounding; each instance integrates the mapped gradient A grad(n) along the image axes.
 * (A structured sector gets its seam layers where one piece holds both side faces, as
 * readers' pieces cut across the other axes do; pieces cut along the periodic direction,
 * and side faces in different blocks, keep one-sided differences at the seams.)
 * These layers depend on the data and the planes alone and are kept between updates
 * like the other ghost layers (CacheBetweenUpdates); quad diagonals are kept per
 * instance, keyed by its map. The image
 * size, centre, mean cell edge and depth are those of the whole scene; every optical
 * mode and setting, blanking, Fixed Step and MPI apply unchanged (the same image on any
 * number of ranks; AUTO picks REGION_PARTITION when instances of blocks on different
 * ranks may overlap). The field data record "SceneInstances" (their number) and
 * "SceneInstanceTransforms" (12 numbers each: A by rows, then b).
 *
 * @section FlowImagingOutput Output
 *
 * vtkImageData of Resolution[0] x Resolution[1] x 1 points in image-plane coordinates:
 * origin (-W/2 + W/(2 nx), -H/2 + H/(2 ny), 0), spacing (W/nx, H/ny, 1); point (i, j) is
 * the ray of pixel (i, j). Point arrays: "Intensity" (the chosen mode),
 * "OpticalPathDifference" (m); "Deflection" (eps_s, eps_t in rad) for schlieren,
 * "FringeNumber" for interferograms, "LaplacianOPD" (1/m) for shadowgraphs. Field data
 * records the mode, view, optical constants, method settings and counts, the validity of
 * the straight-ray model, and "DisplayRange", the colour range the image is shown with.
 *
 * Units: lengths in the data's unit, taken as metres; K in m^3/kg with density in kg/m^3
 * (any consistent pair works: only K rho matters).
 *
 * @section FlowImagingParallel Parallel execution
 *
 * Under MPI (pvbatch or pvserver with several ranks) the data arrive spread over the
 * ranks; the image does not depend on their number. Rank 0 holds the whole image, the
 * other ranks an empty image with the same arrays and field data. Two strategies
 * (ParallelStrategy): REGION_PARTITION, the paper's method (the image plane is cut into
 * one region of equal global work per rank, cells travel as compact view-frame records to
 * the owners of the regions their footprint overlaps, each rank integrates its region,
 * rank 0 gathers the tiles), and SUM_COMPOSITE (each rank integrates its own cells into a
 * partial image; the partial images are summed on rank 0). Within a rank, threads
 * (vtkSMPTools) integrate sub-regions. Ranks agree on every failure before going on, so
 * bad data on one rank stops all of them with a message, never a hang. Cells marked
 * DUPLICATECELL (ghost layers of parallel readers, D3, RedistributeDataSet) are skipped,
 * so ghost layers never change the image.
 *
 * @section FlowImagingGhosts Ghost layers for field-space derivatives
 *
 * Field-space derivatives see across rank boundaries and block interfaces through ghost
 * layers the filter builds itself: structured pieces lose the ghost cells they came with
 * (a reader's lie only inside each block) and get two layers from vtkGhostCellsGenerator,
 * keeping their blanking; unstructured pieces exchange two layers of boundary cells. With
 * Interpolation QUADRATIC the fourth-order derivatives take 2 (OPD), 4 (schlieren) or 6
 * (shadowgraph) layers; where a structured piece is thinner than twice that, two, with a
 * warning that the image may then depend on how the data are split. It
 * asks the input for no ghost levels. The structured layers depend on the input alone, so
 * the filter keeps them between updates (about the size of the structured input) and
 * reuses them while the input's points and arrays are unchanged: a new view, resolution
 * or optical setting of the same data does not build them again. An update that needs no
 * derivatives releases them. The quad diagonals of every block's cells (chosen from world
 * coordinates, so that the imaged field is the same for every view) are kept the same
 * way, one byte per cell, and so are a structured block's derivatives of n in world
 * coordinates (the gradient, 3 values per point, or for the shadowgraph the symmetric part
 * of its derivatives, 6), which each update takes along its image axes. The overlap
 * candidate search (which cells of different blocks may overlap: separation proofs of the
 * cells' geometry, one byte per cell) is kept too and serves a new view whose image size
 * lies under the same power of two. An axisymmetric scene's revolved triangles (with their
 * interpolated derivatives and the overlaps between its blocks resolved: 136 bytes per
 * triangle, 288 with field-space derivatives) are kept too and serve any view,
 * resolution and optical mode that takes the same kind of derivatives (none, first or
 * second), when every rank has them. The field data say what an update took from the one
 * before ("ReusedGhostLayers", "ReusedExtrusion", "ReusedOverlapSearch",
 * "ReusedRevolvedTriangles": ranks; "ReusedQuadDiagonals", "ReusedWorldDerivatives":
 * blocks). The arrays an update fills
 * afresh (the blocks' point values, the ray sums and images) are kept too, for the next
 * update to write into (about the size of the point values and of the images).
 * CacheBetweenUpdates off keeps nothing.
 *
 * @section FlowImagingOverlaps Overlapping blocks
 *
 * (Documentation/physics.md section 6.) Cells marked HIDDENCELL (PLOT3D IBLANK = 0 holes,
 * which VTK's PLOT3D reader hides together with every cell touching them) or REFINEDCELL
 * (AMR cells covered by a finer level) are never integrated, like DUPLICATECELL; negative
 * IBLANK (fringe and orphan points of overset grids) and IBLANK > 1 mark valid data, which
 * the reader does not hide. Where valid cells of different blocks (leaves of the
 * composite input, identified and ordered by their flat index) still cover the same
 * stretch of a ray, OverlapRule decides which one contributes, per stretch, with partly
 * covered chords clipped exactly: FINEST_CELL (the smaller cell, the overset convention),
 * BLOCK_ORDER (the earlier block) or COUNT_ALL (no resolution). Cells are compared only
 * where blocks' bounding boxes overlap in volume, and only those not proven apart from
 * every nearby cell of another block (a separating-axis test on their tetrahedra): blocks
 * that share faces (conforming interfaces) and separate blocks cost nothing. Field data:
 * "OverlapRule", "NumberOfOverlapStretches" (stretches of rays covered by more than one
 * block), "NumberOfOverlapCandidateCells"; with ComputeOverlapLength an "OverlapLength"
 * point array (the length of each pixel's ray covered by more than one block, averaged
 * over the pixel's rays). Under MPI, resolution needs all cells of a ray on one rank:
 * AUTO picks REGION_PARTITION when blocks on different ranks may overlap.
 *
 * @section FlowImagingRefraction Refracted rays
 *
 * (Documentation/physics.md section 12.) With RayModel REFRACTED the rays are not
 * straight: each one obeys the ray equation d/ds (n dr/ds) = grad n through the
 * interpolated index, traced tetrahedron by tetrahedron (the cells' tetrahedra of the
 * straight-ray path; in each the index is linear and the path has a closed form; cell
 * data is constant per cell and refracts by Snell's law at faces, total internal
 * reflection included), through blocks sharing faces, overlapping blocks and holes. A
 * lattice of (nx k + 1) x (ny k + 1) rays (k = Supersampling) enters at the corners of
 * the rays' cells of the image plane, travelling against ViewDirection; each leaves with
 * an exit point, an exit direction and its optical path. The images come from the exit
 * rays: the Physical shadowgraph is the irradiance on a screen at ScreenDistance from
 * the image plane (the plane through the image centre normal to the view), by the exact
 * area of every lattice triangle's image on the pixels (caustics and crossed rays
 * included; no light lost: the share landing outside the image is recorded); the
 * Physical schlieren image is the irradiance in the image plane of the light that passes
 * the knife edge, each ray weighted by clamp(1 + f eps / a, 0, h / a) with eps its exit
 * slope across the edge; the Physical interferogram is the irradiance of the fringes
 * cos^2(pi F) with F from the optical path referred to the image plane. In the Relative
 * scale the shadowgraph shows (1 - I/I0) / ScreenDistance (the Laplacian of the OPD in
 * the weak-field limit), the schlieren image the exit slope across the knife edge, the
 * interferogram cos^2(pi F) per ray, at the ray's entry point. OpticalPathDifference,
 * Deflection and FringeNumber are per ray at its entry point. In the weak-field limit
 * the images equal the straight-ray ones. Refused with an error: SceneModel
 * AXISYMMETRIC, Interpolation QUADRATIC, IntegrationMethod FIXED_STEP and
 * ComputeOverlapLength; OverlapRule does not apply (a ray in overlapping blocks follows
 * the block it is in until it leaves it). Parallel: every rank's cells are gathered on
 * rank 0, which traces the rays on its threads (so the image is the same on any number
 * of ranks; rank 0 holds the whole mesh). Field data: "RayModel", "MaxRayDrift" (the
 * largest distance of a ray from its straight line inside the data), "MaxExitAngle"
 * (rad), "RaysReflected", "RaysStuck" (rays the tracer gave up on: an error of the
 * tracer, 0 when it works), "LightOutsideImage" (share of the light; Physical
 * shadowgraph, schlieren and interferogram), "NumberOfTetrahedra",
 * "TetrahedraPerRay" (mean crossings).
 *
 * @sa vtkFlowImagingPhantom
 */
#ifndef vtkFlowImagingFilter_h
#define vtkFlowImagingFilter_h

#include "vtkFlowImagingFiltersModule.h" // for export macro
#include "vtkImageAlgorithm.h"

#include <memory> // for std::unique_ptr
#include <string> // for std::string

class vtkFieldData;
class vtkImageData;
class vtkMultiProcessController;

class FLOWIMAGINGFILTERS_EXPORT vtkFlowImagingFilter : public vtkImageAlgorithm
{
public:
  static vtkFlowImagingFilter* New();
  vtkTypeMacro(vtkFlowImagingFilter, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum OpticalModes
  {
    SHADOWGRAPH = 0,
    SCHLIEREN = 1,
    INTERFEROGRAM = 2,
    OPTICAL_PATH_DIFFERENCE = 3,
    BACKGROUND_ORIENTED_SCHLIEREN = 4
  };
  enum IntensityScales
  {
    RELATIVE = 0,
    PHYSICAL = 1
  };
  enum FringeOrientations
  {
    VERTICAL = 0,
    HORIZONTAL = 1
  };
  enum IntegrationMethods
  {
    EXACT = 0,
    FIXED_STEP = 1
  };
  enum DerivativeMethods
  {
    IMAGE_SPACE = 0,
    FIELD_SPACE = 1
  };
  enum Interpolations
  {
    LINEAR = 0,
    QUADRATIC = 1
  };
  enum ParallelStrategies
  {
    AUTO_STRATEGY = 0,
    REGION_PARTITION = 1,
    SUM_COMPOSITE = 2
  };
  /// Values of RayModel.
  enum RayModels
  {
    STRAIGHT = 0,
    REFRACTED = 1
  };

  ///@{
  /**
   * How light crosses the data (see @ref FlowImagingRefraction). STRAIGHT (default):
   * straight rays along the view, the paper's model, valid while rays drift less than a
   * pixel inside the object (the field data's RayDisplacementOverPixel says). REFRACTED:
   * rays bent by the index field, traced through the mesh, and images formed from where
   * they land.
   */
  vtkSetClampMacro(RayModel, int, STRAIGHT, REFRACTED);
  vtkGetMacro(RayModel, int);
  void SetRayModelToStraight() { this->SetRayModel(STRAIGHT); }
  void SetRayModelToRefracted() { this->SetRayModel(REFRACTED); }
  ///@}

  /// Values of SceneModel.
  enum SceneModels
  {
    VOLUME = 0,
    PLANAR = 1,
    AXISYMMETRIC = 2
  };

  ///@{
  /**
   * What the input stands for (see the class description, section Planar 2-D solutions).
   * VOLUME (default): a 3-D field, imaged as it is; input without 3-D cells is refused.
   * PLANAR: a planar 2-D solution (2-D cells in one plane) standing for a flow uniform
   * over SpanLength along the plane's normal, imaged along that normal; ViewDirection must
   * be parallel to it (either sign), and 3-D cells, points off the plane and oblique views
   * are refused with an error naming the problem.
   * AXISYMMETRIC: a 2-D solution of the meridian plane about the axis AxisOrigin,
   * AxisDirection, imaged as the solid of revolution of its interpolant from any view
   * direction not along the axis (see @ref FlowImagingAxisymmetric).
   */
  vtkSetClampMacro(SceneModel, int, VOLUME, AXISYMMETRIC);
  vtkGetMacro(SceneModel, int);
  void SetSceneModelToVolume() { this->SetSceneModel(VOLUME); }
  void SetSceneModelToPlanar() { this->SetSceneModel(PLANAR); }
  void SetSceneModelToAxisymmetric() { this->SetSceneModel(AXISYMMETRIC); }
  ///@}

  ///@{
  /**
   * The span L of a PLANAR scene (data length unit): the depth of the flow along the
   * plane's normal, so that OPD = L (n - n0). Default 1. Must be > 0 and finite (checked
   * when SceneModel is PLANAR; ignored by VOLUME). The field data records it.
   */
  vtkSetMacro(SpanLength, double);
  vtkGetMacro(SpanLength, double);
  ///@}

  ///@{
  /**
   * Symmetry planes of a VOLUME scene (see @ref FlowImagingSymmetry): 0 to 3 planes, each
   * through the point (ox, oy, oz) with normal (nx, ny, nz), world coordinates (data
   * length unit; the normal need not be normalised, either sign). With k planes the scene
   * is the data together with its mirror images across every combination of them: 2^k
   * instances (a half model with one plane: 2; a quarter model with two perpendicular
   * planes: 4). Default: none. A zero or non-finite normal, more than 3 planes, two
   * parallel planes or planes with SceneModel PLANAR are refused with an error when the
   * filter runs. The same on every rank: the planes are settings, not data.
   */
  void AddSymmetryPlane(double ox, double oy, double oz, double nx, double ny, double nz);
  void RemoveAllSymmetryPlanes();
  int GetNumberOfSymmetryPlanes() const;
  /// Plane i as (ox, oy, oz, nx, ny, nz) as it was given; false when there is none.
  bool GetSymmetryPlane(int i, double plane[6]) const;
  ///@}

  ///@{
  /**
   * Periodic copies N of a VOLUME scene (see @ref FlowImagingSymmetry): the data stand for
   * one sector of N about the axis through AxisOrigin along AxisDirection, and the scene
   * is the data with its N - 1 copies turned by 2 pi k / N (k = 1 .. N - 1, right-handed
   * about the axis). Default 1 (off). Valid range [1, 1024]; other values, and N > 1 with
   * SceneModel PLANAR, are refused with an error when the filter runs. With symmetry
   * planes, every mirror image is turned as well (2^k N instances).
   */
  vtkSetMacro(PeriodicCopies, int);
  vtkGetMacro(PeriodicCopies, int);
  ///@}

  ///@{
  /**
   * The axis of PeriodicCopies and of SceneModel AXISYMMETRIC: a point on it, default
   * (0, 0, 0), and its direction, default (1, 0, 0), normalised by the filter (a zero or
   * non-finite direction is refused with an error when PeriodicCopies > 1 or SceneModel is
   * AXISYMMETRIC). World coordinates, data length unit. The same on every rank: settings.
   */
  vtkSetVector3Macro(AxisOrigin, double);
  vtkGetVector3Macro(AxisOrigin, double);
  vtkSetVector3Macro(AxisDirection, double);
  vtkGetVector3Macro(AxisDirection, double);
  ///@}

  ///@{
  /**
   * Which image to make. Default SCHLIEREN.
   * SHADOWGRAPH: Laplacian of the OPD (eq. 2.1); SCHLIEREN: knife-edge deflection
   * (eqs. 2.2-2.3); INTERFEROGRAM: cos^2(pi F) (eqs. 2.4-2.9); OPTICAL_PATH_DIFFERENCE:
   * the OPD itself, m; BACKGROUND_ORIENTED_SCHLIEREN: a random-dot background (or a
   * picture, SetBackgroundImageFile) seen through the flow (the distorted and reference
   * images and the dots' apparent displacement, see SetBackgroundDistance).
   */
  vtkSetClampMacro(OpticalMode, int, SHADOWGRAPH, BACKGROUND_ORIENTED_SCHLIEREN);
  vtkGetMacro(OpticalMode, int);
  void SetOpticalModeToShadowgraph() { this->SetOpticalMode(SHADOWGRAPH); }
  void SetOpticalModeToSchlieren() { this->SetOpticalMode(SCHLIEREN); }
  void SetOpticalModeToInterferogram() { this->SetOpticalMode(INTERFEROGRAM); }
  void SetOpticalModeToOpticalPathDifference() { this->SetOpticalMode(OPTICAL_PATH_DIFFERENCE); }
  void SetOpticalModeToBackgroundOrientedSchlieren()
  {
    this->SetOpticalMode(BACKGROUND_ORIENTED_SCHLIEREN);
  }
  ///@}

  /// Values of SchlierenCutoff.
  enum SchlierenCutoffs
  {
    KNIFE_EDGE = 0,
    GRADED_FILTER = 1,
    COLOUR_FILTER = 2
  };

  ///@{
  /**
   * What the schlieren system's cutoff plane holds (Documentation/physics.md section 4).
   * KNIFE_EDGE (default): I/I0 = clamp(1 + f eps_theta / a, 0, h / a) (Physical scale).
   * GRADED_FILTER: a transmission ramp of width r = GradedFilterWidth across the cutoff
   * plane at KnifeEdgeAngle, the source image (height h) centred on it: I/I0 = 2 tau, tau
   * the source image's transmitted fraction when displaced by f eps_theta (Physical
   * scale). COLOUR_FILTER: a circular rainbow filter of radius R_f = ColourFilterRadius:
   * the hue shows the direction of the source image's displacement f tan(eps), the
   * saturation its size over R_f (white: undisturbed); output point array "Colour" (RGB in
   * [0, 1]), field data "ColourLegend" (a 65 x 65 RGB disc of the key), and Intensity the
   * colours' luminance, in both scales.
   */
  vtkSetClampMacro(SchlierenCutoff, int, KNIFE_EDGE, COLOUR_FILTER);
  vtkGetMacro(SchlierenCutoff, int);
  void SetSchlierenCutoffToKnifeEdge() { this->SetSchlierenCutoff(KNIFE_EDGE); }
  void SetSchlierenCutoffToGradedFilter() { this->SetSchlierenCutoff(GRADED_FILTER); }
  void SetSchlierenCutoffToColourFilter() { this->SetSchlierenCutoff(COLOUR_FILTER); }
  ///@}

  ///@{
  /** Ramp width r of the graded filter, m (cutoff plane). Default 2e-3. > 0. */
  vtkSetMacro(GradedFilterWidth, double);
  vtkGetMacro(GradedFilterWidth, double);
  ///@}

  ///@{
  /** Radius R_f of the colour (rainbow) filter, m (cutoff plane). Default 1e-3. > 0. */
  vtkSetMacro(ColourFilterRadius, double);
  vtkGetMacro(ColourFilterRadius, double);
  ///@}

  ///@{
  /**
   * Synthetic background-oriented schlieren (OpticalMode BACKGROUND_ORIENTED_SCHLIEREN,
   * Documentation/physics.md section 13). A camera (pinhole) at CameraDistance Z_A in
   * front of the image plane (default 1 m) looks through the flow at a plane of random
   * dots at BackgroundDistance Z_D behind it (default 0.5 m). The background point seen
   * through image-plane point x is P = x / M + Z_D tan(eps(x)), M = Z_A / (Z_A + Z_D);
   * the dots appear displaced by -M Z_D tan(eps). DotDiameter D (the dots' 1/e^2
   * diameter on the background, m; default 0: 2.5 pixels as seen) and DotDensity (dots
   * per m^2 of the background; default 0: half the background covered, 4 / (pi D^2)) and
   * BackgroundSeed (default 1) make the pattern, the same for every view, size and
   * thread. Outputs: Intensity, the distorted background's brightness in [0, 1];
   * "ReferenceBackground", the same without the flow; "BOSDisplacement", the dots'
   * apparent displacement in pixels of the output image (2 components); "Deflection".
   * Straight rays take eps from the derivatives of the OPD (DerivativeMethod), refracted
   * ones from their exit slopes. The camera's lens, of focal length CameraFocalLength (m,
   * default 0.05) and f-number CameraFNumber (default 0: a pinhole), is focused on the
   * background: its aperture D = f / N blurs the flow over a disc of diameter
   * c = D Z_D / (Z_A + Z_D) in the image plane (32 rays of the disc per pixel; field data
   * "ApertureBlurDiameter"), the background stays sharp.
   */
  vtkSetMacro(BackgroundDistance, double);
  vtkGetMacro(BackgroundDistance, double);
  vtkSetMacro(CameraDistance, double);
  vtkGetMacro(CameraDistance, double);
  vtkSetMacro(DotDiameter, double);
  vtkGetMacro(DotDiameter, double);
  vtkSetMacro(DotDensity, double);
  vtkGetMacro(DotDensity, double);
  vtkSetMacro(BackgroundSeed, int);
  vtkGetMacro(BackgroundSeed, int);
  vtkSetMacro(CameraFocalLength, double);
  vtkGetMacro(CameraFocalLength, double);
  vtkSetMacro(CameraFNumber, double);
  vtkGetMacro(CameraFNumber, double);
  ///@}

  ///@{
  /**
   * A picture as the BOS background instead of the random dots (OpticalMode
   * BACKGROUND_ORIENTED_SCHLIEREN, Documentation/physics.md section 13).
   * BackgroundImageFile: an image file VTK reads (PNG, JPEG, TIFF, BMP, PNM, ... through
   * vtkImageReader2Factory); null or empty (default): the random dots. Its pixels become a
   * brightness in [0, 1] (integers over their type's largest value, floats as stored; RGB
   * as the Rec. 709 luminance; alpha ignored), the picture's bottom row at the lowest t.
   * BackgroundImageSize (W_b, H_b; m on the background plane, default (0, 0)): the
   * picture's width and height, centred on the view axis; a 0 component is fitted to the
   * other by the file's aspect ratio (square pixels), and (0, 0) makes it as wide as the
   * image seen at the background's distance, W / M. The background's brightness is the
   * bilinear interpolant of the pixel centres (the outer half pixel repeating the border),
   * 0 (black) outside the picture. Every BOS output uses it: Intensity,
   * ReferenceBackground, BOSDisplacement, the aperture's blur, for straight and refracted
   * rays. A file that is missing, unreadable or not an image, and a negative or
   * non-finite size, are refused with an error (empty output; the next update with valid
   * settings images again). The file is read on rank 0 and kept while its name,
   * modification time and size are unchanged (CacheBetweenUpdates off: read every update).
   */
  vtkSetStringMacro(BackgroundImageFile);
  vtkGetStringMacro(BackgroundImageFile);
  vtkSetVector2Macro(BackgroundImageSize, double);
  vtkGetVector2Macro(BackgroundImageSize, double);
  ///@}

  ///@{
  /**
   * View direction d (the camera's direction of projection; need not be normalised).
   * Default (0, 0, -1). Must be non-zero and finite.
   */
  vtkSetVector3Macro(ViewDirection, double);
  vtkGetVector3Macro(ViewDirection, double);
  ///@}

  ///@{
  /**
   * View up, made orthogonal to d (screen t axis). Default (0, 1, 0). Must not be
   * parallel to the view direction.
   */
  vtkSetVector3Macro(ViewUp, double);
  vtkGetVector3Macro(ViewUp, double);
  ///@}

  ///@{
  /**
   * Image centre c (world coordinates). By default (UseInputCenter on) the centre of the
   * input's bounds is used instead. SetImageCenter with a value different from the
   * current one (initially 0, 0, 0) turns UseInputCenter off; to centre on the origin
   * explicitly, turn UseInputCenter off.
   */
  virtual void SetImageCenter(double x, double y, double z);
  virtual void SetImageCenter(const double c[3]) { this->SetImageCenter(c[0], c[1], c[2]); }
  vtkGetVector3Macro(ImageCenter, double);
  vtkSetMacro(UseInputCenter, bool);
  vtkGetMacro(UseInputCenter, bool);
  vtkBooleanMacro(UseInputCenter, bool);
  ///@}

  ///@{
  /**
   * Physical image size (W, H), same length unit as the data. Default (0, 0): fit the
   * projection of the input's bounding box (centred on the image centre). A zero
   * component alone is fitted; negative values are an error.
   */
  vtkSetVector2Macro(ImageSize, double);
  vtkGetVector2Macro(ImageSize, double);
  ///@}

  ///@{
  /**
   * Number of pixels (rays) nx, ny. Default (512, 512). Each in [1, 16384], and
   * nx ny Supersampling^2 <= 2^26 rays; other values are refused before any allocation.
   */
  vtkSetVector2Macro(Resolution, int);
  vtkGetVector2Macro(Resolution, int);
  ///@}

  ///@{
  /**
   * Gladstone-Dale constant K0 of the gas, m^3/kg (n - 1 = K rho). Default 2.26e-4 (air
   * near 633 nm). It is K wherever no species are given, and always defines the ambient
   * index n0 = 1 + K0 rho0.
   */
  vtkSetMacro(GladstoneDaleConstant, double);
  vtkGetMacro(GladstoneDaleConstant, double);
  ///@}

  ///@{
  /** Reference (ambient) density rho0, same unit as the density array. Default 0. */
  vtkSetMacro(ReferenceDensity, double);
  vtkGetMacro(ReferenceDensity, double);
  ///@}

  ///@{
  /**
   * Species mixture (eq. 2.8): K = sum_i K_i a_i, with a_i the mass-fraction array named
   * `array` (same association as the density) and K_i in m^3/kg. Default: no species.
   */
  void AddSpecies(const char* massFractionArray, double gladstoneDaleConstant);
  void RemoveAllSpecies();
  int GetNumberOfSpecies() const;
  ///@}

  ///@{
  /** Wavelength lambda, m. Default 632.8e-9 (HeNe). Must be positive (interferogram). */
  vtkSetMacro(Wavelength, double);
  vtkGetMacro(Wavelength, double);
  ///@}

  ///@{
  /**
   * Interferometer plate angle epsilon, rad. Default 0 (infinite-fringe); non-zero adds
   * reference fringes 2 epsilon s / lambda (vertical) or 2 epsilon t / lambda (horizontal).
   */
  vtkSetMacro(FringeTilt, double);
  vtkGetMacro(FringeTilt, double);
  vtkSetClampMacro(FringeOrientation, int, VERTICAL, HORIZONTAL);
  vtkGetMacro(FringeOrientation, int);
  void SetFringeOrientationToVertical() { this->SetFringeOrientation(VERTICAL); }
  void SetFringeOrientationToHorizontal() { this->SetFringeOrientation(HORIZONTAL); }
  ///@}

  ///@{
  /**
   * Knife-edge angle theta, degrees. Default 0: vertical edge, sensitive to d/ds (eq. 2.2);
   * 90: horizontal edge, d/dt (eq. 2.3). The schlieren image is
   * eps_theta = cos(theta) eps_s + sin(theta) eps_t.
   */
  vtkSetMacro(KnifeEdgeAngle, double);
  vtkGetMacro(KnifeEdgeAngle, double);
  ///@}

  ///@{
  /**
   * RELATIVE (default): the paper's proportional integrals (schlieren eps_theta in rad,
   * shadowgraph lap OPD in 1/m). PHYSICAL: the optical-system models of Documentation/physics.md
   * section 4 (I/I0). Interferograms and OPD images are the same in both.
   */
  vtkSetClampMacro(IntensityScale, int, RELATIVE, PHYSICAL);
  vtkGetMacro(IntensityScale, int);
  void SetIntensityScaleToRelative() { this->SetIntensityScale(RELATIVE); }
  void SetIntensityScaleToPhysical() { this->SetIntensityScale(PHYSICAL); }
  ///@}

  ///@{
  /** Screen distance L behind the object, m (shadowgraph, physical). Default 1. > 0. */
  vtkSetMacro(ScreenDistance, double);
  vtkGetMacro(ScreenDistance, double);
  ///@}

  ///@{
  /**
   * Schlieren optics (physical scale), m: focal length f of the schlieren head (default 1),
   * source image height h at the knife edge (default 2e-3) and the height a of it left
   * uncut (default 1e-3, half cut-off). I/I0 = clamp(1 + f eps_theta / a, 0, h / a).
   * All > 0 and a <= h.
   */
  vtkSetMacro(FocalLength, double);
  vtkGetMacro(FocalLength, double);
  vtkSetMacro(SourceImageHeight, double);
  vtkGetMacro(SourceImageHeight, double);
  vtkSetMacro(CutoffHeight, double);
  vtkGetMacro(CutoffHeight, double);
  ///@}

  ///@{
  /**
   * EXACT (default): the chord of every ray through every cell and the exact integral of
   * the cell's interpolant over it. FIXED_STEP: Wu, Le & He's method, samples of the
   * interpolant at depths z_k = k StepSize along each ray (a lattice fixed to the image
   * plane through ImageCenter), each sample taken in the cell that holds it, summed by the
   * trapezoid rule (of the integrand extended by zero outside the cells: StepSize times
   * the sum of the samples). Both integrate every quantity of the mode (OPD and the
   * field-space derivatives); overlaps are resolved the same way. The field data records
   * the method and the step used.
   */
  vtkSetClampMacro(IntegrationMethod, int, EXACT, FIXED_STEP);
  vtkGetMacro(IntegrationMethod, int);
  void SetIntegrationMethodToExact() { this->SetIntegrationMethod(EXACT); }
  void SetIntegrationMethodToFixedStep() { this->SetIntegrationMethod(FIXED_STEP); }
  ///@}

  ///@{
  /**
   * The fixed step (data length unit) of IntegrationMethod FIXED_STEP; ignored by EXACT.
   * Default 0: automatic, half the mean cell edge, 0.5 (V / N)^(1/3) with V the volume of
   * the input's bounding box and N its number of cells (over all ranks). Negative values
   * are clamped to 0. Steps finer than 1e-7 of the image size, or giving more than 1e6
   * or fewer than 2 samples across the input's bounding-box diagonal, are refused with an
   * error; steps coarser than the mean cell edge give a warning (samples skip cells).
   */
  vtkSetClampMacro(StepSize, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(StepSize, double);
  ///@}

  ///@{
  /**
   * The derivative scale of DerivativeMethod IMAGE_SPACE (data length unit): the OPD image
   * is differenced over stencils of this width (central differences over +-stride rays,
   * stride = scale / ray spacing rounded, at least 1; the field data records it as
   * "ImageDerivativeStride"). Default 0: the mean cell edge (V/N)^(1/3). With pixels finer
   * than the projected cells the OPD is piecewise smooth with kinks at the cells' edges,
   * and pixel-wide differences measure those kinks; differences over about a cell measure
   * the field. Ignored by FIELD_SPACE.
   */
  vtkSetClampMacro(ImageDerivativeScale, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(ImageDerivativeScale, double);
  ///@}

  ///@{
  /**
   * How deflections and the Laplacian are obtained. FIELD_SPACE (default; measured most
   * accurate, see Testing/Benchmarks): point gradients of n reconstructed in the field
   * (structured differences with the chain rule, least squares on unstructured grids,
   * across block interfaces through two layers of ghost cells) and integrated exactly
   * along the rays. IMAGE_SPACE: differences of the OPD image. Cell data has no point
   * gradients: FIELD_SPACE then falls back to IMAGE_SPACE with a warning, and the field
   * data records the method used.
   */
  vtkSetClampMacro(DerivativeMethod, int, IMAGE_SPACE, FIELD_SPACE);
  vtkGetMacro(DerivativeMethod, int);
  void SetDerivativeMethodToImageSpace() { this->SetDerivativeMethod(IMAGE_SPACE); }
  void SetDerivativeMethodToFieldSpace() { this->SetDerivativeMethod(FIELD_SPACE); }
  ///@}

  ///@{
  /**
   * The field integrated inside each cell (physics.md section 5). LINEAR (default): the
   * point values interpolated linearly on the tetrahedra of each cell. QUADRATIC: the
   * conforming piecewise-quadratic field of the point values and their gradients (each
   * tetrahedron's edge midpoints from the Hermite data of the edge's two ends), integrated
   * exactly along every chord; it reproduces quadratic fields exactly, so smooth flows
   * converge faster with the grid, at the cost of the point gradients (for every quantity
   * of the mode: of n, of its derivatives) and about 4x the point values' memory. A
   * limiter keeps the linear field across jumps (shocks), so that they gain no overshoot.
   * Cell data is constant per cell: QUADRATIC then changes nothing (a warning says so).
   * The field data records the interpolation used as "Interpolation".
   */
  vtkSetClampMacro(Interpolation, int, LINEAR, QUADRATIC);
  vtkGetMacro(Interpolation, int);
  void SetInterpolationToLinear() { this->SetInterpolation(LINEAR); }
  void SetInterpolationToQuadratic() { this->SetInterpolation(QUADRATIC); }
  ///@}

  ///@{
  /**
   * k: k x k rays per pixel, spread over its area; every output array is their average
   * (the detector averages intensity). Default 1, range [1, 16].
   */
  vtkSetClampMacro(Supersampling, int, 1, 16);
  vtkGetMacro(Supersampling, int);
  ///@}

  ///@{
  /**
   * Number of image regions (the paper's voxel regions), the unit of work for threads.
   * Default 0: automatic (8 per thread). The image does not depend on it.
   */
  vtkSetClampMacro(NumberOfRegions, int, 0, 65536);
  vtkGetMacro(NumberOfRegions, int);
  ///@}

  /// Values of OverlapRule.
  enum OverlapRules
  {
    FINEST_CELL = 0,
    BLOCK_ORDER = 1,
    COUNT_ALL = 2
  };

  ///@{
  /**
   * Who contributes where valid cells of different blocks overlap along a ray (see the
   * class description): FINEST_CELL (default; the cell of smaller volume, ties to the
   * earlier block), BLOCK_ORDER (the block of smaller flat index) or COUNT_ALL (every
   * cell counts: overlaps are counted twice, for comparison). Blanked and duplicate cells
   * are skipped whatever the rule. In parallel, see ParallelStrategy. With SceneModel
   * AXISYMMETRIC the rule is applied to the 2-D cells in the meridian plane (see the
   * class description).
   */
  vtkSetClampMacro(OverlapRule, int, FINEST_CELL, COUNT_ALL);
  vtkGetMacro(OverlapRule, int);
  void SetOverlapRuleToFinestCell() { this->SetOverlapRule(FINEST_CELL); }
  void SetOverlapRuleToBlockOrder() { this->SetOverlapRule(BLOCK_ORDER); }
  void SetOverlapRuleToCountAll() { this->SetOverlapRule(COUNT_ALL); }
  ///@}

  ///@{
  /**
   * Also output the point array "OverlapLength": the length (data unit) of each ray
   * covered by more than one block, averaged over the pixel's rays, so users can see
   * where their grids overlap (measured under every OverlapRule). Default off.
   */
  vtkSetMacro(ComputeOverlapLength, bool);
  vtkGetMacro(ComputeOverlapLength, bool);
  vtkBooleanMacro(ComputeOverlapLength, bool);
  ///@}

  ///@{
  /**
   * How ranks share the work under MPI (no effect on one process). AUTO_STRATEGY
   * (default) picks the cheaper strategy that is exact for the scene: sum compositing
   * while every cell adds to its rays independently, region partitioning when the
   * OverlapRule must compare cells of blocks held by different ranks (their bounding
   * boxes overlap in volume); the field data records the choice ("ParallelStrategy"),
   * the bytes communicated and the load balance (max/mean work per rank). SUM_COMPOSITE
   * chosen explicitly for such a scene resolves overlaps within each rank only and warns.
   */
  vtkSetClampMacro(ParallelStrategy, int, AUTO_STRATEGY, SUM_COMPOSITE);
  vtkGetMacro(ParallelStrategy, int);
  void SetParallelStrategyToAuto() { this->SetParallelStrategy(AUTO_STRATEGY); }
  void SetParallelStrategyToRegionPartition() { this->SetParallelStrategy(REGION_PARTITION); }
  void SetParallelStrategyToSumComposite() { this->SetParallelStrategy(SUM_COMPOSITE); }
  ///@}

  ///@{
  /**
   * Keep what does not depend on the view between updates and reuse it while the input's
   * points, cells and arrays (and the density settings) are unchanged: the ghost layers
   * of field-space derivatives, the structured blocks' derivatives of n in world
   * coordinates, the cells' quad diagonals, a planar solution's extrusion and an
   * axisymmetric solution's revolved triangles (see @ref FlowImagingGhosts). Default on. The images are the same either way; on, a new
   * view, resolution or optical setting of the same data costs less, and the memory
   * stays held between updates (about the size of the structured input, plus 3 doubles
   * per point for schlieren or 6 for shadowgraphs, and a byte per cell). Off releases it
   * at once and keeps nothing.
   */
  vtkSetMacro(CacheBetweenUpdates, bool);
  vtkGetMacro(CacheBetweenUpdates, bool);
  vtkBooleanMacro(CacheBetweenUpdates, bool);
  ///@}

  ///@{
  /**
   * The controller of the ranks. Default: the global controller
   * (vtkMultiProcessController::GetGlobalController()); null or one process is the serial
   * case.
   */
  virtual void SetController(vtkMultiProcessController*);
  vtkGetObjectMacro(Controller, vtkMultiProcessController);
  ///@}

protected:
  vtkFlowImagingFilter();
  ~vtkFlowImagingFilter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int OpticalMode = SCHLIEREN;
  double ViewDirection[3] = { 0.0, 0.0, -1.0 };
  double ViewUp[3] = { 0.0, 1.0, 0.0 };
  double ImageCenter[3] = { 0.0, 0.0, 0.0 };
  bool UseInputCenter = true;
  double ImageSize[2] = { 0.0, 0.0 };
  int Resolution[2] = { 512, 512 };
  double GladstoneDaleConstant = 2.26e-4;
  double ReferenceDensity = 0.0;
  double Wavelength = 632.8e-9;
  double FringeTilt = 0.0;
  int FringeOrientation = VERTICAL;
  double KnifeEdgeAngle = 0.0;
  int IntensityScale = RELATIVE;
  double ScreenDistance = 1.0;
  double FocalLength = 1.0;
  double SourceImageHeight = 2e-3;
  double CutoffHeight = 1e-3;
  int SchlierenCutoff = KNIFE_EDGE;
  double GradedFilterWidth = 2e-3;
  double ColourFilterRadius = 1e-3;
  double BackgroundDistance = 0.5;
  double CameraDistance = 1.0;
  double DotDiameter = 0.0;
  double DotDensity = 0.0;
  int BackgroundSeed = 1;
  double CameraFocalLength = 0.05;
  double CameraFNumber = 0.0;
  char* BackgroundImageFile = nullptr;
  double BackgroundImageSize[2] = { 0.0, 0.0 };
  int IntegrationMethod = EXACT;
  double StepSize = 0.0;
  double ImageDerivativeScale = 0.0;
  int DerivativeMethod = FIELD_SPACE;
  int Interpolation = LINEAR;
  int Supersampling = 1;
  int NumberOfRegions = 0;
  int ParallelStrategy = AUTO_STRATEGY;
  int OverlapRule = FINEST_CELL;
  bool ComputeOverlapLength = false;
  int SceneModel = VOLUME;
  int RayModel = STRAIGHT;
  double SpanLength = 1.0;
  int PeriodicCopies = 1;
  double AxisOrigin[3] = { 0.0, 0.0, 0.0 };
  double AxisDirection[3] = { 1.0, 0.0, 0.0 };
  bool CacheBetweenUpdates = true;
  vtkMultiProcessController* Controller = nullptr;

private:
  vtkFlowImagingFilter(const vtkFlowImagingFilter&) = delete;
  void operator=(const vtkFlowImagingFilter&) = delete;

  bool ValidResolution(std::string* error) const;

  ///@{
  /**
   * The phases of RequestData, in order, over the state of one execution (Run). Every
   * rank calls each of them; a phase that returns false has failed on every rank alike
   * (its verdict agreed over the ranks) and has reported why.
   */
  struct Run;
  bool FailAll(const Run& run, const std::string& message) const;
  bool ValidateSettings(Run& run) const;
  bool LoadBackgroundImage(Run& run);
  bool ValidateInstances(Run& run) const;
  bool ResolveInput(Run& run) const;
  bool ResolveDensity(Run& run);
  bool ResolveScene(Run& run) const;
  bool ValidateAxisymmetric(Run& run) const;
  bool ResolveAxisymmetric(Run& run) const;
  bool IntegrateVolume(Run& run);
  bool IntegrateAxisymmetric(Run& run);
  bool ValidateRefracted(Run& run) const;
  bool IntegrateRefracted(Run& run);
  void CheckRefractedValidity(Run& run) const;
  bool ResolveInstances(Run& run) const;
  bool ResolveImagePlane(Run& run) const;
  bool ResolveStep(Run& run) const;
  void ResolveQuantities(Run& run) const;
  void BuildGhostLayers(Run& run);
  bool ExtractRecords(Run& run) const;
  void AddUnstructuredDerivatives(Run& run) const;
  void FoldLatticeColumns(Run& run) const;
  int ChooseStrategy(const Run& run) const;
  bool IntegrateRays(Run& run);
  void ComputeRayQuantities(Run& run) const;
  void ApplyOptics(Run& run) const;
  void ApplyBackground(Run& run) const;
  void CheckValidity(Run& run) const;
  void MeasureValidity(Run& run) const;
  void AssembleOutput(Run& run, vtkImageData* output) const;
  void AddSceneFieldData(const Run& run, vtkFieldData* fd) const;
  void AddMethodFieldData(const Run& run, vtkFieldData* fd) const;
  void AddCountFieldData(const Run& run, vtkFieldData* fd) const;
  ///@}

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
