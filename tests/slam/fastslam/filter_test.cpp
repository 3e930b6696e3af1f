// The FastSLAM host filter over the simulated world: the GPU blocks against the double CPU
// reference run of the same episode, the accuracy on the built-in room, the world's readings
// against its ground truth, the known association, images mode's FB2 (FAST + ZMSSD on rendered
// frames), the demo episode, and bad world files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "slam/fastslam/episode.hpp"
#include "slam/fastslam/filter.hpp"
#include "slam/fastslam/frames.hpp"
#include "slam/fastslam/world.hpp"
#include "support/cli.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam::slam::fastslam {
namespace {

TEST(FastSlamWorld, EncodersIntegrateToTheGroundTruthAndMeasurementsProject) {
  const World world = builtin_world();
  const Episode e = simulate(world, 100);
  ASSERT_EQ(e.truth.size(), 101u);
  ASSERT_EQ(e.encoders.size(), 100u);
  EXPECT_NEAR(e.distance_m, 100 * world.step_m, 1e-9);
  // the mean tick reading is the step length; the noise has the world's spread
  double mean = 0;
  for (const auto& t : e.encoders) {
    mean += 0.5 * (t[0] + t[1]) / 100;
  }
  EXPECT_NEAR(mean * world.metres_per_tick, world.step_m, 0.0005);
  int seen = 0;
  for (std::size_t k = 0; k < e.truth.size(); ++k) {
    for (const Measurement& m : e.measured[k]) {
      double u = 0, v = 0;
      ASSERT_TRUE(project_point(world, e.truth[k], world.landmarks[m.landmark], u, v));
      EXPECT_LT(std::hypot(u - m.u, v - m.v), 6 * world.pixel_sigma);
      ++seen;
    }
  }
  EXPECT_GT(seen, 3 * 101);  // a few landmarks in view each step (3.5 m range)
}

TEST(FastSlamWorld, KnownAssociationSplitsMatchedAndNew) {
  std::vector<Measurement> measured = {{0, 10, 20}, {1, 30, 40}, {2, 50, 60}, {3, 70, 80}};
  std::vector<Landmark> map(4);
  map[1].used = 1;
  map[3].used = 1;
  const auto obs = known_association(measured, 1, 5)(RobotPose{}, map);
  ASSERT_EQ(obs.size(), 3u);  // one matched at most, then both new ones
  EXPECT_EQ(obs[0].slot, 1u);
  EXPECT_EQ(obs[0].is_new, 0u);
  EXPECT_EQ(obs[1].slot, 0u);
  EXPECT_EQ(obs[1].is_new, 1u);
  EXPECT_EQ(obs[2].slot, 2u);
  EXPECT_FLOAT_EQ(obs[2].u, 50);
}

TEST(FastSlamFilter, GpuBlocksFollowTheCpuReferenceRun) {
  const World world = builtin_world();
  EpisodeOptions options;
  options.filter.particles = 48;
  options.steps = 12;
  options.progress = false;
  const EpisodeResult gpu = run_episode(&test::context(), world, options);
  options.filter.backend = Backend::Cpu;
  const EpisodeResult cpu = run_episode(nullptr, world, options);
  ASSERT_EQ(gpu.estimate.size(), cpu.estimate.size());
  // Float and double runs part slowly: once two particles' weights come close, each side may call
  // a different one the best, and resampling then follows it. The first steps agree closely.
  for (std::size_t k = 0; k < gpu.estimate.size(); ++k) {
    const double tolerance = k <= 6 ? 2e-3 : 3e-2;
    EXPECT_NEAR(gpu.estimate[k].x, cpu.estimate[k].x, tolerance) << k;
    EXPECT_NEAR(gpu.estimate[k].y, cpu.estimate[k].y, tolerance) << k;
  }
  EXPECT_EQ(gpu.map_points.size(), cpu.map_points.size());
}

TEST(FastSlamFilter, TracksTheBuiltinRoomWithinFivePercentOfTheDistance) {
  const World world = builtin_world();
  EpisodeOptions options;
  options.filter.particles = 128;
  options.steps = 150;
  options.mode = ObservationMode::Measurements;
  options.progress = false;
  const EpisodeResult r = run_episode(&test::context(), world, options);
  EXPECT_LT(r.rmse_m, 0.05 * r.distance_m);
  // dead reckoning alone with the same encoders drifts further than the filter
  const Episode e = simulate(world, options.steps);
  RobotPose odo = e.truth[0];
  double odo2 = 0;
  for (std::size_t k = 0; k < e.encoders.size(); ++k) {
    const double dl = e.encoders[k][0] * world.metres_per_tick;
    const double dr = e.encoders[k][1] * world.metres_per_tick;
    const double a = odo.yaw + 0.5 * (dr - dl) / world.wheel_base_m;
    odo.x += 0.5 * (dl + dr) * std::cos(a);
    odo.y += 0.5 * (dl + dr) * std::sin(a);
    odo.yaw += (dr - dl) / world.wheel_base_m;
    odo2 += std::pow(odo.x - e.truth[k + 1].x, 2) + std::pow(odo.y - e.truth[k + 1].y, 2);
  }
  EXPECT_LT(r.rmse_m, std::sqrt(odo2 / e.encoders.size()));
  EXPECT_GT(r.map_points.size(), 10u);
  EXPECT_GT(r.mean_matched, 3);
}

TEST(FastSlamFilter, MoreParticlesTrackTheBuiltinRoomCloser) {
  // the mean over filter seeds: one seed's RMSE varies by tens of per cent
  const World world = builtin_world();
  const auto mean_rmse = [&](std::uint32_t particles) {
    double sum = 0;
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
      EpisodeOptions options;
      options.filter.particles = particles;
      options.filter.seed = seed;
      options.steps = 500;
      options.progress = false;
      sum += run_episode(&test::context(), world, options).rmse_m;
    }
    return sum / 4;
  };
  const double few = mean_rmse(16), many = mean_rmse(1024);
  EXPECT_GT(few, 1.3 * many) << "16 particles: " << few << " m, 1024: " << many << " m";
}

TEST(FastSlamImages, Fb2MatchesLandmarksOnRenderedFrames) {
  const World world = builtin_world();
  const Episode e = simulate(world, 4);
  ImageFrontend frontend(test::context(), world);
  FilterConfig config;
  config.particles = 16;
  FastSlamFilter filter(&test::context(), world, config, e.truth[0], frontend.capacity());
  std::uint32_t matched = 0;
  for (std::uint32_t k = 1; k <= 4; ++k) {
    frontend.render(e.truth[k]);
    ASSERT_EQ(frontend.gray().type(), CV_8UC1);
    filter.step(e.encoders[k - 1], frontend.associate());
    matched += filter.last_matched();
  }
  EXPECT_GT(frontend.landmarks_created(), 3u);
  EXPECT_GT(matched, 3u);  // the first frame's corners are found again by ZMSSD
}

TEST(FastSlamDemo, ShortEpisodeWritesItsPlotAndTable) {
  test::TempDir dir;
  const DemoEpisode demo = run_demo_episode(test::context(), dir / "fastslam", 32, 20);
  EXPECT_TRUE(std::filesystem::is_regular_file(demo.plot_png));
  EXPECT_GT(std::filesystem::file_size(demo.plot_png), 1000u);
  EXPECT_NE(demo.timing_table_md.find("FB4"), std::string::npos);
  for (const char* name :
       {"trajectory.txt", "groundtruth.txt", "map.ply", "timings.csv", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "fastslam" / name)) << name;
  }
  EXPECT_LT(demo.rmse_m, 0.05 * demo.distance_m);
}

TEST(FastSlamWorld, BadWorldFilesNameTheFileAndField) {
  test::TempDir dir;
  const auto expect_error = [&](const std::string& text, const std::string& part) {
    const auto path = dir / "world.json";
    test::spit(path, text);
    try {
      load_world(path);
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_error("{", "not a FastSLAM world");
  expect_error(R"({"landmarks": [[1, 2, 3]]})", "room");
  expect_error(R"({"room": [8, 6], "landmarks": []})", "landmarks");
  expect_error(R"({"room": [8, 6], "landmarks": [[1, 2]]})", "[x, y, z]");
  EXPECT_THROW(load_world(dir / "missing.json"), Error);
  test::spit(dir / "ok.json", R"({"room": [5, 4], "landmarks": [[1, 0, 1], [2, 0, 1.5]],
      "path": {"center": [2.5, 2], "radii": [1, 0.8], "step_m": 0.03}})");
  const World w = load_world(dir / "ok.json");
  EXPECT_EQ(w.landmarks.size(), 2u);
  EXPECT_DOUBLE_EQ(w.path_a, 1.0);
}

}  // namespace
}  // namespace vkslam::slam::fastslam
