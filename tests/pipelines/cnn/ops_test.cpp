// Each operator of the CNN runtime on the GPU against the CPU reference (double precision) on
// fresh random inputs and shapes, output buffers poisoned with NaN before the run, within the
// float32 error bound the reference derives for each element.
#include <gtest/gtest.h>

#include <array>
#include <random>

#include "cnn_check.hpp"
#include "support/random.hpp"
#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

using test::check_every_layer;
using test::one_layer;
using test::random_constant;
using test::random_values;

std::mt19937 fresh_rng() {
  return std::mt19937(vkslam::test::fresh_seed());
}

Activation random_activation(std::mt19937& rng) {
  return static_cast<Activation>(rng() % 5);
}

TEST(CnnOps, ConvolutionAnyGeometry) {
  std::mt19937 rng = fresh_rng();
  for (int trial = 0; trial < 9; ++trial) {
    std::uniform_int_distribution<int> k(1, 3), s(1, 2), pad(0, 2), size(5, 13);
    Layer conv;
    conv.kernel_h = k(rng) * 2 - 1;
    conv.kernel_w = k(rng);
    conv.stride_h = s(rng);
    conv.stride_w = s(rng);
    conv.dilation_h = s(rng);
    conv.dilation_w = s(rng);
    conv.pad_top = pad(rng), conv.pad_bottom = pad(rng);
    conv.pad_left = pad(rng), conv.pad_right = pad(rng);
    const int kind = trial % 3;  // dense, grouped, depthwise
    const int c_in = kind == 0 ? 1 + static_cast<int>(rng() % 7) : 2 * (1 + rng() % 3);
    conv.groups = kind == 0 ? 1 : (kind == 1 ? 2 : c_in);
    const int c_out = kind == 2 ? c_in : conv.groups * (1 + static_cast<int>(rng() % 11));
    conv.activation = random_activation(rng);
    const int h = size(rng) + conv.dilation_h * (conv.kernel_h - 1);
    const int w = size(rng) + conv.dilation_w * (conv.kernel_w - 1);
    std::vector<Tensor> constants = {
        random_constant("w", {c_out, c_in / conv.groups, conv.kernel_h, conv.kernel_w}, rng)};
    if (trial % 4 != 3) {
      constants.push_back(random_constant("b", {1, c_out, 1, 1}, rng));
    }
    RuntimeOptions options;
    options.conv_channel_tile = trial % 3 == 0 ? 16 : (trial % 2 ? 8 : 4);
    options.conv_pixel_tile = 1 + trial % 4;
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + std::to_string(c_in) + "->" +
                 std::to_string(c_out) + " g" + std::to_string(conv.groups) + " k" +
                 std::to_string(conv.kernel_h) + "x" + std::to_string(conv.kernel_w));
    check_every_layer(one_layer(conv, {{1, c_in, h, w}}, constants),
                      {random_values(std::int64_t(c_in) * h * w, rng)}, options);
  }
}

TEST(CnnOps, TransposedConvolutionWithOutputPadding) {
  std::mt19937 rng = fresh_rng();
  for (int trial = 0; trial < 6; ++trial) {
    Layer up;
    up.type = OpType::ConvTranspose;
    up.kernel_h = 2 + trial % 3;
    up.kernel_w = 1 + trial % 4;
    up.stride_h = 1 + trial % 3;
    up.stride_w = 2;
    up.dilation_h = 1 + trial % 2;
    up.pad_top = trial % 2, up.pad_bottom = 0, up.pad_left = 1, up.pad_right = trial % 2;
    up.output_padding_h = up.stride_h > 1 ? 1 : 0;
    up.output_padding_w = 1;
    up.groups = trial % 2 ? 2 : 1;
    up.activation = random_activation(rng);
    const int c_in = 2 * up.groups, c_out = 3 * up.groups, h = 5 + trial, w = 7;
    check_every_layer(
        one_layer(up, {{1, c_in, h, w}},
                  {random_constant("w", {c_in, c_out / up.groups, up.kernel_h, up.kernel_w}, rng),
                   random_constant("b", {1, c_out, 1, 1}, rng)}),
        {random_values(std::int64_t(c_in) * h * w, rng)});
  }
}

TEST(CnnOps, MaxPoolIndicesWithTiesAndUnpool) {
  std::mt19937 rng = fresh_rng();
  for (int trial = 0; trial < 6; ++trial) {
    Network net;
    net.name = "pool";
    const int c = 3, h = 7 + trial, w = 9 + 2 * trial;
    net.inputs = {net.add_tensor({"x", {1, c, h, w}, {}, false})};
    Layer pool;
    pool.type = OpType::MaxPool;
    pool.name = "pool";
    pool.kernel_h = 2 + trial % 2;
    pool.kernel_w = 2 + (trial / 2) % 2;
    pool.stride_h = trial % 3 == 0 ? pool.kernel_h : 1 + trial % 2;
    pool.stride_w = trial % 3 == 0 ? pool.kernel_w : 2;
    pool.pad_top = trial % 3 == 2 ? 1 : 0;
    pool.pad_left = pool.pad_top;
    pool.inputs = {net.inputs[0]};
    pool.outputs = {net.add_tensor({"values", {}, {}, false}),
                    net.add_tensor({"indices", {}, {}, false})};
    net.layers.push_back(pool);
    Layer unpool = pool;
    unpool.type = OpType::MaxUnpool;
    unpool.name = "unpool";
    unpool.inputs = pool.outputs;
    unpool.outputs = {net.add_tensor({"unpooled", {}, {}, false})};
    unpool.output_shape = Shape{1, c, h, w};
    // Overlapping windows share maxima; unpooling is defined for disjoint windows only.
    const bool disjoint = pool.stride_h >= pool.kernel_h && pool.stride_w >= pool.kernel_w;
    if (disjoint) {
      net.layers.push_back(unpool);
    }
    net.outputs = {disjoint ? unpool.outputs[0] : pool.outputs[0]};
    check_every_layer(net, {random_values(std::int64_t(c) * h * w, rng, /*ties=*/true)});
  }
}

TEST(CnnOps, AveragePools) {
  std::mt19937 rng = fresh_rng();
  for (int trial = 0; trial < 4; ++trial) {
    Layer pool;
    pool.type = OpType::AveragePool;
    pool.kernel_h = 3;
    pool.kernel_w = 2 + trial % 2;
    pool.stride_h = 1 + trial % 2;
    pool.stride_w = 2;
    pool.pad_top = pool.pad_bottom = 1;
    pool.pad_left = trial % 2;
    pool.count_include_pad = trial >= 2;
    check_every_layer(one_layer(pool, {{1, 4, 9, 11}}, {}), {random_values(4 * 9 * 11, rng)});
  }
  Layer global;
  global.type = OpType::GlobalAveragePool;
  check_every_layer(one_layer(global, {{1, 70, 13, 9}}, {}), {random_values(70 * 13 * 9, rng)});
}

TEST(CnnOps, ResizeModesAndCoordinates) {
  std::mt19937 rng = fresh_rng();
  for (ResizeMode mode : {ResizeMode::Nearest, ResizeMode::Bilinear}) {
    for (ResizeCoordinates coordinates :
         {ResizeCoordinates::HalfPixel, ResizeCoordinates::AlignCorners,
          ResizeCoordinates::Asymmetric}) {
      for (const auto& [h, w, oh, ow] :
           std::vector<std::array<int, 4>>{{5, 7, 10, 14}, {9, 6, 4, 13}, {1, 3, 3, 1}}) {
        Layer resize;
        resize.type = OpType::Resize;
        resize.resize_mode = mode;
        resize.resize_coordinates = coordinates;
        resize.output_shape = Shape{1, 2, oh, ow};
        check_every_layer(one_layer(resize, {{1, 2, h, w}}, {}), {random_values(2 * h * w, rng)});
      }
    }
  }
}

TEST(CnnOps, ConcatAddMulWithBroadcast) {
  std::mt19937 rng = fresh_rng();
  Layer concat;
  concat.type = OpType::Concat;
  check_every_layer(one_layer(concat, {{1, 2, 5, 3}, {1, 3, 5, 3}, {1, 1, 5, 3}}, {}),
                    {random_values(30, rng), random_values(45, rng), random_values(15, rng)});
  for (OpType type : {OpType::Add, OpType::Mul}) {
    Layer op;
    op.type = type;
    op.activation = random_activation(rng);
    check_every_layer(one_layer(op, {{1, 5, 7, 9}, {1, 5, 7, 9}}, {}),
                      {random_values(315, rng), random_values(315, rng)});
    check_every_layer(one_layer(op, {{1, 5, 7, 9}}, {random_constant("s", {1, 5, 1, 1}, rng)}),
                      {random_values(315, rng)});
    check_every_layer(one_layer(op, {{1, 5, 7, 9}, {1, 5, 1, 1}}, {}),
                      {random_values(315, rng), random_values(5, rng)});
  }
}

TEST(CnnOps, FullyConnectedArgMaxBatchNormActivations) {
  std::mt19937 rng = fresh_rng();
  Layer fc;
  fc.type = OpType::FullyConnected;
  fc.activation = Activation::Relu6;
  check_every_layer(one_layer(fc, {{1, 6, 5, 7}},
                              {random_constant("w", {13, 210, 1, 1}, rng),
                               random_constant("b", {1, 13, 1, 1}, rng)}),
                    {random_values(210, rng)});
  Layer argmax;
  argmax.type = OpType::ArgMax;
  check_every_layer(one_layer(argmax, {{1, 6, 9, 11}}, {}),
                    {random_values(6 * 99, rng, /*ties=*/true)});
  Layer bn;
  bn.type = OpType::BatchNorm;
  bn.activation = Activation::HardSwish;
  check_every_layer(one_layer(bn, {{1, 4, 6, 5}},
                              {random_constant("scale", {1, 4, 1, 1}, rng),
                               random_constant("bias", {1, 4, 1, 1}, rng),
                               random_constant("mean", {1, 4, 1, 1}, rng),
                               random_constant("var", {1, 4, 1, 1}, rng, 0.1f, 2.0f)}),
                    {random_values(120, rng)});
  for (Activation a :
       {Activation::Relu, Activation::Relu6, Activation::HardSwish, Activation::Sigmoid}) {
    Layer act;
    act.type = OpType::Activation;
    act.activation = a;
    std::vector<float> x = random_values(3 * 8 * 8, rng);
    for (float& v : x) {
      v *= 8;  // past ReLU6's and hard-swish's knees
    }
    check_every_layer(one_layer(act, {{1, 3, 8, 8}}, {}), {x});
  }
}

// More elements than 65535 workgroups of 64 cover along one axis: the grid wraps into rows.
TEST(CnnOps, LargeTensorsWrapTheGrid) {
  std::mt19937 rng = fresh_rng();
  Layer act;
  act.type = OpType::Activation;
  act.activation = Activation::Relu6;
  check_every_layer(one_layer(act, {{1, 17, 512, 512}}, {}), {random_values(17 * 512 * 512, rng)});
}

TEST(CnnOps, WrongInputSizeIsAnError) {
  Layer act;
  act.type = OpType::Activation;
  act.activation = Activation::Relu;
  NetworkRuntime runtime(vkslam::test::context(), one_layer(act, {{1, 2, 3, 3}}, {}));
  const std::vector<float> wrong(5, 0.0f);
  EXPECT_THROW(runtime.set_input(0, wrong), Error);
}

}  // namespace
}  // namespace vkslam::cnn
