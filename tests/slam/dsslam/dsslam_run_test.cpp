// `run_dsslam` on a tiny synthetic walking sequence (pacing people, xyz motion): its outputs, and
// that DS-SLAM's filtering from the world's person masks beats no filtering.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "slam/datasets/tum_rgbd.hpp"
#include "slam/dsslam/dsslam_run.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "support/cli.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

namespace fs = std::filesystem;

// timings.csv's dynamic_regions column, frame by frame.
std::vector<int> dynamic_regions_per_frame(const fs::path& csv) {
  const auto rows = test::non_empty_lines(test::slurp(csv));
  std::vector<std::string> header;
  std::stringstream names(rows.front());
  for (std::string name; std::getline(names, name, ',');) {
    header.push_back(name);
  }
  const auto column = static_cast<std::size_t>(
      std::find(header.begin(), header.end(), "dynamic_regions") - header.begin());
  std::vector<int> out;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    std::stringstream cells(rows[r]);
    std::string cell;
    for (std::size_t c = 0; std::getline(cells, cell, ','); ++c) {
      if (c == column) {
        break;
      }
    }
    out.push_back(std::stoi(cell));
  }
  return out;
}

// 30 frames of world seed 2 at 320x240 with the sensor's noise, seen by a still camera: dir/seq.
fs::path still_camera_world(const test::TempDir& dir, std::uint32_t people,
                            synth::PeopleAction action, synth::Clothes clothes) {
  synth::WorldConfig config;
  config.camera = {481.2 / 2, 480.0 / 2, 159.5, 119.5, 320, 240};
  config.frames = 30;
  config.people = people;
  config.motion = synth::Motion::Static;
  config.people_action = action;
  config.clothes = clothes;
  config.noise = true;
  config.seed = 2;
  slam::write_synthetic_sequence(test::context(), config, dir / "seq", true);
  return dir / "seq";
}

// Two walkers barely move this odometry over a second (RANSAC and the reprojection refinement
// reject them); four crossing a still camera's view pull the unfiltered run 15 cm off (0.147 m
// ATE at the commit that wrote this, the oracle run 0.007 m).
TEST(DsslamRun, OracleFilteringBeatsNoFilteringWhenFourWalkersCrossAStillView) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(
      still_camera_world(dir, 4, synth::PeopleAction::Pacing, synth::Clothes::Striped));
  slam::dsslam::DsslamRunOptions o;
  o.quiet = true;
  o.segmentation = "none";
  const auto none = slam::dsslam::run_dsslam(dataset, o, dir / "none", &test::context());
  o.segmentation = "oracle";
  const auto oracle = slam::dsslam::run_dsslam(dataset, o, dir / "oracle", &test::context());
  ASSERT_TRUE(none.evaluation && oracle.evaluation);
  EXPECT_EQ(oracle.frames, 30u);
  EXPECT_GT(oracle.frames_with_dynamic_regions, 15u);
  EXPECT_GT(oracle.median_removed, 0);
  EXPECT_EQ(none.median_removed, 0);
  EXPECT_LT(oracle.evaluation->ate.rmse_m, 0.25 * none.evaluation->ate.rmse_m)
      << "oracle " << oracle.evaluation->ate.rmse_m << " none " << none.evaluation->ate.rmse_m;
  EXPECT_LT(oracle.evaluation->ate.rmse_m, 0.02);
  // What pulled the unfiltered run: its pose rests on people in some frames, the oracle's not.
  EXPECT_TRUE(none.has_person_masks && oracle.has_person_masks);
  EXPECT_GT(none.frames_resting_on_people, 0u);
  EXPECT_LT(oracle.frames_resting_on_people, none.frames_resting_on_people);
  // People are in the picture, and the none run extracts keypoints on them.
  EXPECT_GT(none.median_share_of_pixels_on_people, 0.0);
  EXPECT_LT(none.median_share_of_pixels_on_people, 1.0);
  EXPECT_GT(none.median_share_of_keypoints_on_people, 0.0);
  EXPECT_EQ(oracle.median_share_of_pixels_on_people, none.median_share_of_pixels_on_people);
  EXPECT_LT(oracle.mean_share_of_inliers_on_people, 0.5 * none.mean_share_of_inliers_on_people)
      << "none " << none.mean_share_of_inliers_on_people << " (" << none.frames_resting_on_people
      << " frames resting on people), oracle " << oracle.mean_share_of_inliers_on_people;
  for (const char* file : {"trajectory.txt", "timings.csv", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / "oracle" / file)) << file;
  }
  EXPECT_FALSE(fs::is_empty(dir / "oracle" / "features"));
  const auto rows = test::non_empty_lines(test::slurp(dir / "oracle" / "timings.csv"));
  EXPECT_EQ(rows.size(), 31u);
  EXPECT_NE(rows.front().find("overlap_ms"), std::string::npos);

  // A still camera: the homography decides, and the walkers are dynamic in every checked frame.
  EXPECT_EQ(oracle.frames_tested_by_homography, 29u);
  EXPECT_EQ(oracle.frames_with_dynamic_regions, 29u);

  // DS-SLAM's epipolar test misses the walkers in some frames. With a memory of M frames, people
  // stay dynamic up to M frames after the check saw them move: every frame dynamic without the
  // memory still is, and every frame dynamic with it has one dynamic without it at most M frames
  // before.
  o.moving.test = slam::dsslam::MotionTest::Epipolar;
  const auto epipolar = slam::dsslam::run_dsslam(dataset, o, dir / "epipolar", &test::context());
  EXPECT_EQ(epipolar.frames_tested_by_homography, 0u);
  EXPECT_EQ(epipolar.frames_tested_by_fundamental, 29u);
  EXPECT_LT(epipolar.frames_with_dynamic_regions, oracle.frames_with_dynamic_regions);
  o.moving_memory_frames = 5;
  const auto remembered = slam::dsslam::run_dsslam(dataset, o, dir / "memory", &test::context());
  const std::vector<int> without = dynamic_regions_per_frame(dir / "epipolar" / "timings.csv");
  const std::vector<int> with = dynamic_regions_per_frame(dir / "memory" / "timings.csv");
  ASSERT_EQ(without.size(), 30u);
  ASSERT_EQ(with.size(), 30u);
  for (std::size_t i = 0; i < with.size(); ++i) {
    if (without[i] > 0) {
      EXPECT_GT(with[i], 0) << "frame " << i;
    }
    if (with[i] > 0) {
      bool seen = false;
      for (std::size_t j = i >= 5 ? i - 5 : 0; j <= i; ++j) {
        seen = seen || without[j] > 0;
      }
      EXPECT_TRUE(seen) << "frame " << i;
    }
  }
  EXPECT_GT(remembered.frames_with_dynamic_regions, epipolar.frames_with_dynamic_regions);
}

// Two people seated at the table of a still camera, leaning to and fro by 8 cm: under a pixel a
// frame, so a one-frame check never sees them move, while their precise near depths pull the
// pose along the camera's axis. Ten frames apart they move a few pixels, the check flags them and
// the removal leaves the room to track.
TEST(DsslamRun, ALongerMovingBaselineCatchesSeatedPeopleThatAOneFrameCheckMisses) {
  const test::TempDir dir;
  const slam::TumRgbdDataset dataset(
      still_camera_world(dir, 2, synth::PeopleAction::Sitting, synth::Clothes::Patterned));
  slam::dsslam::DsslamRunOptions o;
  o.quiet = true;
  const auto one = slam::dsslam::run_dsslam(dataset, o, dir / "one", &test::context());
  o.moving_baseline_frames = 10;
  const auto ten = slam::dsslam::run_dsslam(dataset, o, dir / "ten", &test::context());
  ASSERT_TRUE(one.evaluation && ten.evaluation);
  EXPECT_EQ(one.frames_with_dynamic_regions, 0u);
  EXPECT_GE(ten.frames_with_dynamic_regions, 10u);
  EXPECT_LT(ten.evaluation->ate.rmse_m, 0.75 * one.evaluation->ate.rmse_m)
      << "ten frames back " << ten.evaluation->ate.rmse_m << ", one " << one.evaluation->ate.rmse_m;
  EXPECT_NE(test::slurp(dir / "ten" / "report.html").find("10 frames back"), std::string::npos);

  o.moving_baseline_frames = 0;
  EXPECT_THROW(slam::dsslam::run_dsslam(dataset, o, dir / "zero", &test::context()), Error);
  EXPECT_FALSE(fs::exists(dir / "zero"));
}

TEST(DsslamRun, InliersOnMaskCountsTheInlierMatchesWhoseFrameKeypointIsOnTheMask) {
  const unsigned seed = vkslam::test::fresh_seed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(-0.4f, 63.4f), y(-0.4f, 47.4f);
  cv::Mat mask(48, 64, CV_8UC1, cv::Scalar(0));
  cv::circle(mask, {20, 30}, 12, cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, {45, 0}, {63, 10}, cv::Scalar(1), cv::FILLED);  // any non-zero is a person
  auto frame = std::make_shared<slam::FrameFeatures>();
  slam::OdometryFrameResult r;
  r.tracked = true;
  std::size_t expected = 0;
  for (int k = 0; k < 400; ++k) {
    frame->keypoints.emplace_back(x(rng), y(rng), 7.0f);
  }
  // Matches in a shuffled order of frame keypoints, a random half of them inliers.
  std::vector<int> order(frame->keypoints.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  for (int m = 0; m < 300; ++m) {
    const int q = order[static_cast<std::size_t>(m)];
    const bool inlier = rng() % 2 == 0;
    r.matched.emplace_back(q, m, 0.0f);
    r.inlier_mask.push_back(inlier ? 1 : 0);
    const cv::Point2f p = frame->keypoints[static_cast<std::size_t>(q)].pt;
    const int px = std::clamp(static_cast<int>(std::floor(p.x + 0.5)), 0, 63);
    const int py = std::clamp(static_cast<int>(std::floor(p.y + 0.5)), 0, 47);
    expected += inlier && mask.at<std::uint8_t>(py, px) != 0;
  }
  r.frame = frame;
  EXPECT_GT(expected, 10u);
  EXPECT_EQ(slam::dsslam::inliers_on_mask(r, mask), expected);
}

TEST(DsslamRun, KeypointsOnMaskCountsThoseInsideTheShapesDrawn) {
  const unsigned seed = vkslam::test::fresh_seed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(-0.4f, 63.4f), y(-0.4f, 47.4f);
  cv::Mat mask(48, 64, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, {10, 5}, {29, 40}, cv::Scalar(255), cv::FILLED);  // x 10..29, y 5..40
  cv::rectangle(mask, {45, 0}, {63, 10}, cv::Scalar(3), cv::FILLED);    // x 45..63, y 0..10
  std::vector<cv::KeyPoint> keypoints;
  std::size_t expected = 0;
  for (int k = 0; k < 500; ++k) {
    keypoints.emplace_back(x(rng), y(rng), 7.0f);
    // The pixel a keypoint falls in is its coordinates rounded, clamped to the image.
    const double px = std::clamp(std::floor(keypoints.back().pt.x + 0.5), 0.0, 63.0);
    const double py = std::clamp(std::floor(keypoints.back().pt.y + 0.5), 0.0, 47.0);
    expected += (px >= 10 && px <= 29 && py >= 5 && py <= 40) || (px >= 45 && py <= 10);
  }
  EXPECT_GT(expected, 50u);
  EXPECT_EQ(slam::dsslam::keypoints_on_mask(keypoints, mask), expected);
  EXPECT_EQ(slam::dsslam::keypoints_on_mask({}, mask), 0u);
}

// Each mark in its colour at its place on a grey frame: kept green, removed red, the removal
// mask's outline yellow, moving points magenta.
TEST(DsslamRun, TheFeaturePictureMarksEachKindInItsColour) {
  const cv::Mat grey(60, 80, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::Mat mask(60, 80, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, {40, 10}, {70, 50}, cv::Scalar(255), cv::FILLED);
  const cv::Mat picture = slam::dsslam::draw_kept_and_removed(
      grey, {cv::KeyPoint(10, 10, 7)}, {cv::KeyPoint(55, 30, 7)}, mask, {{20.0f, 45.0f}});
  ASSERT_EQ(picture.size(), grey.size());
  const auto at = [&](int x, int y) { return picture.at<cv::Vec3b>(y, x); };
  const auto is = [](cv::Vec3b bgr, int b, int g, int r) {
    return std::abs(bgr[0] - b) < 40 && std::abs(bgr[1] - g) < 40 && std::abs(bgr[2] - r) < 40;
  };
  EXPECT_TRUE(is(at(12, 10), 60, 220, 60)) << at(12, 10);           // the kept circle's right edge
  EXPECT_TRUE(is(at(57, 30), 40, 40, 230)) << at(57, 30);           // the removed one's
  EXPECT_TRUE(is(at(40, 30), 0, 220, 255)) << at(40, 30);           // the outline's left side
  EXPECT_TRUE(is(at(20, 45), 255, 0, 255)) << at(20, 45);           // the moving cross's centre
  EXPECT_TRUE(is(at(22, 47), 255, 0, 255)) << at(22, 47);           // and its arm
  EXPECT_EQ(at(30, 45), cv::Vec3b(128, 128, 128));                  // nothing drawn away from them
  EXPECT_EQ(grey.at<cv::Vec3b>(45, 20), cv::Vec3b(128, 128, 128));  // the input is not drawn on
}

TEST(DsslamRun, OracleWithoutMasksIsAnErrorAndWritesNothing) {
  const test::TempDir dir;
  synth::WorldConfig config;
  config.camera = {481.2 / 4, 480.0 / 4, 79.5, 59.5, 160, 120};
  config.frames = 3;
  slam::write_synthetic_sequence(test::context(), config, dir / "seq", true);
  fs::remove_all(dir / "seq" / "mask");
  fs::remove(dir / "seq" / "mask.txt");
  const slam::TumRgbdDataset dataset(dir / "seq");
  slam::dsslam::DsslamRunOptions o;
  o.quiet = true;
  EXPECT_THROW(slam::dsslam::run_dsslam(dataset, o, dir / "out", &test::context()), Error);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace vkslam
