#pragma once
// `vkslam dsslam`: RGB-D feature odometry (slam/features) with DS-SLAM's dynamic-feature removal
// over a dataset. Per frame:
//
//   segmentation thread   person mask of frame k: the dataset's mask/ (oracle), or a network on
//                         a Vulkan context of its own (its own queue and fence), started before
//                         frame k is tracked and waited for only when the mask is needed
//   tracking thread       moving-consistency check (k-1 -> k, host, OpenCV; its flow on the host
//                         or the GPU, check_flow.hpp), ORB extraction (GPU),
//                         [wait for the mask], dynamic person regions, their expansion (the
//                         dynamic filter's graph, GPU), removal of the features inside, matching
//                         and RANSAC against the keyframe
//
// Writes trajectory.txt, timings.csv (a row a frame, a column a stage, with the segmentation's
// start and end and its overlap with tracking), features/ (PNG: kept features green, removed
// red, the check's moving points magenta) and report.html into a folder swapped in when
// complete; with `dense`, also dense/ and dense_unfiltered/ (KinectFusion with and without the
// depth under the expanded masks zeroed) and a render of both final volumes from the first
// camera pose.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipelines/cnn/segmenter.hpp"
#include "pipelines/dynfilter/dynamic_filter.hpp"
#include "slam/datasets/dataset.hpp"
#include "slam/dsslam/check_flow.hpp"
#include "slam/dsslam/moving_consistency.hpp"
#include "slam/eval/evaluate.hpp"
#include "slam/features/feature_odometry.hpp"
#include "vk/context.hpp"

namespace vkslam::slam::dsslam {

struct DsslamRunOptions {
  std::string segmentation = "oracle";  // none, oracle, or a model (load_segmentation_model)
  cnn::Precision precision = cnn::Precision::Fp32;
  OrbOptions orb;
  MatchOptions match;
  FeatureOdometryOptions odometry;
  MovingCheckOptions moving;
  FlowPlace flow = FlowPlace::Auto;  // where the check's flow runs
  int min_moving_points = 2;         // moving points on people that make the person mask dynamic
  // People seen moving stay dynamic for this many frames after the last frame whose check saw
  // them move; 0: each frame's own check decides (DS-SLAM's rule). The check misses walkers in
  // some frames: the epipolar test those moving along their epipolar lines, either test those
  // with too few tracked corners.
  std::uint32_t moving_memory_frames = 0;
  // The check tracks the corners of the frame this many frames back into the current one; 1: the
  // previous frame (DS-SLAM's). A seated person leaning moves under a pixel a frame and passes a
  // one-frame check, yet drags a still camera's pose by centimetres over seconds.
  std::uint32_t moving_baseline_frames = 1;
  dynfilter::DynamicFilterConfig expansion;  // eq. 4-5's mean filter and threshold
  bool dense = false;
  std::uint32_t max_frames = 0;      // 0: all
  std::uint32_t feature_frames = 4;  // frames drawn into features/
  bool quiet = false;
};

struct DsslamRunSummary {
  std::string dataset;
  std::string segmentation;  // "none", "oracle" or the model's spec
  std::string precision;     // the network's, or "-"
  std::string device;
  std::uint32_t frames = 0, tracked = 0, lost = 0, keyframes = 0;
  double wall_s = 0;
  double median_keypoints = 0, median_removed = 0, median_inliers = 0;
  double median_moving_points = 0;
  std::uint32_t frames_with_dynamic_regions = 0;
  // The frames whose moving-consistency check decided by the homography, and by the epipolar lines.
  std::uint32_t frames_tested_by_homography = 0, frames_tested_by_fundamental = 0;
  // Where the check's flow ran (host or gpu) and where it was asked to; with auto, the medians of
  // both places over the trial's checks (0 without a trial).
  std::string flow_place, flow_requested;
  std::size_t flow_trials = 0;
  double flow_trial_host_ms = 0, flow_trial_gpu_ms = 0;
  // Where the dataset has person masks (ground truth, whatever the segmentation): the frames
  // whose pose rests on people, that is with more than a quarter of the inliers on a person.
  bool has_person_masks = false;
  std::uint32_t frames_resting_on_people = 0;
  double mean_share_of_inliers_on_people = 0;
  // Medians over the frames of the share of the extracted keypoints, and of the pixels, that lie
  // on people: how much of the picture, and of what tracking sees, the people are.
  double median_share_of_keypoints_on_people = 0, median_share_of_pixels_on_people = 0;
  double median_moving_check_ms = 0, median_extract_ms = 0, median_wait_ms = 0;
  double median_moving_corners_ms = 0, median_moving_flow_ms = 0, median_moving_models_ms = 0;
  double median_removal_ms = 0, median_match_ms = 0, median_track_ms = 0;
  double median_segment_ms = 0, median_overlap_ms = 0, median_frame_ms = 0;
  std::optional<TrajectoryEvaluation> evaluation;
  std::optional<TrajectoryEvaluation> dense_evaluation, dense_unfiltered_evaluation;
  std::vector<std::uint8_t> trajectory_png, features_png, dense_png;
};

// Throws vkslam::Error for a segmentation that cannot be had (oracle without a mask/ folder, a
// model that does not load or has no person output), a dataset without frames or camera.
// Tracking runs on `context` (else a context of its own); a network always on a second one.
DsslamRunSummary run_dsslam(const Dataset& dataset, const DsslamRunOptions& options,
                            const std::filesystem::path& out_dir, vk::Context* context = nullptr);

// How many of the pose's inliers have their keypoint in the frame on `person_mask` (non-zero).
std::size_t inliers_on_mask(const OdometryFrameResult& r, const cv::Mat& person_mask);
// How many of `keypoints` lie on `person_mask` (non-zero; each at its rounded pixel).
std::size_t keypoints_on_mask(const std::vector<cv::KeyPoint>& keypoints,
                              const cv::Mat& person_mask);

// The frame with the kept features in green and the removed ones in red, the removal mask's
// outline in yellow, and the moving-consistency check's moving points as magenta crosses.
cv::Mat draw_kept_and_removed(const cv::Mat& bgr, const std::vector<cv::KeyPoint>& kept,
                              const std::vector<cv::KeyPoint>& removed, const cv::Mat& removal_mask,
                              const std::vector<cv::Point2f>& moving_points = {});

}  // namespace vkslam::slam::dsslam
