"""The Hypersonic Sphere phantom (ObjectType 3): a sphere in a Mach-15 stream, its bow shock
placed by Billig's correlations, Rankine-Hugoniot jump densities behind it (the paper's
second experiment).

The reference numbers are computed here from the textbook forms, independently of the
plugin (which uses algebraically rearranged ones):
  Delta/R = 0.143 exp(3.24/M^2),  Rc/R = 1.143 exp(0.54/(M-1)^1.2),
  x_s(y) = R + Delta - Rc cot^2(beta) [sqrt(1 + y^2 tan^2(beta)/Rc^2) - 1],  beta = asin(1/M),
  x upstream of the centre along -FlowDirection, y the distance from the axis; behind the
  shock rho/rho_inf = (g+1) Mn^2 / ((g-1) Mn^2 + 2), Mn = M sin(theta), theta the angle of
  the shock tangent (slope dx_s/dy, differentiated here) to the axis at the same y.

Checks: every point of every grid kind (default Dimensions 80^3, also split into 3 pieces
as MPI ranks get them) against that model; on the axis (i) the jump equals the normal-shock
ratio, (ii) it sits at Billig's stand-off within a cell (also through the interpolant, on
the warped grids); (iii) far from the axis the jump tends to the Mach-wave limit 1 and the
local shock angle it implies to the Mach angle; (iv) images across the flow: the outer edge
of the OPD (first non-zero pixel of each row) lies on the projected shock curve within two
pixels, vertex s = cx - (R + Delta), and the shadowgraph's max |Laplacian| of each row
ahead of the body lies on that curve too.
"""
import math
import time

import numpy as np
import paraview.simple as ps
from paraview import servermanager as sm
from vtkmodules.util.numpy_support import vtk_to_numpy

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()

M, GAMMA = 15.0, 1.4
RHO_INF = 0.1           # free-stream density = BackgroundDensity (= ReferenceDensity)
R = 0.8                 # sphere radius (Width): stand-off 0.116 = 4.6 cells
N = 80                  # default Dimensions
H = 2.0 / (N - 1)       # grid spacing over the default Bounds [-1, 1]^3
# The axis on a lattice line: y = z = the coordinate of point 40 (as the source computes it).
C_AXIS = -1.0 + 40 * (2.0 / (N - 1))
CENTER = [0.15, C_AXIS, C_AXIS]
FLOW = [1.0, 0.0, 0.0]
GRIDS = ["Image Data", "Curvilinear Multiblock", "Unstructured Tetrahedra"]
WARP = 0.08
EXACT = 1e-12


# ---------------------------------------------------------------------------------------
# The reference model (textbook forms).
def billig(radius, mach=M):
    delta = 0.143 * radius * math.exp(3.24 / mach ** 2)
    rc = 1.143 * radius * math.exp(0.54 / (mach - 1.0) ** 1.2)
    return delta, rc


def shock_x(y, radius, mach=M):
    delta, rc = billig(radius, mach)
    beta = math.asin(1.0 / mach)
    tb = math.tan(beta)
    return radius + delta - rc / tb ** 2 * (np.sqrt(1.0 + (y * tb / rc) ** 2) - 1.0)


def jump_ratio(mn, gamma=GAMMA):
    return (gamma + 1.0) * mn ** 2 / ((gamma - 1.0) * mn ** 2 + 2.0)


def post_shock_ratio(y, radius, mach=M, gamma=GAMMA):
    """rho2/rho1 of the oblique shock at the shock point at distance y from the axis."""
    delta, rc = billig(radius, mach)
    tb = math.tan(math.asin(1.0 / mach))
    slope = (rc / tb ** 2) * (y * tb ** 2 / rc ** 2) / np.sqrt(1.0 + (y * tb / rc) ** 2)
    theta = np.arctan2(1.0, slope)   # angle between the shock tangent and the axis
    return jump_ratio(mach * np.sin(theta), gamma)


def axis_coords(points, center, flow=FLOW):
    f = np.asarray(flow, float) / np.linalg.norm(flow)
    d = points - np.asarray(center, float)
    along = d @ f
    perp = d - along[:, None] * f
    return -along, np.linalg.norm(perp, axis=1), np.linalg.norm(d, axis=1)


def model(points, radius=R, center=CENTER, flow=FLOW, mach=M, gamma=GAMMA):
    """rho / rho_inf at the points, and the mask of the points behind the shock."""
    x, y, r = axis_coords(points, center, flow)
    behind = (x <= shock_x(y, radius, mach)) & (r >= radius)
    return np.where(behind, post_shock_ratio(y, radius, mach, gamma), 1.0), behind


DELTA, RC = billig(R)
NORMAL = jump_ratio(M)   # normal-shock ratio (g+1) M^2 / ((g-1) M^2 + 2)
ft.say("Billig, M = %g, R = %g: Delta = %.6f (%.4f R), Rc = %.6f (%.4f R); normal-shock "
       "rho2/rho1 = %.10f (gamma %g)" % (M, R, DELTA, DELTA / R, RC, RC / R, NORMAL, GAMMA))
ft.check(abs(NORMAL - 540.0 / 92.0) < 1e-14, "normal-shock ratio 2.4*225/(0.4*225+2) = 540/92")


def phantom(grid, **kw):
    props = dict(ObjectType="Hypersonic Sphere", GridType=grid, WarpAmplitude=WARP,
                 BackgroundDensity=RHO_INF, Center=CENTER, Width=R, MachNumber=M,
                 SpecificHeatRatio=GAMMA, FlowDirection=FLOW)
    props.update(kw)
    src = ps.FlowImagingPhantom(**props)
    src.UpdatePipeline()
    return src


def blocks(data):
    """(points, density) of every non-empty block of a phantom output."""
    out = []
    for b in range(data.GetNumberOfBlocks()):
        block = data.GetBlock(b)
        if block is None or block.GetNumberOfPoints() == 0:
            continue
        rho = vtk_to_numpy(block.GetPointData().GetArray("Density")).astype(float)
        if block.IsA("vtkImageData"):
            # origin + index * spacing, as the source evaluates it
            e = block.GetExtent()
            o, h = block.GetOrigin(), block.GetSpacing()
            axes = [o[a] + np.arange(e[2 * a], e[2 * a + 1] + 1) * h[a] for a in range(3)]
            Z, Y, X = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
            pts = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
        else:
            pts = vtk_to_numpy(block.GetPoints().GetData()).astype(float)
        out.append((pts, rho))
    return out


def check_model(data, what, rho_inf=RHO_INF, **kw):
    worst, n, wrong, layer = 0.0, 0, 0, 0
    for pts, rho in blocks(data):
        ratio, behind = model(pts, **kw)
        diff = np.abs(rho - rho_inf * ratio)
        worst = max(worst, float(diff.max()) / (rho_inf * NORMAL))
        wrong += int(np.count_nonzero(diff > EXACT * rho_inf * NORMAL))
        n += len(rho)
        layer += int(np.count_nonzero(behind))
    ft.check(n > 0 and wrong == 0 and worst <= EXACT,
             "%s: density == rho_inf * model at all %d points (%d behind the shock): "
             "max |diff| / rho_max %.1e, %d differ" % (what, n, layer, worst, wrong))
    return n, layer


# ---------------------------------------------------------------------------------------
# 1. Every grid kind, whole and in 3 pieces (as 3 MPI ranks ask for them).
sources = {}
for grid in GRIDS:
    src = phantom(grid)
    sources[grid] = src
    data = sm.Fetch(src)
    n, layer = check_model(data, "[%s, %d^3]" % (grid, N))
    rho = np.concatenate([r for _, r in blocks(data)])
    ft.check(abs(rho.min() - RHO_INF) <= EXACT * RHO_INF
             and rho.max() <= RHO_INF * NORMAL * (1 + EXACT)
             and rho.max() >= RHO_INF * NORMAL * 0.99,
             "[%s] density range [%.6g, %.6g] within [rho_inf, normal-shock rho2] = [%g, %.6g]"
             % (grid, rho.min(), rho.max(), RHO_INF, RHO_INF * NORMAL))
    cells = sum(data.GetBlock(b).GetNumberOfCells() for b in range(data.GetNumberOfBlocks()))

    piece_src = phantom(grid)   # its own VTK object, driven piece by piece below
    algo = piece_src.GetClientSideObject()
    piece_cells = 0
    for p in range(3):
        algo.UpdatePiece(p, 3, 0)
        out = algo.GetOutputDataObject(0)
        check_model(out, "[%s, piece %d of 3]" % (grid, p))
        piece_cells += sum(out.GetBlock(b).GetNumberOfCells()
                           for b in range(out.GetNumberOfBlocks()) if out.GetBlock(b))
    ft.check(piece_cells == cells, "[%s] 3 pieces hold %d cells, the whole %d"
             % (grid, piece_cells, cells))
    ps.Delete(piece_src)

# Another stream: M = 6, gamma = 5/3, an oblique, unnormalised flow direction, rho_inf 1.3.
other = dict(MachNumber=6.0, SpecificHeatRatio=5.0 / 3.0, FlowDirection=[1.0, -2.0, 0.5],
             BackgroundDensity=1.3, Center=[0.1, 0.2, -0.1], Width=0.35)
src = phantom("Curvilinear Multiblock", **other)
check_model(sm.Fetch(src), "[M 6, gamma 5/3, flow (1, -2, 0.5), curvilinear]", rho_inf=1.3,
            radius=0.35, center=other["Center"], flow=other["FlowDirection"], mach=6.0,
            gamma=5.0 / 3.0)
ps.Delete(src)

# Invalid settings: an error naming the property, and an empty output.
for bad, word in ((dict(MachNumber=1.0), "MachNumber"), (dict(MachNumber=1.0 + 1e-6), "MachNumber"),
                  (dict(SpecificHeatRatio=1.0), "SpecificHeatRatio"),
                  (dict(SpecificHeatRatio=1.8), "SpecificHeatRatio"),
                  (dict(FlowDirection=[0, 0, 0]), "FlowDirection"),
                  (dict(BackgroundDensity=0.0), "BackgroundDensity")):
    src = ps.FlowImagingPhantom(ObjectType="Hypersonic Sphere", GridType="Image Data",
                                Dimensions=[8, 8, 8], **bad)
    out, text = ft.run_capturing(src)
    ft.check(out.GetNumberOfBlocks() == 0 and word in text,
             "%s rejected: %d blocks, error names %s" % (bad, out.GetNumberOfBlocks(), word))
    ps.Delete(src)

# ---------------------------------------------------------------------------------------
# 2. The axis (Image Data: the lattice line j = k = 40 is the axis, y = 0 exactly).
data = sm.Fetch(sources["Image Data"]).GetBlock(0)
rho = vtk_to_numpy(data.GetPointData().GetArray("Density")).reshape(N, N, N)  # [k, j, i]
line = rho[40, 40, :] / RHO_INF
xs = -1.0 + np.arange(N) * (2.0 / (N - 1))
x_vertex = CENTER[0] - (R + DELTA)          # flow along +x: the shock stands at smaller x
first = int(np.argmax(line > 1.0))          # first point behind the shock, going downstream
ft.check(np.all(line[:first] == 1.0), "axis upstream of the shock: rho == rho_inf at %d points"
         % first)
ft.check(abs(line[first] - NORMAL) <= EXACT * NORMAL,
         "(i) axis jump rho2/rho1 = %.12f == normal-shock %.12f" % (line[first], NORMAL))
inside = np.abs(xs - CENTER[0]) < R
ahead = (line > 1.0) & (xs < CENTER[0] - R)
wake = (line > 1.0) & (xs > CENTER[0] + R)
ft.check(np.all(np.abs(line[ahead | wake] - NORMAL) <= EXACT * NORMAL)
         and np.count_nonzero(ahead) >= 2 and np.all(line[xs > CENTER[0] + R] > 1.0),
         "axis shock layer (%d points) and wake (%d points) at the normal-shock value"
         % (np.count_nonzero(ahead), np.count_nonzero(wake)))
ft.check(np.all(line[inside] == 1.0), "axis inside the body: rho == rho_inf (%d points)"
         % np.count_nonzero(inside))
ft.check(xs[first - 1] < x_vertex <= xs[first],
         "(ii) the jump [%.5f, %.5f] brackets Billig's vertex x = %.5f" %
         (xs[first - 1], xs[first], x_vertex))
standoff = (CENTER[0] - R) - 0.5 * (xs[first - 1] + xs[first])
ft.check(abs(standoff - DELTA) <= H, "(ii) stand-off of the field %.5f vs Billig %.5f: "
         "|diff| %.5f <= h = %.5f" % (standoff, DELTA, abs(standoff - DELTA), H))

# The same through the interpolant on every grid (warped cells: tolerance a cell, stretched).
for grid in GRIDS:
    probe = ps.PlotOverLine(Input=sources[grid], Point1=[-1.0, C_AXIS, C_AXIS],
                            Point2=[CENTER[0] - R, C_AXIS, C_AXIS],
                            SamplingPattern="Sample Uniformly", Resolution=4000)
    probe.UpdatePipeline()
    pd = sm.Fetch(probe)
    px = vtk_to_numpy(pd.GetPoints().GetData())[:, 0]
    prho = vtk_to_numpy(pd.GetPointData().GetArray("Density")) / RHO_INF
    valid = vtk_to_numpy(pd.GetPointData().GetArray("vtkValidPointMask")) > 0
    px, prho = px[valid], prho[valid]
    half = int(np.argmax(prho >= 0.5 * (1.0 + NORMAL)))
    x_half = px[half]
    tol = H * (1.0 + math.pi * WARP) if grid != "Image Data" else H
    ft.check(abs(x_half - x_vertex) <= tol,
             "(ii) [%s] interpolated axis density reaches half the jump at x = %.5f, Billig's "
             "vertex %.5f: |diff| %.5f <= %.5f" % (grid, x_half, x_vertex,
                                                   abs(x_half - x_vertex), tol))
    ps.Delete(probe)

# ---------------------------------------------------------------------------------------
# 3. Far from the axis: a small sphere far upstream, so that the shock reaches y >> M Rc in
#    the box. Along lines normal to the axis (j outwards, plane k = 40) at stations
#    downstream, the outermost point behind the shock carries the jump of the shock there.
R_SMALL = 0.001
C_SMALL = [-0.95, C_AXIS, C_AXIS]
small = phantom("Image Data", Width=R_SMALL, Center=C_SMALL)
d_small = sm.Fetch(small)
check_model(d_small, "[small sphere R = %g, Image Data]" % R_SMALL, radius=R_SMALL,
            center=C_SMALL)
rs = vtk_to_numpy(d_small.GetBlock(0).GetPointData().GetArray("Density")).reshape(N, N, N) / RHO_INF
jumps = []
for i in (20, 40, 60, N - 1):
    col = rs[40, 40:, i]                      # y = xs[40:] - C_AXIS outwards
    ys = xs[40:] - C_AXIS
    last = int(np.nonzero(col > 1.0)[0].max())
    x_up = C_SMALL[0] - xs[i]                 # upstream coordinate of the station
    ys_shock = float(np.interp(-x_up, -shock_x(np.linspace(0, 2, 20001), R_SMALL),
                               np.linspace(0, 2, 20001)))
    ft.check(ys[last] <= ys_shock < ys[last + 1] and np.all(col[last + 1:] == 1.0),
             "(iii) station x = %.3f: shock at y = %.4f between the points %.4f and %.4f"
             % (xs[i], ys_shock, ys[last], ys[last + 1]))
    jumps.append((xs[i], ys[last], col[last]))
ft.check(all(a[2] > b[2] for a, b in zip(jumps, jumps[1:])),
         "(iii) the jump falls downstream: %s" % ", ".join("%.4f" % j[2] for j in jumps))
x_far, y_far, r_far = jumps[-1]
mn_far = math.sqrt(2.0 * r_far / ((GAMMA + 1.0) - (GAMMA - 1.0) * r_far))  # RH inverted
theta_far = math.degrees(math.asin(mn_far / M))
beta = math.degrees(math.asin(1.0 / M))
ft.check(r_far - 1.0 < 0.03 and abs(r_far - post_shock_ratio(y_far, R_SMALL)) <= EXACT,
         "(iii) far field, y = %.3f = %.0f Rc: jump %.4f (Mach-wave limit 1)"
         % (y_far, y_far / billig(R_SMALL)[1], r_far))
ft.check(abs(theta_far - beta) / beta < 0.03,
         "(iii) local shock angle from the jump %.3f deg vs Mach angle %.3f deg"
         % (theta_far, beta))
ps.Delete(small)

# ---------------------------------------------------------------------------------------
# 4. Images across the flow (view along -z, up y; flow along +x), image centre IC:
#    s = x - IC_x, t = y - IC_y = y - cy. 64^2 pixels of 0.025, about a cell (0.0253).
PX = 64
W = 1.6
PIX = W / PX
IC = [-0.1, C_AXIS, 0.0]


def image(src, mode, derivatives="Field Space"):
    f = ps.ComputationalFlowImaging(Input=src, DensityArray=["POINTS", "Density"],
                                    OpticalMode=mode, ReferenceDensity=RHO_INF,
                                    GladstoneDaleConstant=ft.K_AIR, ImageSize=[W, W],
                                    UseInputCenter=0, ImageCenter=IC,
                                    Resolution=[PX, PX], DerivativeMethod=derivatives)
    f.UpdatePipeline()
    result = ft.Image(f)
    ps.Delete(f)
    return result


for grid in GRIDS:
    tag = "[%s]" % grid
    img = image(sources[grid], "Optical Path Difference")
    opd = img["OpticalPathDifference"]
    s = img.S[0]
    t = img.T[:, 0]
    edge = CENTER[0] - shock_x(np.abs(t), R) - IC[0]   # projected shock curve s(t)
    rows = np.nonzero(edge > s[0] + 2 * PIX)[0]
    worst = 0.0
    for j in rows:
        nz = np.nonzero(opd[j] > 1e-9 * opd.max())[0]
        worst = max(worst, abs(s[nz[0]] - edge[j]) / PIX if len(nz) else np.inf)
    ft.check(len(rows) == PX and worst <= 2.0,
             "(iv) OPD outer edge on the projected shock s = cx - x_s(|t|) in all %d rows "
             "%s: worst %.2f pixels <= 2" % (len(rows), tag, worst))
    axis_rows = np.argsort(np.abs(t))[:2]
    for j in axis_rows:
        nz = np.nonzero(opd[j] > 1e-9 * opd.max())[0]
        s_vertex = x_vertex - IC[0]
        ft.check(abs(s[nz[0]] - s_vertex) <= 2 * PIX + abs(edge[j] - s_vertex),
                 "(iv) row t = %+.4f %s: first non-zero OPD at s = %.4f, shock vertex "
                 "s = cx - (R + Delta) - IC_x = %.4f" % (t[j], tag, s[nz[0]], s_vertex))

    # Shadowgraph: I/I0 = 1 - L lap(OPD). The shock's edge is a dark line (lap > 0) with a
    # bright one (lap < 0) just behind it. Searched ahead of the body only: s short of the
    # sampled sphere's projected rim (radius R plus one, possibly stretched, cell) by a pixel.
    r_eff = R + (1.0 + math.pi * WARP) * H
    for method in ("Image Space", "Field Space"):
        img = image(sources[grid], "Shadowgraph", method)
        lap = img["LaplacianOPD"]
        worst_abs, worst_dark, bright, counted = 0.0, 0.0, 0, 0
        for j in range(PX):
            ahead = s < CENTER[0] - IC[0] - math.sqrt(max(r_eff ** 2 - t[j] ** 2, 0.0)) - PIX
            if abs(t[j]) >= r_eff:
                ahead[:] = True
            row = np.where(ahead, lap[j], 0.0)
            k_abs, k_dark = int(np.argmax(np.abs(row))), int(np.argmax(row))
            worst_abs = max(worst_abs, abs(s[k_abs] - edge[j]) / PIX)
            worst_dark = max(worst_dark, abs(s[k_dark] - edge[j]) / PIX)
            bright += int(row[k_dark] > 0 and row[k_dark + 1:k_dark + 4].min() < 0)
            counted += 1
        what = "in %d rows %s, %s derivatives" % (counted, tag, method.lower())
        # Image space: the Laplacian of the OPD image, whose edge is within 2 pixels (above).
        # Field space: the gradients of the piecewise-linear field spread the jump over the
        # cells next to it, the Laplacian over their neighbours too: 2.5 pixels (measured
        # 1.26, 1.33 and 1.95 pixels on the image, curvilinear and tetrahedral grids).
        tol = 2.0 if method == "Image Space" else 2.5
        if method == "Image Space":
            ft.check(worst_abs <= tol, "(iv) shadowgraph max |lap OPD| ahead of the body on the "
                     "shock curve %s: worst %.2f pixels <= %g" % (what, worst_abs, tol))
        ft.check(worst_dark <= tol, "(iv) shadowgraph dark line (max lap OPD > 0) on the shock "
                 "curve %s: worst %.2f pixels <= %g" % (what, worst_dark, tol))
        ft.check(bright >= 0.9 * counted, "(iv) bright line (lap OPD < 0) within 3 pixels behind "
                 "the dark one %s: %d rows >= 90%%" % (what, bright))

for src in sources.values():
    ps.Delete(src)
ft.say("wall time %.1f s" % (time.perf_counter() - T_START))
ft.finish()
