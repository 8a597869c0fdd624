"""SceneModel Axisymmetric with DerivativeMethod 'Field Space' (Documentation/physics.md
section 11): schlieren and shadowgraphs from the point gradients of the meridian field
and their derivatives, revolved and integrated in closed form, against closed forms.

1. The phantom's Gaussian (revolved: the 3-D Gaussian blob, whose projection is a Gaussian):
   the deflections (both image axes) and the Laplacian of the OPD against their closed forms
   on the axisymmetric quads and triangles, side, oblique and steep views, the error
   falling by about 4 per halving of the spacing (three grids). The OPD is the one of
   'Image Space', bit for bit; the 'Field Space' and 'Image Space' images differ by less
   than the image-space stencil's error bound (python.Axisymmetric's, at the stencil's
   spacing) and field space's own.
2. A uniform field: zero deflection and Laplacian; a field linear along the axis (the
   phantom's Linear Gradient): the deflection K A / W (a . u, a . v) times the chord of the
   cylinder (computed here in 3-D), the Laplacian 0, to rounding.
3. The same images from two blocks, from a 2-D vtkImageData and on 1 and 2 threads (bit
   for bit); Supersampling; BOS takes its deflections from Field Space; the field data
   (DerivativeMethod, MaxDeflection, MaxShadowgraphContrast) as the Volume path gives
   them; cell data fall back to Image Space with the Volume path's warning.
(1 against 2 and 3 ranks: python.AxisymmetricParallel.)

Tolerances: C (h/sigma)^2 with C twice the largest measured over the grids, in the
comments; exact cases at 1e-12 of the maximum or to rounding (1e-13 of the scale).
"""
import os

import numpy as np
import paraview.simple as ps

import flowimaging_testing as ft

ft.load_plugin()

from axisymmetric_testing import AMP, CX, K, RES, SIGMA, UP, VIEWS, meridian, tol2
import axisymmetric_testing as ax

# C of tol = C (h/sigma)^2, twice the largest measured over 17, 33, 65 points in r, every
# view and both grids.
C_DEFL = 2.2   # measured 0.84 (triangles, steep) .. 1.08 (triangles, side)
C_LAP = 4.5    # measured 1.82 (triangles, steep) .. 2.21 (quads, oblique)
# python.Axisymmetric's bounds of the image-space stencils over one cell.
C_DEFL_IMG, C_LAP_IMG = 2.2, 3.2


def image(source, density=("POINTS", "Density"), **kw):
    props = dict(DerivativeMethod="Field Space")
    props.update(kw)
    return ax.image(source, density, **props)


def derivative_errors(img, direction, mode):
    """Relative L2 errors of the image's derivatives against the Gaussian's closed forms."""
    _, es, et, lap = ft.gaussian_fields(img, K, AMP, [SIGMA] * 3, [CX, 0, 0], [0, 0, 0],
                                        direction, UP)
    if mode == "Schlieren":
        return [ft.rel_l2(img["Deflection"][..., 0], es), ft.rel_l2(img["Deflection"][..., 1], et)]
    return [ft.rel_l2(img["LaplacianOPD"], lap)]


def values(img, mode):
    return img["Deflection"] if mode == "Schlieren" else img["LaplacianOPD"]


# 1. The Gaussian: convergence of both modes on both grids and every view; the OPD and the
#    image-space images beside them.
for grid in ("Axisymmetric Quads", "Axisymmetric Triangles"):
    for view, direction in VIEWS.items():
        for mode in ("Schlieren", "Shadowgraph"):
            c = C_DEFL if mode == "Schlieren" else C_LAP
            c_img = C_DEFL_IMG if mode == "Schlieren" else C_LAP_IMG
            errors = []
            for n in (17, 33, 65):
                src = meridian(grid, n)
                h = 1.0 / (n - 1)
                fs = image(src, ViewDirection=direction, OpticalMode=mode)
                e = max(derivative_errors(fs, direction, mode))
                errors.append(e)
                ft.check(e < tol2(c, h), "%s, %s view, %d points: %s (field space) rel. L2 %.2e "
                         "< %.2e (C = %.3f)" % (grid, view, n, mode, e, tol2(c, h),
                                                e / (h / SIGMA) ** 2))
                img = image(src, ViewDirection=direction, OpticalMode=mode,
                            DerivativeMethod="Image Space", ImageDerivativeScale=h)
                ref = values(img, mode)
                diff = float(np.sqrt(np.sum((values(fs, mode) - ref) ** 2) / np.sum(ref ** 2)))
                # The image-space stencil spans `stride` pixels (about a cell, at least one):
                # its error bound C (s / sigma)^2 at that spacing, beside field space's own.
                stencil = max(img.field["ImageDerivativeStride"]) * 1.6 / RES
                bound = tol2(c_img, stencil) + tol2(c, h)
                ft.check(diff < bound, "%s, %s view, %d points: %s field space - image space rel. "
                         "L2 %.2e < %.2e (the stencil's bound over %.4f, field space's over %.4f)"
                         % (grid, view, n, mode, diff, bound, stencil, h))
                if n == 33:
                    same = np.array_equal(fs["OpticalPathDifference"], img["OpticalPathDifference"])
                    ft.check(same and fs.field["DerivativeMethod"] == "Field Space" and
                             "ImageDerivativeStride" not in fs.field and
                             img.field["DerivativeMethod"] == "Image Space",
                             "%s, %s view, %s: the OPD of field space is image space's, bit for "
                             "bit (%s); field data DerivativeMethod %s, no ImageDerivativeStride"
                             % (grid, view, mode, same, fs.field["DerivativeMethod"]))
                ps.Delete(src)
            ratios = [errors[i] / errors[i + 1] for i in range(2)]
            ft.check(all(3.3 < r < 5.0 for r in ratios),
                     "%s, %s view, %s (field space): errors %s fall by %s per halving (second "
                     "order)" % (grid, view, mode, ["%.2e" % e for e in errors],
                                 ["%.2f" % r for r in ratios]))

# 2. A uniform field: no deflection, no Laplacian. A field linear along the axis,
#    dn = K A (x - c) / W: G = (K A / W) a, so eps = (K A / W)(a . u, a . v) x chord and
#    Laplacian 0; the chords of the cylinder x in [-1, 1], r <= 1 in 3-D.
uniform = meridian("Axisymmetric Quads", 17, Amplitude=0.0, BackgroundDensity=1.3)
for view, direction in VIEWS.items():
    for mode in ("Schlieren", "Shadowgraph"):
        img = image(uniform, ViewDirection=direction, OpticalMode=mode)
        v = values(img, mode)
        ft.check(img["OpticalPathDifference"].max() > 0 and np.abs(v).max() == 0.0,
                 "uniform field, %s view: %s zero (max |.| %.1e), OPD up to %.2e"
                 % (view, mode, np.abs(v).max(), img["OpticalPathDifference"].max()))
ps.Delete(uniform)
W_LIN, A_LIN = 0.5, 0.4
linear = meridian("Axisymmetric Triangles", 17, ObjectType="Linear Gradient", Amplitude=A_LIN,
                  Width=W_LIN, Center=[CX, 0, 0], FlowDirection=[1, 0, 0])


def cylinder_chord(img, direction, radius=1.0, x0=-1.0, x1=1.0):
    d, u, v = ft.view_basis(direction, UP)
    p = img.S[..., None] * u + img.T[..., None] * v
    return ax.cylinder_chord(p, d, radius, x0, x1), u, v


for view in ("oblique", "steep"):
    direction = VIEWS[view]
    img = image(linear, ViewDirection=direction, OpticalMode="Schlieren", ImageSize=[3.0, 3.0])
    chord, u, v = cylinder_chord(img, direction)
    slope = K * A_LIN / W_LIN
    expected = np.stack([slope * u[0] * chord, slope * v[0] * chord], axis=-1)
    # (Rays grazing the cylinder, within 1e-6 of its radius, have chords conditioned as
    # sqrt(eps): left out.)
    d, _, _ = ft.view_basis(direction, UP)
    p = img.S[..., None] * u + img.T[..., None] * v
    dp = np.array([0.0, d[1], d[2]])
    rho = np.abs(p[..., 1] * dp[2] - p[..., 2] * dp[1]) / np.linalg.norm(dp)
    graze = np.abs(rho - 1.0) < 1e-6
    err = float(np.abs(np.where(graze[..., None], 0.0, img["Deflection"] - expected)).max())
    ft.check(err < 1e-12 * np.abs(expected).max() and not graze.all(),
             "linear field, %s view: deflection = K A / W (a.u, a.v) chord to %.1e of its "
             "maximum %.2e" % (view, err / np.abs(expected).max(), np.abs(expected).max()))
    lap = image(linear, ViewDirection=direction, OpticalMode="Shadowgraph", ImageSize=[3.0, 3.0])
    # The size of the Laplacian that an error of the second derivatives of the order of the
    # gradient over a cell would give along a chord of 2.
    scale = slope * 2.0 / (1.0 / 16)
    ft.check(float(np.abs(lap["LaplacianOPD"]).max()) < 1e-12 * scale,
             "linear field, %s view: Laplacian 0 to rounding (max |.| %.1e, scale %.1e)"
             % (view, np.abs(lap["LaplacianOPD"]).max(), scale))
ps.Delete(linear)

# 3. Blocks, structured input, threads, supersampling, BOS, field data, cell data.
one = meridian("Axisymmetric Quads", 33)
two = ft.producer(ax.gauss_two_blocks())
grid = ax.gauss_image_data()
pixels = ft.producer(grid)
for mode in ("Schlieren", "Shadowgraph"):
    ref = values(image(one, ViewDirection=VIEWS["oblique"], OpticalMode=mode), mode)
    top = float(np.abs(ref).max())
    for label, source in (("two blocks", two), ("a 2-D vtkImageData", pixels)):
        got = values(image(source, ViewDirection=VIEWS["oblique"], OpticalMode=mode), mode)
        diff = float(np.abs(got - ref).max()) / top
        ft.check(diff < 1e-12, "%s: %s give the one-block image (gradients across the "
                 "interfaces; max rel. diff %.1e)" % (mode, label, diff))
    threads, previous = {}, os.environ.get("VTK_SMP_MAX_THREADS")
    for count in ("1", "2"):
        os.environ["VTK_SMP_MAX_THREADS"] = count
        threads[count] = values(image(one, ViewDirection=VIEWS["steep"], OpticalMode=mode), mode)
    if previous is None:
        os.environ.pop("VTK_SMP_MAX_THREADS")
    else:
        os.environ["VTK_SMP_MAX_THREADS"] = previous
    ft.check(np.array_equal(threads["1"], threads["2"]) and np.abs(threads["1"]).max() > 0,
             "%s (field space): 1 and 2 threads give the same image, bit for bit" % mode)
    fine = values(image(one, ViewDirection=VIEWS["oblique"], OpticalMode=mode,
                        Resolution=[66, 66]), mode)
    coarse = values(image(one, ViewDirection=VIEWS["oblique"], OpticalMode=mode,
                          Resolution=[33, 33], Supersampling=2), mode)
    if mode == "Schlieren":
        mean = fine.reshape(33, 2, 33, 2, 2).mean(axis=(1, 3))
    else:
        mean = fine.reshape(33, 2, 33, 2).mean(axis=(1, 3))
    diff = float(np.abs(coarse - mean).max() / np.abs(mean).max())
    ft.check(diff < 1e-12, "%s (field space): Supersampling 2 averages the rays of the 2x finer "
             "image (%.1e)" % (mode, diff))
# Field data as the Volume path's: MaxDeflection the largest |eps|, MaxShadowgraphContrast
# the largest |L lap OPD| (physical scale).
sch = image(one, ViewDirection=VIEWS["oblique"], OpticalMode="Schlieren")
eps = np.hypot(sch["Deflection"][..., 0], sch["Deflection"][..., 1]).max()
sh = image(one, ViewDirection=VIEWS["side"], OpticalMode="Shadowgraph",
           IntensityScale="Physical", ScreenDistance=0.5)
contrast = float(np.abs(0.5 * sh["LaplacianOPD"]).max())
ft.check(abs(sch.field["MaxDeflection"] - eps) <= 1e-15 * eps and
         abs(sh.field["MaxShadowgraphContrast"] - contrast) <= 1e-15 * contrast and
         np.allclose(sh["Intensity"], 1 - 0.5 * sh["LaplacianOPD"], rtol=0, atol=1e-12),
         "field data: MaxDeflection %.3e (max |eps| %.3e), MaxShadowgraphContrast %.3e (%.3e); "
         "I = 1 - L lap OPD" % (sch.field["MaxDeflection"], eps,
                                sh.field["MaxShadowgraphContrast"], contrast))
# BOS takes the same deflections (its default DerivativeMethod is Field Space).
bos = image(one, ViewDirection=VIEWS["oblique"], OpticalMode="Background-Oriented Schlieren")
ft.check(np.array_equal(bos["Deflection"], sch["Deflection"]) and
         bos.field["DerivativeMethod"] == "Field Space",
         "BOS: the schlieren's field-space deflections, bit for bit (%s)"
         % bos.field["DerivativeMethod"])
# Cell data: no point gradients, Image Space with the Volume path's warning.
cells = ps.PointDatatoCellData(Input=one)
ps.SetActiveSource(cells)
f = ps.ComputationalFlowImaging(Input=cells, DensityArray=["CELLS", "Density"],
                                SceneModel="Axisymmetric", OpticalMode="Schlieren",
                                DerivativeMethod="Field Space", ReferenceDensity=1.0,
                                Resolution=[33, 33])
out, messages = ft.run_capturing(f)
cell_image = ft.Image(f)
ft.check("no point gradients" in messages and
         cell_image.field["DerivativeMethod"] == "Image Space" and
         np.abs(cell_image["Deflection"]).max() > 0,
         "cell data: warned (%s), DerivativeMethod %s" % ("no point gradients" in messages,
                                                         cell_image.field["DerivativeMethod"]))
ps.Delete(f)
ps.Delete(cells)
ft.finish()
