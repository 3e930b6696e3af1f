// The built-in person network against the dynamic-filtering seed's Table 1 (stage output shapes
// at 384x640, kernel sizes and strides per stage) and against the PyTorch model of
// tools/train_person_model.py (the same parameter count).
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "pipelines/cnn/network.hpp"
#include "pipelines/cnn/person_net.hpp"
#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

const Tensor& tensor_named(const Network& net, const std::string& name) {
  for (const Tensor& t : net.tensors)
    if (t.name == name)
      return t;
  ADD_FAILURE() << "no tensor named " << name;
  static const Tensor none;
  return none;
}

const Layer* layer_named(const Network& net, const std::string& name) {
  for (const Layer& l : net.layers)
    if (l.name == name)
      return &l;
  return nullptr;
}

// Learnable parameters as PyTorch counts them: convolution and FC weights and biases, batch-norm
// scale and bias (its running mean and variance are buffers, not parameters).
std::int64_t learnable_parameters(const Network& net) {
  std::int64_t count = 0;
  for (const Layer& l : net.layers) {
    std::size_t inputs = 0;
    if (l.type == OpType::Conv || l.type == OpType::FullyConnected)
      inputs = l.inputs.size();  // data, weight, bias?
    else if (l.type == OpType::BatchNorm)
      inputs = 3;  // data, scale, bias
    for (std::size_t i = 1; i < inputs; ++i)
      count += net.tensors[l.inputs[i]].shape.elements();
  }
  return count;
}

TEST(PersonNet, StageOutputsAreTable1At384x640) {
  const Network net = build_person_net({});
  // Table 1 (H x W x C). The fusion row prints 90 x 160: the fusion runs at S2's 1/4 scale,
  // 96 x 160. The classifier gives one channel per class, upsampled 4x to the input size.
  const std::map<std::string, Shape> table1{
      {"s1", {1, 32, 192, 320}},   {"s2", {1, 64, 96, 160}}, {"s3", {1, 128, 48, 80}},
      {"s4", {1, 256, 24, 40}},    {"at", {1, 256, 24, 40}}, {"fusion", {1, 64, 96, 160}},
      {"logits", {1, 2, 384, 640}}};
  ASSERT_EQ(person_net_stage_names().size(), table1.size());
  for (const std::string& stage : person_net_stage_names()) {
    const Shape& s = tensor_named(net, stage).shape;
    const Shape& e = table1.at(stage);
    EXPECT_EQ(s, e) << stage << " is " << s.c << "x" << s.h << "x" << s.w << ", Table 1 has " << e.c
                    << "x" << e.h << "x" << e.w;
  }
  ASSERT_EQ(net.inputs.size(), 1u);
  EXPECT_EQ(net.tensors[net.inputs[0]].shape, (Shape{1, 3, 384, 640}));
  ASSERT_EQ(net.outputs.size(), 1u);
  EXPECT_EQ(net.tensors[net.outputs[0]].name, "logits");
}

TEST(PersonNet, StagesUseTable1KernelsStridesAndBlocks) {
  const Network net = build_person_net({});
  // Table 1: k = 3 in every stage, the first block of each stage with s = 2; an STDCL block is
  // three CBR6 (conv, BN, ReLU6) whose outputs (c/2, c/4, c/4) are concatenated.
  struct Expected {
    std::string conv;
    int stride;
    int channels;
  };
  const std::vector<Expected> convs{
      {"s1.0.conv", 2, 32},        {"s1.1.conv", 1, 32},         {"s2.0.conv", 2, 64},
      {"s2.1.conv", 1, 64},        {"s3.0.layer1.conv", 2, 64},  {"s3.0.layer2.conv", 1, 32},
      {"s3.0.layer3.conv", 1, 32}, {"s3.1.layer1.conv", 1, 64},  {"s3.1.layer2.conv", 1, 32},
      {"s3.1.layer3.conv", 1, 32}, {"s4.0.layer1.conv", 2, 128}, {"s4.0.layer2.conv", 1, 64},
      {"s4.0.layer3.conv", 1, 64}, {"s4.1.layer1.conv", 1, 128}, {"s4.1.layer2.conv", 1, 64},
      {"s4.1.layer3.conv", 1, 64}};
  for (const Expected& e : convs) {
    const Layer* conv = layer_named(net, e.conv);
    ASSERT_NE(conv, nullptr) << e.conv;
    EXPECT_EQ(conv->type, OpType::Conv) << e.conv;
    EXPECT_EQ(conv->kernel_h, 3) << e.conv;
    EXPECT_EQ(conv->kernel_w, 3) << e.conv;
    EXPECT_EQ(conv->stride_h, e.stride) << e.conv;
    EXPECT_EQ(conv->stride_w, e.stride) << e.conv;
    EXPECT_EQ(net.tensors[conv->outputs[0]].shape.c, e.channels) << e.conv;
    // CBR6: the convolution feeds a batch norm that applies ReLU6.
    const std::string bn_name = e.conv.substr(0, e.conv.size() - 4) + "bn";
    const Layer* bn = layer_named(net, bn_name);
    ASSERT_NE(bn, nullptr) << bn_name;
    EXPECT_EQ(bn->type, OpType::BatchNorm);
    EXPECT_EQ(bn->inputs[0], conv->outputs[0]) << bn_name;
    EXPECT_EQ(bn->activation, Activation::Relu6) << bn_name;
  }
  for (const char* block : {"s3.0", "s3.1", "s4.0", "s4.1"}) {
    const Layer* concat = layer_named(net, std::string(block) + ".concat");
    ASSERT_NE(concat, nullptr) << block;
    ASSERT_EQ(concat->inputs.size(), 3u) << block;
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(net.tensors[concat->inputs[i]].name,
                std::string(block) + ".layer" + std::to_string(i + 1) + ".bn")
          << block;
  }

  // AT: GAP -> FC -> BN -> sigmoid weights the features, added back to them (residual).
  const Layer* fc = layer_named(net, "at.fc");
  ASSERT_NE(fc, nullptr);
  EXPECT_EQ(fc->type, OpType::FullyConnected);
  EXPECT_EQ(net.tensors[fc->inputs[1]].shape, (Shape{256, 256, 1, 1}));
  const Layer* gate = layer_named(net, "at.bn");
  ASSERT_NE(gate, nullptr);
  EXPECT_EQ(gate->activation, Activation::Sigmoid);
  const Layer* add = layer_named(net, "at.add");
  ASSERT_NE(add, nullptr);
  EXPECT_EQ(add->type, OpType::Add);
  EXPECT_EQ(net.tensors[add->inputs[0]].name, "s4");

  // Fusion: S2 and AT in, both halves concatenated before the final CBR6.
  const Layer* fusion_concat = layer_named(net, "fusion.concat");
  ASSERT_NE(fusion_concat, nullptr);
  EXPECT_EQ(net.tensors[fusion_concat->outputs[0]].shape, (Shape{1, 128, 96, 160}));
  const Layer* up = layer_named(net, "fusion.semantic_up.resize");
  ASSERT_NE(up, nullptr);
  EXPECT_EQ(up->resize_mode, ResizeMode::Bilinear);
  EXPECT_EQ(net.tensors[up->inputs[0]].shape, (Shape{1, 64, 24, 40}));
}

TEST(PersonNet, ParameterCountMatchesThePyTorchModel) {
  // Counted by PyTorch (sum of numel over parameters()) for tools/train_person_model.py's
  // build_model(width): 1406178 at width 1 (the seed's Table 6 gives 1346088 for its variant),
  // 352626 at width 0.5 (the shipped model), 791786 at 0.75.
  EXPECT_EQ(learnable_parameters(build_person_net({})), 1406178);
  PersonNetConfig half;
  half.width_multiplier = 0.5;
  half.input_height = 192;
  half.input_width = 320;
  EXPECT_EQ(learnable_parameters(build_person_net(half)), 352626);
  PersonNetConfig three_quarters;
  three_quarters.width_multiplier = 0.75;
  EXPECT_EQ(learnable_parameters(build_person_net(three_quarters)), 791786);
}

TEST(PersonNet, WidthMultiplierAndInputSizeScaleTheStages) {
  PersonNetConfig config;
  config.input_height = 192;
  config.input_width = 320;
  config.width_multiplier = 0.5;
  config.classes = 3;
  const Network net = build_person_net(config);
  EXPECT_EQ(tensor_named(net, "s1").shape, (Shape{1, 16, 96, 160}));
  EXPECT_EQ(tensor_named(net, "s2").shape, (Shape{1, 32, 48, 80}));
  EXPECT_EQ(tensor_named(net, "s3").shape, (Shape{1, 64, 24, 40}));
  EXPECT_EQ(tensor_named(net, "s4").shape, (Shape{1, 128, 12, 20}));
  EXPECT_EQ(tensor_named(net, "at").shape, (Shape{1, 128, 12, 20}));
  EXPECT_EQ(tensor_named(net, "fusion").shape, (Shape{1, 32, 48, 80}));
  EXPECT_EQ(tensor_named(net, "logits").shape, (Shape{1, 3, 192, 320}));
  EXPECT_EQ(person_net_channels(32, 0.25), 8);
  EXPECT_EQ(person_net_channels(32, 0.1), 8);  // never below 8
  EXPECT_EQ(person_net_channels(256, 0.75), 192);
}

TEST(PersonNet, BatchNormsFoldIntoConvolutionsExceptAfterTheFullyConnectedLayer) {
  Network net = build_person_net({});
  int before = 0;
  for (const Layer& l : net.layers)
    before += l.type == OpType::BatchNorm;
  EXPECT_EQ(before, 22);  // 21 conv+BN pairs and the AT block's FC+BN
  fold_batch_norm(net);
  infer_shapes(net);
  int after = 0;
  for (const Layer& l : net.layers)
    after += l.type == OpType::BatchNorm;
  EXPECT_EQ(after, 1);
  EXPECT_EQ(tensor_named(net, "logits").shape, (Shape{1, 2, 384, 640}));
  EXPECT_EQ(tensor_named(net, "s3").shape, (Shape{1, 128, 48, 80}));
}

TEST(PersonNet, WeightsFollowTheSeed) {
  PersonNetConfig config;
  config.input_height = 64;
  config.input_width = 64;
  config.width_multiplier = 0.25;
  const Network a = build_person_net(config);
  const Network b = build_person_net(config);
  config.weight_seed = 2;
  const Network c = build_person_net(config);
  ASSERT_EQ(a.tensors.size(), c.tensors.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.tensors.size(); ++i) {
    ASSERT_EQ(a.tensors[i].data, b.tensors[i].data) << a.tensors[i].name;
    if (a.tensors[i].constant) {
      ASSERT_FALSE(a.tensors[i].data.empty()) << a.tensors[i].name;
      differs = differs || a.tensors[i].data != c.tensors[i].data;
    }
  }
  EXPECT_TRUE(differs);
}

TEST(PersonNet, BadConfigurationsGiveOneLineErrors) {
  const auto message = [](PersonNetConfig config) {
    try {
      build_person_net(config);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PersonNetConfig odd;
  odd.input_height = 100;
  EXPECT_EQ(message(odd),
            "builtin:person_net: input size 100x640 must be positive multiples of 16");
  PersonNetConfig narrow;
  narrow.width_multiplier = 0;
  EXPECT_NE(message(narrow).find("width multiplier"), std::string::npos);
  PersonNetConfig classless;
  classless.classes = 0;
  EXPECT_NE(message(classless).find("class count 0"), std::string::npos);
}

}  // namespace
}  // namespace vkslam::cnn
