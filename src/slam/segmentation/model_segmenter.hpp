#pragma once
// A loaded segmentation model ready to run on the device in the precision asked for: fp32, or the
// DS-SLAM seed's 8-bit dynamic fixed point calibrated on a few images first.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipelines/cnn/segmenter.hpp"
#include "slam/segmentation/segmentation_model.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"

namespace vkslam::slam {

// At most this many calibration images are used (evenly spaced over the ones given).
constexpr std::size_t kMaxCalibrationImages = 8;

// The calibration images for int8: every image in `folder`, at most kMaxCalibrationImages of
// them. Throws vkslam::Error naming the folder when it has none.
std::vector<cv::Mat> read_calibration_images(const std::filesystem::path& folder);
// At most kMaxCalibrationImages of `paths`, evenly spaced, read as BGR.
std::vector<cv::Mat> read_calibration_images(const std::vector<std::filesystem::path>& paths);

class ModelSegmenter {
 public:
  // `calibration_images` are needed (and used) only for int8.
  ModelSegmenter(vk::Context& context, const SegmentationModel& model,
                 cnn::Precision precision = cnn::Precision::Fp32,
                 std::vector<cv::Mat> calibration_images = {});

  // The class map and (for person models) the person probability at the image's size.
  cnn::Segmentation segment(const cv::Mat& image);

  const SegmentationModel& model() const { return model_; }
  // The graph's per-node GPU times so far (median and total over the images run).
  std::vector<vk::NodeTiming> timings() const;
  double last_gpu_ms() const;
  const vk::Graph& graph() const { return segmenter_.graph(); }
  cnn::Precision precision() const { return precision_; }
  const char* precision_name() const { return cnn::precision_name(precision_); }
  cnn::Shape input_shape() const { return segmenter_.input_shape(); }

 private:
  SegmentationModel model_;
  cnn::Precision precision_;
  cnn::Segmenter segmenter_;
};

}  // namespace vkslam::slam
