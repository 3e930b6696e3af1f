#include "slam/features/pose_refinement.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

#include "util/error.hpp"
#include "util/se3.hpp"

namespace vkslam::slam {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// One pair's whitened residual (pixel u, v; depth) of the keyframe point moved into the frame
// by frame_from_keyframe, and its Jacobian in the left perturbation of that transform.
struct Residual {
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 6> J = Eigen::Matrix<double, 3, 6>::Zero();
  bool in_front = false;
};

// An observation's pixel sigma, from its pyramid octave.
double pixel_sigma_of(const DepthObservation& o, const PoseRefinementOptions& options) {
  return options.pixel_sigma * std::pow(options.pyramid_scale, o.octave);
}

// An observation's depth variance: the sensor's axial noise and the slope over its pixel sigma.
double depth_variance_of(const DepthObservation& o, double pixel_sigma) {
  const double axial = depth_noise_sigma_m(o.depth_m), slope = o.depth_slope * pixel_sigma;
  return axial * axial + slope * slope;
}

}  // namespace

double depth_noise_sigma_m(double z) {
  return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
}

Eigen::Vector3d back_project(const Intrinsics& k, double u, double v, double z) {
  return {(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z};
}

PairNoise pair_noise(const Intrinsics& k, const DepthObservation& a, const DepthObservation& b,
                     const PoseRefinementOptions& options) {
  const double focal = 0.5 * (k.fx + k.fy);
  double along2 = 0, across2 = 0;
  for (const DepthObservation* o : {&a, &b}) {
    const double pixel = pixel_sigma_of(*o, options);
    const double x = (o->pixel.x() - k.cx) / k.fx, y = (o->pixel.y() - k.cy) / k.fy;
    const double across = pixel * o->depth_m / focal;
    along2 += depth_variance_of(*o, pixel) * (1 + x * x + y * y);
    across2 += across * across;
  }
  return {std::sqrt(along2), std::sqrt(across2)};
}

PoseRefinementResult refine_pose_by_reprojection(
    const Intrinsics& k, std::span<const DepthObservation> frame,
    std::span<const DepthObservation> keyframe, const Eigen::Isometry3d& initial,
    std::span<const std::uint8_t> initial_inliers, const PoseRefinementOptions& options,
    std::span<const Eigen::Isometry3d> keyframe_from_observer) {
  if (frame.size() != keyframe.size() ||
      (!initial_inliers.empty() && initial_inliers.size() != frame.size()) ||
      (!keyframe_from_observer.empty() && keyframe_from_observer.size() != frame.size())) {
    throw Error("pose refinement: " + std::to_string(frame.size()) + " frame and " +
                std::to_string(keyframe.size()) + " keyframe observations, " +
                std::to_string(initial_inliers.size()) + " initial inlier flags, " +
                std::to_string(keyframe_from_observer.size()) + " observer poses");
  }
  const std::size_t n = frame.size();
  std::vector<Eigen::Vector3d> points(n);  // keyframe points, keyframe camera frame
  std::vector<double> pixel_sigma(n), depth_sigma(n);
  for (std::size_t i = 0; i < n; ++i) {
    points[i] = back_project(k, keyframe[i].pixel.x(), keyframe[i].pixel.y(), keyframe[i].depth_m);
    if (!keyframe_from_observer.empty()) {
      points[i] = keyframe_from_observer[i] * points[i];
    }
    const double a = pixel_sigma_of(frame[i], options), b = pixel_sigma_of(keyframe[i], options);
    pixel_sigma[i] = std::sqrt(a * a + b * b);
    depth_sigma[i] = std::sqrt(depth_variance_of(frame[i], a) + depth_variance_of(keyframe[i], b));
  }
  auto residual = [&](const Eigen::Isometry3d& frame_from_keyframe, std::size_t i) {
    Residual r;
    const Eigen::Vector3d X = frame_from_keyframe * points[i];
    if (!(X.z() > 1e-3)) {
      return r;
    }
    r.in_front = true;
    const double iz = 1.0 / X.z();
    const double u = k.fx * X.x() * iz + k.cx, v = k.fy * X.y() * iz + k.cy;
    r.e << (u - frame[i].pixel.x()) / pixel_sigma[i], (v - frame[i].pixel.y()) / pixel_sigma[i],
        (X.z() - frame[i].depth_m) / depth_sigma[i];
    Eigen::Matrix3d dproj;  // d(u, v, z) / dX
    dproj << k.fx * iz, 0, -k.fx * X.x() * iz * iz, 0, k.fy * iz, -k.fy * X.y() * iz * iz, 0, 0, 1;
    dproj.row(0) /= pixel_sigma[i];
    dproj.row(1) /= pixel_sigma[i];
    dproj.row(2) /= depth_sigma[i];
    r.J.leftCols<3>() = dproj;                    // dX/drho = I
    r.J.rightCols<3>() = -dproj * util::skew(X);  // dX/dphi = -[X]x
    return r;
  };

  PoseRefinementResult out;
  out.keyframe_from_frame = initial;
  out.inlier_mask.assign(n, 0);
  Eigen::Isometry3d T = initial.inverse();  // frame_from_keyframe
  std::vector<std::uint8_t> inlier(n, 1);
  if (!initial_inliers.empty()) {
    inlier.assign(initial_inliers.begin(), initial_inliers.end());
  }
  const double huber = std::sqrt(options.chi2_threshold);
  const std::size_t needed = std::max<std::size_t>(options.min_inliers, 3);
  for (int round = 0; round < options.rounds; ++round) {
    std::size_t used = 0;
    for (std::size_t i = 0; i < n; ++i) {
      used += inlier[i];
    }
    if (used < 3) {  // fewer pairs do not fix a pose
      out.inliers = 0;
      return out;
    }
    for (int it = 0; it < options.iterations; ++it) {
      Matrix6d H = Matrix6d::Zero();
      Vector6d g = Vector6d::Zero();
      for (std::size_t i = 0; i < n; ++i) {
        if (!inlier[i]) {
          continue;
        }
        const Residual r = residual(T, i);
        if (!r.in_front) {
          continue;
        }
        const double norm = r.e.norm();
        const double w = norm <= huber ? 1.0 : huber / norm;
        H += w * r.J.transpose() * r.J;
        g += w * r.J.transpose() * r.e;
      }
      const Vector6d step = (H + 1e-9 * Matrix6d::Identity()).ldlt().solve(-g);
      if (!step.allFinite()) {
        return out;
      }
      T = util::se3_exp(step) * T;
      if (step.norm() < 1e-10) {
        break;
      }
    }
    std::size_t count = 0;
    double chi2_sum = 0;
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const Residual r = residual(T, i);
      const double chi2 = r.e.squaredNorm();
      const std::uint8_t in = r.in_front && chi2 <= options.chi2_threshold;
      changed |= in != inlier[i];
      inlier[i] = in;
      count += in;
      chi2_sum += in ? chi2 : 0.0;
    }
    out.inliers = count;
    out.inlier_chi2_mean = count > 0 ? chi2_sum / double(count) : 0.0;
    if (!changed) {
      break;  // the last steps already used these inliers
    }
  }
  if (out.inliers < needed) {
    out.inliers = 0;
    return out;
  }
  out.ok = true;
  out.keyframe_from_frame = T.inverse();
  out.inlier_mask = inlier;
  return out;
}

}  // namespace vkslam::slam
