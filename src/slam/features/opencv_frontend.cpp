#include "slam/features/opencv_frontend.hpp"

#include <limits>

#include "util/error.hpp"

namespace vkslam::slam {

OpencvOrbFrontend::OpencvOrbFrontend(const OrbOptions& orb, const MatchOptions& match)
    : match_options_(match), matcher_(cv::NORM_HAMMING, false) {
  if (orb.features < 1 || orb.levels < 1 || !(orb.scale_factor > 1.0f) || orb.fast_threshold < 1 ||
      orb.edge_threshold < 3) {
    throw Error(
        "ORB: features and levels must be at least 1, the scale factor over 1, the FAST "
        "threshold at least 1 and the edge threshold at least 3");
  }
  if (!(match.ratio > 0 && match.ratio <= 1)) {
    throw Error("matcher: the ratio must lie in (0, 1]");
  }
  // cv::ORB's patch of 31, the one the learned BRIEF pattern and the GPU extractor have.
  orb_ = cv::ORB::create(orb.features, orb.scale_factor, orb.levels, orb.edge_threshold, 0, 2,
                         cv::ORB::HARRIS_SCORE, 31, orb.fast_threshold);
}

Features OpencvOrbFrontend::extract(const cv::Mat& gray) {
  if (gray.type() != CV_8UC1) {
    throw Error("ORB: the image must be 8-bit grey");
  }
  Features f;
  orb_->detectAndCompute(gray, cv::noArray(), f.keypoints, f.descriptors);
  if (f.descriptors.empty()) {
    f.descriptors.create(0, 32, CV_8U);
  }
  return f;
}

std::vector<cv::DMatch> OpencvOrbFrontend::match(const cv::Mat& query, const cv::Mat& train) {
  std::vector<cv::DMatch> out;
  if (query.empty() || train.empty()) {
    return out;
  }
  std::vector<std::vector<cv::DMatch>> knn;
  matcher_.knnMatch(query, train, knn, 2);
  std::vector<int> best_query_of_train;
  if (match_options_.cross_check) {
    std::vector<cv::DMatch> back;
    matcher_.match(train, query, back);
    best_query_of_train.assign(static_cast<std::size_t>(train.rows), -1);
    for (const cv::DMatch& m : back) {
      best_query_of_train[static_cast<std::size_t>(m.queryIdx)] = m.trainIdx;
    }
  }
  for (const auto& candidates : knn) {
    if (candidates.empty()) {
      continue;
    }
    const cv::DMatch& best = candidates[0];
    if (best.distance > static_cast<float>(match_options_.max_distance)) {
      continue;
    }
    if (candidates.size() > 1 &&
        !(best.distance < static_cast<float>(match_options_.ratio) * candidates[1].distance)) {
      continue;
    }
    if (match_options_.cross_check &&
        best_query_of_train[static_cast<std::size_t>(best.trainIdx)] != best.queryIdx) {
      continue;
    }
    out.push_back(best);
  }
  return out;
}

}  // namespace vkslam::slam
