"""Symmetry planes and periodic copies under MPI: the same image on any number of ranks.

    pvbatch test_symmetry_parallel.py --write DIR                       # the reference
    mpirun -np N pvbatch --sym test_symmetry_parallel.py --compare DIR  # N ranks

A half model of the phantom's Gaussian (image data cut at x = 0 by ExtractSubset, in
pieces over the ranks: structured ghost layers across the ranks' pieces, mirror layers
where a piece has a face on the plane), the same tetrahedralised (unstructured boundary
layers of every rank and instance), a quarter model, the blunt fin (PLOT3D reader's
slabs) mirrored across y = 0, and a periodic sector made unstructured; OPD and the
field-space derivative modes, every parallel strategy. Rank 0 must hold the image, equal
to the one-process image to 1e-12 of its maximum.
"""

import paraview.simple as ps

import flowimaging_testing as ft

args = ft.reference_arguments()
ft.load_plugin()
import flowimaging  # noqa: E402  (importable once the plugin is loaded)

rank, size = flowimaging.rank_and_size()
N = 25
gauss = ps.FlowImagingPhantom(GridType="Image Data", ObjectType="Gaussian",
                              Dimensions=[N, N, N], Amplitude=0.5, BackgroundDensity=1.0,
                              Center=[0.0, 0.0, -0.05], Width=0.3)
half = ps.ExtractSubset(Input=gauss, VOI=[N // 2, N - 1, 0, N - 1, 0, N - 1])
quarter = ps.ExtractSubset(Input=gauss, VOI=[N // 2, N - 1, N // 2, N - 1, 0, N - 1])
tets = ps.Tetrahedralize(Input=half)
fin = ps.PLOT3DReader(FileName=ft.DATA + "/bluntfinxyz.bin",
                      QFileName=[ft.DATA + "/bluntfinq.bin"])
X = [0, 0, 0, 1, 0, 0]
Y = [0, 0, 0, 0, 1, 0]
scenes = [("half", half, dict(SymmetryPlanes=X)),
          ("tets", tets, dict(SymmetryPlanes=X)),
          ("quarter", quarter, dict(SymmetryPlanes=X + Y)),
          ("fin", fin, dict(SymmetryPlanes=Y, GladstoneDaleConstant=1e-3)),
          ("sector", ps.Tetrahedralize(Input=ps.ExtractSubset(Input=gauss,
                                                              VOI=[N // 2, N - 1, N // 2, N - 1,
                                                                   0, N - 1])),
           dict(PeriodicCopies=4, AxisDirection=[0, 0, 1]))]
cases = [("Optical Path Difference", "OpticalPathDifference"),
         ("Schlieren", "Deflection"),
         ("Shadowgraph", "LaplacianOPD")]
for scene, src, settings in scenes:
    for mode, array in cases:
        for strategy in ("Auto", "Region Partition", "Sum Composite"):
            img = ft.render(src, ["POINTS", "Density"], OpticalMode=mode,
                            ParallelStrategy=strategy, ReferenceDensity=1.0,
                            ViewDirection=[1, -0.6, -1.3], ViewUp=[0.2, 1, 0],
                            Resolution=[40, 36], **settings)
            name = "%s__%s" % (scene, mode)
            label = "[rank %d/%d] %s / %s / %s" % (rank, size, scene, mode, strategy)
            ft.compare_with_reference(args, img, array, name, label, strategy)
ft.finish()
