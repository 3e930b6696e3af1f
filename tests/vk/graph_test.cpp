#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/graph.hpp"

namespace vkslam {
namespace {

struct ScaleParams {
  float k;
  std::uint32_t n;
};

constexpr std::uint32_t kCount = 4096;

class GraphTest : public ::testing::Test {
 protected:
  vk::Kernel make_scale() {
    vk::KernelDesc desc;
    desc.shader = "test/scale";
    desc.storage_buffers = 2;
    desc.push_constant_bytes = sizeof(ScaleParams);
    desc.workgroup_invocations = 64;
    return vk::Kernel(context, desc);
  }
  vk::Buffer make(const std::string& name, vk::Tier tier = vk::Tier::Dram) {
    return vk::Buffer(context, name, kCount * 4, tier);
  }
  vk::Node& scale(vk::Graph& graph, const std::string& name, const vk::Buffer& in, vk::Buffer& out,
                  float k) {
    return graph.dispatch(name, kernel, {vk::groups_for(kCount, 64)})
        .read(0, in)
        .write(1, out)
        .push(ScaleParams{k, kCount});
  }
  // The barriers before nodes (the final host-visibility barriers left out).
  static std::vector<vk::PlannedBarrier> inner(const vk::Graph& graph) {
    std::vector<vk::PlannedBarrier> out;
    for (const auto& b : graph.barriers()) {
      if (b.before_node < graph.nodes().size()) {
        out.push_back(b);
      }
    }
    return out;
  }

  vk::Context& context = test::context();
  vk::Kernel kernel = make_scale();
};

std::vector<float> random_floats(std::uint32_t n) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::uniform_real_distribution<float> d(-1, 1);
  std::vector<float> v(n);
  for (auto& x : v) {
    x = d(rng);
  }
  return v;
}

struct RunValues {
  std::vector<float> in, out;
};

// One run of the graph on fresh random values in `in`, with `out` poisoned (NaN) first.
RunValues run_on_fresh_input(vk::Graph& graph, vk::Buffer& in, vk::Buffer& out) {
  RunValues v{random_floats(kCount), {}};
  in.upload(std::span<const float>(v.in));
  out.fill(0x7FC00000u);
  graph.run();
  v.out = out.download_as<float>(kCount);
  return v;
}

// A run of `groups` workgroups of 64: the elements they cover are k * in, the rest kept poison.
void expect_only_the_workgroups_ran(const std::vector<float>& in, const std::vector<float>& out,
                                    float k, std::uint32_t groups) {
  for (std::uint32_t i = 0; i < kCount; ++i) {
    if (i < 64 * groups) {
      ASSERT_FLOAT_EQ(out[i], k * in[i]) << groups << " groups, element " << i;
    } else {
      ASSERT_TRUE(std::isnan(out[i])) << groups << " groups, element " << i;
    }
  }
}

TEST_F(GraphTest, ReadAfterWriteGetsAShaderWriteToReadBarrier) {
  vk::Buffer a = make("a"), b = make("b"), c = make("c");
  vk::Graph graph(context, "raw");
  scale(graph, "first", a, b, 2);
  scale(graph, "second", b, c, 3);
  graph.record();
  std::vector<vk::PlannedBarrier> barriers;
  for (const auto& b : inner(graph)) {
    if (!b.across_replays) {
      barriers.push_back(b);
    }
  }
  ASSERT_EQ(barriers.size(), 1u);
  EXPECT_EQ(barriers[0].before_node, 1u);
  EXPECT_EQ(barriers[0].buffer, "b");
  EXPECT_EQ(barriers[0].hazard, vk::Hazard::ReadAfterWrite);
  EXPECT_EQ(barriers[0].src_stage, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
  EXPECT_EQ(barriers[0].dst_stage, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
  EXPECT_EQ(barriers[0].src_access, VK_ACCESS_SHADER_WRITE_BIT);
  EXPECT_EQ(barriers[0].dst_access, VK_ACCESS_SHADER_READ_BIT);
  EXPECT_FALSE(barriers[0].across_replays);
}

TEST_F(GraphTest, WriteAfterReadGetsAnExecutionDependency) {
  vk::Buffer a = make("a"), b = make("b"), c = make("c");
  vk::Graph graph(context, "war");
  scale(graph, "reads a", a, b, 2);
  scale(graph, "overwrites a", c, a, 3);
  graph.record();
  const auto barriers = inner(graph);
  // Before node 1: a (write after read). Before node 0 on the next replay: a is read after
  // node 1 wrote it, and b is written again.
  bool war_found = false;
  for (const auto& b : barriers) {
    if (b.before_node == 1 && b.buffer == "a") {
      war_found = true;
      EXPECT_EQ(b.hazard, vk::Hazard::WriteAfterRead);
      EXPECT_EQ(b.src_stage, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
      EXPECT_EQ(b.src_access, 0u);
      EXPECT_EQ(b.dst_access, VK_ACCESS_SHADER_WRITE_BIT);
    }
  }
  EXPECT_TRUE(war_found);
}

TEST_F(GraphTest, WriteAfterWriteGetsAWriteToWriteBarrier) {
  vk::Buffer a = make("a"), b = make("b"), c = make("c");
  vk::Graph graph(context, "waw");
  scale(graph, "writes b", a, b, 2);
  scale(graph, "writes b again", c, b, 3);
  graph.record();
  bool found = false;
  for (const auto& barrier : inner(graph)) {
    if (barrier.before_node == 1 && barrier.buffer == "b") {
      found = true;
      EXPECT_EQ(barrier.hazard, vk::Hazard::WriteAfterWrite);
      EXPECT_EQ(barrier.src_access, VK_ACCESS_SHADER_WRITE_BIT);
      EXPECT_EQ(barrier.dst_access, VK_ACCESS_SHADER_WRITE_BIT);
    }
  }
  EXPECT_TRUE(found);
}

TEST_F(GraphTest, IndependentReadersNeedNoBarrier) {
  vk::Buffer a = make("a"), b = make("b"), c = make("c");
  vk::Graph graph(context, "fan out");
  scale(graph, "a to b", a, b, 2);
  scale(graph, "a to c", a, c, 3);
  graph.record();
  for (const auto& barrier : inner(graph)) {
    // Only the next replay's rewrite of b and c may need ordering (write after write).
    EXPECT_TRUE(barrier.across_replays) << barrier.buffer << " before " << barrier.before_node;
  }
}

TEST_F(GraphTest, AcrossReplaysTheFirstNodeWaitsForTheLast) {
  vk::Buffer a = make("a"), b = make("b");
  vk::Graph graph(context, "ping pong");
  scale(graph, "a to b", a, b, 2);
  scale(graph, "b to a", b, a, 0.5f);
  graph.record();
  bool read_a_after_last_write = false;
  bool write_b_after_last_read = false;
  for (const auto& barrier : inner(graph)) {
    if (barrier.before_node == 0 && barrier.buffer == "a") {
      read_a_after_last_write = barrier.hazard == vk::Hazard::ReadAfterWrite &&
                                barrier.across_replays &&
                                barrier.src_access == VK_ACCESS_SHADER_WRITE_BIT;
    }
    if (barrier.before_node == 0 && barrier.buffer == "b") {
      write_b_after_last_read =
          barrier.hazard == vk::Hazard::WriteAfterRead && barrier.across_replays;
    }
  }
  EXPECT_TRUE(read_a_after_last_write);
  EXPECT_TRUE(write_b_after_last_read);
}

TEST_F(GraphTest, CopyIntoDramThenDispatchOrdersTransferBeforeShader) {
  vk::Buffer staging = make("frame upload", vk::Tier::Host);
  vk::Buffer dram = make("frame"), out = make("out");
  vk::Graph graph(context, "upload");
  graph.copy("upload", staging, dram);
  scale(graph, "consume", dram, out, 2);
  graph.record();
  bool found = false;
  for (const auto& b : inner(graph)) {
    if (b.before_node == 1 && b.buffer == "frame") {
      found = true;
      EXPECT_EQ(b.hazard, vk::Hazard::ReadAfterWrite);
      EXPECT_EQ(b.src_stage, VK_PIPELINE_STAGE_TRANSFER_BIT);
      EXPECT_EQ(b.src_access, VK_ACCESS_TRANSFER_WRITE_BIT);
      EXPECT_EQ(b.dst_stage, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
      EXPECT_EQ(b.dst_access, VK_ACCESS_SHADER_READ_BIT);
    }
  }
  EXPECT_TRUE(found);
}

// Two sources copied side by side into one buffer: each lands at its offset, nothing else moves.
TEST_F(GraphTest, CopiesAtAnOffsetPackTwoBuffers) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  const std::size_t half = 256;
  std::vector<std::uint32_t> a(half / 4), b(half / 4);
  for (auto* v : {&a, &b}) {
    for (std::uint32_t& x : *v) {
      x = static_cast<std::uint32_t>(rng());
    }
  }
  vk::Buffer first(context, "first", half, vk::Tier::Host);
  vk::Buffer second(context, "second", half, vk::Tier::Host);
  vk::Buffer packed(context, "packed", 3 * half, vk::Tier::Host);
  first.upload(a.data(), half);
  second.upload(b.data(), half);
  packed.fill(0xDEADBEEFu);
  vk::Graph graph(context, "pack");
  graph.copy("first", first, packed);
  graph.copy("second", second, packed, 2 * half);
  graph.run();
  const std::vector<std::uint32_t> got = packed.download_as<std::uint32_t>(3 * half / 4);
  for (std::size_t i = 0; i < half / 4; ++i) {
    EXPECT_EQ(got[i], a[i]);
    EXPECT_EQ(got[half / 4 + i], 0xDEADBEEFu);
    EXPECT_EQ(got[half / 2 + i], b[i]);
  }
  vk::Graph overflow(context, "overflow");
  EXPECT_THROW(overflow.copy("past the end", first, packed, 2 * half + 4), Error);
}

TEST_F(GraphTest, HostTierResultIsMadeVisibleToTheHost) {
  vk::Buffer a = make("a"), result = make("result", vk::Tier::Host);
  vk::Graph graph(context, "to host");
  scale(graph, "a to result", a, result, 2);
  graph.record();
  bool found = false;
  for (const auto& b : graph.barriers()) {
    if (b.before_node == graph.nodes().size() && b.buffer == "result") {
      found = true;
      EXPECT_EQ(b.dst_stage, VK_PIPELINE_STAGE_HOST_BIT);
      EXPECT_EQ(b.dst_access, VK_ACCESS_HOST_READ_BIT);
      EXPECT_EQ(b.src_access, VK_ACCESS_SHADER_WRITE_BIT);
    }
  }
  EXPECT_TRUE(found);
}

TEST_F(GraphTest, ChainComputesTheRightValuesOnEveryReplay) {
  vk::Buffer a = make("a"), b = make("b", vk::Tier::Channel), c = make("c", vk::Tier::Host);
  vk::Graph graph(context, "chain");
  scale(graph, "times two", a, b, 2);
  scale(graph, "times three", b, c, 3);
  for (int replay = 0; replay < 3; ++replay) {
    const RunValues v = run_on_fresh_input(graph, a, c);
    for (std::uint32_t i = 0; i < kCount; ++i) {
      ASSERT_FLOAT_EQ(v.out[i], 6.0f * v.in[i]) << "replay " << replay << " element " << i;
    }
  }
  EXPECT_EQ(graph.runs(), 3u);
}

TEST_F(GraphTest, PingPongAccumulatesAcrossReplays) {
  vk::Buffer a = make("a"), b = make("b");
  vk::Graph graph(context, "accumulate");
  scale(graph, "a to b", a, b, 2);
  scale(graph, "b to a", b, a, 1);
  const auto in = random_floats(kCount);
  a.upload(std::span<const float>(in));
  for (int i = 0; i < 5; ++i) {
    graph.run();
  }
  const auto out = a.download_as<float>(kCount);
  for (std::uint32_t i = 0; i < kCount; ++i) {
    ASSERT_FLOAT_EQ(out[i], 32.0f * in[i]);
  }
}

// set_groups: each run covers the workgroups set last, and only those (the rest of the output
// keeps its poison), in a chain whose other node keeps its own.
TEST_F(GraphTest, SetGroupsChangesTheWorkgroupsOfTheNextRuns) {
  vk::Buffer a = make("a"), b = make("b"), c = make("c", vk::Tier::Host);
  vk::Graph graph(context, "varying");
  scale(graph, "times two", a, b, 2);
  const vk::Node& varying = scale(graph, "times three", b, c, 3);
  const std::uint32_t all = vk::groups_for(kCount, 64);
  for (const std::uint32_t groups : {all, 5u, 1u, 17u, all}) {
    graph.set_groups(varying, {groups});
    const RunValues v = run_on_fresh_input(graph, a, c);
    ASSERT_NO_FATAL_FAILURE(expect_only_the_workgroups_ran(v.in, v.out, 6.0f, groups));
    EXPECT_EQ(graph.nodes().back().groups().x, groups);
  }
  EXPECT_EQ(graph.runs(), 5u);
  vk::Graph other(context, "other");
  const vk::Node& foreign = scale(other, "foreign", a, b, 1);
  EXPECT_THROW(graph.set_groups(foreign, {1}), Error);
  EXPECT_THROW(graph.set_groups(varying, {0}), Error);
  EXPECT_THROW(graph.set_groups(varying, {context.info().max_workgroup_count[0] + 1u}), Error);
}

// dispatch_indirect: the device counts the positive inputs and the next node runs the workgroups
// that count needs, and only those, on every run; the count's write is made visible to the
// indirect read, and the next run's write waits for that read.
TEST_F(GraphTest, IndirectDispatchRunsTheWorkgroupsTheDeviceCounted) {
  vk::KernelDesc desc;
  desc.shader = "test/count_groups";
  desc.storage_buffers = 2;
  desc.push_constant_bytes = sizeof(std::uint32_t);
  desc.workgroup_invocations = 64;
  const vk::Kernel count_groups(context, desc);
  vk::Buffer a = make("a"), c = make("c", vk::Tier::Host);
  vk::Buffer args(context, "args", 16, vk::Tier::Channel);
  vk::Graph graph(context, "indirect");
  graph.dispatch("count", count_groups, {1}).read(0, a).write(1, args).push(kCount);
  const vk::Groups all{vk::groups_for(kCount, 64)};
  graph.dispatch_indirect("times two", kernel, args, 0, all)
      .read(0, a)
      .write(1, c)
      .push(ScaleParams{2, kCount});
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (const double positive_share : {1.0, 0.1, 0.0, 0.5, 0.77}) {
    std::vector<float> in(kCount);
    std::uniform_real_distribution<float> magnitude(0.01f, 1.0f);
    std::bernoulli_distribution positive(positive_share);
    std::uint32_t expected_positive = 0;
    for (float& x : in) {
      const bool p = positive(rng);
      x = p ? magnitude(rng) : -magnitude(rng);
      expected_positive += p ? 1 : 0;
    }
    const std::uint32_t groups = std::max(vk::groups_for(expected_positive, 64), 1u);
    a.upload(std::span<const float>(in));
    c.fill(0x7FC00000u);
    args.fill(0xFFFFFFFFu);
    graph.run();
    ASSERT_NO_FATAL_FAILURE(
        expect_only_the_workgroups_ran(in, c.download_as<float>(kCount), 2.0f, groups));
  }
  const vk::Node& indirect = graph.nodes().back();
  EXPECT_TRUE(indirect.indirect());
  EXPECT_EQ(indirect.groups().x, all.x);
  bool made_visible = false;
  bool next_write_waits = false;
  for (const vk::PlannedBarrier& b : inner(graph)) {
    if (b.buffer != "args") {
      continue;
    }
    made_visible |= b.before_node == 1 && b.hazard == vk::Hazard::ReadAfterWrite &&
                    b.src_access == VK_ACCESS_SHADER_WRITE_BIT &&
                    b.dst_stage == VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT &&
                    b.dst_access == VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
    next_write_waits |= b.before_node == 0 && b.hazard == vk::Hazard::WriteAfterRead &&
                        b.across_replays && b.src_stage == VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT;
  }
  EXPECT_TRUE(made_visible);
  EXPECT_TRUE(next_write_waits);
  EXPECT_THROW(graph.set_groups(indirect, {1}), Error);
}

TEST_F(GraphTest, RejectsIndirectCountsOutsideTheirBuffer) {
  vk::Buffer a = make("a"), c = make("c");
  vk::Buffer args(context, "args", 16, vk::Tier::Channel);
  vk::Graph graph(context, "indirect");
  EXPECT_THROW(graph.dispatch_indirect("unaligned", kernel, args, 2, {1}), Error);
  EXPECT_THROW(graph.dispatch_indirect("past the end", kernel, args, 8, {1}), Error);
  EXPECT_THROW(graph.dispatch_indirect("beyond", kernel, args, 64, {1}), Error);
  EXPECT_NO_THROW(graph.dispatch_indirect("last", kernel, args, 4, {1}).read(0, a).write(1, c));
}

TEST_F(GraphTest, TimesEveryNodeOnEveryRun) {
  vk::Buffer a = make("a"), b = make("b"), c = make("c");
  vk::Graph graph(context, "timed");
  scale(graph, "first", a, b, 2);
  scale(graph, "second", b, c, 3);
  for (int i = 0; i < 4; ++i) {
    graph.run();
  }
  const auto timings = graph.timings();
  ASSERT_EQ(timings.size(), 2u);
  EXPECT_EQ(timings[0].name, "first");
  EXPECT_EQ(timings[1].name, "second");
  if (!context.info().timestamps) {
    GTEST_SKIP() << context.info().name << " has no compute timestamps";
  }
  for (const auto& t : timings) {
    EXPECT_EQ(t.runs, 4u);
    EXPECT_GE(t.total_ms, 4 * t.median_ms * 0.5);
    EXPECT_GE(t.total_ms, t.last_ms);
    EXPECT_GT(t.median_ms, 0.0);
    EXPECT_LT(t.median_ms, 1000.0);
  }
  EXPECT_NEAR(graph.last_run_ms(), timings[0].last_ms + timings[1].last_ms, 1e-9);
}

TEST_F(GraphTest, TimingHistoryStaysBoundedOverLongReplays) {
  vk::Buffer a = make("a"), b = make("b");
  vk::Graph graph(context, "long");
  scale(graph, "only", a, b, 2);
  const std::size_t runs = vk::Graph::kMedianWindow + 100;
  double sum_of_last = 0;
  for (std::size_t i = 0; i < runs; ++i) {
    graph.run();
    sum_of_last += graph.timings()[0].last_ms;
  }
  if (!context.info().timestamps) {
    GTEST_SKIP() << context.info().name << " has no compute timestamps";
  }
  const vk::NodeTiming t = graph.timings()[0];
  EXPECT_EQ(t.runs, runs);  // the sums cover every run, the median window only the latest
  EXPECT_NEAR(t.total_ms, sum_of_last, 1e-9 * runs);
  EXPECT_GT(t.median_ms, 0.0);
}

TEST_F(GraphTest, CountsBytesPerTier) {
  vk::Buffer a = make("a"), b = make("b", vk::Tier::Channel), c = make("c", vk::Tier::Host);
  vk::Graph graph(context, "traffic");
  scale(graph, "first", a, b, 2);
  scale(graph, "second", b, c, 3).bram(100);
  const vk::TierTraffic t = graph.traffic();
  EXPECT_EQ(t[vk::Tier::Dram], kCount * 4u);
  EXPECT_EQ(t[vk::Tier::Channel], 2u * kCount * 4u);  // written once, read once
  EXPECT_EQ(t[vk::Tier::Host], kCount * 4u);
  EXPECT_EQ(t[vk::Tier::Bram], 100u);
}

TEST_F(GraphTest, RejectsBindingABufferTwiceInOneNode) {
  vk::Buffer a = make("a");
  vk::Graph graph(context, "alias");
  EXPECT_THROW(graph.dispatch("alias", kernel, {1}).read(0, a).write(1, a), Error);
}

TEST_F(GraphTest, RejectsNodesAfterRecording) {
  vk::Buffer a = make("a"), b = make("b");
  vk::Graph graph(context, "closed");
  scale(graph, "first", a, b, 2);
  graph.record();
  EXPECT_THROW(graph.dispatch("late", kernel, {1}), Error);
}

TEST_F(GraphTest, RejectsTooManyWorkgroups) {
  vk::Graph graph(context, "huge");
  EXPECT_THROW(graph.dispatch("huge", kernel, {context.info().max_workgroup_count[0] + 1u}), Error);
  EXPECT_THROW(graph.dispatch("empty", kernel, {0}), Error);
}

}  // namespace
}  // namespace vkslam
