#include "slam/viz/trajectory_plot.hpp"

#include <algorithm>

#include "slam/viz/viz.hpp"

namespace vkslam::slam::viz {

cv::Mat trajectory_plot(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est,
                        const Eigen::Isometry3d& T_gt_est, const std::string& name) {
  Path truth{"ground truth", {}, cv::Scalar(40, 160, 40), {}};
  Path estimate{name + " (aligned)", {}, cv::Scalar(200, 80, 20), {}};
  for (const StampedPose& p : gt) {
    truth.points.emplace_back(p.T_world_camera.translation().head<2>());
  }
  for (const StampedPose& p : est) {
    estimate.points.emplace_back((T_gt_est * p.T_world_camera).translation().head<2>());
  }
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto* path : {&truth, &estimate}) {
    for (const auto& q : path->points) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  const double pad = std::max(0.1, 0.15 * (hi - lo).maxCoeff());
  lo -= Eigen::Vector2d(pad, pad);
  hi += Eigen::Vector2d(pad, pad);
  return top_down_plan(lo, hi, {}, {truth, estimate}, 800, "Camera path from above (x, y)");
}

}  // namespace vkslam::slam::viz
