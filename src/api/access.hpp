#pragma once
// What the public front types (src/api/*.cpp) share: the Context's runtime, a GraphInfo snapshot
// of a runtime graph and the pose conversions. Not installed.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>

#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vkslam/context.hpp"
#include "vkslam/error.hpp"
#include "vkslam/graph.hpp"

namespace vkslam::detail {

struct ContextAccess {
  static vk::Context& runtime(Context& context) { return *context.impl_; }
};

GraphInfo describe_graph(const vk::Graph& graph);

// Runs `call`; a vkslam::Error whose message starts with the pipeline's own prefix (`internal`,
// "dynamic filter: ") is thrown again with the front type's name instead ("DynamicFilter: "),
// so that the messages a user sees name the type they used.
template <class F>
decltype(auto) with_front_name(std::string_view internal, std::string_view front, F&& call) {
  try {
    return call();
  } catch (const Error& e) {
    const std::string_view message = e.what();
    if (message.substr(0, internal.size()) != internal) {
      throw;
    }
    throw Error(std::string(front) + std::string(message.substr(internal.size())));
  }
}

// `what`: the name the error message gives the pose. Throws vkslam::Error unless the matrix is a
// rigid transform (orthonormal rotation with determinant 1, last row 0 0 0 1) within 1e-6.
Eigen::Isometry3d to_isometry(const cv::Matx44d& pose, const std::string& what);
cv::Matx44d to_matx(const Eigen::Isometry3d& pose);

}  // namespace vkslam::detail
