/**
 * @class   flowimaging_vtk::OutputImage
 * @brief   writes vtkFlowImagingFilter's output image: the geometry, point arrays averaged
 *          from the super-sampled ray grid to pixels, and the field data.
 *
 * VTK-side helper of vtkFlowImagingFilter; not wrapped. Point (i, j) of the nx x ny image
 * is pixel (i, j), the average of its k x k rays (the detector averages intensity); the
 * ray grid is (k nx) x (k ny), ray (a, b) at b (k nx) + a. Field data: one tuple per
 * array, counts as doubles (exact up to 2^53).
 *
 * Parallel: only the rank that holds the image (rank 0) gets pixels; the others get an
 * empty extent with the same arrays (no tuples) and the same field data, so that every
 * rank emits the same arrays. No communication, except in AddDisplayRange (a collective).
 */
#ifndef vtkFlowImagingOutput_h
#define vtkFlowImagingOutput_h

#include "HugePages.h"
#include "Optics.h"

#include <initializer_list>
#include <string>
#include <vector>

class vtkFieldData;
class vtkImageData;

namespace flowimaging_vtk
{

class OutputImage
{
public:
  /// `output` gets nx x ny pixels of k x k rays each when `holdsImage`, else none.
  OutputImage(vtkImageData* output, int nx, int ny, int k, bool holdsImage);

  /// Extent, and the spacing and origin of a width x height image centred on (0, 0).
  void SetGeometry(double width, double height) const;

  /// A point array of the pixel averages of `components` (ray-grid arrays, one per
  /// component); the active scalars when `scalars`.
  void AddPointArray(const char* name, std::initializer_list<const flowimaging::HugeVector<double>*> components,
    bool scalars = false) const;
  /// The same for one component, where the pixels are the rays (k = 1) the array takes
  /// the ray grid's own block, and `image` is left empty (no copy: the output holds the
  /// memory the image was made in); otherwise as AddPointArray.
  void AdoptPointArray(const char* name, flowimaging::HugeVector<double>& image, bool scalars = false) const;

private:
  vtkImageData* Output;
  int Nx, Ny, K;
  bool HoldsImage;
};

///@{
/// One field-data array of one tuple (counts too go in as doubles).
void AddString(vtkFieldData* fd, const char* name, const std::string& value);
void AddDoubles(vtkFieldData* fd, const char* name, const double* values, int n);
void AddDouble(vtkFieldData* fd, const char* name, double value);
///@}

class Parallel;

/// The field data "DisplayRange" (2 components, [lo, hi]): flowimaging::DisplayRange of
/// the output's point array "Intensity" in `mode` and `scale`. Computed where the image is
/// (the ranks without pixels contribute nothing) and shared with a max all-reduce, so that
/// every rank emits the same values. A collective: every rank calls it, after the
/// Intensity array is added.
void AddDisplayRange(vtkImageData* output, const Parallel& par, flowimaging::OpticalMode mode,
  flowimaging::IntensityScale scale);

} // namespace flowimaging_vtk
#endif
