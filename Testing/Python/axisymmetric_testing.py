"""What the axisymmetric scene's tests share (python.Axisymmetric, python.AxisymmetricFieldSpace):
the phantom's Gaussian in the meridian half-plane, meshes built in numpy, the filter's
axisymmetric image and the second-order tolerance C (h / sigma)^2."""
import math

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import (VTK_QUAD, vtkImageData, vtkMultiBlockDataSet,
                                           vtkUnstructuredGrid)

import flowimaging_testing as ft

K = ft.K_AIR
# The Gaussian of density 1 + AMP exp(-((x - CX)^2 + r^2) / SIGMA^2) about the x axis.
AMP, SIGMA, CX = 0.5, 0.3, 0.1
# View directions: across the axis, oblique (about 27 degrees off across) and steep (57).
VIEWS = {"side": [0.0, 0.0, -1.0], "oblique": [0.5, 0.3, -1.0], "steep": [1.5, -0.4, -1.0]}
UP = [0.0, 1.0, 0.0]
RES = 97  # odd: the middle row and column are the rays through the image centre


def tol2(c, h, scale=SIGMA):
    """A second-order bound: c (h / scale)^2."""
    return c * (h / scale) ** 2


def meridian(grid, n, **kw):
    """The phantom's axisymmetric grid: 2n - 1 x n points over x in [-1, 1], r in [0, 1]."""
    props = dict(ObjectType="Gaussian", Amplitude=AMP, BackgroundDensity=1.0,
                 Center=[CX, 0, 0], Width=SIGMA)
    props.update(kw)
    src = ps.FlowImagingPhantom(GridType=grid, Dimensions=[2 * n - 1, n, 2],
                                Bounds=[-1, 1, 0, 1, -1, 1], **props)
    src.UpdatePipeline()
    return src


def image(source, density=("POINTS", "Density"), **kw):
    """The axisymmetric image of `source` about the x axis, RES^2 pixels over 1.6 x 1.6 about
    the origin; `kw` sets the mode, the derivatives and anything else."""
    props = dict(SceneModel="Axisymmetric", ReferenceDensity=1.0, GladstoneDaleConstant=K,
                 ImageSize=[1.6, 1.6], UseInputCenter=0, ImageCenter=[0, 0, 0],
                 Resolution=[RES, RES])
    props.update(kw)
    return ft.render(source, list(density), **props)


def unstructured(points, cells, arrays, cell_arrays=None):
    """A vtkUnstructuredGrid of (type, ids) cells with point (and cell) arrays."""
    ug = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(points, float), deep=1))
    ug.SetPoints(pts)
    for kind, ids in cells:
        ug.InsertNextCell(kind, len(ids), [int(i) for i in ids])
    for data, named in ((ug.GetPointData(), arrays), (ug.GetCellData(), cell_arrays or {})):
        for name, values in named.items():
            a = numpy_to_vtk(np.ascontiguousarray(values, float), deep=1)
            a.SetName(name)
            data.AddArray(a)
    return ug


def lattice(xs, rs):
    """Points (x, r, 0) of the lattice xs x rs (x fastest) and its quads."""
    nx = len(xs)
    X, R = np.meshgrid(xs, rs)
    points = np.c_[X.ravel(), R.ravel(), np.zeros(X.size)]
    quads = [(i + nx * j, i + 1 + nx * j, i + 1 + nx * (j + 1), i + nx * (j + 1))
             for j in range(len(rs) - 1) for i in range(nx - 1)]
    return points, quads


def turned_patch(n=21, side=0.5, degrees=17.0, centre=(0.1, 0.5)):
    """An overset patch: the n x n lattice over a square of `side`, turned by `degrees`
    about `centre` (points (x, r, 0) and quads, as lattice gives them)."""
    u = np.linspace(-0.5 * side, 0.5 * side, n)
    points, quads = lattice(u, u)
    turn = math.radians(degrees)
    px, pr = points[:, 0].copy(), points[:, 1].copy()
    points[:, 0] = centre[0] + math.cos(turn) * px - math.sin(turn) * pr
    points[:, 1] = centre[1] + math.sin(turn) * px + math.cos(turn) * pr
    return points, quads


def gauss_density(points):
    """The Gaussian's density at meridian points (x, r, 0)."""
    return 1.0 + AMP * np.exp(-((points[:, 0] - CX) ** 2 + points[:, 1] ** 2) / SIGMA ** 2)


def cylinder_chord(p, d, radius, x0, x1):
    """The exact length of each ray (points p, unit d) inside the cylinder about the x axis
    of radius `radius` between the planes x = x0 and x = x1, computed in 3-D."""
    # r^2 along p + z d: (py + z dy)^2 + (pz + z dz)^2 = radius^2.
    a = d[1] ** 2 + d[2] ** 2
    b = p[..., 1] * d[1] + p[..., 2] * d[2]
    c = p[..., 1] ** 2 + p[..., 2] ** 2 - radius ** 2
    disc = np.clip(b * b - a * c, 0.0, None)
    lo, hi = (-b - np.sqrt(disc)) / a, (-b + np.sqrt(disc)) / a
    if d[0] != 0:
        za, zb = (x0 - p[..., 0]) / d[0], (x1 - p[..., 0]) / d[0]
        lo, hi = np.maximum(lo, np.minimum(za, zb)), np.minimum(hi, np.maximum(za, zb))
    else:
        inside = (p[..., 0] >= x0) & (p[..., 0] <= x1)
        hi = np.where(inside, hi, lo)
    return np.where(b * b - a * c > 0, np.clip(hi - lo, 0.0, None), 0.0)


# The Gaussian on a 65 x 33 lattice of the meridian half-plane, as given in other forms.
LATTICE_XS, LATTICE_RS = np.linspace(-1, 1, 65), np.linspace(0, 1, 33)


def gauss_two_blocks():
    """The lattice as two unstructured blocks of quads sharing the column x = 0.0625."""
    blocks = vtkMultiBlockDataSet()
    for b, (lo, hi) in enumerate(((0, 35), (34, 65))):
        points, quads = lattice(LATTICE_XS[lo:hi], LATTICE_RS)
        blocks.SetBlock(b, unstructured(points, [(VTK_QUAD, q) for q in quads],
                                        {"Density": gauss_density(points)}))
    return blocks


def gauss_image_data():
    """The lattice as a 2-D vtkImageData with point data."""
    grid = vtkImageData()
    grid.SetDimensions(len(LATTICE_XS), len(LATTICE_RS), 1)
    grid.SetOrigin(-1, 0, 0)
    grid.SetSpacing(2.0 / 64, 1.0 / 32, 1)
    points = np.array([grid.GetPoint(i) for i in range(grid.GetNumberOfPoints())])
    density = numpy_to_vtk(gauss_density(points), deep=1)
    density.SetName("Density")
    grid.GetPointData().AddArray(density)
    return grid
