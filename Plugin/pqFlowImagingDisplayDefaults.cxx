#include "pqFlowImagingDisplayDefaults.h"

#include "pqApplicationCore.h"
#include "pqDataRepresentation.h"
#include "pqRenderView.h"
#include "pqServerManagerModel.h"

#include <QVariant>

#include "vtkDataObject.h"
#include "vtkPVArrayInformation.h"
#include "vtkPVDataInformation.h"
#include "vtkPVRenderView.h"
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

namespace
{
// The filter's output array shown, and the field data with the range to show it on.
const char* const ImageArray = "Intensity";
const char* const DisplayRangeArray = "DisplayRange";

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

// The filter's "DisplayRange" field data ([lo, hi], one tuple; Filters/Core/DisplayRange.h
// defines the rule) as the data information reports it: the range of component c of a
// one-tuple array is [value c, value c]. Gathered from the server, so a builtin session
// and a separate server give the same range. False when the output has no such array.
bool DisplayRangeOf(vtkPVDataInformation* info, double range[2])
{
  vtkPVArrayInformation* array =
    info->GetArrayInformation(DisplayRangeArray, vtkDataObject::FIELD_ASSOCIATION_NONE);
  if (!array || array->GetNumberOfComponents() != 2)
  {
    return false;
  }
  range[0] = array->GetComponentRange(0)[0];
  range[1] = array->GetComponentRange(1)[0];
  return std::isfinite(range[0]) && std::isfinite(range[1]) && range[1] > range[0];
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
  double range[2];
  if (!proxy || !arrayInfo || !DisplayRangeOf(info, range))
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
