// The CNN runtime on the current Vulkan device.
//
// BM_CnnConv/<channel tile>/<pixel tile>: one SegNet-like convolution (3x3, padding 1, 128 -> 128
// channels at 90x120, conv3 of SegNet at 360x480 has 256 at that size) with the register tile
// given, as the seed's mode 00. Counter gflops: 2 x multiply-adds / GPU time (timestamps).
//
// BM_SegNet/<height>/<width>/<fused>: SegNet (random weights, 21 classes) on one random image,
// the seed's fused mode schedule (1) or layer by layer (0). Counters: gpu_ms (timestamps, the
// sum over the graph's nodes), wall_ms (upload, run, download of the logits), gflops (the
// convolutions' 2 x multiply-adds over gpu_ms), activation_mb (the ping-pong buffers and kept
// indices), weight_mb.
// Run:
//   build/bin/vkslam_bench --benchmark_filter=Cnn
//   build/bin/vkslam_bench --benchmark_filter=SegNet
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>
#include <vector>

#include "peer_timing.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "pipelines/cnn/segnet.hpp"
#include "vk/context.hpp"

namespace vkslam {
namespace {

vk::Context& cnn_context() {
  static vk::Context context;
  return context;
}

std::vector<float> random_image(std::int64_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-1, 1);
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) {
    x = value(rng);
  }
  return v;
}

cnn::Network one_conv(int channels, int h, int w) {
  std::mt19937 rng(3);
  std::normal_distribution<float> he(0.0f, 0.04f);
  cnn::Network net;
  net.name = "conv";
  net.inputs = {net.add_tensor({"x", {1, channels, h, w}, {}, false})};
  cnn::Tensor weight{"w", {channels, channels, 3, 3}, {}, true};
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

void BM_CnnConv(benchmark::State& state) {
  cnn::RuntimeOptions options;
  options.conv_channel_tile = static_cast<int>(state.range(0));
  options.conv_pixel_tile = static_cast<int>(state.range(1));
  const int channels = 128, h = 90, w = 120;
  cnn::NetworkRuntime runtime(cnn_context(), one_conv(channels, h, w), options);
  runtime.set_input(0, random_image(std::int64_t{channels} * h * w));
  runtime.run();  // warm-up
  double gpu_ms = 0;
  for (auto _ : state) {
    runtime.run();
    gpu_ms += runtime.graph().last_run_ms();
  }
  gpu_ms /= static_cast<double>(state.iterations());
  state.counters["gpu_ms"] = gpu_ms;
  state.counters["gflops"] = runtime.steps()[0].flops / (gpu_ms * 1e6);
}
BENCHMARK(BM_CnnConv)
    ->ArgsProduct({{4, 8, 16, 32}, {1, 2, 4, 8, 16}})
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_SegNet(benchmark::State& state) {
  cnn::SegNetOptions segnet;
  segnet.height = static_cast<int>(state.range(0));
  segnet.width = static_cast<int>(state.range(1));
  cnn::RuntimeOptions options;
  options.schedule = state.range(2) ? cnn::Schedule::Fused : cnn::Schedule::LayerByLayer;
  cnn::NetworkRuntime runtime(cnn_context(), cnn::build_segnet(segnet), options);
  const std::vector<float> image = random_image(3LL * segnet.height * segnet.width);
  runtime.set_input(0, image);
  runtime.run();  // warm-up
  double gpu_ms = 0, wall_ms = 0;
  for (auto _ : state) {
    const auto start = bench::Clock::now();
    runtime.set_input(0, image);
    runtime.run();
    benchmark::DoNotOptimize(runtime.read_output());
    wall_ms += bench::ms_since(start);
    gpu_ms += runtime.graph().last_run_ms();
  }
  const auto n = static_cast<double>(state.iterations());
  double flops = 0;
  for (const cnn::Step& step : runtime.steps()) {
    flops += step.flops;
  }
  state.counters["gpu_ms"] = gpu_ms / n;
  state.counters["wall_ms"] = wall_ms / n;
  state.counters["gflops"] = flops / (gpu_ms / n * 1e6);
  state.counters["activation_mb"] = static_cast<double>(runtime.activation_bytes()) / 1e6;
  state.counters["weight_mb"] = static_cast<double>(runtime.weight_bytes()) / 1e6;
  state.SetLabel(cnn::schedule_name(options.schedule));
}
BENCHMARK(BM_SegNet)
    ->Args({224, 224, 1})
    ->Args({224, 224, 0})
    ->Args({360, 480, 1})
    ->Args({360, 480, 0})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace vkslam
