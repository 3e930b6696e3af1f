// The FastSLAM world file (`vkslam fastslam --world FILE`, JSON; docs/formats.md): loaded, then
// a few steps simulated in it as the fastslam command does before it filters.
#include "fuzz_support.hpp"
#include "slam/fastslam/world.hpp"
#include "util/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = vkslam::fuzz::scratch_dir() / "world.json";
  vkslam::fuzz::write_bytes(file, vkslam::fuzz::as_text(data, size));
  try {
    const vkslam::slam::fastslam::World world = vkslam::slam::fastslam::load_world(file);
    (void)vkslam::slam::fastslam::simulate(world, 3);
  } catch (const vkslam::Error&) {
  }
  return 0;
}
