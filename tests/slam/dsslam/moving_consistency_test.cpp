// DS-SLAM's moving-consistency check: the epipolar distance and the moving flags against an
// independent construction (the epipolar line as the projection of the first view's ray) on
// correspondences from a known two-view geometry; the homography's transfer distance against the
// rotated ray; the choice between the two on a still camera (where the fundamental matrix lets
// walkers through) and on one with parallax; and the whole check (corners, flow, F by RANSAC) on
// a rendered walking pair, where the moving points lie on the people.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>
#include "slam/datasets/tum_rgbd.hpp"
#include "slam/dsslam/moving_consistency.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "support/cli.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

namespace fs = std::filesystem;
using slam::dsslam::classify_moving;
using slam::dsslam::classify_pairs;
using slam::dsslam::epipolar_distance;
using slam::dsslam::MotionModel;
using slam::dsslam::MotionTest;
using slam::dsslam::MovingCheckOptions;
using slam::dsslam::MovingCheckResult;
using slam::dsslam::transfer_distance;

cv::Matx33d to_matx(const Eigen::Matrix3d& m) {
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      out(r, c) = m(r, c);
    }
  }
  return out;
}

struct TwoViews {
  Eigen::Matrix3d K;
  Eigen::Matrix3d R;  // camera 2 from camera 1
  Eigen::Vector3d t;
  Eigen::Vector2d project2(const Eigen::Vector3d& x1) const {
    const Eigen::Vector3d p = K * (R * x1 + t);
    return p.head<2>() / p.z();
  }
  Eigen::Vector2d project1(const Eigen::Vector3d& x1) const {
    const Eigen::Vector3d p = K * x1;
    return p.head<2>() / p.z();
  }
  cv::Matx33d fundamental() const {
    Eigen::Matrix3d tx;
    tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
    return to_matx(K.inverse().transpose() * tx * R * K.inverse());
  }
  // The distance of q from the line through the projections of two points on pixel p's ray.
  double line_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& q) const {
    const Eigen::Vector3d ray = K.inverse() * Eigen::Vector3d(p.x(), p.y(), 1.0);
    const Eigen::Vector2d a = project2(ray * 1.0), b = project2(ray * 8.0);
    const Eigen::Vector2d d = (b - a).normalized();
    const Eigen::Vector2d n(-d.y(), d.x());
    return std::abs(n.dot(q - a));
  }
};

TwoViews random_views(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  TwoViews v;
  v.K << 240.6 + 20 * u(rng), 0, 159.5 + 5 * u(rng), 0, 240 + 20 * u(rng), 119.5 + 5 * u(rng), 0, 0,
      1;
  v.R = (Eigen::AngleAxisd(0.05 * u(rng), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(0.05 * u(rng), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(0.05 * u(rng), Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
  v.t = Eigen::Vector3d(0.1 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
  if (v.t.norm() < 0.02) {
    v.t.x() += 0.05;
  }
  return v;
}

TEST(MovingConsistency, EpipolarDistanceMatchesTheProjectedRay) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const TwoViews v = random_views(rng);
    const cv::Matx33d F = v.fundamental();
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector2d p(160 + 150 * u(rng), 120 + 110 * u(rng));
      const Eigen::Vector2d q(160 + 150 * u(rng), 120 + 110 * u(rng));
      const double expected = v.line_distance(p, q);
      const double got =
          epipolar_distance(F, cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())),
                            cv::Point2f(static_cast<float>(q.x()), static_cast<float>(q.y())));
      // The points are floats: a few thousandths of a pixel of rounding.
      EXPECT_NEAR(got, expected, 1e-3 + 1e-5 * expected) << trial << " " << k;
    }
  }
}

TEST(MovingConsistency, PointsOnAMovingObjectAreFlaggedStaticOnesAreNot) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    const TwoViews v = random_views(rng);
    std::vector<cv::Point2f> previous, current;
    std::vector<bool> on_object;
    const Eigen::Vector3d object_motion(0.2 * u(rng), 0.2 * u(rng), 0.1 * u(rng));
    for (int k = 0; k < 300; ++k) {
      const bool moving = k % 3 == 0;
      const Eigen::Vector3d x1(1.5 * u(rng), 1.0 * u(rng), 2.5 + 1.5 * u(rng));
      // The object moved between the frames: camera 2 sees it displaced.
      const Eigen::Vector3d seen = moving ? Eigen::Vector3d(x1 + object_motion) : x1;
      const Eigen::Vector2d p = v.project1(x1), q = v.project2(seen);
      previous.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      current.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
      on_object.push_back(moving);
    }
    std::vector<double> distances;
    const auto flags = classify_moving(v.fundamental(), previous, current, 1.0, &distances);
    ASSERT_EQ(flags.size(), previous.size());
    int flagged_on_object = 0, objects = 0;
    for (std::size_t k = 0; k < flags.size(); ++k) {
      const double expected =
          v.line_distance({previous[k].x, previous[k].y}, {current[k].x, current[k].y});
      EXPECT_NEAR(distances[k], expected, 1e-3 + 1e-5 * expected);
      if (!on_object[k]) {
        EXPECT_FALSE(flags[k]) << "static point " << k << " at " << distances[k] << " px";
      } else {
        ++objects;
        flagged_on_object += flags[k];
        // Flagged exactly when the independent distance exceeds the threshold (away from it).
        if (std::abs(expected - 1.0) > 0.01) {
          EXPECT_EQ(static_cast<bool>(flags[k]), expected > 1.0) << k;
        }
      }
    }
    // A displacement of up to 0.3 m at 1-4 m moves most points off their lines (not those it
    // moves along them).
    EXPECT_GT(flagged_on_object, objects / 2) << trial;
  }
}

cv::Point2f to_cv(const Eigen::Vector2d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y())};
}

TEST(MovingConsistency, TransferDistanceMatchesTheRotatedRay) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    TwoViews v = random_views(rng);
    v.t.setZero();  // a turning camera: H = K R K^-1 maps every point, whatever its depth
    const cv::Matx33d h = to_matx(v.K * v.R * v.K.inverse());
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d x1(1.5 * u(rng), 1.0 * u(rng), 2.5 + 1.5 * u(rng));
      const Eigen::Vector2d p = v.project1(x1), seen = v.project2(x1);
      const Eigen::Vector2d q = seen + Eigen::Vector2d(3 * u(rng), 3 * u(rng));
      const double expected = (q - seen).norm();
      EXPECT_NEAR(transfer_distance(h, to_cv(p), to_cv(q)), expected, 1e-3) << trial << " " << k;
    }
  }
}

// A still camera watching a walker: the static points keep their pixels (and some noise), the
// walker's move 3 px along one direction. Every F = [e]x with e at infinity along that direction
// explains both, so the epipolar test lets the walker through; the homography (the identity)
// does not.
struct StillCameraPairs {
  MovingCheckResult pairs;
  std::vector<bool> on_walker;
};

StillCameraPairs still_camera_with_a_walker(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0.0, 0.05);
  StillCameraPairs out;
  const double angle = 3.14159 * u(rng);
  const Eigen::Vector2d step(3 * std::cos(angle), 3 * std::sin(angle));
  for (int k = 0; k < 240; ++k) {
    const bool walker = k % 5 == 0;
    const Eigen::Vector2d p(320 + 300 * u(rng), 240 + 220 * u(rng));
    const Eigen::Vector2d q =
        p + (walker ? step : Eigen::Vector2d::Zero()) + Eigen::Vector2d(noise(rng), noise(rng));
    out.pairs.previous.push_back(to_cv(p));
    out.pairs.current.push_back(to_cv(q));
    out.on_walker.push_back(walker);
  }
  return out;
}

TEST(MovingConsistency, AStillCamerasWalkerIsCaughtByTheHomography) {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 5; ++trial) {
    StillCameraPairs scene = still_camera_with_a_walker(rng);
    classify_pairs(scene.pairs);
    ASSERT_EQ(scene.pairs.model, MotionModel::Homography);
    EXPECT_GT(scene.pairs.homography_support, 0.75);
    for (std::size_t k = 0; k < scene.on_walker.size(); ++k) {
      EXPECT_EQ(static_cast<bool>(scene.pairs.moving[k]), scene.on_walker[k]) << trial << " " << k;
      const cv::Point2f flow = scene.pairs.current[k] - scene.pairs.previous[k];
      EXPECT_NEAR(scene.pairs.distance_px[k], std::hypot(flow.x, flow.y), 0.2) << trial << " " << k;
    }
  }
}

TEST(MovingConsistency, AStillCamerasWalkerFitsAnEpipolarGeometry) {
  // Why the homography is needed: with the epipole at infinity along the walker's step, F = [e]x
  // puts every pair, walker or not, on its epipolar line, so the epipolar test sees nothing move.
  std::mt19937 rng(16);
  const StillCameraPairs scene = still_camera_with_a_walker(rng);
  cv::Point2f step;
  for (std::size_t k = 0; k < scene.on_walker.size(); ++k) {
    if (scene.on_walker[k]) {
      step = scene.pairs.current[k] - scene.pairs.previous[k];
      break;
    }
  }
  const cv::Matx33d F(0, 0, step.y, 0, 0, -step.x, -step.y, step.x, 0);  // [(step, 0)]x
  std::vector<double> distances;
  const auto moving =
      classify_moving(F, scene.pairs.previous, scene.pairs.current, 1.0, &distances);
  for (std::size_t k = 0; k < moving.size(); ++k) {
    EXPECT_FALSE(moving[k]) << k << " at " << distances[k] << " px";
  }
  MovingCheckResult epipolar = scene.pairs;
  MovingCheckOptions options;
  options.test = MotionTest::Epipolar;
  classify_pairs(epipolar, options);
  EXPECT_EQ(epipolar.model, MotionModel::Fundamental);
  EXPECT_FALSE(epipolar.has_homography);
}

TEST(MovingConsistency, ParallaxKeepsTheEpipolarTest) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    TwoViews v = random_views(rng);
    // 15 cm at 1-4 m: many pixels of parallax.
    v.t = Eigen::Vector3d(0.15, 0.05 * u(rng), 0.05 * u(rng));
    MovingCheckResult pairs;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d x1(1.5 * u(rng), 1.0 * u(rng), 2.5 + 1.5 * u(rng));
      pairs.previous.push_back(to_cv(v.project1(x1)));
      pairs.current.push_back(to_cv(v.project2(x1)));
    }
    classify_pairs(pairs);
    ASSERT_EQ(pairs.model, MotionModel::Fundamental) << pairs.homography_support;
    EXPECT_LT(pairs.homography_support, 0.5);
    std::vector<double> expected;
    classify_moving(v.fundamental(), pairs.previous, pairs.current, 1.0, &expected);
    for (std::size_t k = 0; k < pairs.moving.size(); ++k) {
      EXPECT_FALSE(pairs.moving[k]) << k << " at " << pairs.distance_px[k] << " px";
      EXPECT_LT(expected[k], 0.01);
    }
  }
}

TEST(MovingConsistency, FewerThanEightPairsAreNotChecked) {
  MovingCheckResult pairs;
  for (int k = 0; k < 7; ++k) {
    pairs.previous.emplace_back(10.0f * k, 5.0f * k);
    pairs.current.emplace_back(10.0f * k + 3, 5.0f * k);
  }
  classify_pairs(pairs);
  EXPECT_FALSE(pairs.checked());
  EXPECT_EQ(pairs.moving, std::vector<std::uint8_t>(7, 0));
  pairs.current.pop_back();
  EXPECT_THROW(classify_pairs(pairs), Error);
}

TEST(MovingConsistency, DifferentLengthsAreAnError) {
  EXPECT_THROW(classify_moving(cv::Matx33d::eye(), {{1, 2}}, {}, 1.0, nullptr), Error);
}

TEST(MovingConsistency, MovingPointsOfARenderedPairLieOnThePeople) {
  const test::TempDir dir;
  synth::WorldConfig config;
  config.camera = {481.2 / 2, 480.0 / 2, 159.5, 119.5, 320, 240};
  config.frames = 6;
  config.people = 2;
  config.motion = synth::Motion::Xyz;
  config.people_action = synth::PeopleAction::Pacing;
  config.noise = true;
  config.seed = 3;
  slam::write_synthetic_sequence(test::context(), config, dir / "seq", true);
  const slam::TumRgbdDataset dataset(dir / "seq");
  int moving_on_people = 0, moving = 0, static_on_people = 0, statics = 0;
  for (std::size_t i = 1; i < dataset.size(); ++i) {
    const slam::RgbdFrame a = dataset.frame(i - 1), b = dataset.frame(i);
    cv::Mat ga, gb;
    cv::cvtColor(a.rgb, ga, cv::COLOR_BGR2GRAY);
    cv::cvtColor(b.rgb, gb, cv::COLOR_BGR2GRAY);
    const auto start = std::chrono::steady_clock::now();
    const auto r = slam::dsslam::moving_consistency_check(ga, gb);
    const double wall_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(r.checked());
    EXPECT_GT(r.corners, 100u);
    // Each stage took some time, and together no more than the whole check.
    EXPECT_GT(r.corners_ms, 0);
    EXPECT_GT(r.flow_ms, 0);
    EXPECT_GT(r.models_ms, 0);
    EXPECT_LE(r.corners_ms + r.flow_ms + r.models_ms, wall_ms);
    cv::Mat people;  // a few pixels round the people: flow at their outline counts as theirs
    cv::dilate(b.mask, people, cv::Mat::ones(7, 7, CV_8U));
    for (std::size_t k = 0; k < r.current.size(); ++k) {
      const cv::Point p(cvRound(r.current[k].x), cvRound(r.current[k].y));
      const bool on = people.at<std::uint8_t>(p) != 0;
      if (r.moving[k]) {
        ++moving;
        moving_on_people += on;
      } else {
        ++statics;
        static_on_people += on;
      }
    }
  }
  ASSERT_GT(moving, 20);
  // Most moving points are on the people (the rest: flow errors at occlusions and noise), and a
  // moving point is far likelier to be on a person than a static one.
  const double moving_share = static_cast<double>(moving_on_people) / moving;
  const double static_share = static_cast<double>(static_on_people) / statics;
  EXPECT_GT(moving_share, 0.5) << moving_on_people << " of " << moving;
  EXPECT_GT(moving_share, 2.5 * static_share) << static_on_people << " of " << statics;
}

}  // namespace
}  // namespace vkslam
