// DS-SLAM's semantic removal: the dynamic person mask (every region once moving points lie on
// people), and the removal of exactly the ORB features inside the expanded mask, at every pyramid
// level, through the GPU extractor (the expanded mask from the dynamic filter's graph).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "pipelines/dynfilter/dynamic_filter.hpp"
#include "slam/datasets/tum_rgbd.hpp"
#include "slam/dsslam/semantic_removal.hpp"
#include "slam/features/vulkan_frontend.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "support/cli.hpp"
#include "support/vulkan.hpp"

namespace vkslam {
namespace {

using slam::dsslam::dynamic_person_regions;
using slam::dsslam::remove_features_in_mask;

TEST(SemanticRemoval, MovingPointsOnAnyPersonRegionMakeEveryRegionDynamic) {
  cv::Mat mask = cv::Mat::zeros(120, 160, CV_8UC1);
  cv::rectangle(mask, cv::Rect(10, 10, 30, 60), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(100, 20, 30, 60), cv::Scalar(255), cv::FILLED);
  cv::circle(mask, {70, 100}, 8, cv::Scalar(255), cv::FILLED);
  const cv::Mat empty = cv::Mat::zeros(mask.size(), CV_8UC1);
  auto expect_equal = [](const cv::Mat& got, const cv::Mat& want, const char* what) {
    cv::Mat diff;
    cv::compare(got > 0, want > 0, diff, cv::CMP_NE);
    EXPECT_EQ(cv::countNonZero(diff), 0) << what;
  };
  int regions = 0, dynamic = 0;
  // One moving point in the first rectangle, one in the circle, two off the people: two on
  // people, so all three regions go, the second rectangle with none of its own included.
  const std::vector<cv::Point2f> two_on_people{{20, 20}, {70, 100}, {80, 5}, {60, 40}};
  expect_equal(dynamic_person_regions(mask, two_on_people, 2, false, &regions, &dynamic), mask,
               "two moving points on people");
  EXPECT_EQ(regions, 3);
  EXPECT_EQ(dynamic, 3);
  // Rounded positions: (39.6, 69.6) rounds to (40, 70), just outside the first rectangle.
  const std::vector<cv::Point2f> one_on_people{{25.2f, 50.4f}, {39.6f, 69.6f}, {80, 5}};
  expect_equal(dynamic_person_regions(mask, one_on_people, 2, false, &regions, &dynamic), empty,
               "one moving point on people");
  EXPECT_EQ(regions, 3);
  EXPECT_EQ(dynamic, 0);
  expect_equal(dynamic_person_regions(mask, one_on_people, 1, false, &regions, &dynamic), mask,
               "one moving point on people, one needed");
  expect_equal(dynamic_person_regions(mask, {}, 2, true, &regions, &dynamic), mask,
               "a frame without a check");
  EXPECT_EQ(dynamic, 3);
  expect_equal(dynamic_person_regions(empty, two_on_people, 2, true, &regions, &dynamic), empty,
               "no people");
  EXPECT_EQ(regions, 0);
}

TEST(SemanticRemoval, RemovesExactlyTheKeypointsInsideTheMask) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> x(-1.0f, 161.0f), y(-1.0f, 121.0f);
  cv::Mat mask(120, 160, CV_8UC1);
  cv::randu(mask, 0, 2);
  mask *= 255;
  slam::Features f;
  for (int k = 0; k < 2000; ++k) {
    f.keypoints.emplace_back(cv::Point2f(x(rng), y(rng)), 31.0f, 0.0f, 0.0f, k % 8);
  }
  f.descriptors.create(static_cast<int>(f.keypoints.size()), 32, CV_8U);
  cv::randu(f.descriptors, 0, 256);
  std::vector<cv::KeyPoint> removed;
  const slam::Features kept = remove_features_in_mask(f, mask, &removed);
  ASSERT_EQ(kept.keypoints.size() + removed.size(), f.keypoints.size());
  ASSERT_EQ(kept.descriptors.rows, static_cast<int>(kept.keypoints.size()));
  std::size_t next = 0;
  for (int k = 0; k < static_cast<int>(f.keypoints.size()); ++k) {
    const cv::Point2f p = f.keypoints[static_cast<std::size_t>(k)].pt;
    const int px = static_cast<int>(std::floor(p.x + 0.5)),
              py = static_cast<int>(std::floor(p.y + 0.5));
    const bool inside = px >= 0 && py >= 0 && px < 160 && py < 120 && mask.at<std::uint8_t>(py, px);
    if (inside) {
      continue;
    }
    ASSERT_LT(next, kept.keypoints.size());
    EXPECT_EQ(kept.keypoints[next].pt, p);
    EXPECT_EQ(cv::norm(kept.descriptors.row(static_cast<int>(next)), f.descriptors.row(k),
                       cv::NORM_HAMMING),
              0);
    ++next;
  }
  EXPECT_EQ(next, kept.keypoints.size());
}

// Real ORB features of a rendered frame with a person mask expanded on the GPU: every level's
// keypoints inside the expansion go, the others stay with their descriptors.
TEST(SemanticRemoval, SemanticFrontendRemovesFeaturesOfEveryLevelInsideTheExpandedMask) {
  const test::TempDir dir;
  synth::WorldConfig config;
  config.camera = {481.2 / 2, 480.0 / 2, 159.5, 119.5, 320, 240};
  config.frames = 1;
  config.people_action = synth::PeopleAction::Pacing;
  config.motion = synth::Motion::Static;
  config.seed = 4;
  slam::write_synthetic_sequence(test::context(), config, dir / "seq", true);
  const slam::TumRgbdDataset dataset(dir / "seq");
  const slam::RgbdFrame frame = dataset.frame(0);
  ASSERT_GT(cv::countNonZero(frame.mask), 1000);
  cv::Mat gray;
  cv::cvtColor(frame.rgb, gray, cv::COLOR_BGR2GRAY);

  const dynfilter::MapSize size{320, 240};
  dynfilter::DynamicFilter expansion(test::context(), size, size);
  const cv::Mat expanded = expansion.apply(frame.mask, frame.depth_m).expanded_mask;
  // The expansion grows the mask: the outline is removed too.
  EXPECT_GT(cv::countNonZero(expanded), cv::countNonZero(frame.mask));

  slam::VulkanOrbFrontend orb(test::context());
  const slam::Features all = orb.extract(gray);
  slam::dsslam::SemanticFrontend frontend(orb, [&] { return expanded; });
  const slam::Features kept = frontend.extract(gray);
  ASSERT_EQ(all.keypoints.size(), frontend.last_kept().size() + frontend.last_removed().size());
  std::map<int, int> removed_per_level, kept_per_level;
  std::size_t next = 0;
  for (std::size_t k = 0; k < all.keypoints.size(); ++k) {
    const cv::KeyPoint& kp = all.keypoints[k];
    const bool inside = expanded.at<std::uint8_t>(cvRound(kp.pt.y), cvRound(kp.pt.x)) != 0;
    if (inside) {
      ++removed_per_level[kp.octave];
      continue;
    }
    ++kept_per_level[kp.octave];
    ASSERT_LT(next, kept.keypoints.size());
    EXPECT_EQ(kept.keypoints[next].pt, kp.pt);
    EXPECT_EQ(kept.keypoints[next].octave, kp.octave);
    EXPECT_EQ(cv::norm(kept.descriptors.row(static_cast<int>(next)),
                       all.descriptors.row(static_cast<int>(k)), cv::NORM_HAMMING),
              0);
    ++next;
  }
  EXPECT_EQ(next, kept.keypoints.size());
  int removed_total = 0;
  for (const auto& [level, n] : removed_per_level) {
    removed_total += n;
  }
  EXPECT_EQ(removed_total, static_cast<int>(frontend.last_removed().size()));
  // The people fill a good part of the view: features go at several pyramid levels.
  EXPECT_GE(removed_per_level.size(), 3u);
  EXPECT_GE(kept_per_level.size(), 3u);
}

}  // namespace
}  // namespace vkslam
