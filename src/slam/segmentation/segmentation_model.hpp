#pragma once
// A segmentation model as a user names it: a file (.onnx or .tflite, with an optional <file>.json
// model card beside it) or a built-in:
//   builtin:person            the synthetic world's person network (models/person, shipped)
//   builtin:selfie            MediaPipe's selfie segmentation, 256x256 (fetched at set-up)
//   builtin:selfie-landscape  MediaPipe's selfie segmentation, 144x256 (fetched at set-up)
//   builtin:segnet            SegNet at 360x480, 21 classes, random weights (for timing only)
//
// The model card says how the network wants its input and what its output means:
//   {"description": "...", "mean": [r, g, b], "scale": [r, g, b], "channels": "rgb" | "bgr",
//    "output": "probability" | "logits", "person_class": 1, "labels": ["background", ...]}
// (network input = (pixel - mean) * scale, pixels 0-255). Without one: RGB in [0, 1], and a
// one-channel output is a probability when the network ends in a sigmoid, else a logit.
#include <filesystem>
#include <string>
#include <vector>

#include "pipelines/cnn/network.hpp"
#include "pipelines/cnn/segmenter.hpp"

namespace vkslam::slam {

struct SegmentationModel {
  std::string spec;         // as given
  std::string description;  // for reports: "MediaPipe selfie segmentation (TFLite, 256x256)"
  cnn::Network network;
  cnn::SegmenterOptions options;
  std::vector<std::string> labels;  // class names, where the card gives them
  bool random_weights = false;      // builtin:segnet: its masks mean nothing
  // Set when a model file has no card beside it: which card was looked for and what defaults
  // stand in for it, for the command to tell the user (a wrong guess gives empty masks).
  std::string missing_card_notice;
  // Whether the network gives a person score: a one-channel output, or a person class.
  bool person() const;
};

// Throws vkslam::Error naming the model and what is wrong (missing file, unknown extension or
// built-in, corrupt model or card, an operator the runtime lacks).
SegmentationModel load_segmentation_model(const std::string& spec);

// Reads a model card (the JSON above) into `model`'s options, description and labels. Throws
// vkslam::Error naming the card and what is wrong.
void apply_model_card(const std::filesystem::path& card, SegmentationModel& model);

// The shipped models: VKSLAM_MODEL_DIR, else share/vkslam/models beside the shaders.
std::filesystem::path shipped_model_dir();
// The models fetched at set-up (scripts/fetch-models): VKSLAM_MODEL_CACHE, else
// $XDG_CACHE_HOME/vkslam/models, else ~/.cache/vkslam/models.
std::filesystem::path model_cache_dir();

// The built-in names, for --help and messages.
const std::vector<std::string>& builtin_model_names();

}  // namespace vkslam::slam
