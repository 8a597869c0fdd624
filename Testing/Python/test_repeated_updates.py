"""A filter updated again gives the image that a new filter gives.

    pvbatch test_repeated_updates.py
    mpirun -np 3 pvbatch --sym test_repeated_updates.py

Between updates the filter keeps the ghost layers that field-space derivatives need, the
structured blocks' derivatives in world coordinates, the quad diagonals of every block and
a planar solution's extrusion, and reuses them while the data they come from are
unchanged. So the image of an update must not depend on what the filter imaged before:
after a new view (the layers reused), after a new Gladstone-Dale constant, after a
changed input (the layers built anew), after a changed geometry and after moved points
with the same arrays, after a mode that needs no layers and back, after a new input
object, with an unstructured block beside the structured ones, and for a planar solution
after a new resolution, a reversed view, a new span and a changed input; for overlapping
blocks (the overlap candidate search over all cells kept) after a cropped view, a new view
and a changed input; for an axisymmetric solution (its revolved triangles kept) after new
views, resolutions and modes, other derivatives, reference density and overlap rule, and a
changed input; and with CacheBetweenUpdates off. Every image is compared bit for bit with the one a filter made
afresh for the same settings gives; the changed input must change the image. On several
ranks the reuse is agreed over the ranks (rank 0 holds the image). The field data say what
each update took from the one before.
"""
import numpy as np
import paraview.simple as ps
from paraview import servermanager as sm

import flowimaging_testing as ft

ft.load_plugin()
import flowimaging  # noqa: E402  (importable once the plugin is loaded)

pm = sm.vtkProcessModule.GetProcessModule()
rank, size = pm.GetPartitionId(), pm.GetNumberOfLocalPartitions()

ARRAYS = ("LaplacianOPD", "Deflection", "OpticalPathDifference", "Intensity")


def settings(view):
    return dict(DensityArray=["POINTS", "Density"], ReferenceDensity=1.0,
                Resolution=[48, 40], ViewDirection=view, ViewUp=[0, 0, 1]
                if abs(view[2]) < 0.9 else [0, 1, 0])


REUSED = ("ReusedGhostLayers", "ReusedQuadDiagonals", "ReusedWorldDerivatives",
          "ReusedExtrusion")
last_reuse = {}
last_field = {}


def arrays(proxy):
    """The image's arrays on rank 0 (None elsewhere); its Reused* field data go to
    last_reuse, all of its field data to last_field."""
    proxy.UpdatePipeline()
    data = sm.Fetch(proxy)
    if rank != 0:
        return None
    field = flowimaging.field_data(data)
    last_field.clear()
    last_field.update(field)
    last_reuse.clear()
    last_reuse.update({name: field.get(name) for name in REUSED})
    pd = data.GetPointData()
    return {name: np.array(pd.GetArray(name)) for name in ARRAYS if pd.GetArray(name)}


def reused(label, **expected):
    """The field data say what the last update took from the one before (a count over the
    ranks: ranks for the ghost layers and the extrusion, blocks for the others)."""
    if rank != 0:
        return
    want = dict({name: 0.0 for name in REUSED}, **expected)
    ft.check(last_reuse == want, "%s: reused %s (expected %s)" % (label, last_reuse, want))


def fresh(source, mode, view, **extra):
    f = ps.ComputationalFlowImaging(Input=source, OpticalMode=mode, **dict(settings(view), **extra))
    out = arrays(f)
    ps.Delete(f)
    return out


def same(label, got, want):
    if rank != 0:
        return
    ft.check(sorted(got) == sorted(want), "%s: the same arrays (%s)" % (label, sorted(got)))
    for name in want:
        if name in got:
            equal = got[name].shape == want[name].shape and \
                got[name].tobytes() == want[name].tobytes()
            ft.check(equal, "%s: %s bit for bit as a new filter's" % (label, name))


phantom = ps.FlowImagingPhantom(GridType="Curvilinear Multiblock", Dimensions=[20, 20, 20],
                                BlockDivisions=[2, 2, 1], WarpAmplitude=0.08, Amplitude=0.5,
                                Width=0.4, Center=[0.1, -0.05, 0.02])
tets = ps.FlowImagingPhantom(GridType="Unstructured Tetrahedra", Dimensions=[8, 8, 8],
                             Amplitude=0.2, Width=0.3)
views = ([0.3, -0.2, -1.0], [1.0, 0.4, -0.3])
for mode in ("Shadowgraph", "Schlieren"):
    phantom.Amplitude = 0.5
    image = ps.ComputationalFlowImaging(Input=phantom, OpticalMode=mode, **settings(views[0]))
    first = arrays(image)
    reused("%s, first update" % mode)
    same("%s, first update" % mode, first, fresh(phantom, mode, views[0]))
    # A new view of the same input: the ghost layers are reused, and the 4 blocks'
    # diagonals and world derivatives.
    ps.SetProperties(image, **settings(views[1]))
    got = arrays(image)
    reused("%s, new view" % mode, ReusedGhostLayers=float(size), ReusedQuadDiagonals=4.0,
           ReusedWorldDerivatives=4.0)
    same("%s, new view" % mode, got, fresh(phantom, mode, views[1]))
    # The same view again (the filter re-executes when modified).
    image.GetClientSideObject().Modified()
    same("%s, the same view again" % mode, arrays(image), fresh(phantom, mode, views[1]))
    # Another Gladstone-Dale constant: the kept derivatives of the index must not serve.
    image.GladstoneDaleConstant = 3.1e-4
    got = arrays(image)
    reused("%s, new Gladstone-Dale constant" % mode, ReusedGhostLayers=float(size),
           ReusedQuadDiagonals=4.0)
    same("%s, new Gladstone-Dale constant" % mode, got,
         fresh(phantom, mode, views[1], GladstoneDaleConstant=3.1e-4))
    image.GladstoneDaleConstant = 2.26e-4
    # A changed input: the layers are built anew, and the image changes.
    phantom.Amplitude = 0.3
    changed = arrays(image)
    reused("%s, changed input" % mode)
    same("%s, changed input" % mode, changed, fresh(phantom, mode, views[1]))
    if rank == 0:
        key = "LaplacianOPD" if mode == "Shadowgraph" else "Deflection"
        ft.check(np.abs(changed[key] - first[key]).max() > 0.0,
                 "%s: the changed input changed the image" % mode)
    # A changed geometry of the same blocks (the quad diagonals are kept per geometry).
    phantom.WarpAmplitude = 0.12
    same("%s, changed geometry" % mode, arrays(image), fresh(phantom, mode, views[1]))
    phantom.WarpAmplitude = 0.08
    # A mode without ghost layers, then back.
    image.OpticalMode = "Optical Path Difference"
    same("%s, then OPD" % mode, arrays(image), fresh(phantom, "Optical Path Difference",
                                                      views[1]))
    image.OpticalMode = mode
    same("%s, OPD and back" % mode, arrays(image), fresh(phantom, mode, views[1]))
    # The same arrays on moved points (a transform passes the arrays on): the layers and
    # diagonals of the old points must not serve.
    moving = ps.Transform(Input=phantom)
    moving.Transform.Rotate = [0.0, 0.0, 0.0]
    image.Input = moving
    same("%s, through a transform" % mode, arrays(image), fresh(moving, mode, views[1]))
    moving.Transform.Rotate = [20.0, 0.0, 75.0]
    same("%s, moved points" % mode, arrays(image), fresh(moving, mode, views[1]))
    # Another input object with other blocks.
    other = ps.FlowImagingPhantom(GridType="Curvilinear Multiblock", Dimensions=[16, 18, 20],
                                  BlockDivisions=[1, 2, 2], Amplitude=0.4, Width=0.5)
    image.Input = other
    same("%s, new input object" % mode, arrays(image), fresh(other, mode, views[1]))
    # Structured blocks (ghost layers) beside an unstructured one (none): the reused
    # layers go with this update's unstructured block.
    mixed = ps.GroupDatasets(Input=[other, tets])
    image.Input = mixed
    same("%s, mixed input" % mode, arrays(image), fresh(mixed, mode, views[1]))
    ps.SetProperties(image, **settings(views[0]))
    image.GetClientSideObject().Modified()
    same("%s, mixed input again" % mode, arrays(image), fresh(mixed, mode, views[0]))
    ps.Delete(image)
    ps.Delete(moving)
    ps.Delete(mixed)
    ps.Delete(other)
# With CacheBetweenUpdates off nothing is kept: the same images, update after update.
image = ps.ComputationalFlowImaging(Input=phantom, OpticalMode="Shadowgraph",
                                    CacheBetweenUpdates=0, **settings(views[0]))
same("not cached, first update", arrays(image), fresh(phantom, "Shadowgraph", views[0]))
ps.SetProperties(image, **settings(views[1]))
got = arrays(image)
reused("not cached, new view")
same("not cached, new view", got, fresh(phantom, "Shadowgraph", views[1]))
image.CacheBetweenUpdates = 1
same("cached again", arrays(image), fresh(phantom, "Shadowgraph", views[1]))
ps.Delete(image)

# A planar solution: its extrusion (and the ghost layers and diagonals made for it) is kept
# between updates along the same span; a new span, direction or input extrudes anew.
planar = ps.FlowImagingPhantom(GridType="Planar Quads", Dimensions=[24, 20, 1],
                               BlockDivisions=[1, 1, 1], Amplitude=0.5, Width=0.4)
span = dict(SceneModel="Planar", SpanLength=0.7, ViewUp=[0, 1, 0],
            DensityArray=["POINTS", "Density"], ReferenceDensity=1.0)


def planar_fresh(mode, **extra):
    f = ps.ComputationalFlowImaging(Input=planar, OpticalMode=mode, **dict(span, **extra))
    out = arrays(f)
    ps.Delete(f)
    return out


for mode in ("Shadowgraph", "Schlieren"):
    planar.Amplitude = 0.5
    image = ps.ComputationalFlowImaging(Input=planar, OpticalMode=mode, Resolution=[40, 36],
                                        ViewDirection=[0, 0, -1], **span)
    same("planar %s, first update" % mode, arrays(image),
         planar_fresh(mode, Resolution=[40, 36], ViewDirection=[0, 0, -1]))
    image.Resolution = [32, 30]
    got = arrays(image)
    # (One piece per rank: ghost layers only between several.)
    reused("planar %s, new resolution" % mode, ReusedExtrusion=float(size),
           ReusedGhostLayers=float(size if size > 1 else 0), ReusedQuadDiagonals=float(size),
           ReusedWorldDerivatives=float(size))
    same("planar %s, new resolution" % mode, got,
         planar_fresh(mode, Resolution=[32, 30], ViewDirection=[0, 0, -1]))
    image.ViewDirection = [0, 0, 1]
    same("planar %s, reversed view" % mode, arrays(image),
         planar_fresh(mode, Resolution=[32, 30], ViewDirection=[0, 0, 1]))
    image.SpanLength = 0.9
    same("planar %s, new span" % mode, arrays(image),
         planar_fresh(mode, Resolution=[32, 30], ViewDirection=[0, 0, 1], SpanLength=0.9))
    image.SpanLength = 0.7
    planar.Amplitude = 0.3
    same("planar %s, changed input" % mode, arrays(image),
         planar_fresh(mode, Resolution=[32, 30], ViewDirection=[0, 0, 1]))
    ps.Delete(image)

# Overlapping blocks: the overlap candidate search over all their cells is kept for a new
# view of the same cells whose image size is of the same power of two (a cropped view
# along one direction, then a crop of another size along another), searched again for
# another size (the whole object) and kept for it again, and searched again after a
# changed input; each image is the one a new filter gives, with the same count of
# candidate cells, and the field data say when the search was kept (the ranks holding
# cells that kept theirs).
overset = ps.FlowImagingPhantom(GridType="Overset Boxes", Dimensions=[14, 14, 14],
                                ObjectType="Gaussian", Amplitude=0.5, Width=0.4,
                                Center=[0.1, -0.05, 0.02])
# Image sizes 0.6 and 0.9: overlap tolerances (1e-9 of the size) under the same power of
# two, 2^-30; the fitted image of the whole object is larger than 1.
crop = dict(UseInputCenter=0, ImageCenter=[0.3, 0.2, 0.0], ImageSize=[0.6, 0.6])
other_crop = dict(UseInputCenter=1, ImageSize=[0.9, 0.9])
whole = dict(UseInputCenter=1, ImageSize=[0.0, 0.0])


def overset_arrays(proxy):
    """The image's arrays, its count of overlap candidate cells and ReusedOverlapSearch, on
    rank 0."""
    got = arrays(proxy)
    if rank != 0:
        return None, None, None
    return (got, last_field.get("NumberOfOverlapCandidateCells"),
            last_field.get("ReusedOverlapSearch"))


def overset_fresh(mode, view, **extra):
    f = ps.ComputationalFlowImaging(Input=overset, OpticalMode=mode,
                                    **dict(settings(view), **extra))
    out = overset_arrays(f)
    ps.Delete(f)
    return out


for mode in ("Optical Path Difference", "Shadowgraph"):
    image = ps.ComputationalFlowImaging(Input=overset, OpticalMode=mode,
                                        **dict(settings(views[0]), **crop))
    steps = (("cropped", views[0], crop, False), ("another crop, new view", views[1], other_crop, True),
             ("the whole object", views[1], whole, False), ("the same view again", views[1], whole, True))
    for label, view, extra, kept in steps:
        ps.SetProperties(image, **dict(settings(view), **extra))
        image.GetClientSideObject().Modified()
        got, candidates, reuse = overset_arrays(image)
        want, fresh_candidates, _ = overset_fresh(mode, view, **extra)
        same("overset %s, %s" % (mode, label), got, want)
        if rank == 0:
            ft.check(candidates == fresh_candidates and candidates > 0,
                     "overset %s, %s: %s candidate cells (a new filter: %s)"
                     % (mode, label, candidates, fresh_candidates))
            ft.check((reuse > 0) == kept, "overset %s, %s: ReusedOverlapSearch %s (%s)"
                     % (mode, label, reuse, "kept" if kept else "searched again"))
    overset.Amplitude = 0.3
    got, candidates, reuse = overset_arrays(image)
    want, fresh_candidates, _ = overset_fresh(mode, views[1], **whole)
    same("overset %s, changed input" % mode, got, want)
    if rank == 0:
        ft.check(reuse == 0 and candidates == fresh_candidates,
                 "overset %s, changed input: searched again (%s candidate cells, reused %s)"
                 % (mode, candidates, reuse))
    overset.Amplitude = 0.5
    ps.Delete(image)

# An axisymmetric solution: the revolved triangles (their gradients, overlaps resolved) are
# kept and serve a new view, resolution or mode with the same derivatives (or none); a new
# kind of derivatives, another reference density, an overlap rule or a changed input make
# them anew. The phantom's slabs over the ranks: the reuse is agreed by all.
meridian = ps.FlowImagingPhantom(GridType="Axisymmetric Quads", Dimensions=[31, 16, 2],
                                 Bounds=[-1, 1, 0, 1, -1, 1], Width=0.35, Center=[0.1, 0, 0])
axi = dict(SceneModel="Axisymmetric")
side, oblique = [0.0, 0.0, -1.0], [0.5, 0.3, -1.0]
image = ps.ComputationalFlowImaging(Input=meridian, OpticalMode="Schlieren",
                                    **dict(settings(side), **axi))
steps = (("first update", dict(), False),
         ("oblique view", dict(ViewDirection=oblique), True),
         ("new resolution", dict(Resolution=[40, 36]), True),
         ("BOS (the same deflections)", dict(OpticalMode="Background-Oriented Schlieren"), True),
         ("shadowgraph (second derivatives)", dict(OpticalMode="Shadowgraph"), False),
         ("the same again", dict(), True),
         ("another reference density", dict(ReferenceDensity=0.9), False),
         ("Block Order", dict(OverlapRule="Block Order"), False),
         ("image-space derivatives", dict(DerivativeMethod="Image Space"), False),
         # (image-space derivatives need the field alone, as the OPD does)
         ("OPD", dict(OpticalMode="Optical Path Difference"), True))
current = dict(settings(side), OpticalMode="Schlieren", **axi)


def extra_settings(all_settings):
    """What a new filter takes besides fresh()'s mode, view and settings(view)'s defaults."""
    return {k: v for k, v in all_settings.items()
            if k not in ("OpticalMode", "ViewDirection", "ViewUp", "DensityArray")}


for label, change, kept in steps:
    current.update(change)
    ps.SetProperties(image, **change)
    image.GetClientSideObject().Modified()
    got = arrays(image)
    reuse = last_field.get("ReusedRevolvedTriangles") if rank == 0 else None
    mode = current["OpticalMode"]
    want = fresh(meridian, mode, current["ViewDirection"], **extra_settings(current))
    same("axisymmetric, %s" % label, got, want)
    if rank == 0:
        ft.check(reuse == (float(size) if kept else 0.0),
                 "axisymmetric, %s: ReusedRevolvedTriangles %s (%s)"
                 % (label, reuse, "kept" if kept else "made anew"))
meridian.Amplitude = 0.3
got = arrays(image)
reuse = last_field.get("ReusedRevolvedTriangles") if rank == 0 else None
want = fresh(meridian, current["OpticalMode"], current["ViewDirection"],
             **extra_settings(current))
same("axisymmetric, changed input", got, want)
if rank == 0:
    ft.check(reuse == 0.0, "axisymmetric, changed input: made anew (%s)" % reuse)
ps.Delete(image)
ft.finish()
