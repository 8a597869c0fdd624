"""The overset grid kinds of the phantom and its Spherical Shell object:
Overset Boxes, Overset Boxes (Blanked) and Yin-Yang Shell.

Every reference is computed here with numpy from the documented formulas, not by the
plugin:
  warp (relative to each box): dx = a Lx/2 sin(pi xi) sin(2 pi eta) sin(pi zeta), cyclic;
  blanking: IBlank 0 at coarse points strictly inside FineBoxBounds shrunk by 1.5 coarse
    spacings h = (max - min)/(n - 1) on each side, HIDDENCELL for coarse cells with a hole
    vertex (VTK's PLOT3D reader rule);
  Yin: i, j, k along phi in [-3pi/4 - 0.1, 3pi/4 + 0.1], theta in [-pi/4 - 0.1, pi/4 + 0.1],
    r in [r_i, r_o]; Yang = Yin mapped by (x, y, z) -> (-x, z, y) about Center;
  shell: excess = A w^2, w = 4 (r_o^2 - r^2)(r^2 - r_i^2)/(r_o^2 - r_i^2)^2 in the shell.

Checks: block count, names, order, types and dimensions; the fine box inside FineBoxBounds
with planar faces, the coarse box's bounds = Bounds, both point for point the warp formula;
IBlank and vtkGhostType equal to the rule, hidden cells > 0, a fringe of valid coarse cells
inside the fine box and every hidden cell covered by the fine box; Yin-Yang radii in
[r_i, r_o], the (i, j, k) -> (phi, theta, r) layout, Yang = M Yin, all hexahedra positive
(6 tetrahedra each, in VTK's vertex order), every direction well inside one patch and every
point of the shell inside a cell; densities equal to the formula; pieces as MPI ranks get
them; invalid ShellRadii and FineBoxBounds rejected with a message and an empty output, and
the source working again once they are fixed.
"""
import math
import time

import numpy as np
import paraview.simple as ps
from paraview import servermanager as sm
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkDataSetAttributes, vtkStaticCellLocator

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()

EXACT = 1e-14           # densities, relative
# Boxes: different point counts per axis (index-order mistakes show), an off-centre box.
DIMS = [24, 20, 16]
BOUNDS = [-1.0, 1.2, -0.9, 1.0, -1.1, 0.8]
FINE = [-0.4, 0.5, -0.35, 0.45, -0.5, 0.3]
WARP = 0.08             # the default warp amplitude (fraction of the half edge)
GAUSS = dict(ObjectType="Gaussian", Amplitude=0.5, BackgroundDensity=1.0,
             Center=[0.05, -0.02, 0.03], Width=0.3)
# Yin-Yang: points along (phi, theta, r) per patch; off-origin centre.
YY_DIMS = [40, 16, 5]
RADII = [0.4, 0.9]
SHELL = dict(ObjectType="Spherical Shell", Amplitude=0.7, BackgroundDensity=1.2,
             Center=[0.1, -0.2, 0.05], ShellRadii=RADII)
DELTA = 0.1             # documented margin of the Yin-Yang patches (rad)
PHI_MAX = 0.75 * math.pi + DELTA
THETA_MAX = 0.25 * math.pi + DELTA
HIDDEN = vtkDataSetAttributes.HIDDENCELL
# VTK's hexahedron vertices as (i, j, k) offsets (vtkHexahedron, vtkStructuredGrid cells)
VTK_HEX = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]


def phantom(grid, dims, **kw):
    src = ps.FlowImagingPhantom(GridType=grid, Dimensions=dims, **kw)
    src.UpdatePipeline()
    return src


def names_of(data):
    return [data.GetMetaData(b).Get(data.NAME()) if data.HasMetaData(b) else None
            for b in range(data.GetNumberOfBlocks())]


def grid_dims(block):
    dims = [0, 0, 0]
    block.GetDimensions(dims)
    return dims


def lattice(block):
    """Points of a structured grid as an (nk, nj, ni, 3) array (i fastest)."""
    ni, nj, nk = grid_dims(block)
    return vtk_to_numpy(block.GetPoints().GetData()).astype(float).reshape(nk, nj, ni, 3)


def point_array(block, name):
    return vtk_to_numpy(block.GetPointData().GetArray(name))


def warped_lattice(box, dims, a):
    """The documented warp of the lattice of dims points over box, as (nk, nj, ni, 3)."""
    xi = [np.arange(n) / (n - 1.0) for n in dims]
    Z, Y, X = np.meshgrid(xi[2], xi[1], xi[0], indexing="ij")
    lo = np.array(box[0::2], float)
    length = np.array(box[1::2], float) - lo
    s1 = [np.sin(math.pi * t) for t in (X, Y, Z)]
    s2 = [np.sin(2.0 * math.pi * t) for t in (X, Y, Z)]
    out = np.empty(X.shape + (3,))
    out[..., 0] = lo[0] + X * length[0] + a * 0.5 * length[0] * s1[0] * s2[1] * s1[2]
    out[..., 1] = lo[1] + Y * length[1] + a * 0.5 * length[1] * s2[0] * s1[1] * s1[2]
    out[..., 2] = lo[2] + Z * length[2] + a * 0.5 * length[2] * s1[0] * s1[1] * s2[2]
    return out


def gaussian(p, amplitude, background, center, width):
    d = p - np.asarray(center, float)
    return background + amplitude * np.exp(-np.sum(d * d, axis=-1) / width ** 2)


def shell(p, amplitude, background, center, radii):
    d = p - np.asarray(center, float)
    r2 = np.sum(d * d, axis=-1)
    ri2, ro2 = radii[0] ** 2, radii[1] ** 2
    w = 4.0 * (ro2 - r2) * (r2 - ri2) / (ro2 - ri2) ** 2
    return background + amplitude * np.where((r2 >= ri2) & (r2 <= ro2), w * w, 0.0)


def check_density(block, expected, what):
    rho = point_array(block, "Density").astype(float)
    ref = expected(vtk_to_numpy(block.GetPoints().GetData()).astype(float))
    err = float(np.max(np.abs(rho - ref) / np.abs(ref)))
    ft.check(err <= EXACT, "%s: Density == formula at all %d points: max rel. diff %.1e <= %g"
             % (what, len(rho), err, EXACT))


def corners(P):
    """The 8 corners of every hexahedron of a lattice array (nk, nj, ni, c), in VTK's
    vertex order, as 8 arrays (cells, c), cells i fastest (VTK's cell order)."""
    nk, nj, ni = P.shape[:3]
    return [P[dk:nk - 1 + dk, dj:nj - 1 + dj, di:ni - 1 + di].reshape(-1, P.shape[-1])
            for di, dj, dk in VTK_HEX]


def check_vtk_vertex_order(block, what):
    """The corner order used here is VTK's: compare with the grid's own cell point ids."""
    ni, nj, nk = grid_dims(block)
    ok = True
    for i, j, k in ((0, 0, 0), (ni - 2, nj - 2, nk - 2), (ni // 2, 1, nk - 2)):
        cell = i + (ni - 1) * (j + (nj - 1) * k)
        ids = block.GetCell(cell).GetPointIds()
        want = [(i + a) + ni * ((j + b) + nj * (k + c)) for a, b, c in VTK_HEX]
        ok = ok and [ids.GetId(m) for m in range(8)] == want
    ft.check(ok, "%s: VTK's hexahedron vertex order is the one the volume check uses" % what)


def hex_volumes(P):
    """6 x the volumes of the 6 tetrahedra of each hexahedron (Kuhn split along its 0-6
    diagonal in VTK's numbering), each with the parity sign of its axis order, so that all
    are positive exactly when the hexahedron is positively oriented. Shape (6, cells)."""
    c = corners(P)
    # paths 0 -> e_a -> e_a + e_b -> 6 in VTK's numbering (1 = +i, 3 = +j, 4 = +k), with
    # the sign of the permutation (a, b, c) of the axes
    paths = [((1, 2), +1), ((1, 5), -1), ((3, 2), -1), ((3, 7), +1), ((4, 5), +1), ((4, 7), -1)]
    vols = []
    for (m1, m2), sign in paths:
        a, b, d = c[m1] - c[0], c[m2] - c[0], c[6] - c[0]
        vols.append(sign * np.einsum("ij,ij->i", a, np.cross(b, d)))
    return np.array(vols)


# ---------------------------------------------------------------------------------------
# 1. Overset Boxes, plain and blanked.
h_coarse = np.array([(BOUNDS[2 * a + 1] - BOUNDS[2 * a]) / (DIMS[a] - 1) for a in range(3)])
h_fine = np.array([(FINE[2 * a + 1] - FINE[2 * a]) / (DIMS[a] - 1) for a in range(3)])
off_lattice = [min(abs((FINE[2 * a + s] - BOUNDS[2 * a]) / h_coarse[a]
                       - round((FINE[2 * a + s] - BOUNDS[2 * a]) / h_coarse[a])) for s in (0, 1))
               for a in range(3)]
ft.say("boxes: coarse spacing %s, fine %s; fine faces off the coarse lattice planes by "
       "%s spacings (before the warp)" % (np.round(h_coarse, 4), np.round(h_fine, 4),
                                         np.round(off_lattice, 3)))

fetched, keep = {}, []
for grid in ("Overset Boxes", "Overset Boxes (Blanked)"):
    tag = "[%s]" % grid
    src = phantom(grid, DIMS, Bounds=BOUNDS, FineBoxBounds=FINE, WarpAmplitude=WARP, **GAUSS)
    data = sm.Fetch(src)
    fetched[grid] = data
    keep.append(src)
    ft.check(data.GetNumberOfBlocks() == 2 and names_of(data) == ["Fine Box", "Coarse Box"],
             "%s blocks %s" % (tag, names_of(data)))
    fine, coarse = data.GetBlock(0), data.GetBlock(1)
    ft.check(all(b is not None and b.IsA("vtkStructuredGrid") and grid_dims(b) == DIMS
                 for b in (fine, coarse)),
             "%s both blocks vtkStructuredGrid of Dimensions %s points" % (tag, DIMS))
    Pf, Pc = lattice(fine), lattice(coarse)

    # Fine box: inside FineBoxBounds, each boundary face exactly on its plane.
    lo, hi = np.array(FINE[0::2]), np.array(FINE[1::2])
    inside = bool(np.all(Pf >= lo) and np.all(Pf <= hi))
    faces = [np.all(Pf[:, :, 0, 0] == FINE[0]), np.all(Pf[:, :, -1, 0] == FINE[1]),
             np.all(Pf[:, 0, :, 1] == FINE[2]), np.all(Pf[:, -1, :, 1] == FINE[3]),
             np.all(Pf[0, :, :, 2] == FINE[4]), np.all(Pf[-1, :, :, 2] == FINE[5])]
    ft.check(inside and all(faces), "%s fine box: all points within FineBoxBounds, its 6 "
             "faces exactly planar (%d of 6)" % (tag, sum(bool(f) for f in faces)))
    ft.check(list(fine.GetBounds()) == FINE,
             "%s fine box bounds %s == FineBoxBounds" % (tag, fine.GetBounds()))
    ref = warped_lattice(FINE, DIMS, WARP)
    err_f = float(np.max(np.abs(Pf - ref)))
    moved = float(np.max(np.abs(Pf - warped_lattice(FINE, DIMS, 0.0))))
    # the warp moves interior points by up to about a L/2 (L the box edge): at least half that
    ft.check(err_f <= 1e-14 and moved > 0.5 * WARP * 0.5 * min(hi - lo),
             "%s fine box == warp of its own box (max |diff| %.1e; interior moved by up to %.4f)"
             % (tag, err_f, moved))

    # Coarse box: exactly Bounds, the warp over Bounds.
    cb = [float(Pc[..., a].min()) if s == 0 else float(Pc[..., a].max())
          for a in range(3) for s in (0, 1)]
    ft.check(cb == BOUNDS, "%s coarse box point bounds %s == Bounds" % (tag, cb))
    err_c = float(np.max(np.abs(Pc - warped_lattice(BOUNDS, DIMS, WARP))))
    ft.check(err_c <= 1e-14, "%s coarse box == warp over Bounds (max |diff| %.1e)" % (tag, err_c))
    # mean edge length along each lattice axis (i: axis 2 of the array, j: 1, k: 0)
    edge_f = [float(np.linalg.norm(np.diff(Pf, axis=2 - a), axis=-1).mean()) for a in range(3)]
    edge_c = [float(np.linalg.norm(np.diff(Pc, axis=2 - a), axis=-1).mean()) for a in range(3)]
    ft.check(all(f < c for f, c in zip(edge_f, edge_c)),
             "%s the fine box has the smaller spacing: mean edges %s < %s"
             % (tag, np.round(edge_f, 4), np.round(edge_c, 4)))
    ft.check(all(np.all(hex_volumes(P) > 0) for P in (Pf, Pc)),
             "%s all hexahedra of both boxes positively oriented" % tag)

    for block, what in ((fine, "fine"), (coarse, "coarse")):
        check_density(block, lambda p: gaussian(p, GAUSS["Amplitude"], GAUSS["BackgroundDensity"],
                                                GAUSS["Center"], GAUSS["Width"]),
                      "%s %s box (Gaussian)" % (tag, what))

plain, blanked = fetched["Overset Boxes"], fetched["Overset Boxes (Blanked)"]
ft.check(all(np.array_equal(lattice(plain.GetBlock(b)), lattice(blanked.GetBlock(b)))
             for b in (0, 1)), "blanked kind: the same points as the plain one")
ft.check(all(plain.GetBlock(b).GetPointData().GetNumberOfArrays() == 1 and
             plain.GetBlock(b).GetCellData().GetNumberOfArrays() == 0 for b in (0, 1)),
         "plain kind: Density only (no IBlank, no ghost array)")

# Blanking of the coarse box, from the rule.
fine, coarse = blanked.GetBlock(0), blanked.GetBlock(1)
ghost_name = vtkDataSetAttributes.GhostArrayName()
arrays_ok = all(b.GetPointData().GetArray("IBlank") is not None and
                b.GetPointData().GetArray("IBlank").IsA("vtkIntArray") and
                b.GetCellData().GetArray(ghost_name) is not None and
                b.GetCellData().GetArray(ghost_name).IsA("vtkUnsignedCharArray")
                for b in (fine, coarse))
ft.check(arrays_ok, "blanked kind: point array IBlank (vtkIntArray) and cell array %s "
         "(vtkUnsignedCharArray) on both blocks" % ghost_name)
Pc = lattice(coarse)
hole_lo = np.array(FINE[0::2]) + 1.5 * h_coarse
hole_hi = np.array(FINE[1::2]) - 1.5 * h_coarse
hole = np.all((Pc > hole_lo) & (Pc < hole_hi), axis=-1)            # (nk, nj, ni)
iblank = point_array(coarse, "IBlank").reshape(hole.shape)
ft.check(np.array_equal(iblank, np.where(hole, 0, 1)),
         "coarse IBlank == rule: %d hole points of %d" % (int(hole.sum()), hole.size))
hole_corner = np.array([c for c in corners(hole[..., None].astype(float))])[..., 0] > 0
hidden_ref = np.any(hole_corner, axis=0)
ghost = vtk_to_numpy(coarse.GetCellData().GetArray(ghost_name))
ft.check(np.array_equal(ghost, np.where(hidden_ref, HIDDEN, 0).astype(ghost.dtype)),
         "coarse vtkGhostType == HIDDENCELL (%d) exactly at the cells with a hole vertex: "
         "%d hidden of %d" % (HIDDEN, int(hidden_ref.sum()), ghost.size))
ft.check(np.all(point_array(fine, "IBlank") == 1) and
         np.all(vtk_to_numpy(fine.GetCellData().GetArray(ghost_name)) == 0),
         "fine box: IBlank 1 and ghost 0 everywhere")
cc = np.array(corners(Pc))                                          # (8, cells, 3)
lo, hi = np.array(FINE[0::2]), np.array(FINE[1::2])
cell_in_fine = np.all((cc > lo) & (cc < hi), axis=(0, 2))
fringe = cell_in_fine & ~hidden_ref
ft.check(hidden_ref.sum() > 0 and fringe.sum() > 0,
         "a fringe: %d hidden cells, and %d valid coarse cells lie entirely inside the fine box"
         % (int(hidden_ref.sum()), int(fringe.sum())))
ft.check(np.all(cell_in_fine[hidden_ref]),
         "the fine box covers the hole: every hidden coarse cell lies inside FineBoxBounds")
# The fringe is 0.5 to 1.5 coarse spacings deep (without the warp): measured from each fine
# face to the deepest valid coarse point inside the fine box.
valid_pts = Pc[iblank == 1]
inner = valid_pts[np.all((valid_pts > lo) & (valid_pts < hi), axis=1)]
depth = np.min(np.stack([inner - lo, hi - inner], axis=-1), axis=-1) / h_coarse  # per axis
ft.say("fringe: valid coarse points reach %.2f coarse spacings inside the fine box"
       % float(np.max(np.min(depth, axis=1))))

# ---------------------------------------------------------------------------------------
# 2. Yin-Yang Shell with the Spherical Shell object.
src = phantom("Yin-Yang Shell", YY_DIMS, **SHELL)
yy = sm.Fetch(src)
keep.append(src)
ft.check(yy.GetNumberOfBlocks() == 2 and names_of(yy) == ["Yin", "Yang"],
         "[Yin-Yang] blocks %s" % names_of(yy))
yin, yang = yy.GetBlock(0), yy.GetBlock(1)
ft.check(all(b is not None and b.IsA("vtkStructuredGrid") and grid_dims(b) == YY_DIMS
             for b in (yin, yang)), "[Yin-Yang] both patches vtkStructuredGrid of %s points"
         % YY_DIMS)
C = np.array(SHELL["Center"])
Dy, Dg = lattice(yin) - C, lattice(yang) - C
ri, ro = RADII
worst = 0.0
for D in (Dy, Dg):
    r = np.linalg.norm(D, axis=-1)
    worst = max(worst, float(np.max(np.maximum(ri - r, r - ro) / ro)))
ft.check(worst <= 1e-12, "[Yin-Yang] every point's radius within [r_i, r_o] = %s: worst excess "
         "%.1e of r_o" % (RADII, max(worst, 0.0)))
# Yin's layout: i along phi, j along theta, k along r, uniform, end points as documented.
r = np.linalg.norm(Dy, axis=-1)
phi = np.arctan2(Dy[..., 1], Dy[..., 0])
theta = np.arcsin(Dy[..., 2] / r)
want_phi = -PHI_MAX + 2 * PHI_MAX * np.arange(YY_DIMS[0]) / (YY_DIMS[0] - 1)
want_theta = -THETA_MAX + 2 * THETA_MAX * np.arange(YY_DIMS[1]) / (YY_DIMS[1] - 1)
want_r = ri + (ro - ri) * np.arange(YY_DIMS[2]) / (YY_DIMS[2] - 1)
layout = [float(np.max(np.abs(phi - want_phi[None, None, :]))),
          float(np.max(np.abs(theta - want_theta[None, :, None]))),
          float(np.max(np.abs(r - want_r[:, None, None])))]
ft.check(max(layout) <= 1e-12, "[Yin] i along phi in +-(3pi/4 + 0.1), j along theta in "
         "+-(pi/4 + 0.1), k along r in [r_i, r_o]: max |diff| %.1e, %.1e, %.1e" % tuple(layout))
M = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
err = float(np.max(np.abs(Dg - Dy @ M.T)))
# (to the rounding of adding and subtracting Center)
ft.check(err <= 1e-15 and abs(np.linalg.det(M) - 1.0) < 1e-15,
         "[Yang] == Yin mapped by (x, y, z) -> (-x, z, y) about Center (det +1): max |diff| %.1e"
         % err)
for block, what in ((yin, "Yin"), (yang, "Yang")):
    check_vtk_vertex_order(block, "[%s]" % what)
    vols = hex_volumes(lattice(block))
    ft.check(np.all(vols > 0), "[%s] all %d hexahedra positive (6 tetrahedra each): min 6V "
             "%.3e, max %.3e" % (what, vols.shape[1], vols.min(), vols.max()))
    check_density(block, lambda p: shell(p, SHELL["Amplitude"], SHELL["BackgroundDensity"],
                                         SHELL["Center"], RADII),
                  "[%s] (Spherical Shell)" % what)
rho = np.concatenate([point_array(b, "Density") for b in (yin, yang)])
ft.check(rho.max() > SHELL["BackgroundDensity"] + 0.9 * SHELL["Amplitude"]
         and rho.min() == SHELL["BackgroundDensity"],
         "[Yin-Yang] density spans [background, ~background + A]: [%.6f, %.6f]"
         % (rho.min(), rho.max()))

# Coverage: each direction at least 0.05 rad (of angle) inside the edge of Yin or Yang.
# The patch extents are those of the Yin points (frame of Yin; Yang's frame by M).
phi_max = float(np.max(np.abs(phi)))
theta_max = float(np.max(np.abs(theta)))


def patch_margin(u):
    """Angular distance of unit vectors u inside the edge of the patch |phi| <= phi_max,
    |theta| <= theta_max (negative outside): to the latitude edges theta_max - |theta|, to
    the meridian edges asin(cos(theta) sin(dphi)) (the distance to their great circle)."""
    ph = np.arctan2(u[:, 1], u[:, 0])
    th = np.arcsin(np.clip(u[:, 2], -1.0, 1.0))
    dphi = phi_max - np.abs(ph)
    to_meridian = np.arcsin(np.cos(th) * np.sin(np.clip(dphi, -math.pi / 2, math.pi / 2)))
    return np.minimum(theta_max - np.abs(th), to_meridian)


rng = np.random.default_rng(20240605)
u = rng.normal(size=(4000, 3))
# add the nominal patch corners and edge midpoints of both patches (the hardest directions)
special = []
for ph in (-0.75 * math.pi, 0.0, 0.75 * math.pi):
    for th in (-0.25 * math.pi, 0.0, 0.25 * math.pi):
        special.append([math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph), math.sin(th)])
special = np.array(special)
u = np.concatenate([u / np.linalg.norm(u, axis=1)[:, None], special, special @ M.T])
margin = np.maximum(patch_margin(u), patch_margin(u @ M.T))   # M is its own inverse
ft.check(abs(phi_max - PHI_MAX) <= 1e-12 and abs(theta_max - THETA_MAX) <= 1e-12
         and margin.min() >= 0.05,
         "[Yin-Yang] all %d directions (random, patch corners, edge midpoints) at least 0.05 rad "
         "inside Yin or Yang: worst %.6f rad" % (len(u), margin.min()))
# The header's figure: the least margin is delta, where the nominal edges cross (among the
# special directions: phi = 3pi/4, theta = 0 of Yin is theta = pi/4 of Yang).
ft.check(abs(margin.min() - DELTA) <= 1e-12 and np.all(margin[:4000] > DELTA - 1e-12),
         "[Yin-Yang] the least margin is delta = %g rad (header): %.15f" % (DELTA, margin.min()))

# Every point of the shell, short of the outer flat faces' sag, lies in a cell of a patch.
step = max(2 * PHI_MAX / (YY_DIMS[0] - 1), 2 * THETA_MAX / (YY_DIMS[1] - 1))
sag = ro * (1.0 - math.cos(step))           # generous: a whole diagonal step, not half
locators = []
for block in (yin, yang):
    loc = vtkStaticCellLocator()
    loc.SetDataSet(block)
    loc.BuildLocator()
    locators.append(loc)
dirs = rng.normal(size=(2000, 3))
dirs /= np.linalg.norm(dirs, axis=1)[:, None]
radii = rng.uniform(ri, ro - sag, size=len(dirs))
points = C + dirs * radii[:, None]
missing = sum(1 for p in points if all(loc.FindCell(list(p)) < 0 for loc in locators))
both = sum(1 for p in points if all(loc.FindCell(list(p)) >= 0 for loc in locators))
ft.check(missing == 0, "[Yin-Yang] %d random points of the shell (r_i <= r <= r_o - %.4f) all "
         "inside a cell: %d outside both patches, %d in both" % (len(points), sag, missing, both))

# ---------------------------------------------------------------------------------------
# 3. Pieces, as P MPI ranks ask for them: rank p holds blocks [p*2/P, (p+1)*2/P), the same
#    structure and names everywhere, and together exactly the one-piece blocks.
cases = [("Overset Boxes (Blanked)", DIMS, dict(Bounds=BOUNDS, FineBoxBounds=FINE, **GAUSS),
          blanked), ("Yin-Yang Shell", YY_DIMS, SHELL, yy)]
for grid, dims, props, whole in cases:
    src = phantom(grid, dims, **props)
    algo = src.GetClientSideObject()
    for P in (1, 2, 3):
        held, ok = [], True
        for p in range(P):
            algo.UpdatePiece(p, P, 0)
            out = algo.GetOutputDataObject(0)
            ok = ok and names_of(out) == names_of(whole)
            mine = [b for b in range(out.GetNumberOfBlocks()) if out.GetBlock(b) is not None]
            ok = ok and mine == list(range(p * 2 // P, (p + 1) * 2 // P))
            for b in mine:
                ok = ok and np.array_equal(lattice(out.GetBlock(b)), lattice(whole.GetBlock(b)))
                ok = ok and np.array_equal(point_array(out.GetBlock(b), "Density"),
                                           point_array(whole.GetBlock(b), "Density"))
            held += mine
        ft.check(ok and sorted(held) == [0, 1],
                 "[%s] %d piece(s): blocks [p*2/P, (p+1)*2/P) per piece, names on all, each block "
                 "once and identical to the whole: %s" % (grid, P, held))
    ps.Delete(src)

# ---------------------------------------------------------------------------------------
# 4. Invalid parameters: a message naming the property, an empty output, and the source
#    working again once fixed. Also what the kinds ignore is not checked.
def expect_error(what, src, word, fix):
    out, text = ft.run_capturing(src)
    ft.check(out.GetNumberOfBlocks() == 0 and word in text and "ERR" in text,
             "%s rejected: %d blocks, error names %s: %s" % (
                 what, out.GetNumberOfBlocks(), word,
                 [line for line in text.splitlines() if word in line][:1]))
    fix()
    out, text = ft.run_capturing(src)
    ft.check(out.GetNumberOfBlocks() == 2 and out.GetBlock(0).GetNumberOfPoints() > 0
             and "ERR" not in text, "%s: works again once fixed (%d blocks)"
             % (what, out.GetNumberOfBlocks()))


small = [6, 5, 4]
for bad in ([0.9, 0.4], [0.5, 0.5], [-0.1, 0.9], [0.4, float("inf")]):
    src = ps.FlowImagingPhantom(GridType="Yin-Yang Shell", Dimensions=small,
                                **dict(SHELL, ShellRadii=bad))
    expect_error("Yin-Yang ShellRadii %s" % bad, src, "ShellRadii",
                 lambda: setattr(src, "ShellRadii", RADII))
    ps.Delete(src)
# the object alone checks them too (on a grid that does not use them)
src = ps.FlowImagingPhantom(GridType="Overset Boxes", Dimensions=small,
                            **dict(SHELL, ShellRadii=[1.0, 0.2]))
expect_error("Spherical Shell object, ShellRadii (1, 0.2)", src, "ShellRadii",
             lambda: setattr(src, "ShellRadii", RADII))
ps.Delete(src)
for bad in ([-1.2, 0.4, -0.4, 0.4, -0.4, 0.4],      # x min below Bounds
            [-0.4, 0.4, -0.4, 1.0, -0.4, 0.4],      # y max on the Bounds face: not strictly inside
            [-0.4, 0.4, -0.4, 0.4, 0.4, -0.4],      # z inverted
            [-0.4, 0.4, -0.4, 0.4, 0.3, 0.3]):      # z empty
    for grid in ("Overset Boxes", "Overset Boxes (Blanked)"):
        src = ps.FlowImagingPhantom(GridType=grid, Dimensions=small, FineBoxBounds=bad)
        expect_error("[%s] FineBoxBounds %s" % (grid, bad), src, "FineBoxBounds",
                     lambda: setattr(src, "FineBoxBounds", [-0.45, 0.45] * 3))
        ps.Delete(src)
# ignored settings are not checked: Bounds (inverted) for the Yin-Yang Shell, FineBoxBounds
# (outside Bounds) for it too, Width 0 for the Spherical Shell.
src = ps.FlowImagingPhantom(GridType="Yin-Yang Shell", Dimensions=small,
                            Bounds=[1, -1, 1, -1, 1, -1], FineBoxBounds=[-5, 5] * 3,
                            **dict(SHELL, Width=0.0))
out, text = ft.run_capturing(src)
ft.check(out.GetNumberOfBlocks() == 2 and "ERR" not in text,
         "Yin-Yang ignores Bounds and FineBoxBounds, the Spherical Shell Width: %d blocks, no "
         "error" % out.GetNumberOfBlocks())
ps.Delete(src)

for src in keep:
    ps.Delete(src)
ft.say("wall time %.1f s" % (time.perf_counter() - T_START))
ft.finish()
