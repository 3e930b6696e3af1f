#pragma once
// CPU references of the descriptor kernels (shaders/orb/gaussian_blur.comp, rbrief.comp), on
// bordered level images (CV_8UC1, the level with `border` pixels a side).
#include <vector>

#include <opencv2/core.hpp>

#include "pipelines/orb/descriptor.hpp"

namespace vkslam::orb {

// The level's interior blurred (7x7, sigma 2) reading the border for the outer taps; the border
// copied through.
cv::Mat gaussian_blur_reference(const cv::Mat& bordered, int border, BlurArithmetic arithmetic);

// rBRIEF on blurred bordered levels (layout order, each with layout.levels[l].border): one
// 32-byte row per keypoint record, samples clamped to the bordered level as the kernel does.
cv::Mat rbrief_reference(const std::vector<cv::Mat>& blurred, const PackedPyramid& layout,
                         const std::vector<RbriefKeypoint>& keypoints);

}  // namespace vkslam::orb
