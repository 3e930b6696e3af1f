// A network too large for the device is one error, before anything is allocated, naming the
// network, the limit and what to lower (docs/reliability.md, "Device limits").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pipelines/cnn/person_net.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

using testing::HasSubstr;

TEST(CnnDeviceLimits, ActivationsBeyondTheDeviceSayToLowerTheInput) {
  vk::Context& context = test::context();
  // The first stage's output, 16 channels at width 0.5 and half the input size: 256 MiB.
  PersonNetConfig config;
  config.input_height = 4096;
  config.input_width = 4096;
  config.width_multiplier = 0.5;
  const std::uint64_t s1_bytes = std::uint64_t{2048} * 2048 * 16 * 4;
  ASSERT_GT(s1_bytes, context.info().max_storage_buffer_range)
      << "the device takes this network; the test needs a larger one";
  const vk::LiveObjects before = context.live();
  try {
    NetworkRuntime runtime(context, build_person_net(config));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_THAT(message, HasSubstr("CNN network 'builtin:person_net'"));
    EXPECT_THAT(message, HasSubstr("maxStorageBufferRange"));
    EXPECT_THAT(message, HasSubstr("lower its input"));
    EXPECT_THAT(message, HasSubstr("4096x4096"));
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  EXPECT_EQ(context.live().buffers, before.buffers) << "buffers were left behind";
  EXPECT_EQ(context.live().device_bytes, before.device_bytes);
}

}  // namespace
}  // namespace vkslam::cnn
