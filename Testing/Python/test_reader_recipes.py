"""The reader recipes of Testing/Data/RECIPES.md, each run as written there and checked
against an expected value computed independently (numpy on the reader's own output, or
ParaView's IntegrateVariables). For parallel rays the image-plane integral of the OPD is a
volume integral over the cells the filter counts:

    sum_pixels OPD * pixel area = K * integral over counted cells of (rho - rho0) dV

(up to the midpoint rule of the pixel sum), so the pixel sum tells which cells were used.

1. PLOT3D with IBLANK (post: 1 O-grid block 38x76x38, density 1 everywhere). VTK's PLOT3D
   reader keeps IBLANK as the point array 'IBlank' and marks a cell HIDDENCELL when one of
   its vertices has IBLANK 0; it sets no point ghost array. The file's IBLANK is 1 or -1
   (-1 = fringe points on the periodic seam, j = 0, 74, 75, not holes): nothing is hidden,
   and the seam (j = 75 on top of j = 0) closes the O-grid without overlap. Checked: with
   rho0 = 1 the image is exactly 0; with rho0 = 0 sum OPD dA = K V, V from numpy (hexahedra
   with planar faces: six tetrahedra each). Then a copy of the grid file with an IBLANK-0
   hole (written here, to a temporary folder): the reader hides the cells touching it, the
   image sum drops to K x (volume of the cells not hidden), and the rays through the hole
   only have OPD 0.
2. CGNS with cell-centred density (square nozzle): schlieren and shadowgraph images are
   finite and not empty (test_cgns_cell_data.py checks its conservation).
3. Exodus (disk_out_ref.ex2, hexahedra, point data Pres, Temp and 4 mass fractions): density
   from the ideal-gas law with ParaView's Calculator, one view, sum OPD dA against
   IntegrateVariables for rho0 = 0, rho0 = min rho, and a 4-species K = sum K_i a_i.
4. Overlapping AMR (Enzo, 8 levels, all loaded): the cells covered by finer levels carry
   vtkGhostType REFINEDCELL (8) in VTK 9.2 (not HIDDENCELL, which is 32). Expected: the
   image of exactly the cells not covered -- checked pixel by pixel against an image built
   in numpy (for an axis-aligned view and pixel centres kept off every cell face, the ray of
   a pixel crosses a column of cells whose chord is the cell height), and in sum against
   K x mass of the cells not covered. Counting all cells would give 2.2 times that mass.
   (Needs the filter to skip REFINEDCELL as vtkUniformGrid does -- HIDDENCELL | REFINEDCELL
   is VTK's own mask of blanked AMR cells; without it these checks fail by that factor.)
"""
import os
import shutil
import tempfile
import time

import numpy as np
import paraview.simple as ps
from paraview import servermanager as sm
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkDataSetAttributes

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()
K = ft.K_AIR
HIDDEN = vtkDataSetAttributes.HIDDENCELL          # 32
REFINED = vtkDataSetAttributes.REFINEDCELL        # 8
DUPLICATE = vtkDataSetAttributes.DUPLICATECELL    # 1


def opd_image(source, association, array, **properties):
    ps.SetActiveSource(source)
    settings = dict(OpticalMode="Optical Path Difference")
    settings.update(properties)
    f = ps.ComputationalFlowImaging(Input=source, DensityArray=[association, array], **settings)
    image = ft.Image(f)
    ps.Delete(f)
    return image


def pixel_sum(image):
    return float(image["OpticalPathDifference"].sum() * image.pixel_area)


def integrate(source):
    iv = ps.IntegrateVariables(Input=source)
    iv.UpdatePipeline()
    data = sm.Fetch(iv)
    ps.Delete(iv)
    return data


def elapsed(t0):
    return time.perf_counter() - t0


# --------------------------------------------------------------------------------------
# 1. PLOT3D with IBLANK
# --------------------------------------------------------------------------------------
t0 = time.perf_counter()
DIMS = (38, 76, 38)            # i, j, k
NPTS = DIMS[0] * DIMS[1] * DIMS[2]


def hexahedron_volumes(points):
    """Volumes of the cells of a structured grid (points in VTK order, i fastest), each
    hexahedron as six tetrahedra around its diagonal 0-6: exact for planar faces."""
    P = points.reshape(DIMS[2], DIMS[1], DIMS[0], 3)
    c = [P[:-1, :-1, :-1], P[:-1, :-1, 1:], P[:-1, 1:, 1:], P[:-1, 1:, :-1],
         P[1:, :-1, :-1], P[1:, :-1, 1:], P[1:, 1:, 1:], P[1:, 1:, :-1]]
    vol = 0.0
    for a, b, e in ((1, 2, 6), (2, 3, 6), (3, 7, 6), (7, 4, 6), (4, 5, 6), (5, 1, 6)):
        vol = vol + np.einsum("...i,...i", np.cross(c[a] - c[0], c[b] - c[0]),
                              c[e] - c[0]) / 6.0
    return vol.reshape(-1)     # VTK cell order


def cells_touching(point_mask):
    """Cells (VTK order) with at least one vertex in point_mask (k, j, i shaped)."""
    m = point_mask
    touch = np.zeros((DIMS[2] - 1, DIMS[1] - 1, DIMS[0] - 1), bool)
    for dk in (0, 1):
        for dj in (0, 1):
            for di in (0, 1):
                touch |= m[dk:m.shape[0] - 1 + dk, dj:m.shape[1] - 1 + dj,
                           di:m.shape[2] - 1 + di]
    return touch.reshape(-1)


def read_post(xyz):
    # --- recipe 1 (RECIPES.md) ---
    post = ps.PLOT3DReader(FileName=xyz, QFileName=[os.path.join(ft.DATA, "postq.bin")],
                           IBlanking=1)
    post.UpdatePipeline()
    block = sm.Fetch(post).GetBlock(0)
    return post, block


post, block = read_post(os.path.join(ft.DATA, "postxyz.bin"))
points = vtk_to_numpy(block.GetPoints().GetData()).astype(float)
iblank = vtk_to_numpy(block.GetPointData().GetArray("IBlank"))
rho_points = vtk_to_numpy(block.GetPointData().GetArray("Density")).astype(float)
cell_ghosts = block.GetCellData().GetArray("vtkGhostType")
ft.check(set(np.unique(iblank)) == {-1, 1} and (iblank == -1).sum() == 3 * 38 * 38,
         "post: IBlank point array read, values %s, %d fringe (-1) points on j = 0, 74, 75"
         % (sorted(set(np.unique(iblank).tolist())), (iblank == -1).sum()))
ft.check(cell_ghosts is not None and not (vtk_to_numpy(cell_ghosts) & HIDDEN).any()
         and block.GetPointData().GetArray("vtkGhostType") is None,
         "post: the reader marks no cell HIDDENCELL (no IBLANK 0) and sets no point ghosts")
P = points.reshape(DIMS[2], DIMS[1], DIMS[0], 3)
ft.check(np.abs(P[:, 75] - P[:, 0]).max() == 0.0 and
         np.linalg.norm(P[:, 74] - P[:, 0], axis=-1)[:, 1:].min() > 0,
         "post: the O-grid closes on itself (j = 75 on j = 0): the seam overlaps no volume")
ft.check(rho_points.min() == 1.0 and rho_points.max() == 1.0, "post: density is 1 everywhere")
volumes = hexahedron_volumes(points)
# rho at the 8 vertices averaged: exact integral of a constant field (rho = 1 here).
rho_cells = np.zeros(len(volumes))
R = rho_points.reshape(DIMS[2], DIMS[1], DIMS[0])
for dk in (0, 1):
    for dj in (0, 1):
        for di in (0, 1):
            rho_cells += R[dk:DIMS[2] - 1 + dk, dj:DIMS[1] - 1 + dj,
                           di:DIMS[0] - 1 + di].reshape(-1) / 8.0
mass_all = float((rho_cells * volumes).sum())
vol_iv = integrate(post).GetCellData().GetArray("Volume").GetValue(0)
print("     post: numpy volume %.9g, IntegrateVariables %.9g (rel %.1e)"
      % (volumes.sum(), vol_iv, vol_iv / volumes.sum() - 1))
thickness = block.GetBounds()[5] - block.GetBounds()[4]

PLOT3D_TOL = 5e-4   # measured 9.7e-5 (no hole) and 9.1e-5 (hole) at 400 x 400, 5e-5 at 800
img = opd_image(post, "POINTS", "Density", ReferenceDensity=1.0, Resolution=[400, 400])
opd = img["OpticalPathDifference"]
ft.check(np.abs(opd).max() <= 1e-12 * K * thickness and
         img.field["NumberOfCellsEmpty"] == len(volumes),
         "post, rho0 = 1: max |OPD| = %.3g m (K L = %.3g m); %d of %d cells with nothing to add"
         % (np.abs(opd).max(), K * thickness, img.field["NumberOfCellsEmpty"], len(volumes)))
img = opd_image(post, "POINTS", "Density", ReferenceDensity=0.0, Resolution=[400, 400])
rel = pixel_sum(img) / (K * mass_all) - 1
ft.check(abs(rel) <= PLOT3D_TOL and img.field["NumberOfCellsSkipped"] == 0,
         "post, rho0 = 0: sum OPD dA = %.7e vs K int rho dV = %.7e (numpy), rel %+.1e "
         "(<= %.0e); %d cells skipped" % (pixel_sum(img), K * mass_all, rel, PLOT3D_TOL,
                                          img.field["NumberOfCellsSkipped"]))

# The same grid with a hole: IBLANK 0 at i = 25..33, j = 30..40, all k (a copy written here).
work = tempfile.mkdtemp(prefix="reader_recipes_", dir=os.environ.get("FLOWIMAGING_TEST_OUTPUT"))
raw = bytearray(open(os.path.join(ft.DATA, "postxyz.bin"), "rb").read())
offset = 12 + 12 * NPTS          # big-endian: 3 int dims, x, y, z (float32), IBLANK (int32)
ib = np.frombuffer(bytes(raw[offset:]), ">i4").reshape(DIMS[2], DIMS[1], DIMS[0]).copy()
ft.check(np.array_equal(ib.reshape(-1), iblank), "post: IBLANK located in the grid file")
ib[:, 30:41, 25:34] = 0
raw[offset:] = ib.astype(">i4").tobytes()
holed = os.path.join(work, "post_hole_xyz.bin")
with open(holed, "wb") as out:
    out.write(raw)
post_hole, block_hole = read_post(holed)
hidden = (vtk_to_numpy(block_hole.GetCellData().GetArray("vtkGhostType")) & HIDDEN) != 0
expected_hidden = cells_touching(ib == 0)
ft.check(np.array_equal(hidden, expected_hidden),
         "post with a hole: the reader hides exactly the %d cells touching an IBLANK-0 point"
         % expected_hidden.sum())
mass_visible = float((rho_cells * volumes)[~hidden].sum())
img = opd_image(post_hole, "POINTS", "Density", ReferenceDensity=0.0, Resolution=[400, 400])
total = pixel_sum(img)
rel = total / (K * mass_visible) - 1
rel_all = total / (K * mass_all) - 1
ft.check(abs(rel) <= PLOT3D_TOL and img.field["NumberOfCellsSkipped"] == hidden.sum(),
         "post with a hole, rho0 = 0: sum OPD dA = %.7e vs K int rho dV over the cells not "
         "hidden %.7e, rel %+.1e (<= %.0e); %d cells skipped"
         % (total, K * mass_visible, rel, PLOT3D_TOL, img.field["NumberOfCellsSkipped"]))
ft.check(abs(rel_all) > 20 * PLOT3D_TOL,
         "post with a hole: counting the hidden cells too would be off by %+.2e" % rel_all)
# Rays through the hole only (a margin off its polygonal rim): nothing to integrate.
radius = np.hypot(P[0, 0, :, 0], P[0, 0, :, 1])
centre = np.array(img.field["ImageCenter"])
X, Y = img.S + centre[0], img.T + centre[1]
r, angle = np.hypot(X, Y), np.degrees(np.arctan2(Y, X)) % 360.0
inside = ((r > radius[24] * 1.01) & (r < radius[34] * 0.99) &
          (angle > 29 * 4.8 + 1) & (angle < 41 * 4.8 - 1))
ft.check(inside.sum() > 100 and np.abs(img["OpticalPathDifference"][inside]).max() == 0.0,
         "post with a hole: OPD = 0 on the %d pixels whose rays cross the hole only"
         % inside.sum())
# Whatever a solver leaves at hole points must not reach the image: density 1000 at the
# IBLANK-0 points and 1 elsewhere, rho0 = 1: OPD, schlieren and shadowgraph all exactly 0
# (field-space gradients use no data of blanked cells; one-sided stencils at the rim).
qraw = bytearray(open(os.path.join(ft.DATA, "postq.bin"), "rb").read())
qrho = np.frombuffer(bytes(qraw[28:28 + 4 * NPTS]), ">f4").reshape(ib.shape).copy()
qrho[ib == 0] = 1000.0
qraw[28:28 + 4 * NPTS] = qrho.astype(">f4").tobytes()
junk_q = os.path.join(work, "post_hole_junk_q.bin")
with open(junk_q, "wb") as out:
    out.write(qraw)
junk = ps.PLOT3DReader(FileName=holed, QFileName=[junk_q], IBlanking=1)
for mode in ("Optical Path Difference", "Schlieren", "Shadowgraph"):
    img = opd_image(junk, "POINTS", "Density", OpticalMode=mode, ReferenceDensity=1.0,
                    Resolution=[200, 200])
    ft.check(np.abs(img["Intensity"]).max() == 0.0,
             "post with a hole holding junk density 1000: %s image is exactly 0 (max %.2e)"
             % (mode, np.abs(img["Intensity"]).max()))
shutil.rmtree(work, ignore_errors=True)
print("     recipe 1 (PLOT3D) %.1f s" % elapsed(t0))

# --------------------------------------------------------------------------------------
# 2. CGNS with cell-centred density
# --------------------------------------------------------------------------------------
t0 = time.perf_counter()
# --- recipe 2 (RECIPES.md) ---
nozzle = ps.CGNSSeriesReader(FileNames=[os.path.join(ft.DATA, "sqnz_s.adf.cgns")],
                             CellArrayStatus=["Density"])
for mode, array in (("Schlieren", "Deflection"), ("Shadowgraph", "LaplacianOPD")):
    ps.SetActiveSource(nozzle)
    f = ps.ComputationalFlowImaging(Input=nozzle, DensityArray=["CELLS", "Density"],
                                    OpticalMode=mode, ViewDirection=[0, 0, -1],
                                    ViewUp=[0, 1, 0], Resolution=[440, 200])
    img = ft.Image(f)
    ps.Delete(f)
    values = img[array]
    ft.check(np.isfinite(values).all() and (np.abs(values) > 0).mean() > 0.5 and
             img.field["NumberOfCellsUsed"] == 11264 and
             img.field["DerivativeMethod"] == "Image Space",
             "nozzle %s: finite, %.0f%% of pixels non-zero, max |%s| = %.3g, %d cells, %s "
             "derivatives" % (mode, 100 * (np.abs(values) > 0).mean(), array,
                              np.abs(values).max(), img.field["NumberOfCellsUsed"],
                              img.field["DerivativeMethod"]))
print("     recipe 2 (CGNS) %.1f s" % elapsed(t0))

# --------------------------------------------------------------------------------------
# 3. Exodus: density from pressure and temperature
# --------------------------------------------------------------------------------------
t0 = time.perf_counter()
# --- recipe 3 (RECIPES.md) ---
R_GAS = 1.0   # the file records no units: rho in "Pres / Temp" units
SPECIES = ["H2", "1.47e-3", "CH4", "6.19e-4", "AsH3", "2.0e-4", "GaMe3", "2.0e-4"]
disk = ps.IOSSReader(FileName=os.path.join(ft.DATA, "disk_out_ref.ex2"))
gas = ps.Calculator(Input=disk, AttributeType="Point Data", ResultArrayName="Density",
                    Function="Pres / (%r * Temp)" % R_GAS)
gas.UpdatePipeline()
ft.check(all(a in disk.PointData.keys() for a in ("Pres", "Temp", "AsH3", "CH4", "GaMe3", "H2"))
         and "Density" in gas.PointData.keys(),
         "disk: point arrays %s; Density derived" % sorted(disk.PointData.keys()))
# K(x) rho at the points for the mixture's expected integral.
kmix = " + ".join("%s * %s" % (SPECIES[2 * i + 1], SPECIES[2 * i]) for i in range(4))
mixture = ps.Calculator(Input=gas, AttributeType="Point Data", ResultArrayName="KRho",
                        Function="(%s) * Density" % kmix)
totals = integrate(mixture)
mass = totals.GetPointData().GetArray("Density").GetValue(0)
krho = totals.GetPointData().GetArray("KRho").GetValue(0)
volume = totals.GetCellData().GetArray("Volume").GetValue(0)
rho_min = gas.PointData["Density"].GetRange()[0]
EXODUS_TOL = 5e-3   # measured |rel| <= 4e-4 (views -z, +x, oblique; 300^2 and 600^2)
for rho0, species in ((0.0, False), (rho_min, False), (0.0, True)):
    extra = {"Species": SPECIES} if species else {}
    img = opd_image(gas, "POINTS", "Density", ReferenceDensity=rho0, ViewDirection=[0, 0, -1],
                    ViewUp=[0, 1, 0], Resolution=[300, 300], **extra)
    opd = img["OpticalPathDifference"]
    expected = (krho if species else K * mass) - K * rho0 * volume
    rel = pixel_sum(img) / expected - 1
    ft.check(np.isfinite(opd).all() and (opd != 0).mean() > 0.7 and abs(rel) <= EXODUS_TOL
             and img.field["NumberOfSpecies"] == (4 if species else 0),
             "disk, rho0 = %.4g%s: finite, %.0f%% pixels non-zero; sum OPD dA = %.6e vs "
             "K int (rho - rho0) dV = %.6e (IntegrateVariables), rel %+.1e (<= %.0e)"
             % (rho0, ", 4 species" if species else "", 100 * (opd != 0).mean(),
                pixel_sum(img), expected, rel, EXODUS_TOL))
print("     recipe 3 (Exodus) %.1f s" % elapsed(t0))

# --------------------------------------------------------------------------------------
# 4. Overlapping AMR (Enzo), all levels
# --------------------------------------------------------------------------------------
t0 = time.perf_counter()
HIERARCHY = os.path.join(ft.DATA, "DD0010", "moving7_0010.hierarchy")


def read_enzo(levels):
    # --- recipe 4 (RECIPES.md): Level is the finest level loaded ---
    amr = ps.EnzoReader(FileNames=[HIERARCHY], CellArrayStatus=["Density"])
    amr.Level = levels - 1
    amr.UpdatePipeline()
    return amr


amr = read_enzo(8)
data = amr.GetClientSideObject().GetOutputDataObject(0)
ft.check(data.IsA("vtkOverlappingAMR") and data.GetNumberOfLevels() == 8,
         "Enzo: vtkOverlappingAMR of %d levels" % data.GetNumberOfLevels())
blocks = []
for level in range(data.GetNumberOfLevels()):
    for index in range(data.GetNumberOfDataSets(level)):
        grid = data.GetDataSet(level, index)
        ghosts = vtk_to_numpy(grid.GetCellData().GetArray("vtkGhostType"))
        rho = vtk_to_numpy(grid.GetCellData().GetArray("Density")).astype(float)
        nx, ny, nz = (n - 1 for n in grid.GetDimensions())
        blocks.append(dict(origin=np.array(grid.GetOrigin()), spacing=np.array(grid.GetSpacing()),
                           shape=(nx, ny, nz), rho=rho.reshape(nz, ny, nx),
                           ghosts=ghosts.reshape(nz, ny, nx), level=level))
covered = sum(int(((b["ghosts"] & (REFINED | HIDDEN)) != 0).sum()) for b in blocks)
ft.check(covered > 0 and all(not (b["ghosts"] & (HIDDEN | DUPLICATE)).any() for b in blocks),
         "Enzo: %d cells covered by finer levels, marked REFINEDCELL (%d) only, not HIDDENCELL "
         "(%d)" % (covered, REFINED, HIDDEN))


def cell_mass(b, skip):
    keep = (b["ghosts"] & skip) == 0
    return float((b["rho"] * keep).sum() * np.prod(b["spacing"]))


mass_once = sum(cell_mass(b, REFINED | HIDDEN | DUPLICATE) for b in blocks)
mass_every = sum(cell_mass(b, 0) for b in blocks)
coarse = read_enzo(1).GetClientSideObject().GetOutputDataObject(0).GetDataSet(0, 0)
mass_coarse = float(vtk_to_numpy(coarse.GetCellData().GetArray("Density")).astype(float).sum()
                    * np.prod(coarse.GetSpacing()))
print("     Enzo masses: cells not covered %.8f, all cells %.8f (x %.3f), level 0 alone %.8f"
      % (mass_once, mass_every, mass_every / mass_once, mass_coarse))
ft.check(abs(mass_once / mass_coarse - 1) < 1e-5,
         "Enzo: the cells not covered hold the mass of level 0 alone (%.8f vs %.8f): Enzo's "
         "coarse cells average the finer ones" % (mass_once, mass_coarse))

# View along -z. The image covers [0, 1]^2 with a margin and its pixel centres are kept off
# every cell face (faces lie on multiples of 2^-11; a fitted 2^k image would put centres on
# them), so each pixel's ray crosses one column of cells of each block and the expected
# image is a sum of rho dz over the columns: computed here in numpy.
NPIX = 512
size = 1.0 + 8.0 / NPIX
center = np.array([0.5 + 0.37 / 2048, 0.5 + 0.61 / 2048, 0.5])
h = size / NPIX
centres = center[:2, None] - size / 2 + (np.arange(NPIX) + 0.5) * h


def expected_image(skip):
    image = np.zeros((NPIX + 1, NPIX + 1))
    nearest = np.inf
    for b in blocks:
        nx, ny, nz = b["shape"]
        keep = (b["ghosts"] & skip) == 0
        column = (b["rho"] * keep).sum(axis=0) * b["spacing"][2]     # (ny, nx)
        edges = [b["origin"][a] + b["spacing"][a] * np.arange(n + 1)
                 for a, n in ((0, nx), (1, ny))]
        nearest = min(nearest, *(np.abs(centres[a][:, None] - edges[a][None, :]).min()
                                 for a in (0, 1)))
        # Pixels whose centre lies in [edge_a, edge_a+1) (no centre lies on an edge).
        first = [np.searchsorted(centres[a], edges[a]) for a in (0, 1)]
        J0, I0 = np.meshgrid(first[1][:-1], first[0][:-1], indexing="ij")
        J1, I1 = np.meshgrid(first[1][1:], first[0][1:], indexing="ij")
        for (jj, ii), sign in (((J0, I0), 1), ((J0, I1), -1), ((J1, I0), -1), ((J1, I1), 1)):
            np.add.at(image, (jj.ravel(), ii.ravel()), sign * column.ravel())
    return K * image.cumsum(axis=0).cumsum(axis=1)[:NPIX, :NPIX], nearest


expected_once, nearest = expected_image(REFINED | HIDDEN | DUPLICATE)
expected_every, _ = expected_image(0)
ft.check(nearest > 1e-6 * h, "Enzo: pixel centres %.2g pixels off the nearest cell face"
         % (nearest / h))
# --- recipe 4 (RECIPES.md) ---
img = opd_image(amr, "CELLS", "Density", ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0],
                ImageCenter=list(center), ImageSize=[size, size], Resolution=[NPIX, NPIX])
opd = img["OpticalPathDifference"]
scale = np.abs(expected_once).max()
err_once = np.abs(opd - expected_once).max() / scale
err_every = np.abs(opd - expected_every).max() / scale
ft.check(err_once <= 1e-9,
         "Enzo image: max |OPD - OPD of the cells not covered| / max = %.1e (<= 1e-9)"
         % err_once)
ft.check(img.field["NumberOfCellsSkipped"] == covered,
         "Enzo image: %d cells skipped, %d covered" % (img.field["NumberOfCellsSkipped"], covered))
ft.check(err_every > 0.1, "Enzo image: the image of all cells would differ by %.2e of max"
         % err_every)
# The continuum: the pixel sum is a midpoint rule over many tiny footprints (level-7 cells
# are 1/4 pixel wide here), whose worst-case bound (sum of rho dz x footprint perimeter x
# pixel) is 49 % at 512^2 -- useless; the errors of the footprint edges cancel instead.
# Measured (relative): this image +1.0e-3 at 256^2, +1.6e-3 at 512^2, +5.7e-4 at 1024^2,
# -3.7e-4 at 2048^2; the fitted image -2.4e-3, -1.1e-3, -9.4e-5, and 4e-16 at 2048^2 (its
# pixels are the level-7 cells, so every footprint is a whole number of pixels).
# Tolerance 3e-3 at 512^2; the pixel-by-pixel check above is the exact one.
AMR_TOL = 3e-3
total = pixel_sum(img)
rel = total / (K * mass_once) - 1
ft.check(abs(rel) <= AMR_TOL,
         "Enzo image: sum OPD dA = %.6e vs K x mass of the cells not covered %.6e, rel %+.1e "
         "(<= %.0e); K x mass of all cells %.6e (rel %+.2f)"
         % (total, K * mass_once, rel, AMR_TOL, K * mass_every, total / (K * mass_every) - 1))
print("     recipe 4 (AMR) %.1f s" % elapsed(t0))

print("wall time %.1f s" % elapsed(T_START))
ft.finish()
