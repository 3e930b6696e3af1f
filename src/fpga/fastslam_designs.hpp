#pragma once
// The FastSLAM 2.0 seed (fastslam2-opencl-fpga.txt): its five hardware-accelerated functional
// blocks on the Arria 10 SX660 at 100 MHz, annotated for any particle count, beside Table V.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "fpga/design.hpp"

namespace vkslam::fpga {

// Table V's particle counts and its mean ms per step (500 steps) of FB1, FB3, FB4, FB5, FB6 and
// the total, in that order.
inline constexpr std::array<std::int64_t, 6> fastslam_table_particles = {16,   256,   1024,
                                                                         4096, 16384, 65536};
std::optional<std::array<double, 6>> fastslam_table_v_ms(std::int64_t particles);

// fastslam/fb1_predict, fb3_proposal, fb4_update, fb5_initialize, fb6_resample at `particles`
// particles with `matched` matched and `fresh` new landmarks a step (means over a run), each with
// Table V's time where the count is one of its columns.
std::vector<Design> fastslam_designs(std::int64_t particles, double matched, double fresh);

}  // namespace vkslam::fpga
