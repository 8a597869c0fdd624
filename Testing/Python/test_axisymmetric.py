"""SceneModel Axisymmetric (Documentation/physics.md section 11): 2-D solutions of the
meridian plane imaged as solids of revolution, against closed forms computed here and an
independent 3-D mesh built here.

1. The phantom's Gaussian (revolved about the x axis: the 3-D Gaussian blob) on the
   axisymmetric quads and triangles, side, oblique and steep views: the OPD against
   K A sigma sqrt(pi) exp(-b^2 / sigma^2) at the axis, between and in the wings, the
   error falling by about 4 per halving of the spacing (three grids); schlieren and
   shadowgraph (image space) against the closed-form derivatives.
2. The phantom's spherical shell (smooth, C1): second order against its closed form
   (K A times the integral of a polynomial of degree 8 along the ray, computed here).
3. Uniform cylinders (a disc of density in r): a two-layer cylinder of cell data, and the
   same with point data on a mixed mesh of quads and triangles, are imaged exactly:
   OPD = sum_i 2 (n_i - n_i+1) sqrt(R_i^2 - rho^2) / |d_perp| clipped by the end discs
   (chords computed here in 3-D), at the axis, at the rim and between, side and oblique.
   The phantom's point-sampled uniform sphere: first order (its rim is one cell wide).
4. Cross-check: the Volume image of the same meridian mesh revolved here into N wedges
   and hexahedra per turn converges to the axisymmetric image at second order in 1/N.
5. Multiblock and structured input, species, the physical scales, interferograms, a
   general axis, points within the tolerance across the axis, 1 and 2 threads.
6. Bad input: every refusal gives an error message and an empty image, and the same
   filter works again afterwards ('Field Space' derivatives among them: no refusal).

Tolerances: C (h/sigma)^2 with C twice the largest measured over the grids, in the
comments; exact cases at 1e-11 of the maximum.
"""
import math
import os

import numpy as np
import paraview.simple as ps
from vtkmodules.vtkCommonDataModel import (VTK_POLYGON, VTK_PYRAMID, VTK_QUAD, VTK_TETRA,
                                           VTK_TRIANGLE, VTK_WEDGE, vtkMultiBlockDataSet)

import flowimaging_testing as ft

ft.load_plugin()

from axisymmetric_testing import (AMP, CX, K, RES, SIGMA, UP, VIEWS, cylinder_chord,
                                 gauss_density, lattice, meridian, tol2, unstructured)
import axisymmetric_testing as ax

EXACT = 1e-11
# C of tol = C (h/sigma)^2 (h the spacing), about twice the largest measured over 17, 33, 65
# points in r, every view and both grids (derivatives: on 33 points).
C_OPD = 0.5       # measured 0.175 (steep) .. 0.230 (side)
C_DEFL_IMG = 2.2  # image space over one cell (ImageDerivativeScale = h): measured 0.99 .. 1.05
C_LAP_IMG = 3.2   # measured 1.18 .. 1.51
C_SHELL = 2.4     # shell, (h / thickness)^2 with its thickness: measured 1.05 .. 1.15


def image(source, density=("POINTS", "Density"), **kw):
    props = dict(OpticalMode="Optical Path Difference", DerivativeMethod="Image Space")
    props.update(kw)
    return ax.image(source, density, **props)


def gaussian(img, direction):
    return ft.gaussian_fields(img, K, AMP, [SIGMA] * 3, [CX, 0, 0], [0, 0, 0], direction, UP)


def ray_points(img, direction, image_center=(0, 0, 0)):
    """World points of the rays (one per pixel) and the unit direction."""
    d, u, v = ft.view_basis(direction, UP)
    p = (np.asarray(image_center, float)[None, None, :] + img.S[..., None] * u +
         img.T[..., None] * v)
    return p, d


def shell_opd(img, direction, ri, ro, center):
    """The spherical shell's OPD: K A int w(s)^2 ds over |x - c| in [ri, ro] along each ray,
    w = 4 (ro^2 - r^2)(r^2 - ri^2) / (ro^2 - ri^2)^2, r^2 = b^2 + s^2: a polynomial in s."""
    p, d = ray_points(img, direction)
    rel = p - np.asarray(center, float)
    s0 = rel @ d
    b2 = np.einsum("...i,...i", rel, rel) - s0 ** 2
    out = np.zeros(b2.shape)
    norm = (ro ** 2 - ri ** 2) ** 2
    for idx in np.ndindex(b2.shape):
        bb = b2[idx]
        if bb >= ro ** 2:
            continue
        # w(s) = 4 (ro^2 - bb - s^2)(bb + s^2 - ri^2) / norm, as a polynomial in s.
        P = np.polynomial.Polynomial
        w = 4.0 * P([ro ** 2 - bb, 0, -1]) * P([bb - ri ** 2, 0, 1]) / norm
        F = (w * w).integ()
        hi = math.sqrt(ro ** 2 - bb)
        lo = math.sqrt(max(ri ** 2 - bb, 0.0))
        out[idx] = 2.0 * (F(hi) - F(lo))
    return K * AMP * out


def refused(source, text, **kw):
    """The filter refuses with a message containing `text` and an empty image; then the
    same filter, set back to valid settings, images again."""
    props = dict(SceneModel="Axisymmetric", OpticalMode="Optical Path Difference",
                 ReferenceDensity=1.0, Resolution=[16, 16])
    props.update(kw)
    ps.SetActiveSource(source)
    f = ps.ComputationalFlowImaging(Input=source, DensityArray=["POINTS", "Density"], **props)
    out, messages = ft.run_capturing(f)
    ok = text in messages and out.GetNumberOfPoints() == 0
    ft.check(ok, "refused with '%s' (%d points): %s" % (
        text, out.GetNumberOfPoints(), messages.strip().splitlines()[-1:]))
    return f


# 1. The Gaussian: OPD convergence on both grids and every view; values on the axis ray,
#    at b = sigma and b = 2 sigma (the middle row: t = 0, the axis in side views).
for grid in ("Axisymmetric Quads", "Axisymmetric Triangles"):
    for view, direction in VIEWS.items():
        errors, points = [], []
        for n in (17, 33, 65):
            src = meridian(grid, n)
            img = image(src, ViewDirection=direction)
            expected = gaussian(img, direction)[0]
            got = img["OpticalPathDifference"]
            h = 1.0 / (n - 1)
            err = ft.rel_l2(got, expected)
            errors.append(err)
            mid = RES // 2
            # The ray through the blob's centre and those beside it in the middle row.
            col = int(np.argmin(np.abs(expected[mid] - expected[mid].max())))
            step = int(round(SIGMA / (1.6 / RES)))
            picks = [(mid, col), (mid, min(col + step, RES - 1)), (mid, min(col + 2 * step, RES - 1))]
            worst = max(abs(got[p] - expected[p]) for p in picks) / expected.max()
            points.append(worst)
            ft.check(err < tol2(C_OPD, h) and worst < tol2(C_OPD, h) * 3,
                     "%s, %s view, %d points: OPD rel. L2 %.2e < %.2e; at the axis, b = sigma, "
                     "2 sigma: %.2e (C = %.3f)" % (grid, view, n, err, tol2(C_OPD, h), worst,
                                                   err / (h / SIGMA) ** 2))
            if n == 33:
                ft.check(img.field["SceneModel"] == "Axisymmetric" and
                         list(img.field["AxisDirection"]) == [1.0, 0.0, 0.0] and
                         list(img.field["AxisOrigin"]) == [0.0, 0.0, 0.0],
                         "%s: field data SceneModel %s, axis %s through %s" % (
                             grid, img.field["SceneModel"], img.field["AxisDirection"],
                             img.field["AxisOrigin"]))
                for mode, c in (("Schlieren", C_DEFL_IMG), ("Shadowgraph", C_LAP_IMG)):
                    der = image(src, ViewDirection=direction, OpticalMode=mode,
                                ImageDerivativeScale=h)
                    _, es, et, lap = gaussian(der, direction)
                    if mode == "Schlieren":
                        e = max(ft.rel_l2(der["Deflection"][..., 0], es),
                                ft.rel_l2(der["Deflection"][..., 1], et))
                    else:
                        e = ft.rel_l2(der["LaplacianOPD"], lap)
                    ft.check(e < tol2(c, h), "%s, %s view: %s (image space) rel. L2 %.2e < %.2e "
                             "(C = %.3f)" % (grid, view, mode, e, tol2(c, h), e / (h / SIGMA) ** 2))
            ps.Delete(src)
        ratios = [errors[i] / errors[i + 1] for i in range(2)]
        ft.check(all(3.3 < r < 5.0 for r in ratios),
                 "%s, %s view: OPD errors %s fall by %s per halving (second order)"
                 % (grid, view, ["%.2e" % e for e in errors], ["%.2f" % r for r in ratios]))

# 2. The spherical shell (C1, peak at r^2 = (ri^2 + ro^2) / 2): second order.
RI, RO = 0.3, 0.8
for view in ("side", "oblique"):
    errors = []
    for n in (17, 33, 65):
        src = meridian("Axisymmetric Triangles", n, ObjectType="Spherical Shell",
                       ShellRadii=[RI, RO], Center=[CX, 0, 0])
        img = image(src, ViewDirection=VIEWS[view], Resolution=[49, 49])
        expected = shell_opd(img, VIEWS[view], RI, RO, [CX, 0, 0])
        errors.append(ft.rel_l2(img["OpticalPathDifference"], expected))
        h = 1.0 / (n - 1)
        ft.check(errors[-1] < tol2(C_SHELL, h, RO - RI),
                 "shell, %s view, %d points: rel. L2 %.2e < %.2e (C = %.3f)" % (
                     view, n, errors[-1], tol2(C_SHELL, h, RO - RI),
                     errors[-1] / (h / (RO - RI)) ** 2))
        ps.Delete(src)
    ratios = [errors[i] / errors[i + 1] for i in range(2)]
    ft.check(all(3.3 < r < 5.0 for r in ratios), "shell, %s view: errors fall by %s per halving"
             % (view, ["%.2f" % r for r in ratios]))

# 3. Uniform cylinders, imaged exactly: two layers, n1 for r < R1 and n2 for R1 < r < R2,
#    x in [X0, X1], as cell data on quads and as point data on a mixed mesh (constant on
#    each layer: the inner layer's points on r = R1 carry n1 on its side only, so point data
#    use two meshes, one per layer, as blocks).
R1, R2, X0, X1 = 0.3, 0.5, -0.55, 0.65
D1, D2 = 0.8, 0.3  # density excesses
xs = np.linspace(X0, X1, 13)
inner_r, outer_r = np.linspace(0, R1, 4), np.linspace(R1, R2, 3)
pts_in, quads_in = lattice(xs, inner_r)
pts_out, quads_out = lattice(xs, outer_r)


def two_layer_expected(img, direction):
    p, d = ray_points(img, direction)
    return K * ((D1 - D2) * cylinder_chord(p, d, R1, X0, X1) +
                D2 * cylinder_chord(p, d, R2, X0, X1))


# Cell data: one mesh of both layers.
pts_all = np.r_[pts_in, pts_out]
offset = len(pts_in)
cells = [(VTK_QUAD, q) for q in quads_in] + [(VTK_QUAD, tuple(i + offset for i in q))
                                             for q in quads_out]
rho_cells = np.r_[np.full(len(quads_in), 1.0 + D1), np.full(len(quads_out), 1.0 + D2)]
cyl_cells = ft.producer(unstructured(pts_all, cells, {}, {"Density": rho_cells}))
# Point data: two blocks, the inner one of triangles and quads (mixed), the outer of quads.
mixed = []
for k, q in enumerate(quads_in):
    if k % 3 == 0:
        mixed += [(VTK_TRIANGLE, (q[0], q[1], q[2])), (VTK_TRIANGLE, (q[0], q[2], q[3]))]
    elif k % 3 == 1:
        mixed.append((VTK_POLYGON, q))  # through VTK's triangulation
    else:
        mixed.append((VTK_QUAD, q))
blocks = vtkMultiBlockDataSet()
blocks.SetBlock(0, unstructured(pts_in, mixed, {"Density": np.full(len(pts_in), 1.0 + D1)}))
blocks.SetBlock(1, unstructured(pts_out, [(VTK_QUAD, q) for q in quads_out],
                                {"Density": np.full(len(pts_out), 1.0 + D2)}))
cyl_points = ft.producer(blocks)
for label, src, density in (("cell data", cyl_cells, ("CELLS", "Density")),
                            ("point data, triangles, quads and polygons, two blocks", cyl_points,
                             ("POINTS", "Density"))):
    for view, direction in VIEWS.items():
        img = image(src, density, ViewDirection=direction, ImageSize=[1.4, 1.2],
                    Resolution=[RES, 81])
        expected = two_layer_expected(img, direction)
        got = img["OpticalPathDifference"]
        err = float(np.abs(got - expected).max() / expected.max())
        ft.check(err < EXACT, "uniform cylinders, %s, %s view: exact to %.1e of the maximum"
                 % (label, view, err))
    side = image(src, density, ViewDirection=[0, 0, -1], ImageSize=[1.4, 1.2],
                 UseInputCenter=0, ImageCenter=[0.05, 0, 0], Resolution=[9, 2001])
    t = side.T[:, 4]
    col = side["OpticalPathDifference"][:, 4]
    closed = K * (2 * (D1 - D2) * np.sqrt(np.clip(R1 ** 2 - t ** 2, 0, None)) +
                  2 * D2 * np.sqrt(np.clip(R2 ** 2 - t ** 2, 0, None)))
    picks = {"axis": np.argmin(np.abs(t)), "between": np.argmin(np.abs(t - 0.4)),
             "rim": np.argmin(np.abs(t - 0.999 * R2))}
    ft.check(all(abs(col[j] - closed[j]) < EXACT * closed.max() for j in picks.values()),
             "uniform cylinders, %s: side view OPD = 2 K sum dn_i sqrt(R_i^2 - y^2) at the "
             "axis, between and at the rim (%s)" % (
                 label, ", ".join("%s %.6e/%.6e" % (k, col[j], closed[j]) for k, j in picks.items())))

# The phantom's uniform sphere, point-sampled: first order (the rim is one cell wide).
errors = []
for n in (17, 33, 65):
    src = meridian("Axisymmetric Quads", n, ObjectType="Uniform Sphere", Width=0.6)
    img = image(src, ViewDirection=VIEWS["oblique"])
    expected = ft.sphere_opd(img, K, AMP, 0.6, [CX, 0, 0], [0, 0, 0], VIEWS["oblique"], UP)
    errors.append(ft.rel_l2(img["OpticalPathDifference"], expected))
    ps.Delete(src)
ratios = [errors[i] / errors[i + 1] for i in range(2)]
ft.check(errors[-1] < 0.02 and all(1.5 < r < 3.0 for r in ratios),
         "uniform sphere (point samples): errors %s fall by %s per halving (first order)"
         % (["%.2e" % e for e in errors], ["%.2f" % r for r in ratios]))

# 4. Cross-check: a meridian mesh of triangles revolved into N segments per turn (wedges
#    off the axis, pyramids and tetrahedra at it) imaged by the Volume model converges to the
#    axisymmetric image at second order in 1/N (the segments' chords of the circles; along
#    the turn the 3-D cells' tetrahedra tend to the revolved linear field).
mx, mr = np.linspace(-0.7, 0.8, 11), np.linspace(0.0, 0.6, 7)
mpts, mquads = lattice(mx, mr)
mtris = [t for a, b, c, e in mquads for t in ((a, b, c), (a, c, e))]
mrho = 1.0 + AMP * np.exp(-((mpts[:, 0] - CX) ** 2 + mpts[:, 1] ** 2) / SIGMA ** 2) * \
    (1.0 + 0.5 * mpts[:, 0])
merid = ft.producer(unstructured(mpts, [(VTK_TRIANGLE, t) for t in mtris], {"Density": mrho}))


def revolved(nseg):
    """The meridian triangles turned about the x axis in nseg segments, as 3-D cells."""
    on_axis = mpts[:, 1] == 0.0
    points, values, index = [], [], {}
    for k in range(nseg):
        phi = 2 * math.pi * k / nseg
        for i in range(len(mpts)):
            if on_axis[i] and k > 0:
                index[(i, k)] = index[(i, 0)]
                continue
            index[(i, k)] = len(points)
            x, r = mpts[i, 0], mpts[i, 1]
            points.append((x, r * math.cos(phi), r * math.sin(phi)))
            values.append(mrho[i])
    cells = []
    for k in range(nseg):
        k1 = (k + 1) % nseg
        for tri in mtris:
            axis = [v for v in tri if on_axis[v]]
            off = [v for v in tri if not on_axis[v]]
            if not axis:
                cells.append((VTK_WEDGE, [index[(v, k)] for v in tri] +
                              [index[(v, k1)] for v in tri]))
            elif len(axis) == 1:
                q, s2 = off
                cells.append((VTK_PYRAMID, (index[(q, k)], index[(s2, k)], index[(s2, k1)],
                                            index[(q, k1)], index[(axis[0], 0)])))
            else:
                cells.append((VTK_TETRA, (index[(axis[0], 0)], index[(axis[1], 0)],
                                          index[(off[0], k)], index[(off[0], k1)])))
    return ft.producer(unstructured(np.array(points), cells, {"Density": np.array(values)}))


for view in ("side", "oblique"):
    direction = VIEWS[view]
    axi = image(merid, ViewDirection=direction, Resolution=[65, 65])["OpticalPathDifference"]
    diffs = []
    for nseg in (24, 48, 96):
        vol_src = revolved(nseg)
        vol = image(vol_src, ViewDirection=direction, Resolution=[65, 65], SceneModel="Volume")
        diffs.append(ft.rel_l2(vol["OpticalPathDifference"], axi))
        ps.Delete(vol_src)
    ratios = [diffs[i] / diffs[i + 1] for i in range(2)]
    ft.check(diffs[-1] < 2e-3 and all(3.3 < r < 4.8 for r in ratios),
             "revolved 3-D mesh, %s view: Volume image - Axisymmetric image rel. L2 %s for N = "
             "24, 48, 96, falling by %s (second order in 1/N)"
             % (view, ["%.2e" % e for e in diffs], ["%.2f" % r for r in ratios]))

# 5. Multiblock and structured input: the meridian lattice as two blocks (x < 0.1, x > 0.1)
#    and as one vtkImageData (pixels) give the one-block image; species; physical scales;
#    interferogram.
one = meridian("Axisymmetric Quads", 33)
ref = image(one, ViewDirection=VIEWS["oblique"])
xs2, rs2 = np.linspace(-1, 1, 65), np.linspace(0, 1, 33)




blocks = ax.gauss_two_blocks()
two = ft.producer(blocks)
img2 = image(two, ViewDirection=VIEWS["oblique"])
diff = float(np.abs(img2["OpticalPathDifference"] - ref["OpticalPathDifference"]).max() /
             ref["OpticalPathDifference"].max())
ft.check(diff < EXACT and img2.field["MeridianOverlapFraction"] == 0.0,
         "two blocks give the one-block image (max rel. diff %.1e), no overlap (%.3g)"
         % (diff, img2.field["MeridianOverlapFraction"]))
# Overlapping blocks (the second block given twice) under 'Count All' are counted twice,
# with a warning (python.AxisymmetricOverlaps tests the rules that count them once).
dup = vtkMultiBlockDataSet()
dup.SetBlock(0, blocks.GetBlock(0))
dup.SetBlock(1, blocks.GetBlock(1))
dup.SetBlock(2, blocks.GetBlock(1))
dup_src = ft.producer(dup)
ps.SetActiveSource(dup_src)
f = ps.ComputationalFlowImaging(Input=dup_src, DensityArray=["POINTS", "Density"],
                                SceneModel="Axisymmetric", ReferenceDensity=1.0,
                                GladstoneDaleConstant=K, OpticalMode="Optical Path Difference",
                                Resolution=[33, 33], OverlapRule="Count All")
_, messages = ft.run_capturing(f)
fraction = ft.Image(f).field["MeridianOverlapFraction"]
ps.Delete(f)
share = (64 - 34) / 64.0  # block 1 covers x in [0.0625, 1] of [-1, 1]
ft.check("overlap" in messages and abs(fraction - share) < 0.01,
         "a block given twice: warned (%s), overlap fraction %.3f (about %.3f)"
         % ("overlap" in messages, fraction, share))
grid = ax.gauss_image_data()
img3 = image(ft.producer(grid), ViewDirection=VIEWS["oblique"])
diff = float(np.abs(img3["OpticalPathDifference"] - ref["OpticalPathDifference"]).max() /
             ref["OpticalPathDifference"].max())
ft.check(diff < EXACT, "a 2-D vtkImageData (pixels) gives the quads' image (max rel. diff %.1e)"
         % diff)
# Species: K = K_1 a_1 with a_1 = 0.25 everywhere and K_1 = 4 K equals K alone.
p2, q2 = lattice(xs2, rs2)
spec = ft.producer(unstructured(p2, [(VTK_QUAD, q) for q in q2],
                                {"Density": gauss_density(p2), "Y": np.full(len(p2), 0.25)}))
img4 = image(spec, ViewDirection=VIEWS["oblique"], Species=["Y", str(4 * K)])
diff = float(np.abs(img4["OpticalPathDifference"] - ref["OpticalPathDifference"]).max() /
             ref["OpticalPathDifference"].max())
ft.check(diff < EXACT and img4.field["NumberOfSpecies"] == 1,
         "species K = sum K_i a_i: 4 K x 0.25 gives the image of K (max rel. diff %.1e)" % diff)
# Physical shadowgraph I = 1 - L lap OPD; interferogram cos^2(pi F), F = OPD / lambda.
sh = image(one, ViewDirection=VIEWS["side"], OpticalMode="Shadowgraph",
           IntensityScale="Physical", ScreenDistance=0.5)
ft.check(np.allclose(sh["Intensity"], 1 - 0.5 * sh["LaplacianOPD"], rtol=0, atol=1e-12),
         "physical shadowgraph: I = 1 - L lap OPD")
fr = image(one, ViewDirection=VIEWS["side"], OpticalMode="Interferogram",
           GladstoneDaleConstant=K * 200)
ft.check(np.allclose(fr["FringeNumber"], fr["OpticalPathDifference"] / 632.8e-9, rtol=1e-12) and
         np.allclose(fr["Intensity"], np.cos(np.pi * fr["FringeNumber"]) ** 2, atol=1e-12) and
         fr["FringeNumber"].max() > 10,
         "interferogram: F = OPD / lambda (%.1f fringes), I = cos^2(pi F)" % fr["FringeNumber"].max())

# A general axis: the two-layer cylinder's meridian mesh placed in the plane of the axis
# through O along A (r along E, A . E = 0) is imaged exactly, its chords computed in the
# axis frame.
O = np.array([0.5, 0.2, -0.1])
A = np.array([0.0, 0.6, 0.8])
E = np.array([1.0, 0.0, 0.0])
F3 = np.cross(A, E)
placed = O + np.outer(pts_all[:, 0], A) + np.outer(pts_all[:, 1], E)
moved = ft.producer(unstructured(placed, cells, {}, {"Density": rho_cells}))
for direction in ([0.3, -0.8, 0.6], [1.0, 0.2, 0.1]):
    img = image(moved, ("CELLS", "Density"), ViewDirection=direction, AxisOrigin=list(O),
                AxisDirection=list(A * 2.5), ImageSize=[1.6, 1.6], UseInputCenter=1,
                Resolution=[61, 61])
    d, u, v = ft.view_basis(direction, UP)
    c = np.asarray(img.field["ImageCenter"], float)
    p = c[None, None, :] + img.S[..., None] * u + img.T[..., None] * v
    frame = np.stack([A, E, F3])
    pf, df = (p - O) @ frame.T, frame @ d
    expected = K * ((D1 - D2) * cylinder_chord(pf, df, R1, X0, X1) +
                    D2 * cylinder_chord(pf, df, R2, X0, X1))
    err = float(np.abs(img["OpticalPathDifference"] - expected).max() / expected.max())
    ft.check(err < EXACT and np.allclose(img.field["AxisDirection"], A),
             "axis through %s along %s, view %s: exact to %.1e of the maximum"
             % (list(O), list(A), direction, err))
# Points across the axis by less than the tolerance (1e-6 of the size) lie on it.
near = pts_in.copy()
near[near[:, 1] == 0.0, 1] = -1e-8
img_near = image(ft.producer(unstructured(near, [(VTK_QUAD, q) for q in quads_in],
                                          {"Density": np.full(len(near), 1.0 + D1)})),
                 ViewDirection=VIEWS["oblique"])
img_on = image(ft.producer(unstructured(pts_in, [(VTK_QUAD, q) for q in quads_in],
                                        {"Density": np.full(len(pts_in), 1.0 + D1)})),
               ViewDirection=VIEWS["oblique"])
diff = float(np.abs(img_near["OpticalPathDifference"] - img_on["OpticalPathDifference"]).max())
ft.check(diff == 0.0, "points 1e-8 across the axis are taken on it (max diff %.1e)" % diff)

# Supersampling k: the k x k rays of a pixel are those of the k-times finer image, averaged.
fine = image(one, ViewDirection=VIEWS["oblique"], Resolution=[2 * 33, 2 * 33])
coarse = image(one, ViewDirection=VIEWS["oblique"], Resolution=[33, 33], Supersampling=2)
blocks4 = fine["OpticalPathDifference"].reshape(33, 2, 33, 2).mean(axis=(1, 3))
diff = float(np.abs(coarse["OpticalPathDifference"] - blocks4).max() / blocks4.max())
ft.check(diff < EXACT, "Supersampling 2 averages the rays of the 2x finer image (%.1e)" % diff)
# Physical schlieren: I = clamp(1 + f eps_theta / a, 0, h / a), vertical knife edge.
sp = image(one, ViewDirection=VIEWS["side"], OpticalMode="Schlieren", IntensityScale="Physical",
           FocalLength=2.0, CutoffHeight=1e-3, SourceImageHeight=2e-3, GladstoneDaleConstant=K * 20)
expected_i = np.clip(1 + 2.0 * sp["Deflection"][..., 0] / 1e-3, 0, 2.0)
ft.check(np.allclose(sp["Intensity"], expected_i, rtol=0, atol=1e-12) and
         expected_i.min() < 0.9 and expected_i.max() > 1.1,
         "physical schlieren: I = clamp(1 + f eps_s / a, 0, h / a) (range %.2f .. %.2f)"
         % (expected_i.min(), expected_i.max()))

# Repeated updates of one filter (a new view, a new mode) give the fresh filter's images.
ps.SetActiveSource(one)
rep = ps.ComputationalFlowImaging(Input=one, DensityArray=["POINTS", "Density"],
                                  SceneModel="Axisymmetric", OpticalMode="Optical Path Difference",
                                  ReferenceDensity=1.0, ImageSize=[1.6, 1.6], UseInputCenter=0,
                                  ImageCenter=[0, 0, 0], Resolution=[RES, RES],
                                  DerivativeMethod="Image Space")
ft.Image(rep)
rep.ViewDirection = VIEWS["oblique"]
again = ft.Image(rep)["OpticalPathDifference"]
rep.OpticalMode = "Schlieren"
again_s = ft.Image(rep)["Deflection"]
ps.Delete(rep)
fresh_s = image(one, ViewDirection=VIEWS["oblique"], OpticalMode="Schlieren")["Deflection"]
ft.check(np.array_equal(again, ref["OpticalPathDifference"]) and np.array_equal(again_s, fresh_s),
         "repeated updates of one filter (new view, new mode) equal fresh filters' images")

# Threads: the image is bitwise the same on 1 and 2 threads (the filter reads
# VTK_SMP_MAX_THREADS at every update).
threads, previous = {}, os.environ.get("VTK_SMP_MAX_THREADS")
for count in ("1", "2"):
    os.environ["VTK_SMP_MAX_THREADS"] = count
    threads[count] = image(one, ViewDirection=VIEWS["steep"])["OpticalPathDifference"]
if previous is None:
    os.environ.pop("VTK_SMP_MAX_THREADS")
else:
    os.environ["VTK_SMP_MAX_THREADS"] = previous
ft.check(np.array_equal(threads["1"], threads["2"]) and threads["1"].max() > 0,
         "1 and 2 threads give the same image, bit for bit")

# 6. Refusals, each with an empty image; the same filter images again once set right.
cube = ps.FlowImagingPhantom(GridType="Image Data", Dimensions=[6, 6, 6])
refused(cube, "3-D cells")
full = ps.FlowImagingPhantom(GridType="Planar Quads", Dimensions=[9, 9, 2])
f = refused(full, "reaches across the axis")
ps.Delete(f)
bent_pts = pts_in.copy()
bent_pts[:, 2] = 0.01 * np.sin(7 * bent_pts[:, 0])
bent = ft.producer(unstructured(bent_pts, [(VTK_QUAD, q) for q in quads_in],
                                {"Density": np.full(len(pts_in), 1.5)}))
refused(bent, "is not planar")
f = refused(one, "parallel to the axis", ViewDirection=[1, 0, 0])
f.ViewDirection = [0, 0, -1]
out, messages = ft.run_capturing(f)
ft.check(out.GetNumberOfPoints() == 16 * 16, "after the refusal, the same filter images again "
         "with a view across the axis (%d points)" % out.GetNumberOfPoints())
ps.Delete(f)
refused(one, "does not lie in the input's plane", AxisDirection=[0, 0, 1], ViewDirection=[0, 1, -1])
refused(one, "does not lie in the input's plane", AxisOrigin=[0, 0, 0.3])
refused(one, "does not lie in the input's plane", AxisDirection=[1, 0, 0.2])
f = refused(one, "'Exact'", IntegrationMethod="Fixed Step")
# DerivativeMethod 'Field Space' is taken (no longer refused; its images are checked by
# python.AxisymmetricFieldSpace): the filter refused above images with it, without a message.
import flowimaging  # noqa: E402  (importable once the plugin is loaded)
f.IntegrationMethod = "Exact"
for mode in ("Schlieren", "Shadowgraph"):
    f.OpticalMode = mode
    f.DerivativeMethod = "Field Space"
    out, messages = ft.run_capturing(f)
    fd = flowimaging.field_data(out)
    ft.check(out.GetNumberOfPoints() == 16 * 16 and not messages.strip() and
             fd["DerivativeMethod"] == "Field Space",
             "%s with DerivativeMethod 'Field Space': imaged (%d points), DerivativeMethod %s, "
             "messages %s" % (mode, out.GetNumberOfPoints(), fd.get("DerivativeMethod"),
                              messages.strip().splitlines()[-1:]))
ps.Delete(f)
refused(one, "'Linear'", Interpolation="Quadratic")
refused(one, "PeriodicCopies", PeriodicCopies=4)
refused(one, "SymmetryPlanes", SymmetryPlanes=[0, 0, 0, 1, 0, 0])
refused(one, "ComputeOverlapLength", ComputeOverlapLength=1)
refused(one, "AxisDirection", AxisDirection=[0, 0, 0])
ft.finish()
