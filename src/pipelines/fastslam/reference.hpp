#pragma once
// The double-precision CPU reference of every FastSLAM 2.0 functional block, the same equations
// as shaders/fastslam/*.comp on the same inputs and the same noise: the oracle of the kernel
// tests and the "CPU" backend of the filter.
#include <cstdint>
#include <span>
#include <vector>

#include "pipelines/fastslam/types.hpp"

namespace vkslam::fastslam::reference {

// The counter-based generator (a uniform in (0, 1) for step, particle, draw) and the seed's
// 60-value table combined by particle id, bit for bit as fastslam.glsl.
std::uint32_t pcg_hash(std::uint32_t v);
double counter_uniform(const FilterParams& p, std::uint32_t step, std::uint32_t particle,
                       std::uint32_t draw);
double table_uniform(const FilterParams& p, std::uint32_t particle, std::uint32_t draw);
double box_muller(double e1, double e2);

struct Projection {
  bool visible = false;
  double u = 0, v = 0;
  double gs[2][3] = {};  // d(u, v) / d(x, y, yaw)
  double gl[2][3] = {};  // d(u, v) / d(theta, phi, rho)
};
Projection project(const FilterParams& p, double x, double y, double yaw, const Landmark& lm);

// Particle state on the host in double.
struct State {
  std::vector<Pose> poses;
  std::vector<PoseCovariance> covariances;
  std::vector<Landmark> map;  // particles x landmark_capacity
};

void predict(const FilterParams& p, std::vector<Pose>& poses,
             std::vector<PoseCovariance>& covariances);                              // FB1
void proposal(const FilterParams& p, std::span<const Observation> obs, State& s);    // FB3
void update(const FilterParams& p, std::span<const Observation> obs, State& s);      // FB4
void initialize(const FilterParams& p, std::span<const Observation> obs, State& s);  // FB5
// FB6: the K sub-task sums (sub-task k: particles with id % K == k), in double.
std::vector<PartialSum> partial_sums(std::span<const Pose> poses, std::uint32_t subtasks);
// Every weight summed at once in double: the check on the sub-task sums.
WeightSummary direct_weight_summary(std::span<const Pose> poses);
// Systematic resampling: particle i takes the first j whose cumulative weight
// sum_{k<=j} exp(lw_k - max_log_weight) exceeds (i + offset) W / N.
std::vector<std::uint32_t> systematic_resample(std::span<const Pose> poses, float max_log_weight,
                                               float offset);

}  // namespace vkslam::fastslam::reference
