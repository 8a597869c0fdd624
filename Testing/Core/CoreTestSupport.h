// Helpers shared by the core unit tests: an axis-aligned box, view coordinates of a point
// list, a whole-image integration with the core, and the slab method as an independent
// reference for path lengths through a box.
#ifndef flowimaging_CoreTestSupport_h
#define flowimaging_CoreTestSupport_h

#include "ImagePlane.h"
#include "RayIntegration.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <utility>
#include <vector>

namespace flowimaging_test
{
constexpr double kPi = 3.14159265358979323846;

struct Box
{
  double Lo[3], Hi[3];
};

/// Explicit cells (offsets, connectivity, kinds) for a core Mesh.
struct ExplicitCells
{
  std::vector<std::int64_t> Offsets{ 0 };
  std::vector<std::int64_t> Connectivity;
  std::vector<std::uint8_t> Kinds;
  void Add(flowimaging::CellKind kind, std::initializer_list<std::int64_t> ids)
  {
    this->Connectivity.insert(this->Connectivity.end(), ids.begin(), ids.end());
    this->Offsets.push_back(std::int64_t(this->Connectivity.size()));
    this->Kinds.push_back(static_cast<std::uint8_t>(kind));
  }
  /// A mesh of these cells over points `view` (view coordinates) with nq values each.
  flowimaging::Mesh Make(const std::vector<double>& view, const std::vector<double>& values, int nq) const
  {
    flowimaging::Mesh m;
    m.Points = view.data();
    m.NumberOfPoints = std::int64_t(view.size() / 3);
    m.Offsets = this->Offsets.data();
    m.Connectivity = this->Connectivity.data();
    m.Kinds = this->Kinds.data();
    m.NumberOfCells = std::int64_t(this->Kinds.size());
    m.NumberOfQuantities = nq;
    m.PointValues = values.data();
    return m;
  }
};

// n[0] x n[1] x n[2] lattice over `box` (point i + nx (j + ny k)), displaced in the interior by a smooth warp that
// vanishes on the boundary (the union of the cells is exactly the box; faces are not
// planar).
inline std::vector<double> WarpedLattice(const int n[3], const Box& box, double warp)
{
  std::vector<double> x(3 * std::size_t(n[0]) * n[1] * n[2]);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        const double xi[3] = { double(i) / (n[0] - 1), double(j) / (n[1] - 1),
          double(k) / (n[2] - 1) };
        const std::size_t p = i + std::size_t(n[0]) * (j + std::size_t(n[1]) * k);
        const bool interior =
          i > 0 && i < n[0] - 1 && j > 0 && j < n[1] - 1 && k > 0 && k < n[2] - 1;
        const double bump = std::sin(kPi * xi[0]) * std::sin(kPi * xi[1]) * std::sin(kPi * xi[2]);
        for (int c = 0; c < 3; ++c)
        {
          const double size = box.Hi[c] - box.Lo[c];
          x[3 * p + c] = box.Lo[c] + size * xi[c];
          if (interior)
            x[3 * p + c] += warp * size * bump * std::cos(2 * kPi * xi[(c + 1) % 3] + 1.3 * c);
        }
      }
  return x;
}

/// A structured mesh of n[0] x n[1] x n[2] points (view coordinates) with nq values each.
inline flowimaging::Mesh Structured(const int n[3], const std::vector<double>& view,
  const std::vector<double>& values, int nq)
{
  flowimaging::Mesh m;
  m.Points = view.data();
  m.NumberOfPoints = std::int64_t(view.size() / 3);
  for (int k = 0; k < 3; ++k)
    m.Dims[k] = n[k];
  m.NumberOfQuantities = nq;
  m.PointValues = values.data();
  return m;
}

/// View coordinates (s, t, z) of world points (3 per point).
inline std::vector<double> ToView(const flowimaging::ImagePlane& plane, const std::vector<double>& world)
{
  std::vector<double> view(world.size());
  for (std::size_t p = 0; p < world.size() / 3; ++p)
    plane.ToView(&world[3 * p], &view[3 * p]);
  return view;
}

/// The whole image of `meshes` (Nx * Ny * nq sums), with `regions` regions.
inline std::vector<double> Integrate(const flowimaging::ImagePlane& plane,
  const std::vector<flowimaging::Mesh>& meshes, int nq, int regions = 1,
  flowimaging::IntegrationCounts* counts = nullptr)
{
  flowimaging::RayIntegrator integrator(plane, meshes, nq);
  integrator.ComputeFootprints(0, integrator.GetNumberOfCells());
  if (counts)
    *counts = integrator.GetCounts();
  integrator.Partition(regions);
  std::vector<double> image(std::size_t(plane.GetNx()) * plane.GetNy() * nq, 0.0);
  for (int r = 0; r < integrator.GetPartition().GetNumberOfRegions(); ++r)
    integrator.IntegrateRegion(r, image.data());
  return image;
}

/// Slab method: parameter interval [z0, z1] of the line o + z d inside the box.
inline bool Slab(const Box& box, const double o[3], const double d[3], double& z0, double& z1)
{
  z0 = -std::numeric_limits<double>::infinity();
  z1 = std::numeric_limits<double>::infinity();
  for (int c = 0; c < 3; ++c)
  {
    if (d[c] == 0.0)
    {
      if (o[c] < box.Lo[c] || o[c] > box.Hi[c])
        return false;
      continue;
    }
    double a = (box.Lo[c] - o[c]) / d[c], b = (box.Hi[c] - o[c]) / d[c];
    if (a > b)
      std::swap(a, b);
    z0 = std::max(z0, a);
    z1 = std::min(z1, b);
  }
  return z1 > z0;
}
} // namespace flowimaging_test
#endif
