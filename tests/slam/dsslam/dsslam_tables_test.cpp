// The DS-SLAM table's bar chart (bar heights on the log scale of the decades around the data)
// and its medians over several worlds, with the number of worlds that meet the target.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "slam/dsslam/dsslam_tables.hpp"
#include "support/random.hpp"

namespace vkslam {
namespace {

// Rows of the column at x that have exactly `color` (the bar, without its value label).
int rows_of(const cv::Mat& chart, int x, const cv::Vec3b& color) {
  int count = 0;
  for (int y = 0; y < chart.rows; ++y) {
    count += chart.at<cv::Vec3b>(y, x) == color;
  }
  return count;
}

TEST(DsslamTables, BarHeightsFollowTheLogOfTheirValuesOnTheDataDecades) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::uniform_real_distribution<double> exponent(-2.6, -1.4);  // 2.5 mm to 4 cm
  const double a = std::pow(10.0, exponent(rng)), b = std::pow(10.0, exponent(rng));
  SCOPED_TRACE("values " + std::to_string(a) + ", " + std::to_string(b));
  std::vector<slam::dsslam::TableEntry> entries(2);
  entries[0].sequence = entries[1].sequence = "walking_xyz";
  entries[0].method = "none";
  entries[1].method = "oracle";
  entries[0].ate.rmse_m = a;
  entries[1].ate.rmse_m = b;
  const cv::Mat chart = slam::dsslam::ate_bar_chart(entries);
  ASSERT_EQ(chart.type(), CV_8UC3);
  // The layout as ate_bar_chart draws it: plot from x = 70 to width - 20, y = 50 to height - 70,
  // one group of two bars; none's colour (BGR 60, 60, 220), oracle's (60, 170, 60).
  const int plot_height = chart.rows - 50 - 70;
  const double group = chart.cols - 90;
  const double bar = group * 0.8 / 2;
  const int x_none = 70 + static_cast<int>(group * 0.1 + bar / 2);
  const int x_oracle = 70 + static_cast<int>(group * 0.1 + bar * 1.5);
  const double lo = std::floor(std::log10(std::min(a, b)));
  const double hi = std::max(lo + 1, std::ceil(std::log10(std::max(a, b))));
  for (const auto& [x, value, color] : {std::tuple{x_none, a, cv::Vec3b(60, 60, 220)},
                                        std::tuple{x_oracle, b, cv::Vec3b(60, 170, 60)}}) {
    const double expected = (std::log10(value) - lo) / (hi - lo) * plot_height;
    EXPECT_NEAR(rows_of(chart, x, color), expected, 2.0) << "value " << value;
  }
}

slam::dsslam::TableEntry entry(const char* sequence, const char* method, std::uint32_t seed) {
  slam::dsslam::TableEntry e;
  e.sequence = sequence;
  e.method = method;
  e.seed = seed;
  return e;
}

std::string four_decimals(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4f", v);
  return text;
}

std::string one_decimal(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f", v);
  return text;
}

TEST(DsslamTables, OverSeveralWorldsEachStatisticIsTheMedianAndEachWorldIsListed) {
  const unsigned seed = vkslam::test::fresh_seed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> metres(0.001, 0.5), share(0.0, 1.0);
  std::uniform_int_distribution<std::uint32_t> frames_resting(0, 300);
  // Three worlds (seeds 4, 5, 6) of one sequence and two methods, in an order that is not sorted.
  std::vector<slam::dsslam::TableEntry> entries;
  std::vector<double> none_rmse, none_std, oracle_rmse, none_rpe_median;
  for (const std::uint32_t world : {5u, 4u, 6u}) {
    for (const char* method : {"none", "oracle"}) {
      slam::dsslam::TableEntry e = entry("walking_xyz", method, world);
      e.ate = {metres(rng), metres(rng), metres(rng), metres(rng), metres(rng), 300};
      e.rpe = {metres(rng), metres(rng), metres(rng), metres(rng), metres(rng), 299};
      // Filtering cuts the ATE 12-fold in world 5 and 3-fold in world 4; world 6 is left to chance.
      if (e.method == "oracle" && world != 6) {
        e.ate.rmse_m = entries.back().ate.rmse_m / (world == 5 ? 12.0 : 3.0);
      }
      if (e.method == "none") {
        e.keypoints_on_people = share(rng);
        e.inliers_on_people = share(rng);
        e.frames_resting_on_people = frames_resting(rng);
        none_rmse.push_back(e.ate.rmse_m);
        none_std.push_back(e.ate.std_m);
        none_rpe_median.push_back(e.rpe.median_m);
      } else {
        oracle_rmse.push_back(e.ate.rmse_m);
      }
      entries.push_back(e);
    }
  }
  const auto middle = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[1];
  };
  const auto medians = slam::dsslam::median_over_worlds(entries);
  ASSERT_EQ(medians.size(), 2u);
  EXPECT_EQ(medians[0].method, "none");
  EXPECT_EQ(medians[0].seed, 0u);
  EXPECT_EQ(medians[0].ate.rmse_m, middle(none_rmse));
  EXPECT_EQ(medians[0].ate.std_m, middle(none_std));
  EXPECT_EQ(medians[0].rpe.median_m, middle(none_rpe_median));
  EXPECT_EQ(medians[1].ate.rmse_m, middle(oracle_rmse));

  const std::string md = slam::dsslam::format_tables_markdown(entries);
  EXPECT_NE(md.find("median over 3 worlds (seeds 5, 4, 6)"), std::string::npos) << md;
  EXPECT_NE(md.find("| walking_xyz | " + four_decimals(middle(none_rmse)) + " |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| walking_xyz | " + four_decimals(middle(none_rmse) / middle(oracle_rmse))),
            std::string::npos)
      << md;
  const int at_ten = 1 + (entries[4].ate.rmse_m >= 10 * entries[5].ate.rmse_m);
  EXPECT_NE(md.find(" | 10x | " + std::to_string(at_ten) + " of 3 | - |\n"), std::string::npos)
      << md;
  for (std::size_t w = 0; w < 3; ++w) {
    const std::string row =
        "| walking_xyz | " + std::to_string(entries[2 * w].seed) + " | " +
        four_decimals(entries[2 * w].ate.rmse_m) + " | " +
        four_decimals(entries[2 * w + 1].ate.rmse_m) + " | " +
        four_decimals(entries[2 * w].ate.rmse_m / entries[2 * w + 1].ate.rmse_m) + " | - | " +
        one_decimal(100 * entries[2 * w].keypoints_on_people) + "% | " +
        one_decimal(100 * entries[2 * w].inliers_on_people) + "% | " +
        std::to_string(entries[2 * w].frames_resting_on_people) + " |\n";
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  }

  // One world: the entries as they are, and no per-world table.
  const std::vector<slam::dsslam::TableEntry> one(entries.begin(), entries.begin() + 2);
  EXPECT_EQ(slam::dsslam::median_over_worlds(one)[1].ate.rmse_m, one[1].ate.rmse_m);
  EXPECT_EQ(slam::dsslam::format_tables_markdown(one).find("per world"), std::string::npos);
  EXPECT_EQ(slam::dsslam::format_tables_markdown(one).find("worlds at target"), std::string::npos);
}

// "empty" (each world without its people) gives the ratio of how far the people drag the
// unfiltered run, and keeps its own colour in the chart whichever methods ran.
TEST(DsslamTables, TheEmptyWorldsRatioAndColour) {
  const unsigned seed = vkslam::test::fresh_seed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> metres(0.002, 0.4);
  std::vector<slam::dsslam::TableEntry> entries;
  std::vector<double> none, empty;
  for (const std::uint32_t world : {1u, 2u, 3u}) {
    for (const char* method : {"none", "empty"}) {
      slam::dsslam::TableEntry e = entry("walking_rpy", method, world);
      e.ate.rmse_m = metres(rng);
      (e.method == "none" ? none : empty).push_back(e.ate.rmse_m);
      entries.push_back(e);
    }
  }
  std::sort(none.begin(), none.end());
  std::sort(empty.begin(), empty.end());
  const std::string md = slam::dsslam::format_tables_markdown(entries);
  EXPECT_NE(
      md.find("| walking_rpy | - | - | - | " + four_decimals(none[1] / empty[1]) + " | 10x |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| none / empty |"), std::string::npos) << md;
  // The second bar of the group is empty's grey (BGR 150, 150, 150), not the second colour.
  const cv::Mat chart = slam::dsslam::ate_bar_chart(entries);
  const double group = chart.cols - 90;
  const int x_empty = 70 + static_cast<int>(group * 0.1 + group * 0.8 / 2 * 1.5);
  EXPECT_GT(rows_of(chart, x_empty, cv::Vec3b(150, 150, 150)), 0);
  EXPECT_EQ(rows_of(chart, x_empty, cv::Vec3b(60, 170, 60)), 0);
}

// Where the people sit, the target is not 10x but to make things at most 10% worse.
TEST(DsslamTables, SittingWorldsMeetTheirTargetWhenFilteringCostsAtMostTenPercent) {
  const unsigned seed = vkslam::test::fresh_seed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> metres(0.001, 0.5), cost(0.8, 1.4);
  // Filtering costs 5% in world 1 and 20% in world 2; world 3's cost is left to chance.
  std::vector<slam::dsslam::TableEntry> entries;
  double none3 = 0, fp32_3 = 0;
  for (const std::uint32_t world : {1u, 2u, 3u}) {
    const double none = metres(rng);
    const double fp32 = none * (world == 1 ? 1.05 : world == 2 ? 1.2 : cost(rng));
    if (world == 3) {
      none3 = none;
      fp32_3 = fp32;
    }
    for (const auto& [method, rmse] : {std::pair{"none", none}, std::pair{"fp32", fp32}}) {
      slam::dsslam::TableEntry e = entry("sitting_static", method, world);
      e.ate.rmse_m = rmse;
      entries.push_back(e);
    }
  }
  const int met = 1 + (fp32_3 <= 1.1 * none3);
  const std::string md = slam::dsslam::format_tables_markdown(entries);
  EXPECT_NE(md.find(" | at most 10% worse | - | " + std::to_string(met) + " of 3 |\n"),
            std::string::npos)
      << md;
}

}  // namespace
}  // namespace vkslam
