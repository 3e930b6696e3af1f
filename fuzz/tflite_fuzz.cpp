// TFLite models: the input is the FlatBuffer. Imported into a Network, its shapes inferred (every
// layer checked), batch norms folded and the int8 preparation run, as for ONNX.
#include <span>

#include "fuzz_support.hpp"
#include "pipelines/cnn/network.hpp"
#include "pipelines/cnn/quantization.hpp"
#include "pipelines/cnn/tflite_import.hpp"
#include "util/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vkslam::cnn;
  try {
    Network network = import_tflite_bytes(std::span<const std::uint8_t>(data, size), "fuzz.tflite");
    infer_shapes(network);
    fold_batch_norm(network);
    infer_shapes(network);
    (void)prepare_for_int8(network);
  } catch (const vkslam::Error&) {
  }
  return 0;
}
