#pragma once
// The double-precision CPU reference of lk_flow.hpp's kernels: the same definitions, evaluated
// in double, one function a stage.
#include <vector>

#include <opencv2/core.hpp>

#include "pipelines/flow/lk_flow.hpp"

namespace vkslam::flow {

// Levels 0..levels-1 of a CV_8UC1 image, CV_64FC1 (pyr_down in double).
std::vector<cv::Mat> pyramid_reference(const cv::Mat& gray, int levels);
// A CV_64FC1 level's Scharr gradients / 32, CV_64FC2 (x, y).
cv::Mat scharr_reference(const cv::Mat& level);

struct TrackReference {
  cv::Point2d position;
  bool found = false;
  double min_eigen = 0;
};

// lk_track over the reference pyramids (previous with its gradients, current).
std::vector<TrackReference> lk_track_reference(const std::vector<cv::Mat>& previous,
                                               const std::vector<cv::Mat>& gradients,
                                               const std::vector<cv::Mat>& current,
                                               const std::vector<cv::Point2f>& points,
                                               const LkParams& params);

// The whole chain on two CV_8UC1 frames.
std::vector<TrackReference> track_reference(const cv::Mat& previous, const cv::Mat& current,
                                            const std::vector<cv::Point2f>& points,
                                            const LkParams& params);

}  // namespace vkslam::flow
