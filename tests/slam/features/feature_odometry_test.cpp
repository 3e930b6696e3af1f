// Feature odometry (slam/features/feature_odometry.hpp) with the OpenCV ORB frontend on small
// synthetic TUM sequences rendered in the test: accuracy against the ground truth, the keyframe
// rule, lost frames keeping the last pose and recovering, keypoints without depth dropped, and
// bad inputs.
//
// The sequence is 320x240 (the ICL-NUIM camera halved), 30 frames of the xyz motion with the
// Kinect noise model on: over these frames the camera moves 0.22 m in x, 0.15 m in y and 0.11 m
// in z, whose RMS distance from the centroid (the ATE of an estimate standing still) is ~8 cm.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "slam/datasets/tum_rgbd.hpp"
#include "slam/eval/evaluate.hpp"
#include "slam/features/feature_odometry.hpp"
#include "slam/features/opencv_frontend.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "support/cli.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kFrames = 30;
constexpr std::uint32_t kWidth = 320, kHeight = 240;
// The bar for 200 frames at 640x480 is 3 cm; these 30 frames at a quarter of the pixels
// are held to 2 cm.
constexpr double kAteBoundM = 0.02;

// ORB at this size: twice the default keypoints, so that a frame keeps about as many inliers to
// its keyframe as at 640x480 with the default 1000 (the keyframe rule counts inliers).
slam::OrbOptions small_image_orb() {
  slam::OrbOptions orb;
  orb.features = 2000;
  return orb;
}

fs::path write_sequence(const test::TempDir& dir, synth::Motion motion, std::uint32_t frames) {
  synth::WorldConfig config;
  config.camera = {481.2 / 2, 480.0 / 2, (kWidth - 1) / 2.0, (kHeight - 1) / 2.0, kWidth, kHeight};
  config.frames = frames;
  config.people = 0;
  config.motion = motion;
  config.noise = true;
  config.seed = 5;
  fs::path out = dir / "seq";
  slam::write_synthetic_sequence(test::context(), config, out, true);
  return out;
}

struct OdometryRun {
  std::vector<slam::OdometryFrameResult> results;
  std::vector<slam::StampedPose> estimate, truth;
  std::size_t keyframes = 0;
};

OdometryRun run_odometry(const slam::Dataset& dataset,
                         const slam::FeatureOdometryOptions& options = {}) {
  slam::OpencvOrbFrontend frontend(small_image_orb());
  slam::FeatureOdometry odometry(frontend, *dataset.intrinsics(), options);
  OdometryRun run;
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    const slam::RgbdFrame frame = dataset.frame(i);
    run.results.push_back(odometry.track(frame.rgb, frame.depth_m));
    run.estimate.push_back({frame.timestamp, run.results.back().world_from_camera});
    run.truth.push_back({frame.timestamp, *frame.T_world_camera});
  }
  run.keyframes = odometry.keyframes();
  return run;
}

TEST(FeatureOdometry, FollowsTheXyzSequence) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(write_sequence(dir, synth::Motion::Xyz, kFrames));
  const OdometryRun run = run_odometry(dataset);
  ASSERT_EQ(run.results.size(), kFrames);
  EXPECT_TRUE(run.results[0].keyframe);
  EXPECT_TRUE(run.results[0].world_from_camera.isApprox(Eigen::Isometry3d::Identity()));
  for (const auto& r : run.results) {
    SCOPED_TRACE("frame " + std::to_string(r.index));
    EXPECT_FALSE(r.lost) << r.failure;
    EXPECT_GT(r.keypoints, 300u);
    EXPECT_LE(r.with_depth, r.keypoints);
    if (r.index > 0) {
      EXPECT_TRUE(r.tracked);
      EXPECT_GE(r.inliers, 50u);
      EXPECT_LE(r.inliers, r.matches);
      EXPECT_EQ(r.inlier_mask.size(), r.matched.size());
      EXPECT_GE(r.total_ms, r.extract_ms);
    }
  }
  const slam::TrajectoryEvaluation e = slam::evaluate_trajectory(run.truth, run.estimate);
  EXPECT_EQ(e.ate.count, kFrames);
  EXPECT_LT(e.ate.rmse_m, kAteBoundM);
  EXPECT_LT(e.rpe.rmse_m, 0.01);
  std::printf("xyz %u frames at %ux%u: ATE RMSE %.4f m, RPE RMSE %.4f m, %zu keyframes\n", kFrames,
              kWidth, kHeight, e.ate.rmse_m, e.rpe.rmse_m, run.keyframes);
}

// With guided matching every frame after the first two tracked ones is matched in windows around
// the constant-velocity prediction (the xyz motion is smooth) and the trajectory stays as good.
TEST(FeatureOdometry, GuidedMatchingFollowsTheXyzSequence) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(write_sequence(dir, synth::Motion::Xyz, kFrames));
  slam::FeatureOdometryOptions options;
  options.guided_radius_px = 10;
  const OdometryRun run = run_odometry(dataset, options);
  ASSERT_EQ(run.results.size(), kFrames);
  std::size_t guided = 0;
  for (const auto& r : run.results) {
    SCOPED_TRACE("frame " + std::to_string(r.index));
    EXPECT_FALSE(r.lost) << r.failure;
    EXPECT_FALSE(r.guided && r.index < 2) << "no motion to predict from yet";
    guided += r.guided;
  }
  EXPECT_GE(guided, kFrames - 4);
  const slam::TrajectoryEvaluation e = slam::evaluate_trajectory(run.truth, run.estimate);
  EXPECT_LT(e.ate.rmse_m, kAteBoundM);
  std::printf("xyz, guided (10 px): ATE RMSE %.4f m, %zu of %u frames guided\n", e.ate.rmse_m,
              guided, kFrames);
}

// The estimate is in the first camera's frame: the motion between frames 0 and k must match the
// ground truth's (not only after the alignment the ATE makes).
TEST(FeatureOdometry, RelativeMotionMatchesTheGroundTruth) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(write_sequence(dir, synth::Motion::Rpy, 15));
  const OdometryRun run = run_odometry(dataset);
  const Eigen::Isometry3d gt =
      run.truth.front().T_world_camera.inverse() * run.truth.back().T_world_camera;
  const Eigen::Isometry3d est = run.estimate.back().T_world_camera;
  EXPECT_LT((gt.translation() - est.translation()).norm(), 0.02);
  const double angle_deg = Eigen::AngleAxisd(gt.rotation().transpose() * est.rotation()).angle() *
                           180 / std::numbers::pi;
  EXPECT_LT(angle_deg, 1.0);
  EXPECT_GT(Eigen::AngleAxisd(gt.rotation()).angle() * 180 / std::numbers::pi, 1.0)
      << "the sequence should rotate";
}

TEST(FeatureOdometry, KeyframeRule) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(write_sequence(dir, synth::Motion::Xyz, 10));
  // No threshold reachable: the first frame stays the keyframe.
  slam::FeatureOdometryOptions never;
  never.keyframe_min_inliers = 3;
  never.keyframe_max_translation_m = 100;
  never.keyframe_max_rotation_deg = 180;
  const OdometryRun one = run_odometry(dataset, never);
  EXPECT_EQ(one.keyframes, 1u);
  for (const auto& r : one.results) {
    EXPECT_EQ(r.keyframe, r.index == 0);
    if (r.index > 0) {
      ASSERT_TRUE(r.reference);
      EXPECT_EQ(r.reference->index, 0u);
    }
  }
  // Any translation: every tracked frame becomes the keyframe, and the next is matched to it.
  slam::FeatureOdometryOptions always = never;
  always.keyframe_max_translation_m = 0;
  const OdometryRun all = run_odometry(dataset, always);
  EXPECT_EQ(all.keyframes, 10u);
  for (const auto& r : all.results) {
    EXPECT_TRUE(r.keyframe);
    if (r.index > 0) {
      EXPECT_EQ(r.reference->index, r.index - 1);
    }
  }
  // Inliers: more than any frame has.
  slam::FeatureOdometryOptions inliers = never;
  inliers.keyframe_min_inliers = 100000;
  EXPECT_EQ(run_odometry(dataset, inliers).keyframes, 10u);
}

// A camera that comes back: the first frame seen again after ten, with a keyframe at every
// 2 cm, is tracked against the first keyframe (kept among the recent ones) at the identity and
// makes no new keyframe; with the current keyframe only, it becomes a new one.
TEST(FeatureOdometry, AViewSeenAgainReusesItsRecentKeyframe) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(write_sequence(dir, synth::Motion::Xyz, 10));
  for (const std::size_t recent : {std::size_t{1}, std::size_t{100}}) {
    SCOPED_TRACE("recent keyframes " + std::to_string(recent));
    slam::OpencvOrbFrontend frontend(small_image_orb());
    slam::FeatureOdometryOptions options;
    options.keyframe_max_translation_m = 0.02;
    options.recent_keyframes = recent;
    slam::FeatureOdometry odometry(frontend, *dataset.intrinsics(), options);
    for (std::size_t i = 0; i < dataset.size(); ++i) {
      const slam::RgbdFrame f = dataset.frame(i);
      ASSERT_FALSE(odometry.track(f.rgb, f.depth_m).lost) << "frame " << i;
    }
    const std::size_t keyframes = odometry.keyframes();
    ASSERT_GE(keyframes, 3u) << "the camera should have moved over several keyframes";
    const slam::RgbdFrame first = dataset.frame(0);
    const auto again = odometry.track(first.rgb, first.depth_m);
    ASSERT_TRUE(again.tracked) << again.failure;
    if (recent == 1) {
      EXPECT_TRUE(again.keyframe);
      EXPECT_EQ(odometry.keyframes(), keyframes + 1);
      EXPECT_NE(again.reference->index, 0u);
    } else {
      EXPECT_FALSE(again.keyframe);
      EXPECT_EQ(odometry.keyframes(), keyframes);
      EXPECT_EQ(again.reference->index, 0u);
      EXPECT_EQ(odometry.keyframe()->index, 0u) << "the reused keyframe becomes the current one";
      EXPECT_LT(again.world_from_camera.translation().norm(), 2e-3);
    }
  }
}

TEST(FeatureOdometry, LostFramesKeepTheLastPoseAndTrackingRecovers) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(write_sequence(dir, synth::Motion::Xyz, 8));
  slam::OpencvOrbFrontend frontend;
  slam::FeatureOdometryOptions options;
  options.max_lost_before_reset = 100;
  slam::FeatureOdometry odometry(frontend, *dataset.intrinsics(), options);
  std::vector<slam::OdometryFrameResult> r;
  for (std::size_t i = 0; i < 4; ++i) {
    const slam::RgbdFrame f = dataset.frame(i);
    r.push_back(odometry.track(f.rgb, f.depth_m));
    ASSERT_TRUE(r.back().index == 0 || r.back().tracked);
  }
  const slam::RgbdFrame f4 = dataset.frame(4);
  // A frame without depth: keypoints but none usable.
  const cv::Mat no_depth = cv::Mat::zeros(f4.depth_m.size(), CV_32FC1);
  const auto lost = odometry.track(f4.rgb, no_depth);
  EXPECT_TRUE(lost.lost);
  EXPECT_FALSE(lost.tracked);
  EXPECT_FALSE(lost.keyframe);
  EXPECT_GT(lost.keypoints, 0u);
  EXPECT_EQ(lost.with_depth, 0u);
  EXPECT_FALSE(lost.failure.empty());
  EXPECT_TRUE(lost.world_from_camera.isApprox(r.back().world_from_camera, 0.0));
  // A blank image: no keypoints at all.
  const cv::Mat blank(f4.rgb.size(), CV_8UC3, cv::Scalar(128, 128, 128));
  const auto blind = odometry.track(blank, f4.depth_m);
  EXPECT_TRUE(blind.lost);
  EXPECT_EQ(blind.keypoints, 0u);
  EXPECT_TRUE(blind.world_from_camera.isApprox(r.back().world_from_camera, 0.0));
  // The next real frame is tracked against the keyframe again.
  const slam::RgbdFrame f5 = dataset.frame(5);
  const auto back = odometry.track(f5.rgb, f5.depth_m);
  EXPECT_TRUE(back.tracked) << back.failure;
  const Eigen::Isometry3d gt_rel =
      dataset.frame(0).T_world_camera->inverse() * f5.T_world_camera.value();
  EXPECT_LT((back.world_from_camera.translation() - gt_rel.translation()).norm(), 0.02);
}

TEST(FeatureOdometry, RepeatedLossRestartsFromTheLastPose) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(write_sequence(dir, synth::Motion::Xyz, 4));
  slam::OpencvOrbFrontend frontend;
  slam::FeatureOdometryOptions options;
  options.max_lost_before_reset = 2;
  options.max_depth_step = 0;  // the random depth below is all edges
  // The restart's keyframe only: the first one would join the refinement of the frames below,
  // whose random depth fits it nowhere.
  options.recent_keyframes = 1;
  slam::FeatureOdometry odometry(frontend, *dataset.intrinsics(), options);
  const slam::RgbdFrame f0 = dataset.frame(0), f3 = dataset.frame(3);
  odometry.track(f0.rgb, f0.depth_m);
  // The picture mirrored, with random depth: keypoints with depth, but no rigid motion to the
  // keyframe explains them. (Not the right picture: random depth has slopes of metres per pixel,
  // so the noise model leaves its points free along their rays, and the pixels alone fit.)
  cv::Mat rgb;
  cv::flip(f3.rgb, rgb, 1);
  cv::Mat depth(f3.depth_m.size(), CV_32FC1);
  cv::RNG random(3);
  random.fill(depth, cv::RNG::UNIFORM, 0.5, 5.0);
  const auto a = odometry.track(rgb, depth);
  EXPECT_TRUE(a.lost);
  EXPECT_FALSE(a.keyframe);
  const auto b = odometry.track(rgb, depth);
  EXPECT_TRUE(b.lost);
  EXPECT_TRUE(b.keyframe) << "the second loss in a row restarts at the last pose";
  EXPECT_TRUE(b.world_from_camera.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(odometry.keyframes(), 2u);
  const auto c = odometry.track(rgb, depth);  // the same frame again: tracked, no motion
  EXPECT_TRUE(c.tracked) << c.failure;
  EXPECT_LT(c.keyframe_from_frame.translation().norm(), 1e-6);
}

TEST(FeatureOdometry, KeypointsWithoutDepthAreDropped) {
  slam::Intrinsics k{500, 500, 10, 10, 21, 21};
  slam::Features f;
  f.keypoints = {cv::KeyPoint(10.4f, 10.4f, 7), cv::KeyPoint(2.6f, 3.0f, 7), cv::KeyPoint(15, 5, 7),
                 cv::KeyPoint(20.6f, 20, 7)};
  f.descriptors.create(4, 32, CV_8U);
  for (int r = 0; r < 4; ++r) {
    f.descriptors.row(r).setTo(r);
  }
  cv::Mat depth(21, 21, CV_32FC1, cv::Scalar(2.0f));
  depth.at<float>(3, 3) = 0.0f;   // keypoint 1 rounds to (3, 3): no depth
  depth.at<float>(5, 15) = 9.0f;  // keypoint 2: beyond the range
  const slam::FrameFeatures out = slam::with_depth(f, depth, k, 0.1, 6.0);
  ASSERT_EQ(out.keypoints.size(), 1u);  // keypoint 3 rounds to x = 21, outside
  EXPECT_EQ(out.descriptors.rows, 1);
  EXPECT_EQ(out.descriptors.at<std::uint8_t>(0, 0), 0);
  ASSERT_EQ(out.points.size(), 1u);
  EXPECT_NEAR(out.points[0].x(), 0.4 * 2.0 / 500, 1e-6);
  EXPECT_NEAR(out.points[0].y(), 0.4 * 2.0 / 500, 1e-6);
  EXPECT_NEAR(out.points[0].z(), 2.0, 1e-12);

  // On a depth edge: a neighbour 20 cm away (10% of 2 m) drops it at 5%, not at 20% or off.
  depth.at<float>(11, 11) = 2.2f;
  EXPECT_EQ(slam::with_depth(f, depth, k, 0.1, 6.0, 0.05).keypoints.size(), 0u);
  EXPECT_EQ(slam::with_depth(f, depth, k, 0.1, 6.0, 0.2).keypoints.size(), 1u);
  EXPECT_EQ(slam::with_depth(f, depth, k, 0.1, 6.0, 0.0).keypoints.size(), 1u);
  depth.at<float>(11, 11) = 0.0f;  // a neighbour without depth
  EXPECT_EQ(slam::with_depth(f, depth, k, 0.1, 6.0, 0.05).keypoints.size(), 0u);
}

TEST(FeatureOdometry, DepthSlopeIsTheDepthGradientAtTheKeypoint) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::uniform_real_distribution<double> slope(-0.02, 0.02);
  const double gx = slope(rng), gy = slope(rng);
  SCOPED_TRACE("gradient " + std::to_string(gx) + ", " + std::to_string(gy));
  slam::Intrinsics k{500, 500, 10, 10, 21, 21};
  cv::Mat depth(21, 21, CV_32FC1);
  for (int y = 0; y < 21; ++y) {
    for (int x = 0; x < 21; ++x) {
      depth.at<float>(y, x) = static_cast<float>(3.0 + gx * (x - 10) + gy * (y - 10));
    }
  }
  slam::Features f;
  f.keypoints = {cv::KeyPoint(10.2f, 9.8f, 7), cv::KeyPoint(5, 5, 7)};
  f.descriptors = cv::Mat::zeros(2, 32, CV_8U);
  depth.at<float>(5, 6) = 0.0f;  // keypoint 1's right neighbour has no depth: one-sided in x
  const slam::FrameFeatures out = slam::with_depth(f, depth, k, 0.1, 6.0);
  ASSERT_EQ(out.depth_slopes.size(), 2u);
  EXPECT_NEAR(out.depth_slopes[0], std::hypot(gx, gy), 1e-5);
  EXPECT_NEAR(out.depth_slopes[1], std::hypot(gx, gy), 1e-5);
  depth.at<float>(5, 4) = 0.0f;  // and the left one: no slope in x
  EXPECT_NEAR(slam::with_depth(f, depth, k, 0.1, 6.0).depth_slopes[1], std::abs(gy), 1e-5);
}

TEST(FeatureOdometry, BadInputsAreErrors) {
  slam::OpencvOrbFrontend frontend;
  const slam::Intrinsics k = slam::icl_nuim_intrinsics();
  slam::FeatureOdometry odometry(frontend, k);
  const cv::Mat rgb(48, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_THROW(odometry.track(rgb, cv::Mat(48, 64, CV_16UC1)), Error);
  EXPECT_THROW(odometry.track(rgb, cv::Mat(24, 32, CV_32FC1)), Error);
  EXPECT_THROW(odometry.track(cv::Mat(48, 64, CV_32FC3), cv::Mat(48, 64, CV_32FC1)), Error);
  slam::Intrinsics no_focal = k;
  no_focal.fx = 0;
  EXPECT_THROW(slam::FeatureOdometry(frontend, no_focal), Error);
  slam::FeatureOdometryOptions bad_range;
  bad_range.min_depth_m = 3;
  bad_range.max_depth_m = 2;
  EXPECT_THROW(slam::FeatureOdometry(frontend, k, bad_range), Error);
  slam::OrbOptions bad_orb;
  bad_orb.features = 0;
  EXPECT_THROW(slam::OpencvOrbFrontend{bad_orb}, Error);
  slam::MatchOptions bad_ratio;
  bad_ratio.ratio = 1.5;
  EXPECT_THROW(slam::OpencvOrbFrontend({}, bad_ratio), Error);
}

TEST(OpencvFrontend, MatchesAreMutualAndPassTheRatioTest) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(write_sequence(dir, synth::Motion::Xyz, 3));
  slam::OpencvOrbFrontend frontend;
  cv::Mat a, b;
  cv::cvtColor(dataset.frame(0).rgb, a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(dataset.frame(2).rgb, b, cv::COLOR_BGR2GRAY);
  const slam::Features fa = frontend.extract(a), fb = frontend.extract(b);
  ASSERT_GT(fa.keypoints.size(), 300u);
  EXPECT_LE(fa.keypoints.size(), 1000u);
  EXPECT_EQ(fa.descriptors.rows, static_cast<int>(fa.keypoints.size()));
  EXPECT_EQ(fa.descriptors.cols, 32);
  EXPECT_EQ(fa.descriptors.type(), CV_8U);
  const std::vector<cv::DMatch> m = frontend.match(fa.descriptors, fb.descriptors);
  ASSERT_GT(m.size(), 100u);
  std::vector<int> used(fb.keypoints.size(), 0);
  for (const cv::DMatch& d : m) {
    EXPECT_LE(d.distance, 80.0f);
    EXPECT_EQ(++used.at(static_cast<std::size_t>(d.trainIdx)), 1) << "cross check: one each";
  }
  // Against itself every descriptor matches itself at distance 0.
  const std::vector<cv::DMatch> self = frontend.match(fa.descriptors, fa.descriptors);
  std::size_t identical = 0;
  for (const cv::DMatch& d : self) {
    identical += d.queryIdx == d.trainIdx && d.distance == 0;
  }
  EXPECT_GT(identical, fa.keypoints.size() * 8 / 10);
  EXPECT_TRUE(frontend.match(cv::Mat(), fb.descriptors).empty());
}

}  // namespace
}  // namespace vkslam
