#pragma once
// FastSLAM 2.0 (fastslam2-opencl-fpga.txt) data as the kernels in shaders/fastslam/ see it
// (std430, shaders/common/fastslam.glsl), shared by the GPU blocks and their CPU reference.
#include <array>
#include <cstdint>

namespace vkslam::fastslam {

inline constexpr std::uint32_t kNoiseTableSize = 60;  // the seed's 60 host random numbers
inline constexpr std::uint32_t kSubtasks = 256;       // K of the seed's Fig. 2 partial sums
inline constexpr std::uint32_t kBlock = 256;          // particles per prefix-sum block

enum class NoiseMode : std::uint32_t { Counter = 0, Table = 1 };

// Everything a step's kernels read besides the particles: binding 0 of every FB kernel.
struct FilterParams {
  std::uint32_t particles = 0;
  std::uint32_t landmark_capacity = 0;
  std::uint32_t step = 0;
  std::uint32_t noise_mode = 0;  // NoiseMode
  std::uint32_t seed = 1;
  std::uint32_t observation_count = 0;
  std::uint32_t pad0 = 0, pad1 = 0;
  float encoder_left = 0;  // ticks this step
  float encoder_right = 0;
  float metres_per_tick = 1e-3f;
  float wheel_base_m = 0.3f;
  float slip_ticks = 0.3f;  // the seed's epsilon_g
  float camera_height_m = 0.5f;
  float fx = 400, fy = 400, cx = 319.5f, cy = 239.5f;
  float pixel_sigma = 1.0f;
  float rho_init = 0.4f;     // 1/m
  float rho_sigma = 0.25f;   // 1/m
  float pose_floor = 1e-8f;  // added to the prediction covariance's diagonal
  float gate = 25.0f;        // the most one landmark adds to -2 log w (Mahalanobis squared)
  float pad2 = 0;
  std::array<float, kNoiseTableSize> noise_table{};
};
static_assert(sizeof(FilterParams) == 96 + 4 * kNoiseTableSize);

struct Pose {
  float x = 0, y = 0, yaw = 0, log_weight = 0;
};

// The prediction covariance of one particle: xx, xy, xyaw, yy, yyaw, yawyaw, 0, 0.
struct PoseCovariance {
  std::array<float, 8> v{};
};

// One landmark slot of one particle's map (see fastslam.glsl).
struct Landmark {
  float x0 = 0, y0 = 0, theta = 0, phi = 0;
  float rho = 0, c00 = 0, c01 = 0, c02 = 0;
  float c11 = 0, c12 = 0, c22 = 0, used = 0;
};
static_assert(sizeof(Landmark) == 48);

struct Observation {
  std::uint32_t slot = 0;
  std::uint32_t is_new = 0;
  float u = 0, v = 0;
};

struct PartialSum {
  float max_log_weight;
  float sum;          // of exp(lw - max_log_weight) over the sub-task's particles
  float sum_squares;  // of exp(2 (lw - max_log_weight))
  std::uint32_t best;
};

// The K partial sums combined on the host in double (as the seed's CPU does).
struct WeightSummary {
  double max_log_weight = 0;
  double total = 0;          // sum of exp(lw - max_log_weight)
  double total_squares = 0;  // sum of exp(2 (lw - max_log_weight))
  double n_eff = 0;          // total^2 / total_squares = 1 / sum of squared normalized weights
  std::uint32_t best = 0;    // the particle with the largest weight
};

WeightSummary combine_partial_sums(const PartialSum* partials, std::uint32_t count);

}  // namespace vkslam::fastslam
