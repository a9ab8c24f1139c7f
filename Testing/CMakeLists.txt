# Tests. Engine tests (GoogleTest) need no VTK; the command-line, pvpython and render tests
# need the plug-in build.
find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(Cxx)
add_subdirectory(Benchmark)
if(TWISTERFORGE_ENABLE_PARAVIEW)
  add_subdirectory(Python)
  add_subdirectory(GUI)
endif()
