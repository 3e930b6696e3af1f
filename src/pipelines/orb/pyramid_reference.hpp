#pragma once
// CPU references of the pyramid: INTER_LINEAR_EXACT resize in OpenCV's exact fixed point (from
// pyramid.hpp's taps) and the reflect-101 border, and the whole pyramid in the GPU's layout.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipelines/orb/types.hpp"

namespace vkslam::orb {

// cv::resize(src, dst, size, 0, 0, INTER_LINEAR_EXACT) for CV_8UC1, exact integers.
cv::Mat resize_linear_exact_reference(const cv::Mat& src, cv::Size size);
// cv::copyMakeBorder(src, dst, b, b, b, b, BORDER_REFLECT_101).
cv::Mat reflect101_border_reference(const cv::Mat& src, int border);
// Every level's bytes in LevelLayout order (what PyramidStage's level buffers hold).
std::vector<std::vector<std::uint8_t>> pyramid_reference(const cv::Mat& gray,
                                                         const OrbParams& params);
// The same pyramid as bordered CV_8UC1 images (rows x (width + 2 border)).
std::vector<cv::Mat> pyramid_reference_mats(const cv::Mat& gray, const OrbParams& params);

}  // namespace vkslam::orb
