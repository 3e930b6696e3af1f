#include "slam/features/vulkan_frontend.hpp"

#include "util/error.hpp"

namespace vkslam::slam {

orb::OrbParams orb_params(const OrbOptions& orb) {
  orb::OrbParams p;
  p.nfeatures = orb.features;
  p.scale_factor = orb.scale_factor;
  p.nlevels = orb.levels;
  p.edge_threshold = orb.edge_threshold;
  p.fast_threshold = orb.fast_threshold;
  p.patch_size = 31;
  p.score = orb::ScoreType::Harris;
  orb::check_params(p);
  return p;
}

VulkanOrbFrontend::VulkanOrbFrontend(vk::Context& context, const OrbOptions& orb,
                                     const MatchOptions& match)
    : context_(context), params_(orb_params(orb)), match_options_(match), matcher_(context) {
  if (!(match.ratio > 0 && match.ratio <= 1)) {
    throw Error("matcher: the ratio must lie in (0, 1]");
  }
}

Features VulkanOrbFrontend::extract(const cv::Mat& gray) {
  if (gray.type() != CV_8UC1) {
    throw Error("ORB: the image must be 8-bit grey");
  }
  const orb::LevelSize size{static_cast<std::uint32_t>(gray.cols),
                            static_cast<std::uint32_t>(gray.rows)};
  if (!extractor_ || !(extractor_->image_size() == size)) {
    extractor_ = std::make_unique<orb::OrbExtractor>(context_, params_, size);
  }
  orb::OrbFeatures f = extractor_->extract(gray);
  Features out;
  out.keypoints = std::move(f.keypoints);
  out.descriptors = f.descriptors.empty() ? cv::Mat(0, 32, CV_8U) : f.descriptors;
  return out;
}

std::vector<cv::DMatch> VulkanOrbFrontend::match(const cv::Mat& query, const cv::Mat& train) {
  std::vector<cv::DMatch> out;
  if (query.empty() || train.empty()) {
    return out;
  }
  for (const cv::DMatch& m : matcher_.match(query, train, static_cast<float>(match_options_.ratio),
                                            match_options_.cross_check)) {
    if (m.distance <= static_cast<float>(match_options_.max_distance)) {
      out.push_back(m);
    }
  }
  return out;
}

std::map<std::string, double> VulkanOrbFrontend::last_kernel_ms() const {
  std::map<std::string, double> out;
  if (extractor_) {
    const orb::OrbTimings& t = extractor_->last_timings();
    for (const auto& [kernel, ms] : t.kernel_ms) {
      out["orb/" + kernel] = ms;
    }
    out["orb/extract"] = t.gpu_ms;
  }
  return out;
}

}  // namespace vkslam::slam
