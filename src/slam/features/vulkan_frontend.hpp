#pragma once
// vkslam's GPU frontend: the ORB extractor (pipelines/orb/extractor.hpp, bit-identical to
// cv::ORB with the same parameters) and the GPU brute-force Hamming matcher with the ratio test
// and cross check (pipelines/orb/matcher.hpp). Given the same options it returns what
// OpencvOrbFrontend returns, computed on the Vulkan device.
#include <memory>

#include "pipelines/orb/extractor.hpp"
#include "pipelines/orb/matcher.hpp"
#include "slam/features/feature_odometry.hpp"
#include "vk/context.hpp"

namespace vkslam::slam {

// cv::ORB's parameters for OrbOptions, as both frontends use them (patch size 31, Harris score).
orb::OrbParams orb_params(const OrbOptions& orb);

class VulkanOrbFrontend final : public FeatureFrontend {
 public:
  VulkanOrbFrontend(vk::Context& context, const OrbOptions& orb = {},
                    const MatchOptions& match = {});

  std::string name() const override { return "vulkan"; }
  // The extractor is built for the first image's size and rebuilt when the size changes.
  Features extract(const cv::Mat& gray) override;
  std::vector<cv::DMatch> match(const cv::Mat& query_descriptors,
                                const cv::Mat& train_descriptors) override;

  // The extractor's GPU time of the last frame per kernel ("orb/<kernel>") and in all
  // ("orb/extract"); empty before the first.
  std::map<std::string, double> last_kernel_ms() const override;

 private:
  vk::Context& context_;
  orb::OrbParams params_;
  MatchOptions match_options_;
  std::unique_ptr<orb::OrbExtractor> extractor_;
  orb::OrbMatcher matcher_;
};

}  // namespace vkslam::slam
