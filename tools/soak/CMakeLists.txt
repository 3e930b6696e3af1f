# vkslam_soak (`make soak`): long KinectFusion and segmentation runs that sample resident memory
# and live Vulkan objects, and fail when either grows. Not part of the unit tests; a short smoke
# run of it is (Soak.Smoke).
add_executable(vkslam_soak main.cpp)
target_link_libraries(vkslam_soak PRIVATE vkslam_kfusion vkslam_segmentation vkslam_synth
                      CLI11::CLI11 ${OpenCV_LIBS})
add_dependencies(vkslam_soak vkslam_shaders)
