/**
 * @class   vtkFlowImagingPhantom
 * @brief   closed-form density test objects on chosen grid kinds, for
 *          validating computational flow imaging
 *
 * vtkFlowImagingPhantom is a source (no input port) that produces a
 * vtkMultiBlockDataSet whose blocks carry one point-data array, "Density"
 * (double, 1 component):
 *
 *     Density(x) = BackgroundDensity + excess(x)
 *
 * evaluated at the (possibly warped) point positions. The excess is one of
 * the validation objects of Documentation/physics.md section 8, whose line integrals are
 * known in closed form:
 *
 * - Gaussian (ObjectType 0):
 *   excess = Amplitude * exp(-|x - Center|^2 / Width^2).
 *   Its optical path difference is K A Width sqrt(pi) exp(-r^2 / Width^2).
 * - Anisotropic Gaussian (ObjectType 1):
 *   excess = Amplitude * exp(-((x-cx)^2/Widths[0]^2 + (y-cy)^2/Widths[1]^2
 *                              + (z-cz)^2/Widths[2]^2)),
 *   which also checks the orientation and axis conventions of an image.
 * - Uniform Sphere (ObjectType 2):
 *   excess = Amplitude where |x - Center| < Width (the radius), 0 elsewhere,
 *   sampled at the points (so the discrete field is the linear interpolant
 *   of the point samples, with a rim one cell wide).
 * - Hypersonic Sphere (ObjectType 3): a sphere of radius R = Width about
 *   Center in a uniform supersonic stream of Mach number M = MachNumber and
 *   density rho_inf = BackgroundDensity, flowing along FlowDirection (the
 *   free-stream velocity direction, normalised at use). Its bow shock is
 *   placed by Billig's (1967) correlations for a sphere, fitted to data in
 *   air (gamma = 1.4):
 *
 *       stand-off            Delta = 0.143 R exp(3.24 / M^2)
 *       vertex curvature     Rc    = 1.143 R exp(0.54 / (M - 1)^1.2)
 *       shock shape          x_s(y) = R + Delta
 *                              - Rc cot^2(beta) [(1 + y^2 tan^2(beta) / Rc^2)^(1/2) - 1]
 *
 *   with beta = asin(1/M) the free-stream Mach angle (cot^2 beta = M^2 - 1).
 *   Coordinates of a point p, with f the unit FlowDirection and c = Center:
 *   x = -(p - c) . f, the distance UPSTREAM of the sphere centre along the
 *   axis, and y = |(p - c) - ((p - c) . f) f|, the distance from the axis
 *   (the axis is the line through c along f). The shock vertex is thus at
 *   c - (R + Delta) f, and far from the axis the shock tends to the cone of
 *   half-angle beta (x_s ~ const - y cot beta). The density is
 *
 *       rho_inf                       if |p - c| < R (the body, see below), or
 *                                     upstream of the shock, x > x_s(y);
 *       rho_inf * r(y)                otherwise (x <= x_s(y): the shock layer
 *                                     and everything downstream of the shock),
 *
 *       r(y)  = (gamma + 1) Mn^2 / ((gamma - 1) Mn^2 + 2)   (Rankine-Hugoniot),
 *       Mn^2  = M^2 sin^2(theta) = M^2 (B + y^2) / (B + M^2 y^2),  B = Rc^2 (M^2 - 1),
 *
 *   gamma = SpecificHeatRatio, theta the local angle between the shock
 *   surface and the free stream at the shock point of the same y (in the
 *   meridional plane: tan theta = 1 / |dx_s/dy|). So every point behind the
 *   shock carries the oblique-shock density of the shock point at its own
 *   distance y from the axis: the density is constant along lines parallel
 *   to the axis (free-stream streamlines kept straight). On the axis
 *   (theta = 90 deg) r is the normal-shock ratio, (gamma+1) M^2 /
 *   ((gamma-1) M^2 + 2) = 5.8696 at M = 15, gamma = 1.4; far from the axis
 *   Mn -> 1 and r -> 1 (the Mach-wave limit), slowly: Mn^2 - 1 ~ B/y^2.
 *   This is a model for imaging tests, not a flow solution: the density
 *   inside the shock layer does not vary along x (no stagnation-region or
 *   expansion physics), the wake behind the sphere carries r(y) like the
 *   rest, and the body itself is not imaged as opaque: points inside the
 *   sphere carry rho_inf (no gas, no excess), so with ReferenceDensity =
 *   rho_inf the body adds nothing to the OPD. Amplitude and Widths are
 *   not used. Sampled at the points, the shock (and the body surface) is a
 *   jump smeared over one cell by the linear interpolant, as for the
 *   uniform sphere.
 * - Spherical Shell (ObjectType 4): with r = |x - Center| and
 *   (r_i, r_o) = ShellRadii,
 *
 *       excess = Amplitude * w^2,
 *       w = 4 (r_o^2 - r^2) (r^2 - r_i^2) / (r_o^2 - r_i^2)^2   for r_i <= r <= r_o,
 *       excess = 0                                            elsewhere.
 *
 *   w rises from 0 at r_i to 1 at r^2 = (r_i^2 + r_o^2)/2 (the peak excess is
 *   Amplitude there) and falls to 0 at r_o; squared, the excess and its
 *   gradient vanish at both radii (C1 in x, so the imaged gradients are
 *   continuous). Along a line at distance b from Center, r^2 = b^2 + s^2
 *   with s the distance along the line, so w^2 is a polynomial of degree 8
 *   in s and the optical path difference, K A times its integral over the
 *   one or two intervals of s where r_i <= r <= r_o, is in closed form.
 *   r_i = 0 gives a ball whose excess vanishes at its centre. Width and
 *   Widths are not used; it pairs naturally with the Yin-Yang Shell grid
 *   (same Center and ShellRadii), whose cells end at the shell.
 * - Luneburg Lens (ObjectType 5): with r = |x - Center| and R = Width,
 *
 *       excess = Amplitude (sqrt(2 - r^2 / R^2) - 1) / (sqrt(2) - 1)   for r < R,
 *       excess = 0                                                     elsewhere,
 *
 *   so that with BackgroundDensity = 0, ReferenceDensity = 0 and
 *   K Amplitude = sqrt(2) - 1 the refractive index is the Luneburg lens's
 *   n = sqrt(2 - r^2 / R^2) in an ambient index 1: every ray of a parallel
 *   beam is focused onto the point of the sphere opposite its entry side
 *   (a test of refracted rays). Continuous at r = R (the index is 1 there),
 *   its gradient jumps there. Widths and ShellRadii are not used.
 * - Linear Gradient (ObjectType 6): excess = Amplitude ((x - Center) . f) / Width,
 *   f the unit FlowDirection: a uniform gradient Amplitude / Width along f.
 *   The linear interpolant of every cell reproduces it exactly, so the field
 *   imaged is the closed form itself; a ray through it bends along f (the
 *   ray in a uniform gradient, physics.md section 12).
 *
 * The grid kinds (GridType):
 *
 * - Image Data (0): one vtkImageData block, origin (Bounds[0], Bounds[2],
 *   Bounds[4]), Dimensions points, spacing (Bounds[1]-Bounds[0])/(nx-1) etc.
 *   WarpAmplitude and BlockDivisions are ignored.
 * - Curvilinear Multiblock (1, the default): the lattice of Dimensions
 *   points over Bounds, warped by a smooth interior displacement that
 *   vanishes on the boundary of the box, split into BlockDivisions[0] x
 *   BlockDivisions[1] x BlockDivisions[2] vtkStructuredGrid blocks. The
 *   blocks share their interface faces: interface points are present in both
 *   neighbouring blocks with bitwise identical coordinates (and densities),
 *   and the union of the blocks is exactly the box given by Bounds. Block
 *   (bi, bj, bk) is block number bi + Di*(bj + Dj*bk); block b covers the
 *   cells [b*n/D, (b+1)*n/D) of each axis (n cells, D divisions).
 * - Unstructured Tetrahedra (2): one vtkUnstructuredGrid block: the same
 *   warped lattice, each hexahedron split into 6 VTK_TETRA cells by the Kuhn
 *   (Freudenthal) subdivision along the cube's main diagonal in index space,
 *   (i,j,k) -> (i+1,j+1,k+1). One tetrahedron per ordering (a, b, c) of the
 *   three axes, with vertices v, v+e_a, v+e_a+e_b, v+e_a+e_b+e_c; the
 *   subdivision is conforming between neighbouring hexahedra. Every
 *   tetrahedron is positively oriented (VTK convention:
 *   (p1-p0) . ((p2-p0) x (p3-p0)) > 0); two vertices are swapped where the
 *   index-space ordering would give a negative volume.
 * - Overset Boxes (3): two overlapping vtkStructuredGrid blocks, as an
 *   overset (Chimera) solver's grids: block 0, "Fine Box", the lattice of
 *   Dimensions points over FineBoxBounds, warped by the warp below relative
 *   to its own box (its boundary faces stay planar, its bounds are exactly
 *   FineBoxBounds), and block 1, "Coarse Box", the lattice of Dimensions
 *   points over Bounds, warped over Bounds (point for point the one-block
 *   Curvilinear Multiblock grid, BlockDivisions (1, 1, 1)). FineBoxBounds
 *   lie strictly inside Bounds, so the fine box has the smaller spacing, and
 *   its faces do not in general coincide with coarse lattice faces: a ray
 *   crosses them inside coarse cells. Both blocks carry the density of the
 *   object at all their points, so either gives a valid field where they
 *   overlap (the blocks are not blanked: an imaging filter that sums the
 *   blocks counts the overlap twice). BlockDivisions is ignored.
 * - Overset Boxes (Blanked) (4): the same two blocks, with the coarse box
 *   blanked over the fine one as a PLOT3D file would be. Both blocks carry a
 *   point array "IBlank" (vtkIntArray, named as VTK's PLOT3D reader names
 *   it) and a cell array vtkDataSetAttributes::GhostArrayName()
 *   ("vtkGhostType", vtkUnsignedCharArray). On the coarse box, IBlank is 0
 *   at the hole points, the points (after the warp) strictly inside
 *   FineBoxBounds shrunk by 1.5 coarse lattice spacings on each side,
 *
 *       hole:  f_min[a] + 1.5 h[a] < x[a] < f_max[a] - 1.5 h[a]  for a = x, y, z,
 *       h[a] = (Bounds max - Bounds min)[a] / (Dimensions[a] - 1),
 *
 *   and 1 elsewhere; a coarse cell with at least one hole vertex is marked
 *   vtkDataSetAttributes::HIDDENCELL (the PLOT3D reader's rule), the others
 *   0. On the fine box IBlank is 1 and the ghost value 0 everywhere. The
 *   valid coarse cells thus reach into the fine box by a fringe between
 *   about 0.5 h and 1.5 h wide (the last non-hole lattice plane lies within
 *   (0.5 h, 1.5 h] inside each fine face, without warp), so the two blocks
 *   overlap there, as real overset grids do, and nowhere else. Where the
 *   shrunk box is empty (a fine box narrower than 3 h) nothing is blanked.
 *   The hidden cells lie inside the fine box, so that the valid cells of the
 *   two blocks leave no gap, as long as the warp keeps a coarse cell's
 *   vertices within 1.5 h of each other on each axis: true at the default
 *   WarpAmplitude 0.08, and up to 0.2 with equal spacings on the three axes
 *   (measured at 80^3 points over the default boxes), not at 0.25 and
 *   beyond, nor with very unequal spacings (10 x 40 x 80 points at 0.2):
 *   then some hidden cells stick out of the fine box, a gap that no real
 *   overset assembler would leave.
 * - Yin-Yang Shell (5): two vtkStructuredGrid blocks, "Yin" and "Yang",
 *   covering the spherical shell r_i <= |x - Center| <= r_o (ShellRadii),
 *   after Kageyama and Sato's (2004) Yin-Yang grid. Yin, with lattice point
 *   (i, j, k) over Dimensions points, i along longitude phi, j along
 *   latitude theta and k along the radius r (each uniform, end points
 *   exact):
 *
 *       phi   in [-3 pi/4 - delta, 3 pi/4 + delta],
 *       theta in [-pi/4 - delta,   pi/4 + delta],     delta = 0.1 rad,
 *       r     in [r_i, r_o],
 *       x - Center = (r cos(theta) cos(phi), r cos(theta) sin(phi), r sin(theta)).
 *
 *   Yang is Yin mapped by (x, y, z) -> (-x, z, y) relative to Center (a
 *   rotation, determinant +1, and its own inverse). The nominal patches
 *   (delta = 0) together cover every direction but only touch along their
 *   edges; the fixed margin delta puts every direction at least delta (of
 *   angle on the unit sphere) inside the edge of one of the two patches,
 *   the least being exactly delta where the nominal edges of the two cross,
 *   e.g. at (-1, 1, 0)/sqrt(2) (found by sampling the sphere with the
 *   distance to the edges' great circles, a lower bound), so that the
 *   flat-faced cells of the two patches overlap everywhere, patch corners
 *   included (an overset solver interpolates between them there). (phi, theta, r) along (i, j, k)
 *   is right-handed, so every hexahedron has positive volume in VTK's
 *   vertex order, in both patches. The cells are hexahedra with flat faces
 *   between points on the spheres: their union reaches slightly inside r_i
 *   and stops short of r_o by the sag r_o (1 - cos(dphi/2)) or so of a face
 *   (dphi the angular step). Bounds, WarpAmplitude, BlockDivisions and
 *   FineBoxBounds are ignored; Dimensions[0], [1], [2] are the points along
 *   phi, theta and r of each patch.
 *
 * - Planar Quads (6) and Planar Triangles (7): a planar 2-D mesh for the imaging
 *   filter's SceneModel Planar, in the plane z = 0: the unwarped lattice of
 *   Dimensions[0] x Dimensions[1] points over Bounds[0..3] (the last point exactly the
 *   maximum), as one vtkStructuredGrid of Dimensions[0] x Dimensions[1] x 1 points
 *   (quads), or one vtkUnstructuredGrid of VTK_TRIANGLE cells, every lattice quad split
 *   along its diagonal (i, j)-(i+1, j+1), counter-clockwise seen from +z. The object is
 *   evaluated at the points of the plane, so with Center[2] = 0 the Gaussian is the 2-D
 *   Gaussian Amplitude exp(-|x - c|^2 / Width^2) and the Uniform Sphere the uniform
 *   disc of radius Width; spanned over L along z, the Gaussian's optical path
 *   difference is L K A exp(-r^2 / Width^2). Bounds[4..5], Dimensions[2],
 *   WarpAmplitude and BlockDivisions are not used (Dimensions[2] and Bounds[4..5] are
 *   not checked).
 * - Axisymmetric Quads (8) and Axisymmetric Triangles (9): the same meshes for the
 *   imaging filter's SceneModel Axisymmetric, over the meridian half-plane of the x axis
 *   (the filter's default axis): x in [Bounds[0], Bounds[1]] and r = y in
 *   [max(Bounds[2], 0), Bounds[3]] (Bounds[3] > max(Bounds[2], 0)), z = 0. The object is
 *   evaluated at the points, so with Center on the x axis (Center[1] = Center[2] = 0)
 *   the Gaussian, the Uniform Sphere and the Spherical Shell are the meridian fields of
 *   the 3-D objects: revolved about the x axis they are those objects, whose closed
 *   forms hold for every view (a Gaussian's: K A Width sqrt(pi) exp(-b^2 / Width^2), b the
 *   ray's distance from Center; a uniform ball's: 2 K A sqrt(Width^2 - b^2)).
 *
 * The warp. With normalised lattice coordinates xi, eta, zeta in [0, 1] and
 * edge lengths Lx, Ly, Lz of Bounds (of FineBoxBounds for the fine box of
 * the overset kinds), a lattice point is displaced by
 *
 *     dx = a (Lx/2) sin(pi xi)   sin(2 pi eta) sin(pi zeta)
 *     dy = a (Ly/2) sin(2 pi xi) sin(pi eta)   sin(pi zeta)
 *     dz = a (Lz/2) sin(pi xi)   sin(pi eta)   sin(2 pi zeta)
 *
 * with a = WarpAmplitude. Points on the boundary of the box are not
 * displaced at all (exactly zero, not sin(pi) ~ 1e-16), so the boundary
 * faces are planar and the bounds of the output equal Bounds exactly. The
 * Jacobian determinant of the continuous map, relative to the unwarped
 * lattice, stays in [0.70, 1.25] at the default a = 0.08 and in [0.22, 1.63]
 * at a = 0.2; it first becomes negative at a ~ 0.318. For a > 0.3 the
 * source warns that cells may be inverted (for the kinds that warp: not Image
 * Data, not Yin-Yang Shell).
 *
 * Points are stored as double. Blocks are named via vtkCompositeDataSet::NAME():
 * "Block 0", "Block 1", ... for Image Data, Curvilinear Multiblock and
 * Unstructured Tetrahedra; "Fine Box", "Coarse Box" for the overset boxes;
 * "Yin", "Yang" for the Yin-Yang Shell. All lengths (Bounds, FineBoxBounds,
 * Center, Width, Widths, ShellRadii) share one length unit, whatever unit
 * Bounds is given in; densities share one density unit (e.g. kg/m^3 for the
 * imaging filter's physical scale).
 *
 * Parallel. The source handles piece requests (each MPI rank of pvbatch or
 * pvserver asks for its own piece), so every cell is produced by exactly one
 * rank and the imaging result does not depend on the number of ranks. For
 * the Curvilinear Multiblock, Overset Boxes, Overset Boxes (Blanked) and
 * Yin-Yang Shell kinds, rank p of P holds the blocks [p*N/P, (p+1)*N/P) of
 * the N blocks (N = 2 for the last three); the others are null on that rank
 * (the multiblock structure and block names are the same on all ranks; with
 * more ranks than blocks some ranks hold none). For Image
 * Data, Unstructured Tetrahedra and the planar and axisymmetric kinds, the single block is cut
 * into P slabs of cells along the axis with the most cells (ties: the later
 * axis; x or y for the planar kinds), rank p
 * holding slab p (an empty dataset where there are more ranks than cells);
 * the image slabs keep global extents. No ghost cells (duplicate cells of a
 * neighbouring piece) are produced; the ghost array of the blanked overset
 * kind marks hidden cells only.
 *
 * Invalid parameters (any Dimensions < 2, more than 2^31 points (per block),
 * empty or inverted Bounds (not checked for the Yin-Yang Shell, which
 * ignores them), Width or a Widths component <= 0 where used; ShellRadii not
 * finite with 0 <= r_i < r_o, for the Spherical Shell object or the Yin-Yang
 * Shell grid; FineBoxBounds empty, inverted or not strictly inside Bounds,
 * for the overset kinds; for the Hypersonic
 * Sphere also MachNumber <= 1, SpecificHeatRatio outside (1, 5/3],
 * FlowDirection zero, BackgroundDensity <= 0, or a Mach number so close to
 * 1 that Billig's Rc overflows) are reported with vtkErrorMacro and
 * RequestData returns 0 with an empty output.
 */

#ifndef vtkFlowImagingPhantom_h
#define vtkFlowImagingPhantom_h

#include "vtkFlowImagingFiltersModule.h" // for export macro
#include "vtkMultiBlockDataSetAlgorithm.h"

class FLOWIMAGINGFILTERS_EXPORT vtkFlowImagingPhantom : public vtkMultiBlockDataSetAlgorithm
{
public:
  static vtkFlowImagingPhantom* New();
  vtkTypeMacro(vtkFlowImagingPhantom, vtkMultiBlockDataSetAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Values of ObjectType.
  enum ObjectTypes
  {
    GAUSSIAN = 0,
    ANISOTROPIC_GAUSSIAN = 1,
    UNIFORM_SPHERE = 2,
    HYPERSONIC_SPHERE = 3,
    SPHERICAL_SHELL = 4,
    LUNEBURG_LENS = 5,
    LINEAR_GRADIENT = 6
  };

  /// Values of GridType.
  enum GridTypes
  {
    IMAGE_DATA = 0,
    CURVILINEAR_MULTIBLOCK = 1,
    UNSTRUCTURED_TETRAHEDRA = 2,
    OVERSET_BOXES = 3,
    OVERSET_BOXES_BLANKED = 4,
    YIN_YANG_SHELL = 5,
    PLANAR_QUADS = 6,
    PLANAR_TRIANGLES = 7,
    AXISYMMETRIC_QUADS = 8,
    AXISYMMETRIC_TRIANGLES = 9
  };

  ///@{
  /**
   * The test object: GAUSSIAN (0), ANISOTROPIC_GAUSSIAN (1), UNIFORM_SPHERE
   * (2), HYPERSONIC_SPHERE (3), SPHERICAL_SHELL (4), LUNEBURG_LENS (5) or
   * LINEAR_GRADIENT (6); see the class description for the formulas. Default
   * GAUSSIAN. Values outside [0, 6] are clamped.
   */
  vtkSetClampMacro(ObjectType, int, GAUSSIAN, LINEAR_GRADIENT);
  vtkGetMacro(ObjectType, int);
  void SetObjectTypeToGaussian() { this->SetObjectType(GAUSSIAN); }
  void SetObjectTypeToAnisotropicGaussian() { this->SetObjectType(ANISOTROPIC_GAUSSIAN); }
  void SetObjectTypeToUniformSphere() { this->SetObjectType(UNIFORM_SPHERE); }
  void SetObjectTypeToHypersonicSphere() { this->SetObjectType(HYPERSONIC_SPHERE); }
  void SetObjectTypeToSphericalShell() { this->SetObjectType(SPHERICAL_SHELL); }
  void SetObjectTypeToLuneburgLens() { this->SetObjectType(LUNEBURG_LENS); }
  void SetObjectTypeToLinearGradient() { this->SetObjectType(LINEAR_GRADIENT); }
  ///@}

  ///@{
  /**
   * The grid kind: IMAGE_DATA (0), CURVILINEAR_MULTIBLOCK (1),
   * UNSTRUCTURED_TETRAHEDRA (2), OVERSET_BOXES (3), OVERSET_BOXES_BLANKED (4)
   * YIN_YANG_SHELL (5), PLANAR_QUADS (6), PLANAR_TRIANGLES (7), AXISYMMETRIC_QUADS (8)
   * or AXISYMMETRIC_TRIANGLES (9); see the class description. Default
   * CURVILINEAR_MULTIBLOCK. Values outside [0, 9] are clamped.
   */
  vtkSetClampMacro(GridType, int, IMAGE_DATA, AXISYMMETRIC_TRIANGLES);
  vtkGetMacro(GridType, int);
  void SetGridTypeToImageData() { this->SetGridType(IMAGE_DATA); }
  void SetGridTypeToCurvilinearMultiblock() { this->SetGridType(CURVILINEAR_MULTIBLOCK); }
  void SetGridTypeToUnstructuredTetrahedra() { this->SetGridType(UNSTRUCTURED_TETRAHEDRA); }
  void SetGridTypeToOversetBoxes() { this->SetGridType(OVERSET_BOXES); }
  void SetGridTypeToOversetBoxesBlanked() { this->SetGridType(OVERSET_BOXES_BLANKED); }
  void SetGridTypeToYinYangShell() { this->SetGridType(YIN_YANG_SHELL); }
  void SetGridTypeToPlanarQuads() { this->SetGridType(PLANAR_QUADS); }
  void SetGridTypeToPlanarTriangles() { this->SetGridType(PLANAR_TRIANGLES); }
  void SetGridTypeToAxisymmetricQuads() { this->SetGridType(AXISYMMETRIC_QUADS); }
  void SetGridTypeToAxisymmetricTriangles() { this->SetGridType(AXISYMMETRIC_TRIANGLES); }
  ///@}

  ///@{
  /**
   * The box covered by the grid, (xmin, xmax, ymin, ymax, zmin, zmax), in
   * the length unit of the data set. Default (-1, 1, -1, 1, -1, 1).
   * Each max must be greater than its min (else RequestData fails). For the
   * overset kinds, the coarse box. Ignored for the Yin-Yang Shell.
   */
  vtkSetVector6Macro(Bounds, double);
  vtkGetVector6Macro(Bounds, double);
  ///@}

  ///@{
  /**
   * The fine box of the Overset Boxes and Overset Boxes (Blanked) grids,
   * (xmin, xmax, ymin, ymax, zmin, zmax), in the length unit. Default
   * (-0.45, 0.45, -0.45, 0.45, -0.45, 0.45). Each max must be greater than
   * its min, and the box must lie strictly inside Bounds (Bounds min <
   * FineBoxBounds min and FineBoxBounds max < Bounds max on every axis),
   * else RequestData fails for those kinds. Ignored for the other kinds.
   */
  vtkSetVector6Macro(FineBoxBounds, double);
  vtkGetVector6Macro(FineBoxBounds, double);
  ///@}

  ///@{
  /**
   * Number of points along x, y and z over the whole domain (all blocks
   * together, interface points counted once). Default (80, 80, 80).
   * For the overset kinds, the points of each box (fine and coarse alike);
   * for the Yin-Yang Shell, the points of each patch along longitude,
   * latitude and radius. Each must be >= 2 and the product at most 2^31,
   * else RequestData fails.
   */
  vtkSetVector3Macro(Dimensions, int);
  vtkGetVector3Macro(Dimensions, int);
  ///@}

  ///@{
  /**
   * Number of vtkStructuredGrid blocks along x, y and z for the
   * Curvilinear Multiblock grid (ignored for the other kinds).
   * Default (2, 2, 1). Each is clamped at use to [1, cells along that axis]
   * (cells = Dimensions - 1); the stored value is left as given.
   */
  vtkSetVector3Macro(BlockDivisions, int);
  vtkGetVector3Macro(BlockDivisions, int);
  ///@}

  ///@{
  /**
   * Amplitude a of the interior warp of the lattice, as a fraction of the
   * half edge length (dimensionless). Default 0.08, range [0, 0.5] (clamped).
   * All cells are positively oriented up to about 0.3 (the continuous map
   * folds at a ~ 0.318). 0 gives the plain lattice. Applied to each box of
   * the overset kinds relative to that box. Ignored for Image Data and the
   * Yin-Yang Shell.
   */
  vtkSetClampMacro(WarpAmplitude, double, 0.0, 0.5);
  vtkGetMacro(WarpAmplitude, double);
  ///@}

  ///@{
  /**
   * Peak density excess A of the object (density unit), added to
   * BackgroundDensity. Default 0.5. Any real value (negative gives a
   * density deficit). Unused for the Hypersonic Sphere.
   */
  vtkSetMacro(Amplitude, double);
  vtkGetMacro(Amplitude, double);
  ///@}

  ///@{
  /**
   * Density away from the object (density unit). Default 1.0. Any real value,
   * except for the Hypersonic Sphere, where it is the free-stream density
   * rho_inf (upstream of the shock and inside the body) and must be > 0.
   */
  vtkSetMacro(BackgroundDensity, double);
  vtkGetMacro(BackgroundDensity, double);
  ///@}

  ///@{
  /**
   * Centre c of the object (length unit), the sphere centre for the
   * Hypersonic Sphere, and the centre of the Yin-Yang Shell grid. Default
   * (0, 0, 0). Any point; it need not lie inside Bounds.
   */
  vtkSetVector3Macro(Center, double);
  vtkGetVector3Macro(Center, double);
  ///@}

  ///@{
  /**
   * Gaussian width sigma (ObjectType Gaussian) or sphere radius R
   * (ObjectTypes Uniform Sphere and Hypersonic Sphere), in the length unit.
   * Default 0.3. Must be > 0 (else RequestData fails). Unused (and not
   * checked) for the anisotropic Gaussian and the Spherical Shell.
   */
  vtkSetMacro(Width, double);
  vtkGetMacro(Width, double);
  ///@}

  ///@{
  /**
   * Widths (sigma_x, sigma_y, sigma_z) of the anisotropic Gaussian, in the
   * length unit. Default (0.3, 0.2, 0.15). Each must be > 0 (else
   * RequestData fails). Used only for ObjectType Anisotropic Gaussian.
   */
  vtkSetVector3Macro(Widths, double);
  vtkGetVector3Macro(Widths, double);
  ///@}

  ///@{
  /**
   * Inner and outer radius (r_i, r_o) of the Spherical Shell object and of
   * the Yin-Yang Shell grid, about Center, in the length unit. Default
   * (0.5, 1.0). Both must be finite with 0 <= r_i < r_o (and r_o^2 - r_i^2 a
   * finite, non-zero double), else RequestData fails for that object or
   * grid. Ignored otherwise.
   */
  vtkSetVector2Macro(ShellRadii, double);
  vtkGetVector2Macro(ShellRadii, double);
  ///@}

  ///@{
  /**
   * Free-stream Mach number M of the Hypersonic Sphere (dimensionless).
   * Default 15. Must be > 1 (else RequestData fails); Billig's correlations
   * were fitted to supersonic and hypersonic data and grow without bound as
   * M -> 1 (Rc/R = 1.143 exp(0.54 / (M - 1)^1.2)). Used only for the
   * Hypersonic Sphere.
   */
  vtkSetMacro(MachNumber, double);
  vtkGetMacro(MachNumber, double);
  ///@}

  ///@{
  /**
   * Ratio of specific heats gamma of the gas, for the Rankine-Hugoniot
   * density jumps of the Hypersonic Sphere (dimensionless). Default 1.4.
   * Must be in (1, 5/3] (else RequestData fails; up to 5/3 + 1e-6 is
   * accepted, for rounded input such as 1.666667). Billig's shock shape does
   * not depend on it (it was fitted to gamma = 1.4 data). Used only for the
   * Hypersonic Sphere.
   */
  vtkSetMacro(SpecificHeatRatio, double);
  vtkGetMacro(SpecificHeatRatio, double);
  ///@}

  ///@{
  /**
   * Direction of the free-stream velocity of the Hypersonic Sphere (any
   * length, normalised at use; the bow shock stands upstream, on the side of
   * -FlowDirection). Default (1, 0, 0). Must be non-zero and finite (else
   * RequestData fails). Used only for the Hypersonic Sphere.
   */
  vtkSetVector3Macro(FlowDirection, double);
  vtkGetVector3Macro(FlowDirection, double);
  ///@}

  /**
   * The density the source writes at position x with the current settings:
   * BackgroundDensity + excess(x). Useful to build reference values.
   * For the Hypersonic Sphere with parameters RequestData would reject, NaN.
   */
  double EvaluateDensity(const double x[3]) const;

  /**
   * Position of lattice point (i, j, k), 0 <= i < Dimensions[0] etc., of the
   * warped lattice over Bounds used by the Curvilinear Multiblock and
   * Unstructured Tetrahedra grids and the coarse box of the overset kinds,
   * with the current settings (bitwise the value the
   * source writes). Indices outside the lattice are not checked.
   */
  void EvaluateLatticePoint(int i, int j, int k, double x[3]) const;

protected:
  vtkFlowImagingPhantom();
  ~vtkFlowImagingPhantom() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int ObjectType = GAUSSIAN;
  int GridType = CURVILINEAR_MULTIBLOCK;
  double Bounds[6] = { -1.0, 1.0, -1.0, 1.0, -1.0, 1.0 };
  int Dimensions[3] = { 80, 80, 80 };
  int BlockDivisions[3] = { 2, 2, 1 };
  double WarpAmplitude = 0.08;
  double Amplitude = 0.5;
  double BackgroundDensity = 1.0;
  double Center[3] = { 0.0, 0.0, 0.0 };
  double Width = 0.3;
  double Widths[3] = { 0.3, 0.2, 0.15 };
  double FineBoxBounds[6] = { -0.45, 0.45, -0.45, 0.45, -0.45, 0.45 };
  double ShellRadii[2] = { 0.5, 1.0 };
  double MachNumber = 15.0;
  double SpecificHeatRatio = 1.4;
  double FlowDirection[3] = { 1.0, 0.0, 0.0 };

private:
  vtkFlowImagingPhantom(const vtkFlowImagingPhantom&) = delete;
  void operator=(const vtkFlowImagingPhantom&) = delete;

  // Checks the parameters; reports with vtkErrorMacro and returns false if
  // they cannot produce a grid.
  bool CheckParameters();
  // Its parts: Dimensions and Bounds; FineBoxBounds of the overset kinds;
  // ShellRadii, Widths and Width of the objects that use them; the Hypersonic
  // Sphere's flow parameters.
  bool CheckLattice();
  bool CheckFineBox();
  bool CheckObject();
  bool CheckHypersonicSphere();
};

#endif
