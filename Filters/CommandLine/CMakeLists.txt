# twisterforge: the command line, beside the plug-in (the same engine and the same VTK
# conversion as the ParaView source).
add_executable(twisterforge twisterforge.cxx Bench.cxx)
target_include_directories(twisterforge PRIVATE "${PROJECT_SOURCE_DIR}/Filters")
target_link_libraries(twisterforge PRIVATE
  TwisterForge::Filters TwisterForgeKernels VTK::IOXML VTK::CommonDataModel)
twisterforge_warnings(twisterforge)
target_compile_definitions(twisterforge PRIVATE TWISTERFORGE_VERSION="${PROJECT_VERSION}")
