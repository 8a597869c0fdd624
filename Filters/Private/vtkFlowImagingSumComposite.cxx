#include "vtkFlowImagingSumComposite.h"

#include "vtkFlowImagingParallel.h"

namespace flowimaging_vtk
{

SumCompositeStrategy::SumCompositeStrategy(const Parallel& par, const IntegrationJob& job)
  : IntegrationStrategy(par, job)
{
}

void SumCompositeStrategy::Integrate(flowimaging::RayIntegrator& prepared, IntegrationResult& result)
{
  this->Allocate(result);
  result.OverlapCandidates = double(prepared.GetCounts().OverlapCandidates);
  prepared.Partition(this->Job.ThreadRegions);
  this->IntegrateRegions(prepared, result);
  const flowimaging::RegionPartition& regions = prepared.GetPartition();
  for (int r = 0; r < regions.GetNumberOfRegions(); ++r)
    result.RankWork[std::size_t(this->Par.Rank())] += regions.GetWork(r);
}

} // namespace flowimaging_vtk
