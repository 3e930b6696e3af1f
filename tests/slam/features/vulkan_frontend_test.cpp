// The GPU frontend against its OpenCV peer (cv::ORB, cv::BFMatcher) with the same options on two
// frames of the synthetic world: the same keypoints with the same descriptors, and the same
// matches (compared as keypoint pairs, since the two list a level's keypoints in other orders).
#include "slam/features/vulkan_frontend.hpp"
#include "support/random.hpp"

#include <gtest/gtest.h>

#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <tuple>

#include "pipelines/synth/renderer.hpp"
#include "slam/features/opencv_frontend.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

using Key = std::tuple<int, float, float>;  // octave, x, y
Key key_of(const cv::KeyPoint& k) {
  return {k.octave, k.pt.x, k.pt.y};
}

std::vector<cv::Mat> two_frames(std::uint32_t seed) {
  synth::WorldConfig config;  // 640x480
  config.seed = seed;
  config.motion = synth::Motion::Handheld;
  synth::SyntheticRenderer renderer(test::context(), config);
  std::vector<cv::Mat> frames;
  for (std::uint32_t f : {10u, 14u}) {
    cv::Mat gray;
    cv::cvtColor(renderer.render(f).rgb_bgr, gray, cv::COLOR_BGR2GRAY);
    frames.push_back(gray);
  }
  return frames;
}

TEST(VulkanFrontend, ReturnsWhatTheOpenCvFrontendReturns) {
  const std::vector<cv::Mat> frames = two_frames(vkslam::test::fresh_seed() % 1000);
  slam::VulkanOrbFrontend gpu(test::context());
  slam::OpencvOrbFrontend cpu;
  std::vector<slam::Features> gpu_features, cpu_features;
  for (const cv::Mat& frame : frames) {
    gpu_features.push_back(gpu.extract(frame));
    cpu_features.push_back(cpu.extract(frame));
    const slam::Features& g = gpu_features.back();
    const slam::Features& c = cpu_features.back();
    ASSERT_GT(c.keypoints.size(), 300u);
    ASSERT_EQ(g.keypoints.size(), c.keypoints.size());
    std::map<Key, int> index;
    for (std::size_t i = 0; i < c.keypoints.size(); ++i) {
      index[key_of(c.keypoints[i])] = static_cast<int>(i);
    }
    std::size_t identical = 0;
    for (std::size_t i = 0; i < g.keypoints.size(); ++i) {
      const auto it = index.find(key_of(g.keypoints[i]));
      ASSERT_NE(it, index.end()) << "keypoint " << i << " is not OpenCV's";
      identical += cv::norm(g.descriptors.row(static_cast<int>(i)), c.descriptors.row(it->second),
                            cv::NORM_HAMMING) == 0;
    }
    EXPECT_GE(identical, 0.995 * g.keypoints.size());
  }

  const auto pairs = [](const std::vector<cv::DMatch>& matches, const slam::Features& query,
                        const slam::Features& train) {
    std::set<std::pair<Key, Key>> out;
    for (const cv::DMatch& m : matches) {
      out.insert({key_of(query.keypoints[m.queryIdx]), key_of(train.keypoints[m.trainIdx])});
    }
    return out;
  };
  const auto gpu_pairs = pairs(gpu.match(gpu_features[1].descriptors, gpu_features[0].descriptors),
                               gpu_features[1], gpu_features[0]);
  const auto cpu_pairs = pairs(cpu.match(cpu_features[1].descriptors, cpu_features[0].descriptors),
                               cpu_features[1], cpu_features[0]);
  ASSERT_GT(cpu_pairs.size(), 100u);
  std::size_t shared = 0;
  for (const auto& p : gpu_pairs) {
    shared += cpu_pairs.count(p);
  }
  // Equal distances break ties by index, and the indices differ between the two lists.
  EXPECT_GE(shared, 0.98 * cpu_pairs.size()) << gpu_pairs.size() << " GPU matches";
  EXPECT_GE(shared, 0.98 * gpu_pairs.size()) << cpu_pairs.size() << " OpenCV matches";
}

TEST(VulkanFrontend, RejectsAColourImage) {
  slam::VulkanOrbFrontend gpu(test::context());
  EXPECT_THROW(gpu.extract(cv::Mat(120, 160, CV_8UC3, cv::Scalar(1, 2, 3))), Error);
}

}  // namespace
}  // namespace vkslam
