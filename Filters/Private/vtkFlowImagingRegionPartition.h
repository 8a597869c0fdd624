/**
 * @class   flowimaging_vtk::RegionPartitionStrategy
 * @brief   ParallelStrategy REGION_PARTITION of vtkFlowImagingFilter, Wu, Le & He's
 *          method: the image is cut into one region of equal global work per rank, and
 *          each rank integrates its region with every cell that reaches into it.
 *
 * VTK-side helper of vtkFlowImagingFilter; not wrapped. Each region is owned by the rank
 * that already holds most of its work (greedily, largest held work first), so that as few
 * cells as possible travel. Every cell goes, as a compact record in view coordinates
 * (flowimaging::AppendCellRecord), to the owners of the regions its footprint overlaps; each rank then
 * integrates its region with its own cells and the ones it received, its threads on
 * sub-regions of equal work. All cells of a ray meet on one rank, so overlaps between
 * blocks held by different ranks are resolved as on one process.
 *
 * Parallel: Integrate is a collective (all-reduces of the work, one all-to-all exchange of
 * cell records).
 */
#ifndef vtkFlowImagingRegionPartition_h
#define vtkFlowImagingRegionPartition_h

#include "vtkFlowImagingStrategy.h"

namespace flowimaging_vtk
{
struct BlockRecords;

class RegionPartitionStrategy : public IntegrationStrategy
{
public:
  RegionPartitionStrategy(const Parallel& par, const IntegrationJob& job);
  void Integrate(flowimaging::RayIntegrator& prepared, IntegrationResult& result) override;

private:
  struct Plan;
  void PartitionImage(const flowimaging::RayIntegrator& prepared, Plan& plan) const;
  void SendCells(const flowimaging::RayIntegrator& prepared, const Plan& plan,
    BlockRecords& received, double& bytesSent) const;
};

} // namespace flowimaging_vtk
#endif
