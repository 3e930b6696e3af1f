// `vkslam dsslam` and `vkslam dsslam-tables` run as a user would: outputs and --json on a small
// walking sequence, and bad input (missing dataset, no mask/ folder for oracle, bad options,
// unknown model) as one line, exit code 2, with nothing written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

fs::path synth(const TempDir& dir, int frames) {
  fs::path seq = dir / "seq";
  const CommandResult r = run_vkslam({"synth", "--out", seq.string(), "--frames",
                                      std::to_string(frames), "--width", "320", "--height", "240",
                                      "--motion", "xyz", "--people-action", "pacing", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return seq;
}

TEST(DsslamCli, WritesItsOutputsAndJson) {
  const TempDir dir;
  const fs::path seq = synth(dir, 6);
  const fs::path out = dir / "out";
  const CommandResult r = run_vkslam({"dsslam", "--dataset", seq.string(), "--out", out.string(),
                                      "--segmentation", "oracle", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, testing::Not(HasSubstr(kValidation)));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("frames"), 6);
  EXPECT_EQ(j.at("segmentation"), "oracle");
  EXPECT_TRUE(j.contains("ate") && j.contains("rpe")) << r.out;
  EXPECT_GT(j.at("median_removed").get<double>(), 0) << r.out;
  for (const char* file : {"trajectory.txt", "timings.csv", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  }
}

// The check's flow runs where it is asked to; by default (auto) the first 5 checks time both
// places, and the faster by those medians runs from then on.
TEST(DsslamCli, TheChecksFlowRunsWhereItIsAsked) {
  const TempDir dir;
  const fs::path seq = synth(dir, 7);
  const auto flow = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {
        "dsslam", "--dataset", seq.string(), "--out", (dir / "out").string(), "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const CommandResult r = run_vkslam(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.err, testing::Not(HasSubstr(kValidation)));
    return nlohmann::json::parse(r.out).at("flow");
  };
  const nlohmann::json gpu = flow({"--flow", "gpu"});
  EXPECT_EQ(gpu.at("place"), "gpu");
  EXPECT_EQ(gpu.at("requested"), "gpu");
  EXPECT_EQ(gpu.at("trials"), 0);
  EXPECT_EQ(flow({"--flow", "host"}).at("place"), "host");
  const nlohmann::json automatic = flow({});
  EXPECT_EQ(automatic.at("requested"), "auto");
  EXPECT_EQ(automatic.at("trials"), 5);  // 6 checks between 7 frames
  const double host_ms = automatic.at("trial_host_ms"), gpu_ms = automatic.at("trial_gpu_ms");
  EXPECT_GT(host_ms, 0);
  EXPECT_GT(gpu_ms, 0);
  EXPECT_EQ(automatic.at("place"), gpu_ms < host_ms ? "gpu" : "host");
  // No check without filtering, so no flow.
  EXPECT_EQ(flow({"--segmentation", "none"}).at("place"), "-");
}

// The odometry's options are orbvo's: a metric RANSAC threshold of 1 mm, under the depth noise,
// leaves too few inliers to track.
TEST(DsslamCli, TheOdometryOptionsReachTheTracker) {
  const TempDir dir;
  const fs::path seq = synth(dir, 6);
  const auto lost = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {
        "dsslam",         "--dataset", seq.string(), "--out", (dir / "out").string(),
        "--segmentation", "none",      "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const CommandResult r = run_vkslam(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out).at("lost").get<int>() : -1;
  };
  EXPECT_EQ(lost({}), 0);
  EXPECT_EQ(lost({"--metric-ransac", "--inlier-threshold", "0.001"}), 5);
}

// An entry's shares of the people, from its run's frames as timings.csv lists them: the median
// share of the keypoints on people, the mean share of the inliers, and the frames with more than
// a quarter of the inliers on people.
void expect_people_shares_of_the_run(const fs::path& timings, const nlohmann::json& people) {
  const std::vector<std::string> lines = non_empty_lines(slurp(timings));
  ASSERT_GT(lines.size(), 1u);
  std::map<std::string, std::size_t> column;
  std::vector<std::string> names = split(lines[0], ',');
  for (std::size_t k = 0; k < names.size(); ++k) {
    column[names[k]] = k;
  }
  std::vector<double> keypoint_shares, inlier_shares;
  int resting = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> cells = split(lines[i], ',');
    const double keypoints = std::stod(cells.at(column.at("keypoints")));
    const double inliers = std::stod(cells.at(column.at("inliers")));
    if (keypoints > 0) {
      keypoint_shares.push_back(std::stod(cells.at(column.at("keypoints_on_people"))) / keypoints);
    }
    if (inliers > 0) {
      inlier_shares.push_back(std::stod(cells.at(column.at("inliers_on_people"))) / inliers);
      resting += inlier_shares.back() > 0.25;
    }
  }
  ASSERT_FALSE(keypoint_shares.empty());
  std::sort(keypoint_shares.begin(), keypoint_shares.end());
  const std::size_t n = keypoint_shares.size();
  const double median =
      n % 2 ? keypoint_shares[n / 2] : (keypoint_shares[n / 2 - 1] + keypoint_shares[n / 2]) / 2;
  double mean = 0;
  for (const double share : inlier_shares) {
    mean += share / static_cast<double>(inlier_shares.size());
  }
  EXPECT_NEAR(people.at("keypoints_share").get<double>(), median, 1e-12) << timings;
  EXPECT_NEAR(people.at("inliers_share").get<double>(), mean, 1e-12) << timings;
  EXPECT_EQ(people.at("frames_resting").get<int>(), resting) << timings;
}

// The share of a mask folder's pixels that are set.
double mask_share(const fs::path& masks) {
  double set = 0, all = 0;
  for (const auto& file : fs::directory_iterator(masks)) {
    const cv::Mat m = cv::imread(file.path().string(), cv::IMREAD_UNCHANGED);
    EXPECT_FALSE(m.empty()) << file.path();
    set += cv::countNonZero(m);
    all += static_cast<double>(m.total());
  }
  return all > 0 ? set / all : -1;
}

// A table small enough for a test: 10 frames at 160x120 a world, with the rest of its options.
CommandResult small_tables(const fs::path& out, std::vector<std::string> options) {
  std::vector<std::string> args{"dsslam-tables", "--out", out.string(), "--frames", "10",
                                "--width",       "160",   "--height",   "120"};
  args.insert(args.end(), options.begin(), options.end());
  return run_vkslam(args);
}

TEST(DsslamCli, TablesOverTwoWorldsListEachWorldAndTheirMedian) {
  const TempDir dir;
  const fs::path out = dir / "tables";
  const CommandResult r =
      small_tables(out, {"--sequences", "walking_static", "--methods", "none,oracle,empty",
                         "--seed", "3", "--seeds", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, testing::Not(HasSubstr(kValidation)));
  const nlohmann::json entries = nlohmann::json::parse(r.out);
  ASSERT_EQ(entries.size(), 6u) << r.out;
  // "empty" is each world again with no one in it: the same camera path, no person pixels.
  for (const char* world : {"walking_static_seed3", "walking_static_seed4"}) {
    const fs::path with = out / "sequences" / world;
    const fs::path without = out / "sequences" / (std::string(world) + "_empty");
    EXPECT_EQ(slurp(with / "groundtruth.txt"), slurp(without / "groundtruth.txt")) << world;
    EXPECT_GT(mask_share(with / "mask"), 0.01) << world;
    EXPECT_EQ(mask_share(without / "mask"), 0.0) << world;
  }
  std::vector<double> none_rmse;
  std::map<int, std::map<std::string, double>> rmse_by_world;
  for (const nlohmann::json& e : entries) {
    const int seed = e.at("seed").get<int>();
    EXPECT_TRUE(seed == 3 || seed == 4) << e;
    const std::string world = "walking_static_seed" + std::to_string(seed);
    // Each entry's ATE is its own run's, as `vkslam eval` finds it against its world's truth
    // (from the trajectory as written, to the file's digits).
    const CommandResult eval = run_vkslam(
        {"eval", "--gt", (out / "sequences" / world / "groundtruth.txt").string(), "--est",
         (out / "runs" / world / e.at("method").get<std::string>() / "trajectory.txt").string(),
         "--json"});
    ASSERT_EQ(eval.exit_code, 0) << eval.err;
    EXPECT_NEAR(nlohmann::json::parse(eval.out).at("ate").at("rmse").get<double>(),
                e.at("ate").at("rmse").get<double>(), 1e-8)
        << e;
    if (e.at("method") == "none") {
      none_rmse.push_back(e.at("ate").at("rmse").get<double>());
    }
    rmse_by_world[seed][e.at("method").get<std::string>()] = e.at("ate").at("rmse").get<double>();
    expect_people_shares_of_the_run(
        out / "runs" / world / e.at("method").get<std::string>() / "timings.csv", e.at("people"));
  }
  ASSERT_EQ(none_rmse.size(), 2u);
  // The median of two worlds is their mean.
  char cell[64];
  std::snprintf(cell, sizeof(cell), "| walking_static | %.4f |", (none_rmse[0] + none_rmse[1]) / 2);
  std::ifstream md(out / "tables.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr(cell));
  EXPECT_THAT(text, HasSubstr("## ATE RMSE per world"));
  for (auto& [seed, rmse] : rmse_by_world) {
    std::snprintf(cell, sizeof(cell), "| %.4f | - | %.4f |", rmse["none"] / rmse["oracle"],
                  rmse["none"] / rmse["empty"]);
    EXPECT_THAT(text, HasSubstr("| walking_static | " + std::to_string(seed) + " |"));
    EXPECT_THAT(text, HasSubstr(cell)) << "seed " << seed;
  }
  EXPECT_TRUE(fs::is_regular_file(out / "ate_rmse.png"));
}

// A table takes half an hour: each step says which of how many it is and the time left.
TEST(DsslamCli, TablesSayWhichStepOfHowManyAndTheTimeLeft) {
  const TempDir dir;
  const CommandResult r = small_tables(
      dir / "tables", {"--sequences", "walking_static", "--methods", "none,empty", "--seeds", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("dsslam-tables: rendering 1 of 2: walking_static\n"));
  EXPECT_THAT(r.err, HasSubstr("dsslam-tables: rendering 2 of 2: walking_static without its "
                               "people ("));
  EXPECT_THAT(r.err, HasSubstr("dsslam-tables: run 1 of 2: walking_static, none\n"));
  EXPECT_THAT(r.err, testing::ContainsRegex(
                         "dsslam-tables: run 2 of 2: walking_static, empty \\([0-9]+ s in, "
                         "about [0-9]+ s left\\)"));
}

// Without their people walking_static and sitting_static are one world: the table renders and
// runs it once, and the second links to the first.
TEST(DsslamCli, TheStaticSequencesShareTheirEmptyWorld) {
  const TempDir dir;
  const fs::path out = dir / "tables";
  const CommandResult r =
      small_tables(out, {"--sequences", "walking_static,sitting_static", "--methods", "none,empty",
                         "--seed", "2", "--seeds", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, testing::ContainsRegex("dsslam-tables: rendering 3 of 3: sitting_static \\("));
  EXPECT_THAT(r.err, testing::Not(HasSubstr("sitting_static without its people")));
  EXPECT_THAT(r.err, testing::ContainsRegex("dsslam-tables: run 3 of 3: sitting_static, none \\("));
  EXPECT_THAT(r.err, testing::Not(HasSubstr("sitting_static, empty")));
  EXPECT_EQ(fs::read_symlink(out / "sequences" / "sitting_static_empty"), "walking_static_empty");
  EXPECT_EQ(fs::read_symlink(out / "runs" / "sitting_static" / "empty"),
            fs::path("..") / "walking_static" / "empty");
  EXPECT_FALSE(slurp(out / "runs" / "sitting_static" / "empty" / "trajectory.txt").empty());
  // The claim the link rests on: sitting_static rendered with no one in it, as `vkslam synth`
  // renders it, is walking_static's empty world to the byte.
  const fs::path sitting_empty = dir / "sitting_empty";
  std::vector<std::string> render{"synth", "--out", sitting_empty.string(), "--quiet"};
  render.insert(render.end(),
                {"--frames", "10", "--width", "160", "--height", "120", "--seed", "2"});
  render.insert(render.end(),
                {"--people", "0", "--motion", "static", "--people-action", "sitting"});
  render.insert(render.end(), {"--clothes", "patterned", "--walls", "plain"});
  const CommandResult synth = run_vkslam(render);
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  const fs::path linked = out / "sequences" / "walking_static_empty";
  std::size_t compared = 0;
  for (const auto& file : fs::recursive_directory_iterator(sitting_empty)) {
    if (file.is_regular_file()) {
      const fs::path relative = fs::relative(file.path(), sitting_empty);
      EXPECT_EQ(slurp(file.path()), slurp(linked / relative)) << relative;
      ++compared;
    }
  }
  EXPECT_GT(compared, 40u);
  const nlohmann::json entries = nlohmann::json::parse(slurp(out / "tables.json"));
  ASSERT_EQ(entries.size(), 4u) << entries;
  std::map<std::string, nlohmann::json> empty_ate;
  for (const nlohmann::json& e : entries) {
    if (e.at("method") == "empty") {
      empty_ate[e.at("sequence").get<std::string>()] = e.at("ate");
    }
  }
  ASSERT_EQ(empty_ate.size(), 2u) << entries;
  EXPECT_EQ(empty_ate["sitting_static"], empty_ate["walking_static"]);
}

TEST(DsslamCli, BadInputIsOneLineAndWritesNothing) {
  const TempDir dir;
  const fs::path seq = synth(dir, 3);
  const fs::path out = dir / "out";
  expect_one_line_error(run_vkslam({"dsslam", "--dataset", (dir / "no-such-dataset").string(),
                                    "--out", out.string()}),
                        "no-such-dataset");
  expect_one_line_error(run_vkslam({"dsslam", "--dataset", seq.string(), "--out", out.string(),
                                    "--precision", "fp16"}),
                        "--precision");
  expect_one_line_error(run_vkslam({"dsslam", "--dataset", seq.string(), "--out", out.string(),
                                    "--segmentation", (dir / "missing.onnx").string()}),
                        "missing.onnx");
  // The person network without its card has two class channels and no word on which is the
  // person's.
  const fs::path uncarded = dir / "classes.onnx";
  fs::copy_file(fs::path(VKSLAM_SOURCE_DIR) / "models/person/person_net.onnx", uncarded);
  expect_one_line_error(run_vkslam({"dsslam", "--dataset", seq.string(), "--out", out.string(),
                                    "--segmentation", uncarded.string()}),
                        "classes.onnx: the model has no person output");
  expect_one_line_error(run_vkslam({"dsslam", "--dataset", seq.string(), "--out", out.string(),
                                    "--max-depth", "0.05"}),
                        "--max-depth");
  expect_one_line_error(run_vkslam({"dsslam", "--dataset", seq.string(), "--out", out.string(),
                                    "--moving-baseline", "0"}),
                        "--moving-baseline");
  expect_one_line_error(
      run_vkslam({"dsslam", "--dataset", seq.string(), "--out", out.string(), "--flow", "fpga"}),
      "--flow");
  expect_one_line_error(
      run_vkslam({"dsslam-tables", "--out", out.string(), "--sequences", "walking_sideways"}),
      "walking_sideways");
  expect_one_line_error(
      run_vkslam({"dsslam-tables", "--out", out.string(), "--methods", "none,empty,none"}),
      "--methods none: named twice");
  expect_one_line_error(
      run_vkslam({"dsslam-tables", "--out", out.string(), "--moving-baseline", "0"}),
      "--moving-baseline");
  // A dataset without its mask/ folder cannot give oracle masks.
  fs::remove_all(seq / "mask");
  fs::remove(seq / "mask.txt");
  expect_one_line_error(run_vkslam({"dsslam", "--dataset", seq.string(), "--out", out.string()}),
                        "mask");
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_THAT(entry.path().filename().string(), testing::Not(HasSubstr("out"))) << entry.path();
  }
}

}  // namespace
}  // namespace vkslam::test
