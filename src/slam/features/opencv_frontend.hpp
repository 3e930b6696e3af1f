#pragma once
// The OpenCV peer of vkslam's ORB frontend: cv::ORB for keypoints and descriptors, a brute-force
// Hamming matcher (cv::BFMatcher) with Lowe's ratio test and a cross check. Benchmarks and tests
// compare the GPU frontend against this one.
#include <opencv2/features2d.hpp>

#include "slam/features/feature_odometry.hpp"

namespace vkslam::slam {

class OpencvOrbFrontend final : public FeatureFrontend {
 public:
  explicit OpencvOrbFrontend(const OrbOptions& orb = {}, const MatchOptions& match = {});

  std::string name() const override { return "opencv"; }
  Features extract(const cv::Mat& gray) override;
  std::vector<cv::DMatch> match(const cv::Mat& query_descriptors,
                                const cv::Mat& train_descriptors) override;

 private:
  MatchOptions match_options_;
  cv::Ptr<cv::ORB> orb_;
  cv::BFMatcher matcher_;
};

}  // namespace vkslam::slam
