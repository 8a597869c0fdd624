# Unit tests of the VTK-free numerical core (FlowImagingCore), one file per concept.
set(flowimaging_core_tests
  TestImagePlane.cxx
  TestCellChords.cxx
  TestRayIntegration.cxx
  TestRegionPartition.cxx
  TestCellRecords.cxx
  TestOverlapResolution.cxx
  TestDerivatives.cxx
  TestOptics.cxx
  TestDisplayRange.cxx
  TestScaleInvariance.cxx
  TestLongRays.cxx
  TestDegenerateCells.cxx
  TestRandomMeshes.cxx
  TestHugePages.cxx
  TestLatticeColumns.cxx
  TestRevolvedChords.cxx
  TestRevolvedGradients.cxx
  TestMeridianOverlaps.cxx
  TestRayMapping.cxx
  TestRefractedRays.cxx)
add_executable(FlowImagingCoreTests ${flowimaging_core_tests})
target_link_libraries(FlowImagingCoreTests PRIVATE FlowImagingCore GTest::gtest_main)

include(GoogleTest)
gtest_discover_tests(FlowImagingCoreTests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# The same tests, and the core itself, under AddressSanitizer and UndefinedBehaviorSanitizer
# (any report fails the run). Built from the core's sources, so that the instrumented
# numerics are the ones tested.
option(FLOWIMAGING_SANITIZED_CORE_TESTS "Also run the core tests under ASan and UBSan" ON)
if (FLOWIMAGING_SANITIZED_CORE_TESTS)
  include("${PROJECT_SOURCE_DIR}/Filters/Core/CoreSources.cmake")
  set(sanitized_core_sources)
  foreach (source IN LISTS flowimaging_core_sources)
    list(APPEND sanitized_core_sources "${PROJECT_SOURCE_DIR}/Filters/Core/${source}")
  endforeach ()
  add_executable(FlowImagingCoreTestsSanitized ${flowimaging_core_tests} ${sanitized_core_sources})
  target_include_directories(FlowImagingCoreTestsSanitized PRIVATE "${PROJECT_SOURCE_DIR}/Filters/Core")
  set(sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g)
  target_compile_options(FlowImagingCoreTestsSanitized PRIVATE ${sanitize_flags})
  foreach (source IN LISTS flowimaging_core_vector_sources)
    set_source_files_properties("${PROJECT_SOURCE_DIR}/Filters/Core/${source}"
      PROPERTIES COMPILE_OPTIONS "${flowimaging_core_vector_options}")
  endforeach ()
  target_link_options(FlowImagingCoreTestsSanitized PRIVATE -fsanitize=address,undefined)
  target_link_libraries(FlowImagingCoreTestsSanitized PRIVATE GTest::gtest_main)
  add_test(NAME core.AddressAndUndefinedBehaviorSanitizers COMMAND FlowImagingCoreTestsSanitized)
  set_tests_properties(core.AddressAndUndefinedBehaviorSanitizers PROPERTIES
    TIMEOUT 300
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif ()
