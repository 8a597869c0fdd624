"""One large case of the imaging filter: the curvilinear Gaussian phantom (2 x 2 x 1 blocks,
warp 0.08) with N points per axis, imaged once at RES^2 in MODE; prints the phantom's and
the filter's wall times and the process's peak resident set before and after the filter.
A benchmark, not a test: it asserts nothing.

    PV_PLUGIN_CONFIG_FILE=build/lib/paraview-plugins/flowimaging.plugins.xml \\
        pvbatch Testing/Benchmarks/large_case.py 369 2048 Shadowgraph

(369 points per axis: 368^3 = 5.0e7 cells.)
"""
import resource
import sys
import time

from paraview import simple as ps

n, res, mode = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
t0 = time.time()
src = ps.FlowImagingPhantom(GridType="Curvilinear Multiblock", Dimensions=[n] * 3,
                            BlockDivisions=[2, 2, 1], WarpAmplitude=0.08,
                            ObjectType="Gaussian", Width=0.2)
src.UpdatePipeline()
t1 = time.time()
rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB on Linux
f = ps.ComputationalFlowImaging(Input=src, DensityArray=["POINTS", "Density"],
                                OpticalMode=mode, Resolution=[res, res])
f.UpdatePipeline()
t2 = time.time()
out = f.GetClientSideObject().GetOutputDataObject(0)
used = out.GetFieldData().GetArray("NumberOfCellsUsed").GetValue(0)
rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print("%d^3 points, %.3g cells used, %d^2 %s: phantom %.1f s, filter %.1f s, peak RSS "
      "%.2f GB before the filter, %.2f GB after" % (n, used, res, mode, t1 - t0, t2 - t1,
                                                    rss0 / 2**20, rss1 / 2**20))
