"""Overlapping grids counted once, on real data, serially and under MPI:

    pvbatch test_overlap_data.py
    mpiexec -np 3 pvbatch --sym test_overlap_data.py

Under --sym every rank runs this script: the readers made through paraview.simple are
distributed (each rank reads a piece) and the image lands on rank 0. The expected values
come from the files read again with plain VTK readers, standalone (no controller, no piece
request: the whole file) and computed with numpy, so that the 3-rank run is held against
the same serial expectation as the 1-rank run. Only rank 0 checks; every rank makes the
same paraview.simple calls, since the filter is collective.

For parallel rays the image-plane integral of the OPD is a volume integral over the cells
the filter counts,

    sum_pixels OPD * pixel area = K * integral over counted cells of (rho - rho0) dV,

up to the midpoint rule of the pixel sum: a cell counted twice or not at all shows.

1. multi-bin (PLOT3D, 2 blocks of 8 x 12 x 12 points, stride-3 subsamples of the blunt
   fin): the blocks share a face (found here from the coordinates, checked bitwise equal in
   coordinates and density). The same grid as ONE structured block (numpy: concatenated
   along the shared axis, the duplicated face dropped) must give the same OPD, schlieren
   and shadowgraph (field-space derivatives: ghost layers across the interface) in several
   views, one of them with a ray exactly along a grid line of the shared face, for the
   blocks as the reader distributes them and handed out one per rank (on 3 ranks one rank
   holds none); and sum OPD dA = K x integral of rho dV (IntegrateVariables on the reader
   output). On 3 ranks the reader's pieces are slabs of each block (see below): the filter
   builds the ghost layers across both the slabs' and the blocks' faces itself.
2. post (PLOT3D with IBLANK, 1 O-grid block, density 1, IBLANK -1 on the periodic seam
   j = 0, 74, 75 with j = 75 on j = 0): with rho0 = 1 every mode's image is exactly 0;
   with rho0 = 0 sum OPD dA = K x volume (numpy, six tetrahedra per hexahedron).
3. Enzo AMR (8 levels, all loaded): sum OPD dA = K x mass of the cells not covered by a
   finer level (vtkGhostType REFINEDCELL, as VTK 9.2 marks them, or HIDDENCELL); the mass
   of all cells is 2.2 times that, so a double count shows; the field data's count of
   skipped cells is the number of covered cells.
"""
import os
import time

import numpy as np
import paraview.simple as ps
from paraview import servermanager as sm
from vtkmodules.vtkCommonDataModel import (vtkDataSetAttributes, vtkMultiBlockDataSet,
                                            vtkStructuredGrid)
from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkFiltersParallel import vtkIntegrateAttributes
from vtkmodules.vtkIOAMR import vtkAMREnzoReader
from vtkmodules.vtkIOParallel import vtkMultiBlockPLOT3DReader

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()
import flowimaging  # noqa: E402  (the plugin's module, importable once it is loaded)

rank, size = flowimaging.rank_and_size()
root = rank == 0
HIDDEN = vtkDataSetAttributes.HIDDENCELL          # 32
REFINED = vtkDataSetAttributes.REFINEDCELL        # 8
DUPLICATE = vtkDataSetAttributes.DUPLICATECELL    # 1
# K scaled as for non-dimensional data (README): small enough that the filter's validity
# figures stay quiet (with 2.26e-4 the blunt-fin rays would drift by more than a pixel).
# Every check below is linear in K or exact, so its value does not matter otherwise.
K = 2.26e-7


def say(text):
    if root:
        ft.say(text)


def check(condition, message):
    """Rank 0 checks (it holds the image and the expected values)."""
    if root:
        ft.check(condition, "[%d rank%s] %s" % (size, "s" if size > 1 else "", message))


def elapsed(t0):
    return time.perf_counter() - t0


def standalone_plot3d(xyz, q, iblanking=False):
    """The whole file, read by a plain VTK reader in this process only."""
    reader = vtkMultiBlockPLOT3DReader()
    reader.SetController(None)
    reader.AutoDetectFormatOn()
    reader.SetXYZFileName(xyz)
    reader.SetQFileName(q)
    reader.SetIBlanking(iblanking)
    reader.Update()
    return reader.GetOutput()


def producer(data):
    """A pipeline source holding this rank's `data`."""
    p = ps.TrivialProducer()
    p.GetClientSideObject().SetOutput(data)
    return p


def max_rel_diff(got, expected):
    scale = float(np.abs(expected).max())
    return float(np.abs(got - expected).max()) / scale if scale > 0 else np.inf


# --------------------------------------------------------------------------------------
# 1. multi-bin: two blocks sharing a face against the same grid as one block
# --------------------------------------------------------------------------------------
t0 = time.perf_counter()
XYZ = os.path.join(ft.DATA, "multi-bin.xyz")
QF = os.path.join(ft.DATA, "multi-bin.q")
DENSITY = ["POINTS", "Density"]
two = ps.PLOT3DReader(FileName=XYZ, QFileName=[QF])

# Every rank reads the small file standalone: the view through the shared grid line below
# needs its coordinates on every rank (the same properties everywhere); only rank 0 uses
# the rest.
blocks = standalone_plot3d(XYZ, QF)
grids = [ft.structured_arrays(blocks.GetBlock(b), ["Density"]) for b in range(2)]
check(blocks.GetNumberOfBlocks() == 2 and all(g[0].shape == (12, 12, 8, 3) for g in grids),
      "multi-bin: 2 blocks of 8 x 12 x 12 points")


def faces(points):
    """The six faces of a (nk, nj, ni, 3) block: name -> (axis of the array, side, face)."""
    return {"i-min": (2, 0, points[:, :, 0]), "i-max": (2, -1, points[:, :, -1]),
            "j-min": (1, 0, points[:, 0]), "j-max": (1, -1, points[:, -1]),
            "k-min": (0, 0, points[0]), "k-max": (0, -1, points[-1])}


# The shared face: a face of block 0 whose coordinates equal, bit for bit and in the same
# point order, a face of block 1.
(P0, A0), (P1, A1) = grids
shared = [(n0, n1) for n0, (_, _, f0) in faces(P0).items() for n1, (_, _, f1) in faces(P1).items()
          if f0.shape == f1.shape and np.array_equal(f0, f1)]
check(len(shared) == 1, "multi-bin: one shared face, bitwise-equal coordinates: %s" % shared)
n0, n1 = shared[0]
axis, side0, _ = faces(P0)[n0]
axis1, side1, _ = faces(P1)[n1]
check(axis == axis1 and side0 == -1 and side1 == 0,
      "multi-bin: block 0's %s is block 1's %s (the one case handled below)" % (n0, n1))
rho0_face = np.take(A0["Density"], side0, axis=axis)
rho1_face = np.take(A1["Density"], side1, axis=axis)
check(np.array_equal(rho0_face, rho1_face),
      "multi-bin: density on the shared face bitwise equal in both blocks (max |diff| %.1e)"
      % np.abs(rho0_face - rho1_face).max())
# One block: block 0, then block 1 without its copy of the face.
drop = [slice(None)] * 3
drop[axis] = slice(1, None)
P = np.concatenate([P0, P1[tuple(drop)]], axis=axis)
R = np.concatenate([A0["Density"], A1["Density"][tuple(drop)]], axis=axis)
check(P.shape == (12, 12, 15, 3), "multi-bin: the one-block grid has 15 x 12 x 12 points")
one_grid = ft.structured_grid(P, {"Density": R})
if not root:
    # The other ranks hold an empty piece with the same array (the data live on rank 0).
    one_grid = vtkStructuredGrid()
    empty = vtkDoubleArray()
    empty.SetName("Density")
    one_grid.GetPointData().AddArray(empty)
one = producer(one_grid)

# The two blocks as they reach the filter. (a) From the reader: under MPI ParaView's
# PLOT3D reader cuts EACH block into slabs along k, one per rank, with ghost cells inside
# the block when asked for ghost levels but never across the shared face (the filter asks
# for none: it strips any ghost cells of structured pieces and builds two layers across
# slab and block faces alike; python.Parallel checks the reader's ghosted slabs too).
# (b) The same blocks handed out whole, block b to rank b: on 3 ranks rank 2 holds none.
# Serially both are the two whole blocks on rank 0.
by_rank = vtkMultiBlockDataSet()
by_rank.SetNumberOfBlocks(2)
for b in range(2):
    if b % size == rank and b < max(size, 2):
        by_rank.SetBlock(b, blocks.GetBlock(b))
TWO_BLOCKS = {"reader": two, "one block per rank": producer(by_rank)}

# A ray exactly along a grid line of the shared face: the face is extruded along z (its
# points of row j = 5 share x and y for every k), so a ray along -z through that row runs
# along the edge shared by four cells in each k layer, two in each block; only a tie rule
# that both blocks apply alike counts that edge's chord once. Pixel centres on dyadic
# offsets (129 pixels of 1/16) put the middle ray exactly on (x, y) of the row.
J_EDGE = 5
face = np.take(P0, side0, axis=axis)                  # (nk, nj, 3) for an i face
edge = face[:, J_EDGE]
check(np.all(edge[:, :2] == edge[0, :2]),
      "multi-bin: face row j = %d is a straight line along z, at (x, y) = (%.17g, %.17g)"
      % (J_EDGE, edge[0, 0], edge[0, 1]))
edge_center = [float(edge[0, 0]), float(edge[0, 1]), float(P[..., 2].mean())]
NEDGE, HEDGE = 129, 1.0 / 16

VIEWS = {
    "+x": dict(ViewDirection=[1, 0, 0], ViewUp=[0, 0, 1]),
    "-y": dict(ViewDirection=[0, -1, 0], ViewUp=[0, 0, 1]),
    "-z": dict(ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0]),
    "(1, -2, 0.5)": dict(ViewDirection=[1, -2, 0.5], ViewUp=[0, 0, 1]),
    "-z along the shared edge": dict(ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0],
                                     ImageCenter=edge_center,
                                     ImageSize=[NEDGE * HEDGE, NEDGE * HEDGE],
                                     Resolution=[NEDGE, NEDGE]),
}
MODES = {"Optical Path Difference": ["OpticalPathDifference"],
         "Schlieren": ["Deflection", "Intensity", "OpticalPathDifference"],
         "Shadowgraph": ["LaplacianOPD", "Intensity", "OpticalPathDifference"]}
# Two blocks against one: measured max |diff| / max <= 1.3e-15 for every view and mode at
# 256^2, serially (both sources) and on 3 ranks (one block per rank): the same cells,
# chords and gradients, summed in another order. Field-space derivatives see across the
# interface through two ghost layers; the sum of the images of each block alone (no ghosts:
# one-sided gradients at the interface) differs by 1.1e-1 (schlieren) and 7e-3
# (shadowgraph) of max (checked below), so 1e-12 is tight and meaningful.
# On 3 ranks, source "reader", schlieren and shadowgraph differed by 9e-4 to 4.5e-1 while
# the filter kept the reader's ghost cells (inside each block only) and so built no ghost
# layers across the block interface; measured since it rebuilds them: <= 1.1e-15.
IMAGE_TOL = 1e-12
NRES = 256
for view, props in VIEWS.items():
    settings = dict(Resolution=[NRES, NRES], ReferenceDensity=1.0, GladstoneDaleConstant=K)
    settings.update(props)
    for mode, arrays in MODES.items():
        b = ft.render(one, DENSITY, OpticalMode=mode, **settings)
        for label, source in TWO_BLOCKS.items():
            a = ft.render(source, DENSITY, OpticalMode=mode, **settings)
            if not root:
                continue
            diffs = {name: max_rel_diff(a[name], b[name]) for name in arrays}
            same_plane = a.field["ImageSize"] == b.field["ImageSize"] and \
                a.field["ImageCenter"] == b.field["ImageCenter"]
            check(same_plane and all(d <= IMAGE_TOL for d in diffs.values()) and
                  a.field["NumberOfCellsUsed"] == b.field["NumberOfCellsUsed"] == 1694,
                  "multi-bin %s, %s, %s: two blocks = one block, max rel. diff %s (<= %.0e); "
                  "%d cells used, %d ghost cells skipped"
                  % (label, view, mode, ", ".join("%s %.1e" % kv for kv in diffs.items()),
                     IMAGE_TOL, a.field["NumberOfCellsUsed"], a.field["NumberOfCellsSkipped"]))
            if view.startswith("-z along") and mode == "Optical Path Difference":
                # The middle ray: K x integral of (rho - 1) along the edge, where the
                # interpolant is linear between the edge's vertices: the trapezoid rule is
                # exact (measured: equal to the last bit). Counting the edge in both blocks
                # would double the OPD; in neither, leave 0.
                rho_edge = np.take(A0["Density"], side0, axis=axis)[:, J_EDGE] - 1.0
                expected = K * float(np.sum(0.5 * (rho_edge[1:] + rho_edge[:-1]) *
                                            np.diff(edge[:, 2])))
                mid = a["OpticalPathDifference"][NEDGE // 2, NEDGE // 2]
                rel = mid / expected - 1
                check(a.S[0, NEDGE // 2] == 0.0 and a.T[NEDGE // 2, 0] == 0.0 and
                      abs(rel) <= 1e-12,
                      "multi-bin %s: the ray along the shared edge: OPD %.9e vs K x trapezoid "
                      "of rho - 1 along it %.9e, rel %+.1e (<= 1e-12)"
                      % (label, mid, expected, rel))
            if label == "one block per rank" and view == "-z" and mode == "Optical Path Difference":
                # On 3 ranks the case of a rank without data is really exercised. The
                # blocks' bounding boxes overlap in volume (the shared face is curved), so
                # Auto picks region partitioning (blocks on different ranks may overlap):
                # then rank 2, without cells of its own, integrates the cells sent to its
                # region; with sum compositing it would have no work at all.
                work = np.atleast_1d(a.field["WorkPerRank"])
                strategy = a.field["ParallelStrategy"]
                check(len(work) == size and work[:2].min() > 0 and
                      (size < 3 or (work[2] > 0 if strategy == "Region Partition"
                                    else work[2] == 0)),
                      "multi-bin, one block per rank: work per rank %s (%s)"
                      % (["%.0f" % w for w in work], strategy))

# Sensitivity of the derivative comparison: each block imaged alone, the two images added.
# Without ghost layers the gradients at the interface are one-sided: this sum must differ
# from the one-block image far beyond IMAGE_TOL (else the comparison above proves nothing).
alone = [producer(ft.structured_grid(Pb, {"Density": Ab["Density"]}) if root else one_grid)
         for Pb, Ab in grids]
for mode, array in (("Schlieren", "Deflection"), ("Shadowgraph", "LaplacianOPD")):
    # One image plane for all three: the grid's bounds (every rank has the points).
    lo, hi = P.reshape(-1, 3).min(axis=0), P.reshape(-1, 3).max(axis=0)
    settings = dict(Resolution=[NRES, NRES], ReferenceDensity=1.0, GladstoneDaleConstant=K,
                    ImageCenter=list((lo + hi) / 2), ImageSize=list((hi - lo)[:2]),
                    **VIEWS["-z"])
    b = ft.render(one, DENSITY, OpticalMode=mode, **settings)
    parts = [ft.render(p, DENSITY, OpticalMode=mode, **settings) for p in alone]
    if root:
        d = max_rel_diff(parts[0][array] + parts[1][array], b[array])
        check(d > 1e3 * IMAGE_TOL,
              "multi-bin -z, %s: the blocks imaged alone (no ghosts) and added differ from "
              "the one-block image by %.1e of max" % (mode, d))
for p in alone:
    ps.Delete(p)

# sum OPD dA = K x integral of rho dV (rho0 = 0), the integral from ParaView's
# IntegrateVariables on the reader output (distributed under MPI, reduced to rank 0),
# checked against the same integrator on the standalone-read blocks (the serial value).
iv = ps.IntegrateVariables(Input=two)
iv.UpdatePipeline()
totals = sm.Fetch(iv)
ps.Delete(iv)
if root:
    mass_iv = totals.GetPointData().GetArray("Density").GetValue(0)
    integrator = vtkIntegrateAttributes()
    integrator.SetController(None)
    integrator.SetInputData(blocks)
    integrator.Update()
    mass_serial = integrator.GetOutput().GetPointData().GetArray("Density").GetValue(0)
    check(abs(mass_iv / mass_serial - 1) <= 1e-12,
          "multi-bin: IntegrateVariables on the reader output %.12g = on the standalone-read "
          "blocks %.12g" % (mass_iv, mass_serial))
# The integral of a hexahedron's piecewise-linear interpolant depends on its tetrahedral
# decomposition, which the filter chooses from world coordinates, the same for every view:
# with the four six-tetrahedra decompositions around one main diagonal, numpy gives int rho
# dV from -5.8e-3 to +3.0e-3 of IntegrateVariables' on this coarse stride-3 grid with its
# wall gradients. Measured here at NRES^2 (rel): +x +3.0e-4, -y -1.9e-4, -z +2.6e-4,
# (1, -2, 0.5) -2.1e-4 (the pixel quadrature; with diagonals chosen in view coordinates the
# views differed by up to 2.6e-3). Tolerance 5e-3. Counting the ghost layers that
# schlieren and shadowgraph give each block (two cell layers of the other block) would add
# 11 % (computed below); dropping a block, far more.
SUM_TOL = 5e-3
if root:
    def layer_mass(Pb, Rb, cells):
        """Mass of the cell layers `cells` along the shared axis: volume x mean vertex rho."""
        index = [slice(None)] * 3
        index[axis] = cells
        rho_cells = sum(ft.cell_corners(Rb.astype(float))) / 8.0
        return float((ft.hexahedron_volumes(Pb) * rho_cells)[tuple(index)].sum())
    ghost_share = (layer_mass(P1, A1["Density"], slice(0, 2)) +
                   layer_mass(P0, A0["Density"], slice(-2, None))) / mass_iv
    check(ghost_share > 10 * SUM_TOL,
          "multi-bin: the two ghost layers each block gets hold %.0f %% of the mass: counting "
          "them would exceed the tolerance %.0e" % (100 * ghost_share, SUM_TOL))
SUM_CASES = [(view, "Optical Path Difference") for view in ("+x", "-y", "-z", "(1, -2, 0.5)")]
SUM_CASES += [("-z", "Schlieren"), ("-z", "Shadowgraph")]     # with ghost layers
for view, mode in SUM_CASES:
    img = ft.render(two, DENSITY, OpticalMode=mode, ReferenceDensity=0.0,
                    GladstoneDaleConstant=K, Resolution=[NRES, NRES], **VIEWS[view])
    if root:
        rel = ft.pixel_sum(img) / (K * mass_iv) - 1
        check(abs(rel) <= SUM_TOL and img.field["NumberOfCellsUsed"] == 1694,
              "multi-bin %s, %s, rho0 = 0: sum OPD dA = %.9e vs K int rho dV = %.9e, rel "
              "%+.1e (<= %.0e); %d cells used, %d skipped"
              % (view, mode, ft.pixel_sum(img), K * mass_iv, rel, SUM_TOL,
                 img.field["NumberOfCellsUsed"], img.field["NumberOfCellsSkipped"]))
say("     1. multi-bin %.1f s" % elapsed(t0))

# --------------------------------------------------------------------------------------
# 2. post: PLOT3D with IBLANK, periodic seam, density 1
# --------------------------------------------------------------------------------------
t0 = time.perf_counter()
POST_XYZ = os.path.join(ft.DATA, "postxyz.bin")
POST_Q = os.path.join(ft.DATA, "postq.bin")
post = ps.PLOT3DReader(FileName=POST_XYZ, QFileName=[POST_Q], IBlanking=1)
if root:
    block = standalone_plot3d(POST_XYZ, POST_Q, iblanking=True).GetBlock(0)
    PP, PA = ft.structured_arrays(block, ["Density", "IBlank"])
    iblank, rho = PA["IBlank"], PA["Density"]
    seam = np.unique(np.nonzero(iblank == -1)[1])
    check(PP.shape == (38, 76, 38, 3) and set(np.unique(iblank)) == {-1, 1} and
          seam.tolist() == [0, 74, 75] and (iblank[:, seam] == -1).all(),
          "post: 38 x 76 x 38 points, IBLANK 1, and -1 exactly on the rows j = %s"
          % seam.tolist())
    check(np.array_equal(PP[:, 75], PP[:, 0]) and rho.min() == rho.max() == 1.0,
          "post: the seam row j = 75 lies on j = 0 (bitwise), density 1 everywhere")
    volumes = ft.hexahedron_volumes(PP)
    volume = float(volumes.sum())
    ncells = volumes.size
    # The cells with an IBLANK -1 vertex: losing them (treating fringe points as holes)
    # would lower the sum by their share of the volume.
    fringe = np.any([c == -1 for c in ft.cell_corners(iblank)], axis=0)
    fringe_share = float(volumes[fringe].sum()) / volume
else:
    ncells = None
# rho0 = 1: n = n0 at every vertex, so every image is exactly 0 (and the interferogram's
# intensity cos^2(pi F) exactly 1): nothing to integrate, no gradient, in every view.
ZERO_MODES = {"Optical Path Difference": ["OpticalPathDifference", "Intensity"],
              "Schlieren": ["Deflection", "Intensity", "OpticalPathDifference"],
              "Shadowgraph": ["LaplacianOPD", "Intensity", "OpticalPathDifference"],
              "Interferogram": ["FringeNumber", "OpticalPathDifference"]}
POST_VIEWS = {"-z": VIEWS["-z"], "(1, -2, 0.5)": VIEWS["(1, -2, 0.5)"]}
for view, props in POST_VIEWS.items():
    for mode, arrays in ZERO_MODES.items():
        img = ft.render(post, DENSITY, OpticalMode=mode, ReferenceDensity=1.0,
                        GladstoneDaleConstant=K, Resolution=[200, 200], **props)
        if not root:
            continue
        worst = max(float(np.abs(img[name]).max()) for name in arrays)
        intensity_ok = mode != "Interferogram" or (img["Intensity"] == 1.0).all()
        check(worst == 0.0 and intensity_ok and img.field["NumberOfCellsEmpty"] == ncells,
              "post %s, %s, rho0 = 1: %s exactly 0 (max %.1e)%s; all %d cells with "
              "nothing to add" % (view, mode, "/".join(arrays), worst,
                                  ", Intensity exactly 1" if mode == "Interferogram" else "",
                                  img.field["NumberOfCellsEmpty"]))
# rho0 = 0: sum OPD dA = K x volume. Measured (rel) at 400^2: -z +9.7e-5, (1, -2, 0.5)
# +3.0e-5 (midpoint rule on the curved rim; rho is constant, so no interpolant depends on
# the decomposition); the same on 3 ranks. Tolerance 5e-4. The fringe cells hold 4 % of the
# volume (checked below), a double-counted or missing seam far more than that.
POST_TOL = 5e-4
if root:
    check(fringe_share > 20 * POST_TOL,
          "post: the cells with an IBLANK -1 vertex hold %.1f %% of the volume"
          % (100 * fringe_share))
for view, props in POST_VIEWS.items():
    img = ft.render(post, DENSITY, OpticalMode="Optical Path Difference", ReferenceDensity=0.0,
                    GladstoneDaleConstant=K, Resolution=[400, 400], **props)
    if root:
        rel = ft.pixel_sum(img) / (K * volume) - 1
        check(abs(rel) <= POST_TOL and img.field["NumberOfCellsUsed"] == ncells,
              "post %s, rho0 = 0: sum OPD dA = %.9e vs K x volume (numpy) %.9e, rel %+.1e "
              "(<= %.0e); %d cells used, %d skipped (ghosts of the reader's pieces)"
              % (view, ft.pixel_sum(img), K * volume, rel, POST_TOL,
                 img.field["NumberOfCellsUsed"], img.field["NumberOfCellsSkipped"]))
say("     2. post %.1f s" % elapsed(t0))

# --------------------------------------------------------------------------------------
# 3. Enzo AMR, all 8 levels: covered cells counted once
# --------------------------------------------------------------------------------------
t0 = time.perf_counter()
HIERARCHY = os.path.join(ft.DATA, "DD0010", "moving7_0010.hierarchy")
LEVELS = 8
# As recipe 4 of RECIPES.md: Level is the finest level loaded.
amr = ps.EnzoReader(FileNames=[HIERARCHY], CellArrayStatus=["Density"])
amr.Level = LEVELS - 1
if root:
    reader = vtkAMREnzoReader()
    reader.SetController(None)
    reader.SetConvertToCGS(0)          # as ParaView's EnzoReader: code units
    reader.SetFileName(HIERARCHY)
    reader.SetMaxLevel(LEVELS - 1)
    reader.UpdateInformation()
    reader.SetCellArrayStatus("Density", 1)
    reader.Update()
    data = reader.GetOutput()
    rho, ghosts, cell_volumes = ft.amr_cells(data, "Density")
    covered = (ghosts & (REFINED | HIDDEN)) != 0
    mass_once = float((rho * cell_volumes)[~covered].sum())
    mass_all = float((rho * cell_volumes).sum())
    check(data.GetNumberOfLevels() == LEVELS and covered.sum() > 0 and
          not (ghosts & (HIDDEN | DUPLICATE)).any(),
          "Enzo (standalone): %d levels, %d of %d cells covered by finer levels, marked "
          "REFINEDCELL only" % (data.GetNumberOfLevels(), covered.sum(), len(rho)))
    check(mass_all / mass_once > 2.0,
          "Enzo: mass of the cells not covered %.9g, of all cells %.9g (x %.3f): a double "
          "count shows" % (mass_once, mass_all, mass_all / mass_once))
# Measured (rel) at 512^2: -z -1.1e-3, (1, -2, 0.5) +2.7e-3; at 256^2 to 1024^2 over
# three views at most 3.1e-3 (the midpoint rule over footprints that are not whole pixels:
# level-7 cells are 1/4 pixel wide; it is exact only at 2048^2, too slow here). Tolerance
# 5e-3; counting the covered cells too would give +120 %.
AMR_TOL = 5e-3
# Code-unit density 0.1 to 2.6e5 (mean 0.23): a smaller K keeps the validity figures quiet.
K_AMR = K * 1e-2
for view in ("-z", "(1, -2, 0.5)"):
    img = ft.render(amr, ["CELLS", "Density"], OpticalMode="Optical Path Difference",
                    GladstoneDaleConstant=K_AMR, Resolution=[512, 512], **VIEWS[view])
    if root:
        total = ft.pixel_sum(img)
        rel = total / (K_AMR * mass_once) - 1
        check(abs(rel) <= AMR_TOL,
              "Enzo %s: sum OPD dA = %.9e vs K x mass of the cells not covered %.9e, rel %+.1e "
              "(<= %.0e); K x mass of all cells %.9e" % (view, total, K_AMR * mass_once, rel,
                                                        AMR_TOL, K_AMR * mass_all))
        check(img.field["NumberOfCellsSkipped"] == covered.sum() and
              img.field["NumberOfCellsUsed"] == len(rho) - covered.sum(),
              "Enzo %s: %d cells skipped (%d covered), %d used (%d not covered)"
              % (view, img.field["NumberOfCellsSkipped"], covered.sum(),
                 img.field["NumberOfCellsUsed"], len(rho) - covered.sum()))
say("     3. Enzo %.1f s" % elapsed(t0))

say("wall time %.1f s" % elapsed(T_START))
if root:
    ft.finish()
