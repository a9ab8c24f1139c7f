# twisterforge: the command line, beside the plug-in (the same engine and the same VTK
# conversion as the ParaView source). `twisterforge bench` is the engine tool of
# Kernels/Tools (TwisterForgeTools, also linked by twisterforge-bench); the flags are CLI11's.
add_executable(twisterforge twisterforge.cxx)
target_include_directories(twisterforge PRIVATE "${PROJECT_SOURCE_DIR}/Filters")
target_link_libraries(twisterforge PRIVATE
  TwisterForge::Filters TwisterForgeTools TwisterForgeKernels VTK::IOXML VTK::CommonDataModel)
twisterforge_warnings(twisterforge)
target_compile_definitions(twisterforge PRIVATE TWISTERFORGE_VERSION="${PROJECT_VERSION}")
