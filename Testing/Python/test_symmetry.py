"""Symmetry planes and periodic sectors (Documentation/physics.md section 10): a half,
quarter or sector model with its SymmetryPlanes / PeriodicCopies gives the image of the
whole object, which the test builds itself and images without them.

1. Half model, image data: the phantom's Gaussian (33^3 points on [-1, 1]^3, centred on
   x = 0) cut at the plane with ExtractSubset, so the plane's points are the grid's own.
   Every mode (OPD, schlieren and shadowgraph with field- and image-space derivatives,
   interferogram) in views along -z and +y (rays parallel to the plane; the odd
   resolution puts a column of rays in it), along -x (across it) and oblique: the image
   equals the full model's to 1e-12 of its maximum (both sum the same chords in another
   order, and the mirror's points are the full grid's to the last bit: x - 2x = -x).
   Without the mirror layers of the derivatives the differences at the plane would be
   one-sided: measured with the layers turned off, the schlieren then differs by 3.1e-2
   and the shadowgraph by 1.0e-2 (here, in sections 4 and 5 and on the blunt fin).
   The closed-form Gaussian (flowimaging_testing.py) then checks the half model's error
   is the full model's, within test_closed_form.py's C (h/sigma)^2.
2. Half model, unstructured hexahedra built here in numpy (the full grid's cells with
   x >= 0; the full grid's x = -x of the half's), and cells with inverted orientation
   (every hexahedron's two quads swapped: negative volume): least-squares derivatives
   across the plane, and the core's handling of negative-volume cells.
3. A plane through the middle of a cell layer (34^3 points): the straddling layer is in
   the half model and in its mirror; 'Finest Cell' and 'Block Order' count it once (the
   full model to 1e-12), 'Count All' twice (it must differ by that layer's OPD).
4. Quarter model with two perpendicular planes = the full model, every derivative mode.
5. A periodic sector (1/6 of an annulus, structured, built here) with PeriodicCopies 6
   equals the full annulus built here (the same angles, its seam closed) to 5e-8 of the
   maximum. Periodic copies round their points to 2^-30 of the scene's size (so that
   the copies' shared faces are the same points; physics.md section 10), which moves
   points by up to 2^-31 x 2 = 9.3e-10, 1.5e-8 of a cell (h = 0.0625): the OPD moves
   by a few 1e-9 relative, image-space differences over a cell amplify that a few times
   (measured 2.4e-9 and 1.7e-8). Field-space derivatives across the seams: structured
   (periodic ghost layers) away from the annulus block's own seam, unstructured
   (MergeBlocks, a closed annulus) everywhere.
6. The blunt fin (PLOT3D) mirrored across its symmetry plane y = 0 equals the image of
   the whole fin's grid built here (one block: the grid's reflection in front of it
   along i) in every view and derivative mode; sum(OPD dA) is twice the half model's
   (conservation, to 2 x 2e-3: the pixel sum's midpoint rule as in
   test_blunt_fin_conservation.py, and the ~1e-4 by which the mirror's quad splits,
   chosen from its own coordinates as a grid of the whole fin would, change the
   interpolant's integral); along -z, with a row of rays in the plane, the two halves of
   the image hold the same sum (to 2e-3) and mirror each other up to those splits.
7. Refusals with a message, all settings restored afterwards; field data; a changed
   plane on the same filter (kept quad diagonals and derivatives keyed by the instance)
   and a new view of the same scene (the kept diagonals of both instances reused).
Also in section 1: fixed step, supersampling, species, cell data and the physical scale
in every instance; in section 2: blanked cells (HIDDENCELL) mirrored with the data.
"""
import math

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_HEXAHEDRON, vtkUnstructuredGrid
from vtkmodules.vtkCommonCore import vtkIdTypeArray
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkDataSetAttributes

import flowimaging_testing as ft

ft.load_plugin()

K = ft.K_AIR
AMP, SIGMA = 0.5, 0.3
N = 33
H = 2.0 / (N - 1)
EXACT = 1e-12
C_OPD, C_DEFL, C_LAP = 0.55, 2.3, 5.0  # test_closed_form.py, C of C (h/sigma)^2
DENSITY = ["POINTS", "Density"]
VIEWS = [("-z", [0, 0, -1], [0, 1, 0]), ("+y", [0, 1, 0], [0, 0, 1]),
         ("-x", [-1, 0, 0], [0, 1, 0]), ("oblique", [1, -0.6, -1.3], [0.2, 1, 0])]
MODES = [("Optical Path Difference", "Field Space", "OpticalPathDifference"),
         ("Schlieren", "Field Space", "Deflection"),
         ("Schlieren", "Image Space", "Deflection"),
         ("Shadowgraph", "Field Space", "LaplacianOPD"),
         ("Shadowgraph", "Image Space", "LaplacianOPD"),
         ("Interferogram", "Field Space", "Intensity")]
RES = [45, 41]  # odd: a column (row) of rays through the image centre, on the plane


def max_rel(got, expected):
    top = float(np.abs(expected).max())
    return float(np.abs(got - expected).max()) / top if top > 0 else float("inf")


def phantom(n=N, center=(0.0, 0.1, -0.05)):
    src = ps.FlowImagingPhantom(GridType="Image Data", ObjectType="Gaussian",
                                Dimensions=[n, n, n], Amplitude=AMP, BackgroundDensity=1.0,
                                Center=list(center), Width=SIGMA)
    src.UpdatePipeline()
    return src


def subset(src, voi):
    s = ps.ExtractSubset(Input=src, VOI=voi)
    s.UpdatePipeline()
    return s


def compare_models(label, full, half, planes, views=VIEWS, modes=MODES, tol=EXACT, **kw):
    """Every view and mode: the half (quarter) model with its planes against the full one."""
    worst = 0.0
    for vname, d, up in views:
        for mode, method, array in modes:
            props = dict(OpticalMode=mode, DerivativeMethod=method, ViewDirection=d, ViewUp=up,
                         Resolution=RES, ReferenceDensity=1.0, **kw)
            a = ft.render(full, DENSITY, **props)
            b = ft.render(half, DENSITY, SymmetryPlanes=planes, **props)
            diff = max_rel(b[array], a[array])
            worst = max(worst, diff)
            ft.check(diff <= tol, "%s, %s, %s (%s): %s equals the full model's (max rel. diff "
                     "%.1e <= %.0e)" % (label, vname, mode, method, array, diff, tol))
    return worst


# --- 1. Half model, image data -------------------------------------------------------
full = phantom()
half = subset(full, [N // 2, N - 1, 0, N - 1, 0, N - 1])
ft.check(half.GetDataInformation().GetBounds()[0] == 0.0, "the half model starts at x = 0")
worst = compare_models("half image data", full, half, [0, 0, 0, 1, 0, 0])
ft.say("     half model (image data): max rel. diff over all views and modes %.1e" % worst)

# The plane is seen once: rays lying in it (the central column) have the full model's OPD.
props = dict(OpticalMode="Shadowgraph", ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0],
             Resolution=RES, ReferenceDensity=1.0, ImageSize=[2.0, 2.0],
             UseInputCenter=0, ImageCenter=[0.0, 0.0, 0.0])
a = ft.render(full, DENSITY, **props)
b = ft.render(half, DENSITY, SymmetryPlanes=[0, 0, 0, 1, 0, 0], **props)
alone = ft.render(half, DENSITY, **props)
mid = RES[0] // 2
ft.check(abs(a.S[0, mid]) < 1e-15, "the central ray column lies in the plane x = 0")
ft.check(max_rel(b["OpticalPathDifference"][:, mid], a["OpticalPathDifference"][:, mid]) <= EXACT,
         "rays lying in the plane are counted once (OPD of the central column)")
ft.check(max_rel(b["LaplacianOPD"], a["LaplacianOPD"]) <= EXACT,
         "shadowgraph with an explicit image plane equals the full model's")
ft.check(b.field["SceneInstances"] == 2 and alone.field["SceneInstances"] == 1,
         "field data SceneInstances: %s with one plane, %s without"
         % (b.field["SceneInstances"], alone.field["SceneInstances"]))
m = np.asarray(b.field["SceneInstanceTransforms"], float).reshape(-1, 12)
ft.check(np.allclose(m[0], [1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]) and
         np.allclose(m[1], [-1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]),
         "SceneInstanceTransforms: the identity and the mirror x -> -x")
ft.check(b.field["NumberOfOverlapCandidateCells"] == 0 and
         b.field["NumberOfOverlapStretches"] == 0,
         "instances that touch at the plane are never overlap candidates")

# Other settings in every instance: fixed-step sampling (the automatic step is the whole
# object's: its bounds and cells), supersampling, a species mixture, cell data (constant
# per cell, image-space derivatives), the physical scale.
frac = ps.Calculator(Input=full, ResultArrayName="Y1", Function="0.25+0.5*coordsX*coordsX")
half_frac = subset(frac, [N // 2, N - 1, 0, N - 1, 0, N - 1])
cells = ps.PointDatatoCellData(Input=full)
half_cells = subset(cells, [N // 2, N - 1, 0, N - 1, 0, N - 1])
VARIANTS = [("fixed step", full, half, DENSITY, dict(IntegrationMethod="Fixed Step")),
            ("supersampling 3", full, half, DENSITY, dict(Supersampling=3)),
            ("species", frac, half_frac, DENSITY, dict(Species=["Y1", "4e-4"])),
            ("cell data", cells, half_cells, ["CELLS", "Density"], dict()),
            ("physical scale", full, half, DENSITY, dict(IntensityScale="Physical",
                                                         ScreenDistance=0.2))]
for label, whole_model, half_model, density, extra in VARIANTS:
    for mode, array in (("Optical Path Difference", "OpticalPathDifference"),
                        ("Schlieren", "Deflection"), ("Shadowgraph", "Intensity")):
        props = dict(OpticalMode=mode, ViewDirection=[1, -0.6, -1.3], ViewUp=[0.2, 1, 0],
                     Resolution=[33, 31], ReferenceDensity=1.0, **extra)
        a = ft.render(whole_model, density, **props)
        b = ft.render(half_model, density, SymmetryPlanes=[0, 0, 0, 1, 0, 0], **props)
        ft.check(max_rel(b[array], a[array]) <= EXACT,
                 "half image data, %s, %s: %s equals the full model's (%.1e)"
                 % (label, mode, array, max_rel(b[array], a[array])))

# Against the closed form: the half model's error is the full model's.
t = {"OpticalPathDifference": C_OPD, "Deflection": C_DEFL, "LaplacianOPD": C_LAP}
for mode, array, index in (("Optical Path Difference", "OpticalPathDifference", 0),
                           ("Schlieren", "Deflection", 1), ("Shadowgraph", "LaplacianOPD", 3)):
    d, up = [1, -0.6, -1.3], [0.2, 1, 0]
    props = dict(OpticalMode=mode, ViewDirection=d, ViewUp=up, Resolution=[64, 64],
                 ReferenceDensity=1.0)
    img = ft.render(half, DENSITY, SymmetryPlanes=[0, 0, 0, 1, 0, 0], **props)
    ref = ft.render(full, DENSITY, **props)
    closed = ft.gaussian_fields(img, K, AMP, [SIGMA] * 3, [0.0, 0.1, -0.05],
                                img.field["ImageCenter"], d, up)
    got = img[array][..., 0] if array == "Deflection" else img[array]
    base = ref[array][..., 0] if array == "Deflection" else ref[array]
    err, err_full = ft.rel_l2(got, closed[index]), ft.rel_l2(base, closed[index])
    tol = t[array] * (H / SIGMA) ** 2
    ft.check(err <= tol and abs(err - err_full) <= 1e-9 * err_full,
             "half model %s against the closed form: rel. L2 %.3e (full model %.3e) <= %.3e"
             % (array, err, err_full, tol))


# --- 2. Unstructured hexahedra, and cells of negative volume ---------------------------
def hex_grid(xs, ys, zs, inverted=False, blank=False):
    """An unstructured grid of hexahedra on the tensor grid xs x ys x zs, with the
    Gaussian's density; `inverted`: every cell's two quads swapped (negative volume);
    `blank`: the cells whose centre has |x| < 0.3 and y > 0.2 marked HIDDENCELL."""
    X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
    nx, ny, nz = len(xs), len(ys), len(zs)
    pts = np.stack([X, Y, Z], -1).transpose(2, 1, 0, 3).reshape(-1, 3)  # i fastest
    c = np.array([0.0, 0.1, -0.05])
    rho = 1.0 + AMP * np.exp(-np.sum((pts - c) ** 2, 1) / SIGMA ** 2)
    i, j, k = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), np.arange(nz - 1), indexing="ij")
    i, j, k = [a.transpose(2, 1, 0).ravel() for a in (i, j, k)]
    p = i + nx * (j + ny * k)
    sj, sk = nx, nx * ny
    hexes = np.stack([p, p + 1, p + 1 + sj, p + sj, p + sk, p + 1 + sk, p + 1 + sj + sk,
                      p + sj + sk], 1)
    if inverted:
        hexes = hexes[:, [4, 5, 6, 7, 0, 1, 2, 3]]
    grid = vtkUnstructuredGrid()
    vp = vtkPoints()
    vp.SetData(numpy_to_vtk(np.ascontiguousarray(pts), deep=1))
    grid.SetPoints(vp)
    conn = np.hstack([np.full((len(hexes), 1), 8), hexes]).astype(np.int64).ravel()
    cells = vtkCellArray()
    ids = vtkIdTypeArray()
    ids.DeepCopy(numpy_to_vtk(conn, deep=1, array_type=ids.GetDataType()))
    cells.SetCells(len(hexes), ids)
    grid.SetCells(VTK_HEXAHEDRON, cells)
    a = numpy_to_vtk(rho, deep=1)
    a.SetName("Density")
    grid.GetPointData().AddArray(a)
    if blank:
        centre = pts[hexes].mean(axis=1)
        hidden = (np.abs(centre[:, 0]) < 0.3) & (centre[:, 1] > 0.2)
        g = numpy_to_vtk((hidden * vtkDataSetAttributes.HIDDENCELL).astype(np.uint8), deep=1)
        g.SetName(vtkDataSetAttributes.GhostArrayName())
        grid.GetCellData().AddArray(g)
    return grid


NU = 17
hu = 2.0 / (NU - 1)
xs = hu * (np.arange(NU) - NU // 2)  # symmetric to the bit: x_{-i} = -x_i
full_u = ft.producer(hex_grid(xs, xs, xs))
half_u = ft.producer(hex_grid(xs[NU // 2:], xs, xs))
inv_u = ft.producer(hex_grid(xs, xs, xs, inverted=True))
blank_full = ft.producer(hex_grid(xs, xs, xs, blank=True))
blank_half = ft.producer(hex_grid(xs[NU // 2:], xs, xs, blank=True))
UMODES = [m for m in MODES if m[1] == "Field Space"]
worst = compare_models("half unstructured", full_u, half_u, [0, 0, 0, 1, 0, 0],
                       views=VIEWS[::3] + VIEWS[2:3], modes=UMODES)
ft.say("     half model (unstructured): max rel. diff %.1e" % worst)
worst = compare_models("half unstructured, blanked", blank_full, blank_half, [0, 0, 0, 1, 0, 0],
                       views=VIEWS[3:], modes=UMODES[:3])
img = ft.render(blank_half, DENSITY, SymmetryPlanes=[0, 0, 0, 1, 0, 0], Resolution=RES)
ft.check(img.field["NumberOfCellsSkipped"] > 0, "(%d blanked cells in the half model)"
         % img.field["NumberOfCellsSkipped"])
for mode, method, array in UMODES[:1] + UMODES[2:3]:
    props = dict(OpticalMode=mode, ViewDirection=[1, -0.6, -1.3], ViewUp=[0.2, 1, 0],
                 Resolution=RES, ReferenceDensity=1.0)
    a = ft.render(full_u, DENSITY, **props)
    b = ft.render(inv_u, DENSITY, **props)
    ft.check(max_rel(b[array], a[array]) <= EXACT and b.field["NumberOfCellsCollapsed"] == 0,
             "cells of negative volume image as their positive twins (%s, max rel. diff %.1e)"
             % (mode, max_rel(b[array], a[array])))

# --- 3. A plane through a cell layer: the straddling cells are counted once ------------
full34 = phantom(34)
half34 = subset(full34, [16, 33, 0, 33, 0, 33])  # x from -h/2: the layer [-h/2, h/2]
ft.check(half34.GetDataInformation().GetBounds()[0] < 0, "the half model straddles x = 0")
props = dict(OpticalMode="Optical Path Difference", ViewDirection=[1, -0.6, -1.3],
             ViewUp=[0.2, 1, 0], Resolution=RES, ReferenceDensity=1.0)
a = ft.render(full34, DENSITY, **props)
for rule in ("Finest Cell", "Block Order"):
    b = ft.render(half34, DENSITY, SymmetryPlanes=[0, 0, 0, 1, 0, 0], OverlapRule=rule, **props)
    ft.check(max_rel(b["OpticalPathDifference"], a["OpticalPathDifference"]) <= EXACT,
             "straddling layer, %s: the full model (max rel. diff %.1e, %d overlap stretches)"
             % (rule, max_rel(b["OpticalPathDifference"], a["OpticalPathDifference"]),
                b.field["NumberOfOverlapStretches"]))
b = ft.render(half34, DENSITY, SymmetryPlanes=[0, 0, 0, 1, 0, 0], OverlapRule="Count All", **props)
layer = ft.render(subset(full34, [16, 17, 0, 33, 0, 33]), DENSITY, ImageSize=a.field["ImageSize"],
                  UseInputCenter=0, ImageCenter=a.field["ImageCenter"], **props)
ft.check(max_rel(b["OpticalPathDifference"] - a["OpticalPathDifference"],
                 layer["OpticalPathDifference"]) <= 1e-9,
         "straddling layer, Count All: the full model plus the layer once more")

# --- 4. Quarter model with two planes ---------------------------------------------------
full_q = phantom(center=(0.0, 0.0, -0.05))
quarter = subset(full_q, [N // 2, N - 1, N // 2, N - 1, 0, N - 1])
worst = compare_models("quarter", full_q, quarter, [0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0],
                       views=VIEWS[::2] + VIEWS[3:], modes=MODES[:2] + MODES[3:4])
ft.say("     quarter model: max rel. diff %.1e" % worst)
img = ft.render(quarter, DENSITY, SymmetryPlanes=[0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0],
                Resolution=RES)
ft.check(img.field["SceneInstances"] == 4, "two planes: 4 instances")


# --- 5. A periodic sector of an annulus -------------------------------------------------
def annulus(copies, sectors, cells_per_sector=8, nr=9, nz=9):
    """Structured grid over r in [0.5, 1], z in [-0.4, 0.4] and `sectors` of the 2 pi /
    `copies` sectors (angles k 2 pi / (copies cells_per_sector)); density periodic in the
    angle with period 2 pi / copies (and not symmetric within a sector)."""
    nt = sectors * cells_per_sector + 1
    theta = 2.0 * math.pi * np.arange(nt) / (copies * cells_per_sector)
    r = np.linspace(0.5, 1.0, nr)
    z = np.linspace(-0.4, 0.4, nz)
    Z, T, R = np.meshgrid(z, theta, r, indexing="ij")  # (k, j, i)
    pts = np.stack([R * np.cos(T), R * np.sin(T), Z], -1)
    if sectors == copies:  # closed: the last angle's points are the first's (2 pi = 0)
        pts[:, -1] = pts[:, 0]
    rho = 1.0 + 0.4 * np.exp(-((R - 0.75) ** 2 + Z ** 2) / 0.15 ** 2) * \
        (1.0 + 0.5 * np.cos(copies * T) + 0.3 * np.sin(copies * T))
    return ft.producer(ft.structured_grid(pts, {"Density": rho}))


COPIES = 6
PERIODIC = 5e-8
sector = annulus(COPIES, 1)
ring = annulus(COPIES, COPIES)
for vname, d, up in (("-z", [0, 0, -1], [0, 1, 0]), ("oblique", [0.3, -0.5, -1], [0, 1, 0]),
                     ("+x", [1, 0, 0], [0, 0, 1])):
    for mode, method, array in (MODES[0], MODES[2], MODES[4]):
        props = dict(OpticalMode=mode, DerivativeMethod=method, ViewDirection=d, ViewUp=up,
                     Resolution=RES, ReferenceDensity=1.0)
        a = ft.render(ring, DENSITY, **props)
        b = ft.render(sector, DENSITY, PeriodicCopies=COPIES, AxisDirection=[0, 0, 2], **props)
        diff = max_rel(b[array], a[array])
        ft.check(diff <= PERIODIC, "sector x %d, %s, %s (%s): the annulus (max rel. diff %.1e)"
                 % (COPIES, vname, mode, method, diff))
ft.check(b.field["SceneInstances"] == COPIES, "PeriodicCopies 6: 6 instances")
ft.check(b.field["NumberOfOverlapStretches"] == 0 and b.field["NumberOfOverlapCandidateCells"] == 0,
         "sectors that share faces do not overlap, and no cell is an overlap candidate (%d)"
         % b.field["NumberOfOverlapCandidateCells"])
# Field-space derivatives across the seams. Structured: the annulus block has a seam of
# its own at angle 0 (one-sided differences there), so pixels within 0.35 rad of it are
# left out; the sector's seams at k pi / 3 elsewhere must be central (periodic ghost
# layers). Unstructured (MergeBlocks merges the annulus's coincident seam points: no seam
# at all): least squares across the copies' seams, whose points match bit for bit.
ring_u = ps.MergeBlocks(Input=ring)
sector_u = ps.MergeBlocks(Input=sector)
for mode, array in (("Schlieren", "Deflection"), ("Shadowgraph", "LaplacianOPD")):
    props = dict(OpticalMode=mode, ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0], Resolution=RES,
                 ReferenceDensity=1.0)
    a = ft.render(ring, DENSITY, **props)
    b = ft.render(sector, DENSITY, PeriodicCopies=COPIES, AxisDirection=[0, 0, 1], **props)
    away = np.abs(np.arctan2(a.T, a.S)) > 0.35
    if a[array].ndim == 3:
        away = away[..., None].repeat(2, -1)
    diff = max_rel(b[array][away], a[array][away])
    ft.check(diff <= PERIODIC, "sector x %d, %s field space, away from the annulus's own seam: "
             "the annulus (max rel. diff %.1e)" % (COPIES, mode, diff))
    a = ft.render(ring_u, DENSITY, **props)
    b = ft.render(sector_u, DENSITY, PeriodicCopies=COPIES, AxisDirection=[0, 0, 1], **props)
    diff = max_rel(b[array], a[array])
    ft.check(diff <= PERIODIC, "unstructured sector x %d, %s field space: the closed annulus "
             "(max rel. diff %.1e)" % (COPIES, mode, diff))

# --- 6. The blunt fin mirrored across its symmetry plane y = 0 --------------------------
reader = ps.PLOT3DReader(FileName=ft.DATA + "/bluntfinxyz.bin",
                         QFileName=[ft.DATA + "/bluntfinq.bin"])
reader.UpdatePipeline()
fb = np.array(reader.GetDataInformation().GetBounds(), float)
ft.check(fb[2] == 0.0, "the blunt fin's grid lies on one side of y = 0")
FIN = [0, 0, 0, 0, 1, 0]
# The whole fin, independently: one curvilinear block of 79 x 32 x 32 points, the grid's
# points and densities with their reflection (y -> -y) in front of them along i (the
# face i = 0 lies on the plane; i reversed keeps the block right-handed).
from paraview import servermanager  # noqa: E402
fin = servermanager.Fetch(reader).GetBlock(0)
fp, fa = ft.structured_arrays(fin, ["Density"])
fp = fp.astype(float)
mirror = fp[:, :, :0:-1].copy()
mirror[..., 1] = -mirror[..., 1]
whole = ft.producer(ft.structured_grid(np.concatenate([mirror, fp], axis=2),
                                     {"Density": np.concatenate(
                                         [fa["Density"][:, :, :0:-1], fa["Density"]],
                                         axis=2).astype(float)}))
for vname, d, up in (("-y", [0, -1, 0], [0, 0, 1]), ("-z", [0, 0, -1], [0, 1, 0]),
                     ("oblique", [1, -0.6, -1.3], [0.2, 1, 0])):
    props = dict(OpticalMode="Optical Path Difference", ViewDirection=d, ViewUp=up,
                 Resolution=[300, 301], ReferenceDensity=0.0)
    m = ft.render(reader, DENSITY, SymmetryPlanes=FIN, **props)
    w = ft.render(whole, DENSITY, **props)
    ft.check(max_rel(m["OpticalPathDifference"], w["OpticalPathDifference"]) <= EXACT,
             "blunt fin mirrored, %s: the image of the whole fin's grid (%.1e)"
             % (vname, max_rel(m["OpticalPathDifference"], w["OpticalPathDifference"])))
    geometry = dict(ImageSize=m.field["ImageSize"], UseInputCenter=0,
                    ImageCenter=m.field["ImageCenter"])
    h = ft.render(reader, DENSITY, **dict(props, **geometry))
    # The mirror's cells split their quads from their own coordinates (as a grid of the
    # whole fin would), so its interpolant's integral differs from the half's by the
    # ~1e-4 a split makes (test_blunt_fin_conservation.py), besides the pixel sum's.
    ratio = ft.pixel_sum(m) / ft.pixel_sum(h)
    ft.check(abs(ratio - 2.0) <= 2 * 2e-3, "blunt fin, %s: sum OPD dA mirrored / half = %.6f (2)"
             % (vname, ratio))
    if vname == "-z":
        opd = m["OpticalPathDifference"]
        mid = opd.shape[0] // 2
        ft.check(abs(m.T[mid, 0]) < 1e-12, "the central row of rays lies in the plane")
        upper, lower = opd[mid + 1:].sum(), opd[:mid].sum()
        ft.check(abs(upper / lower - 1.0) <= 2e-3 and
                 max_rel(opd[::-1, :], opd) <= 0.05,
                 "blunt fin along -z: the image is mirror-symmetric about the plane (halves' "
                 "sums %.2e apart; max rel. asymmetry %.1e, the splits')"
                 % (upper / lower - 1.0, max_rel(opd[::-1, :], opd)))
for mode, array in (("Schlieren", "Deflection"), ("Shadowgraph", "LaplacianOPD")):
    props = dict(OpticalMode=mode, ViewDirection=[1, -0.6, -1.3], ViewUp=[0.2, 1, 0],
                 Resolution=[200, 151], ReferenceDensity=1.0)
    m = ft.render(reader, DENSITY, SymmetryPlanes=FIN, **props)
    w = ft.render(whole, DENSITY, **props)
    ft.check(max_rel(m[array], w[array]) <= 1e-9,
             "blunt fin mirrored, %s (field space): the whole fin's grid (%.1e)"
             % (mode, max_rel(m[array], w[array])))

# --- 7. Refusals, field data, a changed plane on the same filter ------------------------
BAD = [("a zero normal", dict(SymmetryPlanes=[0, 0, 0, 0, 0, 0]), "non-zero finite normal"),
       ("4 planes", dict(SymmetryPlanes=[0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1,
                                         0, 0, 0, 1, 1, 0]), "at most 3"),
       ("parallel planes", dict(SymmetryPlanes=[0, 0, 0, 1, 0, 0, 1, 0, 0, -2, 0, 0]),
        "parallel"),
       ("PeriodicCopies 0", dict(PeriodicCopies=0), "out of range"),
       ("PeriodicCopies 2000", dict(PeriodicCopies=2000), "out of range"),
       ("a zero axis", dict(PeriodicCopies=4, AxisDirection=[0, 0, 0]), "AxisDirection"),
       ("Planar with planes", dict(SceneModel="Planar", SymmetryPlanes=[0, 0, 0, 1, 0, 0]),
        "Volume scene model")]
f = ps.ComputationalFlowImaging(Input=half, DensityArray=DENSITY, Resolution=[16, 16],
                                OpticalMode="Optical Path Difference", ReferenceDensity=1.0)
good, _ = ft.run_capturing(f)
for label, settings, words in BAD:
    for key, value in settings.items():
        setattr(f, key, value)
    out, messages = ft.run_capturing(f)
    ft.check(out.GetNumberOfPoints() == 0 and words in messages,
             "refused: %s (message names it: %s)" % (label, words in messages))
    f.SymmetryPlanes = []
    f.PeriodicCopies = 1
    f.AxisDirection = [1, 0, 0]
    f.SceneModel = "Volume"
out, messages = ft.run_capturing(f)
ft.check(out.GetNumberOfPoints() == 16 * 16 and "ERROR" not in messages,
         "after the refusals the filter images again")
# The same filter with a plane, then another plane: kept diagonals and derivatives are
# keyed by the instance, so each update equals a fresh filter's image.
f.OpticalMode = "Shadowgraph"
for plane in ([0, 0, 0, 1, 0, 0], [1, 0, 0, -1, 0, 0], [0, 0, 0, 1, 0, 0]):
    f.SymmetryPlanes = plane
    kept = ft.Image(f)
    fresh = ft.render(half, DENSITY, SymmetryPlanes=plane, CacheBetweenUpdates=0,
                      Resolution=[16, 16], OpticalMode="Shadowgraph", ReferenceDensity=1.0)
    ft.check(np.array_equal(kept["LaplacianOPD"], fresh["LaplacianOPD"]),
             "plane %s on a kept filter: the fresh filter's image (reused diagonals %s)"
             % (plane, kept.field["ReusedQuadDiagonals"]))
# A new view of the same scene reuses the kept quad diagonals of every instance (the data
# and the mirror) and the world derivatives of the data, and gives a fresh filter's image.
f.ViewDirection = [0.3, -1, -0.4]
kept = ft.Image(f)
fresh = ft.render(half, DENSITY, SymmetryPlanes=[0, 0, 0, 1, 0, 0], CacheBetweenUpdates=0,
                  Resolution=[16, 16], OpticalMode="Shadowgraph", ReferenceDensity=1.0,
                  ViewDirection=[0.3, -1, -0.4])
ft.check(kept.field["ReusedQuadDiagonals"] == 2 and kept.field["ReusedWorldDerivatives"] == 1 and
         np.array_equal(kept["LaplacianOPD"], fresh["LaplacianOPD"]),
         "a new view reuses the diagonals of 2 instances (%s) and 1 block's derivatives (%s)"
         % (kept.field["ReusedQuadDiagonals"], kept.field["ReusedWorldDerivatives"]))
ps.Delete(f)
ft.finish()
