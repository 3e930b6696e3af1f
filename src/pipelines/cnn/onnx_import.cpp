#include "pipelines/cnn/onnx_import.hpp"

#include <onnx/onnx_pb.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

#include "pipelines/cnn/import_support.hpp"
#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::cnn {
namespace {

// A constant known at import time (an initializer or a Constant node's value), in ONNX's layout.
struct Constant {
  std::vector<std::int64_t> dims;
  std::vector<double> values;
  // The element count, saturating at INT64_MAX (a corrupt file may give any dimensions).
  std::int64_t count() const {
    std::int64_t n = 1;
    for (std::int64_t d : dims) {
      if (__builtin_mul_overflow(n, d, &n))
        return std::numeric_limits<std::int64_t>::max();
    }
    return n;
  }
};

// A non-constant ONNX value: the Network tensor holding it and its ONNX rank (4 for images,
// 2 after Flatten: the same data, read in C, H, W order).
struct Value {
  int tensor = -1;
  int rank = 4;
};

template <typename T>
std::vector<double> decode_raw(const std::string& raw, std::int64_t count, bool& ok) {
  if (raw.size() != static_cast<std::size_t>(count) * sizeof(T)) {
    ok = false;
    return {};
  }
  std::vector<double> values(static_cast<std::size_t>(count));
  for (std::int64_t i = 0; i < count; ++i) {
    T element;
    std::memcpy(&element, raw.data() + i * sizeof(T), sizeof(T));
    values[i] = static_cast<double>(element);
  }
  return values;
}

// Throws a plain std::string for the caller to prefix with where the tensor is.
Constant read_tensor(const onnx::TensorProto& tensor) {
  Constant constant;
  for (std::int64_t d : tensor.dims()) {
    if (d < 0)
      throw std::string("negative dimension");
    constant.dims.push_back(d);
  }
  if (tensor.data_location() == onnx::TensorProto::EXTERNAL) {
    throw std::string("tensor '" + tensor.name() +
                      "' keeps its data in an external file (not supported)");
  }
  const std::int64_t count = constant.count();
  // A protobuf is under 2 GiB: no more elements than that can be stored.
  if (count > std::numeric_limits<std::int32_t>::max()) {
    throw std::string("tensor '" + tensor.name() + "' has dimensions of more than 2^31 elements");
  }
  const bool raw = tensor.has_raw_data();
  const std::string& bytes = tensor.raw_data();
  bool ok = true;
  auto from_field = [&](const auto& field) {
    std::vector<double> values(field.begin(), field.end());
    ok = static_cast<std::int64_t>(values.size()) == count;
    return values;
  };
  switch (tensor.data_type()) {
    case onnx::TensorProto::FLOAT:
      constant.values = raw ? decode_raw<float>(bytes, count, ok) : from_field(tensor.float_data());
      break;
    case onnx::TensorProto::DOUBLE:
      constant.values =
          raw ? decode_raw<double>(bytes, count, ok) : from_field(tensor.double_data());
      break;
    case onnx::TensorProto::FLOAT16: {
      std::vector<double> bits =
          raw ? decode_raw<std::uint16_t>(bytes, count, ok) : from_field(tensor.int32_data());
      for (double& b : bits)
        b = half_to_float(static_cast<std::uint16_t>(b));
      constant.values = std::move(bits);
      break;
    }
    case onnx::TensorProto::INT64:
      constant.values =
          raw ? decode_raw<std::int64_t>(bytes, count, ok) : from_field(tensor.int64_data());
      break;
    case onnx::TensorProto::INT32:
      constant.values =
          raw ? decode_raw<std::int32_t>(bytes, count, ok) : from_field(tensor.int32_data());
      break;
    case onnx::TensorProto::INT8:
      constant.values =
          raw ? decode_raw<std::int8_t>(bytes, count, ok) : from_field(tensor.int32_data());
      break;
    case onnx::TensorProto::UINT8:
    case onnx::TensorProto::BOOL:
      constant.values =
          raw ? decode_raw<std::uint8_t>(bytes, count, ok) : from_field(tensor.int32_data());
      break;
    default:
      throw std::string("tensor '" + tensor.name() + "' has an unsupported data type (" +
                        std::to_string(tensor.data_type()) + ")");
  }
  if (!ok) {
    throw std::string("tensor '" + tensor.name() + "' holds the wrong number of values for its " +
                      std::to_string(count) + " elements");
  }
  return constant;
}

// Conv, pooling and Resize windows along one spatial axis.
struct Axis {
  int in = 0, kernel = 1, stride = 1, dilation = 1, pad_begin = 0, pad_end = 0;
};

// ONNX auto_pad SAME_UPPER / SAME_LOWER for a forward window: output = ceil(in / stride).
void same_padding(Axis& a, bool upper) {
  const int out = (a.in + a.stride - 1) / a.stride;
  const int total = std::max((out - 1) * a.stride + (a.kernel - 1) * a.dilation + 1 - a.in, 0);
  const int small = total / 2;
  a.pad_begin = upper ? small : total - small;
  a.pad_end = total - a.pad_begin;
}

class OnnxImporter {
 public:
  OnnxImporter(const onnx::ModelProto& model, std::string source)
      : model_(model), source_(std::move(source)) {}

  Network run();

 private:
  [[noreturn]] void fail_node(const std::string& message) const {
    throw Error(source_ + ": node " + node_label() + " (" + node_->op_type() + "): " + message);
  }
  std::string node_label() const {
    if (!node_->name().empty())
      return "'" + node_->name() + "'";
    return "#" + std::to_string(node_index_) +
           (node_->output_size() > 0 ? " (output '" + node_->output(0) + "')" : "");
  }

  // Attributes.
  const onnx::AttributeProto* attribute(const char* name) const {
    for (const auto& a : node_->attribute())
      if (a.name() == name)
        return &a;
    return nullptr;
  }
  std::int64_t attr_int(const char* name, std::int64_t fallback) const {
    const auto* a = attribute(name);
    return a ? a->i() : fallback;
  }
  float attr_float(const char* name, float fallback) const {
    const auto* a = attribute(name);
    return a ? a->f() : fallback;
  }
  std::string attr_string(const char* name, const std::string& fallback) const {
    const auto* a = attribute(name);
    return a ? a->s() : fallback;
  }
  std::vector<std::int64_t> attr_ints(const char* name) const {
    const auto* a = attribute(name);
    if (!a)
      return {};
    return {a->ints().begin(), a->ints().end()};
  }

  // Inputs.
  bool has_input(int i) const { return node_->input_size() > i && !node_->input(i).empty(); }
  bool is_constant(int i) const { return has_input(i) && constants_.count(node_->input(i)) > 0; }
  const Constant& constant_input(int i, const char* what) const {
    if (!has_input(i))
      fail_node(std::string("missing ") + what);
    auto it = constants_.find(node_->input(i));
    if (it == constants_.end())
      fail_node(std::string(what) + " '" + node_->input(i) + "' is not a constant");
    return it->second;
  }
  Value value_input(int i) const {
    if (!has_input(i))
      fail_node("missing input " + std::to_string(i));
    if (pending_pads_.count(node_->input(i)))
      fail_node("reads the output of a Pad ('" + node_->input(i) +
                "'), which only a Conv or an AveragePool right after it can take as its padding");
    auto it = values_.find(node_->input(i));
    if (it != values_.end())
      return it->second;
    if (constants_.count(node_->input(i)))
      fail_node("input '" + node_->input(i) +
                "' is a constant where a computed tensor is expected");
    fail_node("input '" + node_->input(i) +
              "' is not produced by an earlier node nor a graph input");
  }

  // Network building.
  int constant_tensor(const std::string& name, const Constant& c, Shape shape) {
    if (shape.elements() != c.count())
      fail_node("constant '" + name + "' has the wrong size");
    Tensor t;
    t.name = name;
    t.shape = shape;
    t.constant = true;
    t.data.assign(c.values.begin(), c.values.end());
    return network_.add_tensor(std::move(t));
  }
  int constant_tensor(const std::string& name, std::vector<float> data, Shape shape) {
    Tensor t;
    t.name = name;
    t.shape = shape;
    t.constant = true;
    t.data = std::move(data);
    return network_.add_tensor(std::move(t));
  }
  // A dimension the file gives as a number (Resize's sizes or scaled size, MaxUnpool's
  // output_shape): a whole number in 1..2^20, checked in double before it becomes an int.
  int extent_from_file(double size, const std::string& what) {
    if (!(size >= 1.0 && size <= double(1 << 20)) || std::floor(size) != size)
      fail_node(what + " " + std::to_string(size) + " is not a whole number in 1..1048576");
    return static_cast<int>(size);
  }
  // An integer the file stores in a constant (pads, axes, a shape; kept as double): whole and
  // within +-2^53, checked before it becomes an int64.
  std::int64_t integer_from_file(double value, const std::string& what) {
    if (!(std::abs(value) <= 9007199254740992.0) || std::floor(value) != value)
      fail_node(what + " " + std::to_string(value) + " is not an integer");
    return static_cast<std::int64_t>(value);
  }
  // Input `i` as a constant of exactly one value (Clip's min and max, Pad's constant_value).
  double scalar_input(int i, const char* what) {
    const Constant& c = constant_input(i, what);
    if (c.values.size() != 1)
      fail_node(std::string(what) + " must hold one value, not " + std::to_string(c.values.size()));
    return c.values[0];
  }
  // Defines node output `i` as a new tensor and returns it.
  int define_output(int i, int rank = 4) {
    if (node_->output_size() <= i || node_->output(i).empty())
      fail_node("missing output " + std::to_string(i));
    Tensor t;
    t.name = node_->output(i);
    const int index = network_.add_tensor(std::move(t));
    values_[node_->output(i)] = Value{index, rank};
    return index;
  }
  void alias_output(int i, Value value) {
    if (node_->output_size() > i && !node_->output(i).empty())
      values_[node_->output(i)] = value;
  }
  Layer& add_layer(OpType type, std::vector<int> inputs, std::vector<int> outputs,
                   Layer layer = {}) {
    layer.type = type;
    layer.name = node_->name().empty() ? node_->output(0) : node_->name();
    layer.inputs = std::move(inputs);
    layer.outputs = std::move(outputs);
    network_.layers.push_back(std::move(layer));
    producer_[network_.layers.back().outputs[0]] = static_cast<int>(network_.layers.size()) - 1;
    return network_.layers.back();
  }
  bool output_unused(int i) const {
    return node_->output_size() <= i || node_->output(i).empty() ||
           consumers(node_->output(i)) == 0;
  }
  int consumers(const std::string& name) const {
    auto it = consumer_count_.find(name);
    return it == consumer_count_.end() ? 0 : it->second;
  }

  // Shapes of the tensors built so far (the layers are in order, so the network so far is whole).
  Shape shape_of(int tensor) {
    if (!network_.tensors[tensor].constant)
      infer_shapes(network_);
    return network_.tensors[tensor].shape;
  }

  // Ops.
  void convolution(bool transposed);
  void batch_norm();
  void activation(Activation activation);
  void pool(OpType type);
  void max_unpool();
  void global_average_pool(bool reduce_mean);
  void resize(bool upsample);
  void concat();
  void elementwise(OpType type, bool negate_or_invert);
  void fully_connected(bool gemm);
  void reshape_like();
  void argmax();
  void constant_node();
  void clip();
  void hard_sigmoid();
  void pad();
  // A Pad before this node's input 0 (zero-filled, H and W only), if there is one.
  struct PendingPad {
    Value input;
    int top = 0, left = 0, bottom = 0, right = 0;
  };
  std::optional<PendingPad> pad_before_input() const {
    auto it = has_input(0) ? pending_pads_.find(node_->input(0)) : pending_pads_.end();
    if (it == pending_pads_.end())
      return std::nullopt;
    return it->second;
  }

  void window_attributes(Layer& layer, const std::vector<std::int64_t>& kernel, Shape input,
                         bool forward);
  bool try_fuse_activation(const std::string& input, int readers, Activation activation);

  const onnx::ModelProto& model_;
  std::string source_;
  Network network_;
  std::int64_t opset_ = 1;
  const onnx::NodeProto* node_ = nullptr;
  int node_index_ = 0;
  std::unordered_map<std::string, Constant> constants_;
  std::unordered_map<std::string, Value> values_;
  std::unordered_map<std::string, int> consumer_count_;
  std::unordered_map<int, int> producer_;  // tensor -> index of the layer writing it
  std::set<int> pool_indices_;             // tensors written as MaxPool indices
  std::set<std::string> graph_outputs_;
  std::set<std::string> argmax_only_;  // values read by ArgMax nodes only
  // HardSigmoid(x) with alpha 1/6, beta 1/2, waiting for the Mul(x, it) that makes a hard-swish.
  std::unordered_map<std::string, Value> pending_hard_sigmoid_;
  std::unordered_map<std::string, PendingPad> pending_pads_;
};

Network OnnxImporter::run() {
  for (const auto& op : model_.opset_import())
    if (op.domain().empty() || op.domain() == "ai.onnx")
      opset_ = op.version();
  if (!model_.has_graph() || model_.graph().node_size() == 0) {
    throw Error(source_ + ": not an ONNX model (no graph nodes)");
  }
  const onnx::GraphProto& graph = model_.graph();
  network_.name = source_;  // shape errors name the file; the graph's own name comes at the end

  for (const auto& init : graph.initializer()) {
    try {
      constants_[init.name()] = read_tensor(init);
    } catch (const std::string& message) {
      throw Error(source_ + ": initializer '" + init.name() + "': " + message);
    }
  }
  for (const auto& node : graph.node())
    for (const auto& input : node.input())
      if (!input.empty())
        ++consumer_count_[input];
  for (const auto& output : graph.output()) {
    ++consumer_count_[output.name()];
    graph_outputs_.insert(output.name());
  }
  {
    std::map<std::string, std::pair<int, int>> readers;  // value -> (argmax readers, all readers)
    for (const auto& node : graph.node())
      for (const auto& input : node.input()) {
        auto& r = readers[input];
        ++r.second;
        if (node.op_type() == "ArgMax")
          ++r.first;
      }
    for (const auto& [name, r] : readers)
      if (r.first == r.second && !graph_outputs_.count(name))
        argmax_only_.insert(name);
  }

  for (const auto& input : graph.input()) {
    if (constants_.count(input.name()))
      continue;  // IR < 4 lists initializers as inputs too
    const std::string where = source_ + ": graph input '" + input.name() + "'";
    if (!input.type().has_tensor_type())
      throw Error(where + " is not a tensor");
    const auto& tensor_type = input.type().tensor_type();
    if (tensor_type.elem_type() != onnx::TensorProto::FLOAT)
      throw Error(where + " is not float32");
    std::vector<std::int64_t> dims;
    for (const auto& d : tensor_type.shape().dim())
      dims.push_back(d.has_dim_value() ? d.dim_value() : -1);
    if (!dims.empty() && dims[0] < 0)
      dims[0] = 1;  // a symbolic batch runs as one image
    if (dims.size() != 4 && dims.size() != 2) {
      throw Error(where + " has rank " + std::to_string(dims.size()) + " (expected NCHW or NC)");
    }
    for (std::int64_t d : dims)
      if (d <= 0)
        throw Error(where + " has no fixed shape");
    if (dims[0] != 1)
      throw Error(where + " has batch " + std::to_string(dims[0]) + " (only 1 is supported)");
    Tensor t;
    t.name = input.name();
    t.shape = dims.size() == 4 ? Shape{1, int(dims[1]), int(dims[2]), int(dims[3])}
                               : Shape{1, int(dims[1]), 1, 1};
    const int index = network_.add_tensor(std::move(t));
    network_.inputs.push_back(index);
    values_[input.name()] = Value{index, int(dims.size())};
  }
  if (network_.inputs.empty())
    throw Error(source_ + ": the graph has no inputs");

  for (int i = 0; i < graph.node_size(); ++i) {
    node_ = &graph.node(i);
    node_index_ = i;
    const std::string& op = node_->op_type();
    if (!node_->domain().empty() && node_->domain() != "ai.onnx") {
      throw Error(source_ + ": node " + node_label() + ": unsupported operator '" +
                  node_->domain() + "." + op + "'");
    }
    // Every operator read here writes output 0; the handlers may then name it freely.
    if (node_->output_size() == 0 || node_->output(0).empty()) {
      throw Error(source_ + ": node " + node_label() + ": '" + op + "' has no output");
    }
    if (op == "Conv")
      convolution(false);
    else if (op == "ConvTranspose")
      convolution(true);
    else if (op == "BatchNormalization")
      batch_norm();
    else if (op == "Relu")
      activation(Activation::Relu);
    else if (op == "Sigmoid")
      activation(Activation::Sigmoid);
    else if (op == "HardSwish")
      activation(Activation::HardSwish);
    else if (op == "Clip")
      clip();
    else if (op == "HardSigmoid")
      hard_sigmoid();
    else if (op == "Pad")
      pad();
    else if (op == "MaxPool")
      pool(OpType::MaxPool);
    else if (op == "AveragePool")
      pool(OpType::AveragePool);
    else if (op == "MaxUnpool")
      max_unpool();
    else if (op == "GlobalAveragePool")
      global_average_pool(false);
    else if (op == "ReduceMean")
      global_average_pool(true);
    else if (op == "Resize")
      resize(false);
    else if (op == "Upsample")
      resize(true);
    else if (op == "Concat")
      concat();
    else if (op == "Add")
      elementwise(OpType::Add, false);
    else if (op == "Sub")
      elementwise(OpType::Add, true);
    else if (op == "Mul")
      elementwise(OpType::Mul, false);
    else if (op == "Div")
      elementwise(OpType::Mul, true);
    else if (op == "Gemm")
      fully_connected(true);
    else if (op == "MatMul")
      fully_connected(false);
    else if (op == "Flatten" || op == "Reshape" || op == "Squeeze" || op == "Unsqueeze")
      reshape_like();
    else if (op == "ArgMax")
      argmax();
    else if (op == "Constant")
      constant_node();
    else if (op == "Identity")
      alias_output(0, value_input(0));
    else if (op == "Dropout") {
      if (!output_unused(1))
        fail_node("the dropout mask is used (only inference is supported)");
      alias_output(0, value_input(0));
    } else if (op == "Softmax" && node_->output_size() == 1 &&
               argmax_only_.count(node_->output(0))) {
      // argmax of the logits equals argmax of their softmax: the seed drops the softmax too
      const std::int64_t axis = attr_int("axis", opset_ >= 13 ? -1 : 1);
      const Value x = value_input(0);
      if (!(axis == 1 || (x.rank == 2 && axis == -1) || (opset_ < 13 && x.rank == 4 && axis == 1)))
        fail_node("softmax over an axis other than the channels");
      alias_output(0, x);
    } else {
      throw Error(source_ + ": node " + node_label() + ": unsupported operator '" + op + "'");
    }
  }
  if (!pending_hard_sigmoid_.empty()) {
    throw Error(source_ + ": HardSigmoid output '" + pending_hard_sigmoid_.begin()->first +
                "' is used other than as x * HardSigmoid(x) (hard-swish); unsupported operator "
                "'HardSigmoid'");
  }

  for (const auto& output : graph.output()) {
    auto it = values_.find(output.name());
    if (it == values_.end()) {
      throw Error(source_ + ": graph output '" + output.name() + "' is not computed by any node");
    }
    network_.outputs.push_back(it->second.tensor);
  }
  infer_shapes(network_);
  network_.name =
      !graph.name().empty() ? graph.name() : std::filesystem::path(source_).stem().string();
  return std::move(network_);
}

// Kernel, stride, dilation and padding from a node's attributes (forward windows: conv, pooling).
void OnnxImporter::window_attributes(Layer& layer, const std::vector<std::int64_t>& kernel,
                                     Shape input, bool forward) {
  auto pair = [&](const char* name, int fallback) {
    std::vector<std::int64_t> v = attr_ints(name);
    if (v.empty())
      return std::array<int, 2>{fallback, fallback};
    if (v.size() != 2)
      fail_node(std::string("'") + name + "' must have 2 values (only 2-D windows are supported)");
    return std::array<int, 2>{int(v[0]), int(v[1])};
  };
  if (kernel.size() != 2)
    fail_node("only 2-D windows are supported");
  const auto strides = pair("strides", 1);
  const auto dilations = pair("dilations", 1);
  std::vector<std::int64_t> pads = attr_ints("pads");
  if (pads.empty())
    pads.assign(4, 0);
  if (pads.size() != 4)
    fail_node("'pads' must have 4 values");
  Axis y{input.h, int(kernel[0]), strides[0], dilations[0], int(pads[0]), int(pads[2])};
  Axis x{input.w, int(kernel[1]), strides[1], dilations[1], int(pads[1]), int(pads[3])};
  const std::string auto_pad = attr_string("auto_pad", "NOTSET");
  if (auto_pad == "SAME_UPPER" || auto_pad == "SAME_LOWER") {
    if (!forward)
      fail_node("auto_pad " + auto_pad + " is handled by the caller");
    same_padding(y, auto_pad == "SAME_UPPER");
    same_padding(x, auto_pad == "SAME_UPPER");
  } else if (auto_pad == "VALID") {
    y.pad_begin = y.pad_end = x.pad_begin = x.pad_end = 0;
  } else if (auto_pad != "NOTSET") {
    fail_node("unknown auto_pad '" + auto_pad + "'");
  }
  for (const Axis* a : {&y, &x})
    if (a->kernel < 1 || a->stride < 1 || a->dilation < 1 || a->pad_begin < 0 || a->pad_end < 0)
      fail_node("kernel, stride and dilation must be positive and padding not negative");
  layer.kernel_h = y.kernel;
  layer.kernel_w = x.kernel;
  layer.stride_h = y.stride;
  layer.stride_w = x.stride;
  layer.dilation_h = y.dilation;
  layer.dilation_w = x.dilation;
  layer.pad_top = y.pad_begin;
  layer.pad_bottom = y.pad_end;
  layer.pad_left = x.pad_begin;
  layer.pad_right = x.pad_end;
}

void OnnxImporter::convolution(bool transposed) {
  const std::optional<PendingPad> padded = transposed ? std::nullopt : pad_before_input();
  const Value x = padded ? padded->input : value_input(0);
  if (x.rank != 4)
    fail_node("only 2-D convolutions of NCHW tensors are supported");
  const Constant& w = constant_input(1, "weight");
  if (w.dims.size() != 4)
    fail_node("only 2-D convolutions are supported (weight of rank " +
              std::to_string(w.dims.size()) + ")");
  const int groups = int(attr_int("group", 1));
  if (groups < 1)
    fail_node("group must be positive");
  std::vector<std::int64_t> kernel = attr_ints("kernel_shape");
  if (kernel.empty())
    kernel = {w.dims[2], w.dims[3]};
  if (kernel.size() != 2 || kernel[0] != w.dims[2] || kernel[1] != w.dims[3])
    fail_node("kernel_shape disagrees with the weight's shape");
  const int out_channels = transposed ? int(w.dims[1]) * groups : int(w.dims[0]);

  std::vector<int> inputs{x.tensor, constant_tensor(node_->input(1), w,
                                                    Shape{int(w.dims[0]), int(w.dims[1]),
                                                          int(w.dims[2]), int(w.dims[3])})};
  if (has_input(2)) {
    const Constant& b = constant_input(2, "bias");
    if (b.count() != out_channels)
      fail_node("bias has " + std::to_string(b.count()) + " values for " +
                std::to_string(out_channels) + " output channels");
    inputs.push_back(constant_tensor(node_->input(2), b, Shape{1, out_channels, 1, 1}));
  }
  const int y = define_output(0);
  Layer layer;
  layer.groups = groups;
  const std::string auto_pad = attr_string("auto_pad", "NOTSET");
  if (!transposed) {
    const bool needs_shape = auto_pad == "SAME_UPPER" || auto_pad == "SAME_LOWER";
    if (padded && needs_shape)
      fail_node("auto_pad after a Pad is not supported");
    window_attributes(layer, kernel, needs_shape ? shape_of(x.tensor) : Shape{}, true);
    if (padded) {
      layer.pad_top += padded->top;
      layer.pad_left += padded->left;
      layer.pad_bottom += padded->bottom;
      layer.pad_right += padded->right;
    }
  } else {
    std::vector<std::int64_t> output_shape = attr_ints("output_shape");
    const bool same = auto_pad == "SAME_UPPER" || auto_pad == "SAME_LOWER";
    // Padding is found below from the output size where one is asked for.
    {
      // ConvTranspose's auto_pad means something else than a forward window's.
      std::vector<std::int64_t> pads = attr_ints("pads");
      if (pads.empty())
        pads.assign(4, 0);
      if (pads.size() != 4)
        fail_node("'pads' must have 4 values");
      auto pair = [&](const char* name) {
        std::vector<std::int64_t> v = attr_ints(name);
        if (v.empty())
          v = {name[0] == 'o' ? 0 : 1, name[0] == 'o' ? 0 : 1};
        if (v.size() != 2)
          fail_node(std::string("'") + name + "' must have 2 values");
        return v;
      };
      const auto strides = pair("strides");
      const auto dilations = pair("dilations");
      const auto output_padding = pair("output_padding");
      layer.kernel_h = int(kernel[0]);
      layer.kernel_w = int(kernel[1]);
      layer.stride_h = int(strides[0]);
      layer.stride_w = int(strides[1]);
      layer.dilation_h = int(dilations[0]);
      layer.dilation_w = int(dilations[1]);
      layer.output_padding_h = int(output_padding[0]);
      layer.output_padding_w = int(output_padding[1]);
      layer.pad_top = int(pads[0]);
      layer.pad_left = int(pads[1]);
      layer.pad_bottom = int(pads[2]);
      layer.pad_right = int(pads[3]);
      if (!output_shape.empty() || same) {
        const Shape in = shape_of(x.tensor);
        if (output_shape.size() == 4)
          output_shape = {output_shape[2], output_shape[3]};
        if (output_shape.empty())
          output_shape = {std::int64_t{in.h} * layer.stride_h, std::int64_t{in.w} * layer.stride_w};
        if (output_shape.size() != 2)
          fail_node("output_shape must have 2 (or 4) values");
        auto solve = [&](int in_size, int k, int s, int d, int op, std::int64_t out, int& begin,
                         int& end) {
          const std::int64_t total =
              std::int64_t{s} * (in_size - 1) + op + (std::int64_t{k} - 1) * d + 1 - out;
          if (total < 0)
            fail_node("output_shape is larger than the transposed convolution can produce");
          const bool upper = auto_pad == "SAME_UPPER";
          begin = int(upper ? total / 2 : total - total / 2);
          end = int(total) - begin;
        };
        solve(in.h, layer.kernel_h, layer.stride_h, layer.dilation_h, layer.output_padding_h,
              output_shape[0], layer.pad_top, layer.pad_bottom);
        solve(in.w, layer.kernel_w, layer.stride_w, layer.dilation_w, layer.output_padding_w,
              output_shape[1], layer.pad_left, layer.pad_right);
      }
    }
  }
  add_layer(transposed ? OpType::ConvTranspose : OpType::Conv, std::move(inputs), {y},
            std::move(layer));
}

void OnnxImporter::batch_norm() {
  const Value x = value_input(0);
  if (attr_int("training_mode", 0) != 0)
    fail_node("training mode is not supported");
  for (int i = 1; i < node_->output_size(); ++i)
    if (!output_unused(i))
      fail_node("running statistics outputs are used (only inference is supported)");
  const char* names[] = {"scale", "bias", "mean", "variance"};
  std::vector<int> inputs{x.tensor};
  std::int64_t channels = -1;
  for (int i = 1; i <= 4; ++i) {
    const Constant& c = constant_input(i, names[i - 1]);
    if (channels < 0)
      channels = c.count();
    if (c.count() != channels)
      fail_node(std::string(names[i - 1]) + " has a different length than scale");
    inputs.push_back(constant_tensor(node_->input(i), c, Shape{1, int(channels), 1, 1}));
  }
  const int y = define_output(0, x.rank);
  Layer& layer = add_layer(OpType::BatchNorm, std::move(inputs), {y});
  layer.epsilon = attr_float("epsilon", 1e-5f);
}

// Fuses the activation this node computes from `input` into the layer that writes `input`, when
// `readers` (the nodes that make up the activation) are all that read it.
bool OnnxImporter::try_fuse_activation(const std::string& input, int readers,
                                       Activation activation) {
  const int input_tensor = values_.at(input).tensor;
  auto it = producer_.find(input_tensor);
  if (it == producer_.end() || consumers(input) != readers || graph_outputs_.count(input))
    return false;
  Layer& layer = network_.layers[it->second];
  static const std::set<OpType> fusable{OpType::Conv, OpType::ConvTranspose, OpType::FullyConnected,
                                        OpType::Add,  OpType::Mul,           OpType::BatchNorm};
  if (!fusable.count(layer.type) || layer.outputs.size() != 1)
    return false;
  // Exporters write ReLU6 as Relu then Clip(0, 6): the two compose into one.
  const Activation before = layer.activation;
  const bool relus = (before == Activation::Relu || before == Activation::Relu6) &&
                     (activation == Activation::Relu || activation == Activation::Relu6);
  if (before != Activation::None && !relus)
    return false;
  layer.activation = relus && (before == Activation::Relu6 || activation == Activation::Relu6)
                         ? Activation::Relu6
                         : activation;
  network_.tensors[input_tensor].name = node_->output(0);
  alias_output(0, values_.at(input));
  return true;
}

void OnnxImporter::activation(Activation activation) {
  const Value x = value_input(0);
  if (try_fuse_activation(node_->input(0), 1, activation))
    return;
  const int y = define_output(0, x.rank);
  add_layer(OpType::Activation, {x.tensor}, {y}).activation = activation;
}

void OnnxImporter::clip() {
  double low = -std::numeric_limits<double>::infinity(),
         high = std::numeric_limits<double>::infinity();
  if (opset_ < 11) {
    low = attr_float("min", -std::numeric_limits<float>::max());
    high = attr_float("max", std::numeric_limits<float>::max());
  } else {
    if (has_input(1))
      low = scalar_input(1, "min");
    if (has_input(2))
      high = scalar_input(2, "max");
  }
  if (low == 0.0 && high == 6.0) {
    activation(Activation::Relu6);
  } else if (low == 0.0 && high >= std::numeric_limits<float>::max()) {
    activation(Activation::Relu);
  } else {
    fail_node("Clip(" + std::to_string(low) + ", " + std::to_string(high) +
              ") is neither ReLU nor ReLU6");
  }
}

void OnnxImporter::hard_sigmoid() {
  const float alpha = attr_float("alpha", 0.2f), beta = attr_float("beta", 0.5f);
  if (std::abs(alpha - 1.0f / 6.0f) > 1e-6f || std::abs(beta - 0.5f) > 1e-6f) {
    throw Error(source_ + ": node " + node_label() +
                ": unsupported operator 'HardSigmoid' (alpha " + std::to_string(alpha) + ", beta " +
                std::to_string(beta) + ": not part of a hard-swish)");
  }
  pending_hard_sigmoid_[node_->output(0)] = value_input(0);
}

void OnnxImporter::pool(OpType type) {
  const std::optional<PendingPad> padded = pad_before_input();
  if (padded && type == OpType::MaxPool)
    fail_node("zero padding (a Pad) before a MaxPool is not supported");
  const Value x = padded ? padded->input : value_input(0);
  if (x.rank != 4)
    fail_node("only 2-D pooling of NCHW tensors is supported");
  if (attr_int("storage_order", 0) != 0)
    fail_node("column-major indices (storage_order 1) are not supported");
  std::vector<std::int64_t> kernel = attr_ints("kernel_shape");
  const bool ceil_mode = attr_int("ceil_mode", 0) != 0;
  const std::string auto_pad = attr_string("auto_pad", "NOTSET");
  const bool needs_shape = ceil_mode || auto_pad == "SAME_UPPER" || auto_pad == "SAME_LOWER";
  const Shape in = needs_shape ? shape_of(x.tensor) : Shape{};
  Layer layer;
  window_attributes(layer, kernel, in, true);
  if (type == OpType::AveragePool) {
    layer.count_include_pad = attr_int("count_include_pad", 0) != 0;
    if (layer.dilation_h != 1 || layer.dilation_w != 1)
      fail_node("dilated average pooling is not supported");
    if (padded) {
      // The Pad's zeros count in the average (PyTorch writes avg_pool2d's padding so).
      const bool own_pads = layer.pad_top || layer.pad_left || layer.pad_bottom || layer.pad_right;
      if (needs_shape || (own_pads && !layer.count_include_pad))
        fail_node("a Pad before an AveragePool with padding of its own that does not count");
      layer.count_include_pad = true;
      layer.pad_top += padded->top;
      layer.pad_left += padded->left;
      layer.pad_bottom += padded->bottom;
      layer.pad_right += padded->right;
    }
  }
  if (ceil_mode) {
    // Rounding the output size up is the same as padding the bottom and right just enough for the
    // last window; that window must still start inside the input or its leading padding.
    auto extra = [&](int size, int k, int s, int d, int begin, int end) {
      const int span = size + begin + end - (k - 1) * d - 1;
      int out = (span + s - 1) / s + 1;
      if ((out - 1) * s >= size + begin)
        --out;
      return std::max((out - 1) * s + (k - 1) * d + 1 - (size + begin + end), 0);
    };
    const int extra_h = extra(in.h, layer.kernel_h, layer.stride_h, layer.dilation_h, layer.pad_top,
                              layer.pad_bottom);
    const int extra_w = extra(in.w, layer.kernel_w, layer.stride_w, layer.dilation_w,
                              layer.pad_left, layer.pad_right);
    if ((extra_h || extra_w) && type == OpType::AveragePool && layer.count_include_pad)
      fail_node("ceil_mode with count_include_pad is not supported");
    layer.pad_bottom += extra_h;
    layer.pad_right += extra_w;
  }
  std::vector<int> outputs{define_output(0)};
  if (type == OpType::MaxPool && !output_unused(1)) {
    outputs.push_back(define_output(1));
    pool_indices_.insert(outputs.back());
  }
  add_layer(type, {x.tensor}, outputs, std::move(layer));
}

void OnnxImporter::pad() {
  const Value x = value_input(0);
  if (x.rank != 4)
    fail_node("only the padding of an NCHW tensor is supported");
  if (attr_string("mode", "constant") != "constant")
    fail_node("only constant (zero) padding is supported");
  std::vector<std::int64_t> pads;
  double fill = 0;
  if (opset_ < 11) {
    pads = attr_ints("pads");
    fill = attr_float("value", 0.0f);
  } else {
    for (double p : constant_input(1, "pads").values)
      pads.push_back(integer_from_file(p, "a pad"));
    if (has_input(2))
      fill = scalar_input(2, "constant_value");
  }
  if (fill != 0)
    fail_node("only zero padding is supported");
  if (pads.size() != 8 || pads[0] || pads[1] || pads[4] || pads[5])
    fail_node("only padding of H and W is supported");
  for (std::int64_t p : pads)
    if (p < 0)
      fail_node("negative padding (cropping) is not supported");
  pending_pads_[node_->output(0)] =
      PendingPad{x, int(pads[2]), int(pads[3]), int(pads[6]), int(pads[7])};
}

void OnnxImporter::max_unpool() {
  const Value x = value_input(0);
  const Value indices = value_input(1);
  if (!pool_indices_.count(indices.tensor))
    fail_node("the indices must come from a MaxPool of this model");
  std::vector<std::int64_t> kernel = attr_ints("kernel_shape");
  Layer layer;
  window_attributes(layer, kernel, Shape{}, true);
  const Shape in = shape_of(x.tensor);
  Shape out = in;
  if (has_input(2)) {
    const Constant& shape = constant_input(2, "output_shape");
    if (shape.count() != 4)
      fail_node("output_shape must have 4 values");
    out = Shape{extent_from_file(shape.values[0], "output_shape's batch"),
                extent_from_file(shape.values[1], "output_shape's channels"),
                extent_from_file(shape.values[2], "output_shape's height"),
                extent_from_file(shape.values[3], "output_shape's width")};
  } else {
    out.h = (in.h - 1) * layer.stride_h + layer.kernel_h - layer.pad_top - layer.pad_bottom;
    out.w = (in.w - 1) * layer.stride_w + layer.kernel_w - layer.pad_left - layer.pad_right;
  }
  layer.output_shape = out;
  const int y = define_output(0);
  add_layer(OpType::MaxUnpool, {x.tensor, indices.tensor}, {y}, std::move(layer));
}

void OnnxImporter::global_average_pool(bool reduce_mean) {
  const Value x = value_input(0);
  if (x.rank != 4)
    fail_node("the input must be NCHW");
  int rank = 4;
  if (reduce_mean) {
    std::vector<std::int64_t> axes = attr_ints("axes");
    if (axes.empty() && has_input(1)) {
      for (double a : constant_input(1, "axes").values)
        axes.push_back(integer_from_file(a, "an axis"));
    }
    for (auto& a : axes)
      if (a < 0)
        a += 4;
    std::sort(axes.begin(), axes.end());
    if (axes != std::vector<std::int64_t>{2, 3})
      fail_node("only a mean over H and W (axes 2, 3) is supported");
    if (attr_int("keepdims", 1) == 0)
      rank = 2;
  }
  const int y = define_output(0, rank);
  add_layer(OpType::GlobalAveragePool, {x.tensor}, {y});
}

void OnnxImporter::resize(bool upsample) {
  const Value x = value_input(0);
  if (x.rank != 4)
    fail_node("the input must be NCHW");
  std::string mode = attr_string("mode", "nearest");
  std::string coordinates = "asymmetric";  // Upsample and Resize-10
  std::string nearest_mode = "floor";
  if (!upsample && opset_ >= 11) {
    coordinates = attr_string("coordinate_transformation_mode", "half_pixel");
    nearest_mode = attr_string("nearest_mode", "round_prefer_floor");
    if (attr_int("antialias", 0) != 0)
      fail_node("antialiasing is not supported");
  }
  const Shape in = shape_of(x.tensor);
  std::vector<double> scales;
  std::optional<std::pair<int, int>> sizes;
  if (upsample && opset_ < 9) {
    if (const auto* a = attribute("scales"))
      scales.assign(a->floats().begin(), a->floats().end());
  } else if (upsample || opset_ < 11) {
    scales = constant_input(1, "scales").values;
  } else {
    if (is_constant(2) && constant_input(2, "scales").count() > 0)
      scales = constant_input(2, "scales").values;
    if (has_input(3)) {
      const Constant& s = constant_input(3, "sizes");
      if (s.count() != 4)
        fail_node("sizes must have 4 values");
      if (s.values[0] != 1 || s.values[1] != in.c)
        fail_node("only H and W may be resized");
      sizes = std::pair<int, int>{extent_from_file(s.values[2], "sizes' height"),
                                  extent_from_file(s.values[3], "sizes' width")};
    }
  }
  int out_h, out_w;
  if (sizes) {
    out_h = sizes->first;
    out_w = sizes->second;
  } else {
    if (scales.size() != 4)
      fail_node("scales must have 4 values");
    if (scales[0] != 1 || scales[1] != 1)
      fail_node("only H and W may be resized");
    const double scaled_h = in.h * scales[2], scaled_w = in.w * scales[3];
    if (std::floor(scaled_h) != scaled_h || std::floor(scaled_w) != scaled_w)
      fail_node("scales that do not give a whole output size are not supported");
    out_h = extent_from_file(scaled_h, "the scaled height");
    out_w = extent_from_file(scaled_w, "the scaled width");
  }
  Layer layer;
  if (mode == "nearest") {
    // The runtime's nearest (see reference.hpp): Asymmetric floor(x * in / out), HalfPixel
    // floor((x + 0.5) * in / out), AlignCorners floor(x * (in - 1) / (out - 1) + 0.5). ONNX's
    // half-pixel rounding picks the same pixels as Asymmetric when the output is a whole multiple.
    layer.resize_mode = ResizeMode::Nearest;
    const bool whole = out_h % in.h == 0 && out_w % in.w == 0;
    const bool rounds = nearest_mode == "round_prefer_floor" || nearest_mode == "round_prefer_ceil";
    if (coordinates == "asymmetric" && nearest_mode == "floor")
      layer.resize_coordinates = ResizeCoordinates::Asymmetric;
    else if ((coordinates == "half_pixel" || coordinates == "pytorch_half_pixel") && rounds &&
             whole)
      layer.resize_coordinates = ResizeCoordinates::Asymmetric;
    else if (coordinates == "tf_half_pixel_for_nn" && nearest_mode == "floor")
      layer.resize_coordinates = ResizeCoordinates::HalfPixel;
    else if (coordinates == "align_corners" && nearest_mode == "round_prefer_ceil")
      layer.resize_coordinates = ResizeCoordinates::AlignCorners;
    else
      fail_node("nearest resize with coordinate_transformation_mode '" + coordinates +
                "' and nearest_mode '" + nearest_mode + "' is not supported");
  } else if (mode == "linear" || mode == "bilinear") {
    layer.resize_mode = ResizeMode::Bilinear;
    if (coordinates == "half_pixel" ||
        (coordinates == "pytorch_half_pixel" && out_h > 1 && out_w > 1))
      layer.resize_coordinates = ResizeCoordinates::HalfPixel;
    else if (coordinates == "align_corners")
      layer.resize_coordinates = ResizeCoordinates::AlignCorners;
    else if (coordinates == "asymmetric")
      layer.resize_coordinates = ResizeCoordinates::Asymmetric;
    else
      fail_node("linear resize with coordinate_transformation_mode '" + coordinates +
                "' is not supported");
  } else {
    fail_node("resize mode '" + mode + "' is not supported (nearest and linear are)");
  }
  layer.output_shape = Shape{in.n, in.c, out_h, out_w};
  const int y = define_output(0);
  add_layer(OpType::Resize, {x.tensor}, {y}, std::move(layer));
}

void OnnxImporter::concat() {
  std::vector<int> inputs;
  int rank = -1;
  for (int i = 0; i < node_->input_size(); ++i) {
    const Value v = value_input(i);
    if (rank >= 0 && v.rank != rank)
      fail_node("inputs of different ranks");
    rank = v.rank;
    inputs.push_back(v.tensor);
  }
  std::int64_t axis = attr_int("axis", 1);
  if (axis < 0)
    axis += rank;
  if (axis != 1)
    fail_node("only concatenation along channels (axis 1) is supported");
  const int y = define_output(0, rank);
  add_layer(OpType::Concat, std::move(inputs), {y});
}

void OnnxImporter::elementwise(OpType type, bool negate_or_invert) {
  if (node_->input_size() != 2)
    fail_node("expected 2 inputs, found " + std::to_string(node_->input_size()));
  // x * HardSigmoid(x) is a hard-swish.
  if (type == OpType::Mul && !negate_or_invert) {
    for (int i = 0; i < 2; ++i) {
      auto it = pending_hard_sigmoid_.find(node_->input(i));
      if (it == pending_hard_sigmoid_.end() || !values_.count(node_->input(1 - i)) ||
          values_.at(node_->input(1 - i)).tensor != it->second.tensor)
        continue;
      const Value x = it->second;
      const bool sole_reader = consumers(node_->input(i)) == 1;
      if (sole_reader)
        pending_hard_sigmoid_.erase(it);
      if (sole_reader && try_fuse_activation(node_->input(1 - i), 2, Activation::HardSwish))
        return;
      const int y = define_output(0, x.rank);
      add_layer(OpType::Activation, {x.tensor}, {y}).activation = Activation::HardSwish;
      return;
    }
  }
  int constant_side = is_constant(1) ? 1 : is_constant(0) ? 0 : -1;
  if (negate_or_invert && constant_side == 0)
    fail_node("a constant first operand of Sub or Div is not supported");
  if (constant_side < 0) {
    if (negate_or_invert)
      fail_node("Sub and Div of two computed tensors are not supported");
    Value a = value_input(0), b = value_input(1);
    const Shape sa = shape_of(a.tensor), sb = shape_of(b.tensor);
    if (sa.elements() < sb.elements())
      std::swap(a, b);
    const Shape big = shape_of(a.tensor), small = shape_of(b.tensor);
    if (!(small == big || (small.c == big.c && small.h == 1 && small.w == 1)))
      fail_node("operands of shapes that neither match nor broadcast over channels");
    const int y = define_output(0, std::max(a.rank, b.rank));
    add_layer(type, {a.tensor, b.tensor}, {y});
    return;
  }
  const Value x = value_input(1 - constant_side);
  const Constant& c = constant_input(constant_side, "constant operand");
  const Shape shape = shape_of(x.tensor);
  // The constant's shape, right-aligned with the value's ONNX shape, must be one value or one per
  // channel.
  std::vector<std::int64_t> dims = c.dims;
  while (!dims.empty() && dims.front() == 1)
    dims.erase(dims.begin());
  const int channel_axis_from_end = x.rank == 4 ? 3 : 1;  // dims counted from the right
  std::vector<float> per_channel(shape.c);
  if (c.count() == 1) {
    std::fill(per_channel.begin(), per_channel.end(), float(c.values[0]));
  } else {
    bool ok = c.count() == shape.c && static_cast<int>(dims.size()) <= channel_axis_from_end;
    for (std::size_t i = 1; ok && i < dims.size(); ++i)
      ok = dims[i] == 1;
    if (!ok)
      fail_node("a constant operand that is not one value or one per channel");
    for (int i = 0; i < shape.c; ++i)
      per_channel[i] = float(c.values[i]);
  }
  if (negate_or_invert) {
    for (float& v : per_channel) {
      if (type == OpType::Mul && v == 0.0f)
        fail_node("division by a zero constant");
      v = type == OpType::Add ? -v : 1.0f / v;
    }
  }
  // A bias after a fully connected or convolution layer without one becomes its bias.
  auto it = producer_.find(x.tensor);
  if (type == OpType::Add && it != producer_.end() &&
      consumers(node_->input(1 - constant_side)) == 1 &&
      !graph_outputs_.count(node_->input(1 - constant_side))) {
    Layer& layer = network_.layers[it->second];
    if ((layer.type == OpType::FullyConnected || layer.type == OpType::Conv) &&
        layer.inputs.size() == 2 && layer.activation == Activation::None) {
      layer.inputs.push_back(
          constant_tensor(node_->input(constant_side), per_channel, Shape{1, shape.c, 1, 1}));
      network_.tensors[x.tensor].name = node_->output(0);
      alias_output(0, x);
      return;
    }
  }
  const int k =
      constant_tensor(node_->input(constant_side), std::move(per_channel), Shape{1, shape.c, 1, 1});
  const int y = define_output(0, x.rank);
  add_layer(type, {x.tensor, k}, {y});
}

void OnnxImporter::fully_connected(bool gemm) {
  const Value a = value_input(0);
  const Shape in = shape_of(a.tensor);
  if (a.rank != 2)
    fail_node("the input must be flattened (rank 2) first");
  if (gemm && attr_int("transA", 0) != 0)
    fail_node("transA is not supported");
  const Constant& b = constant_input(1, "weight");
  if (b.dims.size() != 2)
    fail_node("the weight must be a matrix");
  const bool trans_b = gemm && attr_int("transB", 0) != 0;
  const int in_features = int(trans_b ? b.dims[1] : b.dims[0]);
  const int out_features = int(trans_b ? b.dims[0] : b.dims[1]);
  if (in_features != in.c * in.h * in.w)
    fail_node("the weight's input size disagrees with the input");
  const float alpha = gemm ? attr_float("alpha", 1.0f) : 1.0f;
  const float beta = gemm ? attr_float("beta", 1.0f) : 1.0f;
  std::vector<float> weight(std::size_t(out_features) * in_features);
  for (int o = 0; o < out_features; ++o)
    for (int i = 0; i < in_features; ++i)
      weight[std::size_t(o) * in_features + i] =
          alpha * float(trans_b ? b.values[std::size_t(o) * in_features + i]
                                : b.values[std::size_t(i) * out_features + o]);
  std::vector<int> inputs{a.tensor, constant_tensor(node_->input(1), std::move(weight),
                                                    Shape{out_features, in_features, 1, 1})};
  if (gemm && has_input(2)) {
    const Constant& c = constant_input(2, "bias");
    std::vector<float> bias(out_features);
    if (c.count() == 1) {
      std::fill(bias.begin(), bias.end(), beta * float(c.values[0]));
    } else if (c.count() == out_features) {
      for (int o = 0; o < out_features; ++o)
        bias[o] = beta * float(c.values[o]);
    } else {
      fail_node("the bias must have one value per output");
    }
    inputs.push_back(
        constant_tensor(node_->input(2), std::move(bias), Shape{1, out_features, 1, 1}));
  }
  const int y = define_output(0, 2);
  add_layer(OpType::FullyConnected, std::move(inputs), {y});
}

// Flatten, Reshape, Squeeze and Unsqueeze between [N, C, H, W] and [N, C*H*W] (or [N, C] and
// [N, C, 1, 1]) move no data: the Network reads the same tensor at the other rank.
void OnnxImporter::reshape_like() {
  const Value x = value_input(0);
  const std::string& op = node_->op_type();
  const Shape in = shape_of(x.tensor);
  const std::int64_t volume = in.elements();
  int rank = -1;
  if (op == "Flatten") {
    std::int64_t axis = attr_int("axis", 1);
    if (axis < 0)
      axis += x.rank;
    if (axis != 1)
      fail_node("only flattening from axis 1 is supported");
    rank = 2;
  } else if (op == "Reshape") {
    const Constant& shape = constant_input(1, "shape");
    std::vector<std::int64_t> dims;
    for (double d : shape.values)
      dims.push_back(integer_from_file(d, "a dimension"));
    if (dims.size() == 2 && (dims[0] == 1 || dims[0] == 0 || dims[0] == -1) &&
        (dims[1] == -1 || dims[1] == volume))
      rank = 2;
    else if (dims.size() == 4 && (dims[0] == 1 || dims[0] == 0) &&
             (dims[1] == in.c || dims[1] == -1) && dims[2] == 1 && dims[3] == 1 && in.h == 1 &&
             in.w == 1)
      rank = 4;
    else
      fail_node("only a reshape to [N, C*H*W] or from [N, C] to [N, C, 1, 1] is supported");
  } else {
    std::vector<std::int64_t> axes = attr_ints("axes");
    if (axes.empty() && has_input(1))
      for (double a : constant_input(1, "axes").values)
        axes.push_back(integer_from_file(a, "an axis"));
    const int out_rank = op == "Squeeze" ? x.rank - int(axes.size()) : x.rank + int(axes.size());
    for (auto& a : axes)
      if (a < 0)
        a += op == "Squeeze" ? x.rank : out_rank;
    std::sort(axes.begin(), axes.end());
    if (axes != std::vector<std::int64_t>{2, 3} || in.h != 1 || in.w != 1)
      fail_node("only squeezing or unsqueezing the unit H and W axes is supported");
    rank = op == "Squeeze" ? 2 : 4;
  }
  if (rank == 4 && x.rank == 2 && !(in.h == 1 && in.w == 1))
    fail_node("unsupported reshape");
  alias_output(0, Value{x.tensor, rank});
}

void OnnxImporter::argmax() {
  const Value x = value_input(0);
  std::int64_t axis = attr_int("axis", 0);
  if (axis < 0)
    axis += x.rank;
  if (axis != 1)
    fail_node("only argmax over channels (axis 1) is supported");
  if (attr_int("select_last_index", 0) != 0)
    fail_node("select_last_index is not supported");
  const int y = define_output(0, x.rank);
  add_layer(OpType::ArgMax, {x.tensor}, {y});
}

void OnnxImporter::constant_node() {
  Constant c;
  if (const auto* a = attribute("value")) {
    try {
      c = read_tensor(a->t());
    } catch (const std::string& message) {
      fail_node(message);
    }
  } else if (const auto* f = attribute("value_float")) {
    c.values = {f->f()};
  } else if (const auto* fs = attribute("value_floats")) {
    c.dims = {fs->floats_size()};
    c.values.assign(fs->floats().begin(), fs->floats().end());
  } else if (const auto* i = attribute("value_int")) {
    c.values = {double(i->i())};
  } else if (const auto* is = attribute("value_ints")) {
    c.dims = {is->ints_size()};
    c.values.assign(is->ints().begin(), is->ints().end());
  } else {
    fail_node("a constant without a numeric value");
  }
  constants_[node_->output(0)] = std::move(c);
}

}  // namespace

Network import_onnx_bytes(std::string_view bytes, const std::string& source) {
  onnx::ModelProto model;
  if (bytes.empty() || bytes.size() > std::size_t(std::numeric_limits<int>::max()) ||
      !model.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    throw Error(source +
                ": not a valid ONNX model (the protobuf does not parse: corrupt or truncated?)");
  }
  return OnnxImporter(model, source).run();
}

Network import_onnx(const std::filesystem::path& path) {
  const std::string text = util::read_text(path);
  return import_onnx_bytes(text, path.string());
}

}  // namespace vkslam::cnn
