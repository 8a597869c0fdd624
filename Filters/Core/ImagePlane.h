// ImagePlane: the view basis (d, u, v), the image centre c, and the pixel <-> plane
// coordinate maps of Documentation/physics.md section 1. VTK-free.
#ifndef flowimaging_ImagePlane_h
#define flowimaging_ImagePlane_h

#include <string>

namespace flowimaging
{

/// Parallel-projection image plane.
///
/// d = normalised view direction (camera direction of projection), v = view-up made
/// orthogonal to d and normalised, u = d x v (screen right). A world point x has view
/// coordinates s = (x - c).u, t = (x - c).v, z = (x - c).d; rays are the lines of
/// constant (s, t), travelled towards +z. Pixel (i, j) of an nx x ny image of physical
/// size W x H is the ray through s = -W/2 + (i + 1/2) W/nx, t = -H/2 + (j + 1/2) H/ny.
class ImagePlane
{
public:
  /// Build the basis. Fails (returns false, sets *error) when d is zero or not finite,
  /// when up is zero or parallel to d (|sin angle| < 1e-9), or when c is not finite.
  bool SetView(const double direction[3], const double up[3], const double center[3],
    std::string* error);

  /// Set the physical size (W, H > 0, same length unit as the data) and the pixel
  /// counts (nx, ny >= 1). Fails on non-positive or non-finite values.
  bool SetImage(double width, double height, int nx, int ny, std::string* error);

  /// View coordinates (s, t, z) of world point x.
  void ToView(const double x[3], double stz[3]) const
  {
    const double dx = x[0] - this->C[0], dy = x[1] - this->C[1], dz = x[2] - this->C[2];
    stz[0] = dx * this->U[0] + dy * this->U[1] + dz * this->U[2];
    stz[1] = dx * this->V[0] + dy * this->V[1] + dz * this->V[2];
    stz[2] = dx * this->D[0] + dy * this->D[1] + dz * this->D[2];
  }

  /// Plane coordinate s of pixel column i (0-based), t of pixel row j.
  double PixelS(int i) const { return -0.5 * this->Width + (i + 0.5) * this->Width / this->Nx; }
  double PixelT(int j) const { return -0.5 * this->Height + (j + 0.5) * this->Height / this->Ny; }
  double PixelWidth() const { return this->Width / this->Nx; }
  double PixelHeight() const { return this->Height / this->Ny; }

  /// Continuous pixel index of plane coordinate s (PixelS(i) maps back to i).
  /// (Within a few ulps: multiplied by the pixels per unit length kept by SetImage, not
  /// divided, since the integrator calls these for every row of every tetrahedron.)
  double ColumnOf(double s) const { return (s + 0.5 * this->Width) * this->ColumnsPerLength - 0.5; }
  double RowOf(double t) const { return (t + 0.5 * this->Height) * this->RowsPerLength - 0.5; }

  /// Smallest centred W x H (W = 2 max|s|, H = 2 max|t|) that holds the projection of
  /// the axis-aligned box bounds = (xmin, xmax, ymin, ymax, zmin, zmax).
  void FitBounds(const double bounds[6], double* width, double* height) const;

  const double* Direction() const { return this->D; }
  const double* Up() const { return this->V; }
  const double* Right() const { return this->U; }
  const double* Center() const { return this->C; }
  double GetWidth() const { return this->Width; }
  double GetHeight() const { return this->Height; }
  int GetNx() const { return this->Nx; }
  int GetNy() const { return this->Ny; }

private:
  double D[3] = { 0, 0, -1 };
  double U[3] = { 1, 0, 0 };
  double V[3] = { 0, 1, 0 };
  double C[3] = { 0, 0, 0 };
  double Width = 1.0;
  double Height = 1.0;
  int Nx = 1;
  int Ny = 1;
  double ColumnsPerLength = 1.0; // Nx / Width
  double RowsPerLength = 1.0;    // Ny / Height
};

} // namespace flowimaging
#endif
