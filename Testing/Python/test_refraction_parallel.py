"""RayModel 'Refracted' under MPI: the same image on any number of ranks.

    pvbatch test_refraction_parallel.py --write DIR                       # the reference
    mpirun -np N pvbatch --sym test_refraction_parallel.py --compare DIR  # N ranks

Bent rays cross the pieces of every rank: the cells of all ranks are gathered on rank 0,
which traces the rays and must hold the image, equal to the one-process image to 1e-12
of its maximum. The phantom's curvilinear blocks (whole blocks per rank) and its
unstructured tetrahedra (slabs of cells per rank), a strong Gaussian whose rays drift
across cells, every mode in both scales, point and cell data.
"""

import paraview.simple as ps

import flowimaging_testing as ft

args = ft.reference_arguments()
ft.load_plugin()
import flowimaging  # noqa: E402  (importable once the plugin is loaded)

rank, size = flowimaging.rank_and_size()
cases = [("Optical Path Difference", "Relative", "OpticalPathDifference"),
         ("Schlieren", "Relative", "Deflection"),
         ("Schlieren", "Physical", "Intensity"),
         ("Shadowgraph", "Physical", "Intensity"),
         ("Interferogram", "Physical", "Intensity")]
for grid in ("Curvilinear Multiblock", "Unstructured Tetrahedra"):
    src = ps.FlowImagingPhantom(GridType=grid, Dimensions=[17, 17, 17], Width=0.35,
                                BlockDivisions=[2, 2, 1])
    cells = ps.PointDatatoCellData(Input=src)
    for data, source, density in (("points", src, ["POINTS", "Density"]),
                                  ("cells", cells, ["CELLS", "Density"])):
        for mode, scale, array in cases:
            img = ft.render(source, density, RayModel="Refracted", OpticalMode=mode,
                            IntensityScale=scale, ReferenceDensity=1.0,
                            GladstoneDaleConstant=0.02, ScreenDistance=2.0,
                            ViewDirection=[0.3, -0.2, -1], Resolution=[24, 20])
            name = "%s__%s__%s__%s" % (grid, data, mode, scale)
            label = "[rank %d/%d] %s" % (rank, size, name.replace("__", " / "))
            ft.compare_with_reference(args, img, array, name, label, "Auto")
    ps.Delete(cells)
    ps.Delete(src)
ft.finish()
