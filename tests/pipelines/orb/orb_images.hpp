#pragma once
// Test images for the ORB tests: a photo-like procedural image and a frame of the synthetic
// world, both 8-bit grey.
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "pipelines/synth/renderer.hpp"
#include "support/vulkan.hpp"

namespace vkslam::test {

// A photo-like procedural image: a lit gradient, a few hundred overlapping shapes of random
// greys (rectangles, ellipses, polygons, lines), text, a blur like a lens's and sensor noise.
inline cv::Mat photo_like(std::mt19937& rng, int width, int height) {
  std::uniform_int_distribution<int> grey(20, 235);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  cv::Mat image(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<std::uint8_t>(y, x) =
          cv::saturate_cast<std::uint8_t>(60 + 100.0 * x / width + 40.0 * std::sin(y * 0.02));
    }
  }
  for (int s = 0; s < 260; ++s) {
    const cv::Point c(static_cast<int>(u(rng) * width), static_cast<int>(u(rng) * height));
    const int r = 3 + static_cast<int>(u(rng) * u(rng) * width / 5);
    switch (s % 4) {
      case 0:
        cv::rectangle(image, c, c + cv::Point(r, static_cast<int>(r * (0.3 + u(rng)))), grey(rng),
                      cv::FILLED);
        break;
      case 1:
        cv::ellipse(image, c, cv::Size(r, r / 2 + 1), u(rng) * 180, 0, 360, grey(rng), cv::FILLED);
        break;
      case 2: {
        std::vector<cv::Point> poly;
        for (int k = 0; k < 5; ++k) {
          poly.push_back(c + cv::Point(static_cast<int>((u(rng) - 0.5) * 2 * r),
                                       static_cast<int>((u(rng) - 0.5) * 2 * r)));
        }
        cv::fillPoly(image, std::vector<std::vector<cv::Point>>{poly}, grey(rng));
        break;
      }
      default:
        cv::line(image, c, c + cv::Point(r, r / 3), grey(rng), 1 + static_cast<int>(u(rng) * 3));
    }
  }
  cv::putText(image, "vkslam ORB 0123", cv::Point(width / 8, height / 2), cv::FONT_HERSHEY_SIMPLEX,
              width / 400.0, 250, 2);
  cv::GaussianBlur(image, image, cv::Size(5, 5), 0.8);
  cv::Mat noise(height, width, CV_16SC1);
  cv::randn(noise, 0, 3);
  cv::Mat noisy;
  image.convertTo(noisy, CV_16SC1);
  noisy += noise;
  noisy.convertTo(image, CV_8UC1);
  return image;
}

inline cv::Mat rendered_frame(std::uint32_t seed, std::uint32_t frame_index) {
  synth::WorldConfig config;  // 640x480, ICL-NUIM's camera
  config.seed = seed;
  config.people = 2;
  synth::SyntheticRenderer renderer(test::context(), config);
  const synth::RenderedFrame frame = renderer.render(frame_index);
  cv::Mat gray;
  cv::cvtColor(frame.rgb_bgr, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

}  // namespace vkslam::test
