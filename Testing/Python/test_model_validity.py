"""The filter says when its picture cannot be trusted: aliased interferogram fringes
(and supersampling reduces them), rays drifting more than a pixel (straight-ray model),
and a shadowgraph beyond its linear range. Figures are in the field data, checked
against closed-form values of a Gaussian blob."""
import math

import numpy as np
import paraview.simple as ps

import flowimaging_testing as ft

ft.load_plugin()
sigma, amplitude = 0.3, 0.5
points = 41
phantom = ps.FlowImagingPhantom(GridType="Image Data", Dimensions=[points] * 3,
                                Amplitude=amplitude, Width=sigma)
# Second-order discretisation error of the derivatives (constants of the closed-form test).
h = 2.0 / (points - 1)
deflection_tol = 2.3 * (h / sigma) ** 2
laplacian_tol = 5.0 * (h / sigma) ** 2


def image(**settings):
    ps.SetActiveSource(phantom)
    f = ps.ComputationalFlowImaging(Input=phantom, DensityArray=["POINTS", "Density"],
                                    ReferenceDensity=1.0, ImageSize=[1.6, 1.6],
                                    UseInputCenter=0, ImageCenter=[0, 0, 0], **settings)
    result = ft.Image(f)
    ps.Delete(f)
    return result


# Fringes: the OPD peak K A sigma sqrt(pi); its steepest slope is OPD_max sqrt(2/e) / sigma
# per unit length, so at 64^2 over 1.6 this K gives ~1.5 fringes per pixel (aliased), at
# 512^2 ~0.19 (resolved), and 4 x 4 sub-rays at 64^2 ~0.37 per sub-ray (resolved).
K = 5e-5
slope = K * amplitude * sigma * math.sqrt(math.pi) * math.sqrt(2 / math.e) / sigma / 632.8e-9
for nx in (64, 512):
    step = slope * 1.6 / nx  # fringes per pixel at the steepest point
    im = image(OpticalMode="Interferogram", GladstoneDaleConstant=K, Resolution=[nx, nx])
    fraction = im.field["AliasedPixelFraction"]
    if step > 0.5:
        ft.check(fraction > 0.02, "%d^2: %.2f fringes per pixel at the steepest point: %.1f%% "
                 "aliased pixels reported" % (nx, step, 100 * fraction))
    else:
        ft.check(fraction == 0, "%d^2: %.2f fringes per pixel: none aliased (%.3f)"
                 % (nx, step, fraction))
aliased = {}
for k in (1, 4):
    im = image(OpticalMode="Interferogram", GladstoneDaleConstant=K, Resolution=[64, 64],
               Supersampling=k)
    aliased[k] = im.field["AliasedPixelFraction"]
ft.check(aliased[1] > 0 and aliased[4] < 0.5 * aliased[1], "supersampling 4 reduces the aliased fraction "
         "(%.3f -> %.3f)" % (aliased[1], aliased[4]))

# Straight rays: max deflection of the blob, 2 OPD_max / (sigma sqrt(2 e)), times the
# depth of the data (2 along z).
for K, drifts in ((2.26e-4, False), (2.0, True)):
    im = image(OpticalMode="Schlieren", GladstoneDaleConstant=K, Resolution=[128, 128])
    opd_max = K * amplitude * sigma * math.sqrt(math.pi)
    expected = 2 * opd_max / (sigma * math.sqrt(2 * math.e))
    got = im.field["MaxDeflection"]
    ft.check(abs(got - expected) <= deflection_tol * expected, "K %g: max deflection %.4e "
             "(closed form %.4e, tol %.1e)" % (K, got, expected, deflection_tol))
    ft.check(abs(im.field["MaxRayDisplacement"] - 2.0 * got) <= 1e-12 * got,
             "K %g: ray drift = deflection x depth 2 (%.4e)" % (K, im.field["MaxRayDisplacement"]))
    over = im.field["RayDisplacementOverPixel"]
    ft.check((over > 1) == drifts, "K %g: drift / pixel = %.3g (%s)" % (
        K, over, "beyond the straight-ray model" if drifts else "straight rays valid"))

# Beyond the model the warning says so and points to the refracted rays.
ps.SetActiveSource(phantom)
f = ps.ComputationalFlowImaging(Input=phantom, DensityArray=["POINTS", "Density"],
                                ReferenceDensity=1.0, GladstoneDaleConstant=2.0,
                                OpticalMode="Schlieren", Resolution=[64, 64])
_, messages = ft.run_capturing(f)
ft.check("straight rays are not valid" in messages and "RayModel 'Refracted'" in messages,
         "the drift warning suggests RayModel 'Refracted'")
ps.Delete(f)

# Linear shadowgraph: |L lap OPD| peaks at the centre, L * 4 OPD_max / sigma^2.
K = 2.26e-4
for L, valid in ((1.0, True), (200.0, False)):
    im = image(OpticalMode="Shadowgraph", IntensityScale="Physical", ScreenDistance=L,
               GladstoneDaleConstant=K, Resolution=[128, 128])
    expected = L * 4 * K * amplitude * sigma * math.sqrt(math.pi) / sigma ** 2
    got = im.field["MaxShadowgraphContrast"]
    ft.check(abs(got - expected) <= laplacian_tol * expected, "L %g: max |L lap OPD| %.4f "
             "(closed form %.4f, tol %.1e)" % (L, got, expected, laplacian_tol))
    ft.check((got < 0.1) == valid, "L %g: linear shadowgraph %s" % (L, "valid" if valid else
                                                                    "invalid, reported"))
ft.finish()
