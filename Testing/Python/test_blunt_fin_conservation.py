"""Conservation on real data read by ParaView's own PLOT3D reader (blunt fin, 40x32x32).

For parallel rays the image-plane integral of the OPD is a volume integral:

    sum_pixels OPD * pixel area  ->  K * integral (rho - rho0) dV

exactly for the filter's own piecewise-linear interpolant (up to the midpoint rule over the
pixels, which converges with pixel size). The reference is ParaView's IntegrateVariables
(point-data integral of Density and the cell-data Volume). Views along +x, -y, -z and one
oblique view, fitted image (ImageSize 0), 600 x 600 pixels.

Two interpolants are involved. IntegrateVariables integrates VTK's own representation of a
hexahedron; the filter splits every hexahedron into 12 tetrahedra coned to the centroid,
with the face diagonals chosen from world coordinates (CellChords.h), so its integral of
rho differs from VTK's by ~1e-4 relative, the same for every view. That is well
inside 0.2% for rho0 = 0. With rho0 = 1 (free stream) the integral of rho - rho0 is 28
times smaller than that of rho (a cancellation), which amplifies the same difference to
0.4 - 0.9 %: that comparison is printed as "info", and the rho0 = 1 case is checked instead
(a) by its volume term (sum of the rho0 = 0 and rho0 = 1 images' difference = K rho0 V)
and (b) on the tetrahedralised reader output (ParaView's Tetrahedralize), where the filter
and IntegrateVariables integrate the same linear interpolant.

Then both interpolants ('Linear', 'Quadratic') from the six axis directions and the oblique
view: sum OPD dA / K within 3e-4 of IntegrateVariables' mass, and opposite views (the same
rays from the two sides) equal to 1e-12.

Pixel size. The fin (y < 0.501, x > 0, the full height) is a hole in the grid whose flat
side is parallel to the image axes in the +x and -z views, where the chord length jumps by
5.7 (-z) or 13.8 (+x) across it. There the pixel sum is a midpoint rule of a step and its
error is first order: jump x 13.8 (or 5.7) x (distance of the fin side from the nearest
pixel boundary), up to ~1.6e-3 of the volume at 0.037 pixels. At 600 pixels across y
(0.0139) the side lies 0.07 (-z) and 0.1 (+x) pixels from a pixel boundary and the volume
error is 3e-5; an image of 226 rows across y (-z) gave -1.4e-3 (x 28 with rho0 = 1).
"""
import time

import numpy as np
import paraview.simple as ps
from paraview import servermanager

import flowimaging_testing as ft

T_START = time.perf_counter()
ft.load_plugin()

K = ft.K_AIR
TOL = 2e-3        # 0.2 % relative
PIXELS = 600      # 600 x 600 rays (pixels are not square unless the image is)

reader = ps.PLOT3DReader(FileName=ft.DATA + "/bluntfinxyz.bin",
                         QFileName=[ft.DATA + "/bluntfinq.bin"])
reader.UpdatePipeline()
ft.check("Density" in reader.PointData.keys(),
         "reader point arrays %s include Density" % sorted(reader.PointData.keys()))
tets = ps.Tetrahedralize(Input=reader)
tets.UpdatePipeline()


def integrals(source):
    iv = ps.IntegrateVariables(Input=source)
    iv.UpdatePipeline()
    data = servermanager.Fetch(iv)
    result = (data.GetPointData().GetArray("Density").GetValue(0),
              data.GetCellData().GetArray("Volume").GetValue(0))
    ps.Delete(iv)
    return result


INT = {"reader": integrals(reader), "tetrahedralised": integrals(tets)}
SOURCES = {"reader": reader, "tetrahedralised": tets}
for name, (irho, vol) in INT.items():
    print("     IntegrateVariables (%s): int rho dV = %.6f, Volume = %.6f, int (rho - 1) dV = %.6f"
          % (name, irho, vol, irho - vol))

bounds = np.array(reader.GetDataInformation().GetBounds(), float)
lengths = bounds[1::2] - bounds[0::2]

VIEWS = [("+x", [1, 0, 0], [0, 0, 1]), ("-y", [0, -1, 0], [0, 0, 1]),
         ("-z", [0, 0, -1], [0, 1, 0]), ("oblique", [1, -0.6, -1.3], [0.2, 1, 0])]


def opd_total(source, rho0, direction, up, resolution):
    f = ps.ComputationalFlowImaging(Input=source, OpticalMode="Optical Path Difference",
                                    DensityArray=["POINTS", "Density"], ReferenceDensity=rho0,
                                    GladstoneDaleConstant=K, ViewDirection=direction,
                                    ViewUp=up, ImageSize=[0, 0], Resolution=resolution)
    f.UpdatePipeline()
    img = ft.Image(f)
    ps.Delete(f)
    return float(img["OpticalPathDifference"].sum() * img.pixel_area), img


hex_rho_per_view = []
for vname, direction, up in VIEWS:
    d, u, v = ft.view_basis(direction, up)
    # The fitted image: the projection of the bounding box about its centre.
    W = float(np.abs(u) @ lengths)
    H = float(np.abs(v) @ lengths)
    resolution = [PIXELS, PIXELS]
    totals = {}
    for src in ("reader", "tetrahedralised"):
        irho, vol = INT[src]
        for rho0 in (0.0, 1.0):
            total, img = opd_total(SOURCES[src], rho0, direction, up, resolution)
            totals[src, rho0] = total
            if src == "reader" and rho0 == 0.0:
                size = img.field.get("ImageSize")
                ft.check(np.allclose(size, [W, H], rtol=1e-9),
                         "%s: fitted ImageSize %s == projected bounds (%.6g, %.6g)"
                         % (vname, size, W, H))
                opd = img["OpticalPathDifference"]
                print("     %s: %dx%d pixels of %.4g x %.4g; border OPD / max OPD %.2e"
                      % (vname, resolution[0], resolution[1], img.data.GetSpacing()[0],
                         img.data.GetSpacing()[1],
                         max(np.abs(opd[0]).max(), np.abs(opd[-1]).max(),
                             np.abs(opd[:, 0]).max(), np.abs(opd[:, -1]).max())
                         / np.abs(opd).max()))
            ref = K * (irho - rho0 * vol)
            rel = (total - ref) / abs(ref)
            msg = ("%s, %s, rho0 = %g: sum OPD dA = %.6e vs K int (rho - rho0) dV = %.6e,"
                   " rel diff %+.2e (|.| <= %.0e)" % (vname, src, rho0, total, ref, rel, TOL))
            if src == "reader" and rho0 == 1.0:
                print("info " + msg + " -- not checked: interpolant difference x 28 (see"
                      " the docstring)")
            else:
                ft.check(abs(rel) <= TOL, msg)
    # rho0 = 1 on the reader output, checked by its volume term: the two images differ by
    # K rho0 (chord length), whose image integral is K rho0 V.
    irho, vol = INT["reader"]
    vol_filter = (totals["reader", 0.0] - totals["reader", 1.0]) / K
    rel = (vol_filter - vol) / vol
    ft.check(abs(rel) <= TOL, "%s, reader, rho0 = 1 volume term: (sum OPD(0) - sum OPD(1)) dA / K"
             " = %.6f vs Volume %.6f, rel diff %+.2e (|.| <= %.0e)"
             % (vname, vol_filter, vol, rel, TOL))
    hex_rho_per_view.append(totals["reader", 0.0] / K)

spread = (max(hex_rho_per_view) - min(hex_rho_per_view)) / INT["reader"][0]
print("info the filter's int rho dV on the reader output over the 4 views: %s (spread %.1e"
      " relative; IntegrateVariables %.6f)"
      % (", ".join("%.4f" % x for x in hex_rho_per_view), spread, INT["reader"][0]))

# Both interpolants, seven views (the six axis directions and the oblique one), rho0 = 0:
# sum OPD dA / K within 3e-4 of IntegrateVariables' mass (their interpolants differ by
# ~1e-4, the pixel quadrature by ~3e-5 at 600^2). Opposite views image the same rays from
# the two sides (the same pixel centres, mirrored), so their sums agree to rounding: the
# imaged field does not depend on the side it is seen from.
SIX = [("+x", [1, 0, 0], [0, 0, 1]), ("-x", [-1, 0, 0], [0, 0, 1]), ("-y", [0, -1, 0], [0, 0, 1]),
       ("+y", [0, 1, 0], [0, 0, 1]), ("-z", [0, 0, -1], [0, 1, 0]), ("+z", [0, 0, 1], [0, 1, 0]),
       ("oblique", [1, -0.6, -1.3], [0.2, 1, 0])]
irho = INT["reader"][0]
for interpolation in ("Linear", "Quadratic"):
    sums = {}
    for vname, direction, up in SIX:
        f = ps.ComputationalFlowImaging(Input=reader, OpticalMode="Optical Path Difference",
                                        DensityArray=["POINTS", "Density"], ReferenceDensity=0.0,
                                        GladstoneDaleConstant=K, ViewDirection=direction,
                                        ViewUp=up, ImageSize=[0, 0], Resolution=[PIXELS, PIXELS],
                                        Interpolation=interpolation)
        f.UpdatePipeline()
        img = ft.Image(f)
        ps.Delete(f)
        sums[vname] = float(img["OpticalPathDifference"].sum() * img.pixel_area) / K
        rel = (sums[vname] - irho) / irho
        ft.check(abs(rel) <= 3e-4, "%s, %s: sum OPD dA / K = %.6f vs IntegrateVariables %.6f, "
                 "rel diff %+.2e (|.| <= 3e-4)" % (interpolation, vname, sums[vname], irho, rel))
    for axis in "xyz":
        a, b = sums["+" + axis], sums["-" + axis]
        ft.check(abs(a - b) <= 1e-12 * abs(a), "%s, +%s and -%s views: the same rays, the same "
                 "sum (rel diff %.1e <= 1e-12)" % (interpolation, axis, axis, abs(a - b) / abs(a)))
    values = np.array(list(sums.values()))
    print("info %s: the views' sums spread by %.1e of the mass (the pixel quadrature)"
          % (interpolation, (values.max() - values.min()) / irho))

print("wall time %.1f s" % (time.perf_counter() - T_START))
ft.finish()
