#pragma once
// vkslam::Segmenter: a segmentation network (ONNX or TFLite, or one of the built-in models) run
// on Vulkan compute graphs by vkslam's CNN runtime, in fp32 or in the DS-SLAM seed's 8-bit
// dynamic fixed point (int8, calibrated on a few images first). Each image is resized to the
// network's input, normalised as the model card says, run, and its class map and person
// probability are returned at the image's size.
//
// Model specs:
//   <file>.onnx | <file>.tflite  a model file, with an optional <file>.json model card beside it
//                                (mean, scale, channel order, output kind, person class, labels)
//   builtin:person               the synthetic world's person network (shipped with vkslam)
//   builtin:selfie               MediaPipe selfie segmentation 256x256 (scripts/fetch-models)
//   builtin:selfie-landscape     MediaPipe selfie segmentation 144x256 (scripts/fetch-models)
//   builtin:segnet               SegNet 360x480, 21 classes, random weights: for timing only
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vkslam/context.hpp"
#include "vkslam/error.hpp"
#include "vkslam/graph.hpp"
#include "vkslam/precision.hpp"

namespace vkslam {

namespace slam {
class ModelSegmenter;
}

using SegmenterPrecision = Precision;  // the name the Segmenter had before vkslam::Network

struct SegmenterParams {
  SegmenterPrecision precision = SegmenterPrecision::Fp32;
  // Int8 only (required there): 8-bit BGR images like the ones to segment; at most 8 of them,
  // evenly spaced, are used.
  std::vector<cv::Mat> calibration_images;
};

struct Segmentation {
  cv::Mat classes;  // CV_8UC1 at the image's size (nearest): the argmax class of each pixel
  // CV_32FC1 at the image's size (bilinear), in [0, 1]: the person probability (the sigmoid of a
  // one-channel output, or the person class's softmax); empty for a model without a person.
  cv::Mat person_probability;
  // CV_8UC1 at the image's size, 255 = person (probability above 0.5, or the argmax is the person
  // class); empty for a model without a person.
  cv::Mat person_mask;
};

class Segmenter {
 public:
  // Loads the model `model_spec` (see above) on `context` (which must outlive this object).
  // Throws vkslam::Error naming the model and the problem: a missing file, an unknown extension
  // or built-in, a corrupt model or card, an operator the runtime lacks, or int8 without
  // calibration images.
  Segmenter(Context& context, const std::string& model_spec, const SegmenterParams& params = {});
  ~Segmenter();
  Segmenter(const Segmenter&) = delete;
  Segmenter& operator=(const Segmenter&) = delete;

  // Segments one image of any size: CV_8UC3 (BGR, OpenCV's order), CV_8UC4 (BGRA) or CV_8UC1
  // (grey). Throws vkslam::Error for another type or an empty image.
  Segmentation segment(const cv::Mat& image);

  const std::string& model_spec() const;
  std::string description() const;          // the model card's description
  std::vector<std::string> labels() const;  // class names where the card gives them, else empty
  bool has_person() const;                  // person_probability and person_mask are filled
  bool random_weights() const;              // builtin:segnet: the masks mean nothing
  // A model file without its <file>.json card: the card looked for and the defaults used in its
  // place (worth telling a user: a wrong guess gives empty masks). Empty otherwise.
  std::string missing_card_notice() const;
  SegmenterPrecision precision() const;
  int input_width() const;   // the network's input, pixels
  int input_height() const;  // (images are resized to it)
  // GPU time of the latest segment() in milliseconds (0 without timestamps).
  double last_gpu_ms() const;
  // The network's graph with its per-node times and traffic so far.
  GraphInfo graph() const;

 private:
  std::unique_ptr<slam::ModelSegmenter> impl_;
};

}  // namespace vkslam
