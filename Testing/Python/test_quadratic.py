"""Interpolation 'Quadratic' (Documentation/physics.md section 5): exact for quadratic fields,
faster convergence on smooth ones, no overshoot at shocks.

1. Polynomial density rho = rho0 + q(x) + p(x), q = a + b.x + x^T C x, p = g (w.x)^3
   (rho0 = 8 keeps rho positive, as the limiter's shock sensor expects), on image data,
   on a rotated structured grid split into two blocks (gradients across the interface
   through ghost layers) and, tetrahedralised, as unstructured cells, viewed along -z and
   obliquely. The OPD of the quadratic q alone (p = 0); the deflection and the Laplacian,
   which the linear interpolant already gets exactly for a quadratic density, of q + p.
   Closed forms along x = x0 + z d over the chord [z0, z1] of the (rotated) box, with
   w.x = alpha + beta z:
     OPD = K int q dz,   eps_s = K int [(b + 2 C x).u + 3 g (w.x)^2 (w.u)] dz,
     lap OPD = K int [2 (u^T C u + v^T C v) + 6 g (w.x) ((w.u)^2 + (w.v)^2)] dz.
   Structured grids: fourth-order differences are exact for these fields, and the
   quadratic interpolant for quadratic quantities, so the image is the closed form to
   rounding (1e-10 of the max); 'Linear' errs by its interpolation and difference errors
   (checked to be > 1e-5, so the comparison can fail). Unstructured cells: the
   least-squares gradients are exact for linear fields only, so the OPD is checked against
   the closed form to 1e-3 and against 'Linear' (at least 2x smaller error).
2. The Gaussian phantom (curvilinear multiblock, warped) at 24, 36 and 54 points per
   axis, 128^2: every mode's relative L2 error against the closed form; 'Quadratic'
   beats 'Linear' at every size, by at least 3x at 54 points, and converges faster (the
   order fitted over the three sizes is above 2.5 for 'Quadratic', about 2 for 'Linear').
3. A planar oblique shock: rho = 1 upstream, 3 downstream of the plane n.x = c (n at 25
   degrees in the xy plane), point values of the step on image data, view along z (in the
   shock plane). Every pixel's OPD stays within [0, J] (J = K 2 Lz, the jump) to 1e-3 J (no
   overshoot, no ringing), and pixels more than 3 cells from the shock's line equal their
   plateau to 1e-3 J; the quadratic schlieren and shadowgraph stay within the linear ones'
   range (to 1e-3 of it) and vanish on the plateaus beyond 6 cells.
4. The Hypersonic Sphere phantom (bow shock, Rankine-Hugoniot jumps): where the linear
   OPD is 0 (free stream, rho = rho0), the quadratic OPD is 0 to 1e-3 of the image's
   range, and the quadratic image stays within the linear image's range widened by 1e-3
   of it.
5. Cell data: 'Quadratic' changes nothing (bit for bit) and says so; the field data
   records the interpolation used.
6. A half model (the phantom's Gaussian on image data, cut at its centre plane x = 0) with
   its symmetry plane equals the whole model in every mode to 1e-12: the mirrored ghost
   layers give the fourth-order derivatives at the plane the whole grid's neighbours.
"""
import math
import time

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkMultiBlockDataSet

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()

K = 2.26e-4
RHO0 = 8.0
QA = 0.4
QB = np.array([0.3, -0.7, 0.45])
PG = 0.2
PW = np.array([0.6, -0.5, 0.62])
QC = np.array([[0.8, -0.3, 0.25], [-0.3, -0.5, 0.6], [0.25, 0.6, 0.35]])
LO = np.array([-1.0, -0.8, -0.6])
HI = np.array([1.1, 0.9, 0.7])
DIMS = (22, 19, 15)
# A rotation of the box for the structured grid (world = R local).
_a, _b = 0.4, -0.3
ROT = (np.array([[math.cos(_a), -math.sin(_a), 0], [math.sin(_a), math.cos(_a), 0], [0, 0, 1]])
       @ np.array([[1, 0, 0], [0, math.cos(_b), -math.sin(_b)], [0, math.sin(_b), math.cos(_b)]]))
VIEWS = [("-z", [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
         ("oblique", [1.0, -0.6, -1.3], [0.2, 1.0, 0.0])]


def q_of(x, cubic=False):
    q = QA + x @ QB + np.einsum("...i,ij,...j->...", x, QC, x)
    return q + PG * (x @ PW) ** 3 if cubic else q


def lattice():
    axes = [np.linspace(LO[c], HI[c], DIMS[c]) for c in range(3)]
    z, y, x = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return np.stack([x, y, z], axis=-1)  # (nk, nj, ni, 3), local coordinates


def image_data(cubic):
    img = vtkImageData()
    img.SetDimensions(*DIMS)
    img.SetOrigin(*LO)
    img.SetSpacing(*((HI - LO) / (np.array(DIMS) - 1)))
    rho = numpy_to_vtk(np.ascontiguousarray((RHO0 + q_of(lattice(), cubic)).ravel()), deep=1)
    rho.SetName("Density")
    img.GetPointData().AddArray(rho)
    return img


def rotated_blocks(cubic):
    """The lattice rotated by ROT, as two structured blocks sharing the plane i = 10."""
    world = lattice() @ ROT.T
    rho = RHO0 + q_of(world, cubic)
    mb = vtkMultiBlockDataSet()
    for b, (i0, i1) in enumerate(((0, 11), (10, DIMS[0]))):
        mb.SetBlock(b, ft.structured_grid(world[:, :, i0:i1].copy(), {"Density": rho[:, :, i0:i1].copy()}))
    return mb


def chords(img, rotation, direction, up):
    """Chord [z0, z1] of every pixel's ray through the box LO..HI seen through `rotation`
    (slab method in the box's frame), and the rays' origins (world)."""
    d, u, v = ft.view_basis(direction, up)
    x0 = img.S[..., None] * u + img.T[..., None] * v  # image centre at the origin
    lo_, ld = x0 @ rotation, d @ rotation  # in the box's frame
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (LO - lo_) / ld
        b = (HI - lo_) / ld
    z0 = np.nanmax(np.where(np.isfinite(a), np.minimum(a, b), -np.inf), axis=-1)
    z1 = np.nanmin(np.where(np.isfinite(a), np.maximum(a, b), np.inf), axis=-1)
    inside = (z1 > z0) & np.all(np.where(ld == 0, (lo_ >= LO) & (lo_ <= HI), True), axis=-1)
    return x0, d, u, v, np.where(inside, z0, 0.0), np.where(inside, z1, 0.0)


def closed_forms(img, rotation, direction, up):
    """The OPD of q, the deflection and Laplacian of q + p (see the docstring)."""
    x0, d, u, v, z0, z1 = chords(img, rotation, direction, up)
    L = z1 - z0
    z2, z3 = (z1 ** 2 - z0 ** 2) / 2, (z1 ** 3 - z0 ** 3) / 3
    g0 = QB + 2.0 * x0 @ QC  # gradient of q at x0
    opd = K * (q_of(x0) * L + (g0 @ d) * z2 + (d @ QC @ d) * z3)
    alpha, beta, wu, wv = x0 @ PW, PW @ d, PW @ u, PW @ v
    eps_s = K * ((g0 @ u) * L + 2.0 * (u @ QC @ d) * z2
                 + 3.0 * PG * wu * (alpha ** 2 * L + 2.0 * alpha * beta * z2 + beta ** 2 * z3))
    lap = K * (2.0 * (u @ QC @ u + v @ QC @ v) * L
               + 6.0 * PG * (wu ** 2 + wv ** 2) * (alpha * L + beta * z2))
    return {"OpticalPathDifference": opd, "Deflection": eps_s, "LaplacianOPD": lap}


MODES = [("Optical Path Difference", "OpticalPathDifference"), ("Schlieren", "Deflection"),
         ("Shadowgraph", "LaplacianOPD")]


def render(source, mode, interpolation, direction, up, resolution=64, **extra):
    return ft.render(source, ["POINTS", "Density"], OpticalMode=mode, Interpolation=interpolation,
                     ReferenceDensity=RHO0, GladstoneDaleConstant=K, ViewDirection=direction,
                     ViewUp=up, ImageSize=[3.2, 3.2], UseInputCenter=0, ImageCenter=[0, 0, 0],
                     Resolution=[resolution, resolution], **extra)


def array_of(img, name):
    a = img[name]
    return a[..., 0] if a.ndim == 3 else a


# 1. Polynomial fields.
sources = {}
for cubic in (False, True):
    sources["image data", cubic] = (ft.producer(image_data(cubic)), np.eye(3))
    sources["rotated two-block grid", cubic] = (ft.producer(rotated_blocks(cubic)), ROT)
for (label, cubic), (source, rotation) in sources.items():
    for vname, direction, up in VIEWS:
        for mode, name in MODES:
            if cubic != (mode != "Optical Path Difference"):
                continue
            errors = {}
            for interpolation in ("Linear", "Quadratic"):
                img = render(source, mode, interpolation, direction, up)
                expected = closed_forms(img, rotation, direction, up)[name]
                got = array_of(img, name)
                errors[interpolation] = float(np.abs(got - expected).max() / np.abs(expected).max())
                ft.check(img.field.get("Interpolation") == interpolation,
                         "%s, %s: field data Interpolation %s" % (label, mode,
                                                                  img.field.get("Interpolation")))
            ft.check(errors["Quadratic"] <= 1e-10 and errors["Linear"] > 1e-5,
                     "%s, %s view, %s: %s field, max error / max: Quadratic %.2e "
                     "(<= 1e-10), Linear %.2e (> 1e-5)"
                     % (label, vname, mode, "cubic" if cubic else "quadratic", errors["Quadratic"],
                        errors["Linear"]))
tets = ps.Tetrahedralize(Input=sources["image data", False][0])
for vname, direction, up in VIEWS:
    errors = {}
    for interpolation in ("Linear", "Quadratic"):
        img = render(tets, "Optical Path Difference", interpolation, direction, up)
        expected = closed_forms(img, np.eye(3), direction, up)["OpticalPathDifference"]
        errors[interpolation] = ft.rel_l2(img["OpticalPathDifference"], expected)
    ft.check(errors["Quadratic"] <= 1e-3 and 2 * errors["Quadratic"] <= errors["Linear"],
             "tetrahedralised image data, %s view, OPD rel. L2: Quadratic %.2e (<= 1e-3 and "
             "<= Linear / 2), Linear %.2e" % (vname, errors["Quadratic"], errors["Linear"]))
ps.Delete(tets)
for source, _ in sources.values():
    ps.Delete(source)

# 2. Convergence on the warped Gaussian phantom.
AMP, SIGMA, CENTER = 0.5, 0.3, [0.1, -0.05, 0.02]
SIZES = [24, 36, 54]
table = {}
for points in SIZES:
    phantom = ps.FlowImagingPhantom(GridType="Curvilinear Multiblock", Dimensions=[points] * 3,
                                    BlockDivisions=[2, 2, 1], WarpAmplitude=0.08, Amplitude=AMP,
                                    BackgroundDensity=1.0, ObjectType="Gaussian", Center=CENTER,
                                    Width=SIGMA)
    for mode, name in MODES:
        for interpolation in ("Linear", "Quadratic"):
            img = ft.render(phantom, ["POINTS", "Density"], OpticalMode=mode,
                            Interpolation=interpolation, ReferenceDensity=1.0,
                            GladstoneDaleConstant=K, ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0],
                            ImageSize=[1.6, 1.6], UseInputCenter=0, ImageCenter=[0, 0, 0],
                            Resolution=[128, 128])
            opd, es, _, lap = ft.gaussian_fields(img, K, AMP, [SIGMA] * 3, CENTER, [0, 0, 0],
                                                 [0, 0, -1], [0, 1, 0])
            expected = {"OpticalPathDifference": opd, "Deflection": es, "LaplacianOPD": lap}[name]
            table[points, mode, interpolation] = ft.rel_l2(array_of(img, name), expected)
    ps.Delete(phantom)
h = np.log(1.0 / (np.array(SIZES) - 1.0))
for mode, _ in MODES:
    orders = {}
    for interpolation in ("Linear", "Quadratic"):
        e = np.log([table[p, mode, interpolation] for p in SIZES])
        orders[interpolation] = float(np.polyfit(h, e, 1)[0])
    line = ", ".join("%d: %.2e / %.2e" % (p, table[p, mode, "Linear"], table[p, mode, "Quadratic"])
                     for p in SIZES)
    better = all(table[p, mode, "Quadratic"] < table[p, mode, "Linear"] for p in SIZES)
    ft.check(better and 3 * table[SIZES[-1], mode, "Quadratic"] <= table[SIZES[-1], mode, "Linear"]
             and orders["Quadratic"] > 2.5 and orders["Quadratic"] > orders["Linear"] + 0.4,
             "Gaussian, %s, rel. L2 Linear / Quadratic at %s points; fitted orders %.2f / %.2f"
             % (mode, line, orders["Linear"], orders["Quadratic"]))

# 3. A planar oblique shock on image data.
N_SHOCK = 41
ANGLE = math.radians(25.0)
NORMAL = np.array([math.cos(ANGLE), math.sin(ANGLE), 0.0])
C_SHOCK = 0.13
shock = vtkImageData()
shock.SetDimensions(N_SHOCK, N_SHOCK, 9)
shock.SetOrigin(-1.0, -1.0, -0.2)
spacing = 2.0 / (N_SHOCK - 1)
shock.SetSpacing(spacing, spacing, 0.05)
ii, jj, kk = np.meshgrid(np.arange(N_SHOCK), np.arange(N_SHOCK), np.arange(9), indexing="ij")
xs = np.stack([-1.0 + spacing * ii, -1.0 + spacing * jj, -0.2 + 0.05 * kk], axis=-1)
rho_shock = np.where(xs @ NORMAL < C_SHOCK, 1.0, 3.0).transpose(2, 1, 0)  # (k, j, i)
arr = numpy_to_vtk(np.ascontiguousarray(rho_shock.ravel()), deep=1)
arr.SetName("Density")
shock.GetPointData().AddArray(arr)
shock_source = ft.producer(shock)
JUMP = K * 2.0 * 0.4  # K (3 - 1) Lz
for interpolation in ("Linear", "Quadratic"):
    img = ft.render(shock_source, ["POINTS", "Density"], OpticalMode="Optical Path Difference",
                    Interpolation=interpolation, ReferenceDensity=1.0, GladstoneDaleConstant=K,
                    ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0], ImageSize=[1.9, 1.9],
                    UseInputCenter=0, ImageCenter=[0, 0, 0], Resolution=[97, 97])
    opd = img["OpticalPathDifference"]
    distance = img.S * NORMAL[0] + img.T * NORMAL[1] - C_SHOCK
    plateau = np.abs(distance) > 3 * spacing
    exact = np.where(distance < 0, 0.0, JUMP)
    over = max(float(opd.max() - JUMP), float(-opd.min())) / JUMP
    off = float(np.abs(opd - exact)[plateau].max()) / JUMP
    ft.check(over <= 1e-3 and off <= 1e-3 and plateau.sum() > 0.7 * opd.size,
             "oblique shock, %s: OPD within [0, jump] to %.1e of the jump (<= 1e-3), plateaus "
             "off by %.1e (<= 1e-3) on %d pixels" % (interpolation, over, off, plateau.sum()))
# The derivative images of the shock: the quadratic ones within the linear ones' range
# (widened by 1e-3 of it) and zero on the plateaus beyond 6 cells (their stencils' reach).
for mode, name in MODES[1:]:
    images = {}
    for interpolation in ("Linear", "Quadratic"):
        img = ft.render(shock_source, ["POINTS", "Density"], OpticalMode=mode,
                        Interpolation=interpolation, ReferenceDensity=1.0, GladstoneDaleConstant=K,
                        ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0], ImageSize=[1.9, 1.9],
                        UseInputCenter=0, ImageCenter=[0, 0, 0], Resolution=[97, 97])
        images[interpolation] = array_of(img, name)
    distance = img.S * NORMAL[0] + img.T * NORMAL[1] - C_SHOCK
    far = np.abs(distance) > 6 * spacing
    lin, quad = images["Linear"], images["Quadratic"]
    span = float(lin.max() - lin.min())
    beyond = max(float(quad.max() - lin.max()), float(lin.min() - quad.min())) / span
    plateau = float(np.abs(quad[far]).max()) / span
    ft.check(beyond <= 1e-3 and plateau <= 1e-12 and far.sum() > 0.5 * quad.size,
             "oblique shock, %s, Quadratic: beyond the linear image's range by %.1e of it "
             "(<= 1e-3); %.1e of it on %d plateau pixels (<= 1e-12)"
             % (mode, beyond, plateau, far.sum()))
ps.Delete(shock_source)

# 4. The hypersonic sphere's bow shock.
hyper = ps.FlowImagingPhantom(ObjectType="Hypersonic Sphere", GridType="Image Data",
                              Dimensions=[60, 60, 60], Width=0.8, Center=[0.15, 0.0, 0.0],
                              BackgroundDensity=0.1)
images = {}
for interpolation in ("Linear", "Quadratic"):
    images[interpolation] = ft.render(
        hyper, ["POINTS", "Density"], OpticalMode="Optical Path Difference",
        Interpolation=interpolation, ReferenceDensity=0.1, GladstoneDaleConstant=K,
        ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0], Resolution=[128, 128])["OpticalPathDifference"]
lin, quad = images["Linear"], images["Quadratic"]
span = float(lin.max() - lin.min())
free = lin == 0.0
free_err = float(np.abs(quad[free]).max()) / span
beyond = max(float(quad.max() - lin.max()), float(lin.min() - quad.min())) / span
ft.check(free.sum() > 100 and free_err <= 1e-3 and beyond <= 1e-3,
         "hypersonic sphere: quadratic OPD on %d free-stream pixels %.1e of the range (<= 1e-3); "
         "beyond the linear image's range by %.1e of it (<= 1e-3); max |Q - L| %.1e of it"
         % (free.sum(), free_err, beyond, float(np.abs(quad - lin).max()) / span))
ps.Delete(hyper)

# 5. Cell data: nothing changes.
cells = ps.PointDatatoCellData(Input=ps.FlowImagingPhantom(Dimensions=[20, 20, 20]))
got = {}
for interpolation in ("Linear", "Quadratic"):
    proxy = ps.ComputationalFlowImaging(Input=cells, DensityArray=["CELLS", "Density"],
                                        OpticalMode="Optical Path Difference",
                                        Interpolation=interpolation, Resolution=[48, 48])
    _, messages = ft.run_capturing(proxy, fetch=False)
    got[interpolation] = ft.Image(proxy)
    if interpolation == "Quadratic":
        ft.check("cell data" in messages and "'Quadratic' changes nothing" in messages,
                 "cell data with Quadratic warns: %s" % messages.strip())
    ps.Delete(proxy)
ft.check(np.array_equal(got["Linear"]["OpticalPathDifference"],
                        got["Quadratic"]["OpticalPathDifference"])
         and got["Quadratic"].field.get("Interpolation") == "Linear",
         "cell data: the same image bit for bit, field data Interpolation %s"
         % got["Quadratic"].field.get("Interpolation"))

# 6. A half model with its symmetry plane: the whole model's quadratic image (its
# fourth-order derivatives see the mirrored layers across the plane as the whole grid's).
whole = ps.FlowImagingPhantom(GridType="Image Data", ObjectType="Gaussian", Dimensions=[33] * 3,
                              Amplitude=0.5, BackgroundDensity=1.0, Center=[0.0, 0.1, -0.05],
                              Width=0.3)
half = ps.ExtractSubset(Input=whole, VOI=[16, 32, 0, 32, 0, 32])
for vname, direction, up in VIEWS:
    for mode, name in MODES:
        props = dict(OpticalMode=mode, Interpolation="Quadratic", ReferenceDensity=1.0,
                     ViewDirection=direction, ViewUp=up, Resolution=[65, 63])
        a = array_of(ft.render(whole, ["POINTS", "Density"], **props), name)
        b = array_of(ft.render(half, ["POINTS", "Density"], SymmetryPlanes=[0, 0, 0, 1, 0, 0],
                               **props), name)
        diff = float(np.abs(b - a).max() / np.abs(a).max())
        ft.check(diff <= 1e-12, "half model with a symmetry plane, %s view, %s, Quadratic: the "
                 "whole model's image (max rel. diff %.1e <= 1e-12)" % (vname, mode, diff))
ps.Delete(half)
ps.Delete(whole)

print("wall time %.1f s" % (time.perf_counter() - T_START))
ft.finish()
