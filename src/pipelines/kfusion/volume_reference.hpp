#pragma once
// CPU references of the volume kernels (volume.hpp), in double precision, written from SLAMBench's
// kernels.cpp in the manner of its kernels.h: plain signatures, the same inputs and outputs as the
// shaders. The volume is types.hpp's encoding, index x + y * R + z * R * R.
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "pipelines/kfusion/types.hpp"
#include "pipelines/kfusion/volume.hpp"

namespace vkslam::kfusion {

// The voxel encoding. pack_voxel truncates tsdf * kTsdfScale toward zero, as SLAMBench's
// float-to-short conversion does.
std::uint32_t pack_voxel(double tsdf, double weight);
double voxel_tsdf(std::uint32_t voxel);  // in [-1, 1]
std::uint32_t voxel_weight(std::uint32_t voxel);

// The brick map of `voxels` (volume.hpp): kBrickFree where every voxel of the brick's region holds
// kBrickFreeUnits or more, else kBrickOccupied.
std::vector<std::int32_t> brick_map_reference(std::span<const std::uint32_t> voxels,
                                              const VolumeDesc& volume);

// Where integrate sends voxel (x, y, z): its centre in the camera, and SLAMBench's pixel
// coordinate (u + 0.5, v + 0.5), whose integer part is the depth pixel it reads.
struct VoxelProjection {
  glm::dvec3 camera_m;
  glm::dvec2 pixel;
};
VoxelProjection project_voxel(const VolumeDesc& volume, const CameraK& k,
                              const glm::dmat4& camera_from_world, std::uint32_t x, std::uint32_t y,
                              std::uint32_t z);

// integrateKernel over every voxel (no frustum clipping: that is the shader's schedule).
void integrate_reference(std::span<std::uint32_t> voxels, const VolumeDesc& volume,
                         std::span<const float> depth_m, std::uint32_t width, std::uint32_t height,
                         const CameraK& k, const glm::dmat4& camera_from_world, double mu_m,
                         double max_weight);

// Volume::interp and Volume::grad.
double volume_interp_reference(std::span<const std::uint32_t> voxels, const VolumeDesc& volume,
                               const glm::dvec3& position_m);
glm::dvec3 volume_grad_reference(std::span<const std::uint32_t> voxels, const VolumeDesc& volume,
                                 const glm::dvec3& position_m);

// SLAMBench's raycast for one ray: t (depth along the camera z) of the surface, 0 on a miss.
double raycast_ray_reference(std::span<const std::uint32_t> voxels, const VolumeDesc& volume,
                             const glm::dvec3& origin, const glm::dvec3& direction, double near_m,
                             double far_m, double step_m, double largestep_m);

// raycastKernel: vertex and normal maps (width x height) in world coordinates.
void raycast_reference(std::span<glm::vec4> vertex, std::span<glm::vec4> normal,
                       std::uint32_t width, std::uint32_t height,
                       std::span<const std::uint32_t> voxels, const VolumeDesc& volume,
                       const glm::dmat4& world_from_camera, const RaycastPush& params);

// renderVolumeKernel (Lambert) or the normal colours (Shading::Normals).
std::vector<std::uint32_t> render_volume_reference(std::uint32_t width, std::uint32_t height,
                                                   std::span<const std::uint32_t> voxels,
                                                   const VolumeDesc& volume,
                                                   const glm::dmat4& world_from_camera,
                                                   const RenderVolumePush& params, Shading shading);

// SLAMBench's gs2rgb: h in [0, 1] to its colour ramp, components 0..255.
glm::uvec3 gs2rgb_reference(double h);

// renderDepthKernel and renderTrackKernel.
std::vector<std::uint32_t> render_depth_reference(std::span<const float> depth_m, double near_m,
                                                  double far_m);
std::vector<std::uint32_t> render_track_reference(std::span<const TrackData> track);

}  // namespace vkslam::kfusion
