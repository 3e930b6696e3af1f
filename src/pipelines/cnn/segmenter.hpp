#pragma once
// The CNN runtime's front type for segmentation: an image in (OpenCV, 8-bit BGR, BGRA or grey),
// resized and normalised into the network's input, the network run on the GPU, and the class
// map (the seed's argmax of the logits, on the GPU) and the person probability out, at the
// image's size.
#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include <filesystem>
#include <memory>
#include <optional>

#include "pipelines/cnn/network.hpp"
#include "pipelines/cnn/quantization.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "pipelines/cnn/runtime_int8.hpp"
#include "vk/context.hpp"

namespace vkslam::cnn {

// Network input = (pixel - mean) * scale per channel, pixels 0-255, channels in network order.
struct Preprocessing {
  std::array<float, 3> mean{0.0f, 0.0f, 0.0f};
  std::array<float, 3> scale{1.0f / 255.0f, 1.0f / 255.0f, 1.0f / 255.0f};
  bool rgb = true;  // network channel 0 is red (OpenCV images are BGR)
};

// What a one-channel output holds; a multi-channel output always holds logits.
enum class OutputKind { Logits, Probability };

enum class Precision { Fp32, Int8 };
const char* precision_name(Precision precision);

struct SegmenterOptions {
  Preprocessing preprocessing;
  // Int8: the DS-SLAM seed's 8-bit dynamic fixed point, its fraction lengths calibrated by the
  // fp32 runtime on `calibration_images` (BGR, 8-bit) before the first image.
  Precision precision = Precision::Fp32;
  std::vector<cv::Mat> calibration_images;
  QuantizationOptions quantization;
  RuntimeOptions runtime;
  OutputKind output = OutputKind::Logits;
  // For a multi-class network: the person class, whose softmax probability person_probability
  // gives; -1 for none. A one-channel network's output is the person score itself.
  int person_class = -1;
};

struct Segmentation {
  cv::Mat classes;             // CV_8UC1 at the image's size (nearest): the argmax class
  cv::Mat person_probability;  // CV_32FC1 at the image's size (bilinear); empty without a person
  std::vector<float> logits;   // the network's output, NCHW at its own resolution
  Shape logits_shape;
};

// The network input for `image`: resized to the input's size (area when shrinking, else
// bilinear), BGR reordered as the preprocessing says, (pixel - mean) * scale, NCHW; a
// one-channel network gets the BT.601 luma.
std::vector<float> preprocess_image(const cv::Mat& image, const Shape& input,
                                    const Preprocessing& preprocessing);

class Segmenter {
 public:
  // The network has one input of 1 or 3 channels and one output. Int8 throws vkslam::Error
  // without calibration images.
  Segmenter(vk::Context& context, Network network, SegmenterOptions options = {});
  ~Segmenter();

  Segmentation segment(const cv::Mat& image);

  // The graph that runs the network in the chosen precision (its timings, its nodes).
  vk::Graph& graph();
  const vk::Graph& graph() const;
  // The fp32 runtime (also the int8 path's calibrator).
  const NetworkRuntime& runtime() const { return runtime_; }
  NetworkRuntime& runtime() { return runtime_; }
  // The int8 network and runtime, with Precision::Int8.
  const Int8Runtime* int8_runtime() const { return int8_.get(); }
  Shape input_shape() const;
  Shape output_shape() const;
  const SegmenterOptions& options() const { return options_; }

  // The normalised NCHW input segment() feeds the network for `image` (also what tests check).
  std::vector<float> preprocess(const cv::Mat& image) const;

 private:
  SegmenterOptions options_;
  NetworkRuntime runtime_;
  std::unique_ptr<Int8Runtime> int8_;
  int logits_ = -1;  // tensor indices in runtime_.network()
  int argmax_ = -1;
};

}  // namespace vkslam::cnn
