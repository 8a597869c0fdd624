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

# The core sources with vector kernels (the axisymmetric column profiles), and their
# compile options wherever they are compiled: no errno from the math functions (the core
# never reads errno), so that loops of square roots vectorise; and no contraction of
# a * b + c into fused multiply-adds, so that their vector clones for wider units
# (x86-64-v3, -v4) round as the baseline code does: the same bits on every machine. Only
# these files: the other sources' code, and so their bits, stay as they are.
set(flowimaging_core_vector_sources AxisymmetricIntegration.cxx)
set(flowimaging_core_vector_options $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -ffp-contract=off>)
