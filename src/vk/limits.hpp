#pragma once
// Device limits checked before anything is allocated or submitted, so that a workload too large
// for the device fails with one line saying what to lower instead of a driver error (or worse).
#include <cstdint>
#include <string>

namespace vkslam::vk {

class Context;

// Throws vkslam::Error when `what` cannot be allocated on the context's device: its largest
// buffer (`largest_bytes`) is above maxStorageBufferRange, or all its buffers together
// (`total_bytes`) are more than the device memory the live buffers leave. The message names
// `what`, the sizes and the limit, and ends with `lower` (for example "lower
// --volume-resolution to 320 or less").
void require_memory(const Context& context, const std::string& what, std::uint64_t largest_bytes,
                    std::uint64_t total_bytes, const std::string& lower);

std::string mebibytes(std::uint64_t bytes);  // "4096.0 MiB"

}  // namespace vkslam::vk
