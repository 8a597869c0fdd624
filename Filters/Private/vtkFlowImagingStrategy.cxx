#include "vtkFlowImagingStrategy.h"

#include "OverlapResolution.h"
#include "vtkFlowImagingGhosts.h"
#include "vtkFlowImagingParallel.h"
#include "vtkFlowImagingScene.h"
#include "vtkFlowImagingRegionPartition.h"
#include "vtkFlowImagingSumComposite.h"

#include <vtkDataSet.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkSMPTools.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cstdlib>
#include <string>

namespace flowimaging_vtk
{
namespace
{
// Batches of regions per integration: between them (on the main thread) progress is
// reported and an abort request honoured.
constexpr int kProgressSteps = 10;
// Grain of the footprint loop: a few thousand cells per task.
constexpr vtkIdType kCellGrain = 4096;

bool UseOwnThreads()
{
  const char* backend = vtkSMPTools::GetBackend();
  return backend && std::string(backend) == "Sequential" && !std::getenv("VTK_SMP_BACKEND_IN_USE");
}

vtkSMPTools::Config ThreadConfig()
{
  const char* cap = std::getenv("VTK_SMP_MAX_THREADS");
  return vtkSMPTools::Config{ cap ? std::max(0, std::atoi(cap)) : 0, "STDThread", false };
}

// Bounds of the cells a data set contributes: without ghost copies (DUPLICATECELL, e.g.
// the layers vtkGhostCellsGenerator adds from a neighbouring block) and blanked cells,
// which are never integrated. False when no cell counts.
bool IntegratedBounds(vtkDataSet* ds, double b[6])
{
  vtkUnsignedCharArray* ghosts = ds->GetCellGhostArray();
  double range[2] = { 0.0, 0.0 };
  if (ghosts)
    ghosts->GetRange(range);
  if (!ghosts || range[1] == 0)
  {
    ds->GetBounds(b);
    return true;
  }
  bool any = false;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < ds->GetNumberOfCells(); ++c)
  {
    if (ghosts->GetValue(c) & kSkippedCells)
      continue;
    ds->GetCellPoints(c, ids);
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k)
    {
      double x[3];
      ds->GetPoint(ids->GetId(k), x);
      for (int a = 0; a < 3; ++a)
      {
        b[2 * a] = any ? std::min(b[2 * a], x[a]) : x[a];
        b[2 * a + 1] = any ? std::max(b[2 * a + 1], x[a]) : x[a];
      }
      any = true;
    }
  }
  return any;
}

// A leaf's box as shared between ranks: (order, xmin, xmax, ymin, ymax, zmin, zmax).
constexpr std::size_t kBoxRecord = 7;
} // namespace

void ThreadedFor(vtkIdType begin, vtkIdType end, vtkIdType grain,
  const std::function<void(vtkIdType, vtkIdType)>& functor)
{
  if (UseOwnThreads())
    vtkSMPTools::LocalScope(
      ThreadConfig(), [&]() { vtkSMPTools::For(begin, end, grain, functor); });
  else
    vtkSMPTools::For(begin, end, grain, functor);
}

int NumberOfThreads()
{
  int threads = 1;
  if (UseOwnThreads())
    vtkSMPTools::LocalScope(
      ThreadConfig(), [&]() { threads = vtkSMPTools::GetEstimatedNumberOfThreads(); });
  else
    threads = vtkSMPTools::GetEstimatedNumberOfThreads();
  return std::max(1, threads);
}

std::unique_ptr<IntegrationStrategy> IntegrationStrategy::New(
  StrategyKind kind, const Parallel& par, const IntegrationJob& job)
{
  if (kind == StrategyKind::RegionPartition)
    return std::unique_ptr<IntegrationStrategy>(new RegionPartitionStrategy(par, job));
  return std::unique_ptr<IntegrationStrategy>(new SumCompositeStrategy(par, job));
}

IntegrationStrategy::IntegrationStrategy(const Parallel& par, const IntegrationJob& job)
  : Par(par)
  , Job(job)
{
}

bool IntegrationStrategy::Prepare(const IntegrationJob& job, flowimaging::RayIntegrator& integrator)
{
  integrator.SetOverlapRule(job.Rule);
  integrator.SetFixedStep(job.Step);
  // The integrator's own loops (overlap separation proofs) on the filter's threads.
  integrator.SetRangeRunner([](std::int64_t begin, std::int64_t end, std::int64_t grain,
                              const std::function<void(std::int64_t, std::int64_t)>& body) {
    ThreadedFor(vtkIdType(begin), vtkIdType(end), vtkIdType(grain),
      [&](vtkIdType b, vtkIdType e) { body(std::int64_t(b), std::int64_t(e)); });
  });
  ThreadedFor(0, integrator.GetNumberOfCells(), kCellGrain,
    [&](vtkIdType begin, vtkIdType end) { integrator.ComputeFootprints(begin, end); });
  return integrator.FindOverlapCandidates(job.MeasureOverlaps, job.OverlapProofs);
}

void IntegrationStrategy::Allocate(IntegrationResult& result) const
{
  const std::size_t rays = std::size_t(this->Job.Plane->GetNx()) * this->Job.Plane->GetNy();
  result = IntegrationResult();
  const std::size_t size = rays * std::size_t(this->Job.NumberOfQuantities);
  if (this->Job.Buffers)
  {
    result.Sums = this->Job.Buffers->Take(size);
    std::fill(result.Sums.begin(), result.Sums.end(), 0.0);
  }
  else
    result.Sums.assign(size, 0.0);
  result.OverlapLength.assign(this->Job.MeasureOverlaps ? rays : 0, 0.0);
  result.RankWork.assign(std::size_t(this->Par.Size()), 0.0);
}

void IntegrationStrategy::IntegrateRegions(
  const flowimaging::RayIntegrator& with, IntegrationResult& result) const
{
  // A batch keeps at least two regions per thread busy.
  const int nr = with.GetPartition().GetNumberOfRegions();
  const int batches = std::max(1, std::min(kProgressSteps, nr / (2 * NumberOfThreads())));
  double* overlapLength = result.OverlapLength.empty() ? nullptr : result.OverlapLength.data();
  std::vector<flowimaging::OverlapSummary> found(std::size_t(std::max(nr, 0)));
  for (int b = 0; b < batches && !result.Aborted; ++b)
  {
    ThreadedFor(vtkIdType(nr) * b / batches, vtkIdType(nr) * (b + 1) / batches, 1,
      [&](vtkIdType begin, vtkIdType end) {
        for (vtkIdType r = begin; r < end; ++r)
          found[std::size_t(r)] = with.IntegrateRegion(int(r), result.Sums.data(), overlapLength);
      });
    result.Aborted = this->Job.Progress && this->Job.Progress(b + 1, batches);
  }
  for (const flowimaging::OverlapSummary& f : found)
    result.OverlapStretches += double(f.Stretches);
}

void IntegrationStrategy::Reduce(
  const flowimaging::IntegrationCounts& cells, IntegrationResult& result) const
{
  // Partial images (sum compositing) or disjoint tiles with zeros elsewhere (region
  // partitioning) add up alike.
  if (this->Par.IsParallel() && this->Par.Rank() != 0)
    result.BytesSent += double(result.Sums.size()) * sizeof(double);
  this->Par.SumToRoot(result.Sums.data(), result.Sums.size());
  if (this->Job.MeasureOverlaps)
    this->Par.SumToRoot(result.OverlapLength.data(), result.OverlapLength.size());
  this->Par.AllSum(result.RankWork);
  result.Cells = { double(cells.CellsUsed), double(cells.CellsEmpty), double(cells.CellsCollapsed) };
  this->Par.AllSum({ &result.OverlapStretches, &result.OverlapCandidates, &result.Cells.CellsUsed,
    &result.Cells.CellsEmpty, &result.Cells.CellsCollapsed, &result.BytesSent });
}

bool BlocksMayOverlapAcrossRanks(const Parallel& par, const std::vector<Leaf>& leaves,
  const std::vector<SceneInstance>& instances)
{
  if (!par.IsParallel())
    return false;
  std::vector<double> mine;
  const std::size_t count = std::max<std::size_t>(1, instances.size());
  for (const Leaf& leaf : leaves)
  {
    double b[6];
    if (!leaf.Data || leaf.Data->GetNumberOfCells() == 0 || !IntegratedBounds(leaf.Data, b))
      continue;
    for (std::size_t j = 0; j < count; ++j)
    {
      double box[6] = { b[0], b[1], b[2], b[3], b[4], b[5] };
      if (j > 0) // the instance's box: around the images of the corners
        for (int corner = 0; corner < 8; ++corner)
        {
          const double x[3] = { b[corner & 1], b[2 + ((corner >> 1) & 1)],
            b[4 + ((corner >> 2) & 1)] };
          double y[3];
          instances[j].Map(x, y);
          for (int a = 0; a < 3; ++a)
          {
            box[2 * a] = corner ? std::min(box[2 * a], y[a]) : y[a];
            box[2 * a + 1] = corner ? std::max(box[2 * a + 1], y[a]) : y[a];
          }
        }
      mine.push_back(double(leaf.Order) * double(count) + double(j));
      mine.insert(mine.end(), box, box + 6);
    }
  }
  const std::vector<std::vector<double>> outgoing(std::size_t(par.Size()), mine);
  const std::vector<double> others = par.Exchange(outgoing, nullptr);
  // Boxes that only touch (shared faces of axis-aligned blocks) do not count; the
  // tolerance is 1e-12 of the scene's size.
  double extent[2] = { VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX };
  const std::vector<double>* lists[] = { &mine, &others };
  for (const std::vector<double>* list : lists)
    for (std::size_t a = 0; a + kBoxRecord <= list->size(); a += kBoxRecord)
      for (std::size_t c = 1; c < kBoxRecord; ++c)
      {
        extent[0] = std::min(extent[0], (*list)[a + c]);
        extent[1] = std::max(extent[1], (*list)[a + c]);
      }
  const double tolerance = 1e-12 * std::max(extent[1] - extent[0], 0.0);
  double found = 0.0;
  for (std::size_t a = 0; a + kBoxRecord <= mine.size() && found == 0.0; a += kBoxRecord)
    for (std::size_t b = 0; b + kBoxRecord <= others.size(); b += kBoxRecord)
    {
      double common[6];
      if (mine[a] != others[b] &&
        flowimaging::BoxesOverlap(&mine[a + 1], &others[b + 1], tolerance, common))
      {
        found = 1.0;
        break;
      }
    }
  par.AllMax({ &found });
  return found > 0.0;
}

} // namespace flowimaging_vtk
