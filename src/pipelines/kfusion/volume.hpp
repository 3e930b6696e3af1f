#pragma once
// The volume kernels of KinectFusion (SLAMBench's integrateKernel, raycastKernel,
// renderDepthKernel, renderTrackKernel, renderVolumeKernel): their KernelDescs, push constants and
// the per-frame view buffer. Shaders: shaders/kfusion/<kernel>.comp; CPU references:
// volume_reference.hpp.
//
// Constant for a graph: shapes (specialization constants) and parameters (push constants, recorded
// once). Per frame: the camera pose, in a Host-tier buffer holding a ViewParams the host rewrites
// before each run.
//
// The brick map travels with the volume: one int32 per brick of 8^3 voxels (brick_count), index
// bx + by * B + bz * B * B with B = resolution / 8. A brick is 1 (free) only if every voxel of its
// region (the brick and the voxel after it on each axis, 9^3) holds at least kBrickFreeUnits tsdf
// units, else 0 (occupied). integrate keeps it so, marking occupied each brick where it writes a
// voxel under that (it never frees one); raycast and render_volume step through free bricks with
// one read per sample instead of eight, visiting the same points and returning the same surface
// as without the map. A new volume (tsdf 1 everywhere) starts with every brick free (fill with
// kBrickFree); a volume from elsewhere (a file) takes brick_map_reference, or kBrickOccupied
// everywhere, which skips nothing.
#include <Eigen/Geometry>
#include <cstdint>
#include <glm/glm.hpp>

#include "pipelines/kfusion/types.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::kfusion {

// SLAMBench's constants (constant_parameters.h, default_parameters.h).
constexpr float kNearPlaneM = 0.4f;
constexpr float kFarPlaneM = 4.0f;
constexpr float kMaxWeight = 100.0f;
constexpr float kMuM = 0.1f;
constexpr float kLargestepPerMu = 0.75f;         // raycast's large step, 0.75 mu
constexpr glm::vec3 kLightM{1.0f, 1.0f, -1.0f};  // renderVolume's point light
constexpr glm::vec3 kAmbient{0.1f, 0.1f, 0.1f};  // and its ambient term
constexpr float kRenderVolumeFarFactor = 2.0f;   // renderVolume marches to 2 * far plane

constexpr std::uint32_t kBrickVoxels = 8;
constexpr std::int32_t kBrickFreeUnits = 26215;  // 0.80006 * kTsdfScale: f >= 0.8 for sure
constexpr std::int32_t kBrickFree = 1;
constexpr std::int32_t kBrickOccupied = 0;
// Bricks in the map of `volume` (whose resolution is a multiple of 8).
std::uint32_t brick_count(const VolumeDesc& volume);

// The camera of one view (std430; a Host-tier buffer, binding "view" below). Both directions, so
// the inverse is taken once on the host in double precision.
struct ViewParams {
  glm::mat4 world_from_camera;  // column-major
  glm::mat4 camera_from_world;
};
static_assert(sizeof(ViewParams) == 128);

ViewParams make_view_params(const glm::dmat4& world_from_camera);
ViewParams make_view_params(const Eigen::Isometry3d& world_from_camera);

// ---- integrate -----------------------------------------------------------------------------
// Bindings: 0 volume (uint per voxel, read-write), 1 bricks (int32 per brick, read-write),
//           2 depth_m (float per pixel, width x height), 3 view (ViewParams; camera_from_world).
// Spec: 0 resolution, 1 size_m, 2 width, 3 height; 4 frustum clipping (on; off only to measure
// what it saves), 5 the slice order (integrate_desc sets it). Workgroup 64 x 1 x 1: voxels along x
// of one z slice, each invocation walking its y column (the seed's z-x-y order).
struct IntegratePush {
  CameraK k;
  float mu_m = kMuM;
  float max_weight = kMaxWeight;
  float pad[2] = {0, 0};
};
static_assert(sizeof(IntegratePush) == 32);

vk::KernelDesc integrate_desc(const VolumeDesc& volume, std::uint32_t width, std::uint32_t height);
vk::Groups integrate_groups(const VolumeDesc& volume);

// ---- raycast -------------------------------------------------------------------------------
// Bindings: 0 volume (read), 1 bricks (read), 2 view (ViewParams; uses world_from_camera),
//           3 vertex (vec4 per pixel, world, written), 4 normal (vec4 per pixel, world, written).
// Spec: 0 resolution, 1 size_m, 2 width, 3 height, 4 tile x, 5 tile y (the workgroup).
struct RaycastPush {
  CameraK k;
  float near_m = kNearPlaneM;
  float far_m = kFarPlaneM;
  float step_m = 0;       // SLAMBench: min(volume size) / max(resolution), the voxel size
  float largestep_m = 0;  // SLAMBench: 0.75 mu
};
static_assert(sizeof(RaycastPush) == 32);

// SLAMBench's parameters for `volume` and `k`: near 0.4 m, far 4 m, step a voxel, 0.75 mu.
RaycastPush raycast_push(const VolumeDesc& volume, const CameraK& k, float mu_m = kMuM);

// The workgroup of raycast and render_volume: a tile of rays, as the seed's raycast IP prefetches
// a tile of 160x4 rays ({160, 4} here). On lavapipe every shape from 8x8 to 160x4 measured within
// the noise (a workgroup is one thread's batch; the 8 lanes are 8 pixels of a row either way), so
// the default is 32x4: 128 invocations, a size every GPU schedules well.
struct RayTile {
  std::uint32_t x = 32, y = 4;
};

vk::KernelDesc raycast_desc(const VolumeDesc& volume, std::uint32_t width, std::uint32_t height,
                            RayTile tile = {});
vk::Groups ray_groups(std::uint32_t width, std::uint32_t height, RayTile tile = {});

// ---- render_volume -------------------------------------------------------------------------
// Bindings: 0 volume (read), 1 bricks (read), 2 view (ViewParams; uses world_from_camera),
//           3 rgba (uint per pixel, written).
// Spec: 0 resolution, 1 size_m, 2 width, 3 height, 4 tile x, 5 tile y, 6 shading.
enum class Shading : std::uint32_t { Lambert = 0, Normals = 1 };

struct RenderVolumePush {
  RaycastPush ray;
  glm::vec4 light_m{kLightM, 0.0f};
  glm::vec4 ambient{kAmbient, 0.0f};
};
static_assert(sizeof(RenderVolumePush) == 64);

// SLAMBench's renderVolume: the raycast parameters with the far plane doubled, its light and
// ambient.
RenderVolumePush render_volume_push(const VolumeDesc& volume, const CameraK& k, float mu_m = kMuM);
vk::KernelDesc render_volume_desc(const VolumeDesc& volume, std::uint32_t width,
                                  std::uint32_t height, Shading shading = Shading::Lambert,
                                  RayTile tile = {});

// ---- render_depth --------------------------------------------------------------------------
// Bindings: 0 depth_m (float per pixel, read), 1 rgba (uint per pixel, written).
// Spec: 0 width, 1 height. Workgroup 64, one invocation a pixel.
struct RenderDepthPush {
  float near_m = kNearPlaneM;
  float far_m = kFarPlaneM;
};
static_assert(sizeof(RenderDepthPush) == 8);

vk::KernelDesc render_depth_desc(std::uint32_t width, std::uint32_t height);

// ---- render_track --------------------------------------------------------------------------
// Bindings: 0 track (TrackData per pixel, read), 1 rgba (uint per pixel, written).
// Spec: 0 width, 1 height. No push constants. Workgroup 64, one invocation a pixel.
vk::KernelDesc render_track_desc(std::uint32_t width, std::uint32_t height);

// Groups for the per-pixel render kernels (render_depth, render_track).
vk::Groups pixel_groups(std::uint32_t width, std::uint32_t height);

// The rendered images: RGBA8 packed in a uint, R in the low byte, alpha 255.
constexpr std::uint32_t pack_rgba(std::uint32_t r, std::uint32_t g, std::uint32_t b) {
  return r | (g << 8) | (b << 16) | (255u << 24);
}

}  // namespace vkslam::kfusion
