#include "slam/features/feature_odometry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "slam/features/guided_matching.hpp"
#include "util/error.hpp"

namespace vkslam::slam {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double rotation_deg(const Eigen::Isometry3d& T) {
  return Eigen::AngleAxisd(T.rotation()).angle() * 180.0 / std::numbers::pi;
}

bool on_depth_edge(const cv::Mat& depth_m, int x, int y, double max_step_m) {
  for (int v = std::max(0, y - 1); v <= std::min(depth_m.rows - 1, y + 1); ++v) {
    for (int u = std::max(0, x - 1); u <= std::min(depth_m.cols - 1, x + 1); ++u) {
      const double d = depth_m.at<float>(v, u);
      if (!(d > 0) || std::abs(d - depth_m.at<float>(y, x)) > max_step_m) {
        return true;
      }
    }
  }
  return false;
}

// The depth's change per pixel at (x, y): central differences where both neighbours have depth,
// one-sided where one does.
double depth_slope(const cv::Mat& depth_m, int x, int y) {
  const double z = depth_m.at<float>(y, x);
  auto derivative = [&](int dx, int dy) {
    const int x0 = x - dx, y0 = y - dy, x1 = x + dx, y1 = y + dy;
    const bool has0 = x0 >= 0 && y0 >= 0 && depth_m.at<float>(y0, x0) > 0;
    const bool has1 = x1 < depth_m.cols && y1 < depth_m.rows && depth_m.at<float>(y1, x1) > 0;
    if (has0 && has1) {
      return 0.5 * (depth_m.at<float>(y1, x1) - depth_m.at<float>(y0, x0));
    }
    if (has1) {
      return depth_m.at<float>(y1, x1) - z;
    }
    return has0 ? z - depth_m.at<float>(y0, x0) : 0.0;
  };
  return std::hypot(derivative(1, 0), derivative(0, 1));
}

DepthObservation observation(const FrameFeatures& f, int i) {
  const cv::KeyPoint& kp = f.keypoints.at(static_cast<std::size_t>(i));
  return DepthObservation{{kp.pt.x, kp.pt.y},
                          f.points[static_cast<std::size_t>(i)].z(),
                          kp.octave,
                          f.depth_slopes[static_cast<std::size_t>(i)]};
}

// Appends each match's two observations: the frame's keypoint and the reference's.
void add_pairs(const FrameFeatures& frame, const FrameFeatures& reference,
               const std::vector<cv::DMatch>& matches, std::vector<DepthObservation>& seen_here,
               std::vector<DepthObservation>& seen_there) {
  for (const cv::DMatch& m : matches) {
    seen_here.push_back(observation(frame, m.queryIdx));
    seen_there.push_back(observation(reference, m.trainIdx));
  }
}

}  // namespace

FrameFeatures with_depth(const Features& features, const cv::Mat& depth_m, const Intrinsics& k,
                         double min_depth_m, double max_depth_m, double max_depth_step) {
  FrameFeatures out;
  std::vector<int> rows;
  for (std::size_t i = 0; i < features.keypoints.size(); ++i) {
    const cv::KeyPoint& kp = features.keypoints[i];
    const int x = static_cast<int>(std::lround(kp.pt.x));
    const int y = static_cast<int>(std::lround(kp.pt.y));
    if (x < 0 || y < 0 || x >= depth_m.cols || y >= depth_m.rows) {
      continue;
    }
    const double z = depth_m.at<float>(y, x);
    if (!(z >= min_depth_m && z <= max_depth_m)) {
      continue;
    }
    if (max_depth_step > 0 && on_depth_edge(depth_m, x, y, z * max_depth_step)) {
      continue;
    }
    out.keypoints.push_back(kp);
    out.points.push_back(back_project(k, kp.pt.x, kp.pt.y, z));
    out.depth_slopes.push_back(depth_slope(depth_m, x, y));
    rows.push_back(static_cast<int>(i));
  }
  out.descriptors.create(static_cast<int>(rows.size()), features.descriptors.cols, CV_8U);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    features.descriptors.row(rows[r]).copyTo(out.descriptors.row(static_cast<int>(r)));
  }
  return out;
}

FeatureOdometry::FeatureOdometry(FeatureFrontend& frontend, const Intrinsics& intrinsics,
                                 const FeatureOdometryOptions& options)
    : frontend_(frontend),
      intrinsics_(intrinsics),
      options_(options),
      last_pose_(options.initial_pose) {
  if (!(intrinsics.fx > 0 && intrinsics.fy > 0)) {
    throw Error("feature odometry: the camera's focal lengths must be positive");
  }
  if (!(options.min_depth_m >= 0 && options.max_depth_m > options.min_depth_m)) {
    throw Error("feature odometry: the depth range must have min < max");
  }
  if (!(options.ransac.inlier_threshold_m > 0)) {
    throw Error("feature odometry: the inlier threshold must be positive");
  }
  options_.min_inliers = std::max<std::size_t>(options_.min_inliers, 3);
  options_.ransac.min_inliers = options_.min_inliers;
  options_.refinement.min_inliers = options_.min_inliers;
  options_.ransac.chi2_threshold = options_.refinement.chi2_threshold;
  options_.min_keypoints = std::max(options_.min_keypoints, options_.min_inliers);
}

OdometryFrameResult FeatureOdometry::track(const cv::Mat& image, const cv::Mat& depth_m) {
  const auto start = Clock::now();
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    throw Error("feature odometry: the image must be 8-bit BGR or grey");
  }
  if (depth_m.type() != CV_32FC1 || depth_m.size() != image.size()) {
    throw Error("feature odometry: the depth must be float metres of the image's size (" +
                std::to_string(image.cols) + "x" + std::to_string(image.rows) + ")");
  }
  OdometryFrameResult r;
  r.index = frames_++;
  cv::Mat gray;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }
  const Features features = frontend_.extract(gray);
  if (features.descriptors.rows != static_cast<int>(features.keypoints.size()) ||
      (!features.keypoints.empty() && features.descriptors.type() != CV_8U)) {
    throw Error("feature odometry: the " + frontend_.name() +
                " frontend gave descriptors that are not one 8-bit row per keypoint");
  }
  auto frame = std::make_shared<FrameFeatures>(
      with_depth(features, depth_m, intrinsics_, options_.min_depth_m, options_.max_depth_m,
                 options_.max_depth_step));
  frame->index = r.index;
  frame->gray = gray;
  r.extract_ms = ms_since(start);
  r.keypoints = features.keypoints.size();
  r.with_depth = frame->points.size();
  const bool enough = frame->points.size() >= options_.min_keypoints;

  auto make_keyframe = [&](const Eigen::Isometry3d& pose) {
    frame->world_from_camera = pose;
    keyframe_ = frame;
    recent_.push_back(frame);
    while (recent_.size() > std::max<std::size_t>(options_.recent_keyframes, 1)) {
      recent_.pop_front();
    }
    ++keyframes_;
    r.keyframe = true;
  };

  if (!keyframe_) {  // the first frame
    r.world_from_camera = last_pose_;
    if (enough) {
      make_keyframe(last_pose_);
    } else {
      r.lost = true;
      r.failure = std::to_string(frame->points.size()) + " keypoints with depth";
    }
    r.frame = frame;
    r.total_ms = ms_since(start);
    return r;
  }

  std::optional<Eigen::Isometry3d> predicted;  // world_from_camera
  if (options_.guided_radius_px > 0 && last_motion_) {
    predicted = last_pose_ * *last_motion_;
  }
  r.reference = keyframe_;
  if (enough) {
    track_against(*frame, keyframe_, predicted, r);
  } else {
    r.failure = std::to_string(frame->points.size()) + " keypoints with depth, fewer than " +
                std::to_string(options_.min_keypoints);
  }

  if (r.tracked && !passes_keyframe_rule(r)) {
    reuse_recent_keyframe(*frame, predicted, r);
  }
  if (r.tracked) {
    refine_jointly(*frame, r);
    consecutive_lost_ = 0;
    r.world_from_camera = r.reference->world_from_camera * r.keyframe_from_frame;
    last_motion_ = last_pose_.inverse() * r.world_from_camera;
    last_pose_ = r.world_from_camera;
    if (!passes_keyframe_rule(r)) {
      make_keyframe(r.world_from_camera);
    }
  } else {
    r.lost = true;
    r.world_from_camera = last_pose_;
    last_motion_.reset();
    if (++consecutive_lost_ >= options_.max_lost_before_reset && enough) {
      consecutive_lost_ = 0;
      make_keyframe(last_pose_);
    }
  }
  r.frame = frame;
  r.total_ms = ms_since(start);
  return r;
}

bool FeatureOdometry::passes_keyframe_rule(const OdometryFrameResult& r) const {
  return r.inliers >= options_.keyframe_min_inliers &&
         r.keyframe_from_frame.translation().norm() <= options_.keyframe_max_translation_m &&
         rotation_deg(r.keyframe_from_frame) <= options_.keyframe_max_rotation_deg;
}

void FeatureOdometry::reuse_recent_keyframe(const FrameFeatures& frame,
                                            const std::optional<Eigen::Isometry3d>& predicted,
                                            OdometryFrameResult& r) {
  bool reused = false;
  for (auto it = recent_.rbegin(); it != recent_.rend(); ++it) {
    if (*it == keyframe_) {
      continue;
    }
    OdometryFrameResult other;
    other.index = r.index;
    track_against(frame, *it, predicted, other);
    const double match_ms = r.match_ms + other.match_ms;
    const double ransac_ms = r.ransac_ms + other.ransac_ms;
    if (other.tracked && passes_keyframe_rule(other) && (!reused || other.inliers > r.inliers)) {
      other.keypoints = r.keypoints;
      other.with_depth = r.with_depth;
      other.extract_ms = r.extract_ms;
      r = std::move(other);
      reused = true;
    }
    r.match_ms = match_ms;
    r.ransac_ms = ransac_ms;
  }
  keyframe_ = r.reference;
}

void FeatureOdometry::refine_jointly(const FrameFeatures& frame, OdometryFrameResult& r) {
  if (recent_.size() < 2 || !options_.refine_by_reprojection) {
    return;
  }
  const auto start = Clock::now();
  const FrameFeatures& reference = *r.reference;
  const Eigen::Isometry3d world_from_frame = reference.world_from_camera * r.keyframe_from_frame;
  std::vector<DepthObservation> seen_here, seen_there;
  add_pairs(frame, reference, r.matched, seen_here, seen_there);
  std::vector<Eigen::Isometry3d> reference_from_observer(r.matched.size(),
                                                         Eigen::Isometry3d::Identity());
  std::vector<std::uint8_t> initial = r.inlier_mask;
  GuidedMatchOptions guided;
  guided.radius_px = options_.joint_radius_px;
  for (const auto& other : recent_) {
    if (other == r.reference) {
      continue;
    }
    const Eigen::Isometry3d other_from_frame =
        other->world_from_camera.inverse() * world_from_frame;
    const Eigen::Isometry3d reference_from_other =
        reference.world_from_camera.inverse() * other->world_from_camera;
    const std::vector<cv::DMatch> matches =
        guided_match(frame, *other, other_from_frame, intrinsics_, guided);
    add_pairs(frame, *other, matches, seen_here, seen_there);
    reference_from_observer.resize(seen_here.size(), reference_from_other);
    initial.resize(seen_here.size(), 1);
  }
  const PoseRefinementResult refined =
      refine_pose_by_reprojection(intrinsics_, seen_here, seen_there, r.keyframe_from_frame,
                                  initial, options_.refinement, reference_from_observer);
  if (refined.ok) {
    r.keyframe_from_frame = refined.keyframe_from_frame;
    r.inlier_mask.assign(refined.inlier_mask.begin(),
                         refined.inlier_mask.begin() + static_cast<long>(r.matched.size()));
    r.inliers = static_cast<std::size_t>(std::count(r.inlier_mask.begin(), r.inlier_mask.end(), 1));
  }
  r.ransac_ms += ms_since(start);
}

void FeatureOdometry::track_against(const FrameFeatures& frame,
                                    const std::shared_ptr<const FrameFeatures>& reference,
                                    const std::optional<Eigen::Isometry3d>& predicted,
                                    OdometryFrameResult& r) {
  r.reference = reference;
  match_and_estimate(frame, *reference, predicted, r);
  if (r.guided && !r.tracked) {  // the prediction was off: match without it
    match_and_estimate(frame, *reference, std::nullopt, r);
  }
}

void FeatureOdometry::match_and_estimate(const FrameFeatures& frame, const FrameFeatures& reference,
                                         const std::optional<Eigen::Isometry3d>& predicted,
                                         OdometryFrameResult& r) {
  const auto match_start = Clock::now();
  r.guided = false;
  r.matched.clear();
  if (predicted) {
    GuidedMatchOptions guided;
    guided.radius_px = options_.guided_radius_px;
    r.matched = guided_match(frame, reference, reference.world_from_camera.inverse() * *predicted,
                             intrinsics_, guided);
    r.guided = r.matched.size() >= options_.guided_min_matches;
  }
  if (!r.guided) {
    r.matched = frontend_.match(frame.descriptors, reference.descriptors);
  }
  r.match_ms += ms_since(match_start);
  r.matches = r.matched.size();
  r.matched_to_keyframe = true;
  {
    const auto ransac_start = Clock::now();
    std::vector<Eigen::Vector3d> from, to;
    std::vector<double> weights;
    std::vector<PairNoise> noise;
    // Both views of each match, for RANSAC's noise and the refinement.
    std::vector<DepthObservation> seen_here, seen_there;
    add_pairs(frame, reference, r.matched, seen_here, seen_there);
    from.reserve(r.matched.size());
    to.reserve(r.matched.size());
    for (std::size_t k = 0; k < r.matched.size(); ++k) {
      const cv::DMatch& m = r.matched[k];
      from.push_back(frame.points.at(static_cast<std::size_t>(m.queryIdx)));
      to.push_back(reference.points.at(static_cast<std::size_t>(m.trainIdx)));
      if (options_.weight_by_depth_noise) {
        const double a = depth_noise_sigma_m(from.back().z());
        const double b = depth_noise_sigma_m(to.back().z());
        weights.push_back(1.0 / (a * a + b * b));
      }
      if (options_.ransac_by_sensor_noise) {
        noise.push_back(pair_noise(intrinsics_, seen_here[k], seen_there[k], options_.refinement));
      }
    }
    RansacOptions ransac = options_.ransac;
    ransac.seed = options_.ransac.seed + r.index;  // repeatable, but not the same draws each frame
    const RigidMotionResult motion = estimate_rigid_motion(from, to, ransac, weights, noise);
    r.inlier_mask = motion.inlier_mask;
    r.tracked = motion.ok;
    r.failure = motion.ok ? std::string() : motion.failure;
    if (motion.ok) {
      r.inliers = motion.inliers;
      r.keyframe_from_frame = motion.T_to_from;
    }
    if (motion.ok && options_.refine_by_reprojection) {
      const PoseRefinementResult refined =
          refine_pose_by_reprojection(intrinsics_, seen_here, seen_there, motion.T_to_from,
                                      motion.inlier_mask, options_.refinement);
      if (refined.ok) {
        r.inliers = refined.inliers;
        r.inlier_mask = refined.inlier_mask;
        r.keyframe_from_frame = refined.keyframe_from_frame;
      }
    }
    r.ransac_ms += ms_since(ransac_start);
  }
}

}  // namespace vkslam::slam
