# Small helpers shared by the layers, in the manner of TTK's ttk_add_base_library.

# Warnings we hold our own code to.
function(twisterforge_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  endif()
endfunction()

# twisterforge_add_engine_test(NAME SOURCES ...): a GoogleTest program of the engine whose
# cases are registered one by one with ctest.
function(twisterforge_add_engine_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE TwisterForgeKernels GTest::gtest GTest::gtest_main)
  twisterforge_warnings(${name})
  twisterforge_enable_offload(${name})
  if(TWISTERFORGE_OFFLOAD_ENABLED)
    # A test of header-only device code (GradientNoise.h) calls nothing of libgomp on the host,
    # so Debian's default --as-needed drops it, and the offload image's registration, linked
    # last, then misses GOMP_offload_register_ver.
    target_link_options(${name} PRIVATE "LINKER:--no-as-needed")
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "engine" DISCOVERY_TIMEOUT 60)
endfunction()

