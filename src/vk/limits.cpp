#include "vk/limits.hpp"

#include <cstdio>

#include "util/error.hpp"
#include "vk/context.hpp"

namespace vkslam::vk {

std::string mebibytes(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return text;
}

void require_memory(const Context& context, const std::string& what, std::uint64_t largest_bytes,
                    std::uint64_t total_bytes, const std::string& lower) {
  const DeviceInfo& info = context.info();
  if (largest_bytes > info.max_storage_buffer_range) {
    throw Error(what + " needs a buffer of " + mebibytes(largest_bytes) + ", more than " +
                info.name + "'s maxStorageBufferRange (" +
                mebibytes(info.max_storage_buffer_range) + "): " + lower);
  }
  if (info.device_local_bytes == 0) {
    return;
  }
  const std::uint64_t held = context.live().device_bytes;
  const std::uint64_t free = info.device_local_bytes > held ? info.device_local_bytes - held : 0;
  if (total_bytes > free) {
    throw Error(what + " needs " + mebibytes(total_bytes) + " of device memory; " + info.name +
                " has " + mebibytes(info.device_local_bytes) +
                (held > 0 ? " (" + mebibytes(free) + " free)" : std::string()) + ": " + lower);
  }
}

}  // namespace vkslam::vk
