#pragma once
// Reads a TensorFlow Lite model (FlatBuffer, identifier "TFL3"; float32 or float16 weights behind
// DEQUANTIZE) into the runtime's Network, transposing NHWC activations and OHWI / 1HWO weights to
// the Network's NCHW and ONNX weight layouts. Maps CONV_2D, DEPTHWISE_CONV_2D, TRANSPOSE_CONV,
// MediaPipe's custom Convolution2DTransposeBias, FULLY_CONNECTED, ADD, MUL, RELU, RELU6,
// HARD_SWISH, LOGISTIC, AVERAGE_POOL_2D, MAX_POOL_2D, MEAN over H and W, RESIZE_BILINEAR,
// RESIZE_NEAREST_NEIGHBOR, CONCATENATION along channels, PAD where a convolution (or an average
// pool counting padding) after it can absorb it, RESHAPE to a flat vector before
// FULLY_CONNECTED, and DEQUANTIZE of constant weights. Anything else is a vkslam::Error naming
// the file, the operator's index and its name.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "pipelines/cnn/network.hpp"

namespace vkslam::cnn {

Network import_tflite(const std::filesystem::path& path);
// `source` names the bytes in messages (a file name).
Network import_tflite_bytes(std::span<const std::uint8_t> bytes, const std::string& source);

}  // namespace vkslam::cnn
