#include "slam/dsslam/semantic_removal.hpp"

#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "util/error.hpp"

namespace vkslam::slam::dsslam {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

cv::Mat dynamic_person_regions(const cv::Mat& person_mask,
                               const std::vector<cv::Point2f>& moving_points, int min_moving_points,
                               bool all_regions, int* regions, int* dynamic_regions) {
  if (person_mask.type() != CV_8UC1) {
    throw Error("semantic removal: the person mask must be an 8-bit image");
  }
  cv::Mat labels;
  const int count = cv::connectedComponents(person_mask > 0, labels, 8, CV_32S);
  int moving_on_people = 0;
  for (const cv::Point2f& p : moving_points) {
    const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
    if (x >= 0 && y >= 0 && x < labels.cols && y < labels.rows && labels.at<int>(y, x) > 0) {
      ++moving_on_people;
    }
  }
  const bool dynamic = all_regions || moving_on_people >= min_moving_points;
  if (regions) {
    *regions = count - 1;
  }
  if (dynamic_regions) {
    *dynamic_regions = dynamic ? count - 1 : 0;
  }
  cv::Mat out = cv::Mat::zeros(person_mask.size(), CV_8UC1);
  if (dynamic) {
    out.setTo(255, labels > 0);
  }
  return out;
}

Features remove_features_in_mask(const Features& features, const cv::Mat& removal_mask,
                                 std::vector<cv::KeyPoint>* removed) {
  if (removal_mask.empty()) {
    return features;
  }
  if (removal_mask.type() != CV_8UC1) {
    throw Error("semantic removal: the removal mask must be an 8-bit image");
  }
  Features out;
  std::vector<int> rows;
  for (std::size_t i = 0; i < features.keypoints.size(); ++i) {
    const cv::KeyPoint& kp = features.keypoints[i];
    const int x = static_cast<int>(std::lround(kp.pt.x)),
              y = static_cast<int>(std::lround(kp.pt.y));
    const bool inside = x >= 0 && y >= 0 && x < removal_mask.cols && y < removal_mask.rows &&
                        removal_mask.at<std::uint8_t>(y, x) != 0;
    if (inside) {
      if (removed) {
        removed->push_back(kp);
      }
      continue;
    }
    out.keypoints.push_back(kp);
    rows.push_back(static_cast<int>(i));
  }
  out.descriptors.create(static_cast<int>(rows.size()), features.descriptors.cols,
                         features.descriptors.empty() ? CV_8U : features.descriptors.type());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    features.descriptors.row(rows[r]).copyTo(out.descriptors.row(static_cast<int>(r)));
  }
  return out;
}

Features SemanticFrontend::extract(const cv::Mat& gray) {
  const auto start = Clock::now();
  Features all = inner_.extract(gray);
  inner_ms_ = ms_since(start);
  const cv::Mat mask = removal_mask_ ? removal_mask_() : cv::Mat();
  const auto removal_start = Clock::now();
  removed_.clear();
  Features kept = remove_features_in_mask(all, mask, &removed_);
  kept_ = kept.keypoints;
  removal_ms_ = ms_since(removal_start);
  return kept;
}

}  // namespace vkslam::slam::dsslam
