// The same ONNX model through vkslam's CNN runtime (fp32 and int8) and through OpenCV dnn
// (readNetFromONNX, DNN_BACKEND_OPENCV / DNN_TARGET_CPU), in the same run, on the same
// preprocessed input (cnn::preprocess_image of one seeded random BGR image, with the model card's
// normalisation).
//
// BM_SegmentOnnx/<model>/<peer>: model 0 = the shipped person network (models/person, 96x160,
// width 0.5, trained); model 1 = the same architecture at 384x640, width 1.0, random weights,
// exported at bench set-up by /usr/bin/python3 with torch from tools/train_person_model.py's
// build_model (its simplify_onnx applied, as for the shipped model). Peer 0 = vkslam fp32
// (fused schedule), 1 = vkslam int8 (fused, calibrated on 2 other random images through the fp32
// GPU runtime), 2 = OpenCV dnn. Per iteration: input upload (setInput), run, logits download.
// Counters: gpu_ms (vkslam: the graph's node timestamps), gflops (the convolutions' 2 x
// multiply-adds over wall time per image), and for int8 argmax_agreement with fp32.
//
// Set-up checks, which end the run with exit code 1 when they fail: OpenCV's logits equal vkslam
// fp32's within 1e-4 of the largest |logit|. OpenCV 4.6 reads Clip only with min and max as
// attributes (opset 6 form); the model's Clip nodes (opset 11: min and max as constant inputs)
// are rewritten so in an in-memory copy (onnx protobuf classes), which OpenCV reads.
//
// After each vkslam peer, the five graph nodes with the largest median time are printed to stderr.
// Run:
//   build/bin/vkslam_bench --benchmark_filter=SegmentOnnx --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <onnx/onnx_pb.h>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "pipelines/cnn/onnx_import.hpp"
#include "pipelines/cnn/quantization.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "pipelines/cnn/runtime_int8.hpp"
#include "pipelines/cnn/segmenter.hpp"
#include "slam/segmentation/segmentation_model.hpp"
#include "vk/context.hpp"

namespace vkslam {
namespace {

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "BM_SegmentOnnx set-up FAILED: %s\n", message.c_str());
  std::exit(1);
}

vk::Context& onnx_context() {
  static vk::Context context;
  return context;
}

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    fail("cannot read " + path.string());
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// The person architecture at 384x640, width 1.0, random weights, as an ONNX file written by torch.
std::string export_large_person_net() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("vkslam_segment_onnx_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path onnx_path = dir / "person_net_384x640.onnx";
  const std::filesystem::path script = dir / "export.py";
  {
    std::ofstream py(script);
    py << "import sys, torch, onnx\n"
       << "sys.path.insert(0, '" << VKSLAM_SOURCE_DIR << "/tools')\n"
       << "import train_person_model as t\n"
       << "torch.manual_seed(1)\n"
       << "m = t.build_model(width=1.0)\n"
       // Random batch-norm statistics and affine terms, so that no two tensors are equal (torch
       // writes equal initializers once, behind Identity nodes).
       << "for b in m.modules():\n"
       << "    if isinstance(b, torch.nn.BatchNorm2d):\n"
       << "        b.running_mean.uniform_(-0.1, 0.1); b.running_var.uniform_(0.5, 1.5)\n"
       << "        b.weight.data.uniform_(0.5, 1.5); b.bias.data.uniform_(-0.1, 0.1)\n"
       << "m.eval()\n"
       << "torch.onnx.export(m, torch.zeros(1, 3, 384, 640), '" << onnx_path.string()
       << "', opset_version=11, input_names=['image'], output_names=['logits'], "
          "do_constant_folding=True)\n"
       << "model = onnx.load('" << onnx_path.string() << "')\n"
       << "g = model.graph\n"
       << "inits = {i.name: i for i in g.initializer}\n"
       << "for n in [n for n in g.node if n.op_type == 'Identity' and n.input[0] in inits]:\n"
       << "    c = onnx.TensorProto(); c.CopyFrom(inits[n.input[0]]); c.name = n.output[0]\n"
       << "    g.initializer.append(c); g.node.remove(n)\n"
       << "onnx.save(t.simplify_onnx(model), '" << onnx_path.string() << "')\n";
  }
  const std::string command =
      "/usr/bin/python3 " + script.string() + " > " + (dir / "export.log").string() + " 2>&1";
  if (std::system(command.c_str()) != 0)
    fail("exporting the 384x640 person network failed; see " + (dir / "export.log").string());
  std::string bytes = read_bytes(onnx_path);
  std::filesystem::remove_all(dir);
  return bytes;
}

// A scalar constant's value: an initializer or a Constant node's output.
float scalar_constant(const onnx::GraphProto& graph, const std::string& name) {
  auto value_of = [&](const onnx::TensorProto& t) {
    if (t.data_type() != onnx::TensorProto::FLOAT)
      fail("Clip bound '" + name + "' is not float");
    if (t.float_data_size() == 1)
      return t.float_data(0);
    if (t.raw_data().size() != sizeof(float))
      fail("Clip bound '" + name + "' is not a scalar");
    float v;
    std::memcpy(&v, t.raw_data().data(), sizeof v);
    return v;
  };
  for (const onnx::TensorProto& t : graph.initializer())
    if (t.name() == name)
      return value_of(t);
  for (const onnx::NodeProto& node : graph.node())
    if (node.op_type() == "Constant" && node.output(0) == name)
      for (const onnx::AttributeProto& a : node.attribute())
        if (a.name() == "value")
          return value_of(a.t());
  fail("Clip bound '" + name + "' is not a constant");
}

// OpenCV 4.6's reader takes Clip's min and max as attributes only: moves the constant inputs
// there. The graph is otherwise untouched (OpenCV does not check the opset).
std::string opencv_readable(const std::string& bytes) {
  onnx::ModelProto model;
  if (!model.ParseFromString(bytes))
    fail("the model does not parse as an ONNX ModelProto");
  onnx::GraphProto& graph = *model.mutable_graph();
  int rewritten = 0;
  for (onnx::NodeProto& node : *graph.mutable_node()) {
    if (node.op_type() != "Clip" || node.input_size() < 2)
      continue;
    const char* names[] = {"min", "max"};
    for (int i = 1; i < node.input_size() && i < 3; ++i) {
      if (node.input(i).empty())
        continue;
      onnx::AttributeProto& a = *node.add_attribute();
      a.set_name(names[i - 1]);
      a.set_type(onnx::AttributeProto::FLOAT);
      a.set_f(scalar_constant(graph, node.input(i)));
    }
    node.mutable_input()->DeleteSubrange(1, node.input_size() - 1);
    ++rewritten;
  }
  std::fprintf(stderr, "BM_SegmentOnnx: %d Clip nodes rewritten for OpenCV\n", rewritten);
  return model.SerializeAsString();
}

struct VkslamFp32;
struct VkslamInt8;
struct OpenCvDnn;

struct Model {
  ~Model();
  std::string name;
  std::string onnx;  // as vkslam reads it
  cnn::Network network;
  cnn::SegmenterOptions options;  // the card's preprocessing
  std::vector<float> input;       // NCHW, preprocessed
  std::vector<std::vector<float>> calibration;
  std::vector<float> fp32_logits;  // vkslam fp32 on `input`
  double flops = 0;
  bool fp32_printed = false, int8_printed = false;  // the node times go to stderr once
  // Built once and kept across repetitions (lavapipe compiles each kernel on its first run).
  std::unique_ptr<VkslamFp32> fp32;
  std::unique_ptr<VkslamInt8> int8;
  std::unique_ptr<OpenCvDnn> opencv;
};

std::vector<float> preprocessed_random_image(const Model& m, std::uint64_t seed) {
  const cnn::Shape s = m.network.tensors[m.network.inputs[0]].shape;
  cv::Mat bgr(s.h, s.w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  return cnn::preprocess_image(bgr, s, m.options.preprocessing);
}

Model& model(int index) {
  onnx_context();  // made first, so that it outlives the models' runtimes at exit
  static std::map<int, std::unique_ptr<Model>> models;
  auto& slot = models[index];
  if (slot)
    return *slot;
  slot = std::make_unique<Model>();
  Model& m = *slot;
  if (index == 0) {
    const std::filesystem::path path = slam::shipped_model_dir() / "person" / "person_net.onnx";
    slam::SegmentationModel shipped = slam::load_segmentation_model(path.string());
    m.name = "person_96x160_w0.5";
    m.onnx = read_bytes(path);
    m.options = shipped.options;
  } else {
    m.name = "person_384x640_w1.0_random";
    m.onnx = export_large_person_net();
    m.options.preprocessing.mean = {127.5f, 127.5f, 127.5f};
    m.options.preprocessing.scale = {1 / 127.5f, 1 / 127.5f, 1 / 127.5f};
  }
  try {
    m.network = cnn::import_onnx_bytes(m.onnx, m.name);
  } catch (const std::exception& e) {
    fail(e.what());
  }
  m.input = preprocessed_random_image(m, 11);
  m.calibration = {preprocessed_random_image(m, 12), preprocessed_random_image(m, 13)};
  return m;
}

struct VkslamFp32 {
  explicit VkslamFp32(const Model& m) : runtime(onnx_context(), m.network) {}
  std::vector<float> run(const std::vector<float>& input) {
    runtime.set_input(0, input);
    runtime.run();
    return runtime.read_output();
  }
  vk::Graph& graph() { return runtime.graph(); }
  cnn::NetworkRuntime runtime;
};

struct VkslamInt8 {
  explicit VkslamInt8(const Model& m)
      : runtime(onnx_context(), calibrate_on(m), cnn::Int8Schedule::Fused) {}
  static cnn::QuantizedNetwork calibrate_on(const Model& m) {
    std::vector<std::vector<std::vector<float>>> inputs;
    for (const std::vector<float>& image : m.calibration)
      inputs.push_back({image});
    return cnn::calibrate(m.network, inputs, cnn::gpu_fp32_forward(onnx_context()));
  }
  std::vector<float> run(const std::vector<float>& input) { return runtime.run({input})[0]; }
  vk::Graph& graph() { return runtime.graph(); }
  cnn::Int8Runtime runtime;
};

struct OpenCvDnn {
  explicit OpenCvDnn(const Model& m) {
    const std::string bytes = opencv_readable(m.onnx);
    net = cv::dnn::readNetFromONNX(bytes.data(), bytes.size());
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    shape = m.network.tensors[m.network.inputs[0]].shape;
  }
  std::vector<float> run(const std::vector<float>& input) {
    const int dims[] = {1, shape.c, shape.h, shape.w};
    net.setInput(cv::Mat(4, dims, CV_32F, const_cast<float*>(input.data())));
    const cv::Mat out = net.forward();
    return std::vector<float>(out.ptr<float>(), out.ptr<float>() + out.total());
  }
  cv::dnn::Net net;
  cnn::Shape shape;
};

Model::~Model() = default;

std::vector<int> argmax_over_channels(const std::vector<float>& logits, int channels) {
  const std::size_t plane = logits.size() / static_cast<std::size_t>(channels);
  std::vector<int> classes(plane, 0);
  for (std::size_t p = 0; p < plane; ++p)
    for (int c = 1; c < channels; ++c)
      if (logits[c * plane + p] > logits[classes[p] * plane + p])
        classes[p] = c;
  return classes;
}

double argmax_agreement(const std::vector<float>& a, const std::vector<float>& b, int channels) {
  const std::vector<int> ca = argmax_over_channels(a, channels),
                         cb = argmax_over_channels(b, channels);
  std::size_t same = 0;
  for (std::size_t i = 0; i < ca.size(); ++i)
    same += ca[i] == cb[i];
  return static_cast<double>(same) / static_cast<double>(ca.size());
}

void print_top_nodes(const std::string& what, const vk::Graph& graph) {
  std::vector<vk::NodeTiming> timings = graph.timings();
  double total = 0;
  for (const vk::NodeTiming& t : timings)
    total += t.median_ms;
  std::sort(timings.begin(), timings.end(), [](const vk::NodeTiming& a, const vk::NodeTiming& b) {
    return a.median_ms > b.median_ms;
  });
  double conv = 0;
  for (const vk::NodeTiming& t : timings)
    if (t.name.find("Conv") != std::string::npos || t.name.find("conv") != std::string::npos)
      conv += t.median_ms;
  std::fprintf(stderr,
               "%s: %zu nodes, sum of node medians %.2f ms (convolutions %.1f%%); largest:\n",
               what.c_str(), timings.size(), total, 100.0 * conv / total);
  for (std::size_t i = 0; i < timings.size() && i < 5; ++i) {
    std::fprintf(stderr, "  %-40s %8.3f ms  %5.1f%%\n", timings[i].name.c_str(),
                 timings[i].median_ms, 100.0 * timings[i].median_ms / total);
  }
}

void BM_SegmentOnnx(benchmark::State& state) {
  Model& m = model(static_cast<int>(state.range(0)));
  const int peer = static_cast<int>(state.range(1));
  const int classes = m.network.tensors[m.network.outputs[0]].shape.c;
  if (!m.fp32) {
    m.fp32 = std::make_unique<VkslamFp32>(m);
    m.fp32_logits = m.fp32->run(m.input);
    for (const cnn::Step& step : m.fp32->runtime.steps())
      m.flops += step.flops;
    m.opencv = std::make_unique<OpenCvDnn>(m);
    const std::vector<float> cv_logits = m.opencv->run(m.input);
    if (cv_logits.size() != m.fp32_logits.size())
      fail(m.name + ": OpenCV's output has " + std::to_string(cv_logits.size()) +
           " values, vkslam's " + std::to_string(m.fp32_logits.size()));
    double largest = 0, worst = 0;
    for (std::size_t i = 0; i < cv_logits.size(); ++i) {
      largest = std::max(largest, std::abs(static_cast<double>(m.fp32_logits[i])));
      worst = std::max(worst, std::abs(static_cast<double>(cv_logits[i]) - m.fp32_logits[i]));
    }
    std::fprintf(stderr,
                 "BM_SegmentOnnx %s: OpenCV vs vkslam fp32 max |diff| / max |logit| = %.2e\n",
                 m.name.c_str(), worst / largest);
    if (!(worst <= 1e-4 * largest))
      fail(m.name + ": OpenCV dnn and vkslam fp32 differ by " + std::to_string(worst / largest) +
           " of the largest logit (limit 1e-4)");
  }

  auto time_peer = [&](auto& runner, const char* label) {
    std::vector<float> logits = runner.run(m.input);  // warm-up
    double wall_ms = 0;
    for (auto _ : state) {
      const auto start = std::chrono::steady_clock::now();
      logits = runner.run(m.input);
      benchmark::DoNotOptimize(logits.data());
      wall_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count();
    }
    wall_ms /= static_cast<double>(state.iterations());
    state.counters["gflops"] = m.flops / (wall_ms * 1e6);
    state.counters["argmax_agreement"] = argmax_agreement(logits, m.fp32_logits, classes);
    state.SetLabel(m.name + " " + label);
    return logits;
  };
  if (peer == 0) {
    time_peer(*m.fp32, "vkslam fp32");
    state.counters["gpu_ms"] = m.fp32->graph().last_run_ms();
    if (!m.fp32_printed)
      print_top_nodes(m.name + " vkslam fp32", m.fp32->graph());
    m.fp32_printed = true;
  } else if (peer == 1) {
    if (!m.int8)
      m.int8 = std::make_unique<VkslamInt8>(m);
    time_peer(*m.int8, "vkslam int8");
    state.counters["gpu_ms"] = m.int8->graph().last_run_ms();
    if (!m.int8_printed)
      print_top_nodes(m.name + " vkslam int8", m.int8->graph());
    m.int8_printed = true;
  } else {
    time_peer(*m.opencv, "opencv dnn");
  }
}
BENCHMARK(BM_SegmentOnnx)
    ->ArgsProduct({{0}, {0, 1, 2}})
    ->Iterations(20)
    ->Repetitions(5)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SegmentOnnx)
    ->ArgsProduct({{1}, {0, 1, 2}})
    ->Iterations(2)
    ->Repetitions(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace vkslam
