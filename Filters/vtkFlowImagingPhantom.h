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
 * the validation objects of physics.md section 8, whose line integrals are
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
 *
 * The warp. With normalised lattice coordinates xi, eta, zeta in [0, 1] and
 * edge lengths Lx, Ly, Lz of Bounds, a lattice point is displaced by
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
 * source warns that cells may be inverted.
 *
 * Points are stored as double. Blocks are named "Block 0", "Block 1", ... via
 * vtkCompositeDataSet::NAME(). All lengths (Bounds, Center, Width, Widths)
 * share one length unit, whatever unit Bounds is given in; densities share
 * one density unit (e.g. kg/m^3 for the imaging filter's physical scale).
 *
 * Parallel. The source handles piece requests (each MPI rank of pvbatch or
 * pvserver asks for its own piece), so every cell is produced by exactly one
 * rank and the imaging result does not depend on the number of ranks. For
 * the Curvilinear Multiblock kind, rank p of P holds the blocks
 * [p*N/P, (p+1)*N/P) of the N blocks; the others are null on that rank (the
 * multiblock structure and block names are the same on all ranks). For Image
 * Data and Unstructured Tetrahedra, the single block is cut into P slabs of
 * cells along the axis with the most cells (ties: the later axis), rank p
 * holding slab p (an empty dataset where there are more ranks than cells);
 * the image slabs keep global extents. No ghost cells are produced.
 *
 * Invalid parameters (any Dimensions < 2, more than 2^31 points, empty or
 * inverted Bounds, Width or a Widths component <= 0; for the Hypersonic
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
    HYPERSONIC_SPHERE = 3
  };

  /// Values of GridType.
  enum GridTypes
  {
    IMAGE_DATA = 0,
    CURVILINEAR_MULTIBLOCK = 1,
    UNSTRUCTURED_TETRAHEDRA = 2
  };

  ///@{
  /**
   * The test object: GAUSSIAN (0), ANISOTROPIC_GAUSSIAN (1), UNIFORM_SPHERE
   * (2) or HYPERSONIC_SPHERE (3); see the class description for the
   * formulas. Default GAUSSIAN. Values outside [0, 3] are clamped.
   */
  vtkSetClampMacro(ObjectType, int, GAUSSIAN, HYPERSONIC_SPHERE);
  vtkGetMacro(ObjectType, int);
  void SetObjectTypeToGaussian() { this->SetObjectType(GAUSSIAN); }
  void SetObjectTypeToAnisotropicGaussian() { this->SetObjectType(ANISOTROPIC_GAUSSIAN); }
  void SetObjectTypeToUniformSphere() { this->SetObjectType(UNIFORM_SPHERE); }
  void SetObjectTypeToHypersonicSphere() { this->SetObjectType(HYPERSONIC_SPHERE); }
  ///@}

  ///@{
  /**
   * The grid kind: IMAGE_DATA (0), CURVILINEAR_MULTIBLOCK (1) or
   * UNSTRUCTURED_TETRAHEDRA (2); see the class description.
   * Default CURVILINEAR_MULTIBLOCK. Values outside [0, 2] are clamped.
   */
  vtkSetClampMacro(GridType, int, IMAGE_DATA, UNSTRUCTURED_TETRAHEDRA);
  vtkGetMacro(GridType, int);
  void SetGridTypeToImageData() { this->SetGridType(IMAGE_DATA); }
  void SetGridTypeToCurvilinearMultiblock() { this->SetGridType(CURVILINEAR_MULTIBLOCK); }
  void SetGridTypeToUnstructuredTetrahedra() { this->SetGridType(UNSTRUCTURED_TETRAHEDRA); }
  ///@}

  ///@{
  /**
   * The box covered by the grid, (xmin, xmax, ymin, ymax, zmin, zmax), in
   * the length unit of the data set. Default (-1, 1, -1, 1, -1, 1).
   * Each max must be greater than its min (else RequestData fails).
   */
  vtkSetVector6Macro(Bounds, double);
  vtkGetVector6Macro(Bounds, double);
  ///@}

  ///@{
  /**
   * Number of points along x, y and z over the whole domain (all blocks
   * together, interface points counted once). Default (80, 80, 80).
   * Each must be >= 2 and the product at most 2^31, else RequestData fails.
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
   * folds at a ~ 0.318). 0 gives the plain lattice. Ignored for Image Data.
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
   * Hypersonic Sphere. Default (0, 0, 0). Any point; it need not lie inside
   * Bounds.
   */
  vtkSetVector3Macro(Center, double);
  vtkGetVector3Macro(Center, double);
  ///@}

  ///@{
  /**
   * Gaussian width sigma (ObjectType Gaussian) or sphere radius R
   * (ObjectTypes Uniform Sphere and Hypersonic Sphere), in the length unit.
   * Default 0.3. Must be > 0 (else RequestData fails). Unused for the
   * anisotropic Gaussian.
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
   * warped lattice used by the Curvilinear Multiblock and Unstructured
   * Tetrahedra grids, with the current settings (bitwise the value the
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
  double MachNumber = 15.0;
  double SpecificHeatRatio = 1.4;
  double FlowDirection[3] = { 1.0, 0.0, 0.0 };

private:
  vtkFlowImagingPhantom(const vtkFlowImagingPhantom&) = delete;
  void operator=(const vtkFlowImagingPhantom&) = delete;

  // Checks the parameters; reports with vtkErrorMacro and returns false if
  // they cannot produce a grid.
  bool CheckParameters();
};

#endif
