"""Speed, memory and accuracy of SceneModel 'Axisymmetric': a table.

    PV_PLUGIN_CONFIG_FILE=build/lib/paraview-plugins/flowimaging.plugins.xml \\
        pvbatch Testing/Benchmarks/axisymmetric_speed.py [--threads 2] [--repeat 3] [--quick]
        [--derivatives]

The phantom's Gaussian (A 0.5, sigma 0.3, centre (0.1, 0, 0), background 1) on the
'Axisymmetric Quads' grid over x in [-1, 1], r in [0, 1] (m x m/2 points), imaged as OPD
(and at 1024^2 a shadowgraph, image space, and from the side also a schlieren image and a
shadowgraph with field-space derivatives) along -z (a side view) and along (0.5, 0.3, -1)
(oblique), 1.6 x 1.6 about the origin, ReferenceDensity 1, K = 2.26e-4. Per row: the 2-D
cells, the resolution, the wall time of alg.Modified(); alg.Update() (best of --repeat,
after a first update) and its CPU time (all threads: less sensitive than the wall time to
other processes on the machine), the peak resident growth of the process during the first update
(VmHWM reset through /proc/self/clear_refs), and the OPD's relative L2 error against the
closed form K A sigma sqrt(pi) exp(-b^2 / sigma^2). Threads: VTK_SMP_MAX_THREADS (default
2) on the STDThread backend. The goal: 100k cells at 1024^2 in 0.5 s on 2 threads. A
benchmark, not a test: it asserts nothing. --quick: small rows only (a test of the script).
--derivatives: instead, the schlieren of the 512^2 rows with DerivativeMethod 'Image Space'
and 'Field Space' (its deflections' relative L2 error against the closed form instead of
the OPD's: the larger of eps_s and eps_t).
"""
import argparse
import os
import sys

parser = argparse.ArgumentParser()
parser.add_argument("--threads", type=int, default=2)
parser.add_argument("--repeat", type=int, default=3)
parser.add_argument("--quick", action="store_true")
parser.add_argument("--derivatives", action="store_true")
args, _ = parser.parse_known_args()
os.environ["VTK_SMP_MAX_THREADS"] = str(args.threads)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "Python"))
sys.path.insert(0, HERE)

import paraview.simple as ps  # noqa: E402

import flowimaging_testing as ft  # noqa: E402
import speed_accuracy as sa  # noqa: E402 (its memory probes)

ft.load_plugin()

K, AMP, SIGMA, CX = 2.26e-4, 0.5, 0.3, 0.1


def row(points, resolution, direction, mode="Optical Path Difference", method="Image Space"):
    src = ps.FlowImagingPhantom(GridType="Axisymmetric Quads", Dimensions=[points, points // 2, 2],
                                Bounds=[-1, 1, 0, 1, -1, 1], ObjectType="Gaussian",
                                Amplitude=AMP, BackgroundDensity=1.0, Center=[CX, 0, 0],
                                Width=SIGMA)
    src.UpdatePipeline()
    cells = (points - 1) * (points // 2 - 1)
    f = ps.ComputationalFlowImaging(Input=src, DensityArray=["POINTS", "Density"],
                                    SceneModel="Axisymmetric", OpticalMode=mode,
                                    DerivativeMethod=method, ReferenceDensity=1.0,
                                    GladstoneDaleConstant=K, ImageSize=[1.6, 1.6],
                                    UseInputCenter=0, ImageCenter=[0, 0, 0],
                                    Resolution=[resolution, resolution],
                                    ViewDirection=direction)
    best, cpu, peak = sa.first_and_best(f.GetClientSideObject(), args.repeat)
    img = ft.Image(f)
    expected = ft.gaussian_fields(img, K, AMP, [SIGMA] * 3, [CX, 0, 0], [0, 0, 0], direction,
                                  [0, 1, 0])
    if args.derivatives and mode == "Schlieren":
        err = max(ft.rel_l2(img["Deflection"][..., k], expected[1 + k]) for k in range(2))
    else:
        err = ft.rel_l2(img["OpticalPathDifference"], expected[0])
    ps.Delete(f)
    ps.Delete(src)
    return cells, best, cpu, peak, err


# Warm-up.
row(9, 16, [0, 0, -1])
if args.derivatives:
    print("| view | mode | derivatives | 2-D cells | resolution | threads | time (s) | CPU (s) "
          "| peak memory (MB) | deflection rel. L2 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for view, direction in (("side", [0, 0, -1]), ("oblique", [0.5, 0.3, -1])):
        for method in ("Image Space", "Field Space"):
            cells, t, cpu, peak, err = row(129, 512, direction, "Schlieren", method)
            print("| %s | Schlieren | %s | %d | 512^2 | %d | %.3f | %.3f | %.1f | %.2e |" % (
                view, method, cells, args.threads, t, cpu, peak / 1e6, err))
            sys.stdout.flush()
    sys.exit(0)
rows = [(65, 256), (129, 512), (447, 1024)] if not args.quick else [(33, 64), (65, 128)]
print("| view | mode | 2-D cells | resolution | threads | time (s) | CPU (s) | peak memory (MB) | OPD rel. L2 |")
print("|---|---|---|---|---|---|---|---|---|")
for view, direction in (("side", [0, 0, -1]), ("oblique", [0.5, 0.3, -1])):
    for points, res in rows:
        modes = [("Optical Path Difference", "Image Space")]
        if points == rows[-1][0]:
            modes.append(("Shadowgraph", "Image Space"))
            if view == "side":  # (oblique field-space rows would take minutes each)
                modes += [("Schlieren", "Field Space"), ("Shadowgraph", "Field Space")]
        for mode, method in modes:
            cells, t, cpu, peak, err = row(points, res, direction, mode, method)
            label = mode if method == "Image Space" or mode == "Optical Path Difference" \
                else "%s (field space)" % mode
            print("| %s | %s | %d | %d^2 | %d | %.3f | %.3f | %.1f | %.2e |" % (
                view, label, cells, res, args.threads, t, cpu, peak / 1e6, err))
            sys.stdout.flush()
