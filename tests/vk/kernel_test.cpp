#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam {
namespace {

struct SaxpyParams {
  float a;
  std::uint32_t n;
};

vk::KernelDesc saxpy_desc(std::uint32_t local_size, float bias) {
  vk::KernelDesc desc;
  desc.shader = "test/saxpy";
  desc.storage_buffers = 2;
  desc.push_constant_bytes = sizeof(SaxpyParams);
  desc.spec.set(0, local_size).set(1, bias);
  desc.workgroup_invocations = local_size;
  return desc;
}

// The kernel against a double-precision reference on fresh random inputs, for several
// workgroup sizes and biases given as specialization constants.
TEST(Kernel, SaxpyMatchesTheCpuReference) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::uniform_real_distribution<float> uniform(-10.0f, 10.0f);
  for (std::uint32_t local_size : {8u, 64u, 256u}) {
    const std::uint32_t n = 1000 + rng() % 5000;
    const float a = uniform(rng);
    const float bias = uniform(rng);
    std::vector<float> x(n), y(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      x[i] = uniform(rng);
      y[i] = uniform(rng);
    }
    vk::Kernel kernel(context, saxpy_desc(local_size, bias));
    vk::Buffer xb(context, "x", n * 4, vk::Tier::Dram);
    // One spare element past n, poisoned: the kernel must not touch it.
    vk::Buffer yb(context, "y", (n + 1) * 4, vk::Tier::Dram);
    yb.fill(0x7FC00000u);
    xb.upload(std::span<const float>(x));
    yb.upload(std::span<const float>(y));
    vk::Graph graph(context, "saxpy");
    graph.dispatch("saxpy", kernel, {vk::groups_for(n, local_size)})
        .read(0, xb)
        .read_write(1, yb)
        .push(SaxpyParams{a, n});
    graph.run();
    const auto out = yb.download_as<float>(n + 1);
    for (std::uint32_t i = 0; i < n; ++i) {
      const double expected = double(a) * double(x[i]) + double(y[i]) + double(bias);
      ASSERT_NEAR(out[i], expected, 1e-5 * (1.0 + std::abs(expected))) << "element " << i;
    }
    EXPECT_TRUE(std::isnan(out[n]));
  }
}

TEST(Kernel, SharedMemoryTileIsCheckedAndUsed) {
  vk::Context& context = test::context();
  const std::uint32_t tile = 128;
  vk::KernelDesc desc;
  desc.shader = "test/reverse_tile";
  desc.storage_buffers = 2;
  desc.spec.set(0, tile);
  desc.workgroup_invocations = tile;
  desc.bram_bytes = tile * 4;
  vk::Kernel kernel(context, desc);

  const std::uint32_t tiles = 37;
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::vector<std::uint32_t> in(tiles * tile);
  for (auto& v : in) {
    v = rng();
  }
  vk::Buffer src(context, "src", in.size() * 4, vk::Tier::Dram);
  vk::Buffer dst(context, "dst", in.size() * 4, vk::Tier::Dram);
  src.upload(std::span<const std::uint32_t>(in));
  dst.fill(0xDEADBEEFu);
  vk::Graph graph(context, "reverse");
  graph.dispatch("reverse_tile", kernel, {tiles})
      .read(0, src)
      .write(1, dst)
      .bram(2ull * tile * 4 * tiles);
  graph.run();
  const auto out = dst.download_as<std::uint32_t>(in.size());
  for (std::uint32_t t = 0; t < tiles; ++t) {
    for (std::uint32_t i = 0; i < tile; ++i) {
      ASSERT_EQ(out[t * tile + i], in[t * tile + tile - 1 - i]);
    }
  }
  EXPECT_EQ(graph.traffic()[vk::Tier::Bram], 2ull * tile * 4 * tiles);
}

TEST(Kernel, BramBeyondTheDeviceLimitIsRejected) {
  vk::KernelDesc desc = saxpy_desc(64, 0);
  desc.bram_bytes = test::context().info().max_shared_memory_bytes + 1;
  try {
    vk::Kernel kernel(test::context(), desc);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Bram"), std::string::npos) << e.what();
  }
}

TEST(Kernel, MissingShaderNamesTheFile) {
  vk::KernelDesc desc = saxpy_desc(64, 0);
  desc.shader = "test/no_such_kernel";
  try {
    vk::Kernel kernel(test::context(), desc);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_kernel.spv"), std::string::npos) << e.what();
  }
}

TEST(Kernel, PushConstantSizeMismatchIsRejectedWhenRecording) {
  vk::Context& context = test::context();
  vk::Kernel kernel(context, saxpy_desc(64, 0));
  vk::Buffer x(context, "x", 256, vk::Tier::Dram);
  vk::Buffer y(context, "y", 256, vk::Tier::Dram);
  vk::Graph graph(context, "bad push");
  graph.dispatch("saxpy", kernel, {1}).read(0, x).read_write(1, y).push(1.0f);
  EXPECT_THROW(graph.record(), Error);
}

TEST(Kernel, UnboundBindingIsRejectedWhenRecording) {
  vk::Context& context = test::context();
  vk::Kernel kernel(context, saxpy_desc(64, 0));
  vk::Buffer x(context, "x", 256, vk::Tier::Dram);
  vk::Graph graph(context, "unbound");
  graph.dispatch("saxpy", kernel, {1}).read(0, x).push(SaxpyParams{1, 1});
  EXPECT_THROW(graph.record(), Error);
}

}  // namespace
}  // namespace vkslam
