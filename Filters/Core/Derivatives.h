// Derivatives: point-gradient reconstruction in the field, and derivative stencils on the
// image (Documentation/physics.md sections 3 and 5). VTK-free.
//
// Two routes give the deflection and the Laplacian of the OPD:
//  * image space: differentiate the projected OPD image (cheap; its second differences see
//    the kinks of the piecewise-linear field when pixels are finer than projected cells);
//  * field space (the paper's route): reconstruct smooth point gradients of n in the
//    field, and integrate them along the rays exactly like n itself.
#ifndef flowimaging_Derivatives_h
#define flowimaging_Derivatives_h

#include <cstddef>
#include <cstdint>
#include <vector>

namespace flowimaging
{

/// Gradient of a point field on a structured block of dims[0] x dims[1] x dims[2] points
/// (point index i + nx (j + ny k)), in the coordinates of `points` (3 per point).
/// f = values[p * stride + offset]; grad receives 3 values per point, written at
/// grad[p * gradStride + gradOffset + 0..2].
/// Method: second-order central differences in index space (second-order one-sided at the
/// block faces, first-order where a direction has only two points) and the chain rule,
/// grad f = J^-T (f_xi, f_eta, f_zeta) with J the columns (x_xi, x_eta, x_zeta).
/// Points whose Jacobian is singular (collapsed cells) get a zero gradient.
/// `pointUsable` (optional, one flag per point): stencils use only points flagged non-zero
/// (points of blanked cells only hold no data), going one-sided next to a hole.
/// `order` 4: fourth-order differences instead (five-point stencils, central inside,
/// one-sided at the block faces; the second-order ones where fewer than five consecutive
/// usable points hold the point, and at the points flagged in `secondOrder` (optional, one
/// per point: next to a jump, where high-order stencils overshoot)), exact for quartic
/// fields on affine grids.
/// Returns the number of points with a singular Jacobian. Requires every dims[k] >= 2.
std::int64_t StructuredGradient(const int dims[3], const double* points, const double* values,
  int stride, int offset, double* grad, int gradStride, int gradOffset,
  const std::uint8_t* pointUsable = nullptr, int order = 2,
  const std::uint8_t* secondOrder = nullptr);

/// Point neighbours (points sharing a cell), as CSR lists, for UnstructuredGradient.
/// Cells are given by offsets (numberOfCells + 1) into connectivity.
void BuildPointNeighbors(std::int64_t numberOfPoints, std::int64_t numberOfCells,
  const std::int64_t* offsets, const std::int64_t* connectivity,
  std::vector<std::int64_t>& neighborOffsets, std::vector<std::int64_t>& neighbors);

/// Cells within `layers` layers of the boundary of an explicit mesh (kinds as CellKind,
/// i.e. VTK's linear 3-D cell types): layer 1 are the cells with a point on a boundary face
/// (a face used by one cell only), layer k + 1 the cells with a point of layer k. These are
/// the cells a neighbouring block or rank needs so that least-squares gradients applied
/// `layers` times see across the boundary. Returns cell ids in increasing order.
std::vector<std::int64_t> BoundaryLayerCells(std::int64_t numberOfPoints,
  std::int64_t numberOfCells, const std::int64_t* offsets, const std::int64_t* connectivity,
  const std::uint8_t* kinds, int layers);

/// Gradient by weighted linear least squares over the point's neighbours (weights
/// 1/|dx|^2): exact for linear fields, second order on symmetric stencils. Points with a
/// rank-deficient neighbourhood get a zero gradient; returns their number. Same value and
/// output layout as StructuredGradient.
std::int64_t UnstructuredGradient(std::int64_t numberOfPoints, const double* points,
  const double* values, int stride, int offset, const std::int64_t* neighborOffsets,
  const std::int64_t* neighbors, double* grad, int gradStride, int gradOffset);

/// Gradient (df/dx, df/dr) of a field of the meridian half-plane of an axisymmetric
/// solution (x along the axis, r >= 0; Documentation/physics.md section 11) at the point
/// (x, r) of value f, by weighted linear least squares over its `count` neighbours
/// (x_k, r_k, f_k), 3 values each, weights 1/|dx|^2: UnstructuredGradient in 2-D, exact for
/// linear fields, second order on centrally symmetric stencils. On the axis (r = 0) the
/// solid of revolution is even in r: the neighbours count with their mirror images
/// (x_k, -r_k, f_k), which makes df/dr = 0 exactly and df/dx the least squares of the
/// x-differences alone (second order for a symmetric stencil in x, as the field's
/// d2f/dx dr vanishes on the axis). With `odd`, the field is odd in r (the radial component
/// of a gradient, 0 on the axis): on the axis the mirror images carry -f_k, which makes
/// df/dx = 0 and df/dr the least squares of the r-differences alone. Neighbours at the
/// point itself are ignored. False, with a zero gradient, for a rank-deficient
/// neighbourhood (relative determinant below 1e-13).
bool MeridianGradient(double x, double r, double f, const double* neighbours, std::size_t count,
  double gradient[2], bool odd = false);

/// Image-space derivatives of an nx x ny image (pixel (i, j) at j nx + i, pixel spacing
/// ds, dt): first derivatives by central differences (second-order one-sided at the
/// edges), Laplacian by the 5-point stencil (second-order one-sided at the edges).
/// Any output pointer may be null. Images of one pixel along an axis have zero
/// derivatives along it.
/// `strideS`, `strideT` (>= 1, pixels): the stencils' spacing, the derivative scale. With
/// pixels finer than the projected cells, the OPD image is piecewise smooth with kinks
/// at the cells' edges; differences over about one cell (stride = cell / pixel) measure
/// the field's derivative instead of the kinks'. Where a stride does not fit inside the
/// image (within stride of its edges), the pixel stencils above are used.
void ImageDerivatives(int nx, int ny, double ds, double dt, const double* image,
  double* dImageDs, double* dImageDt, double* laplacian, int strideS = 1, int strideT = 1);

/// ImageDerivatives on the rows [rowBegin, rowEnd) of the image only, 0 <= rowBegin <=
/// rowEnd <= ny (the same values): output row j at (j - rowBegin) nx, so a band of rows
/// needs a buffer of its own size only.
void ImageDerivativeRows(int nx, int ny, double ds, double dt, const double* image,
  int rowBegin, int rowEnd, double* dImageDs, double* dImageDt, double* laplacian,
  int strideS = 1, int strideT = 1);

} // namespace flowimaging
#endif
