// AxisymmetricIntegration: the whole image of an axisymmetric scene (SceneModel
// 'Axisymmetric', Documentation/physics.md section 11): every ray integrated exactly
// through the solids of revolution of the meridian triangles (RevolvedChords). VTK-free.
//
// Phases, each callable on disjoint ranges from several threads:
//   1. Footprints: every triangle's pixel rectangle, the image-plane box of the cylinder
//      x in [XMin, XMax], r <= RMax about the axis that holds its ring; triangles whose
//      field is zero add nothing and get none.
//   2. Bands: the image is cut into bands of rows; a band integrates, pixel by pixel, the
//      triangles whose footprints reach it, in increasing triangle order. Within a row a
//      triangle takes only the rays that can meet its ring (RowSpans): those passing
//      within RMax of the axis while inside x in [XMin, XMax], less (oblique views) those
//      through the ring's hole, which stay below RMin there. Seen obliquely a ring
//      projects to a thin elliptical band, far smaller than its footprint. In a side view
//      with the axis along the rows, a column's rays share Xc: each triangle's segment of
//      the line x = Xc (SideViewSegment) is found once per column, with the same bits. Bands do not
//      overlap, so threads write disjoint pixels, and every pixel sums its triangles in the
//      same order whatever the number of threads: the image is bitwise the same.
//   Column profiles (PrepareColumns): a side view across the axis with the axis along the
//      image's rows, exactly, has one line x = Xc per column. The field is integrated per
//      column from its triangles' segments of that line, summed by parts at the segments'
//      ends (one square root, and where the slope changes one log, per end and ray, in
//      loops that vectorise), each distinct rho once: rays mirrored through an image
//      centred on the axis share their bits (the pixel coordinates are odd about the
//      centre). Columns are disjoint, in a fixed order: the same bits for any threads.
// With gradients (SetGradients) every ray also integrates the revolved gradient field's
// deflections or Laplacian over the same pieces, in the same order (with column profiles,
// in their summed form).
#ifndef flowimaging_AxisymmetricIntegration_h
#define flowimaging_AxisymmetricIntegration_h

#include "ImagePlane.h"
#include "RevolvedChords.h"

#include <cstdint>
#include <vector>

namespace flowimaging
{

class AxisymmetricIntegrator
{
public:
  /// The rays of `plane`, the axis through `axisOrigin` along the unit `axisDirection`
  /// (not parallel to the view direction), and this rank's triangles (kept by reference).
  AxisymmetricIntegrator(const ImagePlane& plane, const double axisOrigin[3],
    const double axisDirection[3], const std::vector<RevolvedTriangle>& triangles);

  /// Field-space derivatives (physics.md section 11): `gradients` (kept by reference), one
  /// per triangle, integrated with the field, for the deflections along the image's right
  /// and up axes (two more quantities per ray) or the Laplacian across the rays (one more).
  /// Before ComputeFootprints. Null: the field alone.
  void SetGradients(const std::vector<RevolvedGradient>* gradients, bool laplacian);

  /// The quantities per ray: 1 (the field), 3 (with the deflections) or 2 (with the
  /// Laplacian); IntegrateBands' sums hold them pixel after pixel.
  int GetNumberOfQuantities() const { return this->Quantities; }

  /// Phase 1 for triangles [begin, end).
  void ComputeFootprints(std::int64_t begin, std::int64_t end);

  /// After phase 1, on one thread: whether the image is a side view whose columns each
  /// share one line x = Xc (the view across the axis, the axis along the image's rows,
  /// exactly: d . a = 0 and no world component of both the axis and the image's up vector);
  /// then phase 2 integrates whole columns by their profiles (see IntegrateBands), over
  /// the triangles each column meets, listed here: the field and its derivatives. Without
  /// this call phase 2 takes bands of rows.
  void PrepareColumns();
  bool IntegratesColumns() const { return this->SideColumns; }

  /// Rows per band (columns per unit of the column profiles) and the number of units of
  /// phase 2: bands of rows, or units of columns with PrepareColumns' profiles.
  static constexpr int kRowsPerBand = 4;
  int GetNumberOfBands() const
  {
    return this->SideColumns ? this->ColumnUnits()
                             : (this->Plane.GetNy() + kRowsPerBand - 1) / kRowsPerBand;
  }

  /// Phase 2 for units [begin, end): adds every ray's integrals to sums[(j nx + i) nq + q],
  /// nq = GetNumberOfQuantities() (q = 0 the field's, then the derivatives').
  /// Column profiles (PrepareColumns): along the column's line x = Xc each triangle's
  /// segment [r_lo, r_hi] carries f = alpha + beta r, and a ray at distance rho from the
  /// axis integrates 2 / K times the sum over the segments' ends r_e > rho of
  ///   u_e P_e + rho^2 Q_e ln((u_e + r_e) / rho),   u_e = sqrt(r_e^2 - rho^2),
  /// P_e and Q_e the sums over the ends at r_e of +-(alpha + beta r_e / 2) and +-beta / 2
  /// (+ at a segment's upper end, - at its lower one): the closed form of SideViewIntegral
  /// summed by parts, so that each end costs a ray one square root and (where beta
  /// changes) one log, shared by the segments that meet there, and rays of equal rho are
  /// integrated once. The derivatives likewise, from the primitives of their moments
  /// (the Laplacian's also an atan per end and ray). The same integrals as the bands' to
  /// rounding (not the same bits); the field's bits do not depend on the gradients.
  void IntegrateBands(int begin, int end, double* sums) const;

  /// Triangles with a footprint (used) and without one (zero field, or outside the image).
  std::int64_t GetTrianglesUsed() const;
  std::int64_t GetNumberOfTriangles() const { return std::int64_t(this->Triangles.size()); }

  /// The ray of pixel (i, j) in the axis frame (false: parallel to the axis).
  bool PixelRay(int i, int j, AxisRay& ray) const;

  /// Along row j the rays are affine in s: the signed distance of the ray's line from the
  /// axis, sigma(s) = Sigma0 + Sigma1 s (Rho = |sigma|), and the axial position of its
  /// closest approach, x_c(s) = Xi0 + Xi1 s.
  struct RowFrame
  {
    double Sigma0 = 0, Sigma1 = 0, Xi0 = 0, Xi1 = 0;
  };
  RowFrame MakeRowFrame(int j) const;

  /// The columns of row j whose rays can meet the ring of `tri`: up to two ranges
  /// [first, last] (inclusive; first > last: none), a superset of the rays that do.
  int RowSpans(const RowFrame& row, const RevolvedTriangle& tri, int spans[4]) const;

private:
  const ImagePlane& Plane;
  double AxisOrigin[3], AxisDirection[3];
  const std::vector<RevolvedTriangle>& Triangles;
  const std::vector<RevolvedGradient>* Gradients = nullptr;
  GradientView View;
  int Quantities = 1;
  // Per triangle: first and last column and row (i0 > i1: none).
  std::vector<std::int32_t> Footprints;
  // Column profiles (PrepareColumns): the triangles of column i are
  // ColumnTriangles[ColumnStart[i] .. ColumnStart[i + 1]), in increasing order.
  bool SideColumns = false;
  std::vector<std::int64_t> ColumnStart, ColumnTriangles;
  int ColumnUnits() const { return (this->Plane.GetNx() + kRowsPerBand - 1) / kRowsPerBand; }
  void IntegrateColumns(int begin, int end, double* sums) const;
  void IntegrateRows(int begin, int end, double* sums) const; // bands of rows
  // The view in the axis frame: Dx = d . a, K2 = |d_perp|^2, G = K / |Dx| (infinite in a
  // side view).
  double Dx = 0.0, K2 = 1.0, G = 0.0;
};

} // namespace flowimaging
#endif
