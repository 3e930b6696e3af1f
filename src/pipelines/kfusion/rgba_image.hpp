#pragma once
// The render kernels' output (RGBA8 packed in a uint per pixel, R in the low byte) as the BGR
// image OpenCV writes.
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>

#include "pipelines/kfusion/preprocess.hpp"

namespace vkslam::kfusion {

cv::Mat rgba_to_bgr(std::span<const std::uint32_t> rgba, ImageSize size);

}  // namespace vkslam::kfusion
