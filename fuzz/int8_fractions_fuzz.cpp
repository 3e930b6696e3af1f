// The int8 fraction-length file (`--calibration FILE.json`, as save_fractions writes it): loaded
// for the shipped person network (imported once) and the network quantized with it.
#include "fuzz_support.hpp"
#include "pipelines/cnn/import_support.hpp"
#include "pipelines/cnn/quantization.hpp"
#include "util/error.hpp"

#ifndef VKSLAM_SOURCE_DIR
#error "VKSLAM_SOURCE_DIR names the source tree (models/person)"
#endif

namespace {
const vkslam::cnn::Network& person_network() {
  static const vkslam::cnn::Network network =
      vkslam::cnn::import_model(std::string(VKSLAM_SOURCE_DIR) + "/models/person/person_net.onnx");
  return network;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = vkslam::fuzz::scratch_dir() / "fractions.json";
  vkslam::fuzz::write_bytes(file, vkslam::fuzz::as_text(data, size));
  try {
    (void)vkslam::cnn::load_fractions(person_network(), file);
  } catch (const vkslam::Error&) {
  }
  return 0;
}
