#pragma once
// What the benchmarks against a peer share: wall-clock milliseconds, running the two sides in
// alternating order, and the counters of their times and ratios.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "util/stats.hpp"

namespace vkslam::bench {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Item i through `ours` then `theirs`, the other way round for odd i, so that both see the
// machine's load, and warm caches, alike.
template <class Ours, class Theirs>
void alternate(std::size_t i, const Ours& ours, const Theirs& theirs) {
  if (i % 2 == 0) {
    ours();
    theirs();
  } else {
    theirs();
    ours();
  }
}

// The medians: vk_wall_ms, vk_gpu_ms, <kernel>_ms, cv_wall_ms; ratio = cv_wall_ms / vk_wall_ms and
// ratio_gpu = cv_wall_ms / vk_gpu_ms (above 1: vkslam is faster).
inline void set_time_counters(benchmark::State& state, const std::vector<double>& vk_ms,
                              const std::vector<double>& vk_gpu_ms,
                              const std::map<std::string, std::vector<double>>& kernel_ms,
                              const std::vector<double>& cv_ms) {
  state.counters["vk_wall_ms"] = util::median(vk_ms);
  state.counters["vk_gpu_ms"] = util::median(vk_gpu_ms);
  for (const auto& [k, v] : kernel_ms) {
    state.counters[k + "_ms"] = util::median(v);
  }
  state.counters["cv_wall_ms"] = util::median(cv_ms);
  state.counters["ratio"] = util::median(cv_ms) / util::median(vk_ms);
  state.counters["ratio_gpu"] = util::median(cv_ms) / util::median(vk_gpu_ms);
}

}  // namespace vkslam::bench
