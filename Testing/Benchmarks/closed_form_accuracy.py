"""Closed-form accuracy of the imaging filter on the reference case, the paper's size of
problem: 80^3 points over [-1, 1]^3 in 4 face-sharing curvilinear blocks with a smooth
interior warp of 8% amplitude (0.5M cells), point density 1 + 0.5 exp(-|x - c|^2 / 0.3^2),
c = (0.1, -0.05, 0.02), rho0 = 1, view along -z, image 1.6 x 1.6 centred at the origin, 256^2.

    PV_PLUGIN_CONFIG_FILE=<build>/lib/paraview-plugins/flowimaging.plugins.xml \
        pvbatch Testing/Benchmarks/closed_form_accuracy.py [--points 80] [--pixels 256]

Prints a Markdown table: for each derivative method, the wall time of the filter, the
peak resident memory of the process so far, and the relative L2 and max errors of OPD,
schlieren deflection (eps_s) and shadowgraph Laplacian against the closed form of
Documentation/physics.md section 8. A benchmark, not a test: it asserts nothing.
"""
import argparse
import os
import resource
import sys
import time

import numpy as np
import paraview.simple as ps

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import flowimaging_testing as ft  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--points", type=int, default=80, help="points per axis (80)")
    parser.add_argument("--pixels", type=int, default=256, help="pixels per axis (256)")
    parser.add_argument("--grid", default="Curvilinear Multiblock",
                        help="phantom grid kind (Curvilinear Multiblock)")
    args = parser.parse_args()
    ft.load_plugin()
    center = [0.1, -0.05, 0.02]
    sigma, amplitude, K = 0.3, 0.5, ft.K_AIR
    phantom = ps.FlowImagingPhantom(ObjectType="Gaussian", GridType=args.grid,
                                    Dimensions=[args.points] * 3, BlockDivisions=[2, 2, 1],
                                    WarpAmplitude=0.08, Amplitude=amplitude,
                                    BackgroundDensity=1.0, Center=center, Width=sigma)
    phantom.UpdatePipeline()
    view = dict(ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0])
    rows = []
    for method in ["Field Space", "Image Space"]:
        errors = {}
        seconds = 0.0
        for mode, array in [("Optical Path Difference", "OpticalPathDifference"),
                            ("Schlieren", "Deflection"), ("Shadowgraph", "LaplacianOPD")]:
            # DensityArray explicit: paraview.simple takes array defaults from the active
            # source, which after the first image is the previous image.
            f = ps.ComputationalFlowImaging(Input=phantom, DensityArray=["POINTS", "Density"],
                                            OpticalMode=mode,
                                            DerivativeMethod=method, ReferenceDensity=1.0,
                                            GladstoneDaleConstant=K, ImageSize=[1.6, 1.6],
                                            UseInputCenter=0, ImageCenter=[0, 0, 0],
                                            Resolution=[args.pixels] * 2, **view)
            start = time.perf_counter()
            f.UpdatePipeline()
            seconds = time.perf_counter() - start
            image = ft.Image(f)
            opd, es, et, lap = ft.gaussian_fields(image, K, amplitude, [sigma] * 3, center,
                                                  [0, 0, 0], **{"direction": [0, 0, -1],
                                                                "up": [0, 1, 0]})
            got = image[array]
            expected = {"OpticalPathDifference": opd, "Deflection": es,
                        "LaplacianOPD": lap}[array]
            if array == "Deflection":
                got = got[..., 0]
            errors[mode] = (ft.rel_l2(got, expected),
                            float(np.abs(got - expected).max() / np.abs(expected).max()),
                            seconds)
            ps.Delete(f)
        rows.append((method, errors))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print("\nClosed-form accuracy: %d^3 points (%s, 4 blocks, warp 8%%), %d^2 pixels"
          % (args.points, args.grid, args.pixels))
    print("peak resident memory of the process: %.0f MiB\n" % peak)
    print("| derivative method | image | time (s) | rel. L2 error | max error / max |")
    print("|---|---|---|---|---|")
    for method, errors in rows:
        for mode, (l2, mx, sec) in errors.items():
            if mode == "Optical Path Difference" and method != "Field Space":
                continue  # the OPD does not depend on the derivative method
            label = {"Optical Path Difference": "OPD", "Schlieren": "schlieren eps_s",
                     "Shadowgraph": "shadowgraph lap OPD"}[mode]
            print("| %s | %s | %.2f | %.2e | %.2e |" % (method, label, sec, l2, mx))
    print("\nGoals: OPD <= 3e-3, schlieren <= 1e-2, shadowgraph <= 3e-2 (rel. L2).")


if __name__ == "__main__":
    main()
