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
