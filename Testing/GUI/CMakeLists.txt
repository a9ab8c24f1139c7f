# GUI tests: the real ParaView GUI under xvfb, started as the README says (scripts/paraview.sh,
# which loads the plug-in from the build's plugins file), driven by a script that runs inside
# it (paraview --script). guirun.py retries only when xvfb lost the race for a display.
find_program(TWISTERFORGE_PARAVIEW_GUI NAMES paraview HINTS /usr/bin DOC "the ParaView GUI")
if(NOT TWISTERFORGE_PVPYTHON OR NOT TWISTERFORGE_PARAVIEW_GUI OR NOT TWISTERFORGE_XVFB_RUN)
  message(WARNING "paraview, pvpython or xvfb-run not found: the GUI tests are skipped "
                  "(scripts/setup.sh installs them)")
  return()
endif()

function(twisterforge_gui_test name)
  add_test(NAME GUI.${name} COMMAND "${TWISTERFORGE_PVPYTHON}" ${ARGN}
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  set_tests_properties(GUI.${name} PROPERTIES
    RESOURCE_LOCK xvfb
    LABELS "gui"
    TIMEOUT 500
    ENVIRONMENT
      "PYTHONDONTWRITEBYTECODE=1;TWISTERFORGE_PLUGIN=$<TARGET_FILE:TwisterForge>;TWISTERFORGE_SOURCE_DIR=${PROJECT_SOURCE_DIR};TWISTERFORGE_BUILD_DIR=${PROJECT_BINARY_DIR};TWISTERFORGE_OUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/GUI.${name}")
endfunction()

# Creates and renders a Tornado, saves a screenshot that must not be blank, presses Save Scene.
twisterforge_gui_test(Smoke "${CMAKE_CURRENT_SOURCE_DIR}/RunGuiSmoke.py")
# The plug-in loads as documented: loaded, Auto Load, the Tornado source, the toolbar action.
twisterforge_gui_test(Launch "${CMAKE_CURRENT_SOURCE_DIR}/RunGui.py" gui_launch_script.py)
# Sources > Tornado, Apply: each output's representation and colouring, the camera.
twisterforge_gui_test(ApplyLook "${CMAKE_CURRENT_SOURCE_DIR}/RunGui.py" gui_apply_script.py)
# The same with the plug-in's C++ styling (used where ParaView has no Python).
twisterforge_gui_test(ApplyLookCxx "${CMAKE_CURRENT_SOURCE_DIR}/RunGui.py" gui_apply_script.py)
set_property(TEST GUI.ApplyLookCxx APPEND PROPERTY ENVIRONMENT "TWISTERFORGE_LOOK=cxx")
# The toolbar action Apply Profile Preset fills the Keyframes table with the picked preset.
twisterforge_gui_test(ProfilePresetAction "${CMAKE_CURRENT_SOURCE_DIR}/RunGui.py"
                      gui_preset_script.py)
# Scene files open like data and the calm panel, in the real GUI (ParaView's test-script
# format): File > Open on a scene .json shows its values in the panel, a Scene File changed in
# the panel is loaded on Apply, advanced and inapplicable settings are hidden.
twisterforge_gui_test(OpenScene "${CMAKE_CURRENT_SOURCE_DIR}/RunGuiOpenScene.py")
# Units in the Properties panel's labels ("Core Circulation (m²/s)", from the key table),
# pvpython's names unchanged.
twisterforge_gui_test(PanelUnits "${CMAKE_CURRENT_SOURCE_DIR}/RunGui.py" gui_units_script.py)
# Responsive editing: a Tornado made in the GUI has a budget; after Apply the core is at the
# current time first and the particles reach it by themselves, equal to pvpython's without
# budget; an edit, Abort, a deletion or an error stop them.
twisterforge_gui_test(ResponsiveEditing "${CMAKE_CURRENT_SOURCE_DIR}/RunGuiResponsive.py")
set_tests_properties(GUI.ResponsiveEditing PROPERTIES TIMEOUT 700)
# The profile editor of the Funnel group: drags, adds and deletes points, keyframes and a
# preset with synthesized mouse events, checking the Keyframes property and the saved scene
# after each; its drawn curves against the natural spline and the Catmull-Rom blend.
twisterforge_gui_test(ProfileEditor "${CMAKE_CURRENT_SOURCE_DIR}/RunGuiProfileEditor.py")
# The Core Points widget draws the engine's curve with its handles: the drawn curve against the
# simulated core at t = 0 s and the polyline's closed form, before Apply while a handle is
# dragged in the render view (synthesized mouse events) and after; its picture shows the curve.
twisterforge_gui_test(CoreSpline "${CMAKE_CURRENT_SOURCE_DIR}/RunGuiCoreSpline.py")
