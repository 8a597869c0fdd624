"""The plugin loads by name and drives through paraview.simple as Documentation/interface.md
says: names, defaults, output arrays per mode, output geometry, field data, pipeline time."""
import numpy as np
import paraview.simple as ps

import flowimaging_testing as ft

# ParaView knows the plugin by its name, from the plugin list the build writes
# (PV_PLUGIN_CONFIG_FILE), and finds it where Documentation/interface.md says.
from paraview import servermanager  # noqa: E402

ft.load_plugin()
info = servermanager.vtkSMProxyManager.GetProxyManager().GetPluginManager().GetLocalInformation()
known = {info.GetPluginName(i): (info.GetPluginFileName(i), info.GetPluginLoaded(i))
         for i in range(info.GetNumberOfPlugins())}
ft.check("FlowImaging" in known and known["FlowImaging"][1],
         "a plugin named FlowImaging is known and loaded: %s" % (known.get("FlowImaging"),))
ft.check(known.get("FlowImaging", ("",))[0].replace("\\", "/").endswith(
    "lib/paraview-plugins/FlowImaging/FlowImaging.so"),
    "it is <build>/lib/paraview-plugins/FlowImaging/FlowImaging.so")
ft.check(hasattr(ps, "ComputationalFlowImaging") and hasattr(ps, "FlowImagingPhantom"),
         "LoadDistributedPlugin('FlowImaging') provides ComputationalFlowImaging and "
         "FlowImagingPhantom")

phantom = ps.FlowImagingPhantom(Dimensions=[20, 20, 20])
f = ps.ComputationalFlowImaging(Input=phantom)
defaults = {
    "OpticalMode": "Schlieren", "ViewDirection": [0.0, 0.0, -1.0], "ViewUp": [0.0, 1.0, 0.0],
    "ImageSize": [0.0, 0.0], "Resolution": [512, 512], "GladstoneDaleConstant": 2.26e-4,
    "ReferenceDensity": 0.0, "Wavelength": 632.8e-9, "FringeTilt": 0.0,
    "FringeOrientation": "Vertical", "KnifeEdgeAngle": 0.0, "IntensityScale": "Relative",
    "ScreenDistance": 1.0, "IntegrationMethod": "Exact", "Supersampling": 1,
    "SceneModel": "Volume", "SpanLength": 1.0, "CacheBetweenUpdates": 1,
    "SymmetryPlanes": [], "PeriodicCopies": 1, "AxisOrigin": [0.0, 0.0, 0.0],
    "AxisDirection": [1.0, 0.0, 0.0],
}
for name, value in defaults.items():
    got = getattr(f, name)
    got = got.GetData() if isinstance(value, str) else (list(got) if isinstance(value, list) else got)
    ft.check(got == value, "default %s = %r (Documentation/interface.md: %r)" % (name, got, value))
ft.check(f.DensityArray[1] == "Density",
         "DensityArray defaults to the array named Density")
ps.Delete(f)

extras = {"Optical Path Difference": set(), "Schlieren": {"Deflection"},
          "Interferogram": {"FringeNumber"}, "Shadowgraph": {"LaplacianOPD"}}
nx, ny, W, H = 24, 18, 1.5, 1.2
for mode, extra in extras.items():
    f = ps.ComputationalFlowImaging(Input=phantom, OpticalMode=mode, Resolution=[nx, ny],
                                    ImageSize=[W, H], ReferenceDensity=1.0)
    image = ft.Image(f)
    names = set(image.arrays)
    ft.check(names == {"Intensity", "OpticalPathDifference"} | extra,
             "%s: arrays %s" % (mode, sorted(names)))
    ft.check(all(np.isfinite(a).all() for a in image.arrays.values()),
             "%s: all values finite" % mode)
    d = image.data
    ft.check(d.GetDimensions() == (nx, ny, 1), "%s: dimensions %s" % (mode, d.GetDimensions()))
    ft.check(np.allclose(d.GetOrigin(), (-W / 2 + W / (2 * nx), -H / 2 + H / (2 * ny), 0.0),
                         rtol=0, atol=1e-15), "%s: origin %s" % (mode, d.GetOrigin()))
    ft.check(np.allclose(d.GetSpacing(), (W / nx, H / ny, 1.0), rtol=1e-15),
             "%s: spacing %s" % (mode, d.GetSpacing()))
    if "Deflection" in extra:
        ft.check(image["Deflection"].shape == (ny, nx, 2), "Deflection has 2 components")
    field = image.field
    for key in ["OpticalMode", "ViewDirection", "ViewUp", "Wavelength",
                "GladstoneDaleConstant", "ReferenceDensity", "FringeTilt", "KnifeEdgeAngle",
                "IntegrationMethod", "DerivativeMethod", "Supersampling", "NumberOfRays",
                "NumberOfCellsUsed", "NumberOfCellsSkipped"]:
        ft.check(key in field, "%s: field data has %s" % (mode, key))
    ft.check(field.get("OpticalMode") == mode, "%s: field data OpticalMode" % mode)
    ft.check(field.get("NumberOfRays") == nx * ny, "%s: NumberOfRays %s" % (mode, field.get("NumberOfRays")))
    ft.check(field.get("NumberOfCellsUsed") == 19 ** 3,
             "%s: NumberOfCellsUsed %s" % (mode, field.get("NumberOfCellsUsed")))
    ps.Delete(f)

# The field data names every enumerated setting as its property's entry reads.
f = ps.ComputationalFlowImaging(Input=phantom, Resolution=[8, 8], ReferenceDensity=1.0)
for prop in ("IntensityScale", "OverlapRule"):
    for text in f.GetProperty(prop).Available:
        ps.SetProperties(f, **{prop: text})
        got = ft.Image(f).field.get(prop)
        ft.check(got == text, "%s %r: field data %r" % (prop, text, got))
ps.Delete(f)

# Pipeline time passes through: a source with time steps t = 0, 1, 2 whose density excess
# grows with t; the image's time steps are the source's and the OPD follows the time asked.
source = ps.ProgrammableSource(OutputDataSetType="vtkImageData")
source.ScriptRequestInformation = """
from paraview import vtk
executive = self.GetExecutive()
info = executive.GetOutputInformation(0)
info.Set(vtk.vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT(), 0, 9, 0, 9, 0, 9)
info.Set(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS(), [0.0, 1.0, 2.0], 3)
info.Set(vtk.vtkStreamingDemandDrivenPipeline.TIME_RANGE(), [0.0, 2.0], 2)
"""
source.Script = """
import numpy as np
from paraview import vtk
from vtkmodules.util.numpy_support import numpy_to_vtk
info = self.GetOutputInformation(0)
t = info.Get(vtk.vtkStreamingDemandDrivenPipeline.UPDATE_TIME_STEP()) if info.Has(
    vtk.vtkStreamingDemandDrivenPipeline.UPDATE_TIME_STEP()) else 0.0
out = self.GetOutput()
out.SetExtent(0, 9, 0, 9, 0, 9)
out.SetSpacing(0.1, 0.1, 0.1)
rho = numpy_to_vtk(np.full(1000, 1.0 + t), deep=1)
rho.SetName("Density")
out.GetPointData().AddArray(rho)
"""
f = ps.ComputationalFlowImaging(Input=source, OpticalMode="Optical Path Difference",
                                Resolution=[8, 8], GladstoneDaleConstant=1.0,
                                ReferenceDensity=1.0)
f.UpdatePipelineInformation()
out_info = f.GetClientSideObject().GetOutputInformation(0)
from paraview import vtk  # noqa: E402
steps = [out_info.Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS(), i)
         for i in range(out_info.Length(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS()))]
ft.check(steps == [0.0, 1.0, 2.0], "time steps pass through: %s" % steps)
for t in [1.0, 2.0]:
    f.UpdatePipeline(t)
    image = ft.Image(f)
    opd = image["OpticalPathDifference"]
    # excess t over a depth of 0.9: OPD = K t 0.9 for every ray inside the footprint
    ft.check(np.allclose(opd, t * 0.9, rtol=1e-12),
             "time %g: OPD %g (expected %g)" % (t, opd.mean(), t * 0.9))
ft.finish()
