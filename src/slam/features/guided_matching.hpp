#pragma once
// Guided matching, as ORB-SLAM2 tracks with its motion model: each keypoint of the frame is
// matched only to the keyframe's keypoints near where a predicted motion puts its 3-D point in
// the keyframe's image, instead of to every keyframe keypoint. A texture that repeats across the
// image (tiles, a patterned wall) then cannot pair a keypoint with a look-alike one period away.
#include <Eigen/Geometry>
#include <opencv2/core/types.hpp>
#include <vector>

#include "slam/datasets/dataset.hpp"
#include "slam/features/feature_odometry.hpp"

namespace vkslam::slam {

struct GuidedMatchOptions {
  double radius_px = 15;  // search radius around the predicted position, pixels
  int max_distance = 80;  // Hamming bits, of 256
  double ratio = 0.8;     // Lowe's test among the candidates in the window
};

// Matches (queryIdx: frame row, trainIdx: keyframe row) where the frame's camera-frame point,
// moved by `keyframe_from_frame` and projected with `k`, lands within the radius of the keyframe
// keypoint. Each keypoint keeps its best candidate when that passes the distance and ratio tests;
// a keyframe keypoint claimed by several frame keypoints keeps the closest in Hamming distance.
std::vector<cv::DMatch> guided_match(const FrameFeatures& frame, const FrameFeatures& keyframe,
                                     const Eigen::Isometry3d& keyframe_from_frame,
                                     const Intrinsics& k, const GuidedMatchOptions& options = {});

}  // namespace vkslam::slam
