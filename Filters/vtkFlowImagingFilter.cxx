// vtkFlowImagingFilter: validate -> extract -> core -> assemble.
//
// Phases of RequestData:
//   1. Validate the settings and the input (density array, 3-D cells, finite values).
//   2. Build the image plane (view basis, centre, size) from the properties and bounds.
//   3. Field-space derivatives on a multiblock input need neighbours across block
//      interfaces: two layers of ghost cells are generated first (physics.md section 5),
//      and skipped when integrating since they are marked DUPLICATECELL.
//   4. Extract every leaf into core records (view coordinates, n - n0 and its derivatives).
//   5. Core: footprints -> balanced regions -> exact chord integration per region, on
//      threads (vtkSMPTools), one traversal for every quantity the mode needs.
//   6. Optics on the (super-sampled) ray grid, average to pixels, assemble the output.
#include "vtkFlowImagingFilter.h"

#include "Derivatives.h"
#include "ImagePlane.h"
#include "Optics.h"
#include "RayIntegration.h"
#include "vtkFlowImagingExtract.h"
#include "vtkFlowImagingGhosts.h"
#include "vtkFlowImagingParallel.h"
#include "vtkFlowImagingStrategy.h"

#include <vtkCellData.h>
#include <vtkCompositeDataIterator.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkDataSet.h>
#include <vtkDataSetAttributes.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkGhostCellsGenerator.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkIntArray.h>
#include <vtkMath.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkMultiProcessController.h>
#include <vtkRectilinearGrid.h>
#include <vtkStructuredGrid.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkSMPTools.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkStringArray.h>
#include <vtkUniformGridAMR.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

vtkStandardNewMacro(vtkFlowImagingFilter);

namespace
{
// Largest accepted pixel count per axis, and rays per image (after supersampling): an
// image of 2^26 rays with 3 quantities needs about 1.6 GB of accumulators.
constexpr int kMaxResolution = 16384;
constexpr double kMaxRays = double(1 << 26);
// Regions per thread when NumberOfRegions is automatic: enough for load balance.
constexpr int kRegionsPerThread = 8;
// |L lap OPD| above which the linear shadowgraph is reported invalid (it needs << 1).
constexpr double kLinearShadowgraphLimit = 0.1;

const char* ModeName(int mode)
{
  switch (mode)
  {
    case vtkFlowImagingFilter::SHADOWGRAPH:
      return "Shadowgraph";
    case vtkFlowImagingFilter::SCHLIEREN:
      return "Schlieren";
    case vtkFlowImagingFilter::INTERFEROGRAM:
      return "Interferogram";
    default:
      return "Optical Path Difference";
  }
}

const char* StrategyName(int strategy)
{
  switch (strategy)
  {
    case vtkFlowImagingFilter::REGION_PARTITION:
      return "Region Partition";
    case vtkFlowImagingFilter::SUM_COMPOSITE:
      return "Sum Composite";
    default:
      return "Auto";
  }
}

using flowimaging_vtk::Leaf;

const char* OverlapRuleName(int rule)
{
  switch (rule)
  {
    case vtkFlowImagingFilter::BLOCK_ORDER:
      return "Block Order";
    case vtkFlowImagingFilter::COUNT_ALL:
      return "Count All";
    default:
      return "Finest Cell";
  }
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

void AddString(vtkFieldData* fd, const char* name, const std::string& value)
{
  vtkNew<vtkStringArray> a;
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

void AddDoubles(vtkFieldData* fd, const char* name, const double* values, int n)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(n);
  a->InsertNextTuple(values);
  fd->AddArray(a);
}

void AddDouble(vtkFieldData* fd, const char* name, double value)
{
  AddDoubles(fd, name, &value, 1);
}

void AddCount(vtkFieldData* fd, const char* name, double value)
{
  // Counts may exceed 2^31: stored as doubles (exact up to 2^53).
  AddDouble(fd, name, value);
}

vtkSmartPointer<vtkDoubleArray> NewPointArray(const char* name, int components, vtkIdType n)
{
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(n);
  return a;
}
} // namespace

struct vtkFlowImagingFilter::Internals
{
  std::vector<std::pair<std::string, double>> Species;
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

int vtkFlowImagingFilter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkDataObject* input = vtkDataObject::GetData(inInfo);
  vtkImageData* output = vtkImageData::GetData(outInfo);
  if (!output)
  {
    vtkErrorMacro("output is not a vtkImageData");
    return 0;
  }
  output->Initialize();
  // Collectives: every rank takes every step below, with or without data; failures are
  // agreed on (failAll: a rule every rank evaluates alike; failLocal: this rank's data,
  // agreed with an all-reduce) so that no rank returns early between two collectives.
  flowimaging_vtk::Parallel par(this->Controller);
  auto failAll = [&](const std::string& message) {
    if (par.Rank() == 0)
      vtkErrorMacro(<< message);
    output->Initialize();
    return 0;
  };

  // ---- 1. Validate settings --------------------------------------------------------
  const int nx = this->Resolution[0], ny = this->Resolution[1], k = this->Supersampling;
  std::string error;
  if (!this->ValidResolution(&error))
    return failAll(error);
  if (this->ImageSize[0] < 0 || this->ImageSize[1] < 0 || !std::isfinite(this->ImageSize[0]) ||
    !std::isfinite(this->ImageSize[1]))
    return failAll("image size must be non-negative and finite (0 = fit the input)");
  if (!std::isfinite(this->GladstoneDaleConstant) || !std::isfinite(this->ReferenceDensity))
    return failAll("Gladstone-Dale constant and reference density must be finite");
  flowimaging::OpticsSettings optics;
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
  if (!optics.Validate(&error))
    return failAll(error);
  for (const auto& species : this->Internal->Species)
    if (species.first.empty() || !std::isfinite(species.second))
      return failAll("every species needs a mass-fraction array name and a finite K_i");

  // ---- Input ------------------------------------------------------------------------
  std::vector<Leaf> leaves = flowimaging_vtk::CollectLeaves(input);
  vtkIdType totalCells = 0, duplicateCells = 0;
  double bounds[6] = { VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX,
    VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX };
  for (const Leaf& leaf : leaves)
  {
    if (leaf.Data->GetNumberOfCells() == 0)
      continue;
    totalCells += leaf.Data->GetNumberOfCells();
    // Ghost copies of other pieces' cells (DUPLICATECELL) do not count as the input's cells:
    // the mean cell size must not depend on how many ranks share the data.
    if (vtkUnsignedCharArray* ghosts = leaf.Data->GetCellGhostArray())
      for (vtkIdType c = 0; c < ghosts->GetNumberOfTuples(); ++c)
        duplicateCells += (ghosts->GetValue(c) & vtkDataSetAttributes::DUPLICATECELL) ? 1 : 0;
    double b[6];
    leaf.Data->GetBounds(b);
    for (int i = 0; i < 3; ++i)
    {
      bounds[2 * i] = std::min(bounds[2 * i], b[2 * i]);
      bounds[2 * i + 1] = std::max(bounds[2 * i + 1], b[2 * i + 1]);
    }
  }
  // Ranks agree on the global bounds and cell count (ranks without data take part too).
  double cellCounts[2] = { double(totalCells), double(duplicateCells) };
  par.AllSum(cellCounts, 2);
  const double cellCount = cellCounts[0];
  const double ownedCellCount = std::max(1.0, cellCounts[0] - cellCounts[1]);
  {
    double mins[3] = { bounds[0], bounds[2], bounds[4] };
    double maxs[3] = { bounds[1], bounds[3], bounds[5] };
    par.AllMin(mins, 3);
    par.AllMax(maxs, 3);
    for (int i = 0; i < 3; ++i)
    {
      bounds[2 * i] = mins[i];
      bounds[2 * i + 1] = maxs[i];
    }
  }
  if (cellCount == 0)
    return failAll("the input is empty: it has no cells to image");
  for (double b : bounds)
    if (!std::isfinite(b))
      return failAll("the input has non-finite point coordinates");

  // The density array: the selection, or the default rule on the lowest rank with data.
  std::string densityName;
  bool onPoints = true;
  auto hasArray = [&](const std::string& name, bool points) {
    for (const Leaf& leaf : leaves)
    {
      vtkDataSetAttributes* a = points
        ? static_cast<vtkDataSetAttributes*>(leaf.Data->GetPointData())
        : static_cast<vtkDataSetAttributes*>(leaf.Data->GetCellData());
      if (a->GetAbstractArray(name.c_str()))
        return true;
    }
    return false;
  };
  vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
  if (arrayInfo && arrayInfo->Has(vtkDataObject::FIELD_NAME()) &&
    arrayInfo->Get(vtkDataObject::FIELD_NAME()) &&
    *arrayInfo->Get(vtkDataObject::FIELD_NAME()) != '\0')
  {
    densityName = arrayInfo->Get(vtkDataObject::FIELD_NAME());
    const int association = arrayInfo->Has(vtkDataObject::FIELD_ASSOCIATION())
      ? arrayInfo->Get(vtkDataObject::FIELD_ASSOCIATION())
      : vtkDataObject::FIELD_ASSOCIATION_POINTS;
    if (association != vtkDataObject::FIELD_ASSOCIATION_POINTS &&
      association != vtkDataObject::FIELD_ASSOCIATION_CELLS)
      return failAll("the density array must be point data or cell data");
    onPoints = association == vtkDataObject::FIELD_ASSOCIATION_POINTS;
    // A selection made before the input's arrays were known may carry the wrong
    // association: when the name exists (on any rank) only with the other one, use that.
    double found[2] = { hasArray(densityName, onPoints) ? 1.0 : 0.0,
      hasArray(densityName, !onPoints) ? 1.0 : 0.0 };
    par.AllMax(found, 2);
    if (found[0] == 0.0 && found[1] != 0.0)
      onPoints = !onPoints;
  }
  else
  {
    const bool mine = DefaultDensity(leaves, densityName, onPoints);
    double source = mine ? par.Rank() : par.Size();
    par.AllMin(&source, 1);
    if (source >= par.Size())
      return failAll("no density array: the input has no one-component numeric point or cell "
                     "array");
    int points = onPoints ? 1 : 0;
    par.Broadcast(densityName, points, int(source));
    onPoints = points != 0;
  }

  // ---- 2. Image plane --------------------------------------------------------------
  double center[3] = { this->ImageCenter[0], this->ImageCenter[1], this->ImageCenter[2] };
  if (this->UseInputCenter)
    for (int i = 0; i < 3; ++i)
      center[i] = 0.5 * (bounds[2 * i] + bounds[2 * i + 1]);
  flowimaging::ImagePlane plane;
  if (!plane.SetView(this->ViewDirection, this->ViewUp, center, &error))
    return failAll(error);
  double width = this->ImageSize[0], height = this->ImageSize[1];
  if (width == 0 || height == 0)
  {
    double fitW, fitH;
    plane.FitBounds(bounds, &fitW, &fitH);
    // A flat input seen edge-on has no extent across the view: give it one pixel's worth
    // of the other axis so that the image stays well defined.
    if (width == 0)
      width = fitW > 0 ? fitW : (fitH > 0 ? fitH : 1.0);
    if (height == 0)
      height = fitH > 0 ? fitH : width;
  }
  if (!plane.SetImage(width, height, nx * k, ny * k, &error))
    return failAll(error);

  // The mean cell edge of the input, (V / N)^(1/3) with V the volume of its bounding box
  // and N its cells (global V and N: every rank takes the same value); for a flat box,
  // the diagonal over N^(1/3).
  const double ex = bounds[1] - bounds[0], ey = bounds[3] - bounds[2], ez = bounds[5] - bounds[4];
  const double diagonal = std::sqrt(ex * ex + ey * ey + ez * ez);
  const double meanCellEdge = ex * ey * ez > 0 ? std::cbrt(ex * ey * ez / ownedCellCount)
                                                : diagonal / std::cbrt(ownedCellCount);
  // The fixed step (FIXED_STEP only): given, or half the mean cell edge.
  double step = 0.0;
  if (this->IntegrationMethod == FIXED_STEP)
  {
    step = this->StepSize > 0 ? this->StepSize : 0.5 * meanCellEdge;
    const double size = std::max(width, height);
    // Refused before any work: steps below rounding of the image's size, or so many
    // samples across the input that a ray would take seconds.
    constexpr double kMinStepOverSize = 1e-7;
    constexpr double kMaxSamplesAcross = 1e6;
    // At least two samples across the input: a coarser lattice misses most of it.
    constexpr double kMinSamplesAcross = 2.0;
    if (!(step >= kMinStepOverSize * size) || diagonal / step > kMaxSamplesAcross ||
      diagonal / step < kMinSamplesAcross)
    {
      std::ostringstream msg;
      msg << "StepSize " << step << " is out of range for this input (depth " << diagonal
          << ", image size " << size << "): it must be at least " << kMinStepOverSize
          << " of the image size and give between " << kMinSamplesAcross << " and "
          << kMaxSamplesAcross << " samples across the input; use 0 for the automatic step";
      return failAll(msg.str());
    }
    if (step > meanCellEdge && par.Rank() == 0)
      vtkWarningMacro("StepSize " << step << " is coarser than the mean cell edge "
                                  << meanCellEdge
                                  << ": the fixed-step samples skip cells and the image "
                                     "undersamples the field (the Exact method does not)");
  }

  // ---- 3. Quantities and ghosts ------------------------------------------------------
  const bool needsDerivatives =
    this->OpticalMode == SHADOWGRAPH || this->OpticalMode == SCHLIEREN;
  int derivativeMethod = this->DerivativeMethod;
  if (needsDerivatives && derivativeMethod == FIELD_SPACE && !onPoints)
  {
    if (par.Rank() == 0)
      vtkWarningMacro("density '" << densityName
                                << "' is cell data, which has no point gradients: using "
                                   "image-space derivatives");
    derivativeMethod = IMAGE_SPACE;
  }
  const bool fieldSpace = needsDerivatives && derivativeMethod == FIELD_SPACE;
  flowimaging_vtk::ExtractSettings settings;
  settings.Plane = &plane;
  settings.DensityName = densityName;
  settings.DensityOnPoints = onPoints;
  settings.GladstoneDale = this->GladstoneDaleConstant;
  settings.ReferenceDensity = this->ReferenceDensity;
  settings.Species = this->Internal->Species;
  settings.Derivatives = !fieldSpace ? flowimaging_vtk::FieldDerivatives::None
    : this->OpticalMode == SCHLIEREN ? flowimaging_vtk::FieldDerivatives::Deflection
                                     : flowimaging_vtk::FieldDerivatives::Laplacian;

  // Gradients must see across block interfaces and across the partition boundaries of
  // ranks (physics.md section 5) whenever the data come in more than one piece over all
  // ranks. Structured blocks get two ghost layers from vtkGhostCellsGenerator (a
  // collective; the decisions use global counts so that every rank takes part);
  // unstructured blocks exchange the cells around their boundaries after extraction.
  flowimaging_vtk::Ghosts ghosts(par, this->Controller, this);
  ghosts.CountPieces(leaves);
  const bool severalPieces = ghosts.SeveralPieces();
  // AMR levels overlap instead of meeting at faces: no interface ghosts for them.
  if (fieldSpace && severalPieces && ghosts.AnyStructured() &&
    !vtkUniformGridAMR::SafeDownCast(input))
    ghosts.AddStructuredLayers(leaves);
  this->UpdateProgress(0.1);

  // ---- 4. Extract --------------------------------------------------------------------
  std::vector<flowimaging_vtk::BlockRecords> records(leaves.size());
  std::vector<flowimaging::Mesh> meshes;
  flowimaging_vtk::ExtractCounts counts;
  bool extracted = true;
  for (std::size_t b = 0; b < leaves.size() && extracted; ++b)
  {
    extracted = flowimaging_vtk::ExtractBlock(
      leaves[b].Data, leaves[b].Name, settings, records[b], counts, error);
    meshes.push_back(records[b].AsMesh());
    meshes.back().Block = leaves[b].Order;
  }
  // This rank's data may be bad while others' are fine: report here, agree, stop together.
  if (!extracted)
    vtkErrorMacro(<< error);
  if (!par.AllOk(extracted))
  {
    if (extracted && par.Rank() == 0)
      vtkErrorMacro("another rank refused its data (see its message); no image");
    output->Initialize();
    return 0;
  }
  // Unstructured blocks: least squares over their cells plus the two layers of cells
  // around every other block's and rank's boundary that share points with them.
  double pending = 0.0;
  for (const auto& block : records)
    pending += block.DerivativesPending ? 1.0 : 0.0;
  par.AllSum(&pending, 1);
  if (pending > 0)
  {
    std::vector<double> halo;
    if (severalPieces)
    {
      for (const auto& block : records)
        flowimaging_vtk::AppendBoundaryLayers(block, halo);
      std::vector<std::vector<double>> outgoing(std::size_t(par.Size()), halo);
      const std::vector<double> received = par.Exchange(outgoing, nullptr);
      halo.insert(halo.end(), received.begin(), received.end());
    }
    for (auto& block : records)
      flowimaging_vtk::AddFieldDerivatives(block, settings, &halo, counts);
  }
  double globalCounts[6] = { double(counts.Cells3D), double(counts.CellsLowerDimension),
    double(counts.CellsGhost), double(counts.GenericCells), double(counts.SingularGradients),
    0.0 };
  par.AllSum(globalCounts, 6);
  if (globalCounts[0] == 0)
    return failAll("the input has no 3-D cells (only points, lines or surfaces): a flow image "
                   "needs a volume");
  if (globalCounts[4] > 0 && par.Rank() == 0)
    vtkWarningMacro(<< globalCounts[4]
                    << " points have degenerate neighbourhoods; their gradient is set to zero");
  this->UpdateProgress(0.3);

  // ---- 5. Core: footprints, regions, integration -------------------------------------
  const int nq = settings.NumberOfQuantities();
  const int nxs = plane.GetNx(), nys = plane.GetNy();
  const std::size_t fineRays = std::size_t(nxs) * nys;
  const auto overlapRule = static_cast<flowimaging::OverlapRule>(this->OverlapRule);
  const bool measureOverlaps = this->ComputeOverlapLength;
  flowimaging_vtk::IntegrationJob job;
  job.Plane = &plane;
  job.Meshes = &meshes;
  job.NumberOfQuantities = nq;
  job.Rule = overlapRule;
  job.Step = step;
  job.MeasureOverlaps = measureOverlaps;
  job.OnPoints = onPoints;
  job.ThreadRegions = this->NumberOfRegions > 0
    ? this->NumberOfRegions
    : kRegionsPerThread * flowimaging_vtk::NumberOfThreads();
  job.Progress = [this](int done, int batches) {
    this->UpdateProgress(0.3 + 0.6 * done / batches);
    return this->GetAbortExecute() != 0;
  };
  const int threadRegions = job.ThreadRegions;
  flowimaging::RayIntegrator integrator(plane, meshes, nq);
  flowimaging_vtk::IntegrationStrategy::Prepare(job, integrator);
  const flowimaging::IntegrationCounts used = integrator.GetCounts();
  // Sum compositing is exact while every cell adds to its rays independently, that is
  // unless overlaps must be resolved (or measured) between blocks on different ranks:
  // then a ray's cells must meet on one rank, and Auto picks region partitioning.
  const bool crossRankOverlaps = (overlapRule != flowimaging::OverlapRule::CountAll ||
                                   measureOverlaps) &&
    flowimaging_vtk::BlocksMayOverlapAcrossRanks(par, leaves);
  const int strategy = this->ParallelStrategy != AUTO_STRATEGY ? this->ParallelStrategy
    : crossRankOverlaps                                         ? REGION_PARTITION
                                                                : SUM_COMPOSITE;
  if (strategy == SUM_COMPOSITE && crossRankOverlaps && par.Rank() == 0)
    vtkWarningMacro("ParallelStrategy 'Sum Composite' cannot compare cells on different "
                    "ranks: overlaps between blocks held by different ranks are counted "
                    "twice. Use 'Auto' or 'Region Partition' to resolve them");
  const auto kind = strategy == SUM_COMPOSITE || !par.IsParallel()
    ? flowimaging_vtk::StrategyKind::SumComposite
    : flowimaging_vtk::StrategyKind::RegionPartition;
  std::unique_ptr<flowimaging_vtk::IntegrationStrategy> integration =
    flowimaging_vtk::IntegrationStrategy::New(kind, par, job);
  flowimaging_vtk::IntegrationResult rays;
  integration->Integrate(integrator, rays);
  // An abort on any rank stops all of them (agreed before the next collective).
  if (!par.AllOk(!rays.Aborted))
  {
    if (par.Rank() == 0)
      vtkWarningMacro("aborted: no image");
    output->Initialize();
    return 0;
  }
  integration->Reduce(used, rays);
  std::vector<double>& sums = rays.Sums;
  const std::vector<double>& overlapLength = rays.OverlapLength;
  const std::vector<double>& rankWork = rays.RankWork;
  const double bytesSent = rays.BytesSent;
  const double overlapCounts[2] = { rays.OverlapStretches, rays.OverlapCandidates };
  const double usedCounts[4] = { rays.Cells.CellsUsed, 0.0, rays.Cells.CellsEmpty,
    rays.Cells.CellsCollapsed };
  double maxWork = 0.0, meanWork = 0.0;
  for (double w : rankWork)
  {
    maxWork = std::max(maxWork, w);
    meanWork += w / par.Size();
  }
  this->UpdateProgress(0.9);

  // Other ranks: an empty image with the same arrays and field data.
  const bool holdsImage = par.Rank() == 0;

  // ---- 6. Optics on the ray grid, then average k x k rays per pixel ----------------
  const std::size_t raysHere = holdsImage ? fineRays : 0;
  // Image-space derivative scale: ImageDerivativeScale, or the mean cell edge, as a stencil
  // stride in rays per axis (at least 1): differences over about one cell, not over the
  // kinks of the piecewise-linear field between finer pixels.
  const double derivativeScale =
    this->ImageDerivativeScale > 0 ? this->ImageDerivativeScale : meanCellEdge;
  auto strideOf = [&](double rayPitch) {
    const double r = derivativeScale / rayPitch;
    return r >= 1.5 && std::isfinite(r) ? int(std::min(std::round(r), 1024.0)) : 1;
  };
  const int strideS = strideOf(plane.PixelWidth()), strideT = strideOf(plane.PixelHeight());
  std::vector<double> opd(raysHere), epsS, epsT, lap, fringe, intensity(raysHere);
  for (std::size_t p = 0; p < raysHere; ++p)
    opd[p] = sums[p * nq];
  if (this->OpticalMode == SCHLIEREN)
  {
    epsS.resize(raysHere);
    epsT.resize(raysHere);
    if (fieldSpace)
      for (std::size_t p = 0; p < raysHere; ++p)
      {
        epsS[p] = sums[p * nq + 1];
        epsT[p] = sums[p * nq + 2];
      }
    else if (holdsImage)
      flowimaging::ImageDerivatives(nxs, nys, plane.PixelWidth(), plane.PixelHeight(),
        opd.data(), epsS.data(), epsT.data(), nullptr, strideS, strideT);
  }
  if (this->OpticalMode == SHADOWGRAPH)
  {
    lap.resize(raysHere);
    if (fieldSpace)
      for (std::size_t p = 0; p < raysHere; ++p)
        lap[p] = sums[p * nq + 1];
    else if (holdsImage)
      flowimaging::ImageDerivatives(nxs, nys, plane.PixelWidth(), plane.PixelHeight(),
        opd.data(), nullptr, nullptr, lap.data(), strideS, strideT);
  }
  if (this->OpticalMode == INTERFEROGRAM)
    fringe.resize(raysHere);
  sums.clear();
  sums.shrink_to_fit();
  for (int j = 0; j < (holdsImage ? nys : 0); ++j)
    for (int i = 0; i < nxs; ++i)
    {
      const std::size_t p = std::size_t(j) * nxs + i;
      const double s = plane.PixelS(i), t = plane.PixelT(j);
      if (!fringe.empty())
        fringe[p] = flowimaging::FringeNumber(optics, s, t, opd[p]);
      intensity[p] = flowimaging::Intensity(optics, s, t, opd[p], epsS.empty() ? 0.0 : epsS[p],
        epsT.empty() ? 0.0 : epsT[p], lap.empty() ? 0.0 : lap[p]);
    }

  // Is the picture to be trusted? Interferogram fringes finer than two rays alias; the
  // straight-ray model needs each ray's drift inside the object (deflection x depth) below
  // a pixel; the linear shadowgraph needs |L lap OPD| << 1. Measured on rank 0, shared.
  double validity[4] = { 0.0, 0.0, 0.0, 0.0 }; // aliased, max eps, drift, |L lap|
  if (holdsImage)
  {
    if (!fringe.empty())
      validity[0] = flowimaging::AliasedPixelFraction(nxs, nys, k, fringe.data());
    std::vector<double> es(epsS), et(epsT);
    if (es.empty())
    {
      es.resize(raysHere);
      et.resize(raysHere);
      flowimaging::ImageDerivatives(
        nxs, nys, plane.PixelWidth(), plane.PixelHeight(), opd.data(), es.data(), et.data(), nullptr);
    }
    // Depth of the data along the view: the extent of the bounds' corners along d.
    double zmin = VTK_DOUBLE_MAX, zmax = -VTK_DOUBLE_MAX;
    for (int corner = 0; corner < 8; ++corner)
    {
      const double x[3] = { bounds[corner & 1], bounds[2 + ((corner >> 1) & 1)],
        bounds[4 + ((corner >> 2) & 1)] };
      double stz[3];
      plane.ToView(x, stz);
      zmin = std::min(zmin, stz[2]);
      zmax = std::max(zmax, stz[2]);
    }
    const flowimaging::ModelValidity v = flowimaging::MeasureValidity(raysHere, es.data(),
      et.data(), lap.empty() ? nullptr : lap.data(), zmax - zmin, this->ScreenDistance);
    validity[1] = v.MaxDeflection;
    validity[2] = v.MaxDisplacement;
    validity[3] = v.MaxShadowgraphContrast;
  }
  par.AllMax(validity, 4);
  const double pixelSize = std::min(width / nx, height / ny);
  if (par.Rank() == 0)
  {
    if (validity[0] > 0)
      vtkWarningMacro(<< 100.0 * validity[0] << "% of the interferogram's pixels alias: "
                      << "fringes finer than two rays; raise Resolution or Supersampling");
    if (validity[2] > pixelSize)
      vtkWarningMacro("straight rays are not valid for this scene: rays drift up to "
        << validity[2] << " inside the object (max deflection " << validity[1]
        << " rad), more than a pixel (" << pixelSize << ")");
    if (this->OpticalMode == SHADOWGRAPH && this->IntensityScale == PHYSICAL &&
      validity[3] > kLinearShadowgraphLimit)
      vtkWarningMacro("the linear shadowgraph is not valid for this scene: |L lap OPD| reaches "
        << validity[3] << " (it needs << 1; rays cross and caustics form): reduce the "
                          "screen distance");
  }

  const vtkIdType numPixels = holdsImage ? vtkIdType(nx) * ny : 0;
  auto average = [&](const std::vector<double>& fine, vtkDoubleArray* out, int component) {
    const double norm = 1.0 / (double(k) * k);
    for (int j = 0; j < (holdsImage ? ny : 0); ++j)
      for (int i = 0; i < nx; ++i)
      {
        double sum = 0.0;
        for (int b = 0; b < k; ++b)
          for (int a = 0; a < k; ++a)
            sum += fine[std::size_t(j * k + b) * nxs + std::size_t(i * k + a)];
        out->SetComponent(vtkIdType(j) * nx + i, component, sum * norm);
      }
  };

  // ---- Assemble ----------------------------------------------------------------------
  if (holdsImage)
    output->SetExtent(0, nx - 1, 0, ny - 1, 0, 0);
  else
    output->SetExtent(0, -1, 0, -1, 0, -1);
  output->SetSpacing(width / nx, height / ny, 1.0);
  output->SetOrigin(-0.5 * width + 0.5 * width / nx, -0.5 * height + 0.5 * height / ny, 0.0);
  auto intensityArray = NewPointArray("Intensity", 1, numPixels);
  average(intensity, intensityArray, 0);
  auto opdArray = NewPointArray("OpticalPathDifference", 1, numPixels);
  average(opd, opdArray, 0);
  output->GetPointData()->SetScalars(intensityArray);
  output->GetPointData()->AddArray(opdArray);
  if (this->OpticalMode == SCHLIEREN)
  {
    auto deflection = NewPointArray("Deflection", 2, numPixels);
    average(epsS, deflection, 0);
    average(epsT, deflection, 1);
    output->GetPointData()->AddArray(deflection);
  }
  if (this->OpticalMode == INTERFEROGRAM)
  {
    auto fringeArray = NewPointArray("FringeNumber", 1, numPixels);
    average(fringe, fringeArray, 0);
    output->GetPointData()->AddArray(fringeArray);
  }
  if (this->OpticalMode == SHADOWGRAPH)
  {
    auto lapArray = NewPointArray("LaplacianOPD", 1, numPixels);
    average(lap, lapArray, 0);
    output->GetPointData()->AddArray(lapArray);
  }
  if (measureOverlaps)
  {
    auto overlapArray = NewPointArray("OverlapLength", 1, numPixels);
    average(overlapLength, overlapArray, 0);
    output->GetPointData()->AddArray(overlapArray);
  }

  // Field data: what made the image.
  vtkFieldData* fd = output->GetFieldData();
  AddString(fd, "OpticalMode", ModeName(this->OpticalMode));
  AddString(fd, "IntensityScale", this->IntensityScale == PHYSICAL ? "Physical" : "Relative");
  AddString(fd, "DensityArray", densityName + (onPoints ? " (points)" : " (cells)"));
  AddDoubles(fd, "ViewDirection", plane.Direction(), 3);
  AddDoubles(fd, "ViewUp", plane.Up(), 3);
  AddDoubles(fd, "ViewRight", plane.Right(), 3);
  AddDoubles(fd, "ImageCenter", plane.Center(), 3);
  const double size[2] = { width, height };
  AddDoubles(fd, "ImageSize", size, 2);
  AddDouble(fd, "Wavelength", this->Wavelength);
  AddDouble(fd, "GladstoneDaleConstant", this->GladstoneDaleConstant);
  AddDouble(fd, "ReferenceDensity", this->ReferenceDensity);
  AddDouble(fd, "NumberOfSpecies", double(this->Internal->Species.size()));
  AddDouble(fd, "FringeTilt", this->FringeTilt);
  AddString(fd, "FringeOrientation", this->FringeOrientation == HORIZONTAL ? "Horizontal" : "Vertical");
  AddDouble(fd, "KnifeEdgeAngle", this->KnifeEdgeAngle);
  if (this->IntensityScale == PHYSICAL)
  {
    AddDouble(fd, "ScreenDistance", this->ScreenDistance);
    AddDouble(fd, "FocalLength", this->FocalLength);
    AddDouble(fd, "SourceImageHeight", this->SourceImageHeight);
    AddDouble(fd, "CutoffHeight", this->CutoffHeight);
  }
  if (this->OpticalMode == INTERFEROGRAM)
    AddDouble(fd, "AliasedPixelFraction", validity[0]);
  AddDouble(fd, "MaxDeflection", validity[1]);
  AddDouble(fd, "MaxRayDisplacement", validity[2]);
  AddDouble(fd, "RayDisplacementOverPixel", validity[2] / pixelSize);
  if (this->OpticalMode == SHADOWGRAPH)
    AddDouble(fd, "MaxShadowgraphContrast", validity[3]);
  AddString(fd, "IntegrationMethod", this->IntegrationMethod == FIXED_STEP ? "Fixed Step" : "Exact");
  if (this->IntegrationMethod == FIXED_STEP)
    AddDouble(fd, "StepSize", step);
  AddString(fd, "DerivativeMethod",
    !needsDerivatives ? "None" : (fieldSpace ? "Field Space" : "Image Space"));
  if (needsDerivatives && !fieldSpace)
  {
    const double strides[2] = { double(strideS), double(strideT) };
    AddDoubles(fd, "ImageDerivativeStride", strides, 2);
  }
  AddDouble(fd, "Supersampling", k);
  AddCount(fd, "NumberOfRays", double(fineRays));
  AddCount(fd, "NumberOfThreadRegions", threadRegions);
  AddCount(fd, "NumberOfCellsUsed", usedCounts[0]);
  AddCount(fd, "NumberOfCellsSkipped", globalCounts[2]);
  AddCount(fd, "NumberOfCellsEmpty", usedCounts[2]);
  AddCount(fd, "NumberOfCellsCollapsed", usedCounts[3]);
  AddCount(fd, "NumberOfCellsLowerDimension", globalCounts[1]);
  AddCount(fd, "NumberOfCellsGeneric", globalCounts[3]);
  AddString(fd, "OverlapRule", OverlapRuleName(this->OverlapRule));
  AddCount(fd, "NumberOfOverlapStretches", overlapCounts[0]);
  AddCount(fd, "NumberOfOverlapCandidateCells", overlapCounts[1]);
  AddString(fd, "ParallelStrategy", StrategyName(strategy));
  AddString(fd, "ParallelStrategyRequested", StrategyName(this->ParallelStrategy));
  AddCount(fd, "NumberOfRanks", par.Size());
  AddCount(fd, "BytesCommunicated", bytesSent);
  AddDoubles(fd, "WorkPerRank", rankWork.data(), int(rankWork.size()));
  // Load balance: max / mean of the work per rank (1 = perfect).
  AddDouble(fd, "LoadBalance", meanWork > 0 ? maxWork / meanWork : 1.0);

  // Pipeline time passes through.
  if (input->GetInformation()->Has(vtkDataObject::DATA_TIME_STEP()))
    output->GetInformation()->Set(
      vtkDataObject::DATA_TIME_STEP(), input->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()));
  this->UpdateProgress(1.0);
  return 1;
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
  os << indent << "IntegrationMethod: " << this->IntegrationMethod << "\n";
  os << indent << "StepSize: " << this->StepSize << "\n";
  os << indent << "ImageDerivativeScale: " << this->ImageDerivativeScale << "\n";
  os << indent << "DerivativeMethod: " << this->DerivativeMethod << "\n";
  os << indent << "Supersampling: " << this->Supersampling << "\n";
  os << indent << "NumberOfRegions: " << this->NumberOfRegions << "\n";
  os << indent << "OverlapRule: " << OverlapRuleName(this->OverlapRule) << "\n";
  os << indent << "ComputeOverlapLength: " << this->ComputeOverlapLength << "\n";
  os << indent << "ParallelStrategy: " << StrategyName(this->ParallelStrategy) << "\n";
  os << indent << "Controller: " << this->Controller << "\n";
}
