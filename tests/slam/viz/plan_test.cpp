// The top-down plan's scale bar and legend.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "slam/viz/viz.hpp"
#include "support/random.hpp"

namespace vkslam {
namespace {

TEST(TopDownPlan, ScaleBarIsTheLongestOneTwoOrFiveStepWithinTwoFifthsOfThePlot) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::uniform_real_distribution<double> exponent(-1.3, 1.1);  // 5 cm to 12 m across
  for (int trial = 0; trial < 200; ++trial) {
    const double extent = std::pow(10.0, exponent(rng));
    const double room = 0.4 * extent;
    const double decade = std::pow(10.0, std::floor(std::log10(room)));
    double expected = decade;
    for (const double step : {2.0, 5.0}) {
      if (step * decade <= room) {
        expected = step * decade;
      }
    }
    const slam::viz::ScaleBar bar = slam::viz::scale_bar_for(extent);
    EXPECT_NEAR(bar.metres, expected, 1e-12 * expected) << "extent " << extent;
    const std::string label = bar.label;
    const bool in_cm = label.find(" cm") != std::string::npos;
    EXPECT_NEAR(std::stod(label) * (in_cm ? 0.01 : 1.0), bar.metres, 1e-12) << label;
  }
}

TEST(TopDownPlan, LegendAndScaleBarStayInsideThePicture) {
  // A path 60 cm across: 1200 px a metre at 800 px wide with 40 px margins; a 20 cm bar.
  slam::viz::Path path{"DS-SLAM odometry (aligned)", {{0.1, 0.1}, {0.5, 0.5}}, {200, 80, 20}, {}};
  const cv::Mat plan = slam::viz::top_down_plan({0, 0}, {0.6, 0.6}, {}, {path}, 800, "title");
  ASSERT_EQ(plan.cols, 800);
  const auto dark = [&](int y, int x) {
    const cv::Vec3b& p = plan.at<cv::Vec3b>(y, x);
    return p[0] < 100 && p[1] < 100 && p[2] < 100;
  };
  // The bar: the longest dark run on its row, 16 px above the bottom.
  int longest = 0;
  for (int x = 0, run = 0; x < plan.cols; ++x) {
    run = dark(plan.rows - 16, x) ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  EXPECT_NEAR(longest, 0.2 * 1200, 4);  // the 2 px line has round ends
  // The legend's name ends before the right edge: above the frame (y < 70), nothing drawn in the
  // last 8 columns, and its text reaches past the middle.
  int rightmost = -1;
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < plan.cols; ++x) {
      if (plan.at<cv::Vec3b>(y, x) != cv::Vec3b(255, 255, 255)) {
        rightmost = std::max(rightmost, x);
      }
    }
  }
  EXPECT_GT(rightmost, 600);
  EXPECT_LT(rightmost, plan.cols - 8);
}

}  // namespace
}  // namespace vkslam
