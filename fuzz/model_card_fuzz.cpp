// The segmentation model card (<model>.json): the input is the card, applied to the shipped
// person network (imported once) as load_segmentation_model applies it.
#include <utility>

#include "fuzz_support.hpp"
#include "pipelines/cnn/import_support.hpp"
#include "pipelines/cnn/network.hpp"
#include "slam/segmentation/segmentation_model.hpp"
#include "util/error.hpp"

#ifndef VKSLAM_SOURCE_DIR
#error "VKSLAM_SOURCE_DIR names the source tree (models/person)"
#endif

namespace {
// The network is imported once and moved into each run's model and back: apply_model_card never
// touches it, and copying its 1.4 MB of weights was most of a run's time.
vkslam::cnn::Network& person_network() {
  static vkslam::cnn::Network network = [] {
    vkslam::cnn::Network n = vkslam::cnn::import_model(std::string(VKSLAM_SOURCE_DIR) +
                                                       "/models/person/person_net.onnx");
    vkslam::cnn::infer_shapes(n);
    return n;
  }();
  return network;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path card = vkslam::fuzz::scratch_dir() / "model.onnx.json";
  vkslam::fuzz::write_bytes(card, vkslam::fuzz::as_text(data, size));
  vkslam::slam::SegmentationModel model;
  model.network = std::move(person_network());
  try {
    vkslam::slam::apply_model_card(card, model);
    (void)model.person();
  } catch (const vkslam::Error&) {
  }
  person_network() = std::move(model.network);
  return 0;
}
