#include "pipelines/orb/pyramid_reference.hpp"

#include <algorithm>
#include <string>

#include "pipelines/orb/pyramid.hpp"
#include "util/error.hpp"

namespace vkslam::orb {

cv::Mat resize_linear_exact_reference(const cv::Mat& src, cv::Size size) {
  if (src.type() != CV_8UC1 || src.empty() || size.width <= 0 || size.height <= 0) {
    throw Error("ORB resize reference: needs a non-empty 8-bit grey image and a size");
  }
  const auto tx = linear_exact_taps(src.cols, size.width);
  const auto ty = linear_exact_taps(src.rows, size.height);
  cv::Mat dst(size, CV_8UC1);
  auto hline = [&](const ResizeTap& t, int y) -> std::uint32_t {
    const std::uint8_t* row = src.ptr<std::uint8_t>(y);
    const std::uint32_t a = row[t.offset];
    const std::uint32_t b = t.weight == 0 ? 0 : row[t.offset + 1];
    return (256 - t.weight) * a + t.weight * b;  // 8.8 fixed point
  };
  for (int y = 0; y < size.height; ++y) {
    const ResizeTap& v = ty[y];
    for (int x = 0; x < size.width; ++x) {
      const std::uint32_t h0 = hline(tx[x], static_cast<int>(v.offset));
      const std::uint32_t h1 = v.weight == 0 ? 0 : hline(tx[x], static_cast<int>(v.offset) + 1);
      const std::uint32_t value = ((256 - v.weight) * h0 + v.weight * h1 + 32768) >> 16;
      dst.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::min<std::uint32_t>(value, 255));
    }
  }
  return dst;
}

cv::Mat reflect101_border_reference(const cv::Mat& src, int border) {
  cv::Mat dst(src.rows + 2 * border, src.cols + 2 * border, CV_8UC1);
  for (int y = 0; y < dst.rows; ++y) {
    const int sy = reflect101(y - border, src.rows);
    for (int x = 0; x < dst.cols; ++x) {
      dst.at<std::uint8_t>(y, x) = src.at<std::uint8_t>(sy, reflect101(x - border, src.cols));
    }
  }
  return dst;
}

std::vector<cv::Mat> pyramid_reference_mats(const cv::Mat& gray, const OrbParams& params) {
  const LevelSize image{static_cast<std::uint32_t>(gray.cols),
                        static_cast<std::uint32_t>(gray.rows)};
  const auto layouts = level_layouts(params, image);
  std::vector<cv::Mat> interiors, bordered;
  for (int l = 0; l < params.nlevels; ++l) {
    const cv::Size size(static_cast<int>(layouts[l].size.width),
                        static_cast<int>(layouts[l].size.height));
    cv::Mat level;
    if (l == params.first_level) {
      level = gray.clone();
    } else {
      level = resize_linear_exact_reference(l < params.first_level ? gray : interiors.back(), size);
    }
    interiors.push_back(level);
    bordered.push_back(reflect101_border_reference(level, static_cast<int>(layouts[l].border)));
  }
  return bordered;
}

std::vector<std::vector<std::uint8_t>> pyramid_reference(const cv::Mat& gray,
                                                         const OrbParams& params) {
  const LevelSize image{static_cast<std::uint32_t>(gray.cols),
                        static_cast<std::uint32_t>(gray.rows)};
  const auto layouts = level_layouts(params, image);
  const auto mats = pyramid_reference_mats(gray, params);
  std::vector<std::vector<std::uint8_t>> levels;
  for (std::size_t l = 0; l < mats.size(); ++l) {
    std::vector<std::uint8_t> bytes(layouts[l].bytes(), 0);
    for (int y = 0; y < mats[l].rows; ++y) {
      std::copy(mats[l].ptr<std::uint8_t>(y), mats[l].ptr<std::uint8_t>(y) + mats[l].cols,
                bytes.begin() + std::size_t(y) * layouts[l].stride);
    }
    levels.push_back(std::move(bytes));
  }
  return levels;
}

}  // namespace vkslam::orb
