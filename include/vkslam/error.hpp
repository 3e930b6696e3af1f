#pragma once
// vkslam::Error, the one error type of vkslam: a one-line message written for a person, naming
// the input and what is wrong with it (a bad parameter, an image of the wrong size or type, a
// missing file or device). Every function of the public API reports bad input and a missing
// Vulkan device this way; anything else that escapes (std::bad_alloc, ...) is an internal error.
#include <stdexcept>
#include <string>

namespace vkslam {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace vkslam
