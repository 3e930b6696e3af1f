# One static library per folder, bottom to top. Dependencies point one way:
# cli -> slam/* -> pipelines/* -> vk, fpga -> util.
function(vkslam_library name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${name} PUBLIC ${ARGN})
  else()  # a header-only folder
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

set(src ${CMAKE_CURRENT_SOURCE_DIR})
vkslam_library(vkslam_util ${src}/util nlohmann_json::nlohmann_json)
vkslam_library(vkslam_vk ${src}/vk vkslam_util Vulkan::Vulkan)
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

# The CLI is one file per subcommand; each registers itself, so the sources are compiled straight
# into the executable (a static library would drop the registrations).
file(GLOB cli_sources CONFIGURE_DEPENDS ${src}/cli/*.cpp)
add_executable(vkslam ${cli_sources})
target_link_libraries(vkslam PRIVATE vkslam_segmentation vkslam_fastslam_run vkslam_features vkslam_orb vkslam_dense vkslam_report vkslam_synthetic vkslam_synth vkslam_datasets vkslam_eval vkslam_fpga
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(vkslam vkslam_shaders)
