#pragma once
// DS-SLAM's moving-consistency check (the tracking thread's dynamic-point test): corners of the
// previous frame (Shi-Tomasi/Harris, quality 0.01, at least 8 px apart, at most 1000), tracked
// into the current frame by pyramidal Lucas-Kanade, pairs near the border or whose 3x3 patches
// differ too much dropped, a fundamental matrix by RANSAC over the rest, and every tracked
// point's distance from its epipolar line: a point farther than the threshold is moving.
//
// It runs on the host with OpenCV: a few hundred points per frame are far too little work to pay
// for a dispatch and the readback on a GPU, and on lavapipe the "GPU" is these same CPU cores.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace vkslam::slam::dsslam {

struct MovingCheckOptions {
  int max_corners = 1000;
  double corner_quality = 0.01;
  double corner_min_distance_px = 8;
  bool harris = true;
  int flow_window_px = 21;
  int flow_levels = 3;
  int border_px = 5;  // pairs this close to the image border are dropped
  // Pairs whose 3x3 grey patches differ by more than this (sum of absolute differences, DS-SLAM's
  // 2120 of at most 9 x 255) are dropped.
  double max_patch_sad = 2120;
  double ransac_threshold_px = 0.1;  // the fundamental matrix's RANSAC (DS-SLAM's 0.1, 0.99)
  double ransac_confidence = 0.99;
  double epipolar_threshold_px = 1.0;  // farther from the epipolar line: moving
};

struct MovingCheckResult {
  std::size_t corners = 0;            // found in the previous frame
  std::vector<cv::Point2f> previous;  // the pairs kept after flow, border and patch tests
  std::vector<cv::Point2f> current;
  std::vector<double> epipolar_distance_px;  // per pair; 0 without a fundamental matrix
  std::vector<std::uint8_t> moving;          // per pair
  bool has_fundamental = false;              // RANSAC found one (needs 8 pairs)
  cv::Matx33d fundamental = cv::Matx33d::zeros();
  std::vector<cv::Point2f> moving_points() const;  // current positions of the moving pairs
};

// The distance, in pixels, of `current` from the epipolar line F * previous (x'^T F x = 0).
double epipolar_distance(const cv::Matx33d& fundamental, const cv::Point2f& previous,
                         const cv::Point2f& current);

// Distances of every pair and the moving flags (distance > threshold). Throws vkslam::Error when
// the lists differ in length.
std::vector<std::uint8_t> classify_moving(const cv::Matx33d& fundamental,
                                          const std::vector<cv::Point2f>& previous,
                                          const std::vector<cv::Point2f>& current,
                                          double threshold_px, std::vector<double>* distances);

// The whole check between two 8-bit grey frames of one size (vkslam::Error otherwise).
MovingCheckResult moving_consistency_check(const cv::Mat& previous_gray,
                                           const cv::Mat& current_gray,
                                           const MovingCheckOptions& options = {});

}  // namespace vkslam::slam::dsslam
