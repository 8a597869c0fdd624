#include "AxisymmetricIntegration.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace flowimaging
{
namespace
{
// Footprints reach this fraction of a pixel beyond the ring's box: a ray just inside the
// box's edge (a tangent ring) must not be lost to the rounding of the pixel index.
constexpr double kFootprintMargin = 1e-6;
} // namespace

AxisymmetricIntegrator::AxisymmetricIntegrator(const ImagePlane& plane,
  const double axisOrigin[3], const double axisDirection[3],
  const std::vector<RevolvedTriangle>& triangles)
  : Plane(plane)
  , Triangles(triangles)
{
  for (int c = 0; c < 3; ++c)
  {
    this->AxisOrigin[c] = axisOrigin[c];
    this->AxisDirection[c] = axisDirection[c];
  }
  this->Footprints.assign(4 * triangles.size(), 0);
}

bool AxisymmetricIntegrator::PixelRay(int i, int j, AxisRay& ray) const
{
  // Ray (s, t): c + s u + t v + z d (physics.md section 1).
  const double s = this->Plane.PixelS(i), t = this->Plane.PixelT(j);
  const double* c = this->Plane.Center();
  const double* u = this->Plane.Right();
  const double* v = this->Plane.Up();
  const double p[3] = { c[0] + s * u[0] + t * v[0], c[1] + s * u[1] + t * v[1],
    c[2] + s * u[2] + t * v[2] };
  return MakeAxisRay(p, this->Plane.Direction(), this->AxisOrigin, this->AxisDirection, ray);
}

void AxisymmetricIntegrator::ComputeFootprints(std::int64_t begin, std::int64_t end)
{
  const double* a = this->AxisDirection;
  const double* u = this->Plane.Right();
  const double* v = this->Plane.Up();
  const double au = a[0] * u[0] + a[1] * u[1] + a[2] * u[2];
  const double av = a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
  // A circle of radius R about the axis spans R sqrt(1 - (a.u)^2) along u.
  const double spreadS = std::sqrt(std::max(0.0, 1.0 - au * au));
  const double spreadT = std::sqrt(std::max(0.0, 1.0 - av * av));
  const int nx = this->Plane.GetNx(), ny = this->Plane.GetNy();
  for (std::int64_t k = begin; k < end; ++k)
  {
    const RevolvedTriangle& tri = this->Triangles[std::size_t(k)];
    std::int32_t* f = &this->Footprints[4 * std::size_t(k)];
    f[0] = 1;
    f[1] = 0;
    f[2] = 1;
    f[3] = 0;
    if (tri.F0 == 0 && tri.Fx == 0 && tri.Fr == 0)
      continue;
    double smin = 0, smax = 0, tmin = 0, tmax = 0;
    for (int e = 0; e < 2; ++e)
    {
      const double x = e == 0 ? tri.XMin : tri.XMax;
      const double w[3] = { this->AxisOrigin[0] + x * a[0], this->AxisOrigin[1] + x * a[1],
        this->AxisOrigin[2] + x * a[2] };
      double stz[3];
      this->Plane.ToView(w, stz);
      smin = e == 0 ? stz[0] : std::min(smin, stz[0]);
      smax = e == 0 ? stz[0] : std::max(smax, stz[0]);
      tmin = e == 0 ? stz[1] : std::min(tmin, stz[1]);
      tmax = e == 0 ? stz[1] : std::max(tmax, stz[1]);
    }
    smin -= tri.RMax * spreadS;
    smax += tri.RMax * spreadS;
    tmin -= tri.RMax * spreadT;
    tmax += tri.RMax * spreadT;
    const double i0 = std::ceil(this->Plane.ColumnOf(smin) - kFootprintMargin);
    const double i1 = std::floor(this->Plane.ColumnOf(smax) + kFootprintMargin);
    const double j0 = std::ceil(this->Plane.RowOf(tmin) - kFootprintMargin);
    const double j1 = std::floor(this->Plane.RowOf(tmax) + kFootprintMargin);
    if (!(i1 >= 0 && j1 >= 0 && i0 <= nx - 1 && j0 <= ny - 1 && i0 <= i1 && j0 <= j1))
      continue;
    f[0] = std::int32_t(std::max(0.0, i0));
    f[1] = std::int32_t(std::min(double(nx - 1), i1));
    f[2] = std::int32_t(std::max(0.0, j0));
    f[3] = std::int32_t(std::min(double(ny - 1), j1));
  }
}

std::int64_t AxisymmetricIntegrator::GetTrianglesUsed() const
{
  std::int64_t used = 0;
  for (std::size_t k = 0; k < this->Triangles.size(); ++k)
    used += this->Footprints[4 * k] <= this->Footprints[4 * k + 1] ? 1 : 0;
  return used;
}

void AxisymmetricIntegrator::IntegrateBands(int begin, int end, double* sums) const
{
  const int nx = this->Plane.GetNx(), ny = this->Plane.GetNy();
  std::vector<AxisRay> rays(std::size_t(nx) * kRowsPerBand);
  std::vector<unsigned char> valid(rays.size());
  for (int band = begin; band < end; ++band)
  {
    const int j0 = band * kRowsPerBand, j1 = std::min(ny, j0 + kRowsPerBand) - 1;
    // The band's rays in the axis frame, once.
    for (int j = j0; j <= j1; ++j)
      for (int i = 0; i < nx; ++i)
      {
        const std::size_t r = std::size_t(j - j0) * nx + i;
        valid[r] = this->PixelRay(i, j, rays[r]) ? 1 : 0;
      }
    // Triangles in increasing order: every pixel sums them in the same order.
    for (std::size_t k = 0; k < this->Triangles.size(); ++k)
    {
      const std::int32_t* f = &this->Footprints[4 * k];
      if (f[0] > f[1] || f[3] < j0 || f[2] > j1)
        continue;
      const RevolvedTriangle& tri = this->Triangles[k];
      for (int j = std::max(j0, int(f[2])); j <= std::min(j1, int(f[3])); ++j)
        for (int i = f[0]; i <= f[1]; ++i)
        {
          const std::size_t r = std::size_t(j - j0) * nx + i;
          if (valid[r])
            sums[std::size_t(j) * nx + i] += IntegrateRevolvedTriangle(rays[r], tri);
        }
    }
  }
}

} // namespace flowimaging
