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
  twisterforge_host_only(${name} PRIVATE)
  gtest_discover_tests(${name} PROPERTIES LABELS "engine" DISCOVERY_TIMEOUT 60)
endfunction()

# GCC built with offload targets (Debian's, once gcc-12-offload-nvptx is installed) emits
# offload sections for every `declare target` function even without -foffload; a final link
# that sees them and is not asked to offload fails (undefined __offload_func_table). Code
# that is not offloaded says so, to compile and to link.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-foffload=disable TWISTERFORGE_HAS_FOFFLOAD_DISABLE)
function(twisterforge_host_only target scope)
  if(TWISTERFORGE_HAS_FOFFLOAD_DISABLE)
    target_compile_options(${target} PRIVATE -foffload=disable)
    target_link_options(${target} ${scope} -foffload=disable)
  endif()
endfunction()
