/**
 * @file    vtkFlowImagingBackground.h
 * @brief   the picture of a BOS background read from an image file, as the luminance
 *          the core's BackgroundImage samples (Documentation/physics.md section 13).
 *
 * VTK-side helper of vtkFlowImagingFilter; not wrapped. The file is read by the reader
 * that VTK's vtkImageReader2Factory finds for it (PNG, JPEG, TIFF, BMP, PNM and the other
 * 2-D formats VTK reads); its pixels become one brightness each in [0, 1]:
 *  - integer pixels are divided by their type's largest value (255 for 8 bits, 65535 for
 *    16), floating-point ones taken as they are; then clamped to [0, 1];
 *  - one or two components (grey, grey + alpha): the grey value; three or four (RGB,
 *    RGBA): the Rec. 709 luminance 0.2126 R + 0.7152 G + 0.0722 B of the core's
 *    Luminance (Filters/Core/Optics.h); alpha is ignored; the values are used as they are
 *    stored (no gamma decoding).
 * Row 0 is the picture's bottom row, as VTK's readers give it; pixels are taken square.
 * A PNG file's chunks (lengths, CRCs, IHDR to IEND) are checked before VTK's reader
 * reads it: that reader does not survive a file that ends early. Other formats rely on
 * their readers' errors (a PNM file that ends early only makes VTK warn: its missing rows
 * are read as they come).
 */
#ifndef vtkFlowImagingBackground_h
#define vtkFlowImagingBackground_h

#include <string>
#include <vector>

namespace flowimaging_vtk
{

/// A picture: Width x Height brightness values, pixel (i, j) at j * Width + i, row 0 at the
/// bottom; the file it was read from, and that file's modification time and size when read.
struct BackgroundPicture
{
  int Width = 0, Height = 0;
  std::vector<double> Luminance;
  std::string File;
  long long FileTime = 0;
  long long FileSize = -1;

  bool Empty() const { return this->Luminance.empty(); }
  void Clear() { *this = BackgroundPicture(); }
};

/// Reads `file` into `picture` (which keeps its contents when the same file, unchanged
/// since it was read, is asked for again). False with a message that names the file and
/// the problem (missing, a directory, not an image VTK reads, a damaged or truncated PNG,
/// the reader's errors, no pixels, a volume of several slices, more than 4 components);
/// the picture is then empty.
bool ReadBackgroundPicture(const std::string& file, BackgroundPicture& picture, std::string* error);

} // namespace flowimaging_vtk
#endif
