#include "pipelines/kfusion/rgba_image.hpp"

namespace vkslam::kfusion {

cv::Mat rgba_to_bgr(std::span<const std::uint32_t> rgba, ImageSize size) {
  cv::Mat out(static_cast<int>(size.height), static_cast<int>(size.width), CV_8UC3);
  for (std::size_t i = 0; i < rgba.size(); ++i) {
    const std::uint32_t c = rgba[i];
    out.at<cv::Vec3b>(static_cast<int>(i / size.width), static_cast<int>(i % size.width)) =
        cv::Vec3b(static_cast<std::uint8_t>((c >> 16) & 0xFF),
                  static_cast<std::uint8_t>((c >> 8) & 0xFF), static_cast<std::uint8_t>(c & 0xFF));
  }
  return out;
}

}  // namespace vkslam::kfusion
