# Benchmarks (Documentation/performance.md). Built, never run by ctest: timings do not belong
# in unit tests.
#   twisterforge-bench   the `twisterforge bench` subcommand without VTK (the engine tool
#                        Kernels/Tools/Bench.h), for builds without ParaView (scripts/gpu-check.sh)
#   TwisterForgeBenchmarks  Google Benchmark suite of the kernels (scripts/bench.sh)
add_executable(twisterforge-bench BenchMain.cpp)
target_link_libraries(twisterforge-bench PRIVATE TwisterForgeTools)
twisterforge_warnings(twisterforge-bench)
twisterforge_enable_offload(twisterforge-bench)

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(TwisterForgeBenchmarks BenchKernels.cpp)
  target_link_libraries(TwisterForgeBenchmarks PRIVATE TwisterForgeKernels benchmark::benchmark)
  twisterforge_warnings(TwisterForgeBenchmarks)
  twisterforge_enable_offload(TwisterForgeBenchmarks)
else()
  message(STATUS "TwisterForge: Google Benchmark not found (libbenchmark-dev): no TwisterForgeBenchmarks")
endif()
