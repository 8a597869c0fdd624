#include "pqFlowImagingDisplayDefaults.h"

#include "pqApplicationCore.h"
#include "pqDataRepresentation.h"
#include "pqRenderView.h"
#include "pqServerManagerModel.h"

#include <QVariant>

#include "vtkAlgorithm.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSet.h"
#include "vtkFlowImagingFilter.h"
#include "vtkPVArrayInformation.h"
#include "vtkPVDataInformation.h"
#include "vtkPVRenderView.h"
#include "vtkPointData.h"
#include "vtkSMPVRepresentationProxy.h"
#include "vtkSMProperty.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMPropertyIterator.h"
#include "vtkSMSourceProxy.h"
#include "vtkSMTransferFunctionManager.h"
#include "vtkSMTransferFunctionProxy.h"
#include "vtkSMViewProxy.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace
{
// The filter's output array shown, and the percentile of the symmetric range: the same as
// flowimaging.show_image's defaults (Plugin/flowimaging.py).
const char* const ImageArray = "Intensity";
constexpr double SymmetricPercentile = 99.5;

// Values of the filter's OpticalMode and IntensityScale: the filter's own enums.
constexpr int Shadowgraph = vtkFlowImagingFilter::SHADOWGRAPH;
constexpr int Schlieren = vtkFlowImagingFilter::SCHLIEREN;
constexpr int Interferogram = vtkFlowImagingFilter::INTERFEROGRAM;
constexpr int RelativeScale = vtkFlowImagingFilter::RELATIVE;

// Dynamic Qt properties kept on each pqDataRepresentation.
const char* const PendingKey = "FlowImagingDefaultsPending";
const char* const CameraKey = "FlowImagingDefaultsCamera";
const char* const PropertiesKey = "FlowImagingPropertiesMTime";

bool IsFlowImagingFilter(vtkSMProxy* proxy)
{
  return proxy && proxy->GetXMLGroup() && proxy->GetXMLName() &&
    std::strcmp(proxy->GetXMLGroup(), "filters") == 0 &&
    std::strcmp(proxy->GetXMLName(), "ComputationalFlowImaging") == 0;
}

// The producer of a representation, from its Input property (set before the
// representation is registered, so usable as soon as the model announces it).
vtkSMSourceProxy* InputOf(vtkSMProxy* representation, unsigned int* port = nullptr)
{
  if (!representation || !representation->GetProperty("Input"))
  {
    return nullptr;
  }
  vtkSMPropertyHelper input(representation, "Input", /*quiet=*/true);
  if (port)
  {
    *port = input.GetOutputPort();
  }
  return vtkSMSourceProxy::SafeDownCast(input.GetAsProxy());
}

// The latest modification time of the filter's properties: it grows when a property gets a
// new value (Apply in the properties panel, or a property set from Python), not when only
// the time step changes.
qulonglong PropertiesMTime(vtkSMProxy* filter)
{
  vtkMTimeType latest = 0;
  vtkSmartPointer<vtkSMPropertyIterator> it;
  it.TakeReference(filter->NewPropertyIterator());
  for (it->Begin(); !it->IsAtEnd(); it->Next())
  {
    latest = std::max(latest, it->GetProperty()->GetMTime());
  }
  return static_cast<qulonglong>(latest);
}

// The v of the symmetric range [-v, v]: the value at sorted index floor(n * p / 100) of
// |values| (non-finite values left out), 1 when that is 0 or there are no values. This is
// show_image's rule.
double SymmetricLimit(vtkDataArray* values)
{
  std::vector<double> magnitudes;
  magnitudes.reserve(static_cast<size_t>(values->GetNumberOfTuples()));
  for (vtkIdType i = 0, n = values->GetNumberOfTuples(); i < n; ++i)
  {
    const double v = values->GetComponent(i, 0);
    if (std::isfinite(v))
    {
      magnitudes.push_back(std::abs(v));
    }
  }
  if (magnitudes.empty())
  {
    return 1.0;
  }
  const size_t n = magnitudes.size();
  const size_t k =
    std::min(n - 1, static_cast<size_t>(static_cast<double>(n) * SymmetricPercentile / 100.0));
  std::nth_element(magnitudes.begin(), magnitudes.begin() + k, magnitudes.end());
  return magnitudes[k] > 0.0 ? magnitudes[k] : 1.0;
}

// The image array of the filter's output in this process, when the client has it (a
// builtin session); nullptr when the data are on a separate server.
vtkDataArray* LocalImageArray(vtkSMSourceProxy* filter, unsigned int port)
{
  auto algorithm = vtkAlgorithm::SafeDownCast(filter->GetClientSideObject());
  if (!algorithm || static_cast<int>(port) >= algorithm->GetNumberOfOutputPorts())
  {
    return nullptr;
  }
  auto data = vtkDataSet::SafeDownCast(algorithm->GetOutputDataObject(static_cast<int>(port)));
  return data ? data->GetPointData()->GetArray(ImageArray) : nullptr;
}
}

//-----------------------------------------------------------------------------
pqFlowImagingDisplayDefaults::pqFlowImagingDisplayDefaults(QObject* parentObject)
  : Superclass(parentObject)
{
}

//-----------------------------------------------------------------------------
pqFlowImagingDisplayDefaults::~pqFlowImagingDisplayDefaults() = default;

//-----------------------------------------------------------------------------
void pqFlowImagingDisplayDefaults::startup()
{
  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  QObject::connect(model, &pqServerManagerModel::representationAdded, this,
    &pqFlowImagingDisplayDefaults::onRepresentationAdded);
  // Displays made before the plugin's GUI part started (none in practice: the filter's
  // definition comes with the plugin).
  for (pqDataRepresentation* representation : model->findItems<pqDataRepresentation*>())
  {
    this->onRepresentationAdded(representation);
  }
}

//-----------------------------------------------------------------------------
void pqFlowImagingDisplayDefaults::shutdown()
{
  if (pqApplicationCore* core = pqApplicationCore::instance())
  {
    QObject::disconnect(core->getServerManagerModel(), nullptr, this, nullptr);
  }
}

//-----------------------------------------------------------------------------
void pqFlowImagingDisplayDefaults::onRepresentationAdded(pqRepresentation* representation)
{
  auto dataRepresentation = qobject_cast<pqDataRepresentation*>(representation);
  if (!dataRepresentation || !IsFlowImagingFilter(InputOf(dataRepresentation->getProxy())))
  {
    return;
  }
  // The view is not known yet (the representation is added to it after registration):
  // decide when its data arrive. Queued: not in the middle of the view's update.
  dataRepresentation->setProperty(PendingKey, true);
  dataRepresentation->setProperty(CameraKey, true);
  QObject::connect(dataRepresentation, &pqDataRepresentation::dataUpdated, this,
    &pqFlowImagingDisplayDefaults::onDataUpdated, Qt::QueuedConnection);
}

//-----------------------------------------------------------------------------
void pqFlowImagingDisplayDefaults::onDataUpdated()
{
  auto representation = qobject_cast<pqDataRepresentation*>(this->sender());
  if (!representation)
  {
    return;
  }
  vtkSMViewProxy* view = representation->getViewProxy();
  if (view && !isFlowImagingImageInRenderView(representation))
  {
    // Another kind of view (spreadsheet, line chart...): nothing to do, ever.
    QObject::disconnect(representation, nullptr, this, nullptr);
    return;
  }
  vtkSMProxy* filter = InputOf(representation->getProxy());
  if (!filter)
  {
    return;
  }
  // New data from changed properties (or a new display): set the map again. New data of
  // another time step only: leave the display as the user has it.
  const qulonglong propertiesTime = PropertiesMTime(filter);
  const bool pending = representation->property(PendingKey).toBool();
  if (!pending && propertiesTime <= representation->property(PropertiesKey).toULongLong())
  {
    return;
  }
  if (applyDefaults(representation, representation->property(CameraKey).toBool()))
  {
    representation->setProperty(PendingKey, false);
    representation->setProperty(CameraKey, false);
    representation->setProperty(PropertiesKey, propertiesTime);
    representation->renderViewEventually();
  }
}

//-----------------------------------------------------------------------------
bool pqFlowImagingDisplayDefaults::isFlowImagingImageInRenderView(pqRepresentation* representation)
{
  auto dataRepresentation = qobject_cast<pqDataRepresentation*>(representation);
  if (!dataRepresentation || !IsFlowImagingFilter(InputOf(dataRepresentation->getProxy())))
  {
    return false;
  }
  vtkSMViewProxy* view = dataRepresentation->getViewProxy();
  return view && view->GetXMLName() && std::strcmp(view->GetXMLName(), "RenderView") == 0 &&
    qobject_cast<pqRenderView*>(dataRepresentation->getView()) != nullptr;
}

//-----------------------------------------------------------------------------
bool pqFlowImagingDisplayDefaults::applyDefaults(
  pqDataRepresentation* representation, bool camera)
{
  if (!isFlowImagingImageInRenderView(representation))
  {
    return false;
  }
  auto proxy = vtkSMPVRepresentationProxy::SafeDownCast(representation->getProxy());
  unsigned int port = 0;
  vtkSMSourceProxy* filter = InputOf(proxy, &port);
  vtkPVDataInformation* info = filter ? filter->GetDataInformation(port) : nullptr;
  vtkPVArrayInformation* arrayInfo =
    info ? info->GetArrayInformation(ImageArray, vtkDataObject::FIELD_ASSOCIATION_POINTS) : nullptr;
  if (!proxy || !arrayInfo)
  {
    return false;
  }

  proxy->SetRepresentationType("Slice");
  proxy->SetScalarColoring(ImageArray, vtkDataObject::POINT);
  proxy->UpdateVTKObjects();
  auto lut = vtkSMTransferFunctionProxy::SafeDownCast(
    vtkSMPropertyHelper(proxy, "LookupTable", /*quiet=*/true).GetAsProxy());
  if (!lut)
  {
    return false;
  }

  // The mode's range (flowimaging.show_image's rule).
  const int mode = vtkSMPropertyHelper(filter, "OpticalMode").GetAsInt();
  const int scale = vtkSMPropertyHelper(filter, "IntensityScale").GetAsInt();
  double range[2];
  if ((mode == Schlieren || mode == Shadowgraph) && scale == RelativeScale)
  {
    double limit;
    if (vtkDataArray* values = LocalImageArray(filter, port))
    {
      limit = SymmetricLimit(values);
    }
    else
    {
      // Separate server: no copy of the image here; the largest |value| it reports.
      const double* r = arrayInfo->GetComponentRange(0);
      limit = std::max(std::abs(r[0]), std::abs(r[1]));
      limit = (std::isfinite(limit) && limit > 0.0) ? limit : 1.0;
    }
    range[0] = -limit;
    range[1] = limit;
  }
  else if (mode == Interferogram)
  {
    range[0] = 0.0;
    range[1] = 1.0;
  }
  else
  {
    const double* r = arrayInfo->GetComponentRange(0);
    range[0] = r[0];
    range[1] = r[1] > r[0] ? r[1] : r[0] + 1.0;
  }

  // Never rescale automatically, then the grey preset, then our range.
  vtkSMPropertyHelper(lut, "AutomaticRescaleRangeMode").Set(vtkSMTransferFunctionManager::NEVER);
  lut->UpdateVTKObjects();
  lut->ApplyPreset("Grayscale", /*rescale=*/false);
  lut->RescaleTransferFunction(range[0], range[1]);
  lut->UpdateVTKObjects();

  if (camera)
  {
    vtkSMViewProxy* view = representation->getViewProxy();
    const double position[3] = { 0.0, 0.0, 1.0 };
    const double focalPoint[3] = { 0.0, 0.0, 0.0 };
    const double viewUp[3] = { 0.0, 1.0, 0.0 };
    vtkSMPropertyHelper(view, "InteractionMode").Set(vtkPVRenderView::INTERACTION_MODE_2D);
    vtkSMPropertyHelper(view, "CameraPosition").Set(position, 3);
    vtkSMPropertyHelper(view, "CameraFocalPoint").Set(focalPoint, 3);
    vtkSMPropertyHelper(view, "CameraViewUp").Set(viewUp, 3);
    view->UpdateVTKObjects();
    qobject_cast<pqRenderView*>(representation->getView())->resetCamera(false);
  }
  return true;
}
