#pragma once
// RGB-D feature odometry, independent of how features are found: a FeatureFrontend extracts
// binary descriptors (ORB: 32 bytes) and matches them; FeatureOdometry back-projects keypoints
// with valid depth, matches each frame against the current keyframe, estimates
// keyframe_from_frame by 3-point RANSAC and Umeyama on the inliers (rigid_motion.hpp), refines it
// on the pixels and depths of both views (pose_refinement.hpp), composes world_from_camera, and
// decides when the frame becomes the next keyframe.
//
// Keyframe rule (after frame F is tracked against keyframe K):
//   F becomes the keyframe when its inliers drop under `keyframe_min_inliers`, or when the
//   motion K -> F exceeds `keyframe_max_translation_m` or `keyframe_max_rotation_deg`, unless
//   one of the recent keyframes still passes the rule (`recent_keyframes`). The pose is refined
//   against the recent keyframes together.
// Tracking fails when there are fewer than `min_inliers` inliers (or RANSAC fails, or the frame
// has too few keypoints with depth): the frame keeps the last pose and counts as lost. After
// `max_lost_before_reset` consecutive lost frames, the last of them becomes the keyframe at the
// last pose if it has enough keypoints with depth (the trajectory goes on from there, with the
// error of the gap).
// The first frame is the first keyframe, at the identity (or `initial_pose`).
#include <Eigen/Geometry>
#include <cstddef>
#include <deque>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <vector>

#include "slam/datasets/dataset.hpp"
#include "slam/features/pose_refinement.hpp"
#include "slam/features/rigid_motion.hpp"

namespace vkslam::slam {

// What the ORB extractor is asked for, whatever implements it.
struct OrbOptions {
  int features = 1000;        // at most this many keypoints, over all levels
  float scale_factor = 1.2f;  // between pyramid levels
  int levels = 8;
  int fast_threshold = 20;
  int edge_threshold = 31;  // pixels at the border without keypoints (cv::ORB's 31)
};

struct MatchOptions {
  double ratio = 0.8;       // Lowe's test: best distance < ratio * second best
  bool cross_check = true;  // keep a match only if it is also the train descriptor's best
  int max_distance = 80;    // Hamming bits, of 256
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // keypoints.size() x 32, CV_8U
};

class FeatureFrontend {
 public:
  virtual ~FeatureFrontend() = default;
  virtual std::string name() const = 0;
  // Keypoints and descriptors of an 8-bit grey image.
  virtual Features extract(const cv::Mat& gray) = 0;
  // Matches of query rows to train rows (queryIdx, trainIdx, distance), after the ratio test and
  // cross check the frontend was configured with.
  virtual std::vector<cv::DMatch> match(const cv::Mat& query_descriptors,
                                        const cv::Mat& train_descriptors) = 0;
  // The device time of the last extract() per kernel, in ms, keyed by graph node ("orb/rbrief");
  // empty for a frontend that runs on the CPU.
  virtual std::map<std::string, double> last_kernel_ms() const { return {}; }
};

struct FeatureOdometryOptions {
  double min_depth_m = 0.1;  // keypoints without depth in [min, max] are not used
  double max_depth_m = 6.0;
  // Keypoints on a depth edge are not used either: any pixel of the 3x3 around the keypoint's
  // without depth or farther than this fraction of its depth from it (0: no such check).
  double max_depth_step = 0.05;
  // RANSAC's least squares on its inliers weighs each pair by the inverse variance of its depth
  // noise, by the axial model of Nguyen et al. (sigma = 0.0012 + 0.0019 (z - 0.4)^2 m), where
  // true; else Umeyama.
  bool weight_by_depth_noise = true;
  // RANSAC's inliers are those within the pair's sensor noise (pair_noise: the refinement's pixel
  // and depth sigmas) by chi-square, where true; else within the metric `ransac` threshold, which
  // keeps near points and rejects far ones.
  bool ransac_by_sensor_noise = true;
  // Then, where true, the pose is refined on the pixels and depths of both views, starting from
  // RANSAC's pose and inliers and re-selecting the inliers among all matches by chi-square
  // (pose_refinement.hpp); RANSAC's pose is kept when the refinement ends with fewer than
  // `min_inliers`.
  bool refine_by_reprojection = true;
  PoseRefinementOptions refinement;  // min_inliers is taken from below
  // min_inliers is taken from below and chi2_threshold from the refinement; the seed is offset
  // by the frame index.
  RansacOptions ransac;
  std::size_t min_inliers = 20;    // fewer: the frame is lost
  std::size_t min_keypoints = 30;  // keypoints with depth a frame needs to be tracked or a keyframe
  std::size_t keyframe_min_inliers = 150;
  double keyframe_max_translation_m = 0.20;
  double keyframe_max_rotation_deg = 15.0;
  std::size_t max_lost_before_reset = 3;
  Eigen::Isometry3d initial_pose = Eigen::Isometry3d::Identity();
  // Guided matching (guided_matching.hpp) after two tracked frames in a row: the constant-
  // velocity prediction of the frame's pose, and a search within this radius (pixels) of where
  // it puts each keypoint in the keyframe; 0: every frame is matched by the frontend against
  // the whole keyframe. With fewer than `guided_min_matches` guided matches, or when RANSAC
  // fails on them, the frame is matched by the frontend as without guidance.
  double guided_radius_px = 0;
  std::size_t guided_min_matches = 40;
  // The last keyframes kept, the current one included (1: the current only). With more:
  //  - a frame that fails the keyframe rule against the current keyframe is tried against the
  //    others, newest first, and the one that passes it with the most inliers becomes current
  //    again instead of a new keyframe (a camera back at a view, or a still one while people
  //    cross it, goes on from the keyframe that saw it, not from a chain of new ones);
  //  - the pose is then refined against all of them at once: each other keyframe is matched by
  //    guided search within `joint_radius_px` of where the pose puts each keypoint, and those
  //    pairs join the reference's in one refinement, so that one keyframe's error does not
  //    become the frame's (a local map of keyframes, as ORB-SLAM2 tracks its local map).
  std::size_t recent_keyframes = 8;
  double joint_radius_px = 8;
};

// One frame's features with depth, as kept for a keyframe.
struct FrameFeatures {
  std::size_t index = 0;
  cv::Mat gray;
  std::vector<cv::KeyPoint> keypoints;  // those with valid depth only
  cv::Mat descriptors;                  // their rows
  std::vector<Eigen::Vector3d> points;  // in the camera frame, metres
  std::vector<double> depth_slopes;     // |gradient| of the depth at each, metres per pixel
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
};

struct OdometryFrameResult {
  std::size_t index = 0;
  bool tracked = false;              // a pose was estimated against the keyframe
  bool lost = false;                 // tracking was attempted and failed
  bool keyframe = false;             // this frame became the keyframe
  bool matched_to_keyframe = false;  // matching and RANSAC ran
  bool guided = false;               // the matches are guided ones (see guided_radius_px)
  std::string failure;               // why, when lost
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d keyframe_from_frame = Eigen::Isometry3d::Identity();
  std::size_t keypoints = 0;   // extracted
  std::size_t with_depth = 0;  // of those, with valid depth
  std::size_t matches = 0;     // against the keyframe
  std::size_t inliers = 0;
  double extract_ms = 0, match_ms = 0, ransac_ms = 0, total_ms = 0;
  std::shared_ptr<const FrameFeatures> frame;      // this frame's features
  std::shared_ptr<const FrameFeatures> reference;  // the keyframe it was matched to (or none)
  std::vector<cv::DMatch> matched;                 // queryIdx: frame, trainIdx: reference
  std::vector<std::uint8_t> inlier_mask;           // per entry of `matched`
};

// Keypoints with depth: depth at the keypoint's pixel (rounded), kept in [min, max] metres and
// off depth edges (see FeatureOdometryOptions::max_depth_step), with the depth's slope there
// (central differences over the neighbours that have depth; 0 where none do).
FrameFeatures with_depth(const Features& features, const cv::Mat& depth_m, const Intrinsics& k,
                         double min_depth_m, double max_depth_m, double max_depth_step = 0);

class FeatureOdometry {
 public:
  // Throws vkslam::Error for intrinsics without focal lengths or inconsistent thresholds.
  FeatureOdometry(FeatureFrontend& frontend, const Intrinsics& intrinsics,
                  const FeatureOdometryOptions& options = {});

  // `image` is BGR (CV_8UC3) or grey (CV_8UC1); `depth_m` CV_32FC1 metres of the same size.
  // Throws vkslam::Error for images of the wrong type or size.
  OdometryFrameResult track(const cv::Mat& image, const cv::Mat& depth_m);

  const std::shared_ptr<const FrameFeatures>& keyframe() const { return keyframe_; }
  std::size_t keyframes() const { return keyframes_; }

 private:
  // Matches `frame` against `reference` (guided by the predicted world_from_camera where given)
  // and estimates the motion by RANSAC, into r's matches, inliers, pose and failure.
  void match_and_estimate(const FrameFeatures& frame, const FrameFeatures& reference,
                          const std::optional<Eigen::Isometry3d>& predicted,
                          OdometryFrameResult& r);
  // Tracks `frame` against `reference` into r: guided first where there is a prediction, then
  // against the whole reference if that fails.
  void track_against(const FrameFeatures& frame,
                     const std::shared_ptr<const FrameFeatures>& reference,
                     const std::optional<Eigen::Isometry3d>& predicted, OdometryFrameResult& r);
  bool passes_keyframe_rule(const OdometryFrameResult& r) const;
  // Refines r's pose against the reference and the other recent keyframes together.
  void refine_jointly(const FrameFeatures& frame, OdometryFrameResult& r);
  // r (tracked against the current keyframe) failed the keyframe rule: tries the other recent
  // keyframes and keeps in r the one that passes it with the most inliers; it becomes current.
  void reuse_recent_keyframe(const FrameFeatures& frame,
                             const std::optional<Eigen::Isometry3d>& predicted,
                             OdometryFrameResult& r);

  FeatureFrontend& frontend_;
  Intrinsics intrinsics_;
  FeatureOdometryOptions options_;
  std::shared_ptr<const FrameFeatures> keyframe_;
  std::deque<std::shared_ptr<const FrameFeatures>> recent_;  // the newest last
  Eigen::Isometry3d last_pose_;
  // The camera's motion over the last step (previous_from_last) while the last two frames were
  // tracked, for the constant-velocity prediction.
  std::optional<Eigen::Isometry3d> last_motion_;
  std::size_t frames_ = 0;
  std::size_t keyframes_ = 0;
  std::size_t consecutive_lost_ = 0;
};

}  // namespace vkslam::slam
