#pragma once
// Small networks for the int8 tests, built in code with random weights.
#include <random>
#include <string>

#include "cnn_check.hpp"
#include "pipelines/cnn/network.hpp"

namespace vkslam::cnn::test_networks {

class Builder {
 public:
  Builder(std::string name, Shape input, std::mt19937& rng) : rng_(rng) {
    net_.name = std::move(name);
    net_.inputs = {net_.add_tensor({"x", input, {}, false})};
  }
  int input() const { return net_.inputs[0]; }
  int conv(int x, int c_in, int c_out, int k, Activation act, bool batch_norm = false,
           int groups = 1) {
    Layer l;
    l.type = OpType::Conv;
    l.name = "conv" + std::to_string(++count_);
    l.kernel_h = l.kernel_w = k;
    l.pad_top = l.pad_left = l.pad_bottom = l.pad_right = k / 2;
    l.groups = groups;
    l.activation = batch_norm ? Activation::None : act;
    const float range = 1.5f / std::sqrt(static_cast<float>(c_in / groups * k * k));
    l.inputs = {x, constant(l.name + ".w", {c_out, c_in / groups, k, k}, -range, range),
                constant(l.name + ".b", {1, c_out, 1, 1}, -0.2f, 0.2f)};
    const int y = push(l);
    if (!batch_norm) {
      return y;
    }
    Layer bn;
    bn.type = OpType::BatchNorm;
    bn.name = l.name + ".bn";
    bn.activation = act;
    bn.inputs = {y, constant(bn.name + ".scale", {1, c_out, 1, 1}, 0.5f, 1.5f),
                 constant(bn.name + ".bias", {1, c_out, 1, 1}, -0.3f, 0.3f),
                 constant(bn.name + ".mean", {1, c_out, 1, 1}, -0.3f, 0.3f),
                 constant(bn.name + ".var", {1, c_out, 1, 1}, 0.5f, 2.0f)};
    return push(bn);
  }
  // MaxPool; returns {values, indices} (indices -1 when not asked for).
  std::pair<int, int> max_pool(int x, int k, int s, int pad, bool indices) {
    Layer l;
    l.type = OpType::MaxPool;
    l.name = "pool" + std::to_string(++count_);
    l.kernel_h = l.kernel_w = k;
    l.stride_h = l.stride_w = s;
    l.pad_top = l.pad_left = l.pad_bottom = l.pad_right = pad;
    l.inputs = {x};
    l.outputs = {tensor(l.name)};
    if (indices) {
      l.outputs.push_back(tensor(l.name + ".indices"));
    }
    net_.layers.push_back(l);
    return {l.outputs[0], indices ? l.outputs[1] : -1};
  }
  int unpool(int x, int indices, int k, int s, int pad, Shape out) {
    Layer l;
    l.type = OpType::MaxUnpool;
    l.name = "unpool" + std::to_string(++count_);
    l.kernel_h = l.kernel_w = k;
    l.stride_h = l.stride_w = s;
    l.pad_top = l.pad_left = l.pad_bottom = l.pad_right = pad;
    l.output_shape = out;
    l.inputs = {x, indices};
    return push(l);
  }
  int op(OpType type, std::vector<int> inputs, Activation act = Activation::None) {
    Layer l;
    l.type = type;
    l.name = std::string(op_name(type)) + std::to_string(++count_);
    l.activation = act;
    l.inputs = std::move(inputs);
    return push(l);
  }
  int layer(Layer l, std::vector<int> inputs) {
    l.name = std::string(op_name(l.type)) + std::to_string(++count_);
    l.inputs = std::move(inputs);
    return push(l);
  }
  int constant(const std::string& name, Shape shape, float lo, float hi) {
    return net_.add_tensor(test::random_constant(name, shape, rng_, lo, hi));
  }
  Network finish(std::vector<int> outputs) {
    net_.outputs = std::move(outputs);
    infer_shapes(net_);
    return net_;
  }

 private:
  int tensor(const std::string& name) { return net_.add_tensor({name, {}, {}, false}); }
  int push(Layer l) {
    l.outputs = {tensor(l.name + ".out")};
    net_.layers.push_back(l);
    return l.outputs[0];
  }
  Network net_;
  std::mt19937& rng_;
  int count_ = 0;
};

// SegNet in miniature: the encoder-decoder with 2x2 pooling indices carried to the decoder, in
// the seed's modes 00-01-01-11-10-10-00, then ArgMax.
inline Network small_segnet(int width, int classes, int h, int w, std::mt19937& rng) {
  Builder b("small_segnet", {1, 3, h, w}, rng);
  const int c1 = b.conv(b.input(), 3, width, 3, Activation::Relu, true);
  const int c2 = b.conv(c1, width, width, 3, Activation::Relu, true);
  const auto [p1, i1] = b.max_pool(c2, 2, 2, 0, true);
  const int c3 = b.conv(p1, width, 2 * width, 3, Activation::Relu, true);
  const auto [p2, i2] = b.max_pool(c3, 2, 2, 0, true);
  const int c4 = b.conv(p2, 2 * width, 2 * width, 3, Activation::Relu, true);
  const auto [p3, i3] = b.max_pool(c4, 2, 2, 0, true);
  const int u3 = b.unpool(p3, i3, 2, 2, 0, {1, 2 * width, h / 4, w / 4});
  const int c5 = b.conv(u3, 2 * width, 2 * width, 3, Activation::Relu, true);
  const int u2 = b.unpool(c5, i2, 2, 2, 0, {1, 2 * width, h / 2, w / 2});
  const int c6 = b.conv(u2, 2 * width, width, 3, Activation::Relu, true);
  const int u1 = b.unpool(c6, i1, 2, 2, 0, {1, width, h, w});
  const int c7 = b.conv(u1, width, classes, 3, Activation::None);
  return b.finish({b.op(OpType::ArgMax, {c7})});
}
inline std::string small_segnet_modes() {
  return "00-01-01-11-10-10-00";
}

inline Network transposed(std::mt19937& rng) {
  Builder b("transposed", {1, 4, 5, 6}, rng);
  Layer l;
  l.type = OpType::ConvTranspose;
  l.kernel_h = l.kernel_w = 3;
  l.stride_h = l.stride_w = 2;
  l.pad_top = l.pad_left = l.pad_bottom = l.pad_right = 1;
  l.output_padding_h = l.output_padding_w = 1;
  l.groups = 2;
  l.activation = Activation::Relu;
  const int y = b.layer(l, {b.input(), b.constant("w", {4, 3, 3, 3}, -0.5f, 0.5f),
                            b.constant("b", {1, 6, 1, 1}, -0.2f, 0.2f)});
  return b.finish({y});
}

inline Network fully_connected(std::mt19937& rng) {
  Builder b("fully_connected", {1, 3, 4, 5}, rng);
  Layer l;
  l.type = OpType::FullyConnected;
  l.activation = Activation::Relu;
  const int y = b.layer(l, {b.input(), b.constant("w", {7, 60, 1, 1}, -0.2f, 0.2f),
                            b.constant("b", {1, 7, 1, 1}, -0.2f, 0.2f)});
  return b.finish({y});
}

// Add (relu), global average pool, Mul with channel broadcast, Concat, average pools with and
// without the padding counted, and two resizes.
inline Network mixed_ops(std::mt19937& rng, ResizeMode mode) {
  Builder b(mode == ResizeMode::Nearest ? "mixed_nearest" : "mixed_bilinear", {1, 6, 9, 10}, rng);
  const int a = b.conv(b.input(), 6, 8, 3, Activation::Relu);
  const int c = b.conv(b.input(), 6, 8, 1, Activation::None);
  const int sum = b.op(OpType::Add, {a, c}, Activation::Relu);
  const int gap = b.op(OpType::GlobalAveragePool, {sum});
  const int product = b.op(OpType::Mul, {sum, gap});
  const int cat = b.op(OpType::Concat, {product, c});
  Layer avg;
  avg.type = OpType::AveragePool;
  avg.kernel_h = avg.kernel_w = 3;
  avg.stride_h = avg.stride_w = 2;
  avg.pad_top = avg.pad_left = avg.pad_bottom = avg.pad_right = 1;
  const int pooled = b.layer(avg, {cat});
  avg.count_include_pad = true;
  avg.stride_h = avg.stride_w = 1;
  const int pooled_pad = b.layer(avg, {cat});
  Layer resize;
  resize.type = OpType::Resize;
  resize.resize_mode = mode;
  resize.resize_coordinates = ResizeCoordinates::HalfPixel;
  resize.output_shape = Shape{1, 16, 11, 7};
  const int r1 = b.layer(resize, {pooled});
  resize.resize_coordinates = ResizeCoordinates::AlignCorners;
  resize.output_shape = Shape{1, 16, 5, 13};
  const int r2 = b.layer(resize, {pooled});
  resize.resize_coordinates = ResizeCoordinates::Asymmetric;
  resize.output_shape = Shape{1, 16, 10, 20};
  const int r3 = b.layer(resize, {pooled});
  const int d = b.op(OpType::Add, {r3, b.op(OpType::GlobalAveragePool, {r3})}, Activation::Relu6);
  return b.finish({r1, r2, d, pooled_pad});
}

inline Network activations(std::mt19937& rng) {
  Builder b("activations", {1, 4, 5, 9}, rng);
  const int s = b.conv(b.input(), 4, 4, 3, Activation::Sigmoid);
  const int h = b.conv(b.input(), 4, 4, 1, Activation::HardSwish);
  Layer act;
  act.type = OpType::Activation;
  act.activation = Activation::HardSwish;
  const int a1 = b.layer(act, {b.input()});
  act.activation = Activation::Relu6;
  const int a2 = b.layer(act, {a1});
  act.activation = Activation::Sigmoid;
  const int a3 = b.layer(act, {b.input()});
  return b.finish({s, h, a2, a3});
}

inline Network pooling(std::mt19937& rng) {
  Builder b("pooling", {1, 5, 11, 13}, rng);
  const auto [p, i] = b.max_pool(b.input(), 3, 2, 1, true);
  const int u = b.unpool(p, i, 3, 2, 1, {1, 5, 11, 13});
  const auto [p2, unused] = b.max_pool(b.input(), 2, 2, 0, false);
  (void)unused;
  return b.finish({u, p2, b.op(OpType::ArgMax, {u}), i});
}

}  // namespace vkslam::cnn::test_networks
