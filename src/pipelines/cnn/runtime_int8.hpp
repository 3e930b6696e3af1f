#pragma once
// The GPU int8 path: a quantized network (quantization.hpp) as one graph of int8 kernels
// (shaders/cnn/*_int8.comp), bit for bit the CPU int8 reference (reference_int8.hpp).
//
// Two schedules of the same math:
//  - Unfused: one dispatch per layer, every tensor in DRAM.
//  - Fused: the seed's function-configurable pipeline. A convolution whose only consumer is a
//    2x2/2 max pool runs as mode 01 (pool and indices out of the same dispatch); if that pool
//    feeds only a 2x2/2 max unpool back to the convolution's size, mode 11 (the indices never
//    leave the dispatch); a convolution whose only consumer is a 2x2/2 max unpool runs as mode 10
//    (indices pre-read from DRAM); any other convolution is mode 00. The tensors between the
//    fused kernels are not allocated at all (the seed's channels).
// Activation tensors share buffers where their lives do not overlap (buffer_plan.hpp: the seed's
// ping-pong buffers); with keep_all_tensors every tensor keeps its own, for tests that compare
// each one. Weights are stationary per layer, in DRAM.
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "pipelines/cnn/quantization.hpp"
#include "vk/buffer.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::vk {
class Context;
}

namespace vkslam::cnn {

enum class Int8Schedule { Unfused, Fused };

class Int8Runtime {
 public:
  Int8Runtime(vk::Context& context, QuantizedNetwork network, Int8Schedule schedule,
              bool keep_all_tensors = false);
  Int8Runtime(const Int8Runtime&) = delete;
  Int8Runtime& operator=(const Int8Runtime&) = delete;

  // Quantizes `inputs` (float NCHW, one per network input) on the device, runs the graph and
  // returns the network outputs: dequantized floats, class indices (as floats) for ArgMax.
  std::vector<std::vector<float>> run(const std::vector<std::vector<float>>& inputs);

  // After run(): a tensor as the CPU reference holds it (dense NCHW). Only for tensors with a
  // buffer of their own (materialized()): inputs, outputs, and with keep_all_tensors every
  // tensor in DRAM (the fused schedule keeps some on chip).
  bool materialized(int tensor) const;
  std::vector<std::int8_t> tensor_int8(int tensor) const;
  std::vector<std::int32_t> tensor_index(int tensor) const;

  // Fills every activation, index and output buffer with 0xDEADDEAD (tests).
  void poison();

  const QuantizedNetwork& network() const { return network_; }
  vk::Graph& graph() { return graph_; }
  const vk::Graph& graph() const { return graph_; }
  // Bytes of the activation and index buffers (not weights, not the float staging).
  std::size_t activation_bytes() const;
  int activation_buffers() const { return static_cast<int>(activation_buffers_.size()); }
  // The seed's mode of each convolution in layer order ("00", "01", "10", "11").
  const std::vector<std::string>& conv_modes() const { return conv_modes_; }

 private:
  vk::Buffer& new_buffer(const std::string& name, std::size_t bytes, vk::Tier tier);
  vk::Kernel& new_kernel(vk::KernelDesc desc);
  vk::Buffer& upload_words(const std::string& name, const std::vector<std::int32_t>& words);
  void build(Int8Schedule schedule, bool keep_all_tensors);
  void add_conv(std::size_t layer, int mode, int written, const Layer* pool, const Layer* unpool);
  void add_layer(std::size_t layer);

  vk::Context* context_;
  QuantizedNetwork network_;
  vk::Graph graph_;
  std::deque<vk::Buffer> buffers_;
  std::deque<vk::Kernel> kernels_;
  std::vector<vk::Buffer*> tensor_buffer_;  // null where the tensor stays on chip
  std::vector<bool> own_buffer_;            // per tensor: no other tensor uses its buffer
  std::vector<vk::Buffer*> activation_buffers_;
  std::vector<vk::Buffer*> input_staging_;
  std::vector<vk::Buffer*> output_buffer_;  // float for int8 outputs, the index buffer else
  vk::Buffer* dummy_ = nullptr;
  std::vector<std::string> conv_modes_;
};

// Bytes of an int8 tensor of `shape` on the device (rows padded to whole words).
std::size_t int8_tensor_bytes(const Shape& shape);
// Between the device layout and dense NCHW int8.
std::vector<std::int8_t> unpack_int8_tensor(const Shape& shape,
                                            const std::vector<std::uint32_t>& words);

}  // namespace vkslam::cnn
