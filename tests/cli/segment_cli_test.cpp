// `vkslam segment` run as a user would: the shipped person network on frames of the synthetic
// world against the world's own person masks, fp32 and int8, the per-layer timings, --bench, and
// every bad input as one line with exit code 2 that leaves an earlier result in place.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

// Three frames of two people walking, at a size the person network's 160x96 input divides.
const fs::path& sequence() {
  static const TempDir dir;
  static const fs::path seq = [] {
    fs::path p = dir / "seq";
    const CommandResult r =
        run_vkslam({"synth", "--out", p.string(), "--frames", "3", "--width", "320", "--height",
                    "240", "--people", "2", "--motion", "static", "--seed", "7", "--quiet"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return p;
  }();
  return seq;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  const double both = cv::countNonZero(a & b), either = cv::countNonZero(a | b);
  return either > 0 ? both / either : 1.0;
}

TEST(SegmentCli, PersonNetworkFindsThePeopleOfTheSyntheticWorld) {
  const TempDir out;
  const CommandResult r = run_vkslam({"segment", (sequence() / "rgb").string(), "--model",
                                      "builtin:person", "--out", (out / "seg").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, testing::Not(HasSubstr(kValidation)));
  EXPECT_THAT(r.out, HasSubstr("\"precision\": \"fp32\""));
  double person_pixels = 0;
  std::vector<double> ious;
  for (const auto& entry : fs::directory_iterator(sequence() / "rgb")) {
    const std::string name = entry.path().stem().string();
    const cv::Mat mask =
        cv::imread((out / "seg" / (name + ".mask.png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mask.empty()) << name;
    ASSERT_EQ(mask.type(), CV_8UC1);
    ASSERT_EQ(mask.size(), cv::Size(320, 240));
    EXPECT_EQ(cv::countNonZero((mask != 0) & (mask != 255)), 0) << "a person mask is 0 or 255";
    const cv::Mat overlay = cv::imread((out / "seg" / (name + ".overlay.png")).string());
    EXPECT_EQ(overlay.size(), cv::Size(320, 240));
    const cv::Mat truth =
        cv::imread((sequence() / "mask" / (name + ".png")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(truth.empty()) << name;
    person_pixels += cv::countNonZero(truth);
    ious.push_back(iou(mask > 0, truth > 0));
  }
  ASSERT_EQ(ious.size(), 3u);
  ASSERT_GT(person_pixels, 0) << "the people must be in view for the test to mean anything";
  double mean = 0;
  for (double v : ious) {
    mean += v / 3;
  }
  // The shipped model's held-out IoU is in models/person/training_log.txt; this only guards
  // against a broken import or preprocessing, which gives near 0.
  EXPECT_GT(mean, 0.4);
  const std::vector<std::string> timings = non_empty_lines(slurp(out / "seg" / "timings.csv"));
  ASSERT_GT(timings.size(), 10u);
  EXPECT_EQ(timings[0], "node,median_ms,total_ms,runs");
  EXPECT_THAT(timings[1], testing::EndsWith(",3"));
}

TEST(SegmentCli, Int8MasksAgreeWithFp32AndLabelsAreClassIndices) {
  const TempDir out;
  const fs::path image = *fs::directory_iterator(sequence() / "rgb");
  const CommandResult fp32 = run_vkslam({"segment", image.string(), "--model", "builtin:person",
                                         "--out", (out / "fp32").string(), "--labels", "--quiet"});
  ASSERT_EQ(fp32.exit_code, 0) << fp32.err;
  const CommandResult int8 =
      run_vkslam({"segment", image.string(), "--model", "builtin:person", "--precision", "int8",
                  "--calibration", (sequence() / "rgb").string(), "--out", (out / "int8").string(),
                  "--labels", "--quiet"});
  ASSERT_EQ(int8.exit_code, 0) << int8.err;
  const std::string name = image.stem().string() + ".mask.png";
  const cv::Mat a = cv::imread((out / "fp32" / name).string(), cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread((out / "int8" / name).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(a.size(), b.size());
  double max = 0;
  cv::minMaxLoc(a, nullptr, &max);
  EXPECT_EQ(max, 1.0) << "--labels writes the class index: 1 = person";
  const double agree = 1.0 - cv::countNonZero(a != b) / static_cast<double>(a.total());
  EXPECT_GT(agree, 0.95);
}

TEST(SegmentCli, BenchPrintsMedianMsLast) {
  const fs::path image = *fs::directory_iterator(sequence() / "rgb");
  const CommandResult r =
      run_vkslam({"segment", image.string(), "--model", "builtin:person", "--bench", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = non_empty_lines(r.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_THAT(lines.back(), testing::StartsWith("median_ms="));
}

// A model file without its card runs on guessed preprocessing; the user is told which card was
// looked for and what was guessed, and hears nothing once the card is there.
TEST(SegmentCli, AModelWithoutItsCardIsNamedWithTheDefaultsThatStandIn) {
  const TempDir dir;
  const fs::path image = *fs::directory_iterator(sequence() / "rgb");
  const fs::path shipped = fs::path(VKSLAM_SOURCE_DIR) / "models/person/person_net.onnx";
  const fs::path model = dir / "net.onnx";
  fs::copy_file(shipped, model);
  const std::vector<std::string> args = {"segment",      image.string(), "--model",
                                         model.string(), "--out",        (dir / "out").string()};

  const CommandResult bare = run_vkslam(args);
  ASSERT_EQ(bare.exit_code, 0) << bare.err;
  EXPECT_THAT(bare.err, HasSubstr("note: no model card " + (dir / "net.onnx.json").string()));
  EXPECT_THAT(bare.err, HasSubstr("mean 0, scale 1/255"));

  fs::path card = shipped;
  card += ".json";
  fs::copy_file(card, dir / "net.onnx.json");
  const CommandResult carded = run_vkslam(args);
  ASSERT_EQ(carded.exit_code, 0) << carded.err;
  EXPECT_THAT(carded.err, testing::Not(HasSubstr("model card")));
}

TEST(SegmentCli, BadInputsAreOneLineAndKeepEarlierResults) {
  const TempDir dir;
  const fs::path image = *fs::directory_iterator(sequence() / "rgb");
  const fs::path out = dir / "out";
  ASSERT_EQ(run_vkslam({"segment", image.string(), "--model", "builtin:person", "--out",
                        out.string(), "--quiet"})
                .exit_code,
            0);
  const std::string earlier = slurp(out / "timings.csv");
  ASSERT_FALSE(earlier.empty());

  spit(dir / "corrupt.onnx", "this is not a protobuf");
  spit(dir / "corrupt.tflite", "TFL3 but not really a flatbuffer");
  spit(dir / "model.pt", "a torch file");
  fs::create_directories(dir / "empty");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{image.string(), "--model", (dir / "missing.onnx").string()}, "missing.onnx"},
      {{image.string(), "--model", (dir / "corrupt.onnx").string()}, "corrupt.onnx"},
      {{image.string(), "--model", (dir / "corrupt.tflite").string()}, "corrupt.tflite"},
      {{image.string(), "--model", (dir / "model.pt").string()}, "model.pt"},
      {{image.string(), "--model", "builtin:nope"}, "builtin:nope"},
      {{(dir / "missing.png").string(), "--model", "builtin:person"}, "missing.png"},
      {{(dir / "empty").string(), "--model", "builtin:person"}, "empty"},
      {{image.string(), "--model", "builtin:person", "--precision", "int8", "--calibration",
        (dir / "empty").string()},
       "empty"},
      {{image.string(), "--model", "builtin:person", "--precision", "int4"}, "--precision"},
  };
  for (const auto& [args, what] : cases) {
    std::vector<std::string> full{"segment"};
    full.insert(full.end(), args.begin(), args.end());
    full.insert(full.end(), {"--out", out.string()});
    SCOPED_TRACE(what);
    expect_one_line_error(run_vkslam(full), what);
    EXPECT_EQ(slurp(out / "timings.csv"), earlier);
  }
}

}  // namespace
}  // namespace vkslam::test
