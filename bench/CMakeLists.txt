file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(bench_sources)
  add_executable(vkslam_bench ${bench_sources})
  target_link_libraries(vkslam_bench PRIVATE vkslam_synth vkslam_kfusion vkslam_datasets
                        vkslam_orb vkslam_cnn vkslam_flow vkslam_segmentation opencv_dnn
                        opencv_video
                        benchmark::benchmark)
  # segment_onnx_bench.cpp exports a model with tools/train_person_model.py at set-up.
  target_compile_definitions(vkslam_bench PRIVATE VKSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # OpenCV's TSDF volume (opencv2/rgbd, Debian's libopencv-contrib-dev) as the peer of
  # KinectFusion's integrate and raycast, where installed.
  if(TARGET opencv_rgbd)
    target_link_libraries(vkslam_bench PRIVATE opencv_rgbd)
    target_compile_definitions(vkslam_bench PRIVATE VKSLAM_HAVE_OPENCV_RGBD)
  endif()
  add_dependencies(vkslam_bench vkslam_shaders)
endif()
