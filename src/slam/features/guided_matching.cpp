#include "slam/features/guided_matching.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <unordered_map>

namespace vkslam::slam {

std::vector<cv::DMatch> guided_match(const FrameFeatures& frame, const FrameFeatures& keyframe,
                                     const Eigen::Isometry3d& keyframe_from_frame,
                                     const Intrinsics& k, const GuidedMatchOptions& options) {
  const double radius = options.radius_px;
  const double cell = std::max(radius, 1.0);
  // The keyframe's keypoints in a grid of radius-sized cells: a window touches at most 3x3.
  std::unordered_map<long long, std::vector<int>> grid;
  const auto key = [](long long cx, long long cy) { return (cx << 32) ^ (cy & 0xffffffffLL); };
  for (std::size_t j = 0; j < keyframe.keypoints.size(); ++j) {
    const cv::Point2f& p = keyframe.keypoints[j].pt;
    grid[key(static_cast<long long>(std::floor(p.x / cell)),
             static_cast<long long>(std::floor(p.y / cell)))]
        .push_back(static_cast<int>(j));
  }
  std::vector<cv::DMatch> best_of_train(keyframe.keypoints.size(),
                                        cv::DMatch(-1, -1, std::numeric_limits<float>::max()));
  for (std::size_t i = 0; i < frame.points.size(); ++i) {
    const Eigen::Vector3d p = keyframe_from_frame * frame.points[i];
    if (!(p.z() > 0)) {
      continue;
    }
    const double u = k.fx * p.x() / p.z() + k.cx;
    const double v = k.fy * p.y() / p.z() + k.cy;
    const long long cx = static_cast<long long>(std::floor(u / cell));
    const long long cy = static_cast<long long>(std::floor(v / cell));
    int best = std::numeric_limits<int>::max(), second = best, best_j = -1;
    const cv::Mat query = frame.descriptors.row(static_cast<int>(i));
    for (long long gy = cy - 1; gy <= cy + 1; ++gy) {
      for (long long gx = cx - 1; gx <= cx + 1; ++gx) {
        const auto it = grid.find(key(gx, gy));
        if (it == grid.end()) {
          continue;
        }
        for (int j : it->second) {
          const cv::Point2f& q = keyframe.keypoints[static_cast<std::size_t>(j)].pt;
          if ((q.x - u) * (q.x - u) + (q.y - v) * (q.y - v) > radius * radius) {
            continue;
          }
          const int d =
              static_cast<int>(cv::norm(query, keyframe.descriptors.row(j), cv::NORM_HAMMING));
          if (d < best) {
            second = best;
            best = d;
            best_j = j;
          } else if (d < second) {
            second = d;
          }
        }
      }
    }
    if (best_j < 0 || best > options.max_distance ||
        (second != std::numeric_limits<int>::max() && best >= options.ratio * second)) {
      continue;
    }
    cv::DMatch& claim = best_of_train[static_cast<std::size_t>(best_j)];
    if (best < claim.distance) {
      claim = cv::DMatch(static_cast<int>(i), best_j, static_cast<float>(best));
    }
  }
  std::vector<cv::DMatch> out;
  for (const cv::DMatch& m : best_of_train) {
    if (m.queryIdx >= 0) {
      out.push_back(m);
    }
  }
  std::sort(out.begin(), out.end(),
            [](const cv::DMatch& a, const cv::DMatch& b) { return a.queryIdx < b.queryIdx; });
  return out;
}

}  // namespace vkslam::slam
