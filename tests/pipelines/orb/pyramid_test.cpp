// ORB's pyramid: the GPU levels against the CPU reference on fresh random images with the
// buffers poisoned first (every byte, border and row padding included), the reference against
// OpenCV's cv::resize INTER_LINEAR_EXACT and cv::copyMakeBorder BORDER_REFLECT_101 bit for bit,
// and the GPU pyramid of a rendered frame against the pyramid OpenCV's ORB builds.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "pipelines/orb/pyramid.hpp"
#include "pipelines/orb/pyramid_reference.hpp"
#include "pipelines/orb/types.hpp"
#include "pipelines/synth/renderer.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/graph.hpp"

namespace vkslam {
namespace {

using orb::LevelSize;
using orb::OrbParams;

// Random shapes over a gradient with a little noise: edges and corners at every scale.
cv::Mat random_image(std::mt19937& rng, int width, int height) {
  std::uniform_int_distribution<int> grey(0, 255);
  cv::Mat image(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((x * 255) / width / 2 + y % 64);
    }
  }
  for (int s = 0; s < 40; ++s) {
    const cv::Point c(static_cast<int>(rng() % width), static_cast<int>(rng() % height));
    const int r = 2 + static_cast<int>(rng() % std::max(3, width / 6));
    if (s % 2) {
      cv::circle(image, c, r, grey(rng), cv::FILLED);
    } else {
      cv::rectangle(image, c, c + cv::Point(r, r / 2 + 1), grey(rng), cv::FILLED);
    }
  }
  cv::Mat noise(height, width, CV_8UC1);
  cv::randu(noise, 0, 24);
  image += noise;
  return image;
}

TEST(OrbPyramid, GeometryFollowsOpenCv) {
  const OrbParams defaults;
  const auto sizes = orb::level_sizes(defaults, {640, 480});
  ASSERT_EQ(sizes.size(), 8u);
  EXPECT_EQ(sizes[0], (LevelSize{640, 480}));
  EXPECT_EQ(sizes[1], (LevelSize{533, 400}));  // cvRound(640 / 1.2f), cvRound(480 / 1.2f)
  EXPECT_EQ(sizes[7], (LevelSize{179, 134}));
  EXPECT_EQ(orb::level_border(defaults), 32);  // max(31, ceil(15 sqrt 2) = 22, 4) + 1
  OrbParams seed;
  seed.edge_threshold = 15;
  EXPECT_EQ(orb::level_border(seed), 23);
  const auto per_level = orb::features_per_level(defaults);
  EXPECT_EQ(per_level, (std::vector<int>{109, 90, 75, 63, 52, 44, 36, 31}));
  const auto umax = orb::patch_row_ends(31);
  EXPECT_EQ(umax,
            (std::vector<int>{15, 15, 15, 15, 14, 14, 14, 13, 13, 12, 11, 10, 9, 8, 6, 3, 0}));
  OrbParams bad;
  bad.scale_factor = 1.0f;
  EXPECT_THROW(orb::check_params(bad), Error);
  EXPECT_THROW(orb::level_layouts(defaults, {4, 4}), Error);
}

// The fixed-point reference against cv::resize on random sizes, down and up.
TEST(OrbPyramid, ReferenceResizeIsOpenCvsBitForBit) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 2 + static_cast<int>(rng() % 300), h = 2 + static_cast<int>(rng() % 200);
    const cv::Mat src = random_image(rng, w, h);
    const double f = 0.3 + (rng() % 1000) / 600.0;
    const cv::Size size(std::max(1, static_cast<int>(w / f)), std::max(1, static_cast<int>(h / f)));
    cv::Mat want;
    cv::resize(src, want, size, 0, 0, cv::INTER_LINEAR_EXACT);
    const cv::Mat got = orb::resize_linear_exact_reference(src, size);
    ASSERT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0)
        << w << "x" << h << " -> " << size.width << "x" << size.height;
    const int border = 1 + static_cast<int>(rng() % 40);
    cv::Mat bordered;
    cv::copyMakeBorder(want, bordered, border, border, border, border, cv::BORDER_REFLECT_101);
    ASSERT_EQ(cv::norm(orb::reflect101_border_reference(want, border), bordered, cv::NORM_INF),
              0.0);
  }
}

OrbParams random_params(std::mt19937& rng) {
  OrbParams p;
  p.scale_factor = 1.1f + static_cast<float>(rng() % 90) / 100.0f;
  p.nlevels = 2 + static_cast<int>(rng() % 5);
  p.first_level = static_cast<int>(rng() % 2);
  p.edge_threshold = 3 + static_cast<int>(rng() % 30);
  p.patch_size = 7 + static_cast<int>(rng() % 30);
  return p;
}

// Every byte of every level buffer (interior, border and row padding) against the reference.
TEST(OrbPyramid, LevelsMatchTheCpuReference) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 4; ++trial) {
    const OrbParams params = random_params(rng);
    const LevelSize size{static_cast<std::uint32_t>(150 + rng() % 200),
                         static_cast<std::uint32_t>(120 + rng() % 150)};
    const cv::Mat image =
        random_image(rng, static_cast<int>(size.width), static_cast<int>(size.height));
    orb::PyramidStage stage(test::context(), params, size);
    vk::Graph graph(test::context(), "orb pyramid test");
    stage.add_nodes(graph);
    stage.poison_outputs(0xA5A5A5A5u);
    stage.upload(image);
    graph.run();
    const auto want = orb::pyramid_reference(image, params);
    ASSERT_EQ(want.size(), static_cast<std::size_t>(stage.levels()));
    for (int l = 0; l < stage.levels(); ++l) {
      const auto got = stage.download_level(l);
      ASSERT_EQ(got.size(), want[l].size());
      std::size_t off = 0;
      for (std::size_t i = 0; i < got.size(); ++i) {
        off += got[i] != want[l][i];
      }
      EXPECT_EQ(off, 0u) << "level " << l << " of " << size.width << "x" << size.height << " scale "
                         << params.scale_factor << " first " << params.first_level;
    }
  }
}

// The pyramid OpenCV's ORB builds, made with OpenCV's own calls: previous level resized with
// INTER_LINEAR_EXACT, then the reflect-101 border.
std::vector<cv::Mat> opencv_pyramid(const cv::Mat& image, const OrbParams& params) {
  const auto layouts = orb::level_layouts(
      params, {static_cast<std::uint32_t>(image.cols), static_cast<std::uint32_t>(image.rows)});
  std::vector<cv::Mat> out;
  cv::Mat previous = image;
  for (std::size_t l = 0; l < layouts.size(); ++l) {
    cv::Mat level;
    if (l == 0) {
      level = image;
    } else {
      cv::resize(previous, level,
                 cv::Size(static_cast<int>(layouts[l].size.width),
                          static_cast<int>(layouts[l].size.height)),
                 0, 0, cv::INTER_LINEAR_EXACT);
    }
    const int b = static_cast<int>(layouts[l].border);
    cv::Mat bordered;
    cv::copyMakeBorder(level, bordered, b, b, b, b, cv::BORDER_REFLECT_101);
    out.push_back(bordered);
    previous = level;
  }
  return out;
}

TEST(OrbPyramid, GpuPyramidOfARenderedFrameIsOpenCvs) {
  synth::WorldConfig config;  // 640x480
  config.seed = 3;
  config.people = 1;
  synth::SyntheticRenderer renderer(test::context(), config);
  const synth::RenderedFrame frame = renderer.render(5);
  cv::Mat gray;
  cv::cvtColor(frame.rgb_bgr, gray, cv::COLOR_BGR2GRAY);
  for (const int edge : {31, 15}) {
    OrbParams params;
    params.edge_threshold = edge;
    orb::PyramidStage stage(test::context(), params, {640, 480});
    vk::Graph graph(test::context(), "orb pyramid test");
    stage.add_nodes(graph);
    stage.poison_outputs(0x5A5A5A5Au);
    stage.upload(gray);
    graph.run();
    const auto want = opencv_pyramid(gray, params);
    for (int l = 0; l < stage.levels(); ++l) {
      EXPECT_EQ(cv::norm(stage.level_mat(l, true), want[l], cv::NORM_INF), 0.0) << "level " << l;
    }
  }
}

TEST(OrbPyramid, RejectsAnImageOfTheWrongSize) {
  orb::PyramidStage stage(test::context(), OrbParams{}, {320, 240});
  EXPECT_THROW(stage.upload(cv::Mat(200, 320, CV_8UC1, cv::Scalar(0))), Error);
  EXPECT_THROW(stage.upload(cv::Mat(240, 320, CV_8UC3, cv::Scalar(0))), Error);
}

}  // namespace
}  // namespace vkslam
