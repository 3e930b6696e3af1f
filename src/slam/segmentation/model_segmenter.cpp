#include "slam/segmentation/model_segmenter.hpp"

namespace vkslam::slam {

ModelSegmenter::ModelSegmenter(vk::Context& context, const SegmentationModel& model)
    : model_(model) {
  fp32_ = std::make_unique<cnn::Segmenter>(context, model_.network, model_.options);
}

cnn::Segmentation ModelSegmenter::segment(const cv::Mat& image) {
  return fp32_->segment(image);
}

std::vector<vk::NodeTiming> ModelSegmenter::timings() const {
  return fp32_->runtime().graph().timings();
}

double ModelSegmenter::last_gpu_ms() const {
  return fp32_->runtime().graph().last_run_ms();
}

cnn::Shape ModelSegmenter::input_shape() const {
  return fp32_->input_shape();
}

}  // namespace vkslam::slam
