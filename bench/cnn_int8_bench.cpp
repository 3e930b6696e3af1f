// The int8 path beside fp32 on the current Vulkan device, in the same run.
//
// BM_ConvPrecision/<int8>: one SegNet-like convolution (3x3, padding 1, ReLU, 128 -> 128
// channels at 90x120), fp32 runtime (0) or int8 runtime (1), mode 00. Counters: gpu_ms
// (timestamps), gops (2 x multiply-adds / gpu time).
//
// BM_SegNetPrecision/<height>/<width>/<int8>: SegNet (random weights, 21 classes), fused mode
// schedule, fp32 (0) or int8 (1, calibrated on 2 other random images through the fp32 GPU
// runtime). Counters: gpu_ms, wall_ms (upload, run, download of the logits), and for int8
// argmax_agreement: the share of pixels whose class (argmax of the logits) is fp32's on the same
// random image. With random weights that says how far int8 rounding moves the logits relative
// to their gaps, not how well a trained SegNet survives int8.
// Run:
//   build/bin/vkslam_bench --benchmark_filter=Precision
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>
#include <vector>

#include "peer_timing.hpp"
#include "pipelines/cnn/quantization.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "pipelines/cnn/runtime_int8.hpp"
#include "vk/context.hpp"
#if __has_include("pipelines/cnn/segnet.hpp")
#include "pipelines/cnn/segnet.hpp"
#define VKSLAM_HAVE_SEGNET 1
#endif

namespace vkslam {
namespace {

vk::Context& int8_context() {
  static vk::Context context;
  return context;
}

std::vector<float> random_image(std::int64_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(-1, 1);
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) {
    x = value(rng);
  }
  return v;
}

cnn::Network conv_128(int h, int w) {
  std::mt19937 rng(3);
  std::normal_distribution<float> he(0.0f, 0.04f);
  cnn::Network net;
  net.name = "conv";
  net.inputs = {net.add_tensor({"x", {1, 128, h, w}, {}, false})};
  cnn::Tensor weight{"w", {128, 128, 3, 3}, {}, true};
  weight.data.resize(static_cast<std::size_t>(weight.shape.elements()));
  for (float& v : weight.data) {
    v = he(rng);
  }
  cnn::Layer conv;
  conv.name = "conv";
  conv.kernel_h = conv.kernel_w = 3;
  conv.pad_top = conv.pad_left = conv.pad_bottom = conv.pad_right = 1;
  conv.activation = cnn::Activation::Relu;
  conv.inputs = {net.inputs[0], net.add_tensor(std::move(weight))};
  net.outputs = {net.add_tensor({"y", {}, {}, false})};
  conv.outputs = net.outputs;
  net.layers.push_back(conv);
  return net;
}

// Runs `iterations` of fp32 or int8 and fills the counters.
template <class Run>
void time_runs(benchmark::State& state, Run&& run, vk::Graph& graph) {
  run();  // warm-up
  double gpu_ms = 0, wall_ms = 0;
  for (auto _ : state) {
    const auto start = bench::Clock::now();
    run();
    wall_ms += bench::ms_since(start);
    gpu_ms += graph.last_run_ms();
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["gpu_ms"] = gpu_ms / n;
  state.counters["wall_ms"] = wall_ms / n;
}

// The class of each pixel from NCHW logits.
std::vector<int> argmax(const std::vector<float>& logits, const cnn::Shape& shape) {
  const std::size_t plane = static_cast<std::size_t>(shape.h) * shape.w;
  std::vector<int> classes(plane, 0);
  for (std::size_t p = 0; p < plane; ++p) {
    for (int c = 1; c < shape.c; ++c) {
      if (logits[c * plane + p] > logits[classes[p] * plane + p]) {
        classes[p] = c;
      }
    }
  }
  return classes;
}

void run_precision(benchmark::State& state, const cnn::Network& net, bool int8, double flops) {
  cnn::Network shaped = net;
  cnn::infer_shapes(shaped);
  const auto input = random_image(shaped.tensors[shaped.inputs[0]].shape.elements(), 7);
  cnn::NetworkRuntime fp32(int8_context(), net);
  const auto run_fp32 = [&] {
    fp32.set_input(0, input);
    fp32.run();
    return fp32.read_output();
  };
  if (int8) {
    std::vector<std::vector<std::vector<float>>> calibration{
        {random_image(static_cast<std::int64_t>(input.size()), 11)},
        {random_image(static_cast<std::int64_t>(input.size()), 12)}};
    cnn::Int8Runtime runtime(
        int8_context(), cnn::calibrate(net, calibration, cnn::gpu_fp32_forward(int8_context())),
        cnn::Int8Schedule::Fused);
    std::vector<float> logits;
    time_runs(
        state, [&] { logits = runtime.run({input})[0]; }, runtime.graph());
    // int8 against fp32 on the same input: the share of pixels with the same class.
    const cnn::Shape out = shaped.tensors[shaped.outputs[0]].shape;
    const auto want = argmax(run_fp32(), out);
    const auto got = argmax(logits, out);
    std::size_t same = 0;
    for (std::size_t i = 0; i < want.size(); ++i) {
      same += want[i] == got[i];
    }
    state.counters["argmax_agreement"] =
        static_cast<double>(same) / static_cast<double>(want.size());
  } else {
    time_runs(
        state, [&] { benchmark::DoNotOptimize(run_fp32()); }, fp32.graph());
  }
  state.counters["gops"] = flops / (state.counters["gpu_ms"] * 1e6);
  state.SetLabel(int8 ? "int8" : "fp32");
}

void BM_ConvPrecision(benchmark::State& state) {
  const int h = 90, w = 120;
  run_precision(state, conv_128(h, w), state.range(0) != 0, 2.0 * 128 * 128 * 9 * h * w);
}
BENCHMARK(BM_ConvPrecision)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

#ifdef VKSLAM_HAVE_SEGNET
void BM_SegNetPrecision(benchmark::State& state) {
  cnn::SegNetOptions options;
  options.height = static_cast<int>(state.range(0));
  options.width = static_cast<int>(state.range(1));
  const cnn::Network net = cnn::build_segnet(options);
  double flops = 0;
  cnn::Network shaped = net;
  cnn::infer_shapes(shaped);
  for (const cnn::Layer& layer : shaped.layers) {
    if (layer.type == cnn::OpType::Conv) {
      const cnn::Shape out = shaped.tensors[layer.outputs[0]].shape;
      const cnn::Shape w = shaped.tensors[layer.inputs[1]].shape;
      flops += 2.0 * out.elements() * w.c * w.h * w.w;
    }
  }
  run_precision(state, net, state.range(2) != 0, flops);
}
BENCHMARK(BM_SegNetPrecision)
    ->Args({224, 224, 0})
    ->Args({224, 224, 1})
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
#endif

}  // namespace
}  // namespace vkslam
