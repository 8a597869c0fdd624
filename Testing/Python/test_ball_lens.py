"""RayModel 'Refracted' against the exact optics of a ball lens (Documentation/physics.md
section 12): the caustic of a uniform sphere of index n in n0 = 1 in a parallel beam.

The exact optics (computed here): a ray at impact parameter h < R refracts into the sphere
(vector Snell's law), crosses it, refracts out and lands at Y(h) on the screen at distance
L beyond the centre (ScreenDistance; the image plane through the centre). The paraxial
focus is at f = n R / (2 (n - 1)) from the centre. The ball's spherical aberration is
positive (the outer rays focus nearer), so on a screen before the paraxial focus
(L < f) Y(h) rises from 0 with slope 1 - L/f, reaches its maximum Y_c at h* (dY/dh = 0)
and falls back across the axis: the fold at Y_c is the caustic, a bright ring of radius
Y_c (the irradiance grows as 1 / sqrt(Y_c - r) inside it and drops outside). Beyond the
paraxial focus every ray has crossed the axis and Y is monotonic: there is no ring there
(n = 1.1: dY/dh < 0 for all h at L = 1.1 f). The screen here is at L = 0.4 f.

The mesh: the phantom's Yin-Yang Shell between r_i = 0.4 R and R, whose cells' faces lie
on spheres, so that the ball is a polyhedron inscribed in the sphere, and a box of cells
(half-size 0.5 R, inside the sphere) filling the shell's hole, every value the ball's
density: cell data, with the true jump at the ball's faceted surface refracted by Snell's
law (uniform point values would give the same field: the data's boundary against n0 is
their only jump). The facets tilt the surface normals by O(h), which moves the caustic at
first order in the facet size: the finer mesh must be closer. (A mesh running past R with
the density sampled at its points would smear the surface into a graded layer one cell
thick, placed by where R falls between the point layers; a Cartesian grid makes the
sphere a staircase, whose axis-aligned faces do not refract rays along an axis at all
with cell data, and with point data a jagged layer whose normals are off by O(1): its
ring lands 22 and 32 pixels off on 81^3 and 41^3 points.)

Checked: the brightest ring of the azimuthal mean of Intensity (outside the axial spot
of the near-grazing rays that cross the axis at the screen) at the exact caustic radius
Y_c within 1.5 pixels on the finer mesh, the coarser mesh farther; the radial profile
converging to the exact one (the exact image: a fine lattice of exact rays histogrammed
into the pixels); and the light conserved: the screen's light plus LightOutsideImage is
the light of the rays that pass (the facets reflect a few grazing rays totally, which a
true sphere never does: a ray leaves it at the angle it entered).
"""
import time

import numpy as np
import paraview.simple as ps

import flowimaging_testing as ft

ft.load_plugin()
started = time.time()

N1, R = 1.1, 0.3
F = N1 * R / (2.0 * (N1 - 1.0))
L = 0.4 * F
W, RES = 0.62, 310  # the ball's aperture and a margin; 2 mm pixels
PIXEL = W / RES


def refract(dx, dz, mx, mz, na, nb):
    """Direction (dx, dz) refracted from index na into nb at a surface of unit normal
    (mx, mz) pointing into nb (vector Snell's law; arrays)."""
    c = dx * mx + dz * mz
    eta = na / nb
    k = 1.0 - eta * eta * (1.0 - c * c)
    q = np.sqrt(k) - eta * c
    return eta * dx + q * mx, eta * dz + q * mz


def landing(h, screen=L):
    """Y(h): where the ray entering at s = h (light along -z, the centre at the origin)
    meets the screen z = -screen, in the meridian plane (x, z)."""
    px, pz = h, np.sqrt(R * R - h * h)
    dx, dz = refract(np.zeros_like(h), -np.ones_like(h), -px / R, -pz / R, 1.0, N1)
    b = px * dx + pz * dz
    t = -b + np.sqrt(b * b - (px * px + pz * pz) + R * R)  # the far side of the sphere
    px, pz = px + t * dx, pz + t * dz
    dx, dz = refract(dx, dz, px / R, pz / R, N1, 1.0)
    return px + (-screen - pz) / dz * dx


h = np.linspace(0.0, R, 400001)[1:-1]
Y = landing(h)
top = int(np.argmax(Y))
Y_C, H_STAR = float(Y[top]), float(h[top])
beyond = np.diff(landing(h, 1.1 * F))
ft.check(0 < top < len(h) - 1 and bool(np.all(beyond < 0)),
         "exact optics: Y(h) folds at h* = %.4f (%.2f R), the caustic radius Y_c = %.5f on the "
         "screen at %.3f (paraxial focus f = %.3f; at 1.1 f, Y(h) is monotonic: no ring)"
         % (H_STAR, H_STAR / R, Y_C, L, F))

# The exact image: sub x sub exact rays per pixel, each a parallel ray at (s, t) landing at
# (s, t) Y(rho) / rho, histogrammed into the pixels (light in pixels of undisturbed light).
SUB = 8
n = RES * SUB
g = -W / 2 + (np.arange(n) + 0.5) * W / n
table_h = np.concatenate([[0.0], h, [R]])
table_y = np.concatenate([[0.0], Y, [float(landing(np.array([R * (1 - 1e-12)]))[0])]])
exact = np.zeros((RES, RES))
for j0 in range(0, n, 256):
    T, S = np.meshgrid(g[j0:j0 + 256], g, indexing="ij")
    rho = np.hypot(S, T)
    scale = np.where(rho < R, np.interp(rho, table_h, table_y) / np.maximum(rho, 1e-300), 1.0)
    i = np.floor((S * scale + W / 2) / PIXEL).astype(int)
    j = np.floor((T * scale + W / 2) / PIXEL).astype(int)
    inside = (i >= 0) & (i < RES) & (j >= 0) & (j < RES)
    np.add.at(exact, (j[inside], i[inside]), 1.0 / (SUB * SUB))

centres = -W / 2 + (np.arange(RES) + 0.5) * PIXEL
TC, SC = np.meshgrid(centres, centres, indexing="ij")
ring_bin = np.floor(np.hypot(SC, TC) / PIXEL).astype(int)
BINS = int(R / PIXEL)
counts = np.bincount(ring_bin.ravel(), minlength=BINS)[:BINS]
radii = (np.arange(BINS) + 0.5) * PIXEL


def profile(image):
    """The azimuthal mean of a pixel image over rings one pixel wide (by pixel centres)."""
    return np.bincount(ring_bin.ravel(), image.ravel(), minlength=BINS)[:BINS] / counts


def brightest_ring(image):
    """The radius of the brightest ring between 0.1 R and 0.9 R (outside the axial spot),
    refined by the parabola through its ring and the two beside it."""
    m = profile(image)
    window = (radii > 0.1 * R) & (radii < 0.9 * R)
    k = int(np.argmax(np.where(window, m, -np.inf)))
    shift = 0.5 * (m[k - 1] - m[k + 1]) / (m[k - 1] - 2.0 * m[k] + m[k + 1])
    return float(radii[k] + shift * PIXEL), m


exact_ring, exact_profile = brightest_ring(exact)
ft.check(abs(exact_ring - Y_C) < 0.5 * PIXEL,
         "the ring estimate on the exact image: %.5f, %.2f pixels from Y_c" %
         (exact_ring, (exact_ring - Y_C) / PIXEL))

errors, profile_errors = [], []
for dims, box in (([48, 24, 6], 9), ([96, 48, 12], 17)):
    shell = ps.FlowImagingPhantom(GridType="Yin-Yang Shell", ObjectType="Uniform Sphere",
                                  Dimensions=dims, ShellRadii=[0.4 * R, R], Width=2 * R,
                                  Amplitude=1.0, BackgroundDensity=0.0)
    a = 0.5 * R
    core = ps.FlowImagingPhantom(GridType="Image Data", ObjectType="Uniform Sphere",
                                 Dimensions=[box] * 3, Bounds=[-a, a, -a, a, -a, a],
                                 Width=2 * R, Amplitude=1.0, BackgroundDensity=0.0)
    ball = ps.PointDatatoCellData(Input=ps.GroupDatasets(Input=[shell, core]))
    im = ft.render(ball, ["CELLS", "Density"], OpticalMode="Shadowgraph",
                   IntensityScale="Physical", RayModel="Refracted",
                   GladstoneDaleConstant=N1 - 1.0, ReferenceDensity=0.0, ScreenDistance=L,
                   ImageSize=[W, W], UseInputCenter=0, ImageCenter=[0, 0, 0],
                   Resolution=[RES, RES])
    ring, got = brightest_ring(im["Intensity"])
    errors.append(ring - Y_C)
    profile_errors.append(float(np.abs(got - exact_profile).mean()))
    reflected, stuck = im.field["RaysReflected"], im.field["RaysStuck"]
    # Light: each lattice node carries the light of one ray cell (its six triangles' thirds);
    # a reflected ray's weight is 0, so the source is RES^2 - reflected pixels of light
    # (those rays are all inside the image, near the ball's rim).
    source = RES * RES - reflected
    light = float(im["Intensity"].sum()) / source + im.field["LightOutsideImage"]
    ft.check(stuck == 0 and abs(light - 1.0) < 1e-12,
             "shell %s: light conserved, %.15f of the passing rays' light (%d of the %d "
             "rays reflected totally at facets, none stuck)"
             % (dims, light, reflected, (RES + 1) ** 2))
    ft.say("     shell %s: ring at %.5f (%.2f pixels from Y_c), mean |profile - exact| %.3f, "
           "%d tetrahedra" % (dims, ring, (ring - Y_C) / PIXEL, profile_errors[-1],
                              im.field["NumberOfTetrahedra"]))
    for proxy in (ball, core, shell):
        ps.Delete(proxy)
coarse, fine = abs(errors[0]), abs(errors[1])
ft.check(fine < 1.5 * PIXEL and coarse > 1.4 * fine,
         "the brightest ring at the caustic: %.2f and %.2f pixels (%.1f%%, %.1f%% of Y_c = %.4f) "
         "from it at facets of h and h/2 (bound 1.5 pixels for the finer)"
         % (errors[0] / PIXEL, errors[1] / PIXEL, 100 * coarse / Y_C, 100 * fine / Y_C, Y_C))
ft.check(profile_errors[0] > 1.4 * profile_errors[1],
         "the radial profile converges to the exact image's: mean |difference| %.3f, %.3f"
         % tuple(profile_errors))
ft.say("     run time %.1f s" % (time.time() - started))
ft.finish()
