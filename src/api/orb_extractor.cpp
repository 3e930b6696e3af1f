#include "vkslam/orb_extractor.hpp"

#include <opencv2/imgproc.hpp>

#include "api/access.hpp"
#include "pipelines/orb/extractor.hpp"

namespace vkslam {
namespace {

orb::OrbParams runtime_params(const OrbExtractorParams& p) {
  orb::OrbParams r;
  r.nfeatures = p.nfeatures;
  r.scale_factor = p.scale_factor;
  r.nlevels = p.nlevels;
  r.edge_threshold = p.edge_threshold;
  r.first_level = p.first_level;
  r.wta_k = p.wta_k;
  r.score = p.fast_score ? orb::ScoreType::Fast : orb::ScoreType::Harris;
  r.patch_size = p.patch_size;
  r.fast_threshold = p.fast_threshold;
  return r;
}

// The grey image the extractor runs on: `image` itself when it is CV_8UC1, else its conversion.
cv::Mat grey(const cv::Mat& image, std::uint32_t width, std::uint32_t height) {
  if (image.cols != static_cast<int>(width) || image.rows != static_cast<int>(height)) {
    throw Error("OrbExtractor: the image is " + std::to_string(image.cols) + "x" +
                std::to_string(image.rows) + ", expected " + std::to_string(width) + "x" +
                std::to_string(height));
  }
  switch (image.type()) {
    case CV_8UC1:
      return image;
    case CV_8UC3: {
      cv::Mat out;
      cv::cvtColor(image, out, cv::COLOR_BGR2GRAY);
      return out;
    }
    case CV_8UC4: {
      cv::Mat out;
      cv::cvtColor(image, out, cv::COLOR_BGRA2GRAY);
      return out;
    }
    default:
      throw Error(
          "OrbExtractor: the image must be 8-bit grey, BGR or BGRA (CV_8UC1, CV_8UC3 or "
          "CV_8UC4), got " +
          cv::typeToString(image.type()));
  }
}

}  // namespace

OrbExtractor::OrbExtractor(Context& context, std::uint32_t width, std::uint32_t height,
                           const OrbExtractorParams& params)
    : params_(params), width_(width), height_(height) {
  if (width == 0 || height == 0) {
    throw Error("OrbExtractor: the image size " + std::to_string(width) + "x" +
                std::to_string(height) + " is empty");
  }
  impl_ =
      std::make_unique<orb::OrbExtractor>(detail::ContextAccess::runtime(context),
                                          runtime_params(params), orb::LevelSize{width, height});
}

OrbExtractor::~OrbExtractor() = default;

OrbFeatureSet OrbExtractor::detect_and_compute(const cv::Mat& image) {
  orb::OrbFeatures features = impl_->extract(grey(image, width_, height_));
  return {std::move(features.keypoints), std::move(features.descriptors)};
}

cv::Mat OrbExtractor::compute(const cv::Mat& image, std::vector<cv::KeyPoint>& keypoints) {
  return impl_->compute(grey(image, width_, height_), keypoints);
}

double OrbExtractor::last_gpu_ms() const {
  return impl_->last_timings().gpu_ms;
}

std::vector<GraphInfo> OrbExtractor::graphs() const {
  std::vector<GraphInfo> out;
  for (const vk::Graph* graph : impl_->graphs()) {
    out.push_back(detail::describe_graph(*graph));
  }
  return out;
}

}  // namespace vkslam
