"""Closed-form comparisons of the imaging filter (Documentation/physics.md sections 1, 4, 8).

Every mode on every phantom grid kind, the physical intensity scales, an oblique view of
the anisotropic Gaussian (with proof that mirrored or transposed answers fail), the
uniform sphere, cell data, supersampling, a species mixture, 4 blocks against 1 block, and
the output geometry of Documentation/interface.md.

Tolerances are derived from the resolution. The piecewise-linear representation of a
smooth field has a relative L2 error of C (h/sigma)^2 (h the grid spacing, sigma the
Gaussian width). The constants below are twice the largest C measured on 25^3, 33^3,
41^3 and 49^3 points (Image Data, 4-block warped Curvilinear Multiblock, Unstructured
Tetrahedra; 128^2 pixels over 1.6 x 1.6); C stayed constant within a few per cent over
that range, i.e. the errors are second order (checked below: the error ratio is ~4 when h
halves).
"""
import math
import time
import types

import numpy as np
import paraview.simple as ps

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()

K = ft.K_AIR
AMP = 0.5
SIGMA = 0.3
CENTER = [0.1, -0.05, 0.02]
DOWN = dict(direction=[0, 0, -1], up=[0, 1, 0])
GRIDS = ["Image Data", "Curvilinear Multiblock", "Unstructured Tetrahedra"]
N = 33                     # points per axis of the main runs
H = 2.0 / (N - 1)          # grid spacing over [-1, 1]

# C of tol = C (h/sigma)^2: 2 x the measured maximum (measured range in the comment).
C_OPD = 0.55        # isotropic Gaussian, OPD: 0.21 (tets) .. 0.27 (curvilinear)
C_DEFL = 2.3        # eps_s, eps_t, field space: 0.99 .. 1.15
C_LAP = 5.0         # Laplacian, field space: 2.1 .. 2.5
C_DEFL_IMG = 4.4    # eps_s, eps_t, image space (pixels 5x finer than cells): 1.4 .. 2.2
C_LAP_IMG = 5.0     # Laplacian, image space over one cell (section 3): 2.55
# Oblique view of the anisotropic Gaussian, with h / min(sigma_i):
C_OPD_ANI = 0.25    # 0.082 .. 0.124
C_DEFL_ANI = 0.8    # 0.31 .. 0.40 (worse component)
C_LAP_ANI = 2.0     # 0.81 .. 1.00
# Uniform sphere, OPD, first order in h/R (rim): 0.43 .. 0.50
C_SPHERE = 1.0
# Cell data (piecewise constant, staircase projection), OPD, first order in h/sigma:
C_CELL = 0.8       # measured 0.19 (tets) .. 0.41 (Image Data) on 25^3, 33^3, 49^3
EXACT = 1e-12       # for identities (same numbers computed two ways)


def tol2(c, h=H, sigma=SIGMA):
    return c * (h / sigma) ** 2


def phantom(grid="Image Data", n=N, **kw):
    props = dict(ObjectType="Gaussian", GridType=grid, Dimensions=[n] * 3,
                 BlockDivisions=[2, 2, 1], WarpAmplitude=0.08, Amplitude=AMP,
                 BackgroundDensity=1.0, Center=CENTER, Width=SIGMA)
    props.update(kw)
    src = ps.FlowImagingPhantom(**props)
    src.UpdatePipeline()
    return src


def image(source, **kw):
    """Run the filter with the test defaults (rho0 = 1 cancels the background, image
    1.6 x 1.6 about the origin, 128^2) overridden by kw; return the fetched Image."""
    # DensityArray explicit: paraview.simple takes array defaults from the active source.
    props = dict(DensityArray=["POINTS", "Density"],
                 ReferenceDensity=1.0, GladstoneDaleConstant=K, ImageSize=[1.6, 1.6],
                 UseInputCenter=0, ImageCenter=[0, 0, 0], Resolution=[128, 128],
                 DerivativeMethod="Field Space")
    props.update(kw)
    f = ps.ComputationalFlowImaging(Input=source, **props)
    f.UpdatePipeline()
    result = ft.Image(f)
    ps.Delete(f)
    want = "%s (%s)" % (props["DensityArray"][1], props["DensityArray"][0].lower())
    if result.field.get("DensityArray") != want:
        ft.check(False, "density array used %r, asked %r" % (result.field.get("DensityArray"), want))
    return result


def closed(img, k=K, widths=(SIGMA,) * 3, center=CENTER, image_center=(0, 0, 0), **view):
    view = view or DOWN
    return ft.gaussian_fields(img, k, AMP, list(widths), center, image_center, **view)


def max_rel(got, expected):
    return float(np.abs(got - expected).max() / np.abs(expected).max())


def check_l2(got, expected, tol, what):
    e = ft.rel_l2(got, expected)
    ft.check(e <= tol, "%s: rel L2 %.3e <= %.3e" % (what, e, tol))
    return e


def check_same(got, expected, what, tol=EXACT):
    e = max_rel(got, expected)
    ft.check(e <= tol, "%s: max |diff| / max %.2e <= %.0e" % (what, e, tol))


# ---------------------------------------------------------------------------------------
# 1. Every mode on every grid kind (off-origin Gaussian, rho0 = background = 1).
t_opd, t_defl, t_lap = tol2(C_OPD), tol2(C_DEFL), tol2(C_LAP)
WAVELENGTH = 632.8e-9
TILT = 2e-5  # 2 eps s / lambda spans ~100 fringes over the image, as does the OPD
for grid in GRIDS:
    src = phantom(grid)
    tag = "[%s, %d^3]" % (grid, N)

    img = image(src, OpticalMode="Optical Path Difference")
    opd, es, et, lap = closed(img)
    check_l2(img["OpticalPathDifference"], opd, t_opd, "OPD %s" % tag)
    check_same(img["Intensity"], img["OpticalPathDifference"], "OPD Intensity == OPD %s" % tag)

    for theta in (0.0, 90.0, 45.0):
        img = image(src, OpticalMode="Schlieren", KnifeEdgeAngle=theta)
        eps = img["Deflection"]
        if theta == 0.0:
            check_l2(eps[..., 0], es, t_defl, "schlieren eps_s %s" % tag)
            check_l2(eps[..., 1], et, t_defl, "schlieren eps_t %s" % tag)
        c, s = math.cos(math.radians(theta)), math.sin(math.radians(theta))
        check_l2(img["Intensity"], c * es + s * et, t_defl,
                 "schlieren Intensity = eps_theta, theta %g deg %s" % (theta, tag))
        check_same(img["Intensity"], c * eps[..., 0] + s * eps[..., 1],
                   "schlieren Intensity == cos th eps_s + sin th eps_t (own), theta %g %s"
                   % (theta, tag), 1e-10)

    img = image(src, OpticalMode="Shadowgraph")
    check_l2(img["LaplacianOPD"], lap, t_lap, "shadowgraph LaplacianOPD %s" % tag)
    check_same(img["Intensity"], img["LaplacianOPD"], "shadowgraph Intensity == LaplacianOPD %s"
               % tag)

    for tilt, orient in ((0.0, "Vertical"), (TILT, "Vertical"), (TILT, "Horizontal")):
        img = image(src, OpticalMode="Interferogram", FringeTilt=tilt,
                    FringeOrientation=orient, Wavelength=WAVELENGTH)
        opd = closed(img)[0]
        coord = img.S if orient == "Vertical" else img.T
        F = img["FringeNumber"]
        what = "interferogram tilt %g %s %s" % (tilt, orient, tag)
        # The reference fringes are exact, so the error relative to the OPD part is the
        # OPD's; measured against the whole F it can only be smaller.
        check_l2(F, (2 * tilt * coord + opd) / WAVELENGTH, t_opd, "FringeNumber " + what)
        check_same(F, (2 * tilt * coord + img["OpticalPathDifference"]) / WAVELENGTH,
                   "FringeNumber == (2 eps s + own OPD)/lambda " + what, 1e-10)
        d = float(np.abs(img["Intensity"] - np.cos(np.pi * F) ** 2).max())
        ft.check(d <= 1e-12, "Intensity == cos^2(pi F) %s: max |diff| %.1e <= 1e-12"
                 % (what, d))
    ps.Delete(src)

# ---------------------------------------------------------------------------------------
# 2. Second order: the OPD and deflection errors fall by ~4 when h halves (Image Data,
#    24 -> 48 cells per axis; same 128^2 image).
errs = {}
for n in (25, 49):
    src = phantom("Image Data", n)
    img = image(src, OpticalMode="Schlieren")
    opd, es, et, lap = closed(img)
    errs[n] = (ft.rel_l2(img["OpticalPathDifference"], opd),
               ft.rel_l2(img["Deflection"][..., 0], es))
    ps.Delete(src)
for i, what in enumerate(("OPD", "eps_s")):
    ratio = errs[25][i] / errs[49][i]
    ft.check(3.5 <= ratio <= 4.5, "%s error ratio h -> h/2: %.3e / %.3e = %.2f in [3.5, 4.5]"
             % (what, errs[25][i], errs[49][i], ratio))
    for n in (25, 49):
        c = errs[n][i] / (2.0 / (n - 1) / SIGMA) ** 2
        ft.check(c <= (C_OPD, C_DEFL)[i] / 1.5,
                 "%s measured C at %d^3: %.3f <= %.3f (2/3 of the tolerance constant)"
                 % (what, n, c, (C_OPD, C_DEFL)[i] / 1.5))

# ---------------------------------------------------------------------------------------
# 3. Image-space derivatives (schlieren) on the curvilinear grid, own tolerance.
src = phantom("Curvilinear Multiblock")
img = image(src, OpticalMode="Schlieren", DerivativeMethod="Image Space")
opd, es, et, lap = closed(img)
ft.check(img.field.get("DerivativeMethod") == "Image Space",
         "image-space schlieren: field data DerivativeMethod %r" % img.field.get("DerivativeMethod"))
check_l2(img["Deflection"][..., 0], es, tol2(C_DEFL_IMG), "image-space eps_s [curvilinear]")
check_l2(img["Deflection"][..., 1], et, tol2(C_DEFL_IMG), "image-space eps_t [curvilinear]")
ft.check(img.field.get("ImageDerivativeStride") == [5.0, 5.0],
         "image-space stride: the mean cell edge 2/32 over the pixel 1.6/128 = 5 rays: %r"
         % img.field.get("ImageDerivativeStride"))
# The derivative scale lever: the shadowgraph's Laplacian differenced over one cell
# (automatic) against over one pixel (ImageDerivativeScale = the pixel): with pixels 5x
# finer than the cells, pixel-wide differences see the kinks of the piecewise-linear field.
lap_cell = image(src, OpticalMode="Shadowgraph", DerivativeMethod="Image Space")
lap_pixel = image(src, OpticalMode="Shadowgraph", DerivativeMethod="Image Space",
                  ImageDerivativeScale=1.6 / 128)
e_cell = ft.rel_l2(lap_cell["LaplacianOPD"], closed(lap_cell)[3])
e_pixel = ft.rel_l2(lap_pixel["LaplacianOPD"], closed(lap_pixel)[3])
ft.say("image-space shadowgraph [curvilinear]: rel L2 %.3e over a cell, %.3e over a pixel"
       % (e_cell, e_pixel))
check_l2(lap_cell["LaplacianOPD"], closed(lap_cell)[3], tol2(C_LAP_IMG),
         "image-space lap OPD over one cell [curvilinear]")
ft.check(e_pixel > 3 * e_cell, "image-space lap OPD over one pixel is worse: %.3e > 3 x %.3e"
         % (e_pixel, e_cell))

# ---------------------------------------------------------------------------------------
# 4. Physical intensity scales (curvilinear grid).
L = 2.0
img = image(src, OpticalMode="Shadowgraph", IntensityScale="Physical", ScreenDistance=L)
lap = closed(img)[3]
# I = 1 - L lap: compare the departure from 1 (a comparison of I itself would be trivially
# close), and the identity with the filter's own Laplacian.
check_l2((1.0 - img["Intensity"]) / L, lap, t_lap, "physical shadowgraph (1 - I)/L vs lap")
check_same(img["Intensity"], 1.0 - L * img["LaplacianOPD"],
           "physical shadowgraph I == 1 - L LaplacianOPD (own)", 1e-10)

# Schlieren: f = 1, a = 5e-5, h = 1e-4; |eps| reaches 1.7e-4, so both clamps (eps < -a:
# I = 0; eps > a: I = h/a = 2) are reached.
f_, a_, h_ = 1.0, 5e-5, 1e-4
img = image(src, OpticalMode="Schlieren", IntensityScale="Physical", FocalLength=f_,
            CutoffHeight=a_, SourceImageHeight=h_)
es = closed(img)[1]
expected = np.clip(1.0 + f_ * es / a_, 0.0, h_ / a_)
got = img["Intensity"]
lo, hi = float(np.mean(got == 0.0)), float(np.mean(got == h_ / a_))
ft.check(lo > 0.02 and hi > 0.02,
         "physical schlieren reaches both clamps: %.1f%% of pixels at 0, %.1f%% at h/a"
         % (100 * lo, 100 * hi))
# clamp is 1-Lipschitz: |err(I)| <= f/a |err(eps)|; scale the deflection tolerance by
# ||f eps / a|| / ||I - 1||.
scale = float(np.linalg.norm(f_ * es / a_) / np.linalg.norm(expected - 1.0))
check_l2(got - 1.0, expected - 1.0, t_defl * scale,
         "physical schlieren I - 1 vs clamp(1 + f eps/a, 0, h/a) - 1 (tol x %.2f)" % scale)
check_same(got, np.clip(1.0 + f_ * img["Deflection"][..., 0] / a_, 0.0, h_ / a_),
           "physical schlieren I == clamp(1 + f Deflection_s / a, 0, h/a) (own)", 1e-10)
ps.Delete(src)

# ---------------------------------------------------------------------------------------
# 5. Oblique view of the anisotropic Gaussian: catches orientation and axis mistakes.
dvec = np.array([1.0, -0.6, -1.3])
OBL = dict(direction=list(dvec / np.linalg.norm(dvec)), up=[0.2, 1.0, 0.0])
WIDTHS = [0.3, 0.2, 0.15]
CA = [-0.08, 0.06, 0.05]
IC = [0.03, -0.02, 0.01]
for grid in ("Curvilinear Multiblock", "Unstructured Tetrahedra"):
    src = phantom(grid, ObjectType="Anisotropic Gaussian", Widths=WIDTHS, Center=CA)
    tag = "[oblique, anisotropic, %s]" % grid
    sig = min(WIDTHS)
    mirror, transpose = None, None
    results = {}
    for mode in ("Optical Path Difference", "Schlieren", "Shadowgraph"):
        img = image(src, OpticalMode=mode, ViewDirection=OBL["direction"], ViewUp=OBL["up"],
                    ImageCenter=IC, ImageSize=[1.2, 1.2], Resolution=[120, 120])
        fields = closed(img, widths=WIDTHS, center=CA, image_center=IC, **OBL)
        wrong = {
            "mirrored (u -> -u)": closed(types.SimpleNamespace(S=-img.S, T=img.T),
                                         widths=WIDTHS, center=CA, image_center=IC, **OBL),
            "transposed (u <-> v)": closed(types.SimpleNamespace(S=img.T, T=img.S),
                                           widths=WIDTHS, center=CA, image_center=IC, **OBL)}
        if mode == "Optical Path Difference":
            items = [("OPD", img["OpticalPathDifference"], 0, tol2(C_OPD_ANI, sigma=sig))]
        elif mode == "Schlieren":
            t = tol2(C_DEFL_ANI, sigma=sig)
            items = [("eps_s", img["Deflection"][..., 0], 1, t),
                     ("eps_t", img["Deflection"][..., 1], 2, t)]
        else:
            items = [("LaplacianOPD", img["LaplacianOPD"], 3, tol2(C_LAP_ANI, sigma=sig))]
        for name, got, idx, t in items:
            good = check_l2(got, fields[idx], t, "%s %s" % (name, tag))
            # The wrong answer must be far outside the tolerance and far worse than the
            # right one.
            for wname, wf in wrong.items():
                e = ft.rel_l2(got, wf[idx])
                bound = max(0.3, 2 * t, 4 * good)
                ft.check(e > bound, "%s vs %s closed form fails: rel L2 %.3f > %.3f"
                         " (max of 0.3, 2 x tol, 4 x right error) %s"
                         % (name, wname, e, bound, tag))
    ps.Delete(src)

# ---------------------------------------------------------------------------------------
# 6. Uniform sphere (OPD only; the rim makes the error first order in h/R).
R = 0.5
for grid in GRIDS:
    src = phantom(grid, ObjectType="Uniform Sphere", Width=R)
    img = image(src, OpticalMode="Optical Path Difference")
    expected = ft.sphere_opd(img, K, AMP, R, CENTER, [0, 0, 0], **DOWN)
    check_l2(img["OpticalPathDifference"], expected, C_SPHERE * H / R,
             "sphere OPD [%s] (tol %.1f h/R)" % (grid, C_SPHERE))
    ps.Delete(src)

# ---------------------------------------------------------------------------------------
# 7. Cell data (ParaView's PointDataToCellData): piecewise-constant density.
for grid in ("Image Data", "Unstructured Tetrahedra"):
    src = phantom(grid)
    cells = ps.PointDatatoCellData(Input=src)  # ParaView's 'Point Data to Cell Data'
    cells.UpdatePipeline()
    img = image(cells, OpticalMode="Optical Path Difference", DensityArray=["CELLS", "Density"])
    opd = closed(img)[0]
    check_l2(img["OpticalPathDifference"], opd, C_CELL * H / SIGMA,
             "cell-data OPD [%s] (tol %.2f h/sigma)" % (grid, C_CELL))
    ft.check(img.field.get("DensityArray") == "Density (cells)",
             "cell-data run used %r" % img.field.get("DensityArray"))
    img = image(cells, OpticalMode="Schlieren", DensityArray=["CELLS", "Density"],
                DerivativeMethod="Field Space")
    ft.check(img.field.get("DerivativeMethod") == "Image Space",
             "cell-data schlieren falls back: field data DerivativeMethod %r [%s]"
             % (img.field.get("DerivativeMethod"), grid))
    ps.Delete(cells)
    ps.Delete(src)

# ---------------------------------------------------------------------------------------
# 8. Supersampling: k x k sub-rays per pixel, averaged.
src = phantom("Image Data", 49)
W, NX, KS = 1.6, 16, 3
img = image(src, OpticalMode="Optical Path Difference", Supersampling=KS,
            ImageSize=[W, W], Resolution=[NX, NX])
sub = (np.arange(NX * KS) + 0.5) * W / (NX * KS) - W / 2   # s = -W/2 + (i k + a + 1/2) W/(k nx)
Tf, Sf = np.meshgrid(sub, sub, indexing="ij")
fine_closed = closed(types.SimpleNamespace(S=Sf, T=Tf))[0]
avg = fine_closed.reshape(NX, KS, NX, KS).mean(axis=(1, 3))
t = tol2(C_OPD, 2.0 / 48)
e_avg = check_l2(img["OpticalPathDifference"], avg, t,
                 "supersampled OPD (k=%d, %d^2 px) vs closed form averaged over sub-rays" % (KS, NX))
e_centre = ft.rel_l2(img["OpticalPathDifference"], closed(img)[0])
ft.check(e_centre > 3 * e_avg,
         "supersampling matters here: centre-ray closed form rel L2 %.3e > 3 x %.3e"
         % (e_centre, e_avg))
fine = image(src, OpticalMode="Optical Path Difference", ImageSize=[W, W],
             Resolution=[NX * KS, NX * KS])
check_same(img["OpticalPathDifference"],
           fine["OpticalPathDifference"].reshape(NX, KS, NX, KS).mean(axis=(1, 3)),
           "supersampled OPD == mean of the %d^2 image's rays (same sub-ray positions)" % (NX * KS),
           1e-10)
ps.Delete(src)

# ---------------------------------------------------------------------------------------
# 9. Species mixture: K = 0.25 * 1e-4 + 0.75 * 3e-4 = 2.5e-4, K0 = 2.26e-4, rho0 = 1.
src = phantom("Unstructured Tetrahedra")
y1 = ps.Calculator(Input=src, AttributeType="Point Data", ResultArrayName="Y1", Function="0.25")
y2 = ps.Calculator(Input=y1, AttributeType="Point Data", ResultArrayName="Y2", Function="0.75")
y2.UpdatePipeline()
pinfo = y2.PointData
ft.check("Y1" in pinfo.keys() and "Y2" in pinfo.keys() and "Density" in pinfo.keys(),
         "mixture input point arrays %s" % sorted(pinfo.keys()))
KMIX = 0.25 * 1e-4 + 0.75 * 3e-4
img = image(y2, OpticalMode="Optical Path Difference",
            Species=["Y1", "1e-4", "Y2", "3e-4"], GladstoneDaleConstant=K)
ft.check(img.field.get("NumberOfSpecies") == 2.0,
         "mixture: field data NumberOfSpecies %r" % img.field.get("NumberOfSpecies"))
chord = 2.0  # view along -z through [-1, 1]^3; the 1.6 x 1.6 image lies inside the footprint
expected = (KMIX - K) * 1.0 * chord + closed(img, k=KMIX)[0]
check_l2(img["OpticalPathDifference"], expected, t_opd,
         "mixture OPD vs (K - K0) chord + K Gaussian")
pure = image(src, OpticalMode="Optical Path Difference")
check_same(img["OpticalPathDifference"] - KMIX / K * pure["OpticalPathDifference"],
           np.full_like(expected, (KMIX - K) * chord),
           "mixture OPD - (K/K0) OPD(pure gas) == (K - K0) chord", 1e-9)
ps.Delete(y2)
ps.Delete(y1)
ps.Delete(src)

# ---------------------------------------------------------------------------------------
# 10. Watertight block interfaces: 4 blocks vs 1 block of the same curvilinear phantom.
for warp in (0.08, 0.0):
    four = phantom("Curvilinear Multiblock", WarpAmplitude=warp, BlockDivisions=[2, 2, 1])
    one = phantom("Curvilinear Multiblock", WarpAmplitude=warp, BlockDivisions=[1, 1, 1])
    views = [("oblique", dict(ViewDirection=OBL["direction"], ViewUp=OBL["up"]), OBL)]
    views.append(("along -z, pixel centres on grid lines", dict(
        ImageSize=[(N) * H] * 2, Resolution=[N, N]), DOWN))
    for vname, kw, view in views:
        a = image(four, OpticalMode="Optical Path Difference", **kw)
        b = image(one, OpticalMode="Optical Path Difference", **kw)
        check_same(a["OpticalPathDifference"], b["OpticalPathDifference"],
                   "4 blocks == 1 block, warp %g, %s" % (warp, vname))
        if "grid lines" in vname:
            ft.check(abs(a.S[0, 1] - (-1.0 + H)) < 1e-12 and abs(a.T[1, 0] - (-1.0 + H)) < 1e-12,
                     "pixel centres on the lattice lines: s_1 = %.15g, t_1 = %.15g"
                     % (a.S[0, 1], a.T[1, 0]))
            opd = closed(a, **view)[0]
            check_l2(a["OpticalPathDifference"], opd, t_opd,
                     "OPD on grid-line rays, warp %g" % warp)
            # A ray lying in a face counted twice (or not at all) would be off by ~100%.
            e = max_rel(a["OpticalPathDifference"], opd)
            ft.check(e <= 2 * t_opd, "OPD on grid-line rays, warp %g: max |diff| / max %.3e"
                     " <= %.3e" % (warp, e, 2 * t_opd))
            if warp == 0.0:
                # A ray along a lattice line runs along cell edges, where the interpolant is
                # linear between the point samples: its OPD is exactly the trapezoid rule of
                # the samples along z (interior rays; s, t = +-1 lie on the domain boundary).
                x = -1.0 + H * np.arange(N)
                X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
                g = AMP * np.exp(-((X - CENTER[0]) ** 2 + (Y - CENTER[1]) ** 2
                                   + (Z - CENTER[2]) ** 2) / SIGMA ** 2)
                trap = K * H * (g.sum(axis=2) - 0.5 * (g[..., 0] + g[..., -1]))  # [i, j]
                check_same(a["OpticalPathDifference"][1:-1, 1:-1], trap.T[1:-1, 1:-1],
                           "OPD on lattice-line rays == trapezoid rule of the samples, warp 0",
                           1e-10)
                o, w = a["OpticalPathDifference"], trap.T
                low = np.concatenate([o[0, :-1] / w[0, :-1], o[:-1, 0] / w[:-1, 0]])
                high = np.concatenate([o[-1] / w[-1], o[:, -1] / w[:, -1]])
                print("     (rays in the domain's boundary faces, OPD / trapezoid: s or t = -1:"
                      " %.3f .. %.3f; s or t = +1: %.3f .. %.3f -- a half-open convention)"
                      % (low.min(), low.max(), high.min(), high.max()))
    ps.Delete(four)
    ps.Delete(one)

# ---------------------------------------------------------------------------------------
# 11. Output geometry (Documentation/interface.md): non-square image, off-centre.
src = phantom("Image Data")
Wg, Hg, nx, ny = 1.6, 1.2, 96, 72
img = image(src, OpticalMode="Optical Path Difference", ImageSize=[Wg, Hg],
            Resolution=[nx, ny], ImageCenter=[0.05, -0.03, 0.0])
dims = img.data.GetDimensions()
ft.check(tuple(dims) == (nx, ny, 1), "output dimensions %s == (%d, %d, 1)" % (dims, nx, ny))
org, spc = img.data.GetOrigin(), img.data.GetSpacing()
want_org = (-Wg / 2 + Wg / (2 * nx), -Hg / 2 + Hg / (2 * ny), 0.0)
want_spc = (Wg / nx, Hg / ny, 1.0)
ft.check(np.allclose(org, want_org, rtol=0, atol=1e-14),
         "output origin %s == %s" % (org, want_org))
ft.check(np.allclose(spc, want_spc, rtol=0, atol=1e-14),
         "output spacing %s == %s" % (spc, want_spc))
check_l2(img["OpticalPathDifference"], closed(img, image_center=[0.05, -0.03, 0.0])[0], t_opd,
         "OPD of the non-square off-centre %dx%d image" % (nx, ny))
ps.Delete(src)

print("wall time %.1f s" % (time.perf_counter() - T_START))
ft.finish()
