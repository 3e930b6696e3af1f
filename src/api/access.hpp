#pragma once
// What the public front types (src/api/*.cpp) share: the Context's runtime, a GraphInfo snapshot
// of a runtime graph and the pose conversions. Not installed.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vkslam/context.hpp"
#include "vkslam/graph.hpp"

namespace vkslam::detail {

struct ContextAccess {
  static vk::Context& runtime(Context& context) { return *context.impl_; }
};

GraphInfo describe_graph(const vk::Graph& graph);

// `what`: the name the error message gives the pose. Throws vkslam::Error unless the matrix is a
// rigid transform (orthonormal rotation with determinant 1, last row 0 0 0 1) within 1e-6.
Eigen::Isometry3d to_isometry(const cv::Matx44d& pose, const std::string& what);
cv::Matx44d to_matx(const Eigen::Isometry3d& pose);

}  // namespace vkslam::detail
