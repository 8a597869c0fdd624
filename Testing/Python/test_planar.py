"""SceneModel Planar (Documentation/physics.md section 9): planar 2-D solutions imaged
along their span L, against closed forms computed here.

The phantom's planar grids carry the 2-D Gaussian dn = K A exp(-|x - c|^2 / sigma^2) in
z = 0, so OPD = L K A exp(-r^2 / sigma^2), deflection L K grad and Laplacian L K lap of
it (the 2-D closed forms), on structured quads and on triangles; the OPD error falls by
about 4 per halving of the spacing; the uniform disc; a quad's imaged interpolant (the
hexahedron's tetrahedra about its centroid); the reversed view mirrors the image; oblique views, 3-D
input, non-planar input and SpanLength <= 0 are refused with their messages; 2-D input
with SceneModel Volume is pointed to Planar; and a slice of the blunt fin against VTK's
own interpolation of the slice.

Tolerances: C (h/sigma)^2 as in test_closed_form.py, C twice the largest measured on
17^2, 33^2 and 65^2 points (128^2 pixels over 1.6 x 1.6), given in the comments. A span
L = 0.7 makes every closed form fail if L were ignored (an error of 30%).
"""
import math

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_QUAD, vtkUnstructuredGrid

import flowimaging_testing as ft

ft.load_plugin()

K = ft.K_AIR
AMP, SIGMA, SPAN = 0.5, 0.3, 0.7
CENTER = [0.1, -0.05, 0.0]
N = 33
H = 2.0 / (N - 1)
EXACT = 1e-12
# C of tol = C (h/sigma)^2, with the range measured over 17^2, 33^2, 65^2 points.
C_OPD = 0.6       # 0.25 (quads) .. 0.27 (triangles)
C_DEFL = 2.5      # field space: 0.93 .. 1.22
C_LAP = 5.6       # field space: 1.83 .. 2.79
C_DEFL_IMG = 2.9  # image space over one cell: 0.71 .. 1.43
# Image space over one cell, measured on 17^2 and 33^2 only: 1.08 .. 3.27. At 65^2 the
# cell is 2.5 pixels and the second differences see the kinks of the interpolant (6.5,
# 14.9), as in 3-D (Documentation/physics.md section 5).
C_LAP_IMG = 6.6


def tol2(c, h=H):
    return c * (h / SIGMA) ** 2


def planar(grid, n=N, **kw):
    """The phantom's planar grid of n x n points carrying the 2-D Gaussian (or kw's)."""
    gaussian = dict(ObjectType="Gaussian", Amplitude=AMP, BackgroundDensity=1.0,
                    Center=CENTER, Width=SIGMA)
    src = ps.FlowImagingPhantom(GridType=grid, Dimensions=[n, n, 2], **dict(gaussian, **kw))
    src.UpdatePipeline()
    return src


def image(source, **kw):
    props = dict(SceneModel="Planar", SpanLength=SPAN, ReferenceDensity=1.0,
                 GladstoneDaleConstant=K, ImageSize=[1.6, 1.6], UseInputCenter=0,
                 ImageCenter=[0, 0, 0], Resolution=[128, 128], DerivativeMethod="Field Space")
    props.update(kw)
    return ft.render(source, ["POINTS", "Density"], **props)


def closed_form(img, span=SPAN):
    """The 2-D Gaussian's OPD, deflection and Laplacian for the default view (s = x, t = y)."""
    ds, dt = img.S - CENTER[0], img.T - CENTER[1]
    r2 = ds ** 2 + dt ** 2
    opd = span * K * AMP * np.exp(-r2 / SIGMA ** 2)
    return (opd, -2 * ds / SIGMA ** 2 * opd, -2 * dt / SIGMA ** 2 * opd,
            (4 * r2 / SIGMA ** 4 - 4 / SIGMA ** 2) * opd)


def refused(source, text, **kw):
    """The filter refuses with a message containing `text` and leaves no image."""
    f = ps.ComputationalFlowImaging(Input=source, DensityArray=["POINTS", "Density"], **kw)
    out, messages = ft.run_capturing(f)
    ps.Delete(f)
    ft.check(text in messages and out.GetNumberOfPoints() == 0,
             "refused with '%s' (%d points): %s" % (text, out.GetNumberOfPoints(),
                                                     messages.strip().splitlines()[-1:]))


# 1. The 2-D Gaussian on structured quads and on triangles: every quantity, both methods.
for grid in ("Planar Quads", "Planar Triangles"):
    src = planar(grid)
    opd_img = image(src, OpticalMode="Optical Path Difference")
    opd, es, et, lap = closed_form(opd_img)
    err = ft.rel_l2(opd_img["OpticalPathDifference"], opd)
    ft.check(err < tol2(C_OPD), "%s: OPD = L K A exp(-r^2/w^2), rel. L2 %.2e < %.2e"
             % (grid, err, tol2(C_OPD)))
    ft.check(opd_img.field["SceneModel"] == "Planar" and opd_img.field["SpanLength"] == SPAN,
             "%s: field data SceneModel %s, SpanLength %s" % (
                 grid, opd_img.field["SceneModel"], opd_img.field["SpanLength"]))
    for method, c_defl, c_lap in (("Field Space", C_DEFL, C_LAP),
                                  ("Image Space", C_DEFL_IMG, C_LAP_IMG)):
        sch = image(src, OpticalMode="Schlieren", DerivativeMethod=method)
        e_s = ft.rel_l2(sch["Deflection"][..., 0], es)
        e_t = ft.rel_l2(sch["Deflection"][..., 1], et)
        ft.check(max(e_s, e_t) < tol2(c_defl), "%s, %s: deflection = L K grad, rel. L2 "
                 "%.2e, %.2e < %.2e" % (grid, method, e_s, e_t, tol2(c_defl)))
        sh = image(src, OpticalMode="Shadowgraph", DerivativeMethod=method)
        e_l = ft.rel_l2(sh["LaplacianOPD"], lap)
        ft.check(e_l < tol2(c_lap), "%s, %s: Laplacian = L K lap, rel. L2 %.2e < %.2e"
                 % (grid, method, e_l, tol2(c_lap)))
    # A schlieren knife edge at 90 degrees shows eps_t: the image axes are the plane's.
    edge = image(src, OpticalMode="Schlieren", KnifeEdgeAngle=90.0)
    err = ft.rel_l2(edge["Intensity"], et)
    ft.check(err < tol2(C_DEFL), "%s: horizontal knife edge shows L K dn/dy (%.2e)"
             % (grid, err))
    # 2. The view reversed: the same field seen from behind, mirrored in s.
    back = image(src, OpticalMode="Optical Path Difference", ViewDirection=[0, 0, 1])
    diff = float(np.abs(back["OpticalPathDifference"][:, ::-1] -
                        opd_img["OpticalPathDifference"]).max() / opd.max())
    ft.check(diff < EXACT, "%s: view along +z gives the mirrored image (max rel. diff %.1e)"
             % (grid, diff))
    ps.Delete(src)

# 3. Convergence: the OPD error falls about 4x per halving of the spacing.
for grid in ("Planar Quads", "Planar Triangles"):
    errors = []
    for n in (17, 33, 65):
        src = planar(grid, n)
        img = image(src, OpticalMode="Optical Path Difference")
        errors.append(ft.rel_l2(img["OpticalPathDifference"], closed_form(img)[0]))
        ps.Delete(src)
    ratios = [errors[i] / errors[i + 1] for i in range(2)]
    ft.check(all(3.0 < r < 5.5 for r in ratios), "%s: OPD errors %s fall by %s per halving"
             % (grid, ["%.2e" % e for e in errors], ["%.2f" % r for r in ratios]))

# 4. The uniform disc, L K A inside its rim (rays well inside or outside the rim's cells).
src = planar("Planar Quads", 65, ObjectType="Uniform Sphere", Center=[0, 0, 0], Width=0.5)
img = image(src, OpticalMode="Optical Path Difference")
r = np.hypot(img.S, img.T)
inside, outside = r < 0.5 - 2 * 2.0 / 64, r > 0.5 + 2 * 2.0 / 64
got = img["OpticalPathDifference"]
ft.check(np.allclose(got[inside], SPAN * K * AMP, rtol=EXACT, atol=0) and
         np.abs(got[outside]).max() < EXACT * SPAN * K * AMP,
         "uniform disc: OPD = L K A inside, 0 outside (max %.3e)" % got.max())
ps.Delete(src)

# 5. A quad's imaged interpolant (Documentation/physics.md section 9): the hexahedron's
# tetrahedra coned from its centroid (value: the mean of the corners), with its top and
# bottom faces split along one diagonal. A ray at q from the centroid c sees, with rho(q)
# the quad's gauge about c (1 on its edges), F4 the interpolant of the 4 triangles about
# c and f_d the face's interpolant split along diagonal d:
#   OPD / (L K) = rho F4(q) + int_rho^1 [(1 - lam) f_c + lam f_d(c + q / lam)] dlam.
corners = np.array([[0, 0], [1, 0.1], [1.2, 1.1], [-0.1, 0.9]], float)
values = np.array([1.3, 0.2, 2.1, 0.7])
quad = vtkUnstructuredGrid()
pts = vtkPoints()
pts.SetData(numpy_to_vtk(np.c_[corners, np.zeros(4)], deep=1))
quad.SetPoints(pts)
quad.InsertNextCell(VTK_QUAD, 4, [0, 1, 2, 3])
rho = numpy_to_vtk(values, deep=1)
rho.SetName("Density")
quad.GetPointData().AddArray(rho)
src = ps.TrivialProducer()
src.GetClientSideObject().SetOutput(quad)
img = image(src, OpticalMode="Optical Path Difference", ImageSize=[1.5, 1.5],
            ImageCenter=[0.55, 0.55, 0], Resolution=[24, 24], ReferenceDensity=0.0)
P = np.stack([img.S + 0.55, img.T + 0.55], -1)
centroid, mean = corners.mean(axis=0), values.mean()


def linear(points, triangles):
    """The piecewise-linear interpolant over (vertex indices or the centroid -1) triangles."""
    out = np.full(points.shape[:-1], np.nan)
    for tri in triangles:
        xy = np.array([centroid if v < 0 else corners[v] for v in tri])
        f = np.array([mean if v < 0 else values[v] for v in tri])
        lam = np.einsum("ij,...j->...i", np.linalg.inv((xy[:2] - xy[2]).T), points - xy[2])
        lam = np.concatenate([lam, 1 - lam.sum(-1, keepdims=True)], -1)
        out = np.where((lam >= -1e-12).all(-1), lam @ f, out)
    return out


gauge = np.zeros(P.shape[:-1])
for a in range(4):
    edge = np.array([corners[a] - centroid, corners[(a + 1) % 4] - centroid]).T
    w = np.einsum("ij,...j->...i", np.linalg.inv(edge), P - centroid)
    gauge = np.where((w >= 0).all(-1), w.sum(-1), gauge)
covered = gauge < 1 - 1e-9
four = linear(P, [(a, (a + 1) % 4, -1) for a in range(4)])
errors = []
for split in ([(0, 1, 2), (0, 2, 3)], [(0, 1, 3), (1, 2, 3)]):
    samples = 4000  # midpoint rule in lam: error ~1e-10 here
    blend = gauge * four
    for k in range(samples):
        lam = gauge + (1 - gauge) * (k + 0.5) / samples
        face = linear(centroid + (P - centroid) / lam[..., None], split)
        blend = blend + (1 - gauge) / samples * ((1 - lam) * mean + lam * face)
    expected = SPAN * K * blend
    errors.append(float(np.abs(img["OpticalPathDifference"] - expected)[covered].max()
                        / expected[covered].max()))
far = float(np.abs(img["OpticalPathDifference"] - SPAN * K * four)[covered].max()
            / (SPAN * K * four[covered].max()))
ft.check(covered.sum() > 200 and min(errors) < 1e-8 and far > 1e-3,
         "quad (%d rays): OPD = L K x the centroid-coned interpolant of one face diagonal "
         "(max rel. diffs %.1e, %.1e for the two diagonals); the 4-triangle interpolant "
         "alone differs by %.1e" % (covered.sum(), errors[0], errors[1], far))
ps.Delete(src)

# 6. Refusals, each naming the fix; the pipeline stays usable afterwards.
src = planar("Planar Quads", 9)
refused(src, "set ViewDirection to (0, 0, -1)", SceneModel="Planar",
        ViewDirection=[0, 0.3, -1])
refused(src, "set ViewDirection to (0, 0, -1)", SceneModel="Planar",
        ViewDirection=[1, 0, 0], ViewUp=[0, 0, 1])
refused(src, "SpanLength must be positive", SceneModel="Planar", SpanLength=0.0)
refused(src, "SpanLength must be positive", SceneModel="Planar", SpanLength=-1.0)
refused(src, "for a planar 2-D solution set SceneModel to Planar")
img = image(src, OpticalMode="Optical Path Difference")
ft.check(img["OpticalPathDifference"].max() > 0, "after the refusals the same input images")
ps.Delete(src)
volume = ps.FlowImagingPhantom(GridType="Image Data", Dimensions=[9, 9, 9])
refused(volume, "but the input has 512 3-D cells: set SceneModel to Volume",
        SceneModel="Planar")
ps.Delete(volume)
# A 2-D grid bent out of its plane.
bent = ps.Calculator(Input=planar("Planar Quads", 9), CoordinateResults=1,
                     Function="coordsX*iHat + coordsY*jHat + 0.05*coordsX^2*kHat")
bent_density = ps.PassArrays(Input=bent, PointDataArrays=["Density"])
refused(bent_density, "the input is not planar", SceneModel="Planar")

# 7. Real data: a slice z = 0.5 through the blunt fin (PLOT3D), triangulated by ParaView.
# On triangles the imaged interpolant is linear, L times VTK's own interpolation of the
# slice, which vtkProbeFilter evaluates at the rays' points.
fin = ps.PLOT3DReader(FileName=ft.DATA + "/bluntfinxyz.bin",
                      QFileName=[ft.DATA + "/bluntfinq.bin"])
cut = ps.Slice(Input=fin)
cut.SliceType = "Plane"
cut.SliceType.Origin = [0, 0, 0.5]
cut.SliceType.Normal = [0, 0, 1]
cut.Triangulatetheslice = 1
merged = ps.MergeBlocks(Input=cut)
merged.UpdatePipeline()
img = ft.render(merged, ["POINTS", "Density"], SceneModel="Planar", SpanLength=0.25,
                OpticalMode="Optical Path Difference", ReferenceDensity=1.0,
                GladstoneDaleConstant=2.26e-4, Resolution=[96, 64])
from vtkmodules.vtkFiltersCore import vtkProbeFilter  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkPolyData  # noqa: E402
from paraview import servermanager  # noqa: E402
slice_data = servermanager.Fetch(merged)
c = img.field["ImageCenter"]
probe_points = vtkPoints()
xyz = np.stack([img.S.ravel() + c[0], img.T.ravel() + c[1], np.full(img.S.size, 0.5)], -1)
probe_points.SetData(numpy_to_vtk(xyz, deep=1))
where = vtkPolyData()
where.SetPoints(probe_points)
probe = vtkProbeFilter()
probe.SetInputData(where)
probe.SetSourceData(slice_data)
probe.Update()
valid = vtk_to_numpy(probe.GetOutput().GetPointData().GetArray("vtkValidPointMask")) == 1
rho = vtk_to_numpy(probe.GetOutput().GetPointData().GetArray("Density"))
expected = np.where(valid, 0.25 * 2.26e-4 * (rho - 1.0), 0.0).reshape(img.S.shape)
got = img["OpticalPathDifference"]
scale = np.abs(expected).max()
# The slice's points and densities are floats: the two interpolations agree to float
# rounding (about 1e-7 of the values), except at rays within rounding of the slice's rim.
close = np.abs(got - expected) < 1e-5 * scale
ft.check(valid.sum() > 3000 and close.mean() > 0.99 and ft.rel_l2(got, expected) < 1e-5,
         "blunt fin slice (%d triangles): OPD = L K (rho - rho0) of the slice at %d rays, "
         "rel. L2 %.1e, %.2f%% of rays within 1e-5 of the maximum" % (
             slice_data.GetNumberOfCells(), valid.sum(), ft.rel_l2(got, expected),
             100 * close.mean()))

# Blanked cells (HIDDENCELL) and ghost copies (DUPLICATECELL) of a planar solution are
# skipped as in 3-D: the image equals, bit for bit, that of the mesh without those cells.
from vtkmodules.vtkCommonDataModel import vtkDataSetAttributes  # noqa: E402
from vtkmodules.vtkFiltersCore import vtkExtractCells  # noqa: E402
from vtkmodules.vtkCommonCore import vtkIdList  # noqa: E402
tri = servermanager.Fetch(planar("Planar Triangles", n=17)).GetBlock(0)
ghost = np.zeros(tri.GetNumberOfCells(), dtype=np.uint8)
ghost[::7] = vtkDataSetAttributes.HIDDENCELL
ghost[3::11] = vtkDataSetAttributes.DUPLICATECELL
flags = numpy_to_vtk(ghost, deep=1)
flags.SetName(vtkDataSetAttributes.GhostArrayName())
marked = vtkUnstructuredGrid()
marked.DeepCopy(tri)
marked.GetCellData().AddArray(flags)
keep = vtkIdList()
for c in np.nonzero(ghost == 0)[0]:
    keep.InsertNextId(int(c))
extract = vtkExtractCells()
extract.SetInputData(tri)
extract.SetCellList(keep)
extract.Update()
images = {}
for label, data in (("marked", marked), ("without them", extract.GetOutput())):
    producer = ps.TrivialProducer()
    producer.GetClientSideObject().SetOutput(data)
    # (Image-space derivatives over a given width: the automatic one follows the cell count.)
    images[label] = image(producer, OpticalMode="Schlieren", DerivativeMethod="Image Space",
                          ImageDerivativeScale=0.1)
    ps.Delete(producer)
for array in ("OpticalPathDifference", "Deflection"):
    a, b = images["marked"][array], images["without them"][array]
    ft.check(a.tobytes() == b.tobytes() and np.abs(a).max() > 0,
             "planar triangles with %d blanked and %d duplicate cells: %s bit for bit as "
             "without them" % ((ghost == vtkDataSetAttributes.HIDDENCELL).sum(),
                               (ghost == vtkDataSetAttributes.DUPLICATECELL).sum(), array))

ft.finish()
