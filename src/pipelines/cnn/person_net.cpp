#include "pipelines/cnn/person_net.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

// A non-constant tensor under construction, with the shape the builder tracks for it (weights
// need the input channel count before infer_shapes runs).
struct Value {
  int tensor = -1;
  int channels = 0;
  int height = 0;
  int width = 0;
};

class PersonNetBuilder {
 public:
  explicit PersonNetBuilder(const PersonNetConfig& config) : rng_(config.weight_seed) {
    network_.name = "builtin:person_net";
  }

  Value input(int channels, int height, int width) {
    Value v{network_.add_tensor({"image", {1, channels, height, width}, {}, false}), channels,
            height, width};
    network_.inputs.push_back(v.tensor);
    return v;
  }

  // Conv (no bias) + BatchNorm with `activation` fused after the BatchNorm.
  Value conv_bn(const Value& x, int channels, int kernel, int stride, Activation activation,
                const std::string& name, const std::string& output_name = {}) {
    const Value conv = convolution(x, channels, kernel, stride, false, name + ".conv");
    return batch_norm(conv, activation, name + ".bn", output_name);
  }

  Value cbr6(const Value& x, int channels, int stride, const std::string& name,
             const std::string& output_name = {}) {
    return conv_bn(x, channels, 3, stride, Activation::Relu6, name, output_name);
  }

  Value stdcl(const Value& x, int channels, int stride, const std::string& name,
              const std::string& output_name = {}) {
    const Value layer1 = cbr6(x, channels / 2, stride, name + ".layer1");
    const Value layer2 = cbr6(layer1, channels / 4, 1, name + ".layer2");
    const Value layer3 = cbr6(layer2, channels - channels / 2 - channels / 4, 1, name + ".layer3");
    return concat({layer1, layer2, layer3}, name + ".concat", output_name);
  }

  Value attention(const Value& x, const std::string& name, const std::string& output_name) {
    Layer pool;
    pool.type = OpType::GlobalAveragePool;
    const Value pooled = emit(pool, {x.tensor}, name + ".gap", Shape{1, x.channels, 1, 1});

    Layer fc;
    fc.type = OpType::FullyConnected;
    const int weight =
        constant(name + ".fc.weight", {x.channels, x.channels, 1, 1}, He{x.channels});
    const int bias = constant(name + ".fc.bias", {1, x.channels, 1, 1}, Uniform{-0.1, 0.1});
    const Value fc_out =
        emit(fc, {pooled.tensor, weight, bias}, name + ".fc", Shape{1, x.channels, 1, 1});
    const Value weights = batch_norm(fc_out, Activation::Sigmoid, name + ".bn");

    Layer mul;
    mul.type = OpType::Mul;
    const Value weighted = emit(mul, {x.tensor, weights.tensor}, name + ".mul", shape_of(x));
    Layer add;
    add.type = OpType::Add;
    return emit(add, {x.tensor, weighted.tensor}, name + ".add", shape_of(x), output_name);
  }

  Value fusion(const Value& detail, const Value& semantic, int channels, const std::string& name,
               const std::string& output_name) {
    const Value detail_keep =
        conv_bn(detail, channels, 3, 1, Activation::None, name + ".detail_keep");
    const Value semantic_up_conv =
        conv_bn(semantic, channels, 3, 1, Activation::None, name + ".semantic_up");
    const Value semantic_up =
        resize(semantic_up_conv, detail.height, detail.width, name + ".semantic_up.resize");
    const Value semantic_up_gate =
        activation(semantic_up, Activation::Sigmoid, name + ".semantic_up.sigmoid");
    Layer left_mul;
    left_mul.type = OpType::Mul;
    const Value left = emit(left_mul, {detail_keep.tensor, semantic_up_gate.tensor}, name + ".left",
                            shape_of(detail_keep));

    const Value detail_down_conv =
        conv_bn(detail, channels, 3, 2, Activation::None, name + ".detail_down");
    Layer pool;
    pool.type = OpType::AveragePool;
    pool.kernel_h = pool.kernel_w = 3;
    pool.stride_h = pool.stride_w = 2;
    pool.pad_top = pool.pad_left = pool.pad_bottom = pool.pad_right = 1;
    pool.count_include_pad = true;  // as PyTorch's avg_pool2d by default
    const Value detail_down = emit(pool, {detail_down_conv.tensor}, name + ".detail_down.pool",
                                   Shape{1, channels, (detail_down_conv.height - 1) / 2 + 1,
                                         (detail_down_conv.width - 1) / 2 + 1});
    const Value semantic_keep =
        conv_bn(semantic, channels, 3, 1, Activation::Sigmoid, name + ".semantic_keep");
    Layer right_mul;
    right_mul.type = OpType::Mul;
    const Value right_low = emit(right_mul, {detail_down.tensor, semantic_keep.tensor},
                                 name + ".right", shape_of(detail_down));
    const Value right = resize(right_low, detail.height, detail.width, name + ".right.resize");

    const Value joined = concat({left, right}, name + ".concat");
    return cbr6(joined, channels, 1, name + ".out", output_name);
  }

  Value classifier(const Value& x, int classes, const std::string& name) {
    return convolution(x, classes, 1, 1, true, name);
  }

  Value resize(const Value& x, int height, int width, const std::string& name,
               const std::string& output_name = {}) {
    Layer layer;
    layer.type = OpType::Resize;
    layer.resize_mode = ResizeMode::Bilinear;
    layer.resize_coordinates = ResizeCoordinates::HalfPixel;
    layer.output_shape = Shape{1, x.channels, height, width};
    return emit(layer, {x.tensor}, name, Shape{1, x.channels, height, width}, output_name);
  }

  Network finish(const Value& output) {
    network_.outputs = {output.tensor};
    infer_shapes(network_);
    return std::move(network_);
  }

 private:
  struct He {
    int fan_in;
  };
  struct Uniform {
    double lo, hi;
  };

  static Shape shape_of(const Value& v) { return {1, v.channels, v.height, v.width}; }

  int constant(const std::string& name, Shape shape, He init) {
    std::normal_distribution<float> value(0.0f, std::sqrt(2.0f / static_cast<float>(init.fan_in)));
    Tensor t{name, shape, {}, true};
    t.data.resize(static_cast<std::size_t>(shape.elements()));
    for (float& v : t.data)
      v = value(rng_);
    return network_.add_tensor(std::move(t));
  }
  int constant(const std::string& name, Shape shape, Uniform init) {
    std::uniform_real_distribution<float> value(static_cast<float>(init.lo),
                                                static_cast<float>(init.hi));
    Tensor t{name, shape, {}, true};
    t.data.resize(static_cast<std::size_t>(shape.elements()));
    for (float& v : t.data)
      v = value(rng_);
    return network_.add_tensor(std::move(t));
  }

  // Appends `layer` reading `inputs` and writing a new tensor of `shape`.
  Value emit(Layer layer, std::vector<int> inputs, const std::string& name, Shape shape,
             const std::string& output_name = {}) {
    layer.name = name;
    layer.inputs = std::move(inputs);
    const std::string tensor_name = output_name.empty() ? name : output_name;
    Value out{network_.add_tensor({tensor_name, {}, {}, false}), shape.c, shape.h, shape.w};
    layer.outputs = {out.tensor};
    network_.layers.push_back(std::move(layer));
    return out;
  }

  Value convolution(const Value& x, int channels, int kernel, int stride, bool with_bias,
                    const std::string& name) {
    Layer conv;
    conv.type = OpType::Conv;
    conv.kernel_h = conv.kernel_w = kernel;
    conv.stride_h = conv.stride_w = stride;
    conv.pad_top = conv.pad_left = conv.pad_bottom = conv.pad_right = kernel / 2;
    std::vector<int> inputs{x.tensor,
                            constant(name + ".weight", {channels, x.channels, kernel, kernel},
                                     He{x.channels * kernel * kernel})};
    if (with_bias)
      inputs.push_back(constant(name + ".bias", {1, channels, 1, 1}, Uniform{-0.1, 0.1}));
    const int pad = kernel / 2;
    const int height = (x.height + 2 * pad - kernel) / stride + 1;
    const int width = (x.width + 2 * pad - kernel) / stride + 1;
    return emit(conv, std::move(inputs), name, Shape{1, channels, height, width});
  }

  Value batch_norm(const Value& x, Activation fused, const std::string& name,
                   const std::string& output_name = {}) {
    Layer bn;
    bn.type = OpType::BatchNorm;
    bn.activation = fused;
    bn.epsilon = 1e-5f;
    const Shape per_channel{1, x.channels, 1, 1};
    const int scale = constant(name + ".scale", per_channel, Uniform{0.8, 1.2});
    const int bias = constant(name + ".bias", per_channel, Uniform{-0.1, 0.1});
    const int mean = constant(name + ".mean", per_channel, Uniform{-0.1, 0.1});
    const int variance = constant(name + ".variance", per_channel, Uniform{0.5, 1.5});
    return emit(bn, {x.tensor, scale, bias, mean, variance}, name, shape_of(x), output_name);
  }

  Value activation(const Value& x, Activation kind, const std::string& name) {
    Layer layer;
    layer.type = OpType::Activation;
    layer.activation = kind;
    return emit(layer, {x.tensor}, name, shape_of(x));
  }

  Value concat(const std::vector<Value>& parts, const std::string& name,
               const std::string& output_name = {}) {
    Layer layer;
    layer.type = OpType::Concat;
    std::vector<int> inputs;
    int channels = 0;
    for (const Value& p : parts) {
      inputs.push_back(p.tensor);
      channels += p.channels;
    }
    return emit(layer, std::move(inputs), name, Shape{1, channels, parts[0].height, parts[0].width},
                output_name);
  }

  std::mt19937_64 rng_;
  Network network_;
};

}  // namespace

int person_net_channels(int table_channels, double width_multiplier) {
  // floor(x + 0.5), as tools/train_person_model.py rounds.
  const int eighths = static_cast<int>(std::floor(table_channels * width_multiplier / 8.0 + 0.5));
  return std::max(8, eighths * 8);
}

const std::vector<std::string>& person_net_stage_names() {
  static const std::vector<std::string> names{"s1", "s2", "s3", "s4", "at", "fusion", "logits"};
  return names;
}

Network build_person_net(const PersonNetConfig& config) {
  const auto bad = [](const std::string& what) { throw Error("builtin:person_net: " + what); };
  if (config.input_height < 16 || config.input_width < 16 || config.input_height % 16 != 0 ||
      config.input_width % 16 != 0)
    bad("input size " + std::to_string(config.input_height) + "x" +
        std::to_string(config.input_width) + " must be positive multiples of 16");
  if (!(config.width_multiplier > 0.0) || config.width_multiplier > 16.0)
    bad("width multiplier " + std::to_string(config.width_multiplier) + " must be in (0, 16]");
  if (config.classes < 1 || config.classes > 1024)
    bad("class count " + std::to_string(config.classes) + " must be in [1, 1024]");

  const auto ch = [&](int table_channels) {
    return person_net_channels(table_channels, config.width_multiplier);
  };
  PersonNetBuilder b(config);
  const Value image = b.input(3, config.input_height, config.input_width);
  // Table 1: k = 3 everywhere, the first layer of each stage with stride 2, r = 1.
  const Value s1 = b.cbr6(b.cbr6(image, ch(32), 2, "s1.0"), ch(32), 1, "s1.1", "s1");
  const Value s2 = b.cbr6(b.cbr6(s1, ch(64), 2, "s2.0"), ch(64), 1, "s2.1", "s2");
  const Value s3 = b.stdcl(b.stdcl(s2, ch(128), 2, "s3.0"), ch(128), 1, "s3.1", "s3");
  const Value s4 = b.stdcl(b.stdcl(s3, ch(256), 2, "s4.0"), ch(256), 1, "s4.1", "s4");
  const Value at = b.attention(s4, "at", "at");
  const Value fused = b.fusion(s2, at, ch(64), "fusion", "fusion");
  const Value scores = b.classifier(fused, config.classes, "classifier");
  const Value logits =
      b.resize(scores, config.input_height, config.input_width, "upsample", "logits");
  return b.finish(logits);
}

}  // namespace vkslam::cnn
