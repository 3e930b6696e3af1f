#pragma once
// vkslam::Context: the Vulkan instance, the chosen device and its compute queue. Every front type
// (KinectFusion, OrbExtractor, ...) runs on a Context passed to its constructor; the Context must
// outlive them. There is no global context: two Contexts are two independent devices (or two
// uses of one device). Not thread-safe: use one Context and its front types from one thread.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vkslam/error.hpp"

namespace vkslam {

namespace vk {
class Context;
}
namespace detail {
struct ContextAccess;
}

// One Vulkan physical device, as list_devices() and Context::device() report it.
struct DeviceInfo {
  std::uint32_t index = 0;  // Vulkan's enumeration order: the number ContextOptions::device takes
  std::string name;         // for example "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string type;         // "discrete GPU", "integrated GPU", "virtual GPU", "CPU" or "other"
  std::string driver;       // the driver's name and version, for example "llvmpipe: Mesa 22.3.6"
  std::uint32_t api_version = 0;          // VK_MAKE_API_VERSION-encoded Vulkan version
  std::uint32_t shared_memory_bytes = 0;  // per workgroup (maxComputeSharedMemorySize)
  std::uint64_t device_local_bytes = 0;   // the largest device-local memory heap
  bool timestamps = false;  // per-node GPU times are measured (GraphInfo times are 0 without)
  bool usable = false;      // Vulkan 1.2 and a compute queue: a Context can run on it
};

struct ContextOptions {
  // Khronos validation and synchronization validation (needs vulkan-validationlayers). Any
  // message is printed to stderr and counted (Context::validation_messages()).
  bool validation = false;
  // A device index or a case-insensitive substring of its name. Empty: the best hardware GPU,
  // else a CPU device (Mesa's lavapipe).
  std::optional<std::string> device;
  // Copy through staging buffers even where device memory is host-visible, as on a discrete GPU.
  bool force_staging = false;

  // The options the environment sets, as the vkslam command reads them: VKSLAM_VALIDATION=1,
  // VKSLAM_DEVICE=<index or name>, VKSLAM_FORCE_STAGING=1.
  static ContextOptions from_environment();
};

// Every physical device Vulkan reports. Throws vkslam::Error when Vulkan reports none.
std::vector<DeviceInfo> list_devices();

class Context {
 public:
  // Creates the instance and the device. Throws vkslam::Error naming the problem when there is
  // no Vulkan driver, no usable device, no device matching options.device, or validation was
  // asked for without the validation layer.
  explicit Context(const ContextOptions& options = ContextOptions::from_environment());
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceInfo& device() const { return info_; }
  bool validation() const;
  // Validation messages so far (0 when validation is off).
  std::uint64_t validation_messages() const;

 private:
  friend struct detail::ContextAccess;
  std::unique_ptr<vk::Context> impl_;
  DeviceInfo info_;
};

// The folder the compiled shaders are read from: VKSLAM_SHADER_DIR if set, else
// <prefix>/share/vkslam/shaders of the prefix libvkslam is installed in (or of the build tree
// it was built in). A front type whose shaders are missing there throws vkslam::Error naming
// the file.
std::string shader_dir();

}  // namespace vkslam
