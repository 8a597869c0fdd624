"""A real client-server session: pvserver under `mpiexec -np 2` on localhost, this pvpython
process as its client.

1. Start `mpiexec -np 2 pvserver --server-port=<free port>` in its own session (process
   group), with PV_PLUGIN_CONFIG_FILE removed from its environment so that the server does
   not load FlowImaging at start-up and the remote LoadPlugin below is what puts it there;
   also without pvpython's own Open MPI singleton variables (OMPI_*, PMIX_*), with which a
   nested mpiexec exits 1 silently. Poll its output until it accepts connections.
2. Connect, check the server has 2 partitions and no FlowImaging yet, load the plugin on
   the server (remote=True) and on the client (remote=False), check both plugin managers
   report it loaded and the proxy exists.
3. Read the blunt fin with PLOT3DReader on the server (each rank reads a slab, with one
   layer of ghost cells), run ComputationalFlowImaging for each case of CASES (Schlieren
   and Optical Path Difference; Region Partition and Sum Composite; an oblique view,
   300 x 240 pixels) and fetch the images with servermanager.Fetch; likewise the bundled
   OpenFOAM jet through the demo's pipeline (OpenFOAM reader, Slice, Calculator) with
   SceneModel 'Axisymmetric', OPD and field-space schlieren from the side.
4. Disconnect; Connect() to a builtin session (which is what releases the remote session:
   the server exits, checked); compute the same images in this one process and compare:
   max |remote - builtin| / max |builtin| <= 1e-12 for every array; dimensions, arrays and
   the field data's geometry; NumberOfRanks 2 remotely (1 builtin), ParallelStrategy and
   ParallelStrategyRequested as set, work on both ranks.

Origin and spacing are compared to 5e-6 only: ParaView's Fetch from several ranks
(vtkReductionFilter) marshals them as text with 6 significant digits (pvbatch under mpiexec
too); ImageCenter and ImageSize in the field data carry the exact geometry.

Teardown: the server's process group is killed in a finally; coreutils timeout bounds the
server's life (SERVER_LIFETIME) should this client hang or be killed; every wait has a
timeout.

Environment: PVSERVER, MPIEXEC (paths; default: found on PATH), FLOWIMAGING_PLUGIN (the
plugin's shared library; default: beside PV_PLUGIN_CONFIG_FILE), FLOWIMAGING_DATA,
PV_PLUGIN_CONFIG_FILE (client side only).
"""
import gc
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np
import paraview.simple as ps
from paraview import servermanager as sm
from vtkmodules.util.numpy_support import vtk_to_numpy

import flowimaging_testing as ft

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Demo"))
import jet_demo  # noqa: E402  (the demo's pipeline for the bundled axisymmetric jet)

T_START = time.perf_counter()
TOL = 1e-12
GEOMETRY_RTOL = 5e-6
NPROCS = 2
RESOLUTION = [300, 240]
START_TIMEOUT = 60.0   # s for pvserver to accept connections
EXIT_TIMEOUT = 20.0    # s for mpirun to exit after the client disconnects
SERVER_LIFETIME = 200  # s, hard limit on the server's life (ctest TIMEOUT is 240 s)

PVSERVER = os.environ.get("PVSERVER") or shutil.which("pvserver")
MPIEXEC = os.environ.get("MPIEXEC") or shutil.which("mpiexec") or shutil.which("mpirun")
PLUGIN = os.environ.get("FLOWIMAGING_PLUGIN")
if not PLUGIN:
    # The plugin list's directory holds FlowImaging/FlowImaging.so.
    PLUGIN = os.path.join(os.path.dirname(os.environ.get("PV_PLUGIN_CONFIG_FILE", ".")),
                          "FlowImaging", "FlowImaging.so")
for what, path in (("pvserver", PVSERVER), ("mpiexec", MPIEXEC), ("plugin", PLUGIN)):
    if not path or not os.path.isfile(path):
        ft.say("FAIL %s not found (%r)" % (what, path))
        sys.exit(1)

# (optical mode, parallel strategy, derivative method). Schlieren's default derivatives are
# Field Space, which under MPI first generates ghost cells; Image Space does not.
# The blunt fin's cases, then the axisymmetric jet's (SceneModel 'Axisymmetric', which
# always composites sums): (scene, optical mode, parallel strategy, derivative method).
CASES = [("fin", "Schlieren", "Region Partition", "Field Space"),
         ("fin", "Schlieren", "Sum Composite", "Field Space"),
         ("fin", "Schlieren", "Sum Composite", "Image Space"),
         ("fin", "Optical Path Difference", "Region Partition", "Field Space"),
         ("fin", "Optical Path Difference", "Sum Composite", "Field Space"),
         ("jet", "Optical Path Difference", "Sum Composite", "Field Space"),
         ("jet", "Schlieren", "Sum Composite", "Field Space")]
EXPECTED_ARRAYS = {"Schlieren": {"Intensity", "OpticalPathDifference", "Deflection"},
                   "Optical Path Difference": {"Intensity", "OpticalPathDifference"}}


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def plugin_loaded(info):
    for i in range(info.GetNumberOfPlugins()):
        if info.GetPluginName(i) == "FlowImaging":
            return bool(info.GetPluginLoaded(i))
    return False


def snapshot(data):
    """Everything compared, as plain Python/numpy (the vtk object dies with the session)."""
    img = {"class": data.GetClassName(), "dims": tuple(data.GetDimensions()),
           "origin": tuple(data.GetOrigin()), "spacing": tuple(data.GetSpacing()),
           "arrays": {}}
    pd = data.GetPointData()
    for i in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(i)
        img["arrays"][a.GetName()] = vtk_to_numpy(a).astype(float).copy()
    img["field"] = flowimaging.field_data(data)
    return img


def images(label):
    """Read the blunt fin and the jet, image them for every case, fetch; delete the proxies."""
    global flowimaging
    import flowimaging  # the plugin's module: the plugin is loaded on the client too
    reader = ps.PLOT3DReader(FileName=ft.DATA + "/bluntfinxyz.bin",
                             QFileName=[ft.DATA + "/bluntfinq.bin"])
    reader.UpdatePipeline()
    ft.check("Density" in reader.PointData.keys(), "%s: reader has Density" % label)
    # The jet as the demo reads it (OpenFOAM reader, the wedge's mid-plane, density).
    jet = jet_demo.ladenburg_jet()
    result = {}
    for case in CASES:
        scene, mode, strategy, derivatives = case
        t0 = time.perf_counter()
        view = dict(Input=reader, ReferenceDensity=1.0, ViewDirection=[1, -0.6, -1.3],
                    ViewUp=[0.2, 1, 0]) if scene == "fin" else \
            dict(Input=jet, SceneModel="Axisymmetric", ReferenceDensity=1.17,
                 ViewDirection=[0, 0, -1], ViewUp=[0, 1, 0])
        f = ps.ComputationalFlowImaging(OpticalMode=mode, DensityArray=["POINTS", "Density"],
                                        Resolution=RESOLUTION, ParallelStrategy=strategy,
                                        DerivativeMethod=derivatives, **view)
        f.UpdatePipeline()
        result[case] = snapshot(sm.Fetch(f))
        # The range as the GUI reads it: from the data information the server gathers.
        result[case]["shown"] = flowimaging.display_range(f)
        ft.say("     %s: %s: %.2f s" % (label, ", ".join(case), time.perf_counter() - t0))
        ps.Delete(f)
    ps.Delete(reader)
    return result


def start_server(port, log):
    # pvpython initialised MPI as a singleton (Open MPI: OMPI_*/PMIX_* variables naming its
    # own runtime); a nested mpiexec that inherits them exits 1 without a word.
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("OMPI_", "PMIX_", "OPAL_", "PRTE_", "HYDRA_", "PMI_"))}
    # Not loaded at start-up: the remote LoadPlugin must do it.
    env.pop("PV_PLUGIN_CONFIG_FILE", None)
    env.pop("PV_PLUGIN_PATH", None)
    version = subprocess.run([MPIEXEC, "--version"], env=env, stdin=subprocess.DEVNULL,
                             capture_output=True, text=True, timeout=30)
    # Open MPI refuses root and more ranks than cores without these (CI containers).
    flags = ["--allow-run-as-root", "--oversubscribe"] \
        if any(w in version.stdout + version.stderr for w in ("Open MPI", "OpenRTE")) else []
    cmd = [MPIEXEC] + flags + ["-np", str(NPROCS), PVSERVER,
           "--server-port=%d" % port, "--force-offscreen-rendering", "--disable-registry"]
    # Should this client hang or be killed (ctest's TIMEOUT), the server must not outlive it:
    # coreutils timeout ends mpiexec after SERVER_LIFETIME whatever happens here.
    if shutil.which("timeout"):
        cmd = [shutil.which("timeout"), "--kill-after=10", str(SERVER_LIFETIME)] + cmd
    ft.say("     starting: " + " ".join(cmd))
    return subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                            env=env, start_new_session=True)


def wait_for_server(proc, port, log_path):
    """Poll until pvserver listens (rank 0 prints 'Accepting connection(s)')."""
    deadline = time.monotonic() + START_TIMEOUT
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError("mpirun exited with %s before accepting connections:\n%s"
                               % (proc.returncode, open(log_path).read()))
        with open(log_path) as f:
            if "Accepting connection" in f.read():
                # A plain TCP probe would be taken as the client (pvserver serves one), so
                # the log line is the readiness signal; the port must be bound by now.
                return
        time.sleep(0.2)
    raise RuntimeError("pvserver did not accept connections within %.0f s:\n%s"
                       % (START_TIMEOUT, open(log_path).read()))


def kill_group(proc):
    if proc.poll() is not None:
        return
    for sig, wait in ((signal.SIGTERM, 10), (signal.SIGKILL, 10)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=wait)
            return
        except subprocess.TimeoutExpired:
            pass


def remote_run():
    port = free_port()
    log_file = tempfile.NamedTemporaryFile("w+", prefix="pvserver-", suffix=".log",
                                           dir=os.environ.get("FLOWIMAGING_TEST_OUTPUT"),
                                           delete=False)
    proc = start_server(port, log_file)
    try:
        wait_for_server(proc, port, log_file.name)
        ft.say("     pvserver up after %.1f s on port %d" % (time.perf_counter() - T_START, port))
        conn = ps.Connect("localhost", port)
        ft.check(conn is not None and conn.IsRemote(), "connected to cs://localhost:%d" % port)
        ft.check(conn.GetNumberOfDataPartitions() == NPROCS,
                 "server has %d data partitions (== %d)"
                 % (conn.GetNumberOfDataPartitions(), NPROCS))
        pm = sm.vtkSMProxyManager.GetProxyManager().GetPluginManager()
        pxm = sm.ProxyManager()
        ft.check(not plugin_loaded(pm.GetRemoteInformation(conn.Session))
                 and pxm.GetPrototypeProxy("filters", "ComputationalFlowImaging") is None,
                 "before LoadPlugin the server has no FlowImaging")
        ps.LoadPlugin(PLUGIN, remote=True, ns=vars(ps))
        ps.LoadPlugin(PLUGIN, remote=False, ns=vars(ps))
        ft.check(plugin_loaded(pm.GetRemoteInformation(conn.Session)),
                 "server plugin manager: FlowImaging loaded")
        ft.check(plugin_loaded(pm.GetLocalInformation()),
                 "client plugin manager: FlowImaging loaded")
        ft.check(pxm.GetPrototypeProxy("filters", "ComputationalFlowImaging") is not None
                 and hasattr(ps, "ComputationalFlowImaging"),
                 "proxy filters/ComputationalFlowImaging exists")
        result = images("remote")
        ps.Disconnect()
        # The client drops the connection (and the server exits) only when the session is
        # released, which in pvpython happens as the next session replaces it.
        del conn, pxm
        gc.collect()
        ps.Connect()
        try:
            proc.wait(timeout=EXIT_TIMEOUT)
            ft.check(proc.returncode == 0, "mpirun/pvserver exited with %s once the client"
                     " disconnected" % proc.returncode)
        except subprocess.TimeoutExpired:
            ft.check(False, "mpirun/pvserver exited within %.0f s of the client disconnecting"
                     % EXIT_TIMEOUT)
        return result
    finally:
        kill_group(proc)
        log_file.close()
        with open(log_file.name) as f:
            text = f.read()
        os.unlink(log_file.name)  # printed here, which is where ctest keeps it
        ft.say("     --- pvserver output ---\n%s\n     ---" % text.rstrip())


remote = remote_run()

# The builtin session (remote_run connected it): the plugin is loaded in this process
# already (LoadPlugin remote=False above) and registers its proxies with the new session;
# loading it again would fail (ParaView 5.11 returns "loaded" without setting Loaded for a
# plugin it has, and LoadPlugin raises), so it is loaded only if the proxy is missing.
ft.check(not sm.ActiveConnection.IsRemote(), "builtin session")
if sm.ProxyManager().GetPrototypeProxy("filters", "ComputationalFlowImaging") is None:
    ft.say("     builtin session: proxy missing, loading the plugin")
    ps.LoadPlugin(PLUGIN, remote=False, ns=vars(ps))
ft.check(hasattr(ps, "ComputationalFlowImaging"), "builtin session has the filter")
builtin = images("builtin")

for (scene, mode, strategy, derivatives), got in remote.items():
    ref = builtin[scene, mode, strategy, derivatives]
    fr, fb = got["field"], ref["field"]
    name = "%s, %s, %s, %s" % (scene, mode, strategy, derivatives)
    ft.check(got["class"] == "vtkImageData" and got["dims"] == (RESOLUTION[0], RESOLUTION[1], 1)
             and got["dims"] == ref["dims"],
             "%s: fetched %s %s (builtin %s)" % (name, got["class"], got["dims"], ref["dims"]))
    # ParaView's Fetch from more than one rank (vtkReductionFilter) marshals an image's
    # origin and spacing as text with 6 significant digits, in pvbatch under mpirun too:
    # those are compared to GEOMETRY_RTOL; the exact geometry is in the field data.
    ft.check(np.allclose(got["origin"], ref["origin"], rtol=GEOMETRY_RTOL, atol=0)
             and np.allclose(got["spacing"], ref["spacing"], rtol=GEOMETRY_RTOL, atol=0),
             "%s: origin %s, spacing %s == builtin %s, %s (rtol %.0e)"
             % (name, got["origin"], got["spacing"], ref["origin"], ref["spacing"],
                GEOMETRY_RTOL))
    for key in ("ImageCenter", "ImageSize", "ViewDirection", "ViewUp", "ViewRight",
                "NumberOfRays"):
        a, b = np.atleast_1d(fr.get(key, np.nan)), np.atleast_1d(fb.get(key, np.nan))
        ft.check(a.shape == b.shape and np.allclose(a, b, rtol=TOL, atol=0),
                 "%s: field data %s remote %s == builtin %s" % (name, key, a, b))
    ft.check(set(got["arrays"]) == set(ref["arrays"])
             and EXPECTED_ARRAYS[mode] <= set(got["arrays"]),
             "%s: arrays %s == builtin %s, include %s" % (name, sorted(got["arrays"]),
                                                         sorted(ref["arrays"]),
                                                         sorted(EXPECTED_ARRAYS[mode])))
    for array in sorted(set(got["arrays"]) & set(ref["arrays"])):
        a, b = got["arrays"][array], ref["arrays"][array]
        scale = float(np.abs(b).max()) if b.size else 0.0
        ok = a.shape == b.shape and scale > 0 and np.all(np.isfinite(a))
        diff = float(np.abs(a - b).max()) / scale if ok else float("inf")
        ft.check(ok and diff <= TOL, "%s: %s max |remote - builtin| / max |builtin| = %.2e"
                 " (<= %.0e; max |builtin| %.3e)" % (name, array, diff, TOL, scale))
    intensity = got["arrays"].get("Intensity", np.zeros(0))
    expected = ft.expected_display_range(intensity, mode)
    ft.check(np.all(np.isfinite(intensity)) and fr.get("DisplayRange") == expected
             and got["shown"] == expected and ref["shown"] == fb.get("DisplayRange"),
             "%s: DisplayRange remote %s, from the server's data information %s, = %s from "
             "the fetched Intensity; builtin %s, %s" % (name, fr.get("DisplayRange"),
                                                         got["shown"], expected,
                                                         fb.get("DisplayRange"), ref["shown"]))
    ft.check(fr.get("NumberOfRanks") == NPROCS and fb.get("NumberOfRanks") == 1,
             "%s: NumberOfRanks remote %s (== %d), builtin %s (== 1)"
             % (name, fr.get("NumberOfRanks"), NPROCS, fb.get("NumberOfRanks")))
    ft.check(fr.get("ParallelStrategy") == strategy
             and fr.get("ParallelStrategyRequested") == strategy,
             "%s: remote field data ParallelStrategy %r, requested %r"
             % (name, fr.get("ParallelStrategy"), fr.get("ParallelStrategyRequested")))
    work = np.atleast_1d(fr.get("WorkPerRank", []))
    # (The OpenFOAM reader reads an undecomposed case on one rank: the jet's work may all
    # be on one of them.)
    ft.check(work.size == NPROCS and (np.all(work > 0) if scene == "fin" else work.sum() > 0)
             and fr.get("BytesCommunicated", 0) > 0,
             "%s: the ranks worked (WorkPerRank %s), BytesCommunicated %s"
             % (name, work, fr.get("BytesCommunicated")))
    ft.check(fr.get("NumberOfCellsUsed") == fb.get("NumberOfCellsUsed"),
             "%s: NumberOfCellsUsed remote %s == builtin %s"
             % (name, fr.get("NumberOfCellsUsed"), fb.get("NumberOfCellsUsed")))

ft.say("wall time %.1f s" % (time.perf_counter() - T_START))
ft.finish()
