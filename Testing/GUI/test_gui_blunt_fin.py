"""gui.BluntFinScreenshot: the plugin in a real ParaView window under Xvfb.

Run by pvpython (for numpy, VTK's PNG reader and the plugin's Python module, not for
ParaView's GUI itself):

    pvpython test_gui_blunt_fin.py --paraview paraview --xvfb-run xvfb-run --xwd xwd \
        --plugins-file <build>/lib/paraview-plugins/flowimaging.plugins.xml \
        --data Testing/Data --output <dir> --artefacts <dir>

1. Starts `xvfb-run -a -s "-screen 0 1280x1024x24" paraview --dr
   --test-script=gui_blunt_fin.xml --exit`: QtTesting plays the events of the XML (Tools >
   Manage Plugins > Load Selected, Filters > Flow Imaging > Computational Flow Imaging,
   Apply) and the one-line Python shell commands that call gui_steps.py (open the blunt fin,
   set the properties, a 2-D grey view, SaveScreenshot, xwd of the whole screen). ParaView
   exits by itself when the events are played (exit code 1 if one failed).
2. Checks, after the GUI is gone, what the GUI wrote: result.json (every step done, the
   plugin loaded, the 'Flow Imaging' menu category; what the plain Apply showed before any
   Python touched the display: a Slice coloured by Intensity with a grey map, range
   symmetric by show_image's rule and kept (rescale mode Never), 2-D interaction, camera
   along -z; and its screenshot: grey, the filter's image on that range; after switching to
   an interferogram and a second Apply: grey on [0, 1], camera kept), the screenshot (size, not one colour,
   not background only, the image where the camera puts it, showing the filter's own image
   with the bow shock) and the screen grab (the screenshot's picture is on the screen).
3. Keeps the screenshot, the screen grab (PNG), result.json and the GUI's log in
   --artefacts, whatever the outcome.
"""
import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "Python"))
import flowimaging_testing as ft  # noqa: E402  (the display range computed independently)
SCREEN = (1280, 1024)
GUI_TIMEOUT = 150  # s; ctest's TIMEOUT is 180
ARTEFACTS = ["bluntfin_schlieren_on_apply.png", "bluntfin_schlieren_screenshot.png", "screen.png",
             "result.json", "paraview-gui.log"]

failures = []


def say(text):
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def check(condition, message):
    say("%s %s" % ("ok  " if condition else "FAIL", message))
    if not condition:
        failures.append(message)
    return condition


def read_png(path):
    """(rows top to bottom, columns, RGB) uint8."""
    return np.ascontiguousarray(ft.read_png(path)[1][::-1, :, :3])  # VTK's rows: bottom up


def read_xwd(path):
    """An X window dump (xwd's format: a big-endian XWDFileHeader of 25 CARD32, the window
    name, the colour map, the pixels) of a TrueColor ZPixmap as (rows, columns, RGB) uint8."""
    with open(path, "rb") as f:
        data = f.read()
    h = np.frombuffer(data, dtype=">u4", count=25)
    (header_size, version, pixmap_format, depth, width, height, _xoffset, byte_order,
     _unit, _bit_order, _pad, bits_per_pixel, bytes_per_line, _visual, red_mask,
     green_mask, blue_mask, _bits_per_rgb, _entries, ncolors) = (int(v) for v in h[:20])
    if version != 7 or pixmap_format != 2 or bits_per_pixel not in (24, 32) or depth < 24:
        raise ValueError("unsupported xwd: version %d format %d depth %d bpp %d"
                         % (version, pixmap_format, depth, bits_per_pixel))
    start = header_size + 12 * ncolors
    step = bits_per_pixel // 8
    rows = np.frombuffer(data, dtype=np.uint8, count=bytes_per_line * height, offset=start)
    b = rows.reshape(height, bytes_per_line)[:, :step * width].reshape(height, width, step)
    b = b.astype(np.uint32)
    if byte_order != 0:  # MSBFirst
        b = b[..., ::-1]
    pixels = sum(b[..., i] << np.uint32(8 * i) for i in range(step))

    def channel(mask):
        shift = (mask & -mask).bit_length() - 1
        return ((pixels & mask) >> shift).astype(np.uint8)

    return np.dstack([channel(red_mask), channel(green_mask), channel(blue_mask)])


def run_gui(args, env, log_path):
    command = [args.xvfb_run, "-a", "-s", "-screen 0 %dx%dx24" % SCREEN,
               args.paraview, "--dr",
               "--test-script=" + os.path.join(HERE, "gui_blunt_fin.xml"), "--exit"]
    say("running: " + " ".join("'%s'" % c if " " in c else c for c in command))
    start = time.time()
    with open(log_path, "w") as log:
        # Its own process group: on a time-out, xvfb-run, Xvfb and paraview go together.
        process = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
        try:
            rc = process.wait(timeout=GUI_TIMEOUT)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGTERM)
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
            rc = None
    elapsed = time.time() - start
    with open(log_path, errors="replace") as log:
        text = log.read()
    say("---- paraview GUI output (%.1f s) ----" % elapsed)
    # Loguru's stack-trace lines after a signal are noise here; the rest is kept.
    say("\n".join(line for line in text.splitlines()
                   if line.strip() and not re.match(r"\s*\d+\s+0x[0-9a-f]+ ", line)))
    say("---- end of paraview GUI output ----")
    return rc, text


def check_result(result):
    check(result.get("completed") is True and not result.get("errors"),
          "every GUI step ran: %s%s" % (result.get("steps"),
                                        "".join("\n" + e for e in result.get("errors", []))))
    plugin = result.get("plugin") or ["", False]
    check(plugin[1] and plugin[0].replace("\\", "/").endswith(
        "lib/paraview-plugins/FlowImaging/FlowImaging.so"),
        "Tools > Manage Plugins loaded FlowImaging from the build: %s" % (plugin,))
    check(result.get("show_in_menu_categories") == ["Flow Imaging"],
          "the filter's definition asks for the 'Flow Imaging' menu category: %s"
          % result.get("show_in_menu_categories"))
    check(result.get("filters_made_by_menu") == ["ComputationalFlowImaging1"]
          and result.get("filter_input_is_fin") is True,
          "Filters > Flow Imaging > Computational Flow Imaging made one filter on the fin: %s"
          % result.get("filters_made_by_menu"))
    applied = result.get("applied", {})
    check(applied == {"OpticalMode": "Schlieren", "DensityArray": ["POINTS", "Density"],
                      "ReferenceDensity": 1.0, "Resolution": [400, 200]},
          "Apply kept the properties set before it: %s" % applied)
    default = result.get("default_display", {})
    check(default.get("Representation") == "Slice"
          and default.get("ColorArrayName") == ["POINTS", "Intensity"],
          "Apply shows the image as a Slice coloured by Intensity: %s" % default)
    check(result.get("image_extent") == [0, 399, 0, 199, 0, 0],
          "the output is a 400 x 200 image: extent %s" % result.get("image_extent"))


def check_apply_defaults(result, intensity):
    """What the plain Apply showed (pqFlowImagingDisplayDefaults), before show_and_screenshot
    (which saved the same image's Intensity, `intensity`, or None)."""
    facts = result.get("apply_defaults", {})
    check(facts.get("Representation") == "Slice",
          "on Apply: the image is shown as a Slice: %s" % facts.get("Representation"))
    check(facts.get("ColorArrayName") == ["POINTS", "Intensity"] and facts.get("lut_is_intensity_lut"),
          "on Apply: coloured by the point array Intensity with its colour map: %s"
          % facts.get("ColorArrayName"))
    points = np.asarray(facts.get("lut_rgb_points", []), float).reshape(-1, 4)
    check(len(points) >= 2 and np.allclose(points[:, 1], points[:, 2])
          and np.allclose(points[:, 2], points[:, 3])
          and points[:, 1].min() < 0.05 and points[:, 1].max() > 0.95,
          "on Apply: the colour map is grey, black to white (R = G = B): %s" % points.tolist())
    lo, hi = facts.get("lut_range") or [0.0, 0.0]
    shown = facts.get("display_range_field_data") or [1.0, -1.0]
    check(hi > 0 and abs(lo + hi) <= 1e-9 * hi and np.allclose([lo, hi], shown, rtol=1e-9),
          "on Apply: the schlieren range is symmetric, the filter's DisplayRange field data: "
          "%s, DisplayRange %s" % ([lo, hi], shown))
    check(facts.get("display_range_information") == shown,
          "on Apply: the DisplayRange the GUI part reads (data information) %s = the field "
          "data's %s" % (facts.get("display_range_information"), shown))
    if intensity is not None:
        expected = ft.expected_display_range(intensity, "Schlieren")
        check(np.all(np.isfinite(intensity)) and shown == expected,
              "on Apply: DisplayRange %s = +- the 99.5th percentile of |Intensity| computed "
              "here %s" % (shown, expected))
    check(facts.get("lut_rescale_mode") == "Never",
          "on Apply: ParaView keeps that range (AutomaticRescaleRangeMode %s)"
          % facts.get("lut_rescale_mode"))
    view = facts.get("view", {})
    check(facts.get("InteractionMode") == "2D" and view.get("parallel_projection") is True
          and np.allclose(view.get("direction_of_projection", [0, 0, 0]), [0, 0, -1])
          and np.allclose(view.get("view_up", [0, 0, 0]), [0, 1, 0]),
          "on Apply: 2-D interaction, camera facing the image (along -z, up +y): %s %s"
          % (facts.get("InteractionMode"), view))


def check_reapply_defaults(result):
    """The second Apply (mode switched to Interferogram): map and range set again, camera kept."""
    facts = result.get("reapply_defaults", {})
    points = np.asarray(facts.get("lut_rgb_points", []), float).reshape(-1, 4)
    check(facts.get("OpticalMode") == "Interferogram" and facts.get("Representation") == "Slice"
          and facts.get("ColorArrayName") == ["POINTS", "Intensity"],
          "second Apply (Interferogram): still a Slice coloured by Intensity: %s"
          % {k: facts.get(k) for k in ("OpticalMode", "Representation", "ColorArrayName")})
    check(len(points) >= 2 and np.allclose(points[:, 1], points[:, 2])
          and np.allclose(points[:, 2], points[:, 3])
          and facts.get("lut_range") == [0.0, 1.0] and facts.get("lut_rescale_mode") == "Never"
          and facts.get("display_range_field_data") == [0.0, 1.0],
          "second Apply: grey map on [0, 1], the interferogram's range (DisplayRange %s), "
          "kept: %s, %s" % (facts.get("display_range_field_data"), facts.get("lut_range"),
                            facts.get("lut_rescale_mode")))
    lo, hi = facts.get("intensity_range") or [1.0, 0.0]
    check(0.0 <= lo < 0.1 and 0.9 < hi <= 1.0,
          "second Apply: the filter made the interferogram (Intensity in [0, 1]): %s" % [lo, hi])
    check(np.allclose(facts.get("camera", [0.0]), result.get("camera_before_reapply", [1.0])),
          "second Apply: the camera is left as it was: %s, before %s"
          % (facts.get("camera"), result.get("camera_before_reapply")))


def check_apply_screenshot(result, shot, intensity):
    """The view as Apply left it: the image inside its rectangle is grey and is the filter's
    Intensity on the recorded range."""
    facts = result["apply_defaults"]
    w, h = facts["view"]["size"]
    check(shot.shape == (h, w, 3),
          "on Apply: screenshot is %d x %d, the view's size: %s" % (w, h, shot.shape))
    x0, y0, x1, y1 = facts["image_rect"]
    rows = np.arange(max(int(np.ceil(y0)) + 3, 0), min(int(y1) - 3, h))
    cols = np.arange(max(int(np.ceil(x0)) + 3, 0), min(int(x1) - 3, w))
    if not check(len(rows) > 50 and len(cols) > 50,
                 "on Apply: the image fills a usable part of the view: %s"
                 % [round(v, 1) for v in facts["image_rect"]]):
        return
    inner = shot[np.ix_(rows, cols)].astype(int)
    grey = ((np.abs(inner[..., 0] - inner[..., 1]) <= 2)
            & (np.abs(inner[..., 1] - inner[..., 2]) <= 2))
    check(grey.mean() > 0.99,
          "on Apply: grey pixels inside the image (%.2f%%)" % (100 * grey.mean()))
    g = inner.mean(axis=2)
    check(g.std() > 5.0, "on Apply: inside, structure, not a flat grey: std %.1f" % g.std())
    ny, nx = intensity.shape
    jj = np.clip(np.round((y1 - (rows + 0.5)) / (y1 - y0) * (ny - 1)).astype(int), 0, ny - 1)
    ii = np.clip(np.round((cols + 0.5 - x0) / (x1 - x0) * (nx - 1)).astype(int), 0, nx - 1)
    lo, hi = facts["lut_range"]
    expected = np.clip((intensity[np.ix_(jj, ii)] - lo) / (hi - lo), 0.0, 1.0)
    correlation = float(np.corrcoef(expected.ravel(), g.ravel())[0, 1])
    check(correlation > 0.9, "on Apply: the screenshot shows the filter's Intensity on the "
          "recorded range: correlation %.3f" % correlation)


def check_screenshot(result, shot, intensity):
    view = result["view"]
    w, h = view["size"]
    check(shot.shape == (h, w, 3),
          "screenshot is %d x %d, the view's size: %s" % (w, h, shot.shape))
    check(min(w, h) >= 300, "the view is a usable size: %d x %d" % (w, h))
    colours = np.unique(shot.reshape(-1, 3), axis=0)
    check(len(colours) > 1, "screenshot is not a single colour: %d colours" % len(colours))

    background = np.round(255.0 * np.asarray(view["background"])).astype(int)
    corners = shot[[0, 0, -1, -1], [0, -1, 0, -1]].astype(int)
    check(np.abs(corners - background).max() <= 4,
          "the corners are the view's background %s: %s" % (background.tolist(),
                                                            corners.tolist()))
    off_background = np.abs(shot.astype(int) - background).max(axis=2) > 6
    fraction = off_background.mean()
    check(fraction > 0.3, "%.0f%% of the pixels differ from the background" % (100 * fraction))

    # The image where the parallel camera puts it (3 pixels' slack at its edges).
    x0, y0, x1, y1 = result["image_rect"]
    inner = shot[int(np.ceil(y0)) + 3:int(y1) - 3, int(np.ceil(x0)) + 3:int(x1) - 3]
    outer = np.ones((h, w), bool)
    outer[max(int(y0) - 3, 0):int(np.ceil(y1)) + 3, max(int(x0) - 3, 0):int(np.ceil(x1)) + 3] = False
    check(inner.size > 0.3 * shot.size, "image region %s covers %.0f%% of the screenshot"
          % ([round(v, 1) for v in result["image_rect"]], 100.0 * inner.size / shot.size))
    check((~off_background[outer]).mean() > 0.99,
          "outside the image region: background (%.2f%%)"
          % (100 * (~off_background[outer]).mean()))
    inner_i = inner.astype(int)
    grey = (np.abs(inner_i[..., 0] - inner_i[..., 1]) <= 2) & (np.abs(inner_i[..., 1] - inner_i[..., 2]) <= 2)
    check(grey.mean() > 0.99, "inside: grey pixels, the Grayscale map (%.2f%%)" % (100 * grey.mean()))
    g = inner_i.mean(axis=2)
    median, std = float(np.median(g)), float(g.std())
    dark, bright = int((g < 64).sum()), int((g > 192).sum())
    check(abs(median - 127.5) < 12,
          "the free stream (no deflection) is mid grey on the symmetric map: median %.1f" % median)
    check(std > 5.0 and len(np.unique(np.round(g))) > 64,
          "inside: structure, not a flat grey: std %.1f, %d grey levels"
          % (std, len(np.unique(np.round(g)))))
    check(dark > 100 and bright > 100,
          "the bow shock deflects both ways: %d dark and %d bright pixels" % (dark, bright))

    # The picture is the filter's image: sample the Intensity array at each pixel's centre
    # (point data: nearest point) and compare with the grey shown.
    ny, nx = intensity.shape
    rows = np.arange(int(np.ceil(y0)) + 3, int(y1) - 3)
    cols = np.arange(int(np.ceil(x0)) + 3, int(x1) - 3)
    jj = np.clip(np.round((y1 - (rows + 0.5)) / (y1 - y0) * (ny - 1)).astype(int), 0, ny - 1)
    ii = np.clip(np.round((cols + 0.5 - x0) / (x1 - x0) * (nx - 1)).astype(int), 0, nx - 1)
    lo, hi = result["colour_range"]
    expected = np.clip((intensity[np.ix_(jj, ii)] - lo) / (hi - lo), 0.0, 1.0)
    correlation = float(np.corrcoef(expected.ravel(), g.ravel())[0, 1])
    check(correlation > 0.9,
          "the screenshot shows the filter's Intensity, upright: correlation %.3f" % correlation)
    flipped = float(np.corrcoef(expected[::-1].ravel(), g.ravel())[0, 1])
    check(flipped < correlation - 0.2,
          "and not upside down: correlation with the flipped image %.3f" % flipped)


def check_screen(screen, shot):
    check(screen.shape == (SCREEN[1], SCREEN[0], 3),
          "the screen grab is the whole %d x %d Xvfb screen: %s" % (SCREEN + (screen.shape,)))
    colours = len(np.unique(screen.reshape(-1, 3), axis=0))
    check(colours > 16, "the screen is not blank: %d colours" % colours)
    # The view on the screen shows what the screenshot shows: find a 48 x 48 patch of the
    # screenshot with the most structure (the shock) in the screen grab.
    g = shot.astype(np.float64).mean(axis=2)
    k = 48
    best, where = -1.0, (0, 0)
    for r in range(0, g.shape[0] - k, k // 2):
        for c in range(0, g.shape[1] - k, k // 2):
            s = g[r:r + k, c:c + k].std()
            if s > best:
                best, where = s, (r, c)
    r, c = where
    patch = shot[r:r + k, c:c + k].astype(np.int16)
    sg = screen.astype(np.int16)
    # Candidates: where the screen matches the patch's top-left and centre pixels (within
    # 3 per channel); then the whole patch, on average within 3.
    def near(colour):
        return np.abs(sg - colour).max(axis=2) <= 3
    m = k // 2
    both = near(patch[0, 0])[:-k, :-k] & near(patch[m, m])[m:-k + m, m:-k + m]
    candidates = np.argwhere(both)
    found = None
    for y, x in candidates:
        if y + k > sg.shape[0] or x + k > sg.shape[1]:
            continue
        if np.abs(sg[y:y + k, x:x + k] - patch).mean() < 3.0:
            found = (int(x - c), int(y - r))
            break
    check(found is not None,
          "the screenshot's picture (its %dx%d patch at %s, the shock) is on the screen%s"
          % (k, k, (c, r), "" if found is None else ": the view's top left at %s" % (found,)))
    return found


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--paraview", required=True)
    parser.add_argument("--xvfb-run", required=True)
    parser.add_argument("--xwd", default="xwd")
    parser.add_argument("--plugins-file", required=True)
    parser.add_argument("--data", required=True)
    parser.add_argument("--output", required=True)
    parser.add_argument("--artefacts", required=True)
    args = parser.parse_args()
    # The plugin here too (PV_PLUGIN_CONFIG_FILE), for its Python module's PNG writer.
    ft.load_plugin()
    global flowimaging
    import flowimaging

    shutil.rmtree(args.output, ignore_errors=True)
    os.makedirs(args.output)
    os.makedirs(args.artefacts, exist_ok=True)
    for name in ARTEFACTS:  # none left from an earlier run
        if os.path.exists(os.path.join(args.artefacts, name)):
            os.remove(os.path.join(args.artefacts, name))
    env = dict(os.environ)
    runtime = tempfile.mkdtemp(prefix="flowimaging-gui-")  # 0700, as Qt wants
    env.update({
        "PV_PLUGIN_CONFIG_FILE": args.plugins_file,
        "FLOWIMAGING_DATA": os.path.abspath(args.data),
        "FLOWIMAGING_GUI_OUTPUT": os.path.abspath(args.output),
        "FLOWIMAGING_GUI_DIR": HERE,
        "FLOWIMAGING_XWD": args.xwd,
        "XDG_RUNTIME_DIR": runtime,
        "XDG_CONFIG_HOME": os.path.join(runtime, "config"),  # no user settings either way
        "PQOBJECTNAMING_MATCH_LIMIT": "10",
    })
    env.pop("DISPLAY", None)
    env.pop("PV_PLUGIN_PATH", None)

    log_path = os.path.join(args.output, "paraview-gui.log")
    try:
        rc, log = run_gui(args, env, log_path)
    finally:
        shutil.rmtree(runtime, ignore_errors=True)
    check(rc is not None, "the GUI exited by itself within %d s (if not: a QtTesting event "
          "failed inside a modal dialog, e.g. the plugin manager, which then waits forever; "
          "see its 'critical' message above)" % GUI_TIMEOUT)
    check(rc == 0, "paraview exited with 0 (every QtTesting event played): %s" % rc)
    check('Test  "gui_blunt_fin.xml" is finished. Success =  true' in log,
          "QtTesting reports the event script a success")
    errors = [line.strip() for line in log.splitlines() if "ERR|" in line]
    check(not errors, "no VTK/ParaView error messages in the GUI's output%s"
          % "".join("\n  " + e for e in errors))

    result_path = os.path.join(args.output, "result.json")
    result = {}
    if check(os.path.exists(result_path), "the GUI wrote result.json"):
        with open(result_path) as f:
            result = json.load(f)
        check_result(result)
        intensity_path = os.path.join(args.output, "intensity.npy")
        check_apply_defaults(result, np.load(intensity_path)
                             if os.path.exists(intensity_path) else None)
        check_reapply_defaults(result)

    apply_path = os.path.join(args.output, "bluntfin_schlieren_on_apply.png")
    if check(os.path.exists(apply_path), "the screenshot on Apply exists: %s" % apply_path) \
            and "apply_defaults" in result and os.path.exists(os.path.join(args.output, "intensity.npy")):
        check_apply_screenshot(result, read_png(apply_path),
                               np.load(os.path.join(args.output, "intensity.npy")))

    shot_path = os.path.join(args.output, "bluntfin_schlieren_screenshot.png")
    shot = None
    if check(os.path.exists(shot_path), "the screenshot exists: %s" % shot_path) and "view" in result:
        shot = read_png(shot_path)
        check_screenshot(result, shot, np.load(os.path.join(args.output, "intensity.npy")))

    xwd_path = os.path.join(args.output, "screen.xwd")
    if check(os.path.exists(xwd_path), "the GUI grabbed the whole screen (xwd)"):
        screen = read_xwd(xwd_path)
        flowimaging.write_png(os.path.join(args.output, "screen.png"), screen[::-1])
        os.remove(xwd_path)
        if shot is not None:
            check_screen(screen, shot)

    for name in ARTEFACTS:
        path = os.path.join(args.output, name)
        if os.path.exists(path):
            shutil.copy(path, os.path.join(args.artefacts, name))
    say("artefacts kept in %s" % args.artefacts)

    if failures:
        say("%d check(s) failed:" % len(failures))
        for f in failures:
            say("  - " + f.splitlines()[0])
        sys.exit(1)
    say("all checks passed")


if __name__ == "__main__":
    main()
