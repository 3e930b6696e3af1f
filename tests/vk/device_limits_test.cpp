// Device limits (docs/reliability.md): every workload too large for the device is one
// vkslam::Error saying what to lower, before anything is submitted, and the driver's own
// out-of-memory and device-lost results become the same kind of error. Also the live-object
// counters the soak samples.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/buffer.hpp"
#include "vk/check.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"
#include "vk/limits.hpp"

namespace vkslam {
namespace {

using testing::HasSubstr;

std::string error_of(const std::function<void()>& make) {
  try {
    make();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a vkslam::Error";
  return {};
}

vk::KernelDesc saxpy_desc() {
  vk::KernelDesc desc;
  desc.shader = "test/saxpy";
  desc.storage_buffers = 2;
  desc.push_constant_bytes = 8;
  desc.spec.set(0, 64u).set(1, 0.0f);
  desc.workgroup_invocations = 64;
  return desc;
}

TEST(DeviceLimits, DriverResultsSayWhatHappenedAndWhatToDo) {
  const std::string oom = vk::result_message(VK_ERROR_OUT_OF_DEVICE_MEMORY, "buffer 'x'");
  EXPECT_THAT(oom, HasSubstr("buffer 'x': out of device memory (VK_ERROR_OUT_OF_DEVICE_MEMORY)"));
  EXPECT_THAT(oom, HasSubstr("lower"));
  const std::string host = vk::result_message(VK_ERROR_OUT_OF_HOST_MEMORY, "vkCreateBuffer");
  EXPECT_THAT(host, HasSubstr("out of host memory (VK_ERROR_OUT_OF_HOST_MEMORY)"));
  EXPECT_THAT(host, HasSubstr("lower"));
  const std::string lost = vk::result_message(VK_ERROR_DEVICE_LOST, "vkQueueSubmit");
  EXPECT_THAT(lost, HasSubstr("vkQueueSubmit: the device was lost (VK_ERROR_DEVICE_LOST)"));
  EXPECT_THAT(lost, HasSubstr("rerun"));
  for (const std::string& m : {oom, host, lost}) {
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_EQ(vk::result_message(VK_ERROR_FRAGMENTED_POOL, "pool"), "pool: VK_ERROR_FRAGMENTED_POOL");
  EXPECT_THAT(error_of([] { vk::check(VK_ERROR_DEVICE_LOST, "vkWaitForFences"); }),
              HasSubstr("vkWaitForFences: the device was lost"));
}

// The driver itself refusing memory (asked directly for more than its heap, past our own checks)
// is a VkResult that check() turns into the one-line error. Validation is off for this context:
// the request breaks a valid-usage rule on purpose.
TEST(DeviceLimits, DriverOutOfDeviceMemoryBecomesAnError) {
  vk::ContextOptions options = vk::ContextOptions::from_environment();
  options.validation = false;
  vk::Context context(options);
  VkBufferCreateInfo create{};
  create.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  create.size = 4096;
  create.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  vk::check(vkCreateBuffer(context.device(), &create, nullptr, &buffer), "vkCreateBuffer");
  VkMemoryRequirements requirements{};
  vkGetBufferMemoryRequirements(context.device(), buffer, &requirements);
  vkDestroyBuffer(context.device(), buffer, nullptr);
  const auto type = context.find_memory_type(requirements.memoryTypeBits, 0);
  ASSERT_TRUE(type.has_value());

  VkMemoryAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  alloc.allocationSize = VkDeviceSize{1} << 44;  // 16 TiB: more than any heap or host
  alloc.memoryTypeIndex = *type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  const VkResult result = vkAllocateMemory(context.device(), &alloc, nullptr, &memory);
  if (result == VK_SUCCESS) {
    vkFreeMemory(context.device(), memory, nullptr);
    GTEST_SKIP() << context.info().name << " granted 16 TiB (lazily); nothing to map";
  }
  ASSERT_TRUE(result == VK_ERROR_OUT_OF_DEVICE_MEMORY || result == VK_ERROR_OUT_OF_HOST_MEMORY)
      << vk::result_name(result);
  const std::string message =
      error_of([&] { vk::check(result, "buffer 'huge' on " + context.info().name); });
  EXPECT_THAT(message, HasSubstr("buffer 'huge'"));
  EXPECT_THAT(message, HasSubstr("out of"));
  EXPECT_THAT(message, HasSubstr("lower"));
}

TEST(DeviceLimits, BufferAboveTheStorageBufferRangeSaysWhatToLower) {
  vk::Context& context = test::context();
  const std::size_t too_big = std::size_t{context.info().max_storage_buffer_range} + 4;
  const std::string message =
      error_of([&] { vk::Buffer buffer(context, "too big", too_big, vk::Tier::Dram); });
  EXPECT_THAT(message, HasSubstr("buffer 'too big'"));
  EXPECT_THAT(message, HasSubstr("maxStorageBufferRange"));
  EXPECT_THAT(message, HasSubstr("lower"));
}

// The heap check counts what the live buffers already hold. Filling a real 2 GiB heap would take
// the test machine's memory, so the test claims all but 1 MiB of it in the counter instead.
TEST(DeviceLimits, BuffersTogetherBeyondTheDeviceMemorySayWhatToLower) {
  vk::Context& context = test::context();
  const std::uint64_t heap = context.info().device_local_bytes;
  if (heap == 0) {
    GTEST_SKIP() << context.info().name << " reports no device-local heap";
  }
  const std::uint64_t held = context.live().device_bytes;
  context.live().device_bytes = heap - (1u << 20);
  const std::string message =
      error_of([&] { vk::Buffer buffer(context, "second", 2u << 20, vk::Tier::Dram); });
  context.live().device_bytes = held;
  EXPECT_THAT(message, HasSubstr("buffer 'second'"));
  EXPECT_THAT(message, HasSubstr("more than this device's memory"));
  EXPECT_THAT(message, HasSubstr("lower"));
  // With the real count it fits.
  vk::Buffer fits(context, "second", 2u << 20, vk::Tier::Dram);
  EXPECT_EQ(context.live().device_bytes, held + (2u << 20));
}

TEST(DeviceLimits, RequireMemoryNamesTheWorkloadTheLimitAndWhatToLower) {
  vk::Context& context = test::context();
  const std::uint64_t range = context.info().max_storage_buffer_range;
  const std::string too_large = error_of(
      [&] { vk::require_memory(context, "the widget", range + 1, range + 1, "lower --widgets"); });
  EXPECT_THAT(too_large, HasSubstr("the widget needs a buffer of"));
  EXPECT_THAT(too_large, HasSubstr("maxStorageBufferRange (" + vk::mebibytes(range) + ")"));
  EXPECT_THAT(too_large, HasSubstr(": lower --widgets"));
  if (context.info().device_local_bytes > 0) {
    const std::uint64_t heap = context.info().device_local_bytes;
    const std::string too_much = error_of(
        [&] { vk::require_memory(context, "the widget", 1024, heap + 1, "lower --widgets"); });
    EXPECT_THAT(too_much, HasSubstr("of device memory"));
    EXPECT_THAT(too_much, HasSubstr(vk::mebibytes(heap)));
    EXPECT_THAT(too_much, HasSubstr(": lower --widgets"));
  }
  EXPECT_NO_THROW(vk::require_memory(context, "the widget", 1024, 4096, "lower --widgets"));
}

TEST(DeviceLimits, SharedMemoryTileAboveTheDeviceSaysWhatToLower) {
  vk::KernelDesc desc = saxpy_desc();
  desc.bram_bytes = test::context().info().max_shared_memory_bytes + 4;
  const std::string message = error_of([&] { vk::Kernel kernel(test::context(), desc); });
  EXPECT_THAT(message, HasSubstr("kernel 'test/saxpy'"));
  EXPECT_THAT(message, HasSubstr("maxComputeSharedMemorySize"));
  EXPECT_THAT(message, HasSubstr("lower the tile"));
}

TEST(DeviceLimits, DispatchAboveMaxWorkGroupCountSaysWhatToLower) {
  vk::Context& context = test::context();
  const vk::Kernel kernel(context, saxpy_desc());
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(axis);
    vk::Graph graph(context, "huge");
    vk::Groups groups;
    (axis == 0   ? groups.x
     : axis == 1 ? groups.y
                 : groups.z) = context.info().max_workgroup_count[axis] + 1u;
    const std::string message = error_of([&] { graph.dispatch("node", kernel, groups); });
    EXPECT_THAT(message, HasSubstr("node 'node'"));
    EXPECT_THAT(message, HasSubstr("along axis " + std::to_string(axis)));
    EXPECT_THAT(message, HasSubstr("maxComputeWorkGroupCount"));
    EXPECT_THAT(message, HasSubstr("lower"));
  }
}

TEST(DeviceLimits, LiveObjectsCountWhatIsAliveAndNotWhatFailed) {
  vk::Context& context = test::context();
  const vk::LiveObjects before = context.live();
  {
    vk::Buffer a(context, "a", 256, vk::Tier::Dram);
    vk::Buffer h(context, "h", 64, vk::Tier::Host);
    EXPECT_EQ(context.live().buffers, before.buffers + 2);
    EXPECT_EQ(context.live().device_bytes, before.device_bytes + 256);
    EXPECT_EQ(context.live().host_bytes, before.host_bytes + 64);
    vk::Buffer moved = std::move(a);
    EXPECT_EQ(context.live().buffers, before.buffers + 2);
    moved = vk::Buffer(context, "b", 512, vk::Tier::Dram);  // frees a's memory
    EXPECT_EQ(context.live().buffers, before.buffers + 2);
    EXPECT_EQ(context.live().device_bytes, before.device_bytes + 512);

    EXPECT_THROW(vk::Buffer(context, "none", 0, vk::Tier::Dram), Error);
    EXPECT_EQ(context.live().buffers, before.buffers + 2);

    const vk::Kernel kernel(context, saxpy_desc());
    vk::KernelDesc bad = saxpy_desc();
    bad.bram_bytes = context.info().max_shared_memory_bytes + 4;
    EXPECT_THROW(vk::Kernel(context, bad), Error);
    EXPECT_EQ(context.live().kernels, before.kernels + 1);
    vk::Graph graph(context, "g");
    EXPECT_EQ(context.live().graphs, before.graphs + 1);
  }
  const vk::LiveObjects after = context.live();
  EXPECT_EQ(after.buffers, before.buffers);
  EXPECT_EQ(after.kernels, before.kernels);
  EXPECT_EQ(after.graphs, before.graphs);
  EXPECT_EQ(after.device_bytes, before.device_bytes);
  EXPECT_EQ(after.host_bytes, before.host_bytes);
}

}  // namespace
}  // namespace vkslam
