"""The schlieren cutoffs and synthetic background-oriented schlieren against closed
forms (Documentation/physics.md sections 4 and 13), for straight rays.

- Graded filter: I/I0 = 1 + 2 f eps / r while the source image lies on the ramp, the
  clamped strip integral beyond; computed here from the filter's own Deflection array
  and from the closed-form deflection of a Gaussian.
- Colour filter: the RGB of every pixel is the rainbow (hue from the direction of
  f tan eps, saturation |f tan eps| / R_f) of its deflection, with an HSV -> RGB written
  here independently; Intensity is the luminance; the legend's centre is white.
- BOS: a uniform gradient displaces the dots by -M Z_D tan(eps) pixels everywhere; the
  reference background does not depend on the flow; with no flow the distorted image is
  the reference; the pattern's mean brightness is that of its dots; the seed changes it.
"""
import colorsys
import math

import numpy as np
import paraview.simple as ps

import flowimaging_testing as ft

ft.load_plugin()

sigma, amplitude = 0.3, 0.5
gauss = ps.FlowImagingPhantom(GridType="Image Data", Dimensions=[41, 41, 41],
                              Amplitude=amplitude, Width=sigma)
common = dict(OpticalMode="Schlieren", GladstoneDaleConstant=ft.K_AIR, ReferenceDensity=1.0,
              ImageSize=[1.6, 1.6], UseInputCenter=0, ImageCenter=[0, 0, 0],
              Resolution=[48, 48], FocalLength=2.0, KnifeEdgeAngle=30.0)
theta = math.radians(30.0)

# --- Graded filter ----------------------------------------------------------------------
r, h = 4e-4, 1e-4
im = ft.render(gauss, ["POINTS", "Density"], IntensityScale="Physical",
               SchlierenCutoff="Graded Filter", GradedFilterWidth=r, SourceImageHeight=h,
               CutoffHeight=h, **common)
eps = math.cos(theta) * im["Deflection"][:, :, 0] + math.sin(theta) * im["Deflection"][:, :, 1]
delta = 2.0 * eps


def primitive(x):  # of T(x) = clamp(1/2 + x/r, 0, 1)
    return np.where(x <= -r / 2, 0.0, np.where(x >= r / 2, x, (x + r / 2) ** 2 / (2 * r)))


expected = 2.0 * (primitive(delta + h / 2) - primitive(delta - h / 2)) / h
err = float(np.abs(im["Intensity"] - expected).max())
ft.check(err < 1e-12, "graded filter: I/I0 = 2 tau(f eps) of the deflection to %.1e "
         "(range %.3f..%.3f)" % (err, expected.min(), expected.max()))
on_ramp = np.abs(delta) <= (r - h) / 2
ft.check(bool(on_ramp.any()) and float(np.abs(im["Intensity"][on_ramp] - (1 + 2 * delta[on_ramp] / r)).max()) < 1e-12,
         "graded filter: 1 + 2 f eps / r on the ramp (%d pixels)" % int(on_ramp.sum()))
opd, es, et, lap = ft.gaussian_fields(im, ft.K_AIR, amplitude, [sigma] * 3, [0, 0, 0],
                                      [0, 0, 0], [0, 0, -1], [0, 1, 0])
closed = 1 + 2 * 2.0 * (math.cos(theta) * es + math.sin(theta) * et) / r
inside = np.abs(2.0 * (math.cos(theta) * es + math.sin(theta) * et)) <= (r - h) / 2
e = ft.rel_l2(im["Intensity"][inside] - 1, closed[inside] - 1)
ft.check(e < 0.05, "graded filter against the Gaussian's closed-form deflection: %.2e" % e)


# --- Colour filter ----------------------------------------------------------------------
def rainbow(ds, dt, radius):
    hue = (math.degrees(math.atan2(dt, ds)) % 360.0) / 360.0
    sat = min(math.hypot(ds, dt) / radius, 1.0)
    return colorsys.hsv_to_rgb(hue, sat, 1.0)


radius = 3e-4
col = ft.render(gauss, ["POINTS", "Density"], SchlierenCutoff="Colour Filter",
                ColourFilterRadius=radius, **common)
rgb = col["Colour"]
worst = 0.0
for j in range(0, col.ny, 3):
    for i in range(0, col.nx, 3):
        es_, et_ = col["Deflection"][j, i]
        c = rainbow(2.0 * math.tan(es_), 2.0 * math.tan(et_), radius)
        worst = max(worst, float(np.abs(rgb[j, i] - c).max()))
ft.check(worst < 1e-12, "colour filter: every pixel's RGB is the rainbow of its deflection "
         "(%.1e)" % worst)
lum = 0.2126 * rgb[:, :, 0] + 0.7152 * rgb[:, :, 1] + 0.0722 * rgb[:, :, 2]
ft.check(float(np.abs(col["Intensity"] - lum).max()) < 1e-14, "colour filter: Intensity is the luminance")
corner = rgb[0, 0]  # (the Gaussian's tail: a deflection of 1e-6 of R_f / f there)
ft.check(float(np.abs(corner - 1.0).max()) < 1e-4, "undisturbed light is white (%s)" % corner)
legend = np.asarray(col.field["ColourLegend"], float).reshape(65, 65, 3)
ft.check(float(np.abs(legend[32, 32] - 1.0).max()) == 0.0 and float(legend[0, 0].max()) == 0.0,
         "legend: white centre, black outside the disc")
ft.check(float(np.abs(legend[32, 64] - [1, 0, 0]).max()) < 0.1,
         "legend: red towards +s at the rim (%s)" % legend[32, 64])

# --- Background-oriented schlieren -----------------------------------------------------
# A uniform gradient along y (phantom Linear Gradient): eps_t = K A D / w straight, D = 2.
K = 0.02
slab = ps.FlowImagingPhantom(GridType="Image Data", ObjectType="Linear Gradient",
                             Dimensions=[9, 9, 9], Amplitude=1.0, Width=1.0,
                             FlowDirection=[0, 1, 0], BackgroundDensity=1.0)
za, zd = 1.5, 0.6
bos = dict(OpticalMode="Background-Oriented Schlieren", GladstoneDaleConstant=K,
           ReferenceDensity=1.0, ImageSize=[1.6, 1.6], UseInputCenter=0, ImageCenter=[0, 0, 0],
           Resolution=[64, 64], CameraDistance=za, BackgroundDistance=zd,
           DerivativeMethod="Field Space")
b = ft.render(slab, ["POINTS", "Density"], **bos)
M = za / (za + zd)
pixel = 1.6 / 64
shift = -M * zd * math.tan(K * 2.0) / pixel
dj = b["BOSDisplacement"][:, :, 1]
ft.check(float(np.abs(dj - shift).max()) < 1e-9 * abs(shift) and
         float(np.abs(b["BOSDisplacement"][:, :, 0]).max()) < 1e-12,
         "BOS: the dots move by -M Z_D tan(eps) = %.4f pixels along t, none along s" % shift)
calm = ft.render(slab, ["POINTS", "Density"], **dict(bos, GladstoneDaleConstant=1e-30))
ft.check(float(np.abs(calm["ReferenceBackground"] - b["ReferenceBackground"]).max()) == 0.0,
         "BOS: the reference background does not depend on the flow")
ft.check(float(np.abs(calm["Intensity"] - calm["ReferenceBackground"]).max()) < 1e-12,
         "BOS: without a deflection the camera sees the reference")
ft.check(float(np.abs(b["Intensity"] - b["ReferenceBackground"]).max()) > 0.05,
         "BOS: the flow distorts the background")
# Half of the background covered on average (automatic density 4 / (pi D^2), each dot of
# integral pi D^2 / 8): the mean brightness is below 1/2 only by the clipping of overlaps.
mean = float(b["ReferenceBackground"].mean())
ft.check(0.3 < mean < 0.5, "BOS: mean brightness %.3f of a half-covered background" % mean)
other = ft.render(slab, ["POINTS", "Density"], **dict(bos, BackgroundSeed=7))
ft.check(float(np.abs(other["ReferenceBackground"] - b["ReferenceBackground"]).max()) > 0.1,
         "BOS: another seed, another pattern")
ft.check(b.field["DisplayRange"][0] == 0.0 and b.field["DisplayRange"][1] == 1.0,
         "BOS: shown on [0, 1]")
# A Gaussian phase object: the displacement field is -M Z_D tan(eps) of its closed-form
# deflection, within the deflection's discretisation error (as the schlieren image's).
g = ft.render(gauss, ["POINTS", "Density"], **dict(bos, GladstoneDaleConstant=ft.K_AIR,
                                                    Resolution=[48, 48]))
opd, es, et, lap = ft.gaussian_fields(g, ft.K_AIR, amplitude, [sigma] * 3, [0, 0, 0],
                                      [0, 0, 0], [0, 0, -1], [0, 1, 0])
pixel = 1.6 / 48
expected = -M * zd * np.tan(np.stack([es, et], axis=-1)) / pixel
e = ft.rel_l2(g["BOSDisplacement"], expected)
e_eps = ft.rel_l2(g["Deflection"], np.stack([es, et], axis=-1))
ft.check(e < 0.05 and abs(e - e_eps) < 1e-6, "BOS of a Gaussian: displacement against the "
         "closed form %.2e (the deflection's own error %.2e)" % (e, e_eps))

# The camera's aperture: f = 0.1 m at N = 2 (D = 5 cm) focused on the background blurs the
# flow over a disc of c = D Z_D / (Z_A + Z_D) in the image plane; the dots' displacement is
# the disc's mean of the pinhole's. A uniform deflection is not blurred at all.
lens = dict(bos, CameraFocalLength=0.1, CameraFNumber=2.0)
blurred = ft.render(slab, ["POINTS", "Density"], **lens)
c = 0.05 * zd / (za + zd)
ft.check(abs(blurred.field["ApertureBlurDiameter"] - c) < 1e-15,
         "aperture blur diameter D Z_D / (Z_A + Z_D) = %.4f" % c)
ft.check(float(np.abs(blurred["BOSDisplacement"] - b["BOSDisplacement"]).max()) < 1e-12 and
         float(np.abs(blurred["Intensity"] - b["Intensity"]).max()) < 1e-12,
         "a uniform deflection: the aperture changes nothing")
# A wide aperture (f = 1.4 m at N = 2: D = 0.7 m, c = 0.2, a Gaussian width of 0.3).
c = 0.7 * zd / (za + zd)
g_blur = ft.render(gauss, ["POINTS", "Density"], **dict(bos, GladstoneDaleConstant=ft.K_AIR,
                                                        Resolution=[48, 48],
                                                        CameraFocalLength=1.4, CameraFNumber=2.0))
# The disc's mean of the closed-form displacement (polar Gauss-Legendre x trapezoid rule,
# exact enough), against the filter's 32 rays of the disc through its ray grid.
xg, wg = np.polynomial.legendre.leggauss(12)
radii = 0.5 * c * np.sqrt(0.5 * (xg + 1.0))  # r^2 uniform: equal area weights
angles = 2 * math.pi * np.arange(24) / 24
mean = np.zeros_like(expected)
for r, w in zip(radii, wg / 2.0):
    for phi in angles:
        shifted = ft.Points(g_blur.S + r * math.cos(phi), g_blur.T + r * math.sin(phi))
        opd_, es_, et_, lap_ = ft.gaussian_fields(shifted, ft.K_AIR, amplitude, [sigma] * 3,
                                                  [0, 0, 0], [0, 0, 0], [0, 0, -1], [0, 1, 0])
        mean += w / len(angles) * (-M * zd * np.tan(np.stack([es_, et_], axis=-1)) / pixel)
e_blur = ft.rel_l2(g_blur["BOSDisplacement"], mean)
change = ft.rel_l2(mean, expected)
ft.check(e_blur < 0.05 and change > 2 * e_blur,
         "aperture over a Gaussian: the blurred displacement against the disc's mean of the "
         "closed form %.2e (the blur changes it by %.2e)" % (e_blur, change))
ft.finish()
