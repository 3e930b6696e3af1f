// The DS-SLAM table's bar chart: bar heights on the log scale of the decades around the data.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "slam/dsslam/dsslam_tables.hpp"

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
  std::mt19937 rng(std::random_device{}());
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

}  // namespace
}  // namespace vkslam
