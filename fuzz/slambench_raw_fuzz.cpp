// A SLAMBench .raw sequence: the input is the file. Indexed, and every frame (at most 16) loaded.
#include "fuzz_support.hpp"
#include "slam/datasets/slambench_raw.hpp"
#include "util/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = vkslam::fuzz::scratch_dir() / "sequence.raw";
  vkslam::fuzz::write_bytes(file, vkslam::fuzz::as_text(data, size));
  try {
    vkslam::slam::SlambenchRawDataset dataset(file);
    for (std::size_t i = 0; i < dataset.size() && i < 16; ++i) {
      (void)dataset.frame(i);
    }
  } catch (const vkslam::Error&) {
  }
  return 0;
}
