# The TwisterForge engine: plain C++17, no VTK. One file per equation of SPEC.md.
add_library(TwisterForgeKernels
  BiotSavart.cpp
  CoreCurve.cpp
  CurveResampling.cpp
  Filament.cpp
  FilamentFrames.cpp
  FunnelFlow.cpp
  FunnelSurface.cpp
  ParticleKernels.cpp
  Particles.cpp
  ProfileKeyframes.cpp
  ProfilePresets.cpp
  ProfileSpline.cpp
  Scene.cpp
  TornadoSimulation.cpp)
target_include_directories(TwisterForgeKernels PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(TwisterForgeKernels
  PUBLIC glm::glm OpenMP::OpenMP_CXX
  PRIVATE nlohmann_json::nlohmann_json)
# The engine is linked into the VTK module (a shared library) and into test programs.
set_target_properties(TwisterForgeKernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
twisterforge_warnings(TwisterForgeKernels)
# The particle kernels offload to a GPU where the compiler can (TWISTERFORGE_OFFLOAD).
include(TwisterForgeOffload)
twisterforge_enable_offload(TwisterForgeKernels)
