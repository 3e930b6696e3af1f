// ONNX models: the input is the ModelProto's bytes. Imported into a Network, its shapes inferred
// (every layer checked), batch norms folded and the int8 preparation run, as the segment command
// does before it builds anything on the device.
#include "fuzz_support.hpp"
#include "pipelines/cnn/network.hpp"
#include "pipelines/cnn/onnx_import.hpp"
#include "pipelines/cnn/quantization.hpp"
#include "util/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vkslam::cnn;
  try {
    Network network = import_onnx_bytes(vkslam::fuzz::as_text(data, size), "fuzz.onnx");
    infer_shapes(network);
    fold_batch_norm(network);
    infer_shapes(network);
    (void)prepare_for_int8(network);
  } catch (const vkslam::Error&) {
  }
  return 0;
}
