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
# profiles).
set(flowimaging_core_options $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
