// `vkslam fastslam` and `vkslam fastslam-table` run as a user would: the outputs, --bench's last
// line, and bad input as one line with exit code 2 and nothing written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using testing::StartsWith;

TEST(FastSlamCli, WritesTrajectoryMapTimingsAndPlot) {
  TempDir dir;
  const CommandResult r = run_vkslam({"fastslam", "--mode", "measurements", "--particles", "32",
                                      "--steps", "30", "--out", (dir / "out").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("RMSE"));
  EXPECT_THAT(r.err, testing::Not(HasSubstr(kValidation)));
  const auto trajectory = non_empty_lines(slurp(dir / "out" / "trajectory.txt"));
  const auto truth = non_empty_lines(slurp(dir / "out" / "groundtruth.txt"));
  EXPECT_EQ(trajectory.size(), 32u);  // a header and 31 poses
  EXPECT_EQ(truth.size(), 32u);
  EXPECT_THAT(slurp(dir / "out" / "map.ply"), StartsWith("ply\n"));
  const auto csv = non_empty_lines(slurp(dir / "out" / "timings.csv"));
  ASSERT_EQ(csv.size(), 31u);
  EXPECT_EQ(csv[0], "step,fb1_ms,fb2_ms,fb3_ms,fb4_ms,fb5_ms,fb6_ms,total_ms");
  EXPECT_GT(fs::file_size(dir / "out" / "plot.png"), 1000u);
  const auto summary = nlohmann::json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_EQ(summary["particles"], 32);
  EXPECT_LT(summary["rmse_fraction_of_distance"].get<double>(), 0.05);
}

TEST(FastSlamCli, BenchPrintsMedianLast) {
  const CommandResult r =
      run_vkslam({"fastslam", "--mode", "measurements", "--particles", "64", "--bench", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = non_empty_lines(r.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_THAT(lines.back(), StartsWith("median_ms="));
  EXPECT_GT(std::stod(lines.back().substr(10)), 0.0);
  EXPECT_THAT(r.out, HasSubstr("fb4_ms="));
}

TEST(FastSlamCli, BadInputIsOneLineAndExitTwo) {
  TempDir dir;
  expect_one_line_error(run_vkslam({"fastslam", "--particles", "8"}), "--out");
  expect_one_line_error(run_vkslam({"fastslam", "--particles", "0", "--out", (dir / "a").string()}),
                        "--particles");
  expect_one_line_error(run_vkslam({"fastslam", "--mode", "lidar", "--out", (dir / "a").string()}),
                        "--mode");
  expect_one_line_error(run_vkslam({"fastslam", "--world", (dir / "none.json").string(), "--out",
                                    (dir / "a").string()}),
                        "none.json");
  spit(dir / "bad.json", "{\"room\": [8]}");
  expect_one_line_error(run_vkslam({"fastslam", "--world", (dir / "bad.json").string(), "--out",
                                    (dir / "a").string()}),
                        "room");
  EXPECT_FALSE(fs::exists(dir / "a"));
  expect_one_line_error(
      run_vkslam({"fastslam-table", "--particles", "16,x", "--out", (dir / "t").string()}),
      "--particles");
  EXPECT_FALSE(fs::exists(dir / "t"));
}

TEST(FastSlamTableCli, WritesTableJsonAndPlot) {
  TempDir dir;
  const CommandResult r = run_vkslam({"fastslam-table", "--particles", "16,256", "--steps", "8",
                                      "--quiet", "--out", (dir / "t").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto table = nlohmann::json::parse(slurp(dir / "t" / "table.json"));
  ASSERT_EQ(table.size(), 2u);
  EXPECT_EQ(table[0]["particles"], 16);
  EXPECT_EQ(table[1]["particles"], 256);
  for (const auto& row : table) {
    double sum = 0;
    for (const char* k : {"fb1_ms", "fb2_ms", "fb3_ms", "fb4_ms", "fb5_ms", "fb6_ms"}) {
      ASSERT_TRUE(row.contains(k));
      sum += row[k].get<double>();
    }
    EXPECT_NEAR(row["total_ms"].get<double>(), sum, 1e-9);
    EXPECT_GT(row["fpga_model"]["total_ms"].get<double>(), 0);
  }
  EXPECT_DOUBLE_EQ(table[1]["seed_arria10_sx660"]["total_ms"].get<double>(), 4.95);  // Table V
  EXPECT_THAT(slurp(dir / "t" / "table.md"), HasSubstr("| 256 |"));
  EXPECT_GT(fs::file_size(dir / "t" / "plot.png"), 1000u);
}

}  // namespace
}  // namespace vkslam::test
