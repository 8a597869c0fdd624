"""Speed and accuracy of the imaging filter against closed forms, and against the route a
ParaView user has today (ResampleToImage onto a lattice, then numpy), in one run.

    PV_PLUGIN_CONFIG_FILE=build/lib/paraview-plugins/flowimaging.plugins.xml \
        pvbatch Testing/Benchmarks/speed_accuracy.py --out Testing/Benchmarks/results [--quick]

Writes the Markdown tables to Testing/Benchmarks/speed_accuracy.md (--quick:
<out>/speed_accuracy_quick.md), the measured rows to <out>/speed_accuracy.json and the
Pareto plots (error against time, log-log, one per quantity) to
<out>/pareto_{opd,deflection,laplacian}.png (--quick: *_quick.png). It prints the tables
too. A benchmark, not a test: it asserts nothing. --tables-only rebuilds the tables and
plots from the JSON; --resume keeps the rows the JSON already has (an interrupted run goes
on where it stopped), and with --retry-loaded X measures again the rows whose best run
shared the machine with more than X cores of other load, keeping the quieter measurement
(or, as quiet within 0.1 core, the faster: best of the runs);
--only SUBSTRING measures only the cases whose key contains it, --group NAME only the cases
of that group (with --resume --retry-loaded -1: all of them again, in one run).

Every case runs in a fresh pvbatch process (this script with --worker), so that its peak
memory is its own: the peak resident set growth of the process (VmHWM, reset through
/proc/self/clear_refs once the phantom is built, minus VmRSS then) during the first
execution, printed beside the input's size in bytes (vtkDataObject::GetActualMemorySize).
Wall time: the filter alone (the phantom is built beforehand and not re-executed:
alg.Modified(); alg.Update() on the client-side object), best of up to --repeat runs (fewer
when the runs already took --repeat-budget seconds). Every run records the CPU that other
processes used meanwhile ("other load", from /proc/stat minus this process's CPU time),
because other people build and test on the same machine; the driver waits up to
--quiet-wait seconds for a quiet machine before each case. Threads: every process runs
with VTK_SMP_BACKEND_IN_USE=STDThread (Debian's ParaView defaults to the Sequential
backend; the filter uses its own STDThread threads anyway, ResampleToImage would run on one
thread), all cores unless VTK_SMP_MAX_THREADS caps them; the peer is also measured with
ParaView's default backend (one thread) at some lattice sizes.

Errors: relative L2 and max |error| / max |expected| at the pixel centres against the
closed forms of Documentation/physics.md section 8 (Testing/Python/flowimaging_testing.py):
OPD, deflection eps_s (schlieren, vertical knife edge) and Laplacian (shadowgraph
LaplacianOPD). K = 2.26e-4, rho0 = 1, density 1 + excess on [-1, 1]^3.

Cases (full, 125 cases: about 45 minutes on the 2-core machine; --quick, 40 cases: 4 to 5
minutes, points per axis up to 80, images up to 512^2 but for the 1024^2 headline row,
fewer repeats):
- cells: the isotropic Gaussian (A 0.5, sigma 0.3, centre (0.1, -0.05, 0.02)) on the
  Curvilinear Multiblock (warp 0.08, 2 x 2 x 1 blocks) at 22, 48, 80, 128, 172 points per
  axis (9.3e3 to 5.0e6 cells), view along -z, image 1.6 x 1.6 at 256^2 and 1024^2, the
  default settings (Exact, Field Space, Supersampling 1), OPD, schlieren, shadowgraph; Image
  Data at 128 and 172 points;
- pixels: the 80^3-point curvilinear Gaussian (0.5M cells, the reference) at 256^2 to
  2048^2, default settings; Image Space at every size (schlieren, shadowgraph);
- methods on the reference at 256^2: Supersampling 2 for each mode and derivative method;
  Image Space at a one-pixel and a two-cell stencil beside its default (when the filter has
  ImageDerivativeScale); Fixed Step integration at StepSize auto (0, half the mean cell
  edge) and 1, 0.25, 0.1 x the mean cell edge, when the filter has a StepSize property
  (else the rows are skipped and the output says so);
- block interfaces: the reference grid (and 22^3 points) at 256^2 and 1024^2 as 2 x 2 x 1
  blocks, as one block, and as 2 x 2 x 1 blocks under OverlapRule 'Count All';
- objects: the uniform sphere (radius 0.5, a sharp rim; OPD only, its one closed form) at
  48, 80, 128 points, 256^2 and 1024^2, Supersampling 1 and 2 (and Fixed Step); the
  anisotropic Gaussian (widths 0.3, 0.2, 0.15) at an oblique view (d ~ (1, -0.6, -1.3),
  up (0.2, 1, 0)), 1.2 x 1.2 image, both derivative methods;
- interpolation: Interpolation 'Linear' and 'Quadratic' on the curvilinear Gaussian at
  48, 80 and 128 points per axis (the fitted convergence orders), on the sphere and on the
  anisotropic Gaussian (oblique), 256^2, each mode; a table of their error and time ratios;
- peer: on the reference data, ResampleToImage (SamplingDimensions L^3 over the data
  bounds, L = 64, 128, 256, 384), then numpy: OPD = K sum over z of (rho - rho0) dz
  (trapezoid; points the probe did not find count as rho0), deflection and Laplacian by
  numpy.gradient of the OPD image (the Laplacian as the gradient of the gradient), all
  interpolated bilinearly onto the filter's 256^2 pixel centres; timed the same way
  (resample + numpy). The comparison table gives, per quantity and lattice, the fastest
  filter setting at 256^2 on the same data whose error is at most the peer's.
"""
import argparse
import datetime
import json
import math
import os
import platform
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))

K = 2.26e-4
AMP = 0.5
SIGMA = 0.3
CENTER = [0.1, -0.05, 0.02]
RADIUS = 0.5
WIDTHS = [0.3, 0.2, 0.15]
ANI_CENTER = [-0.08, 0.06, 0.05]
ANI_IMAGE_CENTER = [0.03, -0.02, 0.01]
_d = [1.0, -0.6, -1.3]
_n = math.sqrt(sum(x * x for x in _d))
OBLIQUE = dict(direction=[x / _n for x in _d], up=[0.2, 1.0, 0.0])
DOWN = dict(direction=[0.0, 0.0, -1.0], up=[0.0, 1.0, 0.0])
CURV, IMG = "Curvilinear Multiblock", "Image Data"
LINEAR, QUADRATIC = "Linear", "Quadratic"  # Interpolation
OPD, SCH, SHA = "Optical Path Difference", "Schlieren", "Shadowgraph"
FS, IS = "Field Space", "Image Space"
QUANTITY_OF_MODE = {OPD: "opd", SCH: "eps_s", SHA: "lap"}
QUANTITY_LABEL = {"opd": "OPD", "eps_s": "deflection eps_s", "lap": "Laplacian"}
MODE_LABEL = {OPD: "OPD", SCH: "schlieren", SHA: "shadowgraph"}
GRID_LABEL = {CURV: "curvilinear", IMG: "image data"}
OBJECT_LABEL = {"gauss": "Gaussian", "sphere": "sphere", "aniso": "anisotropic, oblique"}
STEP_FACTORS = ["auto", 1.0, 0.25, 0.1]   # x the mean cell edge; auto = 0.5 (V/N)^(1/3)
DSCALES = ["pixel", 2.0]                  # Image Space stencil width beside the default
REFERENCE = dict(object="gauss", grid=CURV, points=80)


def say(text=""):
    out = sys.__stdout__ or sys.stdout
    out.write(text + "\n")
    out.flush()


# ---------------------------------------------------------------------------------------
# The design
# ---------------------------------------------------------------------------------------
def filter_case(groups, obj="gauss", grid=CURV, points=80, pixels=256, mode=SHA,
                derivative=FS, ss=1, integration="Exact", step=None, dscale=None, blocks=None,
                rule=None, interp=LINEAR):
    if mode == OPD:
        derivative = FS  # the OPD does not depend on it
    if derivative != IS:
        dscale = None
    return dict(kind="filter", groups=groups, object=obj, grid=grid, points=points,
                pixels=pixels, mode=mode, derivative=derivative, ss=ss,
                integration=integration, step=step, dscale=dscale, blocks=blocks, rule=rule,
                interp=interp)


def peer_case(groups, lattice, backend="STDThread"):
    return dict(kind="peer", groups=groups, lattice=lattice, backend=backend, pixels=256,
                **REFERENCE)


def case_key(c):
    if c["kind"] == "peer":
        return "peer|%s|%s|%d|L%d|%s" % (c["object"], GRID_LABEL[c["grid"]], c["points"],
                                          c["lattice"], c["backend"])
    step = "" if c["integration"] == "Exact" else "|step=%s" % c["step"]
    if c.get("dscale") is not None:
        step += "|ds=%s" % c["dscale"]
    if c.get("blocks"):
        step += "|blocks=%s" % "x".join(str(b) for b in c["blocks"])
    if c.get("rule"):
        step += "|rule=%s" % c["rule"]
    if c.get("interp", LINEAR) != LINEAR:
        step += "|quadratic"
    return "filter|%s|%s|%d|%d|%s|%s|ss%d|%s%s" % (
        c["object"], GRID_LABEL[c["grid"]], c["points"], c["pixels"], MODE_LABEL[c["mode"]],
        "FS" if c["derivative"] == FS else "IS", c["ss"], c["integration"], step)


def design(quick, fixed_step, dscale=False):
    """The list of cases, without duplicates (a case may serve several tables)."""
    cases = []

    def add(c):
        key = case_key(c)
        for old in cases:
            if case_key(old) == key:
                old["groups"] = sorted(set(old["groups"]) | set(c["groups"]))
                return
        cases.append(c)

    modes = [OPD, SCH, SHA]
    points = [22, 48, 80] if quick else [22, 48, 80, 128, 172]
    cell_pixels = [256] if quick else [256, 1024]
    for px in cell_pixels:
        for n in points:
            for m in modes:
                add(filter_case(["cells"], points=n, pixels=px, mode=m))
        if not quick:
            for n in (128, 172):
                for m in modes:
                    add(filter_case(["cells"], grid=IMG, points=n, pixels=px, mode=m))
    # The headline: 0.5M cells, 1024^2, shadowgraph, defaults.
    add(filter_case(["pixels", "headline"], pixels=1024, mode=SHA))
    for px in ([256, 512] if quick else [256, 512, 1024, 2048]):
        for m in ([OPD, SHA] if quick else modes):
            add(filter_case(["pixels"], pixels=px, mode=m))
        for m in (SCH, SHA):
            if not quick or px == 256:
                add(filter_case(["pixels"], pixels=px, mode=m, derivative=IS))
    # Method settings on the reference at 256^2 (the peer's pixels).
    for m in modes:
        for der in ([FS] if m == OPD else [FS, IS]):
            add(filter_case(["methods"], pixels=256, mode=m, derivative=der, ss=1))
            if not quick or (der == FS and m != SCH):
                add(filter_case(["methods"], pixels=256, mode=m, derivative=der, ss=2))
    if not quick:
        add(filter_case(["methods"], pixels=1024, mode=SHA, ss=2))
    if dscale:
        for m in (SCH, SHA):
            for ds in (DSCALES[:1] if quick else DSCALES):
                add(filter_case(["methods", "dscale"], pixels=256, mode=m, derivative=IS,
                                dscale=ds))
        if not quick:
            add(filter_case(["methods", "dscale"], pixels=1024, mode=SHA, derivative=IS,
                            dscale="pixel"))
    if fixed_step:
        for m in ([OPD, SHA] if quick else modes):
            for f in (["auto", 0.25] if quick else STEP_FACTORS):
                add(filter_case(["methods", "fixed"], pixels=256, mode=m,
                                integration="Fixed Step", step=f))
        if not quick:
            add(filter_case(["methods", "fixed"], pixels=1024, mode=SHA,
                            integration="Fixed Step", step="auto"))
    # The cost of the blocks' shared faces (overlap resolution): the same grid as one block.
    for n, px, m in ([(22, 256, OPD)] if quick else
                     [(22, 256, OPD), (22, 1024, OPD), (80, 256, OPD), (80, 1024, OPD),
                      (80, 1024, SHA)]):
        add(filter_case(["blocks"], points=n, pixels=px, mode=m, blocks=[1, 1, 1]))
        add(filter_case(["blocks"], points=n, pixels=px, mode=m))
        add(filter_case(["blocks"], points=n, pixels=px, mode=m, rule="Count All"))
    # Other objects.
    for px in ([256] if quick else [256, 1024]):
        for ss in (1, 2):
            add(filter_case(["objects"], obj="sphere", pixels=px, mode=OPD, ss=ss))
    if not quick:
        for n in (48, 128):
            add(filter_case(["objects"], obj="sphere", points=n, pixels=256, mode=OPD))
    if fixed_step:
        for f in (["auto"] if quick else STEP_FACTORS):
            add(filter_case(["objects", "fixed"], obj="sphere", pixels=256, mode=OPD,
                            integration="Fixed Step", step=f))
    for m in modes:
        if quick and m == SCH:
            continue
        for der in ([FS] if m == OPD or quick else [FS, IS]):
            add(filter_case(["objects"], obj="aniso", pixels=256, mode=m, derivative=der))
    if not quick:
        add(filter_case(["objects"], obj="aniso", pixels=1024, mode=SHA))
    # The interpolant: Linear and Quadratic on three grids (the convergence order), and
    # on the other objects (the sphere's sharp rim: the limiter).
    for n in ([48, 80] if quick else [48, 80, 128]):
        for m in modes:
            for interp in (LINEAR, QUADRATIC):
                add(filter_case(["interpolation"], points=n, pixels=256, mode=m, interp=interp))
    for interp in (LINEAR, QUADRATIC):
        add(filter_case(["interpolation"], obj="sphere", pixels=256, mode=OPD, interp=interp))
        for m in ([OPD] if quick else modes):
            add(filter_case(["interpolation"], obj="aniso", pixels=256, mode=m, interp=interp))
    # The peer.
    for L in ([64, 128] if quick else [64, 128, 256, 384]):
        add(peer_case(["peer"], L))
    for L in ([128] if quick else [128, 256]):
        add(peer_case(["peer"], L, backend="default"))
    return cases


# ---------------------------------------------------------------------------------------
# Worker: one case in this (fresh) process
# ---------------------------------------------------------------------------------------
def proc_status(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    return 0


def first_and_best(alg, repeat):
    """Update the algorithm once, measuring the peak resident growth of that first update
    (VmHWM reset through /proc/self/clear_refs), then `repeat` times more (alg.Modified();
    alg.Update()): (best wall time, best CPU time of all threads, peak growth in bytes)."""
    base = proc_status("VmRSS")
    reset_peak()
    alg.Update()
    peak = proc_status("VmHWM") - base
    best, cpu = float("inf"), float("inf")
    for _ in range(repeat):
        alg.Modified()
        start, start_cpu = time.perf_counter(), time.process_time()
        alg.Update()
        best = min(best, time.perf_counter() - start)
        cpu = min(cpu, time.process_time() - start_cpu)
    return best, cpu, peak


def reset_peak():
    """Reset VmHWM to the current RSS (Linux >= 4.0); False where not allowed."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def machine_busy():
    """Busy seconds of the whole machine so far (/proc/stat; steal counts as busy)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + (v[4] if len(v) > 4 else 0)
    return (sum(v[:8]) - idle) / float(os.sysconf("SC_CLK_TCK"))


class Stopwatch:
    """Wall time, this process's CPU time and the other processes' load over a stretch."""

    def __enter__(self):
        self.busy0, self.cpu0, self.t0 = machine_busy(), time.process_time(), time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.t0
        self.cpu = time.process_time() - self.cpu0
        other = machine_busy() - self.busy0 - self.cpu
        self.other_load = max(0.0, other / self.wall) if self.wall > 0 else 0.0
        return False


def make_phantom(ps, case):
    props = dict(GridType=case["grid"], Dimensions=[case["points"]] * 3,
                 BlockDivisions=case.get("blocks") or [2, 2, 1], WarpAmplitude=0.08, Amplitude=AMP,
                 BackgroundDensity=1.0)
    if case["object"] == "gauss":
        props.update(ObjectType="Gaussian", Center=CENTER, Width=SIGMA)
    elif case["object"] == "sphere":
        props.update(ObjectType="Uniform Sphere", Center=CENTER, Width=RADIUS)
    else:
        props.update(ObjectType="Anisotropic Gaussian", Center=ANI_CENTER, Widths=WIDTHS)
    phantom = ps.FlowImagingPhantom(**props)
    phantom.UpdatePipeline()
    return phantom


def warm_up(ps, props, make):
    """Run the same algorithm once on a tiny phantom, so that the measured runs do not pay
    (in time or in peak memory) for what happens once per process: code paged in, thread
    pools started."""
    src = ps.FlowImagingPhantom(Dimensions=[5, 5, 5])
    src.UpdatePipeline()
    alg = make(src, props)
    alg.UpdatePipeline()
    ps.Delete(alg)
    ps.Delete(src)


def mean_cell_edge(data):
    """Mean length of the cell edges of the phantom's blocks (structured or image)."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    total, count = 0.0, 0
    it = data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        block = it.GetCurrentDataObject()
        it.GoToNextItem()
        if block is None or block.GetNumberOfCells() == 0:
            continue
        if block.IsA("vtkImageData"):
            dims, sp = block.GetDimensions(), block.GetSpacing()
            for a in range(3):
                n = (dims[a] - 1) * dims[(a + 1) % 3] * dims[(a + 2) % 3]
                total += sp[a] * n
                count += n
            continue
        dims = [0, 0, 0]
        block.GetDimensions(dims)
        ni, nj, nk = dims
        p = vtk_to_numpy(block.GetPoints().GetData()).astype(float).reshape(nk, nj, ni, 3)
        for axis in range(3):
            e = np.linalg.norm(np.diff(p, axis=axis), axis=-1)
            total += float(e.sum())
            count += e.size
    return total / count


def view_of(case):
    if case["object"] == "aniso":
        return OBLIQUE, ANI_IMAGE_CENTER, 1.2
    return DOWN, [0.0, 0.0, 0.0], 1.6


def closed_forms(ft, image, case):
    """{quantity: expected array} at the image's pixel centres."""
    view, center, _ = view_of(case)
    if case["object"] == "sphere":
        return {"opd": ft.sphere_opd(image, K, AMP, RADIUS, CENTER, center, **view)}
    widths = WIDTHS if case["object"] == "aniso" else [SIGMA] * 3
    c = ANI_CENTER if case["object"] == "aniso" else CENTER
    opd, es, _, lap = ft.gaussian_fields(image, K, AMP, widths, c, center, **view)
    return {"opd": opd, "eps_s": es, "lap": lap}


def errors(got, expected):
    import numpy as np
    return dict(l2=float(np.linalg.norm(got - expected) / np.linalg.norm(expected)),
                max=float(np.abs(got - expected).max() / np.abs(expected).max()))


def timed_runs(step, repeat, budget):
    """Call step() (which returns a dict of part timings or None) up to `repeat` times,
    fewer once `budget` seconds are spent; return the list of (Stopwatch, parts)."""
    runs, spent = [], 0.0
    while len(runs) < repeat:
        with Stopwatch() as sw:
            parts = step()
        runs.append((sw, parts))
        spent += sw.wall
        if spent >= budget:
            break
    return runs


def worker_filter(args, case, ps, ft):
    phantom = make_phantom(ps, case)
    source = phantom.GetClientSideObject()
    data = source.GetOutputDataObject(0)
    input_bytes = data.GetActualMemorySize() * 1024
    cells = data.GetNumberOfCells()
    view, center, size = view_of(case)
    props = dict(DensityArray=["POINTS", "Density"], OpticalMode=case["mode"],
                 ReferenceDensity=1.0, GladstoneDaleConstant=K, ImageSize=[size, size],
                 UseInputCenter=0, ImageCenter=center, Resolution=[case["pixels"]] * 2,
                 ViewDirection=view["direction"], ViewUp=view["up"],
                 DerivativeMethod=case["derivative"], Supersampling=case["ss"],
                 Interpolation=case.get("interp", LINEAR))
    if case.get("rule"):
        props.update(OverlapRule=case["rule"])
    step_size = None
    edge = None
    if case["integration"] != "Exact":
        edge = mean_cell_edge(data)
        step_size = 0.0 if case["step"] == "auto" else float(case["step"]) * edge
        props.update(IntegrationMethod=case["integration"], StepSize=step_size)
    warm_up(ps, dict(props, Resolution=[8, 8]), lambda src, p:
            ps.ComputationalFlowImaging(Input=src, **p))
    dscale = None
    if case.get("dscale") is not None:
        if case["dscale"] == "pixel":
            dscale = size / case["pixels"]
        else:
            edge = edge or mean_cell_edge(data)
            dscale = float(case["dscale"]) * edge
        props.update(ImageDerivativeScale=dscale)
    f = ps.ComputationalFlowImaging(Input=phantom, **props)
    f.UpdateVTKObjects()
    alg = f.GetClientSideObject()
    source_time = data.GetMTime()

    rss0 = proc_status("VmRSS")
    peak_reset = reset_peak()
    state = {"first": True, "peak": None}

    def step():
        alg.Modified()
        alg.Update()
        if state["first"]:
            state["peak"] = proc_status("VmHWM") - rss0
            state["first"] = False

    runs = timed_runs(step, args.repeat, args.repeat_budget)
    if source.GetOutputDataObject(0).GetMTime() != source_time:
        say("# the phantom re-executed during the timed runs; dropping the first run")
        runs = runs[1:] or runs
    best = min(runs, key=lambda r: r[0].wall)[0]
    image = ft.Image(f)
    expected = closed_forms(ft, image, case)
    errs = {"opd": errors(image["OpticalPathDifference"], expected["opd"])}
    if case["mode"] == SCH and "eps_s" in expected:
        errs["eps_s"] = errors(image["Deflection"][..., 0], expected["eps_s"])
    if case["mode"] == SHA and "lap" in expected:
        errs["lap"] = errors(image["LaplacianOPD"], expected["lap"])
    fd = image.field
    return dict(seconds=best.wall, cpu_seconds=best.cpu, other_load=best.other_load,
                times=[r[0].wall for r in runs], other_loads=[r[0].other_load for r in runs],
                peak_growth=state["peak"], peak_reset=peak_reset, rss_before=rss0,
                input_bytes=input_bytes, cells=cells,
                cells_used=fd.get("NumberOfCellsUsed"),
                threads=int(fd.get("NumberOfThreadRegions", 0)) // 8,
                derivative_used=fd.get("DerivativeMethod"),
                integration_used=fd.get("IntegrationMethod"),
                step_size=step_size, mean_edge=edge, derivative_scale=dscale,
                step_size_used=fd.get("StepSize"),
                derivative_stride=fd.get("ImageDerivativeStride"), errors=errs)


def bilinear(img, x0, hx, y0, hy, S, T):
    """img[j, i] at x0 + i hx, y0 + j hy, sampled at (S, T) (clamped to the lattice)."""
    import numpy as np
    ny, nx = img.shape
    fx = np.clip((S - x0) / hx, 0.0, nx - 1.000001)
    fy = np.clip((T - y0) / hy, 0.0, ny - 1.000001)
    i, j = np.floor(fx).astype(int), np.floor(fy).astype(int)
    wx, wy = fx - i, fy - j
    return ((1 - wy) * ((1 - wx) * img[j, i] + wx * img[j, i + 1])
            + wy * ((1 - wx) * img[j + 1, i] + wx * img[j + 1, i + 1]))


def worker_peer(args, case, ps, ft):
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    phantom = make_phantom(ps, case)
    source = phantom.GetClientSideObject()
    data = source.GetOutputDataObject(0)
    input_bytes = data.GetActualMemorySize() * 1024
    cells = data.GetNumberOfCells()
    L = case["lattice"]
    warm_up(ps, dict(SamplingDimensions=[4] * 3), lambda src, p:
            ps.ResampleToImage(Input=src, **p))
    resample = ps.ResampleToImage(Input=phantom, SamplingDimensions=[L] * 3)
    resample.UpdateVTKObjects()
    alg = resample.GetClientSideObject()
    # The filter's 256^2 pixel centres over 1.6 x 1.6 about the origin (s = x, t = y).
    n = case["pixels"]
    centres = -0.8 + (np.arange(n) + 0.5) * (1.6 / n)
    T, S = np.meshgrid(centres, centres, indexing="ij")
    out = {}

    def step():
        parts = {}
        t0 = time.perf_counter()
        alg.Modified()
        alg.Update()
        t1 = time.perf_counter()
        lattice = alg.GetOutputDataObject(0)
        nx, ny, nz = lattice.GetDimensions()
        (x0, y0, _), (hx, hy, hz) = lattice.GetOrigin(), lattice.GetSpacing()
        pd = lattice.GetPointData()
        rho = vtk_to_numpy(pd.GetArray("Density")).reshape(nz, ny, nx)
        mask = vtk_to_numpy(pd.GetArray("vtkValidPointMask")).reshape(nz, ny, nx)
        excess = np.where(mask != 0, rho - 1.0, 0.0)  # outside the data n = n0
        opd = K * np.trapz(excess, dx=hz, axis=0)
        t2 = time.perf_counter()
        opd_px = bilinear(opd, x0, hx, y0, hy, S, T)
        t3 = time.perf_counter()
        gx = np.gradient(opd, hx, axis=1)
        t4 = time.perf_counter()
        es_px = bilinear(gx, x0, hx, y0, hy, S, T)
        t5 = time.perf_counter()
        lap = np.gradient(gx, hx, axis=1) + np.gradient(np.gradient(opd, hy, axis=0), hy,
                                                        axis=0)
        lap_px = bilinear(lap, x0, hx, y0, hy, S, T)
        t6 = time.perf_counter()
        common = (t1 - t0) + (t2 - t1)
        parts = dict(resample=t1 - t0, project=t2 - t1,
                     opd=common + (t3 - t2), eps_s=common + (t4 - t3) + (t5 - t4),
                     lap=common + (t4 - t3) + (t6 - t5))
        out.update(opd=opd_px, eps_s=es_px, lap=lap_px, invalid=int((mask == 0).sum()),
                   lattice_bytes=lattice.GetActualMemorySize() * 1024)
        if "peak" not in out:
            out["peak"] = proc_status("VmHWM") - rss0
        return parts

    rss0 = proc_status("VmRSS")
    peak_reset = reset_peak()
    runs = timed_runs(step, args.repeat, args.repeat_budget)

    class Pixels:
        pass
    pix = Pixels()
    pix.S, pix.T = S, T
    expected = closed_forms(ft, pix, case)
    errs = {q: errors(out[q], expected[q]) for q in ("opd", "eps_s", "lap")}
    # Time per quantity (resample + projection + what that quantity needs), best of runs.
    per_q = {q: min(p[q] for _, p in runs) for q in ("opd", "eps_s", "lap")}
    best = min(runs, key=lambda r: r[0].wall)
    from vtkmodules.vtkCommonCore import vtkSMPTools
    return dict(seconds=best[0].wall, cpu_seconds=best[0].cpu, other_load=best[0].other_load,
                times=[r[0].wall for r in runs], other_loads=[r[0].other_load for r in runs],
                parts=best[1], seconds_per_quantity=per_q, peak_growth=out["peak"],
                peak_reset=peak_reset, rss_before=rss0, input_bytes=input_bytes,
                cells=cells, lattice_bytes=out["lattice_bytes"],
                invalid_points=out["invalid"], smp_backend=vtkSMPTools.GetBackend(),
                threads=vtkSMPTools.GetEstimatedNumberOfThreads(), errors=errs)


def worker(args):
    import paraview.simple as ps
    sys.path.insert(0, os.path.join(HERE, "..", "Python"))
    import flowimaging_testing as ft
    ft.load_plugin()
    case = json.loads(args.worker)
    result = worker_peer(args, case, ps, ft) if case["kind"] == "peer" \
        else worker_filter(args, case, ps, ft)
    say("RESULT " + json.dumps(result))


def filter_features():
    """(Fixed Step, ImageDerivativeScale): whether the filter's proxy has StepSize with
    IntegrationMethod 'Fixed Step', and ImageDerivativeScale."""
    import paraview.simple as ps
    sys.path.insert(0, os.path.join(HERE, "..", "Python"))
    import flowimaging_testing as ft
    ft.load_plugin()
    src = ps.FlowImagingPhantom(Dimensions=[3, 3, 3])
    f = ps.ComputationalFlowImaging(Input=src, DensityArray=["POINTS", "Density"])
    names = f.ListProperties()
    has = "StepSize" in names
    available = getattr(f.GetProperty("IntegrationMethod"), "Available", None)
    if has and available is not None:
        has = "Fixed Step" in available
    ps.Delete(f)
    ps.Delete(src)
    return has, "ImageDerivativeScale" in names


# ---------------------------------------------------------------------------------------
# Driver
# ---------------------------------------------------------------------------------------
def clean_env(backend):
    env = {k: v for k, v in os.environ.items()
           if not re.match(r"^(OMPI_|PMIX_|ORTE_|OPAL_|PMI_|HYDRA_)", k)}
    env.setdefault("PV_PLUGIN_CONFIG_FILE", os.path.join(
        ROOT, "build", "lib", "paraview-plugins", "flowimaging.plugins.xml"))
    if backend == "STDThread":
        env["VTK_SMP_BACKEND_IN_USE"] = "STDThread"
    else:
        env.pop("VTK_SMP_BACKEND_IN_USE", None)
    return env


def wait_quiet(seconds, limit=0.3):
    """Wait until other processes use less than `limit` cores over one second, at most
    `seconds`; return the load seen last."""
    load = 0.0
    deadline = time.time() + seconds
    while True:
        b0, t0 = machine_busy(), time.perf_counter()
        time.sleep(1.0)
        load = (machine_busy() - b0) / (time.perf_counter() - t0)
        if load < limit or time.time() >= deadline:
            return load


def run_case(args, case):
    backend = case.get("backend", "STDThread")
    command = [args.pvbatch, os.path.abspath(__file__), "--worker", json.dumps(case),
               "--repeat", str(args.repeat), "--repeat-budget", str(args.repeat_budget)]
    start = time.perf_counter()
    try:
        done = subprocess.run(command, env=clean_env(backend), stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, universal_newlines=True,
                              timeout=args.timeout)
        text, rc = done.stdout, done.returncode
    except subprocess.TimeoutExpired as e:
        text, rc = (e.stdout or ""), "timeout"
        if isinstance(text, bytes):
            text = text.decode(errors="replace")
    elapsed = time.perf_counter() - start
    for line in text.splitlines():
        if line.startswith("RESULT "):
            row = dict(case)
            row.update(json.loads(line[len("RESULT "):]))
            row["process_seconds"] = elapsed
            return row, None
    tail = "\n".join(text.splitlines()[-15:])
    return None, "rc %s after %.0f s:\n%s" % (rc, elapsed, tail)


def machine_description():
    model = "?"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
        with open("/proc/meminfo") as f:
            mem = int(f.readline().split()[1]) / 1024.0 ** 2
    except OSError:
        mem = 0
    return "%s, %d cores, %.0f GiB, %s" % (model, os.cpu_count() or 0, mem, platform.platform())


def driver(args):
    os.makedirs(args.out, exist_ok=True)
    json_path = os.path.join(args.out, "speed_accuracy%s.json" % ("_quick" if args.quick else ""))
    md_path = args.md or (os.path.join(args.out, "speed_accuracy_quick.md") if args.quick
                          else os.path.join(HERE, "speed_accuracy.md"))
    if args.tables_only:
        with open(json_path) as f:
            store = json.load(f)
        report(args, store, md_path)
        return
    fixed, dscale = filter_features()
    cases = design(args.quick, fixed, dscale)
    store = dict(rows=[], failures=[], fixed_step=fixed, image_derivative_scale=dscale,
                 quick=args.quick,
                 machine=machine_description(), started=datetime.datetime.now().isoformat(
                     timespec="seconds"))
    old = {}
    if args.resume and os.path.exists(json_path):
        with open(json_path) as f:
            previous = json.load(f)
        old = {case_key(r): r for r in previous.get("rows", [])}
        store["started"] = previous.get("started", store["started"])
        store["runs"] = previous.get("runs", [])
    say("# %d cases; Fixed Step integration %s; ImageDerivativeScale %s" % (
        len(cases), "present: its rows are included" if fixed else
        "absent (no StepSize property): its rows are skipped",
        "present: Image Space also at other stencil widths" if dscale else
        "absent: Image Space at its one stencil"))
    t_start = time.perf_counter()
    store.setdefault("runs", []).append(dict(
        started=datetime.datetime.now().isoformat(timespec="seconds"), elapsed=0.0,
        options=" ".join(a for a in sys.argv[1:] if not a.startswith("/"))))
    for i, case in enumerate(cases):
        key = case_key(case)
        if (args.only and not any(s in key for s in args.only.split(","))) or (
                args.group and args.group not in case["groups"]):
            if key in old:  # not measured this time: keep what the JSON had
                old[key]["groups"] = case["groups"]
                store["rows"].append(old[key])
            continue
        previous_row = old.get(key)
        if previous_row is not None and (args.retry_loaded is None or
                                         previous_row["other_load"] <= args.retry_loaded):
            previous_row["groups"] = case["groups"]
            store["rows"].append(previous_row)
            continue
        load = wait_quiet(args.quiet_wait) if args.quiet_wait > 0 else 0.0
        row, failure = run_case(args, case)
        if previous_row is not None and (row is None or (
                row["other_load"] > previous_row["other_load"] - 0.1 and
                (row["other_load"] > previous_row["other_load"] + 0.1 or
                 row["seconds"] >= previous_row["seconds"]))):
            # The new measurement was not quieter (by 0.1 core), nor as quiet and faster:
            # keep the earlier one (best of the runs, as within a case).
            say("[%3d/%d] %s: measured again under %s other load; kept the earlier row "
                "(%.2f)" % (i + 1, len(cases), key, "?" if row is None else
                            "%.2f" % row["other_load"], previous_row["other_load"]))
            previous_row["groups"] = case["groups"]
            store["rows"].append(previous_row)
            continue
        if row is None:
            say("# FAILED %s: %s" % (key, failure))
            store["failures"].append(dict(key=key, message=failure))
        else:
            row["load_before"] = load
            store["rows"].append(row)
            errs = " ".join("%s %.2e" % (q, e["l2"]) for q, e in row["errors"].items())
            say("[%3d/%d %5.0f s] %-62s %7.2f s  other %.2f  peak +%.0f MB  %s" % (
                i + 1, len(cases), time.perf_counter() - t_start, key, row["seconds"],
                row["other_load"], (row["peak_growth"] or 0) / 1e6, errs))
        store["runs"][-1]["elapsed"] = time.perf_counter() - t_start
        store["elapsed"] = sum(r["elapsed"] for r in store["runs"])
        with open(json_path, "w") as f:
            json.dump(store, f, indent=1)
    store["finished"] = datetime.datetime.now().isoformat(timespec="seconds")
    with open(json_path, "w") as f:
        json.dump(store, f, indent=1)
    report(args, store, md_path)


# ---------------------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------------------
def fmt_bytes(b):
    if b is None:
        return "?"
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if abs(b) >= scale:
            return "%.1f %s" % (b / scale, unit)
    return "%d B" % b


def fmt_err(e):
    return "%.2e" % e if e is not None else ""


def setting_label(r):
    if r["kind"] == "peer":
        return "peer L=%d%s" % (r["lattice"], "" if r["backend"] == "STDThread"
                                else " (1 thread)")
    parts = []
    if r["mode"] != OPD:
        parts.append("FS" if r["derivative"] == FS else "IS")
        if r.get("dscale") is not None:
            parts[-1] += " over %s" % ("1 px" if r["dscale"] == "pixel" else "%gh" % r["dscale"])
    parts.append("ss%d" % r["ss"])
    if r.get("blocks"):
        parts.append("%s block%s" % ("x".join(str(b) for b in r["blocks"]),
                                     "" if r["blocks"] == [1, 1, 1] else "s"))
    if r.get("rule"):
        parts.append("OverlapRule '%s'" % r["rule"])
    if r["integration"] == "Exact":
        parts.append("exact")
    else:
        parts.append("step %s" % ("auto" if r["step"] == "auto" else "%gh" % r["step"]))
    if r.get("interp", LINEAR) != LINEAR:
        parts.append("quadratic")
    return " ".join(parts)


def short_label(r):
    """The settings that differ from the defaults (for the plots)."""
    parts = []
    if r["pixels"] != 256:
        parts.append("%d²" % r["pixels"])
    if r["derivative"] == IS and r["mode"] != OPD:
        parts.append("IS" + ("" if r.get("dscale") is None else " %s" % (
            "1 px" if r["dscale"] == "pixel" else "%gh" % r["dscale"])))
    if r["ss"] > 1:
        parts.append("ss%d" % r["ss"])
    if r["integration"] != "Exact":
        parts.append("step %s" % ("auto" if r["step"] == "auto" else "%gh" % r["step"]))
    if r.get("interp", LINEAR) != LINEAR:
        parts.append("quadratic")
    return " ".join(parts) or "default"


def quantity_of(r):
    return QUANTITY_OF_MODE[r["mode"]]


def err_of(r, q=None):
    q = q or quantity_of(r)
    e = r["errors"].get(q)
    return e["l2"] if e else None


def flag(r):
    return " *" if r.get("other_load", 0) > 0.5 else ""


def detail(r):
    """What the filter recorded: the step it used, the stencil half-width in rays."""
    out = []
    if r.get("step_size_used"):
        out.append("Δz %.3g" % r["step_size_used"])
    stride = r.get("derivative_stride")
    if stride:
        stride = stride if isinstance(stride, list) else [stride]
        out.append("±%d rays" % int(stride[0]))
    return " (%s)" % ", ".join(out) if out else ""


def filter_table(rows, title, lines, with_grid=True):
    lines.append("")
    lines.append(title)
    lines.append("")
    head = ["object", "grid", "points", "cells", "input", "pixels", "mode", "setting",
            "time (s)", "CPU (s)", "other load", "peak RSS growth", "peak / input",
            "rel. L2", "max err / max", "OPD rel. L2"]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for r in rows:
        q = quantity_of(r)
        e = r["errors"].get(q, {})
        peak = r.get("peak_growth")
        lines.append("| " + " | ".join([
            OBJECT_LABEL[r["object"]], GRID_LABEL[r["grid"]], "%d" % r["points"],
            "%.2e" % r["cells"], fmt_bytes(r["input_bytes"]), "%d²" % r["pixels"],
            MODE_LABEL[r["mode"]], setting_label(r) + detail(r),
            "%.3f%s" % (r["seconds"], flag(r)), "%.2f" % r["cpu_seconds"],
            "%.2f" % r["other_load"], fmt_bytes(peak),
            "%.2f" % (peak / r["input_bytes"]) if peak else "",
            fmt_err(e.get("l2")), fmt_err(e.get("max")),
            fmt_err(r["errors"]["opd"]["l2"]) if q != "opd" else ""]) + " |")


def step_rank(r):
    """Exact first, then Fixed Step from auto through coarse to fine steps."""
    if r["integration"] == "Exact":
        return (0, 0.0)
    return (1, 0.0) if r["step"] == "auto" else (2, -float(r["step"]))


def select(rows, **kw):
    """The rows with these values (the linear interpolant's unless `interp` is given)."""
    kw.setdefault("interp", LINEAR)
    out = []
    for r in rows:
        if all(r.get(k, LINEAR if k == "interp" else None) == v for k, v in kw.items()):
            out.append(r)
    return out


def fit(xs, ys):
    import numpy as np
    if len(xs) < 2:
        return None
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def report(args, store, md_path):
    rows = store["rows"]
    filt = [r for r in rows if r["kind"] == "filter"]
    peers = [r for r in rows if r["kind"] == "peer"]
    lines = []
    lines.append("# Speed and accuracy of the imaging filter, and the ResampleToImage peer")
    lines.append("")
    lines.append("Measured by `Testing/Benchmarks/speed_accuracy.py` (the docstring says what "
                 "it runs):")
    lines.append("")
    lines.append("```sh")
    lines.append("PV_PLUGIN_CONFIG_FILE=build/lib/paraview-plugins/flowimaging.plugins.xml \\")
    lines.append("  pvbatch Testing/Benchmarks/speed_accuracy.py --out Testing/Benchmarks/results"
                 + (" --quick" if store.get("quick") else ""))
    lines.append("```")
    lines.append("")
    lines.append("Machine: %s. Run %s to %s, %.0f s of measuring, %d cases%s." % (
        store.get("machine", "?"), store.get("started", "?"), store.get("finished", "?"),
        store.get("elapsed", 0), len(rows),
        ", %d failed (listed at the end)" % len(store["failures"]) if store["failures"]
        else ""))
    if len(store.get("runs", [])) > 1:
        lines.append("Measured in %d runs of the script: %s." % (
            len(store["runs"]), "; ".join("%s, %.0f s%s" % (
                r["started"], r["elapsed"], ", `%s`" % r["options"] if r["options"] else "")
                for r in store["runs"])))
    threads = sorted(set(r.get("threads") for r in filt))
    lines.append("Threads: the filter ran on %s thread(s) (NumberOfThreadRegions / 8); the peer "
                 "with STDThread on %s, and with ParaView's default backend where marked "
                 "'1 thread'." % (", ".join(str(t) for t in threads),
                                   ", ".join(sorted(set(str(r["threads"]) for r in peers
                                                        if r["backend"] == "STDThread")))))
    lines.append("Time: wall time of the filter alone, best of up to %d runs; * marks rows "
                 "whose best run shared the machine with more than 0.5 cores of other "
                 "processes (the CPU column is then the steadier figure). Peak RSS growth: the "
                 "process's peak resident set during the first execution minus its resident "
                 "set before it (a fresh process per row). Errors: relative L2, and max "
                 "error / max, against the closed forms at the pixel centres. On this shared "
                 "virtual machine a row measured again can differ by up to about 30 %% even "
                 "when nothing else in the machine is busy: compare times to within that."
                 % args.repeat)
    if not store.get("fixed_step"):
        lines.append("")
        lines.append("**Fixed Step rows skipped**: this build's filter has no StepSize "
                     "property (IntegrationMethod 'Fixed Step' not yet available).")

    # Headline.
    head = select(filt, object="gauss", grid=CURV, points=80, pixels=1024, mode=SHA,
                  derivative=FS, ss=1, integration="Exact", blocks=None, rule=None)
    if head:
        h = head[0]
        lines.append("")
        lines.append("**Headline**: the 0.5M-cell curvilinear phantom (80³ points) at 1024², "
                     "shadowgraph, default settings: **%.2f s** wall on %d threads (CPU %.2f s, "
                     "other load %.2f), peak RSS growth %s for %s of input; Laplacian rel. L2 "
                     "%.2e." % (h["seconds"], h["threads"], h["cpu_seconds"], h["other_load"],
                                fmt_bytes(h["peak_growth"]), fmt_bytes(h["input_bytes"]),
                                err_of(h)))

    # 1. Cells.
    cells = [r for r in filt if "cells" in r["groups"]]
    cells.sort(key=lambda r: (r["pixels"], r["grid"] != CURV, [OPD, SCH, SHA].index(r["mode"]),
                              r["points"]))
    if cells:
        filter_table(cells, "## 1. Time, memory and error against the number of cells "
                     "(Gaussian, view along −z, default settings)", lines)
    # 2. Pixels.
    pix = [r for r in filt if "pixels" in r["groups"]]
    pix.sort(key=lambda r: ([OPD, SCH, SHA].index(r["mode"]), r["derivative"], r["pixels"]))
    if pix:
        filter_table(pix, "## 2. Against the image size (the reference: 80³ points, "
                     "curvilinear, Gaussian)", lines)
    # 3. Methods.
    meth = [r for r in filt if "methods" in r["groups"]]
    meth.sort(key=lambda r: (r["pixels"], [OPD, SCH, SHA].index(r["mode"]), step_rank(r),
                             r["derivative"], str(r.get("dscale")), r["ss"]))
    if meth:
        filter_table(meth, "## 3. Method settings on the reference (80³ points)", lines)
    # 3b. Blocks.
    blk = [r for r in filt if "blocks" in r["groups"]]
    blk.sort(key=lambda r: (r["points"], r["pixels"], [OPD, SCH, SHA].index(r["mode"]),
                            bool(r.get("blocks")), bool(r.get("rule"))))
    if blk:
        filter_table(blk, "## 3b. The cost of block interfaces: the same curvilinear grid as "
                     "2 x 2 x 1 blocks (the default phantom, OverlapRule 'Finest Cell'), as one "
                     "block, and as 2 x 2 x 1 blocks with OverlapRule 'Count All' (the blocks "
                     "only share faces: the same image)", lines)
    # 4. Objects.
    objs = [r for r in filt if "objects" in r["groups"]]
    objs.sort(key=lambda r: (r["object"], r["pixels"], [OPD, SCH, SHA].index(r["mode"]),
                             r["points"], step_rank(r), r["derivative"], r["ss"]))
    if objs:
        filter_table(objs, "## 4. Sharp rim and oblique view (80³ points unless stated)",
                     lines)

    # 4b. The interpolant.
    interp_section(lines, filt)

    # 5. Peer.
    if peers:
        peer_section(lines, peers, filt)

    # 6. Fits.
    fit_section(lines, filt)
    # 7. Memory.
    memory_section(lines, filt, peers)
    # 8. Recommendations.
    recommend_section(lines, filt, peers)

    if store["failures"]:
        lines.append("")
        lines.append("## Failed cases")
        lines.append("")
        for f in store["failures"]:
            lines.append("- `%s`: %s" % (f["key"], f["message"].splitlines()[0]))

    plots = pareto_plots(args, store, filt, peers)
    if plots:
        lines.append("")
        lines.append("## Pareto plots (reference data, error against time)")
        lines.append("")
        rel = os.path.relpath(args.out, os.path.dirname(os.path.abspath(md_path)))
        lines.append(" ".join("![%s](%s)" % (q, os.path.join(rel, os.path.basename(p)))
                              for q, p in plots))
    text = "\n".join(lines) + "\n"
    with open(md_path, "w") as f:
        f.write(text)
    say(text)
    say("# wrote %s" % md_path)


def interp_section(lines, filt):
    """Linear against Quadratic: the rows, the error ratios and time ratios, and the orders
    fitted over the grid sizes."""
    rows = [r for r in filt if "interpolation" in r["groups"]]
    if not rows:
        return
    rows.sort(key=lambda r: (r["object"], [OPD, SCH, SHA].index(r["mode"]), r["points"],
                             r.get("interp", LINEAR)))
    filter_table(rows, "## 4b. The interpolant: Linear and Quadratic (256², view along −z; "
                 "the anisotropic Gaussian oblique)", lines)
    lines.append("")
    lines.append("Quadratic against Linear on the same data (error and time ratios; the "
                 "error order p fitted over the grid sizes, error ∝ h^p):")
    lines.append("")
    lines.append("| object | points | mode | Linear rel. L2 | Quadratic rel. L2 | error / "
                 "Linear's | Linear time (s) | Quadratic time (s) | time / Linear's |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if r.get("interp", LINEAR) != QUADRATIC:
            continue
        twin = [t for t in rows if t.get("interp", LINEAR) == LINEAR and case_key(
            dict(t, interp=QUADRATIC)) == case_key(r)]
        if not twin:
            continue
        t = twin[0]
        lines.append("| %s | %d | %s | %.2e | %.2e | %.3f | %.3f%s | %.3f%s | %.2f |" % (
            OBJECT_LABEL[r["object"]], r["points"], MODE_LABEL[r["mode"]], err_of(t), err_of(r),
            err_of(r) / err_of(t), t["seconds"], flag(t), r["seconds"], flag(r),
            r["seconds"] / t["seconds"]))
    lines.append("")
    lines.append("| mode | interpolation | points | order p |")
    lines.append("|---|---|---|---|")
    for m in (OPD, SCH, SHA):
        for interp in (LINEAR, QUADRATIC):
            rs = sorted([r for r in rows if r["object"] == "gauss" and r["mode"] == m
                         and r.get("interp", LINEAR) == interp], key=lambda r: r["points"])
            if len(rs) < 2:
                continue
            p = fit([1.0 / (r["points"] - 1) for r in rs], [err_of(r) for r in rs])
            lines.append("| %s | %s | %s | %.2f |" % (MODE_LABEL[m], interp,
                                                      ", ".join(str(r["points"]) for r in rs), p))


def reference_settings(filt, pixels=256):
    """The filter's rows on the reference data at `pixels` (every method setting)."""
    return [r for r in filt if r["object"] == "gauss" and r["grid"] == CURV
            and r["points"] == 80 and r["pixels"] == pixels and not r.get("blocks")
            and not r.get("rule")]


def peer_section(lines, peers, filt):
    lines.append("")
    lines.append("## 5. The peer: ResampleToImage onto L³ points, then numpy (reference data, "
                 "256², view along −z)")
    lines.append("")
    head = ["lattice L", "backend, threads", "resample (s)", "projection (s)",
            "OPD time (s)", "deflection time (s)", "Laplacian time (s)", "other load",
            "lattice size", "peak RSS growth", "OPD rel. L2 / max", "eps_s rel. L2 / max",
            "Laplacian rel. L2 / max"]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    peers = sorted(peers, key=lambda r: (r["backend"] != "STDThread", r["lattice"]))
    for r in peers:
        p, s, e = r["parts"], r["seconds_per_quantity"], r["errors"]
        lines.append("| " + " | ".join([
            "%d" % r["lattice"], "%s, %d" % (r["smp_backend"], r["threads"]),
            "%.3f" % p["resample"], "%.3f" % p["project"], "%.3f%s" % (s["opd"], flag(r)),
            "%.3f" % s["eps_s"], "%.3f" % s["lap"], "%.2f" % r["other_load"],
            fmt_bytes(r["lattice_bytes"]), fmt_bytes(r["peak_growth"])] +
            ["%.2e / %.2e" % (e[q]["l2"], e[q]["max"]) for q in ("opd", "eps_s", "lap")])
            + " |")
    lines.append("")
    lines.append("Peer against the filter at equal or better error: for each peer point, the "
                 "fastest filter setting on the same data at 256² (any of sections 2–3) whose "
                 "rel. L2 error is at most the peer's; ratio = peer time / filter time.")
    lines.append("")
    head = ["quantity", "lattice L", "peer time (s)", "peer rel. L2", "fastest filter setting "
            "with error ≤ peer's", "its time (s)", "its rel. L2", "time ratio peer / filter"]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    ref = reference_settings(filt)
    for q in ("opd", "eps_s", "lap"):
        cands = [r for r in ref if quantity_of(r) == q]
        for p in sorted([r for r in peers if r["backend"] == "STDThread"],
                        key=lambda r: r["lattice"]):
            pe, pt = p["errors"][q]["l2"], p["seconds_per_quantity"][q]
            ok = [r for r in cands if err_of(r, q) is not None and err_of(r, q) <= pe]
            if ok:
                best = min(ok, key=lambda r: r["seconds"])
                lines.append("| %s | %d | %.3f | %.2e | %s %s | %.3f | %.2e | **%.1f** |" % (
                    QUANTITY_LABEL[q], p["lattice"], pt, pe, MODE_LABEL[best["mode"]],
                    setting_label(best), best["seconds"], err_of(best, q),
                    pt / best["seconds"]))
            else:
                lines.append("| %s | %d | %.3f | %.2e | none (no filter setting at 256² "
                             "is as accurate) | | | |" % (QUANTITY_LABEL[q], p["lattice"],
                                                          pt, pe))


def fit_section(lines, filt):
    lines.append("")
    lines.append("## 6. Fitted exponents (numpy.polyfit of log time against log size)")
    lines.append("")
    lines.append("time ∝ cells^a at fixed pixels (Gaussian, default settings), and time ∝ "
                 "pixels^b (pixels = rays = n²) at fixed cells (80³ points):")
    lines.append("")
    lines.append("| grid | mode | setting | fixed | over | exponent | points used |")
    lines.append("|---|---|---|---|---|---|---|")
    for grid in (CURV, IMG):
        for px in (256, 1024):
            for m in (OPD, SCH, SHA):
                rs = sorted(select(filt, object="gauss", grid=grid, pixels=px, mode=m,
                                   derivative=FS, ss=1, integration="Exact", dscale=None,
                                   blocks=None, rule=None),
                            key=lambda r: r["cells"])
                if len(rs) < 2:
                    continue
                a = fit([r["cells"] for r in rs], [r["seconds"] for r in rs])
                lines.append("| %s | %s | default | %d² | cells %.1e–%.1e | %.2f | %s |" % (
                    GRID_LABEL[grid], MODE_LABEL[m], px, rs[0]["cells"], rs[-1]["cells"], a,
                    ", ".join(str(r["points"]) for r in rs)))
                if len(rs) >= 4:
                    top = rs[-3:]
                    a = fit([r["cells"] for r in top], [r["seconds"] for r in top])
                    lines.append("| %s | %s | default | %d² | cells %.1e–%.1e (largest 3) | "
                                 "%.2f | %s |" % (GRID_LABEL[grid], MODE_LABEL[m], px,
                                                  top[0]["cells"], top[-1]["cells"], a,
                                                  ", ".join(str(r["points"]) for r in top)))
    for m in (OPD, SCH, SHA):
        for der in (FS, IS):
            if m == OPD and der == IS:
                continue
            rs = sorted(select(filt, object="gauss", grid=CURV, points=80, mode=m,
                               derivative=der, ss=1, integration="Exact", dscale=None,
                               blocks=None, rule=None),
                        key=lambda r: r["pixels"])
            if len(rs) < 2:
                continue
            b = fit([r["pixels"] ** 2 for r in rs], [r["seconds"] for r in rs])
            lines.append("| curvilinear | %s | %s | 80³ points | pixels %d²–%d² | %.2f | %s |"
                         % (MODE_LABEL[m], "FS" if der == FS else "IS", rs[0]["pixels"],
                            rs[-1]["pixels"], b, ", ".join("%d²" % r["pixels"] for r in rs)))
            if len(rs) >= 3:
                top = rs[-2:]
                b = fit([r["pixels"] ** 2 for r in top], [r["seconds"] for r in top])
                lines.append("| curvilinear | %s | %s | 80³ points | pixels %d²–%d² "
                             "(largest 2) | %.2f | |" % (MODE_LABEL[m], "FS" if der == FS
                                                         else "IS", top[0]["pixels"],
                                                         top[-1]["pixels"], b))
    model_fit(lines, filt)
    lines.append("")
    lines.append("Error against the grid spacing h ∝ 1/(points − 1) (error ∝ h^p, 256², "
                 "default settings; the tests take p = 2 for the Gaussian, 1 for the sphere):")
    lines.append("")
    lines.append("| object | grid | quantity | points | order p |")
    lines.append("|---|---|---|---|---|")
    for obj in ("gauss", "sphere"):
        for m in (OPD, SCH, SHA):
            rs = sorted(select(filt, object=obj, grid=CURV, pixels=256, mode=m, derivative=FS,
                               ss=1, integration="Exact", blocks=None, rule=None),
                        key=lambda r: r["points"])
            rs = [r for r in rs if err_of(r) is not None]
            if len(rs) < 2:
                continue
            p = fit([1.0 / (r["points"] - 1) for r in rs], [err_of(r) for r in rs])
            lines.append("| %s | curvilinear | %s | %s | %.2f |" % (
                OBJECT_LABEL[obj], QUANTITY_LABEL[quantity_of(rs[0])],
                ", ".join(str(r["points"]) for r in rs), p))


def model_fit(lines, filt):
    """Least squares of wall time = c0 + alpha N + beta C over every default-settings row of
    the Gaussian viewed along -z (both sweeps), weighted by 1/time: N cells, C = rays x
    cells crossed per ray = n^2 (points - 1), the chords integrated (the 1.6 x 1.6 image
    lies inside the 2 x 2 section of the data, so every ray crosses points - 1 cells)."""
    import numpy as np
    rows_out = []
    for grid in (CURV, IMG):
        for m in (OPD, SCH, SHA):
            rs = select(filt, object="gauss", grid=grid, mode=m, derivative=FS, ss=1,
                        integration="Exact", dscale=None, blocks=None, rule=None)
            if len(rs) < 4:
                continue
            t = np.array([r["seconds"] for r in rs])
            N = np.array([float(r["cells"]) for r in rs])
            C = np.array([float(r["pixels"]) ** 2 * (r["points"] - 1) for r in rs])
            A = np.stack([np.ones_like(t), N, C], axis=1) / t[:, None]
            coef = np.linalg.lstsq(A, np.ones_like(t), rcond=None)[0]
            pred = np.stack([np.ones_like(t), N, C], axis=1) @ coef
            rows_out.append((grid, m, len(rs), coef, float(np.max(np.abs(pred / t - 1)))))
    if not rows_out:
        return
    lines.append("")
    lines.append("Two-term cost model, wall time ≈ c0 + α N + β C (N cells, C = n² × (points − 1) "
                 "the ray–cell chords, every default-settings row of the Gaussian along −z, "
                 "weighted least squares): α is the set-up per cell (extraction, gradients, "
                 "footprint), β the work per chord (on all threads together).")
    lines.append("")
    lines.append("| grid | mode | rows | c0 (s) | α (µs per cell) | β (ns per chord) | worst row off "
                 "by |")
    lines.append("|---|---|---|---|---|---|---|")
    for grid, m, n, (c0, a, b), worst in rows_out:
        lines.append("| %s | %s | %d | %.2f | %.2f | %.1f | %.0f%% |" % (
            GRID_LABEL[grid], MODE_LABEL[m], n, c0, a * 1e6, b * 1e9, 100 * worst))
    lines.append("")
    lines.append("The model leaves out what is neither per cell nor per chord (the images' "
                 "optics and output arrays, per-tetrahedron set-up of cells many pixels "
                 "wide); compare the worst rows with the model before extrapolating.")


def memory_section(lines, filt, peers):
    import numpy as np
    lines.append("")
    lines.append("## 7. Peak memory against input size")
    lines.append("")
    lines.append("Least-squares line peak RSS growth = a + b × input bytes over the cell sweep "
                 "(Gaussian, default settings), per grid, image size and mode:")
    lines.append("")
    lines.append("| grid | pixels | mode | b (bytes per input byte) | a | largest case: input → "
                 "peak growth | its peak per cell |")
    lines.append("|---|---|---|---|---|---|---|")
    for grid in (CURV, IMG):
        for px in (256, 1024):
            for m in (OPD, SCH, SHA):
                rs = sorted([r for r in select(filt, object="gauss", grid=grid, pixels=px,
                                               mode=m, derivative=FS, ss=1,
                                               integration="Exact", blocks=None, rule=None)
                             if r.get("peak_growth")], key=lambda r: r["input_bytes"])
                if len(rs) < 2:
                    continue
                x = np.array([r["input_bytes"] for r in rs], float)
                y = np.array([r["peak_growth"] for r in rs], float)
                b, a = np.polyfit(x, y, 1)
                lines.append("| %s | %d² | %s | %.2f | %s | %s → %s | %.0f B |" % (
                    GRID_LABEL[grid], px, MODE_LABEL[m], b, fmt_bytes(a),
                    fmt_bytes(rs[-1]["input_bytes"]), fmt_bytes(rs[-1]["peak_growth"]),
                    rs[-1]["peak_growth"] / rs[-1]["cells"]))
    one = sorted([r for r in filt if r.get("blocks") == [1, 1, 1]],
                  key=lambda r: (r["points"], r["pixels"], r["mode"]))
    if one:
        lines.append("")
        lines.append("The curvilinear grids are 2 × 2 × 1 blocks, with ghost layers across "
                     "their shared faces for field-space derivatives; the same grids as one "
                     "block (section 3b): %s."
                     % ", ".join("%d³ points, %d², %s: %s" % (
                         r["points"], r["pixels"], MODE_LABEL[r["mode"]],
                         fmt_bytes(r["peak_growth"])) for r in one))
    if peers:
        lines.append("")
        lines.append("The peer's peak growth is its lattice (8 bytes of density + 1 + 1 of masks "
                     "per point) plus numpy's temporaries: %s." % ", ".join(
                         "L=%d: %s for a %s lattice" % (r["lattice"],
                                                         fmt_bytes(r["peak_growth"]),
                                                         fmt_bytes(r["lattice_bytes"]))
                         for r in sorted(peers, key=lambda r: r["lattice"])
                         if r["backend"] == "STDThread"))


def recommend_section(lines, filt, peers):
    """Recommended settings per use, each with the numbers measured in this run."""
    lines.append("")
    lines.append("## 8. Recommended settings")
    lines.append("")

    def get(**kw):
        base = dict(object="gauss", grid=CURV, points=80, derivative=FS, ss=1,
                    integration="Exact", dscale=None, blocks=None, rule=None)
        base.update(kw)
        rs = select(filt, **base)
        return rs[0] if rs else None

    def t(r):
        return "%.2f s" % r["seconds"] if r else "n/a"

    def e(r, q=None):
        v = err_of(r, q) if r else None
        return "%.2e" % v if v is not None else "n/a"

    def ratio(a, b):
        return "%.1f×" % (a["seconds"] / b["seconds"]) if a and b else "n/a"

    def faster(a, b):
        """'x% faster' / 'x% slower' of a against b."""
        if not (a and b):
            return "n/a"
        d = a["seconds"] / b["seconds"] - 1.0
        return "%.0f%% %s" % (abs(d) * 100, "slower" if d > 0 else "faster")

    s256, s512, s1024, s2048 = (get(pixels=p, mode=SHA) for p in (256, 512, 1024, 2048))
    big256, big1024 = get(points=172, pixels=256, mode=SHA), get(points=172, pixels=1024,
                                                                  mode=SHA)
    i256, i1024 = get(pixels=256, mode=SHA, derivative=IS), get(pixels=1024, mode=SHA,
                                                                 derivative=IS)
    ipx1024 = get(pixels=1024, mode=SHA, derivative=IS, dscale="pixel")
    ss2_1024 = get(pixels=1024, mode=SHA, ss=2)
    sph1, sph2 = (get(object="sphere", pixels=1024, mode=OPD, ss=k) for k in (1, 2))
    sph1q, sph2q = (get(object="sphere", pixels=256, mode=OPD, ss=k) for k in (1, 2))
    ani_fs, ani_is = (get(object="aniso", pixels=256, mode=SHA, derivative=d)
                      for d in (FS, IS))
    one_block = select(filt, object="gauss", grid=CURV, points=80, pixels=1024, mode=SHA,
                       derivative=FS, ss=1, integration="Exact", blocks=[1, 1, 1])
    one_block = one_block[0] if one_block else None
    count_all = select(filt, object="gauss", grid=CURV, points=80, pixels=1024, mode=SHA,
                       derivative=FS, ss=1, integration="Exact", blocks=None,
                       rule="Count All")
    count_all = count_all[0] if count_all else None
    fixed = [r for r in filt if r["integration"] != "Exact" and r["object"] == "gauss"
             and r["points"] == 80 and r["pixels"] == 256 and r["mode"] == SHA]
    orders = {}
    for m in (OPD, SCH, SHA):
        rs = sorted([r for r in select(filt, object="gauss", grid=CURV, pixels=256, mode=m,
                                       derivative=FS, ss=1, integration="Exact", dscale=None,
                                       blocks=None, rule=None)], key=lambda r: r["points"])
        if len(rs) >= 2:
            orders[m] = fit([1.0 / (r["points"] - 1) for r in rs], [err_of(r) for r in rs])

    sweep = sorted(select(filt, object="gauss", grid=CURV, pixels=256, mode=SHA, derivative=FS,
                          ss=1, integration="Exact", dscale=None, blocks=None, rule=None),
                   key=lambda r: r["cells"])[-3:]
    top = fit([r["cells"] for r in sweep], [r["seconds"] for r in sweep]) \
        if len(sweep) >= 2 else None
    text = ("- **Quick look** (seeing where the structures are, interactively): `Resolution` "
            "256², everything else default (Exact, Field Space, Supersampling 1). The "
            "reference shadowgraph (0.5M cells) takes %s (Laplacian error %s)" % (
                t(s256), e(s256)))
    if s512:
        text += ", 512² takes %s" % t(s512)
    if big256:
        text += "; the 5M-cell grid takes %s at 256²" % t(big256)
    text += "."
    if top is not None and sweep[-1]["points"] >= 128:
        text += (" At 256² the time grows as cells^%.2f over the largest grids (section 6): "
                 "the per-cell set-up dominates, so images smaller than 256² save little."
                 % top)
    if i256:
        text += (" Image Space (its default stencil, one cell wide) is %s than Field Space "
                 "at 256² with error %s instead of %s." % (faster(i256, s256), e(i256),
                                                           e(s256)))
    if fixed:
        best = min(fixed, key=lambda r: r["seconds"])
        worst = max(fixed, key=lambda r: err_of(r))
        text += (" Fixed Step buys nothing: %s to %s for the same error (%s to %s) as "
                 "Exact (%s, %s), whatever the step." % (
                     t(best), t(max(fixed, key=lambda r: r["seconds"])), e(best), e(worst),
                     t(s256), e(s256)))
    lines.append(text)
    if s1024:
        text = ("- **Publication** (a picture to print): 1024² (2048² for a full page), the "
                "defaults: %s for the reference shadowgraph at 1024²" % t(s1024))
        if s2048:
            text += " and %s at 2048² (error %s and %s: the data's, not the pixels')" % (
                t(s2048), e(s1024), e(s2048))
        text += "."
        if ss2_1024:
            text += (" Supersampling 2 costs %s the time at 1024² (%s) for the same error "
                     "(%s)." % (ratio(ss2_1024, s1024), t(ss2_1024), e(ss2_1024)))
        if sph1q and sph2q:
            text += (" On the sphere's sharp rim Supersampling 2 changes the OPD error only "
                     "from %s to %s at 256²%s: the rim is smeared over a cell by the point-data "
                     "interpolant, which no amount of rays per pixel undoes. Keep "
                     "Supersampling 1 unless fringes or edges finer than a pixel alias "
                     "(interferograms with a steep fringe tilt)." % (
                         e(sph1q), e(sph2q), " (%s to %s at 1024²)" % (e(sph1), e(sph2))
                         if sph1 and sph2 else ""))
        lines.append(text)
    text = ("- **Quantitative comparison** (with an experiment or another code): the "
            "defaults, Exact and Field Space, with the experiment's pixel size; the errors "
            "do not depend on the image size (section 2) but on the grid, to order %s "
            "(OPD, deflection, Laplacian; section 6): refine the data, not the image." % (
                "/".join("%.1f" % orders[m] for m in (OPD, SCH, SHA) if m in orders) or "?"))
    if big256:
        text += " 172³ points give a Laplacian error of %s (%s at 256²%s)." % (
            e(big256), t(big256), ", %s at 1024²" % t(big1024) if big1024 else "")
    if ipx1024 and i1024:
        text += (" Image Space only with its default stencil: one-pixel stencils give %s at "
                 "1024² (default stencil %s, Field Space %s)." % (e(ipx1024), e(i1024),
                                                                 e(s1024)))
    if ani_fs and ani_is:
        text += (" On the oblique view of the anisotropic Gaussian Image Space measured "
                 "%s against Field Space's %s for the Laplacian: where it matters, image "
                 "both ways and compare." % (e(ani_is), e(ani_fs)))
    lines.append(text)
    if one_block and s1024:
        lines.append("- **Multiblock data**: blocks that share faces are proven apart "
                     "(section 3b): the reference as 2 × 2 × 1 blocks takes %s and %s of "
                     "peak memory at 1024², as one block %s and %s%s (times within this "
                     "machine's drift of each other are the same)." % (
                         t(s1024), fmt_bytes(s1024["peak_growth"]), t(one_block),
                         fmt_bytes(one_block["peak_growth"]),
                         ", and with `OverlapRule` 'Count All' %s and %s" % (
                             t(count_all), fmt_bytes(count_all["peak_growth"]))
                         if count_all else ""))
    stds = sorted([r for r in peers if r["backend"] == "STDThread"], key=lambda r: r["lattice"])
    ref = reference_settings(filt)
    if stds and ref:
        fs = {q: get(pixels=256, mode=m) for q, m in (("opd", OPD), ("eps_s", SCH),
                                                      ("lap", SHA))}
        parts = []
        for p in stds:
            parts.append("L = %d: %s (OPD %.1e, eps_s %.1e, Laplacian %.1e)" % (
                p["lattice"], "%.2f s" % p["seconds_per_quantity"]["opd"],
                p["errors"]["opd"]["l2"], p["errors"]["eps_s"]["l2"], p["errors"]["lap"]["l2"]))
        lines.append("- **Against ResampleToImage + numpy** (section 5): the filter's defaults "
                     "at 256² take %s / %s / %s (OPD %s, eps_s %s, Laplacian %s); the peer: %s. "
                     "A coarse lattice is faster and less accurate; finer lattices cost more "
                     "than the filter and their derivatives get worse, not better (numpy "
                     "differences of a finer lattice see the kinks of the interpolant). Use "
                     "the filter for shadowgraphs; for an OPD or a deflection alone the "
                     "lattice with about 1.6 points per cell edge (L = %d here) is a fair "
                     "substitute (the table above)." % (
                         t(fs["opd"]), t(fs["eps_s"]), t(fs["lap"]), e(fs["opd"]),
                         e(fs["eps_s"]), e(fs["lap"]), "; ".join(parts),
                         min(stds, key=lambda r: abs(r["lattice"] - 1.6 * 80))["lattice"]))


def pareto_plots(args, store, filt, peers):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        say("# matplotlib is missing: no plots (apt install python3-matplotlib)")
        return []
    suffix = "_quick" if store.get("quick") else ""
    ref = [r for r in filt if r["object"] == "gauss" and r["grid"] == CURV and r["points"] == 80
           and not r.get("blocks") and not r.get("rule")]
    out = []
    for q, name in (("opd", "opd"), ("eps_s", "deflection"), ("lap", "laplacian")):
        fig, ax = plt.subplots(figsize=(10, 5.5))
        styles = [
            ("filter 256², exact, FS", lambda r: r["pixels"] == 256 and r["integration"] ==
             "Exact" and r["derivative"] == FS, "o", "C0"),
            ("filter 256², exact, IS", lambda r: r["pixels"] == 256 and r["integration"] ==
             "Exact" and r["derivative"] == IS and r.get("dscale") is None, "s", "C1"),
            ("filter 256², exact, IS, other stencil width", lambda r: r["pixels"] == 256 and
             r["integration"] == "Exact" and r["derivative"] == IS and
             r.get("dscale") is not None, "P", "C8"),
            ("filter 256², fixed step", lambda r: r["pixels"] == 256 and r["integration"] !=
             "Exact", "D", "C2"),
            ("filter 512²–2048², FS", lambda r: r["pixels"] > 256 and r["derivative"] == FS
             and r["integration"] == "Exact", "^", "C4"),
            ("filter 512²–2048², IS", lambda r: r["pixels"] > 256 and r["derivative"] == IS,
             "v", "C5"),
            ("filter 512²–2048², fixed step", lambda r: r["pixels"] > 256 and
             r["integration"] != "Exact", "d", "C6"),
        ]
        # (The linear interpolant's rows above; the quadratic one's apart.)
        styles = [(label, lambda r, keep=keep: keep(r) and r.get("interp", LINEAR) == LINEAR,
                   marker, colour) for label, keep, marker, colour in styles]
        styles.append(("filter 256², exact, FS, Interpolation 'Quadratic'", lambda r:
                       r.get("interp", LINEAR) == QUADRATIC, "h", "C9"))
        any_points = False
        for label, keep, marker, colour in styles:
            rs = [r for r in ref if keep(r) and quantity_of(r) == q and err_of(r, q)]
            if not rs:
                continue
            any_points = True
            ax.scatter([r["seconds"] for r in rs], [err_of(r, q) for r in rs], marker=marker,
                       color=colour, label=label, zorder=3)
            offsets = [(14, 12), (14, -16), (-14, 20), (-14, -24), (26, 28), (26, -32)]
            for k, r in enumerate(sorted(rs, key=lambda r: r["seconds"])):
                dx, dy = offsets[k % len(offsets)]
                ax.annotate(short_label(r), (r["seconds"], err_of(r, q)), fontsize=6,
                            xytext=(dx, dy), textcoords="offset points",
                            ha="left" if dx > 0 else "right", va="center",
                            arrowprops=dict(arrowstyle="-", lw=0.4, color="0.5"))
        for backend, marker, colour, label in (("STDThread", "*", "C3", "peer (2 threads)"),
                                                ("default", "x", "C7", "peer (1 thread)")):
            ps_ = sorted([r for r in peers if r["backend"] == backend],
                         key=lambda r: r["lattice"])
            if not ps_:
                continue
            any_points = True
            xs = [r["seconds_per_quantity"][q] for r in ps_]
            ys = [r["errors"][q]["l2"] for r in ps_]
            ax.plot(xs, ys, marker=marker, color=colour, label="ResampleToImage + numpy, " +
                    label, markersize=10, linestyle=":", zorder=3)
            for r, x, y in zip(ps_, xs, ys):
                ax.annotate("L=%d" % r["lattice"], (x, y), fontsize=7, xytext=(4, -9),
                            textcoords="offset points")
        if not any_points:
            plt.close(fig)
            continue
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time (s), %s" % store.get("machine", "").split(",")[0])
        ax.set_ylabel("relative L2 error of the %s" % QUANTITY_LABEL[q])
        ax.set_title("%s: 0.5M-cell curvilinear Gaussian (80³ points), view along −z"
                     % QUANTITY_LABEL[q])
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.tight_layout()
        path = os.path.join(args.out, "pareto_%s%s.png" % (name, suffix))
        fig.savefig(path, dpi=110)
        plt.close(fig)
        out.append((QUANTITY_LABEL[q], path))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(HERE, "results"),
                        help="folder for the JSON rows and the plots (Testing/Benchmarks/"
                             "results)")
    parser.add_argument("--md", default=None, help="Markdown file (Testing/Benchmarks/"
                        "speed_accuracy.md; --quick: <out>/speed_accuracy_quick.md)")
    parser.add_argument("--quick", action="store_true", help="the short design (~3 min)")
    parser.add_argument("--repeat", type=int, default=None,
                        help="runs per case, the best counts (3; --quick 2)")
    parser.add_argument("--repeat-budget", type=float, default=None,
                        help="no further runs once a case's runs took this many seconds "
                             "(20; --quick 3)")
    parser.add_argument("--quiet-wait", type=float, default=None,
                        help="seconds to wait for a quiet machine before each case (10; "
                             "--quick 0)")
    parser.add_argument("--timeout", type=int, default=900, help="seconds per case (900)")
    parser.add_argument("--pvbatch", default="pvbatch", help="pvbatch (pvbatch)")
    parser.add_argument("--resume", action="store_true",
                        help="keep the rows of the JSON whose cases are still in the design")
    parser.add_argument("--retry-loaded", type=float, default=None,
                        help="with --resume: measure again the rows whose best run had more "
                             "than this many cores of other load, keeping the quieter one (as "
                             "quiet: the faster)")
    parser.add_argument("--group", default=None,
                        help="measure only the cases of this group (cells, pixels, methods, "
                             "blocks, objects, interpolation, peer)")
    parser.add_argument("--only", default=None,
                        help="measure only the cases whose key contains one of these "
                             "comma-separated substrings")
    parser.add_argument("--tables-only", action="store_true",
                        help="rebuild the Markdown and the plots from the JSON")
    parser.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    # pvbatch passes its own options through; keep only ours.
    args, _ = parser.parse_known_args()
    if args.repeat is None:
        args.repeat = 2 if args.quick else 3
    if args.repeat_budget is None:
        args.repeat_budget = 3.0 if args.quick else 20.0
    if args.quiet_wait is None:
        args.quiet_wait = 0.0 if args.quick else 10.0
    args.out = os.path.abspath(args.out)
    if args.worker:
        worker(args)
    else:
        driver(args)


if __name__ == "__main__":
    main()
