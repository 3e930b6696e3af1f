// `vkslam demo` run as a user would: the report folder, and failures that leave nothing behind.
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
#include "util/html_report.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using testing::Not;

int line_count(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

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

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

bool is_png(const fs::path& path) {
  const std::string b = slurp(path);
  return b.size() > 24 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 &&
         b.compare(12, 4, "IHDR") == 0;
}

std::vector<std::string> small_demo(const std::string& out) {
  return {"demo", "--out", out, "--frames", "3", "--width", "64", "--height", "48"};
}

// The name of the device `vkslam devices --json` marks as chosen.
std::string chosen_device_name() {
  const CommandResult r = run_vkslam({"devices", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const nlohmann::json& d : nlohmann::json::parse(r.out)) {
    if (d.at("chosen").get<bool>()) {
      return d.at("name").get<std::string>();
    }
  }
  ADD_FAILURE() << "no chosen device in " << r.out;
  return "";
}

TEST(DemoCli, WritesTheReportFolder) {
  const TempDir dir;
  const fs::path out = dir / "report";
  const CommandResult r = run_vkslam(small_demo(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"report"});

  ASSERT_TRUE(fs::is_regular_file(out / "report.html"));
  const std::string html = slurp(out / "report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_THAT(html, HasSubstr("</html>"));
  EXPECT_GE(count(html, "<img"), 2u);  // the frames and the plan
  EXPECT_GE(count(html, "data:image/png;base64,"), 2u);
  // The images are embedded; nothing is fetched from elsewhere.
  EXPECT_THAT(html, Not(HasSubstr("src=\"http")));
  EXPECT_THAT(html, Not(HasSubstr("src=\"frames.png")));
  const std::string device = chosen_device_name();
  ASSERT_FALSE(device.empty());
  EXPECT_THAT(html, HasSubstr(util::html_escape(device)));

  EXPECT_TRUE(is_png(out / "frames.png"));
  EXPECT_TRUE(is_png(out / "plan.png"));
  ASSERT_TRUE(fs::is_regular_file(out / "synthetic" / "rgb.txt"));
  std::istringstream rgb(slurp(out / "synthetic" / "rgb.txt"));
  int frames = 0;
  for (std::string line; std::getline(rgb, line);) {
    frames += !line.empty() && line[0] != '#';
  }
  EXPECT_EQ(frames, 3);
  EXPECT_TRUE(fs::is_regular_file(out / "synthetic" / "depth.txt"));
  EXPECT_TRUE(fs::is_regular_file(out / "synthetic" / "groundtruth.txt"));
  // No temporary sibling of the sequence left inside the report folder.
  for (const std::string& name : entries(out)) {
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
    EXPECT_EQ(name.find(".old."), std::string::npos) << name;
  }
}

TEST(DemoCli, UnwritableOutIsOneLineAndExitCode2) {
  const std::string proc_out = "/proc/vkslam-demo-test";
  CommandResult r = run_vkslam(small_demo(proc_out));
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr(proc_out));
  EXPECT_FALSE(fs::exists(proc_out));

  const TempDir dir;
  std::ofstream(dir / "a-file") << "a regular file";
  const std::string under_file = (dir / "a-file" / "report").string();
  r = run_vkslam(small_demo(under_file));
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr(under_file));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"a-file"});
  EXPECT_EQ(slurp(dir / "a-file"), "a regular file");
}

TEST(DemoCli, FailedRerunKeepsTheEarlierReport) {
  const TempDir dir;
  const fs::path out = dir / "report";
  CommandResult r = run_vkslam(small_demo(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string before = slurp(out / "report.html");
  ASSERT_FALSE(before.empty());

  std::vector<std::string> bad = small_demo(out.string());
  bad.insert(bad.end(), {"--people", "99"});
  r = run_vkslam(bad);
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("--people"));

  r = run_vkslam(small_demo(out.string()), {"VKSLAM_DEVICE=no-such-gpu"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("no-such-gpu"));

  EXPECT_EQ(slurp(out / "report.html"), before);
  EXPECT_TRUE(fs::is_regular_file(out / "synthetic" / "rgb.txt"));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"report"});
}

TEST(DemoCli, BadOptionValuesAreOneLineNamingTheOption) {
  const TempDir dir;
  const std::string out = (dir / "report").string();
  for (const std::vector<std::string>& option :
       {std::vector<std::string>{"--frames", "0"}, {"--width", "5"}, {"--motion", "fly"}}) {
    SCOPED_TRACE(option[0] + " " + option[1]);
    std::vector<std::string> args = small_demo(out);
    args.insert(args.end(), option.begin(), option.end());
    const CommandResult r = run_vkslam(args);
    EXPECT_EQ(r.exit_code, 2);
    expect_one_line(r.err);
    EXPECT_THAT(r.err, HasSubstr(option[0]));
    EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
  }
}

TEST(DemoCli, NoVulkanDriverIsOneLine) {
  const TempDir dir;
  const CommandResult r =
      run_vkslam(small_demo((dir / "report").string()),
                 {"VK_DRIVER_FILES=/nonexistent.json", "VK_ICD_FILENAMES=/nonexistent.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("no Vulkan device"));
  EXPECT_THAT(r.err, HasSubstr("mesa-vulkan-drivers"));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
}

}  // namespace
}  // namespace vkslam::test
