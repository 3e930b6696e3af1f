#include "pipelines/kfusion/volume.hpp"

#include <numeric>
#include <string>

#include "util/error.hpp"

namespace vkslam::kfusion {
namespace {

constexpr std::uint32_t kIntegrateLocalX = 64;
constexpr std::uint32_t kPixelLocalX = 64;
constexpr std::uint32_t kMaxSide = 8192;
constexpr std::uint32_t kMaxResolution = 1024;

void check_image(std::uint32_t width, std::uint32_t height, const char* kernel) {
  if (width == 0 || height == 0 || width > kMaxSide || height > kMaxSide) {
    throw Error(std::string(kernel) + ": image size " + std::to_string(width) + "x" +
                std::to_string(height) + " is out of range (1..8192)");
  }
}

void check_volume(const VolumeDesc& volume, const char* kernel) {
  if (volume.resolution < kBrickVoxels || volume.resolution > kMaxResolution) {
    throw Error(std::string(kernel) + ": volume resolution " + std::to_string(volume.resolution) +
                " is out of range (8..1024)");
  }
  if (volume.resolution % kBrickVoxels != 0) {
    throw Error(std::string(kernel) + ": volume resolution " + std::to_string(volume.resolution) +
                " is not a multiple of 8 (the brick map's bricks are 8^3 voxels)");
  }
  if (!(volume.size_m > 0.0f)) {
    throw Error(std::string(kernel) + ": volume size must be positive, not " +
                std::to_string(volume.size_m) + " m");
  }
}

void check_tile(RayTile tile, const char* kernel) {
  if (tile.x == 0 || tile.y == 0 || tile.x % 8 != 0 || tile.x * tile.y > 1024) {
    throw Error(std::string(kernel) + ": ray tile " + std::to_string(tile.x) + "x" +
                std::to_string(tile.y) +
                " must be a multiple of 8 wide and hold at most 1024 rays");
  }
}

vk::KernelDesc ray_desc(const char* shader, const VolumeDesc& volume, std::uint32_t width,
                        std::uint32_t height, RayTile tile, std::uint32_t buffers,
                        std::uint32_t push_bytes) {
  check_volume(volume, shader);
  check_image(width, height, shader);
  check_tile(tile, shader);
  vk::KernelDesc desc;
  desc.shader = shader;
  desc.storage_buffers = buffers;
  desc.push_constant_bytes = push_bytes;
  desc.workgroup_invocations = tile.x * tile.y;
  desc.spec.set(0, volume.resolution)
      .set(1, volume.size_m)
      .set(2, width)
      .set(3, height)
      .set(4, tile.x)
      .set(5, tile.y);
  return desc;
}

glm::mat4 to_float(const glm::dmat4& m) {
  return glm::mat4(m);
}

// integrate's slice order (integrate.comp): a stride near R / golden ratio, coprime with R, so that
// any run of consecutive workgroups covers the volume's depth evenly.
std::uint32_t slice_stride(std::uint32_t resolution) {
  auto stride = static_cast<std::uint32_t>(resolution * 0.618);
  while (std::gcd(stride, resolution) != 1) {
    ++stride;
  }
  return stride;
}

}  // namespace

std::uint32_t brick_count(const VolumeDesc& volume) {
  const std::uint32_t side = volume.resolution / kBrickVoxels;
  return side * side * side;
}

ViewParams make_view_params(const glm::dmat4& world_from_camera) {
  return {to_float(world_from_camera), to_float(glm::inverse(world_from_camera))};
}

ViewParams make_view_params(const Eigen::Isometry3d& world_from_camera) {
  const Eigen::Matrix4d m = world_from_camera.matrix();
  glm::dmat4 g(1.0);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      g[c][r] = m(r, c);
    }
  }
  return make_view_params(g);
}

vk::KernelDesc integrate_desc(const VolumeDesc& volume, std::uint32_t width, std::uint32_t height) {
  check_volume(volume, "kfusion/integrate");
  check_image(width, height, "kfusion/integrate");
  vk::KernelDesc desc;
  desc.shader = "kfusion/integrate";
  desc.storage_buffers = 4;
  desc.push_constant_bytes = sizeof(IntegratePush);
  desc.workgroup_invocations = kIntegrateLocalX;
  desc.spec.set(0, volume.resolution)
      .set(1, volume.size_m)
      .set(2, width)
      .set(3, height)
      .set(5, slice_stride(volume.resolution));
  return desc;
}

vk::Groups integrate_groups(const VolumeDesc& volume) {
  return {vk::groups_for(volume.resolution, kIntegrateLocalX), 1, volume.resolution};
}

RaycastPush raycast_push(const VolumeDesc& volume, const CameraK& k, float mu_m) {
  RaycastPush push;
  push.k = k;
  push.step_m = volume.voxel_m();
  push.largestep_m = kLargestepPerMu * mu_m;
  return push;
}

vk::KernelDesc raycast_desc(const VolumeDesc& volume, std::uint32_t width, std::uint32_t height,
                            RayTile tile) {
  return ray_desc("kfusion/raycast", volume, width, height, tile, 5, sizeof(RaycastPush));
}

vk::Groups ray_groups(std::uint32_t width, std::uint32_t height, RayTile tile) {
  return {vk::groups_for(width, tile.x), vk::groups_for(height, tile.y), 1};
}

RenderVolumePush render_volume_push(const VolumeDesc& volume, const CameraK& k, float mu_m) {
  RenderVolumePush push;
  push.ray = raycast_push(volume, k, mu_m);
  push.ray.far_m = kFarPlaneM * kRenderVolumeFarFactor;
  return push;
}

vk::KernelDesc render_volume_desc(const VolumeDesc& volume, std::uint32_t width,
                                  std::uint32_t height, Shading shading, RayTile tile) {
  vk::KernelDesc desc =
      ray_desc("kfusion/render_volume", volume, width, height, tile, 4, sizeof(RenderVolumePush));
  desc.spec.set(6, static_cast<std::uint32_t>(shading));
  return desc;
}

vk::KernelDesc render_depth_desc(std::uint32_t width, std::uint32_t height) {
  check_image(width, height, "kfusion/render_depth");
  vk::KernelDesc desc;
  desc.shader = "kfusion/render_depth";
  desc.storage_buffers = 2;
  desc.push_constant_bytes = sizeof(RenderDepthPush);
  desc.workgroup_invocations = kPixelLocalX;
  desc.spec.set(0, width).set(1, height);
  return desc;
}

vk::KernelDesc render_track_desc(std::uint32_t width, std::uint32_t height) {
  check_image(width, height, "kfusion/render_track");
  vk::KernelDesc desc;
  desc.shader = "kfusion/render_track";
  desc.storage_buffers = 2;
  desc.workgroup_invocations = kPixelLocalX;
  desc.spec.set(0, width).set(1, height);
  return desc;
}

vk::Groups pixel_groups(std::uint32_t width, std::uint32_t height) {
  return {vk::groups_for(width * height, kPixelLocalX), 1, 1};
}

}  // namespace vkslam::kfusion
