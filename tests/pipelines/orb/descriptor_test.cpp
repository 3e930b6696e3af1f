// The ORB descriptor path: gaussian_blur and rbrief against their CPU references on fresh random
// levels in random layouts with the outputs poisoned first; the blur bit-identical to
// cv::GaussianBlur (whole image: fixed point; ORB's in-place blur of a level ROI: float); and
// descriptors of OpenCV's own keypoints bit-identical to cv::ORB's on natural-looking images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "pipelines/orb/brief_pattern.hpp"
#include "pipelines/orb/descriptor.hpp"
#include "pipelines/orb/descriptor_reference.hpp"
#include "pipelines/synth/renderer.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/graph.hpp"

namespace vkslam {
namespace {

using orb::BlurArithmetic;
using orb::DescriptorConfig;
using orb::OrbDescriptor;
using orb::PackedLevel;
using orb::PackedPyramid;

constexpr std::uint32_t kPoison = 0xA5A5A5A5u;

cv::Mat random_image(std::mt19937& rng, int width, int height) {
  cv::Mat image(height, width, CV_8UC1);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> kind(0, 2);
  const int k = kind(rng);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(byte(rng));
    }
  }
  if (k == 1) {  // smooth: more ties and mid-range values
    cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);
  } else if (k == 2) {  // saturated blocks beside noise
    cv::rectangle(image, cv::Rect(0, 0, width / 2, height / 3), cv::Scalar(255), cv::FILLED);
    cv::rectangle(image, cv::Rect(width / 3, height / 2, width / 2, height / 2), cv::Scalar(0),
                  cv::FILLED);
  }
  return image;
}

// A random layout: random level sizes and borders, rows padded past the bordered width and gaps
// between the levels.
PackedPyramid random_layout(std::mt19937& rng, int levels) {
  std::uniform_int_distribution<int> side(8, 90), border(3, 24), pad(0, 3);
  PackedPyramid layout;
  std::uint32_t offset = 4 * static_cast<std::uint32_t>(pad(rng));
  for (int l = 0; l < levels; ++l) {
    PackedLevel level;
    level.width = static_cast<std::uint32_t>(side(rng));
    level.height = static_cast<std::uint32_t>(side(rng));
    level.border = static_cast<std::uint32_t>(border(rng));
    level.stride = (level.bordered_width() + 3) / 4 * 4 + 4 * static_cast<std::uint32_t>(pad(rng));
    level.offset = offset;
    offset = static_cast<std::uint32_t>(level.end()) + 4 * static_cast<std::uint32_t>(pad(rng));
    layout.levels.push_back(level);
    layout.scales.push_back(static_cast<float>(std::pow(1.2, l)));
  }
  return layout;
}

std::vector<cv::Mat> random_bordered_levels(std::mt19937& rng, const PackedPyramid& layout) {
  std::vector<cv::Mat> levels;
  for (const PackedLevel& level : layout.levels) {
    levels.push_back(random_image(rng, static_cast<int>(level.bordered_width()),
                                  static_cast<int>(level.bordered_height())));
  }
  return levels;
}

int count_differences(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff);
}

// ---- the blur -----------------------------------------------------------------------------------

TEST(OrbBlur, KernelsAreOpenCVs) {
  const cv::Mat k = cv::getGaussianKernel(7, 2.0, CV_32F);
  const auto f = orb::gaussian_kernel_float();
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(f[i], k.at<float>(i)) << "tap " << i;
  }
  const auto fixed = orb::gaussian_kernel_fixed();
  std::uint32_t sum = 0;
  for (int i = 0; i < 7; ++i) {
    sum += fixed[i];
    EXPECT_EQ(fixed[i], fixed[6 - i]);
  }
  EXPECT_EQ(sum, 256u);
}

// Runs the GPU blur on bordered levels in a layout; returns the blurred bordered levels.
std::vector<cv::Mat> gpu_blur(const PackedPyramid& layout, const std::vector<cv::Mat>& levels,
                              BlurArithmetic arithmetic) {
  DescriptorConfig config;
  config.layout = layout;
  config.max_keypoints = 1;
  config.blur = arithmetic;
  OrbDescriptor descriptor(test::context(), config);
  descriptor.upload_levels(levels);
  descriptor.blurred().fill(kPoison);
  descriptor.compute({});
  std::vector<cv::Mat> out;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    out.push_back(descriptor.download_blurred(static_cast<int>(l)));
  }
  return out;
}

TEST(OrbBlur, KernelMatchesReference) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (BlurArithmetic arithmetic : {BlurArithmetic::FixedPoint, BlurArithmetic::Float}) {
    const PackedPyramid layout = random_layout(rng, 4);
    const std::vector<cv::Mat> levels = random_bordered_levels(rng, layout);
    const std::vector<cv::Mat> blurred = gpu_blur(layout, levels, arithmetic);
    for (std::size_t l = 0; l < levels.size(); ++l) {
      const cv::Mat expected = orb::gaussian_blur_reference(
          levels[l], static_cast<int>(layout.levels[l].border), arithmetic);
      EXPECT_EQ(count_differences(blurred[l], expected), 0)
          << "level " << l << " arithmetic " << static_cast<int>(arithmetic);
    }
  }
}

TEST(OrbBlur, FixedPointIsBitIdenticalToGaussianBlur) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (const cv::Size size : {cv::Size(37, 29), cv::Size(640, 480), cv::Size(123, 4)}) {
    const cv::Mat image = random_image(rng, size.width, size.height);
    cv::Mat expected;
    cv::GaussianBlur(image, expected, cv::Size(7, 7), 2, 2, cv::BORDER_REFLECT_101);
    PackedPyramid layout;
    PackedLevel level{static_cast<std::uint32_t>(size.width),
                      static_cast<std::uint32_t>(size.height), 3, 0, 8};
    level.stride = (level.bordered_width() + 3) / 4 * 4 + 4;
    layout.levels = {level};
    layout.scales = {1.f};
    cv::Mat bordered;
    cv::copyMakeBorder(image, bordered, 3, 3, 3, 3, cv::BORDER_REFLECT_101);
    const cv::Mat gpu = gpu_blur(layout, {bordered}, BlurArithmetic::FixedPoint)[0];
    const cv::Rect interior(3, 3, size.width, size.height);
    EXPECT_EQ(count_differences(gpu(interior), expected), 0) << size;
    const cv::Mat cpu =
        orb::gaussian_blur_reference(bordered, 3, BlurArithmetic::FixedPoint)(interior);
    EXPECT_EQ(count_differences(cpu, expected), 0) << size;
  }
}

// ORB blurs each level's ROI of its pyramid image in place; GaussianBlur then reads the ROI's
// neighbours (the level's border) and takes the float path.
TEST(OrbBlur, FloatIsBitIdenticalToOrbsRoiBlur) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::size_t pixels = 0, different = 0;
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(223, 187), cv::Size(61, 40)}) {
    const int border = 19;
    const cv::Mat image = random_image(rng, size.width, size.height);
    cv::Mat bordered;
    cv::copyMakeBorder(image, bordered, border, border, border, border, cv::BORDER_REFLECT_101);
    cv::Mat opencv = bordered.clone();
    cv::Mat roi = opencv(cv::Rect(border, border, size.width, size.height));
    cv::GaussianBlur(roi, roi, cv::Size(7, 7), 2, 2, cv::BORDER_REFLECT_101);

    PackedPyramid layout;
    PackedLevel level{static_cast<std::uint32_t>(size.width),
                      static_cast<std::uint32_t>(size.height), border, 0, 0};
    level.stride = (level.bordered_width() + 3) / 4 * 4;
    layout.levels = {level};
    layout.scales = {1.f};
    const cv::Mat gpu = gpu_blur(layout, {bordered}, BlurArithmetic::Float)[0];
    const cv::Mat cpu = orb::gaussian_blur_reference(bordered, border, BlurArithmetic::Float);
    pixels += image.total();
    different += static_cast<std::size_t>(count_differences(gpu, opencv));
    EXPECT_EQ(count_differences(cpu, gpu), 0) << size;
  }
  std::printf("float blur vs OpenCV's ROI blur: %zu of %zu pixels differ\n", different, pixels);
  EXPECT_EQ(different, 0u);
}

// ---- rbrief -------------------------------------------------------------------------------------

TEST(OrbDescriptor, RbriefMatchesReference) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 3; ++trial) {
    const PackedPyramid layout = random_layout(rng, 1 + trial * 3);
    const std::vector<cv::Mat> levels = random_bordered_levels(rng, layout);
    DescriptorConfig config;
    config.layout = layout;
    config.max_keypoints = 700;
    OrbDescriptor descriptor(test::context(), config);
    descriptor.upload_levels(levels);
    descriptor.blurred().fill(kPoison);
    descriptor.descriptors().fill(kPoison);

    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::uniform_int_distribution<int> octave(0, static_cast<int>(layout.levels.size()) - 1);
    std::vector<cv::KeyPoint> keypoints;
    const int count = 300 + trial * 190;
    for (int k = 0; k < count; ++k) {
      const int o = octave(rng);
      const PackedLevel& level = layout.levels[o];
      // Anywhere on the level, even where samples leave the bordered level (clamped).
      const float x = (u(rng) * level.width) * layout.scales[o];
      const float y = (u(rng) * level.height) * layout.scales[o];
      // Angles from fastAtan2 lie in [0, 360); include the exact multiples of 45 degrees.
      const float angle = k % 7 == 0 ? 45.f * static_cast<float>(k % 8) : u(rng) * 360.f;
      keypoints.emplace_back(x, y, 31.f, angle, 0.f, o);
    }
    const cv::Mat gpu = descriptor.compute(keypoints);

    std::vector<cv::Mat> blurred;
    for (std::size_t l = 0; l < levels.size(); ++l) {
      blurred.push_back(descriptor.download_blurred(static_cast<int>(l)));
    }
    std::vector<orb::RbriefKeypoint> records;
    records.reserve(keypoints.size());
    for (const cv::KeyPoint& k : keypoints) {
      records.push_back(orb::rbrief_keypoint(k, layout));
    }
    const cv::Mat expected = orb::rbrief_reference(blurred, layout, records);
    ASSERT_EQ(gpu.rows, count);
    EXPECT_EQ(count_differences(gpu, expected), 0) << "trial " << trial;
    // Slots past the count are left alone.
    const cv::Mat all = descriptor.download_descriptors(config.max_keypoints);
    const cv::Mat rest = all.rowRange(count, all.rows);
    EXPECT_EQ(cv::countNonZero(rest != 0xA5), 0);
  }
}

// The barriers the graph must hold (lavapipe runs in order and would never show a missing one).
TEST(OrbDescriptor, GraphOrdersRbriefAfterTheBlur) {
  const DescriptorConfig config = orb::opencv_descriptor_config(cv::Size(96, 80), 3);
  OrbDescriptor descriptor(test::context(), config);
  descriptor.compute({});
  const vk::Graph& graph = descriptor.graph();
  ASSERT_EQ(graph.nodes().size(), 4u);
  const auto has = [&](std::size_t node, const std::string& buffer, vk::Hazard hazard) {
    for (const vk::PlannedBarrier& b : graph.barriers()) {
      if (b.before_node == node && b.buffer == buffer && b.hazard == hazard && !b.across_replays) {
        return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(has(1, "orb blurred levels", vk::Hazard::WriteAfterWrite));
  EXPECT_TRUE(has(2, "orb blurred levels", vk::Hazard::WriteAfterWrite));
  EXPECT_TRUE(has(3, "orb blurred levels", vk::Hazard::ReadAfterWrite));
  EXPECT_EQ(graph.nodes()[3].name(), "orb/rbrief");
}

TEST(OrbDescriptor, RejectsWhatItDoesNotImplement) {
  DescriptorConfig config = orb::opencv_descriptor_config(cv::Size(64, 48), 2);
  config.wta_k = 3;
  EXPECT_THROW(OrbDescriptor(test::context(), config), Error);
  config.wta_k = 2;
  config.patch_size = 25;
  EXPECT_THROW(OrbDescriptor(test::context(), config), Error);
  config.patch_size = 31;
  OrbDescriptor descriptor(test::context(), config);
  EXPECT_THROW(descriptor.compute({cv::KeyPoint(10.f, 10.f, 31.f, 0.f, 0.f, 2)}), Error);
  EXPECT_THROW(descriptor.upload_levels({cv::Mat(3, 3, CV_8UC1)}), Error);
}

// ---- against cv::ORB ----------------------------------------------------------------------------

struct OrbSettings {
  const char* name;
  int nfeatures, nlevels, edge_threshold, patch_size, fast_threshold;
  float scale_factor;
};
constexpr OrbSettings kDefaults{"default", 500, 8, 31, 31, 20, 1.2f};
constexpr OrbSettings kSeed{"seed", 3989, 8, 15, 31, 20, 1.2f};

// ORB's pyramid (orb.cpp detectAndCompute): level 0 the image, level l resized from level l-1
// with INTER_LINEAR_EXACT, each with a reflect-101 border.
std::vector<cv::Mat> opencv_pyramid(const cv::Mat& gray, const PackedPyramid& layout) {
  std::vector<cv::Mat> bordered;
  cv::Mat previous = gray;
  for (const PackedLevel& level : layout.levels) {
    cv::Mat current;
    if (bordered.empty()) {
      current = gray;
    } else {
      cv::resize(previous, current,
                 cv::Size(static_cast<int>(level.width), static_cast<int>(level.height)), 0, 0,
                 cv::INTER_LINEAR_EXACT);
    }
    const int b = static_cast<int>(level.border);
    cv::Mat ext;
    cv::copyMakeBorder(current, ext, b, b, b, b, cv::BORDER_REFLECT_101);
    bordered.push_back(ext);
    previous = current;
  }
  return bordered;
}

struct Agreement {
  int keypoints = 0;
  int identical = 0;
  double bits_identical = 0;  // fraction
};

Agreement compare_with_opencv(const cv::Mat& gray, const OrbSettings& s, BlurArithmetic blur) {
  cv::Ptr<cv::ORB> orb =
      cv::ORB::create(s.nfeatures, s.scale_factor, s.nlevels, s.edge_threshold, 0, 2,
                      cv::ORB::HARRIS_SCORE, s.patch_size, s.fast_threshold);
  std::vector<cv::KeyPoint> keypoints;
  orb->detect(gray, keypoints);
  cv::Mat expected;
  orb->compute(gray, keypoints, expected);  // may drop and reorder keypoints

  DescriptorConfig config =
      orb::opencv_descriptor_config(gray.size(), s.nlevels, s.scale_factor, s.edge_threshold,
                                    s.patch_size, static_cast<std::uint32_t>(s.nfeatures + 64));
  config.blur = blur;
  OrbDescriptor descriptor(test::context(), config);
  descriptor.upload_levels(opencv_pyramid(gray, config.layout));
  descriptor.descriptors().fill(kPoison);
  const cv::Mat gpu = descriptor.compute(keypoints);
  double blur_ms = 0, rbrief_ms = 0;
  for (const vk::NodeTiming& t : descriptor.graph().timings()) {
    (t.name == "orb/rbrief" ? rbrief_ms : blur_ms) += t.last_ms;
  }
  std::printf("  %s: gaussian_blur (all levels) %.2f ms, rbrief %.2f ms for %zu keypoints\n",
              s.name, blur_ms, rbrief_ms, keypoints.size());

  Agreement a;
  a.keypoints = expected.rows;
  EXPECT_EQ(gpu.rows, expected.rows);
  if (gpu.rows != expected.rows || expected.rows == 0) {
    return a;
  }
  std::size_t bits = 0;
  for (int r = 0; r < expected.rows; ++r) {
    bool same = true;
    for (int c = 0; c < orb::kDescriptorBytes; ++c) {
      const std::uint8_t x = gpu.at<std::uint8_t>(r, c) ^ expected.at<std::uint8_t>(r, c);
      bits += static_cast<std::size_t>(8 - __builtin_popcount(x));
      same = same && x == 0;
    }
    a.identical += same ? 1 : 0;
  }
  a.bits_identical = double(bits) / (256.0 * expected.rows);
  return a;
}

void expect_agreement(const char* image_name, const cv::Mat& gray) {
  for (const OrbSettings& s : {kDefaults, kSeed}) {
    const Agreement a = compare_with_opencv(gray, s, BlurArithmetic::Float);
    const Agreement fixed = compare_with_opencv(gray, s, BlurArithmetic::FixedPoint);
    const double fraction = a.keypoints ? double(a.identical) / a.keypoints : 0.0;
    std::printf(
        "%s, %s settings: %d keypoints, %d descriptors identical (%.4f), bits %.6f; with the "
        "fixed-point blur instead: %d identical\n",
        image_name, s.name, a.keypoints, a.identical, fraction, a.bits_identical, fixed.identical);
    EXPECT_GT(a.keypoints, 100) << image_name << " " << s.name;
    EXPECT_GE(fraction, 0.995) << image_name << " " << s.name;
  }
}

TEST(OrbDescriptor, MatchesOpenCVOnTheSyntheticWorld) {
  synth::WorldConfig world;  // 640x480, ICL-NUIM's camera
  world.seed = vkslam::test::fresh_seed() % 1000;
  world.people = 2;
  world.noise = false;
  synth::SyntheticRenderer renderer(test::context(), world);
  const synth::RenderedFrame frame = renderer.render(world.seed % world.frames);
  cv::Mat gray;
  cv::cvtColor(frame.rgb_bgr, gray, cv::COLOR_BGR2GRAY);
  expect_agreement("synthetic world", gray);
}

// A photo-like image: soft shaded blobs and gradients, hard-edged shapes, fine texture and
// sensor noise.
cv::Mat procedural_photo(std::mt19937& rng, cv::Size size) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  cv::Mat f(size, CV_32F);
  const double gx = u(rng) * 80, gy = u(rng) * 80;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      f.at<float>(y, x) = static_cast<float>(60 + gx * x / size.width + gy * y / size.height +
                                             12 * std::sin(x * 0.21 + 0.5 * std::sin(y * 0.05)));
    }
  }
  for (int k = 0; k < 40; ++k) {
    const cv::Point c(static_cast<int>(u(rng) * size.width),
                      static_cast<int>(u(rng) * size.height));
    const double v = u(rng) * 160 - 60;
    if (k % 3 == 0) {
      cv::circle(f, c, 5 + static_cast<int>(u(rng) * 60), cv::Scalar(v), cv::FILLED, cv::LINE_AA);
    } else if (k % 3 == 1) {
      const cv::RotatedRect r(c, cv::Size2f(10 + u(rng) * 120, 10 + u(rng) * 80),
                              static_cast<float>(u(rng) * 180));
      cv::Point2f p[4];
      r.points(p);
      std::vector<cv::Point> poly(p, p + 4);
      cv::fillConvexPoly(f, poly, cv::Scalar(v), cv::LINE_AA);
    } else {
      cv::line(
          f, c,
          c + cv::Point(static_cast<int>(u(rng) * 200 - 100), static_cast<int>(u(rng) * 200 - 100)),
          cv::Scalar(v), 1 + static_cast<int>(u(rng) * 4), cv::LINE_AA);
    }
  }
  cv::GaussianBlur(f, f, cv::Size(0, 0), 1.2);
  cv::Mat noise(size, CV_32F);
  cv::randn(noise, 0, 3);
  f += noise;
  cv::Mat gray;
  f.convertTo(gray, CV_8U);
  return gray;
}

TEST(OrbDescriptor, MatchesOpenCVOnAProceduralPhoto) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  cv::setRNGSeed(static_cast<int>(rng()));
  expect_agreement("procedural photo", procedural_photo(rng, cv::Size(640, 480)));
}

}  // namespace
}  // namespace vkslam
