paraview_add_plugin(TwisterForge
  VERSION "${PROJECT_VERSION}"
  MODULES TwisterForge::Filters
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/../Filters/vtk.module"
  SERVER_MANAGER_XML TwisterForge.xml)
