"""The command-line batch tool Plugin/flowimaging_render.py, run as users run it: as a
pvbatch subprocess (and once under mpirun --sym).

    pvbatch test_batch_tool.py [--tool PATH] [--plugin PATH] [--mpiexec PATH]

1. --help exits 0 and names every option (the parser's and the list below); the tool's
   table of the filter's defaults (what --help shows) equals the loaded filter's defaults.
2. A bad option, a missing input file and a missing --plugin exit non-zero with a clear
   message and no traceback.
3. The bundled blunt fin (PLOT3D, --plot3d-q) for 2 modes x 2 views with --png8 --png16
   --vti: every file is there; the PNGs have the image's size, the right pixel type and
   are not constant; the 8-bit grey levels follow the documented mapping; the 16-bit PNG
   inverted with its .json sidecar (value = offset + scale * pixel) gives the .vti's
   Intensity to within one quantisation step; the .vti is inline binary and reads back
   with its arrays and field data (OpticalMode, ViewDirection, DensityArray, ...); it
   equals the same filter run in this process to 1e-12.
4. The same run under `mpirun -np 2 pvbatch --sym`: the same files, written once (rank 0),
   .vti arrays equal to the serial ones to 1e-12, PNG grey levels equal.
5. A time series (.pvd + inline-binary .vti, a Gaussian blob moving along x): one output
   per time step with the step's index, images that differ and follow the blob, the
   TimeValue in each .vti, a .pvd of the outputs that ParaView reads back with the times;
   --times with a list renders just those steps.
6. The plugin found through --plugin without PV_PLUGIN_CONFIG_FILE, and beside an installed
   copy of the tool (<prefix>/share/flowimaging -> <prefix>/lib/paraview-plugins).

Environment: FLOWIMAGING_DATA (blunt fin), PV_PLUGIN_CONFIG_FILE (how the tool and this
test find the plugin), FLOWIMAGING_TEST_OUTPUT (where the files go: batch_tool/).
"""
import argparse
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLImageDataWriter

import flowimaging_testing as ft

T_START = time.perf_counter()
HERE = os.path.dirname(os.path.abspath(__file__))

parser = argparse.ArgumentParser()
parser.add_argument("--tool", default=os.path.join(HERE, "..", "..", "Plugin",
                                                   "flowimaging_render.py"))
parser.add_argument("--plugin", default=os.path.join(
    os.path.dirname(os.environ.get("PV_PLUGIN_CONFIG_FILE", ".")), "FlowImaging",
    "FlowImaging.so"))
parser.add_argument("--mpiexec", default=shutil.which("mpiexec") or shutil.which("mpirun"))
opts = parser.parse_args()
TOOL = os.path.abspath(opts.tool)


def find_pvbatch():
    """The pvbatch running this test (so that the tool runs under the same ParaView),
    else the one on PATH."""
    try:
        exe = os.readlink("/proc/self/exe")
        if os.path.basename(exe).startswith("pvbatch"):
            return exe
    except OSError:
        pass
    return shutil.which("pvbatch")


PVBATCH = find_pvbatch()
for what, path in (("tool", TOOL), ("pvbatch", PVBATCH), ("plugin", opts.plugin)):
    if not path or not os.path.isfile(path):
        ft.say("FAIL %s not found (%r)" % (what, path))
        sys.exit(1)
ft.say("tool %s, pvbatch %s" % (TOOL, PVBATCH))

OUT = os.path.join(os.environ.get("FLOWIMAGING_TEST_OUTPUT") or tempfile.mkdtemp(),
                   "batch_tool")
shutil.rmtree(OUT, ignore_errors=True)
os.makedirs(OUT)


def child_env(drop_plugin_config=False):
    """This process's environment without its Open MPI singleton variables (OMPI_*,
    PMIX_*): a child pvbatch or mpiexec that inherits them fails or joins our job."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_"))}
    if drop_plugin_config:
        env.pop("PV_PLUGIN_CONFIG_FILE", None)
    return env


def run_tool(args, mpi=0, timeout=120, **env_opts):
    """Run the tool; (exit status, stdout, stderr, seconds)."""
    cmd = [PVBATCH, TOOL] + list(args)
    if mpi:
        cmd = [opts.mpiexec, "--allow-run-as-root", "--oversubscribe", "-np", str(mpi),
               PVBATCH, "--sym", TOOL] + list(args)
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           env=child_env(**env_opts), timeout=timeout, cwd=OUT,
                           universal_newlines=True)
    except subprocess.TimeoutExpired as e:
        return -1, e.stdout or "", "timed out after %d s" % timeout, time.perf_counter() - t0
    return p.returncode, p.stdout, p.stderr, time.perf_counter() - t0


def tail(text, n=1200):
    # The test's output is matched for tracebacks (ctest FAIL_REGULAR_EXPRESSION): show
    # a child's messages only when something failed, and then the failure is real.
    return text[-n:]


def last_line(text):
    lines = text.strip().splitlines()
    return lines[-1][:300] if lines else ""


def no_traceback(name, rc, out, err):
    ft.check("Traceback" not in out + err and "Segmentation" not in out + err,
             "%s: no traceback or crash (rc %d)" % (name, rc))


def read_vti(path):
    r = vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    img = vtkImageData()
    img.ShallowCopy(r.GetOutput())
    return img


def arrays_of(img):
    nx, ny, _ = img.GetDimensions()
    pd = img.GetPointData()
    out = {}
    for i in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(i)
        v = vtk_to_numpy(a).astype(float)
        out[a.GetName()] = v.reshape((ny, nx) if a.GetNumberOfComponents() == 1 else
                                     (ny, nx, a.GetNumberOfComponents()))
    return out


def rel_max(a, b):
    scale = float(np.abs(b).max()) or 1.0
    return float(np.abs(a - b).max()) / scale


# --------------------------------------------------------------------------------------
# 1. --help, and the defaults it shows against the filter's

spec = importlib.util.spec_from_file_location("flowimaging_render_tool", TOOL)
tool = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tool)
DOCUMENTED_OPTIONS = ["--mode", "--view", "--up", "--resolution", "--output-dir", "--array",
                      "--reference-density", "--k", "--wavelength", "--fringe-tilt",
                      "--knife-edge-angle", "--scale", "--screen-distance", "--supersampling",
                      "--derivative-method", "--parallel-strategy", "--png8", "--png16", "--vti",
                      "--times", "--plot3d-q", "--plugin"]
parser_options = [s for a in tool.build_parser()._actions for s in a.option_strings
                  if s.startswith("--")]
rc, out, err, secs = run_tool(["--help"])
ft.say("--help: %.1f s" % secs)
ft.check(rc == 0, "--help exits 0 (rc %d) %s" % (rc, tail(err) if rc else ""))
missing = [o for o in sorted(set(DOCUMENTED_OPTIONS + parser_options)) if o not in out]
ft.check(not missing, "--help names every option (%d); missing %s"
         % (len(set(DOCUMENTED_OPTIONS + parser_options)), missing))
for word in ("m^3/kg", "rad", "degrees", "default", "16-bit", "value = offset + scale * pixel",
             "mpirun", "_16bit.json", "INPUT"):
    ft.check(word in out, "--help mentions %r" % word)
no_traceback("--help", rc, out, err)

ft.load_plugin()
import flowimaging  # noqa: E402  (the plugin's module, importable once it is loaded)

phantom = ps.FlowImagingPhantom()
probe = ps.ComputationalFlowImaging(Input=phantom)
wrong = {}
for name, value in tool.FILTER_DEFAULTS.items():
    actual = probe.GetPropertyValue(name)
    if isinstance(value, list):
        same = list(actual) == value
    elif isinstance(value, float):
        same = abs(float(actual) - value) <= 1e-12 * max(abs(value), 1e-300)
    else:
        same = actual == value
    if not same:
        wrong[name] = (value, actual)
ft.check(not wrong, "the tool's table of filter defaults (%d) equals the filter's: %s"
         % (len(tool.FILTER_DEFAULTS), wrong))
ps.Delete(probe)
ps.Delete(phantom)

# --------------------------------------------------------------------------------------
# 2. bad command lines

XYZ = os.path.join(ft.DATA, "bluntfinxyz.bin")
Q = os.path.join(ft.DATA, "bluntfinq.bin")
rc, out, err, _ = run_tool([XYZ, "--plot3d-q", Q, "--bogus-option"])
ft.check(rc != 0 and "unrecognized arguments: --bogus-option" in err,
         "a bad option exits non-zero (rc %d) naming it: %s" % (rc, last_line(err)))
no_traceback("bad option", rc, out, err)
rc, out, err, _ = run_tool([os.path.join(OUT, "no_such_file.vti")])
ft.check(rc != 0 and "input file not found" in err and "no_such_file.vti" in err,
         "a missing input exits non-zero (rc %d) naming it: %s" % (rc, last_line(err)))
no_traceback("missing input", rc, out, err)
rc, out, err, _ = run_tool([XYZ, "--plot3d-q", Q, "--view", "+w"])
ft.check(rc != 0 and "+w" in err, "a bad view exits non-zero (rc %d): %s"
         % (rc, last_line(err)))
rc, out, err, _ = run_tool([XYZ, "--plot3d-q", Q, "--plugin", os.path.join(OUT, "none.so"),
                            "--output-dir", os.path.join(OUT, "noplugin")],
                           drop_plugin_config=True)
ft.check(rc != 0 and "none.so" in err and "no such file" in err,
         "a missing --plugin exits non-zero (rc %d): %s" % (rc, last_line(err)))
no_traceback("missing plugin", rc, out, err)

# --------------------------------------------------------------------------------------
# 3. the blunt fin: 2 modes x 2 views, every kind of file

NX, NY = 120, 60
MODES = {"schlieren": ("Schlieren", "Deflection"), "shadowgraph": ("Shadowgraph", "LaplacianOPD")}
VIEWS = {"-z": ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
         "0.6,-0.5,-0.62": ([0.6, -0.5, -0.62], [0.0, 1.0, 0.0])}
FIN_ARGS = [XYZ, "--plot3d-q", Q, "--reference-density", "1", "--mode"] + list(MODES) + \
    ["--view"] + list(VIEWS) + ["--resolution", str(NX), str(NY), "--png8", "--png16", "--vti"]
serial_dir = os.path.join(OUT, "serial")
rc, out, err, secs = run_tool(FIN_ARGS + ["--output-dir", serial_dir])
ft.say("blunt fin, 2 modes x 2 views, serial: %.1f s" % secs)
ft.check(rc == 0, "serial run exits 0 (rc %d) %s" % (rc, tail(err) if rc else ""))
no_traceback("serial run", rc, out, err)

reader = ps.PLOT3DReader(FileName=XYZ, QFileName=[Q])
reference = {}
for mode, (optical, extra) in MODES.items():
    for view, (direction, up) in VIEWS.items():
        base = os.path.join(serial_dir, "bluntfinxyz_%s_%s" % (mode, view))
        tag = "%s %s" % (mode, view)
        files = [base + s for s in (".png", "_16bit.png", "_16bit.json", ".vti")]
        absent = [f for f in files if not os.path.isfile(f)]
        ft.check(not absent, "%s: all four files written (missing %s)" % (tag, absent))
        if absent:
            continue
        img = read_vti(base + ".vti")
        arrays, field = arrays_of(img), flowimaging.field_data(img)
        with open(base + ".vti", "rb") as f:
            head = f.read()
        ft.check(b"AppendedData" not in head and b'format="binary"' in head,
                 "%s: .vti is inline binary" % tag)
        ft.check(tuple(img.GetDimensions()) == (NX, NY, 1), "%s: .vti is %d x %d x 1 (%s)"
                 % (tag, NX, NY, img.GetDimensions()))
        ft.check({"Intensity", "OpticalPathDifference", extra} <= set(arrays),
                 "%s: .vti arrays %s" % (tag, sorted(arrays)))
        d = np.asarray(direction) / np.linalg.norm(direction)
        ft.check(field.get("OpticalMode") == optical
                 and np.allclose(field.get("ViewDirection", [0, 0, 0]), d, atol=1e-12)
                 and field.get("DensityArray") == "Density (points)"
                 and field.get("ReferenceDensity") == 1.0
                 and field.get("NumberOfRays") == NX * NY,
                 "%s: .vti field data intact (%d arrays: OpticalMode %r, ViewDirection %s, "
                 "DensityArray %r)" % (tag, len(field), field.get("OpticalMode"),
                                       field.get("ViewDirection"), field.get("DensityArray")))
        value = arrays["Intensity"]

        # the 8-bit PNG: size, type, not constant, the documented symmetric grey scale
        kind, grey = ft.read_png(base + ".png")
        ft.check(grey.shape == (NY, NX) and kind == "unsigned char",
                 "%s: 8-bit grey PNG %s %s" % (tag, grey.shape, kind))
        ft.check(grey.std() > 1.0 and len(np.unique(grey)) > 16,
                 "%s: 8-bit PNG not constant (%d levels, std %.1f)"
                 % (tag, len(np.unique(grey)), grey.std()))
        shown = ft.expected_display_range(value, optical)
        ft.check(np.all(np.isfinite(value)) and field.get("DisplayRange") == shown,
                 "%s: .vti DisplayRange %s = +- the 99.5th percentile of |Intensity| %s"
                 % (tag, field.get("DisplayRange"), shown))
        s = shown[1]
        expected = np.floor(255.0 * (0.5 + 0.5 * np.clip(value / s, -1, 1)) + 0.5)
        ft.check(np.abs(grey - expected).max() <= 1 and np.all(grey[value == 0.0] == 128),
                 "%s: 8-bit grey = mid grey + value / 99.5th pct of |value| (max diff %d, "
                 "0 -> 128)" % (tag, np.abs(grey - expected).max()))

        # the 16-bit PNG and its sidecar
        kind, pixels = ft.read_png(base + "_16bit.png")
        ft.check(pixels.shape == (NY, NX) and kind == "unsigned short",
                 "%s: 16-bit grey PNG %s %s" % (tag, pixels.shape, kind))
        # (the range is [min, max]: a few strong pixels can leave few levels elsewhere)
        ft.check(len(np.unique(pixels)) > 16, "%s: 16-bit PNG not constant (%d levels)"
                 % (tag, len(np.unique(pixels))))
        with open(base + "_16bit.json") as f:
            side = json.load(f)
        step = side["scale"]
        inverted = side["offset"] + step * pixels.astype(float)
        err16 = float(np.abs(inverted - value).max())
        ft.check(step > 0 and abs(step - (value.max() - value.min()) / 65535) <= 1e-12 * step
                 and err16 <= step,
                 "%s: 16-bit PNG inverted with the sidecar = .vti Intensity to %.3g <= one "
                 "step %.3g" % (tag, err16, step))
        ft.check(side.get("field_data", {}).get("OpticalMode") == optical
                 and side["field_data"].get("NumberOfRays") == NX * NY
                 and side.get("dimensions") == [NX, NY] and side.get("view") == view,
                 "%s: sidecar has the geometry and the field data" % tag)

        # the tool's image = the filter's in this process (properties passed right)
        f = ps.ComputationalFlowImaging(Input=reader, DensityArray=["POINTS", "Density"],
                                        OpticalMode=optical, ReferenceDensity=1.0,
                                        ViewDirection=direction, ViewUp=up,
                                        Resolution=[NX, NY])
        f.UpdatePipeline()
        here = arrays_of(f.GetClientSideObject().GetOutputDataObject(0))
        ps.Delete(f)
        diff = max(rel_max(arrays[k], here[k]) for k in here)
        ft.check(set(here) == set(arrays) and diff <= 1e-12,
                 "%s: .vti = the filter run in this process (%.2g)" % (tag, diff))
        reference[(mode, view)] = (arrays, grey, pixels)
ps.Delete(reader)

# --------------------------------------------------------------------------------------
# 4. the same under mpirun -np 2 pvbatch --sym

if opts.mpiexec:
    mpi_dir = os.path.join(OUT, "mpi2")
    rc, out, err, secs = run_tool(FIN_ARGS + ["--output-dir", mpi_dir], mpi=2, timeout=180)
    ft.say("blunt fin, 2 modes x 2 views, mpirun -np 2 --sym: %.1f s" % secs)
    ft.check(rc == 0, "MPI run exits 0 (rc %d) %s" % (rc, tail(err) if rc else ""))
    no_traceback("MPI run", rc, out, err)
    names = sorted(os.listdir(mpi_dir)) if os.path.isdir(mpi_dir) else []
    ft.check(names == sorted(os.listdir(serial_dir)),
             "MPI run wrote the same %d files as the serial one" % len(names))
    wrote = [line for line in out.splitlines() if line.startswith("wrote ")]
    ft.check(len(wrote) == len(names) == 16,
             "each file written once, by rank 0 (%d 'wrote' lines, %d files)"
             % (len(wrote), len(names)))
    for (mode, view), (arrays, grey, pixels) in reference.items():
        base = os.path.join(mpi_dir, "bluntfinxyz_%s_%s" % (mode, view))
        if not os.path.isfile(base + ".vti"):
            ft.check(False, "MPI %s %s: .vti written" % (mode, view))
            continue
        img = read_vti(base + ".vti")
        other = arrays_of(img)
        diff = max(rel_max(other[k], arrays[k]) for k in arrays) if \
            set(other) == set(arrays) else float("inf")
        ft.check(diff <= 1e-12 and flowimaging.field_data(img).get("NumberOfRanks") == 2,
                 "MPI %s %s: .vti arrays = serial to %.2g (2 ranks)" % (mode, view, diff))
        g8 = ft.read_png(base + ".png")[1].astype(int)
        g16 = ft.read_png(base + "_16bit.png")[1].astype(int)
        ft.check(np.abs(g8 - grey).max() <= 1 and np.abs(g16 - pixels).max() <= 1,
                 "MPI %s %s: PNG grey levels = serial (max diff 8-bit %d, 16-bit %d)"
                 % (mode, view, np.abs(g8 - grey).max(), np.abs(g16 - pixels).max()))
else:
    ft.check(False, "mpiexec found for the MPI run")

# --------------------------------------------------------------------------------------
# 5. a time series: .pvd of inline-binary .vti files, a blob moving along x

series_in = os.path.join(OUT, "series_input")
os.makedirs(series_in)
TIMES = [0.0, 0.5, 1.0]
CENTRES = [-0.3 + 0.6 * t for t in TIMES]
N = 24
x = np.linspace(-1.0, 1.0, N)
Z, Y, X = np.meshgrid(x, x, x, indexing="ij")
entries = []
for i, (t, cx) in enumerate(zip(TIMES, CENTRES)):
    img = vtkImageData()
    img.SetDimensions(N, N, N)
    img.SetOrigin(-1.0, -1.0, -1.0)
    img.SetSpacing(2.0 / (N - 1), 2.0 / (N - 1), 2.0 / (N - 1))
    rho = 1.0 + 0.5 * np.exp(-((X - cx) ** 2 + Y ** 2 + Z ** 2) / 0.25 ** 2)
    a = numpy_to_vtk(rho.ravel().copy(), deep=1)
    a.SetName("Density")
    img.GetPointData().AddArray(a)
    name = "blob_%d.vti" % i
    w = vtkXMLImageDataWriter()
    w.SetDataModeToBinary()  # inline binary: Debian's ParaView reads it back
    w.SetFileName(os.path.join(series_in, name))
    w.SetInputData(img)
    w.Write()
    entries.append('    <DataSet timestep="%r" part="0" file="%s"/>' % (t, name))
pvd_in = os.path.join(series_in, "blob.pvd")
with open(pvd_in, "w") as f:
    f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
            '  <Collection>\n%s\n  </Collection>\n</VTKFile>\n' % "\n".join(entries))

series_dir = os.path.join(OUT, "series")
rc, out, err, secs = run_tool([pvd_in, "--mode", "opd", "--view", "-z", "--resolution", "48",
                               "48", "--reference-density", "1", "--png8", "--vti",
                               "--output-dir", series_dir])
ft.say("time series, 3 steps: %.1f s" % secs)
ft.check(rc == 0, "time-series run exits 0 (rc %d) %s" % (rc, tail(err) if rc else ""))
no_traceback("time series", rc, out, err)
expected = ["blob_opd_-z.pvd"] + ["blob_opd_-z_t%d%s" % (i, s) for i in range(3)
                                  for s in (".png", ".vti")]
got = sorted(os.listdir(series_dir)) if os.path.isdir(series_dir) else []
ft.check(got == sorted(expected), "one PNG and .vti per time step, indexed: %s" % got)
images = []
for i, (t, cx) in enumerate(zip(TIMES, CENTRES)):
    path = os.path.join(series_dir, "blob_opd_-z_t%d.vti" % i)
    if not os.path.isfile(path):
        continue
    img = read_vti(path)
    opd = arrays_of(img)["Intensity"]
    field = flowimaging.field_data(img)
    ox, _, _ = img.GetOrigin()
    dx, _, _ = img.GetSpacing()
    s = ox + dx * np.arange(opd.shape[1])
    centroid = float((opd.sum(axis=0) * s).sum() / opd.sum())
    # view -z, up +y: s = x - centre of the bounds (0)
    ft.check(abs(centroid - cx) < 0.03 and abs(field.get("TimeValue", -1) - t) < 1e-12,
             "step %d: blob at s = %.3f (expected %.3f), TimeValue %s"
             % (i, centroid, cx, field.get("TimeValue")))
    images.append(opd)
ft.check(len(images) == 3 and all(rel_max(images[a], images[b]) > 0.1
                                  for a, b in ((0, 1), (1, 2), (0, 2))),
         "the time steps' images differ")
pngs = [ft.read_png(os.path.join(series_dir, "blob_opd_-z_t%d.png" % i))[1]
        for i in range(3) if os.path.isfile(os.path.join(series_dir, "blob_opd_-z_t%d.png" % i))]
ft.check(len(pngs) == 3 and all(np.any(pngs[a] != pngs[b]) for a, b in ((0, 1), (1, 2))),
         "the time steps' PNGs differ")
pvd_out = os.path.join(series_dir, "blob_opd_-z.pvd")
if os.path.isfile(pvd_out):
    back = ps.PVDReader(FileName=pvd_out)
    back.UpdatePipelineInformation()
    tv = [float(v) for v in back.TimestepValues]
    back.UpdatePipeline(TIMES[2])
    ft.check(tv == TIMES and back.GetDataInformation().GetNumberOfPoints() == 48 * 48,
             "the outputs' .pvd reads back with the times %s" % tv)
    ps.Delete(back)

# the plugin through --plugin (no PV_PLUGIN_CONFIG_FILE), and found beside an installed
# tool (<prefix>/share/flowimaging/ -> <prefix>/lib/paraview-plugins/FlowImaging/)
plugin_dir = os.path.join(OUT, "series_plugin")
rc, out, err, secs = run_tool([pvd_in, "--mode", "opd", "--resolution", "16", "16", "--times",
                               "1", "--plugin", opts.plugin, "--output-dir", plugin_dir],
                              drop_plugin_config=True)
ft.check(rc == 0 and os.path.isfile(os.path.join(plugin_dir, "blob_opd_-z_t1.png")),
         "--plugin PATH without PV_PLUGIN_CONFIG_FILE works (rc %d) %s"
         % (rc, tail(err) if rc else ""))
prefix = os.path.join(OUT, "prefix")
os.makedirs(os.path.join(prefix, "share", "flowimaging"))
os.makedirs(os.path.join(prefix, "lib", "paraview-plugins"))
installed = os.path.join(prefix, "share", "flowimaging", "flowimaging_render.py")
shutil.copy(TOOL, installed)
os.symlink(os.path.dirname(os.path.abspath(opts.plugin)),
           os.path.join(prefix, "lib", "paraview-plugins", "FlowImaging"))
t0 = time.perf_counter()
p = subprocess.run([PVBATCH, installed, pvd_in, "--mode", "opd", "--resolution", "16", "16",
                    "--times", "2", "--output-dir", os.path.join(prefix, "out")],
                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True,
                   env=child_env(drop_plugin_config=True), timeout=120, cwd=OUT)
ft.check(p.returncode == 0 and os.path.isfile(os.path.join(prefix, "out", "blob_opd_-z_t2.png")),
         "an installed tool finds the plugin in <prefix>/lib/paraview-plugins (rc %d, %.1f s) %s"
         % (p.returncode, time.perf_counter() - t0, tail(p.stderr) if p.returncode else ""))

some_dir = os.path.join(OUT, "series_some")
rc, out, err, secs = run_tool([pvd_in, "--mode", "opd", "--resolution", "16", "16",
                               "--reference-density", "1", "--times", "-1,0", "--output-dir",
                               some_dir])
got = sorted(os.listdir(some_dir)) if os.path.isdir(some_dir) else []
ft.check(rc == 0 and got == ["blob_opd_-z_t0.png", "blob_opd_-z_t2.png"],
         "--times -1,0 renders steps 0 and 2 only (default --png8): %s" % got)
rc, out, err, secs = run_tool([pvd_in, "--times", "5", "--output-dir", some_dir])
ft.check(rc != 0 and "out of range" in err, "--times 5 of 3 steps exits non-zero: %s"
         % last_line(err))
no_traceback("--times out of range", rc, out, err)

ft.say("test_batch_tool: %.1f s" % (time.perf_counter() - T_START))
ft.finish()
