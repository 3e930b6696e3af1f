#pragma once
// vkslam::Network: any model the CNN runtime can run (ONNX, TFLite or a built-in), on raw
// tensors: NCHW float32 values in, the network's own outputs out (logits, probabilities, scores,
// whatever its last layers compute), with no image preprocessing and no argmax added. Use it for
// a model that is not a segmenter, or to see a segmenter's logits. It runs in fp32 or in the
// DS-SLAM seed's 8-bit dynamic fixed point (int8, whose activation fraction lengths are chosen on
// calibration inputs first), fused in the seed's configurable pipeline modes or layer by layer.
//
// Model specs are those of vkslam::Segmenter (vkslam/segmenter.hpp): a .onnx or .tflite file, or
// builtin:person, builtin:selfie, builtin:selfie-landscape, builtin:segnet. A model card beside
// the file is read (and checked) but its preprocessing is not applied.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vkslam/context.hpp"
#include "vkslam/error.hpp"
#include "vkslam/graph.hpp"
#include "vkslam/precision.hpp"

namespace vkslam {

namespace detail {
struct NetworkImpl;
}

// A network input or output: its name in the model and its NCHW shape (n is always 1).
struct TensorSpec {
  std::string name;
  int n = 1;
  int c = 0;
  int h = 1;
  int w = 1;
  std::size_t elements() const {
    return static_cast<std::size_t>(n) * static_cast<std::size_t>(c) * static_cast<std::size_t>(h) *
           static_cast<std::size_t>(w);
  }
};

enum class NetworkSchedule {
  Fused,         // each convolution one dispatch with its pooling / unpooling (modes 00-11)
  LayerByLayer,  // every layer its own dispatch (the same bits in fp32)
};

struct NetworkParams {
  Precision precision = Precision::Fp32;
  NetworkSchedule schedule = NetworkSchedule::Fused;
  // Int8 only (required there): a few inputs like the ones to run, each one vector per network
  // input as run() takes them.
  std::vector<std::vector<std::vector<float>>> calibration_inputs;
};

class Network {
 public:
  // Loads `model_spec` on `context` (which must outlive this object). Throws vkslam::Error
  // naming the model and the problem: a missing file, an unknown extension or built-in, a
  // corrupt model or card, an operator the runtime lacks, or int8 without calibration inputs
  // (or with one of the wrong size).
  Network(Context& context, const std::string& model_spec, const NetworkParams& params = {});
  ~Network();
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;

  const std::vector<TensorSpec>& inputs() const;
  const std::vector<TensorSpec>& outputs() const;

  // Runs the network on one vector per input (NCHW, inputs()[i].elements() values each) and
  // returns one vector per output (NCHW, outputs()[i].elements() values). An ArgMax output holds
  // class indices as floats. Throws vkslam::Error naming the input for a wrong count or size.
  std::vector<std::vector<float>> run(const std::vector<std::vector<float>>& inputs);

  const std::string& model_spec() const;
  Precision precision() const;
  NetworkSchedule schedule() const;
  // The seed's pipeline mode of each convolution dispatch in order, joined by '-' ("00-01-...";
  // builtin:segnet gives the seed's "00-01-00-01-00-00-01-..."); with LayerByLayer every
  // convolution is "00". Int8 also counts transposed convolutions and fully connected layers.
  std::string mode_sequence() const;
  int layer_count() const;  // layers of the network as it runs (batch norms folded)
  // GPU time of the latest run() in milliseconds (0 without timestamps).
  double last_gpu_ms() const;
  // The network's graph with its per-node times and traffic so far.
  GraphInfo graph() const;

 private:
  std::unique_ptr<detail::NetworkImpl> impl_;
};

}  // namespace vkslam
