# The plug-in's XML: TwisterForge.xml.in with the scene keys' properties filled in from the
# engine's key table (Kernels/Scene/SceneKeys.cpp) by twisterforge-keys, at build time.
set(_tf_xml "${CMAKE_CURRENT_BINARY_DIR}/TwisterForge.xml")
add_custom_command(
  OUTPUT "${_tf_xml}"
  COMMAND twisterforge-keys xml "${CMAKE_CURRENT_SOURCE_DIR}/TwisterForge.xml.in" "${_tf_xml}"
  DEPENDS twisterforge-keys "${CMAKE_CURRENT_SOURCE_DIR}/TwisterForge.xml.in"
  COMMENT "Generating TwisterForge.xml from the scene-key table"
  VERBATIM)
add_custom_target(TwisterForgeXml DEPENDS "${_tf_xml}")

# The GUI parts (Plugin/Behaviors/, Qt 5 against ParaView's pq libraries): an auto-start
# that styles the Tornado's outputs on its first Apply, and the TwisterForge toolbar with
# Apply Profile Preset. The same library loads in pvpython and pvbatch, which ignore them.
set(_tf_ui_interfaces)
set(_tf_ui_sources
  Behaviors/pqTwisterForgeStarter.cxx
  Behaviors/pqTwisterForgeStarter.h
  Behaviors/pqTwisterForgeDisplayBehavior.cxx
  Behaviors/pqTwisterForgeDisplayBehavior.h
  Behaviors/pqTwisterForgeToolBar.cxx
  Behaviors/pqTwisterForgeToolBar.h
  Behaviors/TwisterForgeGuiAutomation.cxx
  # responsive editing (the particles catch up by themselves), units in the panel's labels
  Behaviors/pqTwisterForgeParticleFollower.cxx
  Behaviors/pqTwisterForgeParticleFollower.h
  Behaviors/pqTwisterForgePanelUnits.cxx
  Behaviors/pqTwisterForgePanelUnits.h)
paraview_plugin_add_auto_start(
  CLASS_NAME pqTwisterForgeStarter
  STARTUP onStartup
  SHUTDOWN onShutdown
  INTERFACES _tf_autostart_interfaces
  SOURCES _tf_autostart_sources)
paraview_plugin_add_toolbar(
  CLASS_NAME pqTwisterForgeToolBar
  INTERFACES _tf_action_interfaces
  SOURCES _tf_action_sources)
list(APPEND _tf_ui_interfaces ${_tf_autostart_interfaces} ${_tf_action_interfaces})
list(APPEND _tf_ui_sources ${_tf_autostart_sources} ${_tf_action_sources})
# The profile-curve editor of FunnelKeyframes (panel_widget="twisterforge_profile_editor"):
# it draws and checks the profiles with the engine's own spline, blend and rules.
paraview_plugin_add_property_widget(
  KIND WIDGET
  TYPE "twisterforge_profile_editor"
  CLASS_NAME pqTwisterForgeProfileWidget
  INTERFACES _tf_profile_interfaces
  SOURCES _tf_profile_sources)
list(APPEND _tf_ui_interfaces ${_tf_profile_interfaces})
list(APPEND _tf_ui_sources ${_tf_profile_sources}
  Behaviors/pqTwisterForgeProfileWidget.cxx
  Behaviors/pqTwisterForgeProfileWidget.h)
# The Core Points group's widget (panel_widget="TwisterForgeCoreSpline"): ParaView's spline
# widget whose handles carry the engine's curve (tf::resampleCurve) instead of its own.
paraview_plugin_add_property_widget(
  KIND GROUP_WIDGET
  TYPE "TwisterForgeCoreSpline"
  CLASS_NAME pqTwisterForgeCoreSplineWidget
  INTERFACES _tf_core_spline_interfaces
  SOURCES _tf_core_spline_sources)
list(APPEND _tf_ui_interfaces ${_tf_core_spline_interfaces})
list(APPEND _tf_ui_sources ${_tf_core_spline_sources}
  Behaviors/pqTwisterForgeCoreSplineWidget.cxx
  Behaviors/pqTwisterForgeCoreSplineWidget.h)

paraview_add_plugin(TwisterForge
  REQUIRED_ON_CLIENT
  VERSION "${PROJECT_VERSION}"
  MODULES TwisterForge::Filters TwisterForge::ServerManager
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/../Filters/vtk.module"
               "${CMAKE_CURRENT_SOURCE_DIR}/ServerManager/vtk.module"
  SERVER_MANAGER_XML "${_tf_xml}"
  UI_INTERFACES ${_tf_ui_interfaces}
  SOURCES ${_tf_ui_sources}
  # The one look (twisterforge.look): embedded in the plug-in, importable wherever it is
  # loaded (the GUI's Python shell, pvpython, pvbatch).
  PYTHON_MODULES twisterforge/__init__.py twisterforge/look.py)
# Apply Profile Preset computes the preset's rows with the engine's own function.
# The core's widget draws the engine's curve in the view's renderer.
target_link_libraries(TwisterForge PRIVATE ParaView::pqApplicationComponents
  ParaView::RemotingViews VTK::InteractionWidgets VTK::RenderingCore TwisterForgeKernels)
target_include_directories(TwisterForge PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/Behaviors")
# Apply's look is twisterforge.look, run by ParaView's Python where ParaView has one.
if(TARGET VTK::PythonInterpreter AND TARGET VTK::Python)
  target_link_libraries(TwisterForge PRIVATE VTK::PythonInterpreter VTK::Python)
  target_compile_definitions(TwisterForge PRIVATE TWISTERFORGE_GUI_PYTHON=1)
else()
  target_compile_definitions(TwisterForge PRIVATE TWISTERFORGE_GUI_PYTHON=0)
endif()
add_dependencies(TwisterForge TwisterForgeXml)
# The plug-in's help and server-manager targets read the generated file too.
foreach(_tf_target TwisterForge_doc TwisterForge_server_manager_xml_content)
  if(TARGET ${_tf_target})
    add_dependencies(${_tf_target} TwisterForgeXml)
  endif()
endforeach()
