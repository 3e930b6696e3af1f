// The 3D-3D rigid motion estimator (slam/features/rigid_motion.hpp) against known motions: the
// 3-point solver exact on noise-free points, RANSAC with Umeyama refinement under noise and
// outliers, repeatability from the seed, the adaptive iteration count, and its failure paths.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "slam/eval/evaluate.hpp"
#include "slam/features/rigid_motion.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

using slam::estimate_rigid_motion;
using slam::RansacOptions;
using slam::RigidMotionResult;

Eigen::Isometry3d random_motion(std::mt19937_64& rng, double max_angle_rad, double max_t_m) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Eigen::Vector3d axis(unit(rng), unit(rng), unit(rng));
  axis.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(max_angle_rad * unit(rng), axis).toRotationMatrix();
  T.translation() = max_t_m * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  return T;
}

// Points in front of a camera, 0.5-4 m away.
std::vector<Eigen::Vector3d> random_points(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> xy(-1.5, 1.5), z(0.5, 4.0);
  std::vector<Eigen::Vector3d> points;
  for (std::size_t k = 0; k < n; ++k) {
    points.emplace_back(xy(rng), xy(rng), z(rng));
  }
  return points;
}

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180 /
         std::numbers::pi;
}

double translation_error_m(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

TEST(RigidMotion, ThreePointSolverIsExactOnNoiseFreePoints) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Isometry3d T = random_motion(rng, std::numbers::pi, 2.0);
    const auto from = random_points(rng, 3);
    const auto solved =
        slam::solve_rigid_3point(from[0], from[1], from[2], T * from[0], T * from[1], T * from[2]);
    ASSERT_TRUE(solved) << "trial " << trial;
    EXPECT_LT(rotation_error_deg(*solved, T), 1e-7) << "trial " << trial;
    EXPECT_LT(translation_error_m(*solved, T), 1e-9) << "trial " << trial;
    EXPECT_LT((solved->linear().determinant() - 1.0), 1e-12);
  }
}

TEST(RigidMotion, ThreePointSolverRejectsDegenerateTriangles) {
  const Eigen::Vector3d a(0, 0, 1), b(1, 0, 1), c(2, 0, 1), d(0.5, 1, 1);
  // Collinear.
  EXPECT_FALSE(slam::solve_rigid_3point(a, b, c, a, b, c));
  // Two coincident points.
  EXPECT_FALSE(slam::solve_rigid_3point(a, a, d, a, a, d));
  // A good source triangle but a collapsed target.
  EXPECT_FALSE(slam::solve_rigid_3point(a, b, d, a, b, c));
  EXPECT_TRUE(slam::solve_rigid_3point(a, b, d, a, b, d));
}

struct Problem {
  Eigen::Isometry3d T;
  std::vector<Eigen::Vector3d> from, to;
  std::vector<bool> outlier;
};

// `n` pairs, `noise_m` per axis on the targets, a fraction of them replaced by random points.
Problem make_problem(std::uint64_t seed, std::size_t n, double noise_m, double outlier_fraction) {
  std::mt19937_64 rng(seed);
  Problem p;
  p.T = random_motion(rng, 0.5, 0.5);
  p.from = random_points(rng, n);
  std::normal_distribution<double> noise(0, noise_m);
  std::uniform_real_distribution<double> u(0, 1);
  const auto wild = random_points(rng, n);
  for (std::size_t k = 0; k < n; ++k) {
    const bool out = u(rng) < outlier_fraction;
    p.outlier.push_back(out);
    p.to.push_back(out ? wild[k]
                       : Eigen::Vector3d(p.T * p.from[k] +
                                         Eigen::Vector3d(noise(rng), noise(rng), noise(rng))));
  }
  return p;
}

TEST(RigidMotion, RansacRecoversTheMotionUnderNoiseAndOutliers) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Problem p = make_problem(seed, 300, 0.005, 0.4);
    RansacOptions options;
    options.inlier_threshold_m = 0.03;
    const RigidMotionResult r = estimate_rigid_motion(p.from, p.to, options);
    ASSERT_TRUE(r.ok) << r.failure;
    EXPECT_LT(rotation_error_deg(r.T_to_from, p.T), 0.3);
    EXPECT_LT(translation_error_m(r.T_to_from, p.T), 0.005);
    ASSERT_EQ(r.inlier_mask.size(), p.from.size());
    std::size_t true_inliers = 0, flagged = 0, wrongly_flagged = 0;
    for (std::size_t k = 0; k < p.from.size(); ++k) {
      true_inliers += !p.outlier[k];
      flagged += r.inlier_mask[k];
      // An outlier may land within the threshold by chance; allow very few.
      wrongly_flagged += r.inlier_mask[k] && p.outlier[k];
    }
    EXPECT_EQ(flagged, r.inliers);
    EXPECT_GE(r.inliers, true_inliers * 95 / 100);
    EXPECT_LE(wrongly_flagged, 3u);
    EXPECT_GT(r.inlier_rmse_m, 0.0);
    EXPECT_LT(r.inlier_rmse_m, 0.015);
    // Adaptive: at 60% inliers 99.9% confidence needs ~29 samples, far under the cap.
    EXPECT_LT(r.iterations, 200u);
  }
}

TEST(RigidMotion, RefinementBeatsTheBestMinimalSample) {
  // With noise, least squares over all inliers is closer than any 3-point fit: compare against
  // what a 3-point fit of the first three inliers gives, over many problems.
  double refined = 0, minimal = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const Problem p = make_problem(seed, 200, 0.01, 0.0);
    const RigidMotionResult r = estimate_rigid_motion(p.from, p.to, {});
    ASSERT_TRUE(r.ok) << r.failure;
    refined += translation_error_m(r.T_to_from, p.T);
    const auto three =
        slam::solve_rigid_3point(p.from[0], p.from[1], p.from[2], p.to[0], p.to[1], p.to[2]);
    ASSERT_TRUE(three);
    minimal += translation_error_m(*three, p.T);
  }
  EXPECT_LT(refined, 0.3 * minimal);
}

TEST(RigidMotion, WeightedFitMatchesUmeyamaAndFollowsTheWeights) {
  const Problem p = make_problem(11, 100, 0.01, 0.2);
  // Equal weights: Umeyama's answer.
  const std::vector<double> ones(p.from.size(), 3.0);
  const Eigen::Isometry3d a = slam::fit_rigid_weighted(p.from, p.to, ones);
  const Eigen::Isometry3d b = slam::align_rigid_umeyama(p.from, p.to);
  EXPECT_TRUE(a.isApprox(b, 1e-9));
  // Zero weight on the outliers and noise-free inliers: the motion exactly.
  std::vector<Eigen::Vector3d> to = p.to;
  std::vector<double> w;
  for (std::size_t k = 0; k < to.size(); ++k) {
    if (!p.outlier[k]) {
      to[k] = p.T * p.from[k];
    }
    w.push_back(p.outlier[k] ? 0.0 : 1.0);
  }
  const Eigen::Isometry3d exact = slam::fit_rigid_weighted(p.from, to, w);
  EXPECT_LT(rotation_error_deg(exact, p.T), 1e-7);
  EXPECT_LT(translation_error_m(exact, p.T), 1e-9);
  // Through RANSAC: weights given, the same inliers found.
  const RigidMotionResult weighted = estimate_rigid_motion(p.from, p.to, {}, ones);
  const RigidMotionResult plain = estimate_rigid_motion(p.from, p.to, {});
  ASSERT_TRUE(weighted.ok && plain.ok);
  EXPECT_EQ(weighted.inlier_mask, plain.inlier_mask);
  EXPECT_TRUE(weighted.T_to_from.isApprox(plain.T_to_from, 1e-9));
  // Bad weights.
  EXPECT_THROW(slam::fit_rigid_weighted(p.from, p.to, std::vector<double>(p.from.size(), 0.0)),
               Error);
  EXPECT_THROW(estimate_rigid_motion(p.from, p.to, {}, std::vector<double>(3, 1.0)), Error);
}

TEST(RigidMotion, TheSeedMakesItRepeatable) {
  const Problem p = make_problem(7, 200, 0.01, 0.5);
  RansacOptions options;
  options.seed = 42;
  const RigidMotionResult a = estimate_rigid_motion(p.from, p.to, options);
  const RigidMotionResult b = estimate_rigid_motion(p.from, p.to, options);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
  EXPECT_TRUE(a.T_to_from.isApprox(b.T_to_from, 0.0));
}

TEST(RigidMotion, IterationsAdaptToTheInlierRatio) {
  // log(1 - 0.999) / log(1 - w^3).
  EXPECT_EQ(slam::ransac_iterations(1.0, 3, 0.999, 1000), 1u);
  EXPECT_EQ(slam::ransac_iterations(0.5, 3, 0.999, 1000), 52u);
  EXPECT_EQ(slam::ransac_iterations(0.2, 3, 0.999, 1000), 861u);
  EXPECT_EQ(slam::ransac_iterations(0.1, 3, 0.999, 1000), 1000u);  // capped
  EXPECT_EQ(slam::ransac_iterations(0.0, 3, 0.999, 1000), 1000u);
  EXPECT_EQ(slam::ransac_iterations(1e-9, 3, 0.999, 1000), 1000u);  // w^3 underflows
}

TEST(RigidMotion, TooFewPointsIsAFailureNotAPose) {
  const Problem p = make_problem(3, 5, 0.0, 0.0);
  RansacOptions options;
  options.min_inliers = 10;
  const RigidMotionResult r = estimate_rigid_motion(p.from, p.to, options);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("5 point pairs"), std::string::npos) << r.failure;
  EXPECT_TRUE(r.T_to_from.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_EQ(r.inlier_mask, std::vector<std::uint8_t>(5, 0));

  const std::vector<Eigen::Vector3d> none;
  EXPECT_FALSE(estimate_rigid_motion(none, none, {}).ok);
}

TEST(RigidMotion, PureOutliersAreAFailure) {
  const Problem p = make_problem(4, 200, 0.0, 1.0);  // every target random
  RansacOptions options;
  options.min_inliers = 20;
  options.inlier_threshold_m = 0.01;
  const RigidMotionResult r = estimate_rigid_motion(p.from, p.to, options);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("inliers"), std::string::npos) << r.failure;
  EXPECT_EQ(r.iterations, options.max_iterations);
}

TEST(RigidMotion, CollinearPointsAreAFailure) {
  std::vector<Eigen::Vector3d> line;
  for (int k = 0; k < 50; ++k) {
    line.emplace_back(0.1 * k, 0.05 * k, 1.0 + 0.02 * k);
  }
  const RigidMotionResult r = estimate_rigid_motion(line, line, {});
  EXPECT_FALSE(r.ok);
}

TEST(RigidMotion, UnequalCountsAreACallersError) {
  const std::vector<Eigen::Vector3d> a(10, Eigen::Vector3d::Zero()), b(9, Eigen::Vector3d::Zero());
  EXPECT_THROW(estimate_rigid_motion(a, b, {}), Error);
}

}  // namespace
}  // namespace vkslam
