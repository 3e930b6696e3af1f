#include "vkslam/kinect_fusion.hpp"

#include <cmath>

#include "api/access.hpp"
#include "pipelines/kfusion/kinect_fusion.hpp"
#include "pipelines/kfusion/marching_cubes.hpp"
#include "pipelines/kfusion/ply.hpp"

namespace vkslam {
namespace {

kfusion::KinectFusionConfig runtime_config(const KinectFusionConfig& c) {
  if (c.width == 0 || c.height == 0) {
    throw Error("KinectFusion: the input size " + std::to_string(c.width) + "x" +
                std::to_string(c.height) + " is empty");
  }
  if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.cx) || !std::isfinite(c.cy)) {
    throw Error("KinectFusion: the focal lengths fx, fy must be positive and cx, cy finite");
  }
  if (!(c.depth_units_per_metre > 0) || !std::isfinite(c.depth_units_per_metre)) {
    throw Error("KinectFusion: depth_units_per_metre must be positive");
  }
  if (c.volume_resolution < 8 || c.volume_resolution > 1024) {
    throw Error("KinectFusion: volume_resolution " + std::to_string(c.volume_resolution) +
                " is outside 8..1024 voxels");
  }
  if (!(c.volume_size_m > 0) || !std::isfinite(c.volume_size_m)) {
    throw Error("KinectFusion: volume_size_m must be positive");
  }
  kfusion::KinectFusionConfig r;
  r.input = {c.width, c.height};
  r.input_camera = {c.fx, c.fy, c.cx, c.cy};
  r.compute_size_ratio = c.compute_size_ratio;
  r.volume = {c.volume_resolution, c.volume_size_m};
  r.initial_pos_factor = {c.initial_position_factor[0], c.initial_position_factor[1],
                          c.initial_position_factor[2]};
  r.tracking_rate = c.tracking_rate;
  r.integration_rate = c.integration_rate;
  r.rendering_rate = c.rendering_rate;
  r.pyramid_iterations = c.pyramid_iterations;
  r.icp_threshold = c.icp_threshold;
  r.mu_m = c.mu_m;
  return r;
}

}  // namespace

KinectFusion::KinectFusion(Context& context, const KinectFusionConfig& config)
    : context_(&context),
      config_(config),
      impl_(std::make_unique<kfusion::KinectFusion>(detail::ContextAccess::runtime(context),
                                                    runtime_config(config))) {}

KinectFusion::~KinectFusion() = default;

KinectFusionFrame KinectFusion::process(const cv::Mat& depth,
                                        const std::optional<cv::Matx44d>& world_from_camera) {
  if (depth.cols != static_cast<int>(config_.width) ||
      depth.rows != static_cast<int>(config_.height)) {
    throw Error("KinectFusion: frame " + std::to_string(frames()) + " is " +
                std::to_string(depth.cols) + "x" + std::to_string(depth.rows) + ", expected " +
                std::to_string(config_.width) + "x" + std::to_string(config_.height));
  }
  cv::Mat depth_m;
  if (depth.type() == CV_16UC1) {
    depth.convertTo(depth_m, CV_32F, 1.0 / config_.depth_units_per_metre);
  } else if (depth.type() == CV_32FC1) {
    depth_m = depth;
  } else {
    throw Error("KinectFusion: frame " + std::to_string(frames()) +
                ": depth must be CV_16UC1 raw units or CV_32FC1 metres, got type " +
                cv::typeToString(depth.type()));
  }
  std::optional<Eigen::Isometry3d> pose;
  if (world_from_camera) {
    pose = detail::to_isometry(*world_from_camera,
                               "KinectFusion: frame " + std::to_string(frames()) + ": the pose");
  }
  const kfusion::FrameResult r = impl_->process(depth_m, pose);
  KinectFusionFrame out;
  out.frame = r.frame;
  out.tracked = r.tracked;
  out.integrated = r.integrated;
  out.rendered = r.rendered;
  out.icp_iterations = r.icp_iterations;
  out.world_from_camera = detail::to_matx(r.world_from_camera);
  out.gpu_ms = r.gpu_ms;
  return out;
}

cv::Matx44d KinectFusion::pose() const {
  return detail::to_matx(impl_->pose());
}
cv::Matx44d KinectFusion::initial_pose() const {
  return detail::to_matx(impl_->initial_pose());
}
std::uint32_t KinectFusion::frames() const {
  return impl_->frames();
}

cv::Mat KinectFusion::render_depth() const {
  return impl_->render_depth();
}
cv::Mat KinectFusion::render_track() const {
  return impl_->render_track();
}
cv::Mat KinectFusion::render_volume() const {
  return impl_->render_volume();
}
cv::Mat KinectFusion::raycast_depth(const cv::Matx44d& world_from_camera) {
  return impl_->raycast_depth(detail::to_isometry(world_from_camera, "KinectFusion: raycast pose"));
}

KinectFusionMesh KinectFusion::mesh() const {
  const kfusion::VolumeFile volume = impl_->volume_file();
  const kfusion::Mesh mesh = kfusion::extract_mesh(detail::ContextAccess::runtime(*context_),
                                                   volume.volume, volume.voxels);
  KinectFusionMesh out;
  out.vertices_m.reserve(mesh.vertices.size());
  out.normals.reserve(mesh.vertices.size());
  for (const kfusion::MeshVertex& v : mesh.vertices) {
    out.vertices_m.emplace_back(v.position_m.x, v.position_m.y, v.position_m.z);
    out.normals.emplace_back(v.normal.x, v.normal.y, v.normal.z);
  }
  out.triangles.reserve(mesh.triangles.size());
  for (const glm::uvec3& t : mesh.triangles) {
    out.triangles.emplace_back(static_cast<int>(t.x), static_cast<int>(t.y), static_cast<int>(t.z));
  }
  return out;
}

void KinectFusion::write_mesh_ply(const std::string& path) const {
  const kfusion::VolumeFile volume = impl_->volume_file();
  kfusion::write_ply(path, kfusion::extract_mesh(detail::ContextAccess::runtime(*context_),
                                                 volume.volume, volume.voxels));
}

std::vector<GraphInfo> KinectFusion::graphs() const {
  std::vector<GraphInfo> out;
  for (const vk::Graph* graph : impl_->graphs()) {
    out.push_back(detail::describe_graph(*graph));
  }
  return out;
}

}  // namespace vkslam
