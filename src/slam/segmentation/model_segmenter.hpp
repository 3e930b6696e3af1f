#pragma once
// A loaded segmentation model ready to run on the device, in the precision asked for: fp32
// through the CNN runtime's Segmenter.
#include <map>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "pipelines/cnn/segmenter.hpp"
#include "slam/segmentation/segmentation_model.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"

namespace vkslam::slam {

class ModelSegmenter {
 public:
  ModelSegmenter(vk::Context& context, const SegmentationModel& model);

  // The class map and (for person models) the person probability at the image's size.
  cnn::Segmentation segment(const cv::Mat& image);

  const SegmentationModel& model() const { return model_; }
  // The graph's per-node GPU times so far (median and total over the images run).
  std::vector<vk::NodeTiming> timings() const;
  double last_gpu_ms() const;
  const char* precision() const { return "fp32"; }
  cnn::Shape input_shape() const;

 private:
  SegmentationModel model_;
  std::unique_ptr<cnn::Segmenter> fp32_;
};

}  // namespace vkslam::slam
