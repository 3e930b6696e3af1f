#pragma once
// The picture every odometry report shows: the ground truth and an estimate aligned onto it,
// from above.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "slam/eval/trajectory.hpp"

namespace vkslam::slam::viz {

// The x-y plane of the ground truth's frame, `gt` and the estimate `est` after `T_gt_est` maps it
// there (the evaluation's Umeyama alignment), 800 pixels wide; `name` labels the estimate.
cv::Mat trajectory_plot(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est,
                        const Eigen::Isometry3d& T_gt_est, const std::string& name);

}  // namespace vkslam::slam::viz
