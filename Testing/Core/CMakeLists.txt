# Unit tests of the VTK-free numerical core (FlowImagingCore), one file per concept.
add_executable(FlowImagingCoreTests
  TestImagePlane.cxx
  TestCellChords.cxx
  TestRayIntegration.cxx
  TestRegionPartition.cxx
  TestDerivatives.cxx
  TestOptics.cxx)
target_link_libraries(FlowImagingCoreTests PRIVATE FlowImagingCore GTest::gtest_main)

include(GoogleTest)
gtest_discover_tests(FlowImagingCoreTests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
