#include "pipelines/cnn/network.hpp"

#include <cmath>
#include <sstream>

#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

std::string describe(const Shape& s) {
  std::ostringstream out;
  out << s.n << "x" << s.c << "x" << s.h << "x" << s.w;
  return out.str();
}

class LayerChecker {
 public:
  LayerChecker(Network& network, const Layer& layer) : network_(network), layer_(layer) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(network_.name + ": layer '" + layer_.name + "' (" + op_name(layer_.type) +
                "): " + what);
  }
  void require(bool condition, const std::string& what) const {
    if (!condition)
      fail(what);
  }
  void counts(std::size_t min_inputs, std::size_t max_inputs, std::size_t min_outputs,
              std::size_t max_outputs) const {
    const auto in = layer_.inputs.size();
    const auto out = layer_.outputs.size();
    require(in >= min_inputs && in <= max_inputs,
            "takes " + std::to_string(min_inputs) +
                (max_inputs > min_inputs ? " to " + std::to_string(max_inputs) : std::string()) +
                " inputs, has " + std::to_string(in));
    require(out >= min_outputs && out <= max_outputs,
            "gives " + std::to_string(min_outputs) +
                (max_outputs > min_outputs ? " to " + std::to_string(max_outputs) : std::string()) +
                " outputs, has " + std::to_string(out));
    for (int t : layer_.inputs)
      index_ok(t);
    for (int t : layer_.outputs) {
      index_ok(t);
      require(!network_.tensors[t].constant,
              "writes constant tensor '" + network_.tensors[t].name + "'");
    }
  }
  const Shape& input(std::size_t i) const { return network_.tensors[layer_.inputs[i]].shape; }
  const Tensor& input_tensor(std::size_t i) const { return network_.tensors[layer_.inputs[i]]; }
  void constant_input(std::size_t i, const Shape& expected, const char* role) const {
    const Tensor& t = input_tensor(i);
    require(t.constant, std::string(role) + " '" + t.name + "' is not a constant tensor");
    require(t.shape == expected, std::string(role) + " '" + t.name + "' is " + describe(t.shape) +
                                     ", expected " + describe(expected));
    require(static_cast<std::int64_t>(t.data.size()) == t.shape.elements(),
            std::string(role) + " '" + t.name + "' holds " + std::to_string(t.data.size()) +
                " values for shape " + describe(t.shape));
  }
  void set_output(std::size_t i, const Shape& shape) const {
    require(
        shape.c > 0 && shape.h > 0 && shape.w > 0,
        "output '" + network_.tensors[layer_.outputs[i]].name + "' would be " + describe(shape));
    network_.tensors[layer_.outputs[i]].shape = shape;
  }
  void window_ok() const {
    require(layer_.kernel_h > 0 && layer_.kernel_w > 0, "kernel size must be positive");
    require(layer_.stride_h > 0 && layer_.stride_w > 0, "stride must be positive");
    require(layer_.dilation_h > 0 && layer_.dilation_w > 0, "dilation must be positive");
    require(layer_.pad_top >= 0 && layer_.pad_left >= 0 && layer_.pad_bottom >= 0 &&
                layer_.pad_right >= 0,
            "padding must not be negative");
  }
  // The output size of a window sliding over `size` (floor mode).
  int windowed(int size, int kernel, int stride, int dilation, int pad_before,
               int pad_after) const {
    const int span = dilation * (kernel - 1) + 1;
    const int padded = size + pad_before + pad_after;
    require(padded >= span, "window of " + std::to_string(span) + " does not fit input of " +
                                std::to_string(size) + " with padding");
    return (padded - span) / stride + 1;
  }

 private:
  void index_ok(int t) const {
    require(
        t >= 0 && t < static_cast<int>(network_.tensors.size()),
        "refers to tensor " + std::to_string(t) + " of " + std::to_string(network_.tensors.size()));
  }
  Network& network_;
  const Layer& layer_;
};

void infer_layer(Network& network, const Layer& layer) {
  const LayerChecker check(network, layer);
  switch (layer.type) {
    case OpType::Conv: {
      check.counts(2, 3, 1, 1);
      check.window_ok();
      const Shape x = check.input(0);
      check.require(layer.groups > 0 && x.c % layer.groups == 0,
                    "input channels " + std::to_string(x.c) + " not divisible by groups " +
                        std::to_string(layer.groups));
      const int c_out = check.input_tensor(1).shape.n;
      check.require(c_out > 0 && c_out % layer.groups == 0,
                    "output channels " + std::to_string(c_out) + " not divisible by groups " +
                        std::to_string(layer.groups));
      check.constant_input(1, {c_out, x.c / layer.groups, layer.kernel_h, layer.kernel_w},
                           "weight");
      if (layer.inputs.size() == 3)
        check.constant_input(2, {1, c_out, 1, 1}, "bias");
      check.set_output(0, {1, c_out,
                           check.windowed(x.h, layer.kernel_h, layer.stride_h, layer.dilation_h,
                                          layer.pad_top, layer.pad_bottom),
                           check.windowed(x.w, layer.kernel_w, layer.stride_w, layer.dilation_w,
                                          layer.pad_left, layer.pad_right)});
      return;
    }
    case OpType::ConvTranspose: {
      check.counts(2, 3, 1, 1);
      check.window_ok();
      const Shape x = check.input(0);
      check.require(layer.groups > 0 && x.c % layer.groups == 0,
                    "input channels " + std::to_string(x.c) + " not divisible by groups " +
                        std::to_string(layer.groups));
      const int c_out = check.input_tensor(1).shape.c * layer.groups;
      check.constant_input(1, {x.c, c_out / layer.groups, layer.kernel_h, layer.kernel_w},
                           "weight");
      if (layer.inputs.size() == 3)
        check.constant_input(2, {1, c_out, 1, 1}, "bias");
      check.require(layer.output_padding_h >= 0 && layer.output_padding_w >= 0 &&
                        layer.output_padding_h < std::max(layer.stride_h, layer.dilation_h) &&
                        layer.output_padding_w < std::max(layer.stride_w, layer.dilation_w),
                    "output padding must be below the stride or the dilation");
      const auto size = [&](int in, int k, int s, int d, int pb, int pa, int op) {
        return (in - 1) * s - pb - pa + d * (k - 1) + op + 1;
      };
      check.set_output(0, {1, c_out,
                           size(x.h, layer.kernel_h, layer.stride_h, layer.dilation_h,
                                layer.pad_top, layer.pad_bottom, layer.output_padding_h),
                           size(x.w, layer.kernel_w, layer.stride_w, layer.dilation_w,
                                layer.pad_left, layer.pad_right, layer.output_padding_w)});
      return;
    }
    case OpType::BatchNorm: {
      check.counts(5, 5, 1, 1);
      const Shape x = check.input(0);
      for (std::size_t i = 1; i < 5; ++i) {
        static constexpr const char* roles[] = {"", "scale", "bias", "mean", "variance"};
        check.constant_input(i, {1, x.c, 1, 1}, roles[i]);
      }
      check.require(layer.epsilon >= 0, "epsilon must not be negative");
      check.set_output(0, x);
      return;
    }
    case OpType::Activation:
      check.counts(1, 1, 1, 1);
      check.require(layer.activation != Activation::None, "has no activation");
      check.set_output(0, check.input(0));
      return;
    case OpType::MaxPool:
    case OpType::AveragePool: {
      check.counts(1, 1, 1, layer.type == OpType::MaxPool ? 2 : 1);
      check.window_ok();
      check.require(layer.dilation_h == 1 && layer.dilation_w == 1, "pooling is not dilated");
      check.require(layer.pad_top < layer.kernel_h && layer.pad_bottom < layer.kernel_h &&
                        layer.pad_left < layer.kernel_w && layer.pad_right < layer.kernel_w,
                    "padding must be smaller than the window");
      const Shape x = check.input(0);
      const Shape y{
          1, x.c,
          check.windowed(x.h, layer.kernel_h, layer.stride_h, 1, layer.pad_top, layer.pad_bottom),
          check.windowed(x.w, layer.kernel_w, layer.stride_w, 1, layer.pad_left, layer.pad_right)};
      for (std::size_t i = 0; i < layer.outputs.size(); ++i)
        check.set_output(i, y);
      return;
    }
    case OpType::MaxUnpool: {
      check.counts(2, 2, 1, 1);
      check.window_ok();
      const Shape x = check.input(0);
      check.require(check.input(1) == x,
                    "indices " + describe(check.input(1)) + " do not match values " + describe(x));
      Shape y{1, x.c,
              (x.h - 1) * layer.stride_h - layer.pad_top - layer.pad_bottom + layer.kernel_h,
              (x.w - 1) * layer.stride_w - layer.pad_left - layer.pad_right + layer.kernel_w};
      if (layer.output_shape) {
        check.require(layer.output_shape->c == x.c, "output shape changes the channel count");
        y = *layer.output_shape;
        y.n = 1;
      }
      check.set_output(0, y);
      return;
    }
    case OpType::GlobalAveragePool:
      check.counts(1, 1, 1, 1);
      check.set_output(0, {1, check.input(0).c, 1, 1});
      return;
    case OpType::Resize: {
      check.counts(1, 1, 1, 1);
      check.require(layer.output_shape.has_value(), "has no output size");
      check.set_output(0, {1, check.input(0).c, layer.output_shape->h, layer.output_shape->w});
      return;
    }
    case OpType::Concat: {
      check.counts(1, 64, 1, 1);
      Shape y = check.input(0);
      for (std::size_t i = 1; i < layer.inputs.size(); ++i) {
        const Shape& s = check.input(i);
        check.require(s.h == y.h && s.w == y.w, "input " + std::to_string(i) + " is " +
                                                    describe(s) + ", input 0 " +
                                                    describe(check.input(0)));
        y.c += s.c;
      }
      y.n = 1;
      check.set_output(0, y);
      return;
    }
    case OpType::Add:
    case OpType::Mul: {
      check.counts(2, 2, 1, 1);
      const Shape a = check.input(0);
      const Shape& b = check.input(1);
      check.require(
          b.c == a.c && ((b.h == a.h && b.w == a.w) || (b.h == 1 && b.w == 1)),
          "second input " + describe(b) + " neither matches nor broadcasts over " + describe(a));
      check.set_output(0, a);
      return;
    }
    case OpType::FullyConnected: {
      check.counts(2, 3, 1, 1);
      const Shape x = check.input(0);
      const int c_out = check.input_tensor(1).shape.n;
      check.constant_input(1, {c_out, static_cast<int>(x.elements() / x.n), 1, 1}, "weight");
      if (layer.inputs.size() == 3)
        check.constant_input(2, {1, c_out, 1, 1}, "bias");
      check.set_output(0, {1, c_out, 1, 1});
      return;
    }
    case OpType::ArgMax: {
      check.counts(1, 1, 1, 1);
      const Shape x = check.input(0);
      check.set_output(0, {1, 1, x.h, x.w});
      return;
    }
  }
  check.fail("unknown operator");
}

int use_count(const Network& network, int tensor) {
  int uses = 0;
  for (const Layer& layer : network.layers)
    for (int t : layer.inputs)
      uses += t == tensor;
  for (int t : network.outputs)
    uses += t == tensor;
  return uses;
}

// A tensor of its own for `tensor`'s values, so that folding never changes a weight another layer
// shares.
int owned_constant(Network& network, int tensor) {
  if (use_count(network, tensor) == 1)
    return tensor;
  Tensor copy = network.tensors[tensor];
  copy.name += "/folded";
  return network.add_tensor(std::move(copy));
}

}  // namespace

int Network::add_tensor(Tensor tensor) {
  tensors.push_back(std::move(tensor));
  return static_cast<int>(tensors.size()) - 1;
}

void infer_shapes(Network& network) {
  const auto tensor_count = static_cast<int>(network.tensors.size());
  std::vector<bool> known(network.tensors.size(), false);
  for (int t = 0; t < tensor_count; ++t)
    known[t] = network.tensors[t].constant;
  for (int t : network.inputs) {
    if (t < 0 || t >= tensor_count)
      throw Error(network.name + ": input refers to tensor " + std::to_string(t));
    const Shape& s = network.tensors[t].shape;
    if (s.n != 1 || s.c <= 0 || s.h <= 0 || s.w <= 0)
      throw Error(network.name + ": input '" + network.tensors[t].name + "' has shape " +
                  describe(s) + " (need a batch of one and positive sizes)");
    known[t] = true;
  }
  for (const Layer& layer : network.layers) {
    for (int t : layer.inputs)
      if (t >= 0 && t < tensor_count && !known[t])
        throw Error(network.name + ": layer '" + layer.name + "' (" + op_name(layer.type) +
                    ") reads tensor '" + network.tensors[t].name + "' before any layer writes it");
    infer_layer(network, layer);
    for (int t : layer.outputs)
      known[t] = true;
  }
  for (int t : network.outputs)
    if (t < 0 || t >= tensor_count || !known[t])
      throw Error(network.name + ": output " + std::to_string(t) + " is never written");
}

void fold_batch_norm(Network& network) {
  std::vector<Layer> kept;
  kept.reserve(network.layers.size());
  for (const Layer& bn : network.layers) {
    if (bn.type != OpType::BatchNorm) {
      kept.push_back(bn);
      continue;
    }
    Layer* conv = nullptr;
    for (Layer& candidate : kept)
      if (candidate.outputs.size() == 1 && candidate.outputs[0] == bn.inputs[0])
        conv = &candidate;
    const bool foldable =
        conv != nullptr && (conv->type == OpType::Conv || conv->type == OpType::ConvTranspose) &&
        conv->activation == Activation::None && use_count(network, bn.inputs[0]) == 1;
    if (!foldable) {
      kept.push_back(bn);
      continue;
    }
    // Copies: adding tensors below may move the tensor list.
    const std::vector<float> scale = network.tensors[bn.inputs[1]].data;
    const std::vector<float> shift = network.tensors[bn.inputs[2]].data;
    const std::vector<float> mean = network.tensors[bn.inputs[3]].data;
    const std::vector<float> variance = network.tensors[bn.inputs[4]].data;
    const int c_out = static_cast<int>(scale.size());
    std::vector<double> gain(c_out);
    for (int o = 0; o < c_out; ++o)
      gain[o] = scale[o] / std::sqrt(static_cast<double>(variance[o]) + bn.epsilon);

    const int weight = owned_constant(network, conv->inputs[1]);
    conv->inputs[1] = weight;
    Tensor& w = network.tensors[weight];
    const std::int64_t per_row = std::int64_t{w.shape.c} * w.shape.h * w.shape.w;
    const std::int64_t taps = std::int64_t{w.shape.h} * w.shape.w;
    for (int i = 0; i < w.shape.n; ++i) {
      for (std::int64_t k = 0; k < per_row; ++k) {
        // Conv: row i is output channel i. ConvTranspose: row i is input channel i, and its
        // column j (of C_out / groups) feeds output channel group(i) * (C_out / groups) + j.
        int o = i;
        if (conv->type == OpType::ConvTranspose) {
          const int in_per_group = w.shape.n / conv->groups;
          o = (i / in_per_group) * w.shape.c + static_cast<int>(k / taps);
        }
        float& value = w.data[static_cast<std::size_t>(i * per_row + k)];
        value = static_cast<float>(value * gain[o]);
      }
    }
    if (conv->inputs.size() < 3) {
      conv->inputs.push_back(network.add_tensor(
          {conv->name + "/bias", {1, c_out, 1, 1}, std::vector<float>(c_out, 0.0f), true}));
    } else {
      conv->inputs[2] = owned_constant(network, conv->inputs[2]);
    }
    auto& bias = network.tensors[conv->inputs[2]].data;
    for (int o = 0; o < c_out; ++o)
      bias[o] = static_cast<float>((bias[o] - static_cast<double>(mean[o])) * gain[o] + shift[o]);
    conv->outputs[0] = bn.outputs[0];
    conv->activation = bn.activation;
  }
  network.layers = std::move(kept);
}

const char* op_name(OpType type) {
  switch (type) {
    case OpType::Conv:
      return "Conv";
    case OpType::ConvTranspose:
      return "ConvTranspose";
    case OpType::BatchNorm:
      return "BatchNorm";
    case OpType::Activation:
      return "Activation";
    case OpType::MaxPool:
      return "MaxPool";
    case OpType::MaxUnpool:
      return "MaxUnpool";
    case OpType::AveragePool:
      return "AveragePool";
    case OpType::GlobalAveragePool:
      return "GlobalAveragePool";
    case OpType::Resize:
      return "Resize";
    case OpType::Concat:
      return "Concat";
    case OpType::Add:
      return "Add";
    case OpType::Mul:
      return "Mul";
    case OpType::FullyConnected:
      return "FullyConnected";
    case OpType::ArgMax:
      return "ArgMax";
  }
  return "?";
}

const char* activation_name(Activation activation) {
  switch (activation) {
    case Activation::None:
      return "none";
    case Activation::Relu:
      return "relu";
    case Activation::Relu6:
      return "relu6";
    case Activation::HardSwish:
      return "hardswish";
    case Activation::Sigmoid:
      return "sigmoid";
  }
  return "?";
}

}  // namespace vkslam::cnn
