#include "vkslam/context.hpp"

#include <cmath>

#include "api/access.hpp"
#include "vk/kernel.hpp"

namespace vkslam {
namespace {

DeviceInfo public_info(const vk::DeviceInfo& d) {
  DeviceInfo info;
  info.index = d.index;
  info.name = d.name;
  info.type = vk::device_type_name(d.type);
  info.driver = d.driver_name + (d.driver_info.empty() ? "" : ": " + d.driver_info);
  info.api_version = d.api_version;
  info.shared_memory_bytes = d.max_shared_memory_bytes;
  info.device_local_bytes = d.device_local_bytes;
  info.timestamps = d.timestamps;
  info.usable = d.usable;
  return info;
}

}  // namespace

ContextOptions ContextOptions::from_environment() {
  const vk::ContextOptions env = vk::ContextOptions::from_environment();
  ContextOptions options;
  options.validation = env.validation;
  options.device = env.device;
  options.force_staging = env.force_staging;
  return options;
}

std::vector<DeviceInfo> list_devices() {
  std::vector<DeviceInfo> out;
  for (const vk::DeviceInfo& d : vk::list_devices()) {
    out.push_back(public_info(d));
  }
  return out;
}

Context::Context(const ContextOptions& options) {
  vk::ContextOptions runtime;
  runtime.validation = options.validation;
  runtime.device = options.device;
  runtime.force_staging = options.force_staging;
  impl_ = std::make_unique<vk::Context>(std::move(runtime));
  info_ = public_info(impl_->info());
}

Context::~Context() = default;

bool Context::validation() const {
  return impl_->validation();
}

std::uint64_t Context::validation_messages() const {
  return impl_->validation_message_count();
}

std::string shader_dir() {
  return vk::shader_dir().string();
}

namespace detail {

GraphInfo describe_graph(const vk::Graph& graph) {
  GraphInfo info;
  info.name = graph.name();
  info.barriers = graph.barriers().size();
  info.runs = graph.runs();
  info.last_run_ms = graph.last_run_ms();
  const std::vector<vk::NodeTiming> timings = graph.timings();
  std::size_t i = 0;
  for (const vk::Node& node : graph.nodes()) {
    NodeInfo n;
    n.name = node.name();
    n.kernel = node.kernel() ? node.kernel()->desc().shader : "";
    n.groups[0] = node.groups().x;
    n.groups[1] = node.groups().y;
    n.groups[2] = node.groups().z;
    n.indirect = node.indirect();
    if (i < timings.size()) {
      n.last_ms = timings[i].last_ms;
      n.median_ms = timings[i].median_ms;
      n.total_ms = timings[i].total_ms;
      n.runs = timings[i].runs;
    }
    const vk::TierTraffic traffic = node.traffic();
    n.dram_bytes = traffic[vk::Tier::Dram];
    n.bram_bytes = traffic[vk::Tier::Bram];
    n.channel_bytes = traffic[vk::Tier::Channel];
    n.host_bytes = traffic[vk::Tier::Host];
    info.nodes.push_back(std::move(n));
    ++i;
  }
  return info;
}

Eigen::Isometry3d to_isometry(const cv::Matx44d& pose, const std::string& what) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!std::isfinite(pose(r, c))) {
        throw Error(what + ": element (" + std::to_string(r) + ", " + std::to_string(c) +
                    ") is not finite");
      }
      m(r, c) = pose(r, c);
    }
  }
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  const double orthogonality =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > 1e-6 || std::abs(rotation.determinant() - 1) > 1e-6) {
    throw Error(what + ": the upper-left 3x3 is not a rotation (orthonormal, determinant 1)");
  }
  if (m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0 || m(3, 3) != 1) {
    throw Error(what + ": the last row must be 0 0 0 1");
  }
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.matrix() = m;
  return iso;
}

cv::Matx44d to_matx(const Eigen::Isometry3d& pose) {
  cv::Matx44d out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      out(r, c) = pose.matrix()(r, c);
    }
  }
  return out;
}

}  // namespace detail
}  // namespace vkslam
