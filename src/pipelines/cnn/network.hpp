#pragma once
// A convolutional network as the CNN runtime executes it and as the model importers (ONNX,
// TFLite) and the built-in architectures (SegNet, the person network) produce it: tensors in
// NCHW with a batch of one, constant tensors holding float32 weights, and a topologically ordered
// list of layers that name their input and output tensors by index.
//
// Weight layouts follow ONNX, whatever the source format (the TFLite importer transposes):
//   Conv           weight [C_out, C_in / groups, kH, kW], bias [C_out] (optional)
//   ConvTranspose  weight [C_in, C_out / groups, kH, kW], bias [C_out] (optional)
//   FullyConnected weight [C_out, C_in], bias [C_out] (optional); the input is flattened in
//                  C, H, W order
//   BatchNorm      scale, bias, mean, variance, each [C];
//                  y = scale (x - mean) / sqrt(var + eps) + bias
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace vkslam::cnn {

// Constant tensors use the same four fields for their own shape: a 4-D weight [O, I, kH, kW] is
// {n = O, c = I, h = kH, w = kW}, a 2-D one [O, I] is {O, I, 1, 1}, a 1-D one [C] is {1, C, 1, 1}.
struct Shape {
  int n = 1;
  int c = 0;
  int h = 1;
  int w = 1;
  // Saturates at INT64_MAX: a corrupt model file may give any four ints.
  std::int64_t elements() const {
    std::int64_t e = n;
    if (__builtin_mul_overflow(e, std::int64_t{c}, &e) ||
        __builtin_mul_overflow(e, std::int64_t{h}, &e) ||
        __builtin_mul_overflow(e, std::int64_t{w}, &e)) {
      return std::numeric_limits<std::int64_t>::max();
    }
    return e;
  }
  bool operator==(const Shape&) const = default;
};

struct Tensor {
  std::string name;
  Shape shape;
  std::vector<float> data;  // weights for a constant tensor (shape.elements() values), else empty
  bool constant = false;
};

enum class OpType {
  Conv,           // any kernel, stride, padding, dilation, groups (groups == C_in: depthwise)
  ConvTranspose,  // stride, padding, output_padding, dilation, groups
  BatchNorm,      // folded into the preceding Conv by fold_batch_norm where it can be
  Activation,     // `activation` applied alone
  MaxPool,        // outputs[1], when present, receives the argmax indices (see below); floor
                  // mode: an importer turns ceil mode into extra bottom/right padding
  MaxUnpool,      // inputs: values, indices; scatters into a zeroed tensor of `output_shape`
                  // (default: (H - 1) stride - pads + kernel, as ONNX)
  AveragePool,    // windowed; count_include_pad says whether padding counts in the divisor
  GlobalAveragePool,
  Resize,  // bilinear or nearest, to `output_shape`'s h, w
  Concat,  // along channels
  Add,     // elementwise; the second input may be [1, C, 1, 1] (channel broadcast)
  Mul,     // elementwise; the second input may be [1, C, 1, 1] (channel broadcast)
  FullyConnected,
  ArgMax,  // over channels: output [1, 1, H, W] holding the class index as a float
};

enum class Activation { None, Relu, Relu6, HardSwish, Sigmoid };

enum class ResizeMode { Nearest, Bilinear };
// How an output pixel maps to input coordinates (ONNX's coordinate_transformation_mode; TFLite's
// align_corners and half_pixel_centers map onto the same three).
enum class ResizeCoordinates { HalfPixel, AlignCorners, Asymmetric };

struct Layer {
  OpType type = OpType::Conv;
  std::string name;          // the source model's node name, for messages and timings
  std::vector<int> inputs;   // tensor indices; for Conv etc. [data, weight, bias?]
  std::vector<int> outputs;  // tensor indices

  // Conv, ConvTranspose, MaxPool, AveragePool, MaxUnpool: the window geometry.
  int kernel_h = 1, kernel_w = 1;
  int stride_h = 1, stride_w = 1;
  int pad_top = 0, pad_left = 0, pad_bottom = 0, pad_right = 0;
  int dilation_h = 1, dilation_w = 1;
  int groups = 1;
  int output_padding_h = 0, output_padding_w = 0;  // ConvTranspose
  bool count_include_pad = false;                  // AveragePool
  // Fused after Conv, ConvTranspose, FullyConnected, Add, Mul, BatchNorm; the op itself for
  // OpType::Activation.
  Activation activation = Activation::None;
  float epsilon = 1e-5f;  // BatchNorm

  ResizeMode resize_mode = ResizeMode::Bilinear;
  ResizeCoordinates resize_coordinates = ResizeCoordinates::HalfPixel;
  // MaxUnpool and Resize: the output's shape when the op cannot infer it from its inputs.
  std::optional<Shape> output_shape;
};

// MaxPool indices (and MaxUnpool's index input) are the flat position of the maximum within its
// channel plane of the pooled input, y * W + x, stored as a float (exact below 2^24), as OpenCV's
// dnn returns them. Ties take the first maximum in row-major window order.

struct Network {
  std::string name;
  std::vector<Tensor> tensors;
  std::vector<Layer> layers;  // topologically ordered
  std::vector<int> inputs;    // non-constant tensors fed by the caller
  std::vector<int> outputs;

  int add_tensor(Tensor tensor);  // returns its index
};

// Fills in every non-constant tensor's shape from the inputs' shapes and the layers, checking
// every layer (input counts, weight shapes, channel agreement, windows that fit). Throws
// vkslam::Error naming the layer and what is wrong.
void infer_shapes(Network& network);

// Merges each BatchNorm whose input is produced by a Conv or ConvTranspose used nowhere else into
// that layer's weights and bias (the seed's conv+BN merge) and removes it; the BatchNorm's fused
// activation moves onto the convolution. Other BatchNorms stay.
void fold_batch_norm(Network& network);

const char* op_name(OpType type);
const char* activation_name(Activation activation);

}  // namespace vkslam::cnn
