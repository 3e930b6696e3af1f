// The FastSLAM 2.0 functional blocks: each kernel against its double-precision CPU reference
// (src/pipelines/fastslam/reference.cpp) on fresh random particles, maps and observations, with
// the kernel-written buffers poisoned first; resampling ancestors against the CPU's systematic
// resampling for the same draw; the K sub-task weight sums and N_eff against a direct sum in
// double at 16..65536 particles.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numbers>
#include <random>

#include "pipelines/fastslam/blocks.hpp"
#include "pipelines/fastslam/reference.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"

namespace vkslam {
namespace {

using namespace fastslam;
namespace ref = fastslam::reference;

constexpr std::uint32_t kPoison = 0x7FC0DEADu;  // a NaN

struct Scenario {
  FilterParams params;
  ref::State state;
  std::vector<Observation> observations;
};

// Particles scattered about one pose, each with a map of landmarks in front of it (jittered per
// particle), and observations of some of them (pixels projected from the base pose plus noise)
// and of some new pixels.
Scenario random_scenario(std::mt19937& rng, std::uint32_t n, std::uint32_t capacity,
                         NoiseMode mode) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Scenario s;
  FilterParams& p = s.params;
  p.particles = n;
  p.landmark_capacity = capacity;
  p.step = std::uint32_t(u(rng) * 1000);
  p.seed = std::uint32_t(u(rng) * 1e9);
  p.noise_mode = std::uint32_t(mode);
  p.encoder_left = float(30 + 20 * u(rng));
  p.encoder_right = float(30 + 20 * u(rng));
  p.slip_ticks = float(0.2 + 0.5 * u(rng));
  for (float& t : p.noise_table) {
    t = float(u(rng));
  }
  const double bx = 4 * u(rng), by = 3 * u(rng), byaw = (2 * u(rng) - 1) * 3.0;
  s.state.poses.resize(n);
  s.state.covariances.resize(n);
  s.state.map.assign(std::size_t(n) * capacity, Landmark{});
  std::vector<Landmark> base(capacity);
  for (std::uint32_t l = 0; l < capacity; ++l) {
    Landmark& lm = base[l];
    lm.x0 = float(bx - 0.5 * u(rng));
    lm.y0 = float(by + 0.3 * g(rng));
    lm.theta = float(byaw + 0.5 * (2 * u(rng) - 1));
    lm.phi = float(0.3 * (2 * u(rng) - 1));
    lm.rho = float(0.2 + 0.6 * u(rng));
    lm.c00 = float(1e-4 * (1 + u(rng)));
    lm.c11 = float(1e-4 * (1 + u(rng)));
    lm.c22 = float(1e-2 * (1 + u(rng)));
    lm.c01 = float(0.3e-4 * (2 * u(rng) - 1));
    lm.c02 = float(0.5e-3 * (2 * u(rng) - 1));
    lm.c12 = float(0.5e-3 * (2 * u(rng) - 1));
    lm.used = l + 1 < capacity && u(rng) < 0.8 ? 1.0f : 0.0f;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    Pose& q = s.state.poses[i];
    q.x = float(bx + 0.05 * g(rng));
    q.y = float(by + 0.05 * g(rng));
    q.yaw = float(byaw + 0.02 * g(rng));
    q.log_weight = float(2 * g(rng));
    const double a = 1e-4 * (1 + u(rng)), b = 1e-4 * (1 + u(rng)), c = 1e-4 * (1 + u(rng));
    const double xy = 0.3e-4 * (2 * u(rng) - 1);
    s.state.covariances[i].v = {
        float(a), float(xy), float(0.2e-4), float(b), float(-0.1e-4), float(c), 0, 0};
    for (std::uint32_t l = 0; l < capacity; ++l) {
      Landmark lm = base[l];
      lm.theta += float(0.01 * g(rng));
      lm.rho *= float(1 + 0.05 * g(rng));
      s.state.map[std::size_t(i) * capacity + l] = lm;
    }
  }
  for (std::uint32_t l = 0; l < capacity; ++l) {
    if (base[l].used != 0) {
      const ref::Projection pr = ref::project(p, bx, by, byaw, base[l]);
      if (pr.visible) {
        s.observations.push_back({l, 0, float(pr.u + 2 * g(rng)), float(pr.v + 2 * g(rng))});
      }
    } else if (u(rng) < 0.7 || l + 1 == capacity) {
      s.observations.push_back({l, 1, float(640 * u(rng)), float(480 * u(rng))});
    }
  }
  p.observation_count = std::uint32_t(s.observations.size());
  return s;
}

void upload(FastSlamBlocks& blocks, const Scenario& s) {
  blocks.reset(s.state.poses);
  blocks.set_map(s.state.map);
  blocks.set_covariances(s.state.covariances);
  blocks.set_params(s.params);
  blocks.set_observations(s.observations);
}

// A landmark's twelve floats as their bits (NaN poison included).
std::array<std::uint32_t, 12> bits(const Landmark& l) {
  return std::bit_cast<std::array<std::uint32_t, 12>>(l);
}

void expect_poses_near(const std::vector<Pose>& gpu, const std::vector<Pose>& cpu, double tol,
                       double weight_tol) {
  ASSERT_EQ(gpu.size(), cpu.size());
  for (std::size_t i = 0; i < gpu.size(); ++i) {
    ASSERT_NEAR(gpu[i].x, cpu[i].x, tol) << "particle " << i;
    ASSERT_NEAR(gpu[i].y, cpu[i].y, tol) << "particle " << i;
    ASSERT_NEAR(gpu[i].yaw, cpu[i].yaw, tol) << "particle " << i;
    ASSERT_NEAR(gpu[i].log_weight, cpu[i].log_weight, weight_tol) << "particle " << i;
  }
}

TEST(FastSlamBlocks, PredictMatchesReferenceWithBothNoiseSources) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (NoiseMode mode : {NoiseMode::Counter, NoiseMode::Table}) {
    Scenario s = random_scenario(rng, 200, 4, mode);
    FastSlamBlocks blocks(test::context(), 200, 4, 8);
    blocks.poison(kPoison);
    upload(blocks, s);
    blocks.predict();
    ref::predict(s.params, s.state.poses, s.state.covariances);
    // The reference draws the shader's float uniforms, so what is left is float arithmetic on
    // poses of a few metres: 1e-5 m is twenty float steps at 4 m. With the draws in double, a
    // table draw near 0 moved a yaw by 1.7e-4 (one run in a hundred).
    expect_poses_near(blocks.poses(), s.state.poses, 1e-5, 0);
    const auto cov = blocks.covariances();
    for (std::size_t i = 0; i < cov.size(); ++i) {
      const auto& w = s.state.covariances[i].v;
      const double scale = std::abs(w[0]) + std::abs(w[3]) + std::abs(w[5]);
      for (int k = 0; k < 6; ++k) {
        ASSERT_NEAR(cov[i].v[k], w[k], 1e-4 * scale) << i << " " << k;
      }
    }
  }
}

TEST(FastSlamBlocks, PredictNoiseIsGaussianWithTheSeedsScale) {
  // The seed's eq. 1-2 noise: 4 N(0, 1) epsilon_g ticks a wheel; its spread over particles shows.
  std::mt19937 rng(vkslam::test::fresh_seed());
  Scenario s = random_scenario(rng, 4096, 1, NoiseMode::Counter);
  for (Pose& q : s.state.poses) {
    q = Pose{};
  }
  s.params.encoder_left = s.params.encoder_right = 100;
  FastSlamBlocks blocks(test::context(), 4096, 1, 1);
  upload(blocks, s);
  blocks.predict();
  const auto poses = blocks.poses();
  double sum = 0, sum2 = 0;
  for (const Pose& q : poses) {
    sum += q.x;
    sum2 += q.x * q.x;
  }
  const double mean = sum / poses.size();
  const double sd = std::sqrt(sum2 / poses.size() - mean * mean);
  const double want_sd = 4 * s.params.slip_ticks * s.params.metres_per_tick / std::sqrt(2.0);
  EXPECT_NEAR(mean, 0.1, 4 * want_sd / std::sqrt(4096.0));
  EXPECT_NEAR(sd, want_sd, 0.06 * want_sd);
}

TEST(FastSlamBlocks, ProposalUpdateInitializeMatchReference) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  const std::uint32_t n = 200, capacity = 12;
  Scenario s = random_scenario(rng, n, capacity, NoiseMode::Counter);
  ASSERT_GT(s.params.observation_count, 2u);
  FastSlamBlocks blocks(test::context(), n, capacity, capacity);
  blocks.poison(kPoison);
  upload(blocks, s);

  blocks.proposal();
  ref::proposal(s.params, s.observations, s.state);
  expect_poses_near(blocks.poses(), s.state.poses, 5e-4, 0);
  blocks.reset(s.state.poses);  // the same sampled poses on both sides for FB4
  blocks.set_map(s.state.map);

  blocks.update();
  ref::update(s.params, s.observations, s.state);
  expect_poses_near(blocks.poses(), s.state.poses, 1e-6, 2e-2 * (1 + s.params.observation_count));
  auto gpu_map = blocks.map();
  for (std::size_t k = 0; k < gpu_map.size(); ++k) {
    const Landmark& a = gpu_map[k];
    const Landmark& b = s.state.map[k];
    ASSERT_NEAR(a.theta, b.theta, 1e-4) << k;
    ASSERT_NEAR(a.phi, b.phi, 1e-4) << k;
    ASSERT_NEAR(a.rho, b.rho, 2e-3 * (1 + std::abs(b.rho))) << k;
    ASSERT_NEAR(a.c22, b.c22, 1e-3 * std::abs(b.c22) + 1e-7) << k;
    ASSERT_NEAR(a.c00, b.c00, 1e-3 * std::abs(b.c00) + 1e-9) << k;
    ASSERT_NEAR(a.c11, b.c11, 1e-3 * std::abs(b.c11) + 1e-9) << k;
    ASSERT_NEAR(a.c01, b.c01, 1e-3 * std::sqrt(std::abs(b.c00 * b.c11)) + 1e-12) << k;
  }

  blocks.initialize();
  ref::initialize(s.params, s.observations, s.state);
  const auto updated_map = gpu_map;
  gpu_map = blocks.map();
  std::vector<bool> new_slot(capacity, false);
  for (const Observation& o : s.observations) {
    new_slot[o.slot] = new_slot[o.slot] || o.is_new != 0;
  }
  int initialized = 0;
  for (std::size_t k = 0; k < gpu_map.size(); ++k) {
    const Landmark& a = gpu_map[k];
    const Landmark& b = s.state.map[k];
    if (!new_slot[k % capacity]) {  // FB5 leaves every other landmark as FB4 wrote it
      ASSERT_EQ(bits(a), bits(updated_map[k])) << k;
      continue;
    }
    ASSERT_EQ(a.used, b.used) << k;
    ASSERT_NEAR(a.x0, b.x0, 1e-6) << k;
    ASSERT_NEAR(a.theta, b.theta, 1e-5) << k;
    ASSERT_NEAR(a.phi, b.phi, 1e-5) << k;
    ASSERT_NEAR(a.c00, b.c00, 1e-4 * std::abs(b.c00)) << k;
    // An off-diagonal term's float error scales with the diagonal's, not with itself (it can
    // be a near-cancellation far below them).
    ASSERT_NEAR(a.c01, b.c01, 1e-4 * std::sqrt(std::abs(b.c00 * b.c11)) + 1e-12) << k;
    ASSERT_NEAR(a.c11, b.c11, 1e-4 * std::abs(b.c11)) << k;
    initialized += (a.c22 == s.params.rho_sigma * s.params.rho_sigma) ? 1 : 0;
  }
  EXPECT_GT(initialized, 0);
}

TEST(FastSlamBlocks, WeightSumsAndNeffAgreeWithDoubleAtEveryTableSize) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::uint32_t n : {16u, 256u, 1024u, 4096u, 16384u, 65536u}) {
    std::vector<Pose> poses(n);
    for (Pose& q : poses) {
      q.log_weight = float(-500 + 4 * g(rng));  // far from 0: needs the log-sum-exp form
    }
    FastSlamBlocks blocks(test::context(), n, 1, 1);
    blocks.poison(kPoison);
    blocks.reset(poses);
    blocks.set_params(FilterParams{});
    const WeightSummary gpu = blocks.weight_summary();
    const WeightSummary direct = ref::direct_weight_summary(poses);
    const auto cpu_partials = ref::partial_sums(poses, kSubtasks);
    const WeightSummary cpu = combine_partial_sums(cpu_partials.data(), kSubtasks);
    EXPECT_EQ(gpu.max_log_weight, direct.max_log_weight) << n;
    EXPECT_EQ(gpu.best, direct.best) << n;
    EXPECT_NEAR(gpu.total / direct.total, 1.0, 1e-5) << n;
    EXPECT_NEAR(gpu.total_squares / direct.total_squares, 1.0, 1e-5) << n;
    EXPECT_NEAR(gpu.n_eff / direct.n_eff, 1.0, 1e-5) << n;
    EXPECT_NEAR(cpu.n_eff / direct.n_eff, 1.0, 1e-6) << n;
  }
}

TEST(FastSlamBlocks, ResampleAncestorsEqualCpuSystematicResampling) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (std::uint32_t n : {16u, 300u, 4096u}) {
    const std::uint32_t capacity = 3;
    std::vector<Pose> poses(n);
    std::vector<Landmark> map(std::size_t(n) * capacity);
    for (std::uint32_t i = 0; i < n; ++i) {
      poses[i] = {float(g(rng)), float(g(rng)), float(g(rng)), float(-20 + 2 * g(rng))};
      for (std::uint32_t l = 0; l < capacity; ++l) {
        map[i * capacity + l].theta = float(i);
        map[i * capacity + l].rho = float(l);
        map[i * capacity + l].used = 1;
      }
    }
    FastSlamBlocks blocks(test::context(), n, capacity, 1);
    blocks.reset(poses);
    blocks.set_map(map);
    blocks.set_params(FilterParams{});
    const WeightSummary summary = blocks.weight_summary();
    blocks.poison(kPoison);
    const float offset = u(rng);
    blocks.resample(summary, offset);
    const auto want = ref::systematic_resample(poses, float(summary.max_log_weight), offset);
    const auto got = blocks.ancestors();
    ASSERT_EQ(got.size(), want.size());
    // The GPU sums the weights in float, the reference in double: where a threshold
    // (i + offset) / n falls within float rounding of a cumulative-weight boundary, either
    // neighbour is a right answer. Any other difference is a wrong ancestor.
    std::vector<double> cumulative(n);
    double sum = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      sum += std::exp(double(poses[i].log_weight) - double(float(summary.max_log_weight)));
      cumulative[i] = sum;
    }
    const double rounding = 1e-5 * sum;
    std::uint32_t rounding_ties = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      if (got[i] == want[i]) {
        continue;
      }
      ++rounding_ties;
      ASSERT_LT(got[i], n) << n << " particle " << i;
      const double target = (double(i) + double(offset)) * sum / double(n);
      const double lower = got[i] == 0 ? 0.0 : cumulative[got[i] - 1];
      EXPECT_GE(target, lower - rounding) << n << " particle " << i << " ancestor " << got[i];
      EXPECT_LE(target, cumulative[got[i]] + rounding)
          << n << " particle " << i << " ancestor " << got[i];
    }
    EXPECT_LE(rounding_ties, std::max(1u, n / 256)) << n;
    const auto next = blocks.poses();
    const auto next_map = blocks.map();
    for (std::uint32_t i = 0; i < n; ++i) {
      ASSERT_EQ(next[i].x, poses[got[i]].x);
      ASSERT_EQ(next[i].log_weight, 0.0f);
      for (std::uint32_t l = 0; l < capacity; ++l) {
        ASSERT_EQ(next_map[i * capacity + l].theta, float(got[i]));
        ASSERT_EQ(next_map[i * capacity + l].rho, float(l));
      }
    }
  }
}

}  // namespace
}  // namespace vkslam
