"""The raster-speed goal table of the imaging filter: seven rows, each a goal in seconds (or
in bytes), measured in one run, optionally before and after a change.

    PV_PLUGIN_CONFIG_FILE=build/lib/paraview-plugins/flowimaging.plugins.xml \
        pvbatch Testing/Benchmarks/raster_speed.py [--baseline-plugins OLD.plugins.xml] [--quick]

Writes the page Testing/Benchmarks/raster_speed.md (--quick: <out>/raster_speed_quick.md)
and the measured rows to <out>/raster_speed.json (--quick: raster_speed_quick.json; --out
defaults to Testing/Benchmarks/results). It prints the page too. A benchmark, not a test:
it asserts nothing, it says which goals are met. --tables-only rebuilds the page from the
JSON; --only KEY[,KEY] measures only those rows (the JSON keeps the other rows of an earlier
run of the same kind, and the page says which rows came from another commit).

The reference data is speed_accuracy.py's: the Gaussian (A 0.5, sigma 0.3, centre (0.1,
-0.05, 0.02), background density 1) on the Curvilinear Multiblock phantom, 80 points per
axis, 2 x 2 x 1 blocks, warp 0.08; view along -z (up y), image 1.6 x 1.6 about the origin,
ReferenceDensity 1, K = 2.26e-4, the default settings otherwise (Exact, Field Space,
Supersampling 1). The rows (goal):
- sha1024: shadowgraph at 1024^2 (1.0 s);
- modes256: OPD, schlieren and shadowgraph at 256^2, one filter after the other in the same
  process, each timed on its own; the row's time is their sum (0.25 s);
- thumb64: OPD, schlieren, shadowgraph and interferogram at 64^2; the row's time is the
  slowest (0.08 s);
- crop512: OPD at 512^2 of a 0.25 x 0.25 image (1/64 of the object's [-1, 1]^2) centred on
  the Gaussian (0.1 s);
- image172: the same Gaussian on the 'Image Data' phantom, 172 points per axis (5.0M
  cells), shadowgraph at 1024^2 (3.0 s);
- fin1200: the blunt fin of Testing/Data read as Testing/Demo/blunt_fin_demo.py reads it
  (PLOT3DReader, Density, ReferenceDensity 1, K = 2.26e-7, view -z, up y, the image fitted
  to the bounds), OPD at 1200 x 1200 (0.4 s);
- memory: the peak resident growth of sha1024 against 2 x its input bytes + its image bytes
  (pixels x 8 bytes x the output image's point-data arrays).
--quick (a test of the script, not of the goals): 40 points per axis, sha1024 at 256^2,
image172 at 96 points, the fin at 600^2, one run each, peer lattices 32 and 64.

Every row runs in a fresh pvbatch process (this script with --worker), so that its peak
memory is its own, with speed_accuracy.py's measuring: VTK_SMP_BACKEND_IN_USE=STDThread on
all cores (unless VTK_SMP_MAX_THREADS caps them), a warm-up on a tiny phantom, the input
built beforehand and not re-executed, wall time of alg.Modified(); alg.Update() best of
--repeat runs (fewer once --repeat-budget seconds are spent), the other processes' load
during each run (/proc/stat minus this process's CPU time), the peak resident set growth
(VmHWM reset through /proc/self/clear_refs, minus VmRSS then) during the first run, and a
wait of up to --quiet-wait seconds for a quiet machine before each process. Every image
is also timed at 8 x 8 pixels (the same image size), best of --repeat: the fixed cost,
printed as "set-up", and "per-pixel" = time - set-up. For the lattice rows the per-pixel
part is also given in ns per ray-cell pair: (pixel centres inside the data's projected
bounds) x (points - 1), the cells a ray along a grid axis crosses (on the warped grid an
estimate).

In the same run, next to the filter's 256^2 OPD of modes256: speed_accuracy.py's peer
(ResampleToImage onto L^3 points over the data bounds, then numpy) at L = 64, 128, 256 on
the reference data, with its time and its OPD relative L2 error against the closed form
(the filter's error is computed the same way).

--baseline-plugins OLD.plugins.xml: every row is also measured under another build's
plugin list (the worker started with PV_PLUGIN_CONFIG_FILE=OLD), before the current build
(the PV_PLUGIN_CONFIG_FILE this script was started with) row by row, and the table gives
before | after | speed-up. The peer does not use the plugin and runs once. --baseline-label
TEXT says on the page what that build is (for example "commit 9460ec9, built in a second
tree": `git worktree add ../old 9460ec9`, then configure and build it there); the page
writes the older plugin list's path as OLD.plugins.xml.

Before the rows the script measures the machine: cores, cpu MHz (/proc/cpuinfo), AVX-512
or AVX2 in its flags, a numpy STREAM triad a = b + 3.0 c on 2^25 doubles (best of 5, 3 x 8
n bytes; numpy runs it on one thread in two passes, so the figure is a lower bound), and
from them the double-precision peak cores x GHz x 16 flops per cycle (two 256-bit FMA
pipes: 4 doubles x 2 flops x 2, as on this AMD EPYC; 4 without AVX2) and, for sha1024,
the time the kernel's arithmetic and its image traffic would need at those peaks.
"""
import argparse
import datetime
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import speed_accuracy as sa  # noqa: E402

INT = "Interferogram"
MODE_LABEL = dict(sa.MODE_LABEL, **{INT: "interferogram"})
FIN_K = 2.26e-7
SETUP_PIXELS = 8
# The kernel's work per ray-cell pair, counted by instrumenting it on the 80^3 curvilinear
# reference grid: face crossings and chords (integrated segments) per pair.
CROSSINGS, CHORDS = 4.8, 3.8
FULL = dict(points=80, big=172, sha=1024, fin=1200, lattices=[64, 128, 256])
QUICK = dict(points=40, big=96, sha=256, fin=600, lattices=[32, 64])
ROW_KEYS = ["sha1024", "modes256", "thumb64", "crop512", "image172", "fin1200", "memory"]


def shot(mode, pixels, size=1.6, center=(0.0, 0.0, 0.0)):
    """One image: the mode, n x n pixels, an n x n image of size x size about center (None:
    the filter's default, fitted to the input's bounds)."""
    return dict(mode=mode, pixels=pixels, size=size,
                center=None if center is None else list(center))


def design(quick):
    """The measured rows (the memory row is derived from sha1024)."""
    z = QUICK if quick else FULL
    ref = dict(source="phantom", object="gauss", grid=sa.CURV, points=z["points"])
    big = dict(ref, grid=sa.IMG, points=z["big"])
    fin = dict(source="fin")
    return [
        dict(key="sha1024", goal=1.0, combine="sum", input=ref, shots=[shot(sa.SHA, z["sha"])]),
        dict(key="modes256", goal=0.25, combine="sum", input=ref,
             shots=[shot(m, 256) for m in (sa.OPD, sa.SCH, sa.SHA)]),
        dict(key="thumb64", goal=0.08, combine="max", input=ref,
             shots=[shot(m, 64) for m in (sa.OPD, sa.SCH, sa.SHA, INT)]),
        dict(key="crop512", goal=0.1, combine="sum", input=ref,
             shots=[shot(sa.OPD, 512, 0.25, sa.CENTER)]),
        dict(key="image172", goal=3.0, combine="sum", input=big, shots=[shot(sa.SHA, 1024)]),
        dict(key="fin1200", goal=0.4, combine="sum", input=fin,
             shots=[shot(sa.OPD, z["fin"], None, None)]),
    ]


def describe(row):
    """A short label of a row's case."""
    inp = row["input"]
    if inp["source"] == "fin":
        data = "blunt fin"
    else:
        data = "%s %d³" % (sa.GRID_LABEL[inp["grid"]], inp["points"])
    if "after" in row:
        data += " (%.2g cells, %s)" % (row["after"]["cells"],
                                       sa.fmt_bytes(row["after"]["input_bytes"]))
    images = ", ".join("%s %d²%s" % (MODE_LABEL[s["mode"]], s["pixels"],
                                     " of %g × %g" % (s["size"], s["size"])
                                     if s["size"] not in (None, 1.6) else "")
                       for s in row["shots"])
    return "%s: %s" % (data, images)


# ---------------------------------------------------------------------------------------
# Worker: one row in this (fresh) process
# ---------------------------------------------------------------------------------------
def build_input(ps, ft, inp):
    if inp["source"] == "fin":
        reader = ps.PLOT3DReader(FileName=os.path.join(ft.DATA, "bluntfinxyz.bin"),
                                 QFileName=[os.path.join(ft.DATA, "bluntfinq.bin")])
        reader.UpdatePipeline()
        return reader
    return sa.make_phantom(ps, inp)


def rays_inside(ft, image, bounds):
    """Pixel centres of the image whose ray passes through the input's bounding box (the
    box projected onto the image plane)."""
    import numpy as np
    f = image.field
    _, u, v = ft.view_basis(f["ViewDirection"], f["ViewUp"])
    corners = np.array([[x, y, z] for x in bounds[0:2] for y in bounds[2:4]
                        for z in bounds[4:6]]) - np.asarray(f["ImageCenter"])
    s, t = corners @ u, corners @ v
    inside = ((image.S >= s.min()) & (image.S <= s.max()) &
              (image.T >= t.min()) & (image.T <= t.max()))
    return int(inside.sum())


def image_errors(ft, image):
    """Relative L2 and max errors of the image's quantities against the closed forms of the
    reference view (image about the origin)."""
    expected = sa.closed_forms(ft, image, dict(object="gauss"))
    got = dict(opd=image["OpticalPathDifference"])
    if "Deflection" in image.arrays:
        got["eps_s"] = image["Deflection"][..., 0]
    if "LaplacianOPD" in image.arrays:
        got["lap"] = image["LaplacianOPD"]
    return {q: sa.errors(a, expected[q]) for q, a in got.items()}


def best_of(runs):
    sw = min((r[0] for r in runs), key=lambda w: w.wall)
    return dict(seconds=sw.wall, cpu_seconds=sw.cpu, other_load=sw.other_load,
                times=[r[0].wall for r in runs], other_loads=[r[0].other_load for r in runs])


def measure(args, ps, ft, source, inp, common, s):
    """Time one image (peak memory of its first run), then the same at 8 x 8 pixels."""
    props = dict(common, OpticalMode=s["mode"], Resolution=[s["pixels"]] * 2)
    if s["size"] is not None:
        props.update(ImageSize=[s["size"]] * 2, UseInputCenter=0, ImageCenter=s["center"])
    f = ps.ComputationalFlowImaging(Input=source, **props)
    f.UpdateVTKObjects()
    alg = f.GetClientSideObject()
    peak = []

    def execute():
        alg.Modified()
        alg.Update()
        if not peak:
            peak.append(sa.proc_status("VmHWM") - rss_before)

    rss_before = sa.proc_status("VmRSS")
    out = dict(s, peak_reset=sa.reset_peak(), rss_before=rss_before)
    out.update(best_of(sa.timed_runs(execute, args.repeat, args.repeat_budget)))
    out["peak_growth"] = peak[0]
    image = ft.Image(f)
    pd = image.data.GetPointData()
    out["arrays"] = {pd.GetArrayName(i): pd.GetArray(i).GetNumberOfComponents()
                     for i in range(pd.GetNumberOfArrays())}
    out["image_bytes"] = s["pixels"] ** 2 * 8 * len(out["arrays"])
    out["rays_inside"] = rays_inside(ft, image, source.GetDataInformation().GetBounds())
    if inp["source"] == "phantom":
        out["pairs"] = out["rays_inside"] * (inp["points"] - 1)
        if s["center"] == [0.0, 0.0, 0.0]:
            out["errors"] = image_errors(ft, image)
    out["threads"] = int(image.field.get("NumberOfThreadRegions", 0)) // 8
    out["cells_used"] = image.field.get("NumberOfCellsUsed")
    del image
    f.Resolution = [SETUP_PIXELS] * 2
    f.UpdateVTKObjects()
    setup = best_of(sa.timed_runs(execute, args.repeat, args.repeat_budget))
    out.update({"setup_" + k: v for k, v in setup.items()})
    ps.Delete(f)
    return out


def worker_row(args, spec, ps, ft):
    inp = spec["input"]
    source = build_input(ps, ft, inp)
    data = source.GetClientSideObject().GetOutputDataObject(0)
    common = dict(DensityArray=["POINTS", "Density"], ReferenceDensity=1.0,
                  GladstoneDaleConstant=FIN_K if inp["source"] == "fin" else sa.K,
                  ViewDirection=sa.DOWN["direction"], ViewUp=sa.DOWN["up"])
    for mode in sorted(set(s["mode"] for s in spec["shots"])):
        sa.warm_up(ps, dict(common, OpticalMode=mode, Resolution=[SETUP_PIXELS] * 2),
                   lambda src, p: ps.ComputationalFlowImaging(Input=src, **p))
    shots = [measure(args, ps, ft, source, inp, common, s) for s in spec["shots"]]
    return dict(input_bytes=data.GetActualMemorySize() * 1024, cells=data.GetNumberOfCells(),
                shots=shots)


def worker(args):
    import paraview.simple as ps
    sys.path.insert(0, os.path.join(HERE, "..", "Python"))
    import flowimaging_testing as ft
    ft.load_plugin()
    spec = json.loads(args.worker)
    if spec.get("kind") == "peer":
        result = sa.worker_peer(args, spec, ps, ft)
    else:
        result = worker_row(args, spec, ps, ft)
    sa.say("RESULT " + json.dumps(result))


# ---------------------------------------------------------------------------------------
# Driver
# ---------------------------------------------------------------------------------------
def run_worker(args, spec, plugins):
    """Run one row (or peer lattice) in a fresh pvbatch under the plugin list `plugins`;
    (result, None) or (None, what went wrong)."""
    if args.quiet_wait > 0:
        sa.wait_quiet(args.quiet_wait)
    env = sa.clean_env("STDThread")
    env["PV_PLUGIN_CONFIG_FILE"] = plugins
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [args.pvbatch, os.path.abspath(__file__), "--worker", json.dumps(spec), "--repeat",
         str(args.repeat), "--repeat-budget", str(args.repeat_budget)],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
    try:
        text = proc.communicate(timeout=args.timeout)[0]
    except subprocess.TimeoutExpired:
        proc.kill()
        text = proc.communicate()[0] + "\n(killed after %d s)" % args.timeout
    found = [ln[len("RESULT "):] for ln in text.splitlines() if ln.startswith("RESULT ")]
    if not found:
        return None, "rc %s: %s" % (proc.returncode, " | ".join(text.splitlines()[-8:]))
    result = json.loads(found[-1])
    result["process_seconds"] = time.perf_counter() - t0
    return result, None


def cpu_facts():
    """Cores, mean cpu MHz and the vector extensions listed by /proc/cpuinfo."""
    mhz, flags = [], set()
    with open("/proc/cpuinfo") as f:
        for line in f:
            name, _, value = line.partition(":")
            if name.strip() == "cpu MHz":
                mhz.append(float(value))
            elif name.strip() == "flags":
                flags |= set(value.split()) & {"avx512f", "avx2", "fma"}
    return dict(cores=os.cpu_count() or 1, mhz=sum(mhz) / len(mhz) if mhz else 0.0,
                avx512f="avx512f" in flags, avx2="avx2" in flags, fma="fma" in flags)


def triad_bandwidth(n=2 ** 25, repeat=5):
    """numpy STREAM triad a = b + 3.0 c: best of `repeat`, counted as 3 x 8 n bytes."""
    import numpy as np
    b, c = np.random.rand(n), np.random.rand(n)
    a = np.empty(n)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        np.multiply(c, 3.0, out=a)
        np.add(a, b, out=a)
        best = min(best, time.perf_counter() - t0)
    return 3 * 8 * n / best


def machine_facts():
    facts = cpu_facts()
    facts["flops_per_cycle"] = 16 if (facts["avx512f"] or facts["avx2"]) else 4
    facts["peak_flops"] = facts["cores"] * facts["mhz"] * 1e6 * facts["flops_per_cycle"]
    facts["triad_bytes_per_s"] = triad_bandwidth()
    facts["description"] = sa.machine_description()
    return facts


def git_commit():
    def git(*words):
        return subprocess.run(["git", "-C", ROOT] + list(words), stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL, universal_newlines=True)
    head = git("rev-parse", "--short", "HEAD").stdout.strip() or "?"
    dirty = git("diff", "--quiet", "HEAD", "--").returncode != 0
    return head + (" + uncommitted changes" if dirty else "")


def shown_path(path):
    path = os.path.abspath(path)
    return os.path.relpath(path, ROOT) if path.startswith(ROOT + os.sep) else path


def baseline_name(path):
    """The older build's plugin list as the page and the JSON name it: relative to the
    repository when inside it, else OLD.plugins.xml (what it is goes in --baseline-label)."""
    shown = shown_path(path)
    return "OLD.plugins.xml" if os.path.isabs(shown) else shown


def command_line(args, current):
    words = ["PV_PLUGIN_CONFIG_FILE=%s" % shown_path(current), "pvbatch",
             "Testing/Benchmarks/raster_speed.py"]
    argv = sys.argv[1:]
    for i, a in enumerate(argv):
        if i > 0 and argv[i - 1] == "--baseline-plugins":
            words.append(baseline_name(a))
        elif i > 0 and argv[i - 1] == "--baseline-label":
            words.append(json.dumps(a))
        else:
            words.append(shown_path(a) if os.path.sep in a and os.path.exists(a) else a)
    return " ".join(words)


def driver(args):
    os.makedirs(args.out, exist_ok=True)
    suffix = "_quick" if args.quick else ""
    json_path = os.path.join(args.out, "raster_speed%s.json" % suffix)
    md_path = os.path.join(args.out, "raster_speed_quick.md") if args.quick \
        else os.path.join(HERE, "raster_speed.md")
    if args.tables_only:
        with open(json_path) as f:
            report(json.load(f), md_path)
        return
    current = sa.clean_env("STDThread")["PV_PLUGIN_CONFIG_FILE"]
    baseline = os.path.abspath(args.baseline_plugins) if args.baseline_plugins else None
    only = set(args.only.split(",")) if args.only else set(ROW_KEYS)
    unknown = only - set(ROW_KEYS)
    if unknown:
        sys.exit("--only: no row %s (rows: %s)" % (", ".join(sorted(unknown)),
                                                     ", ".join(ROW_KEYS)))
    if "memory" in only:
        only.add("sha1024")
    commit = git_commit()
    store = dict(title="raster speed", quick=args.quick, rows={}, peer=[], failures=[],
                 command=command_line(args, current), plugins=shown_path(current),
                 baseline_plugins=baseline and baseline_name(baseline), commit=commit,
                 baseline_label=args.baseline_label,
                 repeat=args.repeat, date=datetime.datetime.now().isoformat(timespec="seconds"))
    if args.only and os.path.exists(json_path):
        with open(json_path) as f:
            old = json.load(f)
        if (old.get("baseline_plugins"), old.get("baseline_label")) == \
                (store["baseline_plugins"], store["baseline_label"]):
            store["rows"] = {k: v for k, v in old.get("rows", {}).items() if k not in only}
            store["peer"] = [] if "modes256" in only else old.get("peer", [])
    store["machine"] = machine_facts()
    m = store["machine"]
    sa.say("# %s\n# %d cores at %.0f MHz, %s: peak %.1f GFLOP/s (double), triad %.1f GB/s"
           % (m["description"], m["cores"], m["mhz"], "AVX-512" if m["avx512f"] else
              "AVX2" if m["avx2"] else "no AVX2", m["peak_flops"] / 1e9,
              m["triad_bytes_per_s"] / 1e9))
    t_start = time.perf_counter()
    for row in design(args.quick):
        if row["key"] not in only:
            continue
        entry = dict(row, measured=store["date"], commit=commit)
        spec = dict(key=row["key"], input=row["input"], shots=row["shots"])
        for label, plugins in ([("before", baseline)] if baseline else []) + \
                [("after", current)]:
            result, failure = run_worker(args, spec, plugins)
            if result is None:
                store["failures"].append(dict(key=row["key"], build=label, message=failure))
                sa.say("# FAILED %s (%s): %s" % (row["key"], label, failure))
                continue
            entry[label] = result
            sa.say("[%5.0f s] %-9s %-6s %7.3f s  set-up %.3f s  peak +%s  other %.2f" % (
                time.perf_counter() - t_start, row["key"], label, *summary(entry, label)))
        store["rows"][row["key"]] = entry
        if row["key"] == "modes256":
            for lattice in (QUICK if args.quick else FULL)["lattices"]:
                case = dict(sa.peer_case(["peer"], lattice), points=row["input"]["points"])
                result, failure = run_worker(args, case, current)
                if result is None:
                    store["failures"].append(dict(key="peer L=%d" % lattice, build="after",
                                                  message=failure))
                    sa.say("# FAILED peer L=%d: %s" % (lattice, failure))
                    continue
                store["peer"].append(dict(case, **result))
                sa.say("[%5.0f s] peer L=%-3d OPD %.3f s, rel. L2 %.2e" % (
                    time.perf_counter() - t_start, lattice,
                    result["seconds_per_quantity"]["opd"], result["errors"]["opd"]["l2"]))
        with open(json_path, "w") as f:
            json.dump(store, f, indent=1)
    store["elapsed"] = time.perf_counter() - t_start
    with open(json_path, "w") as f:
        json.dump(store, f, indent=1)
    report(store, md_path)


# ---------------------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------------------
def counted(entry, label):
    """The images a row's time counts: all of them (sum) or the slowest (max)."""
    shots = entry[label]["shots"]
    if entry["combine"] == "max":
        return [max(shots, key=lambda s: s["seconds"])]
    return shots


def summary(entry, label):
    """(time, set-up, peak growth text, other load) of a row under one build."""
    shots = counted(entry, label)
    every = entry[label]["shots"]
    return (sum(s["seconds"] for s in shots), sum(s["setup_seconds"] for s in shots),
            sa.fmt_bytes(max(s["peak_growth"] for s in every)),
            max(s["other_load"] for s in every))


def per_pixel_ns(entry, label):
    """ns per ray-cell pair of the per-pixel part (lattice rows), else None."""
    shots = counted(entry, label)
    pairs = sum(s.get("pairs") or 0 for s in shots)
    if not pairs:
        return None
    return 1e9 * sum(s["seconds"] - s["setup_seconds"] for s in shots) / pairs


def memory_limit(entry, label):
    """(peak growth, 2 x input bytes + image bytes) of sha1024 under one build."""
    r = entry[label]
    s = r["shots"][0]
    return s["peak_growth"], 2 * r["input_bytes"] + s["image_bytes"]


def both(entry, fmt, value, baseline):
    """'before → after' of a value under both builds, or the current build's alone."""
    def one(label):
        if label not in entry:
            return "?"
        v = value(entry, label)
        return "" if v is None else fmt(v)
    return "%s → %s" % (one("before"), one("after")) if baseline else one("after")


def speed_up(before, after):
    return "%.2f×" % (before / after) if before and after else ""


def goal_table(store, lines):
    baseline = store.get("baseline_plugins")
    rows = store["rows"]
    head = ["row", "case", "goal", "before", "after", "speed-up", "set-up", "per-pixel",
            "ns per ray–cell pair", "peak growth", "other load"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    secs = "%.3f s".__mod__
    for key in ROW_KEYS:
        if key == "memory":
            continue
        e = rows.get(key)
        if e is None or "after" not in e:
            lines.append("| %s | | | | not measured |%s" % (key, " |" * (len(head) - 5)))
            continue
        t = {b: summary(e, b)[0] for b in ("before", "after") if b in e}
        lines.append("| " + " | ".join([
            key, describe(e), "%.2f s" % e["goal"],
            secs(t["before"]) if "before" in t else "–", "**%.3f s**" % t["after"],
            speed_up(t.get("before"), t["after"]),
            both(e, secs, lambda r, b: summary(r, b)[1], baseline),
            both(e, secs, lambda r, b: summary(r, b)[0] - summary(r, b)[1], baseline),
            both(e, "%.1f".__mod__, per_pixel_ns, baseline),
            both(e, str, lambda r, b: summary(r, b)[2], baseline),
            both(e, "%.2f".__mod__, lambda r, b: summary(r, b)[3], baseline)]) + " |")
    e = rows.get("sha1024")
    if e and "after" in e:
        got = {b: memory_limit(e, b) for b in ("before", "after") if b in e}
        lines.append("| memory | peak growth of sha1024 | ≤ 2 × input + image = %s | %s | "
                     "**%s** | %s | | | | | |" % (
                         sa.fmt_bytes(got["after"][1]),
                         sa.fmt_bytes(got["before"][0]) if "before" in got else "–",
                         sa.fmt_bytes(got["after"][0]),
                         speed_up(got.get("before", (None,))[0], got["after"][0])))
    else:
        lines.append("| memory | | | | not measured |%s" % (" |" * (len(head) - 5)))


def goal_notes(store, lines):
    """One line per row: the goal met or not, computed from the rows."""
    rows = store["rows"]
    for key in ROW_KEYS:
        e = rows.get("sha1024" if key == "memory" else key)
        if e is None or "after" not in e:
            lines.append("- %s: not measured." % key)
            continue
        if key == "memory":
            growth, limit = memory_limit(e, "after")
            lines.append("- memory: peak growth %s %s 2 × input %s + image %s = %s: %s." % (
                sa.fmt_bytes(growth), "≤" if growth <= limit else ">",
                sa.fmt_bytes(e["after"]["input_bytes"]),
                sa.fmt_bytes(e["after"]["shots"][0]["image_bytes"]), sa.fmt_bytes(limit),
                "**met**" if growth <= limit else "**not met** (%.2f× the limit)"
                % (growth / limit)))
            continue
        t = summary(e, "after")[0]
        text = "- %s: %.3f s against %.2f s: %s" % (
            key, t, e["goal"], "**met**" if t <= e["goal"] else "**not met** (%.2f× the "
            "goal)" % (t / e["goal"]))
        if len(e["shots"]) > 1:
            text += "; %s" % ", ".join("%s %.3f s (set-up %.3f s)" % (
                MODE_LABEL[s["mode"]], s["seconds"], s["setup_seconds"])
                for s in e["after"]["shots"])
            if e["combine"] == "max":
                text += ", the slowest counts"
        if "before" in e:
            tb = summary(e, "before")[0]
            text += "; before %.3f s (%s)" % (tb, "met" if tb <= e["goal"] else "not met")
        lines.append(text + ".")


def peer_table(store, lines):
    e = store["rows"].get("modes256")
    opd = None
    if e and "after" in e:
        opd = [s for s in e["after"]["shots"] if s["mode"] == sa.OPD][0]
    if opd is None and not store.get("peer"):
        lines.append("Not measured (the peer runs with the row modes256).")
        return
    lines += ["| route | time (s) | OPD rel. L2 | OPD max err / max | time / filter's |",
              "|---|---|---|---|---|"]
    if opd:
        lines.append("| the filter, OPD 256² | **%.3f** | %.2e | %.2e | 1 |" % (
            opd["seconds"], opd["errors"]["opd"]["l2"], opd["errors"]["opd"]["max"]))
    for p in sorted(store.get("peer", []), key=lambda r: r["lattice"]):
        t, err = p["seconds_per_quantity"]["opd"], p["errors"]["opd"]
        lines.append("| ResampleToImage L = %d (%s, %d threads) + numpy | %.3f | %.2e | %.2e "
                     "| %s |" % (p["lattice"], p["smp_backend"], p["threads"], t, err["l2"],
                                 err["max"], "%.1f" % (t / opd["seconds"]) if opd else ""))


def roofline(store, lines):
    m = store["machine"]
    vector = "AVX-512" if m["avx512f"] else "AVX2" if m["avx2"] else "neither AVX2 nor AVX-512"
    lines.append("- Machine: %d cores at %.0f MHz, /proc/cpuinfo lists %s. Double-precision "
                 "peak = cores × GHz × %d flops per cycle = **%.1f GFLOP/s** (assumed: two "
                 "256-bit FMA pipes per core, 4 doubles × 2 flops × 2, as on this AMD EPYC, "
                 "which runs AVX-512 on 256-bit units; 4 flops per cycle without AVX2)." % (
                     m["cores"], m["mhz"], vector, m["flops_per_cycle"],
                     m["peak_flops"] / 1e9))
    lines.append("- Memory bandwidth: numpy STREAM triad a = b + 3.0 c on 2^25 doubles, best "
                 "of 5, 3 × 8 n bytes: **%.1f GB/s** (one thread, in two passes: a lower "
                 "bound)." % (m["triad_bytes_per_s"] / 1e9))
    e = store["rows"].get("sha1024")
    if not e or "after" not in e:
        lines.append("- sha1024 not measured: no bounds.")
        return
    nq = 2
    flops = CROSSINGS * 2 * (1 + nq) + CHORDS * (3 + 2 * nq)
    traffic = CHORDS * 2 * 8 * nq
    lines.append("- The kernel per ray–cell pair with nq quantities (nq = 2 for the "
                 "shadowgraph: OPD and Laplacian): %.1f face crossings × 2(1 + nq) + %.1f "
                 "chords × (3 + 2 nq) = %.1f flops, and %.1f chords × 2 × 8 nq = %.1f bytes "
                 "of image read and write. The counts %.1f and %.1f were measured by "
                 "instrumenting the kernel on the 80³ curvilinear reference grid." % (
                     CROSSINGS, CHORDS, flops, CHORDS, traffic, CROSSINGS, CHORDS))
    for label in ("before", "after"):
        if label not in e:
            continue
        s = e[label]["shots"][0]
        pairs, work = s["pairs"], s["seconds"] - s["setup_seconds"]
        t_flops = pairs * flops / m["peak_flops"]
        t_bytes = pairs * traffic / m["triad_bytes_per_s"]
        lines.append("- sha1024%s: %.3g ray–cell pairs; arithmetic bound %.4f s, memory "
                     "bound %.4f s; the measured per-pixel part, %.3f s, is %.1f× the "
                     "arithmetic bound and %.1f× the memory bound." % (
                         " (%s)" % label if "before" in e else "", pairs, t_flops, t_bytes,
                         work, work / t_flops, work / t_bytes))


def report(store, md_path):
    lines = ["# Raster speed: the goal table", "",
             "Measured by `Testing/Benchmarks/raster_speed.py` (its docstring says what it "
             "runs and how), with:", "", "```sh", store["command"], "```", ""]
    m = store["machine"]
    lines.append("Machine: %s. Commit %s, %s, %s%s." % (
        m["description"], store["commit"], store["date"],
        "%.0f s of measuring" % store["elapsed"] if "elapsed" in store else "interrupted",
        "; before: %s" % (store.get("baseline_label") or
                          "the build of `%s`" % store["baseline_plugins"])
        if store.get("baseline_plugins") else ""))
    older = sorted(k for k, e in store["rows"].items() if e.get("measured") != store["date"])
    if older:
        lines.append("Rows from an earlier run: %s." % ", ".join(
            "%s (%s, %s)" % (k, store["rows"][k]["commit"], store["rows"][k]["measured"])
            for k in older))
    if store.get("quick"):
        lines.append("**--quick**: smaller cases than the goals are set for (40 points per "
                     "axis, sha1024 at 256², image172 at 96 points, the fin at 600²); the "
                     "notes compare them with the goals all the same.")
    threads = sorted(set(s.get("threads") for e in store["rows"].values()
                         for b in ("before", "after") if b in e for s in e[b]["shots"]))
    lines += ["", "## The goals", ""]
    goal_table(store, lines)
    lines += ["", "Time: wall time of the filter alone (the input built beforehand), best "
              "of up to %d run(s), on %s thread(s), each row in a fresh process. Set-up: the "
              "same images at 8 × 8 pixels (the fixed cost); per-pixel = time − set-up. "
              "modes256 sums its three images, thumb64 counts its slowest. ns per ray–cell "
              "pair: the per-pixel part over (pixel centres inside the data's projected "
              "bounds) × (points − 1), the cells a ray along a grid axis crosses; on the "
              "warped curvilinear grid that is an estimate; none for the fin. Peak growth: "
              "the process's peak resident set during the first run minus its resident set "
              "before it (the largest of a row's images). Other load: cores used by other "
              "processes during the best run." % (
                  store["repeat"], ", ".join(str(t) for t in threads))]
    lines += ["", "Goals met (after):", ""]
    goal_notes(store, lines)
    lines += ["", "## Against ResampleToImage + numpy (modes256's OPD, the reference data, "
              "256²)", "",
              "speed_accuracy.py's peer: ResampleToImage onto L³ points over the data "
              "bounds, the OPD by the trapezoid rule along z, bilinear onto the filter's "
              "pixel centres; errors against the closed form at the pixel centres.", ""]
    peer_table(store, lines)
    lines += ["", "## How far from the machine's bounds", ""]
    roofline(store, lines)
    if store.get("failures"):
        lines += ["", "## Failed", ""]
        lines += ["- %s (%s): %s" % (f["key"], f["build"], f["message"][:300])
                  for f in store["failures"]]
    text = "\n".join(lines) + "\n"
    with open(md_path, "w") as f:
        f.write(text)
    sa.say(text)
    sa.say("# wrote %s" % md_path)


# Options whose default depends on --quick: flag, type, (full, quick), what it is.
TUNED = [("--repeat", int, (3, 1), "runs per image, the best counts"),
         ("--repeat-budget", float, (20.0, 3.0),
          "no further runs once an image's runs took this many seconds"),
         ("--quiet-wait", float, (10.0, 0.0),
          "seconds to wait for a quiet machine before each process")]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(HERE, "results"),
                        help="folder for the JSON (Testing/Benchmarks/results)")
    parser.add_argument("--quick", action="store_true",
                        help="smaller cases, one run each (a test of the script)")
    for flag, kind, (full, quick), text in TUNED:
        parser.add_argument(flag, type=kind, default=None,
                            help="%s (%g; --quick %g)" % (text, full, quick))
    parser.add_argument("--baseline-label", default=None,
                        help="what the baseline build is, for the page (e.g. its commit)")
    parser.add_argument("--baseline-plugins", default=None,
                        help="another build's flowimaging.plugins.xml: every row also runs "
                             "under it (before | after | speed-up)")
    parser.add_argument("--only", default=None,
                        help="comma-separated rows to measure (%s)" % ",".join(ROW_KEYS))
    parser.add_argument("--tables-only", action="store_true",
                        help="rebuild the page from the JSON")
    parser.add_argument("--timeout", type=int, default=900, help="seconds per process (900)")
    parser.add_argument("--pvbatch", default="pvbatch", help="pvbatch (pvbatch)")
    parser.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    args = parser.parse_known_args()[0]  # pvbatch passes its own options through
    for flag, _, defaults, _ in TUNED:
        name = flag[2:].replace("-", "_")
        if getattr(args, name) is None:
            setattr(args, name, defaults[1] if args.quick else defaults[0])
    args.out = os.path.abspath(args.out)
    (worker if args.worker else driver)(args)


if __name__ == "__main__":
    main()
