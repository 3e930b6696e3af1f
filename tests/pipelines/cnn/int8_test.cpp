// The 8-bit dynamic fixed point path: the quantization rules (eq. 1-2, filter groups, biases,
// calibration, saved fraction lengths); the CPU int8 reference against the double-precision fp32
// reference run on the dequantized values and rounded to the output's fraction length; the GPU
// int8 kernels against the CPU int8 reference bit for bit (fresh random inputs, every buffer
// poisoned first), unfused and in the seed's fused modes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>

#include "cnn_check.hpp"
#include "int8_networks.hpp"
#include "pipelines/cnn/quantization.hpp"
#include "pipelines/cnn/reference.hpp"
#include "pipelines/cnn/reference_int8.hpp"
#include "pipelines/cnn/runtime_int8.hpp"
#include "pipelines/cnn/segnet.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::cnn {
namespace {

using test::one_layer;
using test::random_constant;
using test::random_values;

std::vector<std::vector<float>> random_inputs(const Network& network, std::mt19937& rng,
                                              float scale = 1.0f) {
  Network shaped = network;
  infer_shapes(shaped);
  std::vector<std::vector<float>> inputs;
  for (int t : shaped.inputs) {
    auto v = random_values(shaped.tensors[t].shape.elements(), rng);
    for (float& x : v) {
      x *= scale;
    }
    inputs.push_back(std::move(v));
  }
  return inputs;
}

QuantizedNetwork calibrated(const Network& network, std::mt19937& rng, int images = 2) {
  std::vector<std::vector<std::vector<float>>> calibration;
  calibration.reserve(images);
  for (int i = 0; i < images; ++i) {
    calibration.push_back(random_inputs(network, rng));
  }
  return calibrate(network, calibration, cpu_fp32_forward());
}

// The GPU int8 run of `q` (buffers poisoned) against the CPU int8 reference: every tensor in
// memory and every output, exactly.
void expect_gpu_equals_cpu(Int8Runtime& runtime, const std::vector<std::vector<float>>& inputs,
                           const std::string& what) {
  const QuantizedNetwork& q = runtime.network();
  runtime.poison();
  const auto outputs = runtime.run(inputs);
  const Int8Values want = reference_int8(q, inputs);
  int compared = 0;
  for (std::size_t t = 0; t < q.network.tensors.size(); ++t) {
    const int ti = static_cast<int>(t);
    if (q.network.tensors[t].constant || !runtime.materialized(ti)) {
      continue;
    }
    ++compared;
    if (q.index_tensor[t]) {
      EXPECT_EQ(runtime.tensor_index(ti), want.index[t])
          << what << ": " << q.network.tensors[t].name;
    } else {
      const auto got = runtime.tensor_int8(ti);
      ASSERT_EQ(got.size(), want.q[t].size()) << what;
      std::size_t mismatches = 0;
      std::size_t first = 0;
      for (std::size_t i = 0; i < got.size(); ++i) {
        if (got[i] != want.q[t][i] && mismatches++ == 0) {
          first = i;
        }
      }
      EXPECT_EQ(mismatches, 0u) << what << ": tensor " << q.network.tensors[t].name << " first at "
                                << first << " GPU " << int(got[first]) << " CPU "
                                << int(want.q[t][first]);
    }
  }
  EXPECT_GT(compared, 0);
  const auto want_outputs = int8_outputs(q, want);
  ASSERT_EQ(outputs.size(), want_outputs.size());
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    EXPECT_EQ(outputs[o], want_outputs[o]) << what << ": output " << o;
  }
}

void expect_gpu_equals_cpu(const QuantizedNetwork& q, Int8Schedule schedule,
                           const std::vector<std::vector<float>>& inputs, const std::string& what) {
  Int8Runtime runtime(vkslam::test::context(), q, schedule, /*keep_all_tensors=*/true);
  expect_gpu_equals_cpu(runtime, inputs, what);
}

Layer conv_layer(int k, int stride, int pad, int dilation, int groups, Activation act) {
  Layer conv;
  conv.type = OpType::Conv;
  conv.kernel_h = conv.kernel_w = k;
  conv.stride_h = conv.stride_w = stride;
  conv.pad_top = conv.pad_left = conv.pad_bottom = conv.pad_right = pad;
  conv.dilation_h = conv.dilation_w = dilation;
  conv.groups = groups;
  conv.activation = act;
  return conv;
}

Network conv_network(const Layer& conv, int c_in, int c_out, int h, int w, std::mt19937& rng) {
  return one_layer(conv, {{1, c_in, h, w}},
                   {random_constant("w", {c_out, c_in / conv.groups, conv.kernel_h, conv.kernel_w},
                                    rng, -0.5f, 0.5f),
                    random_constant("b", {1, c_out, 1, 1}, rng, -0.5f, 0.5f)});
}

// ---- the quantization rules ---------------------------------------------------------------

TEST(CnnInt8, FractionLengthIsTheLargestThatKeepsTheMaximumWithin127) {
  for (double m : {0.001, 0.37, 0.9921875, 1.0, 1.5, 3.99, 127.0, 128.0, 1000.0}) {
    const int f = fraction_for_max(m, 30);
    EXPECT_LE(std::ldexp(m, f), 127.0) << m;
    EXPECT_GT(std::ldexp(m, f + 1), 127.0) << m;
  }
  EXPECT_EQ(fraction_for_max(1.0, 30), 6);  // 64 <= 127 < 128
  EXPECT_EQ(fraction_for_max(0.0, 12), 12);
}

TEST(CnnInt8, ShiftRoundsHalfUpAndSaturates) {
  // Against floor(v / 2^s + 1/2) in double.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> value(-100000, 100000), shift(1, 20);
  for (int i = 0; i < 2000; ++i) {
    const int v = value(rng), s = shift(rng);
    EXPECT_EQ(shift_round(v, s), static_cast<int>(std::floor(std::ldexp(v, -s) + 0.5))) << v;
  }
  EXPECT_EQ(shift_round(3, 1), 2);    // 1.5 -> 2
  EXPECT_EQ(shift_round(-3, 1), -1);  // -1.5 -> -1 (half up)
  EXPECT_EQ(saturate_int8(shift_round(5, -6)), 127);
  EXPECT_EQ(saturate_int8(shift_round(-3, -2)), -12);
}

TEST(CnnInt8, FiltersAreGroupedWithOneScaleThatFitsEveryMember) {
  std::mt19937 rng(5);
  const int c_out = 24;
  Network net = conv_network(conv_layer(3, 1, 1, 1, 1, Activation::None), 4, c_out, 6, 6, rng);
  // Filters over four decades of magnitude.
  Tensor& w = net.tensors[net.layers[0].inputs[1]];
  const std::size_t per = w.data.size() / c_out;
  for (int oc = 0; oc < c_out; ++oc) {
    for (std::size_t i = 0; i < per; ++i) {
      w.data[oc * per + i] *= std::pow(10.0f, static_cast<float>(oc % 5) - 2.0f);
    }
  }
  for (int groups : {1, 2, 3, 8}) {
    QuantizationOptions options;
    options.max_filter_groups = groups;
    std::vector<std::vector<std::vector<float>>> calibration{random_inputs(net, rng)};
    const QuantizedNetwork q = calibrate(net, calibration, cpu_fp32_forward(), options);
    const QuantizedLayer& ql = q.layers[0];
    EXPECT_LE(static_cast<int>(ql.group_fraction.size()), groups);
    EXPECT_GE(ql.group_fraction.size(), std::min<std::size_t>(groups, 5));
    const Tensor& qw = q.network.tensors[q.network.layers[0].inputs[1]];
    for (int oc = 0; oc < c_out; ++oc) {
      const int f = ql.group_fraction[ql.filter_group[oc]];
      double max_abs = 0;
      for (std::size_t i = 0; i < per; ++i) {
        max_abs = std::max(max_abs, std::abs(static_cast<double>(qw.data[oc * per + i])));
        // eq. 2: w' = round(w 2^f), never saturated since f fits the filter's maximum.
        EXPECT_EQ(ql.weights[oc * per + i], std::round(std::ldexp(qw.data[oc * per + i], f)));
      }
      EXPECT_LE(f, fraction_for_max(max_abs, kMaxWeightFraction));
      // The bias is at the accumulator's fraction length.
      const double bias = q.network.tensors[q.network.layers[0].inputs[2]].data[oc];
      const int f_acc = q.fraction[q.network.layers[0].inputs[0]] + f;
      EXPECT_EQ(ql.bias[oc], std::round(std::ldexp(bias, f_acc)));
      EXPECT_EQ(ql.shift[oc], f_acc - q.fraction[q.network.layers[0].outputs[0]]);
    }
  }
}

TEST(CnnInt8, CalibrationPicksEachTensorsFractionFromTheFp32Maximum) {
  std::mt19937 rng(7);
  Network net = conv_network(conv_layer(3, 1, 1, 1, 1, Activation::Relu), 3, 8, 10, 12, rng);
  std::vector<std::vector<std::vector<float>>> calibration;
  calibration.reserve(3);
  for (int i = 0; i < 3; ++i) {
    calibration.push_back(random_inputs(net, rng, 0.5f + i));
  }
  QuantizationOptions seed_rule;
  seed_rule.activation_quantile = 1.0;
  const QuantizedNetwork q = calibrate(net, calibration, cpu_fp32_forward(), seed_rule);
  std::vector<double> max_abs(q.network.tensors.size(), 0.0);
  for (const auto& inputs : calibration) {
    const auto values = cpu_fp32_forward()(q.network, inputs);
    for (std::size_t t = 0; t < values.size(); ++t) {
      for (float v : values[t]) {
        max_abs[t] = std::max(max_abs[t], std::abs(static_cast<double>(v)));
      }
    }
  }
  for (int t : {q.network.inputs[0], q.network.outputs[0]}) {
    EXPECT_EQ(q.fraction[t], fraction_for_max(max_abs[t], kMaxActivationFraction));
  }
  // Input values reach 2.5: fraction 5 (2.5 * 32 = 80).
  EXPECT_EQ(q.fraction[q.network.inputs[0]], fraction_for_max(max_abs[q.network.inputs[0]], 16));
  EXPECT_LE(q.fraction[q.network.inputs[0]], 5);
}

TEST(CnnInt8, QuantileCalibrationIgnoresRareOutliers) {
  // 4 outliers of 50 among 10000 values near 1: the 0.999 quantile sees the 1s, max the 50s.
  Network net;
  net.name = "outliers";
  net.inputs = {net.add_tensor({"x", {1, 1, 100, 100}, {}, false})};
  std::vector<float> values(10000, 1.0f);
  for (int i = 0; i < 4; ++i) {
    values[i * 2500] = 50.0f;
  }
  infer_shapes(net);
  CalibrationStats by_max, by_quantile;
  accumulate_calibration(net, {values}, by_max, 1.0);
  accumulate_calibration(net, {values}, by_quantile, 0.999);
  EXPECT_EQ(by_max.max_abs[0], 50.0);
  EXPECT_EQ(by_quantile.max_abs[0], 1.0);
}

// The quantile is the smallest |x| that at least that share of the values do not exceed, so on
// a tensor of fewer than 1000 values the 0.999 quantile is its largest |x|: dropping that one
// would saturate it, in the very image that calibrated it.
TEST(CnnInt8, QuantileOfASmallTensorIsItsLargestValue) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  for (const int n : {1, 2, 48, 100, 999}) {
    Network net;
    net.name = "small";
    net.inputs = {net.add_tensor({"x", {1, 1, 1, n}, {}, false})};
    infer_shapes(net);
    std::vector<float> values(n);
    double largest = 0;
    for (float& v : values) {
      v = value(rng);
      largest = std::max(largest, std::abs(static_cast<double>(v)));
    }
    CalibrationStats stats;
    accumulate_calibration(net, {values}, stats, 0.999);
    EXPECT_EQ(stats.max_abs[0], largest) << n << " values";
  }
  // 2000 values 1..2000 (shuffled): 0.999 of them do not exceed 1998, 0.99 not 1980, 0.5 not
  // 1000.
  Network net;
  net.name = "ranks";
  net.inputs = {net.add_tensor({"x", {1, 1, 1, 2000}, {}, false})};
  infer_shapes(net);
  std::vector<float> ranks(2000);
  std::iota(ranks.begin(), ranks.end(), 1.0f);
  std::shuffle(ranks.begin(), ranks.end(), rng);
  for (const auto& [quantile, expected] :
       std::vector<std::pair<double, double>>{{0.999, 1998}, {0.99, 1980}, {0.5, 1000}}) {
    CalibrationStats stats;
    accumulate_calibration(net, {ranks}, stats, quantile);
    EXPECT_EQ(stats.max_abs[0], expected) << quantile;
  }
}

TEST(CnnInt8, GpuFp32CalibrationChoosesTheFractionsOfTheCpuReference) {
  std::mt19937 rng(41);
  const Network net = test_networks::small_segnet(4, 3, 16, 16, rng);
  std::vector<std::vector<std::vector<float>>> calibration;
  calibration.reserve(2);
  for (int i = 0; i < 2; ++i) {
    calibration.push_back(random_inputs(net, rng));
  }
  const QuantizedNetwork cpu = calibrate(net, calibration, cpu_fp32_forward());
  const QuantizedNetwork gpu =
      calibrate(net, calibration, gpu_fp32_forward(vkslam::test::context()));
  EXPECT_EQ(gpu.fraction, cpu.fraction);
}

TEST(CnnInt8, PreparationFoldsBatchNormAndSplitsLookupActivations) {
  std::mt19937 rng(9);
  Network net;
  net.name = "prep";
  const int x = net.add_tensor({"x", {1, 4, 6, 6}, {}, false});
  const int a = net.add_tensor({"a", {}, {}, false});
  const int b = net.add_tensor({"b", {}, {}, false});
  const int c = net.add_tensor({"c", {}, {}, false});
  Layer conv = conv_layer(3, 1, 1, 1, 1, Activation::None);
  conv.name = "conv";
  conv.inputs = {x, net.add_tensor(random_constant("w", {4, 4, 3, 3}, rng))};
  conv.outputs = {a};
  Layer bn;
  bn.type = OpType::BatchNorm;
  bn.name = "bn";
  bn.activation = Activation::Sigmoid;
  bn.inputs = {a};
  for (const char* role : {"scale", "bias", "mean", "var"}) {
    bn.inputs.push_back(net.add_tensor(random_constant(role, {1, 4, 1, 1}, rng, 0.5f, 1.5f)));
  }
  bn.outputs = {b};
  Layer bn2 = bn;  // on the network input's branch: not foldable
  bn2.name = "bn2";
  bn2.activation = Activation::HardSwish;
  bn2.inputs[0] = b;
  bn2.outputs = {c};
  net.layers = {conv, bn, bn2};
  net.inputs = {x};
  net.outputs = {c};
  const Network prepared = prepare_for_int8(net);
  // conv(+bn) -> sigmoid -> depthwise conv (bn2) -> hard-swish
  ASSERT_EQ(prepared.layers.size(), 4u);
  EXPECT_EQ(prepared.layers[0].type, OpType::Conv);
  EXPECT_EQ(prepared.layers[1].type, OpType::Activation);
  EXPECT_EQ(prepared.layers[1].activation, Activation::Sigmoid);
  EXPECT_EQ(prepared.layers[2].type, OpType::Conv);
  EXPECT_EQ(prepared.layers[2].groups, 4);
  EXPECT_EQ(prepared.layers[3].activation, Activation::HardSwish);
  // The prepared network computes what the original does.
  const auto inputs = random_inputs(net, rng);
  const auto want = cpu_fp32_forward()(net, inputs);
  const auto got = cpu_fp32_forward()(prepared, inputs);
  for (std::size_t i = 0; i < want[c].size(); ++i) {
    EXPECT_NEAR(got[c][i], want[c][i], 1e-5);
  }
}

TEST(CnnInt8, SavedFractionLengthsQuantizeTheSameNetwork) {
  std::mt19937 rng(11);
  const Network net = test_networks::small_segnet(4, 3, 16, 16, rng);
  const QuantizedNetwork q = calibrated(net, rng);
  const auto path = std::filesystem::temp_directory_path() / "vkslam_int8_fractions.json";
  save_fractions(q, path);
  const QuantizedNetwork loaded = load_fractions(net, path);
  EXPECT_EQ(loaded.fraction, q.fraction);
  for (std::size_t l = 0; l < q.layers.size(); ++l) {
    EXPECT_EQ(loaded.layers[l].weights, q.layers[l].weights);
    EXPECT_EQ(loaded.layers[l].bias, q.layers[l].bias);
  }
  util::write_text_atomic(path, "{\"format\": \"something else\"}");
  EXPECT_THROW(load_fractions(net, path), Error);
  // Found by fuzz/int8_fractions_fuzz.cpp (fuzz/corpus/int8_fractions/regression-format-number):
  // a "format" that is not a string escaped as nlohmann's type_error, not as vkslam::Error.
  for (const char* text : {"{\"format\": 5}", "{\"format\": null, \"fractions\": {}}",
                           "{\"format\": [\"vkslam-int8-fractions\"], \"fractions\": {}}"}) {
    util::write_text_atomic(path, text);
    EXPECT_THROW(load_fractions(net, path), Error) << text;
  }
  std::filesystem::remove(path);
}

// ---- the CPU int8 reference against double precision ---------------------------------------

// Each int8 layer against the fp32 reference (double) run on the dequantized int8 inputs and
// weights, rounded half up to the output's fraction length and saturated.
void expect_reference_is_rounded_double(const Network& net, std::mt19937& rng, int tolerance,
                                        const std::string& what) {
  const QuantizedNetwork q = calibrated(net, rng);
  const auto inputs = random_inputs(net, rng);
  const Int8Values v = reference_int8(q, inputs);
  Network dequantized = q.network;
  for (std::size_t l = 0; l < q.layers.size(); ++l) {
    const Layer& layer = q.network.layers[l];
    const QuantizedLayer& ql = q.layers[l];
    if (ql.weights.empty()) {
      continue;
    }
    Tensor& w = dequantized.tensors[layer.inputs[1]];
    const int filters = static_cast<int>(ql.filter_group.size());
    const int f_in = q.fraction[layer.inputs[0]];
    for (int oc = 0; oc < filters; ++oc) {
      const int f = ql.group_fraction[ql.filter_group[oc]];
      const Shape ws = w.shape;
      for (std::size_t i = 0; i < w.data.size(); ++i) {
        const int channel =
            layer.type == OpType::ConvTranspose
                ? static_cast<int>((i / (ws.h * ws.w)) % ws.c) +
                      static_cast<int>(i / (static_cast<std::size_t>(ws.c) * ws.h * ws.w)) /
                          (ws.n / layer.groups) * ws.c
                : static_cast<int>(i / (w.data.size() / ws.n));
        if (channel == oc) {
          w.data[i] = std::ldexp(static_cast<float>(ql.weights[i]), -f);
        }
      }
      if (layer.inputs.size() > 2) {
        dequantized.tensors[layer.inputs[2]].data[oc] =
            static_cast<float>(std::ldexp(static_cast<double>(ql.bias[oc]), -(f_in + f)));
      }
    }
  }
  for (std::size_t l = 0; l < q.network.layers.size(); ++l) {
    const Layer& layer = q.network.layers[l];
    std::vector<HostTensor> tensors(q.network.tensors.size());
    for (std::size_t t = 0; t < tensors.size(); ++t) {
      tensors[t].shape = q.network.tensors[t].shape;
      if (q.network.tensors[t].constant) {
        tensors[t].data.assign(dequantized.tensors[t].data.begin(),
                               dequantized.tensors[t].data.end());
      } else if (q.index_tensor[t]) {
        tensors[t].data.assign(v.index[t].begin(), v.index[t].end());
      } else if (!v.q[t].empty()) {
        for (std::int8_t x : v.q[t]) {
          tensors[t].data.push_back(std::ldexp(static_cast<double>(x), -q.fraction[t]));
        }
      }
    }
    run_reference_layer(dequantized, layer, tensors);
    for (int t : layer.outputs) {
      for (std::size_t i = 0; i < tensors[t].data.size(); ++i) {
        const double y = tensors[t].data[i];
        if (q.index_tensor[t]) {
          ASSERT_EQ(v.index[t][i], static_cast<int>(y)) << what << " " << layer.name;
          continue;
        }
        const double want =
            std::clamp(std::floor(std::ldexp(y, q.fraction[t]) + 0.5), -128.0, 127.0);
        ASSERT_NEAR(v.q[t][i], want, tolerance)
            << what << ": " << layer.name << " (" << op_name(layer.type) << ") element " << i;
      }
    }
  }
}

TEST(CnnInt8, ReferenceConvolutionsAreTheRoundedDoubleResult) {
  std::mt19937 rng(13);
  expect_reference_is_rounded_double(
      conv_network(conv_layer(3, 1, 1, 1, 1, Activation::Relu), 5, 7, 9, 11, rng), rng, 0,
      "conv 3x3");
  expect_reference_is_rounded_double(
      conv_network(conv_layer(3, 2, 2, 2, 1, Activation::Relu6), 4, 6, 13, 10, rng), rng, 0,
      "conv stride 2 dilation 2 relu6");
  expect_reference_is_rounded_double(
      conv_network(conv_layer(3, 1, 1, 1, 6, Activation::None), 6, 6, 8, 8, rng), rng, 0,
      "depthwise");
  expect_reference_is_rounded_double(
      conv_network(conv_layer(1, 1, 0, 1, 2, Activation::None), 4, 6, 5, 7, rng), rng, 0,
      "grouped 1x1");
  expect_reference_is_rounded_double(test_networks::transposed(rng), rng, 0, "transposed");
  expect_reference_is_rounded_double(test_networks::fully_connected(rng), rng, 0, "fc");
}

TEST(CnnInt8, ReferenceOtherOperatorsAreTheRoundedDoubleResult) {
  std::mt19937 rng(17);
  expect_reference_is_rounded_double(test_networks::small_segnet(4, 3, 16, 16, rng), rng, 0,
                                     "pool/unpool/argmax");
  expect_reference_is_rounded_double(test_networks::mixed_ops(rng, ResizeMode::Nearest), rng, 0,
                                     "add/mul/concat/avgpool/nearest");
  // Q11 resize weights and the lookup tables' ties: within one step.
  expect_reference_is_rounded_double(test_networks::mixed_ops(rng, ResizeMode::Bilinear), rng, 1,
                                     "bilinear");
  expect_reference_is_rounded_double(test_networks::activations(rng), rng, 1, "activations");
}

// ---- GPU int8 against the CPU int8 reference, bit for bit ----------------------------------

TEST(CnnInt8, GpuConvolutionsEqualTheCpuReference) {
  std::mt19937 rng(19);
  struct Case {
    Layer conv;
    int c_in, c_out, h, w;
    const char* what;
  };
  const Case cases[] = {
      {conv_layer(3, 1, 1, 1, 1, Activation::Relu), 5, 7, 9, 11, "3x3 relu, odd sizes"},
      {conv_layer(3, 2, 1, 1, 1, Activation::None), 8, 12, 12, 16, "3x3 stride 2"},
      {conv_layer(3, 1, 2, 2, 1, Activation::Relu6), 4, 8, 10, 10, "dilated relu6"},
      {conv_layer(3, 1, 1, 1, 8, Activation::Relu), 8, 8, 9, 7, "depthwise"},
      {conv_layer(3, 1, 1, 1, 2, Activation::None), 6, 10, 6, 9, "grouped, 5 per group"},
      {conv_layer(1, 1, 0, 1, 1, Activation::None), 16, 4, 7, 7, "1x1"},
      {conv_layer(5, 1, 2, 1, 1, Activation::Relu), 3, 5, 6, 13, "5x5"},
  };
  for (const Case& c : cases) {
    const Network net = conv_network(c.conv, c.c_in, c.c_out, c.h, c.w, rng);
    const QuantizedNetwork q = calibrated(net, rng);
    expect_gpu_equals_cpu(q, Int8Schedule::Unfused, random_inputs(net, rng, 1.3f), c.what);
  }
  for (const Network& net : {test_networks::transposed(rng), test_networks::fully_connected(rng)}) {
    const QuantizedNetwork q = calibrated(net, rng);
    expect_gpu_equals_cpu(q, Int8Schedule::Unfused, random_inputs(net, rng), net.name);
  }
}

TEST(CnnInt8, GpuOtherOperatorsEqualTheCpuReference) {
  std::mt19937 rng(23);
  for (const Network& net : {test_networks::mixed_ops(rng, ResizeMode::Nearest),
                             test_networks::mixed_ops(rng, ResizeMode::Bilinear),
                             test_networks::activations(rng), test_networks::pooling(rng)}) {
    const QuantizedNetwork q = calibrated(net, rng);
    expect_gpu_equals_cpu(q, Int8Schedule::Unfused, random_inputs(net, rng, 1.5f), net.name);
  }
}

TEST(CnnInt8, FusedModesEqualUnfusedAndTheCpuReference) {
  std::mt19937 rng(29);
  for (auto [h, w] : {std::pair{16, 24}, std::pair{32, 20}}) {
    const Network net = test_networks::small_segnet(8, 5, h, w, rng);
    const QuantizedNetwork q = calibrated(net, rng);
    const auto inputs = random_inputs(net, rng);
    Int8Runtime fused(vkslam::test::context(), q, Int8Schedule::Fused, /*keep_all_tensors=*/true);
    std::string modes;
    for (const auto& m : fused.conv_modes()) {
      modes += (modes.empty() ? "" : "-") + m;
    }
    EXPECT_EQ(modes, test_networks::small_segnet_modes());
    expect_gpu_equals_cpu(fused, inputs, "fused");
    expect_gpu_equals_cpu(q, Int8Schedule::Unfused, inputs, "unfused");
  }
}

TEST(CnnInt8, SegNetRunsTheSeedsModeSequenceInInt8WithTheBitsOfTheUnfusedRun) {
  SegNetOptions options;
  options.height = 32;
  options.width = 32;
  options.classes = 5;
  options.channel_divisor = 16;
  const Network net = build_segnet(options);
  std::mt19937 rng(43);
  const QuantizedNetwork q = calibrated(net, rng);
  Int8Runtime fused(vkslam::test::context(), q, Int8Schedule::Fused, /*keep_all_tensors=*/true);
  std::string modes;
  for (const auto& m : fused.conv_modes()) {
    modes += (modes.empty() ? "" : "-") + m;
  }
  EXPECT_EQ(modes, kSegNetModes);
  const auto inputs = random_inputs(net, rng);
  expect_gpu_equals_cpu(fused, inputs, "SegNet fused");
  expect_gpu_equals_cpu(q, Int8Schedule::Unfused, inputs, "SegNet unfused");
}

TEST(CnnInt8, SharedActivationBuffersGiveTheOutputsOfOneBufferPerTensor) {
  std::mt19937 rng(47);
  const std::vector<Network> nets{test_networks::small_segnet(8, 5, 16, 24, rng),
                                  test_networks::mixed_ops(rng, ResizeMode::Nearest),
                                  test_networks::pooling(rng)};
  for (std::size_t n = 0; n < nets.size(); ++n) {
    const QuantizedNetwork q = calibrated(nets[n], rng);
    const auto inputs = random_inputs(nets[n], rng);
    for (Int8Schedule schedule : {Int8Schedule::Fused, Int8Schedule::Unfused}) {
      Int8Runtime shared(vkslam::test::context(), q, schedule);
      Int8Runtime separate(vkslam::test::context(), q, schedule, /*keep_all_tensors=*/true);
      shared.poison();
      EXPECT_EQ(shared.run(inputs), int8_outputs(q, reference_int8(q, inputs))) << nets[n].name;
      EXPECT_EQ(shared.run(inputs), separate.run(inputs)) << nets[n].name << ": second run";
      EXPECT_LE(shared.activation_bytes(), separate.activation_bytes()) << nets[n].name;
      if (n == 0) {  // SegNet's chain of layers reuses buffers
        EXPECT_LT(shared.activation_buffers(), separate.activation_buffers());
      }
    }
  }
}

TEST(CnnInt8, Int8FollowsFp32) {
  // Calibrated on the same distribution, the dequantized int8 logits stay close to fp32 on
  // average. (Not at every pixel: where int8 rounding flips a pooling index near a tie, the
  // unpooled value lands one pixel away, which the decoder then carries.)
  std::mt19937 rng(31);
  const Network net = test_networks::small_segnet(8, 5, 16, 16, rng);
  const QuantizedNetwork q = calibrated(net, rng, 4);
  const auto inputs = random_inputs(net, rng);
  const auto fp32 = cpu_fp32_forward()(q.network, inputs);
  const Int8Values v = reference_int8(q, inputs);
  // The logits (ArgMax's input).
  const int logits = q.network.layers.back().inputs[0];
  const auto deq = dequantize_values(v.q[logits], q.fraction[logits]);
  double max_abs = 0, sum_err = 0;
  for (std::size_t i = 0; i < deq.size(); ++i) {
    max_abs = std::max(max_abs, std::abs(double(fp32[logits][i])));
    sum_err += std::abs(double(deq[i]) - fp32[logits][i]);
  }
  EXPECT_LT(sum_err / deq.size(), 0.06 * max_abs) << "max |x| " << max_abs;
  // The first convolution sees no index flips: within two output steps everywhere but where
  // the value lies beyond the calibrated range (the 0.999 quantile) and saturates.
  const int first = q.network.layers[0].outputs[0];
  const auto deq1 = dequantize_values(v.q[first], q.fraction[first]);
  const double step = std::ldexp(1.0, -q.fraction[first]);
  for (std::size_t i = 0; i < deq1.size(); ++i) {
    if (v.q[first][i] == 127) {
      ASSERT_GE(fp32[first][i], deq1[i] - step);
    } else if (v.q[first][i] == -128) {
      ASSERT_LE(fp32[first][i], deq1[i] + step);
    } else {
      ASSERT_NEAR(deq1[i], fp32[first][i], 2 * step);
    }
  }
}

TEST(CnnInt8, CalibrationFolderErrorsNameTheFolder) {
  std::mt19937 rng(37);
  const Network net = test_networks::small_segnet(4, 3, 16, 16, rng);
  const auto empty = std::filesystem::temp_directory_path() / "vkslam_int8_empty_calibration";
  std::filesystem::create_directories(empty);
  try {
    calibrate_from_folder(net, empty, preprocess_rgb_unit, cpu_fp32_forward());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no image"), std::string::npos) << e.what();
  }
  EXPECT_THROW(
      calibrate_from_folder(net, empty / "missing", preprocess_rgb_unit, cpu_fp32_forward()),
      Error);
  std::filesystem::remove_all(empty);
}

}  // namespace
}  // namespace vkslam::cnn
