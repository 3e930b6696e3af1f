#pragma once
// Seeds for the tests' fresh random inputs. Every draw is new, but all the draws of one test
// process follow from one base seed, which the first draw prints, so that a failing run can be
// repeated exactly: VKSLAM_TEST_SEED=<base> ctest -R <test> (ctest runs each test in a process
// of its own, so its draws come in the same order).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>

namespace vkslam::test {

inline std::uint32_t base_seed() {
  static const std::uint32_t base = [] {
    std::uint32_t seed = 0;
    if (const char* given = std::getenv("VKSLAM_TEST_SEED")) {
      try {
        seed = static_cast<std::uint32_t>(std::stoul(given));
      } catch (const std::exception&) {
        std::fprintf(stderr, "VKSLAM_TEST_SEED=%s: not a number\n", given);
        std::exit(2);
      }
    } else {
      seed = std::random_device{}();
    }
    std::printf("test seed: VKSLAM_TEST_SEED=%u repeats this process's random inputs\n", seed);
    std::fflush(stdout);
    return seed;
  }();
  return base;
}

// The next seed of this process: distinct on every call, the same sequence for the same base.
inline std::uint32_t fresh_seed() {
  static std::uint32_t draws = 0;
  std::seed_seq mix{base_seed(), draws++};
  std::uint32_t seed = 0;
  mix.generate(&seed, &seed + 1);
  return seed;
}

}  // namespace vkslam::test
