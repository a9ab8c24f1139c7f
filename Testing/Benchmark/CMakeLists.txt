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

# The frame bench at a tiny size (2 frames, 40 particles): its two lines parse, their figures
# are finite and consistent (frames_per_s = 1000 / frame_ms, ...). No timing is checked.
find_package(Python3 COMPONENTS Interpreter QUIET)
foreach(swirl local biot_savart)
  if(NOT Python3_EXECUTABLE)
    break()
  endif()
  add_test(NAME Bench.FramesLineParses.${swirl}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_frames.py
                   $<TARGET_FILE:twisterforge-bench> ${swirl})
  set_tests_properties(Bench.FramesLineParses.${swirl} PROPERTIES TIMEOUT 300)
endforeach()
