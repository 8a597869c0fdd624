"""Speed, memory and accuracy of RayModel 'Refracted' against straight rays: a table.

    PV_PLUGIN_CONFIG_FILE=build/lib/paraview-plugins/flowimaging.plugins.xml \\
        pvbatch Testing/Benchmarks/refraction_speed.py [--threads 2] [--repeat 3] [--quick]

The bundled blunt fin (Testing/Data, 37k cells, 450k tetrahedra) as in the demo, seen
along -z, in a stream of 1 kg/m^3 read as a 1 cm fin (GladstoneDaleConstant 2.26e-6 per
unit), the physical shadowgraph on a screen 100 units (1 m) behind, at 1024^2 (and 512^2):
straight rays (the linear shadowgraph, Field Space), refracted rays with 1 and 2 rays
per pixel and axis (Supersampling; the caustic's resolution: the difference between them
is the last column), and the refracted schlieren image and OPD. Per row: the wall time of
alg.Modified(); alg.Update() (best of --repeat, after a first update), its CPU time (all
threads), the peak resident growth of the first update (VmHWM reset through
/proc/self/clear_refs), the tetrahedra crossed per ray and the CPU nanoseconds per
crossing, and for the shadowgraphs the relative L2 difference from the refracted image
with 2 x 2 rays per pixel. Threads: VTK_SMP_MAX_THREADS (default 2) on the STDThread
backend. The goal: the refracted shadowgraph at 1024^2 with enough rays for its caustic
in 2 s on 2 threads. A benchmark, not a test: it asserts nothing. --quick: 256^2 only.
"""
import argparse
import os
import sys

parser = argparse.ArgumentParser()
parser.add_argument("--threads", type=int, default=2)
parser.add_argument("--repeat", type=int, default=3)
parser.add_argument("--quick", action="store_true")
args, _ = parser.parse_known_args()
os.environ["VTK_SMP_MAX_THREADS"] = str(args.threads)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "Python"))
sys.path.insert(0, os.path.join(HERE, "..", "Demo"))
sys.path.insert(0, HERE)

import paraview.simple as ps  # noqa: E402

import blunt_fin_demo as demo  # noqa: E402 (the fin's reader)
import flowimaging_testing as ft  # noqa: E402
import speed_accuracy as sa  # noqa: E402 (its memory probes)

ft.load_plugin()

reader = demo.blunt_fin_reader()
reader.UpdatePipeline()
COMMON = dict(DensityArray=["POINTS", "Density"], ReferenceDensity=1.0,
              GladstoneDaleConstant=2.26e-6, ViewDirection=[0.0, 0.0, -1.0],
              ViewUp=[0.0, 1.0, 0.0], ScreenDistance=100.0)


def row(resolution, **settings):
    f = ps.ComputationalFlowImaging(Input=reader, Resolution=[resolution, resolution],
                                    **dict(COMMON, **settings))
    best, cpu, peak = sa.first_and_best(f.GetClientSideObject(), args.repeat)
    img = ft.Image(f)
    ps.Delete(f)
    return img, best, cpu, peak


resolutions = [256] if args.quick else [512, 1024]
print("| case | resolution | rays per pixel | threads | time (s) | CPU (s) | peak memory (MB) "
      "| tets per ray | CPU ns per crossing | rel. L2 from 2 x 2 refracted |")
print("|---|---|---|---|---|---|---|---|---|---|")
for res in resolutions:
    shadow = dict(OpticalMode="Shadowgraph", IntensityScale="Physical")
    reference, *_ = row(res, RayModel="Refracted", Supersampling=2, **shadow)
    cases = [("shadowgraph, straight (linear)", 1, dict(shadow)),
             ("shadowgraph, refracted", 1, dict(shadow, RayModel="Refracted")),
             ("shadowgraph, refracted", 2, dict(shadow, RayModel="Refracted")),
             ("schlieren (knife edge), refracted", 1,
              dict(OpticalMode="Schlieren", IntensityScale="Physical", RayModel="Refracted")),
             ("OPD, straight", 1, dict(OpticalMode="Optical Path Difference")),
             ("OPD, refracted", 1, dict(OpticalMode="Optical Path Difference",
                                        RayModel="Refracted"))]
    for name, k, settings in cases:
        img, t, cpu, peak = row(res, Supersampling=k, **settings)
        per_ray = img.field.get("TetrahedraPerRay", 0.0)
        rays = (res * k + 1) ** 2
        ns = 1e9 * cpu / (per_ray * rays) if per_ray > 0 else float("nan")
        diff = (ft.rel_l2(img["Intensity"] - 1.0, reference["Intensity"] - 1.0)
                if name.startswith("shadowgraph") else float("nan"))
        print("| %s | %d^2 | %d x %d | %d | %.3f | %.3f | %.1f | %s | %s | %s |" % (
            name, res, k, k, args.threads, t, cpu, peak / 1e6,
            "%.1f" % per_ray if per_ray else "-", "%.0f" % ns if per_ray else "-",
            "%.3f" % diff if diff == diff else "-"))
        sys.stdout.flush()
