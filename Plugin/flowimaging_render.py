#!/usr/bin/env pvbatch
"""flowimaging_render: synthetic shadowgraphs, schlieren images, interferograms and
optical-path-difference images of any data set ParaView can read, from the shell.

    pvbatch flowimaging_render.py INPUT [INPUT ...] [options]
    mpirun -np N pvbatch --sym flowimaging_render.py INPUT [INPUT ...] [options]

Run with --help for every option. The imaging is done by the FlowImaging plugin's
Computational Flow Imaging filter (paraview.simple.ComputationalFlowImaging); this script
reads the data, sets the filter up for each mode and view, and writes the images.
"""
import argparse
import glob
import json
import math
import os
import re
import sys

# The filter's defaults (ServerManager/FlowImagingFilter.xml). The tool passes only the
# properties given on the command line, so the filter's own defaults apply to the rest;
# these values are what --help shows (Testing/Python/test_batch_tool.py checks them
# against the loaded filter).
FILTER_DEFAULTS = {
    "OpticalMode": "Schlieren",
    "ViewDirection": [0.0, 0.0, -1.0],
    "ViewUp": [0.0, 1.0, 0.0],
    "Resolution": [512, 512],
    "ImageSize": [0.0, 0.0],
    "UseInputCenter": 1,
    "GladstoneDaleConstant": 2.26e-4,
    "ReferenceDensity": 0.0,
    "Wavelength": 632.8e-9,
    "FringeTilt": 0.0,
    "FringeOrientation": "Vertical",
    "KnifeEdgeAngle": 0.0,
    "IntensityScale": "Relative",
    "ScreenDistance": 1.0,
    "FocalLength": 1.0,
    "SourceImageHeight": 2e-3,
    "CutoffHeight": 1e-3,
    "DerivativeMethod": "Field Space",
    "Supersampling": 1,
    "NumberOfRegions": 0,
    "ParallelStrategy": "Auto",
}

# command-line name -> the filter's enumeration text
MODES = {"schlieren": "Schlieren", "shadowgraph": "Shadowgraph",
         "interferogram": "Interferogram", "opd": "Optical Path Difference"}
MODE_OF_FILTER = {v: k for k, v in MODES.items()}
SCALES = {"relative": "Relative", "physical": "Physical"}
DERIVATIVES = {"field": "Field Space", "image": "Image Space"}
STRATEGIES = {"auto": "Auto", "region": "Region Partition", "sum": "Sum Composite"}
ORIENTATIONS = {"vertical": "Vertical", "horizontal": "Horizontal"}
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
DENSITY_NAMES = ("Density", "density", "rho", "RHO")  # the filter's own default search

PLUGIN_NAME = "FlowImaging"
PLUGIN_CANDIDATES = (  # relative to this script's directory: Plugin/ of the source tree,
    # a copy one level below a build tree, <prefix>/share/flowimaging/ (and a multiarch lib)
    ("..", "build", "lib", "paraview-plugins", "FlowImaging", "FlowImaging.so"),
    ("..", "lib", "paraview-plugins", "FlowImaging", "FlowImaging.so"),
    ("..", "..", "lib", "paraview-plugins", "FlowImaging", "FlowImaging.so"),
    ("..", "..", "lib", "*", "paraview-plugins", "FlowImaging", "FlowImaging.so"),
)


class ToolError(Exception):
    """A failure reported as 'flowimaging_render: error: ...' with exit status 1."""


# ---------------------------------------------------------------------------------------
# ranks and messages

def _rank_and_size():
    """(rank, number of ranks) of this process; (0, 1) outside pvbatch or before MPI.
    Needed before the plugin is loaded (messages of the command line come from rank 0
    only), so not flowimaging.rank_and_size: that module comes with the plugin."""
    try:
        from paraview import servermanager as sm
        pm = sm.vtkProcessModule.GetProcessModule()
        if pm is not None:
            return pm.GetPartitionId(), pm.GetNumberOfLocalPartitions()
    except Exception:  # pragma: no cover - paraview not importable: --help still works
        pass
    return 0, 1


RANK, SIZE = 0, 1


def _stream(err):
    # pvbatch routes sys.stdout/sys.stderr through VTK's output window; write to the
    # process's real streams so that messages look the same in pvbatch and python.
    if err:
        return sys.__stderr__ or sys.stderr
    return sys.__stdout__ or sys.stdout


def say(text, err=False):
    """Print from rank 0 only (under `mpirun ... pvbatch --sym` every rank runs this)."""
    if RANK == 0:
        out = _stream(err)
        out.write(text + "\n")
        out.flush()


# ---------------------------------------------------------------------------------------
# command line

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_VECTOR_RE = re.compile(r"^\s*%s\s*,\s*%s\s*,\s*%s\s*$" % (_NUMBER, _NUMBER, _NUMBER))
_AXIS_RE = re.compile(r"^[+-]?[xyzXYZ]$")


def _looks_like_value(text):
    """-z, -0.5,1,0, -1e-7, -1,0: values, not options (argparse would take them for
    options)."""
    if _AXIS_RE.match(text) or _VECTOR_RE.match(text):
        return True
    if re.match(r"^[-+0-9.eE:,\s]+$", text) and re.search(r"\d", text):
        return True  # numbers, vectors, index lists and ranges: -1e-7, -1,0, -3:
    if re.match(r"^-[A-Za-gi-z]$", text):
        return True  # a mistyped axis such as -q: reported by the option's type check
    try:
        float(text)
        return True
    except ValueError:
        return False


class _Exit(Exception):
    """argparse's exit, raised instead of SystemExit: under `mpirun ... pvbatch --sym` a
    sys.exit(0) skips MPI_Finalize and mpirun reports the rank as failed."""

    def __init__(self, status):
        super().__init__(status)
        self.status = status


class _Parser(argparse.ArgumentParser):
    def exit(self, status=0, message=None):
        if message:
            self._print_message(message, sys.stderr)
        raise _Exit(status)

    def _parse_optional(self, arg_string):
        if arg_string.startswith("-") and _looks_like_value(arg_string):
            return None  # a value such as -z or -1e-7, not an option
        return super()._parse_optional(arg_string)

    def _print_message(self, message, file=None):
        if message and RANK == 0:
            out = _stream(file is None or file is sys.stderr or file is sys.__stderr__)
            if file is sys.stdout or file is sys.__stdout__:
                out = _stream(False)
            out.write(message)
            out.flush()


def parse_vector(text):
    """A view or up vector: +x, -x, +y, -y, +z, -z (sign optional) or 'a,b,c'."""
    t = text.strip()
    if _AXIS_RE.match(t):
        sign = -1.0 if t[0] == "-" else 1.0
        axis = t[-1].lower()
        return tuple(sign * c for c in AXES[axis]), ("-" if sign < 0 else "+") + axis
    if _VECTOR_RE.match(t):
        v = tuple(float(c) for c in t.split(","))
        if not all(math.isfinite(c) for c in v) or math.sqrt(sum(c * c for c in v)) == 0.0:
            raise argparse.ArgumentTypeError("vector %r is zero or not finite" % text)
        return v, ",".join("%g" % c for c in v)
    raise argparse.ArgumentTypeError(
        "%r is not +x, -x, +y, -y, +z, -z or three comma-separated numbers 'a,b,c'" % text)


def _vector_arg(text):
    return parse_vector(text)


def _times_arg(text):
    """'all' or indices: 3  -1  0,2,4  2:10  0:20:5 (Python slices; negative from the end)."""
    t = text.strip().lower()
    if t == "all":
        return "all"
    items = []
    for part in t.split(","):
        part = part.strip()
        if not part:
            continue
        if ":" in part:
            bits = part.split(":")
            if len(bits) > 3:
                raise argparse.ArgumentTypeError("bad time range %r" % part)
            try:
                bits = [int(b) if b.strip() else None for b in bits]
            except ValueError:
                raise argparse.ArgumentTypeError("bad time range %r" % part)
            if len(bits) == 3 and bits[2] == 0:
                raise argparse.ArgumentTypeError("time range step is 0 in %r" % part)
            items.append(slice(*bits))
        else:
            try:
                items.append(int(part))
            except ValueError:
                raise argparse.ArgumentTypeError(
                    "%r is not 'all' or time-step indices (e.g. 0,2,5 or 0:10:2)" % text)
    if not items:
        raise argparse.ArgumentTypeError("no time-step index in %r" % text)
    return items


def _positive_float(text):
    v = float(text)
    if not v > 0.0 or not math.isfinite(v):
        raise argparse.ArgumentTypeError("%r must be a positive number" % text)
    return v


def _finite_float(text):
    v = float(text)
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError("%r must be a finite number" % text)
    return v


def _nonnegative_float(text):
    v = _finite_float(text)
    if v < 0.0:
        raise argparse.ArgumentTypeError("%r must be >= 0" % text)
    return v


def _int_in(lo, hi):
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError("%r is not an integer" % text)
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError("%r is not in [%d, %d]" % (text, lo, hi))
        return v
    return parse


def _fmt(v):
    if isinstance(v, (list, tuple)):
        return " ".join(_fmt(x) for x in v)
    if isinstance(v, float):
        if v != 0.0 and abs(v) < 1e-2:
            return re.sub(r"\.?0+e", "e", "%.6e" % v)  # 2.26e-04, 6.328e-07
        return "%g" % v
    return str(v)


def build_parser():
    D = FILTER_DEFAULTS
    p = _Parser(
        prog="flowimaging_render",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=(
            "Render synthetic shadowgraphs, schlieren images, interferograms and optical\n"
            "path difference (OPD) images of 3-D density fields with the FlowImaging\n"
            "plugin (parallel straight rays, exact cell-by-cell integration), and write\n"
            "them as PNG and/or .vti. Any file ParaView can read is accepted (PLOT3D: the\n"
            "grid file as INPUT and the solution with --plot3d-q). Lengths are in the\n"
            "data's unit, taken as metres; the defaults are the filter's own."),
        epilog=EPILOG)
    p.add_argument("inputs", nargs="+", metavar="INPUT",
                   help="data file(s) ParaView can read; each is imaged on its own (see "
                        "--series), its file name without extension is the STEM of the "
                        "output names")
    g = p.add_argument_group("what to render")
    g.add_argument("--mode", nargs="+", choices=list(MODES), metavar="MODE",
                   help="one or more of %s (default: %s). schlieren: knife-edge component "
                        "of the ray deflection (rad); shadowgraph: Laplacian of the OPD "
                        "(1/m); interferogram: cos^2(pi F), F the fringe number; opd: the "
                        "optical path difference (m)"
                        % (", ".join(MODES), MODE_OF_FILTER[D["OpticalMode"]]))
    g.add_argument("--view", nargs="+", type=_vector_arg, metavar="VIEW",
                   help="one or more view directions (the direction the camera looks "
                        "along; rays are parallel to it): +x, -x, +y, -y, +z, -z or a "
                        "vector 'a,b,c' (default: -z, i.e. %s)" % _fmt(D["ViewDirection"]))
    g.add_argument("--up", nargs="+", type=_vector_arg, metavar="UP",
                   help="image up direction, one for all views or one per view; +x ... -z "
                        "or 'a,b,c'; made orthogonal to the view (default: 0,1,0, or 0,0,1 "
                        "for views within 1 degree of the y axis)")
    g.add_argument("--resolution", nargs=2, type=_int_in(1, 16384), metavar=("NX", "NY"),
                   help="pixels (rays) across and up, each 1-16384, at most 2^26 rays "
                        "with supersampling (default: %s)" % _fmt(D["Resolution"]))
    g.add_argument("--image-size", nargs=2, type=_nonnegative_float, metavar=("W", "H"),
                   help="physical width and height of the image, data length unit "
                        "(default: %s = fit the projected input bounds)" % _fmt(D["ImageSize"]))
    g.add_argument("--center", nargs=3, type=_finite_float, metavar=("X", "Y", "Z"),
                   help="image centre, world coordinates (default: the centre of the "
                        "input's bounds)")
    g.add_argument("--array", metavar="NAME",
                   help="density array, point or cell data, one component (default: the "
                        "first of %s present, point data first, else the first one-"
                        "component array)" % ", ".join(DENSITY_NAMES))
    g.add_argument("--times", type=_times_arg, metavar="all|LIST", default="all",
                   help="time steps of a time-dependent input: 'all' (default) or indices "
                        "into its time steps, comma-separated, negative from the end, "
                        "Python ranges start:stop[:step] (e.g. 0,5,-1 or 0:20:2); inputs "
                        "without time steps give one image")
    g.add_argument("--series", action="store_true",
                   help="read all INPUTs together as one time series (ParaView's file "
                        "series; STEM: the first's without its trailing number) instead of "
                        "one after the other")
    g.add_argument("--plot3d-q", nargs="+", metavar="FILE",
                   help="PLOT3D solution (Q) file(s) for the grid file given as the single "
                        "INPUT (read with PLOT3DReader; several Q files make a time series)")

    g = p.add_argument_group("optics")
    g.add_argument("--reference-density", type=_finite_float, metavar="RHO0",
                   help="ambient density rho0 of the undisturbed gas, unit of the density "
                        "array; the images show n - n0, n0 = 1 + K rho0 (default: %s)"
                        % _fmt(D["ReferenceDensity"]))
    g.add_argument("--k", type=_finite_float, metavar="K",
                   help="Gladstone-Dale constant K in n - 1 = K rho, m^3/kg (default: %s, "
                        "air near 633 nm)" % _fmt(D["GladstoneDaleConstant"]))
    g.add_argument("--species", nargs=2, action="append", metavar=("ARRAY", "K"),
                   help="a gas of a mixture: mass-fraction array and its Gladstone-Dale "
                        "constant in m^3/kg; repeat for each species, then K = sum K_i a_i "
                        "(default: none, a single gas of constant --k)")
    g.add_argument("--wavelength", type=_positive_float, metavar="M",
                   help="wavelength lambda of the light, m (interferogram; default: %s)"
                        % _fmt(D["Wavelength"]))
    g.add_argument("--fringe-tilt", type=_finite_float, metavar="RAD",
                   help="angle epsilon between the interferometer plates, rad; 0 = "
                        "infinite-fringe interferogram (default: %s)" % _fmt(D["FringeTilt"]))
    g.add_argument("--fringe-orientation", choices=list(ORIENTATIONS),
                   help="reference fringes vertical (2 eps s) or horizontal (2 eps t) "
                        "(default: %s)" % D["FringeOrientation"].lower())
    g.add_argument("--knife-edge-angle", type=_finite_float, metavar="DEG",
                   help="schlieren knife-edge angle theta, degrees, -360..360: 0 = vertical "
                        "edge (d/ds), 90 = horizontal (d/dt) (default: %s)"
                        % _fmt(D["KnifeEdgeAngle"]))
    g.add_argument("--scale", choices=list(SCALES),
                   help="intensity scale: relative = the paper's proportional integrals "
                        "(schlieren rad, shadowgraph 1/m); physical = I/I0 of the optical "
                        "system (default: %s)" % D["IntensityScale"].lower())
    g.add_argument("--screen-distance", type=_nonnegative_float, metavar="M",
                   help="shadowgraph screen distance L, m (physical scale: I/I0 = 1 - L "
                        "lap OPD; default: %s)" % _fmt(D["ScreenDistance"]))
    g.add_argument("--focal-length", type=_nonnegative_float, metavar="M",
                   help="schlieren focal length f, m (physical scale; default: %s)"
                        % _fmt(D["FocalLength"]))
    g.add_argument("--source-image-height", type=_nonnegative_float, metavar="M",
                   help="schlieren source image height h, m (physical scale; default: %s)"
                        % _fmt(D["SourceImageHeight"]))
    g.add_argument("--cutoff-height", type=_nonnegative_float, metavar="M",
                   help="schlieren uncut height a of the source image, m, 0 < a <= h "
                        "(physical scale: I/I0 = clamp(1 + f eps / a, 0, h / a); default: %s)"
                        % _fmt(D["CutoffHeight"]))

    g = p.add_argument_group("accuracy and parallelism")
    g.add_argument("--supersampling", type=_int_in(1, 16), metavar="K",
                   help="K x K rays per pixel, averaged, 1-16 (default: %s)"
                        % _fmt(D["Supersampling"]))
    g.add_argument("--derivative-method", choices=list(DERIVATIVES),
                   help="schlieren/shadowgraph derivatives: field = integrate 3-D point "
                        "gradients (more accurate), image = differentiate the OPD image "
                        "(default: %s; cell data always uses image)"
                        % {v: k for k, v in DERIVATIVES.items()}[D["DerivativeMethod"]])
    g.add_argument("--parallel-strategy", choices=list(STRATEGIES),
                   help="how MPI ranks share the work: region = the paper's region "
                        "partition, sum = sum compositing, auto = the filter picks "
                        "(default: %s; no effect on one process)" % D["ParallelStrategy"].lower())
    g.add_argument("--regions", type=_int_in(0, 65536), metavar="N",
                   help="image regions of equal work for threads, 0 = automatic (default: "
                        "%s); the image does not depend on it" % _fmt(D["NumberOfRegions"]))

    g = p.add_argument_group("output")
    g.add_argument("--output-dir", default=".", metavar="DIR",
                   help="directory for the files, created if missing (default: the current "
                        "directory)")
    for flag, text in (
            ("--png8", "8-bit grey PNG for viewing (the default when none of --png8, "
                       "--png16, --vti is given)"),
            ("--png16", "16-bit grey PNG for quantitative use, with a .json sidecar giving "
                        "value = offset + scale * pixel and the image's field data"),
            ("--vti", "the image as VTK XML image data (.vti, inline binary) with all its "
                      "arrays and field data; a .pvd collection for a time series")):
        g.add_argument(flag, action="store_true", help=text)
    g.add_argument("--plugin", metavar="PATH",
                   help="FlowImaging.so to load when the filter is not loaded already "
                        "(default: by name from PV_PLUGIN_CONFIG_FILE's plugin list, else "
                        "beside this script's build or install tree)")
    return p


EPILOG = """\
output files (in --output-dir):
  STEM_MODE_VIEW[_tINDEX].png         8-bit grey (--png8)
  STEM_MODE_VIEW[_tINDEX]_16bit.png   16-bit grey (--png16) ...
  STEM_MODE_VIEW[_tINDEX]_16bit.json  ... and its mapping: value = offset + scale * pixel
  STEM_MODE_VIEW[_tINDEX].vti         all arrays and field data (--vti)
  STEM_MODE_VIEW.pvd                  the .vti files of a time series with their times
  STEM: input file name without extension; MODE: schlieren, shadowgraph, interferogram or
  opd; VIEW: +x ... -z, or the vector as a,b,c; INDEX: the time step's index among the
  input's time steps (zero-padded), only for inputs with more than one time step.

PNG grey levels (8-bit), of the Intensity array: its range as the GUI shows it (the
image's DisplayRange field data) onto black..white: schlieren and shadowgraph (relative
scale) symmetric, 0 = mid grey, +-(99.5th percentile of |value|) = white/black;
interferogram [0, 1]; opd [min, max]. Schlieren and shadowgraph in the physical scale:
I/I0 * mid grey (I/I0 = 1 mid grey, 0 black, >= 2 white). 16-bit PNGs map [min, max] of
the image linearly onto 0..65535; the .json gives offset and scale, so
value = offset + scale * pixel to within scale / 2.
PNG rows run top (largest t) to bottom; vtkPNGReader returns them bottom-up, as in the
.vti. Intensity units: schlieren rad, shadowgraph 1/m, interferogram 1, opd m; physical
scale I/I0.

examples:
  pvbatch flowimaging_render.py fin_xyz.bin --plot3d-q fin_q.bin --reference-density 1 \\
      --mode schlieren shadowgraph --view -z +x "0.6,-0.5,-0.62" --png8 --png16 --vti
  mpirun -np 4 pvbatch --sym flowimaging_render.py case.pvd --mode interferogram \\
      --fringe-tilt 1e-4 --times 0:100:10 --resolution 1600 1200 --output-dir frames

The plugin is found: already loaded (PV_PLUGIN_PATH), --plugin PATH, by name through
PV_PLUGIN_CONFIG_FILE (<build>/lib/paraview-plugins/flowimaging.plugins.xml), or beside
this script (../build/lib/... in the source tree, ../../lib/... when installed).
Under `mpirun ... pvbatch --sym` every rank runs the script and rank 0 writes the files.
Exit status: 0 done, 1 a failure while loading, imaging or writing, 2 a bad command line.
"""


# ---------------------------------------------------------------------------------------
# views

def unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return tuple(c / n for c in v)


def default_up(direction):
    d = unit(direction)
    # (0, 1, 0) unless the view is (within 1 degree of) parallel to it
    return (0.0, 0.0, 1.0) if abs(d[1]) > math.cos(math.radians(1.0)) else (0.0, 1.0, 0.0)


def make_views(args, parser):
    views = args.view or [parse_vector("-z")]
    seen, unique = set(), []
    for v in views:
        if v[1] not in seen:
            seen.add(v[1])
            unique.append(v)
    if args.up and len(args.up) not in (1, len(unique)):
        parser.error("--up takes one vector for all views or one per view (%d views, "
                     "%d up vectors)" % (len(unique), len(args.up)))
    out = []
    for i, (direction, tag) in enumerate(unique):
        if args.up:
            up = args.up[0 if len(args.up) == 1 else i][0]
            d, u = unit(direction), unit(up)
            cross = (d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2],
                     d[0] * u[1] - d[1] * u[0])
            if math.sqrt(sum(c * c for c in cross)) < 1e-6:
                parser.error("--up %s is parallel to --view %s; choose an up vector across "
                             "the view" % (_fmt(list(up)), tag))
        else:
            up = default_up(direction)
        out.append((tag, list(direction), list(up)))
    return out


# ---------------------------------------------------------------------------------------
# plugin, reading

def load_plugin(ps, explicit):
    """Make paraview.simple.ComputationalFlowImaging available; ToolError if impossible."""
    if hasattr(ps, "ComputationalFlowImaging"):
        return "already loaded"
    tried = []

    def try_path(path):
        try:
            ps.LoadPlugin(path, remote=False, ns=vars(ps))
        except Exception as e:  # RuntimeError from servermanager.LoadPlugin
            tried.append("%s (%s)" % (path, str(e).strip().splitlines()[0] if str(e) else e))
            return False
        if hasattr(ps, "ComputationalFlowImaging"):
            return True
        tried.append("%s (loaded, but it has no ComputationalFlowImaging filter)" % path)
        return False

    if explicit:
        if not os.path.isfile(explicit):
            raise ToolError("--plugin %s: no such file" % explicit)
        if try_path(os.path.abspath(explicit)):
            return explicit
        raise ToolError("could not load the FlowImaging plugin from --plugin: %s" % tried[0])
    try:
        ps.LoadDistributedPlugin(PLUGIN_NAME, remote=False, ns=vars(ps))
        if hasattr(ps, "ComputationalFlowImaging"):
            return "by name (PV_PLUGIN_CONFIG_FILE)"
    except Exception as e:
        tried.append("by name %r through PV_PLUGIN_CONFIG_FILE=%s (%s)"
                     % (PLUGIN_NAME, os.environ.get("PV_PLUGIN_CONFIG_FILE", "<unset>"),
                        str(e).strip().splitlines()[0] if str(e) else e))
    here = os.path.dirname(os.path.abspath(__file__))
    for parts in PLUGIN_CANDIDATES:
        pattern = os.path.normpath(os.path.join(here, *parts))
        matches = sorted(glob.glob(pattern)) if "*" in pattern else [pattern]
        for path in matches:
            if os.path.isfile(path):
                if try_path(path):
                    return path
            else:
                tried.append("%s (no such file)" % path)
    raise ToolError("the FlowImaging plugin is not loaded and could not be found; give "
                    "--plugin <build>/lib/paraview-plugins/FlowImaging/FlowImaging.so or "
                    "set PV_PLUGIN_CONFIG_FILE=<build>/lib/paraview-plugins/"
                    "flowimaging.plugins.xml. Tried:\n  " + "\n  ".join(tried))


def stem_of(path):
    base = os.path.basename(path.rstrip("/"))
    stem, ext = os.path.splitext(base)
    return stem or base


def open_input(ps, files, plot3d_q):
    if plot3d_q:
        return ps.PLOT3DReader(FileName=os.path.abspath(files[0]),
                               QFileName=[os.path.abspath(q) for q in plot3d_q])
    target = [os.path.abspath(f) for f in files]
    try:
        reader = ps.OpenDataFile(target if len(target) > 1 else target[0])
    except RuntimeError as e:
        hint = ""
        if files[0].lower().endswith((".xyz", ".bin", ".x", ".g", ".q")):
            hint = " (PLOT3D: the grid file as INPUT, the solution with --plot3d-q FILE)"
        raise ToolError("ParaView cannot read %s: %s%s"
                        % (", ".join(files), str(e).strip(), hint))
    if reader is None:
        raise ToolError("ParaView has no reader for %s" % ", ".join(files))
    return reader


def timestep_values(reader):
    try:
        reader.UpdatePipelineInformation()
        values = reader.TimestepValues
    except AttributeError:
        return []
    if values is None:
        return []
    try:
        return [float(t) for t in values]
    except TypeError:
        return [float(values)]


def choose_density(reader, name, files):
    """(association, name) of the density array, as DensityArray wants it."""
    point = {k: reader.PointData[k].GetNumberOfComponents() for k in reader.PointData.keys()}
    cell = {k: reader.CellData[k].GetNumberOfComponents() for k in reader.CellData.keys()}
    listing = "point data: %s; cell data: %s" % (", ".join(point) or "none",
                                                   ", ".join(cell) or "none")
    if name:
        for assoc, arrays in (("POINTS", point), ("CELLS", cell)):
            if name in arrays:
                if arrays[name] != 1:
                    raise ToolError("--array %s has %d components; density needs one (%s)"
                                    % (name, arrays[name], listing))
                return assoc, name
        raise ToolError("%s has no array %r (%s)" % (", ".join(files), name, listing))
    for candidate in DENSITY_NAMES:
        for assoc, arrays in (("POINTS", point), ("CELLS", cell)):
            if arrays.get(candidate) == 1:
                return assoc, candidate
    for assoc, arrays in (("POINTS", point), ("CELLS", cell)):
        for k, n in arrays.items():
            if n == 1 and k != "vtkGhostType":
                say("note: no array named like density in %s; using %s array %r (give "
                    "--array to choose)" % (files[0], assoc.lower()[:-1], k))
                return assoc, k
    hint = ""
    if not point and not cell and files[0].lower().endswith((".xyz", ".bin", ".x", ".g")):
        hint = "; a PLOT3D grid file needs its solution file: --plot3d-q FILE"
    raise ToolError("%s has no one-component array to use as density (%s)%s"
                    % (", ".join(files), listing, hint))


def select_times(times, spec, label):
    """[(index, value)] to render; [(None, None)] for an input without time steps."""
    if len(times) <= 1:
        if spec != "all":
            if not times:
                raise ToolError("--times %s: %s has no time steps"
                                % (",".join(str(s) for s in spec), label))
            if any(not isinstance(s, slice) and s not in (0, -1) for s in spec):
                raise ToolError("--times: %s has one time step (index 0)" % label)
        return [(None, times[0] if times else None)]
    n = len(times)
    if spec == "all":
        chosen = list(range(n))
    else:
        chosen = []
        for s in spec:
            if isinstance(s, slice):
                chosen.extend(range(n)[s])
            else:
                if not -n <= s < n:
                    raise ToolError("--times: index %d out of range; %s has %d time steps "
                                    "(0..%d)" % (s, label, n, n - 1))
                chosen.append(s % n)
        chosen = sorted(set(chosen))
        if not chosen:
            raise ToolError("--times selects none of the %d time steps of %s" % (n, label))
    return [(i, times[i]) for i in chosen]


# ---------------------------------------------------------------------------------------
# image files

def _numpy():
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    return np, vtk_to_numpy


def intensity_of(image):
    np, vtk_to_numpy = _numpy()
    nx, ny, _ = image.GetDimensions()
    return vtk_to_numpy(image.GetPointData().GetArray("Intensity")).astype(float).reshape(ny, nx)


def grey8_range(mode, scale, shown):
    """The values shown black and white in the 8-bit PNG (see the epilog): the image's
    display range `shown` ([lo, hi], flowimaging.display_range: the range the GUI shows it
    with); schlieren and shadowgraph in the physical scale instead the fixed [0, 2] of
    I/I0, so that I/I0 = 1 is mid grey in every image."""
    if scale == "physical" and mode in ("schlieren", "shadowgraph"):
        return [0.0, 2.0]
    return list(shown)


def units_of(mode, scale):
    if scale == "physical" and mode in ("schlieren", "shadowgraph"):
        return "I/I0"
    return {"schlieren": "rad", "shadowgraph": "1/m", "interferogram": "1",
            "opd": "m"}[mode]


def write_outputs(image, base, out_dir, want, meta, time_value):
    """Write the chosen files of one image; returns the paths written."""
    import flowimaging  # the plugin's helpers (importable once the plugin is loaded)
    np, _ = _numpy()
    written = []
    values = intensity_of(image)
    mode, scale = meta["mode"], meta["intensity_scale"]
    if want["png8"]:
        path = os.path.join(out_dir, base + ".png")
        lo, hi = grey8_range(mode, scale, flowimaging.display_range(image))
        flowimaging.write_grey_png(path, values, lo, hi)
        written.append(path)
    if want["png16"]:
        path = os.path.join(out_dir, base + "_16bit.png")
        lo, hi = float(values.min()), float(values.max())
        step = (hi - lo) / 65535.0 if hi > lo else 0.0
        pixels = np.zeros(values.shape, np.uint16) if step == 0.0 else \
            np.clip(np.rint((values - lo) / step), 0, 65535).astype(np.uint16)
        flowimaging.write_png(path, pixels)
        written.append(path)
        nx, ny, _ = image.GetDimensions()
        sidecar = {
            "png": os.path.basename(path),
            "array": "Intensity",
            "units": units_of(mode, scale),
            "mapping": "value = offset + scale * pixel",
            "offset": lo,
            "scale": step,
            "pixel_max": 65535,
            "value_min": lo,
            "value_max": hi,
            "max_error": step / 2.0,
            "rows": "PNG rows top to bottom are t from high to low (vtkPNGReader returns "
                    "them bottom-up, point (i, j) at index i + nx j as in the .vti)",
            "dimensions": [nx, ny],
            "origin": list(image.GetOrigin())[:2],
            "spacing": list(image.GetSpacing())[:2],
        }
        sidecar.update(meta)
        sidecar["field_data"] = flowimaging.field_data(image)
        jpath = os.path.join(out_dir, base + "_16bit.json")
        with open(jpath, "w") as f:
            json.dump(sidecar, f, indent=1, sort_keys=False)
            f.write("\n")
        written.append(jpath)
    if want["vti"]:
        from vtkmodules.vtkCommonCore import vtkDoubleArray
        from vtkmodules.vtkCommonDataModel import vtkImageData
        from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
        path = os.path.join(out_dir, base + ".vti")
        copy = vtkImageData()
        copy.ShallowCopy(image)
        if time_value is not None:
            # a copy of the field data, so that the pipeline's output is left as it is
            from vtkmodules.vtkCommonDataModel import vtkFieldData
            fd = vtkFieldData()
            fd.DeepCopy(image.GetFieldData())
            t = vtkDoubleArray()
            t.SetName("TimeValue")
            t.InsertNextValue(time_value)
            fd.AddArray(t)
            copy.SetFieldData(fd)
        writer = vtkXMLImageDataWriter()
        writer.SetDataModeToBinary()  # inline binary: Debian's ParaView reads it back
        writer.SetFileName(path)
        writer.SetInputData(copy)
        if not writer.Write() or not os.path.isfile(path):
            raise ToolError("could not write %s" % path)
        written.append(path)
    return written


def write_pvd(path, entries):
    """A ParaView collection of the .vti files of a time series: [(time, file)]."""
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n')
        f.write('<VTKFile type="Collection" version="0.1">\n  <Collection>\n')
        for t, name in entries:
            f.write('    <DataSet timestep="%r" part="0" file="%s"/>\n' % (t, name))
        f.write('  </Collection>\n</VTKFile>\n')


# ---------------------------------------------------------------------------------------
# ranks agree

def agree(failed):
    """True when rank 0 (the writer) or any rank failed; every rank gets the same answer
    so that all go on, or all stop, together (no rank left waiting in a collective)."""
    if SIZE <= 1:
        return bool(failed)
    from paraview import servermanager as sm
    from vtkmodules.vtkCommonCore import vtkIntArray
    from vtkmodules.vtkParallelCore import vtkCommunicator
    pm = sm.vtkProcessModule.GetProcessModule()
    if not pm.GetSymmetricMPIMode():
        # `mpirun ... pvbatch` without --sym: only rank 0 runs this script (the others
        # serve its pipeline), so there is no one to agree with
        return bool(failed)
    ctrl = pm.GetGlobalController()
    if ctrl is None or ctrl.GetNumberOfProcesses() <= 1:
        return bool(failed)
    send, recv = vtkIntArray(), vtkIntArray()
    send.InsertNextValue(1 if failed else 0)
    ctrl.AllReduce(send, recv, vtkCommunicator.MAX_OP)
    return recv.GetValue(0) != 0


# ---------------------------------------------------------------------------------------
# main

def output_formats(args):
    """The output formats asked for: 8-bit PNG when none is."""
    want = {"png8": args.png8, "png16": args.png16, "vti": args.vti}
    if not any(want.values()):
        want["png8"] = True
    return want


def check_inputs(args, parser):
    """Stop (parser.error) on missing input files and on option values that the parser's
    types cannot check alone."""
    for f in args.inputs + (args.plot3d_q or []):
        if not os.path.exists(f):
            parser.error("input file not found: %s" % f)
    if args.plot3d_q and len(args.inputs) != 1:
        parser.error("--plot3d-q needs exactly one INPUT, the PLOT3D grid file (got %d)"
                     % len(args.inputs))
    if args.cutoff_height is not None and args.cutoff_height == 0.0:
        parser.error("--cutoff-height must be > 0")
    if args.species:
        for name, k in args.species:
            try:
                float(k)
            except ValueError:
                parser.error("--species %s %s: K must be a number (m^3/kg)" % (name, k))


def input_groups(args, parser):
    """The inputs as they are imaged, with the file name stem of each group's outputs: one
    group per file, or one of all files (a file series, or a PLOT3D grid and its Q files)."""
    groups = [list(args.inputs)] if (args.series or args.plot3d_q) else [[f] for f in args.inputs]
    stems = [stem_of(g[0]) for g in groups]
    if args.series and len(args.inputs) > 1:
        # a file series blob_000.vti, blob_001.vti, ...: blob
        stems[0] = re.sub(r"[-_.]*\d+$", "", stems[0]) or stems[0]
    dup = sorted({s for s in stems if stems.count(s) > 1})
    if dup:
        parser.error("inputs with the same file name stem %s would write the same files; "
                     "image them in separate runs with different --output-dir" % ", ".join(dup))
    return groups, stems


def output_dir_failed(output_dir):
    """Rank 0 (the only writer) makes the output directory: True when that failed there."""
    if RANK != 0:
        return False
    try:
        os.makedirs(output_dir, exist_ok=True)
        if not os.access(output_dir, os.W_OK):
            raise OSError("not writable")
    except OSError as e:
        say("flowimaging_render: error: --output-dir %s: %s" % (output_dir, e), err=True)
        return True
    return False


def start_paraview(plugin):
    """paraview.simple with the plugin loaded on every rank, or None (reported) when it did
    not load on some rank."""
    import paraview.simple as ps
    try:
        load_plugin(ps, plugin)
    except ToolError as e:
        failed, message = True, str(e)
    else:
        failed, message = False, None
    if agree(failed):
        say("flowimaging_render: error: %s" % (message or "the plugin did not load on every rank"),
            err=True)
        return None
    return ps


def filter_settings(args):
    """The filter properties that the options set (the others keep the filter's defaults)."""
    settings = {}
    if args.resolution:
        settings["Resolution"] = list(args.resolution)
    if args.image_size:
        settings["ImageSize"] = list(args.image_size)
    if args.center:
        settings["UseInputCenter"] = 0
        settings["ImageCenter"] = list(args.center)
    for opt, prop in (("reference_density", "ReferenceDensity"), ("k", "GladstoneDaleConstant"),
                      ("wavelength", "Wavelength"), ("fringe_tilt", "FringeTilt"),
                      ("knife_edge_angle", "KnifeEdgeAngle"),
                      ("screen_distance", "ScreenDistance"), ("focal_length", "FocalLength"),
                      ("source_image_height", "SourceImageHeight"),
                      ("cutoff_height", "CutoffHeight"), ("supersampling", "Supersampling"),
                      ("regions", "NumberOfRegions")):
        value = getattr(args, opt)
        if value is not None:
            settings[prop] = value
    for opt, prop, table in (("scale", "IntensityScale", SCALES),
                             ("derivative_method", "DerivativeMethod", DERIVATIVES),
                             ("parallel_strategy", "ParallelStrategy", STRATEGIES),
                             ("fringe_orientation", "FringeOrientation", ORIENTATIONS)):
        value = getattr(args, opt)
        if value is not None:
            settings[prop] = table[value]
    if args.species:
        settings["Species"] = [x for name, k in args.species for x in (name, k)]
    return settings


def open_group(ps, files, run):
    """The reader of one input group, its time steps, the chosen (index, time) pairs and the
    density array, updated at the first chosen time; None (reported) when that failed on
    some rank. Every rank reads and updates the pipeline (collective work); they agree on
    the outcome, so that a rank that fails does not leave the others waiting."""
    label = ", ".join(files)
    failed, message = False, None
    try:
        reader = open_input(ps, files, run.args.plot3d_q)
        times = timestep_values(reader)
        chosen = select_times(times, run.args.times, label)
        if chosen[0][1] is not None:
            reader.UpdatePipeline(chosen[0][1])
        else:
            reader.UpdatePipeline()
        density = choose_density(reader, run.args.array, files)
    except ToolError as e:
        failed, message = True, str(e)
    if agree(failed):
        say("flowimaging_render: error: %s" % (message or "reading %s failed on another "
                                               "rank" % label), err=True)
        return None
    return reader, times, chosen, density


def make_filters(ps, reader, density, run):
    """One imaging filter on reader per mode and view: (mode, tag, direction, up, filter)."""
    filters = []
    for mode in run.modes:
        for tag, direction, up in run.views:
            props = dict(run.settings)
            props.update(Input=reader, DensityArray=list(density),
                         OpticalMode=MODES[mode], ViewDirection=direction, ViewUp=up)
            ps.SetActiveSource(reader)
            f = ps.ComputationalFlowImaging(**props)
            filters.append((mode, tag, direction, up, f))
    return filters


def write_image(image, base, run, meta, time_value):
    """Rank 0: write the chosen files of one image and report them. Returns (None, the paths
    written), or (the error message, []) when writing failed."""
    try:
        written = write_outputs(image, base, run.args.output_dir, run.want, meta, time_value)
    except (ToolError, OSError) as e:
        return str(e), []
    except Exception:  # a bug: report it, but stop all ranks cleanly
        import traceback
        traceback.print_exc(file=_stream(True))
        return "internal error while writing %s" % base, []
    for w in written:
        say("wrote %s" % w)
    return None, written


def write_pvds(pvd, output_dir):
    """Rank 0: one .pvd collection per entry of pvd. Returns (failed, files written)."""
    count = 0
    if RANK == 0:
        for name, entries in pvd.items():
            path = os.path.join(output_dir, name + ".pvd")
            try:
                write_pvd(path, entries)
            except OSError as e:
                say("flowimaging_render: error: %s: %s" % (path, e), err=True)
                return True, count
            say("wrote %s" % path)
            count += 1
    return False, count


def image_group(ps, files, stem, run):
    """Image one input group in every mode and view at each chosen time. Returns the number
    of files written, or None (reported) when some rank failed."""
    opened = open_group(ps, files, run)
    if opened is None:
        return None
    reader, times, chosen, density = opened
    label = ", ".join(files)
    filters = make_filters(ps, reader, density, run)
    series = len(times) > 1
    width = len(str(len(times) - 1))
    pvd = {}
    count = 0
    for index, t in chosen:
        for mode, tag, direction, up, f in filters:
            base = "%s_%s_%s" % (stem, mode, tag)
            if series:
                base += "_t%0*d" % (width, index)
            if t is not None:
                f.UpdatePipeline(t)
            else:
                f.UpdatePipeline()
            image = f.GetClientSideObject().GetOutputDataObject(0)
            message = None
            if RANK == 0:
                nx, ny, _ = image.GetDimensions()
                if image.GetPointData().GetArray("Intensity") is None or \
                        [nx, ny] != run.resolution:
                    message = ("the imaging filter failed for %s, mode %s, view %s%s "
                               "(see its messages above)"
                               % (label, mode, tag, "" if t is None else ", time %g" % t))
                else:
                    meta = {"input": [os.path.abspath(x) for x in files], "mode": mode,
                            "intensity_scale": run.scale, "view": tag,
                            "view_direction": direction, "view_up": up, "time_index": index,
                            "time": t}
                    message, written = write_image(image, base, run, meta,
                                                   t if series else None)
                    count += len(written)
                    if message is None and series and run.want["vti"]:
                        pvd.setdefault("%s_%s_%s" % (stem, mode, tag), []).append(
                            (t, base + ".vti"))
            if agree(message is not None):
                say("flowimaging_render: error: %s"
                    % (message or "a rank failed (see the messages above)"), err=True)
                return None
    failed, written = write_pvds(pvd, run.args.output_dir)
    count += written
    if agree(failed):
        return None
    for *_, f in filters:
        ps.Delete(f)
    ps.Delete(reader)
    return count


def main(argv=None):
    global RANK, SIZE
    RANK, SIZE = _rank_and_size()
    parser = build_parser()
    args = parser.parse_args(argv)
    want = output_formats(args)
    modes = list(dict.fromkeys(args.mode or [MODE_OF_FILTER[FILTER_DEFAULTS["OpticalMode"]]]))
    views = make_views(args, parser)
    check_inputs(args, parser)
    groups, stems = input_groups(args, parser)
    # Only rank 0 writes; a failure there must stop every rank.
    if agree(output_dir_failed(args.output_dir)):
        return 1
    ps = start_paraview(args.plugin)
    if ps is None:
        return 1
    run = argparse.Namespace(
        args=args, want=want, modes=modes, views=views, settings=filter_settings(args),
        scale=args.scale or FILTER_DEFAULTS["IntensityScale"].lower(),
        resolution=list(args.resolution or FILTER_DEFAULTS["Resolution"]))
    count = 0
    for files, stem in zip(groups, stems):
        written = image_group(ps, files, stem, run)
        if written is None:
            return 1
        count += written
    say("flowimaging_render: %d file(s) in %s" % (count, args.output_dir))
    return 0


if __name__ == "__main__":
    # Success ends the script normally (no sys.exit(0): see _Exit); failures exit non-zero.
    try:
        status = main()
    except _Exit as e:
        status = e.status
    except SystemExit:
        raise
    except BaseException:
        import traceback
        traceback.print_exc(file=_stream(True))
        _stream(True).flush()
        if SIZE > 1:
            # Other ranks may wait in a collective; leaving without MPI_Finalize makes
            # mpirun end them instead of hanging.
            os._exit(1)
        sys.exit(1)
    if status:
        sys.exit(status)
