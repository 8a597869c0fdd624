#include "vtkFlowImagingRegionPartition.h"

#include "CellRecords.h"
#include "vtkFlowImagingExtract.h"
#include "vtkFlowImagingParallel.h"

namespace flowimaging_vtk
{
namespace
{
// The owner rank of each region: the rank that holds most of its work, taken greedily
// (the largest held work first, one region per rank). held[q * regions + r] is the work
// of region r that rank q holds.
std::vector<int> AssignOwners(const std::vector<double>& held, int ranks, int regions)
{
  std::vector<int> owner(std::size_t(regions), -1);
  std::vector<char> taken(std::size_t(ranks), 0);
  for (int assigned = 0; assigned < regions; ++assigned)
  {
    double best = -1.0;
    int bestRank = -1, bestRegion = -1;
    for (int q = 0; q < ranks; ++q)
      for (int r = 0; r < regions; ++r)
        if (!taken[std::size_t(q)] && owner[std::size_t(r)] < 0 &&
          held[std::size_t(q) * regions + r] > best)
        {
          best = held[std::size_t(q) * regions + r];
          bestRank = q;
          bestRegion = r;
        }
    owner[std::size_t(bestRegion)] = bestRank;
    taken[std::size_t(bestRank)] = 1;
  }
  return owner;
}

bool Overlap(const flowimaging::PixelRect& a, const flowimaging::PixelRect& b)
{
  return !(a.I1 <= b.I0 || b.I1 <= a.I0 || a.J1 <= b.J0 || b.J1 <= a.J0);
}
} // namespace

// The global partition of the image among the ranks.
struct RegionPartitionStrategy::Plan
{
  flowimaging::HugeVector<double> Work; // global work per ray
  flowimaging::RegionPartition Ranks;   // one region per rank
  std::vector<int> Owner;               // owner rank of each region
  int MyRegion = -1;                    // this rank's region, or -1
};

RegionPartitionStrategy::RegionPartitionStrategy(const Parallel& par, const IntegrationJob& job)
  : IntegrationStrategy(par, job)
{
}

void RegionPartitionStrategy::PartitionImage(
  const flowimaging::RayIntegrator& prepared, Plan& plan) const
{
  const int nxs = this->Job.Plane->GetNx(), nys = this->Job.Plane->GetNy();
  const flowimaging::HugeVector<double> localWork =
    flowimaging::RegionPartition::SplatWork(nxs, nys, prepared.GetFootprints());
  plan.Work = localWork;
  this->Par.AllSum(plan.Work.data(), plan.Work.size());
  flowimaging::PixelRect whole;
  whole.I1 = nxs;
  whole.J1 = nys;
  plan.Ranks.BalanceWork(nxs, nys, plan.Work.data(), whole, this->Par.Size());
  const int regions = plan.Ranks.GetNumberOfRegions();
  std::vector<double> held(std::size_t(this->Par.Size()) * std::size_t(regions), 0.0);
  for (int r = 0; r < regions; ++r)
    held[std::size_t(this->Par.Rank()) * regions + r] =
      flowimaging::RegionPartition::WorkOf(nxs, localWork.data(), plan.Ranks.GetRegion(r));
  this->Par.AllSum(held);
  plan.Owner = AssignOwners(held, this->Par.Size(), regions);
  for (int r = 0; r < regions; ++r)
    if (plan.Owner[std::size_t(r)] == this->Par.Rank())
      plan.MyRegion = r;
}

void RegionPartitionStrategy::SendCells(const flowimaging::RayIntegrator& prepared,
  const Plan& plan, BlockRecords& received, double& bytesSent) const
{
  std::vector<std::vector<double>> outgoing(std::size_t(this->Par.Size()));
  const flowimaging::HugeVector<flowimaging::PixelRect>& footprints = prepared.GetFootprints();
  const bool quadratic = this->Job.Quadratic && this->Job.OnPoints;
  const int valuesPerPoint = quadratic
    ? flowimaging::QuadraticValuesPerPoint(this->Job.NumberOfQuantities)
    : this->Job.NumberOfQuantities;
  for (std::int64_t g = 0; g < prepared.GetNumberOfCells(); ++g)
  {
    const flowimaging::PixelRect& f = footprints[std::size_t(g)];
    if (f.Empty())
      continue;
    for (int r = 0; r < plan.Ranks.GetNumberOfRegions(); ++r)
      if (r != plan.MyRegion && Overlap(f, plan.Ranks.GetRegion(r)))
        flowimaging::AppendCellRecord(prepared, g, this->Job.OnPoints, valuesPerPoint,
          outgoing[std::size_t(plan.Owner[std::size_t(r)])]);
  }
  RecordsToBlock(this->Par.Exchange(outgoing, &bytesSent), this->Job.OnPoints,
    this->Job.NumberOfQuantities, quadratic, received);
}

void RegionPartitionStrategy::Integrate(
  flowimaging::RayIntegrator& prepared, IntegrationResult& result)
{
  this->Allocate(result);
  Plan plan;
  this->PartitionImage(prepared, plan);
  BlockRecords received;
  this->SendCells(prepared, plan, received, result.BytesSent);
  // This rank's region with every contribution at hand: its own cells and the received.
  std::vector<flowimaging::Mesh> meshes = *this->Job.Meshes;
  meshes.push_back(received.AsMesh());
  flowimaging::RayIntegrator local(*this->Job.Plane, meshes, this->Job.NumberOfQuantities);
  // (The cells received differ from view to view: this search is made afresh, over every
  // cell, as the rank's own is where nothing is kept.)
  IntegrationJob job = this->Job;
  flowimaging::RayIntegrator::OverlapProofs proofs;
  job.OverlapProofs = &proofs;
  Prepare(job, local);
  result.OverlapCandidates = double(local.GetCounts().OverlapCandidates);
  flowimaging::RegionPartition threads;
  if (plan.MyRegion >= 0)
  {
    const flowimaging::PixelRect& region = plan.Ranks.GetRegion(plan.MyRegion);
    const int nxs = this->Job.Plane->GetNx(), nys = this->Job.Plane->GetNy();
    threads.BalanceWork(nxs, nys, plan.Work.data(), region, this->Job.ThreadRegions);
    result.RankWork[std::size_t(this->Par.Rank())] =
      flowimaging::RegionPartition::WorkOf(nxs, plan.Work.data(), region);
  }
  local.Partition(threads.GetRegions());
  this->IntegrateRegions(local, result);
}

} // namespace flowimaging_vtk
