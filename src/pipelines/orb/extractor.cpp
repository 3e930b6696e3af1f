#include "pipelines/orb/extractor.hpp"

#include <algorithm>

#include "util/error.hpp"

namespace vkslam::orb {
namespace {

// The description graph's view of the detector's levels: the same geometry, back to back.
DescriptorConfig descriptor_config(const OrbDetector& detector) {
  DescriptorConfig config;
  std::uint32_t offset = 0;
  for (const LevelLayout& level : detector.layouts()) {
    PackedLevel packed;
    packed.width = level.size.width;
    packed.height = level.size.height;
    packed.border = level.border;
    packed.stride = level.stride;
    packed.offset = offset;
    config.layout.levels.push_back(packed);
    config.layout.scales.push_back(level.scale);
    offset += level.bytes();
  }
  // FAST scores keep every keypoint tied with the budget's cut, so a level may keep more than
  // its share; twice the budget leaves room for that.
  const int budget = detector.params().nfeatures;
  config.max_keypoints = static_cast<std::uint32_t>(std::max(4096, 2 * budget + 64));
  config.wta_k = detector.params().wta_k;
  config.patch_size = detector.params().patch_size;
  return config;
}

// "orb/gaussian_blur 3" -> "gaussian_blur": a kernel's nodes summed over levels.
std::string kernel_label(const std::string& node) {
  std::string name = node.substr(0, node.find(' '));
  const std::size_t slash = name.find('/');
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

}  // namespace

OrbExtractor::OrbExtractor(vk::Context& context, const OrbParams& params, LevelSize image)
    : image_(image),
      detector_(context, params, image),
      descriptor_(context, descriptor_config(detector_)),
      describe_graph_(context, "orb describe") {
  const DescriptorConfig& config = descriptor_.config();
  for (int l = 0; l < detector_.levels(); ++l) {
    describe_graph_.copy("orb/pack_level " + std::to_string(l), detector_.level_image(l),
                         descriptor_.levels(), config.layout.levels[l].offset);
  }
  descriptor_.add_nodes(describe_graph_, descriptor_.levels());
  describe_graph_.record();
}

OrbExtractor::~OrbExtractor() = default;

OrbFeatures OrbExtractor::extract(const cv::Mat& gray) {
  OrbFeatures features;
  features.keypoints = detector_.detect(gray);
  features.descriptors = describe(features.keypoints);
  collect_timings();
  return features;
}

cv::Mat OrbExtractor::compute(const cv::Mat& gray, std::vector<cv::KeyPoint>& keypoints) {
  // The pyramid is a part of the detection graph; its keypoints are not used.
  detector_.detect(gray);
  // As cv::ORB: drop keypoints within edge_threshold of the image's edge, then group the rest by
  // octave in input order (the order OpenCV returns them in).
  const float border = static_cast<float>(params().edge_threshold);
  const float right = static_cast<float>(image_.width) - border;
  const float bottom = static_cast<float>(image_.height) - border;
  std::vector<cv::KeyPoint> kept;
  for (int l = 0; l < detector_.levels(); ++l) {
    for (const cv::KeyPoint& k : keypoints) {
      if (k.octave == l && k.pt.x >= border && k.pt.x < right && k.pt.y >= border &&
          k.pt.y < bottom) {
        kept.push_back(k);
      }
    }
  }
  keypoints = std::move(kept);
  cv::Mat descriptors = describe(keypoints);
  collect_timings();
  return descriptors;
}

cv::Mat OrbExtractor::describe(std::vector<cv::KeyPoint>& keypoints) {
  descriptor_.upload_keypoints(keypoints);
  describe_graph_.run();
  return descriptor_.download_descriptors(keypoints.size());
}

void OrbExtractor::collect_timings() {
  timings_ = {};
  for (const vk::Graph* graph : graphs()) {
    const std::vector<vk::NodeTiming> times = graph->timings();
    for (std::size_t i = 0; i < times.size(); ++i) {
      timings_.kernel_ms[kernel_label(graph->nodes()[i].name())] += times[i].last_ms;
      timings_.gpu_ms += times[i].last_ms;
    }
  }
}

std::vector<const vk::Graph*> OrbExtractor::graphs() const {
  return {&detector_.graph(), &describe_graph_};
}

}  // namespace vkslam::orb
