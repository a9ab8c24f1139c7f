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

paraview_add_plugin(TwisterForge
  VERSION "${PROJECT_VERSION}"
  MODULES TwisterForge::Filters TwisterForge::ServerManager
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/../Filters/vtk.module"
               "${CMAKE_CURRENT_SOURCE_DIR}/ServerManager/vtk.module"
  SERVER_MANAGER_XML "${_tf_xml}")
add_dependencies(TwisterForge TwisterForgeXml)
# The plug-in's help and server-manager targets read the generated file too.
foreach(_tf_target TwisterForge_doc TwisterForge_server_manager_xml_content)
  if(TARGET ${_tf_target})
    add_dependencies(${_tf_target} TwisterForgeXml)
  endif()
endforeach()
