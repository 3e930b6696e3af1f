// The dynamic filter's stages against their double-precision CPU references on fresh random maps
// with the outputs poisoned first, the whole filter against the reference chain, and its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <span>

#include <opencv2/imgproc.hpp>

#include "pipelines/dynfilter/dynamic_filter.hpp"
#include "pipelines/dynfilter/dynamic_filter_reference.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/buffer.hpp"

namespace vkslam::dynfilter {
namespace {

constexpr std::uint32_t kPoison = 0x7fc0dead;  // a NaN

std::size_t pixels(MapSize s) {
  return static_cast<std::size_t>(s.width) * s.height;
}

std::vector<float> random_floats(std::size_t n, std::mt19937& rng, float lo, float hi) {
  std::uniform_real_distribution<float> value(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) {
    x = value(rng);
  }
  return v;
}

// Discs of ones on zeros: a mask with outlines, like a person's.
std::vector<float> random_blobs(MapSize size, std::mt19937& rng) {
  cv::Mat mask = cv::Mat::zeros(size.height, size.width, CV_32FC1);
  std::uniform_int_distribution<int> x(0, size.width - 1), y(0, size.height - 1), r(3, 9);
  for (int i = 0; i < 4; ++i) {
    cv::circle(mask, {x(rng), y(rng)}, r(rng), cv::Scalar(1.0), -1);
  }
  return {mask.begin<float>(), mask.end<float>()};
}

// The 0/1 map as an 8-bit mask (255 = person), as the filter takes one.
cv::Mat as_mask(const std::vector<float>& map, MapSize size) {
  cv::Mat mask(size.height, size.width, CV_8UC1);
  for (std::size_t i = 0; i < map.size(); ++i) {
    mask.data[i] = map[i] > 0 ? 255 : 0;
  }
  return mask;
}

// Runs one stage kernel on `inputs` (read bindings first, then `outputs` write bindings, each
// poisoned) and returns the outputs' contents.
std::vector<std::vector<float>> run_stage(const vk::KernelDesc& desc, MapSize depth_size,
                                          const std::vector<std::vector<float>>& inputs,
                                          std::size_t outputs) {
  vk::Context& context = test::context();
  std::vector<vk::Buffer> in, out;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    in.emplace_back(context, "in" + std::to_string(i), inputs[i].size() * 4, vk::Tier::Dram);
    in.back().upload(std::span<const float>(inputs[i]));
  }
  for (std::size_t i = 0; i < outputs; ++i) {
    out.emplace_back(context, "out" + std::to_string(i), pixels(depth_size) * 4, vk::Tier::Dram);
    out.back().fill(kPoison);
  }
  vk::Kernel kernel(context, desc);
  vk::Graph graph(context, "stage");
  vk::Node& node = graph.dispatch(desc.shader, kernel, stage_groups(depth_size));
  std::uint32_t binding = 0;
  for (auto& b : in) {
    node.read(binding++, b);
  }
  for (auto& b : out) {
    node.write(binding++, b);
  }
  graph.run();
  std::vector<std::vector<float>> results;
  results.reserve(out.size());
  for (auto& b : out) {
    results.push_back(b.download_as<float>(pixels(depth_size)));
  }
  return results;
}

TEST(DynamicFilter, MaskResizeMatchesTheReference) {
  std::mt19937 rng(11);
  for (auto [in, out] :
       {std::pair{MapSize{37, 29}, MapSize{64, 48}}, std::pair{MapSize{64, 48}, MapSize{64, 48}},
        std::pair{MapSize{90, 70}, MapSize{33, 21}}}) {
    const auto person = random_floats(pixels(in), rng, 0.0f, 1.0f);
    const float threshold = 0.5f;
    const auto got = run_stage(mask_resize_desc(in, out, threshold), out, {person}, 1)[0];
    const auto values = reference::bilinear(person, in, out);
    for (std::size_t i = 0; i < got.size(); ++i) {
      const float expected = values[i] > threshold ? 1.0f : 0.0f;
      if (std::abs(values[i] - threshold) > 1e-5) {
        ASSERT_EQ(got[i], expected) << "pixel " << i << " of " << out.width << "x" << out.height;
      } else {
        ASSERT_TRUE(got[i] == 0.0f || got[i] == 1.0f) << "pixel " << i;
      }
    }
  }
}

TEST(DynamicFilter, MeanFilterMatchesTheReference) {
  std::mt19937 rng(12);
  const MapSize size{71, 53};
  for (auto [kw, kh] : {std::pair{25, 25}, std::pair{1, 1}, std::pair{4, 7}, std::pair{99, 3}}) {
    const auto mask_i = random_blobs(size, rng);
    const auto row_sums = run_stage(mean_filter_rows_desc(size, kw), size, {mask_i}, 1)[0];
    const auto mask_f = run_stage(mean_filter_cols_desc(size, kw, kh), size, {row_sums}, 1)[0];
    const auto expected = reference::mean_filter(mask_i, size, kw, kh);
    for (std::size_t i = 0; i < mask_f.size(); ++i) {
      // Whole-number sums are exact in float; only the division rounds.
      ASSERT_NEAR(mask_f[i], expected[i], 1e-7 * (1 + expected[i]))
          << "pixel " << i << " for a " << kw << "x" << kh << " window";
    }
  }
}

TEST(DynamicFilter, ApplyMaskMatchesTheReference) {
  std::mt19937 rng(13);
  const MapSize size{45, 31};
  const auto mask_f = random_floats(pixels(size), rng, 0.0f, 1.0f);
  const auto depth = random_floats(pixels(size), rng, 0.0f, 5.0f);
  for (float beta : {0.0f, 0.1f, 0.5f}) {
    const auto got = run_stage(apply_mask_desc(size, beta), size, {mask_f, depth}, 2);
    const auto expected =
        reference::apply_mask(std::vector<double>(mask_f.begin(), mask_f.end()), depth, beta);
    for (std::size_t i = 0; i < mask_f.size(); ++i) {
      ASSERT_EQ(got[0][i], expected.depth_filtered_m[i]) << "pixel " << i;
      std::uint32_t word = 0;
      std::memcpy(&word, &got[1][i], 4);
      ASSERT_EQ(word, expected.expanded_mask[i]) << "pixel " << i;
    }
  }
}

TEST(DynamicFilter, WholeFilterMatchesTheReferenceChain) {
  std::mt19937 rng(14);
  const MapSize person_size{48, 40}, depth_size{96, 80};
  DynamicFilterConfig config;
  config.kernel_w = 9;
  config.kernel_h = 13;
  config.beta = 0.2f;
  DynamicFilter filter(test::context(), person_size, depth_size, config);
  for (int frame = 0; frame < 3; ++frame) {
    const auto blobs = random_blobs(person_size, rng);
    const cv::Mat person = as_mask(blobs, person_size);
    auto depth_values = random_floats(pixels(depth_size), rng, 0.5f, 4.0f);
    const cv::Mat depth(depth_size.height, depth_size.width, CV_32FC1, depth_values.data());

    const FilteredDepth got = filter.apply(person, depth);
    const auto mask_i = reference::mask_resize(blobs, person_size, depth_size, 0.5f);
    const auto mask_f =
        reference::mean_filter(mask_i, depth_size, config.kernel_w, config.kernel_h);
    const auto expected = reference::apply_mask(mask_f, depth_values, config.beta);
    int removed = 0;
    for (std::size_t i = 0; i < mask_f.size(); ++i) {
      if (std::abs(mask_f[i] - config.beta) < 1e-6) {
        continue;  // float division may round over
      }
      ASSERT_EQ(got.depth_m.at<float>(static_cast<int>(i)), expected.depth_filtered_m[i]) << i;
      ASSERT_EQ(got.expanded_mask.data[i], expected.expanded_mask[i]) << i;
      removed += expected.expanded_mask[i] != 0;
    }
    // The expansion removes the person (all but specks thinner than the window allows) and a
    // margin around it.
    int person_pixels = 0, person_removed = 0;
    for (std::size_t i = 0; i < mask_i.size(); ++i) {
      person_pixels += mask_i[i] > 0;
      person_removed += mask_i[i] > 0 && got.expanded_mask.data[i] == 255;
    }
    ASSERT_GT(person_pixels, 0);
    EXPECT_GE(person_removed, 0.95 * person_pixels);
    EXPECT_GT(removed, person_pixels);
  }
}

// The seed's 25 x 25 belongs to 640-pixel-wide masks; a side of 0 follows the depth width.
TEST(DynamicFilter, AZeroSideIsTheSeedsWindowScaledToTheDepthWidth) {
  EXPECT_EQ(scaled_kernel_side(640), 25);
  EXPECT_EQ(scaled_kernel_side(672), 25);  // the seed's ZED at 672 x 376
  EXPECT_EQ(scaled_kernel_side(320), 13);
  EXPECT_EQ(scaled_kernel_side(160), 7);
  EXPECT_EQ(scaled_kernel_side(1280), 49);
  EXPECT_EQ(scaled_kernel_side(40), 3);
  DynamicFilterConfig config;
  config.kernel_h = 5;
  const DynamicFilterConfig r = resolved(config, {320, 240});
  EXPECT_EQ(r.kernel_w, 13);
  EXPECT_EQ(r.kernel_h, 5);

  const unsigned seed = vkslam::test::fresh_seed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const MapSize size{160, 120};
  DynamicFilter filter(test::context(), size, size);
  EXPECT_EQ(filter.config().kernel_w, 7);
  EXPECT_EQ(filter.config().kernel_h, 7);
  const auto blobs = random_blobs(size, rng);
  const cv::Mat person = as_mask(blobs, size);
  auto depth_values = random_floats(pixels(size), rng, 0.5f, 4.0f);
  const cv::Mat depth(size.height, size.width, CV_32FC1, depth_values.data());
  const FilteredDepth got = filter.apply(person, depth);
  const auto mask_i = reference::mask_resize(blobs, size, size, 0.5f);
  const auto mask_f = reference::mean_filter(mask_i, size, 7, 7);
  const auto expected = reference::apply_mask(mask_f, depth_values, 0.1f);
  for (std::size_t i = 0; i < mask_f.size(); ++i) {
    if (std::abs(mask_f[i] - 0.1) < 1e-6) {
      continue;  // float division may round over
    }
    ASSERT_EQ(got.expanded_mask.data[i], expected.expanded_mask[i]) << i;
  }
}

TEST(DynamicFilter, RejectsWrongSizesAndSettings) {
  DynamicFilter filter(test::context(), {32, 24}, {64, 48});
  const cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(1.0));
  try {
    filter.apply(cv::Mat::zeros(20, 32, CV_8UC1), depth);
    FAIL() << "a 32x20 person map was accepted for 32x24";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("person map must be 32x24"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(filter.apply(cv::Mat::zeros(24, 32, CV_8UC1), cv::Mat(48, 64, CV_16UC1)), Error);
  DynamicFilterConfig bad;
  bad.kernel_w = -1;
  EXPECT_THROW(check_config(bad), Error);
  bad.kernel_w = 256;
  EXPECT_THROW(check_config(bad), Error);
  bad = {};
  bad.beta = 1.5f;
  EXPECT_THROW(check_config(bad), Error);
}

}  // namespace
}  // namespace vkslam::dynfilter
