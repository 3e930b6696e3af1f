// SegNet and the DS-SLAM seed's configurable pipeline: the fused schedule (one dispatch per
// convolution, in the seed's modes) against the layer-by-layer one bit for bit, the latter
// against the CPU reference layer by layer, and the mode sequence the runtime derives from the
// network against the seed's.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "cnn_check.hpp"
#include "pipelines/cnn/segnet.hpp"
#include "support/random.hpp"
#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

using test::random_values;

SegNetOptions small_segnet() {
  SegNetOptions options;
  options.height = 36;  // 36 -> 18 -> 9 -> 4 -> 2 -> 1: floor pooling drops rows on the way
  options.width = 44;   // 44 -> 22 -> 11 -> 5 -> 2 -> 1
  options.classes = 5;
  options.channel_divisor = 16;
  options.seed = vkslam::test::fresh_seed();
  return options;
}

// A smaller register tile than the default: lavapipe compiles the fused kernels of the default
// 16 x 4 tile slowly, and the schedules' agreement does not depend on the tile (each output is
// the same chain of operations whatever the tile; EachFusedModeMatchesLayerByLayer and
// CnnOps.ConvolutionAnyGeometry cover the tiles).
RuntimeOptions quick_tile(Schedule schedule) {
  RuntimeOptions options;
  options.schedule = schedule;
  options.conv_channel_tile = 8;
  options.conv_pixel_tile = 2;
  return options;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(CnnSegNet, RuntimeFindsTheSeedsModeSequence) {
  const Network net = build_segnet(small_segnet());
  int convs = 0, pools = 0, unpools = 0;
  for (const Layer& l : net.layers) {
    convs += l.type == OpType::Conv;
    pools += l.type == OpType::MaxPool;
    unpools += l.type == OpType::MaxUnpool;
  }
  EXPECT_EQ(convs, 26);
  EXPECT_EQ(pools, 5);
  EXPECT_EQ(unpools, 5);
  EXPECT_EQ(net.tensors[net.outputs[0]].shape, (Shape{1, 5, 36, 44}));
  NetworkRuntime fused(vkslam::test::context(), net, quick_tile(Schedule::Fused));
  EXPECT_EQ(fused.mode_sequence(), kSegNetModes);
  EXPECT_EQ(fused.steps().size(), 26u);  // one dispatch per convolution
  // Five 2x2 poolings' worth of activations, in two ping-pong buffers plus the four index sets
  // the decoder reads later.
  EXPECT_EQ(fused.activation_buffers(), 2 + 4);
  NetworkRuntime unfused(vkslam::test::context(), net, quick_tile(Schedule::LayerByLayer));
  EXPECT_EQ(unfused.mode_sequence(), kSegNetModes);
  EXPECT_EQ(unfused.steps().size(), 36u);
}

TEST(CnnSegNet, FusedAndLayerByLayerGiveIdenticalBits) {
  const SegNetOptions options = small_segnet();
  const Network net = build_segnet(options);
  std::mt19937 rng(options.seed);
  const std::vector<float> image = random_values(3 * 36 * 44, rng);
  NetworkRuntime fused(vkslam::test::context(), net, quick_tile(Schedule::Fused));
  NetworkRuntime unfused(vkslam::test::context(), net, quick_tile(Schedule::LayerByLayer));
  const auto a = test::run_gpu(fused, {image});
  const auto b = test::run_gpu(unfused, {image});
  const int out = net.outputs[0];
  ASSERT_EQ(a.tensors[out].size(), std::size_t{5 * 36 * 44});
  EXPECT_TRUE(same_bits(a.tensors[out], b.tensors[out]));
  // Replaying gives the same bits again.
  fused.run();
  EXPECT_TRUE(same_bits(fused.read_output(), a.tensors[out]));
}

TEST(CnnSegNet, EveryLayerMatchesTheCpuReference) {
  const SegNetOptions options = small_segnet();
  std::mt19937 rng(options.seed);
  test::check_every_layer(build_segnet(options), {random_values(3 * 36 * 44, rng)},
                          quick_tile(Schedule::LayerByLayer));
}

TEST(CnnSegNet, BadModeSequencesAreErrors) {
  SegNetOptions options = small_segnet();
  options.modes = "00-01";
  EXPECT_THROW(build_segnet(options), Error);
  options.modes = std::string(kSegNetModes).replace(3, 2, "02");
  EXPECT_THROW(build_segnet(options), Error);
  options.modes = std::string(kSegNetModes).replace(3, 2, "00");  // a pooling fewer
  EXPECT_THROW(build_segnet(options), Error);
  options = small_segnet();
  options.height = 20;
  EXPECT_THROW(build_segnet(options), Error);
}

// Each fused mode on its own, on odd sizes and channel counts that leave partial tiles, pooling
// windows of 2 and 3 and uncovered rows: fused against layer by layer, bit for bit.
TEST(CnnSegNet, EachFusedModeMatchesLayerByLayer) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 4; ++trial) {
    const int k = 2 + trial % 2, c_in = 3 + trial, c_out = 5 + 3 * trial;
    const int h = 11 + trial, w = 13 + 2 * trial;
    Network net;
    net.name = "modes";
    int x = net.add_tensor({"x", {1, c_in, h, w}, {}, false});
    net.inputs = {x};
    const auto conv = [&](int input, int c0, int c1, const std::string& name) {
      Layer l;
      l.type = OpType::Conv;
      l.name = name;
      l.kernel_h = l.kernel_w = 3;
      l.pad_top = l.pad_left = l.pad_bottom = l.pad_right = 1;
      l.activation = Activation::Relu;
      l.inputs = {input, net.add_tensor(test::random_constant(name + ".w", {c1, c0, 3, 3}, rng)),
                  net.add_tensor(test::random_constant(name + ".b", {1, c1, 1, 1}, rng))};
      l.outputs = {net.add_tensor({name, {}, {}, false})};
      net.layers.push_back(l);
      return l.outputs[0];
    };
    const auto pool = [&](int input, const std::string& name) {
      Layer l;
      l.type = OpType::MaxPool;
      l.name = name;
      l.kernel_h = l.kernel_w = l.stride_h = l.stride_w = k;
      l.inputs = {input};
      l.outputs = {net.add_tensor({name, {}, {}, false}),
                   net.add_tensor({name + ".indices", {}, {}, false})};
      net.layers.push_back(l);
      return l.outputs;
    };
    const auto unpool = [&](int input, int indices, Shape shape, const std::string& name) {
      Layer l;
      l.type = OpType::MaxUnpool;
      l.name = name;
      l.kernel_h = l.kernel_w = l.stride_h = l.stride_w = k;
      l.inputs = {input, indices};
      l.output_shape = shape;
      l.outputs = {net.add_tensor({name, {}, {}, false})};
      net.layers.push_back(l);
      return l.outputs[0];
    };
    const int a = conv(x, c_in, c_out, "a");  // 01
    const auto p = pool(a, "p");
    const int b = conv(p[0], c_out, c_out, "b");  // 11
    const auto q = pool(b, "q");
    const int bu = unpool(q[0], q[1], {1, c_out, h / k, w / k}, "qu");
    const int c = conv(bu, c_out, c_out, "c");  // 10
    const int cu = unpool(c, p[1], {1, c_out, h, w}, "pu");
    net.outputs = {conv(cu, c_out, 2, "d")};  // 00
    infer_shapes(net);
    RuntimeOptions fused_options;
    fused_options.conv_pixel_tile = 1 + trial % 4;
    NetworkRuntime fused(vkslam::test::context(), net, fused_options);
    ASSERT_EQ(fused.mode_sequence(), "01-11-10-00");
    RuntimeOptions unfused_options = fused_options;
    unfused_options.schedule = Schedule::LayerByLayer;
    NetworkRuntime unfused(vkslam::test::context(), net, unfused_options);
    const std::vector<float> input = random_values(std::int64_t(c_in) * h * w, rng);
    const auto fa = test::run_gpu(fused, {input});
    const auto ua = test::run_gpu(unfused, {input});
    EXPECT_TRUE(same_bits(fa.tensors[net.outputs[0]], ua.tensors[net.outputs[0]]))
        << "trial " << trial;
    if (trial == 0) {
      test::check_every_layer(net, {input});
    }
  }
}

}  // namespace
}  // namespace vkslam::cnn
