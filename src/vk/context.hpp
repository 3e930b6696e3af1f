#pragma once
// The Vulkan context: instance, the chosen device, one compute queue and a command pool.
// Passed explicitly to everything that runs on the device; there is no global context.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vkslam::vk {

enum class DeviceType { DiscreteGpu, IntegratedGpu, VirtualGpu, Cpu, Other };
const char* device_type_name(DeviceType type);

// What `vkslam devices` shows and what kernels are sized against.
struct DeviceInfo {
  std::uint32_t index = 0;
  std::string name;
  DeviceType type = DeviceType::Other;
  std::string driver_name;
  std::string driver_info;
  std::uint32_t api_version = 0;
  std::uint32_t max_shared_memory_bytes = 0;  // maxComputeSharedMemorySize: the Bram tier's limit
  std::uint32_t max_workgroup_invocations = 0;
  std::uint32_t max_workgroup_count[3] = {0, 0, 0};
  std::uint32_t max_storage_buffer_range = 0;
  std::uint32_t max_push_constants_bytes = 0;
  std::uint32_t subgroup_size = 0;
  bool timestamps = false;         // compute-queue timestamps are supported
  double timestamp_period_ns = 0;  // nanoseconds per timestamp tick
  std::uint64_t device_local_bytes = 0;
  bool device_local_host_visible = false;  // true on lavapipe and unified-memory GPUs: no staging
  bool usable = false;                     // Vulkan 1.2 and a compute queue
};

struct ContextOptions {
  // Khronos validation with synchronization validation. Default: VKSLAM_VALIDATION=1.
  bool validation = false;
  // Device index or case-insensitive name substring. Default: VKSLAM_DEVICE, else the best
  // hardware GPU, else a CPU device (lavapipe).
  std::optional<std::string> device;
  // Never map device memory, so uploads and downloads go through staging buffers as on a
  // discrete GPU even where device memory is host-visible (lavapipe). Default:
  // VKSLAM_FORCE_STAGING.
  bool force_staging = false;
  // Called for every validation message; default prints it to stderr.
  std::function<void(std::string_view)> on_validation_message;

  static ContextOptions from_environment();
};

// Objects alive on a context that were made through the wrappers (Buffer, Kernel, Graph), and the
// memory the live buffers hold. The soak samples them to find leaks; Buffer checks the device
// heap against device_bytes. One context is used from one thread at a time, so plain counters.
struct LiveObjects {
  std::int64_t buffers = 0;
  std::int64_t kernels = 0;
  std::int64_t graphs = 0;
  std::uint64_t device_bytes = 0;  // Dram and Channel buffers
  std::uint64_t host_bytes = 0;    // Host buffers
};

// Lists every physical device Vulkan reports. Throws vkslam::Error when there is none.
std::vector<DeviceInfo> list_devices();

class Context {
 public:
  explicit Context(ContextOptions options = ContextOptions::from_environment());
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceInfo& info() const { return info_; }
  bool validation() const { return validation_; }
  bool force_staging() const { return options_.force_staging; }
  std::uint64_t validation_message_count() const { return validation_messages_; }
  const LiveObjects& live() const { return live_; }
  LiveObjects& live() { return live_; }

  VkDevice device() const { return device_; }
  VkPhysicalDevice physical_device() const { return physical_device_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return queue_family_; }
  VkCommandPool command_pool() const { return command_pool_; }

  // A memory type index with `required` flags (and `preferred` where possible) among `type_bits`.
  std::optional<std::uint32_t> find_memory_type(std::uint32_t type_bits,
                                                VkMemoryPropertyFlags required,
                                                VkMemoryPropertyFlags preferred = 0) const;
  VkMemoryPropertyFlags memory_type_flags(std::uint32_t index) const;

  // Records commands into a one-shot command buffer, submits it and waits for it.
  void submit_now(const std::function<void(VkCommandBuffer)>& record);
  // Submits a recorded command buffer and waits for it.
  void submit_and_wait(VkCommandBuffer command_buffer);

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(
      VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
      const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

  void release();

  ContextOptions options_;
  bool validation_ = false;
  std::uint64_t validation_messages_ = 0;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_properties_{};
  DeviceInfo info_;
  LiveObjects live_;
};

}  // namespace vkslam::vk
