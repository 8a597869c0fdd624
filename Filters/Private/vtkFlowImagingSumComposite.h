/**
 * @class   flowimaging_vtk::SumCompositeStrategy
 * @brief   ParallelStrategy SUM_COMPOSITE of vtkFlowImagingFilter: every rank integrates
 *          its own cells over the whole image, and the partial images add up.
 *
 * VTK-side helper of vtkFlowImagingFilter; not wrapped. Exact while every cell adds to its
 * rays independently of the other ranks' cells: overlaps between blocks are resolved
 * within each rank only. It is also the strategy of one process. The rank's threads share
 * the job's ThreadRegions regions of equal work.
 *
 * Parallel: no communication in Integrate (Reduce sums the partial images on rank 0).
 */
#ifndef vtkFlowImagingSumComposite_h
#define vtkFlowImagingSumComposite_h

#include "vtkFlowImagingStrategy.h"

namespace flowimaging_vtk
{

class SumCompositeStrategy : public IntegrationStrategy
{
public:
  SumCompositeStrategy(const Parallel& par, const IntegrationJob& job);
  void Integrate(flowimaging::RayIntegrator& prepared, IntegrationResult& result) override;
};

} // namespace flowimaging_vtk
#endif
