#include "ImagePlane.h"

#include <cmath>

namespace flowimaging
{
namespace
{
double Dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
bool Finite3(const double a[3])
{
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}
}

bool ImagePlane::SetView(
  const double direction[3], const double up[3], const double center[3], std::string* error)
{
  if (!Finite3(direction) || !Finite3(up) || !Finite3(center))
  {
    if (error)
      *error = "view direction, view up and image centre must be finite";
    return false;
  }
  const double dn = std::sqrt(Dot(direction, direction));
  const double un = std::sqrt(Dot(up, up));
  if (!(dn > 0.0) || !(un > 0.0))
  {
    if (error)
      *error = "view direction and view up must be non-zero vectors";
    return false;
  }
  double d[3] = { direction[0] / dn, direction[1] / dn, direction[2] / dn };
  double w[3] = { up[0] / un, up[1] / un, up[2] / un };
  // Gram-Schmidt: v = w - (w.d) d. |v| = sin(angle(up, d)).
  const double wd = Dot(w, d);
  double v[3] = { w[0] - wd * d[0], w[1] - wd * d[1], w[2] - wd * d[2] };
  const double vn = std::sqrt(Dot(v, v));
  // Below this sine the up vector does not define a screen orientation to working
  // precision (an up vector within 1e-9 rad of the view direction).
  constexpr double minSine = 1e-9;
  if (!(vn > minSine))
  {
    if (error)
      *error = "view up is parallel to the view direction; choose an up vector across the view";
    return false;
  }
  for (int k = 0; k < 3; ++k)
  {
    this->D[k] = d[k];
    this->V[k] = v[k] / vn;
    this->C[k] = center[k];
  }
  // u = d x v (screen right).
  this->U[0] = this->D[1] * this->V[2] - this->D[2] * this->V[1];
  this->U[1] = this->D[2] * this->V[0] - this->D[0] * this->V[2];
  this->U[2] = this->D[0] * this->V[1] - this->D[1] * this->V[0];
  return true;
}

bool ImagePlane::SetImage(double width, double height, int nx, int ny, std::string* error)
{
  if (!(width > 0.0) || !(height > 0.0) || !std::isfinite(width) || !std::isfinite(height))
  {
    if (error)
      *error = "image size must be positive and finite";
    return false;
  }
  if (nx < 1 || ny < 1)
  {
    if (error)
      *error = "resolution must be at least 1 x 1";
    return false;
  }
  this->Width = width;
  this->Height = height;
  this->Nx = nx;
  this->Ny = ny;
  this->ColumnsPerLength = nx / width;
  this->RowsPerLength = ny / height;
  return true;
}

void ImagePlane::FitBounds(const double bounds[6], double* width, double* height) const
{
  double maxS = 0.0, maxT = 0.0;
  for (int corner = 0; corner < 8; ++corner)
  {
    const double x[3] = { bounds[corner & 1], bounds[2 + ((corner >> 1) & 1)],
      bounds[4 + ((corner >> 2) & 1)] };
    double stz[3];
    this->ToView(x, stz);
    maxS = std::fmax(maxS, std::fabs(stz[0]));
    maxT = std::fmax(maxT, std::fabs(stz[1]));
  }
  *width = 2.0 * maxS;
  *height = 2.0 * maxT;
}

} // namespace flowimaging
