#include "pipelines/orb/descriptor_reference.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pipelines/orb/brief_pattern.hpp"
#include "util/error.hpp"

namespace vkslam::orb {

cv::Mat gaussian_blur_reference(const cv::Mat& bordered, int border, BlurArithmetic arithmetic) {
  if (bordered.type() != CV_8UC1 || border < kBlurRadius || bordered.cols <= 2 * border ||
      bordered.rows <= 2 * border) {
    throw Error(
        "gaussian_blur_reference: a CV_8UC1 image with a border of at least 3 pixels "
        "around a non-empty level is needed");
  }
  const auto fixed = gaussian_kernel_fixed();
  const auto kf = gaussian_kernel_float();
  cv::Mat out = bordered.clone();
  const auto px = [&](int y, int x) { return bordered.at<std::uint8_t>(y, x); };
  for (int y = border; y < bordered.rows - border; ++y) {
    for (int x = border; x < bordered.cols - border; ++x) {
      if (arithmetic == BlurArithmetic::FixedPoint) {
        std::uint32_t s = 0;
        for (int j = 0; j < 7; ++j) {
          std::uint32_t h = 0;
          for (int i = 0; i < 7; ++i) {
            h += fixed[i] * px(y + j - 3, x + i - 3);
          }
          s += fixed[j] * h;
        }
        out.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((s + 32768u) >> 16);
      } else {
        float h[7];
        for (int j = 0; j < 7; ++j) {
          float r = float(px(y + j - 3, x - 3)) * kf[0];
          for (int i = 1; i < 7; ++i) {
            r = std::fma(float(px(y + j - 3, x + i - 3)), kf[i], r);
          }
          h[j] = r;
        }
        float s = kf[3] * h[3];
        for (int j = 1; j <= 3; ++j) {
          const float pair = h[3 + j] + h[3 - j];
          s = std::fma(pair, kf[3 + j], s);
        }
        const float r = std::nearbyint(s);
        out.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::clamp(r, 0.f, 255.f));
      }
    }
  }
  return out;
}

namespace {

int rotate(int u, int v, float c, float s, bool second) {
  // One rounding per operation, as OpenCV's scalar code; volatile keeps the compiler from fusing.
  volatile float p = float(u) * (second ? s : c);
  volatile float q = float(v) * (second ? c : s);
  const float r = second ? p + q : p - q;
  return static_cast<int>(std::nearbyint(r));
}

}  // namespace

cv::Mat rbrief_reference(const std::vector<cv::Mat>& blurred, const PackedPyramid& layout,
                         const std::vector<RbriefKeypoint>& keypoints) {
  if (blurred.size() != layout.levels.size()) {
    throw Error("rbrief_reference: " + std::to_string(blurred.size()) + " levels for a layout of " +
                std::to_string(layout.levels.size()));
  }
  const auto& pattern = brief_pattern_31();
  cv::Mat out(static_cast<int>(keypoints.size()), kDescriptorBytes, CV_8UC1, cv::Scalar(0));
  for (std::size_t k = 0; k < keypoints.size(); ++k) {
    const RbriefKeypoint& kp = keypoints[k];
    const std::uint32_t l = std::min<std::uint32_t>(kp.level, kMaxLevels - 1);
    if (l >= blurred.size()) {
      throw Error("rbrief_reference: keypoint " + std::to_string(k) + " on level " +
                  std::to_string(kp.level) + " of " + std::to_string(blurred.size()));
    }
    const PackedLevel& level = layout.levels[l];
    const cv::Mat& image = blurred[l];
    const int b = static_cast<int>(level.border);
    const auto sample = [&](int x, int y) {
      x = std::clamp(x, -b, static_cast<int>(level.width) + b - 1);
      y = std::clamp(y, -b, static_cast<int>(level.height) + b - 1);
      return image.at<std::uint8_t>(y + b, x + b);
    };
    for (int t = 0; t < kBriefTests; ++t) {
      const int x1 = pattern[4 * t], y1 = pattern[4 * t + 1];
      const int x2 = pattern[4 * t + 2], y2 = pattern[4 * t + 3];
      const int i1 = sample(kp.x + rotate(x1, y1, kp.cos_a, kp.sin_a, false),
                            kp.y + rotate(x1, y1, kp.cos_a, kp.sin_a, true));
      const int i2 = sample(kp.x + rotate(x2, y2, kp.cos_a, kp.sin_a, false),
                            kp.y + rotate(x2, y2, kp.cos_a, kp.sin_a, true));
      if (i1 < i2) {
        out.at<std::uint8_t>(static_cast<int>(k), t / 8) |=
            static_cast<std::uint8_t>(1u << (t % 8));
      }
    }
  }
  return out;
}

}  // namespace vkslam::orb
