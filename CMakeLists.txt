# TwisterForge: sketch a tornado with a few curves, animate it in ParaView.
#
# Three layers, each using only the one below it: Kernels/ is the VTK-free engine, Filters/
# the VTK module that validates, converts and calls it, Plugin/ the ParaView plug-in (XML +
# CMake).
# The command-line program twisterforge sits on the VTK module and is built into bin/.
cmake_minimum_required(VERSION 3.16)
project(TwisterForge VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TWISTERFORGE_ENABLE_PARAVIEW
  "Build the VTK filters, the ParaView plug-in and the twisterforge command line" ON)
include(CTest)

# Sanitizer build (scripts/sanitize.sh, Documentation/reliability.md): AddressSanitizer (with
# LeakSanitizer) and UndefinedBehaviorSanitizer on every target; any UB report aborts. The GPU
# offload is switched off there (the sanitizers do not instrument device code).
option(TWISTERFORGE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(TWISTERFORGE_SANITIZE)
  set(_tf_sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${_tf_sanitize})
  add_link_options(${_tf_sanitize})
  set(TWISTERFORGE_OFFLOAD OFF CACHE STRING "Offload (off in a sanitizer build)" FORCE)
endif()

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/scripts/cmake")
include(TwisterForgeHelpers)

# The engine's dependencies (the terrain uses Embree and CGAL; found now).
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(CGAL REQUIRED)
# The rigid solids (Kernels/Bodies/Solids.h) run on Bullet, Debian's libbullet-dev, in its
# double-precision build (bullet-float64.pc: -DBT_USE_DOUBLE_PRECISION, the *-float64 libraries).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# The command-line flags of twisterforge and twisterforge-bench (Kernels/Tools/Flags.h): CLI11,
# header-only (Debian's libcli11-dev).
find_package(CLI11 CONFIG REQUIRED)

add_subdirectory(Kernels)

if(TWISTERFORGE_ENABLE_PARAVIEW)
  find_package(ParaView 5.11 REQUIRED)
  set(BUILD_SHARED_LIBS ON)
  paraview_plugin_scan(
    PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
    PROVIDES_PLUGINS twisterforge_plugins
    ENABLE_BY_DEFAULT ON
    HIDE_PLUGINS_FROM_CACHE ON)
  paraview_plugin_build(
    RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
    LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
    LIBRARY_SUBDIRECTORY "paraview-plugins"
    PLUGINS ${twisterforge_plugins}
    TARGET TwisterForge_plugins
    # lib/paraview-plugins/TwisterForge.plugins.xml: the plug-in marked for auto-loading;
    # scripts/paraview.sh hands it to ParaView (PV_PLUGIN_CONFIG_FILE).
    PLUGINS_FILE_NAME "TwisterForge.plugins.xml"
    AUTOLOAD ${twisterforge_plugins})
  add_subdirectory(Filters/CommandLine)
endif()

if(BUILD_TESTING)
  add_subdirectory(Testing)
endif()
