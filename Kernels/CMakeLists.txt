# The TwisterForge engine: plain C++17, no VTK, one library in folders by concept
# (Documentation/developing.md): Core/ the vortex filament, Funnel/ the profiles and the flow
# around the core, Particles/, Terrain/, Bodies/ (debris and solids), Scene/ the scene file;
# the simulation at the top. One file per equation of Documentation/theory.md.
set(TWISTERFORGE_KERNEL_SOURCES
  Core/AmbientWind.cpp
  Core/BiotSavart.cpp
  Core/CurveResampling.cpp
  Core/Filament.cpp
  Core/CoreSmoothing.cpp
  Core/FilamentFrames.cpp
  Funnel/CoreCurve.cpp
  Funnel/FunnelFlow.cpp
  Funnel/FunnelSurface.cpp
  Funnel/ParentVortexFlow.cpp
  Funnel/ProfileKeyframes.cpp
  Funnel/ProfilePresets.cpp
  Funnel/ProfileSpline.cpp
  Funnel/SegmentTree.cpp
  Particles/ParticleDensity.cpp
  Particles/ParticleKernels.cpp
  Particles/Particles.cpp
  Terrain/PlanePatch.cpp
  Terrain/Sea.cpp
  Terrain/Terrain.cpp
  Terrain/TerrainCollision.cpp
  Terrain/TerrainSeries.cpp
  Bodies/Debris.cpp
  Bodies/SolidPieces.cpp
  Bodies/Solids.cpp
  Bodies/WindField.cpp
  Scene/Scene.cpp
  Scene/SceneKeys.cpp
  TornadoSimulation.cpp)
add_library(TwisterForgeKernels ${TWISTERFORGE_KERNEL_SOURCES})
target_include_directories(TwisterForgeKernels PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(TwisterForgeKernels
  PUBLIC glm::glm OpenMP::OpenMP_CXX
  PRIVATE nlohmann_json::nlohmann_json CGAL::CGAL embree PkgConfig::BULLET)
# CGAL's target adds -frounding-math (its interval arithmetic needs it) to every source of a
# target that links it. Only Terrain.cpp includes CGAL; everywhere else the flag would only
# forbid the vectorized roots and constant folding of the particle kernels (under the default
# rounding mode the results are the same bits either way).
set(_tf_no_cgal_sources ${TWISTERFORGE_KERNEL_SOURCES})
list(REMOVE_ITEM _tf_no_cgal_sources Terrain/Terrain.cpp)
set_source_files_properties(${_tf_no_cgal_sources} PROPERTIES COMPILE_OPTIONS -fno-rounding-math)
# The particle loops in SIMD lanes (Funnel/FunnelFlowBatch.h): without -fno-trapping-math GCC
# does not if-convert the selects of the flow's lanes (it sinks a division into a branch and
# may not execute it unconditionally again), and those loops stay scalar. The flag changes
# no result (the same IEEE operations; only whether a floating-point exception flag could be
# raised by a value that is then discarded): the same bits (Documentation/performance.md).
set_property(SOURCE Particles/ParticleKernels.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-trapping-math)
# The engine is linked into the VTK module (a shared library) and into test programs.
# Inline functions hidden: inside that shared library the kernels' calls to the flow's inline
# functions (not all inlined: they are large) are then direct, not through the PLT.
set_target_properties(TwisterForgeKernels PROPERTIES POSITION_INDEPENDENT_CODE ON
  VISIBILITY_INLINES_HIDDEN ON)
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
    PRIVATE nlohmann_json::nlohmann_json CGAL::CGAL embree PkgConfig::BULLET)
  target_compile_options(TwisterForgeKernelsHostOnly PRIVATE -ffp-contract=off -fno-math-errno)
  if(TWISTERFORGE_HAS_FOFFLOAD_DISABLE)
    target_compile_options(TwisterForgeKernelsHostOnly PRIVATE -foffload=disable)
    target_link_options(TwisterForgeKernelsHostOnly PUBLIC -foffload=disable)
  endif()
endif()

# The engine's tools: the bench, the command-line flags (TwisterForgeTools) and
# twisterforge-keys, the key table for the other layers.
add_subdirectory(Tools)
