#include "slam/segmentation/segmentation_model.hpp"

#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pipelines/cnn/import_support.hpp"
#include "pipelines/cnn/segnet.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "vk/kernel.hpp"

namespace vkslam::slam {
namespace {

namespace fs = std::filesystem;

constexpr const char* kBuiltin = "builtin:";

std::string lower(std::string s) {
  for (char& c : s) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return s;
}

bool ends_in_sigmoid(const cnn::Network& network) {
  if (network.outputs.size() != 1) {
    return false;
  }
  for (const cnn::Layer& layer : network.layers) {
    for (int t : layer.outputs) {
      if (t == network.outputs[0]) {
        return layer.activation == cnn::Activation::Sigmoid;
      }
    }
  }
  return false;
}

std::array<float, 3> three_numbers(const nlohmann::json& j, const char* key, const fs::path& card) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_array() || v.size() != 3) {
    throw Error(card.string() + ": '" + key + "' must be a list of three numbers");
  }
  return {v[0].get<float>(), v[1].get<float>(), v[2].get<float>()};
}

}  // namespace

void apply_model_card(const fs::path& card, SegmentationModel& m) {
  try {
    const nlohmann::json j = nlohmann::json::parse(util::read_text(card));
    if (j.contains("description")) {
      m.description = j.at("description").get<std::string>();
    }
    if (j.contains("mean")) {
      m.options.preprocessing.mean = three_numbers(j, "mean", card);
    }
    if (j.contains("scale")) {
      m.options.preprocessing.scale = three_numbers(j, "scale", card);
    }
    if (j.contains("channels")) {
      const std::string order = j.at("channels").get<std::string>();
      if (order != "rgb" && order != "bgr") {
        throw Error(card.string() + ": 'channels' must be \"rgb\" or \"bgr\", not \"" + order +
                    "\"");
      }
      m.options.preprocessing.rgb = order == "rgb";
    }
    if (j.contains("output")) {
      const std::string output = j.at("output").get<std::string>();
      if (output != "probability" && output != "logits") {
        throw Error(card.string() + ": 'output' must be \"probability\" or \"logits\"");
      }
      m.options.output =
          output == "probability" ? cnn::OutputKind::Probability : cnn::OutputKind::Logits;
    }
    if (j.contains("person_class")) {
      m.options.person_class = j.at("person_class").get<int>();
    }
    if (j.contains("labels")) {
      m.labels = j.at("labels").get<std::vector<std::string>>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(card.string() + ": not a valid model card (" + e.what() + ")");
  }
}

namespace {

// Reads the model card beside `model` into `m`, or says in `m` what stands in for a missing one.
void apply_card(const fs::path& model, SegmentationModel& m) {
  fs::path card = model;
  card += ".json";
  if (fs::exists(card)) {
    apply_model_card(card, m);
    return;
  }
  std::string output = "class logits, with no class taken for the person";
  if (m.network.outputs.size() == 1 && m.network.tensors[m.network.outputs[0]].shape.c == 1) {
    output = m.options.output == cnn::OutputKind::Probability
                 ? "a person probability (the network ends in a sigmoid)"
                 : "a person logit";
  }
  const cnn::Preprocessing& in = m.options.preprocessing;  // the defaults, one for all channels
  char input[96];
  std::snprintf(input, sizeof(input), "%s input (mean %g, scale 1/%g)", in.rgb ? "RGB" : "BGR",
                static_cast<double>(in.mean[0]), 1.0 / static_cast<double>(in.scale[0]));
  m.missing_card_notice = "no model card " + card.string() + ": using " + input +
                          " and reading the output as " + output +
                          "; write the card if the network wants otherwise";
}

SegmentationModel load_file(const fs::path& path, const std::string& spec) {
  if (!fs::exists(path)) {
    throw Error(path.string() + ": no such model file");
  }
  SegmentationModel m;
  m.spec = spec;
  const std::string ext = lower(path.extension().string());
  if (ext != ".onnx" && ext != ".tflite") {
    throw Error(path.string() + ": unknown model format '" + ext +
                "' (give an .onnx or .tflite file, or one of builtin:person, builtin:selfie, "
                "builtin:selfie-landscape, builtin:segnet)");
  }
  m.network = cnn::import_model(path);
  m.description = path.filename().string() + (ext == ".onnx" ? " (ONNX)" : " (TFLite)");
  cnn::infer_shapes(m.network);
  m.options.output =
      ends_in_sigmoid(m.network) ? cnn::OutputKind::Probability : cnn::OutputKind::Logits;
  apply_card(path, m);
  return m;
}

fs::path fetched(const std::string& file, const std::string& name) {
  fs::path path = model_cache_dir() / "mediapipe-selfie-segmentation" / file;
  if (!fs::exists(path)) {
    throw Error("builtin:" + name + ": " + path.string() +
                " is missing; run scripts/fetch-models (needs npm and the network)");
  }
  return path;
}

}  // namespace

bool SegmentationModel::person() const {
  if (network.outputs.size() != 1) {
    return false;
  }
  const int out = network.outputs[0];
  const int channels = network.tensors[out].shape.c;
  return channels == 1 || options.person_class >= 0;
}

const std::vector<std::string>& builtin_model_names() {
  static const std::vector<std::string> names = {"builtin:person", "builtin:selfie",
                                                 "builtin:selfie-landscape", "builtin:segnet"};
  return names;
}

fs::path shipped_model_dir() {
  if (const char* dir = std::getenv("VKSLAM_MODEL_DIR"); dir && *dir) {
    return dir;
  }
  return vk::shader_dir().parent_path() / "models";
}

fs::path model_cache_dir() {
  if (const char* dir = std::getenv("VKSLAM_MODEL_CACHE"); dir && *dir) {
    return dir;
  }
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
    return fs::path(xdg) / "vkslam" / "models";
  }
  const char* home = std::getenv("HOME");
  return fs::path(home && *home ? home : ".") / ".cache" / "vkslam" / "models";
}

SegmentationModel load_segmentation_model(const std::string& spec) {
  if (spec.rfind(kBuiltin, 0) != 0) {
    return load_file(spec, spec);
  }
  const std::string name = spec.substr(std::string(kBuiltin).size());
  if (name == "person") {
    SegmentationModel m = load_file(shipped_model_dir() / "person" / "person_net.onnx", spec);
    m.spec = spec;
    return m;
  }
  if (name == "selfie" || name == "selfie-landscape") {
    SegmentationModel m =
        load_file(fetched(name == "selfie" ? "selfie_segmentation.tflite"
                                           : "selfie_segmentation_landscape.tflite",
                          name),
                  spec);
    m.description = name == "selfie" ? "MediaPipe selfie segmentation (TFLite, 256x256)"
                                     : "MediaPipe selfie segmentation, landscape (TFLite, 144x256)";
    m.missing_card_notice.clear();  // MediaPipe's preprocessing is the default one
    return m;
  }
  if (name == "segnet") {
    SegmentationModel m;
    m.spec = spec;
    m.network = cnn::build_segnet();
    cnn::infer_shapes(m.network);
    m.description = "SegNet (DS-SLAM seed), 360x480, 21 classes, random weights";
    m.random_weights = true;
    return m;
  }
  std::string known;
  for (const std::string& n : builtin_model_names()) {
    known += (known.empty() ? "" : ", ") + n;
  }
  throw Error(spec + ": unknown built-in model (known: " + known + ")");
}

}  // namespace vkslam::slam
