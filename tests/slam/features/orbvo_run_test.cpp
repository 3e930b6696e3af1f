// ORB odometry over a dataset (slam::run_orbvo) on a small synthetic TUM sequence: the files it
// writes (trajectory in TUM format at the dataset's timestamps, a timing row a frame, the
// report), its accuracy, --frames, and an earlier result left alone when a run fails.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "slam/datasets/tum_rgbd.hpp"
#include "slam/eval/trajectory.hpp"
#include "slam/features/opencv_frontend.hpp"
#include "slam/features/orbvo_run.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "support/cli.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kFrames = 30;
constexpr std::uint32_t kWidth = 320, kHeight = 240;
constexpr double kAteBoundM = 0.02;  // see feature_odometry_test.cpp

fs::path write_sequence(const test::TempDir& dir, std::uint32_t frames) {
  synth::WorldConfig config;
  config.camera = {481.2 / 2, 480.0 / 2, (kWidth - 1) / 2.0, (kHeight - 1) / 2.0, kWidth, kHeight};
  config.frames = frames;
  config.people = 0;
  config.motion = synth::Motion::Xyz;
  config.noise = true;
  config.seed = 5;
  const fs::path out = dir / "seq";
  slam::write_synthetic_sequence(test::context(), config, out, true);
  return out;
}

slam::OrbvoRunOptions quiet() {
  slam::OrbvoRunOptions o;
  o.quiet = true;
  return o;
}

TEST(OrbvoRun, WritesTrajectoryTimingsAndReport) {
  const test::TempDir dir;
  const fs::path seq = write_sequence(dir, kFrames);
  const slam::TumRgbdDataset dataset(seq);
  slam::OpencvOrbFrontend frontend;
  const fs::path out = dir / "out";
  const slam::OrbvoRunSummary s = slam::run_orbvo(frontend, dataset, quiet(), out);
  EXPECT_EQ(s.frontend, "opencv");
  EXPECT_EQ(s.frames, kFrames);
  EXPECT_EQ(s.tracked, kFrames - 1);  // the first frame is the first keyframe
  EXPECT_EQ(s.lost, 0u);
  EXPECT_GE(s.keyframes, 1u);
  EXPECT_GT(s.median_inliers, 50);
  EXPECT_GT(s.median_extract_ms, 0);
  ASSERT_TRUE(s.evaluation);
  EXPECT_LT(s.evaluation->ate.rmse_m, kAteBoundM);
  EXPECT_FALSE(s.trajectory_png.empty());
  EXPECT_FALSE(s.matches_png.empty());

  // The trajectory at the dataset's (depth) timestamps.
  const std::vector<slam::StampedPose> poses = slam::read_tum_trajectory(out / "trajectory.txt");
  ASSERT_EQ(poses.size(), kFrames);
  for (std::size_t i = 0; i < kFrames; ++i) {
    EXPECT_NEAR(poses[i].timestamp, dataset.frame(i).timestamp, 1e-6);
  }
  // timings.csv: the header and a row a frame, the keyframe flag set on the first.
  const std::vector<std::string> rows = test::non_empty_lines(test::slurp(out / "timings.csv"));
  ASSERT_EQ(rows.size(), kFrames + 1);
  const std::vector<std::string> header = test::split(rows[0], ',');
  for (const char* column :
       {"extract_ms", "match_ms", "ransac_ms", "total_ms", "inliers", "keyframe"}) {
    EXPECT_NE(std::find(header.begin(), header.end(), column), header.end()) << column;
  }
  EXPECT_EQ(test::split(rows[1], ',').back(), "1");
  EXPECT_EQ(test::split(rows[1], ',').size(), header.size());
  const std::string report = test::slurp(out / "report.html");
  EXPECT_NE(report.find("ATE"), std::string::npos);
  EXPECT_NE(report.find("data:image/png;base64"), std::string::npos);
  EXPECT_NE(report.find("inliers in green"), std::string::npos);
  // Nothing left beside the result.
  for (const fs::directory_entry& e : fs::directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "out" || name == "seq") << "left behind: " << e.path();
  }
}

TEST(OrbvoRun, FramesLimitsTheRunAndFailuresKeepTheEarlierResult) {
  const test::TempDir dir;
  const fs::path seq = write_sequence(dir, 6);
  const slam::TumRgbdDataset dataset(seq);
  slam::OpencvOrbFrontend frontend;
  const fs::path out = dir / "out";
  slam::OrbvoRunOptions o = quiet();
  o.max_frames = 4;
  const slam::OrbvoRunSummary s = slam::run_orbvo(frontend, dataset, o, out);
  EXPECT_EQ(s.frames, 4u);
  const std::string trajectory = test::slurp(out / "trajectory.txt");
  EXPECT_EQ(slam::read_tum_trajectory(out / "trajectory.txt").size(), 4u);

  // A depth image that is not a PNG: the run fails naming it, out/ stays as it was.
  std::vector<fs::path> depths;
  for (const fs::directory_entry& e : fs::directory_iterator(seq / "depth")) {
    depths.push_back(e.path());
  }
  std::sort(depths.begin(), depths.end());
  std::ofstream(depths[2], std::ios::trunc) << "not a png";
  try {
    slam::run_orbvo(frontend, dataset, o, out);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(depths[2].filename().string()), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(test::slurp(out / "trajectory.txt"), trajectory);
  for (const fs::directory_entry& e : fs::directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "out" || name == "seq") << "left behind: " << e.path();
  }
}

TEST(OrbvoRun, MissingDatasetIsAnErrorNamingIt) {
  const test::TempDir dir;
  try {
    slam::open_dataset(dir / "no-such-dataset");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-dataset"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vkslam
