# The fuzz target of the engine's input paths (scripts/fuzz.sh builds it into build-fuzz/ with
# clang's libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer). A project of its own:
# it needs only the VTK-free sources it fuzzes, not OpenMP, ParaView or the rest of the build.
cmake_minimum_required(VERSION 3.16)
project(TwisterForgeFuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

set(kernels "${CMAKE_CURRENT_SOURCE_DIR}/../../Kernels")
add_executable(FuzzScene FuzzScene.cpp
  "${kernels}/Scene/Scene.cpp"
  "${kernels}/Scene/SceneKeys.cpp"
  "${kernels}/Core/CurveResampling.cpp"
  "${kernels}/Funnel/ProfileSpline.cpp"
  "${kernels}/Funnel/ProfileKeyframes.cpp")
target_include_directories(FuzzScene PRIVATE "${kernels}")
target_link_libraries(FuzzScene PRIVATE glm::glm nlohmann_json::nlohmann_json)
set(sanitizers -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
target_compile_options(FuzzScene PRIVATE -g -O1 ${sanitizers} -Wno-unknown-pragmas)
target_link_options(FuzzScene PRIVATE ${sanitizers})
