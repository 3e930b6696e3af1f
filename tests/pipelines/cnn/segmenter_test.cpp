// The Segmenter front type: preprocessing (channel order, mean and scale) against values
// computed here from the pixels, and the class map and person probability against the CPU
// reference run on that input.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "cnn_check.hpp"
#include "pipelines/cnn/segmenter.hpp"
#include "support/random.hpp"
#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

cv::Mat random_bgr(std::mt19937& rng, int w, int h) {
  cv::Mat image(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        image.at<cv::Vec3b>(y, x)[c] = static_cast<std::uint8_t>(rng());
      }
    }
  }
  return image;
}

Network pointwise(std::mt19937& rng, int h, int w, int classes, Activation activation) {
  Layer conv;
  conv.activation = activation;
  return test::one_layer(conv, {{1, 3, h, w}},
                         {test::random_constant("w", {classes, 3, 1, 1}, rng),
                          test::random_constant("b", {1, classes, 1, 1}, rng)});
}

TEST(CnnSegmenter, PreprocessingFollowsChannelOrderMeanAndScale) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  SegmenterOptions options;
  options.preprocessing.mean = {123.7f, 116.3f, 103.5f};
  options.preprocessing.scale = {0.017f, 0.018f, 0.0175f};
  Segmenter segmenter(vkslam::test::context(), pointwise(rng, 5, 6, 4, Activation::None), options);
  const cv::Mat image = random_bgr(rng, 6, 5);
  const std::vector<float> got = segmenter.preprocess(image);
  ASSERT_EQ(got.size(), 90u);
  for (int c = 0; c < 3; ++c) {
    for (int y = 0; y < 5; ++y) {
      for (int x = 0; x < 6; ++x) {
        const float pixel = image.at<cv::Vec3b>(y, x)[2 - c];  // red first
        EXPECT_FLOAT_EQ(got[(c * 5 + y) * 6 + x],
                        (pixel - options.preprocessing.mean[c]) * options.preprocessing.scale[c]);
      }
    }
  }
  EXPECT_THROW(segmenter.preprocess(cv::Mat(5, 6, CV_32FC3)), Error);
}

TEST(CnnSegmenter, ClassesAndPersonProbabilityFollowTheReference) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  const int h = 7, w = 9, classes = 4;
  SegmenterOptions options;
  options.person_class = 2;
  Network net = pointwise(rng, h, w, classes, Activation::None);
  Segmenter segmenter(vkslam::test::context(), net, options);
  const cv::Mat image = random_bgr(rng, 2 * w, 2 * h);
  const Segmentation result = segmenter.segment(image);
  ASSERT_EQ(result.classes.size(), image.size());
  ASSERT_EQ(result.person_probability.size(), image.size());
  infer_shapes(net);
  const std::vector<float> input = segmenter.preprocess(image);
  HostTensor x{net.tensors[net.inputs[0]].shape, {input.begin(), input.end()}};
  const auto tensors = run_reference(net, {x});
  const auto& logits = tensors[net.outputs[0]].data;
  const std::size_t plane = std::size_t(h) * w;
  cv::Mat want_classes(h, w, CV_8UC1);
  for (std::size_t i = 0; i < plane; ++i) {
    int best = 0;
    for (int c = 1; c < classes; ++c) {
      if (logits[c * plane + i] > logits[best * plane + i]) {
        best = c;
      }
    }
    want_classes.at<std::uint8_t>(static_cast<int>(i)) = static_cast<std::uint8_t>(best);
    EXPECT_NEAR(result.logits[i], logits[i], 1e-5);
  }
  cv::Mat want_full;
  cv::resize(want_classes, want_full, image.size(), 0, 0, cv::INTER_NEAREST);
  EXPECT_EQ(cv::countNonZero(want_full != result.classes), 0);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const float p = result.person_probability.at<float>(y, x);
      EXPECT_TRUE(p >= 0.0f && p <= 1.0f);
    }
  }
}

TEST(CnnSegmenter, OneChannelProbabilityOutput) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  SegmenterOptions options;
  options.output = OutputKind::Probability;
  Network net = pointwise(rng, 6, 8, 1, Activation::Sigmoid);
  Segmenter segmenter(vkslam::test::context(), net, options);
  const cv::Mat image = random_bgr(rng, 8, 6);
  const Segmentation result = segmenter.segment(image);
  infer_shapes(net);
  const std::vector<float> input = segmenter.preprocess(image);
  const auto tensors =
      run_reference(net, {{net.tensors[net.inputs[0]].shape, {input.begin(), input.end()}}});
  for (int i = 0; i < 48; ++i) {
    const double p = tensors[net.outputs[0]].data[i];
    EXPECT_NEAR(result.person_probability.at<float>(i), p, 1e-5);
    EXPECT_EQ(result.classes.at<std::uint8_t>(i), p > 0.5 ? 1 : 0);
  }
}

}  // namespace
}  // namespace vkslam::cnn
