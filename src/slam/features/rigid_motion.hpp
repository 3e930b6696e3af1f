#pragma once
// 3D-3D rigid motion between two sets of corresponding points: the closed-form minimal solver on
// three pairs, RANSAC over it (a seeded RNG, so a run is repeatable; the number of iterations
// adapts to the inlier ratio found so far; inliers are within a metric threshold or within each
// pair's own sensor noise), then least squares (Umeyama) on all inliers. Points are in metres,
// `to_k ~ T from_k`. Failure (too few points, degenerate samples, too few inliers) is reported,
// never a pose made up.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace vkslam::slam {

// The rigid T with to_k = T from_k for three pairs (exact where the triangles are congruent; the
// least-squares rotation otherwise). None when either triangle is degenerate: two points closer
// than `min_side_m`, or the three (nearly) on a line.
std::optional<Eigen::Isometry3d> solve_rigid_3point(
    const Eigen::Vector3d& from0, const Eigen::Vector3d& from1, const Eigen::Vector3d& from2,
    const Eigen::Vector3d& to0, const Eigen::Vector3d& to1, const Eigen::Vector3d& to2,
    double min_side_m = 1e-3);

struct RansacOptions {
  // Without per-pair noise: |to - T from| under this is an inlier.
  double inlier_threshold_m = 0.03;
  // With per-pair noise: the residual whitened by it, squared, over this is an outlier (3 degrees
  // of freedom, 95%, the pose refinement's test).
  double chi2_threshold = 7.815;
  double confidence = 0.999;  // of drawing one all-inlier sample (adaptive stopping)
  std::size_t max_iterations = 2000;
  std::size_t min_inliers = 10;  // fewer: failure
  std::uint64_t seed = 1;
  int refinements = 3;  // least squares on the inliers, re-selecting them each time
};

// How far a pair's two points may disagree by sensor noise alone, once both are in `to`'s camera
// frame: along `to`'s viewing ray (depth noise moves a back-projected point along its ray) and
// across it (pixel noise). One sigma each, of both observations together. A far point's depth is
// several times noisier than a near one's, so one metric threshold keeps near points and rejects
// far ones: RANSAC then prefers a motion that fits whatever is near, such as people in front.
struct PairNoise {
  double along_ray_m = 0;
  double across_ray_m = 0;
};

struct RigidMotionResult {
  bool ok = false;
  std::string failure;                                          // why not, when !ok
  Eigen::Isometry3d T_to_from = Eigen::Isometry3d::Identity();  // identity when !ok
  std::vector<std::uint8_t> inlier_mask;                        // 1 per pair, 1 = inlier
  std::size_t inliers = 0;
  std::size_t iterations = 0;  // RANSAC samples drawn
  double inlier_rmse_m = 0;    // metric residual over the final inliers
};

// RANSAC on the 3-point solver, then refinement on the inliers: least squares weighted by
// `weights` where given (one per pair, > 0; e.g. the inverse variance of the pair's depth noise),
// else unweighted (Umeyama). Inliers are those within `noise` by chi-square where it is given
// (one per pair, both sigmas > 0), else within the metric threshold. `from`, `to` and non-empty
// `weights` and `noise` must have the same size (else vkslam::Error: that is a caller's bug, not
// bad data).
RigidMotionResult estimate_rigid_motion(std::span<const Eigen::Vector3d> from,
                                        std::span<const Eigen::Vector3d> to,
                                        const RansacOptions& options = {},
                                        std::span<const double> weights = {},
                                        std::span<const PairNoise> noise = {});

// The rigid T minimising sum w_k |to_k - T from_k|^2 (Umeyama's solution with weighted means and
// covariance, and the reflection guard). Throws vkslam::Error for fewer than 3 pairs, unequal
// counts or a non-positive total weight.
Eigen::Isometry3d fit_rigid_weighted(std::span<const Eigen::Vector3d> from,
                                     std::span<const Eigen::Vector3d> to,
                                     std::span<const double> weights);

// The iterations RANSAC needs to draw one all-inlier sample of `sample_size` with `confidence`,
// at an inlier ratio of `inlier_ratio` (capped at `max_iterations`).
std::size_t ransac_iterations(double inlier_ratio, std::size_t sample_size, double confidence,
                              std::size_t max_iterations);

}  // namespace vkslam::slam
