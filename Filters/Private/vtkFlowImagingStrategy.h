/**
 * @class   flowimaging_vtk::IntegrationStrategy
 * @brief   how the ranks share the integration of vtkFlowImagingFilter's rays: the base
 *          of one class per ParallelStrategy.
 *
 * VTK-side helper of vtkFlowImagingFilter; not wrapped, not part of the public API. The
 * filter sets up an IntegrationJob (the image plane, this rank's cells and how to
 * integrate them), prepares one integrator over this rank's cells (Prepare: footprints
 * and overlap candidates, on threads), and hands it to a strategy, New(strategy):
 * SumCompositeStrategy (vtkFlowImagingSumComposite.h) or RegionPartitionStrategy
 * (vtkFlowImagingRegionPartition.h). Integrate leaves this rank's share of the ray sums
 * in an IntegrationResult; once the ranks agree that none aborted, Reduce adds the
 * shares up on rank 0.
 *
 * Within a rank, threads integrate regions of the image (vtkSMPTools); between batches of
 * regions the job's Progress callback reports progress and may ask to abort. The image
 * does not depend on the number of regions or threads.
 *
 * Parallel: Integrate and Reduce are collectives (every rank calls them, with or without
 * cells); Integrate returns on every rank, also after an abort, so that the ranks can
 * agree on it before Reduce. BlocksMayOverlapAcrossRanks is a collective too.
 */
#ifndef vtkFlowImagingStrategy_h
#define vtkFlowImagingStrategy_h

#include "ImagePlane.h"
#include "RayIntegration.h"
#include "vtkFlowImagingExtract.h" // for Leaf

#include <vtkType.h>

#include <functional>
#include <memory>
#include <vector>

namespace flowimaging_vtk
{
class Parallel;
class SceneInstance;

///@{
/// The filter's threads. Debian's ParaView 5.11 builds vtkSMPTools with its Sequential
/// backend as the default: unless the user chose a backend (VTK_SMP_BACKEND_IN_USE), the
/// filter's own loops run on STDThread threads (VTK_SMP_MAX_THREADS still caps them).
void ThreadedFor(vtkIdType begin, vtkIdType end, vtkIdType grain,
  const std::function<void(vtkIdType, vtkIdType)>& functor);
int NumberOfThreads();
///@}

/// Which strategy integrates (the filter's ParallelStrategies, less AUTO_STRATEGY).
enum class StrategyKind
{
  RegionPartition,
  SumComposite
};

/// What every strategy integrates, and how.
struct IntegrationJob
{
  const flowimaging::ImagePlane* Plane = nullptr; // the (super-sampled) ray grid
  const std::vector<flowimaging::Mesh>* Meshes = nullptr; // this rank's blocks
  int NumberOfQuantities = 1;                     // per point or cell (QuantityIndex)
  flowimaging::OverlapRule Rule = flowimaging::OverlapRule::FinestCell;
  double Step = 0.0;            // fixed step; 0: exact integration
  bool MeasureOverlaps = false; // also the length of each ray covered by several blocks
  bool OnPoints = true;         // point data (else cell data)
  bool Quadratic = false;       // the meshes' point values carry gradients (Mesh::Quadratic)
  int ThreadRegions = 1;        // regions a rank's threads share
  ValueBuffers* Buffers = nullptr; // arrays of earlier updates for the sums (may be null)
  // The overlap candidate search of an earlier update of the same cells, reused and
  // kept (RayIntegrator::FindOverlapCandidates; may be null: this image's cells searched).
  flowimaging::RayIntegrator::OverlapProofs* OverlapProofs = nullptr;
  /// Called on the main thread after batch `done` of `batches`; returns true to abort.
  std::function<bool(int done, int batches)> Progress;
};

/// The integration's counts of cells over all ranks (doubles: exact up to 2^53).
struct IntegrationTotals
{
  double CellsUsed = 0.0;
  double CellsEmpty = 0.0;
  double CellsCollapsed = 0.0;
};

/// What the rays integrate to. After Integrate: this rank's share; after Reduce: the sums
/// on rank 0 (other ranks' are left unspecified), every count over all ranks.
struct IntegrationResult
{
  flowimaging::HugeVector<double> Sums;          // per ray (j nx + i): NumberOfQuantities sums
  flowimaging::HugeVector<double> OverlapLength; // per ray, when measured (else empty)
  double OverlapStretches = 0.0;  // stretches of rays covered by several blocks
  double OverlapCandidates = 0.0; // cells that went through overlap resolution
  IntegrationTotals Cells;
  std::vector<double> RankWork;      // integration work per rank
  double BytesSent = 0.0;            // bytes this rank sent (after Reduce: all ranks)
  bool Aborted = false;              // this rank stopped on the Progress callback's word
};

class IntegrationStrategy
{
public:
  static std::unique_ptr<IntegrationStrategy> New(
    StrategyKind kind, const Parallel& par, const IntegrationJob& job);
  virtual ~IntegrationStrategy() = default;

  /// Sets up `integrator` for the job: overlap rule, fixed step, threads, then its
  /// footprints and overlap candidates. Returns whether job.OverlapProofs served the
  /// candidate search.
  static bool Prepare(const IntegrationJob& job, flowimaging::RayIntegrator& integrator);

  /// This rank's share of the ray sums into `result`, from `prepared` (this rank's cells,
  /// after Prepare). Collective.
  virtual void Integrate(flowimaging::RayIntegrator& prepared, IntegrationResult& result) = 0;

  /// The shares of all ranks: sums onto rank 0, counts and work onto every rank, with
  /// `cells` (this rank's counts) summed into result.Cells. Collective.
  void Reduce(const flowimaging::IntegrationCounts& cells, IntegrationResult& result) const;

protected:
  IntegrationStrategy(const Parallel& par, const IntegrationJob& job);
  /// An empty result of the job's size: zero sums for every ray, work for every rank.
  void Allocate(IntegrationResult& result) const;
  /// Integrates the regions of `with` into `result`, in batches that report progress and
  /// stop early when the Progress callback asks to abort.
  void IntegrateRegions(const flowimaging::RayIntegrator& with, IntegrationResult& result) const;

  const Parallel& Par;
  const IntegrationJob& Job;
};

/// Whether a block held by one rank may overlap, in volume, a block of another key held by
/// another rank (collective; every rank gets the same answer): then only region
/// partitioning brings a ray's cells together to resolve overlaps. With `instances` (the
/// scene's, vtkFlowImagingScene.h; empty: the data alone), every instance of a leaf is a
/// block of its own (key: flat index * instances + instance), boxed by the images of its
/// box's corners.
bool BlocksMayOverlapAcrossRanks(const Parallel& par, const std::vector<Leaf>& leaves,
  const std::vector<SceneInstance>& instances = {});

} // namespace flowimaging_vtk
#endif
