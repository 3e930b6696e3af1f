// Captioned montages: each caption stays over its own picture.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "slam/viz/viz.hpp"

namespace vkslam {
namespace {

// The columns of the caption band (above the first row of pictures) that hold ink.
std::vector<bool> inked_columns(const cv::Mat& montage, int caption_rows) {
  std::vector<bool> inked(static_cast<std::size_t>(montage.cols), false);
  for (int y = 0; y < caption_rows; ++y) {
    for (int x = 0; x < montage.cols; ++x) {
      const cv::Vec3b& p = montage.at<cv::Vec3b>(y, x);
      if (p[0] < 200 || p[1] < 200 || p[2] < 200) {
        inked[static_cast<std::size_t>(x)] = true;
      }
    }
  }
  return inked;
}

TEST(Montage, ALongCaptionShrinksToItsPictureAndAShortOneKeepsItsSize) {
  const std::vector<cv::Mat> pictures(2, cv::Mat(120, 160, CV_8UC3, cv::Scalar(90, 90, 90)));
  const std::string long_caption = "frame 11: 468 kept, 245 removed, 65 moving points";
  const cv::Mat two_long = slam::viz::montage(pictures, {long_caption, long_caption}, 2);
  ASSERT_EQ(two_long.cols, 320);
  const int caption_rows = two_long.rows - pictures[0].rows;
  const std::vector<bool> inked = inked_columns(two_long, caption_rows);
  // The first caption's ink ends before the second picture begins, and leaves a gap there.
  for (int x = 160 - 4; x < 160 + 4; ++x) {
    EXPECT_FALSE(inked[static_cast<std::size_t>(x)]) << "column " << x;
  }
  int first_ink_width = 0;
  for (int x = 0; x < 160; ++x) {
    first_ink_width += inked[static_cast<std::size_t>(x)] ? 1 : 0;
  }
  EXPECT_GT(first_ink_width, 100) << "the caption shrank to almost nothing";

  // A short caption is drawn at the usual size: as wide as when it stands alone.
  const cv::Mat short_one = slam::viz::montage(pictures, {"frame 3", ""}, 2);
  const std::vector<bool> short_inked = inked_columns(short_one, caption_rows);
  int last = 0;
  for (int x = 0; x < 160; ++x) {
    if (short_inked[static_cast<std::size_t>(x)]) {
      last = x;
    }
  }
  int baseline = 0;
  const int expected =
      cv::getTextSize("frame 3", cv::FONT_HERSHEY_SIMPLEX, 0.55, 1, &baseline).width;
  EXPECT_NEAR(last - 6, expected, 3);
}

}  // namespace
}  // namespace vkslam
