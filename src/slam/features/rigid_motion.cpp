#include "slam/features/rigid_motion.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "slam/eval/evaluate.hpp"
#include "util/error.hpp"

namespace vkslam::slam {
namespace {

bool degenerate(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                double min_side_m) {
  const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
  if (std::min({ab, bc, ca}) < min_side_m) {
    return true;
  }
  // Twice the area over the longest side squared: the sine of the smallest angle, roughly.
  const double longest = std::max({ab, bc, ca});
  return (b - a).cross(c - a).norm() < 1e-3 * longest * longest;
}

// Whether a pair agrees under a motion: within the metric threshold, or, given each pair's
// noise, within it by chi-square.
class InlierTest {
 public:
  InlierTest(std::span<const Eigen::Vector3d> to, std::span<const PairNoise> noise,
             const RansacOptions& options)
      : to_(to), noise_(noise), options_(options) {}

  bool operator()(std::size_t k, const Eigen::Vector3d& moved_from) const {
    const Eigen::Vector3d d = to_[k] - moved_from;
    if (noise_.empty()) {
      return d.squaredNorm() < options_.inlier_threshold_m * options_.inlier_threshold_m;
    }
    const Eigen::Vector3d ray = to_[k].normalized();
    const double along = d.dot(ray);
    const double across2 = std::max(0.0, d.squaredNorm() - along * along);
    const PairNoise& s = noise_[k];
    return along * along / (s.along_ray_m * s.along_ray_m) +
               across2 / (s.across_ray_m * s.across_ray_m) <=
           options_.chi2_threshold;
  }

  // The farthest `to` may lie from the moved `from` in an inlier.
  double reach(std::size_t k) const {
    if (noise_.empty()) {
      return options_.inlier_threshold_m;
    }
    return std::sqrt(options_.chi2_threshold) *
           std::max(noise_[k].along_ray_m, noise_[k].across_ray_m);
  }

 private:
  std::span<const Eigen::Vector3d> to_;
  std::span<const PairNoise> noise_;
  const RansacOptions& options_;
};

// Scores T: the number of pairs that agree under it, and their mask.
std::size_t count_inliers(std::span<const Eigen::Vector3d> from, const Eigen::Isometry3d& T,
                          const InlierTest& agrees, std::vector<std::uint8_t>* mask) {
  std::size_t count = 0;
  for (std::size_t k = 0; k < from.size(); ++k) {
    const bool in = agrees(k, T * from[k]);
    count += in;
    if (mask) {
      (*mask)[k] = in;
    }
  }
  return count;
}

RigidMotionResult failed(std::string why, std::size_t n, std::size_t iterations = 0) {
  RigidMotionResult r;
  r.failure = std::move(why);
  r.inlier_mask.assign(n, 0);
  r.iterations = iterations;
  return r;
}

}  // namespace

Eigen::Isometry3d fit_rigid_weighted(std::span<const Eigen::Vector3d> from,
                                     std::span<const Eigen::Vector3d> to,
                                     std::span<const double> weights) {
  if (from.size() != to.size() || from.size() != weights.size()) {
    throw Error("weighted rigid fit: " + std::to_string(from.size()) + " source points, " +
                std::to_string(to.size()) + " target points and " + std::to_string(weights.size()) +
                " weights");
  }
  if (from.size() < 3) {
    throw Error("weighted rigid fit needs at least 3 point pairs, got " +
                std::to_string(from.size()));
  }
  double total = 0;
  Eigen::Vector3d mean_from = Eigen::Vector3d::Zero(), mean_to = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < from.size(); ++k) {
    total += weights[k];
    mean_from += weights[k] * from[k];
    mean_to += weights[k] * to[k];
  }
  if (!(total > 0)) {
    throw Error("weighted rigid fit: the weights sum to no more than 0");
  }
  mean_from /= total;
  mean_to /= total;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < from.size(); ++k) {
    covariance += weights[k] * (to[k] - mean_to) * (from[k] - mean_from).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance / total,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) {
    s(2, 2) = -1.0;
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * s * svd.matrixV().transpose();
  T.translation() = mean_to - T.linear() * mean_from;
  return T;
}

std::optional<Eigen::Isometry3d> solve_rigid_3point(const Eigen::Vector3d& from0,
                                                    const Eigen::Vector3d& from1,
                                                    const Eigen::Vector3d& from2,
                                                    const Eigen::Vector3d& to0,
                                                    const Eigen::Vector3d& to1,
                                                    const Eigen::Vector3d& to2, double min_side_m) {
  if (degenerate(from0, from1, from2, min_side_m) || degenerate(to0, to1, to2, min_side_m)) {
    return std::nullopt;
  }
  // Umeyama on three points is closed form: the covariance has rank 2, and the reflection guard
  // (det U det V) picks the rotation.
  const std::array<Eigen::Vector3d, 3> a{from0, from1, from2}, b{to0, to1, to2};
  return align_rigid_umeyama(a, b);
}

std::size_t ransac_iterations(double inlier_ratio, std::size_t sample_size, double confidence,
                              std::size_t max_iterations) {
  if (inlier_ratio <= 0) {
    return max_iterations;
  }
  if (inlier_ratio >= 1) {
    return 1;
  }
  const double all_inliers = std::pow(inlier_ratio, static_cast<double>(sample_size));
  const double denominator = std::log(1.0 - all_inliers);
  if (!(denominator < 0)) {  // all_inliers underflowed to 0
    return max_iterations;
  }
  const double n = std::ceil(std::log(1.0 - confidence) / denominator);
  return n >= static_cast<double>(max_iterations) ? max_iterations
                                                  : std::max<std::size_t>(1, std::size_t(n));
}

RigidMotionResult estimate_rigid_motion(std::span<const Eigen::Vector3d> from,
                                        std::span<const Eigen::Vector3d> to,
                                        const RansacOptions& options,
                                        std::span<const double> weights,
                                        std::span<const PairNoise> noise) {
  if (from.size() != to.size() || (!weights.empty() && weights.size() != from.size()) ||
      (!noise.empty() && noise.size() != from.size())) {
    throw Error("rigid motion: " + std::to_string(from.size()) + " source points, " +
                std::to_string(to.size()) + " target points, " + std::to_string(weights.size()) +
                " weights and " + std::to_string(noise.size()) + " noise sigmas");
  }
  for (const PairNoise& s : noise) {
    if (!(s.along_ray_m > 0 && s.across_ray_m > 0)) {
      throw Error("rigid motion: a pair's noise sigmas must be positive");
    }
  }
  const InlierTest agrees(to, noise, options);
  const std::size_t n = from.size();
  const std::size_t needed = std::max<std::size_t>(3, options.min_inliers);
  if (n < needed) {
    return failed(
        std::to_string(n) + " point pairs, fewer than the " + std::to_string(needed) + " needed",
        n);
  }
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::size_t best_count = 0;
  Eigen::Isometry3d best = Eigen::Isometry3d::Identity();
  std::size_t iterations = 0;
  std::size_t target = options.max_iterations;
  // Rigid motions keep distances: a sample whose side lengths differ by more than its two ends'
  // reaches cannot be all inliers, and is skipped before solving.
  auto sides_agree = [&](std::size_t a, std::size_t b) {
    return std::abs((from[a] - from[b]).norm() - (to[a] - to[b]).norm()) <=
           agrees.reach(a) + agrees.reach(b);
  };
  while (iterations < target) {
    ++iterations;
    std::size_t i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) {
      continue;
    }
    if (!sides_agree(i, j) || !sides_agree(j, k) || !sides_agree(k, i)) {
      continue;
    }
    const auto T = solve_rigid_3point(from[i], from[j], from[k], to[i], to[j], to[k]);
    if (!T) {
      continue;
    }
    const std::size_t count = count_inliers(from, *T, agrees, nullptr);
    if (count > best_count) {
      best_count = count;
      best = *T;
      target = std::min(target, ransac_iterations(double(count) / double(n), 3, options.confidence,
                                                  options.max_iterations));
    }
  }
  if (best_count < needed) {
    return failed("RANSAC found " + std::to_string(best_count) + " inliers of " +
                      std::to_string(n) + ", fewer than the " + std::to_string(needed) + " needed",
                  n, iterations);
  }

  RigidMotionResult r;
  r.iterations = iterations;
  r.inlier_mask.assign(n, 0);
  r.inliers = count_inliers(from, best, agrees, &r.inlier_mask);
  Eigen::Isometry3d T = best;
  for (int round = 0; round < options.refinements; ++round) {
    std::vector<Eigen::Vector3d> a, b;
    std::vector<double> w;
    a.reserve(r.inliers);
    b.reserve(r.inliers);
    for (std::size_t k = 0; k < n; ++k) {
      if (r.inlier_mask[k]) {
        a.push_back(from[k]);
        b.push_back(to[k]);
        if (!weights.empty()) {
          w.push_back(weights[k]);
        }
      }
    }
    const Eigen::Isometry3d refined =
        weights.empty() ? align_rigid_umeyama(a, b) : fit_rigid_weighted(a, b, w);
    std::vector<std::uint8_t> mask(n, 0);
    const std::size_t count = count_inliers(from, refined, agrees, &mask);
    if (count < needed) {
      break;  // keep the previous estimate and its inliers
    }
    T = refined;
    const bool same = mask == r.inlier_mask;
    r.inlier_mask = std::move(mask);
    r.inliers = count;
    if (same) {
      break;
    }
  }
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (r.inlier_mask[k]) {
      sum += (to[k] - T * from[k]).squaredNorm();
    }
  }
  r.ok = true;
  r.T_to_from = T;
  r.inlier_rmse_m = std::sqrt(sum / double(r.inliers));
  return r;
}

}  // namespace vkslam::slam
