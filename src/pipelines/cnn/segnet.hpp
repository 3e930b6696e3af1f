#pragma once
// SegNet (Badrinarayanan et al.), the network of the DS-SLAM seed: VGG16's 13 convolutions as the
// encoder, 13 mirrored ones as the decoder, every convolution 3x3 with padding 1 followed by batch
// norm and ReLU except the last (the classifier); 2x2 max pooling with indices after each encoder
// block and max unpooling with the matching indices before each decoder block.
//
// The network is built from the seed's mode sequence, one mode per convolution in order:
//   00  the convolution alone
//   01  the convolution, then a 2x2 max pooling whose indices are kept for the decoder
//   11  the convolution, a 2x2 max pooling, and at once the unpooling with those indices
//   10  the convolution, then the unpooling with the indices of the latest pooling not yet
//       unpooled (a stack: the decoder undoes the encoder's poolings in reverse)
// so kSegNetModes gives conv1_2 + pool1, conv2_2 + pool2, conv3_3 + pool3, conv4_3 + pool4,
// conv5_3 + pool5 + upsample5 (mode 11, the bottleneck), conv5_1_D + upsample4,
// conv4_1_D + upsample3, conv3_1_D + upsample2, conv2_1_D + upsample1. Each unpooling restores
// the size its pooling saw (floor-mode pooling of an odd size drops a row; unpooling gives it
// back as zeros).
#include <cstdint>
#include <string>

#include "pipelines/cnn/network.hpp"

namespace vkslam::cnn {

inline constexpr const char* kSegNetModes =
    "00-01-00-01-00-00-01-00-00-01-00-00-11-00-00-10-00-00-10-00-00-10-00-10-00-00";

struct SegNetOptions {
  int height = 360;
  int width = 480;
  int classes = 21;        // the seed's 21 classes (Pascal VOC)
  std::uint32_t seed = 1;  // random weights (He-initialised) and batch-norm statistics
  // Every convolution's channel count divided by this (tests use narrow versions); the
  // classifier keeps `classes`.
  int channel_divisor = 1;
  std::string modes = kSegNetModes;
};

// Throws vkslam::Error on a malformed mode sequence, unbalanced poolings or a size too small for
// five poolings.
Network build_segnet(const SegNetOptions& options = {});

}  // namespace vkslam::cnn
