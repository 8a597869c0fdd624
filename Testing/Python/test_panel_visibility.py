"""The properties panel shows only what the chosen settings use.

The filter's server-manager XML gives each mode-, scale-, scene- or model-specific
property visibility decorators (GenericDecorator, CompositeDecorator with nested and/or
expressions), which ParaView's properties panel evaluates. This test reads them from the
loaded proxy definition (vtkPVXMLElement hints, as the panel does), evaluates them with
the decorators' documented semantics (a GenericDecorator shows its widget when the named
property's value is one of `value`/`values`, flipped by `inverse`; an Expression combines
its children with `and`/`or`) over every combination of the settings that decide
visibility, and compares with the rules written here from Documentation/interface.md
(what each setting uses).
"""
import itertools

import paraview.simple as ps

import flowimaging_testing as ft

ft.load_plugin()
data = ps.FlowImagingPhantom(Dimensions=[4, 4, 4])
proxy = ps.ComputationalFlowImaging(Input=data)

SHADOWGRAPH, SCHLIEREN, INTERFEROGRAM, OPD, BOS = range(5)
VOLUME, PLANAR, AXISYMMETRIC = range(3)
KNIFE, GRADED, COLOUR = range(3)


def visible_by_hints(name, settings):
    hints = proxy.GetProperty(name).GetHints()
    if hints is None:
        return True
    shown = True
    for i in range(hints.GetNumberOfNestedElements()):
        element = hints.GetNestedElement(i)
        if element.GetName() == "PropertyWidgetDecorator":
            shown = shown and evaluate(element, settings)
    return shown


def evaluate(element, settings):
    if element.GetName() == "Expression":
        results = [evaluate(element.GetNestedElement(i), settings)
                   for i in range(element.GetNumberOfNestedElements())]
        return all(results) if element.GetAttribute("type") == "and" else any(results)
    kind = element.GetAttribute("type")
    if kind == "CompositeDecorator":
        return evaluate(element.GetNestedElement(0), settings)
    assert kind == "GenericDecorator" and element.GetAttribute("mode") == "visibility", kind
    values = element.GetAttribute("values") or element.GetAttribute("value")
    hit = settings[element.GetAttribute("property")] in [int(v) for v in values.split()]
    return not hit if element.GetAttribute("inverse") == "1" else hit


def rules(s):
    """Which properties depend on the settings, and whether `s` shows them."""
    mode, scale, ray, scene = s["OpticalMode"], s["IntensityScale"], s["RayModel"], s["SceneModel"]
    cutoff, straight = s["SchlierenCutoff"], s["RayModel"] == 0
    volume_straight = scene != AXISYMMETRIC and straight  # what only they take
    derivatives = straight and mode in (SHADOWGRAPH, SCHLIEREN, BOS)
    return {
        "SpanLength": scene == PLANAR,
        "SymmetryPlanes": scene == VOLUME,
        "PeriodicCopies": scene == VOLUME,
        "AxisOrigin": (scene == VOLUME and s["PeriodicCopies"] != 1) or scene == AXISYMMETRIC,
        "AxisDirection": (scene == VOLUME and s["PeriodicCopies"] != 1) or scene == AXISYMMETRIC,
        "RayModel": scene != AXISYMMETRIC,
        "ImageCenter": s["UseInputCenter"] == 0,
        "Wavelength": mode == INTERFEROGRAM,
        "FringeTilt": mode == INTERFEROGRAM,
        "FringeOrientation": mode == INTERFEROGRAM,
        "KnifeEdgeAngle": mode == SCHLIEREN and cutoff != COLOUR,
        "ScreenDistance": mode == SHADOWGRAPH and (scale == 1 or ray == 1),
        "FocalLength": mode == SCHLIEREN,
        "SourceImageHeight": mode == SCHLIEREN and scale == 1 and cutoff != COLOUR,
        "CutoffHeight": mode == SCHLIEREN and scale == 1 and cutoff == KNIFE,
        "SchlierenCutoff": mode == SCHLIEREN,
        "GradedFilterWidth": mode == SCHLIEREN and scale == 1 and cutoff == GRADED,
        "ColourFilterRadius": mode == SCHLIEREN and cutoff == COLOUR,
        "BackgroundDistance": mode == BOS,
        "CameraDistance": mode == BOS,
        "DotDiameter": mode == BOS,
        "DotDensity": mode == BOS,
        "BackgroundSeed": mode == BOS,
        "CameraFocalLength": mode == BOS,
        "CameraFNumber": mode == BOS,
        "BackgroundImageFile": mode == BOS,
        "BackgroundImageSize": mode == BOS,
        "IntegrationMethod": volume_straight,
        "StepSize": volume_straight and s["IntegrationMethod"] == 1,
        "Interpolation": volume_straight,
        "OverlapRule": volume_straight or scene == AXISYMMETRIC,
        "ComputeOverlapLength": volume_straight,
        "ParallelStrategy": volume_straight,
        "DerivativeMethod": derivatives,
        "ImageDerivativeScale": derivatives and s["DerivativeMethod"] == 0,
    }


axes = {"OpticalMode": range(5), "IntensityScale": range(2), "RayModel": range(2),
        "SceneModel": range(3), "SchlierenCutoff": range(3), "PeriodicCopies": (1, 4),
        "DerivativeMethod": range(2), "IntegrationMethod": range(2), "UseInputCenter": range(2)}
names = [proxy.ListProperties()[i] for i in range(len(proxy.ListProperties()))]
mismatches = {}
combinations = 0
for values in itertools.product(*axes.values()):
    settings = dict(zip(axes, values))
    combinations += 1
    for name in names:
        if visible_by_hints(name, settings) != rules(settings).get(name, True):
            mismatches.setdefault(name, settings)
ft.check(not mismatches, "every property's visibility over %d combinations of the settings "
         "follows the rules%s" % (combinations, "" if not mismatches else
                                  ": " + "; ".join("%s at %s" % kv for kv in mismatches.items())))
# Every rule names a property of the proxy (no rule for a lost name).
lost = [name for name in rules(settings) if name not in names]
ft.check(not lost, "the rules' properties exist (%s)" % (lost or "all"))
ft.finish()
