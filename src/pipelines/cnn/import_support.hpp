#pragma once
// Pieces the model importers (ONNX, TFLite) share.
#include <cstdint>
#include <filesystem>

#include "pipelines/cnn/network.hpp"

namespace vkslam::cnn {

// IEEE 754 binary16 to binary32, exactly (subnormals, infinities and NaN included).
float half_to_float(std::uint16_t half);

// Reads a model by its extension: .onnx or .tflite. Throws vkslam::Error naming the file.
Network import_model(const std::filesystem::path& path);

}  // namespace vkslam::cnn
