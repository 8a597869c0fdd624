"""Overlapping 2-D pieces of an axisymmetric scene counted once (Documentation/overlaps.md,
"Axisymmetric pieces"): OverlapRule decides per point of the meridian plane and the losing
triangles are clipped to what the winners leave. Against images of pieces that do not
overlap, computed by the filter with nothing to resolve:

1. Pieces sharing layers: the phantom's Gaussian on the 65 x 33 lattice as two blocks that
   share 8 columns of cells, and as the two blocks of python.Axisymmetric with the second
   given twice. 'Finest Cell' and 'Block Order' give the one-block image (to 1e-12 of its
   peak), MeridianOverlapFraction 0 and no warning; 'Count All' counts the shared cells
   twice, warns, and its excess over the one-block image is the image of the shared cells.
2. An overset patch that does not match: a finer lattice turned by 17 degrees inside a
   coarse one, both carrying the same linear field f = a + b x + c r, which both
   interpolate exactly. Whichever block wins ('Finest Cell': the patch, whose cells are
   smaller; 'Block Order' with either block first) the clipped triangles and the winner
   cover the plane once: the image is the coarse block's alone to 1e-12, side and oblique
   views; 'Count All' adds the patch's own image. Field-space schlieren of f = a + b x
   (its point gradients exact on both meshes) likewise.
3. Cell data: the patch of density 2 in the coarse block of density 1: 'Finest Cell' gives
   the coarse image plus (2 - 1) times the patch's image of density 1.
4. Blanking: the coarse cells under an aligned finer patch marked HIDDENCELL or REFINEDCELL
   are skipped before overlaps are looked for: under 'Finest Cell' and 'Count All' the
   image is that of the cells left and the patch as blocks that do not overlap.
"""
import numpy as np
import paraview.simple as ps
from vtkmodules.vtkCommonCore import vtkUnsignedCharArray
from vtkmodules.vtkCommonDataModel import VTK_QUAD, vtkMultiBlockDataSet

import axisymmetric_testing as ax
import flowimaging_testing as ft

ft.load_plugin()
EXACT = 1e-12
VIEWS = {"side": [0.0, 0.0, -1.0], "oblique": [0.5, 0.3, -1.0]}


def multiblock(*blocks):
    mb = vtkMultiBlockDataSet()
    for i, b in enumerate(blocks):
        mb.SetBlock(i, b)
    return mb


def render(data, density=("POINTS", "Density"), **kw):
    """The image of `data` and the warnings it gave."""
    source = ft.producer(data)
    props = dict(SceneModel="Axisymmetric", ReferenceDensity=0.0, GladstoneDaleConstant=ax.K,
                 ImageSize=[1.6, 1.6], UseInputCenter=0, ImageCenter=[0, 0.2, 0],
                 Resolution=[ax.RES, ax.RES], OpticalMode="Optical Path Difference")
    props.update(kw)
    ps.SetActiveSource(source)
    f = ps.ComputationalFlowImaging(Input=source, DensityArray=list(density), **props)
    _, messages = ft.run_capturing(f)
    img = ft.Image(f)
    ps.Delete(f)
    ps.Delete(source)
    return img, messages


def columns(lo, hi, density=ax.gauss_density):
    """Columns [lo, hi) of points of the Gaussian lattice as an unstructured block."""
    points, quads = ax.lattice(ax.LATTICE_XS[lo:hi], ax.LATTICE_RS)
    return ax.unstructured(points, [(VTK_QUAD, q) for q in quads], {"Density": density(points)})


def rel(a, b):
    return float(np.abs(a - b).max() / np.abs(b).max())


# 1. Pieces sharing layers.
whole = columns(0, 65)
ref, _ = render(multiblock(whole), ViewDirection=VIEWS["oblique"])
opd_ref = ref["OpticalPathDifference"]
shared = columns(30, 39)  # the 8 columns of cells both pieces have
cases = {"two blocks sharing 8 columns": (columns(0, 39), columns(30, 65)),
         "a block given twice": tuple(ax.gauss_two_blocks().GetBlock(b) for b in (0, 1, 1))}
for name, blocks in cases.items():
    for rule in ("Finest Cell", "Block Order"):
        img, messages = render(multiblock(*blocks), ViewDirection=VIEWS["oblique"], OverlapRule=rule)
        d = rel(img["OpticalPathDifference"], opd_ref)
        ft.check(d < EXACT and img.field["MeridianOverlapFraction"] == 0.0
                 and img.field["NumberOfClippedTriangles"] > 0 and "overlap" not in messages,
                 "%s, %s: the one-block image (max rel. diff %.1e), overlap fraction %g, "
                 "%d triangles clipped, no warning" % (name, rule, d,
                 img.field["MeridianOverlapFraction"], img.field["NumberOfClippedTriangles"]))
img, messages = render(multiblock(*cases["two blocks sharing 8 columns"]),
                       ViewDirection=VIEWS["oblique"], OverlapRule="Count All")
only, _ = render(multiblock(shared), ViewDirection=VIEWS["oblique"])
d = rel(img["OpticalPathDifference"] - opd_ref, only["OpticalPathDifference"])
share = 8.0 / 64.0
ft.check("overlap" in messages and abs(img.field["MeridianOverlapFraction"] - share) < 0.01
         and d < 1e-11 and img.field["NumberOfClippedTriangles"] == 0,
         "Count All: warned, overlap fraction %.3f (about %.3f), excess = the shared cells' "
         "image (max rel. diff %.1e)" % (img.field["MeridianOverlapFraction"], share, d))

# 2. An overset patch turned by 17 degrees about (0.1, 0.5): 21 x 21 points over a square
#    of side 0.5 (cells 0.025 against the coarse block's 0.0625 x 0.0625).
A, B, C = 1.0, 0.3, -0.4


def linear(points, c=C):
    return A + B * points[:, 0] + c * points[:, 1]


coarse_pts, coarse_quads = ax.lattice(np.linspace(-1, 1, 33), np.linspace(0, 1, 17))
patch_pts, patch_quads = ax.turned_patch()


def block(points, quads, values, cells=None):
    return ax.unstructured(points, [(VTK_QUAD, q) for q in quads], {"Density": values},
                           cell_arrays=cells)


for view, direction in VIEWS.items():
    coarse = block(coarse_pts, coarse_quads, linear(coarse_pts))
    patch = block(patch_pts, patch_quads, linear(patch_pts))
    base, _ = render(multiblock(coarse), ViewDirection=direction)
    alone, _ = render(multiblock(patch), ViewDirection=direction)
    for rule, order in (("Finest Cell", (coarse, patch)), ("Block Order", (patch, coarse)),
                        ("Block Order", (coarse, patch))):
        img, messages = render(multiblock(*order), ViewDirection=direction, OverlapRule=rule)
        d = rel(img["OpticalPathDifference"], base["OpticalPathDifference"])
        first = "patch" if order[0] is patch else "coarse"
        ft.check(d < EXACT and img.field["NumberOfClippedTriangles"] > 0 and "overlap" not in messages,
                 "overset patch, linear field, %s view, %s (%s first): the coarse image "
                 "(max rel. diff %.1e; %d triangles clipped)"
                 % (view, rule, first, d, img.field["NumberOfClippedTriangles"]))
    img, _ = render(multiblock(coarse, patch), ViewDirection=direction, OverlapRule="Count All")
    d = rel(img["OpticalPathDifference"] - base["OpticalPathDifference"],
            alone["OpticalPathDifference"])
    ft.check(d < 1e-11, "overset patch, %s view, Count All: the patch's image added (max rel. "
             "diff %.1e)" % (view, d))

# Field-space deflections of f = a + b x: the point gradients (b, 0) are exact on both meshes.
coarse = block(coarse_pts, coarse_quads, linear(coarse_pts, 0.0))
patch = block(patch_pts, patch_quads, linear(patch_pts, 0.0))
for view, direction in VIEWS.items():
    schlieren = dict(ViewDirection=direction, OpticalMode="Schlieren", DerivativeMethod="Field Space")
    base, _ = render(multiblock(coarse), **schlieren)
    img, _ = render(multiblock(coarse, patch), **schlieren)
    d = rel(img["Deflection"], base["Deflection"])
    ft.check(d < EXACT and img.field["NumberOfClippedTriangles"] > 0,
             "overset patch, f = a + b x, %s view: field-space deflections of the coarse image "
             "(max rel. diff %.1e)" % (view, d))

# 3. Cell data: density 2 in the patch, 1 in the coarse block.
ones = np.ones(len(coarse_quads))
coarse = block(coarse_pts, coarse_quads, linear(coarse_pts), cells={"Rho": ones})
patch = block(patch_pts, patch_quads, linear(patch_pts), cells={"Rho": 2.0 * np.ones(len(patch_quads))})
patch_one = block(patch_pts, patch_quads, linear(patch_pts), cells={"Rho": np.ones(len(patch_quads))})
for view, direction in VIEWS.items():
    base, _ = render(multiblock(coarse), density=("CELLS", "Rho"), ViewDirection=direction)
    alone, _ = render(multiblock(patch_one), density=("CELLS", "Rho"), ViewDirection=direction)
    img, _ = render(multiblock(coarse, patch), density=("CELLS", "Rho"), ViewDirection=direction)
    expected = base["OpticalPathDifference"] + alone["OpticalPathDifference"]
    d = rel(img["OpticalPathDifference"], expected)
    ft.check(d < EXACT, "cell data, %s view: coarse image + the patch's excess (max rel. diff "
             "%.1e)" % (view, d))
# 4. Blanking: the Gaussian lattice with the cells under a 2x finer patch (x in [-0.25, 0.25],
#    r in [0.25, 0.75], aligned with the coarse cells) marked HIDDENCELL, or REFINEDCELL as
#    AMR readers mark covered cells: those cells are skipped before any overlap is looked
#    for, so under every rule the image is that of the coarse cells left and the patch,
#    given as blocks that do not overlap (the coarse block without those cells).
xs, rs = ax.LATTICE_XS, ax.LATTICE_RS
points, quads = ax.lattice(xs, rs)
nxc = len(xs) - 1
i0, i1 = int(np.searchsorted(xs, -0.25)), int(np.searchsorted(xs, 0.25))
j0, j1 = int(np.searchsorted(rs, 0.25)), int(np.searchsorted(rs, 0.75))
under = np.zeros(len(quads), bool)
for j in range(j0, j1):
    under[j * nxc + i0:j * nxc + i1] = True
fine_x = np.linspace(xs[i0], xs[i1], 2 * (i1 - i0) + 1)
fine_r = np.linspace(rs[j0], rs[j1], 2 * (j1 - j0) + 1)
fpts, fquads = ax.lattice(fine_x, fine_r)
fine = block(fpts, fquads, ax.gauss_density(fpts))
rest = block(points, [q for q, u in zip(quads, under) if not u], ax.gauss_density(points))
expected, _ = render(multiblock(rest, fine), ViewDirection=VIEWS["oblique"], OverlapRule="Count All")
for flag, name in ((32, "HIDDENCELL"), (8, "REFINEDCELL")):
    blanked = block(points, quads, ax.gauss_density(points))
    ghosts = vtkUnsignedCharArray()
    ghosts.SetName("vtkGhostType")
    for u in under:
        ghosts.InsertNextValue(flag if u else 0)
    blanked.GetCellData().AddArray(ghosts)
    for rule in ("Finest Cell", "Count All"):
        img, messages = render(multiblock(blanked, fine), ViewDirection=VIEWS["oblique"],
                               OverlapRule=rule)
        d = rel(img["OpticalPathDifference"], expected["OpticalPathDifference"])
        ft.check(d < EXACT and img.field["NumberOfCellsSkipped"] == under.sum()
                 and img.field["MeridianOverlapFraction"] == 0.0 and "overlap" not in messages,
                 "cells under a patch marked %s, %s: the image of the rest and the patch (max "
                 "rel. diff %.1e), %d cells skipped" % (name, rule, d,
                                                        img.field["NumberOfCellsSkipped"]))
ft.finish()
