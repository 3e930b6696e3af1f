#pragma once
// Reads an ONNX model (a ModelProto, parsed with the schema Debian's libonnx-dev ships) into the
// runtime's Network. Each node maps onto the runtime's ops: Conv, ConvTranspose,
// BatchNormalization, Relu, Clip(0, 6) and Clip(0, inf), HardSwish (and the HardSigmoid-times-x
// form older exporters write), Sigmoid, MaxPool (with its Indices output), MaxUnpool, AveragePool,
// GlobalAveragePool and ReduceMean over H and W, Resize and Upsample (nearest and bilinear),
// Concat along channels, Add, Sub, Mul and Div (a constant or channel-broadcast second operand),
// Gemm and MatMul after Flatten or Reshape (fully connected), ArgMax over channels; Identity and
// Dropout disappear, Softmax disappears where only an ArgMax reads it, constants and initializers
// become constant tensors, and an activation whose input is read by it alone is fused into the
// layer before it. Anything else is a vkslam::Error naming the file, the node and the operator.
//
// MaxPool indices follow the Network's convention (per channel plane), which differs from ONNX's
// (flat over the whole tensor); MaxUnpool reads them from a MaxPool of the same model only, so
// the pair computes what ONNX specifies.
#include <filesystem>
#include <string>
#include <string_view>

#include "pipelines/cnn/network.hpp"

namespace vkslam::cnn {

Network import_onnx(const std::filesystem::path& path);
// `source` names the bytes in messages (a file name).
Network import_onnx_bytes(std::string_view bytes, const std::string& source);

}  // namespace vkslam::cnn
