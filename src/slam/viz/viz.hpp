#pragma once
// Pictures people look at: depth in colour, person masks over the image, captioned montages and
// top-down plans of trajectories. All return CV_8UC3 BGR images ready for PNG.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vkslam::slam::viz {

// Depth (CV_16U at 5000 per metre, or CV_32F metres) in a perceptual colour map, 0 in black.
cv::Mat depth_colormap(const cv::Mat& depth, double max_m);

// The image with each labelled region (CV_8U ids, 0 = none) tinted in its own colour and outlined.
cv::Mat label_overlay(const cv::Mat& bgr, const cv::Mat& labels);

// Images (all the same size) in a grid of `columns`, each with its caption above it.
cv::Mat montage(const std::vector<cv::Mat>& images, const std::vector<std::string>& captions,
                int columns);

// A top-down plan in metres (x right, y up on the page): boxes as grey footprints, named paths as
// coloured polylines, with a legend and a scale bar. `bounds_min`/`bounds_max` frame the plot.
struct Footprint {
  std::vector<Eigen::Vector2d> corners;
};
struct Path {
  std::string name;
  std::vector<Eigen::Vector2d> points;
  cv::Scalar color;
  std::vector<Eigen::Vector2d> headings;  // optional, unit vectors: drawn as ticks every few points
};
cv::Mat top_down_plan(const Eigen::Vector2d& bounds_min, const Eigen::Vector2d& bounds_max,
                      const std::vector<Footprint>& footprints, const std::vector<Path>& paths,
                      int width_px, const std::string& title);

// The plan's scale bar: the longest of 1, 2 or 5 times a power of ten metres (1 cm to 5 m) that
// is at most 0.4 of the plot's width `extent_m`.
struct ScaleBar {
  double metres;
  const char* label;  // "20 cm"
};
ScaleBar scale_bar_for(double extent_m);

std::vector<std::uint8_t> encode_png(const cv::Mat& image);

}  // namespace vkslam::slam::viz
