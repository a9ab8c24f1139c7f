# pvpython, command-line and render tests. They drive the built plug-in and the built
# twisterforge program through Debian's ParaView (/usr/bin/pvpython: its Python is
# /usr/bin/python3, not whatever python3 comes first on PATH).
#
# Every script reads where things are from the environment, so that it also runs by hand:
#   TWISTERFORGE_PLUGIN      the plug-in library (TwisterForge.so)
#   TWISTERFORGE_CLI         the twisterforge program
#   TWISTERFORGE_SOURCE_DIR  the source tree (Data/scenes, Testing/Data/scenes)
#   TWISTERFORGE_OUTPUT_DIR  a scratch folder of the test's own (screenshots, CLI output)

find_program(TWISTERFORGE_PVPYTHON NAMES pvpython
  HINTS /usr/bin "${ParaView_PREFIX_PATH}/bin"
  DOC "pvpython of the ParaView the plug-in is built against")
find_program(TWISTERFORGE_XVFB_RUN NAMES xvfb-run DOC "xvfb-run, for the render tests")
if(NOT TWISTERFORGE_PVPYTHON)
  message(WARNING "pvpython not found: the pvpython, command-line and render tests are skipped "
                  "(scripts/setup.sh installs it)")
  return()
endif()

set(_tf_scripts "${CMAKE_CURRENT_SOURCE_DIR}")

find_program(TWISTERFORGE_PVBATCH NAMES pvbatch
  HINTS /usr/bin "${ParaView_PREFIX_PATH}/bin"
  DOC "pvbatch of the ParaView the plug-in is built against (the PVBATCH tests)")

# twisterforge_add_python_test(NAME SCRIPT LABEL TIMEOUT [XVFB] [PVBATCH] [ARGS ...])
# PVBATCH: the script runs in pvbatch instead of pvpython.
function(twisterforge_add_python_test name script label timeout)
  cmake_parse_arguments(PARSE_ARGV 4 arg "XVFB;PVBATCH" "" "ARGS")
  set(python "${TWISTERFORGE_PVPYTHON}")
  if(arg_PVBATCH)
    if(NOT TWISTERFORGE_PVBATCH)
      message(WARNING "pvbatch not found: ${name} is skipped (scripts/setup.sh installs it)")
      return()
    endif()
    set(python "${TWISTERFORGE_PVBATCH}")
  endif()
  set(command "${python}" "${_tf_scripts}/${script}" ${arg_ARGS})
  set(lock "")
  if(arg_XVFB)
    if(NOT TWISTERFORGE_XVFB_RUN)
      message(WARNING "xvfb-run not found: ${name} is skipped (scripts/setup.sh installs it)")
      return()
    endif()
    set(command "${_tf_scripts}/xvfb_retry.sh" "${TWISTERFORGE_XVFB_RUN}" ${command})
    # xvfb-run -a can pick the same display for two servers started at once ("bad X server
    # connection"): tests under xvfb take turns.
    set(lock RESOURCE_LOCK xvfb)
  endif()
  set(output "${CMAKE_CURRENT_BINARY_DIR}/${name}")
  add_test(NAME ${name} COMMAND ${command} WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  set_tests_properties(${name} PROPERTIES
    ${lock}
    LABELS "${label}"
    TIMEOUT ${timeout}
    ENVIRONMENT
      "PYTHONDONTWRITEBYTECODE=1;TWISTERFORGE_PLUGIN=$<TARGET_FILE:TwisterForge>;TWISTERFORGE_CLI=$<TARGET_FILE:twisterforge>;TWISTERFORGE_KEYS=$<TARGET_FILE:twisterforge-keys>;TWISTERFORGE_XML=${PROJECT_BINARY_DIR}/Plugin/TwisterForge.xml;TWISTERFORGE_SOURCE_DIR=${PROJECT_SOURCE_DIR};TWISTERFORGE_OUTPUT_DIR=${output}")
endfunction()

# The Tornado source: time steps, arrays, field data, motion; the properties path.
twisterforge_add_python_test(Python.TornadoSource TestTornadoSource.py pvpython 300)
# The Tornado source on bad properties and bad scene files: an error naming the key, an empty
# Core, and a source that works again once the value is fixed.
twisterforge_add_python_test(Python.TornadoErrors TestTornadoErrors.py pvpython 300)

# The command line: a run writes exactly the frames and the collection, which ParaView opens
# as one time series; every bad scene exits 1 naming the key and writes nothing; usage
# errors exit 2.
twisterforge_add_python_test(CLI.Run TestTornadoCLI.py cli 300 ARGS run)
# Bad input (Documentation/reliability.md): one case per class of bad input — NaN and inf,
# zero radius, zero circulation, negative dt, non-increasing profile z, keyframes out of
# order, a particle cap above the memory cap, a dt above the core's stability limit, a
# filament blow-up during the run, empty inputs, a folder or a FIFO given as the scene.
foreach(case unknown_key wrong_type out_of_range one_point coincident truncated missing_file
             nan inf radius circulation dt profile_z keyframe_order huge_particles unstable_dt
             blowup empty empty_points folder fifo
             terrain_nan terrain_1xn terrain_no_points terrain_missing_array terrain_below
             terrain_missing_file)
  twisterforge_add_python_test(CLI.BadScene.${case} TestTornadoCLI.py cli 120
    ARGS bad_scene ${case})
endforeach()
# The output folder: refuse another run's output without --overwrite; --overwrite replaces
# it only once the new run succeeded; SIGTERM and SIGKILL leave the folder as it was.
foreach(case refuse overwrite interrupt kill)
  twisterforge_add_python_test(CLI.Output.${case} TestTornadoCLI.py cli 180 ARGS output ${case})
endforeach()
# `twisterforge bench`: its line, and the same final positions with and without the persistent
# hints, on a static and on a moving core (performance.md; no timing is checked).
twisterforge_add_python_test(CLI.Bench TestTornadoCLI.py cli 180 ARGS bench)
# scripts/peer_compare.py --moving-core at a tiny size (300 seeds, 3 frames, a 24-point grid):
# finite errors for every route, ParaView's grid resampled once a frame, our reference the same
# on 1 and 2 threads (error 0), and the error computation failing on made-up end points.
twisterforge_add_python_test(Python.PeerCompareMovingCore TestPeerCompare.py pvpython 300)
# A sea: the ground that moves is written a frame (terrain_NNNN.vtp).
twisterforge_add_python_test(CLI.Sea TestTornadoCLI.py cli 180 ARGS sea)
twisterforge_add_python_test(CLI.TerrainSeries TestTornadoCLI.py cli 180 ARGS series)
# run --density: the Density written as a .vti a frame; its integral is the particle count.
twisterforge_add_python_test(CLI.Density TestTornadoCLI.py cli 120 ARGS density)
# Soak: 500 frames at the particle cap, the program's memory flat after the warm-up.
twisterforge_add_python_test(CLI.Soak TestTornadoCLI.py cli 300 ARGS soak)
# Usage errors (CLI11, Kernels/Tools/Flags.h): exit 2, the bad flag named, a bad value with the
# flag and its allowed range, the (sub)command's usage; --help of each exits 0 with its usage;
# --flag VALUE and --flag=VALUE write the same run.
foreach(case no_out no_scene two_scenes frames_zero frames_negative frames_not_a_number
             threads_not_a_number threads_too_many device unknown_option unknown_command
             unknown_program_option no_command missing_value
             bench_particles_zero bench_dt_negative bench_tolerance_nan bench_exact_and_tolerance
             bench_missing_value bench_unknown_option bench_swirl)
  twisterforge_add_python_test(CLI.Usage.${case} TestTornadoCLI.py cli 120 ARGS usage ${case})
endforeach()
foreach(case program program_short run run_after_flags bench bench_short)
  twisterforge_add_python_test(CLI.Help.${case} TestTornadoCLI.py cli 60 ARGS help ${case})
endforeach()
twisterforge_add_python_test(CLI.FlagForms TestTornadoCLI.py cli 180 ARGS flag_forms)

# A screenshot of the rendered core (tube, ground plane) that must not be blank.
twisterforge_add_python_test(Render.Tornado TestTornadoRender.py render 300 XVFB)
# The Density port in pvbatch: its integral is the particle count of each kind, and the Volume
# representation with the shipped transfer-function presets (Data/TwisterForgePresets.json)
# lights pixels that go when it is hidden.
twisterforge_add_python_test(Render.DensityVolume TestDensityVolume.py render 300 XVFB PVBATCH)
# The default scene at t = 3 s with the one look: condensation covers the funnel's projected
# outline (>= 60 % of its pixels) and dust the ground around the core's base (>= 25 % of a box).
twisterforge_add_python_test(Render.FunnelCoverage TestFunnelCoverage.py render 300 XVFB PVBATCH)

# The terrain: the rough-terrain scene (base on the surface, no particle below it,
# the Terrain output), the Terrain input (an image, a point set), bad terrains named, and the
# sea: the Terrain output moves between frames as the waves' closed form says.
twisterforge_add_python_test(Python.TornadoTerrain TestTornadoTerrain.py pvpython 300)
# The Debris and Solids outputs, their optional inputs, and the command line's debris_NNNN.vtp
# and solids_NNNN.vtp.
twisterforge_add_python_test(Python.TornadoDebris TestTornadoDebris.py pvpython 300)

# The eight outputs, Tornado Velocity on an image grid, Temporal Particles To Pathlines.
twisterforge_add_python_test(Python.TornadoFunnel TestTornadoFunnel.py pvpython 300)

# The ParaView experience. Every Data/scenes/*.json (globbed when the test runs)
# runs through the plug-in for a few frames.
twisterforge_add_python_test(Python.TornadoScenes TestTornadoScenes.py pvpython 300)
# Plausible winds (user guide, "How strong are the shipped tornadoes"): every Data/scenes/*.json
# at frame 25 (1 s: the percentile of a young population; the user guide's table is frame 50),
# its particles' 99th-percentile speed and its peak wind (particles and the Glyphs lattice)
# at most 150 m/s.
twisterforge_add_python_test(Python.SceneSpeeds TestSceneSpeeds.py pvpython 900 ARGS --frame 25)
# The paper's particle load in every shipped scene: >= 10 seeded a step and >= 1.5e5 alive at
# the last frame from the scene's keys; the default scene's losses to the domain measured by a
# run of the Tornado source (to t = 2 s here; without --quick to its last frame).
twisterforge_add_python_test(Python.SceneLoad TestSceneLoad.py pvpython 300 ARGS --quick)
# Save: load -> save -> load and properties -> save -> load give the same frame bit for bit;
# save errors name SaveSceneFile.
twisterforge_add_python_test(Python.TornadoSave TestTornadoSave.py pvpython 300)
# Scene files open like data: OpenDataFile / Tornado(SceneFile=...) of every Data/scenes/*.json
# fills the properties with the file's values, Save Scene writes it back equal (values, parsed,
# defaults filled); explicit values at creation win; a later Scene File is loaded; a bad one
# leaves the properties and is reported.
twisterforge_add_python_test(Python.SceneFileOpen TestSceneFileOpen.py pvpython 300)
# Scrubbing through the proxy (forward, back, forward) equals a fresh source bit for bit.
twisterforge_add_python_test(Python.TornadoScrubbing TestTornadoScrubbing.py pvpython 300)
# Responsive editing: progress, an abort mid-update (consistent outputs, resumed bit for bit),
# the particles' time budget (the core first, the particles one frame an update).
twisterforge_add_python_test(Python.TornadoResponsive TestTornadoResponsive.py pvpython 300)
# The funnel profile: presets against their closed forms, the Keyframes table, the Profile
# table; bad preset values name the property.
twisterforge_add_python_test(Python.TornadoProfile TestTornadoProfile.py pvpython 300)

# The pvpython examples (Data/examples/), each run for a few frames.
set(_tf_examples "${CMAKE_CURRENT_BINARY_DIR}/Examples")
file(MAKE_DIRECTORY "${_tf_examples}")
twisterforge_add_python_test(Examples.RunScene ../../Data/examples/run_scene.py examples 300
  ARGS "${PROJECT_SOURCE_DIR}/Data/scenes/waterspout_static.json" --frames 3)
twisterforge_add_python_test(Examples.EditAndSave ../../Data/examples/edit_and_save.py examples 300
  ARGS --out "${_tf_examples}/my_tornado.json" --frames 3)
twisterforge_add_python_test(Examples.ProfileChart ../../Data/examples/profile_chart.py examples 300
  XVFB ARGS --time 0.2 --out "${_tf_examples}/profile.png")
# The museum kiosk (scripts/museum.sh) on two short scenes: it starts, plays at a steady pace
# (checked on its log of frame times), loops, shows the scene's captions, and recovers after
# its player is killed; the playlist's parser and the cache.
twisterforge_add_python_test(Museum.Kiosk TestMuseumKiosk.py museum 120 XVFB)
# A hung player (SIGSTOP) is killed by the supervisor's watchdog and replaced.
twisterforge_add_python_test(Museum.KioskWatchdog TestMuseumKiosk.py museum 150 XVFB ARGS watchdog)
foreach(t Museum.Kiosk Museum.KioskWatchdog)
  if(TEST ${t})
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT "PVPYTHON=${TWISTERFORGE_PVPYTHON}")
  endif()
endforeach()
# The plug-in's help (XML Documentation) is complete.
twisterforge_add_python_test(Python.PluginHelp TestPluginHelp.py pvpython 60)

# Pieces asked for in one process (a streamed request): the union is the whole run.
twisterforge_add_python_test(Python.TornadoPieces TestTornadoParallel.py pvpython 120 ARGS streamed)

# The distributed engine (Documentation/parallel.md): the Tornado on 2 ranks of mpirun …
# pvbatch against a serial run; registered only where mpirun and pvbatch are found.
find_program(TWISTERFORGE_MPIEXEC NAMES mpirun mpiexec DOC "mpirun, for the MPI tests")
find_program(TWISTERFORGE_PVBATCH NAMES pvbatch HINTS /usr/bin "${ParaView_PREFIX_PATH}/bin"
  DOC "pvbatch of the ParaView the plug-in is built against, for the MPI tests")
if(TWISTERFORGE_MPIEXEC AND TWISTERFORGE_PVBATCH)
  foreach(case series cap velocity bad_scene abort density)
    twisterforge_add_python_test(MPI.Parallel.${case} TestTornadoParallel.py mpi 120 ARGS ${case})
    set_property(TEST MPI.Parallel.${case} APPEND PROPERTY ENVIRONMENT
      "MPIEXEC=${TWISTERFORGE_MPIEXEC};PVBATCH=${TWISTERFORGE_PVBATCH};PVPYTHON=${TWISTERFORGE_PVPYTHON}")
    # Two ranks of their own: not beside other tests on a 2-core machine.
    set_property(TEST MPI.Parallel.${case} PROPERTY PROCESSORS 2)
  endforeach()
else()
  message(STATUS "mpirun or pvbatch not found: the MPI tests (label mpi) are skipped")
endif()

# The one look (twisterforge.look) by pvbatch under xvfb: representations, camera,
# annotations and pixels of the default scene; and the demo's movie (a 6-frame run rendered by
# scripts/demo_render.py: the PNG frames and an Ogg Theora tornado.ogv).
if(TWISTERFORGE_PVBATCH AND TWISTERFORGE_XVFB_RUN)
  # pvbatch, not pvpython, runs these: a normal variable shadows the cache entry here.
  set(TWISTERFORGE_PVPYTHON "${TWISTERFORGE_PVBATCH}")
  foreach(case look movie)
    twisterforge_add_python_test(Render.Look.${case} TestLook.py render 300 XVFB ARGS ${case})
    set_property(TEST Render.Look.${case} APPEND PROPERTY ENVIRONMENT
      "PVBATCH=${TWISTERFORGE_PVBATCH}")
  endforeach()
  unset(TWISTERFORGE_PVPYTHON)
endif()

# The Tornado's properties, the generated XML and Documentation/scene-file.md against the
# engine's table of scene keys (twisterforge-keys json); the menu's Tornado is default.json.
twisterforge_add_python_test(Python.SceneKeys TestSceneKeys.py pvpython 120)
