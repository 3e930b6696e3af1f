#pragma once
// The two precisions vkslam's CNN runtime runs a network in (vkslam::Network, vkslam::Segmenter).
namespace vkslam {

enum class Precision {
  Fp32,  // the network's own float weights and activations
  Int8,  // 8-bit dynamic fixed point: fraction lengths calibrated on calibration inputs
};

}  // namespace vkslam
