// `vkslam synth` run as a user would: bad input, the TUM RGB-D folder it writes, --json, --bench.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using testing::MatchesRegex;
using testing::Not;

int line_count(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// Exactly one line, ending in a newline.
void expect_one_line(const std::string& err) {
  EXPECT_EQ(line_count(err), 1) << err;
  EXPECT_TRUE(!err.empty() && err.back() == '\n') << err;
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The lines of a TUM list file that are not comments.
std::vector<std::string> data_lines(const fs::path& path) {
  std::istringstream in(slurp(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') {
      lines.push_back(line);
    }
  }
  return lines;
}

struct PngHeader {
  bool valid = false;
  std::uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;
};

// Reads the PNG signature and the IHDR chunk straight from the bytes (PNG spec, section 11.2.2).
PngHeader png_header(const fs::path& path) {
  const std::string b = slurp(path);
  PngHeader h;
  if (b.size() < 29 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || b.compare(12, 4, "IHDR") != 0) {
    return h;
  }
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t{static_cast<std::uint8_t>(b[at])} << 24) |
           (std::uint32_t{static_cast<std::uint8_t>(b[at + 1])} << 16) |
           (std::uint32_t{static_cast<std::uint8_t>(b[at + 2])} << 8) |
           std::uint32_t{static_cast<std::uint8_t>(b[at + 3])};
  };
  h.valid = true;
  h.width = be32(16);
  h.height = be32(20);
  h.bit_depth = static_cast<std::uint8_t>(b[24]);
  h.colour_type = static_cast<std::uint8_t>(b[25]);
  return h;
}

std::vector<std::string> small_run(const std::string& out) {
  return {"synth", "--out", out, "--frames", "3", "--width", "64", "--height", "48", "--quiet"};
}

TEST(SynthCli, MissingOutIsOneLineAndExitCode2) {
  const CommandResult r = run_vkslam({"synth", "--frames", "3", "--width", "64", "--height", "48"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("--out"));
  EXPECT_EQ(r.out, "");
}

TEST(SynthCli, BadOptionValuesAreOneLineNamingTheOption) {
  const TempDir dir;
  const std::string out = (dir / "seq").string();
  for (const std::vector<std::string>& option : {std::vector<std::string>{"--frames", "0"},
                                                 {"--frames", "abc"},
                                                 {"--frames", "-1"},
                                                 {"--width", "5"},
                                                 {"--height", "9000"},
                                                 {"--people", "99"},
                                                 {"--motion", "fly"},
                                                 {"--noise", "maybe"},
                                                 {"--speed", "0"},
                                                 {"--people-action", "dancing"},
                                                 {"--clothes", "tweed"},
                                                 {"--walls", "brick"},
                                                 {"--fps", "0"},
                                                 {"--bench", "0"}}) {
    SCOPED_TRACE(option[0] + " " + option[1]);
    std::vector<std::string> args = small_run(out);
    args.insert(args.end(), option.begin(), option.end());
    const CommandResult r = run_vkslam(args);
    EXPECT_EQ(r.exit_code, 2);
    expect_one_line(r.err);
    EXPECT_THAT(r.err, HasSubstr(option[0]));
    EXPECT_THAT(r.err, HasSubstr(option[1]));
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
  }
}

TEST(SynthCli, BadIntrinsicsMessagesAreShortAndClear) {
  // One clear line: it names the option and the value without a 300-digit upper bound.
  const TempDir dir;
  for (const char* option : {"--fx", "--fy", "--cx", "--cy"}) {
    SCOPED_TRACE(option);
    std::vector<std::string> args = small_run((dir / "seq").string());
    args.insert(args.end(), {option, "-1"});
    const CommandResult r = run_vkslam(args);
    EXPECT_EQ(r.exit_code, 2);
    expect_one_line(r.err);
    EXPECT_THAT(r.err, HasSubstr(option));
    EXPECT_LT(r.err.size(), 200u) << r.err;
    EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
  }
}

TEST(SynthCli, UnexpectedArgumentIsOneLine) {
  const TempDir dir;
  std::vector<std::string> args = small_run((dir / "seq").string());
  args.push_back("surplus");
  const CommandResult r = run_vkslam(args);
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("surplus"));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
}

TEST(SynthCli, UnwritableOutputIsOneLineAndExitCode2) {
  const std::string proc_out = "/proc/vkslam-test";
  CommandResult r = run_vkslam(small_run(proc_out));
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr(proc_out));
  EXPECT_FALSE(fs::exists(proc_out));

  const TempDir dir;
  std::ofstream(dir / "a-file") << "a regular file";
  const std::string under_file = (dir / "a-file" / "seq").string();
  r = run_vkslam(small_run(under_file));
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr(under_file));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"a-file"});
  EXPECT_EQ(slurp(dir / "a-file"), "a regular file");
}

TEST(SynthCli, OutputThatIsAFileIsOneLineAndTheFileSurvives) {
  const TempDir dir;
  const fs::path file = dir / "seq";
  std::ofstream(file) << "keep me";
  const CommandResult r = run_vkslam(small_run(file.string()));
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr(file.string()));
  EXPECT_EQ(slurp(file), "keep me");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"seq"});
}

TEST(SynthCli, WritesATumRgbdFolderAndNothingElse) {
  const TempDir dir;
  const fs::path out = dir / "seq";
  const CommandResult r = run_vkslam(small_run(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  EXPECT_EQ(r.err, "");  // --quiet: no progress
  // The parent folder holds the result and no temporary or backup sibling.
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"seq"});

  for (const char* list :
       {"rgb.txt", "depth.txt", "groundtruth.txt", "associations.txt", "intrinsics.txt"}) {
    EXPECT_TRUE(fs::is_regular_file(out / list)) << list;
  }
  for (const char* list : {"rgb.txt", "depth.txt", "groundtruth.txt", "associations.txt"}) {
    EXPECT_EQ(data_lines(out / list).size(), 3u) << list;
  }
  // Colour 8-bit RGB (colour type 2), depth 16-bit grey, masks 8-bit grey; all 64x48.
  const struct {
    const char* folder;
    int bit_depth;
    int colour_type;
  } images[] = {{"rgb", 8, 2}, {"depth", 16, 0}, {"mask", 8, 0}};
  for (const auto& image : images) {
    SCOPED_TRACE(image.folder);
    ASSERT_TRUE(fs::is_directory(out / image.folder));
    const std::vector<std::string> pngs = entries(out / image.folder);
    EXPECT_EQ(pngs.size(), 3u);
    for (const std::string& name : pngs) {
      EXPECT_EQ(fs::path(name).extension(), ".png") << name;
      const PngHeader h = png_header(out / image.folder / name);
      EXPECT_TRUE(h.valid) << name;
      EXPECT_EQ(h.width, 64u) << name;
      EXPECT_EQ(h.height, 48u) << name;
      EXPECT_EQ(h.bit_depth, image.bit_depth) << name;
      EXPECT_EQ(h.colour_type, image.colour_type) << name;
    }
  }
  // rgb.txt names exactly the files in rgb/, in time order.
  std::vector<std::string> listed;
  double previous = -1;
  for (const std::string& line : data_lines(out / "rgb.txt")) {
    std::istringstream fields(line);
    double timestamp = 0;
    std::string file;
    ASSERT_TRUE(fields >> timestamp >> file) << line;
    EXPECT_GT(timestamp, previous) << line;
    previous = timestamp;
    EXPECT_TRUE(fs::is_regular_file(out / file)) << line;
    listed.push_back(fs::path(file).filename().string());
  }
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(listed, entries(out / "rgb"));
  // Ground truth: timestamp, translation, a unit quaternion.
  for (const std::string& line : data_lines(out / "groundtruth.txt")) {
    std::istringstream fields(line);
    double t, tx, ty, tz, qx, qy, qz, qw;
    ASSERT_TRUE(fields >> t >> tx >> ty >> tz >> qx >> qy >> qz >> qw) << line;
    EXPECT_NEAR(qx * qx + qy * qy + qz * qz + qw * qw, 1.0, 1e-5) << line;
  }
  // ICL-NUIM's 640x480 camera scaled to 64x48: fx 481.2 / 10, fy 480 / 10, centre (w-1)/2.
  const std::vector<std::string> intrinsics = data_lines(out / "intrinsics.txt");
  ASSERT_EQ(intrinsics.size(), 1u);
  std::istringstream fields(intrinsics[0]);
  double fx, fy, cx, cy, width, height;
  ASSERT_TRUE(fields >> fx >> fy >> cx >> cy >> width >> height) << intrinsics[0];
  EXPECT_NEAR(fx, 48.12, 1e-9);
  EXPECT_NEAR(fy, 48.0, 1e-9);
  EXPECT_NEAR(cx, 31.5, 1e-9);
  EXPECT_NEAR(cy, 23.5, 1e-9);
  EXPECT_EQ(width, 64);
  EXPECT_EQ(height, 48);
}

TEST(SynthCli, FailedRerunKeepsTheEarlierResult) {
  const TempDir dir;
  const fs::path out = dir / "seq";
  CommandResult r = run_vkslam(small_run(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string rgb_before = slurp(out / "rgb.txt");
  const std::string gt_before = slurp(out / "groundtruth.txt");
  ASSERT_EQ(data_lines(out / "rgb.txt").size(), 3u);

  // A bad option value, then a failure after parsing (no such device).
  std::vector<std::string> bad = {"synth", "--out", out.string(), "--frames", "0", "--quiet"};
  r = run_vkslam(bad);
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  std::vector<std::string> other = {"synth", "--out", out.string(), "--frames", "2", "--quiet"};
  r = run_vkslam(other, {"VKSLAM_DEVICE=no-such-gpu"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);

  EXPECT_EQ(slurp(out / "rgb.txt"), rgb_before);
  EXPECT_EQ(slurp(out / "groundtruth.txt"), gt_before);
  EXPECT_EQ(entries(out / "rgb").size(), 3u);
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"seq"});
}

TEST(SynthCli, SuccessfulRerunReplacesTheWholeFolder) {
  const TempDir dir;
  const fs::path out = dir / "seq";
  CommandResult r = run_vkslam(small_run(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ofstream(out / "stale.txt") << "from an earlier run";
  r = run_vkslam({"synth", "--out", out.string(), "--frames", "2", "--width", "32", "--height",
                  "32", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_EQ(entries(out / "rgb").size(), 2u);
  EXPECT_EQ(data_lines(out / "rgb.txt").size(), 2u);
  EXPECT_EQ(png_header(out / "rgb" / entries(out / "rgb")[0]).width, 32u);
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"seq"});
}

TEST(SynthCli, JsonSummaryParses) {
  const TempDir dir;
  const fs::path out = dir / "seq";
  std::vector<std::string> args = small_run(out.string());
  args.push_back("--json");
  const CommandResult r = run_vkslam(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  nlohmann::json json;
  ASSERT_NO_THROW(json = nlohmann::json::parse(r.out)) << r.out;
  EXPECT_EQ(json.at("frames").get<int>(), 3);
  EXPECT_EQ(json.at("width").get<int>(), 64);
  EXPECT_EQ(json.at("height").get<int>(), 48);
  EXPECT_EQ(json.at("out").get<std::string>(), out.string());
  EXPECT_FALSE(json.at("device").get<std::string>().empty());
  EXPECT_GT(json.at("render_scene_ms").get<double>(), 0);
  EXPECT_EQ(json.at("clothes").get<std::string>(), "striped");
  EXPECT_EQ(json.at("walls").get<std::string>(), "patchwork");
  EXPECT_EQ(entries(out / "rgb").size(), 3u);
}

TEST(SynthCli, PlainWallsRenderAnotherRoom) {
  const TempDir dir;
  std::vector<std::string> args = small_run((dir / "plain").string());
  args.insert(args.end(), {"--walls", "plain", "--json"});
  const CommandResult plain = run_vkslam(args);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(nlohmann::json::parse(plain.out).at("walls").get<std::string>(), "plain");
  const CommandResult patchwork = run_vkslam(small_run((dir / "patchwork").string()));
  ASSERT_EQ(patchwork.exit_code, 0) << patchwork.err;
  const std::string name = entries(dir / "plain" / "rgb")[0];
  const cv::Mat a = cv::imread((dir / "plain" / "rgb" / name).string());
  const cv::Mat b = cv::imread((dir / "patchwork" / "rgb" / name).string());
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_GT(cv::norm(a, b, cv::NORM_L1), 0.0);
  // The depth is the same room's.
  const std::string depth = entries(dir / "plain" / "depth")[0];
  EXPECT_EQ(
      cv::norm(cv::imread((dir / "plain" / "depth" / depth).string(), cv::IMREAD_UNCHANGED),
               cv::imread((dir / "patchwork" / "depth" / depth).string(), cv::IMREAD_UNCHANGED),
               cv::NORM_INF),
      0.0);
}

TEST(SynthCli, JsonWithoutQuietPrintsOnlyJson) {
  // --json implies no progress, so stdout is one JSON document and stderr is empty.
  const TempDir dir;
  const CommandResult r = run_vkslam({"synth", "--out", (dir / "seq").string(), "--frames", "2",
                                      "--width", "32", "--height", "32", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(nlohmann::json::accept(r.out)) << r.out;
}

TEST(SynthCli, BenchPrintsTheMedianLast) {
  const TempDir dir;
  const fs::path out = dir / "unused";
  const CommandResult r = run_vkslam(
      {"synth", "--bench", "2", "--width", "64", "--height", "48", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  ASSERT_FALSE(r.out.empty());
  ASSERT_EQ(r.out.back(), '\n');
  const std::string body = r.out.substr(0, r.out.size() - 1);
  const std::size_t newline = body.rfind('\n');
  const std::string last = newline == std::string::npos ? body : body.substr(newline + 1);
  EXPECT_THAT(last, MatchesRegex("median_ms=[0-9]+(\\.[0-9]+)?")) << r.out;
  EXPECT_GT(std::stod(last.substr(std::string("median_ms=").size())), 0.0);
  // --bench renders in memory: no output folder.
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
}

TEST(SynthCli, BenchNeedsNoOut) {
  const CommandResult r = run_vkslam({"synth", "--bench", "1", "--width", "16", "--height", "16"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("median_ms="));
}

TEST(SynthCli, NoVulkanDriverIsOneLine) {
  const TempDir dir;
  const CommandResult r =
      run_vkslam(small_run((dir / "seq").string()),
                 {"VK_DRIVER_FILES=/nonexistent.json", "VK_ICD_FILENAMES=/nonexistent.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("no Vulkan device"));
  EXPECT_THAT(r.err, HasSubstr("mesa-vulkan-drivers"));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
}

TEST(SynthCli, NoVulkanDriverIsOneLineWithoutValidation) {
  const TempDir dir;
  const CommandResult r = run_vkslam(small_run((dir / "seq").string()),
                                     {"VKSLAM_VALIDATION=0", "VK_DRIVER_FILES=/nonexistent.json",
                                      "VK_ICD_FILENAMES=/nonexistent.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("no Vulkan device"));
  EXPECT_THAT(r.err, HasSubstr("mesa-vulkan-drivers"));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
}

TEST(SynthCli, UnknownDeviceSelectorIsOneLineNamingIt) {
  const TempDir dir;
  const CommandResult r =
      run_vkslam(small_run((dir / "seq").string()), {"VKSLAM_DEVICE=no-such-gpu"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("no-such-gpu"));
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
}

}  // namespace
}  // namespace vkslam::test
