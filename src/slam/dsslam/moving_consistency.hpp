#pragma once
// DS-SLAM's moving-consistency check (the tracking thread's dynamic-point test): corners of the
// previous frame (Shi-Tomasi/Harris, quality 0.01, at least 8 px apart, at most 1000), tracked
// into the current frame by pyramidal Lucas-Kanade, pairs near the border or whose 3x3 patches
// differ too much dropped, a fundamental matrix by RANSAC over the rest, and every tracked
// point's distance from its epipolar line: a point farther than the threshold is moving.
//
// The epipolar distance cannot see motion along the epipolar lines, and between consecutive
// frames of a still or turning camera (fr3 walking_static, walking_rpy) the fundamental matrix is
// not constrained at all: with no parallax, every F = [e]x fits the static points, and RANSAC
// picks the epipole that also fits the walkers, on their line of motion. So the check also fits a
// homography by RANSAC, and where it maps most pairs to within the threshold (no parallax to
// speak of), a pair's distance from the homography's prediction decides instead (the model
// selection ORB-SLAM makes between H and F, here by the share of pairs the homography explains).
// `MotionTest::Epipolar` keeps DS-SLAM's rule. The homography also flags the static points whose
// parallax exceeds the threshold (some 8% of them with a hand-held camera at 30 fps, 3% with a
// still one). Only moving points on people count, so what that costs is the features of someone
// sitting still before a moving camera.
//
// It runs on the host with OpenCV, but for the flow, which runs where a CheckFlow says
// (check_flow.hpp: host, device, or whichever is faster); without one, on the host.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vkslam::slam::dsslam {

class CheckFlow;

enum class MotionTest { Epipolar, Auto };
enum class MotionModel { None, Fundamental, Homography };  // the one a check used
MotionTest parse_motion_test(const std::string& name);     // throws vkslam::Error naming it
const char* motion_test_name(MotionTest test);
const char* motion_model_name(MotionModel model);  // "-", "F" or "H"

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
  // Farther from the epipolar line (or from the homography's prediction): moving.
  double moving_threshold_px = 1.0;
  MotionTest test = MotionTest::Auto;
  double homography_ransac_px = 1.0;
  // The homography decides when at least this share of the pairs lies within the threshold of
  // its prediction: the walkers are a minority of the view.
  double homography_majority = 0.5;
};

struct MovingCheckResult {
  std::size_t corners = 0;            // found in the previous frame
  std::vector<cv::Point2f> previous;  // the pairs kept after flow, border and patch tests
  std::vector<cv::Point2f> current;
  // Per pair, from the epipolar line or from the homography's prediction, as `model` says; 0
  // without a model.
  std::vector<double> distance_px;
  std::vector<std::uint8_t> moving;  // per pair
  MotionModel model = MotionModel::None;
  // RANSAC found one (needs 8 pairs). F is fitted only where the homography did not decide.
  bool has_fundamental = false;
  bool has_homography = false;  // with MotionTest::Auto
  cv::Matx33d fundamental = cv::Matx33d::zeros();
  cv::Matx33d homography = cv::Matx33d::zeros();
  double homography_support = 0;  // the share of pairs within the threshold of its prediction
  // Wall time of each stage, milliseconds: the corners, the flow (wherever it runs; both places
  // during CheckFlow's trial) with the border and patch tests, and the models' RANSAC with every
  // pair's distance.
  double corners_ms = 0, flow_ms = 0, models_ms = 0;
  bool checked() const { return model != MotionModel::None; }
  std::vector<cv::Point2f> moving_points() const;  // current positions of the moving pairs
};

// The distance, in pixels, of `current` from the epipolar line F * previous (x'^T F x = 0).
double epipolar_distance(const cv::Matx33d& fundamental, const cv::Point2f& previous,
                         const cv::Point2f& current);

// The distance, in pixels, of `current` from homography * previous.
double transfer_distance(const cv::Matx33d& homography, const cv::Point2f& previous,
                         const cv::Point2f& current);

// Distances of every pair and the moving flags (distance > threshold), from the epipolar lines
// of `fundamental` or from the predictions of `homography`. Throw vkslam::Error when the lists
// differ in length.
std::vector<std::uint8_t> classify_moving(const cv::Matx33d& fundamental,
                                          const std::vector<cv::Point2f>& previous,
                                          const std::vector<cv::Point2f>& current,
                                          double threshold_px, std::vector<double>* distances);
std::vector<std::uint8_t> classify_moving_by_homography(const cv::Matx33d& homography,
                                                        const std::vector<cv::Point2f>& previous,
                                                        const std::vector<cv::Point2f>& current,
                                                        double threshold_px,
                                                        std::vector<double>* distances);

// The models, their choice and the flags for pairs already tracked (`result.previous` and
// `result.current` filled in; vkslam::Error when they differ in length).
void classify_pairs(MovingCheckResult& result, const MovingCheckOptions& options = {});

// The whole check between two 8-bit grey frames of one size (vkslam::Error otherwise).
MovingCheckResult moving_consistency_check(const cv::Mat& previous_gray,
                                           const cv::Mat& current_gray,
                                           const MovingCheckOptions& options = {},
                                           CheckFlow* flow = nullptr);

}  // namespace vkslam::slam::dsslam
