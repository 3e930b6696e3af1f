// vkslam::DynamicFilter through libvkslam against eq. 4-6 computed here in double precision on
// random person maps and depths (float metres and uint16 raw units, equal and different map
// sizes), and its errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>
#include <vkslam/vkslam.hpp>

#include "api_support.hpp"

namespace {

using vkslam_api_test::error_of;
using vkslam_api_test::validated;

// maskI: the probabilities resampled bilinearly (half-pixel centres, clamped) above `threshold`.
cv::Mat expected_mask_i(const cv::Mat& probability, cv::Size out, double threshold) {
  cv::Mat mask(out, CV_64F);
  const double sx = double(probability.cols) / out.width,
               sy = double(probability.rows) / out.height;
  const auto at = [&](int x, int y) {
    return double(probability.at<float>(std::clamp(y, 0, probability.rows - 1),
                                        std::clamp(x, 0, probability.cols - 1)));
  };
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const double u = std::max((x + 0.5) * sx - 0.5, 0.0), v = std::max((y + 0.5) * sy - 0.5, 0.0);
      const int qx = int(std::floor(u)), qy = int(std::floor(v));
      const double fx = u - qx, fy = v - qy;
      const double value = (at(qx, qy) * (1 - fx) + at(qx + 1, qy) * fx) * (1 - fy) +
                           (at(qx, qy + 1) * (1 - fx) + at(qx + 1, qy + 1) * fx) * fy;
      mask.at<double>(y, x) = value > threshold ? 1.0 : 0.0;
    }
  }
  return mask;
}

// Eq. 4 (the kw x kh mean, window clipped to the image) and eq. 5: maskg as 0/255, and 128
// where the mean ties with beta within float rounding (either answer is right there).
cv::Mat expected_mask_g(const cv::Mat& mask_i, int kw, int kh, double beta) {
  cv::Mat out(mask_i.size(), CV_8U);
  for (int y = 0; y < mask_i.rows; ++y) {
    for (int x = 0; x < mask_i.cols; ++x) {
      double sum = 0;
      int count = 0;
      for (int v = std::max(y - kh / 2, 0); v <= std::min(y - kh / 2 + kh - 1, mask_i.rows - 1);
           ++v) {
        for (int u = std::max(x - kw / 2, 0); u <= std::min(x - kw / 2 + kw - 1, mask_i.cols - 1);
             ++u) {
          sum += mask_i.at<double>(v, u);
          ++count;
        }
      }
      const double mean = sum / count;
      out.at<std::uint8_t>(y, x) = std::abs(mean - beta) < 1e-6 ? 128 : mean > beta ? 255 : 0;
    }
  }
  return out;
}

// Blobs of person probability on a noisy background, so that edges and thresholds are exercised.
cv::Mat random_probability(cv::Size size, std::mt19937& rng) {
  cv::Mat p(size, CV_32F);
  std::uniform_real_distribution<float> noise(0.0f, 0.45f);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      p.at<float>(y, x) = noise(rng);
  std::uniform_int_distribution<int> cx(0, size.width - 1), cy(0, size.height - 1);
  for (int k = 0; k < 3; ++k) {
    const int x0 = cx(rng), y0 = cy(rng);
    const int r = 3 + k * 2;
    for (int y = std::max(0, y0 - r); y < std::min(size.height, y0 + r); ++y)
      for (int x = std::max(0, x0 - r); x < std::min(size.width, x0 + r); ++x)
        p.at<float>(y, x) = 0.5f + noise(rng);
  }
  return p;
}

void expect_filtered(const vkslam::FilteredDepth& out, const cv::Mat& depth_m,
                     const cv::Mat& mask_g) {
  ASSERT_EQ(out.depth_m.type(), CV_32FC1);
  ASSERT_EQ(out.expanded_mask.type(), CV_8UC1);
  ASSERT_EQ(out.depth_m.size(), depth_m.size());
  const cv::Mat decided = mask_g != 128;
  EXPECT_EQ(cv::countNonZero((out.expanded_mask != mask_g) & decided), 0);
  EXPECT_EQ(cv::countNonZero((out.expanded_mask != 0) & (out.expanded_mask != 255)), 0);
  ASSERT_GT(cv::countNonZero(mask_g == 255), 0);
  ASSERT_GT(cv::countNonZero(mask_g == 0), 0);
  for (int y = 0; y < depth_m.rows; ++y) {
    for (int x = 0; x < depth_m.cols; ++x) {
      const double expected =
          out.expanded_mask.at<std::uint8_t>(y, x) ? 0.0 : depth_m.at<float>(y, x);
      ASSERT_NEAR(out.depth_m.at<float>(y, x), expected, 1e-6) << x << "," << y;
    }
  }
}

TEST(DynamicFilterApi, FloatProbabilitiesAndMetresMatchEquations4To6) {
  vkslam::Context context(validated());
  std::mt19937 rng(11);
  const cv::Size size(64, 48);
  vkslam::DynamicFilterParams params;
  params.kernel_width = 9;
  params.kernel_height = 5;
  params.beta = 0.2f;
  vkslam::DynamicFilter filter(context, 64, 48, 64, 48, params);
  for (int run = 0; run < 2; ++run) {
    const cv::Mat probability = random_probability(size, rng);
    cv::Mat depth(size, CV_32F);
    cv::randu(depth, 0.3, 5.0);
    const cv::Mat mask_g =
        expected_mask_g(expected_mask_i(probability, size, 0.5), 9, 5, params.beta);
    expect_filtered(filter.apply(probability, depth), depth, mask_g);
  }
  EXPECT_EQ(filter.graph().nodes.size(), 4u);
  EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(DynamicFilterApi, Uint8MaskAtAnotherSizeAndRawDepthMatchEquations4To6) {
  vkslam::Context context(validated());
  std::mt19937 rng(12);
  vkslam::DynamicFilterParams params;
  params.kernel_width = 7;
  params.kernel_height = 7;
  params.depth_units_per_metre = 5000;
  vkslam::DynamicFilter filter(context, 40, 30, 80, 60, params);
  const cv::Mat probability = random_probability({40, 30}, rng);
  const cv::Mat mask = (probability > 0.5f) & 255;
  cv::Mat raw(60, 80, CV_16U);
  cv::randu(raw, 0, 25000);
  raw(cv::Rect(0, 0, 10, 10)).setTo(0);
  cv::Mat depth_m;
  raw.convertTo(depth_m, CV_32F, 1.0 / 5000);
  cv::Mat mask01;
  cv::Mat(mask > 0).convertTo(mask01, CV_32F, 1.0 / 255);
  const cv::Mat mask_g = expected_mask_g(expected_mask_i(mask01, {80, 60}, 0.5), 7, 7, 0.1);
  expect_filtered(filter.apply(mask, raw), depth_m, mask_g);
  EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(DynamicFilterApi, BadInputIsAOneLineErrorNamingTheType) {
  vkslam::Context context(validated());
  vkslam::DynamicFilterParams bad;
  bad.beta = 1.5f;
  vkslam::DynamicFilterParams units;
  units.depth_units_per_metre = 0;
  vkslam::DynamicFilter filter(context, 8, 8, 16, 16);
  const cv::Mat person(8, 8, CV_32F, cv::Scalar(0)), depth(16, 16, CV_32F, cv::Scalar(1));
  // What each message must name; the beta and map-size checks are the pipeline's own, whose
  // messages come out under the front type's name too.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {error_of([&] { vkslam::DynamicFilter(context, 8, 8, 8, 8, bad); }), "beta"},
      {error_of([&] { vkslam::DynamicFilter(context, 0, 8, 8, 8); }), "person map size"},
      {error_of([&] { vkslam::DynamicFilter(context, 8, 8, 8, 8, units); }),
       "depth_units_per_metre"},
      {error_of([&] { filter.apply(person, cv::Mat(16, 16, CV_64F)); }), "64F"},
      {error_of([&] { filter.apply(cv::Mat(8, 8, CV_16U), depth); }), "16U"},
      {error_of([&] { filter.apply(person, cv::Mat(8, 8, CV_32F)); }), "depth"},
      {error_of([&] { filter.apply(cv::Mat(4, 4, CV_32F), depth); }), "person map"},
  };
  for (const auto& [message, names] : cases) {
    EXPECT_EQ(message.rfind("DynamicFilter: ", 0), 0u) << message;
    EXPECT_NE(message.find(names), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_EQ(context.validation_messages(), 0u);
}

}  // namespace
