// vkslam::Segmenter through libvkslam: the shipped person network on frames of the synthetic
// world (`vkslam synth`) against the world's own person masks, fp32 and int8, and its errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>
#include <vkslam/vkslam.hpp>

#include "api_support.hpp"

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

using vkslam_api_test::error_of;
using vkslam_api_test::validated;

struct Frame {
  cv::Mat bgr, truth;
};

// Two frames of two people, 320x240, rendered by `vkslam synth` with their person masks.
const std::vector<Frame>& frames() {
  static const vkslam::test::TempDir dir;
  static const std::vector<Frame> all = [] {
    const fs::path seq = dir / "seq";
    const vkslam::test::CommandResult r = vkslam::test::run_vkslam(
        {"synth", "--out", seq.string(), "--frames", "2", "--width", "320", "--height", "240",
         "--people", "2", "--motion", "static", "--seed", "7", "--quiet"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::vector<Frame> out;
    for (const auto& entry : fs::directory_iterator(seq / "rgb")) {
      Frame f;
      f.bgr = cv::imread(entry.path().string(), cv::IMREAD_COLOR);
      f.truth = cv::imread((seq / "mask" / entry.path().filename()).string(), cv::IMREAD_GRAYSCALE);
      out.push_back(f);
    }
    return out;
  }();
  return all;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  const double both = cv::countNonZero(a & b), either = cv::countNonZero(a | b);
  return either > 0 ? both / either : 1.0;
}

void expect_people_found(vkslam::Segmenter& segmenter, double bound) {
  ASSERT_EQ(frames().size(), 2u);
  for (const Frame& f : frames()) {
    ASSERT_FALSE(f.bgr.empty());
    ASSERT_GT(cv::countNonZero(f.truth), 0) << "the people must be in view";
    const vkslam::Segmentation s = segmenter.segment(f.bgr);
    ASSERT_EQ(s.classes.type(), CV_8UC1);
    ASSERT_EQ(s.classes.size(), f.bgr.size());
    ASSERT_EQ(s.person_probability.type(), CV_32FC1);
    ASSERT_EQ(s.person_probability.size(), f.bgr.size());
    ASSERT_EQ(s.person_mask.type(), CV_8UC1);
    double lo = 0, hi = 0;
    cv::minMaxLoc(s.person_probability, &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0);
    EXPECT_EQ(cv::countNonZero(s.person_mask != ((s.person_probability > 0.5f) & 255)), 0);
    // Loose: the model's held-out IoU is in models/person/training_log.txt; a broken import,
    // preprocessing or channel order gives near 0.
    EXPECT_GT(iou(s.person_mask > 0, f.truth > 0), bound);
  }
}

TEST(SegmenterApi, PersonNetworkFindsTheSyntheticPeopleInFp32) {
  vkslam::Context context(validated());
  vkslam::Segmenter segmenter(context, "builtin:person");
  EXPECT_TRUE(segmenter.has_person());
  EXPECT_FALSE(segmenter.random_weights());
  EXPECT_EQ(segmenter.missing_card_notice(), "");
  EXPECT_EQ(segmenter.precision(), vkslam::SegmenterPrecision::Fp32);
  EXPECT_EQ(segmenter.input_width(), 160);
  EXPECT_EQ(segmenter.input_height(), 96);
  EXPECT_EQ(segmenter.labels(), (std::vector<std::string>{"background", "person"}));
  expect_people_found(segmenter, 0.4);
  EXPECT_GT(segmenter.graph().nodes.size(), 10u);
  EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(SegmenterApi, PersonNetworkFindsTheSyntheticPeopleInInt8) {
  vkslam::Context context(validated());
  vkslam::SegmenterParams params;
  params.precision = vkslam::SegmenterPrecision::Int8;
  for (const Frame& f : frames()) {
    params.calibration_images.push_back(f.bgr);
  }
  vkslam::Segmenter segmenter(context, "builtin:person", params);
  EXPECT_EQ(segmenter.precision(), vkslam::SegmenterPrecision::Int8);
  expect_people_found(segmenter, 0.3);
  EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(SegmenterApi, AModelFileWithoutItsCardSaysWhatStandsIn) {
  const vkslam::test::TempDir dir;
  const fs::path model = dir / "net.onnx";
  fs::copy_file(fs::path(VKSLAM_SOURCE_DIR) / "models/person/person_net.onnx", model);
  vkslam::Context context(validated());
  vkslam::Segmenter segmenter(context, model.string());
  EXPECT_FALSE(segmenter.has_person());  // two class channels, and no card to name the person's
  EXPECT_NE(segmenter.missing_card_notice().find("no model card " + model.string() + ".json"),
            std::string::npos)
      << segmenter.missing_card_notice();
  EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(SegmenterApi, BadInputIsAOneLineError) {
  vkslam::Context context(validated());
  EXPECT_NE(error_of([&] { vkslam::Segmenter(context, "builtin:nobody"); }).find("builtin:nobody"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              vkslam::Segmenter(context, "/no/such/model.onnx");
            }).find("/no/such/model.onnx"),
            std::string::npos);
  vkslam::SegmenterParams int8;
  int8.precision = vkslam::SegmenterPrecision::Int8;
  EXPECT_NE(error_of([&] {
              vkslam::Segmenter(context, "builtin:person", int8);
            }).find("calibration images"),
            std::string::npos);
  vkslam::Segmenter segmenter(context, "builtin:person");
  EXPECT_NE(
      error_of([&] { segmenter.segment(cv::Mat(10, 10, CV_32FC3, cv::Scalar(0))); }).find("32FC3"),
      std::string::npos);
  EXPECT_NE(error_of([&] { segmenter.segment(cv::Mat()); }).find("empty"), std::string::npos);
  EXPECT_EQ(context.validation_messages(), 0u);
}

}  // namespace
