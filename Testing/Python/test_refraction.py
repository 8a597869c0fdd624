"""RayModel 'Refracted' against closed forms (Documentation/physics.md section 12).

- A uniform gradient (phantom Linear Gradient, reproduced exactly by the interpolant):
  every ray leaves with the slope sinh(G D / n(y0)) of the closed-form path, and the
  shadowgraph screen shows the closed-form compression of the beam.
- The weak-field limit: a faint Gaussian gives the straight-ray OPD, and deflection and
  Laplacian converging to the closed forms at first order in the cell size.
- A Luneburg lens n = sqrt(2 - r^2/R^2) focuses a parallel beam on the far side of the
  ball: the light of the lens's aperture gathers at one point of a screen there.
- Snell's law: a faceted spherical shell of cell data converges to the exact
  refraction at its two spheres (a reference ray/sphere tracer here).
- A half model with its symmetry plane gives the full grid's image.
- Light is conserved: the screen's light plus LightOutsideImage is the beam's light.
- Settings the tracer cannot take are refused, and the next image works.
"""
import math

import numpy as np
import paraview.simple as ps
from paraview import servermanager
from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet

import flowimaging_testing as ft

ft.load_plugin()


def image(source, **settings):
    return ft.render(source, ["POINTS", "Density"], **settings)


# --- A uniform gradient along y --------------------------------------------------------
# dn = K A (y - cy) / w with A = w = 1: G = K per unit of y. Light runs along -z through
# the slab z in [-1, 1] (depth D = 2); n(y) = n0 + G y. With p = n dr/ds, dp/dtau = n g
# (ds = n dtau) and g along y, p_z = -n(y0) is conserved and p_y = n(y0) sinh(G tau),
# tau = D / n(y0), at the slab's far face, where the ray has risen to
# y_exit = y0 + n(y0) (cosh(G D / n(y0)) - 1) / G. Leaving into n0 it refracts (Snell:
# p_y is conserved across the face z = -1), with the slope p_y / sqrt(n0^2 - p_y^2).
K = 0.01
slab = ps.FlowImagingPhantom(GridType="Image Data", ObjectType="Linear Gradient",
                             Dimensions=[9, 9, 9], Amplitude=1.0, Width=1.0,
                             FlowDirection=[0, 1, 0], BackgroundDensity=1.0)
n0 = 1.0 + K * 1.0
common = dict(RayModel="Refracted", GladstoneDaleConstant=K, ReferenceDensity=1.0,
              ImageSize=[1.6, 1.6], UseInputCenter=0, ImageCenter=[0, 0, 0],
              Resolution=[16, 16])
im = image(slab, OpticalMode="Schlieren", **common)
depth = 2.0
ny = im.ny
# The ray cells' deflection is the mean of their corners' slopes (corners at the pixel
# edges): compare with the same mean of the closed form.
h = 1.6 / ny
edges = -0.8 + h * np.arange(ny + 1)
index = n0 + K * edges
p_y = index * np.sinh(K * depth / index)
slopes = p_y / np.sqrt(n0 * n0 - p_y * p_y)
expected = 0.5 * (slopes[:-1] + slopes[1:])
got = im["Deflection"][:, :, 1]
err = float(np.abs(got - expected[:, None]).max() / expected.max())
ft.check(err < 1e-10, "uniform gradient: the closed-form exit slopes to %.1e (max %.4f rad)"
         % (err, expected.max()))
ft.check(float(np.abs(im["Deflection"][:, :, 0]).max()) < 1e-13,
         "uniform gradient: no deflection across the gradient")
ft.check(abs(im.field["MaxExitAngle"] - math.atan(slopes.max())) < 1e-12 * slopes.max(),
         "MaxExitAngle %.6g = atan of the largest closed-form slope" % im.field["MaxExitAngle"])
ft.check(im.field["RaysReflected"] == 0 and im.field["RaysStuck"] == 0,
         "no ray reflected or lost")
rise = edges + index * (np.cosh(K * depth / index) - 1.0) / K - edges
ft.check(abs(im.field["MaxRayDrift"] - rise.max()) < 1e-12 * rise.max(),
         "MaxRayDrift %.6g: the largest closed-form rise in the slab" % im.field["MaxRayDrift"])

# The screen at L: the rays of the lattice's rows land at Y(y0) = y_exit + (L - 1)
# tan(theta) (the slab ends at z = -1, the screen at z = -L), and between them the splat
# maps the beam linearly; a pixel row [P_j, P_j+1] of the screen receives the light of
# the beam's heights that land in it, Y^-1(P_j+1) - Y^-1(P_j), over its own height.
L = 3.0
sh = image(slab, OpticalMode="Shadowgraph", IntensityScale="Physical", ScreenDistance=L,
           **common)
y_exit = edges + index * (np.cosh(K * depth / index) - 1.0) / K
Y = y_exit + (L - 1.0) * slopes
irr = np.diff(np.interp(edges, Y, edges, left=edges[0], right=edges[-1])) / h
got = sh["Intensity"]
err = float(np.abs(got - irr[:, None]).max())
ft.check(err < 1e-9, "uniform gradient: screen irradiance %.6f..%.6f equals the beam's "
         "closed-form compression to %.1e" % (irr.min(), irr.max(), err))
total = float(sh["Intensity"].sum()) / (sh.nx * sh.ny)
outside = sh.field["LightOutsideImage"]
ft.check(abs(total + outside - 1.0) < 1e-12,
         "light conserved: %.15f on the screen + %.3e outside = 1" % (total, outside))

# --- The weak-field limit --------------------------------------------------------------
# A faint Gaussian: the bent rays' OPD is the straight one; their deflection is the exact
# gradient of the interpolant's OPD and the screen its Laplacian, both of the linear
# interpolant, whose derivatives converge at first order in the cell size h (the straight
# path's stencils and point gradients smooth over a cell; the screen's pixel means of a
# Laplacian that jumps at faces converge once pixels hold several cells).
sigma, amplitude = 0.3, 0.5


def closed(points):
    opd, eps_s, eps_t, lap = ft.gaussian_fields(points, ft.K_AIR, amplitude, [sigma] * 3,
                                                [0, 0, 0], [0, 0, 0], [0, 0, -1], [0, 1, 0])
    return {"OpticalPathDifference": opd, "Deflection": np.stack([eps_s, eps_t], axis=-1),
            "LaplacianOPD": lap}


def cell_mean(im, array):
    """The closed form as the refracted arrays sample it: OPD and deflection the mean of a
    ray cell's four corner rays, the screen's light the pixel's mean (4 x 4 Gauss points)."""
    dx = 1.6 / im.nx
    if array != "LaplacianOPD":
        return sum(closed(ft.Points(im.S + a * dx / 2, im.T + b * dx / 2))[array]
                   for a in (-1, 1) for b in (-1, 1)) / 4
    g = np.array([-0.861136311594053, -0.339981043584856, 0.339981043584856,
                  0.861136311594053]) * dx / 2
    w = np.array([0.347854845137454, 0.652145154862546, 0.652145154862546,
                  0.347854845137454]) / 2
    return sum(w[a] * w[b] * closed(ft.Points(im.S + g[a], im.T + g[b]))[array]
               for a in range(4) for b in range(4))


weak = dict(GladstoneDaleConstant=ft.K_AIR, ReferenceDensity=1.0, ImageSize=[1.6, 1.6],
            UseInputCenter=0, ImageCenter=[0, 0, 0], Resolution=[16, 16])
errors = {}
for points in (21, 41):
    gauss = ps.FlowImagingPhantom(GridType="Curvilinear Multiblock", Dimensions=[points] * 3,
                                  Amplitude=amplitude, Width=sigma)
    for mode, array in (("Optical Path Difference", "OpticalPathDifference"),
                        ("Schlieren", "Deflection"), ("Shadowgraph", "LaplacianOPD")):
        bent = image(gauss, OpticalMode=mode, RayModel="Refracted", ScreenDistance=0.05, **weak)
        errors[points, mode] = ft.rel_l2(bent[array], cell_mean(bent, array))
        if mode == "Schlieren":
            # No ray lost or thrown off: the largest exit angle is the field's deflection.
            top = float(np.abs(closed(bent)["Deflection"]).max())
            ft.check(bent.field["RaysStuck"] == 0 and bent.field["MaxExitAngle"] < 1.5 * top,
                     "weak field, %d^3 points: no ray stuck, largest exit angle %.3e (the "
                     "closed form's largest deflection %.3e)"
                     % (points, bent.field["MaxExitAngle"], top))
        if mode == "Optical Path Difference":
            straight = image(gauss, OpticalMode=mode, **weak)
            e = ft.rel_l2(straight[array], closed(straight)[array])
            ft.check(errors[points, mode] < 1.5 * e, "weak field, %d^3 points: refracted OPD "
                     "error %.2e, straight %.2e" % (points, errors[points, mode], e))
    if points == 21:
        ps.Delete(gauss)
for mode in ("Schlieren", "Shadowgraph"):
    ratio = errors[21, mode] / errors[41, mode]
    ft.check(ratio > 1.8 and errors[41, mode] < 0.15, "weak field, %s: errors %.2e, %.2e at "
             "h and h/2 (first order: ratio %.2f)" % (mode, errors[21, mode], errors[41, mode],
                                                      ratio))

# --- A Luneburg lens -------------------------------------------------------------------
# K A = sqrt(2) - 1, background and reference 0: n = sqrt(2 - r^2/R^2) inside r < R,
# 1 outside. The rays within the aperture focus on (0, 0, -R) in view coordinates (light
# runs along -z): a screen at L = R shows the aperture's light in a spot.
R = 0.8
lens = ps.FlowImagingPhantom(GridType="Image Data", ObjectType="Luneburg Lens",
                             Dimensions=[41, 41, 41], Width=R, Amplitude=1.0,
                             BackgroundDensity=0.0)
focus = image(lens, OpticalMode="Shadowgraph", IntensityScale="Physical", RayModel="Refracted",
              GladstoneDaleConstant=math.sqrt(2.0) - 1.0, ReferenceDensity=0.0,
              ScreenDistance=R, ImageSize=[2.0, 2.0], UseInputCenter=0,
              ImageCenter=[0, 0, 0], Resolution=[64, 64])
I = focus["Intensity"]
pixel = 2.0 / 64
r = np.hypot(focus.S, focus.T)
aperture = math.pi * R * R / (pixel * pixel)  # the lens's light, in pixels of light
spot = float(I[r < 0.1].sum())
ft.check(spot > 0.5 * aperture, "Luneburg lens: %.0f%% of the aperture's light within 0.1 "
         "of the focus" % (100 * spot / aperture))
total = float(I.sum()) / (64 * 64)
ft.check(abs(total + focus.field["LightOutsideImage"] - 1.0) < 1e-12,
         "Luneburg lens: light conserved (%.15f + %.3e)"
         % (total, focus.field["LightOutsideImage"]))

# --- Snell's law at spheres ------------------------------------------------------------
# A uniform spherical shell of index n1 = 1.05 (cell data, r_i = 0.15 to r_o = 0.3: the
# phantom's overlapping Yin-Yang grid, its faces on the spheres faceted) in n0 = 1 with
# its hole at n0: rays refract at the outer sphere, at the inner one in and out, and at
# the outer one again. The reference: an exact ray/sphere tracer here (vector Snell's
# law at each sphere). Away from the rims (facets there turn grazing rays anywhere) the
# faceted shell's exit slopes converge to the spheres' as the facets shrink.
R_IN, R_OUT, N1 = 0.15, 0.3, 1.05


def refract(d, m, na, nb):
    """d refracted from index na into nb at a surface of unit normal m (pointing into nb);
    total internal reflection mirrors it."""
    c = float(np.dot(d, m))
    eta = na / nb
    k = 1.0 - eta * eta * (1.0 - c * c)
    if k < 0:
        return d - 2.0 * c * m
    return eta * d + (math.sqrt(k) - eta * c) * m


def along(p, d, r, far):
    """Distance along d from p to the sphere of radius r (the near or far crossing)."""
    b = float(np.dot(p, d))
    q = math.sqrt(max(b * b - float(np.dot(p, p)) + r * r, 0.0))
    return -b + q if far else -b - q


def shell_exit(s, t):
    p, d = np.array([s, t, 1.0]), np.array([0.0, 0.0, -1.0])
    if s * s + t * t >= R_OUT ** 2:
        return d
    p = p + along(p, d, R_OUT, False) * d
    d = refract(d, -p / R_OUT, 1.0, N1)
    b = float(np.dot(p, d))
    if b * b - float(np.dot(p, p)) + R_IN ** 2 > 0 and b < 0:  # meets the hole
        p = p + along(p, d, R_IN, False) * d
        d = refract(d, -p / R_IN, N1, 1.0)
        p = p + along(p, d, R_IN, True) * d
        d = refract(d, p / R_IN, 1.0, N1)
    p = p + along(p, d, R_OUT, True) * d
    return refract(d, p / R_OUT, N1, 1.0)


width, res, centre = 1.2 * R_OUT, 10, (0.013, 0.007)
pitch = width / res
S, T = np.meshgrid(-width / 2 + (np.arange(res) + 0.5) * pitch + centre[0],
                   -width / 2 + (np.arange(res) + 0.5) * pitch + centre[1])
reference = np.zeros((res, res, 2))
for j in range(res):
    for i in range(res):
        for a in (-0.5, 0.5):
            for b in (-0.5, 0.5):
                d = shell_exit(S[j, i] + a * pitch, T[j, i] + b * pitch)
                reference[j, i] += np.array([d[0], d[1]]) / -d[2] / 4
b = np.hypot(S, T)
away = (b + pitch < 0.9 * R_OUT) & (np.abs(b - R_IN) > pitch)
shell_errors = []
for dims in ([32, 16, 8], [64, 32, 16]):
    src = ps.FlowImagingPhantom(GridType="Yin-Yang Shell", ObjectType="Uniform Sphere",
                                Dimensions=dims, ShellRadii=[R_IN, R_OUT], Width=1.0,
                                Amplitude=1.0, BackgroundDensity=0.0)
    cells = ps.PointDatatoCellData(Input=src)
    im = ft.render(cells, ["CELLS", "Density"], OpticalMode="Schlieren", RayModel="Refracted",
                   GladstoneDaleConstant=N1 - 1.0, ReferenceDensity=0.0,
                   ImageSize=[width, width], UseInputCenter=0,
                   ImageCenter=[centre[0], centre[1], 0], Resolution=[res, res])
    shell_errors.append(float(np.abs(im["Deflection"] - reference)[away].max()) /
                        float(np.abs(reference).max()))
    ft.check(im.field["RaysStuck"] == 0, "shell %s: no ray stuck" % dims)
    ps.Delete(cells)
    ps.Delete(src)
ft.check(shell_errors[1] < 0.02 and shell_errors[0] / shell_errors[1] > 2.0,
         "Snell at a spherical shell: exit slopes within %.1e, %.1e of the exact spheres' "
         "(largest slope %.3f) at facets of h and h/2" % (shell_errors[0], shell_errors[1],
                                                         float(np.abs(reference).max())))

# --- A half model with its symmetry plane ----------------------------------------------
# Bent rays cross the plane y = 0 between the data and its mirror image (points on the
# plane shared bit for bit): the image equals the full grid's, in a field strong enough
# that rays drift across cells.
full = ps.FlowImagingPhantom(GridType="Curvilinear Multiblock", Dimensions=[21, 21, 21],
                             WarpAmplitude=0.0, Width=0.35, Center=[0.1, 0, 0.05])
half = ps.FlowImagingPhantom(GridType="Curvilinear Multiblock", Dimensions=[21, 11, 21],
                             Bounds=[-1, 1, 0, 1, -1, 1], WarpAmplitude=0.0, Width=0.35,
                             Center=[0.1, 0, 0.05])
strong = dict(RayModel="Refracted", GladstoneDaleConstant=0.02, ReferenceDensity=1.0,
              ImageSize=[1.8, 1.8], UseInputCenter=0, ImageCenter=[0, 0, 0],
              Resolution=[24, 24], ViewDirection=[0.3, -0.2, -1], IntensityScale="Physical",
              ScreenDistance=2.0)
for mode, array in (("Optical Path Difference", "OpticalPathDifference"),
                    ("Schlieren", "Deflection"), ("Shadowgraph", "Intensity")):
    whole = image(full, OpticalMode=mode, **strong)
    mirrored = image(half, OpticalMode=mode, SymmetryPlanes=[0, 0, 0, 0, 1, 0], **strong)
    diff = float(np.abs(whole[array] - mirrored[array]).max() / np.abs(whole[array]).max())
    ft.check(diff < 1e-13, "half model and symmetry plane, %s: the full grid's image to %.1e "
             "(rays drift up to %.3f)" % (mode, diff, whole.field["MaxRayDrift"]))

# --- Refusals -------------------------------------------------------------------------
for settings, words in ((dict(Interpolation="Quadratic"), "Interpolation"),
                        (dict(IntegrationMethod="Fixed Step"), "IntegrationMethod"),
                        (dict(ComputeOverlapLength=1), "ComputeOverlapLength")):
    ps.SetActiveSource(gauss)
    f = ps.ComputationalFlowImaging(Input=gauss, DensityArray=["POINTS", "Density"],
                                    RayModel="Refracted", Resolution=[8, 8], **settings)
    out, messages = ft.run_capturing(f)
    ft.check(out.GetNumberOfPoints() == 0 and words in messages,
             "refused with a message naming %s" % words)
    ps.Delete(f)
# The same cells twice: the tracer says so.
small = ps.FlowImagingPhantom(GridType="Image Data", Dimensions=[6, 6, 6])
small.UpdatePipeline()
block = servermanager.Fetch(small).GetBlock(0)
blocks = vtkMultiBlockDataSet()
blocks.SetBlock(0, block)
blocks.SetBlock(1, block)
doubled = ft.producer(blocks)
ps.SetActiveSource(doubled)
f = ps.ComputationalFlowImaging(Input=doubled, DensityArray=["POINTS", "Density"],
                                RayModel="Refracted", Resolution=[8, 8])
out, messages = ft.run_capturing(f)
ft.check("overlap exactly" in messages, "cells given twice: a warning names it")
ps.Delete(f)
again = image(gauss, RayModel="Refracted", Resolution=[8, 8])
ft.check(again.data.GetNumberOfPoints() == 64, "the next image works")
ft.finish()
