"""Image a phantom with the plugin found through PV_PLUGIN_PATH in an install tree, and use
the Python module that comes with it."""
import sys

import paraview.simple as ps
from paraview import servermanager

prefix = sys.argv[1]
info = servermanager.vtkSMProxyManager.GetProxyManager().GetPluginManager().GetLocalInformation()
files = [info.GetPluginFileName(i) for i in range(info.GetNumberOfPlugins())
         if info.GetPluginName(i) == "FlowImaging" and info.GetPluginLoaded(i)]
if not files or not files[0].startswith(prefix):
    sys.exit("FlowImaging was not loaded from the install tree %s: %s" % (prefix, files))
phantom = ps.FlowImagingPhantom(Dimensions=[12, 12, 12])
image = ps.ComputationalFlowImaging(Input=phantom, DensityArray=["POINTS", "Density"],
                                    OpticalMode="Shadowgraph", Resolution=[32, 24])
data = servermanager.Fetch(image)
if data.GetDimensions() != (32, 24, 1) or not data.GetPointData().GetArray("LaplacianOPD"):
    sys.exit("unexpected image from the installed plugin: %s" % (data.GetDimensions(),))
# The plugin's Python module comes with it: the helpers the batch tool and demos use.
import flowimaging  # noqa: E402

shown = flowimaging.display_range(image)
if shown != list(data.GetFieldData().GetArray("DisplayRange").GetTuple(0)) or \
        flowimaging.field_data(data).get("DisplayRange") != shown:
    sys.exit("flowimaging from the installed plugin: display_range %s, field data %s"
             % (shown, flowimaging.field_data(data).get("DisplayRange")))
print("installed plugin works:", files[0])
