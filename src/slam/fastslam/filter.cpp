#include "slam/fastslam/filter.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pipelines/fastslam/blocks.hpp"
#include "util/error.hpp"

namespace vkslam::slam::fastslam {
namespace {

namespace fs2 = vkslam::fastslam;
namespace ref = vkslam::fastslam::reference;

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// The weights' mean of the positions and the circular mean of the headings.
RobotPose weighted_mean(const std::vector<fs2::Pose>& poses, double max_log_weight) {
  double w_sum = 0, x = 0, y = 0, c = 0, s = 0;
  for (const fs2::Pose& q : poses) {
    const double w = std::exp(double(q.log_weight) - max_log_weight);
    w_sum += w;
    x += w * q.x;
    y += w * q.y;
    c += w * std::cos(q.yaw);
    s += w * std::sin(q.yaw);
  }
  return RobotPose{x / w_sum, y / w_sum, std::atan2(s, c)};
}

}  // namespace

double StepTiming::total_ms() const {
  double sum = 0;
  for (double ms : fb_ms) {
    sum += ms;
  }
  return sum;
}

FastSlamFilter::FastSlamFilter(vk::Context* context, const World& world, FilterConfig config,
                               RobotPose start, std::uint32_t capacity)
    : world_(&world), config_(config), capacity_(capacity) {
  if (config.particles == 0 || config.particles > (1u << 20)) {
    throw Error("--particles must be 1..1048576 (got " + std::to_string(config.particles) + ")");
  }
  const std::uint32_t max_obs = config.max_matched + config.max_new;
  std::vector<fs2::Pose> poses(config.particles,
                               fs2::Pose{float(start.x), float(start.y), float(start.yaw), 0.0f});
  if (config.backend == Backend::Gpu) {
    if (context == nullptr) {
      throw Error("FastSLAM: the GPU backend needs a Vulkan device");
    }
    blocks_ = std::make_unique<fs2::FastSlamBlocks>(*context, config.particles, capacity, max_obs);
    blocks_->reset(poses);
  } else {
    cpu_.poses = poses;
    cpu_.covariances.assign(config.particles, fs2::PoseCovariance{});
    cpu_.map.assign(std::size_t(config.particles) * capacity, Landmark{});
  }
}

FastSlamFilter::~FastSlamFilter() = default;

fs2::FilterParams FastSlamFilter::step_params(const std::array<double, 2>& encoders) const {
  fs2::FilterParams p;
  p.particles = config_.particles;
  p.landmark_capacity = capacity_;
  p.step = step_;
  p.noise_mode = std::uint32_t(config_.noise);
  p.seed = config_.seed;
  p.encoder_left = float(encoders[0]);
  p.encoder_right = float(encoders[1]);
  p.metres_per_tick = float(world_->metres_per_tick);
  p.wheel_base_m = float(world_->wheel_base_m);
  const double sigma =
      world_->slip_sigma_ticks +
      world_->slip_fraction * std::max(std::abs(encoders[0]), std::abs(encoders[1]));
  p.slip_ticks = float(config_.slip_scale * sigma / 4.0);
  p.camera_height_m = float(world_->camera.height_m);
  p.fx = float(world_->camera.fx);
  p.fy = float(world_->camera.fy);
  p.cx = float(world_->camera.cx);
  p.cy = float(world_->camera.cy);
  p.pixel_sigma = float(config_.pixel_sigma);
  if (config_.noise == NoiseMode::Table) {
    // the seed's 60 host random numbers, fresh each step
    for (std::uint32_t k = 0; k < fs2::kNoiseTableSize; ++k) {
      p.noise_table[k] = float(ref::counter_uniform(p, step_, 0xFFFFFF00u + k, 0));
    }
  }
  return p;
}

RobotPose FastSlamFilter::step(const std::array<double, 2>& encoders, const Associate& associate) {
  timing_ = {};
  const auto step_start = std::chrono::steady_clock::now();
  fs2::FilterParams p = step_params(encoders);
  const bool gpu = config_.backend == Backend::Gpu;
  auto t = std::chrono::steady_clock::now();
  if (gpu) {
    blocks_->clear_timings();
    blocks_->set_params(p);
    blocks_->predict();
  } else {
    ref::predict(p, cpu_.poses, cpu_.covariances);
    timing_.fb_ms[0] = ms_since(t);
  }

  // FB2 on the host: association against the best particle's pose and map.
  t = std::chrono::steady_clock::now();
  fs2::Pose best_pose;
  std::vector<Landmark> best_map;
  if (gpu) {
    best_pose = blocks_->pose(best_);
    best_map = blocks_->particle_map(best_);
  } else {
    best_pose = cpu_.poses[best_];
    best_map.assign(cpu_.map.begin() + std::ptrdiff_t(best_) * capacity_,
                    cpu_.map.begin() + std::ptrdiff_t(best_ + 1) * capacity_);
  }
  std::vector<Observation> obs =
      associate(RobotPose{best_pose.x, best_pose.y, best_pose.yaw}, best_map);
  if (obs.size() > config_.max_matched + config_.max_new) {
    obs.resize(config_.max_matched + config_.max_new);
  }
  const bool any_matched = std::any_of(obs.begin(), obs.end(), [](auto& o) { return !o.is_new; });
  const bool any_new = std::any_of(obs.begin(), obs.end(), [](auto& o) { return o.is_new != 0; });
  p.observation_count = std::uint32_t(obs.size());
  fresh_ = std::uint32_t(std::count_if(obs.begin(), obs.end(), [](auto& o) { return o.is_new; }));
  matched_ = p.observation_count - fresh_;
  if (gpu) {
    blocks_->set_observations(obs);
    blocks_->set_params(p);
  }
  timing_.fb_ms[1] = ms_since(t);

  fs2::WeightSummary summary;
  if (gpu) {
    if (any_matched) {
      blocks_->proposal();
      blocks_->update();
    }
    if (any_new) {
      blocks_->initialize();
    }
    summary = blocks_->weight_summary();
  } else {
    if (any_matched) {
      t = std::chrono::steady_clock::now();
      ref::proposal(p, obs, cpu_);
      timing_.fb_ms[2] = ms_since(t);
      t = std::chrono::steady_clock::now();
      ref::update(p, obs, cpu_);
      timing_.fb_ms[3] = ms_since(t);
    }
    if (any_new) {
      t = std::chrono::steady_clock::now();
      ref::initialize(p, obs, cpu_);
      timing_.fb_ms[4] = ms_since(t);
    }
    t = std::chrono::steady_clock::now();
    const auto partials = ref::partial_sums(cpu_.poses, fs2::kSubtasks);
    summary = fs2::combine_partial_sums(partials.data(), fs2::kSubtasks);
  }
  best_ = summary.best;
  n_eff_ = summary.n_eff;
  RobotPose estimate;
  if (config_.estimator == Estimator::WeightedMean) {
    estimate = weighted_mean(gpu ? blocks_->poses() : cpu_.poses, summary.max_log_weight);
  } else {
    const fs2::Pose b = gpu ? blocks_->pose(best_) : cpu_.poses[best_];
    estimate = RobotPose{b.x, b.y, b.yaw};
  }

  if (summary.n_eff < config_.resample_threshold * config_.particles) {
    const float offset = float(ref::counter_uniform(p, step_, 0xFFFFFFFFu, 0));
    if (gpu) {
      blocks_->resample(summary, offset);
      // the best particle's first copy
      const auto ancestors = blocks_->ancestors();
      best_ = std::uint32_t(std::lower_bound(ancestors.begin(), ancestors.end(), summary.best) -
                            ancestors.begin());
    } else {
      const auto ancestors =
          ref::systematic_resample(cpu_.poses, float(summary.max_log_weight), offset);
      ref::State next;
      next.poses.resize(config_.particles);
      next.map.resize(cpu_.map.size());
      for (std::uint32_t i = 0; i < config_.particles; ++i) {
        next.poses[i] = cpu_.poses[ancestors[i]];
        next.poses[i].log_weight = 0;
        std::copy_n(cpu_.map.begin() + std::ptrdiff_t(ancestors[i]) * capacity_, capacity_,
                    next.map.begin() + std::ptrdiff_t(i) * capacity_);
      }
      next.covariances = std::move(cpu_.covariances);
      cpu_ = std::move(next);
      best_ = std::uint32_t(std::lower_bound(ancestors.begin(), ancestors.end(), summary.best) -
                            ancestors.begin());
    }
    best_ = std::min(best_, config_.particles - 1);
    ++resamples_;
  }
  if (gpu) {
    for (const auto& [name, ms] : blocks_->last_ms()) {
      const int index = name[2] - '1';
      if (index >= 0 && index < kBlocks) {
        timing_.fb_ms[index] = ms;
      }
    }
  } else {
    timing_.fb_ms[5] = ms_since(t);
  }
  ++step_;
  timing_.wall_ms = ms_since(step_start);
  return estimate;
}

std::vector<Landmark> FastSlamFilter::best_map() const {
  if (blocks_) {
    return blocks_->particle_map(best_);
  }
  return {cpu_.map.begin() + std::ptrdiff_t(best_) * capacity_,
          cpu_.map.begin() + std::ptrdiff_t(best_ + 1) * capacity_};
}

std::vector<Eigen::Vector3d> FastSlamFilter::best_map_points() const {
  std::vector<Eigen::Vector3d> points;
  for (const Landmark& lm : best_map()) {
    if (lm.used != 0 && lm.rho > 1e-3f) {
      points.push_back(landmark_point(lm, world_->camera.height_m));
    }
  }
  return points;
}

Eigen::Vector3d landmark_point(const Landmark& lm, double camera_height_m) {
  const double cph = std::cos(lm.phi);
  const Eigen::Vector3d m(cph * std::cos(lm.theta), cph * std::sin(lm.theta), std::sin(lm.phi));
  return Eigen::Vector3d(lm.x0, lm.y0, camera_height_m) + m / double(lm.rho);
}

Associate known_association(const std::vector<Measurement>& measured, std::uint32_t max_matched,
                            std::uint32_t max_new) {
  return [&measured, max_matched, max_new](const RobotPose&, const std::vector<Landmark>& map) {
    std::vector<Observation> matched, fresh;
    for (const Measurement& m : measured) {
      if (m.landmark >= map.size()) {
        continue;
      }
      const bool known = map[m.landmark].used != 0;
      auto& list = known ? matched : fresh;
      if (list.size() < (known ? max_matched : max_new)) {
        list.push_back({m.landmark, known ? 0u : 1u, float(m.u), float(m.v)});
      }
    }
    matched.insert(matched.end(), fresh.begin(), fresh.end());
    return matched;
  };
}

}  // namespace vkslam::slam::fastslam
