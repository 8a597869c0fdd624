# Tests of the VTK-level classes, in C++.
add_executable(TestXMLDefaults TestXMLDefaults.cxx)
target_link_libraries(TestXMLDefaults PRIVATE FlowImaging::Filters VTK::IOXMLParser VTK::CommonCore)
add_test(NAME filters.XMLDefaults
  COMMAND TestXMLDefaults
    "${PROJECT_SOURCE_DIR}/ServerManager/FlowImagingFilter.xml"
    "${PROJECT_SOURCE_DIR}/ServerManager/FlowImagingPhantom.xml")
set_tests_properties(filters.XMLDefaults PROPERTIES TIMEOUT 60)
