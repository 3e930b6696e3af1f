// Writes the fuzz seeds that the project's own writers make, into <folder>/<target>/:
//   slambench_raw   two 4x3 frames (write_slambench_raw)
//   volume_file     a 4^3 volume with a sphere's TSDF (write_volume_file)
//   ply             a tetrahedron (write_ply)
//   tflite          a conv + max pool + add + mean model, float16 weights behind DEQUANTIZE
//   int8_fractions  fraction lengths for every tensor of the shipped person network
// The text formats' seeds are committed under fuzz/corpus/; the ONNX seeds come from
// tests/data/cnn/make_onnx_models.py (scripts/run-fuzz runs both).
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "pipelines/cnn/import_support.hpp"
#include "pipelines/cnn/quantization.hpp"
#include "pipelines/cnn/tflite/schema_generated.h"
#include "pipelines/kfusion/ply.hpp"
#include "pipelines/kfusion/volume_file.hpp"
#include "slam/datasets/slambench_raw.hpp"
#include "util/files.hpp"

namespace {
namespace fs = std::filesystem;
namespace tfl = vkslam::tflite;

void raw_seed(const fs::path& dir) {
  std::vector<vkslam::slam::RgbdFrame> frames(2);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].depth_m = cv::Mat(3, 4, CV_32FC1, cv::Scalar(1.0 + 0.5 * double(i)));
    frames[i].rgb = cv::Mat(3, 4, CV_8UC3, cv::Scalar(10, 20, 30 + double(i)));
  }
  vkslam::slam::write_slambench_raw(dir / "two_frames.raw", frames);
}

void volume_seed(const fs::path& dir) {
  vkslam::kfusion::VolumeFile v;
  v.volume.resolution = 4;
  v.volume.size_m = 1.0f;
  v.mu_m = 0.1f;
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) {
        const double d =
            std::sqrt((x - 1.5) * (x - 1.5) + (y - 1.5) * (y - 1.5) + (z - 1.5) * (z - 1.5)) - 1.2;
        const auto tsdf = static_cast<std::int16_t>(std::clamp(d, -1.0, 1.0) * 32767);
        v.voxels.push_back(std::uint32_t(std::uint16_t(tsdf)) | (std::uint32_t(3) << 16));
      }
  vkslam::kfusion::write_volume_file(dir / "sphere4.tsdf", v);
}

void ply_seed(const fs::path& dir) {
  vkslam::kfusion::Mesh mesh;
  const glm::vec3 p[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const glm::vec3& q : p)
    mesh.vertices.push_back({q, glm::normalize(q - glm::vec3(0.25f))});
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  vkslam::kfusion::write_ply(dir / "tetrahedron.ply", mesh);
}

class TfliteBuilder {
 public:
  TfliteBuilder() {
    model_.version = 3;
    model_.buffers.push_back(std::make_unique<tfl::BufferT>());
    model_.subgraphs.push_back(std::make_unique<tfl::SubGraphT>());
  }
  int tensor(std::vector<int> shape, tfl::TensorType type = tfl::TensorType::FLOAT32,
             std::vector<std::uint8_t> data = {}) {
    auto t = std::make_unique<tfl::TensorT>();
    t->name = "t" + std::to_string(graph().tensors.size());
    t->shape = std::move(shape);
    t->type = type;
    if (!data.empty()) {
      auto b = std::make_unique<tfl::BufferT>();
      b->data = std::move(data);
      t->buffer = static_cast<std::uint32_t>(model_.buffers.size());
      model_.buffers.push_back(std::move(b));
    }
    graph().tensors.push_back(std::move(t));
    return static_cast<int>(graph().tensors.size()) - 1;
  }
  // float16 constants (the bits of 0.5 and -0.25 alternating) behind a DEQUANTIZE.
  int halves(std::vector<int> shape) {
    std::size_t n = 1;
    for (int d : shape)
      n *= std::size_t(d);
    std::vector<std::uint8_t> bytes;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint16_t h = i % 2 ? 0xB400 : 0x3800;
      bytes.push_back(std::uint8_t(h & 0xFF));
      bytes.push_back(std::uint8_t(h >> 8));
    }
    const int packed = tensor(shape, tfl::TensorType::FLOAT16, bytes);
    const int out = tensor(shape);
    op(tfl::BuiltinOperator::DEQUANTIZE, {packed}, {out}, tfl::BuiltinOptionsUnion());
    return out;
  }
  void op(tfl::BuiltinOperator code, std::vector<int> inputs, std::vector<int> outputs,
          tfl::BuiltinOptionsUnion options) {
    auto o = std::make_unique<tfl::OperatorT>();
    o->opcode_index = opcode(code);
    o->inputs = std::move(inputs);
    o->outputs = std::move(outputs);
    o->builtin_options = std::move(options);
    graph().operators.push_back(std::move(o));
  }
  std::vector<std::uint8_t> finish(std::vector<int> inputs, std::vector<int> outputs) {
    graph().inputs = std::move(inputs);
    graph().outputs = std::move(outputs);
    flatbuffers::FlatBufferBuilder fbb;
    fbb.Finish(tfl::Model::Pack(fbb, &model_), tfl::ModelIdentifier());
    return {fbb.GetBufferPointer(), fbb.GetBufferPointer() + fbb.GetSize()};
  }

 private:
  tfl::SubGraphT& graph() { return *model_.subgraphs[0]; }
  std::uint32_t opcode(tfl::BuiltinOperator code) {
    for (std::size_t i = 0; i < model_.operator_codes.size(); ++i)
      if (model_.operator_codes[i]->builtin_code == code)
        return static_cast<std::uint32_t>(i);
    auto c = std::make_unique<tfl::OperatorCodeT>();
    c->builtin_code = code;
    c->deprecated_builtin_code = static_cast<std::int8_t>(std::min(static_cast<int>(code), 127));
    model_.operator_codes.push_back(std::move(c));
    return static_cast<std::uint32_t>(model_.operator_codes.size()) - 1;
  }
  tfl::ModelT model_;
};

void tflite_seed(const fs::path& dir) {
  TfliteBuilder b;
  const int x = b.tensor({1, 8, 8, 3});
  const int w = b.halves({4, 3, 3, 3});
  const int bias = b.halves({4});
  const int conv = b.tensor({1, 8, 8, 4});
  tfl::BuiltinOptionsUnion conv_options;
  tfl::Conv2DOptionsT c;
  c.padding = tfl::Padding::SAME;
  c.stride_w = c.stride_h = 1;
  c.fused_activation_function = tfl::ActivationFunctionType::RELU6;
  conv_options.Set(c);
  b.op(tfl::BuiltinOperator::CONV_2D, {x, w, bias}, {conv}, conv_options);
  const int pooled = b.tensor({1, 4, 4, 4});
  tfl::BuiltinOptionsUnion pool_options;
  tfl::Pool2DOptionsT p;
  p.padding = tfl::Padding::VALID;
  p.stride_w = p.stride_h = p.filter_width = p.filter_height = 2;
  pool_options.Set(p);
  b.op(tfl::BuiltinOperator::MAX_POOL_2D, {conv}, {pooled}, pool_options);
  const int sum = b.tensor({1, 4, 4, 4});
  tfl::BuiltinOptionsUnion add_options;
  add_options.Set(tfl::AddOptionsT());
  b.op(tfl::BuiltinOperator::ADD, {pooled, pooled}, {sum}, add_options);
  const int axes = b.tensor({2}, tfl::TensorType::INT32, {1, 0, 0, 0, 2, 0, 0, 0});
  const int mean = b.tensor({1, 1, 1, 4});
  tfl::BuiltinOptionsUnion mean_options;
  tfl::ReducerOptionsT r;
  r.keep_dims = true;
  mean_options.Set(r);
  b.op(tfl::BuiltinOperator::MEAN, {sum, axes}, {mean}, mean_options);
  vkslam::util::write_file_atomic(dir / "conv_pool_add_mean.tflite", b.finish({x}, {mean}));
}

void fractions_seed(const fs::path& dir, const fs::path& person_onnx) {
  const vkslam::cnn::Network prepared =
      vkslam::cnn::prepare_for_int8(vkslam::cnn::import_model(person_onnx));
  nlohmann::json fractions = nlohmann::json::object();
  for (const vkslam::cnn::Tensor& t : prepared.tensors)
    if (!t.constant)
      fractions[t.name] = 5;
  const nlohmann::json doc = {{"format", "vkslam-int8-fractions"},
                              {"version", 1},
                              {"network", prepared.name},
                              {"fractions", fractions}};
  vkslam::util::write_text_atomic(dir / "person_net.fractions.json", doc.dump(1) + "\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_fuzz_seeds <folder> <models/person/person_net.onnx>\n");
    return 2;
  }
  const fs::path root = argv[1];
  for (const char* target : {"slambench_raw", "volume_file", "ply", "tflite", "int8_fractions"})
    fs::create_directories(root / target);
  raw_seed(root / "slambench_raw");
  volume_seed(root / "volume_file");
  ply_seed(root / "ply");
  tflite_seed(root / "tflite");
  fractions_seed(root / "int8_fractions", argv[2]);
  return 0;
}
