// The whole extractor against cv::ORB (Debian's OpenCV 4.6) with the same parameters on the same
// images (rendered frames, photo-like images and OpenCV's sample photographs):
// detectAndCompute's keypoints (x, y, octave), angles and descriptors, and compute() on OpenCV's
// own keypoints. OpenCV is the reference here; nothing is compared with vkslam's output.
#include "pipelines/orb/extractor.hpp"
#include "support/random.hpp"

#include <gtest/gtest.h>

#include <map>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <tuple>

#include "orb_images.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

using orb::OrbParams;

cv::Ptr<cv::ORB> opencv_orb(const OrbParams& p) {
  return cv::ORB::create(
      p.nfeatures, p.scale_factor, p.nlevels, p.edge_threshold, p.first_level, p.wta_k,
      p.score == orb::ScoreType::Harris ? cv::ORB::HARRIS_SCORE : cv::ORB::FAST_SCORE, p.patch_size,
      p.fast_threshold);
}

OrbParams seed_params() {
  OrbParams p;
  p.nfeatures = 3989;
  p.scale_factor = 1.2f;
  p.nlevels = 8;
  p.edge_threshold = 15;
  p.patch_size = 31;
  p.fast_threshold = 20;
  return p;
}

using Key = std::tuple<int, float, float>;  // octave, x, y
Key key_of(const cv::KeyPoint& k) {
  return {k.octave, k.pt.x, k.pt.y};
}

double angle_difference(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

struct Agreement {
  std::size_t opencv = 0, ours = 0, common = 0, identical = 0;
  double worst_angle = 0;
};

Agreement compare(const std::vector<cv::KeyPoint>& cv_keys, const cv::Mat& cv_desc,
                  const std::vector<cv::KeyPoint>& keys, const cv::Mat& desc) {
  Agreement a;
  a.opencv = cv_keys.size();
  a.ours = keys.size();
  std::map<Key, int> index;
  for (std::size_t i = 0; i < cv_keys.size(); ++i) {
    index[key_of(cv_keys[i])] = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto it = index.find(key_of(keys[i]));
    if (it == index.end()) {
      continue;
    }
    ++a.common;
    a.worst_angle =
        std::max(a.worst_angle, angle_difference(keys[i].angle, cv_keys[it->second].angle));
    a.identical +=
        cv::norm(desc.row(static_cast<int>(i)), cv_desc.row(it->second), cv::NORM_HAMMING) == 0;
  }
  return a;
}

void expect_drop_in(const OrbParams& params, const cv::Mat& gray, const char* what) {
  SCOPED_TRACE(what);
  std::vector<cv::KeyPoint> cv_keys;
  cv::Mat cv_desc;
  opencv_orb(params)->detectAndCompute(gray, cv::noArray(), cv_keys, cv_desc);
  ASSERT_GT(cv_keys.size(), 100u);

  orb::OrbExtractor extractor(
      test::context(), params,
      {static_cast<std::uint32_t>(gray.cols), static_cast<std::uint32_t>(gray.rows)});
  const orb::OrbFeatures ours = extractor.extract(gray);
  ASSERT_EQ(ours.descriptors.rows, static_cast<int>(ours.keypoints.size()));
  ASSERT_EQ(ours.descriptors.cols, 32);
  ASSERT_EQ(ours.descriptors.type(), CV_8UC1);
  const Agreement detected = compare(cv_keys, cv_desc, ours.keypoints, ours.descriptors);
  EXPECT_GE(detected.common, 0.95 * detected.opencv) << detected.ours << " keypoints";
  EXPECT_GE(detected.common, 0.95 * detected.ours) << detected.opencv << " OpenCV keypoints";
  EXPECT_LE(detected.worst_angle, 0.05);
  EXPECT_GE(detected.identical, 0.995 * detected.common);

  // Given OpenCV's keypoints, the descriptors are OpenCV's.
  std::vector<cv::KeyPoint> given = cv_keys;
  const cv::Mat described = extractor.compute(gray, given);
  const Agreement computed = compare(cv_keys, cv_desc, given, described);
  EXPECT_EQ(computed.common, cv_keys.size());
  EXPECT_GE(computed.identical, 0.995 * computed.common);
  std::printf(
      "%s: OpenCV %zu, vkslam %zu keypoints, %zu shared, worst angle %.2g deg, %zu/%zu "
      "descriptors identical; on OpenCV's keypoints %zu/%zu\n",
      what, detected.opencv, detected.ours, detected.common, detected.worst_angle,
      detected.identical, detected.common, computed.identical, computed.common);
  const orb::OrbTimings& t = extractor.last_timings();
  if (test::context().info().timestamps) {
    EXPECT_GT(t.gpu_ms, 0);
    EXPECT_TRUE(t.kernel_ms.count("rbrief")) << "no rbrief time";
  }
}

TEST(OrbExtractor, IsADropInForOpenCvOnARenderedFrame) {
  expect_drop_in(OrbParams{}, test::rendered_frame(vkslam::test::fresh_seed() % 1000, 10),
                 "rendered frame, defaults");
}

TEST(OrbExtractor, IsADropInForOpenCvWithTheSeedSettings) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  expect_drop_in(seed_params(), test::rendered_frame(rng() % 1000, 25), "rendered, seed settings");
  OrbParams fast = seed_params();
  fast.score = orb::ScoreType::Fast;
  expect_drop_in(fast, test::photo_like(rng, 640, 480), "photo-like, seed settings, FAST score");
}

// OpenCV's sample photographs (Debian's opencv-doc, installed by scripts/bootstrap): a face, a
// building, fruit, an aerial view and a cluttered desk, at their own sizes.
TEST(OrbExtractor, IsADropInForOpenCvOnNaturalPhotographs) {
  const std::string dir = "/usr/share/doc/opencv-doc/examples/data/";
  for (const char* name :
       {"baboon.jpg", "building.jpg", "fruits.jpg", "aero1.jpg", "box_in_scene.png"}) {
    const cv::Mat gray = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << dir << name << " is missing: run scripts/bootstrap (opencv-doc)";
    expect_drop_in(OrbParams{}, gray, name);
    expect_drop_in(seed_params(), gray, name);
  }
}

TEST(OrbExtractor, ComputeDropsKeypointsOpenCvDrops) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  const cv::Mat gray = test::photo_like(rng, 320, 240);
  orb::OrbExtractor extractor(test::context(), OrbParams{}, {320, 240});
  std::vector<cv::KeyPoint> keys = {cv::KeyPoint(5.0f, 100.0f, 31.0f, 10.0f, 0, 0),
                                    cv::KeyPoint(160.0f, 120.0f, 31.0f, 45.0f, 0, 0),
                                    cv::KeyPoint(160.0f, 120.0f, 37.2f, 90.0f, 0, 1),
                                    cv::KeyPoint(160.0f, 235.0f, 31.0f, 0.0f, 0, 0)};
  std::vector<cv::KeyPoint> cv_keys = keys;
  cv::Mat cv_desc;
  opencv_orb(OrbParams{})->compute(gray, cv_keys, cv_desc);
  const cv::Mat ours = extractor.compute(gray, keys);
  ASSERT_EQ(keys.size(), cv_keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    EXPECT_EQ(key_of(keys[i]), key_of(cv_keys[i])) << i;
    EXPECT_EQ(
        cv::norm(ours.row(static_cast<int>(i)), cv_desc.row(static_cast<int>(i)), cv::NORM_HAMMING),
        0)
        << i;
  }
}

TEST(OrbExtractor, RejectsAnImageOfAnotherSize) {
  orb::OrbExtractor extractor(test::context(), OrbParams{}, {320, 240});
  EXPECT_THROW(extractor.extract(cv::Mat(200, 300, CV_8UC1, cv::Scalar(7))), Error);
  EXPECT_THROW(extractor.extract(cv::Mat(240, 320, CV_8UC3, cv::Scalar(7))), Error);
}

}  // namespace
}  // namespace vkslam
