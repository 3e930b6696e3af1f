#pragma once
// vkslam::FastSlam: FastSLAM 2.0 (a particle filter with one EKF per landmark and particle) on
// Vulkan compute graphs, its six blocks FB1..FB6 as in the FastSLAM accelerator seed, run on
// vkslam's built-in simulated world: a planar 8 x 6 m room with point landmarks on its walls and
// furniture, a differential-drive robot driving an ellipse with noisy wheel encoders and a
// forward monocular camera.
//
// Units and frames: the world frame has z up; poses are planar (x, y in metres, theta in radians,
// anticlockwise from the world x axis, in (-pi, pi]); times in milliseconds.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vkslam/context.hpp"
#include "vkslam/error.hpp"

namespace vkslam {

enum class FastSlamObservations {
  // The landmarks' projected pixels with noise and known association.
  Measurements,
  // Camera frames rendered on the GPU, landmarks found and associated in them (slower).
  Images,
};

struct FastSlamParams {
  std::uint32_t particles = 256;  // >= 1
  std::uint32_t steps = 150;      // >= 1; 0.04 m of the path a step
  FastSlamObservations observations = FastSlamObservations::Measurements;
  std::uint32_t seed = 1;  // the filter's random numbers (the world's noise is fixed)
  // Resample when the effective particle count falls below this share of the particles, (0, 1].
  double resample_threshold = 0.5;
};

struct FastSlamEpisode {
  // steps + 1 rows each, the first the (known) start pose: (x m, y m, theta rad).
  std::vector<cv::Vec3d> trajectory;    // the estimate: the best particle's pose each step
  std::vector<cv::Vec3d> ground_truth;  // the simulated robot's true pose
  std::vector<cv::Vec3d> map_points;    // the best particle's landmarks, world metres (x, y, z)
  double rmse_m = 0;                    // position RMSE of trajectory against ground_truth
  double distance_m = 0;                // travelled by the robot
  std::uint32_t resamples = 0;
  // Mean milliseconds a step of each block: FB1 prediction, FB2 association (on the host),
  // FB3 proposal, FB4 EKF and weights, FB5 new landmarks, FB6 resampling. GPU times for
  // FB1, FB3-FB6 (0 without timestamps), host time for FB2.
  std::array<double, 6> mean_block_ms{};
  double mean_step_ms = 0;  // the sum of the six
};

class FastSlam {
 public:
  // On `context` (which must outlive this object). Throws vkslam::Error naming the bad parameter.
  explicit FastSlam(Context& context, const FastSlamParams& params = {});

  // Simulates an episode of params().steps steps on the built-in world and runs the filter over
  // it. Deterministic for the same parameters and device.
  FastSlamEpisode run();

  const FastSlamParams& params() const { return params_; }
  // "FB1 prediction", ..., "FB6 resampling", the order of mean_block_ms.
  static const std::array<std::string, 6>& block_names();

 private:
  Context* context_;
  FastSlamParams params_;
};

}  // namespace vkslam
