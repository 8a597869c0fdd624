# The one list of core sources, shared by the module and the stand-alone core library.
set(flowimaging_core_sources
  ImagePlane.cxx
  CellChords.cxx
  RegionPartition.cxx
  RayIntegration.cxx
  OverlapResolution.cxx
  CellRecords.cxx
  Derivatives.cxx
  Optics.cxx
  DisplayRange.cxx
  HugePages.cxx
  LatticeColumns.cxx
  RevolvedChords.cxx
  MeridianOverlaps.cxx
  AxisymmetricIntegration.cxx
  RayMapping.cxx
  RefractedRays.cxx)

# Compile options of the core wherever it is compiled: no errno from the math functions (the
# core never reads errno), so that loops of square roots vectorise (the axisymmetric column
# profiles); and no contraction of a * b + c into fused multiply-adds, so that the
# vector clones for wider units (x86-64-v3, -v4) round as the baseline code does: the
# same bits on every machine.
set(flowimaging_core_options $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -ffp-contract=off>)
