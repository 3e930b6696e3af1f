# The examples as an outside project builds them, against an installed vkslam:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-examples
cmake_minimum_required(VERSION 3.20)
project(vkslam_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(vkslam 0.1 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs features2d)

add_executable(kfusion_tum kfusion_tum.cpp)
target_link_libraries(kfusion_tum PRIVATE vkslam::vkslam opencv_imgcodecs)

add_executable(orb_image orb_image.cpp)
target_link_libraries(orb_image PRIVATE vkslam::vkslam opencv_imgcodecs opencv_features2d)
