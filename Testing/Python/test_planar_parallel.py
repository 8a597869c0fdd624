"""SceneModel Planar under MPI: the same image on any number of ranks.

    pvbatch test_planar_parallel.py --write DIR                       # the reference
    mpirun -np N pvbatch --sym test_planar_parallel.py --compare DIR  # N ranks

The phantom's planar grids (structured quads: structured ghost layers across the ranks'
slabs; triangles: unstructured boundary layers) in every mode that differentiates, with
both derivative methods and every parallel strategy. Rank 0 must hold the image, equal to
the one-process image to 1e-12 of its maximum.
"""

import paraview.simple as ps

import flowimaging_testing as ft

args = ft.reference_arguments()
ft.load_plugin()
import flowimaging  # noqa: E402  (importable once the plugin is loaded)

rank, size = flowimaging.rank_and_size()
cases = [("Optical Path Difference", "OpticalPathDifference", "Field Space"),
         ("Schlieren", "Deflection", "Field Space"),
         ("Shadowgraph", "LaplacianOPD", "Field Space"),
         ("Shadowgraph", "LaplacianOPD", "Image Space")]
for grid in ("Planar Quads", "Planar Triangles"):
    src = ps.FlowImagingPhantom(GridType=grid, Dimensions=[30, 26, 2], Center=[0.1, -0.05, 0])
    for mode, array, method in cases:
        for strategy in ("Auto", "Region Partition", "Sum Composite"):
            img = ft.render(src, ["POINTS", "Density"], SceneModel="Planar", SpanLength=0.4,
                            OpticalMode=mode, DerivativeMethod=method,
                            ParallelStrategy=strategy, ReferenceDensity=1.0,
                            Resolution=[40, 36])
            name = "%s__%s__%s" % (grid, mode, method)
            label = "[rank %d/%d] %s / %s" % (rank, size, name.replace("__", " / "), strategy)
            ft.compare_with_reference(args, img, array, name, label, strategy)
    ps.Delete(src)
ft.finish()
