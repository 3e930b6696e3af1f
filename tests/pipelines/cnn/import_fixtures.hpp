#pragma once
// Shared by the model importer tests: the small ONNX graphs written at test time by
// tests/data/cnn/make_onnx_models.py (with /usr/bin/python3 and python3-onnx), their weights as
// the script saw them, and where scripts/fetch-models caches the MediaPipe models.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipelines/cnn/network.hpp"
#include "support/onnx_models.hpp"

namespace vkslam::cnn::test {

using vkslam::test::onnx_test_models;

// The initializers of `model` as the generating script wrote them: name -> flat values.
inline std::map<std::string, std::vector<float>> onnx_test_weights(
    const std::filesystem::path& model) {
  std::ifstream in(std::filesystem::path(model).replace_extension(".json"));
  const nlohmann::json json = nlohmann::json::parse(in);
  std::map<std::string, std::vector<float>> weights;
  for (const auto& [name, entry] : json.items())
    weights[name] = entry["values"].get<std::vector<float>>();
  return weights;
}

// scripts/fetch-models' cache of MediaPipe's selfie segmentation.
inline std::filesystem::path mediapipe_model(const std::string& file) {
  std::filesystem::path cache;
  if (const char* dir = std::getenv("VKSLAM_MODEL_CACHE")) {
    cache = dir;
  } else if (const char* xdg = std::getenv("XDG_CACHE_HOME")) {
    cache = std::filesystem::path(xdg) / "vkslam/models";
  } else if (const char* home = std::getenv("HOME")) {
    cache = std::filesystem::path(home) / ".cache/vkslam/models";
  }
  return cache / "mediapipe-selfie-segmentation" / file;
}

inline const Layer* find_layer(const Network& net, const std::string& name) {
  for (const Layer& layer : net.layers)
    if (layer.name == name)
      return &layer;
  return nullptr;
}

inline int count_layers(const Network& net, OpType type) {
  int n = 0;
  for (const Layer& layer : net.layers)
    n += layer.type == type;
  return n;
}

}  // namespace vkslam::cnn::test
