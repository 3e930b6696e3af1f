#include "pipelines/cnn/buffer_plan.hpp"

#include <gtest/gtest.h>

#include <random>

#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

TEST(CnnBufferPlan, TensorsWithOverlappingLivesNeverShareABuffer) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<LiveTensor> tensors(1 + rng() % 40);
    for (LiveTensor& t : tensors) {
      t.first_step = static_cast<int>(rng() % 30);
      t.last_step = rng() % 8 == 0 ? kLivesToTheEnd : t.first_step + static_cast<int>(rng() % 6);
      t.bytes = 1 + rng() % 1000;
      t.pool = static_cast<int>(rng() % 2);
    }
    const BufferPlan plan = plan_buffers(tensors);
    ASSERT_EQ(plan.buffer_of.size(), tensors.size());
    for (std::size_t a = 0; a < tensors.size(); ++a) {
      const int b = plan.buffer_of[a];
      ASSERT_GE(b, 0);
      EXPECT_EQ(plan.buffer_pool[b], tensors[a].pool);
      EXPECT_GE(plan.buffer_bytes[b], tensors[a].bytes);
      for (std::size_t c = a + 1; c < tensors.size(); ++c) {
        if (plan.buffer_of[c] != b) {
          continue;
        }
        const bool apart = tensors[a].last_step < tensors[c].first_step ||
                           tensors[c].last_step < tensors[a].first_step;
        EXPECT_TRUE(apart) << "trial " << trial << ": tensors " << a << " and " << c;
      }
    }
  }
}

TEST(CnnBufferPlan, AChainNeedsTwoBuffers) {
  // Each layer reads the tensor before it: the seed's ping-pong pair.
  std::vector<LiveTensor> chain;
  for (int s = 0; s < 10; ++s) {
    chain.push_back({s, s + 1, 100u * static_cast<std::size_t>(s + 1), 0});
  }
  const BufferPlan plan = plan_buffers(chain);
  EXPECT_EQ(plan.buffer_bytes.size(), 2u);
  EXPECT_EQ(plan.buffer_bytes[0] + plan.buffer_bytes[1], 1000u + 900u);
}

TEST(CnnBufferPlan, ATensorReadBeforeItIsWrittenIsAnError) {
  EXPECT_THROW(plan_buffers({{5, 4, 8, 0}}), Error);
}

}  // namespace
}  // namespace vkslam::cnn
