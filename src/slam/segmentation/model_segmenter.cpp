#include "slam/segmentation/model_segmenter.hpp"

#include <opencv2/imgcodecs.hpp>

#include "slam/datasets/image_io.hpp"
#include "slam/segmentation/segmentation_run.hpp"

namespace vkslam::slam {
namespace {

cnn::SegmenterOptions with_precision(cnn::SegmenterOptions options, cnn::Precision precision,
                                     std::vector<cv::Mat> calibration_images) {
  options.precision = precision;
  options.calibration_images = std::move(calibration_images);
  return options;
}

}  // namespace

std::vector<cv::Mat> read_calibration_images(const std::vector<std::filesystem::path>& paths) {
  std::vector<cv::Mat> images;
  const std::size_t n = std::min(paths.size(), kMaxCalibrationImages);
  for (std::size_t i = 0; i < n; ++i) {
    images.push_back(read_image(paths[i * paths.size() / n], cv::IMREAD_COLOR));
  }
  return images;
}

std::vector<cv::Mat> read_calibration_images(const std::filesystem::path& folder) {
  return read_calibration_images(list_images(folder));
}

ModelSegmenter::ModelSegmenter(vk::Context& context, const SegmentationModel& model,
                               cnn::Precision precision, std::vector<cv::Mat> calibration_images)
    : model_(model),
      precision_(precision),
      segmenter_(context, model_.network,
                 with_precision(model_.options, precision, std::move(calibration_images))) {}

cnn::Segmentation ModelSegmenter::segment(const cv::Mat& image) {
  return segmenter_.segment(image);
}

std::vector<vk::NodeTiming> ModelSegmenter::timings() const {
  return segmenter_.graph().timings();
}

double ModelSegmenter::last_gpu_ms() const {
  return segmenter_.graph().last_run_ms();
}

}  // namespace vkslam::slam
