// `run_dsslam` on a tiny synthetic walking sequence (pacing people, xyz motion): its outputs, and
// that DS-SLAM's filtering from the world's person masks beats no filtering.
#include <gtest/gtest.h>

#include <filesystem>

#include "slam/datasets/tum_rgbd.hpp"
#include "slam/dsslam/dsslam_run.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "support/cli.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

namespace fs = std::filesystem;

// Two walkers barely move this odometry over a second (RANSAC and the reprojection refinement
// reject them); four crossing a still camera's view pull the unfiltered run 15 cm off (0.147 m
// ATE at the commit that wrote this, the oracle run 0.007 m).
TEST(DsslamRun, OracleFilteringBeatsNoFilteringWhenFourWalkersCrossAStillView) {
  const test::TempDir dir;
  synth::WorldConfig config;
  config.camera = {481.2 / 2, 480.0 / 2, 159.5, 119.5, 320, 240};
  config.frames = 30;
  config.people = 4;
  config.motion = synth::Motion::Static;
  config.people_action = synth::PeopleAction::Pacing;
  config.noise = true;
  config.seed = 2;
  slam::write_synthetic_sequence(test::context(), config, dir / "seq", true);
  const slam::TumRgbdDataset dataset(dir / "seq");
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
  for (const char* file : {"trajectory.txt", "timings.csv", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / "oracle" / file)) << file;
  }
  EXPECT_FALSE(fs::is_empty(dir / "oracle" / "features"));
  const auto rows = test::non_empty_lines(test::slurp(dir / "oracle" / "timings.csv"));
  EXPECT_EQ(rows.size(), 31u);
  EXPECT_NE(rows.front().find("overlap_ms"), std::string::npos);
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
