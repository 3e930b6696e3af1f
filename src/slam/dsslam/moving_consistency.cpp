#include "slam/dsslam/moving_consistency.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "slam/dsslam/check_flow.hpp"
#include "util/error.hpp"

namespace vkslam::slam::dsslam {
namespace {

double patch_sad(const cv::Mat& a, const cv::Point2f& pa, const cv::Mat& b, const cv::Point2f& pb) {
  const int ax = static_cast<int>(std::lround(pa.x)), ay = static_cast<int>(std::lround(pa.y));
  const int bx = static_cast<int>(std::lround(pb.x)), by = static_cast<int>(std::lround(pb.y));
  double sum = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const double d = static_cast<double>(a.at<std::uint8_t>(ay + dy, ax + dx)) -
                       static_cast<double>(b.at<std::uint8_t>(by + dy, bx + dx));
      sum += std::abs(d);
    }
  }
  return sum;
}

bool inside(const cv::Point2f& p, const cv::Size& size, int border) {
  const int b = std::max(border, 2);  // the 3x3 patch needs one pixel round the point's
  return p.x >= b && p.y >= b && p.x < size.width - b && p.y < size.height - b;
}

void require_equal_lengths(const std::vector<cv::Point2f>& previous,
                           const std::vector<cv::Point2f>& current) {
  if (previous.size() != current.size()) {
    throw Error("moving-consistency check: " + std::to_string(previous.size()) +
                " previous points but " + std::to_string(current.size()) + " current ones");
  }
}

template <typename Distance>
std::vector<std::uint8_t> classify_by(const Distance& distance,
                                      const std::vector<cv::Point2f>& previous,
                                      const std::vector<cv::Point2f>& current, double threshold_px,
                                      std::vector<double>* distances) {
  require_equal_lengths(previous, current);
  std::vector<std::uint8_t> moving(previous.size(), 0);
  if (distances) {
    distances->assign(previous.size(), 0.0);
  }
  for (std::size_t i = 0; i < previous.size(); ++i) {
    const double d = distance(previous[i], current[i]);
    moving[i] = d > threshold_px;
    if (distances) {
      (*distances)[i] = d;
    }
  }
  return moving;
}

}  // namespace

MotionTest parse_motion_test(const std::string& name) {
  if (name == "auto") {
    return MotionTest::Auto;
  }
  if (name == "epipolar") {
    return MotionTest::Epipolar;
  }
  throw Error("--moving-test " + name + ": unknown test (auto, epipolar)");
}

const char* motion_test_name(MotionTest test) {
  return test == MotionTest::Auto ? "auto" : "epipolar";
}

const char* motion_model_name(MotionModel model) {
  switch (model) {
    case MotionModel::Fundamental:
      return "F";
    case MotionModel::Homography:
      return "H";
    case MotionModel::None:
      break;
  }
  return "-";
}

std::vector<cv::Point2f> MovingCheckResult::moving_points() const {
  std::vector<cv::Point2f> out;
  for (std::size_t i = 0; i < current.size(); ++i) {
    if (moving[i]) {
      out.push_back(current[i]);
    }
  }
  return out;
}

double epipolar_distance(const cv::Matx33d& F, const cv::Point2f& previous,
                         const cv::Point2f& current) {
  const cv::Vec3d line = F * cv::Vec3d(previous.x, previous.y, 1.0);
  const double norm = std::hypot(line[0], line[1]);
  if (!(norm > 0)) {
    return 0;
  }
  return std::abs(line[0] * current.x + line[1] * current.y + line[2]) / norm;
}

double transfer_distance(const cv::Matx33d& H, const cv::Point2f& previous,
                         const cv::Point2f& current) {
  const cv::Vec3d p = H * cv::Vec3d(previous.x, previous.y, 1.0);
  if (!(std::abs(p[2]) > 0)) {
    return std::numeric_limits<double>::infinity();
  }
  return std::hypot(p[0] / p[2] - current.x, p[1] / p[2] - current.y);
}

std::vector<std::uint8_t> classify_moving(const cv::Matx33d& fundamental,
                                          const std::vector<cv::Point2f>& previous,
                                          const std::vector<cv::Point2f>& current,
                                          double threshold_px, std::vector<double>* distances) {
  return classify_by([&](const cv::Point2f& p,
                         const cv::Point2f& q) { return epipolar_distance(fundamental, p, q); },
                     previous, current, threshold_px, distances);
}

std::vector<std::uint8_t> classify_moving_by_homography(const cv::Matx33d& homography,
                                                        const std::vector<cv::Point2f>& previous,
                                                        const std::vector<cv::Point2f>& current,
                                                        double threshold_px,
                                                        std::vector<double>* distances) {
  return classify_by([&](const cv::Point2f& p,
                         const cv::Point2f& q) { return transfer_distance(homography, p, q); },
                     previous, current, threshold_px, distances);
}

void classify_pairs(MovingCheckResult& result, const MovingCheckOptions& options) {
  require_equal_lengths(result.previous, result.current);
  const std::size_t n = result.previous.size();
  result.moving.assign(n, 0);
  result.distance_px.assign(n, 0.0);
  result.model = MotionModel::None;
  result.has_fundamental = result.has_homography = false;
  result.homography_support = 0;
  if (n < 8) {
    return;
  }
  if (options.test == MotionTest::Auto) {
    const cv::Mat H = cv::findHomography(result.previous, result.current, cv::RANSAC,
                                         options.homography_ransac_px);
    if (H.rows == 3 && H.cols == 3) {
      result.has_homography = true;
      H.convertTo(cv::Mat(3, 3, CV_64F, result.homography.val), CV_64F);
      result.moving =
          classify_moving_by_homography(result.homography, result.previous, result.current,
                                        options.moving_threshold_px, &result.distance_px);
      const auto within =
          static_cast<double>(std::count(result.moving.begin(), result.moving.end(), 0));
      result.homography_support = within / static_cast<double>(n);
      if (result.homography_support >= options.homography_majority) {
        result.model = MotionModel::Homography;
        return;
      }
      result.moving.assign(n, 0);
      result.distance_px.assign(n, 0.0);
    }
  }
  // The fundamental matrix's RANSAC only where the homography did not decide.
  const cv::Mat F = cv::findFundamentalMat(result.previous, result.current, cv::FM_RANSAC,
                                           options.ransac_threshold_px, options.ransac_confidence);
  if (F.rows == 3 && F.cols == 3) {
    result.has_fundamental = true;
    F.convertTo(cv::Mat(3, 3, CV_64F, result.fundamental.val), CV_64F);
    result.model = MotionModel::Fundamental;
    result.moving = classify_moving(result.fundamental, result.previous, result.current,
                                    options.moving_threshold_px, &result.distance_px);
  }
}

MovingCheckResult moving_consistency_check(const cv::Mat& previous_gray,
                                           const cv::Mat& current_gray,
                                           const MovingCheckOptions& options, CheckFlow* flow) {
  if (previous_gray.type() != CV_8UC1 || current_gray.type() != CV_8UC1 ||
      previous_gray.size() != current_gray.size()) {
    throw Error("moving-consistency check: the frames must be 8-bit grey images of one size");
  }
  MovingCheckResult result;
  using Clock = std::chrono::steady_clock;
  const auto ms_since = [](Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  };
  auto start = Clock::now();
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(previous_gray, corners, options.max_corners, options.corner_quality,
                          options.corner_min_distance_px, cv::noArray(), 3, options.harris, 0.04);
  result.corners = corners.size();
  result.corners_ms = ms_since(start);
  if (corners.empty()) {
    return result;
  }
  start = Clock::now();
  const FlowTracks tracks = flow ? flow->track(previous_gray, current_gray, corners)
                                 : host_flow(previous_gray, current_gray, corners, options);
  const cv::Size size = previous_gray.size();
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const cv::Point2f& tracked = tracks.tracked[i];
    if (!tracks.found[i] || !inside(corners[i], size, options.border_px) ||
        !inside(tracked, size, options.border_px)) {
      continue;
    }
    if (patch_sad(previous_gray, corners[i], current_gray, tracked) > options.max_patch_sad) {
      continue;
    }
    result.previous.push_back(corners[i]);
    result.current.push_back(tracked);
  }
  result.flow_ms = ms_since(start);
  start = Clock::now();
  classify_pairs(result, options);
  result.models_ms = ms_since(start);
  return result;
}

}  // namespace vkslam::slam::dsslam
