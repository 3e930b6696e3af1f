#include "pipelines/cnn/segnet.hpp"

#include <array>
#include <cmath>
#include <random>
#include <sstream>
#include <vector>

#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

// VGG16's convolutions and SegNet's mirrored decoder: name and output channels.
struct ConvPlan {
  const char* name;
  int channels;  // 0: the classes
};
constexpr std::array<ConvPlan, 26> kPlan = {{
    {"conv1_1", 64},    {"conv1_2", 64},    {"conv2_1", 128},   {"conv2_2", 128},
    {"conv3_1", 256},   {"conv3_2", 256},   {"conv3_3", 256},   {"conv4_1", 512},
    {"conv4_2", 512},   {"conv4_3", 512},   {"conv5_1", 512},   {"conv5_2", 512},
    {"conv5_3", 512},   {"conv5_3_D", 512}, {"conv5_2_D", 512}, {"conv5_1_D", 512},
    {"conv4_3_D", 512}, {"conv4_2_D", 512}, {"conv4_1_D", 256}, {"conv3_3_D", 256},
    {"conv3_2_D", 256}, {"conv3_1_D", 128}, {"conv2_2_D", 128}, {"conv2_1_D", 64},
    {"conv1_2_D", 64},  {"conv1_1_D", 0},
}};

std::vector<std::string> split_modes(const std::string& modes) {
  std::vector<std::string> out;
  std::stringstream in(modes);
  std::string mode;
  while (std::getline(in, mode, '-')) {
    if (mode != "00" && mode != "01" && mode != "10" && mode != "11") {
      throw Error("SegNet: mode '" + mode + "' in \"" + modes + "\" is not 00, 01, 10 or 11");
    }
    out.push_back(mode);
  }
  return out;
}

}  // namespace

Network build_segnet(const SegNetOptions& options) {
  const std::vector<std::string> modes = split_modes(options.modes);
  if (modes.size() != kPlan.size()) {
    throw Error("SegNet: the mode sequence has " + std::to_string(modes.size()) +
                " modes, SegNet has " + std::to_string(kPlan.size()) + " convolutions");
  }
  if (options.classes < 1 || options.channel_divisor < 1 || 64 % options.channel_divisor) {
    throw Error("SegNet: classes must be positive and the channel divisor divide 64");
  }
  if (options.height < 32 || options.width < 32) {
    throw Error("SegNet: input " + std::to_string(options.width) + "x" +
                std::to_string(options.height) + " is too small for five 2x2 poolings (32x32)");
  }
  std::mt19937 rng(options.seed);
  Network net;
  net.name = "builtin:segnet";
  int h = options.height, w = options.width, c = 3;
  int x = net.add_tensor({"image", {1, c, h, w}, {}, false});
  net.inputs = {x};

  const auto constant = [&](const std::string& name, Shape shape, auto&& value) {
    Tensor t{name, shape, {}, true};
    t.data.resize(static_cast<std::size_t>(shape.elements()));
    for (float& v : t.data)
      v = value();
    return net.add_tensor(std::move(t));
  };
  const auto activation = [&](const std::string& name) {
    return net.add_tensor({name, {}, {}, false});
  };

  struct Pooled {
    int indices;
    Shape before;  // the shape the pooling saw, which its unpooling restores
    int number;
  };
  std::vector<Pooled> stack;
  int pools = 0;
  for (std::size_t i = 0; i < kPlan.size(); ++i) {
    const bool classifier = kPlan[i].channels == 0;
    const int c_out = classifier ? options.classes : kPlan[i].channels / options.channel_divisor;
    const std::string name = kPlan[i].name;
    std::normal_distribution<float> he(0.0f, std::sqrt(2.0f / float(c * 9)));
    std::uniform_real_distribution<float> small(-0.05f, 0.05f), around_one(0.5f, 1.5f);
    Layer conv;
    conv.type = OpType::Conv;
    conv.name = name;
    conv.kernel_h = conv.kernel_w = 3;
    conv.pad_top = conv.pad_left = conv.pad_bottom = conv.pad_right = 1;
    conv.inputs = {x, constant(name + ".weight", {c_out, c, 3, 3}, [&] { return he(rng); }),
                   constant(name + ".bias", {1, c_out, 1, 1}, [&] { return small(rng); })};
    x = activation(name);
    conv.outputs = {x};
    net.layers.push_back(conv);
    c = c_out;
    if (!classifier) {
      Layer bn;
      bn.type = OpType::BatchNorm;
      bn.name = name + "_bn";
      bn.activation = Activation::Relu;
      const Shape per_channel{1, c, 1, 1};
      bn.inputs = {x, constant(bn.name + ".scale", per_channel, [&] { return around_one(rng); }),
                   constant(bn.name + ".bias", per_channel, [&] { return small(rng); }),
                   constant(bn.name + ".mean", per_channel, [&] { return small(rng); }),
                   constant(bn.name + ".var", per_channel, [&] { return around_one(rng); })};
      x = activation(bn.name);
      bn.outputs = {x};
      net.layers.push_back(bn);
    }
    const auto pool = [&] {
      Layer p;
      p.type = OpType::MaxPool;
      p.name = "pool" + std::to_string(++pools);
      p.kernel_h = p.kernel_w = p.stride_h = p.stride_w = 2;
      p.inputs = {x};
      const Shape before{1, c, h, w};
      h /= 2;
      w /= 2;
      x = activation(p.name);
      p.outputs = {x, activation(p.name + ".indices")};
      net.layers.push_back(p);
      stack.push_back({p.outputs[1], before, pools});
    };
    const auto unpool = [&] {
      if (stack.empty()) {
        throw Error("SegNet: mode 10 at " + name + " has no pooling left to undo");
      }
      const Pooled pooled = stack.back();
      stack.pop_back();
      Layer u;
      u.type = OpType::MaxUnpool;
      u.name = "upsample" + std::to_string(pooled.number);
      u.kernel_h = u.kernel_w = u.stride_h = u.stride_w = 2;
      u.inputs = {x, pooled.indices};
      u.output_shape = Shape{1, c, pooled.before.h, pooled.before.w};
      if (pooled.before.c != c) {
        throw Error("SegNet: " + u.name + " gets " + std::to_string(c) +
                    " channels, its pooling had " + std::to_string(pooled.before.c));
      }
      h = pooled.before.h;
      w = pooled.before.w;
      x = activation(u.name);
      u.outputs = {x};
      net.layers.push_back(u);
    };
    if (modes[i] == "01")
      pool();
    if (modes[i] == "11") {
      pool();
      unpool();
    }
    if (modes[i] == "10")
      unpool();
  }
  if (!stack.empty()) {
    throw Error("SegNet: " + std::to_string(stack.size()) + " poolings are never unpooled");
  }
  net.outputs = {x};
  infer_shapes(net);
  return net;
}

}  // namespace vkslam::cnn
