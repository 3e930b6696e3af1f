// KinectFusion's preprocessing kernels against their double-precision CPU references on fresh
// random inputs, a tilted plane as an oracle independent of the references, and the whole stage
// (mm2meters -> bilateral -> pyramid -> vertices and normals) at odd sizes and ratios 1 and 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "pipelines/kfusion/preprocess.hpp"
#include "pipelines/kfusion/preprocess_reference.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/graph.hpp"

namespace vkslam {
namespace {

using kfusion::CameraK;
using kfusion::ImageSize;

constexpr double kUlp = 1.0 / (1 << 24);  // float's unit roundoff (half an ulp at 1), 2^-24
constexpr std::uint32_t kNanBits = 0x7FC00000u;

bool is_poison(float value) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, 4);
  return bits == kNanBits;
}

// A depth map like a sensor's: slanted planes at different depths (so there are edges), noise of
// a few centimetres (inside the filter's 0.1 m range sigma, so neighbours really are averaged),
// random holes and one rectangular hole.
std::vector<float> random_depth(std::mt19937& rng, ImageSize size, double hole_fraction = 0.08) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double base = 0.5 + 2.5 * u(rng);
  const double gx = (u(rng) - 0.5) * 0.01, gy = (u(rng) - 0.5) * 0.01;
  struct Box {
    double x0, y0, x1, y1, offset;
  };
  std::vector<Box> boxes;
  for (int b = 0; b < 3; ++b) {
    const double x0 = u(rng) * size.width, y0 = u(rng) * size.height;
    boxes.push_back({x0, y0, x0 + u(rng) * size.width / 2, y0 + u(rng) * size.height / 2,
                     (u(rng) - 0.5) * 2.0});
  }
  const double hx0 = u(rng) * size.width, hy0 = u(rng) * size.height;
  const double hx1 = hx0 + 3 + u(rng) * size.width / 6, hy1 = hy0 + 3 + u(rng) * size.height / 6;
  std::normal_distribution<double> noise(0.0, 0.005 + 0.03 * u(rng));
  std::vector<float> depth(size.pixels());
  for (std::uint32_t y = 0; y < size.height; ++y) {
    for (std::uint32_t x = 0; x < size.width; ++x) {
      double d = base + gx * x + gy * y + noise(rng);
      for (const Box& b : boxes) {
        if (x >= b.x0 && x < b.x1 && y >= b.y0 && y < b.y1) {
          d += b.offset;
        }
      }
      const bool hole = u(rng) < hole_fraction || (x >= hx0 && x < hx1 && y >= hy0 && y < hy1);
      depth[std::size_t{y} * size.width + x] = hole ? 0.0f : static_cast<float>(std::max(d, 0.2));
    }
  }
  return depth;
}

CameraK random_camera(std::mt19937& rng, ImageSize size) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float fx = size.width * (0.8f + 0.8f * u(rng));
  const float fy = fx * (0.95f + 0.1f * u(rng));
  return {fx, fy, size.width * (0.4f + 0.2f * u(rng)), size.height * (0.4f + 0.2f * u(rng))};
}

ImageSize random_size(std::mt19937& rng) {
  return {static_cast<std::uint32_t>(40 + rng() % 121),
          static_cast<std::uint32_t>(30 + rng() % 91)};
}

// A buffer of `count` elements of `element_bytes` plus one spare element, all NaN: the kernel
// must write every element and must not touch the spare one.
vk::Buffer poisoned(const char* name, std::size_t count, std::size_t element_bytes) {
  vk::Buffer b(test::context(), name, (count + 1) * element_bytes, vk::Tier::Dram);
  b.fill(kNanBits);
  return b;
}

void expect_spare_untouched(const vk::Buffer& b, std::size_t count, std::size_t element_bytes) {
  const auto tail = b.download_as<float>(element_bytes / 4, count * element_bytes);
  for (float v : tail) {
    EXPECT_TRUE(is_poison(v)) << "'" << b.name() << "': the kernel wrote past its end";
  }
}

// The host-side vertex map of a float depth map, as depth2vertex would make it, in float.
std::vector<glm::vec4> host_vertices(const std::vector<float>& depth, ImageSize size,
                                     const CameraK& k) {
  std::vector<glm::vec4> v(size.pixels(), glm::vec4(0));
  for (std::uint32_t y = 0; y < size.height; ++y) {
    for (std::uint32_t x = 0; x < size.width; ++x) {
      const std::size_t i = std::size_t{y} * size.width + x;
      if (depth[i] > 0) {
        v[i] = glm::vec4(depth[i] * (x - k.cx) / k.fx, depth[i] * (y - k.cy) / k.fy, depth[i], 0);
      }
    }
  }
  return v;
}

// ---- tolerances (each one a bound on float rounding; see the derivations) -------------------

// bilateral: the weighted sums t and w each add 25 positive float terms, relative error
// <= 25 * 2^-24 each, so t / w is within ~3e-6 relative; the weights' own errors (GLSL exp:
// (3 + 2|x|) ulp, plus two products) matter only where the weight e^-x is not negligible and then
// move the mean by at most ~30 ulp * 0.3 m ~ 6e-7 m.
double bilateral_tolerance(double reference) {
  return 4e-6 * reference + 1e-6;
}

// half sample: at most 4 float additions of values within e_d of each other and one division.
double half_sample_tolerance(double reference, double e_d) {
  return 6 * kUlp * (reference + 2 * e_d);
}

// The half sample's |d - centre| < e_d is decided in float on the GPU and in double here; where
// some |d - centre| is within 1e-6 m of e_d the two may decide differently, so such pixels are
// not compared (they are counted, and must be rare).
bool half_sample_ambiguous(const std::vector<float>& in, ImageSize size, std::uint32_t x,
                           std::uint32_t y, double e_d) {
  const std::size_t i = std::size_t{2 * y} * size.width + 2 * x;
  const double c = in[i];
  for (std::size_t j : {i + 1, i + size.width, i + size.width + 1}) {
    if (std::abs(std::abs(in[j] - c) - e_d) < 1e-6) {
      return true;
    }
  }
  return false;
}

TEST(KfusionPreprocess, GaussianTableIsSlamBenchsGenerateGaussian) {
  const auto g = kfusion::bilateral_gaussian(4.0f);
  ASSERT_EQ(g.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const double x = i - 2;
    // exp(-x^2 / 32) rounded to float, one float exp's error at most: 2 ulp.
    EXPECT_NEAR(g[i], std::exp(-x * x / 32.0), 2 * 2 * kUlp) << "entry " << i;
  }
  EXPECT_EQ(g[2], 1.0f);
  EXPECT_EQ(g[0], g[4]);
  EXPECT_EQ(g[1], g[3]);
  EXPECT_THROW(kfusion::bilateral_gaussian(0.0f), Error);
}

TEST(KfusionPreprocess, Mm2MetersMatchesTheReferenceAtRatios1And2) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (std::uint32_t ratio : {1u, 2u, 4u}) {
    for (double metres_per_unit : {0.001, 1.0 / 5000}) {
      // Odd compute sizes, so an input row can start in the middle of a packed word.
      const ImageSize out{static_cast<std::uint32_t>(41 + 2 * (rng() % 40)),
                          static_cast<std::uint32_t>(31 + 2 * (rng() % 30))};
      const ImageSize in{out.width * ratio, out.height * ratio};
      SCOPED_TRACE("ratio " + std::to_string(ratio) + ", " + std::to_string(in.width) + "x" +
                   std::to_string(in.height) + ", " + std::to_string(metres_per_unit) + " m/unit");
      std::vector<std::uint16_t> units(in.pixels());
      std::uniform_int_distribution<int> any(0, 65535), usual(300, 8000);
      for (auto& v : units) {
        const std::uint32_t r = rng() % 100;
        v = static_cast<std::uint16_t>(r < 10 ? 0 : r < 12 ? any(rng) : usual(rng));
      }
      units[0] = 65535;
      vk::Kernel kernel(context, kfusion::mm2meters_desc(in, ratio));
      vk::Buffer raw(context, "depth_raw", kfusion::depth_raw_bytes(in), vk::Tier::Host);
      const auto words = kfusion::pack_depth_units(units);
      raw.upload(std::span<const std::uint32_t>(words));
      const ImageSize padded = kfusion::padded_size(out);
      vk::Buffer depth = poisoned("depth_m", out.pixels(), 4);
      vk::Buffer depth_padded = poisoned("depth_padded_m", padded.pixels(), 4);
      vk::Graph graph(context, "mm2meters");
      graph.dispatch("mm2meters", kernel, kfusion::mm2meters_groups(out))
          .read(0, raw)
          .write(1, depth)
          .write(2, depth_padded)
          .push(kfusion::Mm2MetersPush{static_cast<float>(metres_per_unit)});
      graph.run();

      const std::vector<double> expected =
          kfusion::mm2meters_reference(units, in, ratio, metres_per_unit);
      const std::vector<double> expected_padded =
          kfusion::pad_depth_reference(expected, out, kfusion::kDepthPad);
      const auto got = depth.download_as<float>(out.pixels());
      const auto got_padded = depth_padded.download_as<float>(padded.pixels());
      // float(units) is exact; the scale rounded to float and the product each add <= 2^-24.
      for (std::size_t i = 0; i < got.size(); ++i) {
        ASSERT_NEAR(got[i], expected[i], 2.5 * kUlp * expected[i]) << "pixel " << i;
      }
      for (std::size_t i = 0; i < got_padded.size(); ++i) {
        ASSERT_NEAR(got_padded[i], expected_padded[i], 2.5 * kUlp * expected_padded[i])
            << "padded pixel " << i % padded.width << "," << i / padded.width;
      }
      expect_spare_untouched(depth, out.pixels(), 4);
      expect_spare_untouched(depth_padded, padded.pixels(), 4);
    }
  }
}

TEST(KfusionPreprocess, ComputeSizeRejectsRatiosThatDoNotDivideTheInput) {
  EXPECT_EQ(kfusion::compute_size({640, 480}, 2), (ImageSize{320, 240}));
  EXPECT_EQ(kfusion::compute_size({640, 480}, 1), (ImageSize{640, 480}));
  EXPECT_THROW(kfusion::compute_size({641, 480}, 2), Error);
  EXPECT_THROW(kfusion::compute_size({640, 481}, 2), Error);
  EXPECT_THROW(kfusion::compute_size({640, 480}, 0), Error);
  EXPECT_THROW(kfusion::compute_size({0, 480}, 1), Error);
  try {
    kfusion::mm2meters_desc({640, 481}, 2);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ratio 2"), std::string::npos) << e.what();
  }
}

TEST(KfusionPreprocess, BilateralFilterMatchesTheReference) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 4; ++trial) {
    // An odd height too: the shader filters two rows an invocation.
    const ImageSize size = trial == 0   ? ImageSize{80, 60}
                           : trial == 1 ? ImageSize{77, 53}
                                        : random_size(rng);
    SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height));
    const std::vector<float> depth = random_depth(rng, size);
    // The padded copy mm2meters would make, built here so this node is tested alone.
    const std::vector<double> depth_d(depth.begin(), depth.end());
    const std::vector<double> padded_d =
        kfusion::pad_depth_reference(depth_d, size, kfusion::kDepthPad);
    const std::vector<float> padded(padded_d.begin(), padded_d.end());

    vk::Kernel kernel(context, kfusion::bilateral_filter_desc(size));
    vk::Buffer in(context, "depth_padded_m", padded.size() * 4, vk::Tier::Dram);
    in.upload(std::span<const float>(padded));
    vk::Buffer out = poisoned("filtered", size.pixels(), 4);
    vk::Graph graph(context, "bilateral");
    graph.dispatch("bilateral_filter", kernel, kfusion::bilateral_filter_groups(size))
        .read(0, in)
        .write(1, out);
    graph.run();

    const auto g = kfusion::bilateral_gaussian();
    const std::vector<double> expected =
        kfusion::bilateral_filter_reference(depth, size, g, kfusion::kBilateralRangeSigmaM);
    const auto got = out.download_as<float>(size.pixels());
    double max_change = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_NEAR(got[i], expected[i], bilateral_tolerance(expected[i]))
          << "pixel " << i % size.width << "," << i / size.width << " depth " << depth[i];
      if (depth[i] == 0) {
        ASSERT_EQ(got[i], 0.0f) << "a hole was filled";
      }
      max_change = std::max(max_change, std::abs(expected[i] - depth[i]));
    }
    EXPECT_GT(max_change, 1e-3) << "the filter changed nothing: the test checked little";
    expect_spare_untouched(out, size.pixels(), 4);
  }
}

// Independent of the reference: on a constant depth with holes, every valid pixel stays exactly
// that depth and every hole stays 0. The depth is near (5-30 cm) so a zero neighbour, were it
// counted, would weigh exp(-d^2 / (2 e_delta^2)) >= 0.01 and pull the average down by > 1e-4 d.
TEST(KfusionPreprocess, BilateralFilterSkipsZeroNeighbours) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  const ImageSize size{80, 60};
  const float level = 0.05f + (rng() % 1000) / 4000.0f;
  std::vector<float> depth(size.pixels(), level);
  for (float& d : depth) {
    d = rng() % 4 == 0 ? 0.0f : d;
  }
  const std::vector<double> depth_d(depth.begin(), depth.end());
  const std::vector<double> padded_d =
      kfusion::pad_depth_reference(depth_d, size, kfusion::kDepthPad);
  const std::vector<float> padded(padded_d.begin(), padded_d.end());
  vk::Kernel kernel(context, kfusion::bilateral_filter_desc(size));
  vk::Buffer in(context, "depth_padded_m", padded.size() * 4, vk::Tier::Dram);
  in.upload(std::span<const float>(padded));
  vk::Buffer out = poisoned("filtered", size.pixels(), 4);
  vk::Graph graph(context, "bilateral");
  graph.dispatch("bilateral_filter", kernel, kfusion::bilateral_filter_groups(size))
      .read(0, in)
      .write(1, out);
  graph.run();
  const auto got = out.download_as<float>(size.pixels());
  for (std::size_t i = 0; i < got.size(); ++i) {
    // A weighted mean of equal values: only the sums' rounding, <= 25 * 2^-24 relative each.
    ASSERT_NEAR(got[i], depth[i], 2 * 25 * kUlp * level) << "pixel " << i;
  }
}

TEST(KfusionPreprocess, HalfSampleMatchesTheReference) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  const double e_d = kfusion::kHalfSampleRangeFactor * kfusion::kBilateralRangeSigmaM;
  const float e_d_f = kfusion::kHalfSampleRangeFactor * kfusion::kBilateralRangeSigmaM;
  std::size_t ambiguous = 0, compared = 0, averaged = 0;
  for (int trial = 0; trial < 4; ++trial) {
    // Odd sides included: the last column or row is then never read.
    const ImageSize size = trial == 0 ? ImageSize{81, 61} : random_size(rng);
    const ImageSize half{size.width / 2, size.height / 2};
    SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height));
    const std::vector<float> depth = random_depth(rng, size, 0.15);
    vk::Kernel kernel(context, kfusion::half_sample_desc(size, e_d_f));
    vk::Buffer in(context, "depth in", depth.size() * 4, vk::Tier::Dram);
    in.upload(std::span<const float>(depth));
    vk::Buffer out = poisoned("depth out", half.pixels(), 4);
    vk::Graph graph(context, "half sample");
    graph.dispatch("half_sample_robust", kernel, kfusion::half_sample_groups(size))
        .read(0, in)
        .write(1, out);
    graph.run();
    // The reference gets the threshold the GPU has (e_d rounded to float).
    const std::vector<double> expected = kfusion::half_sample_reference(depth, size, e_d_f);
    ASSERT_EQ(expected.size(), half.pixels());
    const auto got = out.download_as<float>(half.pixels());
    for (std::uint32_t y = 0; y < half.height; ++y) {
      for (std::uint32_t x = 0; x < half.width; ++x) {
        const std::size_t i = std::size_t{y} * half.width + x;
        ASSERT_FALSE(std::isnan(got[i])) << "pixel " << x << "," << y << " unwritten";
        if (half_sample_ambiguous(depth, size, x, y, e_d)) {
          ++ambiguous;
          continue;
        }
        ++compared;
        averaged += expected[i] != depth[std::size_t{2 * y} * size.width + 2 * x];
        ASSERT_NEAR(got[i], expected[i], half_sample_tolerance(expected[i], e_d))
            << "pixel " << x << "," << y;
      }
    }
    expect_spare_untouched(out, half.pixels(), 4);
  }
  EXPECT_LE(ambiguous, compared / 1000);
  EXPECT_GT(averaged, compared / 4) << "few pixels averaged anything: the test checked little";
}

TEST(KfusionPreprocess, Depth2VertexMatchesTheReference) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 3; ++trial) {
    const ImageSize size = trial == 0 ? ImageSize{80, 60} : random_size(rng);
    const CameraK k = random_camera(rng, size);
    SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height));
    const std::vector<float> depth = random_depth(rng, size);
    vk::Kernel kernel(context, kfusion::depth2vertex_desc(size));
    vk::Buffer in(context, "depth", depth.size() * 4, vk::Tier::Dram);
    in.upload(std::span<const float>(depth));
    vk::Buffer out = poisoned("vertex", size.pixels(), 16);
    vk::Graph graph(context, "depth2vertex");
    graph.dispatch("depth2vertex", kernel, kfusion::depth2vertex_groups(size))
        .read(0, in)
        .write(1, out)
        .push(kfusion::depth2vertex_push(k));
    graph.run();
    const auto expected = kfusion::depth2vertex_reference(depth, size, k);
    const auto got = out.download_as<glm::vec4>(size.pixels());
    for (std::uint32_t y = 0; y < size.height; ++y) {
      for (std::uint32_t x = 0; x < size.width; ++x) {
        const std::size_t i = std::size_t{y} * size.width + x;
        const glm::dvec3& e = expected[i];
        const double d = depth[i];
        // K^-1's entries rounded to float (2^-24 relative each), one fma, one product:
        // <= 3 * 2^-24 * d * (|x| / fx + |cx| / fx + 1) per component.
        const double tx = 3 * kUlp * d * ((x + std::abs(k.cx)) / k.fx + 1);
        const double ty = 3 * kUlp * d * ((y + std::abs(k.cy)) / k.fy + 1);
        ASSERT_NEAR(got[i].x, e.x, tx) << "pixel " << x << "," << y;
        ASSERT_NEAR(got[i].y, e.y, ty) << "pixel " << x << "," << y;
        ASSERT_EQ(got[i].z, static_cast<float>(e.z)) << "pixel " << x << "," << y;
        ASSERT_EQ(got[i].w, 0.0f);
      }
    }
    expect_spare_untouched(out, size.pixels(), 16);
  }
}

// The float error bound of normalize(cross(a, b)) from exact float inputs: the differences a, b
// round once per component (2^-24 relative), the cross product's two products and difference
// add <= 3 * 2^-24 |a||b|, and the normalisation a few more ulp; a direction error relative to
// |a x b| = |a||b| sin(theta) grows as 1 / sin(theta).
double normal_tolerance(const std::vector<glm::vec4>& v, ImageSize size, std::uint32_t x,
                        std::uint32_t y) {
  auto at = [&](int px, int py) {
    px = std::clamp(px, 0, static_cast<int>(size.width) - 1);
    py = std::clamp(py, 0, static_cast<int>(size.height) - 1);
    const glm::vec4& p = v[std::size_t(py) * size.width + px];
    return glm::dvec3(p.x, p.y, p.z);
  };
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const glm::dvec3 a = at(ix, iy + 1) - at(ix, iy - 1);
  const glm::dvec3 b = at(ix + 1, iy) - at(ix - 1, iy);
  const double sin_theta = glm::length(glm::cross(a, b)) / (glm::length(a) * glm::length(b));
  return kUlp * (8.0 / sin_theta + 8.0);
}

TEST(KfusionPreprocess, Vertex2NormalMatchesTheReference) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::size_t valid = 0, invalid = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const ImageSize size = trial == 0 ? ImageSize{80, 60} : random_size(rng);
    const CameraK k = random_camera(rng, size);
    SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height));
    const std::vector<glm::vec4> vertex = host_vertices(random_depth(rng, size), size, k);
    vk::Kernel kernel(context, kfusion::vertex2normal_desc(size));
    vk::Buffer in(context, "vertex", vertex.size() * 16, vk::Tier::Dram);
    in.upload(std::span<const glm::vec4>(vertex));
    vk::Buffer out = poisoned("normal", size.pixels(), 16);
    vk::Graph graph(context, "vertex2normal");
    graph.dispatch("vertex2normal", kernel, kfusion::vertex2normal_groups(size))
        .read(0, in)
        .write(1, out);
    graph.run();
    const auto expected = kfusion::vertex2normal_reference(vertex, size);
    const auto got = out.download_as<glm::vec4>(size.pixels());
    for (std::uint32_t y = 0; y < size.height; ++y) {
      for (std::uint32_t x = 0; x < size.width; ++x) {
        const std::size_t i = std::size_t{y} * size.width + x;
        if (expected[i].x == kfusion::kInvalidNormal) {
          ++invalid;
          ASSERT_EQ(got[i], glm::vec4(kfusion::kInvalidNormal, 0, 0, 0))
              << "pixel " << x << "," << y;
          continue;
        }
        ++valid;
        const double tol = normal_tolerance(vertex, size, x, y);
        for (int c = 0; c < 3; ++c) {
          ASSERT_NEAR(got[i][c], expected[i][c], tol)
              << "pixel " << x << "," << y << " [" << c << "]";
        }
        ASSERT_EQ(got[i].w, 0.0f);
      }
    }
    expect_spare_untouched(out, size.pixels(), 16);
  }
  EXPECT_GT(valid, invalid) << "mostly invalid normals: the test checked little";
  EXPECT_GT(invalid, 0u);
}

// An oracle that is not the reference: a plane m . X = h seen by a random camera. depth2vertex
// must put every vertex on the plane, and vertex2normal must give -m (SLAMBench's normals face
// the camera) wherever no neighbour is a hole, and be invalid exactly where one is.
TEST(KfusionPreprocess, PlaneGivesItsDistanceAndNormal) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    const ImageSize size = trial == 0 ? ImageSize{160, 120} : random_size(rng);
    const CameraK k = random_camera(rng, size);
    // Tilted up to 50 degrees from the optical axis, 0.5 to 4 m away.
    const double tilt = u(rng) * 0.87, azimuth = u(rng) * 6.283;
    const glm::dvec3 m(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                       std::cos(tilt));
    const double h = 0.5 + 3.5 * u(rng);
    SCOPED_TRACE("tilt " + std::to_string(tilt) + " rad, " + std::to_string(h) + " m");
    std::vector<float> depth(size.pixels());
    const std::uint32_t hole_x = rng() % size.width, hole_y = rng() % size.height;
    for (std::uint32_t y = 0; y < size.height; ++y) {
      for (std::uint32_t x = 0; x < size.width; ++x) {
        const glm::dvec3 ray((x - double(k.cx)) / k.fx, (y - double(k.cy)) / k.fy, 1.0);
        const double z = h / glm::dot(m, ray);
        const bool hole = (x >= hole_x && x < hole_x + 4 && y >= hole_y && y < hole_y + 3) ||
                          rng() % 200 == 0 || z <= 0 || z > 20;
        depth[std::size_t{y} * size.width + x] = hole ? 0.0f : static_cast<float>(z);
      }
    }
    vk::Kernel d2v(context, kfusion::depth2vertex_desc(size));
    vk::Kernel v2n(context, kfusion::vertex2normal_desc(size));
    vk::Buffer in(context, "depth", depth.size() * 4, vk::Tier::Dram);
    in.upload(std::span<const float>(depth));
    vk::Buffer vertex = poisoned("vertex", size.pixels(), 16);
    vk::Buffer normal = poisoned("normal", size.pixels(), 16);
    vk::Graph graph(context, "plane");
    graph.dispatch("depth2vertex", d2v, kfusion::depth2vertex_groups(size))
        .read(0, in)
        .write(1, vertex)
        .push(kfusion::depth2vertex_push(k));
    graph.dispatch("vertex2normal", v2n, kfusion::vertex2normal_groups(size))
        .read(0, vertex)
        .write(1, normal);
    graph.run();
    const auto v = vertex.download_as<glm::vec4>(size.pixels());
    const auto n = normal.download_as<glm::vec4>(size.pixels());
    auto hole_at = [&](int x, int y) {
      x = std::clamp(x, 0, static_cast<int>(size.width) - 1);
      y = std::clamp(y, 0, static_cast<int>(size.height) - 1);
      return depth[std::size_t(y) * size.width + x] == 0;
    };
    std::size_t normals = 0;
    for (int y = 0; y < static_cast<int>(size.height); ++y) {
      for (int x = 0; x < static_cast<int>(size.width); ++x) {
        const std::size_t i = std::size_t(y) * size.width + x;
        if (depth[i] == 0) {
          ASSERT_EQ(v[i], glm::vec4(0)) << "pixel " << x << "," << y;
        } else {
          // The depth rounded to float and K^-1 in float: a few 2^-24 of the vertex's size.
          const glm::dvec3 p(v[i]);
          ASSERT_NEAR(glm::dot(m, p), h, 8 * kUlp * glm::length(p) * (1 + size.width / k.fx))
              << "pixel " << x << "," << y;
        }
        if (hole_at(x - 1, y) || hole_at(x + 1, y) || hole_at(x, y - 1) || hole_at(x, y + 1)) {
          ASSERT_EQ(n[i].x, kfusion::kInvalidNormal) << "pixel " << x << "," << y;
          continue;
        }
        ++normals;
        // Each vertex is off the plane by its float rounding, <= ~8 * 2^-24 of its size (above),
        // across a baseline of 1-2 pixels, |v| / f each: the normal tilts by <= ~16 * 2^-24 * f
        // / cos(tilt) (cos(tilt) >= 0.64), about 1e-4 at f = 256.
        const double tol = 16 * kUlp * std::max(k.fx, k.fy) / std::cos(tilt) + 1e-6;
        for (int c = 0; c < 3; ++c) {
          ASSERT_NEAR(n[i][c], -m[c], tol) << "pixel " << x << "," << y << " [" << c << "]";
        }
      }
    }
    EXPECT_GT(normals, size.pixels() / 2);
  }
}

TEST(KfusionPreprocess, PyramidSizesHalveAndRoundDown) {
  const auto odd = kfusion::pyramid_sizes({81, 61}, 3);
  ASSERT_EQ(odd.size(), 3u);
  EXPECT_EQ(odd[0], (ImageSize{81, 61}));
  EXPECT_EQ(odd[1], (ImageSize{40, 30}));
  EXPECT_EQ(odd[2], (ImageSize{20, 15}));
  const auto slambench = kfusion::pyramid_sizes(kfusion::compute_size({640, 480}, 2), 3);
  EXPECT_EQ(slambench[1], (ImageSize{160, 120}));
  EXPECT_EQ(slambench[2], (ImageSize{80, 60}));
  EXPECT_EQ(kfusion::pyramid_sizes({7, 5}, 3)[2], (ImageSize{1, 1}));
  EXPECT_THROW(kfusion::pyramid_sizes({7, 3}, 3), Error);  // level 2 would be 1x0
  EXPECT_THROW(kfusion::pyramid_sizes({80, 60}, 0), Error);
  const CameraK k{100, 90, 40, 30};
  const CameraK k2 = kfusion::camera_at_level(k, 2);
  EXPECT_EQ(k2.fx, 25.0f);
  EXPECT_EQ(k2.fy, 22.5f);
  EXPECT_EQ(k2.cx, 10.0f);
  EXPECT_EQ(k2.cy, 7.5f);
}

// The whole stage as one graph, at odd compute sizes and ratios 1 and 2: every node's output
// against its reference on the input the GPU gave that node, every buffer fully written.
TEST(KfusionPreprocess, StageMatchesTheReferencesAtOddSizesAndRatios1And2) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  struct Case {
    ImageSize input;
    std::uint32_t ratio;
  };
  for (const Case& c : {Case{{162, 122}, 2}, Case{{81, 61}, 1}, Case{{160, 120}, 2}}) {
    kfusion::PreprocessConfig config;
    config.input = c.input;
    config.compute_size_ratio = c.ratio;
    config.metres_per_unit = 1.0f / 5000;
    const ImageSize compute = kfusion::compute_size(c.input, c.ratio);
    config.camera = random_camera(rng, compute);
    SCOPED_TRACE(std::to_string(c.input.width) + "x" + std::to_string(c.input.height) + " ratio " +
                 std::to_string(c.ratio));
    kfusion::PreprocessStage stage(context, config);
    ASSERT_EQ(stage.levels(), 3);
    EXPECT_EQ(stage.level_sizes(), kfusion::pyramid_sizes(compute, 3));

    const std::vector<float> metres = random_depth(rng, c.input);
    std::vector<std::uint16_t> units(metres.size());
    for (std::size_t i = 0; i < units.size(); ++i) {
      units[i] = static_cast<std::uint16_t>(std::lround(metres[i] * 5000));
    }
    vk::Graph graph(context, "preprocess");
    stage.add_nodes(graph);
    EXPECT_THROW(stage.add_nodes(graph), Error);
    stage.poison_outputs(kNanBits);
    stage.upload_depth(units);
    graph.run();

    const auto depth = stage.depth_m().download_as<float>(compute.pixels());
    const auto expected_depth = kfusion::mm2meters_reference(units, c.input, c.ratio, 1.0 / 5000);
    for (std::size_t i = 0; i < depth.size(); ++i) {
      ASSERT_NEAR(depth[i], expected_depth[i], 2.5 * kUlp * expected_depth[i]) << "pixel " << i;
    }
    const auto g = kfusion::bilateral_gaussian();
    std::vector<float> level_input = depth;
    std::size_t ambiguous = 0;
    for (int l = 0; l < stage.levels(); ++l) {
      const ImageSize size = stage.level_sizes()[l];
      const auto level = stage.level_depth(l).download_as<float>(size.pixels());
      const std::vector<double> expected =
          l == 0 ? kfusion::bilateral_filter_reference(level_input, size, g, config.e_delta)
                 : kfusion::half_sample_reference(level_input, stage.level_sizes()[l - 1],
                                                  3 * config.e_delta);
      ASSERT_EQ(expected.size(), level.size());
      for (std::uint32_t y = 0; y < size.height; ++y) {
        for (std::uint32_t x = 0; x < size.width; ++x) {
          const std::size_t i = std::size_t{y} * size.width + x;
          if (l > 0 && half_sample_ambiguous(level_input, stage.level_sizes()[l - 1], x, y,
                                             3.0 * config.e_delta)) {
            ++ambiguous;
            continue;
          }
          const double tol = l == 0 ? bilateral_tolerance(expected[i])
                                    : half_sample_tolerance(expected[i], 3.0 * config.e_delta);
          ASSERT_NEAR(level[i], expected[i], tol) << "level " << l << " pixel " << x << "," << y;
        }
      }
      const CameraK k = kfusion::camera_at_level(config.camera, l);
      const auto vertex = stage.vertex(l).download_as<glm::vec4>(size.pixels());
      const auto expected_vertex = kfusion::depth2vertex_reference(level, size, k);
      for (std::size_t i = 0; i < vertex.size(); ++i) {
        const double d = level[i];
        // As in Depth2VertexMatchesTheReference, with |x| + |cx| <= 2 * width.
        const double tol = 3 * kUlp * d * (2.0 * size.width / std::min(k.fx, k.fy) + 1);
        ASSERT_LE(glm::length(glm::dvec3(vertex[i]) - expected_vertex[i]), 2 * tol)
            << "level " << l << " vertex " << i;
      }
      const auto normal = stage.normal(l).download_as<glm::vec4>(size.pixels());
      const auto expected_normal = kfusion::vertex2normal_reference(vertex, size);
      for (std::uint32_t y = 0; y < size.height; ++y) {
        for (std::uint32_t x = 0; x < size.width; ++x) {
          const std::size_t i = std::size_t{y} * size.width + x;
          if (expected_normal[i].x == kfusion::kInvalidNormal) {
            ASSERT_EQ(normal[i].x, kfusion::kInvalidNormal) << "level " << l << " normal " << i;
            continue;
          }
          ASSERT_LE(glm::length(glm::dvec3(normal[i]) - expected_normal[i]),
                    2 * normal_tolerance(vertex, size, x, y))
              << "level " << l << " normal " << x << "," << y;
        }
      }
      level_input = level;
    }
    EXPECT_LE(ambiguous, compute.pixels() / 1000);
  }
}

}  // namespace
}  // namespace vkslam
