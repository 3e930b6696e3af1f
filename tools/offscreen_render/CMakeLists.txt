# offscreen_render: renders a saved TSDF volume (volume.tsdf) off-screen to PNG, with no window or
# display: compute shaders only, so it runs on lavapipe and on any Vulkan GPU. The same command
# line and output as `vkslam render` (src/cli/render_options.cpp, compiled into both).
add_executable(offscreen_render main.cpp ${PROJECT_SOURCE_DIR}/src/cli/render_options.cpp
               ${PROJECT_SOURCE_DIR}/src/cli/number_list.cpp)
target_link_libraries(offscreen_render PRIVATE vkslam_kfusion vkslam_eval CLI11::CLI11
                      nlohmann_json::nlohmann_json ${OpenCV_LIBS})
add_dependencies(offscreen_render vkslam_shaders)
