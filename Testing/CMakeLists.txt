# Every test of the project, registered with ctest.
find_package(GTest REQUIRED)
add_subdirectory(Core)
add_subdirectory(Filters)
add_subdirectory(Python)
