# The TwisterForge engine: plain C++17, no VTK. One file per equation of SPEC.md.
set(TWISTERFORGE_KERNEL_SOURCES
  BiotSavart.cpp
  CoreCurve.cpp
  CurveResampling.cpp
  Debris.cpp
  Filament.cpp
  FilamentFilter.cpp
  FilamentFrames.cpp
  FunnelFlow.cpp
  FunnelSurface.cpp
  ParticleKernels.cpp
  Particles.cpp
  ProfileKeyframes.cpp
  ProfilePresets.cpp
  ProfileSpline.cpp
  Scene.cpp
  SegmentTree.cpp
  Solids.cpp
  TornadoSimulation.cpp)
add_library(TwisterForgeKernels ${TWISTERFORGE_KERNEL_SOURCES})
target_include_directories(TwisterForgeKernels PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(TwisterForgeKernels
  PUBLIC glm::glm OpenMP::OpenMP_CXX
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::BULLET)
# The engine is linked into the VTK module (a shared library) and into test programs.
set_target_properties(TwisterForgeKernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
twisterforge_warnings(TwisterForgeKernels)
# The particle kernels offload to a GPU where the compiler can (TWISTERFORGE_OFFLOAD).
include(TwisterForgeOffload)
twisterforge_enable_offload(TwisterForgeKernels)

# A host-only build of the same engine, for the test that compares it bit for bit with the
# offload build (Testing/Cxx/CMakeLists.txt). Without offload the engine is host-only already.
if(BUILD_TESTING AND TWISTERFORGE_OFFLOAD_ENABLED)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-foffload=disable TWISTERFORGE_HAS_FOFFLOAD_DISABLE)
  add_library(TwisterForgeKernelsHostOnly STATIC EXCLUDE_FROM_ALL ${TWISTERFORGE_KERNEL_SOURCES})
  target_include_directories(TwisterForgeKernelsHostOnly PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(TwisterForgeKernelsHostOnly
    PUBLIC glm::glm OpenMP::OpenMP_CXX
    PRIVATE nlohmann_json::nlohmann_json PkgConfig::BULLET)
  target_compile_options(TwisterForgeKernelsHostOnly PRIVATE -ffp-contract=off -fno-math-errno)
  if(TWISTERFORGE_HAS_FOFFLOAD_DISABLE)
    target_compile_options(TwisterForgeKernelsHostOnly PRIVATE -foffload=disable)
    target_link_options(TwisterForgeKernelsHostOnly PUBLIC -foffload=disable)
  endif()
endif()
