# The engine's tools (plain C++, no VTK): the bench (Bench.h) and the command-line flags on CLI11
# (Flags.h) that twisterforge (Filters/CommandLine) and twisterforge-bench (Testing/Benchmark)
# share. A small static library on the engine; both programs link it.
add_library(TwisterForgeTools STATIC Bench.cpp Bench.h Flags.h)
target_include_directories(TwisterForgeTools PUBLIC "${PROJECT_SOURCE_DIR}/Kernels")
target_link_libraries(TwisterForgeTools PUBLIC TwisterForgeKernels CLI11::CLI11)
twisterforge_warnings(TwisterForgeTools)
twisterforge_enable_offload(TwisterForgeTools)

# twisterforge-keys: the scene-key table for the other layers (SceneKeysTool.cpp). The
# plug-in's XML is generated with it at build time (Plugin/CMakeLists.txt).
add_executable(twisterforge-keys SceneKeysTool.cpp)
target_link_libraries(twisterforge-keys PRIVATE TwisterForgeKernels)
twisterforge_warnings(twisterforge-keys)
twisterforge_enable_offload(twisterforge-keys)
