// The FastSLAM 2.0 seed's OpenCL kernels on the Arria 10 SX660 (fastslam2-opencl-fpga.txt),
// written from its text. Each functional block is one kernel with one work-item per particle
// (sec. III.C: "each particle is processed by one thread"), compiled by the Altera SDK into a
// pipelined loop over the work-items; the system clock is 100 MHz (sec. IV.C). The seed states
// no initiation intervals or unroll factors, only that loops were unrolled and compute units set
// (sec. V.B), so each block is modelled at one work-item a cycle (II = 1) over its per-particle
// inner loop: FB3 and FB4 iterate over the matched landmarks, FB5 over the new ones. Transfers
// follow sec. V.C: FB1 takes 60 host random numbers and the encoder data; FB3 receives the
// matched landmarks of all particles, which FB4 then reuses from global memory; FB5 sends the
// whole map back to the host; FB6 reads the weights for the K sub-task sums and the square sums.
// Pipeline depths are not given: 100 cycles a block stands for the float transcendental chains.
#include "fpga/fastslam_designs.hpp"

#include <cmath>
#include <string>

namespace vkslam::fpga {
namespace {

constexpr double kClockMhz = 100;
constexpr int kDepth = 100;
constexpr std::int64_t kPoseBytes = 16;        // x, y, theta, weight
constexpr std::int64_t kCovarianceBytes = 24;  // P, six floats
constexpr std::int64_t kLandmarkBytes = 48;    // x0, y0, theta, phi, rho, C (six)

Annotation per_particle(std::int64_t iterations) {
  Annotation a;
  a.board = "arria10-sx660";
  a.clock_mhz = kClockMhz;
  a.trip_count = std::max<std::int64_t>(iterations, 1);
  a.initiation_interval = 1;
  a.pipeline_depth_cycles = kDepth;
  a.schedule = Schedule::Streaming;
  a.port_width_bytes = 64;  // a 512-bit global-memory interface
  return a;
}

}  // namespace

std::optional<std::array<double, 6>> fastslam_table_v_ms(std::int64_t particles) {
  // Table V, columns 16 .. 65536: FB1, FB3, FB4, FB5, FB6, total.
  static const double table[6][6] = {
      {0.34, 0.67, 0.46, 0.54, 0.25, 2.26},   {0.55, 1.57, 0.93, 1.54, 0.36, 4.95},
      {1.36, 1.97, 2.27, 2.51, 0.40, 8.51},   {3.48, 2.16, 1.31, 0.65, 0.18, 7.78},
      {12.34, 2.04, 1.21, 0.95, 0.25, 16.79}, {47.73, 6.16, 5.71, 1.18, 0.36, 61.14}};
  for (std::size_t k = 0; k < fastslam_table_particles.size(); ++k) {
    if (fastslam_table_particles[k] == particles) {
      std::array<double, 6> row;
      for (int b = 0; b < 6; ++b) {
        row[b] = table[k][b];
      }
      return row;
    }
  }
  return std::nullopt;
}

std::vector<Design> fastslam_designs(std::int64_t particles, double matched, double fresh) {
  const auto table = fastslam_table_v_ms(particles);
  const std::int64_t n = particles;
  const std::int64_t m = std::int64_t(std::ceil(std::max(matched, 0.0)));
  const std::int64_t f = std::int64_t(std::ceil(std::max(fresh, 0.0)));
  std::vector<Design> designs;
  const auto add = [&](std::string name, std::string variant, Annotation a, int column,
                       std::string reference) {
    Design d;
    d.name = std::move(name);
    d.variant = std::move(variant);
    d.seed = "fastslam2-opencl-fpga.txt";
    d.annotation = std::move(a);
    d.reference = std::move(reference);
    if (table) {
      d.reported_ms = (*table)[column];
      d.reported_scope = "Table V, mean of 500 steps at " + std::to_string(n) + " particles";
    }
    if (d.reported_ms) {
      const double ratio = model(d).time_ms / *d.reported_ms;
      if (differs_beyond_agreement(ratio)) {
        d.note = column == 0
                     ? "the seed's FB1 runs several times a step (an encoder reading each) and "
                       "builds P there (sec. V.A); the model counts one prediction a step"
                     : "the seed gives no II, unroll or compute units; the model's one work-item "
                       "a cycle is off by the paper's per-launch costs at small counts or by its "
                       "unstated parallelism at large ones";
      }
    }
    designs.push_back(std::move(d));
  };
  {
    Annotation a = per_particle(n);
    a.transfers = {{"poses read", kPoseBytes, n, Direction::Read},
                   {"poses written", kPoseBytes, n, Direction::Write},
                   {"P written", kCovarianceBytes, n, Direction::Write}};
    a.fixed_costs = {FixedCost::transfer("60 host random numbers and the encoders", 60 * 4 + 8)};
    add("fastslam/fb1_predict", "a work-item per particle, II=1", std::move(a), 0,
        "sec. III.C.2, eq. 1-2, Table V");
  }
  {
    Annotation a = per_particle(n * m);
    a.transfers = {{"matched landmarks of all particles", kLandmarkBytes, n * m, Direction::Read},
                   {"poses and P", kPoseBytes + kCovarianceBytes, n, Direction::Read},
                   {"sampled poses", kPoseBytes, n, Direction::Write}};
    a.fixed_costs = {FixedCost::transfer("observations and matching index", 16 * (m + f))};
    add("fastslam/fb3_proposal", "incremental Gaussian over the matched landmarks, II=1",
        std::move(a), 1, "sec. III.B, III.C.3, Table V");
  }
  {
    Annotation a = per_particle(n * m);
    a.transfers = {{"matched landmarks updated", kLandmarkBytes, n * m, Direction::Write},
                   {"weights", 4, n, Direction::Write}};
    add("fastslam/fb4_update", "EKF of each matched landmark and the weight, II=1", std::move(a), 2,
        "sec. III.B, III.C.4, Table V");
  }
  {
    Annotation a = per_particle(n * std::max<std::int64_t>(f, 1));
    a.transfers = {{"new landmarks written", kLandmarkBytes, n * f, Direction::Write}};
    a.fixed_costs = {FixedCost::transfer("the updated and new landmarks back to the host",
                                         kLandmarkBytes * n * (m + f))};
    add("fastslam/fb5_initialize", "inverse-depth initialization, II=1", std::move(a), 3,
        "sec. III.B, III.C.5, Table V");
  }
  {
    Annotation a = per_particle(n);
    a.transfers = {{"weights for the sums and square sums", 8, n, Direction::Read},
                   {"resampled poses", 12, n, Direction::Read},
                   {"resampled poses written", 12, n, Direction::Write}};
    a.fixed_costs = {FixedCost::transfer("K sub-task results to the host", 8 * 256)};
    add("fastslam/fb6_resample", "K sub-task sums (Fig. 2) and the particle states, II=1",
        std::move(a), 4, "sec. III.B, III.C.6, Fig. 2, Table V");
  }
  return designs;
}

}  // namespace vkslam::fpga
