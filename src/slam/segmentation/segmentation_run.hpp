#pragma once
// Runs a segmentation model over images and writes what `vkslam segment` promises into a folder
// swapped in when complete: <name>.mask.png (8-bit: 255 = person for person models, the class
// index with `labels` or for models without a person class), <name>.overlay.png (the mask over
// the image) and timings.csv (each graph node's median GPU time per image).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "slam/segmentation/model_segmenter.hpp"

namespace vkslam::slam {

// An image, or every .png/.jpg/.jpeg/.bmp in a folder (sorted by name). Throws vkslam::Error
// naming the path when there is none.
std::vector<std::filesystem::path> list_images(const std::filesystem::path& image_or_dir);

struct SegmentRunOptions {
  bool labels = false;  // write class indices even for person models
  bool quiet = false;
};

struct SegmentRunSummary {
  std::size_t images = 0;
  double median_gpu_ms = 0;  // the network's graph, per image
  std::vector<vk::NodeTiming> node_timings;
  std::vector<double> person_fraction;  // per image: share of pixels marked person
  std::vector<std::uint8_t> first_overlay_png;
  std::vector<std::uint8_t> first_mask_png;
};

SegmentRunSummary run_segmentation(ModelSegmenter& segmenter,
                                   const std::vector<std::filesystem::path>& images,
                                   const SegmentRunOptions& options,
                                   const std::filesystem::path& out_dir);

// The person mask (255 = person) of a segmentation: probability above 0.5, or the person class.
cv::Mat person_mask(const cnn::Segmentation& segmentation, const SegmentationModel& model);
// The image with the mask's regions tinted (class k its own colour) and outlined.
cv::Mat mask_overlay(const cv::Mat& image, const cv::Mat& mask, bool labels);

}  // namespace vkslam::slam
