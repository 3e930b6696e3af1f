cmake_minimum_required(VERSION 3.25)
project(vkslam VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent throughout: the folder libraries are linked into the shared libvkslam and
# the Python module as well as into the executables.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(VKSLAM_WERROR "Treat compiler warnings as errors" OFF)
add_compile_options(-Wall -Wextra)
if(VKSLAM_WERROR)
  add_compile_options(-Werror)
endif()
# The libFuzzer targets in fuzz/ (`make fuzz`): clang only, in a build folder of their own, with
# everything compiled for coverage-guided fuzzing under AddressSanitizer and UBSan.
option(VKSLAM_FUZZ "Build the libFuzzer targets in fuzz/ (clang; its own build folder)" OFF)
if(VKSLAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VKSLAM_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# AddressSanitizer + UndefinedBehaviorSanitizer over everything we compile (`make test-asan`, with
# the suppressions and options in tools/sanitizers/). UBSan does not recover, so a report fails
# the test that caused it.
option(VKSLAM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(VKSLAM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The build tree has the layout of an installed prefix: executables in build/bin, libvkslam in
# build/lib, shaders in build/share/vkslam/shaders, so the runtime finds the shaders relative to
# the binary that holds its code (the executable or libvkslam) in both.
include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(VKSLAM_SHADER_SUBDIR ${CMAKE_INSTALL_DATADIR}/vkslam/shaders)
set(VKSLAM_SHADER_OUTPUT_DIR ${CMAKE_BINARY_DIR}/${VKSLAM_SHADER_SUBDIR})
# The shipped models (models/<name>/*.onnx with their .json model cards) beside the shaders, as in
# an installed prefix: the built-in models are found there.
set(VKSLAM_MODEL_SUBDIR ${CMAKE_INSTALL_DATADIR}/vkslam/models)
file(GLOB_RECURSE VKSLAM_MODEL_FILES CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/models
     ${PROJECT_SOURCE_DIR}/models/*.onnx ${PROJECT_SOURCE_DIR}/models/*.onnx.json)
foreach(model_file ${VKSLAM_MODEL_FILES})
  configure_file(models/${model_file} ${CMAKE_BINARY_DIR}/${VKSLAM_MODEL_SUBDIR}/${model_file}
                 COPYONLY)
endforeach()

find_package(Vulkan REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d video features2d)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# The CNN model importers: ONNX through the protobuf classes Debian's libonnx-dev ships (its
# targets name protobuf::libprotobuf without finding it), TFLite through FlatBuffers with a schema
# compiled by flatc.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
find_package(FlatBuffers REQUIRED)
find_program(FLATC_EXECUTABLE flatc REQUIRED)

include(cmake/Shaders.cmake)

add_subdirectory(shaders)
add_subdirectory(src)
add_subdirectory(tools/offscreen_render)
add_subdirectory(tools/soak)
add_subdirectory(python)
if(VKSLAM_FUZZ)
  add_subdirectory(fuzz)
endif()
include(cmake/Install.cmake)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
