#pragma once
// The seed's 8-bit dynamic fixed point (DS-SLAM SegNet accelerator, section 3.2), done on the
// host before inference:
//
//  1. prepare(): conv and BN merged (fold_batch_norm); a BatchNorm that cannot be merged becomes
//     a depthwise 1x1 convolution; a sigmoid or hard-swish fused into a layer is split off into
//     an Activation layer of its own, so that the pre-activation tensor gets a fraction length.
//  2. Every activation tensor gets one fraction length f (value = q * 2^-f, q an int8), chosen on
//     calibration images from the fp32 run: f = floor(log2(127 / max|x|)), eq. 1 with the sign
//     bit taken out of the N = 8 bits (see fraction_for_max); optionally a quantile of |x| in
//     place of the max. Max pooling, unpooling and resize keep their input's fraction length,
//     concatenation the smallest of its inputs', average pooling at least its input's (up to 8
//     more, as calibrated: an average spans less than its input); the output fraction length of
//     a layer is the input fraction length of the next.
//  3. The filters (output channels) of each convolution are grouped by their value distribution:
//     each filter's own eq. 1 fraction from its max|w|; filters with the same fraction form a
//     group; while there are more than max_filter_groups groups, the two neighbouring groups
//     (in fraction order) whose merge costs the fewest bits (filters moved times the fraction
//     they lose) are merged into the smaller fraction. Each group has one power-of-two scale and
//     its weights are w' = round(w * 2^f_w) (eq. 2, saturated to [-127, 127]).
//  4. Biases are int32 at the accumulator's fraction length f_in + f_w(group).
//  5. Requantization: the int32 accumulator is shifted right by s = f_acc - f_out with rounding
//     half up, (acc + 2^(s-1)) >> s (arithmetic), or left when s < 0, then saturated to
//     [-128, 127]; ReLU / ReLU6 clamp after it. Standalone activations (and the split-off
//     sigmoid / hard-swish) are 256-entry lookup tables from q_in to q_out, computed in double.
//
// The seed reorders feature maps with 1x1 filters because its compute units take a group's
// filters together; here each output channel carries its group's shift, so no reordering layer
// is needed and channels keep the model's order.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pipelines/cnn/network.hpp"

namespace vkslam::vk {
class Context;
}

namespace vkslam::cnn {

constexpr int kInt8Max = 127;
constexpr int kInt8Min = -128;
// Fraction lengths are kept in these ranges so every shift stays within int32.
constexpr int kMinFraction = -8;
constexpr int kMaxActivationFraction = 16;
constexpr int kMaxWeightFraction = 20;
constexpr int kMaxShift = 30;
constexpr std::int32_t kMaxBias = 1 << 30;

struct QuantizationOptions {
  int max_filter_groups = 4;
  // The activation range eq. 1 sees: per calibration image this quantile of |x|, the largest
  // over the images; 1.0 is the max |x|, the seed's rule as written. The default 0.999 keeps
  // rare outliers from costing every other value its precision: on MediaPipe's selfie
  // segmentation the max rule leaves 89% of astronaut.png's mask pixels agreeing with fp32,
  // 0.999 98.6% (docs/benchmarks.md).
  double activation_quantile = 0.999;
};

// The seed's eq. 1 for a signed 8-bit number: the largest f with max_abs * 2^f <= 127 (eq. 1's
// 2^N - 1 counts the sign bit as magnitude, and its ceil would overflow int8), clamped to
// [kMinFraction, max_fraction]; max_fraction when max_abs is 0.
int fraction_for_max(double max_abs, int max_fraction);

// Requantization by arithmetic shift, round half up, saturation to int8 (the GPU's rule too).
std::int32_t shift_round(std::int32_t value, int shift);
std::int8_t saturate_int8(std::int32_t value);

struct QuantizedLayer {
  // Conv, ConvTranspose, FullyConnected: the weights in the network's layout, one int8 each.
  std::vector<std::int8_t> weights;
  std::vector<int> filter_group;        // per output channel
  std::vector<int> group_fraction;      // f_w per group
  std::vector<std::int32_t> bias;       // per output channel, at f_in + f_w(group)
  std::vector<std::int32_t> shift;      // per output channel: f_in + f_w(group) - f_out
  std::vector<std::int8_t> lookup;      // Activation: q_out for q_in = i - 128
  std::int32_t relu6_limit = kInt8Max;  // Relu6: round(6 * 2^f_out), saturated
};

struct QuantizedNetwork {
  Network network;                     // the prepared float network (shapes inferred)
  std::vector<int> fraction;           // per tensor: activation fraction length; 0 for others
  std::vector<bool> index_tensor;      // MaxPool indices and ArgMax outputs: int32, not int8
  std::vector<QuantizedLayer> layers;  // per layer of `network`
};

// Step 1 above. The result has its shapes inferred.
Network prepare_for_int8(const Network& network);

// Per tensor, the largest over the calibration runs of the `quantile` of |x| (1.0: max |x|): the
// smallest |x| that at least that share of the tensor's values do not exceed.
struct CalibrationStats {
  std::vector<double> max_abs;
  int images = 0;
};
// Adds one fp32 run of the prepared network (every tensor's values, indexed like its tensors).
void accumulate_calibration(const Network& prepared, const std::vector<std::vector<float>>& values,
                            CalibrationStats& stats, double quantile = 1.0);

// Steps 2-5 from the calibration statistics.
QuantizedNetwork quantize(const Network& prepared, const CalibrationStats& stats,
                          const QuantizationOptions& options = {});
// The same from given activation fraction lengths (per tensor name), as saved by
// save_fractions; tensors missing from the file are an error.
QuantizedNetwork quantize_with_fractions(const Network& prepared,
                                         const std::vector<int>& tensor_fraction,
                                         const QuantizationOptions& options = {});

// Computes every tensor of a network in fp32 (the CPU reference), given its inputs.
using Fp32Forward = std::function<std::vector<std::vector<float>>(
    const Network& network, const std::vector<std::vector<float>>& inputs)>;
// The fp32 CPU reference of the runtime (double precision; slow on SegNet-sized networks).
Fp32Forward cpu_fp32_forward();
// The fp32 GPU runtime, layer by layer with every tensor kept. It builds its graph on the first
// call and reuses it while called with the same network.
Fp32Forward gpu_fp32_forward(vk::Context& context);

// Prepares, runs `forward` on every calibration input (one vector per network input, NCHW
// float), and quantizes.
QuantizedNetwork calibrate(const Network& network,
                           std::span<const std::vector<std::vector<float>>> calibration_inputs,
                           const Fp32Forward& forward, const QuantizationOptions& options = {});

// Turns an image (BGR, 8-bit, as cv::imread gives) into the network input's NCHW floats.
using Preprocess = std::function<std::vector<float>(const cv::Mat& bgr, const Shape& input)>;
// Resize to the input's size, RGB order, values in [0, 1].
std::vector<float> preprocess_rgb_unit(const cv::Mat& bgr, const Shape& input);

// Every image (png, jpg, jpeg, bmp) in `folder` as the calibration set of a one-input network.
// Throws vkslam::Error when the folder is missing, has no image or an image does not load.
QuantizedNetwork calibrate_from_folder(const Network& network, const std::filesystem::path& folder,
                                       const Preprocess& preprocess, const Fp32Forward& forward,
                                       const QuantizationOptions& options = {});

// The chosen activation fraction lengths as JSON ({"network": ..., "fractions": {tensor: f}}).
void save_fractions(const QuantizedNetwork& quantized, const std::filesystem::path& path);
// Reads them back for the prepared form of `network` and quantizes.
QuantizedNetwork load_fractions(const Network& network, const std::filesystem::path& path,
                                const QuantizationOptions& options = {});

}  // namespace vkslam::cnn
