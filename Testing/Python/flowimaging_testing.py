"""Shared helpers of the pvbatch tests: loading the plugin by name, fetching images as
numpy arrays, and the closed-form answers of Documentation/physics.md section 8 and the
display range of Filters/Core/DisplayRange.h (computed here, independently of the plugin).
Field data, ranks and PNG writing come from the plugin's own module `flowimaging`
(importable once load_plugin() has run)."""
import math
import os
import sys

import numpy as np
import paraview.simple as ps
from paraview import servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow
from vtkmodules.vtkIOImage import vtkPNGReader

DATA = os.environ.get("FLOWIMAGING_DATA",
                      os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Data"))
K_AIR = 2.26e-4

_failures = []


def load_plugin():
    """Load FlowImaging by its name (PV_PLUGIN_CONFIG_FILE lists it, not auto-loaded)."""
    if not hasattr(ps, "ComputationalFlowImaging"):
        ps.LoadDistributedPlugin("FlowImaging", remote=False, ns=vars(ps))
    assert hasattr(ps, "ComputationalFlowImaging"), "plugin FlowImaging did not load"


def reference_arguments():
    """The options of the tests that compare ranks: --write DIR (one process writes the
    reference images) or --compare DIR (the ranks compare with them)."""
    import argparse
    parser = argparse.ArgumentParser()
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", metavar="DIR")
    group.add_argument("--compare", metavar="DIR")
    return parser.parse_args()


def say(text):
    """Print to the process's real stdout (pvbatch routes sys.stdout through VTK's output
    window, which a test may replace to capture error messages)."""
    out = sys.__stdout__ or sys.stdout
    out.write(text + "\n")
    out.flush()


def run_capturing(proxy, fetch=True):
    """Update `proxy` and, with `fetch`, fetch its output, capturing what VTK prints
    meanwhile: returns (output, or None without `fetch`; the messages). ParaView's output
    window comes back afterwards, also on an exception."""
    previous = vtkOutputWindow.GetInstance()
    previous.Register(None)
    window = vtkStringOutputWindow()
    vtkOutputWindow.SetInstance(window)
    try:
        proxy.UpdatePipeline()
        out = servermanager.Fetch(proxy) if fetch else None
    finally:
        vtkOutputWindow.SetInstance(previous)
    return out, window.GetOutput()


def check(condition, message):
    """Record a failed expectation (all are reported; finish() exits non-zero)."""
    status = "ok  " if condition else "FAIL"
    say("%s %s" % (status, message))
    if not condition:
        _failures.append(message)


def finish():
    if _failures:
        say("%d expectation(s) failed:" % len(_failures))
        for f in _failures:
            say("  - " + f)
        sys.exit(1)
    say("all expectations met")


class Image:
    """A fetched output image: arrays as (ny, nx[, c]) numpy arrays, ray coordinates S, T
    from the image geometry, and the field data as a dict."""

    def __init__(self, proxy):
        data = servermanager.Fetch(proxy)
        self.data = data
        nx, ny, _ = data.GetDimensions()
        self.nx, self.ny = nx, ny
        ox, oy, _ = data.GetOrigin()
        dx, dy, _ = data.GetSpacing()
        self.pixel_area = dx * dy
        s = ox + dx * np.arange(nx)
        t = oy + dy * np.arange(ny)
        self.T, self.S = np.meshgrid(t, s, indexing="ij")
        self.arrays = {}
        pd = data.GetPointData()
        for i in range(pd.GetNumberOfArrays()):
            a = pd.GetArray(i)
            v = vtk_to_numpy(a)
            shape = (ny, nx) if a.GetNumberOfComponents() == 1 else (ny, nx, a.GetNumberOfComponents())
            self.arrays[a.GetName()] = v.reshape(shape)
        import flowimaging  # the plugin is loaded: there is an image
        self.field = flowimaging.field_data(data)

    def __getitem__(self, name):
        return self.arrays[name]


def read_png(path):
    """A PNG read by VTK's reader (independent of flowimaging.write_png): (the scalars'
    type, e.g. "unsigned char"; the pixels as (ny, nx) or (ny, nx, components), rows
    bottom to top as VTK has them)."""
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    out = reader.GetOutput()
    nx, ny, _ = out.GetDimensions()
    scalars = out.GetPointData().GetScalars()
    components = scalars.GetNumberOfComponents()
    shape = (ny, nx) if components == 1 else (ny, nx, components)
    return scalars.GetDataTypeAsString(), vtk_to_numpy(scalars).reshape(shape)


def expected_display_range(values, mode, scale="Relative"):
    """The colour range of an image by the definition of Filters/Core/DisplayRange.h,
    computed here in numpy from the Intensity values (finite values assumed: the caller
    checks): schlieren and shadowgraph in the Relative scale [-v, v], v the magnitude at
    0-based index floor(199 m / 200) of the m sorted |values| (1 where that is 0);
    interferograms [0, 1]; otherwise [min, max] (max = min + 1 when flat)."""
    v = np.asarray(values, float).ravel()
    if mode == "Interferogram":
        return [0.0, 1.0]
    if mode in ("Schlieren", "Shadowgraph") and scale == "Relative":
        if v.size == 0:
            return [-1.0, 1.0]
        top = float(np.sort(np.abs(v))[(v.size * 199) // 200]) or 1.0
        return [-top, top]
    if v.size == 0:
        return [0.0, 1.0]
    lo, hi = float(v.min()), float(v.max())
    return [lo, hi if hi > lo else lo + 1.0]


def view_basis(direction, up):
    """(d, u, v) of Documentation/physics.md section 1, computed apart from the plugin."""
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    w = np.asarray(up, float)
    w = w / np.linalg.norm(w)
    v = w - np.dot(w, d) * d
    v = v / np.linalg.norm(v)
    u = np.cross(d, v)
    return d, u, v


def rel_l2(got, expected):
    return float(np.linalg.norm(got - expected) / np.linalg.norm(expected))


class Points:
    """Image-plane coordinates S, T (arrays) to evaluate the closed forms below at, as an
    Image's own S, T are."""

    def __init__(self, S, T):
        self.S, self.T = S, T


def gaussian_fields(image, K, amplitude, widths, center, image_center, direction, up):
    """Closed-form OPD, deflection (eps_s, eps_t) and Laplacian of a Gaussian blob
    dn = K A exp(-(x - c)^T M (x - c)), M = diag(1/sigma_i^2), for parallel rays along d.

    Along x = x0 + z d, with P = M - (M d)(M d)^T / (d^T M d):
      OPD = K A sqrt(pi / d^T M d) exp(-x0^T P x0),
      dOPD/ds = -2 (u^T P x0) OPD,
      lap OPD = [4 ((u^T P x0)^2 + (v^T P x0)^2) - 2 (u^T P u + v^T P v)] OPD.
    For sigma_x = sigma_y = sigma_z this is the isotropic formula of Documentation/physics.md
    section 8."""
    d, u, v = view_basis(direction, up)
    M = np.diag(1.0 / np.asarray(widths, float) ** 2)
    Md = M @ d
    dMd = float(d @ Md)
    P = M - np.outer(Md, Md) / dMd
    base = np.asarray(image_center, float) - np.asarray(center, float)
    x0 = base[None, None, :] + image.S[..., None] * u + image.T[..., None] * v
    Px0 = x0 @ P
    q = np.einsum("...i,...i", x0, Px0)
    opd = K * amplitude * math.sqrt(math.pi / dMd) * np.exp(-q)
    us = Px0 @ u
    vt = Px0 @ v
    eps_s = -2.0 * us * opd
    eps_t = -2.0 * vt * opd
    lap = (4.0 * (us ** 2 + vt ** 2) - 2.0 * (u @ P @ u + v @ P @ v)) * opd
    return opd, eps_s, eps_t, lap


def sphere_opd(image, K, excess, radius, center, image_center, direction, up):
    """Uniform sphere: OPD = 2 K drho sqrt(R^2 - r^2) inside the rim, 0 outside."""
    d, u, v = view_basis(direction, up)
    rel = np.asarray(center, float) - np.asarray(image_center, float)
    sc, tc = rel @ u, rel @ v
    r2 = (image.S - sc) ** 2 + (image.T - tc) ** 2
    return 2.0 * K * excess * np.sqrt(np.clip(radius ** 2 - r2, 0.0, None))


# --------------------------------------------------------------------------------------
# Helpers for tests that run under `mpiexec ... pvbatch --sym` as well as serially, and
# for expected values computed from structured or AMR data in numpy.
# --------------------------------------------------------------------------------------
def render(source, density, **properties):
    """The image of `source` as an Image. `density` is [association, name], always given:
    paraview.simple takes array defaults from the active source, which after a first image
    is that image. Collective under MPI (every rank must call it); rank 0 gets the whole
    image."""
    ps.SetActiveSource(source)
    f = ps.ComputationalFlowImaging(Input=source, DensityArray=list(density), **properties)
    image = Image(f)
    ps.Delete(f)
    return image


def producer(data):
    """A pipeline source (TrivialProducer) holding `data` (this rank's, under MPI), updated."""
    source = ps.TrivialProducer()
    source.GetClientSideObject().SetOutput(data)
    source.UpdatePipeline()
    return source


def compare_with_reference(args, image, array, name, label, strategy, tolerance=1e-12):
    """For the tests that compare ranks (reference_arguments): rank 0's `array` of `image`
    saved as the reference (--write, 1 process, strategy 'Auto') or checked against it
    (--compare) to `tolerance` of its maximum; other ranks' images must be empty."""
    import flowimaging
    rank, size = flowimaging.rank_and_size()
    if rank != 0:
        check(image.data.GetNumberOfPoints() == 0, label + ": empty off rank 0")
        return
    path = os.path.join(args.write or args.compare, name.replace(" ", "_") + ".npy")
    if args.write:
        os.makedirs(args.write, exist_ok=True)
        if strategy == "Auto":
            np.save(path, image[array])
        return
    reference = np.load(path)
    top = float(np.abs(reference).max())
    diff = float(np.abs(image[array] - reference).max()) / top if top > 0 else np.inf
    check(diff <= tolerance, "%s: %s equals the 1-process image (max rel. diff %.1e)"
          % (label, array, diff))


def pixel_sum(image, array="OpticalPathDifference"):
    """sum over pixels of array x pixel area (for the OPD: K x integral of rho - rho0 over
    the counted cells, up to the midpoint rule of the pixel sum)."""
    return float(image[array].sum() * image.pixel_area)


def structured_arrays(grid, names=()):
    """Points of a vtkStructuredGrid as a (nk, nj, ni, 3) array and the named point arrays
    as (nk, nj, ni[, c]) arrays (VTK order: i fastest)."""
    dims = [0, 0, 0]
    grid.GetDimensions(dims)
    ni, nj, nk = dims
    points = vtk_to_numpy(grid.GetPoints().GetData()).astype(float).reshape(nk, nj, ni, 3)
    arrays = {}
    for name in names:
        a = vtk_to_numpy(grid.GetPointData().GetArray(name))
        arrays[name] = a.reshape((nk, nj, ni) + a.shape[1:])
    return points, arrays


def structured_grid(points, arrays):
    """A vtkStructuredGrid from (nk, nj, ni, 3) points and (nk, nj, ni) point arrays."""
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkStructuredGrid
    from vtkmodules.util.numpy_support import numpy_to_vtk
    nk, nj, ni, _ = points.shape
    grid = vtkStructuredGrid()
    grid.SetDimensions(ni, nj, nk)
    vtk_points = vtkPoints()
    vtk_points.SetData(numpy_to_vtk(np.ascontiguousarray(points.reshape(-1, 3)), deep=1))
    grid.SetPoints(vtk_points)
    for name, values in arrays.items():
        a = numpy_to_vtk(np.ascontiguousarray(values.reshape(ni * nj * nk, -1)), deep=1)
        a.SetName(name)
        grid.GetPointData().AddArray(a)
    return grid


def cell_corners(values):
    """The 8 corner values of every cell of a structured (nk, nj, ni[, c]) point array, in
    VTK's hexahedron order, each (nk-1, nj-1, ni-1[, c])."""
    v = values
    return [v[:-1, :-1, :-1], v[:-1, :-1, 1:], v[:-1, 1:, 1:], v[:-1, 1:, :-1],
            v[1:, :-1, :-1], v[1:, :-1, 1:], v[1:, 1:, 1:], v[1:, 1:, :-1]]


def hexahedron_volumes(points):
    """Volumes (nk-1, nj-1, ni-1) of the cells of a structured grid given as (nk, nj, ni, 3)
    points, each hexahedron as six tetrahedra around its diagonal 0-6: exact for planar
    faces."""
    c = cell_corners(points)
    vol = 0.0
    for a, b, e in ((1, 2, 6), (2, 3, 6), (3, 7, 6), (7, 4, 6), (4, 5, 6), (5, 1, 6)):
        vol = vol + np.einsum("...i,...i", np.cross(c[a] - c[0], c[b] - c[0]),
                              c[e] - c[0]) / 6.0
    return vol


def amr_cells(amr, array):
    """The cells of a vtkOverlappingAMR as flat numpy arrays over all its blocks: the
    array's values, vtkGhostType and cell volume."""
    values, ghosts, volumes = [], [], []
    for level in range(amr.GetNumberOfLevels()):
        for index in range(amr.GetNumberOfDataSets(level)):
            grid = amr.GetDataSet(level, index)
            if grid is None:
                continue
            v = vtk_to_numpy(grid.GetCellData().GetArray(array)).astype(float)
            g = grid.GetCellData().GetArray("vtkGhostType")
            values.append(v)
            ghosts.append(vtk_to_numpy(g) if g is not None else np.zeros(len(v), np.uint8))
            volumes.append(np.full(len(v), float(np.prod(grid.GetSpacing()))))
    return np.concatenate(values), np.concatenate(ghosts), np.concatenate(volumes)
