# Engine tests in the engine's folders (Kernels/Core, Funnel, Particles, Terrain, Bodies, Scene;
# the simulation's own at the top), the VTK layer's in Filters/.
twisterforge_add_engine_test(TestFilament Core/TestFilament.cpp)
twisterforge_add_engine_test(TestScene Scene/TestScene.cpp)
target_compile_definitions(TestScene PRIVATE TWISTERFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
twisterforge_add_engine_test(TestProfile Funnel/TestProfile.cpp)
twisterforge_add_engine_test(TestFunnel Funnel/TestFunnel.cpp)
# The profile's C¹ extension in the flow, and the ambient wind that carries the tornado.
twisterforge_add_engine_test(TestContinuousFunnel Funnel/TestContinuousFunnel.cpp)
twisterforge_add_engine_test(TestWind Funnel/TestWind.cpp)
# The seeded gradient-noise field (theory.md §4.6) against its closed-form properties.
twisterforge_add_engine_test(TestGradientNoise TestGradientNoise.cpp)
# The divergence-free turbulence (theory.md §3.7): divergence, the ground, the amplitude, off is
# the plain flow bit for bit, threads, bad keys.
twisterforge_add_engine_test(TestTurbulence Funnel/TestTurbulence.cpp)
twisterforge_add_engine_test(TestCoreSmoothing Core/TestCoreSmoothing.cpp)
# The suction vortices (theory.md §2.8): orbit rates of the point-vortex law and of the parent's
# flow (the core laws), the ring on the wedge's core, their velocity in
# the air, no change by default, bad keys.
twisterforge_add_engine_test(TestSuctionVortices Core/TestSuctionVortices.cpp)
target_compile_definitions(TestSuctionVortices PRIVATE TWISTERFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The core of maximum wind and the downdraft (theory.md §3.3): the vortex-core laws against
# their closed forms, the stream surfaces for every law and both signs of α.
twisterforge_add_engine_test(TestCoreModels Funnel/TestCoreModels.cpp)
# The core's own step (theory.md §2.4): its stability bound against the measured blow-up, the
# large step and its interpolated instants against a core stepped every time.dt.
twisterforge_add_engine_test(TestCoreStep Core/TestCoreStep.cpp)
target_compile_definitions(TestCoreStep PRIVATE TWISTERFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
twisterforge_add_engine_test(TestSimulation TestSimulation.cpp)
twisterforge_add_engine_test(TestAdvanceControl TestAdvanceControl.cpp)
twisterforge_add_engine_test(TestParticles Particles/TestParticles.cpp)
# The particles' density grid (theory.md §4.5): splatting weights, conservation, determinism.
twisterforge_add_engine_test(TestDensity Particles/TestDensity.cpp)
# The particles in SIMD lanes (theory.md §8.2): the batched flow and the host loops' lanes give
# the scalar path's bits for every particle.
twisterforge_add_engine_test(TestParticleLanes Particles/TestParticleLanes.cpp)
# The particles' step over several core steps (theory.md §4.4): the swirl-following substep on
# closed-form orbits and spirals, the core's carry on a rigidly turning core.
twisterforge_add_engine_test(TestSwirlFrame Particles/TestSwirlFrame.cpp)
# The terrain (theory.md §5): TIN queries against analytic bounds, Embree against the flat view,
# anchoring and the tangent-plane image, particles never below the surface, bad input.
twisterforge_add_engine_test(TestTerrain Terrain/TestTerrain.cpp)
# The square patch that shows a plane terrain.
twisterforge_add_engine_test(TestPlanePatch Terrain/TestPlanePatch.cpp)
# The sea, a ground that moves (theory.md §5.10): the waves against their closed form, the base
# and the image plane on the moving water, no particle below it, bad wave keys.
twisterforge_add_engine_test(TestSea Terrain/TestSea.cpp)
# A terrain series, a height field that moves (theory.md §5.11): the interpolated frames
# against the closed form, the base and the image plane on it, no particle below, bad series.
twisterforge_add_engine_test(TestTerrainSeries Terrain/TestTerrainSeries.cpp)
# Debris with inertia and rigid solids (theory.md §9).
twisterforge_add_engine_test(TestDebris Bodies/TestDebris.cpp)
twisterforge_add_engine_test(TestSolids Bodies/TestSolids.cpp)
# A triangle surface split into pieces: welding, connected components, piece ids.
twisterforge_add_engine_test(TestSolidPieces Bodies/TestSolidPieces.cpp)
# The accelerations of theory.md §8.2 (segment tree, vectorized sums) against the plain
# computations.
twisterforge_add_engine_test(TestAcceleration Funnel/TestAcceleration.cpp)
# Bad input of every class (Documentation/reliability.md) and the soak test (memory flat over
# thousands of frames at the particle cap).
twisterforge_add_engine_test(TestReliability TestReliability.cpp)
twisterforge_add_engine_test(TestSoak TestSoak.cpp)

# Same particles, bit for bit, from the project's build (offload compiled in where the
# compiler can, run here on the host fallback with OMP_TARGET_OFFLOAD=DISABLED) and from a
# host-only build of the particle sources: theory.md §4, results independent of the device.
add_executable(TestParticlesOffload Particles/TestParticlesOffload.cpp)
target_link_libraries(TestParticlesOffload PRIVATE TwisterForgeKernels)
twisterforge_enable_offload(TestParticlesOffload)

if(TARGET TwisterForgeKernelsHostOnly)
  add_executable(TestParticlesHostOnly Particles/TestParticlesOffload.cpp)
  target_link_libraries(TestParticlesHostOnly PRIVATE TwisterForgeKernelsHostOnly)
  target_compile_options(TestParticlesHostOnly PRIVATE -ffp-contract=off)
  if(TWISTERFORGE_HAS_FOFFLOAD_DISABLE)
    target_compile_options(TestParticlesHostOnly PRIVATE -foffload=disable)
  endif()
else()
  # No offload: the project's engine is the host-only build; compare it with itself run
  # through the device executor path (its host loops).
  add_executable(TestParticlesHostOnly Particles/TestParticlesOffload.cpp)
  target_link_libraries(TestParticlesHostOnly PRIVATE TwisterForgeKernels)
  twisterforge_enable_offload(TestParticlesHostOnly)
endif()

add_test(NAME TestParticlesHostVsOffload
  COMMAND ${CMAKE_COMMAND}
    -DHOST=$<TARGET_FILE:TestParticlesHostOnly>
    -DOFFLOAD=$<TARGET_FILE:TestParticlesOffload>
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}
    -P "${CMAKE_CURRENT_SOURCE_DIR}/Particles/CompareParticleBuilds.cmake")
set_tests_properties(TestParticlesHostVsOffload PROPERTIES LABELS "engine" TIMEOUT 300)

# The VTK layer (filters) against the engine.
if(TWISTERFORGE_ENABLE_PARAVIEW)
  add_executable(TestTornadoFilters Filters/TestTornadoFilters.cxx)
  target_link_libraries(TestTornadoFilters PRIVATE TwisterForge::Filters TwisterForgeKernels
    VTK::CommonDataModel VTK::CommonExecutionModel GTest::gtest GTest::gtest_main)
  target_compile_definitions(TestTornadoFilters PRIVATE
    TWISTERFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The engine → VTK conversion (a private header of the module; the debris and solids).
  target_include_directories(TestTornadoFilters PRIVATE "${PROJECT_SOURCE_DIR}/Filters")
  target_compile_options(TestTornadoFilters PRIVATE -Wall -Wextra -Wshadow)
  twisterforge_enable_offload(TestTornadoFilters)
  if(TWISTERFORGE_OFFLOAD_ENABLED)
    # The offload registration object that the driver appends after every library needs
    # libgomp, which --as-needed would otherwise have dropped by then.
    target_link_options(TestTornadoFilters PRIVATE -Wl,--no-as-needed)
  endif()
  gtest_discover_tests(TestTornadoFilters PROPERTIES LABELS "filters" DISCOVERY_TIMEOUT 60)
endif()
