"""A real axisymmetric solution: OpenFOAM's LadenburgJet60psi (Testing/Data/LadenburgJet60psi,
an underexpanded air jet computed on a wedge one cell thick about the x axis), read by
ParaView's OpenFOAM reader and cut at the wedge's mid-plane as Testing/Demo/jet_demo.py
does, imaged with SceneModel 'Axisymmetric' against computations done here:

1. The data: the cut has two triangles per cell of the case, and its cell Density is
   p / (R T) of the case's own files, parsed here from 0/p.gz and 0/T.gz.
2. Cell data (constant on each cell of the case, an annular cylinder when revolved): the
   OPD of a side view and of an oblique view against the chords of every ray through
   every revolved cell, computed here from the cells' (x, r) rectangles, to 1e-11 of the
   image's largest value.
3. Point data (linear on the cut's triangles): the side view against the closed form of
   each triangle's segment of the line x = x_c, f = alpha + beta r along it,
   2 [alpha (tau_b - tau_a) + beta/2 (tau r + rho^2 ln(tau + r)) from a to b],
   tau = sqrt(r^2 - rho^2), to 1e-11 of the largest value.
4. Every optical mode: the interferogram's fringe number is OPD / lambda and its intensity
   cos^2(pi F); schlieren and shadowgraph images are finite, and their deflections and
   Laplacians by 'Field Space' and 'Image Space' agree, away from the end discs, to twice
   what was measured on this coarse grid; BOS takes the schlieren's deflections and
   displaces the dots by -M Z_D tan(eps) (physics.md section 13).
"""
import gzip
import math
import os
import re
import sys

import numpy as np
import paraview.simple as ps
from paraview import servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy

import flowimaging_testing as ft

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Demo"))
import jet_demo  # noqa: E402  (the demo's pipeline: reader, mid-plane cut, density)

ft.load_plugin()
K = 2.26e-4  # the filter's default Gladstone-Dale constant, m^3/kg
RHO0 = 1.17
CASE_DIR = os.path.dirname(jet_demo.CASE)


def internal_field(name):
    """The cell values of the case's 0/<name>.gz (a nonuniform scalar list), parsed here."""
    text = gzip.open(os.path.join(CASE_DIR, "0", name + ".gz"), "rt").read()
    m = re.search(r"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(([^)]*)\)", text)
    values = np.array(m.group(2).split(), float)
    assert values.size == int(m.group(1))
    return values


def meridian_arrays(jet):
    """The cut's points (x, r = y), triangles and Density on points and cells."""
    out = servermanager.Fetch(jet)
    it = out.NewIterator()
    it.InitTraversal()
    poly = it.GetCurrentDataObject()
    pts = vtk_to_numpy(poly.GetPoints().GetData()).astype(float)
    polys = vtk_to_numpy(poly.GetPolys().GetData()).reshape(-1, 4)
    assert (polys[:, 0] == 3).all()
    tri = polys[:, 1:]
    point_rho = vtk_to_numpy(poly.GetPointData().GetArray("Density")).astype(float)
    cell_rho = vtk_to_numpy(poly.GetCellData().GetArray("Density")).astype(float)
    return pts, tri, point_rho, cell_rho


jet = jet_demo.ladenburg_jet()
pts, tri, point_rho, cell_rho = meridian_arrays(jet)
X, R = pts[:, 0], pts[:, 1]

# 1. The data.
rho_case = internal_field("p") / (jet_demo.AIR_GAS_CONSTANT * internal_field("T"))
ft.check(len(tri) == 2 * rho_case.size and abs(pts[:, 2]).max() == 0.0,
         "the cut: %d triangles for %d cells, in the plane z = 0" % (len(tri), rho_case.size))
pairs = np.sort(cell_rho)[::2]
ft.check(np.allclose(pairs, np.sort(rho_case), rtol=1e-6, atol=0),
         "cell Density = p / (R T) of 0/p.gz, 0/T.gz: %.4f to %.4f kg/m^3"
         % (rho_case.min(), rho_case.max()))

# The image: 64 x 48 pixels over 31 x 22 mm about (15.0173, 0) mm; no pixel centre lies
# on a grid line x = 0.5 k mm (ties of the segment rule are not what is tested here).
NX, NY = 64, 48
CENTER = [0.0150173, 0.0, 0.0]
SIZE = [0.031, 0.022]


def image(density, **kw):
    props = dict(SceneModel="Axisymmetric", ReferenceDensity=RHO0, GladstoneDaleConstant=K,
                 UseInputCenter=0, ImageCenter=CENTER, ImageSize=SIZE, Resolution=[NX, NY],
                 ViewUp=[0.0, 1.0, 0.0], OpticalMode="Optical Path Difference")
    props.update(kw)
    return ft.render(jet, list(density), **props)


def rays(img, direction):
    """Every pixel's ray: point p0 (ny, nx, 3) and unit direction d."""
    d, u, v = ft.view_basis(direction, [0.0, 1.0, 0.0])
    p0 = np.asarray(CENTER)[None, None, :] + img.S[..., None] * u + img.T[..., None] * v
    return p0, d


# 2. Cell data: the cells' rectangles [x_i, x_i+1] x [r_j, r_j+1] from the cut's grid lines.
xs, rs = np.unique(X), np.unique(R)
ft.check(xs.size == 61 and rs.size == 21, "grid lines: %d in x, %d in r" % (xs.size, rs.size))
cx = X[tri].mean(axis=1)
cr = R[tri].mean(axis=1)
ci = np.searchsorted(xs, cx) - 1
cj = np.searchsorted(rs, cr) - 1
cell_value = np.zeros((rs.size - 1, xs.size - 1))
cell_value[cj, ci] = cell_rho
ft.check(np.array_equal(cell_value[cj, ci], cell_rho), "two triangles of one cell share its value")


def ring_opd(p0, d):
    """OPD of every ray through the revolved cells (annular cylinders), constant values."""
    # Along p0 + z d: x = x0 + z dx; r^2 = |q + z e|^2 in (y, z), a quadratic in z with its
    # minimum rho^2 at z*; r in [r_lo, r_hi] for |z - z*| in [T(r_lo), T(r_hi)].
    x0 = p0[..., 0]
    q = p0[..., 1:]
    e = d[1:]
    k2 = float(e @ e)
    zs = -(q @ e) / k2
    rho2 = np.maximum((q * q).sum(-1) - k2 * zs * zs, 0.0)
    total = np.zeros(x0.shape)
    for j in range(rs.size - 1):
        t_lo = np.sqrt(np.maximum(rs[j] ** 2 - rho2, 0.0) / k2)
        t_hi = np.sqrt(np.maximum(rs[j + 1] ** 2 - rho2, 0.0) / k2)
        for i in range(xs.size - 1):
            if d[0] != 0.0:
                za = (xs[i] - x0) / d[0]
                zb = (xs[i + 1] - x0) / d[0]
                lo, hi = np.minimum(za, zb), np.maximum(za, zb)
            else:
                inside = (x0 > xs[i]) & (x0 <= xs[i + 1])
                lo = np.where(inside, -np.inf, np.inf)
                hi = np.where(inside, np.inf, -np.inf)
            length = np.zeros(x0.shape)
            for a, b in ((zs + t_lo, zs + t_hi), (zs - t_hi, zs - t_lo)):
                length += np.maximum(0.0, np.minimum(hi, b) - np.maximum(lo, a))
            total += K * (cell_value[j, i] - RHO0) * length
    return total


for view, direction in (("side", [0.0, 0.0, -1.0]), ("oblique", [0.45, 0.2, -1.0])):
    img = image(["CELLS", "Density"], ViewDirection=direction)
    p0, d = rays(img, direction)
    expected = ring_opd(p0, d)
    got = img["OpticalPathDifference"]
    err = abs(got - expected).max() / abs(expected).max()
    ft.check(err < 1e-11, "cell data, %s view: OPD against the revolved cells' chords, "
             "max error %.2e of the largest %.3e m" % (view, err, abs(expected).max()))

# 3. Point data, side view: every triangle's segment of its column's line x = x_c.
img = image(["POINTS", "Density"], ViewDirection=[0.0, 0.0, -1.0])
p0, _ = rays(img, [0.0, 0.0, -1.0])
xc = p0[0, :, 0]
rho = np.abs(p0[:, 0, 1])
f = K * (point_rho - RHO0)
expected = np.zeros((NY, NX))
for t in tri:
    tx, tr, tf = X[t], R[t], f[t]
    for col in np.nonzero((xc > tx.min()) & (xc < tx.max()))[0]:
        x = xc[col]
        hits = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            if (tx[a] - x) * (tx[b] - x) < 0:
                w = (x - tx[a]) / (tx[b] - tx[a])
                hits.append((tr[a] + w * (tr[b] - tr[a]), tf[a] + w * (tf[b] - tf[a])))
        (r_a, f_a), (r_b, f_b) = sorted(hits)
        beta = (f_b - f_a) / (r_b - r_a)
        alpha = f_a - beta * r_a
        lo = np.maximum(r_a, rho)
        on = r_b > rho
        ta = np.sqrt(np.maximum(lo * lo - rho * rho, 0.0))
        tb = np.sqrt(np.maximum(r_b * r_b - rho * rho, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            log = np.where(on, np.log((tb + r_b) / (ta + lo)), 0.0)
        part = alpha * (tb - ta) + 0.5 * beta * (tb * r_b - ta * lo + rho * rho * log)
        expected[:, col] += np.where(on, 2.0 * part, 0.0)
got = img["OpticalPathDifference"]
err = abs(got - expected).max() / abs(expected).max()
ft.check(err < 1e-11, "point data, side view: OPD against each triangle's segment in closed "
         "form, max error %.2e of the largest %.3e m" % (err, abs(expected).max()))
opd = got

# 4. Every optical mode, point data, side view.
interf = image(["POINTS", "Density"], ViewDirection=[0.0, 0.0, -1.0], OpticalMode="Interferogram")
lam = 632.8e-9
fringe = interf["FringeNumber"]
ft.check(np.allclose(fringe, opd / lam, rtol=1e-12, atol=1e-12 * abs(opd).max() / lam)
         and np.allclose(interf["Intensity"], np.cos(math.pi * fringe) ** 2, atol=1e-12),
         "interferogram: F = OPD / lambda (up to %.1f fringes), I = cos^2(pi F)"
         % abs(fringe).max())
deflections, laplacians = {}, {}
for method in ("Field Space", "Image Space"):
    sch = image(["POINTS", "Density"], ViewDirection=[0.0, 0.0, -1.0], OpticalMode="Schlieren",
                DerivativeMethod=method)
    shadow = image(["POINTS", "Density"], ViewDirection=[0.0, 0.0, -1.0],
                   OpticalMode="Shadowgraph", DerivativeMethod=method)
    deflections[method] = sch["Deflection"]
    laplacians[method] = shadow["LaplacianOPD"]
    finite = all(np.isfinite(a).all() for a in (sch["Intensity"], sch["Deflection"],
                                                shadow["Intensity"], shadow["LaplacianOPD"]))
    ft.check(finite and abs(sch["Deflection"]).max() > 0 and abs(shadow["LaplacianOPD"]).max() > 0,
             "%s: schlieren and shadowgraph finite and not flat (deflection up to %.2e rad)"
             % (method, abs(sch["Deflection"]).max()))
# Away from the end discs x = 0 and x = 30 mm, where the OPD image jumps (the inlet's dense
# gas ends there) and image-space differences see the step.
inner = (p0[..., 0] > 0.002) & (p0[..., 0] < 0.028)
# Measured on this grid (61 x 21 points, the stencil one cell): rel. L2 0.030 for the
# deflections and 0.26 for the Laplacians (second differences see the interpolant's kinks);
# the bounds are twice that. A wrong sign would give 2, a missing term about 1.
for name, images, bound in (("deflections", deflections, 0.06), ("Laplacians", laplacians, 0.52)):
    diff = ft.rel_l2(images["Field Space"][inner], images["Image Space"][inner])
    ft.check(diff < bound, "%s of the two derivative methods agree at x in [2, 28] mm: "
             "rel. L2 %.3f (bound %.2f)" % (name, diff, bound))
# BOS (straight rays): the schlieren's field-space deflections, bit for bit, and the dots'
# displacement -M Z_D tan(eps) / pixel (physics.md section 13), M = Z_A / (Z_A + Z_D);
# square pixels of 0.5 mm here.
ZA, ZD, PIXEL = 2.0, 0.5, 0.0005
square = dict(ImageSize=[64 * PIXEL, 48 * PIXEL], ViewDirection=[0.0, 0.0, -1.0])
bos = image(["POINTS", "Density"], OpticalMode="Background-Oriented Schlieren",
            CameraDistance=ZA, BackgroundDistance=ZD, **square)
sch = image(["POINTS", "Density"], OpticalMode="Schlieren", **square)
shift = -ZA / (ZA + ZD) * ZD * np.tan(bos["Deflection"]) / PIXEL
err = float(np.abs(bos["BOSDisplacement"] - shift).max() / np.abs(shift).max())
ft.check(np.array_equal(bos["Deflection"], sch["Deflection"]) and err < 1e-12,
         "BOS: the schlieren's deflections bit for bit; displacement -M Z_D tan(eps) / pixel "
         "(up to %.2f px, max rel. diff %.1e)" % (np.abs(shift).max(), err))
ft.finish()
