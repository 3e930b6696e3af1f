#pragma once
// The CPU int8 reference of the quantized network: every operator in integers, with the rules
// of quantization.hpp. The GPU int8 path (runtime_int8.hpp) matches it bit for bit.
//
// The int8 domain: the network inputs are quantized at their calibrated fraction length
// (q = saturate(floor(x * 2^f + 0.5)), computed in float); from there on every operator works
// on int8 tensors (int32 for MaxPool indices and ArgMax's class index); the network outputs are
// dequantized (q * 2^-f, exact in float), an ArgMax output is the class index as a float.
//
//  Conv, ConvTranspose, FullyConnected  int32 sum of int8 products plus the int32 bias, shifted
//                             by the output channel's group shift, saturated, ReLU/ReLU6
//  Activation                 256-entry lookup table (sigmoid, hard-swish, ReLU, ReLU6)
//  MaxPool                    int8 max, indices y * W + x of the first maximum (padding skipped)
//  MaxUnpool                  an input's value lands at its index when the index lies within
//                             its own pooling window; later inputs win; zero elsewhere
//  AveragePool, GlobalAveragePool  int32 sum shifted up to the output's fraction length,
//                             divided by the count, rounding half up
//  Resize                     nearest: a copy; bilinear: weights in Q11 per axis, the sum
//                             shifted by 22 with rounding half up
//  Add                        both inputs shifted up to the larger fraction length, added,
//                             requantized; Mul: the int16 product requantized
//  Concat                     each input shifted down to the output's fraction length
//  ArgMax                     over channels, the first maximum
#include <cstdint>
#include <span>
#include <vector>

#include "pipelines/cnn/quantization.hpp"

namespace vkslam::cnn {

// Per tensor: int8 values (activation tensors) or int32 values (index tensors), NCHW.
struct Int8Values {
  std::vector<std::vector<std::int8_t>> q;
  std::vector<std::vector<std::int32_t>> index;
};

std::vector<std::int8_t> quantize_values(std::span<const float> values, int fraction);
std::vector<float> dequantize_values(std::span<const std::int8_t> values, int fraction);

// Sampling taps of one resize axis: output coordinate o reads i0[o] and i1[o] with the weights
// 2048 - w1[o] and w1[o] (bilinear; Q11), or i0[o] alone (nearest).
struct ResizeTaps {
  std::vector<std::int32_t> i0, i1, w1;
};
ResizeTaps resize_taps(int in_size, int out_size, ResizeMode mode, ResizeCoordinates coordinates);
constexpr int kResizeWeightBits = 11;

// Rounds a / b (b > 0) half up, in integers.
std::int32_t divide_round(std::int32_t a, std::int32_t b);

// Runs the whole quantized network; `inputs` are float NCHW, one per network input.
Int8Values reference_int8(const QuantizedNetwork& network,
                          const std::vector<std::vector<float>>& inputs);

// One layer on given int8 / index tensors (every tensor the layer reads must be set).
void reference_int8_layer(const QuantizedNetwork& network, std::size_t layer, Int8Values& values);

// The network outputs as floats (dequantized; class indices for ArgMax outputs).
std::vector<std::vector<float>> int8_outputs(const QuantizedNetwork& network,
                                             const Int8Values& values);

}  // namespace vkslam::cnn
