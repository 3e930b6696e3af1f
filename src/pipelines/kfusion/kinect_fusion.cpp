#include "pipelines/kfusion/kinect_fusion.hpp"
#include "pipelines/kfusion/rgba_image.hpp"

#include <cmath>

#include "util/error.hpp"
#include "vk/limits.hpp"

namespace vkslam::kfusion {
namespace {

constexpr float kMetresPerUnit = 1.0f / 5000.0f;  // frames are fed as TUM depth units
// An empty voxel: tsdf 1 (32766), weight 0, as SLAMBench's initVolume.
constexpr std::uint32_t kEmptyVoxel = 0x00007FFEu;

std::string kernel_label(const vk::Node& node) {
  const std::string name = node.kernel() ? node.kernel()->name() : node.name();
  const std::string prefix = "kfusion/";
  return name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
}

void check_config(const KinectFusionConfig& c) {
  if (c.pyramid_iterations.empty() || c.pyramid_iterations.size() > 6) {
    throw Error("--pyramid-levels needs 1 to 6 levels");
  }
  for (int it : c.pyramid_iterations) {
    if (it < 0 || it > 1000) {
      throw Error("--pyramid-levels: iterations per level must be 0..1000");
    }
  }
  if (c.tracking_rate == 0 || c.integration_rate == 0 || c.rendering_rate == 0) {
    throw Error("--tracking-rate, --integration-rate and --rendering-rate must be at least 1");
  }
  if (!(c.mu_m > 0)) {
    throw Error("--mu must be positive");
  }
}

// The volume is one buffer of resolution^3 voxels (4 bytes each): checked against the device
// before anything is allocated, naming the largest resolution that fits.
void check_device_fits(const vk::Context& context, const KinectFusionConfig& c) {
  const std::uint64_t r = c.volume.resolution;
  const std::uint64_t volume_bytes = r * r * r * 4;
  const std::uint64_t range = context.info().max_storage_buffer_range;
  const std::uint64_t heap = context.info().device_local_bytes;
  const std::uint64_t budget = heap > 0 ? std::min(range, heap) : range;
  std::uint64_t fits = 0;
  while ((fits + kBrickVoxels) * (fits + kBrickVoxels) * (fits + kBrickVoxels) * 4 <= budget) {
    fits += kBrickVoxels;
  }
  const std::uint64_t pixels = std::uint64_t{c.input.width / std::max(1u, c.compute_size_ratio)} *
                               (c.input.height / std::max(1u, c.compute_size_ratio));
  // The volume, its brick map, and the per-pixel maps (vertex and normal maps at 16 bytes, the
  // pyramids and renders at 4).
  const std::uint64_t total = volume_bytes +
                              r * r * r / (kBrickVoxels * kBrickVoxels * kBrickVoxels) * 4 +
                              pixels * (16 * 8 + 4 * 8);
  const std::string lower = "lower --volume-resolution to " + std::to_string(fits) + " or less";
  vk::require_memory(context, "KinectFusion's TSDF volume of " + std::to_string(r) + "^3 voxels",
                     volume_bytes, total, lower);
}

}  // namespace

CameraK compute_camera(const CameraK& input, std::uint32_t ratio) {
  const float r = static_cast<float>(ratio);
  return {input.fx / r, input.fy / r, input.cx / r, input.cy / r};
}

struct KinectFusion::Impl {
  Impl(vk::Context& context, const KinectFusionConfig& config)
      : context(context),
        k(kfusion::compute_camera(config.input_camera, config.compute_size_ratio)),
        preprocess(context,
                   PreprocessConfig{config.input, config.compute_size_ratio, kMetresPerUnit, k,
                                    static_cast<int>(config.pyramid_iterations.size())}),
        size(preprocess.compute()),
        reference_vertex(context, "kfusion reference vertex", size.pixels() * 16, vk::Tier::Dram),
        reference_normal(context, "kfusion reference normal", size.pixels() * 16, vk::Tier::Dram),
        probe_vertex(context, "kfusion probe vertex", size.pixels() * 16, vk::Tier::Dram),
        probe_normal(context, "kfusion probe normal", size.pixels() * 16, vk::Tier::Dram),
        volume(context, "kfusion volume",
               std::size_t{config.volume.resolution} * config.volume.resolution *
                   config.volume.resolution * 4,
               vk::Tier::Dram),
        bricks(context, "kfusion bricks", std::size_t{brick_count(config.volume)} * 4,
               vk::Tier::Dram),
        integrate_view(context, "kfusion integrate view", sizeof(ViewParams), vk::Tier::Host),
        raycast_view(context, "kfusion raycast view", sizeof(ViewParams), vk::Tier::Host),
        probe_view(context, "kfusion probe view", sizeof(ViewParams), vk::Tier::Host),
        render_view(context, "kfusion render view", sizeof(ViewParams), vk::Tier::Host),
        depth_rgba(context, "kfusion depth render", size.pixels() * 4, vk::Tier::Dram),
        track_rgba(context, "kfusion track render", size.pixels() * 4, vk::Tier::Dram),
        volume_rgba(context, "kfusion volume render", size.pixels() * 4, vk::Tier::Dram),
        integrate_kernel(context, integrate_desc(config.volume, size.width, size.height)),
        raycast_kernel(context, raycast_desc(config.volume, size.width, size.height)),
        render_depth_kernel(context, render_depth_desc(size.width, size.height)),
        render_track_kernel(context, render_track_desc(size.width, size.height)),
        render_volume_kernel(context, render_volume_desc(config.volume, size.width, size.height)),
        preprocess_graph(context, "kfusion preprocess"),
        integrate_graph(context, "kfusion integrate"),
        raycast_graph(context, "kfusion raycast"),
        probe_graph(context, "kfusion probe raycast"),
        render_graph(context, "kfusion render") {
    std::vector<TrackLevelInput> levels;
    for (int l = 0; l < preprocess.levels(); ++l) {
      const ImageSize s = preprocess.level_sizes()[l];
      levels.push_back({&preprocess.vertex(l), &preprocess.normal(l), s.width, s.height});
    }
    TrackingConfig tracking;
    tracking.pyramid_iterations = config.pyramid_iterations;
    tracking.icp_threshold = config.icp_threshold;
    tracker =
        std::make_unique<IcpTracker>(context, levels, reference_vertex, reference_normal, tracking);

    volume.fill(kEmptyVoxel);
    bricks.fill(static_cast<std::uint32_t>(kBrickFree));
    reference_vertex.fill(0);
    reference_normal.fill(0);

    preprocess.add_nodes(preprocess_graph);
    preprocess_graph.record();

    IntegratePush integrate_push;
    integrate_push.k = k;
    integrate_push.mu_m = config.mu_m;
    integrate_graph.dispatch("kfusion/integrate", integrate_kernel, integrate_groups(config.volume))
        .read_write(0, volume)
        .read_write(1, bricks)
        .read(2, preprocess.depth_m())
        .read(3, integrate_view)
        .push(integrate_push);
    integrate_graph.record();

    const RaycastPush ray = raycast_push(config.volume, k, config.mu_m);
    raycast_graph.dispatch("kfusion/raycast", raycast_kernel, ray_groups(size.width, size.height))
        .read(0, volume)
        .read(1, bricks)
        .read(2, raycast_view)
        .write(3, reference_vertex)
        .write(4, reference_normal)
        .push(ray);
    raycast_graph.record();
    probe_graph.dispatch("kfusion/raycast", raycast_kernel, ray_groups(size.width, size.height))
        .read(0, volume)
        .read(1, bricks)
        .read(2, probe_view)
        .write(3, probe_vertex)
        .write(4, probe_normal)
        .push(ray);
    probe_graph.record();

    render_graph
        .dispatch("kfusion/render_depth", render_depth_kernel,
                  pixel_groups(size.width, size.height))
        .read(0, preprocess.depth_m())
        .write(1, depth_rgba)
        .push(RenderDepthPush{});
    render_graph
        .dispatch("kfusion/render_track", render_track_kernel,
                  pixel_groups(size.width, size.height))
        .read(0, tracker->track_data(0))
        .write(1, track_rgba);
    render_graph
        .dispatch("kfusion/render_volume", render_volume_kernel,
                  ray_groups(size.width, size.height))
        .read(0, volume)
        .read(1, bricks)
        .read(2, render_view)
        .write(3, volume_rgba)
        .push(render_volume_push(config.volume, k, config.mu_m));
    render_graph.record();
  }

  std::vector<const vk::Graph*> graphs() const {
    std::vector<const vk::Graph*> all{&preprocess_graph};
    for (std::size_t l = 0; l < tracker->levels(); ++l) {
      all.push_back(&tracker->graph(l));
    }
    all.insert(all.end(), {&integrate_graph, &raycast_graph, &render_graph});
    return all;
  }

  // Sum of every node's total GPU time so far, by kernel.
  std::map<std::string, double> totals() const {
    std::map<std::string, double> out;
    for (const vk::Graph* g : graphs()) {
      const auto timings = g->timings();
      for (std::size_t i = 0; i < timings.size(); ++i) {
        out[kernel_label(g->nodes()[i])] += timings[i].total_ms;
      }
    }
    return out;
  }

  vk::Context& context;
  CameraK k;
  PreprocessStage preprocess;
  ImageSize size;
  vk::Buffer reference_vertex, reference_normal, probe_vertex, probe_normal;
  vk::Buffer volume, bricks;
  vk::Buffer integrate_view, raycast_view, probe_view, render_view;
  vk::Buffer depth_rgba, track_rgba, volume_rgba;
  vk::Kernel integrate_kernel, raycast_kernel, render_depth_kernel, render_track_kernel,
      render_volume_kernel;
  std::unique_ptr<IcpTracker> tracker;
  vk::Graph preprocess_graph, integrate_graph, raycast_graph, probe_graph, render_graph;
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d raycast_pose = Eigen::Matrix4d::Identity();
  std::uint32_t frame = 0;
};

KinectFusion::KinectFusion(vk::Context& context, KinectFusionConfig config)
    : config_((check_config(config), check_device_fits(context, config), std::move(config))),
      impl_(std::make_unique<Impl>(context, config_)) {
  impl_->pose = initial_pose().matrix();
  impl_->raycast_pose = impl_->pose;
}

KinectFusion::~KinectFusion() = default;

Eigen::Isometry3d KinectFusion::initial_pose() const {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = config_.volume.size_m * Eigen::Vector3d(config_.initial_pos_factor.x,
                                                               config_.initial_pos_factor.y,
                                                               config_.initial_pos_factor.z);
  return pose;
}

Eigen::Isometry3d KinectFusion::pose() const {
  return Eigen::Isometry3d(impl_->pose);
}
ImageSize KinectFusion::compute_size() const {
  return impl_->size;
}
std::uint32_t KinectFusion::frames() const {
  return impl_->frame;
}
CameraK KinectFusion::compute_camera() const {
  return impl_->k;
}

FrameResult KinectFusion::process(const cv::Mat& depth_m,
                                  const std::optional<Eigen::Isometry3d>& known_pose) {
  Impl& s = *impl_;
  if (depth_m.type() != CV_32FC1 || depth_m.cols != static_cast<int>(config_.input.width) ||
      depth_m.rows != static_cast<int>(config_.input.height)) {
    throw Error("kfusion: frame " + std::to_string(s.frame) + " is " +
                std::to_string(depth_m.cols) + "x" + std::to_string(depth_m.rows) +
                " depth, expected " + std::to_string(config_.input.width) + "x" +
                std::to_string(config_.input.height) + " metres (CV_32FC1)");
  }
  const std::map<std::string, double> before = s.totals();
  FrameResult result;
  result.frame = s.frame;

  std::vector<std::uint16_t> units(config_.input.pixels());
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* row = depth_m.ptr<float>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      const float z = row[x];
      const float u = std::isfinite(z) && z > 0 ? std::round(z / kMetresPerUnit) : 0.0f;
      units[static_cast<std::size_t>(y) * depth_m.cols + x] =
          static_cast<std::uint16_t>(std::min(u, 65535.0f));
    }
  }
  s.preprocess.upload_depth(units);
  s.preprocess_graph.run();

  if (known_pose) {
    s.pose = known_pose->matrix();
    result.tracked = true;
  } else if (s.frame % config_.tracking_rate == 0) {
    const TrackingOutcome outcome = s.tracker->track(s.pose, s.raycast_pose, s.k);
    result.tracked = outcome.tracked;
    result.icp_iterations = outcome.iterations;
  }

  if ((result.tracked && s.frame % config_.integration_rate == 0) || s.frame <= 3) {
    const ViewParams view = make_view_params(Eigen::Isometry3d(s.pose));
    s.integrate_view.upload(&view, sizeof(view));
    s.integrate_graph.run();
    result.integrated = true;
  }

  if (s.frame > 2) {
    s.raycast_pose = s.pose;
    const ViewParams view = make_view_params(Eigen::Isometry3d(s.raycast_pose));
    s.raycast_view.upload(&view, sizeof(view));
    s.raycast_graph.run();
  }

  if (s.frame % config_.rendering_rate == 0) {
    const ViewParams view = make_view_params(Eigen::Isometry3d(s.pose));
    s.render_view.upload(&view, sizeof(view));
    s.render_graph.run();
    result.rendered = true;
  }

  result.world_from_camera = Eigen::Isometry3d(s.pose);
  for (const auto& [kernel, total] : s.totals()) {
    const auto it = before.find(kernel);
    const double ms = total - (it == before.end() ? 0.0 : it->second);
    result.kernel_ms[kernel] = ms;
    result.gpu_ms += ms;
  }
  ++s.frame;
  return result;
}

cv::Mat KinectFusion::render_depth() const {
  return rgba_to_bgr(impl_->depth_rgba.download_as<std::uint32_t>(impl_->size.pixels()),
                     impl_->size);
}
cv::Mat KinectFusion::render_track() const {
  return rgba_to_bgr(impl_->track_rgba.download_as<std::uint32_t>(impl_->size.pixels()),
                     impl_->size);
}
cv::Mat KinectFusion::render_volume() const {
  return rgba_to_bgr(impl_->volume_rgba.download_as<std::uint32_t>(impl_->size.pixels()),
                     impl_->size);
}

cv::Mat KinectFusion::raycast_depth(const Eigen::Isometry3d& world_from_camera) {
  Impl& s = *impl_;
  const ViewParams view = make_view_params(world_from_camera);
  s.probe_view.upload(&view, sizeof(view));
  s.probe_graph.run();
  const std::vector<glm::vec4> vertex = s.probe_vertex.download_as<glm::vec4>(s.size.pixels());
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  cv::Mat depth(static_cast<int>(s.size.height), static_cast<int>(s.size.width), CV_32FC1,
                cv::Scalar(0));
  for (std::size_t i = 0; i < vertex.size(); ++i) {
    const glm::vec4 v = vertex[i];
    if (v.x == 0 && v.y == 0 && v.z == 0) {
      continue;
    }
    const Eigen::Vector3d c = camera_from_world * Eigen::Vector3d(v.x, v.y, v.z);
    depth.at<float>(static_cast<int>(i / s.size.width), static_cast<int>(i % s.size.width)) =
        static_cast<float>(c.z());
  }
  return depth;
}

VolumeFile KinectFusion::volume_file() const {
  VolumeFile file;
  file.volume = config_.volume;
  file.mu_m = config_.mu_m;
  file.world_from_camera = pose();
  file.voxels = impl_->volume.download_as<std::uint32_t>(impl_->volume.size() / 4);
  return file;
}

std::vector<const vk::Graph*> KinectFusion::graphs() const {
  return impl_->graphs();
}

}  // namespace vkslam::kfusion
