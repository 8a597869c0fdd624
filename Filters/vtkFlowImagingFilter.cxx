// vtkFlowImagingFilter: RequestData drives the phases, each a method below or a helper
// of Filters/Private:
//   1. The scene: settings, input bounds and counts, density array, scene model (a
//      planar 2-D input becomes the 3-D mesh of its span; vtkFlowImagingScene), image
//      plane, step.
//   2. Ghost layers for field-space derivatives across block interfaces and ranks
//      (vtkFlowImagingGhosts), skipped when integrating since they are marked
//      DUPLICATECELL.
//   3. Extraction of every leaf into core records (view coordinates, n - n0 and its
//      derivatives; vtkFlowImagingExtract).
//   4. Integration through a parallel strategy (vtkFlowImagingStrategy): footprints ->
//      balanced regions -> chord integration per region, on threads, one traversal for
//      every quantity the mode needs.
//   5. Optics and validity on the (super-sampled) ray grid.
//   6. The output: pixel averages and field data (vtkFlowImagingOutput).
#include "vtkFlowImagingFilter.h"

#include "AxisymmetricIntegration.h"
#include "Derivatives.h"
#include "HugePages.h"
#include "ImagePlane.h"
#include "LatticeColumns.h"
#include "Optics.h"
#include "RayIntegration.h"
#include "RayMapping.h"
#include "RefractedRays.h"
#include "vtkFlowImagingAxisymmetric.h"
#include "vtkFlowImagingBackground.h"
#include "vtkFlowImagingExtract.h"
#include "vtkFlowImagingGhosts.h"
#include "vtkFlowImagingOutput.h"
#include "vtkFlowImagingParallel.h"
#include "vtkFlowImagingRefraction.h"
#include "vtkFlowImagingScene.h"
#include "vtkFlowImagingStrategy.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkDataSet.h>
#include <vtkDataSetAttributes.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkMultiProcessController.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkMath.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkUniformGridAMR.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

vtkStandardNewMacro(vtkFlowImagingFilter);

namespace
{
using flowimaging_vtk::AddDouble;
using flowimaging_vtk::AddDoubles;
using flowimaging_vtk::AddString;
using flowimaging_vtk::Leaf;

// Largest accepted pixel count per axis, and rays per image (after supersampling): an
// image of 2^26 rays with 3 quantities needs about 1.6 GB of accumulators.
constexpr int kMaxResolution = 16384;
constexpr double kMaxRays = double(1 << 26);
// Regions per thread when NumberOfRegions is automatic: enough for load balance.
constexpr int kRegionsPerThread = 8;
// |L lap OPD| above which the linear shadowgraph is reported invalid (it needs << 1).
constexpr double kLinearShadowgraphLimit = 0.1;
// A planar scene's points lie within this fraction of the input's size of their plane
// (float coordinates round at about 1e-7 of their magnitude).
constexpr double kPlanarTolerance = 1e-6;
// ... and the view direction within this angle (rad, as |d x m|) of the plane's normal.
constexpr double kSpanAlignment = 1e-5;
// An axisymmetric scene's axis lies in the data's plane within this angle (rad) and
// within kPlanarTolerance of the size; its points reach across the axis by at most
// kPlanarTolerance of the size; views within this angle (rad) of the axis are refused.
constexpr double kAxisInPlane = 1e-5;
constexpr double kAxisAlignment = 1e-6;
// The share of the meridian plane covered twice above which the filter warns (a sample
// may fall on a non-conforming interface between blocks: 1 in 65536 is no overlap).
constexpr double kMeridianOverlapWarning = 1e-3;
// Points within this fraction of the input's size of a symmetry plane lie on it and map
// to themselves exactly (float coordinates round at about 6e-8 of their magnitude).
constexpr double kSymmetryPlaneTolerance = 1e-7;
// The most symmetry planes (an eighth model) and periodic copies a scene may have.
constexpr int kMaxSymmetryPlanes = 3;
constexpr int kMaxPeriodicCopies = 1024;
// Periodic copies round their points to 2^-30 of the input's size: coarser than the
// rounding of a rotation (about 1e-16 of it), far finer than any cell.
constexpr int kPeriodicLatticeBits = 30;

// A vector as "(x, y, z)", components below 1e-12 written as 0.
std::string VectorText(const double v[3])
{
  std::ostringstream text;
  text << std::setprecision(6) << "(";
  for (int a = 0; a < 3; ++a)
    text << (a ? ", " : "") << (std::abs(v[a]) < 1e-12 ? 0.0 : v[a]);
  text << ")";
  return text.str();
}

const char* ModeName(int mode)
{
  return flowimaging::OpticalModeName(static_cast<flowimaging::OpticalMode>(mode));
}

const char* SceneModelName(int model)
{
  switch (model)
  {
    case vtkFlowImagingFilter::PLANAR:
      return "Planar";
    case vtkFlowImagingFilter::AXISYMMETRIC:
      return "Axisymmetric";
    default:
      return "Volume";
  }
}

// RayModel 'Refracted': every rank's cells traced on rank 0 (no ParallelStrategy applies).
constexpr int kGatherOnRoot = 3;

const char* StrategyName(int strategy)
{
  switch (strategy)
  {
    case kGatherOnRoot:
      return "Gather On Rank 0";
    case vtkFlowImagingFilter::REGION_PARTITION:
      return "Region Partition";
    case vtkFlowImagingFilter::SUM_COMPOSITE:
      return "Sum Composite";
    default:
      return "Auto";
  }
}

const char* OverlapRuleName(int rule)
{
  return flowimaging::OverlapRuleName(static_cast<flowimaging::OverlapRule>(rule));
}

// The default density array: a density-like name, else the active scalars, else the first
// one-component numeric array (point data before cell data, first leaf that has one).
bool DefaultDensity(const std::vector<Leaf>& leaves, std::string& name, bool& onPoints)
{
  static const char* const names[] = { "Density", "density", "rho", "RHO" };
  for (int rule = 0; rule < 3; ++rule)
    for (const Leaf& leaf : leaves)
      for (int association = 0; association < 2; ++association)
      {
        vtkDataSetAttributes* attributes = association == 0
          ? static_cast<vtkDataSetAttributes*>(leaf.Data->GetPointData())
          : static_cast<vtkDataSetAttributes*>(leaf.Data->GetCellData());
        vtkDataArray* found = nullptr;
        if (rule == 0)
        {
          for (const char* candidate : names)
            if ((found = attributes->GetArray(candidate)))
              break;
        }
        else if (rule == 1)
          found = attributes->GetScalars();
        else
          for (int a = 0; a < attributes->GetNumberOfArrays() && !found; ++a)
          {
            vtkDataArray* array = attributes->GetArray(a);
            if (array && array->GetNumberOfComponents() == 1 &&
              std::string(array->GetName() ? array->GetName() : "") !=
                vtkDataSetAttributes::GhostArrayName())
              found = array;
          }
        if (found && found->GetName() && found->GetNumberOfComponents() == 1)
        {
          name = found->GetName();
          onPoints = association == 0;
          return true;
        }
      }
  return false;
}

} // namespace

struct vtkFlowImagingFilter::Internals
{
  std::vector<std::pair<std::string, double>> Species;
  std::vector<double> SymmetryPlanes;       // 6 numbers each, as given
  flowimaging_vtk::GhostCache Ghosts;       // the ghost layers of the last update
  flowimaging_vtk::SymmetryLayerCache SymmetryLayers; // its layers at planes and seams
  flowimaging_vtk::DiagonalCache Diagonals; // the quad diagonals of its blocks
  flowimaging_vtk::DerivativeCache WorldGradients; // its structured blocks' derivatives
  flowimaging_vtk::ExtrusionCache Extrusion; // PLANAR: its extruded leaves
  flowimaging_vtk::ValueBuffers Buffers;     // its point-value arrays, to be filled again
  flowimaging_vtk::BackgroundPicture Picture; // BOS: the background picture read last
  // The overlap candidate search over all of its cells, for other views of them, and
  // what the cells were made of (OverlapProofsKey).
  flowimaging::RayIntegrator::OverlapProofs OverlapProofs;
  std::vector<std::uint64_t> OverlapProofsKey;
  // AXISYMMETRIC: the revolved triangles of the last update, their gradients, counts and
  // overlaps resolved between blocks: what the data and the settings of RevolvedKey make,
  // whatever the view (IntegrateAxisymmetric).
  struct RevolvedMesh
  {
    std::vector<flowimaging::RevolvedTriangle> Triangles;
    std::vector<flowimaging::RevolvedGradient> Gradients;
    flowimaging_vtk::RevolvedCounts Counts;
    flowimaging_vtk::MeridianResolution Resolved;
    double Overlap = 0.0;
    std::int64_t Singular = 0;
  };
  RevolvedMesh Revolved;
  std::vector<std::uint64_t> RevolvedKey;
  void ClearRevolved()
  {
    this->Revolved = RevolvedMesh();
    this->RevolvedKey.clear();
  }

  // Forget all that is kept between updates (CacheBetweenUpdates off).
  void Clear()
  {
    this->ClearVolume();
    this->ClearRevolved();
  }
  // ... all but the axisymmetric scene's (which the volume path does not use).
  void ClearVolume()
  {
    this->Ghosts.Clear();
    this->SymmetryLayers.Clear();
    this->Diagonals.Clear();
    this->WorldGradients.Clear();
    this->Extrusion.Clear();
    this->Buffers.Clear();
    this->Picture.Clear();
    this->OverlapProofs = flowimaging::RayIntegrator::OverlapProofs();
    this->OverlapProofsKey.clear();
  }
};

vtkCxxSetObjectMacro(vtkFlowImagingFilter, Controller, vtkMultiProcessController);

vtkFlowImagingFilter::vtkFlowImagingFilter()
  : Internal(new Internals)
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(1);
  this->SetController(vtkMultiProcessController::GetGlobalController());
}

vtkFlowImagingFilter::~vtkFlowImagingFilter()
{
  this->SetController(nullptr);
  this->SetBackgroundImageFile(nullptr);
}

void vtkFlowImagingFilter::SetImageCenter(double x, double y, double z)
{
  // Only a new value turns UseInputCenter off: ParaView pushes the (unchanged) initial
  // value when a proxy is first updated, which must keep the input-centred default.
  if (this->ImageCenter[0] != x || this->ImageCenter[1] != y || this->ImageCenter[2] != z)
  {
    this->ImageCenter[0] = x;
    this->ImageCenter[1] = y;
    this->ImageCenter[2] = z;
    this->UseInputCenter = false;
    this->Modified();
  }
}

void vtkFlowImagingFilter::AddSpecies(const char* array, double constant)
{
  this->Internal->Species.emplace_back(array ? array : "", constant);
  this->Modified();
}

void vtkFlowImagingFilter::RemoveAllSpecies()
{
  if (!this->Internal->Species.empty())
  {
    this->Internal->Species.clear();
    this->Modified();
  }
}

int vtkFlowImagingFilter::GetNumberOfSpecies() const
{
  return static_cast<int>(this->Internal->Species.size());
}

void vtkFlowImagingFilter::AddSymmetryPlane(
  double ox, double oy, double oz, double nx, double ny, double nz)
{
  // Checked when the filter runs (a zero normal, more than 3 planes), with a message.
  this->Internal->SymmetryPlanes.insert(
    this->Internal->SymmetryPlanes.end(), { ox, oy, oz, nx, ny, nz });
  this->Modified();
}

void vtkFlowImagingFilter::RemoveAllSymmetryPlanes()
{
  if (!this->Internal->SymmetryPlanes.empty())
  {
    this->Internal->SymmetryPlanes.clear();
    this->Modified();
  }
}

int vtkFlowImagingFilter::GetNumberOfSymmetryPlanes() const
{
  return static_cast<int>(this->Internal->SymmetryPlanes.size() / 6);
}

bool vtkFlowImagingFilter::GetSymmetryPlane(int i, double plane[6]) const
{
  if (i < 0 || i >= this->GetNumberOfSymmetryPlanes())
    return false;
  std::copy_n(&this->Internal->SymmetryPlanes[6 * std::size_t(i)], 6, plane);
  return true;
}

bool vtkFlowImagingFilter::ValidResolution(std::string* error) const
{
  const int nx = this->Resolution[0], ny = this->Resolution[1], k = this->Supersampling;
  if (nx >= 1 && ny >= 1 && nx <= kMaxResolution && ny <= kMaxResolution &&
    double(nx) * ny * k * k <= kMaxRays)
    return true;
  std::ostringstream msg;
  msg << "resolution " << nx << " x " << ny << " with supersampling " << k
      << " is out of range: each axis must be in [1, " << kMaxResolution
      << "] and the rays (nx ny k^2) at most " << kMaxRays;
  *error = msg.str();
  return false;
}

int vtkFlowImagingFilter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Remove(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE());
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataSet");
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkCompositeDataSet");
  return 1;
}

int vtkFlowImagingFilter::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  // A resolution out of range announces a one-pixel extent (RequestData then refuses it
  // with a message, before any allocation): requests made downstream meanwhile stay
  // inside every later extent, so fixing the value restores the pipeline.
  std::string error;
  const bool valid = this->ValidResolution(&error);
  const int nx = valid ? this->Resolution[0] : 1, ny = valid ? this->Resolution[1] : 1;
  const int extent[6] = { 0, nx - 1, 0, ny - 1, 0, 0 };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  // Spacing and origin are final here when the image size is given; a fitted size is
  // known only from the data and is set on the output in RequestData.
  const double w = this->ImageSize[0] > 0 ? this->ImageSize[0] : double(nx);
  const double h = this->ImageSize[1] > 0 ? this->ImageSize[1] : double(ny);
  const double spacing[3] = { w / nx, h / ny, 1.0 };
  const double origin[3] = { -0.5 * w + 0.5 * spacing[0], -0.5 * h + 0.5 * spacing[1], 0.0 };
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, VTK_DOUBLE, 1);

  // Pipeline time passes through.
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (inInfo && inInfo->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS()))
    outInfo->CopyEntry(inInfo, vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  else
    outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  if (inInfo && inInfo->Has(vtkStreamingDemandDrivenPipeline::TIME_RANGE()))
    outInfo->CopyEntry(inInfo, vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  else
    outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  return 1;
}

int vtkFlowImagingFilter::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // Every ray may cross any cell: ask for the whole input, never the output's extent
  // (vtkImageAlgorithm's default, which fails for non-image inputs).
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (!inInfo)
    return 1;
  if (inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
      inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()), 6);
  else
    inInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT());
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  // Ghost levels: none. Field-space derivatives need neighbours across piece boundaries
  // and block interfaces, and RequestData builds them itself whatever the input carries:
  // structured pieces lose the ghost cells they come with and get two layers from
  // vtkGhostCellsGenerator (a reader's lie only inside each block, never across block
  // interfaces); unstructured pieces exchange two layers of boundary cells after
  // extraction, the same neighbours that ghost cells from a reader would add, and least
  // squares sees each neighbour once either way. Asked-for ghost cells would only be read,
  // stored, copied when stripped and skipped. 0 also replaces what consumers of the image
  // ask for: ghost levels of the image say nothing about the input.
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP(),
      outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()));
  return 1;
}

namespace
{
// ExtractCounts summed over ranks.
struct CellTotals
{
  double Cells3D = 0.0;
  double LowerDimension = 0.0;
  double Skipped = 0.0; // DUPLICATECELL, HIDDENCELL or REFINEDCELL
  double Generic = 0.0;
  double SingularGradients = 0.0;
  // What came from the last update (CacheBetweenUpdates), summed over the ranks: ranks
  // that took the ghost layers or the planar extrusion, blocks whose quad diagonals and
  // structured blocks whose world derivatives were kept.
  double ReusedGhostLayers = 0.0, ReusedExtrusion = 0.0;
  double ReusedDiagonals = 0.0, ReusedDerivatives = 0.0;
};

// The images on the (super-sampled) ray grid, on the rank that holds the image; the
// mode's arrays only (others empty).
struct RayImages
{
  flowimaging::HugeVector<double> Opd, EpsS, EpsT, Laplacian, Fringe, Intensity;
  // The colour filter's RGB; the BOS reference background and the dots' displacement.
  flowimaging::HugeVector<double> Red, Green, Blue, Reference, ShiftI, ShiftJ;
  int StrideS = 1, StrideT = 1; // image-space derivative stencils, rays per axis
};

// Is the picture to be trusted? The measures, over all ranks.
struct Validity
{
  double AliasedFraction = 0.0;        // interferogram pixels whose fringes alias
  double MaxDeflection = 0.0;          // rad
  double MaxDisplacement = 0.0;        // ray drift inside the object
  double MaxShadowgraphContrast = 0.0; // |L lap OPD|
};
} // namespace

// The state of one RequestData, handed from phase to phase.
struct vtkFlowImagingFilter::Run
{
  Run(vtkMultiProcessController* controller, vtkDataObject* input, vtkFlowImagingFilter* self)
    : Par(controller)
    , Input(input)
    , Ghosts(this->Par, controller, self)
  {
  }
  double PixelSize() const { return std::min(this->Width / this->Nx, this->Height / this->Ny); }

  flowimaging_vtk::Parallel Par;
  vtkDataObject* Input;
  int Nx = 1, Ny = 1, K = 1; // pixels, rays per pixel and axis
  flowimaging::OpticsSettings Optics;
  // The scene: the input (global bounds and counts), its density and the view.
  std::vector<Leaf> Leaves;
  double Bounds[6] = { VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX,
    VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX };
  double OwnedCellCount = 1.0; // cells without ghost copies, over all ranks (at least 1)
  double PlanarArea = 0.0;     // PLANAR: the input's bounding box seen along the span
  std::vector<vtkSmartPointer<vtkDataSet>> Extruded; // PLANAR: the leaves' storage
  bool ReusedExtrusion = false;                      // ... kept from the last update
  // AXISYMMETRIC: the meridian frame, this rank's revolved triangles and their counts.
  flowimaging_vtk::MeridianFrame Meridian;
  std::vector<flowimaging::RevolvedTriangle> Triangles;
  std::vector<flowimaging::RevolvedGradient> RevolvedGradients; // Field Space: one per triangle
  flowimaging_vtk::RevolvedCounts Revolved;
  double RevolvedTriangles = 0.0; // over all ranks
  double MeridianOverlap = 0.0;   // the share of the covered meridian plane covered twice
  flowimaging_vtk::MeridianResolution MeridianResolved; // OverlapRule between 2-D blocks
  double ReusedRevolvedTriangles = 0.0; // ... all of them kept from the last update (ranks)
  // VOLUME: the scene's instances (the first: the data as they are), the unit symmetry
  // planes (6 numbers each) and their tolerance, and the storage of the structured
  // leaves given ghost layers at planes and periodic seams for derivatives.
  std::vector<flowimaging_vtk::SceneInstance> Instances;
  std::vector<double> UnitPlanes;
  double PlaneTolerance = 0.0;
  std::vector<vtkSmartPointer<vtkDataSet>> SymmetryLayered;
  std::string DensityName;
  bool OnPoints = true;
  flowimaging::ImagePlane Plane;
  double Width = 0.0, Height = 0.0; // the image's size
  double Diagonal = 0.0, MeanCellEdge = 0.0;
  double FoldedLayers = 1.0; // > 1: the one block folded into a layer of column sums
  double ReusedOverlapSearch = 0.0; // ranks whose overlap candidate search was kept
  double Step = 0.0; // FIXED_STEP's step, else 0
  bool NeedsDerivatives = false, FieldSpace = false;
  flowimaging_vtk::ExtractSettings Settings;
  // Ghost layers and extraction.
  flowimaging_vtk::Ghosts Ghosts;
  std::vector<flowimaging_vtk::BlockRecords> Records;
  std::vector<flowimaging::Mesh> Meshes;
  flowimaging_vtk::ExtractCounts Counts; // this rank's
  CellTotals Cells;                       // over all ranks
  // Integration, optics, validity.
  int Strategy = AUTO_STRATEGY;
  int ThreadRegions = 1;
  flowimaging_vtk::IntegrationResult Rays;
  RayImages Images;
  Validity Valid;
  // REFRACTED: the measures of the traced rays (their arrays moved to Images).
  flowimaging_vtk::RefractedImages Refraction;
  double RefractedTets = 0.0;
  // BACKGROUND_ORIENTED_SCHLIEREN: the dots' diameter and density used.
  double BackgroundDot[2] = { 0.0, 0.0 };
  double ApertureBlur = 0.0; // the disc the camera's aperture blurs the flow over (length)
  // ... with BackgroundImageFile: the picture (on rank 0) and its size on the background
  // (every rank).
  bool HasPicture = false;
  const flowimaging_vtk::BackgroundPicture* Picture = nullptr;
  double PicturePixels[2] = { 0.0, 0.0 }; // its width and height in pixels
  double PictureSize[2] = { 0.0, 0.0 };   // ... and on the background (length)
};

int vtkFlowImagingFilter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkDataObject* input = vtkDataObject::GetData(inputVector[0]->GetInformationObject(0));
  vtkImageData* output = vtkImageData::GetData(outputVector->GetInformationObject(0));
  if (!output)
  {
    vtkErrorMacro("output is not a vtkImageData");
    return 0;
  }
  output->Initialize();
  // Every rank takes every phase, with or without data. A phase fails on every rank or on
  // none: its rules are evaluated alike on global values, or this rank's verdict is agreed
  // with an all-reduce, so no rank leaves while others wait in a collective.
  if (!this->CacheBetweenUpdates)
    this->Internal->Clear();
  Run run(this->Controller, input, this);
  auto stop = [output]() {
    output->Initialize();
    return 0;
  };
  // 1. The scene: settings, input, density array, scene model (a planar input becomes the
  //    3-D mesh of its span), image plane and integration step.
  if (!this->ValidateSettings(run) || !this->LoadBackgroundImage(run) ||
    !this->ResolveInput(run) || !this->ResolveDensity(run) || !this->ResolveScene(run) ||
    !this->ResolveImagePlane(run) || !this->ResolveStep(run))
    return stop();
  this->ResolveQuantities(run);
  // 2-4. Volume and planar scenes: ghost layers for field-space derivatives across pieces,
  //      extraction into the core's records, integration through the parallel strategy.
  //      An axisymmetric scene: its revolved triangles, integrated exactly, summed.
  //      Refracted rays: the cells gathered on rank 0, traced, the images formed there.
  const bool refracted = this->RayModel == REFRACTED;
  if (this->SceneModel != AXISYMMETRIC)
    this->Internal->ClearRevolved(); // (an axisymmetric scene's, of no use here)
  if (this->SceneModel == AXISYMMETRIC ? !this->IntegrateAxisymmetric(run)
        : refracted                    ? !this->IntegrateRefracted(run)
                                       : !this->IntegrateVolume(run))
    return stop();
  this->UpdateProgress(0.9);
  // 5. Optics and validity on the ray grid (refracted rays: made with their images).
  if (refracted)
  {
    if (this->OpticalMode == BACKGROUND_ORIENTED_SCHLIEREN)
      this->ApplyBackground(run);
    this->CheckRefractedValidity(run);
  }
  else
  {
    this->ComputeRayQuantities(run);
    this->ApplyOptics(run);
    this->CheckValidity(run);
  }
  // 6. The output image.
  this->AssembleOutput(run, output);
  // The point values' and the images' arrays serve the next update (a new view of the
  // same data); those of earlier ones that this one did not take are released.
  if (this->CacheBetweenUpdates)
  {
    for (auto& block : run.Records)
      this->Internal->Buffers.Give(std::move(block.Values));
    for (auto* image : { &run.Images.Opd, &run.Images.EpsS, &run.Images.EpsT,
           &run.Images.Laplacian, &run.Images.Fringe, &run.Images.Intensity })
      this->Internal->Buffers.Give(std::move(*image));
    this->Internal->Buffers.Retire();
  }
  this->UpdateProgress(1.0);
  return 1;
}

namespace
{
// The colour filter's RGB of every ray, from its deflection angles (or, for refracted
// rays, exit slopes tan(eps)) in EpsS, EpsT (Documentation/physics.md section 4).
void ColourRays(const flowimaging::OpticsSettings& optics, bool slopes, RayImages& images)
{
  const std::size_t rays = images.EpsS.size();
  for (auto* channel : { &images.Red, &images.Green, &images.Blue })
    channel->resize(rays);
  flowimaging_vtk::ThreadedFor(0, vtkIdType(rays), 65536, [&](vtkIdType p0, vtkIdType p1) {
    for (vtkIdType p = p0; p < p1; ++p)
    {
      double rgb[3];
      if (slopes)
        flowimaging::RainbowColour(optics.FocalLength * images.EpsS[p],
          optics.FocalLength * images.EpsT[p], optics.ColourFilterRadius, rgb);
      else
        flowimaging::SchlierenColour(optics, images.EpsS[p], images.EpsT[p], rgb);
      images.Red[p] = rgb[0];
      images.Green[p] = rgb[1];
      images.Blue[p] = rgb[2];
    }
  });
}
} // namespace

bool vtkFlowImagingFilter::IntegrateVolume(Run& run)
{
  // 2. Ghost layers for field-space derivatives across pieces.
  this->BuildGhostLayers(run);
  this->UpdateProgress(0.1);
  // 3. Extraction into the core's records.
  if (!this->ExtractRecords(run))
    return false;
  this->UpdateProgress(0.3);
  // 4. Integration through the parallel strategy.
  return this->IntegrateRays(run);
}

bool vtkFlowImagingFilter::IntegrateRefracted(Run& run)
{
  // (Documentation/physics.md section 12.) The cells' records as for straight rays (no
  // derivatives: a bent ray's deflection is its own), every rank's on rank 0, which
  // builds the tracer, traces the lattice of rays on its threads in batches of rows
  // (between them progress is reported and an abort honoured) and forms the images.
  this->BuildGhostLayers(run);
  if (!this->ExtractRecords(run))
    return false;
  this->UpdateProgress(0.2);
  flowimaging_vtk::IntegrationResult& result = run.Rays;
  result = flowimaging_vtk::IntegrationResult();
  result.RankWork.assign(std::size_t(run.Par.Size()), 0.0);
  run.Strategy = kGatherOnRoot;
  flowimaging_vtk::BlockRecords remote;
  flowimaging_vtk::GatherCellsOnRoot(
    run.Par, run.Plane, run.Meshes, run.OnPoints, remote, &result.BytesSent);
  // Cells held, for the counts (each rank its own, before the gathering).
  for (const flowimaging::Mesh& mesh : run.Meshes)
  {
    const std::int64_t n = flowimaging::NumberOfMeshCells(mesh);
    for (std::int64_t c = 0; c < n; ++c)
      result.Cells.CellsUsed += !mesh.CellSkip || !mesh.CellSkip[c] ? 1.0 : 0.0;
  }
  const bool root = run.Par.Rank() == 0;
  std::vector<flowimaging::Mesh> meshes;
  std::unique_ptr<flowimaging::RefractedRayTracer> tracer;
  flowimaging_vtk::RefractionSettings settings;
  settings.Optics = run.Optics;
  settings.AmbientIndex = 1.0 + this->GladstoneDaleConstant * this->ReferenceDensity;
  bool built = true;
  if (root)
  {
    meshes = run.Meshes;
    if (!remote.Kinds.empty())
      meshes.push_back(remote.AsMesh());
    tracer.reset(new flowimaging::RefractedRayTracer(meshes, settings.AmbientIndex));
    // Cells without world-coordinate diagonals split as the straight path splits them.
    tracer->SetDiagonalQuantum(flowimaging::RefractedRayTracer::DiagonalQuantumFor(
      std::max(run.Plane.GetWidth(), run.Plane.GetHeight())));
    std::string error;
    const flowimaging::RangeRunner threads = [](std::int64_t n, std::int64_t grain,
                                               const std::function<void(std::int64_t, std::int64_t)>& fn) {
      flowimaging_vtk::ThreadedFor(0, n, grain, [&](vtkIdType b, vtkIdType e) { fn(b, e); });
    };
    built = tracer->Build(threads, &error);
    if (!built)
      vtkErrorMacro(<< "refracted rays: " << error);
    run.RefractedTets = double(tracer->GetNumberOfTets());
    if (built && tracer->GetNumberOfCrowdedFaces() > 0)
      vtkWarningMacro(<< tracer->GetNumberOfCrowdedFaces()
                      << " tetrahedron faces lie on top of others: the input's cells overlap "
                         "exactly (the same cells twice, e.g. ghost copies not marked "
                         "DUPLICATECELL); refracted rays cross them slowly and may be lost");
  }
  if (!run.Par.AllOk(built))
    return false;
  this->UpdateProgress(0.3);
  if (root)
  {
    flowimaging_vtk::RefractedLattice lattice(run.Plane, *tracer, settings);
    const int rows = lattice.GetNumberOfRows();
    const int batches = std::max(1, std::min(10, rows / 16));
    for (int b = 0; b < batches && !result.Aborted; ++b)
    {
      flowimaging_vtk::ThreadedFor(vtkIdType(rows) * b / batches,
        vtkIdType(rows) * (b + 1) / batches, 1,
        [&](vtkIdType first, vtkIdType last) { lattice.TraceRows(int(first), int(last)); });
      this->UpdateProgress(0.3 + 0.55 * (b + 1) / batches);
      result.Aborted = this->GetAbortExecute() != 0;
    }
    if (!result.Aborted)
      lattice.FormImages(run.Refraction);
    result.RankWork[0] = run.Refraction.Rays;
  }
  if (!run.Par.AllOk(!result.Aborted))
  {
    if (root)
      vtkWarningMacro("aborted: no image");
    return false;
  }
  flowimaging_vtk::RefractedImages& traced = run.Refraction;
  RayImages& images = run.Images;
  images.Opd = std::move(traced.Opd);
  images.EpsS = std::move(traced.EpsS);
  images.EpsT = std::move(traced.EpsT);
  images.Laplacian = std::move(traced.Laplacian);
  images.Fringe = std::move(traced.Fringe);
  images.Intensity = std::move(traced.Intensity);
  images.Red = std::move(traced.Red);
  images.Green = std::move(traced.Green);
  images.Blue = std::move(traced.Blue);
  run.Par.AllSum({ &result.Cells.CellsUsed, &result.BytesSent, &run.RefractedTets });
  run.Par.AllSum(result.RankWork);
  run.ThreadRegions = flowimaging_vtk::NumberOfThreads();
  return true;
}

void vtkFlowImagingFilter::CheckRefractedValidity(Run& run) const
{
  // The measures of the traced rays, shared by the ranks (rank 0 traced them all).
  flowimaging_vtk::RefractedImages& r = run.Refraction;
  run.Par.AllMax({ &r.MaxDrift, &r.MaxExitAngle, &r.MaxSlope, &r.Reflected, &r.Stuck,
    &r.Crossings, &r.Rays, &r.LightSource, &r.LightOutside });
  Validity& v = run.Valid;
  v.MaxDeflection = r.MaxSlope;
  v.MaxDisplacement = r.MaxDrift;
  if (run.Par.Rank() != 0)
    return;
  if (r.Stuck > 0)
    vtkWarningMacro(<< r.Stuck << " of " << r.Rays
                    << " rays could not be traced to the end (the tracer's step limit): "
                       "they bring no light to the image");
  if (r.Reflected > 0)
    vtkWarningMacro(<< r.Reflected << " of " << r.Rays
                    << " rays turned back inside the data (total internal reflection): "
                       "they bring no light to the image");
}

bool vtkFlowImagingFilter::FailAll(const Run& run, const std::string& message) const
{
  if (run.Par.Rank() == 0)
    vtkErrorMacro(<< message);
  return false;
}

bool vtkFlowImagingFilter::ValidateSettings(Run& run) const
{
  run.Nx = this->Resolution[0];
  run.Ny = this->Resolution[1];
  run.K = this->Supersampling;
  std::string error;
  if (!this->ValidResolution(&error))
    return this->FailAll(run, error);
  if (this->ImageSize[0] < 0 || this->ImageSize[1] < 0 || !std::isfinite(this->ImageSize[0]) ||
    !std::isfinite(this->ImageSize[1]))
    return this->FailAll(run, "image size must be non-negative and finite (0 = fit the input)");
  if (!std::isfinite(this->GladstoneDaleConstant) || !std::isfinite(this->ReferenceDensity))
    return this->FailAll(run, "Gladstone-Dale constant and reference density must be finite");
  flowimaging::OpticsSettings& optics = run.Optics;
  optics.Mode = static_cast<flowimaging::OpticalMode>(this->OpticalMode);
  optics.Scale = static_cast<flowimaging::IntensityScale>(this->IntensityScale);
  optics.Wavelength = this->Wavelength;
  optics.FringeTilt = this->FringeTilt;
  optics.HorizontalFringes = this->FringeOrientation == HORIZONTAL;
  optics.KnifeEdgeAngle = this->KnifeEdgeAngle;
  optics.ScreenDistance = this->ScreenDistance;
  optics.FocalLength = this->FocalLength;
  optics.SourceImageHeight = this->SourceImageHeight;
  optics.CutoffHeight = this->CutoffHeight;
  optics.Cutoff = static_cast<flowimaging::SchlierenCutoff>(this->SchlierenCutoff);
  optics.GradedFilterWidth = this->GradedFilterWidth;
  optics.ColourFilterRadius = this->ColourFilterRadius;
  if (!optics.Validate(&error))
    return this->FailAll(run, error);
  if (this->OpticalMode == BACKGROUND_ORIENTED_SCHLIEREN)
  {
    flowimaging::BOSGeometry bos;
    bos.ObjectDistance = this->CameraDistance;
    bos.BackgroundDistance = this->BackgroundDistance;
    bos.FocalLength = this->CameraFocalLength;
    if (!bos.Validate(&error))
      return this->FailAll(run, "background-oriented schlieren: " + error);
    if (!(this->CameraFNumber >= 0) || !std::isfinite(this->CameraFNumber))
      return this->FailAll(run, "CameraFNumber must be finite and >= 0 (0: a pinhole camera)");
    if (!(this->DotDiameter >= 0) || !std::isfinite(this->DotDiameter) ||
      !(this->DotDensity >= 0) || !std::isfinite(this->DotDensity))
      return this->FailAll(run, "DotDiameter and DotDensity must be finite and >= 0 (0: "
                                "automatic)");
    if (!(this->BackgroundImageSize[0] >= 0) || !std::isfinite(this->BackgroundImageSize[0]) ||
      !(this->BackgroundImageSize[1] >= 0) || !std::isfinite(this->BackgroundImageSize[1]))
    {
      std::ostringstream msg;
      msg << "BackgroundImageSize (" << this->BackgroundImageSize[0] << ", "
          << this->BackgroundImageSize[1] << ") must be finite and >= 0: the picture's width "
          << "and height on the background, m (0: fitted)";
      return this->FailAll(run, msg.str());
    }
  }
  for (const auto& species : this->Internal->Species)
    if (species.first.empty() || !std::isfinite(species.second))
      return this->FailAll(run, "every species needs a mass-fraction array name and a finite K_i");
  if (this->SceneModel == PLANAR && !(this->SpanLength > 0 && std::isfinite(this->SpanLength)))
    return this->FailAll(run, "SpanLength must be positive and finite: it is the span L of the "
                              "planar solution (data length unit)");
  return this->ValidateRefracted(run) && this->ValidateInstances(run);
}

bool vtkFlowImagingFilter::LoadBackgroundImage(Run& run)
{
  // BOS with BackgroundImageFile: the picture, read on rank 0 (which forms the images),
  // kept between updates while the file is unchanged; its size on the background is
  // fitted once the image's width is known (ApplyBackground). The verdict is agreed.
  run.HasPicture = false;
  run.Picture = nullptr;
  const bool wanted = this->OpticalMode == BACKGROUND_ORIENTED_SCHLIEREN &&
    this->BackgroundImageFile && *this->BackgroundImageFile;
  if (!wanted)
    return true;
  std::string error;
  bool ok = true;
  if (run.Par.Rank() == 0)
  {
    ok = flowimaging_vtk::ReadBackgroundPicture(
      this->BackgroundImageFile, this->Internal->Picture, &error);
    if (!ok)
      vtkErrorMacro(<< "background-oriented schlieren: " << error);
  }
  if (!run.Par.AllOk(ok))
    return false;
  // The picture's pixels (height / width: its aspect ratio) on every rank.
  double pixels[2] = { 0.0, 0.0 };
  if (run.Par.Rank() == 0)
  {
    run.Picture = &this->Internal->Picture;
    pixels[0] = run.Picture->Width;
    pixels[1] = run.Picture->Height;
  }
  run.Par.AllMax(pixels, 2);
  run.PicturePixels[0] = pixels[0];
  run.PicturePixels[1] = pixels[1];
  run.HasPicture = true;
  return true;
}

bool vtkFlowImagingFilter::ValidateRefracted(Run& run) const
{
  // Settings (the same on every rank) that refracted rays cannot take.
  if (this->RayModel != REFRACTED)
    return true;
  if (this->SceneModel == AXISYMMETRIC)
    return this->FailAll(run, "RayModel 'Refracted' traces rays through 3-D cells: it is not "
                              "available for the Axisymmetric scene model (use 'Straight')");
  if (this->Interpolation == QUADRATIC)
    return this->FailAll(run, "RayModel 'Refracted' traces rays through the linear "
                              "interpolant: set Interpolation to 'Linear'");
  if (this->IntegrationMethod == FIXED_STEP)
    return this->FailAll(run, "RayModel 'Refracted' follows every ray exactly from cell to "
                              "cell: set IntegrationMethod to 'Exact'");
  if (this->ComputeOverlapLength)
    return this->FailAll(run, "RayModel 'Refracted' does not measure overlaps: turn "
                              "ComputeOverlapLength off");
  return true;
}

bool vtkFlowImagingFilter::ValidateInstances(Run& run) const
{
  // Symmetry planes and periodic copies: settings, the same on every rank.
  const std::vector<double>& planes = this->Internal->SymmetryPlanes;
  const int count = int(planes.size() / 6);
  std::ostringstream msg;
  if (count > kMaxSymmetryPlanes)
  {
    msg << count << " symmetry planes were given; at most " << kMaxSymmetryPlanes
        << " (a half, quarter or eighth model) are allowed";
    return this->FailAll(run, msg.str());
  }
  for (int p = 0; p < count; ++p)
  {
    const double* o = &planes[6 * std::size_t(p)];
    const double* n = o + 3;
    bool finite = true;
    for (int a = 0; a < 6; ++a)
      finite = finite && std::isfinite(o[a]);
    if (!finite || !(vtkMath::Norm(n) > 0))
    {
      msg << "symmetry plane " << p << " (origin " << VectorText(o) << ", normal "
          << VectorText(n) << ") needs a finite origin and a non-zero finite normal";
      return this->FailAll(run, msg.str());
    }
    for (int q = 0; q < p; ++q)
    {
      const double* m = &planes[6 * std::size_t(q) + 3];
      double cross[3];
      vtkMath::Cross(n, m, cross);
      if (vtkMath::Norm(cross) <= 1e-9 * vtkMath::Norm(n) * vtkMath::Norm(m))
      {
        msg << "symmetry planes " << q << " and " << p << " are parallel (normal "
            << VectorText(n) << "): a model cut at two parallel planes has no finite mirror "
            << "images; give each symmetry plane once";
        return this->FailAll(run, msg.str());
      }
    }
  }
  if (this->PeriodicCopies < 1 || this->PeriodicCopies > kMaxPeriodicCopies)
  {
    msg << "PeriodicCopies " << this->PeriodicCopies << " is out of range: it is the number "
        << "of sectors of the whole annulus, in [1, " << kMaxPeriodicCopies << "] (1: off)";
    return this->FailAll(run, msg.str());
  }
  if (this->PeriodicCopies > 1)
  {
    const double length = vtkMath::Norm(this->AxisDirection);
    if (!(length > 0) || !std::isfinite(length) || !std::isfinite(this->AxisOrigin[0]) ||
      !std::isfinite(this->AxisOrigin[1]) || !std::isfinite(this->AxisOrigin[2]))
      return this->FailAll(run, "the axis of PeriodicCopies needs a finite AxisOrigin and a "
                                "non-zero finite AxisDirection");
  }
  if (this->SceneModel == PLANAR && (count > 0 || this->PeriodicCopies > 1))
    return this->FailAll(run, "SymmetryPlanes and PeriodicCopies apply to the Volume scene "
                              "model: mirror or copy a planar solution's plane itself instead "
                              "(remove the planes and set PeriodicCopies to 1)");
  if (this->SceneModel == AXISYMMETRIC && (count > 0 || this->PeriodicCopies > 1))
    return this->FailAll(run, "SymmetryPlanes and PeriodicCopies apply to the Volume scene "
                              "model: an axisymmetric solution is whole once revolved (remove "
                              "the planes and set PeriodicCopies to 1)");
  return this->ValidateAxisymmetric(run);
}

bool vtkFlowImagingFilter::ValidateAxisymmetric(Run& run) const
{
  // Settings (the same on every rank) that the Axisymmetric scene model needs or refuses.
  if (this->SceneModel != AXISYMMETRIC)
    return true;
  const double length = vtkMath::Norm(this->AxisDirection);
  if (!(length > 0) || !std::isfinite(length) || !std::isfinite(this->AxisOrigin[0]) ||
    !std::isfinite(this->AxisOrigin[1]) || !std::isfinite(this->AxisOrigin[2]))
    return this->FailAll(run, "the Axisymmetric scene model needs a finite AxisOrigin and a "
                              "non-zero finite AxisDirection: the axis the meridian plane's "
                              "solution is revolved about");
  if (this->IntegrationMethod == FIXED_STEP)
    return this->FailAll(run, "the Axisymmetric scene model integrates every ray exactly: set "
                              "IntegrationMethod to 'Exact' ('Fixed Step' is not available "
                              "for it)");
  if (this->Interpolation == QUADRATIC)
    return this->FailAll(run, "the Axisymmetric scene model images the linear interpolant of "
                              "the meridian triangles: set Interpolation to 'Linear'");
  if (this->ComputeOverlapLength)
    return this->FailAll(run, "the Axisymmetric scene model does not measure overlaps: turn "
                              "ComputeOverlapLength off");
  // The view must cross the axis: along it every ray sees one circle of every radius.
  double d[3] = { this->ViewDirection[0], this->ViewDirection[1], this->ViewDirection[2] };
  double a[3] = { this->AxisDirection[0], this->AxisDirection[1], this->AxisDirection[2] };
  const double dl = vtkMath::Norm(d);
  if (!(dl > 0) || !std::isfinite(dl))
    return this->FailAll(run, "view direction must be a non-zero finite vector");
  vtkMath::Normalize(d);
  vtkMath::Normalize(a);
  double cross[3];
  vtkMath::Cross(d, a, cross);
  if (vtkMath::Norm(cross) <= kAxisAlignment)
  {
    std::ostringstream msg;
    msg << "the view direction " << VectorText(d) << " is parallel to the axis "
        << VectorText(a) << ": an axisymmetric scene is imaged across its axis; choose a "
        << "ViewDirection across it (a side view) or oblique to it";
    return this->FailAll(run, msg.str());
  }
  return true;
}

bool vtkFlowImagingFilter::ResolveAxisymmetric(Run& run) const
{
  // (Documentation/physics.md section 11.) 2-D cells in one plane holding the axis, on one
  // side of it; checked on global values, so every rank agrees.
  double axis[3] = { this->AxisDirection[0], this->AxisDirection[1], this->AxisDirection[2] };
  vtkMath::Normalize(axis);
  const flowimaging_vtk::MeridianFrame frame =
    flowimaging_vtk::FitMeridian(run.Par, run.Leaves, run.Bounds, this->AxisOrigin, axis);
  std::ostringstream msg;
  if (frame.Cells3D > 0)
  {
    msg << "the Axisymmetric scene model images 2-D solutions of the meridian plane, but the "
        << "input has " << frame.Cells3D << " 3-D cells: set SceneModel to Volume for a 3-D "
        << "solution";
    return this->FailAll(run, msg.str());
  }
  if (frame.Cells2D == 0)
    return this->FailAll(run, "the input has no 2-D cells (only points or lines): the "
                              "Axisymmetric scene model needs a 2-D mesh of the meridian plane");
  const double size = frame.Size;
  if (!(frame.MaxDistance <= kPlanarTolerance * size))
  {
    msg << "the input is not planar: its points lie up to " << frame.MaxDistance
        << " from their best-fit plane (normal " << VectorText(frame.Normal) << "), more than "
        << kPlanarTolerance << " of its size " << size
        << "; the Axisymmetric scene model needs a 2-D solution of the meridian plane";
    return this->FailAll(run, msg.str());
  }
  if (!(frame.AxisTilt <= kAxisInPlane) || !(frame.AxisOffset <= kPlanarTolerance * size))
  {
    msg << "the axis (AxisOrigin " << VectorText(this->AxisOrigin) << ", AxisDirection "
        << VectorText(axis) << ") does not lie in the input's plane (normal "
        << VectorText(frame.Normal) << "): it is " << frame.AxisOffset << " from the plane and "
        << vtkMath::DegreesFromRadians(std::asin(std::min(1.0, frame.AxisTilt)))
        << " degrees out of it; set the axis of revolution in the data's plane";
    return this->FailAll(run, msg.str());
  }
  if (frame.RMin < -kPlanarTolerance * size)
  {
    msg << "the input reaches across the axis: points lie up to " << -frame.RMin
        << " on the other side of it (more than " << kPlanarTolerance << " of the size " << size
        << "); an axisymmetric solution lies on one side of its axis, r >= 0 (cells straddling "
        << "the axis, or a full plane, would be revolved twice): keep the half r >= 0, e.g. "
        << "with the Clip filter";
    return this->FailAll(run, msg.str());
  }
  run.Meridian = frame;
  // The scene's box: the solid x in [XMin, XMax], r <= RMax about the axis, whose extent
  // along world axis k is the axis segment's plus RMax sqrt(1 - a_k^2).
  for (int k = 0; k < 3; ++k)
  {
    const double e0 = this->AxisOrigin[k] + frame.XMin * axis[k];
    const double e1 = this->AxisOrigin[k] + frame.XMax * axis[k];
    const double spread = frame.RMax * std::sqrt(std::max(0.0, 1.0 - axis[k] * axis[k]));
    run.Bounds[2 * k] = std::min(e0, e1) - spread;
    run.Bounds[2 * k + 1] = std::max(e0, e1) + spread;
  }
  // The mean cell edge (A / N)^(1/2) over the meridian box's area.
  run.PlanarArea = (frame.XMax - frame.XMin) * std::max(frame.RMax, 0.0);
  return true;
}

bool vtkFlowImagingFilter::IntegrateAxisymmetric(Run& run)
{
  // Every rank turns its own 2-D cells into revolved triangles (its verdict agreed), and
  // integrates them into a partial image on threads; the partial images are summed on
  // rank 0 (sum compositing: every ring adds to its rays independently). Nothing of the
  // volume path's caches serves it: they are released.
  this->Internal->ClearVolume();
  // The revolved triangles (with their gradients and overlaps resolved) depend on the data
  // and on the settings below, not on the view: kept between updates, they serve a new
  // view, resolution or mode of the same kind of derivatives, when every rank has them.
  std::vector<std::uint64_t> key;
  if (this->CacheBetweenUpdates)
  {
    key = flowimaging_vtk::LeavesKey(run.Leaves);
    const flowimaging_vtk::MeridianFrame& f = run.Meridian;
    const double numbers[13] = { f.AxisOrigin[0], f.AxisOrigin[1], f.AxisOrigin[2], f.Axis[0],
      f.Axis[1], f.Axis[2], f.Radial[0], f.Radial[1], f.Radial[2], run.Settings.GladstoneDale,
      run.Settings.ReferenceDensity, double(static_cast<int>(run.Settings.Derivatives)),
      double(this->OverlapRule) };
    flowimaging_vtk::AppendNumbersKey(numbers, 13, key);
    key.push_back(run.Settings.DensityOnPoints ? 1 : 0);
    key.push_back(run.FieldSpace ? 1 : 0);
    auto text = [&key](const std::string& t) {
      key.push_back(t.size());
      for (const char c : t)
        key.push_back(std::uint64_t(static_cast<unsigned char>(c)));
    };
    text(run.Settings.DensityName);
    for (const auto& species : run.Settings.Species)
    {
      text(species.first);
      flowimaging_vtk::AppendNumbersKey(&species.second, 1, key);
    }
  }
  else
    this->Internal->ClearRevolved();
  const bool reused = run.Par.AllOk(this->CacheBetweenUpdates && key == this->Internal->RevolvedKey);
  run.ReusedRevolvedTriangles = reused ? 1.0 : 0.0;
  // The cache's triangles are lent to this update and given back at the end (kept as
  // built, or as reused), whatever path it leaves by.
  Internals::RevolvedMesh& kept = this->Internal->Revolved;
  struct GiveBack
  {
    Run& R;
    Internals::RevolvedMesh& Kept;
    bool Keep;
    ~GiveBack()
    {
      if (!this->Keep)
        return;
      this->R.Triangles.swap(this->Kept.Triangles);
      this->R.RevolvedGradients.swap(this->Kept.Gradients);
    }
  } giveBack{ run, kept, false };
  if (reused)
  {
    run.Triangles.swap(kept.Triangles);
    run.RevolvedGradients.swap(kept.Gradients);
    giveBack.Keep = true;
    run.Revolved = kept.Counts;
    run.MeridianResolved = kept.Resolved;
    run.MeridianOverlap = kept.Overlap;
  }
  std::string error;
  // Field Space: the point gradients of the 2-D mesh across its blocks and ranks (a
  // collective), interpolated on the triangles as the field is (physics.md section 11).
  std::vector<std::vector<double>> pointGradients;
  std::int64_t singular = reused ? kept.Singular : 0;
  double gradientBytes = 0.0;
  double overlapBytes = 0.0;
  if (!reused)
  {
    this->Internal->ClearRevolved();
    bool made = true;
    if (run.FieldSpace)
      made = flowimaging_vtk::MeridianGradients(run.Par, run.Leaves, run.Settings, run.Meridian,
        run.Settings.Derivatives == flowimaging_vtk::FieldDerivatives::Laplacian, pointGradients,
        singular, &gradientBytes, error);
    std::vector<flowimaging::MeridianOwner> owners;
    if (made)
      made = flowimaging_vtk::RevolveLeaves(run.Leaves, run.Settings, run.Meridian, run.Triangles,
        run.Revolved, error, run.FieldSpace ? &pointGradients : nullptr,
        run.FieldSpace ? &run.RevolvedGradients : nullptr, &owners);
    pointGradients = std::vector<std::vector<double>>();
    if (!made)
      vtkErrorMacro(<< error);
    if (!run.Par.AllOk(made))
    {
      if (made && run.Par.Rank() == 0)
        vtkErrorMacro("another rank refused its data (see its message); no image");
      return false;
    }
    // Overlapping 2-D blocks: OverlapRule decides per point of the meridian plane, and the
    // losing triangles are clipped to what the winners leave (a collective).
    run.MeridianResolved = flowimaging_vtk::MeridianResolution();
    if (this->OverlapRule != COUNT_ALL)
      run.MeridianResolved = flowimaging_vtk::ResolveMeridianBlocks(run.Par,
        this->OverlapRule == BLOCK_ORDER ? flowimaging::MeridianRule::BlockOrder
                                         : flowimaging::MeridianRule::FinestCell,
        run.Triangles, owners, run.FieldSpace ? &run.RevolvedGradients : nullptr, &overlapBytes);
    owners = std::vector<flowimaging::MeridianOwner>();
    // What is still covered more than once is counted as many times: say so (conforming
    // meshes and resolved blocks cover every sample once).
    run.MeridianOverlap = flowimaging_vtk::MeridianOverlapFraction(run.Par, run.Triangles, run.Meridian);
    if (this->CacheBetweenUpdates)
    {
      kept.Counts = run.Revolved;
      kept.Resolved = run.MeridianResolved;
      kept.Overlap = run.MeridianOverlap;
      kept.Singular = singular;
      this->Internal->RevolvedKey = key;
      giveBack.Keep = true;
    }
  }
  if (run.MeridianOverlap > kMeridianOverlapWarning && run.Par.Rank() == 0)
    vtkWarningMacro("the input's 2-D cells overlap: " << 100.0 * run.MeridianOverlap
      << "% of the meridian plane they cover is covered more than once, and is counted "
         "as many times (OverlapRule '" << OverlapRuleName(this->OverlapRule)
      << "'; 'Finest Cell' or 'Block Order' count it once)");
  run.Strategy = SUM_COMPOSITE;
  if (this->ParallelStrategy == REGION_PARTITION && run.Par.IsParallel() && run.Par.Rank() == 0)
    vtkWarningMacro("the Axisymmetric scene model composites partial images ('Sum "
                    "Composite'); ParallelStrategy 'Region Partition' does not apply to it");
  double axis[3] = { this->AxisDirection[0], this->AxisDirection[1], this->AxisDirection[2] };
  vtkMath::Normalize(axis);
  flowimaging::AxisymmetricIntegrator integrator(run.Plane, this->AxisOrigin, axis, run.Triangles);
  if (run.FieldSpace)
    integrator.SetGradients(&run.RevolvedGradients,
      run.Settings.Derivatives == flowimaging_vtk::FieldDerivatives::Laplacian);
  flowimaging_vtk::ThreadedFor(0, vtkIdType(run.Triangles.size()), 4096,
    [&](vtkIdType begin, vtkIdType end) { integrator.ComputeFootprints(begin, end); });
  integrator.PrepareColumns(); // side views across the axis: column profiles
  flowimaging_vtk::IntegrationResult& result = run.Rays;
  const std::size_t rays = std::size_t(run.Plane.GetNx()) * std::size_t(run.Plane.GetNy());
  result = flowimaging_vtk::IntegrationResult();
  result.BytesSent = gradientBytes + overlapBytes;
  result.OverlapCandidates = run.MeridianResolved.Candidates;
  // The quantities of the volume path (vtkFlowImagingExtract.h's QuantityIndex): dn, and
  // with Field Space d(dn)/ds and d(dn)/dt, or the Laplacian across the rays, per ray.
  const std::size_t nq = std::size_t(integrator.GetNumberOfQuantities());
  result.Sums.assign(rays * nq, 0.0);
  result.RankWork.assign(std::size_t(run.Par.Size()), 0.0);
  // Bands in batches: between them progress is reported and an abort honoured.
  const int bands = integrator.GetNumberOfBands();
  const int batches = std::max(1, std::min(10, bands / 8));
  double* sums = result.Sums.data();
  for (int b = 0; b < batches && !result.Aborted; ++b)
  {
    flowimaging_vtk::ThreadedFor(vtkIdType(bands) * b / batches,
      vtkIdType(bands) * (b + 1) / batches, 1, [&](vtkIdType begin, vtkIdType end) {
        integrator.IntegrateBands(int(begin), int(end), sums);
      });
    this->UpdateProgress(0.1 + 0.8 * (b + 1) / batches);
    result.Aborted = this->GetAbortExecute() != 0;
  }
  run.ThreadRegions = bands;
  if (!run.Par.AllOk(!result.Aborted))
  {
    if (run.Par.Rank() == 0)
      vtkWarningMacro("aborted: no image");
    return false;
  }
  if (run.Par.IsParallel() && run.Par.Rank() != 0)
    result.BytesSent += double(result.Sums.size()) * sizeof(double);
  run.Par.SumToRoot(result.Sums.data(), result.Sums.size());
  const double used = double(integrator.GetTrianglesUsed());
  result.RankWork[std::size_t(run.Par.Rank())] = used;
  run.Par.AllSum(result.RankWork);
  const flowimaging_vtk::RevolvedCounts& c = run.Revolved;
  const double integrated = double(run.Triangles.size()); // clipped ones replaced by pieces
  result.Cells = { used, integrated - used, double(c.Degenerate) };
  run.Cells = CellTotals();
  run.Cells.Skipped = double(c.Skipped);
  run.Cells.LowerDimension = double(c.LowerDimension);
  run.Cells.Generic = double(c.Generic);
  run.Cells.SingularGradients = double(singular);
  run.RevolvedTriangles = integrated;
  run.Par.AllSum({ &result.Cells.CellsUsed, &result.Cells.CellsEmpty,
    &result.Cells.CellsCollapsed, &result.BytesSent, &run.Cells.Skipped,
    &run.Cells.LowerDimension, &run.Cells.Generic, &run.Cells.SingularGradients,
    &run.RevolvedTriangles });
  // (The volume path's message.)
  if (run.Cells.SingularGradients > 0 && run.Par.Rank() == 0)
    vtkWarningMacro(<< run.Cells.SingularGradients
                    << " points have degenerate neighbourhoods; their gradient is set to zero");
  return true;
}

bool vtkFlowImagingFilter::ResolveInput(Run& run) const
{
  run.Leaves = flowimaging_vtk::CollectLeaves(run.Input);
  double cells = 0.0, duplicates = 0.0;
  double* bounds = run.Bounds;
  for (const Leaf& leaf : run.Leaves)
  {
    if (leaf.Data->GetNumberOfCells() == 0)
      continue;
    cells += double(leaf.Data->GetNumberOfCells());
    // Ghost copies of other pieces' cells (DUPLICATECELL) do not count as the input's cells:
    // the mean cell size must not depend on how many ranks share the data.
    if (vtkUnsignedCharArray* ghosts = leaf.Data->GetCellGhostArray())
      for (vtkIdType c = 0; c < ghosts->GetNumberOfTuples(); ++c)
        duplicates += (ghosts->GetValue(c) & vtkDataSetAttributes::DUPLICATECELL) ? 1 : 0;
    double b[6];
    leaf.Data->GetBounds(b);
    for (int i = 0; i < 3; ++i)
    {
      bounds[2 * i] = std::min(bounds[2 * i], b[2 * i]);
      bounds[2 * i + 1] = std::max(bounds[2 * i + 1], b[2 * i + 1]);
    }
  }
  // Ranks agree on the global bounds and cell count (ranks without data take part too).
  run.Par.AllSum({ &cells, &duplicates });
  run.OwnedCellCount = std::max(1.0, cells - duplicates);
  double mins[3] = { bounds[0], bounds[2], bounds[4] };
  double maxs[3] = { bounds[1], bounds[3], bounds[5] };
  run.Par.AllMin(mins, 3);
  run.Par.AllMax(maxs, 3);
  for (int i = 0; i < 3; ++i)
  {
    bounds[2 * i] = mins[i];
    bounds[2 * i + 1] = maxs[i];
  }
  if (cells == 0)
    return this->FailAll(run, "the input is empty: it has no cells to image");
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(bounds[i]))
      return this->FailAll(run, "the input has non-finite point coordinates");
  return true;
}

bool vtkFlowImagingFilter::ResolveDensity(Run& run)
{
  // The density array: the selection, or the default rule on the lowest rank with data.
  vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
  if (!arrayInfo || !arrayInfo->Has(vtkDataObject::FIELD_NAME()) ||
    !arrayInfo->Get(vtkDataObject::FIELD_NAME()) ||
    *arrayInfo->Get(vtkDataObject::FIELD_NAME()) == '\0')
  {
    const bool mine = DefaultDensity(run.Leaves, run.DensityName, run.OnPoints);
    double source = mine ? run.Par.Rank() : run.Par.Size();
    run.Par.AllMin(&source, 1);
    if (source >= run.Par.Size())
      return this->FailAll(run, "no density array: the input has no one-component numeric point "
                                "or cell array");
    int points = run.OnPoints ? 1 : 0;
    run.Par.Broadcast(run.DensityName, points, int(source));
    run.OnPoints = points != 0;
    return true;
  }
  run.DensityName = arrayInfo->Get(vtkDataObject::FIELD_NAME());
  const int association = arrayInfo->Has(vtkDataObject::FIELD_ASSOCIATION())
    ? arrayInfo->Get(vtkDataObject::FIELD_ASSOCIATION())
    : vtkDataObject::FIELD_ASSOCIATION_POINTS;
  if (association != vtkDataObject::FIELD_ASSOCIATION_POINTS &&
    association != vtkDataObject::FIELD_ASSOCIATION_CELLS)
    return this->FailAll(run, "the density array must be point data or cell data");
  run.OnPoints = association == vtkDataObject::FIELD_ASSOCIATION_POINTS;
  // A selection made before the input's arrays were known may carry the wrong
  // association: when the name exists (on any rank) only with the other one, use that.
  auto hasArray = [&](bool points) {
    for (const Leaf& leaf : run.Leaves)
    {
      vtkDataSetAttributes* a = points
        ? static_cast<vtkDataSetAttributes*>(leaf.Data->GetPointData())
        : static_cast<vtkDataSetAttributes*>(leaf.Data->GetCellData());
      if (a->GetAbstractArray(run.DensityName.c_str()))
        return 1.0;
    }
    return 0.0;
  };
  double selected = hasArray(run.OnPoints), other = hasArray(!run.OnPoints);
  run.Par.AllMax({ &selected, &other });
  if (selected == 0.0 && other != 0.0)
    run.OnPoints = !run.OnPoints;
  return true;
}

bool vtkFlowImagingFilter::ResolveScene(Run& run) const
{
  if (this->SceneModel == AXISYMMETRIC)
  {
    this->Internal->Extrusion.Clear();
    return this->ResolveAxisymmetric(run);
  }
  // VOLUME: the input is the 3-D field itself, with its instances.
  if (this->SceneModel != PLANAR)
  {
    this->Internal->Extrusion.Clear();
    return this->ResolveInstances(run);
  }
  // PLANAR (Documentation/physics.md section 9): 2-D cells in one plane, imaged along its
  // normal m through the span L; checked on global values, so every rank agrees.
  const flowimaging_vtk::PlaneFit fit = flowimaging_vtk::FitPlane(run.Par, run.Leaves, run.Bounds);
  std::ostringstream msg;
  if (fit.Cells3D > 0)
  {
    msg << "the Planar scene model images planar 2-D solutions, but the input has "
        << fit.Cells3D << " 3-D cells: set SceneModel to Volume for a 3-D solution";
    return this->FailAll(run, msg.str());
  }
  if (fit.Cells2D == 0)
    return this->FailAll(run, "the input has no 2-D cells (only points or lines): the Planar "
                              "scene model needs a 2-D mesh in one plane");
  const double* b = run.Bounds;
  const double size = std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) +
    (b[5] - b[4]) * (b[5] - b[4]));
  if (!(fit.MaxDistance <= kPlanarTolerance * size))
  {
    msg << "the input is not planar: its points lie up to " << fit.MaxDistance
        << " from their best-fit plane (normal " << VectorText(fit.Normal) << "), more than "
        << kPlanarTolerance << " of its size " << size
        << "; the Planar scene model needs a 2-D solution in one plane";
    return this->FailAll(run, msg.str());
  }
  // The view must run along the span: d parallel to m, either sign.
  double d[3] = { this->ViewDirection[0], this->ViewDirection[1], this->ViewDirection[2] };
  const double length = vtkMath::Norm(d);
  if (!(length > 0) || !std::isfinite(length))
    return this->FailAll(run, "view direction must be a non-zero finite vector");
  for (double& c : d)
    c /= length;
  double across[3];
  vtkMath::Cross(d, fit.Normal, across);
  const double along = vtkMath::Dot(d, fit.Normal);
  if (vtkMath::Norm(across) > kSpanAlignment || along == 0)
  {
    // Suggest the normal on the side the view looks to (the negative one when across).
    const double sign = along > 0 ? 1.0 : -1.0;
    const double suggested[3] = { sign * fit.Normal[0], sign * fit.Normal[1],
      sign * fit.Normal[2] };
    msg << "the Planar scene model images along the span: set ViewDirection to "
        << VectorText(suggested) << ", the normal of the input's plane (the view direction "
        << VectorText(d) << " is " << vtkMath::DegreesFromRadians(std::acos(std::abs(along)))
        << " degrees off it; ViewUp must lie across it)";
    return this->FailAll(run, msg.str());
  }
  // Extrude along the view direction itself, turned towards +m (the same mesh for both
  // signs of d): the cells' side faces are then edge-on to every ray.
  for (double& c : d)
    c = along < 0 ? -c : c;
  // (Kept between updates: a new view of the same data along the same span reuses them.)
  if (this->CacheBetweenUpdates)
  {
    run.Extruded = this->Internal->Extrusion.Extrude(run.Leaves, d, this->SpanLength);
    run.ReusedExtrusion = this->Internal->Extrusion.Reused();
  }
  else
    run.Extruded = flowimaging_vtk::ExtrudeLeaves(run.Leaves, d, this->SpanLength);
  for (int a = 0; a < 3; ++a)
  {
    const double shift = this->SpanLength * d[a];
    run.Bounds[2 * a] = std::min(run.Bounds[2 * a], run.Bounds[2 * a] + shift);
    run.Bounds[2 * a + 1] = std::max(run.Bounds[2 * a + 1], run.Bounds[2 * a + 1] + shift);
  }
  run.PlanarArea = fit.ShadowArea;
  return true;
}

bool vtkFlowImagingFilter::ResolveInstances(Run& run) const
{
  // (Documentation/physics.md section 10.) The data with their mirror images across every
  // combination of the symmetry planes, each turned by 2 pi k / N about the axis.
  const double* b = run.Bounds;
  const double size = std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) +
    (b[5] - b[4]) * (b[5] - b[4]));
  run.PlaneTolerance = kSymmetryPlaneTolerance * size;
  run.UnitPlanes = this->Internal->SymmetryPlanes;
  for (std::size_t p = 0; p + 6 <= run.UnitPlanes.size(); p += 6)
  {
    const double length = vtkMath::Norm(&run.UnitPlanes[p + 3]);
    for (int a = 3; a < 6; ++a)
      run.UnitPlanes[p + a] /= length;
  }
  double axis[3] = { this->AxisDirection[0], this->AxisDirection[1], this->AxisDirection[2] };
  if (this->PeriodicCopies > 1)
    vtkMath::Normalize(axis);
  // Periodic copies round their points to 2^-30 of the input's size (a power of two, the
  // same on every rank): the copies' shared side faces then match bit for bit.
  const double lattice = size > 0 && std::isfinite(size)
    ? std::ldexp(1.0, std::ilogb(size) - kPeriodicLatticeBits)
    : 0.0;
  run.Instances = flowimaging_vtk::MakeSceneInstances(
    run.UnitPlanes, this->PeriodicCopies, this->AxisOrigin, axis, run.PlaneTolerance, lattice);
  if (run.Instances.size() <= 1)
    return true;
  // The scene's bounds are those of every instance's points (over all ranks), so that the
  // fitted image, its centre and the depth are the whole object's; its cells count once
  // per instance in the mean cell edge.
  double mins[3] = { VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
  double maxs[3] = { -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX };
  for (const Leaf& leaf : run.Leaves)
  {
    if (leaf.Data->GetNumberOfCells() == 0)
      continue;
    for (vtkIdType p = 0; p < leaf.Data->GetNumberOfPoints(); ++p)
    {
      double x[3];
      leaf.Data->GetPoint(p, x);
      for (const flowimaging_vtk::SceneInstance& instance : run.Instances)
      {
        double y[3];
        instance.Map(x, y);
        for (int a = 0; a < 3; ++a)
        {
          mins[a] = std::min(mins[a], y[a]);
          maxs[a] = std::max(maxs[a], y[a]);
        }
      }
    }
  }
  run.Par.AllMin(mins, 3);
  run.Par.AllMax(maxs, 3);
  for (int a = 0; a < 3; ++a)
  {
    run.Bounds[2 * a] = mins[a];
    run.Bounds[2 * a + 1] = maxs[a];
  }
  run.OwnedCellCount *= double(run.Instances.size());
  return true;
}

bool vtkFlowImagingFilter::ResolveImagePlane(Run& run) const
{
  const double* bounds = run.Bounds;
  double center[3] = { this->ImageCenter[0], this->ImageCenter[1], this->ImageCenter[2] };
  if (this->UseInputCenter)
    for (int i = 0; i < 3; ++i)
      center[i] = 0.5 * (bounds[2 * i] + bounds[2 * i + 1]);
  std::string error;
  if (!run.Plane.SetView(this->ViewDirection, this->ViewUp, center, &error))
    return this->FailAll(run, error);
  double width = this->ImageSize[0], height = this->ImageSize[1];
  if (width == 0 || height == 0)
  {
    double fitW, fitH;
    run.Plane.FitBounds(bounds, &fitW, &fitH);
    // A flat input seen edge-on has no extent across the view: give it one pixel's worth
    // of the other axis so that the image stays well defined.
    if (width == 0)
      width = fitW > 0 ? fitW : (fitH > 0 ? fitH : 1.0);
    if (height == 0)
      height = fitH > 0 ? fitH : width;
  }
  run.Width = width;
  run.Height = height;
  if (!run.Plane.SetImage(width, height, run.Nx * run.K, run.Ny * run.K, &error))
    return this->FailAll(run, error);
  // The mean cell edge of the input, (V / N)^(1/3) with V the volume of its bounding box
  // and N its cells (global V and N: every rank takes the same value); for a flat box,
  // the diagonal over N^(1/3).
  const double ex = bounds[1] - bounds[0], ey = bounds[3] - bounds[2], ez = bounds[5] - bounds[4];
  run.Diagonal = std::sqrt(ex * ex + ey * ey + ez * ez);
  run.MeanCellEdge = ex * ey * ez > 0 ? std::cbrt(ex * ey * ez / run.OwnedCellCount)
                                      : run.Diagonal / std::cbrt(run.OwnedCellCount);
  // A planar scene's cells are 2-D: the mean edge (A / N)^(1/2) over the area A of the
  // input's bounding box seen along the span, whatever the span.
  if ((this->SceneModel == PLANAR || this->SceneModel == AXISYMMETRIC) && run.PlanarArea > 0)
    run.MeanCellEdge = std::sqrt(run.PlanarArea / run.OwnedCellCount);
  return true;
}

bool vtkFlowImagingFilter::ResolveStep(Run& run) const
{
  // The fixed step (FIXED_STEP only): given, or half the mean cell edge.
  if (this->IntegrationMethod != FIXED_STEP)
    return true;
  const double step = this->StepSize > 0 ? this->StepSize : 0.5 * run.MeanCellEdge;
  run.Step = step;
  const double size = std::max(run.Width, run.Height);
  // Refused before any work: steps below rounding of the image's size, or so many
  // samples across the input that a ray would take seconds.
  constexpr double kMinStepOverSize = 1e-7;
  constexpr double kMaxSamplesAcross = 1e6;
  // At least two samples across the input: a coarser lattice misses most of it.
  constexpr double kMinSamplesAcross = 2.0;
  if (!(step >= kMinStepOverSize * size) || run.Diagonal / step > kMaxSamplesAcross ||
    run.Diagonal / step < kMinSamplesAcross)
  {
    std::ostringstream msg;
    msg << "StepSize " << step << " is out of range for this input (depth " << run.Diagonal
        << ", image size " << size << "): it must be at least " << kMinStepOverSize
        << " of the image size and give between " << kMinSamplesAcross << " and "
        << kMaxSamplesAcross << " samples across the input; use 0 for the automatic step";
    return this->FailAll(run, msg.str());
  }
  if (step > run.MeanCellEdge && run.Par.Rank() == 0)
    vtkWarningMacro("StepSize " << step << " is coarser than the mean cell edge "
                                << run.MeanCellEdge
                                << ": the fixed-step samples skip cells and the image "
                                   "undersamples the field (the Exact method does not)");
  return true;
}

void vtkFlowImagingFilter::ResolveQuantities(Run& run) const
{
  // (Refracted rays take their deflections from the traced rays: no derivatives.)
  const bool deflects = this->OpticalMode == SCHLIEREN ||
    this->OpticalMode == BACKGROUND_ORIENTED_SCHLIEREN;
  run.NeedsDerivatives = this->RayModel != REFRACTED && (this->OpticalMode == SHADOWGRAPH || deflects);
  int derivativeMethod = this->DerivativeMethod;
  if (run.NeedsDerivatives && derivativeMethod == FIELD_SPACE && !run.OnPoints)
  {
    if (run.Par.Rank() == 0)
      vtkWarningMacro("density '" << run.DensityName
                                  << "' is cell data, which has no point gradients: using "
                                     "image-space derivatives");
    derivativeMethod = IMAGE_SPACE;
  }
  run.FieldSpace = run.NeedsDerivatives && derivativeMethod == FIELD_SPACE;
  if (this->Interpolation == QUADRATIC && !run.OnPoints && run.Par.Rank() == 0)
    vtkWarningMacro("density '" << run.DensityName
                                << "' is cell data, constant per cell: Interpolation "
                                   "'Quadratic' changes nothing (it needs point data)");
  flowimaging_vtk::ExtractSettings& settings = run.Settings;
  settings.Quadratic = this->Interpolation == QUADRATIC && run.OnPoints;
  settings.Plane = &run.Plane;
  settings.DensityName = run.DensityName;
  settings.DensityOnPoints = run.OnPoints;
  settings.GladstoneDale = this->GladstoneDaleConstant;
  settings.ReferenceDensity = this->ReferenceDensity;
  settings.Species = this->Internal->Species;
  settings.Derivatives = !run.FieldSpace ? flowimaging_vtk::FieldDerivatives::None
    : deflects                           ? flowimaging_vtk::FieldDerivatives::Deflection
                                         : flowimaging_vtk::FieldDerivatives::Laplacian;
  // Quad diagonals from world coordinates quantised to 2^-24 of the input's size (a power
  // of two: scaling the data by powers of two keeps the choice), the same on every rank.
  const double size = std::max({ run.Bounds[1] - run.Bounds[0], run.Bounds[3] - run.Bounds[2],
    run.Bounds[5] - run.Bounds[4] });
  settings.DiagonalQuantum =
    size > 0.0 && std::isfinite(size) ? std::ldexp(1.0, std::ilogb(size) - 24) : 0.0;
}

void vtkFlowImagingFilter::BuildGhostLayers(Run& run)
{
  // Gradients must see across block interfaces and across the partition boundaries of
  // ranks whenever the data come in more than one piece over all ranks. Structured
  // blocks get ghost layers from vtkGhostCellsGenerator (a collective; the decisions use
  // global counts so that every rank takes part); unstructured blocks exchange the cells
  // around their boundaries after extraction.
  run.Ghosts.CountPieces(run.Leaves);
  // AMR levels overlap instead of meeting at faces: no interface ghosts for them.
  // The layers of the last update are kept for the next one (a new view of the same
  // input), and released when an update needs none.
  // (The quadratic interpolant differentiates every quantity: it needs them too.)
  const bool gradients = run.FieldSpace || run.Settings.Quadratic;
  // ParaView 5.11's vtkGhostCellsGenerator reads past its arrays when asked for more than
  // about half the cell layers of a neighbouring piece (seen with 4 layers of 4-cell slabs):
  // the quadratic interpolant's extra layers (ExtractSettings::GhostLayers) are built only
  // where every structured piece over all ranks is at least twice as thick, else the two
  // that derivatives have always had, with a warning.
  int layers = run.Settings.GhostLayers();
  if (layers > flowimaging_vtk::kDerivativeGhostLayers)
  {
    double thinnest = VTK_DOUBLE_MAX;
    for (const auto& leaf : run.Leaves)
    {
      int extent[6];
      if (leaf.Data->GetNumberOfCells() > 0 && flowimaging_vtk::StructuredExtent(leaf.Data, extent))
        for (int a = 0; a < 3; ++a)
          if (extent[2 * a + 1] > extent[2 * a])
            thinnest = std::min(thinnest, double(extent[2 * a + 1] - extent[2 * a]));
    }
    run.Par.AllMin(&thinnest, 1);
    if (thinnest < 2 * layers && run.Ghosts.SeveralPieces())
    {
      if (run.Par.Rank() == 0)
        vtkWarningMacro("Interpolation 'Quadratic' needs " << layers << " ghost layers across "
          "piece boundaries, which takes structured pieces of at least " << 2 * layers
                        << " cell layers, but the thinnest holds " << thinnest
                        << ": near piece boundaries its derivatives use one-sided stencils, "
                           "and the image may depend on how the data are split there");
      layers = flowimaging_vtk::kDerivativeGhostLayers;
    }
  }
  if (gradients && run.Ghosts.SeveralPieces() && run.Ghosts.AnyStructured() &&
    !vtkUniformGridAMR::SafeDownCast(run.Input))
    run.Ghosts.AddStructuredLayers(
      run.Leaves, this->CacheBetweenUpdates ? &this->Internal->Ghosts : nullptr, layers);
  else
    this->Internal->Ghosts.Clear();
  // Structured faces on a symmetry plane get the mirror images of the two cell layers next
  // to them, and a periodic sector's side faces the layers next to the other side turned
  // onto them, as across a block interface (physics.md section 10); unstructured blocks
  // take their instances' boundary cells as neighbours after extraction.
  flowimaging_vtk::SceneInstance turn;
  const bool periodic = this->PeriodicCopies > 1 && run.Instances.size() > 1;
  if (periodic)
  {
    double axis[3] = { this->AxisDirection[0], this->AxisDirection[1], this->AxisDirection[2] };
    vtkMath::Normalize(axis);
    turn.SetRotation(this->AxisOrigin, axis, 2.0 * vtkMath::Pi() / this->PeriodicCopies);
  }
  if (gradients && (!run.UnitPlanes.empty() || periodic) && run.Ghosts.AnyStructured())
  {
    const flowimaging_vtk::SceneInstance* seams = periodic ? &turn : nullptr;
    if (this->CacheBetweenUpdates)
      run.SymmetryLayered = this->Internal->SymmetryLayers.Add(
        run.Leaves, run.UnitPlanes, seams, run.PlaneTolerance, layers);
    else
      run.SymmetryLayered = flowimaging_vtk::AddSymmetryLayers(
        run.Leaves, run.UnitPlanes, seams, run.PlaneTolerance, layers);
  }
  else
    this->Internal->SymmetryLayers.Clear();
}

bool vtkFlowImagingFilter::ExtractRecords(Run& run) const
{
  // What the last update computed for blocks it saw that does not depend on the view (quad
  // diagonals, structured blocks' world derivatives) comes from its caches.
  // The instances of a block take its world derivatives within the update (kept here
  // when nothing is kept between updates).
  flowimaging_vtk::DerivativeCache thisUpdate;
  run.Settings.Diagonals = this->CacheBetweenUpdates ? &this->Internal->Diagonals : nullptr;
  run.Settings.Buffers = this->CacheBetweenUpdates ? &this->Internal->Buffers : nullptr;
  run.Settings.WorldGradients =
    this->CacheBetweenUpdates ? &this->Internal->WorldGradients : &thisUpdate;
  // Every leaf once per instance: instance j of leaf b is record b * instances + j, whose
  // cells and values are those of record b * instances (the data seen as they are).
  const std::size_t instances = std::max<std::size_t>(1, run.Instances.size());
  run.Records.resize(run.Leaves.size() * instances);
  flowimaging_vtk::ExtractCounts& counts = run.Counts;
  std::string error;
  bool extracted = true;
  for (std::size_t b = 0; b < run.Leaves.size() && extracted; ++b)
  {
    const Leaf& leaf = run.Leaves[b];
    flowimaging_vtk::BlockRecords* original = &run.Records[b * instances];
    for (std::size_t j = 0; j < instances && extracted; ++j)
    {
      // (The data's own instance maps too when periodic copies round their points.)
      run.Settings.Instance =
        run.Instances.empty() || run.Instances[j].IsIdentity() ? nullptr : &run.Instances[j];
      extracted = flowimaging_vtk::ExtractBlock(leaf.Data, leaf.Name, run.Settings,
        run.Records[b * instances + j], counts, error, j == 0 ? nullptr : original);
    }
  }
  run.Settings.Instance = nullptr;
  // The block keys of overlap resolution: instance j of the leaf of flat index i is
  // i * instances + j, so the data come before their instances under 'Block Order'.
  for (std::size_t r = 0; r < run.Records.size() && extracted; ++r)
  {
    run.Meshes.push_back(run.Records[r].AsMesh());
    run.Meshes.back().Block = run.Leaves[r / instances].Order * std::int64_t(instances) +
      std::int64_t(r % instances);
  }
  this->Internal->Diagonals.Prune();
  this->Internal->WorldGradients.Prune();
  // This rank's data may be bad while others' are fine: report here, agree, stop together.
  if (!extracted)
    vtkErrorMacro(<< error);
  if (!run.Par.AllOk(extracted))
  {
    if (extracted && run.Par.Rank() == 0)
      vtkErrorMacro("another rank refused its data (see its message); no image");
    return false;
  }
  this->AddUnstructuredDerivatives(run);
  // (The quadratic interpolant's gradients replace a block's values: its mesh again.)
  for (std::size_t b = 0; b < run.Records.size(); ++b)
  {
    const std::int64_t order = run.Meshes[b].Block;
    run.Meshes[b] = run.Records[b].AsMesh();
    run.Meshes[b].Block = order;
  }
  this->FoldLatticeColumns(run);
  CellTotals& cells = run.Cells;
  cells = { double(counts.Cells3D), double(counts.CellsLowerDimension), double(counts.CellsGhost),
    double(counts.GenericCells), double(counts.SingularGradients),
    run.Ghosts.Reused() ? 1.0 : 0.0, run.ReusedExtrusion ? 1.0 : 0.0,
    double(counts.ReusedDiagonals), double(counts.ReusedDerivatives) };
  run.Par.AllSum({ &cells.Cells3D, &cells.LowerDimension, &cells.Skipped, &cells.Generic,
    &cells.SingularGradients, &cells.ReusedGhostLayers, &cells.ReusedExtrusion,
    &cells.ReusedDiagonals, &cells.ReusedDerivatives });
  if (cells.Cells3D == 0)
    return this->FailAll(run, "the input has no 3-D cells (only points, lines or surfaces): a "
                              "flow image needs a volume; for a planar 2-D solution set "
                              "SceneModel to Planar");
  if (cells.SingularGradients > 0 && run.Par.Rank() == 0)
    vtkWarningMacro(<< cells.SingularGradients
                    << " points have degenerate neighbourhoods; their gradient is set to zero");
  return true;
}

void vtkFlowImagingFilter::AddUnstructuredDerivatives(Run& run) const
{
  // Unstructured blocks: least squares over their cells plus the layers of cells around
  // every other block's and rank's boundary that share points with them.
  double pending = 0.0;
  for (const auto& block : run.Records)
    pending += block.DerivativesPending ? 1.0 : 0.0;
  run.Par.AllSum({ &pending });
  if (pending == 0)
    return;
  // With instances, every instance's boundary cells in its own view coordinates: a
  // mirror's cells next to the plane share the plane's points with the data's.
  std::vector<double> halo;
  if (run.Ghosts.SeveralPieces() || run.Instances.size() > 1)
  {
    for (const auto& block : run.Records)
      flowimaging_vtk::AppendBoundaryLayers(block, run.Settings.GhostLayers(), halo);
    std::vector<std::vector<double>> outgoing(std::size_t(run.Par.Size()), halo);
    const std::vector<double> received = run.Par.Exchange(outgoing, nullptr);
    halo.insert(halo.end(), received.begin(), received.end());
  }
  for (auto& block : run.Records)
    flowimaging_vtk::AddFieldDerivatives(block, run.Settings, &halo, run.Counts);
}

int vtkFlowImagingFilter::ChooseStrategy(const Run& run) const
{
  // Sum compositing is exact while every cell adds to its rays independently, that is
  // unless overlaps must be resolved (or measured) between blocks on different ranks:
  // then a ray's cells must meet on one rank, and Auto picks region partitioning.
  const bool crossRankOverlaps = (this->OverlapRule != COUNT_ALL || this->ComputeOverlapLength) &&
    flowimaging_vtk::BlocksMayOverlapAcrossRanks(run.Par, run.Leaves, run.Instances);
  const int strategy = this->ParallelStrategy != AUTO_STRATEGY ? this->ParallelStrategy
    : crossRankOverlaps                                         ? REGION_PARTITION
                                                                : SUM_COMPOSITE;
  if (strategy == SUM_COMPOSITE && crossRankOverlaps && run.Par.Rank() == 0)
    vtkWarningMacro("ParallelStrategy 'Sum Composite' cannot compare cells on different "
                    "ranks: overlaps between blocks held by different ranks are counted "
                    "twice. Use 'Auto' or 'Region Partition' to resolve them");
  return strategy;
}

// A scene of one structured block seen along one of its lattice axes (an image data set
// viewed along x, y or z, the common case): each column of cells is a stack of translates
// along the rays, so its integral is that of its first cell with the column's sums at the
// corners (Filters/Core/LatticeColumns.h). The block is replaced by that one layer, and the
// exact kernel integrates (n - 1) times fewer cells. Only where nothing but the linear
// values' sums matter: exact chords, the linear interpolant, one block in the whole scene
// (nothing to overlap), no cell skipped, no overlap lengths asked for. The same on every
// rank: one all-reduce of the blocks with cells.
void vtkFlowImagingFilter::FoldLatticeColumns(Run& run) const
{
  double held[2] = { 0.0, 0.0 }; // blocks with cells, and this rank's foldable one's layers
  std::size_t which = run.Meshes.size();
  for (std::size_t b = 0; b < run.Meshes.size(); ++b)
    if (run.Meshes[b].NumberOfCells > 0 || run.Meshes[b].Dims[0] > 1)
    {
      held[0] += 1.0;
      which = b;
    }
  flowimaging_vtk::BlockRecords* block = held[0] == 1.0 ? &run.Records[which] : nullptr;
  const bool eligible = block && this->RayModel == STRAIGHT && this->IntegrationMethod == EXACT &&
    this->Interpolation == LINEAR && !this->ComputeOverlapLength && run.Instances.size() <= 1 &&
    !block->Original && !block->Quadratic && block->Dims[0] > 1 && block->Dims[1] > 1 &&
    block->Dims[2] > 1 && block->Blanked.empty() &&
    std::none_of(block->Skip.begin(), block->Skip.end(), [](std::uint8_t s) { return s != 0; });
  flowimaging::FoldedLattice folded;
  if (eligible &&
    flowimaging::FoldLatticeColumns(block->Dims, block->Points.data(), block->Values.data(),
      block->NumberOfQuantities, block->OnPoints,
      block->Diagonals.empty() ? nullptr : block->Diagonals.data(), folded))
    held[1] = double(folded.Layers);
  run.Par.AllSum(held, 2);
  if (held[0] != 1.0 || held[1] < 2.0)
    return;
  run.FoldedLayers = held[1];
  if (!(folded.Layers > 1)) // (another rank holds the block)
    return;
  block->Points = std::move(folded.Points);
  block->Values = std::move(folded.Values);
  block->Diagonals = std::move(folded.Diagonals);
  std::copy(folded.Dims, folded.Dims + 3, block->Dims);
  block->Skip.clear(); // (none was skipped)
  const std::int64_t order = run.Meshes[which].Block;
  run.Meshes[which] = block->AsMesh();
  run.Meshes[which].Block = order;
}

bool vtkFlowImagingFilter::IntegrateRays(Run& run)
{
  flowimaging_vtk::IntegrationJob job;
  job.Plane = &run.Plane;
  job.Meshes = &run.Meshes;
  job.NumberOfQuantities = run.Settings.NumberOfQuantities();
  job.Rule = static_cast<flowimaging::OverlapRule>(this->OverlapRule);
  job.Step = run.Step;
  job.MeasureOverlaps = this->ComputeOverlapLength;
  job.OnPoints = run.OnPoints;
  job.Quadratic = run.Settings.Quadratic;
  job.ThreadRegions = this->NumberOfRegions > 0
    ? this->NumberOfRegions
    : kRegionsPerThread * flowimaging_vtk::NumberOfThreads();
  job.Buffers = this->CacheBetweenUpdates ? &this->Internal->Buffers : nullptr;
  // The overlap proofs of an earlier update hold for the same cells in any view. What the
  // cells are made of, leaving out the view: the leaves (their place, geometry and arrays,
  // ghost layers included), the scene instances, each mesh's block key and cell count
  // (the global numbering), a folded lattice's layers, the interpolant, and the scale of
  // the quad diagonals' quantum for cells without world diagonals (a power of two of the
  // image size).
  if (this->CacheBetweenUpdates)
  {
    std::vector<std::uint64_t> key = flowimaging_vtk::LeavesKey(run.Leaves);
    for (const flowimaging_vtk::SceneInstance& instance : run.Instances)
      instance.AppendKey(key);
    for (const flowimaging::Mesh& mesh : run.Meshes)
    {
      key.push_back(std::uint64_t(mesh.Block));
      key.push_back(std::uint64_t(flowimaging::NumberOfMeshCells(mesh)));
    }
    flowimaging_vtk::AppendNumbersKey(&run.FoldedLayers, 1, key);
    key.push_back(run.Settings.Quadratic ? 1 : 0);
    const double size = std::max(run.Plane.GetWidth(), run.Plane.GetHeight());
    key.push_back(
      std::uint64_t(std::int64_t(size > 0 && std::isfinite(size) ? std::ilogb(size) : 0)));
    if (key != this->Internal->OverlapProofsKey)
    {
      this->Internal->OverlapProofs = flowimaging::RayIntegrator::OverlapProofs();
      this->Internal->OverlapProofsKey = std::move(key);
    }
  }
  // (Without caching, every cell is searched all the same: an image does not depend on
  // whether an earlier view's search served it.)
  flowimaging::RayIntegrator::OverlapProofs thisUpdate;
  job.OverlapProofs = this->CacheBetweenUpdates ? &this->Internal->OverlapProofs : &thisUpdate;
  job.Progress = [this](int done, int batches) {
    this->UpdateProgress(0.3 + 0.6 * done / batches);
    return this->GetAbortExecute() != 0;
  };
  run.ThreadRegions = job.ThreadRegions;
  flowimaging::RayIntegrator integrator(run.Plane, run.Meshes, job.NumberOfQuantities);
  run.ReusedOverlapSearch = flowimaging_vtk::IntegrationStrategy::Prepare(job, integrator) ? 1.0 : 0.0;
  run.Par.AllSum({ &run.ReusedOverlapSearch });
  const flowimaging::IntegrationCounts cells = integrator.GetCounts();
  run.Strategy = this->ChooseStrategy(run);
  // One process integrates alone, whatever the strategy: as one partial image.
  const auto kind = run.Strategy == SUM_COMPOSITE || !run.Par.IsParallel()
    ? flowimaging_vtk::StrategyKind::SumComposite
    : flowimaging_vtk::StrategyKind::RegionPartition;
  auto strategy = flowimaging_vtk::IntegrationStrategy::New(kind, run.Par, job);
  strategy->Integrate(integrator, run.Rays);
  // An abort on any rank stops all of them (agreed before the next collective).
  if (!run.Par.AllOk(!run.Rays.Aborted))
  {
    if (run.Par.Rank() == 0)
      vtkWarningMacro("aborted: no image");
    return false;
  }
  strategy->Reduce(cells, run.Rays);
  // A folded block's columns count as their cells.
  for (double* count :
    { &run.Rays.Cells.CellsUsed, &run.Rays.Cells.CellsEmpty, &run.Rays.Cells.CellsCollapsed })
    *count *= run.FoldedLayers;
  return true;
}

namespace
{
// An image of `rays` values (contents unspecified): an array of an earlier update where
// one is kept (no fresh pages to fault in), else a new one.
void FreshImage(
  flowimaging_vtk::ValueBuffers* buffers, std::size_t rays, flowimaging::HugeVector<double>& image)
{
  if (buffers)
    image = buffers->Take(rays);
  else
    image.resize(rays);
}
}

void vtkFlowImagingFilter::ComputeRayQuantities(Run& run) const
{
  // Other ranks hold no rays: an empty image with the same arrays and field data.
  const bool holdsImage = run.Par.Rank() == 0;
  const std::size_t rays =
    holdsImage ? std::size_t(run.Plane.GetNx()) * std::size_t(run.Plane.GetNy()) : 0;
  const int nxs = run.Plane.GetNx(), nys = run.Plane.GetNy();
  const double ds = run.Plane.PixelWidth(), dt = run.Plane.PixelHeight();
  const std::size_t nq = std::size_t(run.Settings.NumberOfQuantities());
  const flowimaging::HugeVector<double>& sums = run.Rays.Sums;
  RayImages& images = run.Images;
  // Image-space derivative scale: ImageDerivativeScale, or the mean cell edge, as a stencil
  // stride in rays per axis (at least 1): differences over about one cell, not over the
  // kinks of the piecewise-linear field between finer pixels.
  const double scale = this->ImageDerivativeScale > 0 ? this->ImageDerivativeScale : run.MeanCellEdge;
  auto strideOf = [scale](double rayPitch) {
    const double r = scale / rayPitch;
    return r >= 1.5 && std::isfinite(r) ? int(std::min(std::round(r), 1024.0)) : 1;
  };
  images.StrideS = strideOf(ds);
  images.StrideT = strideOf(dt);
  const auto fresh = [&](flowimaging::HugeVector<double>& image) {
    FreshImage(run.Settings.Buffers, rays, image);
  };
  fresh(images.Opd);
  flowimaging_vtk::ThreadedFor(0, vtkIdType(rays), 65536, [&](vtkIdType first, vtkIdType last) {
    for (vtkIdType p = first; p < last; ++p)
      images.Opd[p] = sums[std::size_t(p) * nq + flowimaging_vtk::QuantityDn];
  });
  const double* opd = images.Opd.data();
  if (this->OpticalMode == SCHLIEREN || this->OpticalMode == BACKGROUND_ORIENTED_SCHLIEREN)
  {
    fresh(images.EpsS);
    fresh(images.EpsT);
    if (run.FieldSpace)
      for (std::size_t p = 0; p < rays; ++p)
      {
        images.EpsS[p] = sums[p * nq + flowimaging_vtk::QuantityDnDs];
        images.EpsT[p] = sums[p * nq + flowimaging_vtk::QuantityDnDt];
      }
    else if (holdsImage)
      flowimaging::ImageDerivatives(nxs, nys, ds, dt, opd, images.EpsS.data(),
        images.EpsT.data(), nullptr, images.StrideS, images.StrideT);
  }
  if (this->OpticalMode == SHADOWGRAPH)
  {
    fresh(images.Laplacian);
    if (run.FieldSpace)
      for (std::size_t p = 0; p < rays; ++p)
        images.Laplacian[p] = sums[p * nq + flowimaging_vtk::QuantityLaplacianDn];
    else if (holdsImage)
      flowimaging::ImageDerivatives(nxs, nys, ds, dt, opd, nullptr, nullptr,
        images.Laplacian.data(), images.StrideS, images.StrideT);
  }
  // The sums are spent: free them, or with one quantity (an image's size) keep their array
  // for the images and the next update. (Larger, it would hold an image in twice its size
  // at the update's peak.)
  if (run.Settings.Buffers && nq == 1)
    run.Settings.Buffers->Give(std::move(run.Rays.Sums));
  run.Rays.Sums = flowimaging::HugeVector<double>();
}

void vtkFlowImagingFilter::ApplyOptics(Run& run) const
{
  RayImages& images = run.Images;
  const std::size_t rays = images.Opd.size();
  const auto fresh = [&](flowimaging::HugeVector<double>& image) {
    FreshImage(run.Settings.Buffers, rays, image);
  };
  fresh(images.Intensity);
  if (this->OpticalMode == INTERFEROGRAM)
    fresh(images.Fringe);
  // (Rows on the filter's threads: each pixel's values are its own.)
  const int rows = run.Par.Rank() == 0 ? run.Plane.GetNy() : 0;
  flowimaging_vtk::ThreadedFor(0, rows, 16, [&](vtkIdType first, vtkIdType last) {
    for (int j = int(first); j < int(last); ++j)
      for (int i = 0; i < run.Plane.GetNx(); ++i)
      {
        const std::size_t p = std::size_t(j) * run.Plane.GetNx() + i;
        const double s = run.Plane.PixelS(i), t = run.Plane.PixelT(j);
        if (!images.Fringe.empty())
          images.Fringe[p] = flowimaging::FringeNumber(run.Optics, s, t, images.Opd[p]);
        images.Intensity[p] = flowimaging::Intensity(run.Optics, s, t, images.Opd[p],
          images.EpsS.empty() ? 0.0 : images.EpsS[p], images.EpsT.empty() ? 0.0 : images.EpsT[p],
          images.Laplacian.empty() ? 0.0 : images.Laplacian[p]);
      }
  });
  if (this->OpticalMode == SCHLIEREN && this->SchlierenCutoff == COLOUR_FILTER)
    ColourRays(run.Optics, false, images);
  if (this->OpticalMode == BACKGROUND_ORIENTED_SCHLIEREN)
    this->ApplyBackground(run);
}

void vtkFlowImagingFilter::ApplyBackground(Run& run) const
{
  // (Documentation/physics.md section 13.) The background point each ray sees,
  // P = x / M + Z_D tan(eps), the background there (Intensity) and without the flow
  // (ReferenceBackground), and the dots' apparent displacement -M Z_D tan(eps) in output
  // pixels. Refracted rays carry their exit slopes tan(eps) in EpsS, EpsT. The background
  // is the random dots, or the picture of BackgroundImageFile.
  RayImages& images = run.Images;
  const std::size_t rays = images.Opd.size();
  flowimaging::BOSGeometry bos;
  bos.ObjectDistance = this->CameraDistance;
  bos.BackgroundDistance = this->BackgroundDistance;
  bos.FocalLength = this->CameraFocalLength;
  const double m = bos.BackgroundMagnification();
  if (run.HasPicture)
  {
    // The picture's size on the background: as given; a 0 component fitted to the other
    // by the aspect ratio of its (square) pixels; both 0: as wide as the image seen at the
    // background's distance, W / M. (Every rank: the field data carry it.)
    const double aspect = run.PicturePixels[1] / run.PicturePixels[0];
    double w = this->BackgroundImageSize[0], h = this->BackgroundImageSize[1];
    if (w == 0 && h == 0)
      w = run.Width / m;
    if (w == 0)
      w = h / aspect;
    if (h == 0)
      h = w * aspect;
    run.PictureSize[0] = w;
    run.PictureSize[1] = h;
  }
  // The camera's aperture blurs the flow (not the background it is focused on): each ray
  // sees the mean over kApertureSamples points of the disc its pixel's cone crosses.
  constexpr int kApertureSamples = 32;
  const double blur = flowimaging::ApertureBlurDiameter(bos, this->CameraFNumber);
  // Automatic dots: 2.5 output pixels across as the camera sees them (a background length
  // appears M times smaller in the image plane), covering half the background on average.
  const double pixel = std::max(run.Width / run.Nx, run.Height / run.Ny);
  const double diameter = this->DotDiameter > 0 ? this->DotDiameter : 2.5 * pixel / m;
  const double density =
    this->DotDensity > 0 ? this->DotDensity : 4.0 / (vtkMath::Pi() * diameter * diameter);
  // (Settings of the field data, on every rank alike.)
  run.ApertureBlur = blur;
  run.BackgroundDot[0] = diameter;
  run.BackgroundDot[1] = density;
  for (auto* image : { &images.Intensity, &images.Reference, &images.ShiftI, &images.ShiftJ })
    image->resize(rays);
  if (rays == 0)
    return;
  double offsetS[kApertureSamples], offsetT[kApertureSamples];
  flowimaging::ApertureOffsets(kApertureSamples, blur, offsetS, offsetT);
  const flowimaging::BackgroundPattern pattern(
    std::uint64_t(std::uint32_t(this->BackgroundSeed)), diameter, density);
  const flowimaging_vtk::BackgroundPicture* file = run.Picture;
  const flowimaging::BackgroundImage picture(file ? file->Width : 0, file ? file->Height : 0,
    file ? file->Luminance.data() : nullptr, run.PictureSize[0], run.PictureSize[1]);
  const int nx = run.Plane.GetNx(), ny = run.Plane.GetNy();
  flowimaging::HugeVector<double> angleS, angleT;
  const double* epsS = images.EpsS.data();
  const double* epsT = images.EpsT.data();
  if (this->RayModel == REFRACTED)
  {
    angleS.resize(rays);
    angleT.resize(rays);
    for (std::size_t p = 0; p < rays; ++p)
    {
      angleS[p] = std::atan(images.EpsS[p]);
      angleT[p] = std::atan(images.EpsT[p]);
    }
    epsS = angleS.data();
    epsT = angleT.data();
  }
  // One sample per ray (the rays are the pixels' k x k sub-pixels already), in bands of
  // rows on the filter's threads.
  const auto render = [&](const auto& background) {
    flowimaging_vtk::ThreadedFor(0, ny, 16, [&](vtkIdType j0, vtkIdType j1) {
      const std::size_t first = std::size_t(j0) * nx, n = std::size_t(j1 - j0) * nx;
      std::vector<double> p(n), q(n);
      const double h = run.Plane.GetHeight();
      // The band as an image of its own, centred where the band lies in the whole image.
      const double bandHeight = h * double(j1 - j0) / ny;
      const double shift = -0.5 * h + h * (double(j0) + 0.5 * double(j1 - j0)) / ny;
      for (int pass = blur > 0 ? 1 : 0; pass < 2; ++pass)
      {
        flowimaging::BOSBackgroundPositions(bos, run.Plane.GetWidth(), bandHeight, nx,
          int(j1 - j0), 1, pass == 0 ? epsS + first : nullptr, pass == 0 ? epsT + first : nullptr,
          p.data(), q.data());
        for (double& v : q)
          v += shift / m;
        flowimaging::RenderBackground(background, nx, int(j1 - j0), 1, p.data(), q.data(),
          (pass == 0 ? images.Intensity : images.Reference).data() + first);
      }
      if (blur > 0)
        flowimaging::RenderApertureBackground(bos, background, run.Plane.GetWidth(), h, nx, ny,
          epsS, epsT, kApertureSamples, offsetS, offsetT, run.Width / run.Nx,
          run.Height / run.Ny, int(j0), int(j1), images.Intensity.data(), images.ShiftI.data(),
          images.ShiftJ.data());
      else
        flowimaging::BOSDisplacementPixels(bos, run.Width / run.Nx, run.Height / run.Ny, n,
          epsS + first, epsT + first, images.ShiftI.data() + first, images.ShiftJ.data() + first);
    });
  };
  if (file)
    render(picture);
  else
    render(pattern);
}

void vtkFlowImagingFilter::CheckValidity(Run& run) const
{
  // Interferogram fringes finer than two rays alias; the straight-ray model needs each
  // ray's drift inside the object (deflection x depth) below a pixel; the linear
  // shadowgraph needs |L lap OPD| << 1. Measured on rank 0, shared.
  Validity& v = run.Valid;
  if (run.Par.Rank() == 0)
    this->MeasureValidity(run);
  run.Par.AllMax(
    { &v.AliasedFraction, &v.MaxDeflection, &v.MaxDisplacement, &v.MaxShadowgraphContrast });
  if (run.Par.Rank() != 0)
    return;
  if (v.AliasedFraction > 0)
    vtkWarningMacro(<< 100.0 * v.AliasedFraction << "% of the interferogram's pixels alias: "
                    << "fringes finer than two rays; raise Resolution or Supersampling");
  if (v.MaxDisplacement > run.PixelSize())
    vtkWarningMacro("straight rays are not valid for this scene: rays drift up to "
      << v.MaxDisplacement << " inside the object (max deflection " << v.MaxDeflection
      << " rad), more than a pixel (" << run.PixelSize()
      << "); RayModel 'Refracted' traces the bent rays");
  if (this->OpticalMode == SHADOWGRAPH && this->IntensityScale == PHYSICAL &&
    v.MaxShadowgraphContrast > kLinearShadowgraphLimit)
    vtkWarningMacro("the linear shadowgraph is not valid for this scene: |L lap OPD| reaches "
      << v.MaxShadowgraphContrast
      << " (it needs << 1; rays cross and caustics form): reduce the screen distance");
}

void vtkFlowImagingFilter::MeasureValidity(Run& run) const
{
  const RayImages& images = run.Images;
  const int nxs = run.Plane.GetNx(), nys = run.Plane.GetNy();
  Validity& v = run.Valid;
  if (!images.Fringe.empty())
    v.AliasedFraction = flowimaging::AliasedPixelFraction(nxs, nys, run.K, images.Fringe.data());
  // Depth of the data along the view: the extent of the bounds' corners along d.
  double zmin = VTK_DOUBLE_MAX, zmax = -VTK_DOUBLE_MAX;
  for (int corner = 0; corner < 8; ++corner)
  {
    const double x[3] = { run.Bounds[corner & 1], run.Bounds[2 + ((corner >> 1) & 1)],
      run.Bounds[4 + ((corner >> 2) & 1)] };
    double stz[3];
    run.Plane.ToView(x, stz);
    zmin = std::min(zmin, stz[2]);
    zmax = std::max(zmax, stz[2]);
  }
  // Deflections for the drift: the schlieren's own, else differences of the OPD, made a
  // band of rows at a time (a buffer of the band's size, not of the image's) on the
  // filter's threads; the maxima of the bands combine to the same bits in any order.
  constexpr int kBandRows = 16;
  const int bands = (nys + kBandRows - 1) / kBandRows;
  std::vector<flowimaging::ModelValidity> perBand(std::size_t(std::max(bands, 0)));
  const double* lap = images.Laplacian.empty() ? nullptr : images.Laplacian.data();
  flowimaging_vtk::ThreadedFor(0, bands, 1, [&](vtkIdType first, vtkIdType last) {
    std::vector<double> differences;
    for (vtkIdType b = first; b < last; ++b)
    {
      const int j0 = int(b) * kBandRows, j1 = std::min(nys, j0 + kBandRows);
      const std::size_t offset = std::size_t(j0) * nxs, n = std::size_t(j1 - j0) * nxs;
      const double* es = images.EpsS.empty() ? nullptr : images.EpsS.data() + offset;
      const double* et = images.EpsT.empty() ? nullptr : images.EpsT.data() + offset;
      if (!es)
      {
        differences.resize(2 * n);
        flowimaging::ImageDerivativeRows(nxs, nys, run.Plane.PixelWidth(),
          run.Plane.PixelHeight(), images.Opd.data(), j0, j1, differences.data(),
          differences.data() + n, nullptr);
        es = differences.data();
        et = differences.data() + n;
      }
      perBand[std::size_t(b)] = flowimaging::MeasureValidity(
        n, es, et, lap ? lap + offset : nullptr, zmax - zmin, this->ScreenDistance);
    }
  });
  for (const flowimaging::ModelValidity& m : perBand)
  {
    v.MaxDeflection = std::max(v.MaxDeflection, m.MaxDeflection);
    v.MaxDisplacement = std::max(v.MaxDisplacement, m.MaxDisplacement);
    v.MaxShadowgraphContrast = std::max(v.MaxShadowgraphContrast, m.MaxShadowgraphContrast);
  }
}

void vtkFlowImagingFilter::AssembleOutput(Run& run, vtkImageData* output) const
{
  const flowimaging_vtk::OutputImage out(output, run.Nx, run.Ny, run.K, run.Par.Rank() == 0);
  out.SetGeometry(run.Width, run.Height);
  // One-component images of one ray per pixel become the output's arrays (no copies);
  // the images are not used after this.
  RayImages& images = run.Images;
  out.AdoptPointArray("Intensity", images.Intensity, true);
  out.AdoptPointArray("OpticalPathDifference", images.Opd);
  if (this->OpticalMode == SCHLIEREN || this->OpticalMode == BACKGROUND_ORIENTED_SCHLIEREN)
    out.AddPointArray("Deflection", { &images.EpsS, &images.EpsT });
  if (this->OpticalMode == SCHLIEREN && this->SchlierenCutoff == COLOUR_FILTER)
    out.AddPointArray("Colour", { &images.Red, &images.Green, &images.Blue });
  if (this->OpticalMode == BACKGROUND_ORIENTED_SCHLIEREN)
  {
    out.AdoptPointArray("ReferenceBackground", images.Reference);
    out.AddPointArray("BOSDisplacement", { &images.ShiftI, &images.ShiftJ });
  }
  if (this->OpticalMode == INTERFEROGRAM)
    out.AdoptPointArray("FringeNumber", images.Fringe);
  if (this->OpticalMode == SHADOWGRAPH)
    out.AdoptPointArray("LaplacianOPD", images.Laplacian);
  if (this->ComputeOverlapLength)
    out.AdoptPointArray("OverlapLength", run.Rays.OverlapLength);
  // Field data: what made the image.
  this->AddSceneFieldData(run, output->GetFieldData());
  this->AddMethodFieldData(run, output->GetFieldData());
  this->AddCountFieldData(run, output->GetFieldData());
  // The colour range to show the image with, the same on every rank (a collective).
  // (The colour filter's luminance is a brightness in [0, 1], as a background's.)
  const bool colour = this->OpticalMode == SCHLIEREN && this->SchlierenCutoff == COLOUR_FILTER;
  flowimaging_vtk::AddDisplayRange(output, run.Par,
    colour ? flowimaging::OpticalMode::BackgroundOrientedSchlieren : run.Optics.Mode,
    run.Optics.Scale);
  // Pipeline time passes through.
  if (run.Input->GetInformation()->Has(vtkDataObject::DATA_TIME_STEP()))
    output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(),
      run.Input->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()));
}

void vtkFlowImagingFilter::AddSceneFieldData(const Run& run, vtkFieldData* fd) const
{
  AddString(fd, "OpticalMode", ModeName(this->OpticalMode));
  AddString(fd, "IntensityScale",
    flowimaging::IntensityScaleName(static_cast<flowimaging::IntensityScale>(this->IntensityScale)));
  AddString(fd, "DensityArray", run.DensityName + (run.OnPoints ? " (points)" : " (cells)"));
  AddString(fd, "SceneModel", SceneModelName(this->SceneModel));
  AddString(fd, "RayModel", this->RayModel == REFRACTED ? "Refracted" : "Straight");
  if (this->SceneModel == PLANAR)
    AddDouble(fd, "SpanLength", this->SpanLength);
  if (this->SceneModel == AXISYMMETRIC)
  {
    double axis[3] = { this->AxisDirection[0], this->AxisDirection[1], this->AxisDirection[2] };
    vtkMath::Normalize(axis);
    AddDoubles(fd, "AxisOrigin", this->AxisOrigin, 3);
    AddDoubles(fd, "AxisDirection", axis, 3);
    AddDouble(fd, "NumberOfRevolvedTriangles", run.RevolvedTriangles);
    AddDouble(fd, "MeridianOverlapFraction", run.MeridianOverlap);
    AddDouble(fd, "NumberOfClippedTriangles", run.MeridianResolved.Clipped);
    AddDouble(fd, "ReusedRevolvedTriangles", run.ReusedRevolvedTriangles * run.Par.Size());
  }
  // The instances the scene is made of (the data themselves first): their number and
  // their maps x' = A x + b, 12 numbers each (A by rows, then b).
  const std::size_t instances = std::max<std::size_t>(1, run.Instances.size());
  AddDouble(fd, "SceneInstances", double(instances));
  std::vector<double> maps(12 * instances, 0.0);
  for (std::size_t j = 0; j < run.Instances.size(); ++j)
    run.Instances[j].Matrix(&maps[12 * j]);
  if (run.Instances.empty())
    maps[0] = maps[4] = maps[8] = 1.0;
  AddDoubles(fd, "SceneInstanceTransforms", maps.data(), int(maps.size()));
  AddDoubles(fd, "ViewDirection", run.Plane.Direction(), 3);
  AddDoubles(fd, "ViewUp", run.Plane.Up(), 3);
  AddDoubles(fd, "ViewRight", run.Plane.Right(), 3);
  AddDoubles(fd, "ImageCenter", run.Plane.Center(), 3);
  const double size[2] = { run.Width, run.Height };
  AddDoubles(fd, "ImageSize", size, 2);
  AddDouble(fd, "Wavelength", this->Wavelength);
  AddDouble(fd, "GladstoneDaleConstant", this->GladstoneDaleConstant);
  AddDouble(fd, "ReferenceDensity", this->ReferenceDensity);
  AddDouble(fd, "NumberOfSpecies", double(this->Internal->Species.size()));
  AddDouble(fd, "FringeTilt", this->FringeTilt);
  AddString(fd,
    "FringeOrientation", this->FringeOrientation == HORIZONTAL ? "Horizontal" : "Vertical");
  AddDouble(fd, "KnifeEdgeAngle", this->KnifeEdgeAngle);
  if (this->OpticalMode == SCHLIEREN)
  {
    static const char* cutoffs[] = { "Knife Edge", "Graded Filter", "Colour Filter" };
    AddString(fd, "SchlierenCutoff", cutoffs[this->SchlierenCutoff]);
    if (this->SchlierenCutoff == GRADED_FILTER)
      AddDouble(fd, "GradedFilterWidth", this->GradedFilterWidth);
    if (this->SchlierenCutoff == COLOUR_FILTER)
    {
      // The key of the colours: a disc of displacements up to R_f, centre white.
      constexpr int kLegend = 65;
      std::vector<double> legend(3 * kLegend * kLegend);
      flowimaging::RainbowLegend(kLegend, legend.data());
      AddDouble(fd, "ColourFilterRadius", this->ColourFilterRadius);
      vtkNew<vtkDoubleArray> key;
      key->SetName("ColourLegend");
      key->SetNumberOfComponents(3);
      key->SetNumberOfTuples(kLegend * kLegend);
      std::copy(legend.begin(), legend.end(), key->GetPointer(0));
      fd->AddArray(key);
    }
  }
  if (this->OpticalMode == BACKGROUND_ORIENTED_SCHLIEREN)
  {
    AddDouble(fd, "BackgroundDistance", this->BackgroundDistance);
    AddDouble(fd, "CameraDistance", this->CameraDistance);
    if (run.HasPicture)
    {
      AddString(fd, "BackgroundImageFile", this->BackgroundImageFile);
      AddDoubles(fd, "BackgroundImagePixels", run.PicturePixels, 2);
      AddDoubles(fd, "BackgroundImageSize", run.PictureSize, 2);
    }
    else
      AddDoubles(fd, "BackgroundDots", run.BackgroundDot, 2);
    AddDouble(fd, "CameraFocalLength", this->CameraFocalLength);
    AddDouble(fd, "CameraFNumber", this->CameraFNumber);
    AddDouble(fd, "ApertureBlurDiameter", run.ApertureBlur);
    if (!run.HasPicture)
      AddDouble(fd, "BackgroundSeed", this->BackgroundSeed);
  }
  if (this->IntensityScale == PHYSICAL)
  {
    AddDouble(fd, "ScreenDistance", this->ScreenDistance);
    AddDouble(fd, "FocalLength", this->FocalLength);
    AddDouble(fd, "SourceImageHeight", this->SourceImageHeight);
    AddDouble(fd, "CutoffHeight", this->CutoffHeight);
  }
  const Validity& v = run.Valid;
  if (this->OpticalMode == INTERFEROGRAM)
    AddDouble(fd, "AliasedPixelFraction", v.AliasedFraction);
  AddDouble(fd, "MaxDeflection", v.MaxDeflection);
  AddDouble(fd, "MaxRayDisplacement", v.MaxDisplacement);
  AddDouble(fd, "RayDisplacementOverPixel", v.MaxDisplacement / run.PixelSize());
  if (this->OpticalMode == SHADOWGRAPH)
    AddDouble(fd, "MaxShadowgraphContrast", v.MaxShadowgraphContrast);
  if (this->RayModel == REFRACTED)
  {
    const flowimaging_vtk::RefractedImages& r = run.Refraction;
    AddDouble(fd, "MaxRayDrift", r.MaxDrift);
    AddDouble(fd, "MaxExitAngle", r.MaxExitAngle);
    AddDouble(fd, "RaysReflected", r.Reflected);
    AddDouble(fd, "RaysStuck", r.Stuck);
    if (r.LightSource > 0)
      AddDouble(fd, "LightOutsideImage", r.LightOutside / r.LightSource);
    AddDouble(fd, "NumberOfTetrahedra", run.RefractedTets);
    AddDouble(fd, "TetrahedraPerRay", r.Rays > 0 ? r.Crossings / r.Rays : 0.0);
  }
}

void vtkFlowImagingFilter::AddMethodFieldData(const Run& run, vtkFieldData* fd) const
{
  AddString(fd,
    "IntegrationMethod", this->IntegrationMethod == FIXED_STEP ? "Fixed Step" : "Exact");
  if (this->IntegrationMethod == FIXED_STEP)
    AddDouble(fd, "StepSize", run.Step);
  AddString(fd, "DerivativeMethod",
    !run.NeedsDerivatives ? "None" : (run.FieldSpace ? "Field Space" : "Image Space"));
  if (run.NeedsDerivatives && !run.FieldSpace)
  {
    const double strides[2] = { double(run.Images.StrideS), double(run.Images.StrideT) };
    AddDoubles(fd, "ImageDerivativeStride", strides, 2);
  }
  AddDouble(fd, "Supersampling", run.K);
  AddString(fd, "Interpolation", run.Settings.Quadratic ? "Quadratic" : "Linear");
}

void vtkFlowImagingFilter::AddCountFieldData(const Run& run, vtkFieldData* fd) const
{
  const flowimaging_vtk::IntegrationResult& rays = run.Rays;
  AddDouble(fd, "NumberOfRays", double(std::size_t(run.Plane.GetNx()) * run.Plane.GetNy()));
  AddDouble(fd, "NumberOfThreadRegions", run.ThreadRegions);
  AddDouble(fd, "NumberOfCellsUsed", rays.Cells.CellsUsed);
  AddDouble(fd, "NumberOfCellsSkipped", run.Cells.Skipped);
  AddDouble(fd, "NumberOfCellsEmpty", rays.Cells.CellsEmpty);
  AddDouble(fd, "NumberOfCellsCollapsed", rays.Cells.CellsCollapsed);
  AddDouble(fd, "NumberOfCellsLowerDimension", run.Cells.LowerDimension);
  AddDouble(fd, "NumberOfCellsGeneric", run.Cells.Generic);
  AddDouble(fd, "ReusedGhostLayers", run.Cells.ReusedGhostLayers);
  AddDouble(fd, "ReusedExtrusion", run.Cells.ReusedExtrusion);
  AddDouble(fd, "ReusedQuadDiagonals", run.Cells.ReusedDiagonals);
  AddDouble(fd, "ReusedWorldDerivatives", run.Cells.ReusedDerivatives);
  AddDouble(fd, "ReusedOverlapSearch", run.ReusedOverlapSearch);
  AddString(fd, "OverlapRule", OverlapRuleName(this->OverlapRule));
  AddDouble(fd, "NumberOfOverlapStretches", rays.OverlapStretches);
  AddDouble(fd, "NumberOfOverlapCandidateCells", rays.OverlapCandidates);
  AddString(fd, "ParallelStrategy", StrategyName(run.Strategy));
  AddString(fd, "ParallelStrategyRequested", StrategyName(this->ParallelStrategy));
  AddDouble(fd, "NumberOfRanks", run.Par.Size());
  AddDouble(fd, "BytesCommunicated", rays.BytesSent);
  AddDoubles(fd, "WorkPerRank", rays.RankWork.data(), int(rays.RankWork.size()));
  // Load balance: max / mean of the work per rank (1 = perfect).
  double maxWork = 0.0, meanWork = 0.0;
  for (double w : rays.RankWork)
  {
    maxWork = std::max(maxWork, w);
    meanWork += w / run.Par.Size();
  }
  AddDouble(fd, "LoadBalance", meanWork > 0 ? maxWork / meanWork : 1.0);
}

void vtkFlowImagingFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "OpticalMode: " << ModeName(this->OpticalMode) << "\n";
  os << indent << "ViewDirection: " << this->ViewDirection[0] << " " << this->ViewDirection[1]
     << " " << this->ViewDirection[2] << "\n";
  os << indent << "ViewUp: " << this->ViewUp[0] << " " << this->ViewUp[1] << " "
     << this->ViewUp[2] << "\n";
  os << indent << "ImageCenter: "
     << (this->UseInputCenter ? std::string("(input bounds centre)")
                              : std::to_string(this->ImageCenter[0]) + " " +
           std::to_string(this->ImageCenter[1]) + " " + std::to_string(this->ImageCenter[2]))
     << "\n";
  os << indent << "ImageSize: " << this->ImageSize[0] << " " << this->ImageSize[1] << "\n";
  os << indent << "Resolution: " << this->Resolution[0] << " " << this->Resolution[1] << "\n";
  os << indent << "GladstoneDaleConstant: " << this->GladstoneDaleConstant << "\n";
  os << indent << "ReferenceDensity: " << this->ReferenceDensity << "\n";
  os << indent << "Species: " << this->Internal->Species.size() << "\n";
  os << indent << "Wavelength: " << this->Wavelength << "\n";
  os << indent << "FringeTilt: " << this->FringeTilt << "\n";
  os << indent << "FringeOrientation: " << this->FringeOrientation << "\n";
  os << indent << "KnifeEdgeAngle: " << this->KnifeEdgeAngle << "\n";
  os << indent << "IntensityScale: " << this->IntensityScale << "\n";
  os << indent << "ScreenDistance: " << this->ScreenDistance << "\n";
  os << indent << "FocalLength: " << this->FocalLength << "\n";
  os << indent << "SourceImageHeight: " << this->SourceImageHeight << "\n";
  os << indent << "CutoffHeight: " << this->CutoffHeight << "\n";
  os << indent << "BackgroundImageFile: "
     << (this->BackgroundImageFile ? this->BackgroundImageFile : "(none: random dots)") << "\n";
  os << indent << "BackgroundImageSize: " << this->BackgroundImageSize[0] << " "
     << this->BackgroundImageSize[1] << "\n";
  os << indent << "IntegrationMethod: " << this->IntegrationMethod << "\n";
  os << indent << "StepSize: " << this->StepSize << "\n";
  os << indent << "ImageDerivativeScale: " << this->ImageDerivativeScale << "\n";
  os << indent << "DerivativeMethod: " << this->DerivativeMethod << "\n";
  os << indent << "Interpolation: " << (this->Interpolation == QUADRATIC ? "Quadratic" : "Linear")
     << "\n";
  os << indent << "Supersampling: " << this->Supersampling << "\n";
  os << indent << "NumberOfRegions: " << this->NumberOfRegions << "\n";
  os << indent << "OverlapRule: " << OverlapRuleName(this->OverlapRule) << "\n";
  os << indent << "ComputeOverlapLength: " << this->ComputeOverlapLength << "\n";
  os << indent << "ParallelStrategy: " << StrategyName(this->ParallelStrategy) << "\n";
  os << indent << "CacheBetweenUpdates: " << this->CacheBetweenUpdates << "\n";
  os << indent << "SceneModel: " << SceneModelName(this->SceneModel) << "\n";
  os << indent << "SpanLength: " << this->SpanLength << "\n";
  os << indent << "SymmetryPlanes: " << this->GetNumberOfSymmetryPlanes() << "\n";
  os << indent << "PeriodicCopies: " << this->PeriodicCopies << "\n";
  os << indent << "AxisOrigin: " << this->AxisOrigin[0] << " " << this->AxisOrigin[1] << " "
     << this->AxisOrigin[2] << "\n";
  os << indent << "AxisDirection: " << this->AxisDirection[0] << " " << this->AxisDirection[1]
     << " " << this->AxisDirection[2] << "\n";
  os << indent << "Controller: " << this->Controller << "\n";
}
