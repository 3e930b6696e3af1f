// `vkslam kfusion` run as a user would: its outputs and --json on a tiny synthetic sequence, and
// every bad input (dataset, options, --out, --poses) as one line, exit code 2, with an earlier
// result in --out left as it was.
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

// A TUM folder from `vkslam synth`: xyz motion, no people.
fs::path synth(const TempDir& dir, int width, int height, int frames) {
  const fs::path seq = dir / ("seq" + std::to_string(width));
  const CommandResult r =
      run_vkslam({"synth", "--out", seq.string(), "--frames", std::to_string(frames), "--width",
                  std::to_string(width), "--height", std::to_string(height), "--people", "0",
                  "--motion", "xyz", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return seq;
}

// A fast run: 32^3 voxels.
std::vector<std::string> kfusion_args(const fs::path& seq, const fs::path& out) {
  return {"kfusion",    "--dataset", seq.string(),          "--out",
          out.string(), "--quiet",   "--volume-resolution", "32"};
}

// A tiny sequence and a finished run of it in out/, whose files a failed run must leave alone.
struct EarlierResult {
  TempDir dir;
  fs::path seq;
  fs::path out;
  std::string trajectory;

  EarlierResult() {
    seq = synth(dir, 64, 48, 5);
    out = dir / "out";
    const CommandResult r = run_vkslam(kfusion_args(seq, out));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    trajectory = slurp(out / "trajectory.txt");
    EXPECT_FALSE(trajectory.empty());
  }

  void expect_unchanged() const {
    EXPECT_EQ(slurp(out / "trajectory.txt"), trajectory);
    EXPECT_TRUE(fs::exists(out / "volume.tsdf"));
    EXPECT_TRUE(fs::exists(out / "report.html"));
    for (const fs::directory_entry& e : fs::directory_iterator(dir.path())) {
      const std::string name = e.path().filename().string();
      EXPECT_TRUE(name == "out" || name.rfind("seq", 0) == 0 || name == "poses.txt")
          << "left behind: " << e.path();
    }
  }
};

TEST(KfusionCli, WritesItsOutputsAndJson) {
  const TempDir dir;
  const fs::path seq = synth(dir, 64, 48, 6);
  const fs::path out = dir / "out";
  std::vector<std::string> args = kfusion_args(seq, out);
  args.push_back("--json");
  const CommandResult r = run_vkslam(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, testing::Not(HasSubstr(kValidation)));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("frames"), 6);
  EXPECT_EQ(j.at("out"), out.string());
  EXPECT_TRUE(j.contains("ate")) << r.out;
  EXPECT_TRUE(j.at("median_kernel_ms").contains("integrate")) << r.out;
  EXPECT_GT(j.at("mesh_triangles").get<int>(), 0) << r.out;
  for (const char* file :
       {"trajectory.txt", "timings.csv", "volume.tsdf", "mesh.ply", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  }
  EXPECT_TRUE(fs::is_directory(out / "renders"));
  // One pose a frame (comment lines aside) and one timing row a frame.
  int poses = 0;
  for (const std::string& line : lines_of(slurp(out / "trajectory.txt"))) {
    poses += !line.empty() && line[0] != '#';
  }
  EXPECT_EQ(poses, 6);
  EXPECT_EQ(lines_of(slurp(out / "timings.csv")).size(), 7u);

  // Without --json: a summary on stdout naming the ATE.
  const CommandResult plain = run_vkslam(kfusion_args(seq, out));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_THAT(plain.out, HasSubstr("ATE RMSE"));
}

TEST(KfusionCli, MissingDatasetIsOneLine) {
  const TempDir dir;
  const CommandResult r = run_vkslam(kfusion_args(dir / "no-such-dataset", dir / "out"));
  expect_one_line_error(r, "no-such-dataset");
  EXPECT_FALSE(fs::exists(dir / "out"));

  const CommandResult no_dataset = run_vkslam({"kfusion", "--out", (dir / "out").string()});
  expect_one_line_error(no_dataset, "--dataset");
}

// Cuts the `n`th non-comment line of a list after its first field; returns its line number.
std::size_t truncate_line(const fs::path& list, int n) {
  std::vector<std::string> lines = lines_of(slurp(list));
  int data = 0;
  std::size_t cut = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!lines[i].empty() && lines[i][0] != '#' && ++data == n) {
      cut = i + 1;
      lines[i] = lines[i].substr(0, lines[i].find(' '));
    }
  }
  spit(list, join_lines(lines));
  return cut;
}

TEST(KfusionCli, CorruptDatasetIsOneLineAndKeepsTheEarlierResult) {
  const EarlierResult earlier;
  const std::string associations = slurp(earlier.seq / "associations.txt");
  ASSERT_FALSE(associations.empty());

  // The reader takes associations.txt where there is one: a truncated line there.
  const std::size_t line = truncate_line(earlier.seq / "associations.txt", 3);
  ASSERT_GT(line, 0u);
  const CommandResult r = run_vkslam(kfusion_args(earlier.seq, earlier.out));
  expect_one_line_error(r, "associations.txt:" + std::to_string(line));
  earlier.expect_unchanged();

  // Without associations.txt it reads rgb.txt and depth.txt: a truncated rgb.txt line.
  fs::remove(earlier.seq / "associations.txt");
  const std::string rgb_list = slurp(earlier.seq / "rgb.txt");
  const std::size_t rgb_line = truncate_line(earlier.seq / "rgb.txt", 3);
  ASSERT_GT(rgb_line, 0u);
  const CommandResult rgb = run_vkslam(kfusion_args(earlier.seq, earlier.out));
  expect_one_line_error(rgb, "rgb.txt:" + std::to_string(rgb_line));
  earlier.expect_unchanged();

  // A depth image that is not a PNG: named when its frame is read, mid-run.
  spit(earlier.seq / "rgb.txt", rgb_list);
  spit(earlier.seq / "associations.txt", associations);
  std::vector<fs::path> depths;
  for (const fs::directory_entry& e : fs::directory_iterator(earlier.seq / "depth")) {
    depths.push_back(e.path());
  }
  std::sort(depths.begin(), depths.end());
  ASSERT_EQ(depths.size(), 5u);
  spit(depths[3], "not a png");
  const CommandResult bad_png = run_vkslam(kfusion_args(earlier.seq, earlier.out));
  expect_one_line_error(bad_png, depths[3].filename().string());
  earlier.expect_unchanged();
}

// 640 is not a multiple of 3: the error names the option and the frame size.
TEST(KfusionCli, ComputeSizeRatioMustDivideTheFrames) {
  const TempDir dir;
  const fs::path seq = synth(dir, 640, 480, 1);
  std::vector<std::string> args = kfusion_args(seq, dir / "out");
  args.insert(args.end(), {"--compute-size-ratio", "3"});
  const CommandResult r = run_vkslam(args);
  expect_one_line_error(r, "--compute-size-ratio 3");
  EXPECT_THAT(r.err, HasSubstr("640x480"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(KfusionCli, BadOptionValuesAreOneLineNamingTheOption) {
  const EarlierResult earlier;
  struct Case {
    std::vector<std::string> option;
    std::string named;
  };
  const std::vector<Case> cases = {
      {{"--compute-size-ratio", "0"}, "--compute-size-ratio"},
      {{"--pyramid-levels", "10,x"}, "--pyramid-levels"},
      {{"--pyramid-levels", "10,-5,4"}, "--pyramid-levels"},
      {{"--init-pose", "1,2"}, "--init-pose"},
      {{"--init-pose", "0.5,y,0"}, "--init-pose"},
      {{"--camera", "500,500,320"}, "--camera"},
      {{"--volume-resolution", "8"}, "--volume-resolution"},
      {{"--volume-size", "abc"}, "--volume-size"},
      {{"--mu", "0"}, "--mu"},
      {{"--format", "kitti"}, "--format"},
      {{"--filter-dynamic", "blur"}, "--filter-dynamic"},
      {{"--integration-rate", "0"}, "--integration-rate"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.option[0] + " " + c.option[1]);
    std::vector<std::string> args = kfusion_args(earlier.seq, earlier.out);
    args.insert(args.end(), c.option.begin(), c.option.end());
    const CommandResult r = run_vkslam(args);
    expect_one_line_error(r, c.named);
  }
  earlier.expect_unchanged();
}

TEST(KfusionCli, UnwritableOutIsOneLine) {
  const EarlierResult earlier;
  const fs::path file = earlier.dir / "poses.txt";  // a plain file where a folder is needed
  spit(file, "# not a folder\n");
  const CommandResult under_file = run_vkslam(kfusion_args(earlier.seq, file / "out"));
  expect_one_line_error(under_file, (file / "out").string());
  const CommandResult is_file = run_vkslam(kfusion_args(earlier.seq, file));
  expect_one_line_error(is_file, file.string());
  EXPECT_EQ(slurp(file), "# not a folder\n");
  earlier.expect_unchanged();
}

TEST(KfusionCli, BadPosesFileIsOneLineAndKeepsTheEarlierResult) {
  const EarlierResult earlier;
  const fs::path poses = earlier.dir / "poses.txt";
  std::vector<std::string> lines = lines_of(slurp(earlier.seq / "groundtruth.txt"));
  int data = 0;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!lines[i].empty() && lines[i][0] != '#' && ++data == 2) {
      bad = i;
      lines[i] = lines[i].substr(0, lines[i].rfind(' '));  // 7 fields
    }
  }
  ASSERT_EQ(data, 5);
  spit(poses, join_lines(lines));
  std::vector<std::string> args = kfusion_args(earlier.seq, earlier.out);
  args.insert(args.end(), {"--poses", poses.string()});
  const CommandResult r = run_vkslam(args);
  expect_one_line_error(r, poses.string() + ":" + std::to_string(bad + 1));
  earlier.expect_unchanged();

  // Poses that stop after the second frame: the third frame, without one, is named.
  std::vector<std::string> short_lines;
  data = 0;
  for (const std::string& line : lines_of(slurp(earlier.seq / "groundtruth.txt"))) {
    const bool pose = !line.empty() && line[0] != '#';
    if (!pose || ++data <= 2) {
      short_lines.push_back(line);
    }
  }
  spit(poses, join_lines(short_lines));
  const CommandResult short_run = run_vkslam(args);
  expect_one_line_error(short_run, "frame 2");
  earlier.expect_unchanged();

  const CommandResult missing = run_vkslam(
      {"kfusion", "--dataset", earlier.seq.string(), "--out", earlier.out.string(), "--poses",
       (earlier.dir / "nowhere.txt").string(), "--quiet", "--volume-resolution", "32"});
  expect_one_line_error(missing, "nowhere.txt");
  earlier.expect_unchanged();
}

}  // namespace
}  // namespace vkslam::test
