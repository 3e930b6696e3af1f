#pragma once
// Off-screen renders of a saved TSDF volume (volume.tsdf, volume_file.hpp): no window and no
// graphics pipeline, only the volume kernels of volume.hpp on a graph, so it runs wherever
// KinectFusion runs (lavapipe, any Vulkan GPU). Per view:
//
//   raycast        volume, bricks, view          -> vertex, normal (world)
//   vertex_depth   volume, vertex, view          -> depth_m (along the camera's z; 0 = none)
//   render_depth   depth_m                       -> depth colour (SLAMBench's ramp, white = none)
//   render_volume  volume, bricks, view          -> normals (Shading::Normals)
//   mask_rgba      depth_m, normals              -> normals, black where depth_m is 0
//   render_volume  volume, bricks, view, light   -> shaded (Shading::Lambert)   } a graph of its
//   mask_rgba      depth_m, shaded               -> shaded, black where 0       } own: its light
//                                                                                 may follow the
//                                                                                 camera
// Every ray uses the same near and far planes and the masks follow depth_m, so the three images
// show the same surface: by default only where it was observed (vertex_depth's observed_only).
// Poses are world_from_camera in the volume's frame (the volume spans [0, size]^3), as kfusion's
// trajectory.txt; the camera looks along +z with y down.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pipelines/kfusion/preprocess.hpp"
#include "pipelines/kfusion/types.hpp"
#include "pipelines/kfusion/volume.hpp"
#include "pipelines/kfusion/volume_file.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::kfusion {

// ---- vertex_depth ----------------------------------------------------------------------------
// Bindings: 0 volume (read), 1 vertex (vec4 per pixel, world, read), 2 view (ViewParams; uses
//           camera_from_world), 3 depth_m (float per pixel, written).
// Spec: 0 resolution, 1 size_m, 2 width, 3 height, 4 observed_only. Workgroup 64.
// Groups: pixel_groups(width, height).
// depth_m = (camera_from_world * vertex).z; 0 where vertex is 0 (a miss) and, with observed_only,
// where a voxel of the hit's trilinear cell has weight 0: SLAMBench's raycast ignores weights, so
// a ray arriving from unobserved space (tsdf 1) stops at a false surface on the back of the band
// behind an observed surface.
vk::KernelDesc vertex_depth_desc(const VolumeDesc& volume, std::uint32_t width,
                                 std::uint32_t height, bool observed_only);
// Its CPU reference, in double precision.
std::vector<float> vertex_depth_reference(std::span<const glm::vec4> vertex,
                                          const glm::dmat4& camera_from_world,
                                          std::span<const std::uint32_t> voxels,
                                          const VolumeDesc& volume, bool observed_only);

// ---- mask_rgba -------------------------------------------------------------------------------
// Bindings: 0 depth_m (float per pixel, read), 1 rgba (uint per pixel, read-write).
// Spec: 0 width, 1 height. Workgroup 64. Groups: pixel_groups(width, height).
// rgba becomes black (pack_rgba(0, 0, 0)) where depth_m is not > 0, unchanged elsewhere.
vk::KernelDesc mask_rgba_desc(std::uint32_t width, std::uint32_t height);
void mask_rgba_reference(std::span<const float> depth_m, std::span<std::uint32_t> rgba);

// ---- cameras and views -----------------------------------------------------------------------

// ICL-NUIM's camera (fx 481.2, fy 480, cx 319.5, cy 239.5 at 640x480) scaled to width x height
// as kfusion scales it to its compute size (every entry times width / 640, height / 480).
CameraK icl_nuim_camera(std::uint32_t width, std::uint32_t height);

// An axis-aligned box in the volume's frame, metres.
struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre() const { return 0.5 * (min + max); }
  Eigen::Vector3d corner(int i) const {
    return {i & 1 ? max.x() : min.x(), i & 2 ? max.y() : min.y(), i & 4 ? max.z() : min.z()};
  }
};
Box volume_box(const VolumeDesc& volume);
// The voxels near a surface: observed (weight > 0) and inside the truncation band (|tsdf| < 1),
// each counted with its whole cell. None when the volume holds no surface.
std::optional<Box> surface_box(const VolumeFile& volume);

// A camera at `eye` looking at `target` without roll: its image's up as close to `up` as the view
// allows. The default up is the volume's -y: kfusion's first camera looks along +z with y down, so
// -y is up for a level first camera. Throws vkslam::Error when eye and target coincide or the view
// is along `up`.
inline const Eigen::Vector3d kVolumeUp{0.0, -1.0, 0.0};
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up = kVolumeUp);

struct Orbit {
  std::uint32_t views = 36;
  double radius_m = 0;        // distance from the centre; 0: orbit_fit_radius
  double elevation_deg = 20;  // above the plane through the centre normal to `up`
  Eigen::Vector3d up = kVolumeUp;
};
// `views` cameras on a circle around the volume's centre at `elevation_deg`, looking at the centre,
// equally spaced in azimuth. With the default up, view 0 is on the -z side looking along +z (as
// kfusion's first camera) and the azimuth grows towards +x. Throws vkslam::Error on a bad orbit
// (no views, radius not positive, elevation not within -89..89 degrees, up not a direction).
std::vector<Eigen::Isometry3d> orbit_poses(const VolumeDesc& volume, const Orbit& orbit);
// The least radius (within 1%) at which every view of `orbit` sees all 8 corners of `box` (the
// volume when none) inside the middle 90% of a width x height image through camera `k`.
double orbit_fit_radius(const VolumeDesc& volume, const std::optional<Box>& box, const CameraK& k,
                        ImageSize size, const Orbit& orbit);

// ---- the renderer ----------------------------------------------------------------------------

enum class Light {
  Camera,  // a point light moving with the camera, at light_m in the camera's frame
  Fixed,   // a point light fixed in the volume's frame at light_m (SLAMBench's: kLightM)
};

// The camera light resolve() chooses: up and to the left of the camera by half the middle of the
// depth range on each axis, so surfaces at that depth facing the camera are lit from about 35
// degrees (a light on the camera would flood them white: the shading clamps lambert + ambient).
constexpr glm::vec3 kCameraLightPerDepth{-0.5f, -0.5f, 0.0f};

struct RenderSettings {
  ImageSize size{640, 480};
  CameraK camera = icl_nuim_camera(640, 480);
  float near_m = kNearPlaneM;  // rays start here, or where they enter the volume
  float far_m = 0;             // and end here; 0: resolve() takes the farthest the volume gets
  float depth_near_m = 0;      // the depth colour ramp's ends; both 0: resolve() takes the
  float depth_far_m = 0;       // nearest and farthest the surface gets in any of the views
  Light light = Light::Camera;
  std::optional<glm::vec3> light_m;  // none: resolve() takes kCameraLightPerDepth or kLightM
  bool observed_only = true;         // false: SLAMBench's surfaces, unobserved space's included
};

// `settings` with its automatic entries filled for these views. Throws vkslam::Error naming the
// setting that is out of range (size, camera, planes, depth range).
RenderSettings resolve(RenderSettings settings, const VolumeFile& volume,
                       std::span<const Eigen::Isometry3d> views);

struct RenderedView {
  cv::Mat shaded;   // CV_8UC3 BGR: Lambert plus ambient, black where no surface
  cv::Mat normals;  // CV_8UC3 BGR: the world normal n * 128 + 128 as RGB, black where no surface
  cv::Mat depth;    // CV_8UC3 BGR: depth_m on SLAMBench's ramp (render_depth), white where none
  cv::Mat depth_m;  // CV_32FC1: metres along the camera's z, 0 where no surface
};

class VolumeRenderer {
 public:
  // Uploads the volume and its brick map and records the graph. `settings` must be resolved.
  // Throws vkslam::Error on settings or a volume the kernels cannot take, or when the device lacks
  // memory for it.
  VolumeRenderer(vk::Context& context, const VolumeFile& volume, const RenderSettings& settings);
  ~VolumeRenderer();
  VolumeRenderer(const VolumeRenderer&) = delete;
  VolumeRenderer& operator=(const VolumeRenderer&) = delete;

  RenderedView render(const Eigen::Isometry3d& world_from_camera);

  const RenderSettings& settings() const { return settings_; }
  // GPU time of the latest render (both graphs), ms; 0 where the device has no timestamps.
  double last_render_ms() const;
  std::vector<const vk::Graph*> graphs() const;

 private:
  struct Impl;
  RenderSettings settings_;
  std::unique_ptr<Impl> impl_;
};

// ---- a folder of renders ---------------------------------------------------------------------

struct RenderJob {
  std::vector<Eigen::Isometry3d> poses;  // world_from_camera, volume frame
  std::vector<double> timestamps;        // one per pose, for poses.txt
  RenderSettings settings;               // resolved against the poses by render_views
  bool turntable = false;                // also turntable/frame_NNNN.png: the three side by side
  bool depth16 = false;                  // also depth16_NNNN.png: 16-bit depth, 5000 per metre
  bool quiet = false;                    // no progress on stderr
};

struct RenderJobSummary {
  std::size_t views = 0;
  RenderSettings settings;  // as resolved
  double wall_s = 0;
  double median_view_gpu_ms = 0;
  std::string device;
};

// Renders every pose into `out_dir`, which appears only when complete (a folder staged under a
// temporary name): shaded_NNNN.png, normals_NNNN.png, depth_NNNN.png for view NNNN (0000 on,
// numbered in render order), poses.txt (the views as a TUM trajectory), render.json (camera,
// planes, depth range, light, device, times) and the optional turntable/ and depth16 images.
// Throws vkslam::Error (nothing written) on bad settings, no poses, or an out_dir it cannot make.
RenderJobSummary render_views(vk::Context& context, const VolumeFile& volume, const RenderJob& job,
                              const std::filesystem::path& out_dir);

}  // namespace vkslam::kfusion
