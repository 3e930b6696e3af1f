#pragma once
// The person segmentation network of the dynamic-filtering seed (its Fig. 4 and Table 1) as a
// built-in architecture: S1 and S2 of two CBR6 each (conv + batch norm + ReLU6), S3 and S4 of two
// STDCL blocks each, the residual AT block on S4, the fusion block of S2 and AT at 1/4 of the
// input, a 1x1 classifier and a 4x bilinear upsampling to the input size. At 384x640 and width
// multiplier 1 the stage outputs are Table 1's: 192x320x32, 96x160x64, 48x80x128, 24x40x256,
// 24x40x256 (AT), 96x160x64 (fusion; the table prints 90x160), then 384x640 x classes.
//
// The blocks, as the seed's figures describe them:
//   STDCL(c, s)  three 3x3 CBR6 in sequence, the first with stride s, giving c/2, c/4, c/4
//                channels, concatenated (receptive fields 3, 5, 7 at stride 1; 3, 7, 11 at 2)
//   AT           y = x + x * sigmoid(BN(FC(GAP(x))))
//   Fusion(c)    bilateral guided aggregation with 3x3 standard convolutions and concatenation:
//                detail = S2, semantic = AT (1/16)
//                left  = conv_bn(detail) * sigmoid(up4(conv_bn(semantic)))
//                right = up4(avgpool3x3s2(conv_bn_s2(detail)) * sigmoid(conv_bn(semantic)))
//                out   = CBR6(concat(left, right)) with c channels
// tools/train_person_model.py builds the same network in PyTorch (the shipped model).
#include <cstdint>
#include <string>
#include <vector>

#include "pipelines/cnn/network.hpp"

namespace vkslam::cnn {

struct PersonNetConfig {
  int input_height = 384;  // a multiple of 16
  int input_width = 640;   // a multiple of 16
  // Scales every channel count; each is rounded to a multiple of 8 (at least 8).
  double width_multiplier = 1.0;
  int classes = 2;  // background, person
  // Random weights and batch-norm statistics are drawn from this seed.
  std::uint64_t weight_seed = 1;
};

// The channel count of a layer that Table 1 gives as `table_channels`, under `width_multiplier`.
int person_net_channels(int table_channels, double width_multiplier);

// The tensor names of the stage outputs, in Table 1's order: "s1", "s2", "s3", "s4", "at",
// "fusion", and "logits" (the network's output, at the input size).
const std::vector<std::string>& person_net_stage_names();

// Builds the network with BatchNorm layers of their own (fold_batch_norm merges them into the
// convolutions) and shapes filled in by infer_shapes. Throws vkslam::Error on a bad config.
Network build_person_net(const PersonNetConfig& config);

}  // namespace vkslam::cnn
