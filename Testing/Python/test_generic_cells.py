"""3-D cells without a dedicated decomposition go through VTK's own triangulation (the
generic path): polyhedra and quadratic tetrahedra image like the same lattice of
hexahedra, against the closed form of a Gaussian blob."""
import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkIdList, vtkPoints
from vtkmodules.vtkCommonDataModel import (VTK_HEXAHEDRON, VTK_POLYHEDRON, VTK_QUADRATIC_TETRA,
                                           vtkUnstructuredGrid)

import flowimaging_testing as ft

ft.load_plugin()
n = 17  # points per axis over [-1, 1]^3
x = np.linspace(-1.0, 1.0, n)
center, sigma, amplitude = np.array([0.1, -0.05, 0.02]), 0.3, 0.5


def index(i, j, k):
    return i + n * (j + n * k)


def lattice(kind):
    """The n^3 lattice as hexahedra, polyhedra (each hexahedron as six faces) or quadratic
    tetrahedra (six Kuhn tets per cube, mid-edge nodes added)."""
    coords = [[x[i], x[j], x[k]] for k in range(n) for j in range(n) for i in range(n)]
    points = vtkPoints()
    for c in coords:
        points.InsertNextPoint(c)
    grid = vtkUnstructuredGrid()
    midpoints = {}

    def mid(a, b):
        key = (min(a, b), max(a, b))
        if key not in midpoints:
            pa, pb = np.array(coords[a]), np.array(coords[b])
            midpoints[key] = points.InsertNextPoint(*(0.5 * (pa + pb)))
        return midpoints[key]

    for k in range(n - 1):
        for j in range(n - 1):
            for i in range(n - 1):
                v = [index(i, j, k), index(i + 1, j, k), index(i + 1, j + 1, k),
                     index(i, j + 1, k), index(i, j, k + 1), index(i + 1, j, k + 1),
                     index(i + 1, j + 1, k + 1), index(i, j + 1, k + 1)]
                ids = vtkIdList()
                if kind == "hexahedra":
                    for p in v:
                        ids.InsertNextId(p)
                    grid.InsertNextCell(VTK_HEXAHEDRON, ids)
                elif kind == "polyhedra":
                    faces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5],
                             [2, 3, 7, 6], [3, 0, 4, 7]]
                    ids.InsertNextId(len(faces))
                    for face in faces:
                        ids.InsertNextId(len(face))
                        for p in face:
                            ids.InsertNextId(v[p])
                    grid.InsertNextCell(VTK_POLYHEDRON, ids)
                else:
                    # Kuhn tets along the diagonal 0 -> 6 (vertex numbers of v).
                    for a, b in [(1, 2), (1, 5), (3, 2), (3, 7), (4, 5), (4, 7)]:
                        t = [v[0], v[a], v[b], v[6]]
                        pts = [np.array(coords[q]) for q in t]
                        if np.dot(pts[1] - pts[0], np.cross(pts[2] - pts[0], pts[3] - pts[0])) < 0:
                            t[1], t[2] = t[2], t[1]
                        edges = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]
                        ids = vtkIdList()
                        for q in t:
                            ids.InsertNextId(q)
                        for e0, e1 in edges:
                            ids.InsertNextId(mid(t[e0], t[e1]))
                        grid.InsertNextCell(VTK_QUADRATIC_TETRA, ids)
    grid.SetPoints(points)
    xyz = np.array([points.GetPoint(p) for p in range(points.GetNumberOfPoints())])
    rho = 1.0 + amplitude * np.exp(-((xyz - center) ** 2).sum(axis=1) / sigma ** 2)
    array = numpy_to_vtk(rho, deep=1)
    array.SetName("Density")
    grid.GetPointData().AddArray(array)
    return grid


h = 2.0 / (n - 1)
tolerance = 0.55 * (h / sigma) ** 2  # the closed-form tests' OPD constant, 2x measured
results = {}
for kind in ["hexahedra", "polyhedra", "quadratic tetrahedra"]:
    source = ps.TrivialProducer()
    grid = lattice(kind)
    source.GetClientSideObject().SetOutput(grid)
    f = ps.ComputationalFlowImaging(Input=source, DensityArray=["POINTS", "Density"],
                                    OpticalMode="Optical Path Difference", Resolution=[96, 96],
                                    ImageSize=[1.6, 1.6], UseInputCenter=0,
                                    ImageCenter=[0, 0, 0], ReferenceDensity=1.0)
    image = ft.Image(f)
    opd, _, _, _ = ft.gaussian_fields(image, ft.K_AIR, amplitude, [sigma] * 3, center,
                                      [0, 0, 0], [0, 0, -1], [0, 1, 0])
    err = ft.rel_l2(image["OpticalPathDifference"], opd)
    results[kind] = image["OpticalPathDifference"]
    ft.check(err <= tolerance, "%s: OPD rel. L2 error %.2e <= %.2e" % (kind, err, tolerance))
    generic = image.field["NumberOfCellsGeneric"]
    expected = 0 if kind == "hexahedra" else grid.GetNumberOfCells()
    ft.check(generic == expected, "%s: %d cells through the generic path (expected %d)"
             % (kind, generic, expected))
    ps.Delete(f)
    ps.Delete(source)
# The generic path integrates VTK's triangulation of each cell, not our conforming split:
# same field, second-order-close images.
diff = ft.rel_l2(results["polyhedra"], results["hexahedra"])
ft.check(diff <= tolerance, "polyhedra vs hexahedra: rel. L2 difference %.2e" % diff)
ft.finish()
