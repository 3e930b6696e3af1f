#pragma once
// What every public-API test needs: a validated context's options and the message of the
// vkslam::Error a call throws.
#include <string>
#include <vkslam/vkslam.hpp>

namespace vkslam_api_test {

inline vkslam::ContextOptions validated() {
  vkslam::ContextOptions options = vkslam::ContextOptions::from_environment();
  options.validation = true;
  return options;
}

template <class F>
std::string error_of(F&& call) {
  try {
    call();
  } catch (const vkslam::Error& e) {
    return e.what();
  }
  return "(no vkslam::Error)";
}

}  // namespace vkslam_api_test
