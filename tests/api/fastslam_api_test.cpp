// vkslam::FastSlam through libvkslam: an episode on the built-in world follows the ground truth
// (its RMSE recomputed here from the returned poses, under a bound), the poses' shape and units,
// and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vkslam/vkslam.hpp>

#include "api_support.hpp"

namespace {

using vkslam_api_test::error_of;
using vkslam_api_test::validated;

TEST(FastSlamApi, EpisodeFollowsTheGroundTruth) {
  vkslam::Context context(validated());
  vkslam::FastSlamParams params;
  params.particles = 128;
  params.steps = 100;
  vkslam::FastSlam slam(context, params);
  const vkslam::FastSlamEpisode e = slam.run();
  ASSERT_EQ(e.trajectory.size(), 101u);
  ASSERT_EQ(e.ground_truth.size(), 101u);
  EXPECT_EQ(e.trajectory[0], e.ground_truth[0]) << "the start pose is known";
  double sum2 = 0, travelled = 0, heading_change = 0;
  for (std::size_t k = 0; k < e.trajectory.size(); ++k) {
    sum2 += std::pow(e.trajectory[k][0] - e.ground_truth[k][0], 2) +
            std::pow(e.trajectory[k][1] - e.ground_truth[k][1], 2);
    EXPECT_LE(std::abs(e.trajectory[k][2]), M_PI + 1e-12);
    if (k > 0) {
      travelled += std::hypot(e.ground_truth[k][0] - e.ground_truth[k - 1][0],
                              e.ground_truth[k][1] - e.ground_truth[k - 1][1]);
      heading_change += std::remainder(e.ground_truth[k][2] - e.ground_truth[k - 1][2], 2 * M_PI);
    }
  }
  const double rmse = std::sqrt(sum2 / e.trajectory.size());
  EXPECT_NEAR(e.rmse_m, rmse, 1e-9);
  // The built-in path steps 0.04 m and turns anticlockwise; 100 steps is about 4 m.
  EXPECT_NEAR(travelled, 4.0, 0.2);
  EXPECT_NEAR(e.distance_m, travelled, 0.05 * travelled);
  EXPECT_GT(heading_change, 0.5);
  // The filter keeps to a few centimetres a metre (the seed's loop closes well within it).
  EXPECT_LT(rmse, 0.05 * travelled);
  EXPECT_GT(e.map_points.size(), 10u);
  double sum = 0;
  for (double ms : e.mean_block_ms) {
    EXPECT_GE(ms, 0.0);
    sum += ms;
  }
  EXPECT_NEAR(e.mean_step_ms, sum, 1e-9 * std::max(1.0, sum));
  EXPECT_EQ(vkslam::FastSlam::block_names()[0], "FB1 prediction");
  EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(FastSlamApi, ImagesModeFindsLandmarksInRenderedFrames) {
  vkslam::Context context(validated());
  vkslam::FastSlamParams params;
  params.particles = 32;
  params.steps = 10;
  params.observations = vkslam::FastSlamObservations::Images;
  const vkslam::FastSlamEpisode e = vkslam::FastSlam(context, params).run();
  ASSERT_EQ(e.trajectory.size(), 11u);
  double sum2 = 0;
  for (std::size_t k = 0; k < e.trajectory.size(); ++k) {
    sum2 += std::pow(e.trajectory[k][0] - e.ground_truth[k][0], 2) +
            std::pow(e.trajectory[k][1] - e.ground_truth[k][1], 2);
  }
  EXPECT_LT(std::sqrt(sum2 / e.trajectory.size()), 0.05 * e.distance_m);
  EXPECT_GT(e.map_points.size(), 5u) << "landmarks found in the frames";
  EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(FastSlamApi, BadParametersAreOneLineErrors) {
  vkslam::Context context(validated());
  vkslam::FastSlamParams none;
  none.particles = 0;
  EXPECT_NE(error_of([&] { vkslam::FastSlam(context, none); }).find("particles"),
            std::string::npos);
  vkslam::FastSlamParams no_steps;
  no_steps.steps = 0;
  EXPECT_NE(error_of([&] { vkslam::FastSlam(context, no_steps); }).find("steps"),
            std::string::npos);
  vkslam::FastSlamParams threshold;
  threshold.resample_threshold = 0;
  EXPECT_NE(error_of([&] { vkslam::FastSlam(context, threshold); }).find("resample_threshold"),
            std::string::npos);
}

}  // namespace
