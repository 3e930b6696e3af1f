#pragma once
// Runs RGB-D feature odometry over a dataset and writes what `vkslam orbvo` promises:
// trajectory.txt (TUM format, the dataset's timestamps), timings.csv (a row a frame) and
// report.html (accuracy against the ground truth, the path from above, matched keypoints), into
// a folder swapped in when complete.
#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include "slam/datasets/dataset.hpp"
#include "slam/eval/evaluate.hpp"
#include "slam/features/feature_odometry.hpp"
#include "vk/context.hpp"

namespace vkslam::slam {

struct OrbvoRunOptions {
  FeatureOdometryOptions odometry;
  std::optional<Intrinsics> camera;  // else the dataset's intrinsics
  std::uint32_t max_frames = 0;      // 0: all
  bool quiet = false;
};

struct OrbvoRunSummary {
  std::string frontend;
  std::uint32_t frames = 0;
  std::uint32_t tracked = 0;
  std::uint32_t lost = 0;
  std::uint32_t keyframes = 0;
  double wall_s = 0;
  double median_extract_ms = 0;
  double median_match_ms = 0;
  double median_ransac_ms = 0;
  double median_total_ms = 0;
  double median_keypoints = 0;
  double median_inliers = 0;                       // over tracked frames
  std::map<std::string, double> median_kernel_ms;  // a GPU frontend's, per graph node
  std::optional<TrajectoryEvaluation> evaluation;  // against the dataset's ground truth
  std::vector<std::uint8_t> trajectory_png;        // ground truth and estimate from above
  std::vector<std::uint8_t> matches_png;           // a frame's matches to its keyframe
};

// `context`, where given, is described in the report (the device a GPU frontend ran on).
OrbvoRunSummary run_orbvo(FeatureFrontend& frontend, const Dataset& dataset,
                          const OrbvoRunOptions& options, const std::filesystem::path& out_dir,
                          const vk::Context* context = nullptr);

// The frame (left) and the keyframe (right) side by side, inlier matches in green, the other
// matches in red, unmatched keypoints as small grey circles.
cv::Mat draw_feature_matches(const OdometryFrameResult& result);

}  // namespace vkslam::slam
