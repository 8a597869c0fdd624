"""Overlapping grids counted once: the overset phantoms imaged under every OverlapRule,
held against closed forms computed here (Documentation/physics.md sections 6 and 8).
Runs serially and under `mpiexec -np 3 pvbatch --sym` (the images land on rank 0, which
checks; every rank makes the same calls, since the filter is collective).

1. Overset Boxes (a fine box inside a coarse box, both valid everywhere) with an
   off-centre Gaussian, seen along -z and obliquely: 'Finest Cell' and 'Block Order' (the
   fine box is block 0) match the closed-form OPD, deflection and Laplacian to the fine
   grid's tolerance C (h_fine / sigma)^2; 'Count All' is off by ~100% (the double count the
   rules remove). The OverlapLength of a ray along -z through the fine box is the box's
   depth, 0.9, and 0 beside it.
2. Overset Boxes (Blanked): the coarse cells inside the fine box are hidden (IBLANK 0)
   but a fringe of valid coarse cells still overlaps it: 'Finest Cell' matches the closed
   form, 'Count All' is several times worse.
3. Yin-Yang Shell with the Spherical Shell object: both rules match the polynomial closed
   form (Gauss-Legendre, exact for it); 'Count All' is off by ~30%.
4. Blocks that only share faces (the 4-block curvilinear phantom): no overlap stretches,
   and the image under 'Finest Cell' equals 'Count All''s to rounding.
Under MPI, Auto must pick Region Partition whenever overlaps are resolved or measured
across ranks, and Sum Composite otherwise.
"""
import math
import time

import numpy as np
import paraview.simple as ps

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()
import flowimaging  # noqa: E402  (the plugin's module, importable once it is loaded)

RANK, SIZE = flowimaging.rank_and_size()
ROOT = RANK == 0
TAG = "[%d rank%s]" % (SIZE, "s" if SIZE > 1 else "")
K = ft.K_AIR
AMP = 0.5
RULES = ("Finest Cell", "Block Order", "Count All")


def check(condition, message):
    if ROOT:
        ft.check(condition, "%s %s" % (TAG, message))


def render(source, **properties):
    settings = dict(ReferenceDensity=1.0, GladstoneDaleConstant=K, ImageCenter=[0, 0, 0],
                    Resolution=[128, 128])
    settings.update(properties)
    return ft.render(source, ["POINTS", "Density"], **settings)


def expected_strategy(image, resolving):
    """Auto: Region Partition when blocks on different ranks must be compared."""
    if SIZE > 1:
        want = "Region Partition" if resolving else "Sum Composite"
        check(image.field.get("ParallelStrategy") == want,
              "Auto picked %r (%s)" % (image.field.get("ParallelStrategy"), want))


# --------------------------------------------------------------------------------------
# 1-2. Fine box in a coarse box. Closed-form tolerances: the constants of
# test_closed_form.py (C_OPD 0.55, C_DEFL 2.3, C_LAP 5.0, each about twice the curvilinear
# grids' measured C) with the fine box's spacing, h = 0.9 / 32. Measured here (128^2, 33^3
# points per box): OPD 5.1e-3, deflection 2.4e-2, Laplacian 5.4e-2 (both views).
N = 33
SIGMA = 0.2
CENTER = [0.05, -0.03, 0.02]
H_FINE = 0.9 / (N - 1)
TOL = {mode: c * (H_FINE / SIGMA) ** 2 for mode, c in
       (("Optical Path Difference", 0.55), ("Schlieren", 2.3), ("Shadowgraph", 5.0))}
VIEWS = {"along -z": dict(direction=[0, 0, -1], up=[0, 1, 0]),
         "oblique": dict(direction=[0.3, -0.5, -1], up=[0, 1, 0])}


def gaussian_error(image, mode, view):
    opd, es, et, lap = ft.gaussian_fields(image, K, AMP, [SIGMA] * 3, CENTER, [0, 0, 0], **view)
    if mode == "Schlieren":
        return ft.rel_l2(image["Deflection"][..., 0], es)
    if mode == "Shadowgraph":
        return ft.rel_l2(image["LaplacianOPD"], lap)
    return ft.rel_l2(image["OpticalPathDifference"], opd)


for grid in ("Overset Boxes", "Overset Boxes (Blanked)"):
    src = ps.FlowImagingPhantom(ObjectType="Gaussian", GridType=grid, Dimensions=[N] * 3,
                                Amplitude=AMP, BackgroundDensity=1.0, Center=CENTER,
                                Width=SIGMA)
    for vname, view in VIEWS.items():
        for mode in TOL:
            errors = {}
            for rule in RULES:
                measure = mode == "Optical Path Difference"
                img = render(src, OpticalMode=mode, ImageSize=[1.6, 1.6],
                             ViewDirection=view["direction"], ViewUp=view["up"],
                             OverlapRule=rule, ComputeOverlapLength=int(measure))
                expected_strategy(img, rule != "Count All" or measure)
                if not ROOT:
                    continue
                errors[rule] = gaussian_error(img, mode, view)
                what = "%s, %s, %s, %s" % (grid, vname, mode, rule)
                check(img.field.get("OverlapRule") == rule, "%s: field data OverlapRule" % what)
                if rule != "Count All" or measure:
                    check(img.field.get("NumberOfOverlapStretches", 0) > 1000,
                          "%s: %d overlap stretches found" %
                          (what, img.field.get("NumberOfOverlapStretches", 0)))
                if rule != "Count All":
                    check(errors[rule] <= TOL[mode], "%s: rel L2 vs closed form %.3e <= %.3e"
                          % (what, errors[rule], TOL[mode]))
                if measure and vname == "along -z":
                    # The fine box [-0.45, 0.45]^3 has planar faces: a ray along -z inside
                    # its footprint runs 0.9 inside it, one outside none (pixels within
                    # 1e-3 of the footprint's edges left out).
                    s, t = img.S, img.T
                    inside = (np.abs(s) < 0.45 - 1e-3) & (np.abs(t) < 0.45 - 1e-3)
                    outside = (np.abs(s) > 0.45 + 1e-3) | (np.abs(t) > 0.45 + 1e-3)
                    length = img["OverlapLength"]
                    if grid == "Overset Boxes":
                        check(np.abs(length[inside] - 0.9).max() < 1e-9,
                              "%s: OverlapLength inside the fine box's footprint = 0.9 "
                              "(max |diff| %.2e)" % (what, np.abs(length[inside] - 0.9).max()))
                    else:
                        # Blanked: only the fringe of valid coarse cells (1.5 to 2.5 coarse
                        # spacings, 0.0625, wide) overlaps: rays through the hole's middle
                        # (more than 3 spacings inside the box) meet it above and below only.
                        middle = (np.abs(s) < 0.45 - 0.1875) & (np.abs(t) < 0.45 - 0.1875)
                        check(length[middle].min() > 0 and length[middle].max() < 0.9 - 0.1,
                              "%s: OverlapLength in the fringe only (%.3f .. %.3f < 0.8)"
                              % (what, length[middle].min(), length[middle].max()))
                    check(np.abs(length[outside]).max() == 0.0,
                          "%s: OverlapLength 0 beside the fine box" % what)
                if grid.endswith("(Blanked)") and mode == "Optical Path Difference":
                    check(img.field.get("NumberOfCellsSkipped", 0) > 0,
                          "%s: %d hidden coarse cells skipped" %
                          (what, img.field.get("NumberOfCellsSkipped", 0)))
            if not ROOT:
                continue
            what = "%s, %s, %s" % (grid, vname, mode)
            # The fine box is block 0: block order makes the same choice as finest cell.
            check(abs(errors["Block Order"] - errors["Finest Cell"]) <= 1e-9 * errors["Finest Cell"],
                  "%s: Block Order (fine box first) == Finest Cell" % what)
            if grid == "Overset Boxes":
                check(errors["Count All"] > 0.5, "%s: Count All double-counts the fine box: "
                      "rel L2 %.3f > 0.5" % (what, errors["Count All"]))
            elif mode == "Optical Path Difference":
                # The fringe only: measured 4 to 5 times the resolved error.
                check(errors["Count All"] > 3 * errors["Finest Cell"],
                      "%s: Count All double-counts the fringe: rel L2 %.3e > 3 x %.3e"
                      % (what, errors["Count All"], errors["Finest Cell"]))
    ps.Delete(src)

# --------------------------------------------------------------------------------------
# 3. Yin-Yang shell, excess A w^2, w = 4 (ro^2 - r^2)(r^2 - ri^2) / (ro^2 - ri^2)^2 between
# the radii. Along a ray at distance b from the centre, with u = b^2 + z^2 the integrand
# is a polynomial of degree 8 in z on [zi, zo] (zi = sqrt(max(ri^2 - b^2, 0)),
# zo = sqrt(ro^2 - b^2)), so 5-point Gauss-Legendre is exact:
#   OPD = 2 K A int_zi^zo w(u)^2 dz,
#   dOPD/ds = 2 K A int_zi^zo 2 w(u) w'(u) 2 s dz   (w = 0 at both radii: no end terms),
#   w'(u) = 4 (ro^2 + ri^2 - 2u) / (ro^2 - ri^2)^2.
# Measured (72 x 24 x 12 points per patch, 128^2): OPD 8.2e-3, eps_s 9.0e-2 (second and
# first order: 1.9e-3 and 2.9e-2 at twice the points per axis); Count All 0.29 and 0.25.
RI, RO = 0.5, 1.0
YY_VIEW = dict(direction=[0.2, 0.3, -1], up=[0, 1, 0])
YY_TOL = {"Optical Path Difference": 0.015, "Schlieren": 0.13}


def shell_fields(image):
    b2 = image.S ** 2 + image.T ** 2
    zo = np.sqrt(np.clip(RO ** 2 - b2, 0.0, None))
    zi = np.sqrt(np.clip(RI ** 2 - b2, 0.0, None))
    den = (RO ** 2 - RI ** 2) ** 2
    opd = np.zeros_like(b2)
    slope = np.zeros_like(b2)
    nodes, weights = np.polynomial.legendre.leggauss(5)
    for x, wq in zip(nodes, weights):
        half = 0.5 * (zo - zi)
        u = b2 + (zi + half * (x + 1.0)) ** 2
        w = 4.0 * (RO ** 2 - u) * (u - RI ** 2) / den
        dw = 4.0 * (RO ** 2 + RI ** 2 - 2.0 * u) / den
        opd += 2.0 * K * AMP * wq * half * w ** 2
        slope += 2.0 * K * AMP * wq * half * 4.0 * w * dw
    return opd, slope * image.S


yy = ps.FlowImagingPhantom(ObjectType="Spherical Shell", GridType="Yin-Yang Shell",
                           Dimensions=[72, 24, 12], Amplitude=AMP, BackgroundDensity=1.0,
                           ShellRadii=[RI, RO])
for mode, tol in YY_TOL.items():
    errors = {}
    for rule in RULES:
        img = render(yy, OpticalMode=mode, ImageSize=[2.2, 2.2], OverlapRule=rule,
                     ViewDirection=YY_VIEW["direction"], ViewUp=YY_VIEW["up"])
        expected_strategy(img, rule != "Count All")
        if not ROOT:
            continue
        opd, eps_s = shell_fields(img)
        errors[rule] = (ft.rel_l2(img["OpticalPathDifference"], opd) if mode != "Schlieren"
                        else ft.rel_l2(img["Deflection"][..., 0], eps_s))
        if rule != "Count All":
            check(errors[rule] <= tol, "Yin-Yang, %s, %s: rel L2 vs closed form %.3e <= %.3e"
                  % (mode, rule, errors[rule], tol))
            check(img.field.get("NumberOfOverlapStretches", 0) > 1000,
                  "Yin-Yang, %s, %s: %d overlap stretches" %
                  (mode, rule, img.field.get("NumberOfOverlapStretches", 0)))
    if ROOT:
        check(errors["Count All"] > 0.2 and errors["Count All"] > 2 * errors["Finest Cell"],
              "Yin-Yang, %s: Count All double-counts the patches' overlap: rel L2 %.3f"
              % (mode, errors["Count All"]))
ps.Delete(yy)

# --------------------------------------------------------------------------------------
# 4. Blocks that share faces only (warped interfaces): nothing to resolve.
four = ps.FlowImagingPhantom(ObjectType="Gaussian", GridType="Curvilinear Multiblock",
                             Dimensions=[N] * 3, BlockDivisions=[2, 2, 1], Amplitude=AMP,
                             BackgroundDensity=1.0, Center=CENTER, Width=SIGMA)
view = VIEWS["oblique"]
images = {}
for rule in ("Finest Cell", "Count All"):
    images[rule] = render(four, OpticalMode="Shadowgraph", ImageSize=[1.6, 1.6],
                          ViewDirection=view["direction"], ViewUp=view["up"], OverlapRule=rule,
                          ComputeOverlapLength=1)
if ROOT:
    a, b = images["Finest Cell"], images["Count All"]
    check(a.field.get("NumberOfOverlapStretches") == 0 and b.field.get("NumberOfOverlapStretches") == 0,
          "face-sharing blocks: no overlap stretches (%r, %r)"
          % (a.field.get("NumberOfOverlapStretches"), b.field.get("NumberOfOverlapStretches")))
    check(np.abs(a["OverlapLength"]).max() == 0.0, "face-sharing blocks: OverlapLength 0")
    for name in ("OpticalPathDifference", "LaplacianOPD"):
        diff = np.abs(a[name] - b[name]).max() / np.abs(b[name]).max()
        check(diff <= 1e-12, "face-sharing blocks: %s under Finest Cell == Count All "
              "(max |diff| / max %.2e)" % (name, diff))
ps.Delete(four)

if ROOT:
    ft.say("%s wall time %.1f s" % (TAG, time.perf_counter() - T_START))
    ft.finish()
