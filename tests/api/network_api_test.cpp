// vkslam::Network through libvkslam on the small ONNX graphs written at test time
// (tests/data/cnn/make_onnx_models.py): fp32 against OpenCV dnn reading the same files on fresh
// random inputs, fused against layer by layer, int8 against OpenCV's fp32, the seed's pipeline
// modes, and the one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/dnn.hpp>
#include <random>
#include <string>
#include <vector>
#include <vkslam/vkslam.hpp>

#include "api_support.hpp"

#include "support/onnx_models.hpp"
#include "support/random.hpp"

namespace {

namespace fs = std::filesystem;

using vkslam_api_test::error_of;
using vkslam_api_test::validated;

class NetworkApi : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    folder_ = vkslam::test::onnx_test_models(why);
    if (folder_.empty()) {
      GTEST_SKIP() << why;
    }
  }
  std::string model(const std::string& name) const { return (folder_ / (name + ".onnx")).string(); }
  vkslam::Context& context() {
    static vkslam::Context context(validated());
    return context;
  }
  fs::path folder_;
};

std::mt19937& rng() {
  static std::mt19937 generator(vkslam::test::fresh_seed());
  return generator;
}

std::vector<float> random_values(std::size_t n) {
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  std::vector<float> v(n);
  for (float& x : v) {
    x = value(rng());
  }
  return v;
}

std::vector<std::vector<float>> random_inputs(const vkslam::Network& net) {
  std::vector<std::vector<float>> inputs;
  for (const vkslam::TensorSpec& s : net.inputs()) {
    inputs.push_back(random_values(s.elements()));
  }
  return inputs;
}

// OpenCV dnn's outputs for `names` on the one-input model at `path`.
std::vector<cv::Mat> opencv_outputs(const std::string& path, const vkslam::TensorSpec& in,
                                    const std::vector<float>& input,
                                    const std::vector<std::string>& names) {
  cv::dnn::Net net = cv::dnn::readNetFromONNX(path);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  const int dims[] = {in.n, in.c, in.h, in.w};
  net.setInput(cv::Mat(4, dims, CV_32F, const_cast<float*>(input.data())));
  std::vector<cv::Mat> out;
  net.forward(out, std::vector<cv::String>(names.begin(), names.end()));
  return out;
}

std::vector<double> as_doubles(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  return std::vector<double>(d.ptr<double>(), d.ptr<double>() + d.total());
}

double largest_magnitude(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) {
    m = std::max(m, std::abs(x));
  }
  return m;
}

// Every element within `tolerance` of the reference's largest magnitude.
void expect_close(const std::vector<float>& got, const std::vector<double>& want, double tolerance,
                  const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  const double scale = largest_magnitude(want);
  ASSERT_GT(scale, 0.0) << what;
  int failures = 0;
  for (std::size_t i = 0; i < got.size() && failures < 5; ++i) {
    if (!(std::abs(double(got[i]) - want[i]) <= tolerance * scale)) {
      ++failures;
      ADD_FAILURE() << what << "[" << i << "]: vkslam " << got[i] << ", OpenCV " << want[i]
                    << " (scale " << scale << ")";
    }
  }
}

TEST_F(NetworkApi, Fp32MatchesOpenCvDnnAndBothSchedulesGiveTheSameBits) {
  for (const char* name : {"mobile_block", "classifier", "exporter_patterns", "segnet_block"}) {
    SCOPED_TRACE(name);
    vkslam::Network fused(context(), model(name));
    vkslam::NetworkParams params;
    params.schedule = vkslam::NetworkSchedule::LayerByLayer;
    vkslam::Network layers(context(), model(name), params);
    ASSERT_EQ(fused.inputs().size(), 1u);
    for (int trial = 0; trial < 2; ++trial) {  // a second input: nothing stale is returned
      const std::vector<std::vector<float>> inputs = random_inputs(fused);
      const std::vector<std::vector<float>> got = fused.run(inputs);
      ASSERT_EQ(got.size(), fused.outputs().size());
      const vkslam::TensorSpec& out = fused.outputs()[0];
      ASSERT_EQ(got[0].size(), out.elements());
      const std::vector<cv::Mat> want =
          opencv_outputs(model(name), fused.inputs()[0], inputs[0], {out.name});
      expect_close(got[0], as_doubles(want[0]), 1e-4, out.name);
      EXPECT_EQ(layers.run(inputs), got);
    }
    EXPECT_GT(fused.last_gpu_ms(), 0.0);
    EXPECT_FALSE(fused.graph().nodes.empty());
  }
}

TEST_F(NetworkApi, SegnetBlockShapesAndTheSeedsPipelineModes) {
  vkslam::Network fused(context(), model("segnet_block"));
  ASSERT_EQ(fused.inputs().size(), 1u);
  const vkslam::TensorSpec& in = fused.inputs()[0];
  EXPECT_EQ(in.name, "x");
  EXPECT_EQ(std::vector<int>({in.n, in.c, in.h, in.w}), std::vector<int>({1, 3, 12, 16}));
  // The script's graph: conv1, BN, 2x2 max pool, conv2, max unpool, conv3 (5 classes), argmax.
  ASSERT_EQ(fused.outputs().size(), 3u);
  EXPECT_EQ(fused.outputs()[0].name, "logits");
  EXPECT_EQ(fused.outputs()[0].c, 5);
  EXPECT_EQ(fused.outputs()[0].h, 12);
  EXPECT_EQ(fused.outputs()[1].name, "labels");
  EXPECT_EQ(fused.outputs()[1].c, 1);
  EXPECT_EQ(fused.outputs()[2].name, "indices");
  EXPECT_EQ(fused.outputs()[2].h, 6);
  EXPECT_EQ(fused.outputs()[2].w, 8);
  // conv1 takes the pool (01), conv2 the unpool (10), conv3 neither (00). As it runs: conv1 (BN
  // folded, ReLU fused), pool, conv2 (ReLU6 fused), unpool, conv3, argmax.
  EXPECT_EQ(fused.mode_sequence(), "01-10-00");
  EXPECT_EQ(fused.layer_count(), 6);
  vkslam::NetworkParams params;
  params.schedule = vkslam::NetworkSchedule::LayerByLayer;
  EXPECT_EQ(vkslam::Network(context(), model("segnet_block"), params).mode_sequence(), "00-00-00");
}

TEST_F(NetworkApi, Int8FollowsOpenCvFp32AndItsSchedulesAgree) {
  vkslam::Network fp32(context(), model("exporter_patterns"));
  vkslam::NetworkParams params;
  params.precision = vkslam::Precision::Int8;
  // The input run is one of the calibration inputs, so that no tensor of it saturates: the test
  // measures the roundings, not how well a few draws bound the range of another. Calibrated on
  // four other draws instead, a tensor of the fifth overflowed its range, and the error passed
  // 0.08, in 3 of 200 seeds; with the input among them, the largest error in 200 was 0.046.
  const std::vector<std::vector<float>> inputs = random_inputs(fp32);
  params.calibration_inputs.push_back(inputs);
  for (int i = 0; i < 3; ++i) {
    params.calibration_inputs.push_back(random_inputs(fp32));
  }
  vkslam::Network fused(context(), model("exporter_patterns"), params);
  params.schedule = vkslam::NetworkSchedule::LayerByLayer;
  vkslam::Network unfused(context(), model("exporter_patterns"), params);
  EXPECT_EQ(fused.precision(), vkslam::Precision::Int8);
  const std::vector<float> got = fused.run(inputs)[0];
  EXPECT_EQ(unfused.run(inputs)[0], got);
  const vkslam::TensorSpec& out = fp32.outputs()[0];
  const std::vector<double> want = as_doubles(
      opencv_outputs(model("exporter_patterns"), fp32.inputs()[0], inputs[0], {out.name})[0]);
  // Two convolutions, an average pool and their 8-bit weights and activations: each rounding
  // adds about 1% of its tensor's range, so a few percent in all. A wrong fraction length
  // anywhere would be off by a factor of 2.
  double error = 0, energy = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    error += (got[i] - want[i]) * (got[i] - want[i]);
    energy += want[i] * want[i];
  }
  EXPECT_LT(std::sqrt(error / energy), 0.08);
  expect_close(got, want, 0.1, out.name);
}

TEST_F(NetworkApi, BadInputsAndModelsAreOneLineErrors) {
  vkslam::Network net(context(), model("mobile_block"));
  const vkslam::TensorSpec& in = net.inputs()[0];
  const std::string wrong_count = error_of([&] { net.run({}); });
  EXPECT_NE(wrong_count.find("input has 0 tensors, the network takes 1"), std::string::npos)
      << wrong_count;
  const std::string wrong_size = error_of([&] { net.run({std::vector<float>(3)}); });
  EXPECT_NE(wrong_size.find("input '" + in.name + "' has 3 values, its shape 1x4x9x11 takes 396"),
            std::string::npos)
      << wrong_size;
  vkslam::NetworkParams int8;
  int8.precision = vkslam::Precision::Int8;
  const std::string no_calibration =
      error_of([&] { vkslam::Network(context(), model("mobile_block"), int8); });
  EXPECT_NE(no_calibration.find("int8 precision needs calibration inputs"), std::string::npos)
      << no_calibration;
  int8.calibration_inputs = {{std::vector<float>(5)}};
  const std::string bad_calibration =
      error_of([&] { vkslam::Network(context(), model("mobile_block"), int8); });
  EXPECT_NE(bad_calibration.find("calibration input 0 '" + in.name + "' has 5 values"),
            std::string::npos)
      << bad_calibration;
  const std::string missing = error_of([&] { vkslam::Network(context(), model("missing")); });
  EXPECT_NE(missing.find("missing.onnx: no such model file"), std::string::npos) << missing;
  const std::string unsupported =
      error_of([&] { vkslam::Network(context(), model("unsupported")); });
  EXPECT_NE(unsupported.find("unsupported.onnx"), std::string::npos) << unsupported;
  for (const std::string& message :
       {wrong_count, wrong_size, no_calibration, bad_calibration, missing, unsupported}) {
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

// The test graphs are for Network, but one of them shows what Segmenter says of a model it cannot
// take: three outputs where it needs one, in a message under its own name.
TEST_F(NetworkApi, SegmenterRefusesAModelOfThreeOutputsUnderItsOwnName) {
  const std::string message =
      error_of([&] { vkslam::Segmenter(context(), model("segnet_block")); });
  EXPECT_EQ(message.rfind("Segmenter: network", 0), 0u) << message;
  EXPECT_NE(message.find("one input and one"), std::string::npos) << message;
}

}  // namespace
