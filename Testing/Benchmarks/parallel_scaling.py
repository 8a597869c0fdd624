"""Strong scaling of the imaging filter under MPI: wall time, bytes communicated and load
balance of each parallel strategy on the 0.5M-cell curvilinear phantom (80^3 points,
Gaussian, 4 face-sharing blocks, warp 8%), view along -z, image fitted to the bounds.

One command for the whole table (plain pvbatch; it launches the mpirun runs itself):

    PV_PLUGIN_CONFIG_FILE=<build>/lib/paraview-plugins/flowimaging.plugins.xml \
        pvbatch Testing/Benchmarks/parallel_scaling.py --driver --aligned --calibrate \
        [--points 80] [--pixels 1024] [--repeat 2] [--configs 1x1,2x1,1x2]

(about 5.5 minutes on an idle 2-core machine). --aligned adds 2-rank region-partition rows
with the image turned by 90 degrees, so that the cut runs along the blocks' split;
--calibrate adds a serial row at pixels/4, which separates the per-cell set-up cost from
the per-pixel cost. The driver waits for an idle machine before each row. It measures the
row again (--retries) when other processes used more than --max-other-load cores during
it, and reports that load per row. Afterwards it prints the constants of the scaling
model (parallel_scaling.md).

One measurement run (every rank runs the script; rank 0 prints):

    VTK_SMP_BACKEND_IN_USE=STDThread VTK_SMP_MAX_THREADS=1 \
    PV_PLUGIN_CONFIG_FILE=... mpirun --allow-run-as-root --oversubscribe --bind-to none \
        -np 2 pvbatch --sym Testing/Benchmarks/parallel_scaling.py \
        [--strategies "Region Partition,Sum Composite"] [--modes Shadowgraph]

Threads: the filter's threads are vtkSMPTools'. ParaView 5.11 as packaged by Debian
defaults to the Sequential backend (one thread) even though STDThread is built in, so
every run here sets VTK_SMP_BACKEND_IN_USE=STDThread and VTK_SMP_MAX_THREADS; each run
checks that the filter saw that many threads (NumberOfThreadRegions = 8 x threads) and
stops otherwise. --bind-to none: Open MPI otherwise pins a rank to one core (even with
-np 1), so the 1 rank x 2 threads reference would run both threads on one core.

Timing: barrier, UpdatePipeline of a fresh filter (the phantom is generated beforehand),
then the largest wall time and the largest process CPU time (all threads) over the ranks;
best of --repeat. With one thread per rank the CPU time is the wall time the rank would
take on a core of its own (MPI waits spin), and other processes disturb it far less.
Peak RSS: getrusage of rank 0, for the whole process (the driver starts one process per
row, so it is that row's peak). A benchmark, not a test: it asserts nothing about speed.
"""
import argparse
import json
import os
import re
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ALL_STRATEGIES = ["Auto", "Region Partition", "Sum Composite"]
MODES = ["Optical Path Difference", "Shadowgraph"]
# Quantities integrated per ray (field-space derivatives): OPD; shadowgraph OPD + Laplacian.
QUANTITIES = {"Optical Path Difference": 1, "Shadowgraph": 2, "Schlieren": 3,
              "Interferogram": 1}
SHORT = {"Optical Path Difference": "OPD", "Shadowgraph": "shadowgraph"}


def say(text):
    out = sys.__stdout__ or sys.stdout
    out.write(text + "\n")
    out.flush()


def record_doubles(nq):
    """Doubles in one region-partition cell record of a hexahedron with point data:
    kind, vertex count, 8 x 3 coordinates, 8 x nq values."""
    return 2 + 8 * 3 + 8 * nq


# ---------------------------------------------------------------------------------------
# Worker: one mpirun job, every rank runs this.
# ---------------------------------------------------------------------------------------
def worker(args):
    import paraview.simple as ps
    from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkSMPTools
    from vtkmodules.vtkParallelCore import vtkCommunicator, vtkMultiProcessController

    sys.path.insert(0, os.path.join(HERE, "..", "Python"))
    import flowimaging_testing as ft

    ft.load_plugin()
    import flowimaging  # the plugin's module, importable once it is loaded
    rank, size = flowimaging.rank_and_size()
    controller = vtkMultiProcessController.GetGlobalController()

    def reduce_max(value):
        if size == 1:
            return value
        a, b = vtkDoubleArray(), vtkDoubleArray()
        a.InsertNextValue(value)
        controller.AllReduce(a, b, vtkCommunicator.MAX_OP)
        return b.GetValue(0)

    threads = vtkSMPTools.GetEstimatedNumberOfThreads()
    backend = vtkSMPTools.GetBackend()
    wanted = os.environ.get("VTK_SMP_MAX_THREADS")
    if rank == 0:
        say("# rank 0 of %d: vtkSMPTools backend %s, %d thread(s) (VTK_SMP_MAX_THREADS=%s)"
            % (size, backend, threads, wanted))
    if wanted and int(wanted) != threads:
        say("# rank %d: VTK_SMP_MAX_THREADS=%s did not take effect (%d threads)"
            % (rank, wanted, threads))
        sys.exit(2)

    strategies = [s.strip() for s in args.strategies.split(",")] if args.strategies \
        else (ALL_STRATEGIES if size > 1 else ["Auto"])
    modes = [m.strip() for m in args.modes.split(",")] if args.modes else MODES

    phantom = ps.FlowImagingPhantom(ObjectType="Gaussian", GridType="Curvilinear Multiblock",
                                    Dimensions=[args.points] * 3, BlockDivisions=[2, 2, 1],
                                    WarpAmplitude=0.08, Amplitude=0.5, BackgroundDensity=1.0,
                                    Center=[0.1, -0.05, 0.02], Width=0.3)
    phantom.UpdatePipeline()
    local_cells = phantom.GetClientSideObject().GetOutputDataObject(0).GetNumberOfCells()

    rows = []
    for strategy in strategies:
        for mode in modes:
            times, cpu_times = [], []
            field = {}
            for _ in range(args.repeat):
                # DensityArray explicit: paraview.simple takes array defaults from the
                # active source. A fresh proxy per repeat: nothing cached.
                f = ps.ComputationalFlowImaging(Input=phantom,
                                                DensityArray=["POINTS", "Density"],
                                                OpticalMode=mode, ReferenceDensity=1.0,
                                                ParallelStrategy=strategy,
                                                ViewDirection=[0, 0, -1],
                                                ViewUp=args.view_up,
                                                Resolution=[args.pixels] * 2)
                controller.Barrier()
                start, cpu_start = time.perf_counter(), time.process_time()
                f.UpdatePipeline()
                elapsed = time.perf_counter() - start
                cpu = time.process_time() - cpu_start
                times.append(reduce_max(elapsed))
                cpu_times.append(reduce_max(cpu))
                out = f.GetClientSideObject().GetOutputDataObject(0)
                field = flowimaging.field_data(out)
                pixels_here = out.GetNumberOfPoints()
                ps.Delete(f)
                del f
            if rank == 0 and pixels_here != args.pixels ** 2:
                say("# rank 0 holds %d pixels, expected %d" % (pixels_here, args.pixels ** 2))
            regions = int(field.get("NumberOfThreadRegions", 0))
            if regions != 8 * threads:
                say("# rank %d: the filter used %d thread regions, expected 8 x %d threads"
                    % (rank, regions, threads))
                sys.exit(2)
            rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
            rss_max = reduce_max(rss)
            work = field.get("WorkPerRank", [])
            work = work if isinstance(work, list) else [work]
            row = dict(ranks=size, threads=threads, requested=strategy,
                       strategy=field.get("ParallelStrategy"), mode=mode,
                       derivatives=field.get("DerivativeMethod"), seconds=min(times),
                       times=times, cpu_seconds=min(cpu_times), cpu_times=cpu_times,
                       bytes=field.get("BytesCommunicated"),
                       balance=field.get("LoadBalance"), work=work,
                       cells_used=field.get("NumberOfCellsUsed"),
                       cells_rank0=local_cells, rss_rank0_mib=rss, rss_max_mib=rss_max,
                       points=args.points, pixels=args.pixels, view_up=args.view_up)
            rows.append(row)
    if rank == 0:
        if args.json:
            for row in rows:
                say("ROW " + json.dumps(row))
        else:
            print_table(rows, "this run only")
    controller.Barrier()


# ---------------------------------------------------------------------------------------
# Table
# ---------------------------------------------------------------------------------------
def human_bytes(b):
    if b is None:
        return "?"
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= scale:
            return "%.1f %s" % (b / scale, unit)
    return "%d B" % b


def print_table(rows, baseline_note):
    """Markdown rows. Wall speed-ups against the 1-rank row of the same mode and the same
    threads per rank, and against 1 rank x 1 thread ('-' where not measured). CPU: the
    process CPU time (all threads) of the busiest rank during the filter; with one thread
    per rank on otherwise idle cores it equals the wall time (MPI waits spin), and it is
    far less disturbed by other processes than the wall time, so the CPU speed-up (one
    thread per rank only) is the dedicated-core estimate."""
    base, base_cpu = {}, {}
    for r in rows:
        if r["ranks"] == 1:
            base[(r["mode"], r["threads"])] = r["seconds"]
            if r["threads"] == 1:
                base_cpu[r["mode"]] = r["cpu_seconds"]

    def ratio(table, key, seconds):
        return "%.2f" % (table[key] / seconds) if key in table else "-"

    say("")
    say("| ranks | threads/rank | strategy | mode | filter wall (s) | wall speed-up vs 1 rank,"
        " same threads | wall vs 1 rank x 1 thread | CPU, busiest rank (s) | CPU speed-up"
        " (1 thread/rank) | bytes communicated | load balance | peak RSS rank 0 (MiB) |"
        " other load (cores) |")
    say("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        strategy = r["strategy"] or "?"
        if r["requested"] != strategy:
            strategy += " (%s)" % r["requested"]
        if r["ranks"] == 1:
            strategy += ", serial path"
        other = r.get("other_cores")
        say("| %d | %d | %s | %s | %.2f | %s | %s | %.2f | %s | %s | %.3f | %.0f | %s |" % (
            r["ranks"], r["threads"], strategy, SHORT.get(r["mode"], r["mode"]), r["seconds"],
            ratio(base, (r["mode"], r["threads"]), r["seconds"]),
            ratio(base, (r["mode"], 1), r["seconds"]), r["cpu_seconds"],
            ratio(base_cpu, r["mode"], r["cpu_seconds"]) if r["threads"] == 1 else "-",
            human_bytes(r["bytes"]), r["balance"] or 0.0, r["rss_rank0_mib"],
            "-" if other is None else "%.2f" % other))
    say("")
    say("Best of %d. Wall (CPU) of every repeat, s: %s" % (
        len(rows[0]["times"]) if rows else 0,
        "; ".join("%dx%d %s %s: %s" % (
            r["ranks"], r["threads"], SHORT.get(r["mode"], r["mode"]), r["requested"],
            ", ".join("%.2f (%.2f)" % tc for tc in zip(r["times"], r["cpu_times"])))
            for r in rows)))
    if baseline_note:
        say("(speed-ups: %s; other load: CPU that processes outside the run used during it,"
            " from /proc/stat less the run's own CPU time)" % baseline_note)


def print_constants(rows, calibration=()):
    """Constants for the scaling model, from the measured rows."""
    say("")
    say("Derived constants (measured):")
    say("")
    say("| mode | nq | cells integrated | work units (footprint px + 12 per cell) |"
        " mean footprint (px) | 1x1 CPU per cell (us) | 1x1 CPU per work unit (ns) |"
        " record bytes per cell | image bytes (nx ny nq 8) |")
    say("|---|---|---|---|---|---|---|---|---|")
    for mode in MODES:
        serial = [r for r in rows if r["mode"] == mode and r["ranks"] == 1 and r["threads"] == 1]
        if not serial:
            continue
        r = serial[0]
        nq = QUANTITIES[mode]
        cells = r["cells_used"] or 0
        work = sum(r["work"])
        image = r["pixels"] ** 2 * nq * 8
        say("| %s | %d | %d | %.4g | %.1f | %.1f | %.1f | %d | %s |" % (
            SHORT[mode], nq, cells, work, work / cells - 12.0 if cells else 0,
            1e6 * r["cpu_seconds"] / cells if cells else 0,
            1e9 * r["cpu_seconds"] / work if work else 0,
            8 * record_doubles(nq), human_bytes(image)))
    serial = [r for r in list(rows) + list(calibration) if r["ranks"] == 1 and
              r["threads"] == 1 and r["mode"] == "Optical Path Difference"]
    if len(serial) >= 2 and len(calibration):
        # t = cells (alpha + beta footprint) from two image sizes: alpha per cell (set-up,
        # extraction, ...), beta per footprint pixel (CPU times: less disturbed).
        say("")
        say("| 1x1 OPD | cells | mean footprint (px) | CPU (s) | CPU per cell (us) |")
        say("|---|---|---|---|---|")
        points = []
        for r in sorted(serial, key=lambda r: r["pixels"]):
            cells = r["cells_used"]
            area = sum(r["work"]) / cells - 12.0
            points.append((area, r["cpu_seconds"] / cells))
            say("| %d^2 | %d | %.1f | %.2f | %.2f |" % (r["pixels"], cells, area,
                                                       r["cpu_seconds"], 1e6 * points[-1][1]))
        (a0, t0), (a1, t1) = points[0], points[-1]
        beta = (t1 - t0) / (a1 - a0)
        alpha = t0 - beta * a0
        say("")
        say("Fit t/cell = alpha + beta footprint: alpha = %.2f us per cell, beta = %.1f ns per "
            "footprint pixel (alpha / beta = %.0f pixels)" % (1e6 * alpha, 1e9 * beta,
                                                               alpha / beta))
    moved = [r for r in rows if r["ranks"] > 1 and r["strategy"] == "Region Partition"]
    if moved:
        say("")
        say("| region partition run | bytes | of which image reduce ((P-1) nx ny nq 8) |"
            " cell records | cells sent | of all cells |")
        say("|---|---|---|---|---|---|")
        for r in moved:
            nq = QUANTITIES[r["mode"]]
            image = (r["ranks"] - 1) * r["pixels"] ** 2 * nq * 8
            records = r["bytes"] - image
            sent = records / (8 * record_doubles(nq))
            say("| %dx%d %s, view up %s | %s | %s | %s | %.0f | %.1f%% |" % (
                r["ranks"], r["threads"], SHORT[r["mode"]], r["view_up"],
                human_bytes(r["bytes"]), human_bytes(image), human_bytes(records), sent,
                100.0 * sent / r["cells_used"] if r["cells_used"] else 0))


# ---------------------------------------------------------------------------------------
# Driver: plain pvbatch; launches one mpirun job per row and merges the tables.
# ---------------------------------------------------------------------------------------
def cpu_jiffies():
    """(busy, total) jiffies of the whole machine (/proc/stat; steal counts as busy)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + v[4]
    return sum(v[:8]) - idle, sum(v[:8])


def wait_quiet(args):
    """Wait (at most --quiet-wait s) until the machine is idle: other sessions' tests
    running on the same cores would otherwise enter the timings."""
    hz = os.sysconf("SC_CLK_TCK")
    deadline = time.time() + args.quiet_wait
    while True:
        b0, _ = cpu_jiffies()
        time.sleep(2.0)
        b1, _ = cpu_jiffies()
        cores = (b1 - b0) / hz / 2.0
        if cores <= args.max_other_load or time.time() > deadline:
            return cores


def run_job(args, env, mpirun, ranks, threads, strategy, mode, view_up, pixels):
    """One mpirun job; its rows, each with other_cores: the CPU (in cores, averaged over
    the job) that processes other than this job's used meanwhile."""
    env["VTK_SMP_MAX_THREADS"] = str(threads)
    command = mpirun + ["-np", str(ranks), "-x", "VTK_SMP_BACKEND_IN_USE",
                        "-x", "VTK_SMP_MAX_THREADS", "-x", "PV_PLUGIN_CONFIG_FILE",
                        args.pvbatch, "--sym", os.path.abspath(__file__), "--json",
                        "--points", str(args.points), "--pixels", str(pixels),
                        "--repeat", str(args.repeat), "--strategies", strategy,
                        "--modes", mode,
                        "--view-up=" + ",".join("%g" % v for v in view_up)]
    idle_wait = wait_quiet(args)
    say("# %dx%d %s %s (view up %s, %d^2) ..." % (ranks, threads, strategy, mode, view_up,
                                                   pixels))
    hz = os.sysconf("SC_CLK_TCK")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    busy0, _ = cpu_jiffies()
    t0 = time.perf_counter()
    try:
        done = subprocess.run(command, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, universal_newlines=True,
                              timeout=args.timeout)
    except subprocess.TimeoutExpired:
        say("# TIMEOUT after %d s (hang?): %s" % (args.timeout, " ".join(command)))
        return None
    wall = time.perf_counter() - t0
    busy1, _ = cpu_jiffies()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    mine = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    other = max(0.0, ((busy1 - busy0) / hz - mine) / wall)
    found = [json.loads(line[4:]) for line in done.stdout.splitlines()
             if line.startswith("ROW ")]
    if done.returncode != 0 or not found:
        say("# FAILED (rc %d): %s\n%s" % (done.returncode, " ".join(command),
                                         done.stdout[-3000:]))
        return None
    for line in done.stdout.splitlines():
        if line.startswith("#"):
            say("  " + line)
    for row in found:
        row["other_cores"] = other
        row["idle_before"] = idle_wait
    return found


def driver(args):
    plugins = os.environ.get("PV_PLUGIN_CONFIG_FILE") or os.path.normpath(
        os.path.join(HERE, "..", "..", "build", "lib", "paraview-plugins",
                     "flowimaging.plugins.xml"))
    env = {k: v for k, v in os.environ.items()
           if not re.match(r"^(OMPI_|PMIX_|ORTE_|OPAL_|PMI_|HYDRA_)", k)}
    env["PV_PLUGIN_CONFIG_FILE"] = plugins
    env["VTK_SMP_BACKEND_IN_USE"] = "STDThread"
    mpirun = [args.mpirun] + (["--allow-run-as-root"] if os.geteuid() == 0 else []) + \
        ["--oversubscribe", "--bind-to", "none"]
    configs = []
    for c in args.configs.split(","):
        ranks, threads = (int(x) for x in c.lower().split("x"))
        configs.append((ranks, threads))
    modes = [m.strip() for m in args.modes.split(",")] if args.modes else MODES
    jobs = []
    for ranks, threads in configs:
        strategies = [s.strip() for s in args.strategies.split(",")] if args.strategies \
            else (ALL_STRATEGIES if ranks > 1 else ["Auto"])
        for strategy in strategies:
            for mode in modes:
                jobs.append((ranks, threads, strategy, mode, args.view_up, args.pixels))
    if args.aligned:
        # The same 2-rank region partition with the image turned by 90 degrees (screen s
        # axis = +y): its cut then runs along the blocks' split (rank 0 holds y < 0, and
        # region 0 is the low-s half), so only the cells straddling the cut move.
        for mode in modes:
            jobs.append((2, 1, "Region Partition", mode, [-1.0, 0.0, 0.0], args.pixels))
    if args.calibrate:
        # Serial OPD at a quarter of the pixels: with the full-size row it separates the
        # per-cell set-up cost from the per-pixel cost.
        jobs.append((1, 1, "Auto", "Optical Path Difference", args.view_up,
                     max(1, args.pixels // 4)))
    rows = []
    started = time.perf_counter()
    load_before = os.getloadavg()
    for ranks, threads, strategy, mode, view_up, pixels in jobs:
        best = None
        for attempt in range(args.retries + 1):
            row = run_job(args, env, mpirun, ranks, threads, strategy, mode, view_up, pixels)
            if row is not None and (best is None or
                                    row[0]["other_cores"] < best[0]["other_cores"]):
                best = row
            if row is None or row[0]["other_cores"] <= args.max_other_load:
                break
            if attempt < args.retries:
                say("  # other processes used %.2f cores meanwhile: measured again"
                    % row[0]["other_cores"])
        rows.extend(best or [])
    say("\nStrong scaling: %d^3 points (Curvilinear Multiblock, 4 blocks), %d^2 pixels, "
        "best of %d; %d CPU cores (os.cpu_count), %.0f s in all; load average (1 min) "
        "%.2f before, %.2f after (other processes on the machine disturb the timings)"
        % (args.points, args.pixels, args.repeat, os.cpu_count(),
           time.perf_counter() - started, load_before[0], os.getloadavg()[0]))
    main_rows = [r for r in rows if r["view_up"] == args.view_up and r["pixels"] == args.pixels]
    print_table(main_rows, "against the 1-rank row of the same mode")
    extra = [r for r in rows if r["view_up"] != args.view_up]
    calibration = [r for r in rows if r["pixels"] != args.pixels]
    if extra:
        say("\nImage turned 90 degrees (view up (-1, 0, 0)): the region cut along the "
            "blocks' split")
        print_table(extra + [r for r in main_rows if r["ranks"] == 1 and r["threads"] == 1],
                    None)
    print_constants(main_rows + extra, calibration)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--points", type=int, default=80, help="points per axis (80)")
    parser.add_argument("--pixels", type=int, default=1024, help="pixels per axis (1024)")
    parser.add_argument("--repeat", type=int, default=2, help="runs per row; best kept (2)")
    parser.add_argument("--strategies", default="",
                        help="comma list (default: Auto, Region Partition, Sum Composite on "
                             "several ranks, Auto on one)")
    parser.add_argument("--modes", default="",
                        help="comma list (default: Optical Path Difference,Shadowgraph)")
    parser.add_argument("--view-up", default="0,1,0",
                        type=lambda s: [float(v) for v in s.split(",")],
                        help="view up (0,1,0); the view direction is -z")
    parser.add_argument("--json", action="store_true", help="worker: print rows as JSON")
    parser.add_argument("--driver", action="store_true",
                        help="launch the mpirun runs and print the merged table")
    parser.add_argument("--configs", default="1x1,2x1,1x2",
                        help="driver: ranks x threads per rank (1x1,2x1,1x2)")
    parser.add_argument("--aligned", action="store_true",
                        help="driver: add 2x1 region-partition runs with the image turned by "
                             "90 degrees (view up -x: the cut along the blocks' split)")
    parser.add_argument("--calibrate", action="store_true",
                        help="driver: add a 1x1 OPD run at pixels/4 (set-up vs per-pixel cost)")
    parser.add_argument("--mpirun", default="mpirun", help="driver: mpirun (mpirun)")
    parser.add_argument("--pvbatch", default="pvbatch", help="driver: pvbatch (pvbatch)")
    parser.add_argument("--retries", type=int, default=1,
                        help="driver: measure a row again when other processes loaded the "
                             "machine meanwhile (1)")
    parser.add_argument("--max-other-load", type=float, default=0.15,
                        help="driver: CPU cores other processes may use during a row (0.15)")
    parser.add_argument("--quiet-wait", type=int, default=30,
                        help="driver: seconds to wait for an idle machine before a row (120)")
    parser.add_argument("--timeout", type=int, default=300,
                        help="driver: seconds per mpirun job before it counts as hung (300)")
    # pvbatch passes its own options through; keep only ours.
    args, _ = parser.parse_known_args()
    if args.driver:
        driver(args)
    else:
        worker(args)


if __name__ == "__main__":
    main()
