# One test executable per folder (mirroring src/), each test case a ctest entry. Every test runs
# with Vulkan validation and synchronization validation on; any validation message fails it.
include(GoogleTest)

add_library(vkslam_test_support STATIC support/cli.cpp support/main.cpp)
target_include_directories(vkslam_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vkslam_test_support PUBLIC vkslam_util GTest::gtest GTest::gmock)
target_compile_definitions(vkslam_test_support PUBLIC
  VKSLAM_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  VKSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/support/vulkan.cpp)
  add_library(vkslam_test_vulkan STATIC support/vulkan.cpp)
  target_link_libraries(vkslam_test_vulkan PUBLIC vkslam_test_support vkslam_vk)
endif()

vkslam_add_shaders(vkslam_test_shaders ${CMAKE_CURRENT_SOURCE_DIR}/vk/shaders test)

# vkslam_add_test_folder(<name> <folder> <libraries>...): every *.cpp in <folder> becomes
# test_<name>, linked with the test support and <libraries>.
function(vkslam_add_test_folder name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${name} ${sources})
  target_link_libraries(test_${name} PRIVATE vkslam_test_support ${ARGN})
  gtest_discover_tests(test_${name}
    PROPERTIES ENVIRONMENT "VKSLAM_VALIDATION=1" TIMEOUT 300
    DISCOVERY_TIMEOUT 60)
endfunction()

vkslam_add_test_folder(util util vkslam_util)
vkslam_add_test_folder(fpga fpga vkslam_fpga)
vkslam_add_test_folder(datasets slam/datasets vkslam_datasets)
vkslam_add_test_folder(eval slam/eval vkslam_eval)
if(TARGET vkslam_test_vulkan)
  vkslam_add_test_folder(vk vk vkslam_test_vulkan)
  if(TARGET test_vk)
    add_dependencies(test_vk vkslam_test_shaders)
  endif()
  vkslam_add_test_folder(synth pipelines/synth vkslam_test_vulkan vkslam_synthetic)
  vkslam_add_test_folder(synthetic slam/synthetic vkslam_test_vulkan vkslam_synthetic)
  vkslam_add_test_folder(kfusion pipelines/kfusion vkslam_test_vulkan vkslam_kfusion)
  vkslam_add_test_folder(dense slam/dense vkslam_test_vulkan vkslam_dense vkslam_synthetic)
  vkslam_add_test_folder(orb pipelines/orb vkslam_test_vulkan vkslam_orb vkslam_synthetic)
  vkslam_add_test_folder(cnn pipelines/cnn vkslam_test_vulkan vkslam_cnn vkslam_synthetic opencv_dnn)
  vkslam_add_test_folder(dynfilter pipelines/dynfilter vkslam_test_vulkan vkslam_dynfilter
                         vkslam_synthetic)
  vkslam_add_test_folder(fastslam pipelines/fastslam vkslam_test_vulkan vkslam_fastslam)
  vkslam_add_test_folder(fastslam_run slam/fastslam vkslam_test_vulkan vkslam_fastslam_run)
  vkslam_add_test_folder(features slam/features vkslam_test_vulkan vkslam_features vkslam_synthetic)
endif()
# The CLI tests run build/bin/vkslam as a user would.
vkslam_add_test_folder(cli cli ${OpenCV_LIBS})
if(TARGET test_cli)
  add_dependencies(test_cli vkslam vkslam_shaders)
endif()

# The build itself: a shader that does not compile fails it, naming the file and line.
add_test(NAME Build.ShaderErrorNamesFileAndLine
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_BINARY_DIR}/shader-error-test
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/build/shader_error_test.cmake)
