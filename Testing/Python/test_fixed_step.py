"""IntegrationMethod 'Fixed Step' (Wu, Le & He's sampling at a fixed dz): against
the closed form and against the exact method on the same grid.

The fixed-step image is the trapezoid rule, on the lattice of depths z_k = k dz, of the
same piecewise-linear interpolant the exact method integrates: as dz shrinks it must
converge to the exact image (the difference falls by about 4 when dz halves: the
trapezoid rule on a piecewise-linear integrand with kinks at the cells' faces, whose
lattice positions vary from ray to ray), and for any dz its error against the closed form
must stay near the exact method's plus that quadrature error. Also: the automatic step
is half the mean cell edge and is recorded in the field data; schlieren and shadowgraph
(field-space derivatives are sampled likewise) converge too.
"""
import time

import numpy as np
import paraview.simple as ps

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()
K = ft.K_AIR
AMP, SIGMA, CENTER = 0.5, 0.3, [0.1, -0.05, 0.02]
N = 33
H = 2.0 / (N - 1)
VIEW = dict(direction=[0.3, -0.2, -1.0], up=[0.0, 1.0, 0.0])
src = ps.FlowImagingPhantom(ObjectType="Gaussian", GridType="Curvilinear Multiblock",
                            Dimensions=[N] * 3, BlockDivisions=[2, 2, 1], WarpAmplitude=0.08,
                            Amplitude=AMP, BackgroundDensity=1.0, Center=CENTER, Width=SIGMA)


def render(**properties):
    settings = dict(ReferenceDensity=1.0, GladstoneDaleConstant=K, ImageSize=[1.6, 1.6],
                    ImageCenter=[0, 0, 0], Resolution=[96, 96], ViewDirection=VIEW["direction"],
                    ViewUp=VIEW["up"])
    settings.update(properties)
    return ft.render(src, ["POINTS", "Density"], **settings)


ARRAY = {"Optical Path Difference": ("OpticalPathDifference", 0),
         "Schlieren": ("Deflection", 1), "Shadowgraph": ("LaplacianOPD", 3)}
for mode, (array, which) in ARRAY.items():
    exact = render(OpticalMode=mode)
    closed = ft.gaussian_fields(exact, K, AMP, [SIGMA] * 3, CENTER, [0, 0, 0], **VIEW)[which]
    got_exact = exact[array][..., 0] if array == "Deflection" else exact[array]
    e_exact = ft.rel_l2(got_exact, closed)
    gaps, errors = [], []
    for factor in (1.0, 0.5, 0.25):
        img = render(OpticalMode=mode, IntegrationMethod="Fixed Step", StepSize=factor * H)
        got = img[array][..., 0] if array == "Deflection" else img[array]
        gaps.append(ft.rel_l2(got, got_exact))
        errors.append(ft.rel_l2(got, closed))
        ft.check(img.field.get("IntegrationMethod") == "Fixed Step"
                 and abs(img.field.get("StepSize") - factor * H) < 1e-15,
                 "%s, dz = %g h: field data IntegrationMethod %r StepSize %r"
                 % (mode, factor, img.field.get("IntegrationMethod"), img.field.get("StepSize")))
    ft.say("%s: exact vs closed form %.3e; fixed step dz = h, h/2, h/4: vs exact %s, "
           "vs closed form %s" % (mode, e_exact, ["%.2e" % g for g in gaps],
                                  ["%.2e" % e for e in errors]))
    # Converges to the exact method: each halving of dz cuts the gap at least 2.5-fold
    # (measured ~4, second order).
    ft.check(gaps[1] < gaps[0] / 2.5 and gaps[2] < gaps[1] / 2.5,
             "%s: fixed step converges to the exact image (gaps %s)" % (mode, gaps))
    # Never better than the exact method by more than rounding of the comparison, and
    # close to it at the finest step.
    ft.check(errors[2] <= e_exact + 1.5 * gaps[2],
             "%s: fixed step at h/4 within its quadrature gap of the exact method's error "
             "(%.3e <= %.3e + 1.5 x %.3e)" % (mode, errors[2], e_exact, gaps[2]))

# Automatic step: half the mean cell edge, 0.5 (V / N)^(1/3) = 0.5 * 2 / 32.
auto = render(OpticalMode="Optical Path Difference", IntegrationMethod="Fixed Step")
ft.check(abs(auto.field.get("StepSize") - 0.5 * H) < 1e-12,
         "automatic step = half the mean cell edge: %r (expected %r)"
         % (auto.field.get("StepSize"), 0.5 * H))
ft.say("wall time %.1f s" % (time.perf_counter() - T_START))
ft.finish()
