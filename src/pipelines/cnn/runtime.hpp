#pragma once
// The fp32 CNN runtime: a Network as one vk::Graph, recorded once and replayed per image.
//
//  - Weights are packed by the host and uploaded once into Dram buffers that stay for the whole
//    run (the seed's weight-stationary dataflow).
//  - Activations live in buffers shared by liveness: a tensor takes a free buffer when it is
//    produced and gives it back after its last reader, so a chain of layers alternates between
//    two buffers (the seed's ping-pong memory). Network inputs are Host-tier buffers.
//  - One shader per operator (shaders/cnn/); each layer's shapes are specialization constants.
//  - Schedule::Fused runs the DS-SLAM seed's function-configurable pipeline: each convolution
//    is one dispatch in one of four modes, 00 (conv), 01 (conv + max pool, indices out),
//    10 (conv + max unpool with the encoder's indices read in), 11 (conv + pool + unpool, the
//    indices kept in registers), so the conv outputs a pooling consumes never reach memory (the
//    Channel tier kept on chip). Schedule::LayerByLayer runs every layer as its own dispatch and
//    marks the buffers the fused schedule keeps on chip as Channel tier. Both give the same bits.
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pipelines/cnn/network.hpp"
#include "vk/buffer.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::cnn {

enum class Schedule { LayerByLayer, Fused };
const char* schedule_name(Schedule schedule);

// A convolution's mode in the seed's configurable pipeline.
enum class PipelineMode { Conv, ConvPool, ConvUnpool, ConvPoolUnpool };
const char* mode_code(PipelineMode mode);  // "00", "01", "10", "11"

struct RuntimeOptions {
  Schedule schedule = Schedule::Fused;
  bool fold_batch_norm = true;  // merge conv + BN first (the seed's first quantization step)
  // Give every tensor a buffer of its own instead of sharing by liveness, so that every tensor
  // can be read back after a run (tests compare each layer with the CPU reference).
  bool keep_all_tensors = false;
  // The register tile of the convolution: output channels x pixels per invocation (bench/
  // cnn_bench.cpp's BM_CnnConv measures the choices).
  int conv_channel_tile = 32;
  int conv_pixel_tile = 8;
};

// One dispatch of the graph: a layer, or a convolution fused with its pooling and unpooling.
struct Step {
  std::string name;                        // the graph node's name
  std::vector<int> layers;                 // layer indices it runs, in order
  PipelineMode mode = PipelineMode::Conv;  // for convolution steps
  bool convolution = false;
  double flops = 0;  // multiply-adds x 2 of its convolution (0 for other steps)
};

class NetworkRuntime {
 public:
  NetworkRuntime(vk::Context& context, Network network, RuntimeOptions options = {});
  ~NetworkRuntime();
  NetworkRuntime(const NetworkRuntime&) = delete;
  NetworkRuntime& operator=(const NetworkRuntime&) = delete;

  // The network as it runs: batch norms folded, shapes inferred.
  const Network& network() const { return network_; }
  const RuntimeOptions& options() const { return options_; }
  const std::vector<Step>& steps() const { return steps_; }
  // The seed's mode of every convolution, in order, joined by '-': "00-01-00-...".
  std::string mode_sequence() const;

  // Input i of network().inputs, NCHW float32 (shape.elements() values).
  void set_input(std::size_t i, std::span<const float> values);
  void run();
  // A tensor's values after run(): the network's outputs always; any tensor with
  // keep_all_tensors (a fused-away tensor has no buffer and throws).
  std::vector<float> read(int tensor) const;
  std::vector<float> read_output(std::size_t i = 0) const;
  bool readable(int tensor) const;

  // Fills every activation buffer with `word` (tests poison with NaN before a run).
  void poison(std::uint32_t word);

  vk::Graph& graph() { return *graph_; }
  const vk::Graph& graph() const { return *graph_; }
  // Bytes of the activation buffers and of the stationary weights.
  std::size_t activation_bytes() const;
  std::size_t weight_bytes() const;
  int activation_buffers() const { return static_cast<int>(slots_.size()); }

 private:
  struct Slot;
  void plan_steps();
  void allocate();
  // Before the activations and weights are allocated: they fit the device, else one line saying
  // what to lower.
  void check_device_fits() const;
  void build();
  vk::Buffer& buffer_of(int tensor);
  const vk::Kernel& make_kernel(vk::KernelDesc desc);
  void add_conv_step(const Step& step);
  void add_layer_step(const Step& step);

  vk::Context* context_;
  Network network_;
  RuntimeOptions options_;
  std::vector<Step> steps_;
  std::vector<int> tensor_slot_;      // per tensor: its slot, -1 when it has none
  std::vector<int> tensor_input_;     // per tensor: its input buffer, -1 when not an input
  std::vector<bool> tensor_channel_;  // per tensor: kept on chip by the fused schedule
  std::vector<std::unique_ptr<Slot>> slots_;
  std::deque<vk::Buffer> inputs_;
  std::deque<vk::Buffer> constants_;  // packed weights, biases, affine terms
  std::vector<std::unique_ptr<vk::Kernel>> kernels_;
  std::unique_ptr<vk::Graph> graph_;
};

}  // namespace vkslam::cnn
