# One static library per folder, bottom to top. Dependencies point one way:
# cli -> slam/* -> pipelines/* -> vk, fpga -> util.
function(vkslam_library name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(${name} PUBLIC ${ARGN})
  else()  # a header-only folder
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

set(src ${CMAKE_CURRENT_SOURCE_DIR})
vkslam_library(vkslam_util ${src}/util nlohmann_json::nlohmann_json Eigen3::Eigen)
vkslam_library(vkslam_vk ${src}/vk vkslam_util Vulkan::Vulkan ${CMAKE_DL_LIBS})
# Where the shaders lie relative to the binary holding the runtime (vk/kernel.cpp): an executable
# in bin/ or libvkslam in lib/, in an installed prefix and in the build tree alike.
file(RELATIVE_PATH bin_to_shaders /${CMAKE_INSTALL_BINDIR} /${VKSLAM_SHADER_SUBDIR})
file(RELATIVE_PATH lib_to_shaders /${CMAKE_INSTALL_LIBDIR} /${VKSLAM_SHADER_SUBDIR})
target_compile_definitions(vkslam_vk PRIVATE VKSLAM_BIN_TO_SHADERS="${bin_to_shaders}"
                                             VKSLAM_LIB_TO_SHADERS="${lib_to_shaders}")
vkslam_library(vkslam_fpga ${src}/fpga vkslam_util nlohmann_json::nlohmann_json)

vkslam_library(vkslam_synth ${src}/pipelines/synth
               vkslam_vk vkslam_fpga glm::glm Eigen3::Eigen ${OpenCV_LIBS})

vkslam_library(vkslam_eval ${src}/slam/eval vkslam_util Eigen3::Eigen)
vkslam_library(vkslam_kfusion ${src}/pipelines/kfusion
               vkslam_vk vkslam_fpga glm::glm Eigen3::Eigen ${OpenCV_LIBS})
add_dependencies(vkslam_kfusion vkslam_shaders)
vkslam_library(vkslam_orb ${src}/pipelines/orb
               vkslam_vk vkslam_fpga glm::glm Eigen3::Eigen ${OpenCV_LIBS})
add_dependencies(vkslam_orb vkslam_shaders)
vkslam_library(vkslam_cnn ${src}/pipelines/cnn
               vkslam_vk vkslam_fpga Eigen3::Eigen ${OpenCV_LIBS})
add_dependencies(vkslam_cnn vkslam_shaders)
vkslam_library(vkslam_dynfilter ${src}/pipelines/dynfilter vkslam_vk ${OpenCV_LIBS})
add_dependencies(vkslam_dynfilter vkslam_shaders)
vkslam_library(vkslam_flow ${src}/pipelines/flow vkslam_vk ${OpenCV_LIBS})
add_dependencies(vkslam_flow vkslam_shaders)
# The TFLite importer reads models through classes flatc generates from our subset of the schema.
set(tflite_schema ${src}/pipelines/cnn/tflite/schema.fbs)
set(tflite_generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/pipelines/cnn/tflite)
add_custom_command(
  OUTPUT ${tflite_generated_dir}/schema_generated.h
  COMMAND ${FLATC_EXECUTABLE} --cpp --scoped-enums --gen-object-api -o ${tflite_generated_dir} ${tflite_schema}
  DEPENDS ${tflite_schema}
  COMMENT "flatc: TFLite schema subset")
add_custom_target(vkslam_tflite_schema DEPENDS ${tflite_generated_dir}/schema_generated.h)
add_dependencies(vkslam_cnn vkslam_tflite_schema)
target_include_directories(vkslam_cnn PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(vkslam_cnn PUBLIC onnx_proto flatbuffers::flatbuffers)
vkslam_library(vkslam_fastslam ${src}/pipelines/fastslam
               vkslam_vk vkslam_fpga Eigen3::Eigen)
add_dependencies(vkslam_fastslam vkslam_shaders)
vkslam_library(vkslam_datasets ${src}/slam/datasets vkslam_eval Eigen3::Eigen ${OpenCV_LIBS})
vkslam_library(vkslam_viz ${src}/slam/viz vkslam_eval vkslam_util Eigen3::Eigen ${OpenCV_LIBS})
vkslam_library(vkslam_report ${src}/slam/report vkslam_eval vkslam_vk vkslam_fpga)
vkslam_library(vkslam_segmentation ${src}/slam/segmentation vkslam_cnn vkslam_datasets vkslam_viz
               nlohmann_json::nlohmann_json)
vkslam_library(vkslam_dense ${src}/slam/dense vkslam_kfusion vkslam_dynfilter vkslam_datasets vkslam_viz vkslam_report)
vkslam_library(vkslam_features ${src}/slam/features
               vkslam_orb vkslam_datasets vkslam_viz vkslam_report vkslam_eval)
vkslam_library(vkslam_fastslam_run ${src}/slam/fastslam
               vkslam_fastslam vkslam_synth vkslam_eval vkslam_viz vkslam_util ${OpenCV_LIBS})
vkslam_library(vkslam_synthetic ${src}/slam/synthetic vkslam_synth vkslam_datasets vkslam_viz)
vkslam_library(vkslam_dsslam ${src}/slam/dsslam vkslam_features vkslam_segmentation vkslam_dense
               vkslam_dynfilter vkslam_flow vkslam_synthetic vkslam_report ${OpenCV_LIBS})

# The CLI is one file per subcommand; each registers itself, so the sources are compiled straight
# into the executable (a static library would drop the registrations).
# What the subcommands link, as one target: the CLI fuzz target (fuzz/) compiles the same sources.
add_library(vkslam_cli_libraries INTERFACE)
target_link_libraries(vkslam_cli_libraries INTERFACE
                      vkslam_dsslam vkslam_segmentation vkslam_fastslam_run vkslam_features
                      vkslam_orb vkslam_dense vkslam_report vkslam_synthetic vkslam_synth
                      vkslam_datasets vkslam_eval vkslam_fpga CLI11::CLI11
                      nlohmann_json::nlohmann_json)
file(GLOB cli_sources CONFIGURE_DEPENDS ${src}/cli/*.cpp)
add_executable(vkslam ${cli_sources})
target_link_libraries(vkslam PRIVATE vkslam_cli_libraries)
add_dependencies(vkslam vkslam_shaders)

# libvkslam: the public API (include/vkslam, implemented in api/) as one shared library, the one
# thing an outside project links (vkslam::vkslam). Shared so that it knows where it is installed
# (vk/kernel.cpp finds the shaders from its own path) and so that the Python module and any
# number of user binaries share one copy; the folder libraries above are linked into it whole
# where used, and nothing of theirs is part of its interface. A new front type adds its header to
# include/vkslam, its implementation to api/ and its folder library to the list below.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in
               ${PROJECT_BINARY_DIR}/include/vkslam/version.hpp @ONLY)
file(GLOB api_sources CONFIGURE_DEPENDS ${src}/api/*.cpp)
add_library(vkslam_library SHARED ${api_sources})
add_library(vkslam::vkslam ALIAS vkslam_library)
set_target_properties(vkslam_library PROPERTIES
  OUTPUT_NAME vkslam EXPORT_NAME vkslam
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(vkslam_library PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(vkslam_library PRIVATE ${src})
target_link_libraries(vkslam_library PUBLIC opencv_core
                      PRIVATE vkslam_kfusion vkslam_orb vkslam_segmentation vkslam_dynfilter
                              vkslam_fastslam_run vkslam_vk vkslam_util)
target_compile_features(vkslam_library PUBLIC cxx_std_17)
# Only the public API is exported: the folder libraries' symbols stay inside libvkslam.
target_link_options(vkslam_library PRIVATE -Wl,--exclude-libs,ALL)
add_dependencies(vkslam_library vkslam_shaders)
