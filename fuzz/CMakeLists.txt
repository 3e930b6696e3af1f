# libFuzzer targets, one per parser (fuzz/<name>_fuzz.cpp -> bin/fuzz_<name>), built only with
# VKSLAM_FUZZ=ON by clang in a build folder of their own (`make fuzz`: build-fuzz), where the
# whole project is compiled with -fsanitize=fuzzer-no-link,address,undefined. The target
# vkslam_fuzz builds them all and make_fuzz_seeds, which writes the seeds made by the project's
# own writers (scripts/run-fuzz adds them to the committed ones in fuzz/corpus/<name>).
add_custom_target(vkslam_fuzz)

function(vkslam_fuzz_target name)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(fuzz_${name} PRIVATE VKSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(vkslam_fuzz fuzz_${name})
endfunction()

vkslam_fuzz_target(tum_folder vkslam_datasets)
vkslam_fuzz_target(tum_trajectory vkslam_eval)
vkslam_fuzz_target(icl_nuim vkslam_datasets)
vkslam_fuzz_target(slambench_raw vkslam_datasets)
vkslam_fuzz_target(volume_file vkslam_kfusion)
vkslam_fuzz_target(ply vkslam_kfusion)
vkslam_fuzz_target(onnx vkslam_cnn)
vkslam_fuzz_target(tflite vkslam_cnn)
vkslam_fuzz_target(int8_fractions vkslam_cnn)
vkslam_fuzz_target(model_card vkslam_segmentation)
vkslam_fuzz_target(fastslam_world vkslam_fastslam_run)
vkslam_fuzz_target(orb_keypoints vkslam_orb)
target_sources(fuzz_orb_keypoints PRIVATE ${PROJECT_SOURCE_DIR}/src/cli/keypoints_file.cpp)
# Every subcommand's registration, without main().
file(GLOB cli_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
list(REMOVE_ITEM cli_sources ${PROJECT_SOURCE_DIR}/src/cli/main.cpp)
vkslam_fuzz_target(cli vkslam_cli_libraries)
target_sources(fuzz_cli PRIVATE ${cli_sources})

add_executable(make_fuzz_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_fuzz_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE vkslam_kfusion vkslam_datasets vkslam_cnn)
add_dependencies(vkslam_fuzz make_fuzz_seeds)
