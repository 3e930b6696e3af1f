#include "pipelines/cnn/tflite_import.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <set>

#include "pipelines/cnn/import_support.hpp"
#include "pipelines/cnn/tflite/schema_generated.h"
#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::cnn {
namespace {

namespace tfl = vkslam::tflite;

// A PAD whose zeros a convolution after it takes over as its own padding.
struct PendingPad {
  int input = -1;  // the TFLite tensor PAD reads
  int top = 0, bottom = 0, left = 0, right = 0;
};

class TfliteImporter {
 public:
  TfliteImporter(const tfl::Model& model, std::string source)
      : model_(model), source_(std::move(source)) {}
  Network run();

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw Error(source_ + ": operator " + std::to_string(op_index_) + " (" + op_name_ +
                "): " + message);
  }

  // The TFLite tensor at operator input / output `i` (-1 where the slot is empty).
  int input_id(int i) const {
    const auto* inputs = op_->inputs();
    return inputs && static_cast<int>(inputs->size()) > i ? inputs->Get(i) : -1;
  }
  int output_id(int i) const {
    const auto* outputs = op_->outputs();
    if (!outputs || static_cast<int>(outputs->size()) <= i)
      fail("missing output " + std::to_string(i));
    return outputs->Get(i);
  }
  const tfl::Tensor& tensor(int id) const {
    if (id < 0 || id >= static_cast<int>(graph_->tensors()->size()))
      fail("refers to tensor " + std::to_string(id));
    return *graph_->tensors()->Get(id);
  }
  std::vector<int> dims(int id) const {
    const auto* shape = tensor(id).shape();
    return shape ? std::vector<int>(shape->begin(), shape->end()) : std::vector<int>{};
  }
  std::string tensor_name(int id) const {
    const auto* name = tensor(id).name();
    return name ? name->str() : "#" + std::to_string(id);
  }
  bool is_constant(int id) const { return constants_.count(id) > 0; }
  const std::vector<float>& constant(int id, const char* what) const {
    auto it = constants_.find(id);
    if (id < 0 || it == constants_.end())
      fail(std::string(what) + " is not a constant");
    return it->second;
  }
  // NHWC (or [N, C]) dims as the Network's NCHW shape.
  Shape nchw(int id) const {
    const std::vector<int> d = dims(id);
    for (int v : d)
      if (v < 1)
        fail("tensor '" + tensor_name(id) + "' has a dimension of " + std::to_string(v) +
             " (each must be at least 1)");
    if (d.size() == 4)
      return Shape{d[0], d[3], d[1], d[2]};
    if (d.size() == 2)
      return Shape{d[0], d[1], 1, 1};
    fail("tensor '" + tensor_name(id) + "' has rank " + std::to_string(d.size()) +
         " (expected NHWC or NC)");
  }
  int rank(int id) const { return static_cast<int>(dims(id).size()); }

  // The Network tensor holding TFLite tensor `id`'s values.
  int value(int id) const {
    if (pads_.count(id))
      fail("a PAD result feeds an operator that cannot absorb it as padding");
    auto it = value_of_.find(id);
    if (it == value_of_.end()) {
      if (is_constant(id))
        fail("constant '" + tensor_name(id) + "' where a computed tensor is expected");
      fail("tensor '" + tensor_name(id) + "' is read before any operator writes it");
    }
    return it->second;
  }
  int define(int id) {
    if (is_constant(id))
      fail("writes the constant '" + tensor_name(id) + "'");
    Tensor t;
    t.name = tensor_name(id);
    const int index = network_.add_tensor(std::move(t));
    value_of_[id] = index;
    return index;
  }
  int constant_tensor(const std::string& name, std::vector<float> data, Shape shape) {
    Tensor t;
    t.name = name;
    t.shape = shape;
    t.data = std::move(data);
    t.constant = true;
    return network_.add_tensor(std::move(t));
  }
  Layer& add_layer(OpType type, std::vector<int> inputs, std::vector<int> outputs,
                   Layer layer = {}) {
    layer.type = type;
    layer.name = network_.tensors[outputs[0]].name;
    layer.inputs = std::move(inputs);
    layer.outputs = std::move(outputs);
    network_.layers.push_back(std::move(layer));
    producer_[network_.layers.back().outputs[0]] = static_cast<int>(network_.layers.size()) - 1;
    return network_.layers.back();
  }

  Activation fused(tfl::ActivationFunctionType f) const {
    switch (f) {
      case tfl::ActivationFunctionType::NONE:
        return Activation::None;
      case tfl::ActivationFunctionType::RELU:
        return Activation::Relu;
      case tfl::ActivationFunctionType::RELU6:
        return Activation::Relu6;
      default:
        fail(std::string("fused activation ") + tfl::EnumNameActivationFunctionType(f) +
             " is not supported");
    }
  }
  // Runs `activation` on the operator's output: fused into `layer` where it can take one, else a
  // layer of its own writing output `id`.
  void finish_with_activation(int layer_tensor, Activation activation);

  // SAME padding of a forward window (TensorFlow puts the odd pixel after).
  std::array<int, 2> same(int in, int kernel, int stride, int dilation) const {
    if (stride < 1 || dilation < 1)
      fail("stride " + std::to_string(stride) + " and dilation " + std::to_string(dilation) +
           " must be at least 1");
    // In 64 bits: the sizes come from the file and may be anything up to INT_MAX.
    const std::int64_t out = (std::int64_t{in} + stride - 1) / stride;
    const std::int64_t total = std::max<std::int64_t>(
        (out - 1) * stride + (std::int64_t{kernel} - 1) * dilation + 1 - in, 0);
    if (total > std::numeric_limits<int>::max())
      fail("SAME padding of " + std::to_string(total) + " pixels is too large");
    return {static_cast<int>(total / 2), static_cast<int>(total - total / 2)};
  }

  void conv(bool depthwise);
  void transpose_conv(bool mediapipe);
  void fully_connected();
  void elementwise(OpType type, tfl::ActivationFunctionType activation);
  void activation(Activation activation);
  void pool(OpType type);
  void mean();
  void resize(bool bilinear);
  void concatenation();
  void pad();
  void reshape();
  void dequantize();

  const tfl::Model& model_;
  std::string source_;
  const tfl::SubGraph* graph_ = nullptr;
  const tfl::Operator* op_ = nullptr;
  int op_index_ = 0;
  std::string op_name_;
  Network network_;
  std::map<int, std::vector<float>> constants_;  // TFLite tensor -> float values, as stored
  std::map<int, int> value_of_;                  // TFLite tensor -> Network tensor
  std::map<int, int> readers_;   // TFLite tensor -> operators reading it (+ outputs)
  std::map<int, int> producer_;  // Network tensor -> layer writing it
  std::map<int, PendingPad> pads_;
};

Network TfliteImporter::run() {
  if (!model_.subgraphs() || model_.subgraphs()->size() == 0)
    throw Error(source_ + ": the model has no subgraph");
  if (model_.subgraphs()->size() > 1) {
    throw Error(source_ + ": the model has " + std::to_string(model_.subgraphs()->size()) +
                " subgraphs (control flow is not supported)");
  }
  graph_ = model_.subgraphs()->Get(0);
  if (!graph_->tensors() || !graph_->operators() || !graph_->inputs() || !graph_->outputs())
    throw Error(source_ + ": the subgraph lacks tensors, operators, inputs or outputs");
  network_.name = source_;

  // Constants: tensors whose buffer holds data.
  const auto* buffers = model_.buffers();
  for (int id = 0; id < static_cast<int>(graph_->tensors()->size()); ++id) {
    const tfl::Tensor& t = *graph_->tensors()->Get(id);
    if (t.buffer() == 0 || !buffers || t.buffer() >= buffers->size())
      continue;
    const auto* data = buffers->Get(t.buffer())->data();
    if (!data || data->size() == 0)
      continue;
    const std::string name = t.name() ? t.name()->str() : "?";
    std::int64_t count = 1;
    if (t.shape()) {
      for (int d : *t.shape()) {
        if (d < 0)
          throw Error(source_ + ": tensor '" + name + "' has a negative dimension");
        // Beyond the FlatBuffer's 2 GiB the data cannot hold it: stop before it overflows.
        count = std::min<std::int64_t>(count * d, std::int64_t{1} << 32);
      }
    }
    std::size_t element = 0;
    switch (t.type()) {
      case tfl::TensorType::FLOAT32:
        element = 4;
        break;
      case tfl::TensorType::FLOAT16:
      case tfl::TensorType::INT32:
        element = t.type() == tfl::TensorType::INT32 ? 4 : 2;
        break;
      case tfl::TensorType::INT64:
        element = 8;
        break;
      default:
        continue;  // quantized weights: the operator that reads them reports it
    }
    if (data->size() != element * static_cast<std::size_t>(count)) {
      throw Error(source_ + ": tensor '" + name + "' has " + std::to_string(data->size()) +
                  " bytes of data for " + std::to_string(count) + " elements");
    }
    std::vector<float> values(static_cast<std::size_t>(count));
    const std::uint8_t* bytes = data->data();
    for (std::int64_t i = 0; i < count; ++i) {
      switch (t.type()) {
        case tfl::TensorType::FLOAT32: {
          float v;
          std::memcpy(&v, bytes + i * 4, 4);
          values[i] = v;
          break;
        }
        case tfl::TensorType::FLOAT16: {
          std::uint16_t h;
          std::memcpy(&h, bytes + i * 2, 2);
          values[i] = half_to_float(h);
          break;
        }
        case tfl::TensorType::INT32: {
          std::int32_t v;
          std::memcpy(&v, bytes + i * 4, 4);
          values[i] = static_cast<float>(v);
          break;
        }
        default: {
          std::int64_t v;
          std::memcpy(&v, bytes + i * 8, 8);
          values[i] = static_cast<float>(v);
          break;
        }
      }
    }
    constants_[id] = std::move(values);
  }
  for (const auto* op : *graph_->operators())
    if (op->inputs())
      for (int id : *op->inputs())
        if (id >= 0)
          ++readers_[id];
  for (int id : *graph_->outputs())
    ++readers_[id];

  for (int id : *graph_->inputs()) {
    op_name_ = "input";
    const std::vector<int> d = dims(id);
    if (tensor(id).type() != tfl::TensorType::FLOAT32)
      throw Error(source_ + ": input '" + tensor_name(id) +
                  "' is not float32 (quantized models are not supported)");
    if (d.size() != 4 || d[0] != 1)
      throw Error(source_ + ": input '" + tensor_name(id) + "' is not a 1xHxWxC image");
    const int index = define(id);
    network_.tensors[index].shape = nchw(id);
    network_.inputs.push_back(index);
  }

  const auto* codes = model_.operator_codes();
  for (op_index_ = 0; op_index_ < static_cast<int>(graph_->operators()->size()); ++op_index_) {
    op_ = graph_->operators()->Get(op_index_);
    if (!codes || op_->opcode_index() >= codes->size()) {
      throw Error(source_ + ": operator " + std::to_string(op_index_) + " has no operator code");
    }
    const tfl::OperatorCode& code = *codes->Get(op_->opcode_index());
    // Models before schema version 3a keep the code in the 8-bit field only.
    const auto builtin = static_cast<tfl::BuiltinOperator>(
        std::max<int>(code.deprecated_builtin_code(), static_cast<int>(code.builtin_code())));
    const char* builtin_name = tfl::EnumNameBuiltinOperator(builtin);
    op_name_ = builtin == tfl::BuiltinOperator::CUSTOM && code.custom_code()
                   ? code.custom_code()->str()
                   : (builtin_name && *builtin_name ? builtin_name
                                                    : "builtin " + std::to_string(int(builtin)));
    using B = tfl::BuiltinOperator;
    switch (builtin) {
      case B::CONV_2D:
        conv(false);
        break;
      case B::DEPTHWISE_CONV_2D:
        conv(true);
        break;
      case B::TRANSPOSE_CONV:
        transpose_conv(false);
        break;
      case B::FULLY_CONNECTED:
        fully_connected();
        break;
      case B::ADD: {
        const auto* o = op_->builtin_options_as_AddOptions();
        elementwise(OpType::Add,
                    o ? o->fused_activation_function() : tfl::ActivationFunctionType::NONE);
        break;
      }
      case B::MUL: {
        const auto* o = op_->builtin_options_as_MulOptions();
        elementwise(OpType::Mul,
                    o ? o->fused_activation_function() : tfl::ActivationFunctionType::NONE);
        break;
      }
      case B::RELU:
        activation(Activation::Relu);
        break;
      case B::RELU6:
        activation(Activation::Relu6);
        break;
      case B::HARD_SWISH:
        activation(Activation::HardSwish);
        break;
      case B::LOGISTIC:
        activation(Activation::Sigmoid);
        break;
      case B::AVERAGE_POOL_2D:
        pool(OpType::AveragePool);
        break;
      case B::MAX_POOL_2D:
        pool(OpType::MaxPool);
        break;
      case B::MEAN:
        mean();
        break;
      case B::RESIZE_BILINEAR:
        resize(true);
        break;
      case B::RESIZE_NEAREST_NEIGHBOR:
        resize(false);
        break;
      case B::CONCATENATION:
        concatenation();
        break;
      case B::PAD:
        pad();
        break;
      case B::RESHAPE:
        reshape();
        break;
      case B::DEQUANTIZE:
        dequantize();
        break;
      case B::CUSTOM:
        if (op_name_ == "Convolution2DTransposeBias") {
          transpose_conv(true);
          break;
        }
        [[fallthrough]];
      default:
        throw Error(source_ + ": operator " + std::to_string(op_index_) + " '" + op_name_ +
                    "' is not supported");
    }
  }
  if (!pads_.empty()) {
    op_name_ = "PAD";
    throw Error(source_ + ": a PAD result ('" + tensor_name(pads_.begin()->first) +
                "') is never absorbed by a convolution after it");
  }
  for (int id : *graph_->outputs()) {
    auto it = value_of_.find(id);
    if (it == value_of_.end())
      throw Error(source_ + ": output '" + tensor_name(id) + "' is not computed");
    network_.outputs.push_back(it->second);
  }
  infer_shapes(network_);
  // Every tensor the Network computes must have the shape the TFLite model states for it.
  for (const auto& [id, index] : value_of_) {
    const std::vector<int> d = dims(id);
    if (d.size() != 4 && d.size() != 2)
      continue;
    const Shape expected = nchw(id);
    const Shape& got = network_.tensors[index].shape;
    if (got.elements() != expected.elements() || (d.size() == 4 && !(got == expected))) {
      throw Error(source_ + ": tensor '" + tensor_name(id) + "' comes out " +
                  std::to_string(got.c) + "x" + std::to_string(got.h) + "x" +
                  std::to_string(got.w) + " where the model says " + std::to_string(expected.c) +
                  "x" + std::to_string(expected.h) + "x" + std::to_string(expected.w));
    }
  }
  std::string name = std::filesystem::path(source_).stem().string();
  network_.name = name.empty() ? source_ : name;
  return std::move(network_);
}

void TfliteImporter::finish_with_activation(int layer_tensor, Activation activation) {
  if (activation == Activation::None)
    return;
  const int layer_index = producer_.at(layer_tensor);
  static const std::set<OpType> fusable{OpType::Conv, OpType::ConvTranspose, OpType::FullyConnected,
                                        OpType::Add,  OpType::Mul,           OpType::BatchNorm};
  if (fusable.count(network_.layers[layer_index].type) &&
      network_.layers[layer_index].activation == Activation::None) {
    network_.layers[layer_index].activation = activation;
    return;
  }
  // A layer that takes no activation writes a tensor of its own, and the activation runs after it.
  Tensor pre_activation;
  pre_activation.name = network_.tensors[layer_tensor].name + "/pre_activation";
  const int pre = network_.add_tensor(std::move(pre_activation));
  network_.layers[layer_index].outputs[0] = pre;
  producer_[pre] = layer_index;
  Layer act;
  act.activation = activation;
  add_layer(OpType::Activation, {pre}, {layer_tensor}, act);
}

void TfliteImporter::conv(bool depthwise) {
  int in_id = input_id(0);
  PendingPad extra;
  if (auto it = pads_.find(in_id); it != pads_.end()) {
    extra = it->second;
    if (--readers_[in_id] == 0)
      pads_.erase(it);
    in_id = extra.input;
  }
  const int x = value(in_id);
  const Shape in = nchw(in_id);
  const Shape padded = nchw(input_id(0));
  const std::vector<int> wd = dims(input_id(1));
  const std::vector<float>& w = constant(input_id(1), "the weight");
  if (wd.size() != 4)
    fail("the weight must have rank 4");
  Layer layer;
  tfl::Padding padding;
  tfl::ActivationFunctionType activation;
  int out_channels, kh = wd[1], kw = wd[2];
  std::vector<float> weight(w.size());
  if (!depthwise) {
    const auto* o = op_->builtin_options_as_Conv2DOptions();
    if (!o)
      fail("missing Conv2DOptions");
    padding = o->padding();
    activation = o->fused_activation_function();
    layer.stride_h = o->stride_h();
    layer.stride_w = o->stride_w();
    layer.dilation_h = o->dilation_h_factor();
    layer.dilation_w = o->dilation_w_factor();
    // OHWI -> OIHW
    out_channels = wd[0];
    const int ci = wd[3];
    if (ci <= 0 || in.c % ci != 0)
      fail("input channels " + std::to_string(in.c) + " do not divide into the weight's " +
           std::to_string(ci));
    layer.groups = in.c / ci;
    for (int o_ = 0; o_ < out_channels; ++o_)
      for (int y = 0; y < kh; ++y)
        for (int x_ = 0; x_ < kw; ++x_)
          for (int i = 0; i < ci; ++i)
            weight[((std::size_t(o_) * ci + i) * kh + y) * kw + x_] =
                w[((std::size_t(o_) * kh + y) * kw + x_) * ci + i];
    std::vector<int> inputs{x, constant_tensor(tensor_name(input_id(1)), std::move(weight),
                                               Shape{out_channels, ci, kh, kw})};
    if (input_id(2) >= 0)
      inputs.push_back(constant_tensor(tensor_name(input_id(2)), constant(input_id(2), "the bias"),
                                       Shape{1, out_channels, 1, 1}));
    layer.inputs = std::move(inputs);
  } else {
    const auto* o = op_->builtin_options_as_DepthwiseConv2DOptions();
    if (!o)
      fail("missing DepthwiseConv2DOptions");
    padding = o->padding();
    activation = o->fused_activation_function();
    layer.stride_h = o->stride_h();
    layer.stride_w = o->stride_w();
    layer.dilation_h = o->dilation_h_factor();
    layer.dilation_w = o->dilation_w_factor();
    // 1HWO -> O1HW, groups = C_in
    if (wd[0] != 1)
      fail("a depthwise weight must be 1xHxWxC");
    out_channels = wd[3];
    if (out_channels % in.c != 0)
      fail("output channels are not a multiple of the input channels");
    layer.groups = in.c;
    for (int o_ = 0; o_ < out_channels; ++o_)
      for (int y = 0; y < kh; ++y)
        for (int x_ = 0; x_ < kw; ++x_)
          weight[(std::size_t(o_) * kh + y) * kw + x_] =
              w[(std::size_t(y) * kw + x_) * out_channels + o_];
    std::vector<int> inputs{x, constant_tensor(tensor_name(input_id(1)), std::move(weight),
                                               Shape{out_channels, 1, kh, kw})};
    if (input_id(2) >= 0)
      inputs.push_back(constant_tensor(tensor_name(input_id(2)), constant(input_id(2), "the bias"),
                                       Shape{1, out_channels, 1, 1}));
    layer.inputs = std::move(inputs);
  }
  layer.kernel_h = kh;
  layer.kernel_w = kw;
  if (padding == tfl::Padding::SAME) {
    const auto py = same(padded.h, kh, layer.stride_h, layer.dilation_h);
    const auto px = same(padded.w, kw, layer.stride_w, layer.dilation_w);
    layer.pad_top = py[0];
    layer.pad_bottom = py[1];
    layer.pad_left = px[0];
    layer.pad_right = px[1];
  }
  layer.pad_top += extra.top;
  layer.pad_bottom += extra.bottom;
  layer.pad_left += extra.left;
  layer.pad_right += extra.right;
  const int y = define(output_id(0));
  layer.activation = fused(activation);
  std::vector<int> inputs = layer.inputs;
  add_layer(OpType::Conv, std::move(inputs), {y}, layer);
}

// TRANSPOSE_CONV (inputs: output shape, OHWI weight, input, optional bias) and MediaPipe's
// Convolution2DTransposeBias (inputs: input, OHWI weight, bias; custom options: three int32,
// padding (1 SAME, 2 VALID), stride_w, stride_h).
void TfliteImporter::transpose_conv(bool mediapipe) {
  const int in_id = mediapipe ? input_id(0) : input_id(2);
  const int w_id = input_id(1);
  const int b_id = mediapipe ? input_id(2) : input_id(3);
  const int x = value(in_id);
  const Shape in = nchw(in_id);
  const Shape out = nchw(output_id(0));
  const std::vector<int> wd = dims(w_id);
  const std::vector<float>& w = constant(w_id, "the weight");
  if (wd.size() != 4)
    fail("the weight must have rank 4");
  const int co = wd[0], kh = wd[1], kw = wd[2], ci = wd[3];
  if (ci != in.c || co != out.c)
    fail("the weight's channels disagree with the input and output");
  bool same_padding;
  Layer layer;
  tfl::ActivationFunctionType activation = tfl::ActivationFunctionType::NONE;
  if (mediapipe) {
    const auto* options = op_->custom_options();
    if (!options || options->size() < 12)
      fail("custom options must hold padding, stride_w and stride_h (12 bytes)");
    std::int32_t fields[3];
    std::memcpy(fields, options->data(), sizeof fields);
    if (fields[0] != 1 && fields[0] != 2)
      fail("unknown padding " + std::to_string(fields[0]));
    same_padding = fields[0] == 1;
    layer.stride_w = fields[1];
    layer.stride_h = fields[2];
  } else {
    const auto* o = op_->builtin_options_as_TransposeConvOptions();
    if (!o)
      fail("missing TransposeConvOptions");
    same_padding = o->padding() == tfl::Padding::SAME;
    layer.stride_w = o->stride_w();
    layer.stride_h = o->stride_h();
    activation = o->fused_activation_function();
  }
  if (layer.stride_h < 1 || layer.stride_w < 1)
    fail("strides must be positive");
  layer.kernel_h = kh;
  layer.kernel_w = kw;
  // Output pixel o receives input pixel i through tap k where o = i * stride - pad_before + k;
  // the output size is the model's, so the padding after (or output padding) makes up the rest.
  auto solve = [&](int in_size, int k, int s, int out_size, int& before, int& after,
                   int& output_padding) {
    const int total = (in_size - 1) * s + k - out_size;
    if (total >= 0) {
      before = same_padding ? total / 2 : 0;
      after = total - before;
    } else {
      output_padding = -total;
    }
  };
  solve(in.h, kh, layer.stride_h, out.h, layer.pad_top, layer.pad_bottom, layer.output_padding_h);
  solve(in.w, kw, layer.stride_w, out.w, layer.pad_left, layer.pad_right, layer.output_padding_w);
  // OHWI -> ONNX [C_in, C_out, kH, kW]
  std::vector<float> weight(w.size());
  for (int o = 0; o < co; ++o)
    for (int y = 0; y < kh; ++y)
      for (int x_ = 0; x_ < kw; ++x_)
        for (int i = 0; i < ci; ++i)
          weight[((std::size_t(i) * co + o) * kh + y) * kw + x_] =
              w[((std::size_t(o) * kh + y) * kw + x_) * ci + i];
  std::vector<int> inputs{
      x, constant_tensor(tensor_name(w_id), std::move(weight), Shape{ci, co, kh, kw})};
  if (b_id >= 0)
    inputs.push_back(
        constant_tensor(tensor_name(b_id), constant(b_id, "the bias"), Shape{1, co, 1, 1}));
  layer.activation = fused(activation);
  const int y = define(output_id(0));
  add_layer(OpType::ConvTranspose, std::move(inputs), {y}, layer);
}

void TfliteImporter::fully_connected() {
  const auto* o = op_->builtin_options_as_FullyConnectedOptions();
  const int x = value(input_id(0));
  const std::vector<int> wd = dims(input_id(1));
  const std::vector<float>& w = constant(input_id(1), "the weight");
  if (wd.size() != 2)
    fail("the weight must be a matrix");
  if (o && o->weights_format() != 0)
    fail("shuffled weights are not supported");
  const int out_features = wd[0], in_features = wd[1];
  // TFLite flattens NHWC (h, w, c order); the Network flattens NCHW (c, h, w order).
  const Shape x_shape = network_.tensors[x].shape;
  const int c = x_shape.c, h = x_shape.h, wdt = x_shape.w;
  if (std::int64_t{c} * h * wdt != in_features)
    fail("the weight's input size disagrees with the input");
  std::vector<float> weight(w.size());
  for (int of = 0; of < out_features; ++of)
    for (int ch = 0; ch < c; ++ch)
      for (int y = 0; y < h; ++y)
        for (int xx = 0; xx < wdt; ++xx)
          weight[std::size_t(of) * in_features + (std::size_t(ch) * h + y) * wdt + xx] =
              w[std::size_t(of) * in_features + (std::size_t(y) * wdt + xx) * c + ch];
  std::vector<int> inputs{x, constant_tensor(tensor_name(input_id(1)), std::move(weight),
                                             Shape{out_features, in_features, 1, 1})};
  if (input_id(2) >= 0)
    inputs.push_back(constant_tensor(tensor_name(input_id(2)), constant(input_id(2), "the bias"),
                                     Shape{1, out_features, 1, 1}));
  const int y = define(output_id(0));
  Layer layer;
  layer.activation = fused(o ? o->fused_activation_function() : tfl::ActivationFunctionType::NONE);
  add_layer(OpType::FullyConnected, std::move(inputs), {y}, layer);
}

void TfliteImporter::elementwise(OpType type, tfl::ActivationFunctionType activation) {
  int a_id = input_id(0), b_id = input_id(1);
  if (is_constant(a_id))
    std::swap(a_id, b_id);
  int b;
  if (is_constant(b_id)) {
    const std::vector<float>& c = constant(b_id, "the operand");
    const Shape shape = nchw(a_id);
    std::vector<float> per_channel(shape.c);
    if (c.size() == 1) {
      std::fill(per_channel.begin(), per_channel.end(), c[0]);
    } else if (static_cast<int>(c.size()) == shape.c) {
      per_channel = c;  // [C], [1, C] or [1, 1, 1, C]: the channel is the last axis
    } else {
      fail("a constant operand that is not one value or one per channel");
    }
    b = constant_tensor(tensor_name(b_id), std::move(per_channel), Shape{1, shape.c, 1, 1});
  } else {
    // The Network broadcasts its second operand: put the [1, 1, 1, C] one there.
    if (nchw(a_id).elements() < nchw(b_id).elements())
      std::swap(a_id, b_id);
    b = value(b_id);
  }
  const int a = value(a_id);
  const int y = define(output_id(0));
  Layer layer;
  layer.activation = fused(activation);
  add_layer(type, {a, b}, {y}, layer);
}

void TfliteImporter::activation(Activation activation) {
  const int in_id = input_id(0);
  const int x = value(in_id);
  auto it = producer_.find(x);
  const bool graph_output = std::find(graph_->outputs()->begin(), graph_->outputs()->end(),
                                      in_id) != graph_->outputs()->end();
  if (it != producer_.end() && readers_[in_id] == 1 && !graph_output) {
    Layer& layer = network_.layers[it->second];
    static const std::set<OpType> fusable{
        OpType::Conv, OpType::ConvTranspose, OpType::FullyConnected,
        OpType::Add,  OpType::Mul,           OpType::BatchNorm};
    if (fusable.count(layer.type) && layer.activation == Activation::None) {
      layer.activation = activation;
      network_.tensors[x].name = tensor_name(output_id(0));
      value_of_[output_id(0)] = x;
      return;
    }
  }
  const int y = define(output_id(0));
  Layer layer;
  layer.activation = activation;
  add_layer(OpType::Activation, {x}, {y}, layer);
}

void TfliteImporter::pool(OpType type) {
  const auto* o = op_->builtin_options_as_Pool2DOptions();
  if (!o)
    fail("missing Pool2DOptions");
  const int in_id = input_id(0);
  const int x = value(in_id);
  const Shape in = nchw(in_id);
  const int y = define(output_id(0));
  const int kh = o->filter_height(), kw = o->filter_width();
  if (type == OpType::AveragePool && kh == in.h && kw == in.w &&
      o->padding() == tfl::Padding::VALID) {
    add_layer(OpType::GlobalAveragePool, {x}, {y});
  } else {
    Layer layer;
    layer.kernel_h = kh;
    layer.kernel_w = kw;
    layer.stride_h = o->stride_h();
    layer.stride_w = o->stride_w();
    layer.count_include_pad = false;  // TensorFlow averages over the pixels inside the image
    if (o->padding() == tfl::Padding::SAME) {
      const auto py = same(in.h, kh, layer.stride_h, 1);
      const auto px = same(in.w, kw, layer.stride_w, 1);
      layer.pad_top = py[0];
      layer.pad_bottom = py[1];
      layer.pad_left = px[0];
      layer.pad_right = px[1];
    }
    add_layer(type, {x}, {y}, layer);
  }
  finish_with_activation(y, fused(o->fused_activation_function()));
}

void TfliteImporter::mean() {
  const int in_id = input_id(0);
  if (rank(in_id) != 4)
    fail("the input must be NHWC");
  std::vector<int> axes;
  for (float a : constant(input_id(1), "the axes")) {
    if (!(a >= -4.0f && a <= 3.0f) || std::floor(a) != a)
      fail("axis " + std::to_string(a) + " is not an integer in -4..3");
    axes.push_back(a < 0 ? int(a) + 4 : int(a));
  }
  std::sort(axes.begin(), axes.end());
  if (axes != std::vector<int>{1, 2})
    fail("only a mean over H and W (axes 1, 2) is supported");
  const int x = value(in_id);
  const int y = define(output_id(0));
  add_layer(OpType::GlobalAveragePool, {x}, {y});
}

void TfliteImporter::resize(bool bilinear) {
  const int in_id = input_id(0);
  const int x = value(in_id);
  const Shape in = nchw(in_id);
  const std::vector<float>& size = constant(input_id(1), "the output size");
  if (size.size() != 2)
    fail("the output size must have 2 values");
  const int out_h = int(size[0]), out_w = int(size[1]);
  bool align_corners, half_pixel;
  if (bilinear) {
    const auto* o = op_->builtin_options_as_ResizeBilinearOptions();
    align_corners = o && o->align_corners();
    half_pixel = o && o->half_pixel_centers();
  } else {
    const auto* o = op_->builtin_options_as_ResizeNearestNeighborOptions();
    align_corners = o && o->align_corners();
    half_pixel = o && o->half_pixel_centers();
  }
  Layer layer;
  layer.output_shape = Shape{1, in.c, out_h, out_w};
  if (bilinear) {
    layer.resize_mode = ResizeMode::Bilinear;
    layer.resize_coordinates = align_corners ? ResizeCoordinates::AlignCorners
                               : half_pixel  ? ResizeCoordinates::HalfPixel
                                             : ResizeCoordinates::Asymmetric;
  } else {
    // The runtime rounds nearest coordinates as TFLite does (see reference.hpp).
    layer.resize_mode = ResizeMode::Nearest;
    layer.resize_coordinates = align_corners ? ResizeCoordinates::AlignCorners
                               : half_pixel  ? ResizeCoordinates::HalfPixel
                                             : ResizeCoordinates::Asymmetric;
  }
  const int y = define(output_id(0));
  add_layer(OpType::Resize, {x}, {y}, layer);
}

void TfliteImporter::concatenation() {
  const auto* o = op_->builtin_options_as_ConcatenationOptions();
  if (!o)
    fail("missing ConcatenationOptions");
  std::vector<int> inputs;
  const int r = rank(input_id(0));
  for (int i = 0; i < static_cast<int>(op_->inputs()->size()); ++i)
    inputs.push_back(value(input_id(i)));
  int axis = o->axis();
  if (axis < 0)
    axis += r;
  if (axis != r - 1)
    fail("only concatenation along channels (the last axis) is supported");
  const int y = define(output_id(0));
  add_layer(OpType::Concat, std::move(inputs), {y});
  finish_with_activation(y, fused(o->fused_activation_function()));
}

void TfliteImporter::pad() {
  const int in_id = input_id(0);
  (void)value(in_id);
  const std::vector<float>& p = constant(input_id(1), "the paddings");
  if (p.size() != 8 || rank(in_id) != 4)
    fail("only the padding of an NHWC tensor is supported");
  if (p[0] != 0 || p[1] != 0 || p[6] != 0 || p[7] != 0)
    fail("padding of the batch or channels is not supported");
  if (input_id(2) >= 0)
    fail("padding with a value other than zero is not supported");
  PendingPad pending{in_id, int(p[2]), int(p[3]), int(p[4]), int(p[5])};
  const int out_id = output_id(0);
  // Absorbed by the convolutions that read it.
  for (const auto* op : *graph_->operators()) {
    if (!op->inputs() || op->inputs()->size() == 0 || op->inputs()->Get(0) != out_id)
      continue;
    const auto& code = *model_.operator_codes()->Get(op->opcode_index());
    const int b =
        std::max<int>(code.deprecated_builtin_code(), static_cast<int>(code.builtin_code()));
    if (b != int(tfl::BuiltinOperator::CONV_2D) &&
        b != int(tfl::BuiltinOperator::DEPTHWISE_CONV_2D))
      fail("its result feeds a " +
           std::string(tfl::EnumNameBuiltinOperator(tfl::BuiltinOperator(b))) +
           ", which cannot absorb zero padding");
  }
  for (int id : *graph_->outputs())
    if (id == out_id)
      fail("a padded graph output is not supported");
  pads_[out_id] = pending;
}

void TfliteImporter::reshape() {
  const int in_id = input_id(0);
  const int x = value(in_id);
  const std::vector<int> out = dims(output_id(0));
  const Shape in = network_.tensors[x].shape;
  const std::int64_t volume = in.elements();
  const bool flatten = out.size() == 2 && out[0] == 1 && out[1] == volume;
  const bool unflatten = out.size() == 4 && out[0] == 1 && out[1] == 1 && out[2] == 1 &&
                         out[3] == volume && in.h == 1 && in.w == 1;
  if (!flatten && !unflatten)
    fail("only a reshape to [1, N] (before FULLY_CONNECTED) or [1, 1, 1, C] is supported");
  if (flatten && in.h * in.w > 1 && readers_[output_id(0)] > 0) {
    // Only FULLY_CONNECTED knows to read the NCHW tensor in TFLite's h, w, c order.
    for (const auto* op : *graph_->operators()) {
      if (!op->inputs() || op->inputs()->size() == 0 || op->inputs()->Get(0) != output_id(0))
        continue;
      const auto& code = *model_.operator_codes()->Get(op->opcode_index());
      const int b =
          std::max<int>(code.deprecated_builtin_code(), static_cast<int>(code.builtin_code()));
      if (b != int(tfl::BuiltinOperator::FULLY_CONNECTED))
        fail("a flattened image feeds something other than FULLY_CONNECTED");
    }
  }
  value_of_[output_id(0)] = x;
}

void TfliteImporter::dequantize() {
  const int in_id = input_id(0);
  if (!is_constant(in_id) || tensor(in_id).type() != tfl::TensorType::FLOAT16)
    fail("only float16 constant weights can be dequantized (quantized models are not supported)");
  const std::vector<float>& values = constants_.at(in_id);
  std::int64_t count = 1;  // capped, as for the constants: beyond it no data can match
  bool negative = false;
  for (int d : dims(output_id(0))) {
    negative = negative || d < 0;
    count = std::min<std::int64_t>(count * std::max(d, 0), std::int64_t{1} << 32);
  }
  if (negative || count != static_cast<std::int64_t>(values.size()))
    fail("the output's shape does not hold the " + std::to_string(values.size()) +
         " dequantized values");
  constants_[output_id(0)] = values;
}

}  // namespace

Network import_tflite_bytes(std::span<const std::uint8_t> bytes, const std::string& source) {
  if (bytes.size() < 8 || !flatbuffers::BufferHasIdentifier(bytes.data(), tfl::ModelIdentifier())) {
    throw Error(source + ": not a TFLite model (no \"TFL3\" identifier)");
  }
  flatbuffers::Verifier verifier(bytes.data(), bytes.size());
  if (!tfl::VerifyModelBuffer(verifier)) {
    throw Error(
        source +
        ": not a valid TFLite model (the FlatBuffer fails verification: corrupt or truncated?)");
  }
  const tfl::Model* model = tfl::GetModel(bytes.data());
  try {
    return TfliteImporter(*model, source).run();
  } catch (const Error& e) {
    const std::string message = e.what();
    if (message.rfind(source, 0) == 0)
      throw;
    throw Error(source + ": " + message);
  }
}

Network import_tflite(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = util::read_file(path);
  return import_tflite_bytes(bytes, path.string());
}

}  // namespace vkslam::cnn
