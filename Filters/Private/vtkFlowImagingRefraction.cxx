#include "vtkFlowImagingRefraction.h"

#include "RayMapping.h"
#include "RefractedRays.h"
#include "vtkFlowImagingParallel.h"
#include "vtkFlowImagingStrategy.h"

#include <algorithm>
#include <cmath>

namespace flowimaging_vtk
{

void GatherCellsOnRoot(const Parallel& par, const flowimaging::ImagePlane& plane,
  const std::vector<flowimaging::Mesh>& meshes, bool onPoints, BlockRecords& remote,
  double* bytesSent)
{
  remote = BlockRecords();
  if (!par.IsParallel())
    return;
  std::vector<std::vector<double>> outgoing(std::size_t(par.Size()));
  if (par.Rank() != 0)
  {
    // The records of this rank's cells (AppendCellRecord leaves out the cells it cannot
    // integrate; skipped ones are left out here).
    const flowimaging::RayIntegrator cells(plane, meshes, 1);
    std::int64_t g = 0;
    for (const flowimaging::Mesh& mesh : meshes)
    {
      const std::int64_t n = flowimaging::NumberOfMeshCells(mesh);
      for (std::int64_t c = 0; c < n; ++c, ++g)
        if (!mesh.CellSkip || !mesh.CellSkip[c])
          flowimaging::AppendCellRecord(cells, g, onPoints, 1, outgoing[0]);
    }
  }
  const std::vector<double> received = par.Exchange(outgoing, bytesSent);
  if (par.Rank() == 0)
    RecordsToBlock(received, onPoints, 1, false, remote);
}

RefractedLattice::RefractedLattice(const flowimaging::ImagePlane& plane,
  const flowimaging::RefractedRayTracer& tracer, const RefractionSettings& settings)
  : Plane(plane)
  , Tracer(tracer)
  , Settings(settings)
  , Na(plane.GetNx() + 1)
  , Nb(plane.GetNy() + 1)
  , DS(plane.PixelWidth())
  , DT(plane.PixelHeight())
{
  const std::size_t nodes = std::size_t(this->Na) * std::size_t(this->Nb);
  for (auto* a : { &this->X, &this->Y, &this->Opd, &this->SlopeS, &this->SlopeT })
    a->resize(nodes);
  this->Passed.assign(nodes, 0);
  for (auto* r : { &this->RowDrift, &this->RowSlope, &this->RowCrossings, &this->RowReflected,
         &this->RowStuck })
    r->assign(std::size_t(this->Nb), 0.0);
}

double RefractedLattice::TargetDepth() const
{
  // Light runs towards the camera, to smaller z: the screen lies ScreenDistance beyond the
  // image plane on the camera's side.
  return this->Settings.Optics.Mode == flowimaging::OpticalMode::Shadowgraph
    ? -this->Settings.Optics.ScreenDistance
    : 0.0;
}

void RefractedLattice::TraceRows(int begin, int end)
{
  const double n0 = this->Settings.AmbientIndex;
  const double zTarget = this->TargetDepth();
  const double zExit = this->Tracer.GetZExit();
  const double s0 = -0.5 * this->Plane.GetWidth(), t0 = -0.5 * this->Plane.GetHeight();
  flowimaging::RefractedRay ray;
  for (int b = begin; b < end; ++b)
  {
    const double t = t0 + b * this->DT;
    double drift = 0.0, slope = 0.0, crossings = 0.0, reflected = 0.0, stuck = 0.0;
    for (int a = 0; a < this->Na; ++a)
    {
      const double s = s0 + a * this->DS;
      const std::size_t p = std::size_t(b) * this->Na + a;
      ray = flowimaging::RefractedRay();
      this->Tracer.Trace(s, t, ray);
      crossings += ray.Tets;
      drift = std::max(drift, ray.MaxDrift);
      const double* d = ray.Direction;
      if (ray.Status != flowimaging::RayStatus::Passed || !(d[2] < 0.0))
      {
        // A ray that turned back or was given up: no light reaches the image from it; its
        // node keeps its entry point (so that its triangles stay small) and no deflection.
        (ray.Status == flowimaging::RayStatus::Stuck ? stuck : reflected) += 1.0;
        this->X[p] = s;
        this->Y[p] = t;
        this->SlopeS[p] = this->SlopeT[p] = 0.0;
        this->Opd[p] = ray.PathExcess;
        this->Passed[p] = 0;
        continue;
      }
      // Exit slopes along the light (towards -z): the tangents that a lens maps to
      // positions f tan(angle) in its focal plane, and that carry the ray to any plane.
      const double ss = d[0] / -d[2], st = d[1] / -d[2];
      slope = std::max(slope, std::hypot(ss, st));
      this->SlopeS[p] = ss;
      this->SlopeT[p] = st;
      // Where the exit line meets the target plane z = zTarget (beyond the exit plane, or
      // back-projected before it: the same straight line outside the data).
      this->X[p] = ray.Exit[0] + (ray.Exit[2] - zTarget) * ss;
      this->Y[p] = ray.Exit[1] + (ray.Exit[2] - zTarget) * st;
      // The optical path difference referred to the image plane z = 0, against a straight
      // reference ray from the entry plane: the path to the exit plane, less the stretch
      // of the exit line between z = 0 and the exit plane (length zExit / d_z, negative
      // for zExit < 0), less the reference n0 (ZEntry - 0):
      //   OPD = PathExcess + n0 LengthExcess - n0 zExit (1 + 1 / d_z),
      // with 1 + 1/d_z = -q / ((1 + c) c), q = d_s^2 + d_t^2, c = -d_z = sqrt(1 - q),
      // free of cancellation for small angles.
      const double q = d[0] * d[0] + d[1] * d[1];
      const double c = -d[2];
      this->Opd[p] =
        ray.PathExcess + n0 * ray.LengthExcess + n0 * zExit * q / ((1.0 + c) * c);
      this->Passed[p] = 1;
    }
    this->RowDrift[std::size_t(b)] = drift;
    this->RowSlope[std::size_t(b)] = slope;
    this->RowCrossings[std::size_t(b)] = crossings;
    this->RowReflected[std::size_t(b)] = reflected;
    this->RowStuck[std::size_t(b)] = stuck;
  }
}

flowimaging::RayLattice RefractedLattice::Landing(const double* weight) const
{
  flowimaging::RayLattice lattice;
  lattice.Na = this->Na;
  lattice.Nb = this->Nb;
  lattice.DS = this->DS;
  lattice.DT = this->DT;
  lattice.X = this->X.data();
  lattice.Y = this->Y.data();
  lattice.Weight = weight;
  return lattice;
}

void RefractedLattice::FormImages(RefractedImages& out) const
{
  const int nx = this->Plane.GetNx(), ny = this->Plane.GetNy(), na = this->Na;
  const std::size_t rays = std::size_t(nx) * std::size_t(ny);
  const flowimaging::OpticsSettings& optics = this->Settings.Optics;
  const flowimaging::OpticalMode mode = optics.Mode;
  const bool physical = optics.Scale == flowimaging::IntensityScale::Physical;
  // Measures, reduced over the rows in row order.
  out.MaxDrift = out.MaxSlope = out.Crossings = out.Reflected = out.Stuck = 0.0;
  for (int b = 0; b < this->Nb; ++b)
  {
    out.MaxDrift = std::max(out.MaxDrift, this->RowDrift[std::size_t(b)]);
    out.MaxSlope = std::max(out.MaxSlope, this->RowSlope[std::size_t(b)]);
    out.Crossings += this->RowCrossings[std::size_t(b)];
    out.Reflected += this->RowReflected[std::size_t(b)];
    out.Stuck += this->RowStuck[std::size_t(b)];
  }
  out.MaxExitAngle = std::atan(out.MaxSlope);
  out.Rays = double(na) * double(this->Nb);
  // A ray cell's value: the mean of its four corner rays (the cell average of their
  // bilinear interpolant).
  const auto average = [&](const flowimaging::HugeVector<double>& node, flowimaging::HugeVector<double>& cell) {
    cell.resize(rays);
    ThreadedFor(0, ny, 16, [&](vtkIdType j0, vtkIdType j1) {
      for (vtkIdType j = j0; j < j1; ++j)
        for (int i = 0; i < nx; ++i)
        {
          const std::size_t p = std::size_t(j) * na + i;
          cell[std::size_t(j) * nx + i] =
            0.25 * ((node[p] + node[p + 1]) + (node[p + na] + node[p + na + 1]));
        }
    });
  };
  average(this->Opd, out.Opd);
  const bool colour = mode == flowimaging::OpticalMode::Schlieren &&
    optics.Cutoff == flowimaging::SchlierenCutoff::ColourFilter;
  if (mode == flowimaging::OpticalMode::Schlieren ||
    mode == flowimaging::OpticalMode::BackgroundOrientedSchlieren)
  {
    average(this->SlopeS, out.EpsS);
    average(this->SlopeT, out.EpsT);
  }
  if (mode == flowimaging::OpticalMode::Interferogram)
  {
    out.Fringe.resize(rays);
    ThreadedFor(0, ny, 16, [&](vtkIdType j0, vtkIdType j1) {
      for (vtkIdType j = j0; j < j1; ++j)
        for (int i = 0; i < nx; ++i)
        {
          const std::size_t p = std::size_t(j) * nx + i;
          out.Fringe[p] = flowimaging::FringeNumber(
            optics, this->Plane.PixelS(i), this->Plane.PixelT(int(j)), out.Opd[p]);
        }
    });
  }
  // The images formed by light: the shadowgraph's screen (both scales: the Relative one
  // is derived from it), the physical schlieren image and interferogram.
  const bool splat = mode == flowimaging::OpticalMode::Shadowgraph ||
    (physical &&
      (mode == flowimaging::OpticalMode::Schlieren || mode == flowimaging::OpticalMode::Interferogram));
  out.LightSource = out.LightOutside = 0.0;
  if (mode == flowimaging::OpticalMode::BackgroundOrientedSchlieren)
    return; // (the background's images come from the slopes: the filter's ApplyBackground)
  out.Intensity.resize(rays);
  if (colour)
    for (auto* channel : { &out.Red, &out.Green, &out.Blue })
      channel->resize(rays);
  if (splat && colour)
  {
    // The colour filter's three channels as weights, splatted in one pass: the colour of
    // the light each ray brings to the image plane.
    const std::size_t nodes = this->Passed.size();
    flowimaging::HugeVector<double> rgb[3];
    for (auto& channel : rgb)
      channel.resize(nodes);
    ThreadedFor(0, vtkIdType(nodes), 65536, [&](vtkIdType p0, vtkIdType p1) {
      for (vtkIdType p = p0; p < p1; ++p)
      {
        double c[3] = { 0.0, 0.0, 0.0 };
        if (this->Passed[std::size_t(p)])
          flowimaging::RainbowColour(optics.FocalLength * this->SlopeS[std::size_t(p)],
            optics.FocalLength * this->SlopeT[std::size_t(p)], optics.ColourFilterRadius, c);
        for (int k = 0; k < 3; ++k)
          rgb[k][std::size_t(p)] = c[k];
      }
    });
    const flowimaging::RayLattice lattice = this->Landing(nullptr);
    const double* weights[3] = { rgb[0].data(), rgb[1].data(), rgb[2].data() };
    const flowimaging::IrradianceSplatter splatter(
      lattice, 3, weights, this->Plane.GetWidth(), this->Plane.GetHeight(), nx, ny);
    double* images[3] = { out.Red.data(), out.Green.data(), out.Blue.data() };
    for (double* image : images)
      std::fill(image, image + rays, 0.0);
    ThreadedFor(0, splatter.GetNumberOfTasks(), 1,
      [&](vtkIdType k0, vtkIdType k1) { splatter.SplatChannelTasks(int(k0), int(k1), images); });
    // (The light of the green channel: white light's share is the same in all three.)
    const flowimaging::SplatTotals totals = splatter.GetTotals(1);
    out.LightSource = totals.Source;
    out.LightOutside = totals.Outside;
    for (std::size_t p = 0; p < rays; ++p)
    {
      const double c[3] = { out.Red[p], out.Green[p], out.Blue[p] };
      out.Intensity[p] = flowimaging::Luminance(c);
    }
    return;
  }
  if (colour)
  {
    // Relative scale: each ray cell's colour from its mean exit slopes.
    for (std::size_t p = 0; p < rays; ++p)
    {
      double c[3];
      flowimaging::RainbowColour(optics.FocalLength * out.EpsS[p],
        optics.FocalLength * out.EpsT[p], optics.ColourFilterRadius, c);
      out.Red[p] = c[0];
      out.Green[p] = c[1];
      out.Blue[p] = c[2];
      out.Intensity[p] = flowimaging::Luminance(c);
    }
    return;
  }
  if (splat)
  {
    // Each node's share of light passing the instrument: the knife edge's
    // clamp(1 + f eps / a, 0, h / a) of its exit slopes, the fringes' cos^2(pi F) of its
    // optical path, 1 on a screen; 0 for rays that never arrive.
    const std::size_t nodes = this->Passed.size();
    flowimaging::HugeVector<double> weight(nodes);
    const double s0 = -0.5 * this->Plane.GetWidth(), t0 = -0.5 * this->Plane.GetHeight();
    ThreadedFor(0, this->Nb, 16, [&](vtkIdType b0, vtkIdType b1) {
      for (vtkIdType b = b0; b < b1; ++b)
        for (int a = 0; a < na; ++a)
        {
          const std::size_t p = std::size_t(b) * na + a;
          double w = 1.0;
          if (mode != flowimaging::OpticalMode::Shadowgraph)
            w = flowimaging::Intensity(optics, s0 + a * this->DS, t0 + double(b) * this->DT,
              this->Opd[p], this->SlopeS[p], this->SlopeT[p], 0.0);
          weight[p] = this->Passed[p] ? w : 0.0;
        }
    });
    const flowimaging::RayLattice lattice = this->Landing(weight.data());
    const flowimaging::IrradianceSplatter splatter(
      lattice, this->Plane.GetWidth(), this->Plane.GetHeight(), nx, ny);
    std::fill(out.Intensity.begin(), out.Intensity.end(), 0.0);
    double* irradiance = out.Intensity.data();
    ThreadedFor(0, splatter.GetNumberOfTasks(), 1,
      [&](vtkIdType k0, vtkIdType k1) { splatter.SplatTasks(int(k0), int(k1), irradiance); });
    const flowimaging::SplatTotals totals = splatter.GetTotals();
    out.LightSource = totals.Source;
    out.LightOutside = totals.Outside;
  }
  if (mode == flowimaging::OpticalMode::Shadowgraph)
  {
    // (1 - I/I0) / L: the Laplacian of the OPD where the light is weakly disturbed
    // (I/I0 = 1 - L lap OPD), shown by the Relative scale.
    const double l = optics.ScreenDistance;
    out.Laplacian.resize(rays);
    for (std::size_t p = 0; p < rays; ++p)
      out.Laplacian[p] = (1.0 - out.Intensity[p]) / l;
    if (!physical)
      std::copy(out.Laplacian.begin(), out.Laplacian.end(), out.Intensity.begin());
  }
  else if (!splat)
  {
    // Per ray cell, at its entry: the slope across the knife edge, cos^2(pi F), the OPD.
    ThreadedFor(0, ny, 16, [&](vtkIdType j0, vtkIdType j1) {
      for (vtkIdType j = j0; j < j1; ++j)
        for (int i = 0; i < nx; ++i)
        {
          const std::size_t p = std::size_t(j) * nx + i;
          out.Intensity[p] = flowimaging::Intensity(optics, this->Plane.PixelS(i),
            this->Plane.PixelT(int(j)), out.Opd[p], out.EpsS.empty() ? 0.0 : out.EpsS[p],
            out.EpsT.empty() ? 0.0 : out.EpsT[p], 0.0);
        }
    });
  }
}

} // namespace flowimaging_vtk
