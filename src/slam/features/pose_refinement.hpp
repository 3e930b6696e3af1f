#pragma once
// Refinement of a frame's pose against its keyframe under the RGB-D sensor's own noise: each
// keyframe point, moved into the frame by the estimate, should land on its matched keypoint
// (sigma: 1 px times the keypoint's pyramid scale, in both views) at its measured depth (sigma:
// the axial noise model, depth_noise_sigma_m, and the depth's slope times the pixel sigma, of
// both views). 3D-3D alignment weighs a far
// point's lateral position as loosely as its depth, so a small patch of far points (what is
// left once the people in front are removed) lets a translation trade against a rotation;
// the pixel residuals pin both. Gauss-Newton on se(3) with Huber weights, in rounds that each
// re-select the inliers by chi-square over all matches, as ORB-SLAM2's pose optimisation does.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "slam/datasets/dataset.hpp"
#include "slam/features/rigid_motion.hpp"

namespace vkslam::slam {

// One keypoint with its depth: level-0 pixel, metres, its pyramid octave, and the depth image's
// slope there (metres per pixel). The depth is read at the keypoint's pixel while the keypoint
// itself is only known to its pixel sigma, so on a slanted surface the depth it should have is
// uncertain by slope x pixel sigma on top of the sensor's noise: on a table seen at a grazing
// angle that is several times the axial noise.
struct DepthObservation {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double depth_m = 0;
  int octave = 0;
  double depth_slope = 0;
};

struct PoseRefinementOptions {
  int rounds = 4;                 // inlier re-selections
  int iterations = 10;            // Gauss-Newton steps per round
  double chi2_threshold = 7.815;  // 3 degrees of freedom, 95%: over it, a pair is an outlier
  double pyramid_scale = 1.2;     // the ORB pyramid's scale factor between octaves
  double pixel_sigma = 1.0;       // of a level-0 keypoint, pixels
  std::size_t min_inliers = 10;   // fewer in a round: the refinement gives up
};

struct PoseRefinementResult {
  bool ok = false;  // false: too few inliers; T is then the initial estimate
  Eigen::Isometry3d keyframe_from_frame = Eigen::Isometry3d::Identity();
  std::vector<std::uint8_t> inlier_mask;  // 1 per pair
  std::size_t inliers = 0;
  double inlier_chi2_mean = 0;  // mean chi-square over the final inliers
};

// Pairs k: `frame[k]` and `keyframe[k]` observe one point. `initial` is keyframe_from_frame
// and `initial_inliers` the pairs the first round uses (e.g. from 3D-3D RANSAC; empty: all).
// Where `keyframe_from_observer` is given (one per pair), pair k's second view is not the
// keyframe but another one at that pose relative to it (an older keyframe, in tracking against
// several at once); empty: every pair is seen from the keyframe itself. That view's noise is
// weighed as the keyframe's would be (its depth sigma as if along the frame's axis), which holds
// for views a few centimetres and degrees apart, as recent keyframes are.
// Throws vkslam::Error for unequal counts (a caller's bug).
PoseRefinementResult refine_pose_by_reprojection(
    const Intrinsics& intrinsics, std::span<const DepthObservation> frame,
    std::span<const DepthObservation> keyframe, const Eigen::Isometry3d& initial,
    std::span<const std::uint8_t> initial_inliers = {}, const PoseRefinementOptions& options = {},
    std::span<const Eigen::Isometry3d> keyframe_from_observer = {});

// The noise of a matched pair under this model, for 3D-3D RANSAC to test inliers as the
// refinement will: each observation's pixel sigma across its ray (at its depth) and its depth
// sigma along it (the axial noise and the slope term, stretched by the ray's length per unit of
// depth), the two observations' variances added.
PairNoise pair_noise(const Intrinsics& intrinsics, const DepthObservation& a,
                     const DepthObservation& b, const PoseRefinementOptions& options = {});

// The Kinect's axial depth noise at z metres (Nguyen et al. 2012), in metres.
double depth_noise_sigma_m(double z);

// The camera-frame point of pixel (u, v) at depth z (along the optical axis).
Eigen::Vector3d back_project(const Intrinsics& k, double u, double v, double z);

}  // namespace vkslam::slam
