// The ONNX importer on small graphs written at test time with python3-onnx: the layers, weights
// and attributes it produces (weights checked against the values the script wrote, not through
// vkslam), its one-line errors on unsupported and corrupt files, and the GPU fp32 runtime on the
// imported graphs against OpenCV's dnn reading the same files.
#include <gtest/gtest.h>

#include <onnx/onnx_pb.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/dnn.hpp>
#include <random>

#include "import_fixtures.hpp"
#include "pipelines/cnn/onnx_import.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "pipelines/cnn/tflite_import.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

using test::count_layers;
using test::find_layer;

class OnnxImport : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    folder_ = test::onnx_test_models(why);
    if (folder_.empty())
      GTEST_SKIP() << why;
  }
  std::filesystem::path model(const std::string& name) const { return folder_ / (name + ".onnx"); }
  std::filesystem::path folder_;
};

const std::vector<float>& weight_of(const Network& net, const Layer& layer, std::size_t input) {
  const Tensor& t = net.tensors.at(layer.inputs.at(input));
  EXPECT_TRUE(t.constant) << layer.name << " input " << input;
  return t.data;
}

TEST_F(OnnxImport, SegnetBlockLayersWeightsAndAttributes) {
  const Network net = import_onnx(model("segnet_block"));
  auto w = test::onnx_test_weights(model("segnet_block"));
  ASSERT_EQ(net.layers.size(), 7u);
  const OpType expected[] = {OpType::Conv,      OpType::BatchNorm, OpType::MaxPool, OpType::Conv,
                             OpType::MaxUnpool, OpType::Conv,      OpType::ArgMax};
  for (std::size_t i = 0; i < 7; ++i)
    EXPECT_EQ(net.layers[i].type, expected[i]) << i;

  const Layer& conv1 = *find_layer(net, "conv1");
  EXPECT_EQ(conv1.kernel_h, 3);
  EXPECT_EQ(conv1.pad_top, 1);
  EXPECT_EQ(conv1.pad_right, 1);
  EXPECT_EQ(weight_of(net, conv1, 1), w["w1"]);
  EXPECT_EQ(weight_of(net, conv1, 2), w["b1"]);
  // The ReLU after the batch norm is fused into it; the fold into conv1 is the runtime's choice.
  const Layer& bn = *find_layer(net, "bn1");
  EXPECT_EQ(bn.activation, Activation::Relu);
  EXPECT_FLOAT_EQ(bn.epsilon, 1e-3f);
  EXPECT_EQ(weight_of(net, bn, 1), w["bn_scale"]);
  EXPECT_EQ(weight_of(net, bn, 2), w["bn_bias"]);
  EXPECT_EQ(weight_of(net, bn, 3), w["bn_mean"]);
  EXPECT_EQ(weight_of(net, bn, 4), w["bn_var"]);

  const Layer& pool = *find_layer(net, "pool1");
  ASSERT_EQ(pool.outputs.size(), 2u);
  EXPECT_EQ(pool.stride_w, 2);
  const Layer& conv2 = *find_layer(net, "conv2");
  EXPECT_EQ(conv2.groups, 2);
  EXPECT_EQ(conv2.activation, Activation::Relu6);  // Clip(0, 6)
  EXPECT_EQ(net.tensors[conv2.inputs[1]].shape, (Shape{8, 4, 3, 3}));
  const Layer& unpool = *find_layer(net, "unpool1");
  EXPECT_EQ(unpool.inputs[1], pool.outputs[1]);
  EXPECT_EQ(net.tensors[unpool.outputs[0]].shape, (Shape{1, 8, 12, 16}));

  ASSERT_EQ(net.outputs.size(), 3u);
  EXPECT_EQ(net.tensors[net.outputs[0]].shape, (Shape{1, 5, 12, 16}));
  EXPECT_EQ(net.tensors[net.outputs[1]].shape, (Shape{1, 1, 12, 16}));
  EXPECT_EQ(net.outputs[2], pool.outputs[1]);
}

TEST_F(OnnxImport, MobileBlockFusesHardSwishAndMapsResizeAndDeconvolution) {
  const Network net = import_onnx(model("mobile_block"));
  auto w = test::onnx_test_weights(model("mobile_block"));
  const Layer& dw = *find_layer(net, "depthwise");
  EXPECT_EQ(dw.groups, 4);
  EXPECT_EQ(dw.stride_h, 2);
  EXPECT_EQ(dw.activation, Activation::HardSwish);  // x * HardSigmoid(x), fused
  EXPECT_EQ(find_layer(net, "hswish"), nullptr);
  EXPECT_EQ(weight_of(net, dw, 1), w["dw"]);
  EXPECT_EQ(find_layer(net, "squeeze")->type, OpType::GlobalAveragePool);  // ReduceMean over H, W
  EXPECT_EQ(find_layer(net, "excite")->activation, Activation::Sigmoid);
  const Layer& scale = *find_layer(net, "scale");
  EXPECT_EQ(scale.type, OpType::Mul);
  EXPECT_EQ(net.tensors[scale.inputs[1]].shape,
            (Shape{1, 6, 1, 1}));  // the broadcast operand second
  EXPECT_FALSE(find_layer(net, "avg")->count_include_pad);

  const Layer& bilinear = *find_layer(net, "bilinear");
  EXPECT_EQ(bilinear.resize_mode, ResizeMode::Bilinear);
  EXPECT_EQ(bilinear.resize_coordinates, ResizeCoordinates::HalfPixel);
  EXPECT_EQ(net.tensors[bilinear.outputs[0]].shape, (Shape{1, 6, 10, 12}));
  const Layer& nearest = *find_layer(net, "nearest");
  EXPECT_EQ(nearest.resize_mode, ResizeMode::Nearest);
  EXPECT_EQ(nearest.resize_coordinates, ResizeCoordinates::Asymmetric);

  const Layer& deconv = *find_layer(net, "deconv");
  EXPECT_EQ(deconv.type, OpType::ConvTranspose);
  EXPECT_EQ(deconv.output_padding_h, 1);
  EXPECT_EQ(deconv.pad_left, 1);
  EXPECT_EQ(weight_of(net, deconv, 1), w["up_w"]);
  EXPECT_EQ(net.tensors[deconv.inputs[1]].shape, (Shape{6, 3, 3, 3}));
  const Layer& shift = *find_layer(net, "shift_add");
  EXPECT_EQ(shift.activation, Activation::HardSwish);
  EXPECT_EQ(weight_of(net, shift, 1), w["shift"]);
  EXPECT_EQ(net.tensors[net.outputs[0]].shape, (Shape{1, 15, 10, 12}));
}

TEST_F(OnnxImport, ClassifierTransposesMatMulAndTakesTheBias) {
  const Network net = import_onnx(model("classifier"));
  auto w = test::onnx_test_weights(model("classifier"));
  EXPECT_EQ(find_layer(net, "conv")->activation, Activation::Relu);
  EXPECT_EQ(count_layers(net, OpType::FullyConnected), 2);
  EXPECT_EQ(count_layers(net, OpType::Add), 0);  // the MatMul's bias moved into it
  EXPECT_EQ(count_layers(net, OpType::Activation), 0);
  const Layer& fc1 = *find_layer(net, "fc1");
  EXPECT_EQ(fc1.activation, Activation::Relu);
  EXPECT_EQ(weight_of(net, fc1, 1), w["fc1_w"]);  // transB: already [out, in]
  const Layer& fc2 = *find_layer(net, "fc2");
  const auto& w2 = weight_of(net, fc2, 1);  // [7, 10] from MatMul's [10, 7]
  for (int o = 0; o < 7; ++o)
    for (int i = 0; i < 10; ++i)
      EXPECT_EQ(w2[o * 10 + i], w["fc2_w"][i * 7 + o]);
  EXPECT_EQ(weight_of(net, fc2, 2), w["fc2_b"]);
  EXPECT_EQ(net.tensors[net.outputs[0]].shape, (Shape{1, 7, 1, 1}));
}

TEST_F(OnnxImport, GemmScalesClipInputsAndConstantSubDiv) {
  const Network net = import_onnx(model("scaled_gemm_and_clip"));
  auto w = test::onnx_test_weights(model("scaled_gemm_and_clip"));
  ASSERT_EQ(net.layers.size(), 3u);
  const Layer& sub = *find_layer(net, "sub");
  EXPECT_EQ(sub.type, OpType::Add);
  for (int c = 0; c < 2; ++c)
    EXPECT_EQ(weight_of(net, sub, 1)[c], -w["mean"][c]);
  const Layer& div = *find_layer(net, "div");
  EXPECT_EQ(div.type, OpType::Mul);
  EXPECT_EQ(weight_of(net, div, 1), (std::vector<float>{0.5f, 0.25f}));
  const Layer& fc = *find_layer(net, "fc");
  EXPECT_EQ(fc.activation, Activation::Relu6);  // Clip(g, 0, 6)
  const auto& wf = weight_of(net, fc, 1);
  const auto& bf = weight_of(net, fc, 2);
  for (std::size_t i = 0; i < wf.size(); ++i)
    EXPECT_FLOAT_EQ(wf[i], 0.5f * w["w"][i]);  // alpha
  for (std::size_t i = 0; i < bf.size(); ++i)
    EXPECT_FLOAT_EQ(bf[i], 2.0f * w["b"][i]);  // beta
}

TEST_F(OnnxImport, ExporterPatternsReluClipAndPadsFold) {
  const Network net = import_onnx(model("exporter_patterns"));
  ASSERT_EQ(net.layers.size(), 3u);
  const Layer& conv = *find_layer(net, "conv");
  EXPECT_EQ(conv.activation, Activation::Relu6);  // Relu then Clip(0, 6)
  const Layer& avg = *find_layer(net, "avg");
  EXPECT_TRUE(avg.count_include_pad);  // the Pad's zeros count
  EXPECT_EQ(avg.pad_top, 1);
  EXPECT_EQ(avg.pad_right, 1);
  const Layer& conv2 = *find_layer(net, "conv2");
  EXPECT_EQ(conv2.pad_top, 2);
  EXPECT_EQ(conv2.pad_left, 0);
  EXPECT_EQ(conv2.pad_bottom, 1);
  EXPECT_EQ(conv2.pad_right, 1);
  EXPECT_EQ(net.tensors[net.outputs[0]].shape, (Shape{1, 2, 6, 4}));
}

TEST_F(OnnxImport, UnsupportedOperatorNamesTheFileTheNodeAndTheOperator) {
  const std::string path = model("unsupported").string();
  try {
    import_onnx(path);
    FAIL() << "imported a LeakyRelu";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": node 'leaky_1': unsupported operator 'LeakyRelu'");
  }
}

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_F(OnnxImport, CorruptTruncatedOrMissingFilesGiveOneLine) {
  const std::string bytes = read_bytes(model("segnet_block"));
  const std::string source = "segnet_block.onnx";
  std::vector<std::string> bad = {"", std::string(200, '\xff'), "not a model at all"};
  for (std::size_t cut : {bytes.size() / 7, bytes.size() / 3, bytes.size() / 2, bytes.size() - 9})
    bad.push_back(bytes.substr(0, cut));
  for (const std::string& b : bad) {
    try {
      import_onnx_bytes(b, source);
      ADD_FAILURE() << "imported " << b.size() << " corrupt bytes";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(source + ": ", 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
  EXPECT_THROW(import_onnx(folder_ / "missing.onnx"), Error);
}

// vkslam's GPU fp32 output against OpenCV dnn's on the same file and input: every element within
// 1e-4 of the output's largest magnitude.
void expect_close(const std::vector<float>& got, const cv::Mat& want, const std::string& what) {
  ASSERT_EQ(static_cast<std::size_t>(want.total()), got.size()) << what;
  cv::Mat want_f;
  want.convertTo(want_f, CV_32F);
  const float* w = want_f.ptr<float>();
  double scale = 0;
  for (std::size_t i = 0; i < got.size(); ++i)
    scale = std::max(scale, std::abs(double(w[i])));
  int failures = 0;
  for (std::size_t i = 0; i < got.size() && failures < 5; ++i) {
    if (!(std::abs(double(got[i]) - w[i]) <= 1e-4 * scale)) {
      ++failures;
      ADD_FAILURE() << what << "[" << i << "]: vkslam " << got[i] << ", OpenCV " << w[i]
                    << " (scale " << scale << ")";
    }
  }
}

struct OpenCvRun {
  std::vector<cv::Mat> outputs;
};

OpenCvRun run_opencv(const std::filesystem::path& path, const Network& net,
                     const std::vector<float>& input, const std::vector<std::string>& names) {
  cv::dnn::Net cv_net = cv::dnn::readNetFromONNX(path.string());
  cv_net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  cv_net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  const Shape s = net.tensors[net.inputs[0]].shape;
  const int dims[] = {1, s.c, s.h, s.w};
  cv::Mat blob(4, dims, CV_32F, const_cast<float*>(input.data()));
  cv_net.setInput(blob);
  OpenCvRun run;
  cv_net.forward(run.outputs, std::vector<cv::String>(names.begin(), names.end()));
  return run;
}

std::vector<float> random_input(const Network& net, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(-1, 1);
  std::vector<float> v(static_cast<std::size_t>(net.tensors[net.inputs[0]].shape.elements()));
  for (float& x : v)
    x = value(rng);
  return v;
}

// Found by fuzz/onnx_fuzz.cpp: an initializer's dimensions whose product overflows int64 (signed
// overflow: undefined behaviour, which only a UBSan build reports, then a wrapped count); the count
// now saturates, and a constant of more than 2^31 elements is refused as such.
TEST(OnnxImportDims, InitializerDimensionsBeyondAnyProtobufGiveOneLine) {
  for (const std::vector<std::int64_t>& dims : std::vector<std::vector<std::int64_t>>{
           {1679587377584688000, 97}, {std::int64_t{1} << 62, 4, 4}, {65536, 65536}}) {
    onnx::ModelProto model;
    model.set_ir_version(7);
    model.add_opset_import()->set_version(13);
    onnx::GraphProto* graph = model.mutable_graph();
    onnx::NodeProto* relu = graph->add_node();
    relu->set_op_type("Relu");
    relu->add_input("x");
    relu->add_output("y");
    onnx::TensorProto* w = graph->add_initializer();
    w->set_name("w");
    w->set_data_type(onnx::TensorProto::FLOAT);
    for (std::int64_t d : dims)
      w->add_dims(d);
    w->add_float_data(1.0f);
    std::string bytes;
    ASSERT_TRUE(model.SerializeToString(&bytes));
    try {
      import_onnx_bytes(bytes, "dims.onnx");
      ADD_FAILURE() << "imported an initializer of " << dims.size() << " huge dimensions";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind("dims.onnx", 0), 0u) << message;
      EXPECT_NE(message.find("'w' has dimensions of more than 2^31 elements"), std::string::npos)
          << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
}

// The inputs with which fuzz/onnx_fuzz.cpp and fuzz/tflite_fuzz.cpp found crashes (kept in
// fuzz/corpus/<target>/regression-*): each is now refused with one line naming the source. Found:
// an int64 overflow in an initializer's count (regression-dims-overflow), a Mul node with one input
// read as two (a heap overflow: regression-mul-one-input), a constant allocated from its shape
// before its data size was checked (regression-huge-constant), and a DEQUANTIZE whose output
// shape holds more values than its input, read past the end by the CONV_2D after it
// (regression-dequantize-shape), a stride of 0 (a division by zero: regression-stride-zero), a
// shape whose four ints multiply past int64 (regression-shape-elements-overflow), an ONNX node
// with no output whose output 0 was read (regression-node-without-output), SAME padding of a
// dimension near INT_MAX overflowing int (regression-same-padding-overflow), and a Resize scale
// whose output size (4.3e10) was converted to int (regression-resize-scale-overflow), and NaNs
// converted to integers: an ONNX pad (regression-pad-nan) and a TFLite MEAN axis
// (regression-mean-axis-nan); an ONNX Clip whose min holds no value, read with .at(0)
// (regression-clip-empty-min), and a TFLite tensor of -1 channels that sized a vector
// (regression-negative-channels): both escaped as std exceptions.
TEST(ImportFuzzRegressions, EveryRegressionInputGivesOneLine) {
  namespace fs = std::filesystem;
  int inputs = 0;
  for (const std::string target : {"onnx", "tflite"}) {
    const fs::path dir = fs::path(VKSLAM_SOURCE_DIR) / "fuzz/corpus" / target;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
      if (e.path().filename().string().rfind("regression-", 0) != 0)
        continue;
      ++inputs;
      SCOPED_TRACE(e.path().string());
      std::ifstream in(e.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      try {
        if (target == "onnx") {
          import_onnx_bytes(bytes, "regression");
        } else {
          const std::vector<std::uint8_t> data(bytes.begin(), bytes.end());
          import_tflite_bytes(data, "regression");
        }
        ADD_FAILURE() << "imported";
      } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_EQ(message.rfind("regression", 0), 0u) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      }
    }
  }
  EXPECT_GE(inputs, 4);
}

TEST_F(OnnxImport, GpuMatchesOpenCvDnnOnSegnetBlock) {
  const Network net = import_onnx(model("segnet_block"));
  const std::vector<float> input = random_input(net, 11);
  const OpenCvRun cv_run =
      run_opencv(model("segnet_block"), net, input, {"logits", "labels", "indices"});
  NetworkRuntime runtime(vkslam::test::context(), net);
  runtime.poison(0x7FC00000u);
  runtime.set_input(0, input);
  runtime.run();
  const std::vector<float> logits = runtime.read_output(0);
  expect_close(logits, cv_run.outputs[0], "logits");
  // Labels and indices are exact, except where the GPU's float rounding can reorder a near tie.
  const std::vector<float> labels = runtime.read_output(1);
  cv::Mat cv_labels;
  cv_run.outputs[1].convertTo(cv_labels, CV_32F);
  ASSERT_EQ(cv_labels.total(), labels.size());
  const int plane = 12 * 16;
  int compared = 0;
  for (int p = 0; p < plane; ++p) {
    std::vector<float> scores(5);
    for (int c = 0; c < 5; ++c)
      scores[c] = logits[c * plane + p];
    std::vector<float> sorted = scores;
    std::sort(sorted.rbegin(), sorted.rend());
    if (sorted[0] - sorted[1] < 1e-4f)
      continue;
    ++compared;
    EXPECT_EQ(labels[p], cv_labels.ptr<float>()[p]) << "pixel " << p;
  }
  EXPECT_GT(compared, plane * 9 / 10);
  const std::vector<float> indices = runtime.read_output(2);
  cv::Mat cv_indices;
  cv_run.outputs[2].convertTo(cv_indices, CV_32F);
  ASSERT_EQ(cv_indices.total(), indices.size());
  int equal = 0;
  for (std::size_t i = 0; i < indices.size(); ++i)
    equal += indices[i] == cv_indices.ptr<float>()[i];
  EXPECT_EQ(equal, static_cast<int>(indices.size()));  // random inputs: no ties within a window
}

TEST_F(OnnxImport, GpuMatchesOpenCvDnnOnMobileBlockClassifierAndExporterPatterns) {
  for (const char* name : {"mobile_block", "classifier", "exporter_patterns"}) {
    SCOPED_TRACE(name);
    const Network net = import_onnx(model(name));
    const std::vector<float> input = random_input(net, 12);
    const std::string output = net.tensors[net.outputs[0]].name;
    const OpenCvRun cv_run = run_opencv(model(name), net, input, {output});
    NetworkRuntime runtime(vkslam::test::context(), net);
    runtime.poison(0x7FC00000u);
    runtime.set_input(0, input);
    runtime.run();
    expect_close(runtime.read_output(0), cv_run.outputs[0], output);
  }
}

}  // namespace
}  // namespace vkslam::cnn
