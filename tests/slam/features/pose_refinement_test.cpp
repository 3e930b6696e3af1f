// The reprojection refinement of a frame's pose (slam/features/pose_refinement.hpp) on fresh
// random scenes: exact on noise-free views, a minimum of the whitened cost as this test computes
// it itself, better than depth-weighted 3D-3D alignment on a far patch, chi-square rejection of
// moving points, its failure paths, and the pair noise that 3D-3D RANSAC tests inliers by.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "slam/features/pose_refinement.hpp"
#include "slam/features/rigid_motion.hpp"
#include "support/random.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

using slam::DepthObservation;
using slam::refine_pose_by_reprojection;

const slam::Intrinsics kCamera{481.2, 480.0, 319.5, 239.5, 640, 480};

std::uint64_t fresh_seed64() {
  const std::uint64_t high = test::fresh_seed();
  return (high << 32) | test::fresh_seed();
}

Eigen::Isometry3d random_motion(std::mt19937_64& rng, double max_angle_rad, double max_t_m) {
  std::uniform_real_distribution<double> unit(-1, 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(max_angle_rad * unit(rng), axis).toRotationMatrix();
  T.translation() = max_t_m * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  return T;
}

// The test's own camera model and noise model, written apart from the code under test.
Eigen::Vector2d project(const Eigen::Vector3d& X) {
  return {kCamera.fx * X.x() / X.z() + kCamera.cx, kCamera.fy * X.y() / X.z() + kCamera.cy};
}

double axial_sigma(double z) {
  return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
}

struct Views {
  std::vector<DepthObservation> frame, keyframe;
};

// Keyframe points in [u0, u1] x [v0, v1] pixels at depths [z0, z1], seen again by a frame with
// keyframe_from_frame = T; those out of the frame's picture are drawn again. The pixels get
// N(0, pixel_sigma) and the depths the axial noise times `depth_noise`.
Views make_views(std::mt19937_64& rng, const Eigen::Isometry3d& T, std::size_t n, double u0,
                 double u1, double v0, double v1, double z0, double z1, double pixel_sigma = 0,
                 double depth_noise = 0) {
  std::uniform_real_distribution<double> u(u0, u1), v(v0, v1), z(z0, z1);
  std::uniform_int_distribution<int> octave(0, 3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Views views;
  while (views.frame.size() < n) {
    const double ku = u(rng), kv = v(rng), kz = z(rng);
    const Eigen::Vector3d P((ku - kCamera.cx) * kz / kCamera.fx,
                            (kv - kCamera.cy) * kz / kCamera.fy, kz);
    const Eigen::Vector3d X = T.inverse() * P;
    if (X.z() < 0.3) {
      continue;
    }
    const Eigen::Vector2d p = project(X);
    if (p.x() < 0 || p.y() < 0 || p.x() > 639 || p.y() > 479) {
      continue;
    }
    DepthObservation here{p, X.z(), octave(rng)}, there{{ku, kv}, kz, octave(rng)};
    for (DepthObservation* o : {&here, &there}) {
      o->pixel += pixel_sigma * Eigen::Vector2d(gauss(rng), gauss(rng));
      o->depth_m += depth_noise * axial_sigma(o->depth_m) * gauss(rng);
    }
    views.frame.push_back(here);
    views.keyframe.push_back(there);
  }
  return views;
}

// The whitened cost the refinement minimises, as this test reads pose_refinement.hpp: pixel
// sigma 1 px x 1.2^octave in each view; depth sigma the axial model of each depth and each
// view's slope times its pixel sigma; the two views' variances added.
double cost(const Views& views, const Eigen::Isometry3d& keyframe_from_frame) {
  double sum = 0;
  for (std::size_t i = 0; i < views.frame.size(); ++i) {
    const DepthObservation& a = views.frame[i];
    const DepthObservation& b = views.keyframe[i];
    const Eigen::Vector3d P((b.pixel.x() - kCamera.cx) * b.depth_m / kCamera.fx,
                            (b.pixel.y() - kCamera.cy) * b.depth_m / kCamera.fy, b.depth_m);
    const Eigen::Vector3d X = keyframe_from_frame.inverse() * P;
    const double pa = std::pow(1.2, a.octave), pb = std::pow(1.2, b.octave);
    const double sp2 = pa * pa + pb * pb;
    const double sz2 = std::pow(axial_sigma(a.depth_m), 2) + std::pow(axial_sigma(b.depth_m), 2) +
                       std::pow(a.depth_slope * pa, 2) + std::pow(b.depth_slope * pb, 2);
    sum += (project(X) - a.pixel).squaredNorm() / sp2 + std::pow(X.z() - a.depth_m, 2) / sz2;
  }
  return sum;
}

double translation_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180 /
         std::numbers::pi;
}

TEST(PoseRefinement, NoiseFreeViewsGiveTheMotionExactly) {
  const std::uint64_t seed = fresh_seed64();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = random_motion(rng, 0.3, 0.3);
    const Views views = make_views(rng, T, 120, 0, 639, 0, 479, 0.6, 5.0);
    const Eigen::Isometry3d start = random_motion(rng, 0.05, 0.05) * T;
    const auto r = refine_pose_by_reprojection(kCamera, views.frame, views.keyframe, start);
    ASSERT_TRUE(r.ok) << "trial " << trial;
    EXPECT_LT(translation_error(r.keyframe_from_frame, T), 1e-7) << "trial " << trial;
    EXPECT_LT(rotation_error_deg(r.keyframe_from_frame, T), 1e-6) << "trial " << trial;
    EXPECT_EQ(r.inliers, views.frame.size()) << "trial " << trial;
    EXPECT_LT(r.inlier_chi2_mean, 1e-12) << "trial " << trial;
  }
}

// Pairs whose second view is another keyframe (tracking against several at once): with that
// view's pose relative to the keyframe, noise-free pairs from both give the motion exactly; read
// as if seen from the keyframe itself, the other view's pairs pull the pose away.
TEST(PoseRefinement, PairsSeenFromAnotherKeyframeUseItsPose) {
  const std::uint64_t seed = fresh_seed64();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Isometry3d T = random_motion(rng, 0.2, 0.2);      // keyframe_from_frame
    const Eigen::Isometry3d other = random_motion(rng, 0.2, 0.3);  // keyframe_from_other
    Views views = make_views(rng, T, 60, 0, 639, 0, 479, 0.6, 5.0);
    const Views seen_by_other = make_views(rng, other.inverse() * T, 60, 0, 639, 0, 479, 0.6, 5.0);
    std::vector<Eigen::Isometry3d> observers(views.frame.size(), Eigen::Isometry3d::Identity());
    for (std::size_t i = 0; i < seen_by_other.frame.size(); ++i) {
      views.frame.push_back(seen_by_other.frame[i]);
      views.keyframe.push_back(seen_by_other.keyframe[i]);
      observers.push_back(other);
    }
    const Eigen::Isometry3d start = random_motion(rng, 0.03, 0.03) * T;
    const auto r =
        refine_pose_by_reprojection(kCamera, views.frame, views.keyframe, start, {}, {}, observers);
    ASSERT_TRUE(r.ok) << "trial " << trial;
    EXPECT_LT(translation_error(r.keyframe_from_frame, T), 1e-7) << "trial " << trial;
    EXPECT_LT(rotation_error_deg(r.keyframe_from_frame, T), 1e-6) << "trial " << trial;
    EXPECT_EQ(r.inliers, views.frame.size()) << "trial " << trial;
    const auto blind = refine_pose_by_reprojection(kCamera, views.frame, views.keyframe, start);
    EXPECT_TRUE(!blind.ok || blind.inliers < views.frame.size() ||
                translation_error(blind.keyframe_from_frame, T) > 1e-3)
        << "trial " << trial;
  }
}

TEST(PoseRefinement, EndsAtAMinimumOfTheWhitenedCost) {
  const std::uint64_t seed = fresh_seed64();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  const Eigen::Isometry3d T = random_motion(rng, 0.2, 0.2);
  // Noise well under the sigmas the refinement assumes, so that no pair comes near chi-square 7.8
  // and the inliers (all of them) are the pairs the last steps minimised over.
  Views views = make_views(rng, T, 200, 0, 639, 0, 479, 0.6, 5.0, 0.3, 0.5);
  std::uniform_real_distribution<double> slope(0.0, 0.02);
  for (std::size_t i = 0; i < views.frame.size(); ++i) {
    views.frame[i].depth_slope = slope(rng);
    views.keyframe[i].depth_slope = slope(rng);
  }
  const auto r = refine_pose_by_reprojection(kCamera, views.frame, views.keyframe, T);
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.inliers, views.frame.size());
  Views inliers;
  for (std::size_t i = 0; i < views.frame.size(); ++i) {
    if (r.inlier_mask[i]) {
      inliers.frame.push_back(views.frame[i]);
      inliers.keyframe.push_back(views.keyframe[i]);
    }
  }
  const double at_minimum = cost(inliers, r.keyframe_from_frame);
  EXPECT_NEAR(r.inlier_chi2_mean, at_minimum / double(r.inliers), 1e-9 * at_minimum);
  for (int axis = 0; axis < 6; ++axis) {
    for (double step : {-1e-4, 1e-4}) {
      Eigen::Isometry3d moved = r.keyframe_from_frame;
      if (axis < 3) {
        moved.translation()[axis] += step;
      } else {
        moved.linear() =
            Eigen::AngleAxisd(step, Eigen::Vector3d::Unit(axis - 3)).toRotationMatrix() *
            moved.linear();
      }
      EXPECT_GT(cost(inliers, moved), at_minimum) << "axis " << axis << " step " << step;
    }
  }
}

TEST(PoseRefinement, PinsTheTranslationThatA3dFitTradesForRotationOnAFarPatch) {
  const std::uint64_t seed = fresh_seed64();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  double fit_error = 0, refined_error = 0;
  const int trials = 120;  // the mean over 30 left the halving to chance in 1 run of 200
  for (int trial = 0; trial < trials; ++trial) {
    // Camera shake, and 80 points on a wall 4.2-4.7 m away in a 100 x 110 pixel patch: what is
    // left of a frame once the people in front of the camera are removed.
    const Eigen::Isometry3d T = random_motion(rng, 0.01, 0.01);
    const Views views = make_views(rng, T, 80, 200, 300, 30, 140, 4.2, 4.7, 0.5, 1.0);
    std::vector<Eigen::Vector3d> from, to;
    std::vector<double> weights;
    for (std::size_t i = 0; i < views.frame.size(); ++i) {
      const auto back = [](const DepthObservation& o) {
        return Eigen::Vector3d((o.pixel.x() - kCamera.cx) * o.depth_m / kCamera.fx,
                               (o.pixel.y() - kCamera.cy) * o.depth_m / kCamera.fy, o.depth_m);
      };
      from.push_back(back(views.frame[i]));
      to.push_back(back(views.keyframe[i]));
      weights.push_back(1.0 / (std::pow(axial_sigma(views.frame[i].depth_m), 2) +
                               std::pow(axial_sigma(views.keyframe[i].depth_m), 2)));
    }
    const Eigen::Isometry3d fit = slam::fit_rigid_weighted(from, to, weights);
    const auto r = refine_pose_by_reprojection(kCamera, views.frame, views.keyframe, fit);
    ASSERT_TRUE(r.ok) << "trial " << trial;
    fit_error += translation_error(fit, T) / trials;
    refined_error += translation_error(r.keyframe_from_frame, T) / trials;
  }
  EXPECT_LT(refined_error, 0.5 * fit_error)
      << "mean translation error: 3D fit " << fit_error << " m, refined " << refined_error << " m";
  EXPECT_LT(refined_error, 0.05);
}

TEST(PoseRefinement, RejectsPointsThatMovedByChiSquare) {
  const std::uint64_t seed = fresh_seed64();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  const Eigen::Isometry3d T = random_motion(rng, 0.1, 0.1);
  Views views = make_views(rng, T, 300, 0, 639, 0, 479, 0.6, 4.0, 0.5, 1.0);
  // A third of the points belong to a walker who moved 10 cm between the views: displaced in the
  // frame by 10 cm at their depth (12-80 px), at least 4.9 sigma even at octave 3.
  std::vector<bool> moved(views.frame.size(), false);
  for (std::size_t i = 0; i < views.frame.size(); i += 3) {
    moved[i] = true;
    views.frame[i].pixel.x() += 0.1 * kCamera.fx / views.frame[i].depth_m;
  }
  // The start: the motion a little off, every pair an inlier (as if RANSAC had let them in).
  const Eigen::Isometry3d start = random_motion(rng, 0.005, 0.005) * T;
  const auto r = refine_pose_by_reprojection(kCamera, views.frame, views.keyframe, start);
  ASSERT_TRUE(r.ok);
  std::size_t moved_kept = 0, still_dropped = 0;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    moved_kept += moved[i] && r.inlier_mask[i];
    still_dropped += !moved[i] && !r.inlier_mask[i];
  }
  EXPECT_EQ(moved_kept, 0u);
  EXPECT_LE(still_dropped, 15u);  // chi-square 7.8 with 3 dof drops 5% of true pairs
  EXPECT_LT(translation_error(r.keyframe_from_frame, T), 0.01);
  EXPECT_LT(rotation_error_deg(r.keyframe_from_frame, T), 0.2);
}

TEST(PoseRefinement, PairNoiseIsTheModelsSigmasAlongAndAcrossTheRay) {
  const std::uint64_t seed = fresh_seed64();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479), z(0.5, 5.0), slope(0, 0.02);
  std::uniform_int_distribution<int> octave(0, 7);
  for (int trial = 0; trial < 50; ++trial) {
    const DepthObservation a{{u(rng), v(rng)}, z(rng), octave(rng), slope(rng)};
    const DepthObservation b{{u(rng), v(rng)}, z(rng), octave(rng), slope(rng)};
    double along2 = 0, across2 = 0;
    for (const DepthObservation& o : {a, b}) {
      const double pixel = std::pow(1.2, o.octave);
      // The depth sigma is along the optical axis; along the ray it grows as the ray's length
      // per unit depth, the norm of (x/z, y/z, 1).
      const Eigen::Vector3d ray((o.pixel.x() - kCamera.cx) / kCamera.fx,
                                (o.pixel.y() - kCamera.cy) / kCamera.fy, 1.0);
      along2 += (std::pow(axial_sigma(o.depth_m), 2) + std::pow(o.depth_slope * pixel, 2)) *
                ray.squaredNorm();
      across2 += std::pow(pixel * o.depth_m * 2 / (kCamera.fx + kCamera.fy), 2);
    }
    const slam::PairNoise n = slam::pair_noise(kCamera, a, b);
    EXPECT_NEAR(n.along_ray_m, std::sqrt(along2), 1e-12 * std::sqrt(along2));
    EXPECT_NEAR(n.across_ray_m, std::sqrt(across2), 1e-12 * std::sqrt(across2));
  }
}

// Seated people in front of a far wall: the wall's depths are noisy (2-4 cm at 3.5-5 m), the
// people's precise (2-4 mm at 1-1.6 m), and the people moved between the views. A 3 cm
// threshold keeps all of the people and a fifth of the wall, so RANSAC follows the people,
// and the refinement from there stays 5 cm off; within each pair's own noise the wall holds the
// most inliers, and RANSAC and the refinement find the camera.
TEST(PoseRefinement, RansacWithinPairNoiseFollowsAFarWallNotNearMovers) {
  for (int trial = 0; trial < 5; ++trial) {
    const std::uint64_t seed = fresh_seed64();
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 rng(seed);
    const Eigen::Isometry3d T = random_motion(rng, 0.05, 0.05);
    // The people moved by `moved` (2 deg about their own middle, and 5 cm) in the keyframe, so
    // their pairs follow keyframe_from_frame = moved^-1 T.
    Eigen::Isometry3d moved = Eigen::Isometry3d::Identity();
    moved.linear() =
        Eigen::AngleAxisd(2 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    moved.translation() =
        Eigen::Vector3d(0.03, 0.0, 0.04) +
        (Eigen::Matrix3d::Identity() - moved.linear()) * Eigen::Vector3d(0, 0, 1.3);
    const Views wall = make_views(rng, T, 240, 0, 639, 0, 479, 3.5, 5.0, 1.0, 1.0);
    const Eigen::Isometry3d people_motion = moved.inverse() * T;
    const Views people =
        make_views(rng, people_motion, 160, 200, 440, 120, 400, 1.0, 1.6, 1.0, 1.0);
    std::vector<Eigen::Vector3d> from, to;
    std::vector<slam::PairNoise> noise;
    for (const Views* views : {&wall, &people}) {
      for (std::size_t i = 0; i < views->frame.size(); ++i) {
        const DepthObservation& a = views->frame[i];
        const DepthObservation& b = views->keyframe[i];
        from.push_back(slam::back_project(kCamera, a.pixel.x(), a.pixel.y(), a.depth_m));
        to.push_back(slam::back_project(kCamera, b.pixel.x(), b.pixel.y(), b.depth_m));
        noise.push_back(slam::pair_noise(kCamera, a, b));
      }
    }
    slam::RansacOptions options;
    options.seed = seed;
    const auto metric = slam::estimate_rigid_motion(from, to, options);
    const auto within_noise = slam::estimate_rigid_motion(from, to, options, {}, noise);
    ASSERT_TRUE(metric.ok && within_noise.ok);
    // Then the refinement, from each RANSAC's pose and inliers, as feature odometry runs it.
    std::vector<DepthObservation> here = wall.frame, there = wall.keyframe;
    here.insert(here.end(), people.frame.begin(), people.frame.end());
    there.insert(there.end(), people.keyframe.begin(), people.keyframe.end());
    const auto refined_metric =
        refine_pose_by_reprojection(kCamera, here, there, metric.T_to_from, metric.inlier_mask);
    const auto refined = refine_pose_by_reprojection(kCamera, here, there, within_noise.T_to_from,
                                                     within_noise.inlier_mask);
    ASSERT_TRUE(refined_metric.ok && refined.ok);
    EXPECT_LT(translation_error(refined.keyframe_from_frame, T), 0.02);
    EXPECT_LT(rotation_error_deg(refined.keyframe_from_frame, T), 0.25);
    EXPECT_GT(translation_error(refined_metric.keyframe_from_frame, T), 0.03);
    std::size_t wall_kept = 0, people_kept = 0;
    for (std::size_t i = 0; i < from.size(); ++i) {
      (i < wall.frame.size() ? wall_kept : people_kept) += within_noise.inlier_mask[i];
    }
    EXPECT_GE(wall_kept, 216u);  // 90%: chi-square 7.8 with 3 dof drops 5% of true pairs
    EXPECT_LE(people_kept, 8u);
  }
}

TEST(PoseRefinement, RansacRefusesNoiseThatIsNotPositiveOrDoesNotMatch) {
  const std::vector<Eigen::Vector3d> points{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 2}};
  const std::vector<slam::PairNoise> good(4, {0.01, 0.01}), short_list(3, {0.01, 0.01});
  std::vector<slam::PairNoise> zero = good;
  zero[2].across_ray_m = 0;
  EXPECT_NO_THROW(slam::estimate_rigid_motion(points, points, {}, {}, good));
  EXPECT_THROW(slam::estimate_rigid_motion(points, points, {}, {}, short_list), Error);
  EXPECT_THROW(slam::estimate_rigid_motion(points, points, {}, {}, zero), Error);
}

TEST(PoseRefinement, GivesUpWithTooFewInliersAndKeepsTheStart) {
  const std::uint64_t seed = fresh_seed64();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  const Eigen::Isometry3d T = random_motion(rng, 0.1, 0.1);
  Views views = make_views(rng, T, 40, 0, 639, 0, 479, 0.6, 4.0);
  // Half of them mismatched: 40-80 px off, each its own way.
  std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi), length(40, 80);
  for (std::size_t i = 0; i < views.frame.size(); i += 2) {
    const double a = angle(rng), l = length(rng);
    views.frame[i].pixel += l * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  slam::PoseRefinementOptions options;
  options.min_inliers = 25;
  const auto r = refine_pose_by_reprojection(kCamera, views.frame, views.keyframe, T, {}, options);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_TRUE(r.keyframe_from_frame.isApprox(T));
  options.min_inliers = 20;
  EXPECT_TRUE(refine_pose_by_reprojection(kCamera, views.frame, views.keyframe, T, {}, options).ok);
}

TEST(PoseRefinement, RefusesUnequalInputs) {
  const std::vector<DepthObservation> three(3), two(2);
  const std::vector<std::uint8_t> flags(2, 1);
  EXPECT_THROW(refine_pose_by_reprojection(kCamera, three, two, Eigen::Isometry3d::Identity()),
               Error);
  EXPECT_THROW(
      refine_pose_by_reprojection(kCamera, three, three, Eigen::Isometry3d::Identity(), flags),
      Error);
  const std::vector<Eigen::Isometry3d> observers(2, Eigen::Isometry3d::Identity());
  EXPECT_THROW(refine_pose_by_reprojection(kCamera, three, three, Eigen::Isometry3d::Identity(), {},
                                           {}, observers),
               Error);
}

}  // namespace
}  // namespace vkslam
