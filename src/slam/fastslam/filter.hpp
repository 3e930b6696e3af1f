#pragma once
// The FastSLAM 2.0 filter on the host side: per step FB1 (prediction), FB2 (the data association,
// on the host as in the seed), FB3 (proposal), FB4 (EKF and weights), FB5 (new landmarks), FB6
// (weight sums, N_eff, systematic resampling), on the GPU blocks of src/pipelines/fastslam or on
// their double-precision CPU reference.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "pipelines/fastslam/reference.hpp"
#include "pipelines/fastslam/types.hpp"
#include "slam/fastslam/world.hpp"

namespace vkslam::vk {
class Context;
}
namespace vkslam::fastslam {
class FastSlamBlocks;
}

namespace vkslam::slam::fastslam {

using vkslam::fastslam::Landmark;
using vkslam::fastslam::NoiseMode;
using vkslam::fastslam::Observation;

enum class Backend { Gpu, Cpu };

// What a step reports as the robot's pose: the weighted mean of all particles (the posterior
// mean, the least-squares estimate, which sharpens as particles grow) or the particle with the
// largest weight (a single posterior sample, as noisy at 4096 particles as at 16).
enum class Estimator { WeightedMean, BestParticle };

struct FilterConfig {
  std::uint32_t particles = 1024;
  NoiseMode noise = NoiseMode::Counter;
  Backend backend = Backend::Gpu;
  std::uint32_t seed = 1;
  double resample_threshold = 0.5;  // resample when N_eff < threshold * particles
  std::uint32_t max_matched = 24;   // matched landmarks a step at most (FB3, FB4)
  std::uint32_t max_new = 6;        // new landmarks a step at most (FB5)
  double slip_scale = 1.5;          // epsilon_g = slip_scale * the encoder's noise / 4
  double pixel_sigma = 3.5;         // the filter's measurement noise, pixels
  Estimator estimator = Estimator::WeightedMean;
};

inline constexpr int kBlocks = 6;  // FB1..FB6
struct StepTiming {
  std::array<double, kBlocks> fb_ms{};  // GPU time (GPU backend; FB2 host), or host time (CPU)
  double wall_ms = 0;                   // the whole step on the host's clock
  double total_ms() const;
};

// What FB2 sees: the best particle's pose and map; it returns the step's observations, each with
// the landmark slot (is_new where that slot is not yet in the map).
using Associate = std::function<std::vector<Observation>(const RobotPose& best_pose,
                                                         const std::vector<Landmark>& best_map)>;

class FastSlamFilter {
 public:
  // `context` may be null for the CPU backend. `capacity` landmark slots in every particle's map.
  FastSlamFilter(vk::Context* context, const World& world, FilterConfig config, RobotPose start,
                 std::uint32_t capacity);
  ~FastSlamFilter();

  // One step: FB1 with the encoder ticks, FB2 by `associate`, FB3-FB6. Returns the estimate of
  // config().estimator over the particles before resampling.
  RobotPose step(const std::array<double, 2>& encoders, const Associate& associate);

  const StepTiming& last_timing() const { return timing_; }
  double last_n_eff() const { return n_eff_; }
  std::uint32_t last_matched() const { return matched_; }
  std::uint32_t last_new() const { return fresh_; }
  std::uint32_t resamples() const { return resamples_; }
  std::uint32_t steps() const { return step_; }
  // The best particle's map (the last step's), world points of its used slots.
  std::vector<Eigen::Vector3d> best_map_points() const;
  std::vector<Landmark> best_map() const;
  const FilterConfig& config() const { return config_; }
  const vkslam::fastslam::FastSlamBlocks* blocks() const { return blocks_.get(); }

 private:
  vkslam::fastslam::FilterParams step_params(const std::array<double, 2>& encoders) const;

  const World* world_;
  FilterConfig config_;
  std::uint32_t capacity_;
  std::unique_ptr<vkslam::fastslam::FastSlamBlocks> blocks_;
  vkslam::fastslam::reference::State cpu_;
  std::uint32_t best_ = 0;
  std::uint32_t step_ = 0;
  std::uint32_t resamples_ = 0;
  double n_eff_ = 0;
  std::uint32_t matched_ = 0, fresh_ = 0;
  StepTiming timing_;
};

// Known association (measurement mode): every measured landmark is its own slot; new where the
// best map lacks it. At most max_matched matched and max_new new, in the order measured.
Associate known_association(const std::vector<Measurement>& measured, std::uint32_t max_matched,
                            std::uint32_t max_new);

// The world point of an inverse-depth landmark.
Eigen::Vector3d landmark_point(const Landmark& lm, double camera_height_m);

}  // namespace vkslam::slam::fastslam
