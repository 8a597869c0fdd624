"""Numerical stability at the extremes, through the filter as users drive it.

1. The phantom far from the origin (translated by 1e6 along each axis) and at tiny and
   huge scales (x 1e-6, x 1e6): the same images (OPD scales with length, deflections do
   not, Laplacians scale with 1/length), on every phantom grid kind, in every mode, with
   the linear and the quadratic interpolant.
2. Density ratio 1e6 along one ray: a dense core (1) in a near-vacuum background (1e-6),
   and a 1e-6 excess over a dense background (cancellation in n - n0).
3. Cells over six decades of size: a boundary-layer grid whose z spacing grows
   geometrically from 1e-6 at a wall to 0.1, as vtkRectilinearGrid and as a sheared
   vtkStructuredGrid, against closed forms of a linear + quadratic field (OPD, field-space
   deflections and Laplacian), with views across the layers, along them (rows of pixels
   inside the 1e-6 cells) and oblique.
4. Degenerate cells through the filter: a whole left-handed (mirrored) block, structured
   and unstructured; hexahedra with strongly non-planar faces; a collapsed layer (the
   mirrored blocks and the collapsed layer also with the quadratic interpolant).
5. Rays exactly along grid lines, faces, edges and vertices (pixel centres on the grid
   lines and cell mid-lines of image data) against the view rotated by 1e-9 rad.

Each tolerance is derived where it is checked; the measured figure is printed beside it.
"""
import math
import time

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import (VTK_HEXAHEDRON, vtkCellArray, vtkImageData,
                                           vtkRectilinearGrid, vtkStructuredGrid,
                                           vtkUnstructuredGrid)

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()

K = ft.K_AIR
EPS = np.finfo(float).eps
AMP, SIGMA = 0.5, 0.3
CENTER = np.array([0.1, -0.05, 0.02])
C_OPD, C_DEFL, C_LAP = 0.55, 2.3, 5.0   # test_closed_form.py's constants (2 x measured)
MODES = {"Optical Path Difference": ["OpticalPathDifference"],
         "Schlieren": ["OpticalPathDifference", "Deflection"],
         "Shadowgraph": ["OpticalPathDifference", "LaplacianOPD"]}


def run(source, density="Density", **kw):
    props = dict(DensityArray=["POINTS", density], ReferenceDensity=0.0,
                 GladstoneDaleConstant=K, UseInputCenter=0, ImageCenter=[0, 0, 0],
                 DerivativeMethod="Field Space")
    props.update(kw)
    f = ps.ComputationalFlowImaging(Input=source, **props)
    f.UpdatePipeline()
    result = ft.Image(f)
    ps.Delete(f)
    return result


def max_rel(got, expected):
    scale = float(np.abs(expected).max())
    return float(np.abs(got - expected).max()) / scale if scale > 0 else float(np.abs(got).max())


def all_finite(img):
    return all(np.isfinite(a).all() for a in img.arrays.values())


def point_array(grid, name, values):
    a = numpy_to_vtk(np.ascontiguousarray(values, dtype=float), deep=1)
    a.SetName(name)
    grid.GetPointData().AddArray(a)


# ---------------------------------------------------------------------------------------
# 1. Far from the origin; tiny and huge scales (the phantom, every grid kind and mode).
#    Translation: world coordinates near 1e6 carry half an ulp, 5.8e-11, of rounding, so
#    view coordinates (x - c).u move by <~ 3e-10, i.e. 1e-8 of the grid spacing 1/16:
#    OPD and its field-space derivatives (differences of coordinates, one or two levels)
#    change by ~1e-8 relative at most: the goal of 1e-6 holds with room.
#    Scales: every length (Bounds, Center, Width, ImageSize) times a; each scaled number
#    carries one relative rounding, so images scale exactly to a few eps: the goal of
#    1e-9 (OPD x a, deflection x 1, Laplacian x 1/a).
N1 = 33
SHIFT = np.array([1e6, 1e6, 1e6])


def phantom(grid, offset=np.zeros(3), scale=1.0, n=N1, **kw):
    lo, hi = scale * -1.0 + offset, scale * 1.0 + offset
    props = dict(ObjectType="Gaussian", GridType=grid, Dimensions=[n] * 3,
                 BlockDivisions=[2, 2, 1], WarpAmplitude=0.08, Amplitude=AMP,
                 BackgroundDensity=1.0, Center=list(scale * CENTER + offset), Width=scale * SIGMA,
                 Bounds=[lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]])
    props.update(kw)
    src = ps.FlowImagingPhantom(**props)
    src.UpdatePipeline()
    return src


def phantom_images(grid, offset=np.zeros(3), scale=1.0, interpolation="Linear"):
    src = phantom(grid, offset, scale)
    out = {}
    for mode in MODES:
        out[mode] = run(src, OpticalMode=mode, ReferenceDensity=1.0,
                        ImageSize=[1.6 * scale, 1.6 * scale], ImageCenter=list(offset),
                        Resolution=[64, 64], Interpolation=interpolation)
    ps.Delete(src)
    return out


worst_shift, worst_scale = 0.0, 0.0
for grid, interpolation in [(g, i) for i in ("Linear", "Quadratic") for g in
                            ["Image Data", "Curvilinear Multiblock", "Unstructured Tetrahedra"]]:
    base = phantom_images(grid, interpolation=interpolation)
    opd = ft.gaussian_fields(base["Optical Path Difference"], K, AMP, [SIGMA] * 3, CENTER,
                             [0, 0, 0], [0, 0, -1], [0, 1, 0])[0]
    e = ft.rel_l2(base["Optical Path Difference"]["OpticalPathDifference"], opd)
    ft.check(e <= C_OPD * (2.0 / (N1 - 1) / SIGMA) ** 2,
             "[%s, %s] baseline OPD vs closed form: rel L2 %.2e" % (grid, interpolation, e))
    variants = [("translated by 1e6", SHIFT, 1.0, 1e-6)]
    variants += [("scaled by %g" % a, np.zeros(3), a, 1e-9) for a in (1e-6, 1e6)]
    for name, offset, a, tol in variants:
        other = phantom_images(grid, offset, a, interpolation)
        for mode, arrays in MODES.items():
            for array in arrays:
                # OPD ~ length; deflection dimensionless; Laplacian ~ 1/length.
                power = {"OpticalPathDifference": 1, "Deflection": 0, "LaplacianOPD": -1}[array]
                got = other[mode][array] / a ** power
                ok = all_finite(other[mode])
                e = max_rel(got, base[mode][array])
                if a == 1.0:
                    worst_shift = max(worst_shift, e)
                else:
                    worst_scale = max(worst_scale, e)
                diff = np.abs(got - base[mode][array])
                diff = diff.reshape(diff.shape[0], diff.shape[1], -1).max(axis=2)
                j, i = np.unravel_index(diff.argmax(), diff.shape)
                bad = int((diff > tol * np.abs(base[mode][array]).max()).sum())
                message = ("[%s, %s] %s, %s %s: max |diff| / max %.2e <= %.0e (%d pixels "
                           "over; worst at pixel (%d, %d), s - t = %.4f)"
                           % (grid, interpolation, name, mode, array, e, tol, bad, i, j,
                              base[mode].S[j, i] - base[mode].T[j, i]))
                ft.check(ok and e <= tol, message)
ft.say("     (measured: translation %.2e, scaling %.2e)" % (worst_shift, worst_scale))

# ---------------------------------------------------------------------------------------
# 2. Density ratio 1e6 along one ray.
# 2a. Dense core (Gaussian, amplitude 1) in a near-vacuum background 1e-6, vacuum reference
#     (rho0 = 0): OPD = K (1e-6 x 4 + A sigma sqrt(pi) exp(-r^2/sigma^2)) through [-2, 2]^3.
#     Everywhere: rel L2 <= C_OPD (h/sigma)^2 (the resolution's tolerance). Tail rays
#     (r >= 1.7, where the nearest vertex sees exp(-41) of the core) carry the background
#     alone, which is linear (constant) and integrates exactly: relative error <= 1e-10
#     (a few roundings of ~65 chords), 1e-6 x smaller than the core -- no precision is
#     lost to the dense core on the same image.
SIG2, N2, L2 = 0.25, 65, 2.0
h2 = 2 * L2 / (N2 - 1)
src = phantom("Image Data", n=N2, Amplitude=1.0, BackgroundDensity=1e-6, Width=SIG2,
              Center=[0.05, -0.03, 0.02], Bounds=[-L2, L2] * 3)
img = run(src, OpticalMode="Optical Path Difference", ImageSize=[3.9, 3.9], Resolution=[96, 96])
core = ft.gaussian_fields(img, K, 1.0, [SIG2] * 3, [0.05, -0.03, 0.02], [0, 0, 0], [0, 0, -1],
                          [0, 1, 0])[0]
expected = core + K * 1e-6 * 2 * L2
got = img["OpticalPathDifference"]
e = ft.rel_l2(got, expected)
t = C_OPD * (h2 / SIG2) ** 2
ft.check(e <= t, "density ratio 1e6 (core 1, background 1e-6): OPD rel L2 %.2e <= %.2e" % (e, t))
r = np.hypot(img.S - 0.05, img.T + 0.03)
tail = r >= 1.7
e = float(np.abs(got[tail] / expected[tail] - 1).max())
ft.check(tail.sum() > 500 and e <= 1e-10,
         "density ratio 1e6: %d background-only rays (OPD 2e-6 of the peak) relative error"
         " %.2e <= 1e-10" % (tail.sum(), e))
ps.Delete(src)

# 2b. A 1e-6 excess over a dense background (rho = 1 + 1e-6 g, rho0 = 1): n - n0 =
#     K rho - K rho0 cancels 6 digits per point (relative error ~ eps / 1e-6 = 2.2e-10), so
#     the OPD must be 1e-6 x the amplitude-1 image to <= 1e-8 (and the closed form to the
#     resolution's tolerance).
N2b = 33
hi_amp = phantom("Image Data", n=N2b, Amplitude=1.0, BackgroundDensity=1.0)
lo_amp = phantom("Image Data", n=N2b, Amplitude=1e-6, BackgroundDensity=1.0)
kw = dict(OpticalMode="Optical Path Difference", ReferenceDensity=1.0, ImageSize=[1.6, 1.6],
          Resolution=[64, 64])
a_img, b_img = run(hi_amp, **kw), run(lo_amp, **kw)
e = max_rel(b_img["OpticalPathDifference"] / 1e-6, a_img["OpticalPathDifference"])
ft.check(e <= 1e-8, "excess 1e-6 over background 1: OPD / 1e-6 vs amplitude 1: max rel %.2e"
         " <= 1e-8" % e)
closed = ft.gaussian_fields(b_img, K, 1e-6, [SIGMA] * 3, CENTER, [0, 0, 0], [0, 0, -1],
                            [0, 1, 0])[0]
e = ft.rel_l2(b_img["OpticalPathDifference"], closed)
t = C_OPD * (2.0 / (N2b - 1) / SIGMA) ** 2
ft.check(e <= t, "excess 1e-6 over background 1: OPD vs closed form rel L2 %.2e <= %.2e" % (e, t))
ps.Delete(hi_amp)
ps.Delete(lo_amp)

# ---------------------------------------------------------------------------------------
# 3. Cells over six decades: z spacing geometric from 1e-6 at the wall z = -0.5 to ~0.1
#    (110 layers, ratio r ~ 1.11), x and y uniform 0.125 over [-1, 1].
#    Field rho = A + B x + C y + Q (z - zw)^2 (linear + quadratic: line integrals exact), and
#    rho_lin = A + B x + C y + D z for oblique views. The structured variant shears x by
#    0.1 y (non-orthogonal cells; the union is the sheared box |x - 0.1 y| <= 1).
A_, B_, C_, D_, Q_ = 1.0, 0.3, -0.2, 0.7, 2.0
ZW, LAYERS = -0.5, 110
lo_r, hi_r = 1.01, 1.5
for _ in range(200):
    mid = 0.5 * (lo_r + hi_r)
    if 1e-6 * (mid ** LAYERS - 1) / (mid - 1) > 1.0:
        hi_r = mid
    else:
        lo_r = mid
RATIO = lo_r
ZS = np.concatenate([[ZW], ZW + 1e-6 * np.cumsum(RATIO ** np.arange(LAYERS))])
ZS[-1] = 0.5
HZ = np.diff(ZS)
XS = np.linspace(-1, 1, 17)
SHEAR = 0.1


def stretched(kind):
    nx, ny, nz = len(XS), len(XS), len(ZS)
    Z, Y, X = np.meshgrid(ZS, XS, XS, indexing="ij")  # point order x fastest
    if kind == "rectilinear":
        grid = vtkRectilinearGrid()
        grid.SetDimensions(nx, ny, nz)
        grid.SetXCoordinates(numpy_to_vtk(XS.copy(), deep=1))
        grid.SetYCoordinates(numpy_to_vtk(XS.copy(), deep=1))
        grid.SetZCoordinates(numpy_to_vtk(ZS.copy(), deep=1))
    else:
        X = X + SHEAR * Y
        grid = vtkStructuredGrid()
        grid.SetDimensions(nx, ny, nz)
        pts = vtkPoints()
        pts.SetData(numpy_to_vtk(np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1).copy(), deep=1))
        grid.SetPoints(pts)
    point_array(grid, "Density", (A_ + B_ * X + C_ * Y + Q_ * (Z - ZW) ** 2).ravel())
    point_array(grid, "DensityLinear", (A_ + B_ * X + C_ * Y + D_ * Z).ravel())
    return grid


def clip_length(o, d, sheared):
    """Parameter interval of o + z d inside the (sheared) box: -1 <= x - s y <= 1,
    -1 <= y <= 1, zw <= z <= 0.5 (o: (..., 3), d: (3,))."""
    s = SHEAR if sheared else 0.0
    planes = [(np.array([1.0, -s, 0.0]), -1.0, 1.0), (np.array([0.0, 1.0, 0.0]), -1.0, 1.0),
              (np.array([0.0, 0.0, 1.0]), ZW, 0.5)]
    z0 = np.full(o.shape[:-1], -np.inf)
    z1 = np.full(o.shape[:-1], np.inf)
    for n, lo, hi in planes:
        no, nd = o @ n, float(n @ d)
        if nd == 0.0:  # parallel to the slab: inside or not
            outside = (no < lo) | (no > hi)
            z0, z1 = np.where(outside, 0.0, z0), np.where(outside, 0.0, z1)
            continue
        a, b = (lo - no) / nd, (hi - no) / nd
        z0 = np.maximum(z0, np.minimum(a, b))
        z1 = np.minimum(z1, np.maximum(a, b))
    return z0, np.maximum(z1, z0)


def rays(img, center, direction, up):
    d, u, v = ft.view_basis(direction, up)
    o = np.asarray(center, float) + img.S[..., None] * u + img.T[..., None] * v
    return o, d, u, v


for kind in ("rectilinear", "sheared structured"):
    sheared = kind != "rectilinear"
    source = ft.producer(stretched(kind))
    tag = "[stretched %s, cells 1e-6 .. %.3f]" % (kind, HZ.max())

    # 3a. Across the layers (view -z): rays along z through all 110 layers.
    #     Field-space deflection of the linear part is exact (K B L, K C L); the Laplacian
    #     in (x, y) of a field linear in x, y vanishes (rounding: ~eps |rho| / h^2 of the
    #     gradient's differences on 0.125 spacing, << 1e-9 of K Q). The OPD's quadratic part
    #     is integrated by the trapezoid rule of the layer samples (the tet interpolant of a
    #     z-only field on z-layers is linear in z): exactly K Q sum h (u_k^2 + u_k+1^2)/2,
    #     within K Q sum h^3 / 6 of the continuum.
    view = dict(ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0])
    c = [0.0, 0.0, 0.0]
    out = {m: run(source, OpticalMode=m, ImageSize=[1.6, 1.6], Resolution=[48, 48], **view)
           for m in ("Schlieren", "Shadowgraph")}
    img = out["Schlieren"]
    o, d, u, v = rays(img, c, view["ViewDirection"], view["ViewUp"])
    z0, z1 = clip_length(o, d, sheared)
    L = z1 - z0
    x = o[..., 0]
    y = o[..., 1]
    uk = ZS - ZW
    trap = float(np.sum(HZ * (uk[:-1] ** 2 + uk[1:] ** 2) / 2))
    lin = K * L * (A_ + B_ * x + C_ * y)
    discrete = lin + K * Q_ * trap
    continuum = lin + K * Q_ / 3.0
    got = img["OpticalPathDifference"]
    e = max_rel(got, discrete)
    ft.check(all_finite(img) and all_finite(out["Shadowgraph"]) and e <= 1e-12,
             "%s across: OPD == K (L rho_lin + Q trapezoid): max rel %.2e <= 1e-12" % (tag, e))
    bound = K * Q_ * float(np.sum(HZ ** 3)) / 6
    e = float(np.abs(got - continuum).max())
    ft.check(e <= 1.001 * bound, "%s across: |OPD - continuum| %.3e <= K Q sum h^3/6 = %.3e"
             % (tag, e, bound))
    eps = img["Deflection"]
    e = max(max_rel(eps[..., 0], K * B_ * L), max_rel(eps[..., 1], K * C_ * L))
    ft.check(e <= 1e-9, "%s across: field-space deflection == K (B, C) L: max rel %.2e <= 1e-9"
             % (tag, e))
    lap = out["Shadowgraph"]["LaplacianOPD"]
    e = float(np.abs(lap).max()) / (K * 2 * Q_)
    ft.check(e <= 1e-9, "%s across: field-space Laplacian (linear in x, y) %.2e x K 2Q <= 1e-9"
             % (tag, e))

    # 3b. Along the layers (view +x, up z: s = -y, t = z): rows of pixels at heights inside
    #     the layers, over the whole height and inside the 1e-6 .. 3e-6 cells at the wall.
    #     Per ray (height z in layer k, u = z - zw): OPD = 2 K (A + B x_mid + C y + Q
    #     interp_k(u^2)) exactly, interp_k the linear interpolation of u^2 between the
    #     layer's planes, within 2 K Q h_k^2 / 4 of the continuum. Field-space (the
    #     integral of grad n along the ray): eps_s = -2 K C exactly; eps_t = 2 K 2Q u, the
    #     nodal gradients of u^2 carrying the stencil's error Q (h_k - h_k-1) = Q (r - 1)
    #     h_k-1 (3-point formulas at the wall and the top: <= 2.2 Q (r - 1) h): bound
    #     2K x 3 Q (r - 1) max(h_k-1, h_k, h_k+1). Laplacian 2 K 2 Q; interior nodes give
    #     Q (r + 1/r) for 2Q (relative error (r - 1)^2 / 2r = 0.56%): bound 2 x that on
    #     layers away from the end planes (k in [2, 107]); the end layers, whose nodes use
    #     one-sided stencils of one-sided gradients, are checked to be finite and within
    #     50% (measured below).
    view = dict(ViewDirection=[1, 0, 0], ViewUp=[0, 0, 1])
    for wname, cz, H, ny_ in (("whole height", 0.0, 1.0, 200), ("wall cells", ZW + 2e-6, 4e-6, 40)):
        c = [0.0, 0.0, cz]
        out = {m: run(source, OpticalMode=m, ImageSize=[1.6, H], Resolution=[16, ny_],
                      ImageCenter=c, **view) for m in ("Schlieren", "Shadowgraph")}
        img = out["Schlieren"]
        o, d, u, v = rays(img, c, view["ViewDirection"], view["ViewUp"])
        y, z = o[..., 1], o[..., 2]
        k = np.clip(np.searchsorted(ZS, z, side="right") - 1, 0, LAYERS - 1)
        uz = z - ZW
        u0, u1 = ZS[k] - ZW, ZS[k + 1] - ZW
        interp = u0 ** 2 + (u1 ** 2 - u0 ** 2) * (z - ZS[k]) / HZ[k]
        xmid = SHEAR * y if sheared else 0.0
        lin = 2 * K * (A_ + B_ * xmid + C_ * y)
        got = img["OpticalPathDifference"]
        e = max_rel(got, lin + 2 * K * Q_ * interp)
        sub = "%s along (%s, rows %.1e apart)" % (tag, wname, H / ny_)
        ft.check(all_finite(img) and all_finite(out["Shadowgraph"]) and e <= 1e-12,
                 "%s: OPD == 2K (rho_lin + Q interp(u^2)): max rel %.2e <= 1e-12" % (sub, e))
        # Interpolation error of u^2 in layer k: (z - z_k)(z_k+1 - z) <= h_k^2 / 4, plus the
        # rounding of the OPD itself (~16 eps |OPD|), which near the wall (h = 1e-6) is
        # ~1e-3 of that bound.
        bound = 2 * K * Q_ * HZ[k] ** 2 / 4 + 16 * EPS * np.abs(got)
        e = float((np.abs(got - (lin + 2 * K * Q_ * uz ** 2)) / bound).max())
        ft.check(e <= 1.0, "%s: |OPD - continuum| / (2 K Q h_k^2/4 + 16 eps OPD) = %.4f <= 1"
                 % (sub, e))
        eps = img["Deflection"]
        e = max_rel(eps[..., 0], np.full_like(z, -2 * K * C_))
        ft.check(e <= 1e-9, "%s: eps_s == -2 K C: max rel %.2e <= 1e-9" % (sub, e))
        hk = np.maximum(HZ[k], np.maximum(HZ[np.maximum(k - 1, 0)], HZ[np.minimum(k + 1, LAYERS - 1)]))
        allowed = 2 * K * 3 * Q_ * (RATIO - 1) * hk
        e = float((np.abs(eps[..., 1] - 2 * K * 2 * Q_ * uz) / allowed).max())
        rel = float((np.abs(eps[..., 1] - 2 * K * 2 * Q_ * uz) / (2 * K * 2 * Q_ * uz)).max())
        ft.check(e <= 1.0, "%s: |eps_t - 4 K Q u| / (6 K Q (r-1) h) = %.3f <= 1 (max rel %.2e)"
                 % (sub, e, rel))
        lap = out["Shadowgraph"]["LaplacianOPD"]
        rel = np.abs(lap / (2 * K * 2 * Q_) - 1)
        inner = (k >= 2) & (k <= LAYERS - 3)
        allowed = 2 * (RATIO - 1) ** 2 / (2 * RATIO)
        if inner.any():
            e = float(rel[inner].max())
            ft.check(e <= allowed, "%s: Laplacian rel error %.2e <= 2 (r-1)^2/2r = %.2e (inner"
                     " layers)" % (sub, e, allowed))
        if (~inner).any():
            e = float(rel[~inner].max())
            ft.check(e <= 0.5, "%s: Laplacian rel error %.2e <= 0.5 (end layers)" % (sub, e))

    # 3c. Oblique view (rays crossing thin cells at an angle), linear field rho_lin: OPD =
    #     K L rho_lin(midpoint) and field-space deflection K (grad rho . u, grad rho . v) L,
    #     exact to rounding of ~200 chords: 1e-10 relative.
    view = dict(ViewDirection=[0.3, -0.2, -1.0], ViewUp=[0.1, 1.0, 0.0])
    c = [0.02, -0.01, 0.0]
    img = run(source, density="DensityLinear", OpticalMode="Schlieren", ImageSize=[1.8, 1.8],
              Resolution=[48, 48], ImageCenter=c, **view)
    o, d, u, v = rays(img, c, view["ViewDirection"], view["ViewUp"])
    z0, z1 = clip_length(o, d, sheared)
    L = z1 - z0
    mid = o + (0.5 * (z0 + z1))[..., None] * d
    grad = np.array([B_, C_, D_])
    rho_mid = A_ + mid @ grad
    e = max_rel(img["OpticalPathDifference"], K * L * rho_mid)
    ft.check(all_finite(img) and e <= 1e-10,
             "%s oblique: OPD == K L rho_lin(mid): max rel %.2e <= 1e-10" % (tag, e))
    eps = img["Deflection"]
    e = max(max_rel(eps[..., 0], K * L * float(grad @ u)), max_rel(eps[..., 1], K * L * float(grad @ v)))
    ft.check(e <= 1e-9, "%s oblique: deflection == K L (grad . u, grad . v): max rel %.2e <= 1e-9"
             % (tag, e))
    ps.Delete(source)

# ---------------------------------------------------------------------------------------
# 4. Degenerate cells through the filter.
N4 = 25
x4 = np.linspace(-1.0, 1.0, N4)
H4 = 2.0 / (N4 - 1)


def gaussian(xyz):
    return 1.0 + AMP * np.exp(-((xyz - CENTER) ** 2).sum(axis=-1) / SIGMA ** 2)


def lattice_points(jitter=0.0, seed=0, warp=0.0):
    """N4^3 lattice over [-1, 1]^3 (x fastest), warped smoothly by `warp` (a displacement
    vanishing on the boundary) or with interior points jittered by up to `jitter` of the
    spacing per coordinate (boundary points only along their faces)."""
    Z, Y, X = np.meshgrid(x4, x4, x4, indexing="ij")
    P = np.stack([X, Y, Z], axis=-1)
    if warp:
        bump = np.cos(0.5 * np.pi * X) * np.cos(0.5 * np.pi * Y) * np.cos(0.5 * np.pi * Z)
        for c in range(3):
            P[..., c] += warp * bump * np.sin(np.pi * P[..., (c + 1) % 3] + c)
    if jitter:
        rng = np.random.default_rng(seed)
        J = rng.uniform(-jitter * H4, jitter * H4, P.shape)
        idx = np.stack(np.meshgrid(np.arange(N4), np.arange(N4), np.arange(N4), indexing="ij")[::-1], -1)
        J[(idx == 0) | (idx == N4 - 1)] = 0.0  # keep boundary coordinates on the faces
        P = P + J
    # Precondition: no hexahedron folded (positive Jacobian at all eight corners).
    Q = P
    e = [Q[:-1, :-1, 1:] - Q[:-1, :-1, :-1], Q[:-1, 1:, :-1] - Q[:-1, :-1, :-1],
         Q[1:, :-1, :-1] - Q[:-1, :-1, :-1]]
    assert (np.einsum("...i,...i", e[0], np.cross(e[1], e[2])) > 0).all(), "folded lattice"
    return P.reshape(-1, 3)


def structured(P, dims):
    grid = vtkStructuredGrid()
    grid.SetDimensions(*dims)
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(P), deep=1))
    grid.SetPoints(pts)
    point_array(grid, "Density", gaussian(P))
    return grid


def hexahedra(P, order, values):
    """Unstructured hexahedra of the N4^3 lattice, vertex order `order` (VTK's, or a
    mirrored one)."""
    n = N4
    i, j, k = np.meshgrid(np.arange(n - 1), np.arange(n - 1), np.arange(n - 1), indexing="ij")
    b = (i + n * (j + n * k)).ravel()
    corners = np.stack([b, b + 1, b + 1 + n, b + n, b + n * n, b + 1 + n * n,
                        b + 1 + n + n * n, b + n + n * n], axis=1)[:, order]
    conn = np.hstack([np.full((len(b), 1), 8), corners]).ravel().astype(np.int64)
    cells = vtkCellArray()
    cells.ImportLegacyFormat(numpy_to_vtkIdTypeArray(conn, deep=1))
    grid = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(P), deep=1))
    grid.SetPoints(pts)
    grid.SetCells(VTK_HEXAHEDRON, cells)
    point_array(grid, "Density", values)
    return grid


def images_of(grid, modes=("Optical Path Difference", "Schlieren", "Shadowgraph"), **kw):
    source = ft.producer(grid)
    props = dict(ReferenceDensity=1.0, ImageSize=[1.6, 1.6], Resolution=[64, 64])
    props.update(kw)
    out = {m: run(source, OpticalMode=m, **props) for m in modes}
    ps.Delete(source)
    return out


def compare(a, b, what, tol):
    for mode, arrays in MODES.items():
        if mode not in a:
            continue
        for array in arrays:
            e = max_rel(a[mode][array], b[mode][array])
            ft.check(all_finite(a[mode]) and e <= tol, "%s, %s %s: max |diff| / max %.2e <= %.0e"
                     % (what, mode, array, e, tol))


def against_closed(imgs, what, h=H4):
    img = imgs["Optical Path Difference"]
    opd, es, et, lap = ft.gaussian_fields(img, K, AMP, [SIGMA] * 3, CENTER, [0, 0, 0],
                                          [0, 0, -1], [0, 1, 0])
    e = ft.rel_l2(img["OpticalPathDifference"], opd)
    ft.check(e <= C_OPD * (h / SIGMA) ** 2, "%s: OPD vs closed form rel L2 %.2e <= %.2e"
             % (what, e, C_OPD * (h / SIGMA) ** 2))
    if "Schlieren" in imgs:
        e = ft.rel_l2(imgs["Schlieren"]["Deflection"][..., 0], es)
        ft.check(e <= C_DEFL * (h / SIGMA) ** 2, "%s: eps_s vs closed form rel L2 %.2e <= %.2e"
                 % (what, e, C_DEFL * (h / SIGMA) ** 2))
    if "Shadowgraph" in imgs:
        e = ft.rel_l2(imgs["Shadowgraph"]["LaplacianOPD"], lap)
        ft.check(e <= C_LAP * (h / SIGMA) ** 2, "%s: Laplacian vs closed form rel L2 %.2e <= %.2e"
                 % (what, e, C_LAP * (h / SIGMA) ** 2))


# 4a. A whole left-handed block. Reversing the i order of a warped structured grid mirrors
#     the point ordering of every cell (negative Jacobian everywhere). The cells, their
#     faces and (coordinate-based) diagonal splits are the same sets of points, and the
#     chain rule absorbs the sign of the index direction: the images must equal the
#     right-handed block's to rounding (1e-12). Likewise unstructured hexahedra listed with
#     top and bottom faces exchanged (every VTK_HEXAHEDRON inverted; least-squares
#     gradients do not see orientation).
P = lattice_points(warp=0.05)
right = images_of(structured(P, (N4, N4, N4)))
against_closed(right, "right-handed jittered structured block")
mirrored = P.reshape(N4, N4, N4, 3)[:, :, ::-1, :].reshape(-1, 3)
left = images_of(structured(mirrored, (N4, N4, N4)))
compare(left, right, "left-handed (i reversed) structured block == right-handed", 1e-12)
rho = gaussian(P)
uh_right = images_of(hexahedra(P, [0, 1, 2, 3, 4, 5, 6, 7], rho))
uh_left = images_of(hexahedra(P, [4, 5, 6, 7, 0, 1, 2, 3], rho))
compare(uh_left, uh_right, "inverted unstructured hexahedra == VTK-ordered ones", 1e-12)
against_closed(uh_right, "unstructured hexahedra (least-squares gradients)")
# The same with the quadratic interpolant (its gradients and Hermite data, too, are the
# same sets of numbers for mirrored point orders).
q_right = images_of(structured(P, (N4, N4, N4)), Interpolation="Quadratic")
q_left = images_of(structured(mirrored, (N4, N4, N4)), Interpolation="Quadratic")
compare(q_left, q_right, "quadratic: left-handed structured block == right-handed", 1e-12)
against_closed(q_right, "quadratic: right-handed jittered structured block")
q_uh_right = images_of(hexahedra(P, [0, 1, 2, 3, 4, 5, 6, 7], rho), Interpolation="Quadratic")
q_uh_left = images_of(hexahedra(P, [4, 5, 6, 7, 0, 1, 2, 3], rho), Interpolation="Quadratic")
compare(q_uh_left, q_uh_right, "quadratic: inverted unstructured hexahedra == VTK-ordered",
        1e-12)

# 4b. Strongly non-planar faces: interior points jittered by up to 0.25 of the spacing (a
#     face's corners off its mean plane by up to ~0.25 h), linear density rho = 1 + g.x. The
#     union is still the cube, and the interpolant of a linear field is exact on any
#     conforming split: OPD = K L rho(mid), field-space deflection (least squares, exact
#     for linear fields) = K L (g.u, g.v), to 1e-10; views along -z and oblique.
P = lattice_points(jitter=0.25, seed=5)
g = np.array([0.4, -0.3, 0.25])
grid = hexahedra(P, [0, 1, 2, 3, 4, 5, 6, 7], 1.0 + P @ g)
source = ft.producer(grid)
for vname, direction, up in (("along -z", [0, 0, -1], [0, 1, 0]),
                             ("oblique", [0.4, -0.3, -1.0], [0.2, 1.0, 0.1])):
    img = run(source, OpticalMode="Schlieren", ImageSize=[1.8, 1.8], Resolution=[64, 64],
              ViewDirection=direction, ViewUp=up)
    o, d, u, v = rays(img, [0, 0, 0], direction, up)
    z0 = np.full(o.shape[:-1], -np.inf)
    z1 = np.full(o.shape[:-1], np.inf)
    for axis in range(3):
        if d[axis] != 0:
            a_, b_ = (-1 - o[..., axis]) / d[axis], (1 - o[..., axis]) / d[axis]
            z0, z1 = np.maximum(z0, np.minimum(a_, b_)), np.minimum(z1, np.maximum(a_, b_))
        else:
            outside = np.abs(o[..., axis]) > 1
            z0, z1 = np.where(outside, 0, z0), np.where(outside, 0, z1)
    L = np.maximum(z1 - z0, 0)
    mid = o + (0.5 * (z0 + z1))[..., None] * d
    inside = L > 0
    e = max_rel(np.where(inside, img["OpticalPathDifference"], 0),
                np.where(inside, K * L * (1.0 + mid @ g), 0))
    ft.check(all_finite(img) and e <= 1e-10,
             "non-planar hexahedra (jitter 0.25 h), %s: OPD == K L rho(mid): max rel %.2e <= 1e-10"
             % (vname, e))
    eps = img["Deflection"]
    e = max(max_rel(eps[..., 0], K * L * float(g @ u)), max_rel(eps[..., 1], K * L * float(g @ v)))
    ft.check(e <= 1e-9, "non-planar hexahedra, %s: deflection == K L (g.u, g.v): max rel %.2e"
             " <= 1e-9" % (vname, e))
ps.Delete(source)

# 4c. A collapsed layer (the k = 12 plane doubled: a layer of zero-volume cells) in a
#     structured block: the OPD is the same as without it (1e-12); the field-space
#     derivatives see one-sided differences at the doubled plane (first order there) and
#     must stay finite and within the closed-form tolerances.
P = lattice_points(warp=0.05).reshape(N4, N4, N4, 3)
doubled = np.concatenate([P[:13], P[12:]], axis=0).reshape(-1, 3)
plain = images_of(structured(P.reshape(-1, 3), (N4, N4, N4)))
collapsed = images_of(structured(doubled, (N4, N4, N4 + 1)))
e = max_rel(collapsed["Optical Path Difference"]["OpticalPathDifference"],
            plain["Optical Path Difference"]["OpticalPathDifference"])
ft.check(e <= 1e-12, "collapsed layer: OPD == without it: max rel %.2e <= 1e-12" % e)
for mode, array in (("Schlieren", "Deflection"), ("Shadowgraph", "LaplacianOPD")):
    e = max_rel(collapsed[mode][array], plain[mode][array])
    ft.say("     (collapsed layer: %s %s differs from the plain block by %.2e of its max)"
           % (mode, array, e))
against_closed(collapsed, "collapsed layer")
# With the quadratic interpolant: the doubled plane's points have a singular Jacobian (zero
# gradient, counted and warned about), so its Hermite data differ from the plain block's;
# the images must stay finite and within the closed-form tolerances.
q_collapsed = images_of(structured(doubled, (N4, N4, N4 + 1)), Interpolation="Quadratic")
for mode, arrays in MODES.items():
    ft.check(all_finite(q_collapsed[mode]), "quadratic, collapsed layer, %s: finite" % mode)
against_closed(q_collapsed, "quadratic, collapsed layer")

# ---------------------------------------------------------------------------------------
# 5. Rays exactly along grid lines, faces, edges and vertices: image data on [-1, 1]^3
#    with spacing h = 1/16 (binary exact), a 65 x 65 image of width 65 h / 2 about the
#    origin, so pixel centres sit at s = h (i/2 - 16): even i on grid lines (x = -1 + m h),
#    odd i on cell mid-lines. Rays (even, even) run along cell edges, (even, odd) and
#    (odd, even) inside faces, (odd, odd) through the centroids and face centres where the
#    split diagonals cross. Compared with the view rotated by theta = 1e-9 rad, d =
#    (sin theta, 0, -cos theta) (and (-cos theta, sin theta, 0) for the view along -x): the
#    rotated ray at (s, t) drifts laterally by <= theta |z| <= theta over the depth
#    (z in [-1, 1]) and its length changes by O(theta^2), so a quantity Q integrated from
#    a fixed interpolant changes by <= theta max|dQ/ds|; a dropped or doubled cell would
#    change it by ~h/L ~ 3%. Tolerance 4 theta max|dQ/ds| + 1e-12 max|Q| (max|dQ/ds| from
#    the image itself; piecewise-linear kinks make the local slope differ from the
#    differenced one by < 2x). The pixels on the domain's boundary planes s, t = +-1 are
#    left out: there the rotated ray is partly outside the data.
#    5a. A linear density (every piecewise-linear interpolant is exact): the images may
#        differ only by that bound -- watertightness on grid lines, faces, edges, vertices.
#        (Its Laplacian is zero; both images carry rounding ~eps |rho| / h^2 only.)
#    5b. The Gaussian phantom: the hexahedra's quad faces are split along the diagonal from
#        their lexicographically smallest vertex in view coordinates, so on faces parallel
#        to the view the split follows the tie-break and flips under any rotation; a ray
#        lying in such a face then sees the other diagonal's interpolant. Per cell that
#        changes the integral along the face's mid-line by (h/4) |f_a - f_b + f_c - f_d|
#        (the face's twist): face rays are allowed the sum of that over their cells,
#        computed from the point values (and, for the field-space modes, from the point
#        gradients by the same second-order differences the filter uses).
N5 = 33
H5 = 2.0 / (N5 - 1)
THETA = 1e-9
x5 = -1.0 + H5 * np.arange(N5)
Z5, Y5, X5 = np.meshgrid(x5, x5, x5, indexing="ij")
G5 = np.array([0.3, -0.45, 0.2])
VIEWS5 = (("along -z", [0, 0, -1], [math.sin(THETA), 0, -math.cos(THETA)], [0, 1, 0]),
          ("along -x", [-1, 0, 0], [-math.cos(THETA), math.sin(THETA), 0], [0, 0, 1]))
kw5 = dict(ImageSize=[65 * H5 / 2] * 2, Resolution=[65, 65])


def image_data(values):
    grid = vtkImageData()
    grid.SetDimensions(N5, N5, N5)
    grid.SetOrigin(-1.0, -1.0, -1.0)
    grid.SetSpacing(H5, H5, H5)
    point_array(grid, "Density", values.ravel())
    return grid


def twist_bound(img, q, view):
    """sum over the cells along each face ray of (h/4) |twist| of the point field q[k, j, i]
    (0 for rays that do not lie in a face)."""
    # Lattice indices of the pixel centres (half-integers for mid-lines).
    fs = (img.S + 1.0) / H5
    ft_ = (img.T + 1.0) / H5
    out = np.zeros(img.S.shape)
    # Axis order of q in (s, t, depth) for the view.
    qv = np.transpose(q, (2, 1, 0)) if view == "along -z" else np.transpose(q, (1, 2, 0))
    tw = np.abs(qv[:-1, :-1, :-1] - qv[1:, :-1, :-1] + qv[1:, 1:, :-1] - qv[:-1, 1:, :-1])  # (s, t) faces
    for (j, i), a in np.ndenumerate(fs):
        b = ft_[j, i]
        ia, ib = a - np.floor(a), b - np.floor(b)
        if not (0 < a < N5 - 1 and 0 < b < N5 - 1):
            continue
        if ia == 0 and ib == 0.5:      # face s = const, spanning t: twist over (t, depth)
            m, c = int(a), int(np.floor(b))
            face = qv[m, c, :-1] - qv[m, c + 1, :-1] + qv[m, c + 1, 1:] - qv[m, c, 1:]
            out[j, i] = H5 / 4 * np.abs(face).sum()
        elif ia == 0.5 and ib == 0:    # face t = const, spanning s
            m, c = int(b), int(np.floor(a))
            face = qv[c, m, :-1] - qv[c + 1, m, :-1] + qv[c + 1, m, 1:] - qv[c, m, 1:]
            out[j, i] = H5 / 4 * np.abs(face).sum()
    return out


def integrands(rho, view):
    """Point fields the filter integrates for each array: K (rho - 1), K grad_(s,t) rho,
    K lap_(s,t) rho, by np.gradient (central inside, second-order one-sided at the ends:
    the filter's structured differences)."""
    gz, gy, gx = np.gradient(rho, H5, edge_order=2)
    g = np.stack([gx, gy, gz], axis=-1)
    _, u, v = ft.view_basis(*view)
    gs, gt = g @ u, g @ v
    def second(f, axis_vec):
        hz, hy, hx = np.gradient(f, H5, edge_order=2)
        return np.stack([hx, hy, hz], axis=-1) @ axis_vec
    lap = second(gs, u) + second(gt, v)
    return {"OpticalPathDifference": [K * (rho - 1.0)], "Deflection": [K * gs, K * gt],
            "LaplacianOPD": [K * lap]}


worst = {}
for part, rho in (("5a linear", 1.0 + G5[0] * X5 + G5[1] * Y5 + G5[2] * Z5),
                  ("5b Gaussian", 1.0 + AMP * np.exp(-((X5 - CENTER[0]) ** 2 + (Y5 - CENTER[1]) ** 2
                                                       + (Z5 - CENTER[2]) ** 2) / SIGMA ** 2))):
    source = ft.producer(image_data(rho))
    worst[part] = 0.0
    for vname, d0, d1, up in VIEWS5:
        fields = integrands(rho, (d0, up)) if part.startswith("5b") else None
        for mode, arrays in MODES.items():
            a = run(source, OpticalMode=mode, ReferenceDensity=1.0, ViewDirection=d0, ViewUp=up, **kw5)
            b = run(source, OpticalMode=mode, ReferenceDensity=1.0, ViewDirection=d1, ViewUp=up, **kw5)
            if mode == "Optical Path Difference" and vname == "along -z" and part.startswith("5a"):
                lines = -1.0 + H5 * np.arange(N5)
                ft.check(np.array_equal(a.S[0, ::2], lines) and np.array_equal(a.T[::2, 0], lines),
                         "pixel centres of even columns and rows lie exactly on the grid lines")
            inner = (np.abs(a.S) < 1 - H5 / 4) & (np.abs(a.T) < 1 - H5 / 4)
            for array in arrays:
                qa, qb = a[array], b[array]
                n = qa.shape[-1] if qa.ndim == 3 else 1
                for c in range(n):
                    x0 = qa[..., c] if qa.ndim == 3 else qa
                    x1 = qb[..., c] if qb.ndim == 3 else qb
                    slope = float(np.abs(np.gradient(x0, H5 / 2, axis=1)).max())
                    tol = 4 * THETA * slope + 1e-12 * float(np.abs(x0).max())
                    if array == "LaplacianOPD":
                        # Second differences of O(|rho|) values on spacing h carry
                        # ~eps |rho| / h^2 of rounding, integrated over the depth 2.
                        tol += 64 * EPS * K * float(np.abs(rho).max()) * 2 / H5 ** 2
                    if fields is not None:
                        tol = tol + 1.01 * twist_bound(a, fields[array][c], vname)
                    diff = np.abs(x1 - x0)
                    ratio = float((diff / tol)[inner].max())
                    worst[part] = max(worst[part], ratio)
                    rel = float(diff[inner].max() / np.abs(x0).max())
                    ft.check(all_finite(b) and ratio <= 1.0,
                             "%s, grid-line rays %s, %s %s[%d]: max |rotated - exact| / tolerance"
                             " %.3f <= 1 (max |diff| / max %.1e)" % (part, vname, mode, array, c, ratio, rel))
    ps.Delete(source)
ft.say("     (grid-line rays: worst difference / tolerance %s)"
       % ", ".join("%s %.3f" % kv for kv in worst.items()))

ft.say("wall time %.1f s" % (time.perf_counter() - T_START))
ft.finish()
