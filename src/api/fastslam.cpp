#include "vkslam/fastslam.hpp"

#include <cmath>

#include "api/access.hpp"
#include "slam/fastslam/episode.hpp"

namespace vkslam {
namespace {

cv::Vec3d pose_row(const slam::fastslam::RobotPose& pose) {
  return {pose.x, pose.y, std::remainder(pose.yaw, 2 * M_PI)};
}

}  // namespace

FastSlam::FastSlam(Context& context, const FastSlamParams& params)
    : context_(&context), params_(params) {
  if (params.particles == 0) {
    throw Error("FastSlam: particles must be at least 1");
  }
  if (params.steps == 0) {
    throw Error("FastSlam: steps must be at least 1");
  }
  if (!(params.resample_threshold > 0 && params.resample_threshold <= 1)) {
    throw Error("FastSlam: resample_threshold " + std::to_string(params.resample_threshold) +
                " must be in (0, 1]");
  }
}

FastSlamEpisode FastSlam::run() {
  namespace fs = slam::fastslam;
  fs::EpisodeOptions options;
  options.filter.particles = params_.particles;
  options.filter.seed = params_.seed;
  options.filter.resample_threshold = params_.resample_threshold;
  options.steps = params_.steps;
  options.mode = params_.observations == FastSlamObservations::Images
                     ? fs::ObservationMode::Images
                     : fs::ObservationMode::Measurements;
  options.progress = false;
  const fs::EpisodeResult result =
      fs::run_episode(&detail::ContextAccess::runtime(*context_), fs::builtin_world(), options);
  FastSlamEpisode out;
  for (const auto& pose : result.estimate) {
    out.trajectory.push_back(pose_row(pose));
  }
  for (const auto& pose : result.truth) {
    out.ground_truth.push_back(pose_row(pose));
  }
  for (const auto& point : result.map_points) {
    out.map_points.emplace_back(point.x(), point.y(), point.z());
  }
  out.rmse_m = result.rmse_m;
  out.distance_m = result.distance_m;
  out.resamples = result.resamples;
  const auto mean = result.mean_fb_ms();
  for (int k = 0; k < 6; ++k) {
    out.mean_block_ms[k] = mean[k];
  }
  out.mean_step_ms = result.mean_total_ms();
  return out;
}

const std::array<std::string, 6>& FastSlam::block_names() {
  static const std::array<std::string, 6> names{"FB1 prediction",    "FB2 association",
                                                "FB3 proposal",      "FB4 EKF and weights",
                                                "FB5 new landmarks", "FB6 resampling"};
  return names;
}

}  // namespace vkslam
