# GUI smoke test: the real ParaView GUI under xvfb loads the plug-in, creates and
# renders a Tornado and saves a screenshot that must not be blank.
find_program(TWISTERFORGE_PARAVIEW_GUI NAMES paraview HINTS /usr/bin DOC "the ParaView GUI")
if(NOT TWISTERFORGE_PVPYTHON OR NOT TWISTERFORGE_PARAVIEW_GUI OR NOT TWISTERFORGE_XVFB_RUN)
  message(WARNING "paraview, pvpython or xvfb-run not found: GUI.Smoke is skipped "
                  "(scripts/setup.sh installs them)")
  return()
endif()
add_test(NAME GUI.Smoke
  COMMAND "${TWISTERFORGE_PVPYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/RunGuiSmoke.py"
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(GUI.Smoke PROPERTIES
  RESOURCE_LOCK xvfb
  LABELS "gui"
  TIMEOUT 500
  ENVIRONMENT
    "PYTHONDONTWRITEBYTECODE=1;TWISTERFORGE_PLUGIN=$<TARGET_FILE:TwisterForge>;TWISTERFORGE_SOURCE_DIR=${PROJECT_SOURCE_DIR};TWISTERFORGE_OUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/GUI.Smoke")

# The preset menu: picking a Profile Preset and running the macro
# "Apply Profile Preset" (Plugin/Macros, found through PV_MACRO_PATH) fills the Keyframes table.
add_test(NAME GUI.ProfilePresetMacro
  COMMAND "${TWISTERFORGE_PVPYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/RunGuiPreset.py"
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(GUI.ProfilePresetMacro PROPERTIES
  RESOURCE_LOCK xvfb
  LABELS "gui"
  TIMEOUT 500
  ENVIRONMENT
    "PYTHONDONTWRITEBYTECODE=1;TWISTERFORGE_PLUGIN=$<TARGET_FILE:TwisterForge>;TWISTERFORGE_SOURCE_DIR=${PROJECT_SOURCE_DIR};TWISTERFORGE_OUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/GUI.ProfilePresetMacro")

# Scene files open like data and the calm panel, in the real GUI (ParaView's test-script
# format): File > Open on a scene .json shows its values in the panel, a Scene File changed in
# the panel is loaded on Apply, advanced and inapplicable settings are hidden.
add_test(NAME GUI.OpenScene
  COMMAND "${TWISTERFORGE_PVPYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/RunGuiOpenScene.py"
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(GUI.OpenScene PROPERTIES
  RESOURCE_LOCK xvfb
  LABELS "gui"
  TIMEOUT 500
  ENVIRONMENT
    "PYTHONDONTWRITEBYTECODE=1;TWISTERFORGE_PLUGIN=$<TARGET_FILE:TwisterForge>;TWISTERFORGE_SOURCE_DIR=${PROJECT_SOURCE_DIR};TWISTERFORGE_OUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/GUI.OpenScene")
