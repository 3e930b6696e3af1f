#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pipelines/synth/reference.hpp"
#include "pipelines/synth/renderer.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

using synth::Capsule;
using synth::SyntheticRenderer;
using synth::WorldConfig;

WorldConfig small_world(std::uint32_t seed, std::uint32_t people, bool noise) {
  WorldConfig config;
  config.camera = {481.2 / 4, 480.0 / 4, 159.5 / 2, 119.5 / 2, 160, 120};
  config.seed = seed;
  config.people = people;
  config.noise = noise;
  return config;
}

// A random camera inside the room looking in a random direction.
glm::dmat4 random_pose(std::mt19937& rng, const synth::Scene& scene) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const glm::dvec3 room(scene.room_size);
  const glm::dvec3 eye(0.5 + u(rng) * (room.x - 1.0), 0.5 + u(rng) * (room.y - 1.0),
                       1.2 + u(rng) * 1.2);
  const double yaw = u(rng) * 6.283, pitch = -0.6 + u(rng) * 0.8, roll = -0.3 + u(rng) * 0.6;
  const glm::dvec3 z(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                     std::sin(pitch));
  glm::dvec3 x = glm::normalize(glm::cross(z, glm::dvec3(0, 0, 1)));
  glm::dvec3 y = glm::cross(z, x);
  const glm::dvec3 xr = std::cos(roll) * x + std::sin(roll) * y;
  const glm::dvec3 yr = -std::sin(roll) * x + std::cos(roll) * y;
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(xr, 0);
  m[1] = glm::dvec4(yr, 0);
  m[2] = glm::dvec4(z, 0);
  m[3] = glm::dvec4(eye, 1);
  return m;
}

// The render kernel against the double-precision reference on random scenes, poses and people.
// GPU and CPU may disagree only on pixels whose ray grazes an edge (single vs double precision).
TEST(SynthRenderer, RenderSceneMatchesTheCpuReference) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 4; ++trial) {
    WorldConfig config = small_world(rng() % 1000, 3, false);
    config.clothes = trial % 2 == 0 ? synth::Clothes::Striped : synth::Clothes::Patterned;
    config.walls = trial / 2 == 0 ? synth::Walls::Patchwork : synth::Walls::Plain;
    SyntheticRenderer renderer(test::context(), config);
    const glm::dmat4 pose = random_pose(rng, renderer.scene());
    const auto people = synth::pose_people(renderer.scene(), 3, synth::PeopleAction::Walking,
                                           (rng() % 1000) / 30.0, 1.0, config.seed);
    renderer.poison_outputs(0xDEADBEEFu);
    const synth::RenderedFrame frame = renderer.render_view(0, pose, people);
    const std::vector<float> depth = renderer.depth_m();
    const std::vector<float> cosine = renderer.cos_incidence();
    const synth::ReferenceView ref =
        synth::render_scene_reference(renderer.scene(), config.camera, pose, people);

    const std::size_t n = depth.size();
    std::size_t depth_off = 0, label_off = 0, color_off = 0, cos_off = 0;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_TRUE(std::isfinite(depth[i])) << "pixel " << i << " unwritten";
      if (std::abs(depth[i] - ref.depth_m[i]) > 1e-4 * (1 + ref.depth_m[i])) {
        ++depth_off;
      }
      if (std::abs(cosine[i] - ref.cos_incidence[i]) > 1e-3) {
        ++cos_off;
      }
      const int x = static_cast<int>(i % config.camera.width);
      const int y = static_cast<int>(i / config.camera.width);
      if (frame.person_id.at<std::uint8_t>(y, x) != ref.label[i]) {
        ++label_off;
      }
      const cv::Vec3b bgr = frame.rgb_bgr.at<cv::Vec3b>(y, x);
      const std::uint32_t r = ref.rgb[i] & 0xFF, g = (ref.rgb[i] >> 8) & 0xFF,
                          b = (ref.rgb[i] >> 16) & 0xFF;
      if (std::abs(int(bgr[2]) - int(r)) > 2 || std::abs(int(bgr[1]) - int(g)) > 2 ||
          std::abs(int(bgr[0]) - int(b)) > 2) {
        ++color_off;
      }
    }
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_LT(depth_off, n / 200) << depth_off << " of " << n << " depths differ";
    EXPECT_LT(cos_off, n / 200);
    EXPECT_LT(label_off, n / 200);
    EXPECT_LT(color_off, n / 50) << color_off << " of " << n << " colours differ";
  }
}

TEST(SynthRenderer, KinectNoiseMatchesTheCpuReference) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (bool noise : {false, true}) {
    const WorldConfig config = small_world(rng() % 1000, 2, noise);
    SyntheticRenderer renderer(test::context(), config);
    renderer.poison_outputs(0xDEADBEEFu);
    const std::uint32_t frame_index = rng() % 500;
    const synth::RenderedFrame frame = renderer.render(frame_index);
    const std::vector<std::uint32_t> expected =
        synth::kinect_noise_reference(renderer.depth_m(), renderer.cos_incidence(), config.camera,
                                      frame_index, noise, config.seed);
    std::size_t exact = 0, zero_mismatch = 0, far_off = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const int x = static_cast<int>(i % config.camera.width);
      const int y = static_cast<int>(i / config.camera.width);
      const int got = frame.depth_u16.at<std::uint16_t>(y, x);
      const int want = static_cast<int>(expected[i]);
      exact += got == want;
      zero_mismatch += (got == 0) != (want == 0);
      far_off += (got != 0 && want != 0 && std::abs(got - want) > 1);
    }
    SCOPED_TRACE(noise ? "noise on" : "noise off");
    // Off by one unit (0.2 mm) where single and double precision round z * 5000 differently.
    EXPECT_GT(exact, expected.size() * 99 / 100);
    EXPECT_LE(zero_mismatch, expected.size() / 1000);
    EXPECT_EQ(far_off, 0u);
  }
}

// The masks cover exactly the pixels where a person is nearer than the room.
TEST(SynthRenderer, MaskCoversExactlyThePixelsWhereAPersonIsNearer) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  WorldConfig config = small_world(rng() % 1000, 2, false);
  SyntheticRenderer renderer(test::context(), config);
  // People walk in and out of view: check frames until two had someone in them (any seed's
  // people cross the view within the first minute).
  std::size_t person_pixels = 0;
  int frames_with_people = 0;
  for (std::uint32_t f = 0; f < 1800 && frames_with_people < 2; f += 20) {
    const std::size_t before = person_pixels;
    const double t = f / config.fps;
    const glm::dmat4 pose = synth::camera_pose(renderer.scene(), config.motion, t, 1.0);
    const auto people =
        synth::pose_people(renderer.scene(), 2, config.people_action, t, 1.0, config.seed);
    renderer.render_view(f, pose, {});
    const std::vector<float> room_depth = renderer.depth_m();
    const synth::RenderedFrame frame = renderer.render_view(f, pose, people);
    const std::vector<float> depth = renderer.depth_m();
    for (std::size_t i = 0; i < depth.size(); ++i) {
      const int x = static_cast<int>(i % config.camera.width);
      const int y = static_cast<int>(i / config.camera.width);
      const bool nearer = depth[i] < room_depth[i];
      ASSERT_EQ(frame.mask.at<std::uint8_t>(y, x) == 255, nearer) << "pixel " << x << "," << y;
      ASSERT_EQ(frame.person_id.at<std::uint8_t>(y, x) != 0, nearer);
      person_pixels += nearer;
    }
    frames_with_people += person_pixels > before;
  }
  EXPECT_EQ(frames_with_people, 2) << "no person was in view: the test checked too little";
}

// Two people pacing before a still camera at 320x240, as in the DS-SLAM tables.
WorldConfig pacing_world(unsigned seed) {
  WorldConfig config = small_world(seed, 2, false);
  config.camera = {481.2 / 2, 480.0 / 2, 159.5, 119.5, 320, 240};
  config.people_action = synth::PeopleAction::Pacing;
  config.motion = synth::Motion::Static;
  return config;
}

// FAST corners (threshold 20) over ten frames 1 s apart: all of them, those on the people, and the
// people's pixels.
struct CornerCount {
  std::size_t all = 0, on_people = 0, person_pixels = 0;
};
CornerCount fast_corners(const WorldConfig& config) {
  SyntheticRenderer renderer(test::context(), config);
  CornerCount count;
  for (std::uint32_t f = 0; f < 300; f += 30) {
    const synth::RenderedFrame frame = renderer.render(f);
    cv::Mat gray;
    cv::cvtColor(frame.rgb_bgr, gray, cv::COLOR_BGR2GRAY);
    std::vector<cv::KeyPoint> corners;
    cv::FAST(gray, corners, 20);
    for (const cv::KeyPoint& k : corners) {
      count.on_people += frame.mask.at<std::uint8_t>(cvRound(k.pt.y), cvRound(k.pt.x)) != 0;
    }
    count.all += corners.size();
    count.person_pixels += static_cast<std::size_t>(cv::countNonZero(frame.mask));
  }
  return count;
}

// What the clothes are for: patterned people give a corner detector more corners than striped
// ones on the same pixels (2.0-2.8 times as many FAST corners over 11 seeds when this was written).
TEST(SynthRenderer, PatternedClothesHoldMoreCornersThanStripedOnes) {
  const unsigned seed = vkslam::test::fresh_seed() % 1000;
  SCOPED_TRACE("seed " + std::to_string(seed));
  WorldConfig config = pacing_world(seed);
  config.clothes = synth::Clothes::Striped;
  const CornerCount striped = fast_corners(config);
  config.clothes = synth::Clothes::Patterned;
  const CornerCount patterned = fast_corners(config);
  ASSERT_GT(striped.person_pixels, 10u * 320 * 240 / 20) << "the people were hardly in view";
  std::printf("corners on people: %zu striped, %zu patterned\n", striped.on_people,
              patterned.on_people);
  EXPECT_GT(2 * patterned.on_people, 3 * striped.on_people)
      << patterned.on_people << " corners on patterned people, " << striped.on_people
      << " on striped";
}

// What plain walls are for: with the walls and ceiling painted, the people in patterned clothes
// hold a larger share of a corner detector's corners, as TUM's walkers do in its office (17-23%
// of the FAST corners on patchwork, 28-37% on plain walls, over 13 seeds when this was written).
TEST(SynthRenderer, PlainWallsLeaveThePeopleALargerShareOfTheCorners) {
  const unsigned seed = vkslam::test::fresh_seed() % 1000;
  SCOPED_TRACE("seed " + std::to_string(seed));
  WorldConfig config = pacing_world(seed);
  config.clothes = synth::Clothes::Patterned;
  config.walls = synth::Walls::Patchwork;
  const CornerCount patchwork = fast_corners(config);
  config.walls = synth::Walls::Plain;
  const CornerCount plain = fast_corners(config);
  ASSERT_GT(patchwork.all, 0u);
  ASSERT_GT(plain.all, 0u);
  const double patchwork_share =
      static_cast<double>(patchwork.on_people) / static_cast<double>(patchwork.all);
  const double plain_share = static_cast<double>(plain.on_people) / static_cast<double>(plain.all);
  std::printf("corners: patchwork %zu (%.1f%% on people), plain %zu (%.1f%% on people)\n",
              patchwork.all, 100 * patchwork_share, plain.all, 100 * plain_share);
  EXPECT_LT(plain.all, patchwork.all);
  EXPECT_GT(plain_share, 1.4 * patchwork_share);
}

TEST(SynthRenderer, SameSeedSameFramesOtherSeedOtherFrames) {
  const WorldConfig a = small_world(5, 2, true);
  SyntheticRenderer first(test::context(), a);
  SyntheticRenderer second(test::context(), a);
  const auto f1 = first.render(7);
  const auto f2 = second.render(7);
  EXPECT_EQ(cv::norm(f1.rgb_bgr, f2.rgb_bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f1.depth_u16, f2.depth_u16, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f1.mask, f2.mask, cv::NORM_INF), 0.0);
  SyntheticRenderer other(test::context(), small_world(6, 2, true));
  EXPECT_GT(cv::norm(f1.rgb_bgr, other.render(7).rgb_bgr, cv::NORM_L1), 0.0);
}

// The sensor model against its definition: on a wall facing the camera, the spread of depth is
// Nguyen et al.'s sigma(z) and about 0.5% of pixels drop out.
TEST(SynthRenderer, DepthNoiseFollowsTheAxialNoiseModel) {
  WorldConfig config = small_world(3, 0, true);
  config.camera = {481.2, 480.0, 319.5, 239.5, 640, 480};
  SyntheticRenderer renderer(test::context(), config);
  const synth::Scene& scene = renderer.scene();
  // Look at the y = D wall from 2.5 m away, above the sofa.
  const glm::dvec3 eye(2.0, scene.room_size.y - 2.5, 1.6);
  glm::dmat4 pose(1.0);
  pose[0] = glm::dvec4(1, 0, 0, 0);
  pose[1] = glm::dvec4(0, 0, -1, 0);
  pose[2] = glm::dvec4(0, 1, 0, 0);
  pose[3] = glm::dvec4(eye, 1);
  const synth::RenderedFrame frame = renderer.render_view(1, pose, {});
  const std::vector<float> depth = renderer.depth_m();
  double sum = 0, sum2 = 0;
  std::size_t count = 0, dropped = 0, considered = 0;
  for (int y = 100; y < 200; ++y) {  // the upper wall, clear of furniture
    for (int x = 200; x < 440; ++x) {
      const double z = depth[static_cast<std::size_t>(y) * 640 + x];
      ASSERT_NEAR(z, 2.5, 1e-4);
      ++considered;
      const int d = frame.depth_u16.at<std::uint16_t>(y, x);
      if (d == 0) {
        ++dropped;
        continue;
      }
      const double e = d / 5000.0 - z;
      sum += e;
      sum2 += e * e;
      ++count;
    }
  }
  const double mean = sum / count;
  const double sd = std::sqrt(sum2 / count - mean * mean);
  const double sigma = 0.0012 + 0.0019 * (2.5 - 0.4) * (2.5 - 0.4);
  EXPECT_NEAR(sd, sigma, 0.1 * sigma);
  EXPECT_NEAR(mean, 0.0, 3 * sigma / std::sqrt(double(count)) + 1e-4);
  EXPECT_NEAR(double(dropped) / considered, 0.005, 0.003);
}

TEST(SynthWorld, CamerasStayInsideTheRoomForEveryMotion) {
  const synth::Scene scene = synth::make_scene(1);
  for (auto motion : {synth::Motion::Handheld, synth::Motion::Static, synth::Motion::Xyz,
                      synth::Motion::Rpy, synth::Motion::Halfsphere}) {
    for (int step = 0; step < 300; ++step) {
      const glm::dmat4 pose = synth::camera_pose(scene, motion, step * 0.1, 1.0);
      const glm::dvec3 eye(pose[3]);
      ASSERT_GT(eye.x, 0.2) << synth::motion_name(motion);
      ASSERT_GT(eye.y, 0.2);
      ASSERT_GT(eye.z, 0.5);
      ASSERT_LT(eye.x, scene.room_size.x - 0.2);
      ASSERT_LT(eye.y, scene.room_size.y - 0.2);
      ASSERT_LT(eye.z, scene.room_size.z - 0.2);
      // A rotation: orthonormal and right-handed.
      const glm::dmat3 r(pose);
      EXPECT_NEAR(glm::determinant(r), 1.0, 1e-9);
    }
  }
}

// The camera's poses over `seconds` at 30 frames/s, and its optical centre's mean speed (m/s).
std::vector<glm::dmat4> camera_poses(const synth::Scene& scene, synth::Motion motion,
                                     double seconds, double* speed) {
  std::vector<glm::dmat4> poses;
  double length = 0;
  for (int i = 0; i <= int(seconds * 30); ++i) {
    poses.push_back(synth::camera_pose(scene, motion, i / 30.0, 1.0));
    if (i > 0) {
      length += glm::length(glm::dvec3(poses[i][3]) - glm::dvec3(poses[i - 1][3]));
    }
  }
  *speed = length / seconds;
  return poses;
}

// TUM's figures for fr3 walking_xyz (28.83 s, 5.791 m, along three directions at one
// orientation), walking_halfsphere (35.81 s, 7.686 m, "a small half sphere of one-meter
// diameter") and walking_rpy (30.61 s, 2.698 m, turned "at the same position").
TEST(SynthWorld, XyzHalfsphereAndRpyCamerasMoveAsTumsDo) {
  const synth::Scene scene = synth::make_scene(3);
  double speed = 0;
  const auto xyz = camera_poses(scene, synth::Motion::Xyz, 28.83, &speed);
  EXPECT_NEAR(speed, 5.791 / 28.83, 0.15 * 5.791 / 28.83);
  glm::dvec3 xyz_low(xyz[0][3]), xyz_high(xyz[0][3]);
  for (const glm::dmat4& pose : xyz) {
    EXPECT_LT(glm::length(glm::dvec3(pose[2]) - glm::dvec3(xyz[0][2])), 1e-9);
    xyz_low = glm::min(xyz_low, glm::dvec3(pose[3]));
    xyz_high = glm::max(xyz_high, glm::dvec3(pose[3]));
  }
  const glm::dvec3 xyz_extent = xyz_high - xyz_low;
  EXPECT_GT(std::min({xyz_extent.x, xyz_extent.y, xyz_extent.z}), 0.15);  // along every axis

  const auto half = camera_poses(scene, synth::Motion::Halfsphere, 35.81, &speed);
  EXPECT_NEAR(speed, 7.686 / 35.81, 0.15 * 7.686 / 35.81);
  // The sphere through the positions, by least squares on |p|^2 = 2 p.c + (r^2 - |c|^2).
  glm::dmat4 normal(0.0);
  glm::dvec4 rhs(0.0);
  for (const glm::dmat4& pose : half) {
    const glm::dvec3 p(pose[3]);
    const glm::dvec4 row(2 * p.x, 2 * p.y, 2 * p.z, 1.0);
    normal += glm::outerProduct(row, row);
    rhs += row * glm::dot(p, p);
  }
  const glm::dvec4 solution = glm::inverse(normal) * rhs;
  const glm::dvec3 centre(solution);
  const double radius = std::sqrt(solution.w + glm::dot(centre, centre));
  EXPECT_NEAR(radius, 0.5, 0.05);
  glm::dvec3 low(half[0][3]), high(half[0][3]);
  for (std::size_t i = 0; i < half.size(); ++i) {
    const glm::dvec3 p(half[i][3]);
    EXPECT_NEAR(glm::length(p - centre), radius, 0.02);
    low = glm::min(low, p);
    high = glm::max(high, p);
    if (i % 30 == 0) {
      const glm::dvec3 forward(half[i][2]);
      EXPECT_GT(glm::dot(forward, glm::normalize(p - centre)), 0.8);  // looks out at the room
    }
  }
  EXPECT_GT(glm::length(high - low), 0.5);  // over a good part of the half sphere

  const auto rpy = camera_poses(scene, synth::Motion::Rpy, 30.61, &speed);
  EXPECT_NEAR(speed, 2.698 / 30.61, 0.15 * 2.698 / 30.61);
  double widest_turn = 0;
  const glm::dmat3 start(rpy[0]);
  for (const glm::dmat4& pose : rpy) {
    EXPECT_LT(glm::length(glm::dvec3(pose[3]) - glm::dvec3(rpy[0][3])), 0.15);
    const glm::dmat3 r(pose);
    const double cos_angle =
        (glm::dot(start[0], r[0]) + glm::dot(start[1], r[1]) + glm::dot(start[2], r[2]) - 1.0) /
        2.0;
    widest_turn = std::max(widest_turn, std::acos(std::clamp(cos_angle, -1.0, 1.0)));
  }
  EXPECT_GT(widest_turn, 0.3);
}

TEST(SynthWorld, PeopleAreArticulatedAndStandOnTheFloor) {
  const synth::Scene scene = synth::make_scene(2);
  for (double t : {0.0, 0.5, 3.7}) {
    const auto capsules = synth::pose_people(scene, 3, synth::PeopleAction::Walking, t, 1, 2);
    ASSERT_EQ(capsules.size(), 30u);
    for (const Capsule& c : capsules) {
      EXPECT_GE(c.person, 1u);
      EXPECT_LE(c.person, 3u);
      EXPECT_GT(std::min(c.a.z, c.b.z) - c.radius, -0.05f);  // nothing below the floor
      EXPECT_LT(std::max(c.a.z, c.b.z) + c.radius, 1.9f);    // nobody through the ceiling
    }
  }
  // Walking moves people; the legs swing.
  const auto a = synth::pose_people(scene, 1, synth::PeopleAction::Walking, 0.0, 1, 2);
  const auto b = synth::pose_people(scene, 1, synth::PeopleAction::Walking, 0.5, 1, 2);
  EXPECT_GT(glm::distance(a[0].a, b[0].a), 0.3f);
}

TEST(SynthRenderer, RejectsAnImpossibleConfiguration) {
  WorldConfig config = small_world(1, 1, false);
  config.camera.width = 0;
  EXPECT_THROW(SyntheticRenderer(test::context(), config), Error);
  config = small_world(1, 30, false);
  EXPECT_THROW(SyntheticRenderer(test::context(), config), Error);
}

}  // namespace
}  // namespace vkslam
