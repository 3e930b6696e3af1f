#pragma once
// DS-SLAM's removal of dynamic features: when moving points of the moving-consistency check fall
// on the segmentation's person mask, every ORB feature inside any person region (whatever its
// pyramid level: keypoints are in level-0 pixels) is dropped before matching and pose
// estimation. The regions are first expanded as the dynamic-filtering seed expands its masks
// (mean filter, threshold; eq. 4-5, pipelines/dynfilter), which also removes the features that
// form on a person's outline.
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "slam/features/feature_odometry.hpp"

namespace vkslam::slam::dsslam {

// The dynamic part of `person_mask` (CV_8UC1, nonzero = person) as CV_8UC1, 255 = dynamic: every
// person region when at least `min_moving_points` of `moving_points` lie on people, or when
// `all_regions` (for a frame without a moving-consistency check, where the caller has decided
// from earlier frames); else none. The decision is the mask's, not each region's: the mask is
// semantic, so a walker cut in two by the table is two regions (8-connected components), and the
// piece without moving points of its own is no less a moving person. `regions` and
// `dynamic_regions` count the components.
cv::Mat dynamic_person_regions(const cv::Mat& person_mask,
                               const std::vector<cv::Point2f>& moving_points, int min_moving_points,
                               bool all_regions = false, int* regions = nullptr,
                               int* dynamic_regions = nullptr);

// `features` without those whose (rounded) position lies where `removal_mask` (CV_8UC1) is
// nonzero; the dropped keypoints go to `removed` where given.
Features remove_features_in_mask(const Features& features, const cv::Mat& removal_mask,
                                 std::vector<cv::KeyPoint>* removed = nullptr);

// A frontend that extracts with `inner`, then asks `removal_mask` for the frame's mask (the
// segmentation may still be running while the inner extraction does: the callback waits for it)
// and drops the features inside it. An empty mask removes nothing.
class SemanticFrontend final : public FeatureFrontend {
 public:
  SemanticFrontend(FeatureFrontend& inner, std::function<cv::Mat()> removal_mask)
      : inner_(inner), removal_mask_(std::move(removal_mask)) {}

  std::string name() const override { return inner_.name(); }
  Features extract(const cv::Mat& gray) override;
  std::vector<cv::DMatch> match(const cv::Mat& query, const cv::Mat& train) override {
    return inner_.match(query, train);
  }
  std::map<std::string, double> last_kernel_ms() const override { return inner_.last_kernel_ms(); }

  // The last frame's keypoints before removal, kept and removed.
  const std::vector<cv::KeyPoint>& last_kept() const { return kept_; }
  const std::vector<cv::KeyPoint>& last_removed() const { return removed_; }
  double last_inner_extract_ms() const { return inner_ms_; }
  double last_removal_ms() const { return removal_ms_; }

 private:
  FeatureFrontend& inner_;
  std::function<cv::Mat()> removal_mask_;
  std::vector<cv::KeyPoint> kept_, removed_;
  double inner_ms_ = 0, removal_ms_ = 0;
};

}  // namespace vkslam::slam::dsslam
