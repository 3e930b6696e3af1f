#pragma once
// Shared by the CNN runtime tests: small networks built in code, random inputs, and the
// layer-by-layer comparison of the GPU runtime with the CPU reference. Each layer's reference
// runs on the GPU's own inputs to that layer (read back), so a layer is checked against its own
// float32 error bound (reference.hpp) and an argmax or pooling index near a tie cannot flip the
// comparison of every layer after it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "pipelines/cnn/network.hpp"
#include "pipelines/cnn/reference.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "support/vulkan.hpp"

namespace vkslam::cnn::test {

constexpr std::uint32_t kNaN = 0x7FC00000u;

inline Tensor random_constant(const std::string& name, Shape shape, std::mt19937& rng,
                              float lo = -1, float hi = 1) {
  std::uniform_real_distribution<float> value(lo, hi);
  Tensor t{name, shape, {}, true};
  t.data.resize(static_cast<std::size_t>(shape.elements()));
  for (float& v : t.data)
    v = value(rng);
  return t;
}

inline int add_activation(Network& net, const std::string& name) {
  return net.add_tensor({name, {}, {}, false});
}

// A network of one layer on `inputs` (non-constant) and `constants`, its outputs new tensors.
inline Network one_layer(Layer layer, const std::vector<Shape>& inputs,
                         const std::vector<Tensor>& constants, int outputs = 1) {
  Network net;
  net.name = "test";
  layer.inputs.clear();
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    net.inputs.push_back(net.add_tensor({"x" + std::to_string(i), inputs[i], {}, false}));
    layer.inputs.push_back(net.inputs.back());
  }
  for (const Tensor& c : constants)
    layer.inputs.push_back(net.add_tensor(c));
  layer.outputs.clear();
  for (int i = 0; i < outputs; ++i) {
    layer.outputs.push_back(add_activation(net, "y" + std::to_string(i)));
    net.outputs.push_back(layer.outputs.back());
  }
  if (layer.name.empty())
    layer.name = op_name(layer.type);
  net.layers.push_back(layer);
  return net;
}

inline std::vector<float> random_values(std::int64_t n, std::mt19937& rng, bool ties = false) {
  std::vector<float> v(static_cast<std::size_t>(n));
  if (ties) {
    std::uniform_int_distribution<int> level(-2, 2);
    for (float& x : v)
      x = static_cast<float>(level(rng));
  } else {
    std::uniform_real_distribution<float> value(-1, 1);
    for (float& x : v)
      x = value(rng);
  }
  return v;
}

struct GpuRun {
  std::vector<std::vector<float>> tensors;  // per tensor; empty where not readable
};

// Runs the network on the GPU with every activation buffer poisoned with NaN first.
inline GpuRun run_gpu(NetworkRuntime& runtime, const std::vector<std::vector<float>>& inputs) {
  runtime.poison(kNaN);
  for (std::size_t i = 0; i < inputs.size(); ++i)
    runtime.set_input(i, inputs[i]);
  runtime.run();
  GpuRun out;
  out.tensors.resize(runtime.network().tensors.size());
  for (std::size_t t = 0; t < out.tensors.size(); ++t) {
    if (runtime.readable(static_cast<int>(t)))
      out.tensors[t] = runtime.read(static_cast<int>(t));
  }
  return out;
}

// Every layer of the runtime's network (folded as it runs) against the CPU reference on the
// GPU's inputs to that layer, within the layer's float32 error bound. Returns the GPU's tensors.
inline GpuRun check_every_layer(Network network, const std::vector<std::vector<float>>& inputs,
                                RuntimeOptions options = {}) {
  options.keep_all_tensors = true;
  options.schedule = Schedule::LayerByLayer;
  NetworkRuntime runtime(vkslam::test::context(), std::move(network), options);
  GpuRun gpu = run_gpu(runtime, inputs);
  const Network& net = runtime.network();
  std::vector<HostTensor> tensors(net.tensors.size()), bounds;
  for (std::size_t t = 0; t < net.tensors.size(); ++t) {
    tensors[t].shape = net.tensors[t].shape;
    if (net.tensors[t].constant) {
      tensors[t].data.assign(net.tensors[t].data.begin(), net.tensors[t].data.end());
    } else {
      tensors[t].data.assign(gpu.tensors[t].begin(), gpu.tensors[t].end());
    }
  }
  for (const Layer& layer : net.layers) {
    std::vector<HostTensor> want = tensors;
    run_reference_layer(net, layer, want, &bounds);
    for (int t : layer.outputs) {
      const std::vector<float>& got = gpu.tensors[t];
      EXPECT_EQ(got.size(), want[t].data.size()) << layer.name;
      if (got.size() != want[t].data.size())
        continue;
      int failures = 0;
      for (std::size_t i = 0; i < got.size() && failures < 5; ++i) {
        const double err = std::abs(double(got[i]) - want[t].data[i]);
        // Below the smallest normal float the bound is absolute.
        const double tolerance = bounds[t].data[i] + 0x1p-126;
        if (!(err <= tolerance)) {
          ++failures;
          ADD_FAILURE() << layer.name << " (" << op_name(layer.type) << ") output "
                        << net.tensors[t].name << "[" << i << "]: GPU " << got[i] << ", CPU "
                        << want[t].data[i] << ", bound " << tolerance;
        }
      }
    }
  }
  return gpu;
}

}  // namespace vkslam::cnn::test
