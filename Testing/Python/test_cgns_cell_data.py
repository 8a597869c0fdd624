"""Real multiblock CFD data with cell-centred density, through ParaView's CGNS reader: the
square converging-diverging nozzle of VTK's data (12 structured zones, cell-data
Density). The sum of OPD x pixel area must equal K x the volume integral of (rho - rho0)
from ParaView's IntegrateVariables: for cell data both integrate the same piecewise-
constant field, so they agree to the accuracy of the pixel sum over the footprints."""
import os

import numpy as np
import paraview.simple as ps
from paraview import servermanager as sm

import flowimaging_testing as ft

ft.load_plugin()
reader = ps.CGNSSeriesReader(FileNames=[os.path.join(ft.DATA, "sqnz_s.adf.cgns")])
reader.CellArrayStatus = ["Density"]
reader.UpdatePipeline()
info = reader.GetDataInformation()
ft.check(info.GetNumberOfCells() == 11264, "CGNS nozzle: %d cells" % info.GetNumberOfCells())

integrals = ps.IntegrateVariables(Input=reader)
integrals.UpdatePipeline()
totals = sm.Fetch(integrals)
volume = totals.GetCellData().GetArray("Volume").GetValue(0)
mass = totals.GetCellData().GetArray("Density").GetValue(0)

K = ft.K_AIR
views = [([0, 0, -1], [0, 1, 0]), ([1, 0, 0], [0, 1, 0]), ([0, 1, 0], [0, 0, 1]),
         ([0.6, -0.5, -0.62], [0, 1, 0])]
for rho0 in (0.0, 1.0):
    expected = K * (mass - rho0 * volume)
    for direction, up in views:
        ps.SetActiveSource(reader)
        f = ps.ComputationalFlowImaging(Input=reader, DensityArray=["CELLS", "Density"],
                                        OpticalMode="Optical Path Difference",
                                        ViewDirection=direction, ViewUp=up,
                                        Resolution=[400, 400], ReferenceDensity=rho0)
        image = ft.Image(f)
        total = image["OpticalPathDifference"].sum() * image.pixel_area
        rel = abs(total - expected) / abs(expected)
        ft.check(rel <= 1e-3, "view %s, rho0 %g: sum OPD dA = %.8e, K int (rho - rho0) dV = "
                 "%.8e (rel. diff %.1e <= 1e-3)" % (direction, rho0, total, expected, rel))
        ft.check(image.field["DensityArray"] == "Density (cells)" and
                 image.field["NumberOfCellsUsed"] == 11264,
                 "cell data of all 12 zones used: %s, %d cells" % (
                     image.field["DensityArray"], image.field["NumberOfCellsUsed"]))
        ps.Delete(f)

# Schlieren of cell data: no point gradients, so image-space derivatives (recorded).
ps.SetActiveSource(reader)
f = ps.ComputationalFlowImaging(Input=reader, DensityArray=["CELLS", "Density"],
                                OpticalMode="Schlieren", Resolution=[200, 100])
image = ft.Image(f)
ft.check(image.field["DerivativeMethod"] == "Image Space",
         "cell-data schlieren uses image-space derivatives (%s)" % image.field["DerivativeMethod"])
ft.check(np.isfinite(image["Deflection"]).all() and np.abs(image["Deflection"]).max() > 0,
         "the schlieren image is finite and not empty")
ft.finish()
