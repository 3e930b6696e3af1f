#include "pipelines/cnn/segmenter.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

// The network with an ArgMax over its output's channels appended (when it has several).
Network with_argmax(Network network) {
  if (network.inputs.size() != 1 || network.outputs.size() != 1) {
    throw Error("segmentation: network '" + network.name + "' must have one input and one " +
                "output, it has " + std::to_string(network.inputs.size()) + " and " +
                std::to_string(network.outputs.size()));
  }
  infer_shapes(network);
  const Shape in = network.tensors[network.inputs[0]].shape;
  if (in.c != 1 && in.c != 3) {
    throw Error("segmentation: network '" + network.name + "' takes " + std::to_string(in.c) +
                " input channels; an image gives 1 or 3");
  }
  const int logits = network.outputs[0];
  if (network.tensors[logits].shape.c > 1) {
    Layer argmax;
    argmax.type = OpType::ArgMax;
    argmax.name = "argmax";
    argmax.inputs = {logits};
    argmax.outputs = {network.add_tensor({"classes", {}, {}, false})};
    network.layers.push_back(argmax);
    network.outputs.push_back(argmax.outputs[0]);
  }
  return network;
}

}  // namespace

Segmenter::Segmenter(vk::Context& context, Network network, SegmenterOptions options)
    : options_(options), runtime_(context, with_argmax(std::move(network)), options.runtime) {
  logits_ = runtime_.network().outputs[0];
  if (runtime_.network().outputs.size() > 1)
    argmax_ = runtime_.network().outputs[1];
  const int classes = output_shape().c;
  if (options_.person_class >= classes) {
    throw Error("segmentation: person class " + std::to_string(options_.person_class) +
                " is past the network's " + std::to_string(classes) + " classes");
  }
  if (options_.precision == Precision::Int8) {
    if (options_.calibration_images.empty()) {
      throw Error("segmentation: int8 needs calibration images to choose its fraction lengths");
    }
    std::vector<std::vector<std::vector<float>>> inputs;
    for (const cv::Mat& image : options_.calibration_images)
      inputs.push_back({preprocess(image)});
    int8_ = std::make_unique<Int8Runtime>(
        context,
        calibrate(runtime_.network(), inputs, gpu_fp32_forward(context), options_.quantization),
        Int8Schedule::Fused);
  }
}

Shape Segmenter::input_shape() const {
  return runtime_.network().tensors[runtime_.network().inputs[0]].shape;
}

Shape Segmenter::output_shape() const {
  return runtime_.network().tensors[logits_].shape;
}

const char* precision_name(Precision precision) {
  return precision == Precision::Int8 ? "int8" : "fp32";
}

std::vector<float> Segmenter::preprocess(const cv::Mat& image) const {
  return preprocess_image(image, input_shape(), options_.preprocessing);
}

std::vector<float> preprocess_image(const cv::Mat& image, const Shape& in, const Preprocessing& p) {
  if (image.empty() || image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
    throw Error("segmentation: the image must be 8-bit grey, BGR or BGRA");
  }
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = image;
  }
  cv::Mat sized;
  if (bgr.cols != in.w || bgr.rows != in.h) {
    // Shrinking averages (no aliasing, as the person model's training frames were made);
    // enlarging interpolates.
    const bool shrink = bgr.cols > in.w || bgr.rows > in.h;
    cv::resize(bgr, sized, cv::Size(in.w, in.h), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  } else {
    sized = bgr;
  }
  std::vector<float> values(static_cast<std::size_t>(in.elements()));
  const std::size_t plane = std::size_t(in.h) * in.w;
  for (int y = 0; y < in.h; ++y) {
    const auto* row = sized.ptr<cv::Vec3b>(y);
    for (int x = 0; x < in.w; ++x) {
      const std::size_t i = std::size_t(y) * in.w + x;
      if (in.c == 1) {
        // A grey network: the BT.601 luma of the pixel.
        const float luma = 0.299f * row[x][2] + 0.587f * row[x][1] + 0.114f * row[x][0];
        values[i] = (luma - p.mean[0]) * p.scale[0];
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        const int source = p.rgb ? 2 - c : c;  // BGR storage
        values[c * plane + i] = (float(row[x][source]) - p.mean[c]) * p.scale[c];
      }
    }
  }
  return values;
}

Segmenter::~Segmenter() = default;

vk::Graph& Segmenter::graph() {
  return int8_ ? int8_->graph() : runtime_.graph();
}
const vk::Graph& Segmenter::graph() const {
  return int8_ ? int8_->graph() : runtime_.graph();
}

Segmentation Segmenter::segment(const cv::Mat& image) {
  Segmentation out;
  std::vector<float> argmax;
  if (int8_) {
    const std::vector<std::vector<float>> outputs = int8_->run({preprocess(image)});
    out.logits = outputs[0];
    if (outputs.size() > 1)
      argmax = outputs[1];
  } else {
    runtime_.set_input(0, preprocess(image));
    runtime_.run();
    out.logits = runtime_.read(logits_);
    if (argmax_ >= 0)
      argmax = runtime_.read(argmax_);
  }
  out.logits_shape = output_shape();
  const Shape s = out.logits_shape;
  const cv::Size size(image.cols, image.rows);
  cv::Mat classes(s.h, s.w, CV_8UC1), probability;
  const std::size_t plane = std::size_t(s.h) * s.w;
  if (s.c == 1) {
    probability.create(s.h, s.w, CV_32FC1);
    for (std::size_t i = 0; i < plane; ++i) {
      const float v = out.logits[i];
      const float p = options_.output == OutputKind::Probability ? std::clamp(v, 0.0f, 1.0f)
                                                                 : 1.0f / (1.0f + std::exp(-v));
      probability.at<float>(static_cast<int>(i)) = p;
      classes.at<std::uint8_t>(static_cast<int>(i)) = p > 0.5f ? 1 : 0;
    }
  } else {
    for (std::size_t i = 0; i < plane; ++i) {
      classes.at<std::uint8_t>(static_cast<int>(i)) =
          static_cast<std::uint8_t>(std::min(argmax[i], 255.0f));
    }
    if (options_.person_class >= 0) {
      probability.create(s.h, s.w, CV_32FC1);
      for (std::size_t i = 0; i < plane; ++i) {
        float top = out.logits[i];
        for (int c = 1; c < s.c; ++c)
          top = std::max(top, out.logits[c * plane + i]);
        double sum = 0;
        for (int c = 0; c < s.c; ++c)
          sum += std::exp(double(out.logits[c * plane + i]) - top);
        probability.at<float>(static_cast<int>(i)) = static_cast<float>(
            std::exp(double(out.logits[options_.person_class * plane + i]) - top) / sum);
      }
    }
  }
  cv::resize(classes, out.classes, size, 0, 0, cv::INTER_NEAREST);
  if (!probability.empty()) {
    cv::resize(probability, out.person_probability, size, 0, 0, cv::INTER_LINEAR);
  }
  return out;
}

}  // namespace vkslam::cnn
