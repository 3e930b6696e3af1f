// Guided matching (slam/features/guided_matching.hpp) on keypoints made here with a known motion:
// every frame keypoint finds the keyframe keypoint it was made from, even where a look-alike
// with a closer descriptor sits one texture period away (which matching against the whole
// keyframe picks); a prediction off by more than the radius finds nothing; the ratio test and the
// one-claim-per-keyframe-keypoint rule.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "slam/features/guided_matching.hpp"
#include "support/random.hpp"

namespace vkslam::slam {
namespace {

constexpr int kPoints = 150;
constexpr double kPeriodPx = 37;  // the decoys' offset: a texture repeating every 37 px

struct Scene {
  Intrinsics k{262.0, 262.0, 159.5, 119.5, 320, 240};
  Eigen::Isometry3d keyframe_from_frame = Eigen::Isometry3d::Identity();
  FrameFeatures keyframe, frame;
  std::vector<int> truth;  // per frame row: the keyframe row it was made from
};

cv::Mat flip_bits(const cv::Mat& descriptor, int bits, std::mt19937& rng) {
  cv::Mat out = descriptor.clone();
  std::uniform_int_distribution<int> bit(0, 255);
  for (int b = 0; b < bits; ++b) {
    const int i = bit(rng);
    out.at<std::uint8_t>(0, i / 8) ^= static_cast<std::uint8_t>(1u << (i % 8));
  }
  return out;
}

cv::KeyPoint keypoint_at(const Intrinsics& k, const Eigen::Vector3d& p) {
  return cv::KeyPoint(static_cast<float>(k.fx * p.x() / p.z() + k.cx),
                      static_cast<float>(k.fy * p.y() / p.z() + k.cy), 31.0f);
}

// Keyframe points 1.5-4 m away, each with a random descriptor, and beside each a decoy one period
// to the right whose descriptor is 2 bits from the frame's where the true one is 12 bits away.
Scene make_scene(std::mt19937& rng) {
  Scene s;
  s.keyframe_from_frame = Eigen::Translation3d(0.04, -0.02, 0.03) *
                          Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.2, 1.0, 0.1).normalized());
  std::uniform_real_distribution<double> u(20, 260), v(20, 220), z(1.5, 4.0);
  std::uniform_int_distribution<int> byte(0, 255);
  cv::Mat kd(2 * kPoints, 32, CV_8U), fd(kPoints, 32, CV_8U);
  for (int i = 0; i < kPoints; ++i) {
    const double depth = z(rng);
    const Eigen::Vector3d p_k((u(rng) - s.k.cx) * depth / s.k.fx,
                              (v(rng) - s.k.cy) * depth / s.k.fy, depth);
    cv::Mat frame_descriptor(1, 32, CV_8U);
    for (int b = 0; b < 32; ++b) {
      frame_descriptor.at<std::uint8_t>(0, b) = static_cast<std::uint8_t>(byte(rng));
    }
    s.keyframe.keypoints.push_back(keypoint_at(s.k, p_k));
    s.keyframe.points.push_back(p_k);
    flip_bits(frame_descriptor, 12, rng).copyTo(kd.row(2 * i));
    cv::KeyPoint decoy = s.keyframe.keypoints.back();
    decoy.pt.x += static_cast<float>(kPeriodPx);
    s.keyframe.keypoints.push_back(decoy);
    s.keyframe.points.push_back(p_k + Eigen::Vector3d(kPeriodPx * depth / s.k.fx, 0, 0));
    flip_bits(frame_descriptor, 2, rng).copyTo(kd.row(2 * i + 1));

    const Eigen::Vector3d p_f = s.keyframe_from_frame.inverse() * p_k;
    s.frame.keypoints.push_back(keypoint_at(s.k, p_f));
    s.frame.points.push_back(p_f);
    frame_descriptor.copyTo(fd.row(i));
    s.truth.push_back(2 * i);
  }
  s.keyframe.descriptors = kd;
  s.frame.descriptors = fd;
  return s;
}

TEST(GuidedMatching, FindsTheTrueKeypointWhereALookAlikeIsOnePeriodAway) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  const Scene s = make_scene(rng);
  GuidedMatchOptions options;
  options.radius_px = 15;
  // The prediction a constant-velocity model gives is close, not exact: 1 cm and 0.3 degrees off.
  const Eigen::Isometry3d predicted = Eigen::Translation3d(0.01, 0, 0) * s.keyframe_from_frame *
                                      Eigen::AngleAxisd(0.005, Eigen::Vector3d::UnitY());
  const std::vector<cv::DMatch> matches =
      guided_match(s.frame, s.keyframe, predicted, s.k, options);
  // A point whose decoy also lands in the window fails the ratio test (2 vs 12 bits) and is left
  // out; the others are matched, each to its own keypoint.
  int in_window_decoys = 0;
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::Vector3d p = predicted * s.frame.points[static_cast<std::size_t>(i)];
    const double pu = s.k.fx * p.x() / p.z() + s.k.cx, pv = s.k.fy * p.y() / p.z() + s.k.cy;
    const cv::Point2f d = s.keyframe.keypoints[(2 * static_cast<std::size_t>(i)) + 1].pt;
    in_window_decoys += std::hypot(d.x - pu, d.y - pv) <= options.radius_px;
  }
  EXPECT_LT(in_window_decoys, kPoints / 10);
  EXPECT_GE(static_cast<int>(matches.size()), kPoints - in_window_decoys - 2);
  for (const cv::DMatch& m : matches) {
    EXPECT_EQ(m.trainIdx, s.truth[static_cast<std::size_t>(m.queryIdx)]) << m.queryIdx;
    EXPECT_LE(m.distance, 12.0f + 1e-6f);
  }
}

TEST(GuidedMatching, APredictionOffByMoreThanTheRadiusFindsNothingOfItsOwn) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  const Scene s = make_scene(rng);
  GuidedMatchOptions options;
  options.radius_px = 10;
  // 0.3 m sideways at 1.5-4 m is 20-52 px: outside every true keypoint's window.
  const Eigen::Isometry3d off = Eigen::Translation3d(0.3, 0, 0) * s.keyframe_from_frame;
  for (const cv::DMatch& m : guided_match(s.frame, s.keyframe, off, s.k, options)) {
    EXPECT_NE(m.trainIdx, s.truth[static_cast<std::size_t>(m.queryIdx)]) << m.queryIdx;
  }
}

TEST(GuidedMatching, EqualCandidatesFailTheRatioTestAndAKeypointIsClaimedOnce) {
  Scene s;
  s.keyframe.keypoints = {cv::KeyPoint(100, 100, 31), cv::KeyPoint(104, 100, 31),
                          cv::KeyPoint(200, 100, 31)};
  s.keyframe.descriptors = cv::Mat::zeros(3, 32, CV_8U);
  s.keyframe.descriptors.at<std::uint8_t>(2, 0) = 0x0F;  // 4 bits from zero
  // Frame 0 projects to (100, 100) with keyframe 0 and 1 both at distance 0: ambiguous.
  // Frames 1 and 2 both land by keyframe 2, at 4 and 6 bits: frame 1 keeps it.
  const auto point_at = [&](double u, double v) {
    return Eigen::Vector3d((u - s.k.cx) * 2.0 / s.k.fx, (v - s.k.cy) * 2.0 / s.k.fy, 2.0);
  };
  s.frame.points = {point_at(100, 100), point_at(201, 100), point_at(199, 101)};
  s.frame.keypoints = {cv::KeyPoint(100, 100, 31), cv::KeyPoint(201, 100, 31),
                       cv::KeyPoint(199, 101, 31)};
  s.frame.descriptors = cv::Mat::zeros(3, 32, CV_8U);
  s.frame.descriptors.at<std::uint8_t>(2, 0) = 0x03;  // 2 bits from keyframe 2's 0x0F
  s.frame.descriptors.at<std::uint8_t>(2, 1) = 0x0F;  // and 4 more: 6 bits
  const std::vector<cv::DMatch> matches =
      guided_match(s.frame, s.keyframe, Eigen::Isometry3d::Identity(), s.k, {});
  ASSERT_EQ(matches.size(), 1u);
  EXPECT_EQ(matches[0].queryIdx, 1);
  EXPECT_EQ(matches[0].trainIdx, 2);
  EXPECT_EQ(matches[0].distance, 4.0f);
}

}  // namespace
}  // namespace vkslam::slam
