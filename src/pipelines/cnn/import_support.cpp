#include "pipelines/cnn/import_support.hpp"

#include <bit>
#include <cmath>

#include "pipelines/cnn/onnx_import.hpp"
#include "pipelines/cnn/tflite_import.hpp"
#include "util/error.hpp"

namespace vkslam::cnn {

float half_to_float(std::uint16_t half) {
  const std::uint32_t sign = (half >> 15) & 1u;
  const std::uint32_t exponent = (half >> 10) & 0x1fu;
  const std::uint32_t mantissa = half & 0x3ffu;
  float magnitude;
  if (exponent == 0) {
    magnitude = std::ldexp(static_cast<float>(mantissa), -24);  // zero or subnormal
  } else if (exponent == 31) {
    magnitude = mantissa == 0 ? INFINITY : NAN;
  } else {
    magnitude = std::bit_cast<float>(((exponent + 112u) << 23) | (mantissa << 13));
  }
  return sign ? -magnitude : magnitude;
}

Network import_model(const std::filesystem::path& path) {
  const std::string extension = path.extension().string();
  if (extension == ".onnx") {
    return import_onnx(path);
  }
  if (extension == ".tflite") {
    return import_tflite(path);
  }
  throw Error(path.string() + ": unknown model format '" + extension +
              "' (expected .onnx or .tflite)");
}

}  // namespace vkslam::cnn
