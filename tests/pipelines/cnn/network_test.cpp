// The network description: shape inference against the ONNX size formulas written out by hand,
// its one-line errors, and the conv+BN fold against convolution followed by batch norm computed
// directly in double precision.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pipelines/cnn/network.hpp"
#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

Tensor random_constant(const std::string& name, Shape shape, std::mt19937& rng, float lo = -1,
                       float hi = 1) {
  std::uniform_real_distribution<float> value(lo, hi);
  Tensor t{name, shape, {}, true};
  t.data.resize(static_cast<std::size_t>(shape.elements()));
  for (float& v : t.data)
    v = value(rng);
  return t;
}

Network one_layer(Layer layer, Shape input, const std::vector<Tensor>& constants) {
  Network net;
  net.name = "test.onnx";
  net.inputs = {net.add_tensor({"x", input, {}, false})};
  layer.inputs.insert(layer.inputs.begin(), net.inputs[0]);
  for (const Tensor& c : constants)
    layer.inputs.push_back(net.add_tensor(c));
  net.outputs = {net.add_tensor({"y", {}, {}, false})};
  layer.outputs = {net.outputs[0]};
  if (layer.name.empty())
    layer.name = "layer";
  net.layers.push_back(layer);
  return net;
}

TEST(CnnNetwork, ConvolutionShapesFollowTheOnnxFormula) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    std::uniform_int_distribution<int> small(1, 3), pad(0, 2), size(14, 24);
    Layer conv;
    conv.kernel_h = small(rng) * 2 - 1;
    conv.kernel_w = small(rng);
    conv.stride_h = small(rng);
    conv.stride_w = small(rng);
    conv.dilation_h = small(rng);
    conv.dilation_w = small(rng);
    conv.pad_top = pad(rng), conv.pad_bottom = pad(rng);
    conv.pad_left = pad(rng), conv.pad_right = pad(rng);
    conv.groups = small(rng);
    const int c_in = conv.groups * small(rng), c_out = conv.groups * small(rng);
    const int h = size(rng), w = size(rng);
    Network net = one_layer(
        conv, {1, c_in, h, w},
        {random_constant("w", {c_out, c_in / conv.groups, conv.kernel_h, conv.kernel_w}, rng),
         random_constant("b", {1, c_out, 1, 1}, rng)});
    infer_shapes(net);
    const int expect_h = static_cast<int>(std::floor((h + conv.pad_top + conv.pad_bottom -
                                                      conv.dilation_h * (conv.kernel_h - 1) - 1) /
                                                     static_cast<double>(conv.stride_h)) +
                                          1);
    const int expect_w = static_cast<int>(std::floor((w + conv.pad_left + conv.pad_right -
                                                      conv.dilation_w * (conv.kernel_w - 1) - 1) /
                                                     static_cast<double>(conv.stride_w)) +
                                          1);
    EXPECT_EQ(net.tensors[net.outputs[0]].shape, (Shape{1, c_out, expect_h, expect_w}));
  }
}

TEST(CnnNetwork, TransposedConvolutionAndPoolingShapes) {
  std::mt19937 rng(2);
  Layer up;
  up.type = OpType::ConvTranspose;
  up.kernel_h = up.kernel_w = 3;
  up.stride_h = up.stride_w = 2;
  up.pad_top = up.pad_left = up.pad_bottom = up.pad_right = 1;
  up.output_padding_h = up.output_padding_w = 1;
  up.groups = 2;
  Network net = one_layer(up, {1, 4, 5, 7}, {random_constant("w", {4, 3, 3, 3}, rng)});
  infer_shapes(net);
  // (in - 1) * 2 - 2 + 2 + 1 + 1 = 2 in; channels 3 per group times 2 groups.
  EXPECT_EQ(net.tensors[net.outputs[0]].shape, (Shape{1, 6, 10, 14}));

  Layer pool;
  pool.type = OpType::MaxPool;
  pool.kernel_h = pool.kernel_w = 2;
  pool.stride_h = pool.stride_w = 2;
  Network pooled = one_layer(pool, {1, 3, 9, 8}, {});
  pooled.outputs.push_back(pooled.add_tensor({"indices", {}, {}, false}));
  pooled.layers[0].outputs.push_back(pooled.outputs[1]);
  infer_shapes(pooled);
  EXPECT_EQ(pooled.tensors[pooled.outputs[0]].shape, (Shape{1, 3, 4, 4}));
  EXPECT_EQ(pooled.tensors[pooled.outputs[1]].shape, (Shape{1, 3, 4, 4}));
}

TEST(CnnNetwork, ErrorsNameTheLayerAndWhatIsWrong) {
  std::mt19937 rng(3);
  Layer conv;
  conv.name = "encoder/conv1";
  conv.kernel_h = conv.kernel_w = 3;
  Network wrong_weight = one_layer(conv, {1, 3, 8, 8}, {random_constant("w", {4, 2, 3, 3}, rng)});
  try {
    infer_shapes(wrong_weight);
    FAIL() << "a weight with 2 input channels for a 3-channel input was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "test.onnx: layer 'encoder/conv1' (Conv): weight 'w' is 4x2x3x3, expected "
                 "4x3x3x3");
  }
  Layer big = conv;
  big.kernel_h = big.kernel_w = 11;
  Network too_big = one_layer(big, {1, 3, 8, 8}, {random_constant("w", {4, 3, 11, 11}, rng)});
  EXPECT_THROW(infer_shapes(too_big), Error);

  Layer add;
  add.type = OpType::Add;
  Network mismatch = one_layer(add, {1, 4, 6, 6}, {random_constant("b", {1, 4, 3, 6}, rng)});
  EXPECT_THROW(infer_shapes(mismatch), Error);
  Network broadcast = one_layer(add, {1, 4, 6, 6}, {random_constant("b", {1, 4, 1, 1}, rng)});
  EXPECT_NO_THROW(infer_shapes(broadcast));
}

// Direct double-precision convolution (groups, stride, padding, dilation) for the fold test.
std::vector<double> convolve(const Network& net, const Layer& conv, const std::vector<double>& x,
                             Shape in) {
  const Tensor& w = net.tensors[conv.inputs[1]];
  const int c_out = w.shape.n, c_per_group = in.c / conv.groups;
  const int h_out =
      (in.h + conv.pad_top + conv.pad_bottom - (conv.kernel_h - 1) - 1) / conv.stride_h + 1;
  const int w_out =
      (in.w + conv.pad_left + conv.pad_right - (conv.kernel_w - 1) - 1) / conv.stride_w + 1;
  std::vector<double> y(static_cast<std::size_t>(c_out) * h_out * w_out);
  for (int o = 0; o < c_out; ++o) {
    const int g = o / (c_out / conv.groups);
    for (int r = 0; r < h_out; ++r)
      for (int c = 0; c < w_out; ++c) {
        double sum = conv.inputs.size() > 2 ? net.tensors[conv.inputs[2]].data[o] : 0.0;
        for (int i = 0; i < c_per_group; ++i)
          for (int ky = 0; ky < conv.kernel_h; ++ky)
            for (int kx = 0; kx < conv.kernel_w; ++kx) {
              const int yy = r * conv.stride_h - conv.pad_top + ky;
              const int xx = c * conv.stride_w - conv.pad_left + kx;
              if (yy < 0 || yy >= in.h || xx < 0 || xx >= in.w)
                continue;
              sum += w.data[((o * c_per_group + i) * conv.kernel_h + ky) * conv.kernel_w + kx] *
                     x[(static_cast<std::size_t>(g * c_per_group + i) * in.h + yy) * in.w + xx];
            }
        y[(static_cast<std::size_t>(o) * h_out + r) * w_out + c] = sum;
      }
  }
  return y;
}

TEST(CnnNetwork, FoldedBatchNormEqualsConvolutionThenBatchNorm) {
  std::mt19937 rng(4);
  for (bool with_bias : {false, true}) {
    const Shape in{1, 4, 7, 6};
    Network net;
    net.name = "fold";
    net.inputs = {net.add_tensor({"x", in, {}, false})};
    Layer conv;
    conv.name = "conv";
    conv.kernel_h = conv.kernel_w = 3;
    conv.pad_top = conv.pad_left = conv.pad_bottom = conv.pad_right = 1;
    conv.groups = 2;
    conv.inputs = {net.inputs[0], net.add_tensor(random_constant("w", {6, 2, 3, 3}, rng))};
    if (with_bias)
      conv.inputs.push_back(net.add_tensor(random_constant("b", {1, 6, 1, 1}, rng)));
    const int mid = net.add_tensor({"mid", {}, {}, false});
    conv.outputs = {mid};
    Layer bn;
    bn.type = OpType::BatchNorm;
    bn.name = "bn";
    bn.epsilon = 1e-3f;
    bn.activation = Activation::Relu;
    bn.inputs = {mid, net.add_tensor(random_constant("scale", {1, 6, 1, 1}, rng)),
                 net.add_tensor(random_constant("shift", {1, 6, 1, 1}, rng)),
                 net.add_tensor(random_constant("mean", {1, 6, 1, 1}, rng)),
                 net.add_tensor(random_constant("var", {1, 6, 1, 1}, rng, 0.1f, 2.0f))};
    net.outputs = {net.add_tensor({"y", {}, {}, false})};
    bn.outputs = net.outputs;
    net.layers = {conv, bn};
    infer_shapes(net);

    std::uniform_real_distribution<double> value(-1, 1);
    std::vector<double> x(static_cast<std::size_t>(in.elements()));
    for (double& v : x)
      v = value(rng);
    std::vector<double> expected = convolve(net, conv, x, in);
    const int plane = 7 * 6;
    for (std::size_t k = 0; k < expected.size(); ++k) {
      const int o = static_cast<int>(k) / plane;
      auto at = [&](int input) { return double{net.tensors[bn.inputs[input]].data[o]}; };
      const double normalised =
          at(1) * (expected[k] - at(3)) / std::sqrt(at(4) + bn.epsilon) + at(2);
      expected[k] = std::max(normalised, 0.0);
    }

    fold_batch_norm(net);
    ASSERT_EQ(net.layers.size(), 1u);
    const Layer& folded = net.layers[0];
    EXPECT_EQ(folded.activation, Activation::Relu);
    EXPECT_EQ(folded.outputs[0], net.outputs[0]);
    ASSERT_EQ(folded.inputs.size(), 3u);
    infer_shapes(net);
    std::vector<double> got = convolve(net, folded, x, in);
    for (std::size_t k = 0; k < got.size(); ++k)
      EXPECT_NEAR(std::max(got[k], 0.0), expected[k], 1e-5 * (1 + std::abs(expected[k])))
          << "element " << k;
  }
}

TEST(CnnNetwork, BatchNormAfterAnActivatedConvolutionIsNotFolded) {
  std::mt19937 rng(5);
  Network net;
  net.name = "keep";
  net.inputs = {net.add_tensor({"x", {1, 2, 4, 4}, {}, false})};
  Layer conv;
  conv.activation = Activation::Relu;
  conv.inputs = {net.inputs[0], net.add_tensor(random_constant("w", {2, 2, 1, 1}, rng))};
  const int mid = net.add_tensor({"mid", {}, {}, false});
  conv.outputs = {mid};
  Layer bn;
  bn.type = OpType::BatchNorm;
  bn.inputs = {mid};
  for (int i = 0; i < 4; ++i)
    bn.inputs.push_back(net.add_tensor(random_constant("p", {1, 2, 1, 1}, rng, 0.5f, 1.0f)));
  net.outputs = {net.add_tensor({"y", {}, {}, false})};
  bn.outputs = net.outputs;
  net.layers = {conv, bn};
  fold_batch_norm(net);
  EXPECT_EQ(net.layers.size(), 2u);
}

}  // namespace
}  // namespace vkslam::cnn
