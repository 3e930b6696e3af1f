#include "slam/viz/viz.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/error.hpp"

namespace vkslam::slam::viz {

cv::Mat depth_colormap(const cv::Mat& depth, double max_m) {
  cv::Mat metres;
  if (depth.type() == CV_16UC1) {
    depth.convertTo(metres, CV_32F, 1.0 / 5000.0);
  } else if (depth.type() == CV_32FC1) {
    metres = depth;
  } else {
    throw Error("depth_colormap: expected CV_16UC1 or CV_32FC1 depth");
  }
  cv::Mat scaled;
  metres.convertTo(scaled, CV_8U, 255.0 / max_m);
  cv::Mat colored;
  cv::applyColorMap(scaled, colored, cv::COLORMAP_TURBO);
  colored.setTo(cv::Scalar(0, 0, 0), metres <= 0);
  return colored;
}

cv::Mat label_overlay(const cv::Mat& bgr, const cv::Mat& labels) {
  cv::Mat out = bgr.clone();
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  for (int id = 1; id <= static_cast<int>(max_label); ++id) {
    const cv::Mat region = labels == id;
    if (cv::countNonZero(region) == 0) {
      continue;
    }
    // A distinct hue per id, golden-ratio spaced.
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(static_cast<int>(id * 111.246) % 180, 220, 255));
    cv::Mat rgb;
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2BGR);
    const cv::Vec3b c = rgb.at<cv::Vec3b>(0, 0);
    cv::Mat tint(out.size(), CV_8UC3, cv::Scalar(c[0], c[1], c[2]));
    cv::Mat blended;
    cv::addWeighted(out, 0.45, tint, 0.55, 0, blended);
    blended.copyTo(out, region);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(region, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(out, contours, -1, cv::Scalar(c[0], c[1], c[2]), 2);
  }
  return out;
}

cv::Mat montage(const std::vector<cv::Mat>& images, const std::vector<std::string>& captions,
                int columns) {
  if (images.empty()) {
    throw Error("montage: no images");
  }
  const cv::Size size = images[0].size();
  const int caption_h = 26;
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  cv::Mat out(rows * (size.height + caption_h), columns * size.width, CV_8UC3,
              cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < images.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    const cv::Rect cell(c * size.width, r * (size.height + caption_h) + caption_h, size.width,
                        size.height);
    cv::Mat img = images[i];
    if (img.channels() == 1) {
      cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
    }
    if (img.size() != size) {
      cv::resize(img, img, size);
    }
    img.copyTo(out(cell));
    if (i < captions.size()) {
      // A caption wider than its picture shrinks to fit, so it does not run into the next one.
      double scale = 0.55;
      int baseline = 0;
      const int width =
          cv::getTextSize(captions[i], cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
      if (width > size.width - 12) {
        scale *= static_cast<double>(size.width - 12) / width;
      }
      cv::putText(out, captions[i], {cell.x + 6, cell.y - 8}, cv::FONT_HERSHEY_SIMPLEX, scale,
                  cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    }
  }
  return out;
}

ScaleBar scale_bar_for(double extent_m) {
  static const ScaleBar kBars[] = {{5.0, "5 m"},   {2.0, "2 m"},   {1.0, "1 m"},
                                   {0.5, "50 cm"}, {0.2, "20 cm"}, {0.1, "10 cm"},
                                   {0.05, "5 cm"}, {0.02, "2 cm"}, {0.01, "1 cm"}};
  for (const ScaleBar& bar : kBars) {
    if (bar.metres <= 0.4 * extent_m) {
      return bar;
    }
  }
  return kBars[std::size(kBars) - 1];
}

cv::Mat top_down_plan(const Eigen::Vector2d& bounds_min, const Eigen::Vector2d& bounds_max,
                      const std::vector<Footprint>& footprints, const std::vector<Path>& paths,
                      int width_px, const std::string& title) {
  const int margin = 40;
  const Eigen::Vector2d extent = bounds_max - bounds_min;
  const double scale = (width_px - 2 * margin) / extent.x();
  const int height_px = static_cast<int>(extent.y() * scale) + 2 * margin + 30;
  cv::Mat out(height_px, width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  auto to_px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(margin + (p.x() - bounds_min.x()) * scale),
                     static_cast<int>(height_px - margin - (p.y() - bounds_min.y()) * scale));
  };
  cv::rectangle(out, to_px(bounds_min), to_px(bounds_max), cv::Scalar(60, 60, 60), 2);
  for (const Footprint& f : footprints) {
    std::vector<cv::Point> poly;
    for (const auto& c : f.corners) {
      poly.push_back(to_px(c));
    }
    cv::fillConvexPoly(out, poly, cv::Scalar(205, 205, 205), cv::LINE_AA);
    cv::polylines(out, poly, true, cv::Scalar(140, 140, 140), 1, cv::LINE_AA);
  }
  // The legend hangs from the top right corner, as wide as its longest name.
  int widest_name = 0;
  for (const Path& path : paths) {
    widest_name = std::max(
        widest_name, cv::getTextSize(path.name, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, nullptr).width);
  }
  const int legend_x = std::max(margin, width_px - 12 - widest_name - 32);
  int legend_y = 22;
  for (const Path& path : paths) {
    std::vector<cv::Point> line;
    for (const auto& p : path.points) {
      line.push_back(to_px(p));
    }
    cv::polylines(out, line, false, path.color, 2, cv::LINE_AA);
    if (!line.empty()) {
      cv::circle(out, line.front(), 5, path.color, -1, cv::LINE_AA);
    }
    const std::size_t step = std::max<std::size_t>(1, path.points.size() / 12);
    for (std::size_t i = 0; i < path.headings.size() && i < path.points.size(); i += step) {
      const cv::Point a = to_px(path.points[i]);
      const cv::Point b = to_px(path.points[i] + 0.25 * path.headings[i]);
      cv::arrowedLine(out, a, b, path.color, 1, cv::LINE_AA, 0, 0.3);
    }
    cv::line(out, {legend_x, legend_y - 5}, {legend_x + 25, legend_y - 5}, path.color, 3);
    cv::putText(out, path.name, {legend_x + 32, legend_y}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    legend_y += 20;
  }
  cv::putText(out, title, {margin, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(30, 30, 30), 1,
              cv::LINE_AA);
  const ScaleBar bar = scale_bar_for(extent.x());
  const int bar_x =
      margin + 8 + cv::getTextSize(bar.label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, nullptr).width;
  cv::putText(out, bar.label, {margin, height_px - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  cv::line(out, {bar_x, height_px - 16},
           {bar_x + static_cast<int>(std::lround(bar.metres * scale)), height_px - 16},
           cv::Scalar(30, 30, 30), 2);
  return out;
}

std::vector<std::uint8_t> encode_png(const cv::Mat& image) {
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", image, png)) {
    throw Error("cannot encode a PNG image");
  }
  return png;
}

}  // namespace vkslam::slam::viz
