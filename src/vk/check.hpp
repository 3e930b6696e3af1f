#pragma once
#include <vulkan/vulkan.h>

#include <string>

#include "util/error.hpp"

namespace vkslam::vk {

const char* result_name(VkResult result);
// One line for a failed call: "<what>: <VkResult name>", and for the results a user can act on
// (out of device or host memory, device lost) what to do about it.
std::string result_message(VkResult result, const std::string& what);

// Throws vkslam::Error(result_message(result, what)) unless result is VK_SUCCESS.
inline void check(VkResult result, const std::string& what) {
  if (result != VK_SUCCESS) {
    throw Error(result_message(result, what));
  }
}

}  // namespace vkslam::vk
