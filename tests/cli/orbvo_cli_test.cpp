// `vkslam orbvo` run as a user would: its outputs and --json on a small synthetic sequence, and
// bad input (dataset, options, --out) as one line, exit code 2, with an earlier result in --out
// left as it was.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

// A TUM folder from `vkslam synth`: xyz motion, no people, 320x240.
fs::path synth(const TempDir& dir, int frames) {
  fs::path seq = dir / "seq";
  const CommandResult r =
      run_vkslam({"synth", "--out", seq.string(), "--frames", std::to_string(frames), "--width",
                  "320", "--height", "240", "--people", "0", "--motion", "xyz", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return seq;
}

std::vector<std::string> orbvo_args(const fs::path& seq, const fs::path& out) {
  return {"orbvo", "--dataset", seq.string(), "--out", out.string(), "--quiet"};
}

TEST(OrbvoCli, WritesItsOutputsAndJson) {
  const TempDir dir;
  const fs::path seq = synth(dir, 8);
  const fs::path out = dir / "out";
  std::vector<std::string> args = orbvo_args(seq, out);
  args.push_back("--json");
  const CommandResult r = run_vkslam(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, testing::Not(HasSubstr(kValidation)));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("frames"), 8);
  EXPECT_EQ(j.at("frontend"), "vulkan");
  EXPECT_TRUE(j.at("median_kernel_ms").contains("orb/rbrief")) << r.out;
  EXPECT_EQ(j.at("out"), out.string());
  EXPECT_EQ(j.at("lost"), 0) << r.out;
  ASSERT_TRUE(j.contains("ate")) << r.out;
  EXPECT_LT(j.at("ate").at("rmse").get<double>(), 0.02) << r.out;
  EXPECT_TRUE(j.at("median_ms").contains("extract")) << r.out;
  for (const char* file : {"trajectory.txt", "timings.csv", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  }
  int poses = 0;
  for (const std::string& line : lines_of(slurp(out / "trajectory.txt"))) {
    poses += !line.empty() && line[0] != '#';
  }
  EXPECT_EQ(poses, 8);
  EXPECT_EQ(lines_of(slurp(out / "timings.csv")).size(), 9u);
  EXPECT_THAT(slurp(out / "report.html"), HasSubstr("RANSAC inliers within each pair"));

  // Without --json: a summary on stdout naming the ATE; --frames limits the run.
  args = orbvo_args(seq, out);
  args.insert(args.end(), {"--frames", "5", "--nfeatures", "500", "--unweighted", "--depth-edge",
                           "0", "--metric-ransac", "--inlier-threshold", "0.025"});
  const CommandResult plain = run_vkslam(args);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_THAT(plain.out, HasSubstr("ATE RMSE"));
  EXPECT_THAT(slurp(out / "report.html"), HasSubstr("RANSAC inliers within 0.025 m"));
  EXPECT_THAT(plain.out, HasSubstr("5 frames"));
  EXPECT_EQ(lines_of(slurp(out / "timings.csv")).size(), 6u);
}

TEST(OrbvoCli, MissingDatasetIsOneLine) {
  const TempDir dir;
  const CommandResult r = run_vkslam(orbvo_args(dir / "no-such-dataset", dir / "out"));
  expect_one_line_error(r, "no-such-dataset");
  EXPECT_FALSE(fs::exists(dir / "out"));
  expect_one_line_error(run_vkslam({"orbvo", "--out", (dir / "out").string()}), "--dataset");
  expect_one_line_error(run_vkslam({"orbvo", "--dataset", (dir / "x").string()}), "--out");
}

TEST(OrbvoCli, BadOptionValuesAreOneLineAndKeepTheEarlierResult) {
  const TempDir dir;
  const fs::path seq = synth(dir, 3);
  const fs::path out = dir / "out";
  ASSERT_EQ(run_vkslam(orbvo_args(seq, out)).exit_code, 0);
  const std::string trajectory = slurp(out / "trajectory.txt");
  struct Case {
    std::vector<std::string> option;
    std::string named;
  };
  const std::vector<Case> cases = {
      {{"--frontend", "cuda"}, "--frontend"},
      {{"--nfeatures", "0"}, "--nfeatures"},
      {{"--nfeatures", "many"}, "--nfeatures"},
      {{"--scale-factor", "1"}, "--scale-factor"},
      {{"--ratio", "2"}, "--ratio"},
      {{"--inlier-threshold", "0"}, "--inlier-threshold"},
      {{"--min-inliers", "2"}, "--min-inliers"},
      {{"--format", "kitti"}, "--format"},
      {{"--camera", "500,500,320"}, "--camera"},
      {{"--camera", "500,x,320,240"}, "--camera"},
      {{"--min-depth", "3", "--max-depth", "2"}, "--max-depth"},
      {{"--depth-edge", "-1"}, "--depth-edge"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.option[0] + " " + c.option[1]);
    std::vector<std::string> args = orbvo_args(seq, out);
    args.insert(args.end(), c.option.begin(), c.option.end());
    expect_one_line_error(run_vkslam(args), c.named);
  }
  EXPECT_EQ(slurp(out / "trajectory.txt"), trajectory);

  // A plain file where the output folder should be.
  const fs::path file = dir / "file.txt";
  std::ofstream(file) << "# not a folder\n";
  expect_one_line_error(run_vkslam(orbvo_args(seq, file / "out")), (file / "out").string());
  EXPECT_EQ(slurp(file), "# not a folder\n");
}

}  // namespace
}  // namespace vkslam::test
