#include "pipelines/kfusion/volume_reference.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "util/error.hpp"

namespace vkslam::kfusion {
namespace {

double tsdf_units(std::uint32_t voxel) {
  return static_cast<double>(static_cast<std::int16_t>(voxel & 0xFFFFu));
}

struct Grid {
  std::span<const std::uint32_t> voxels;
  int resolution;
  double size_m;

  double units(int x, int y, int z) const {
    const std::size_t r = static_cast<std::size_t>(resolution);
    return tsdf_units(voxels[static_cast<std::size_t>(x) +
                             (static_cast<std::size_t>(y) + static_cast<std::size_t>(z) * r) * r]);
  }
  int clamp_index(int i) const { return std::clamp(i, 0, resolution - 1); }
};

Grid make_grid(std::span<const std::uint32_t> voxels, const VolumeDesc& volume) {
  const std::size_t r = volume.resolution;
  if (voxels.size() != r * r * r) {
    throw Error("kfusion volume reference: " + std::to_string(voxels.size()) +
                " voxels for a volume of " + std::to_string(r) + "^3");
  }
  return {voxels, static_cast<int>(volume.resolution), static_cast<double>(volume.size_m)};
}

void check_map(std::size_t size, std::uint32_t width, std::uint32_t height, const char* what) {
  if (size != static_cast<std::size_t>(width) * height) {
    throw Error(std::string("kfusion volume reference: ") + what + " holds " +
                std::to_string(size) + " pixels, not " + std::to_string(width) + "x" +
                std::to_string(height));
  }
}

double lerp(double a, double b, double f) {
  return a * (1.0 - f) + b * f;
}

glm::dvec3 pixel_ray(const CameraK& k, std::uint32_t x, std::uint32_t y) {
  return {(static_cast<double>(x) - k.cx) / k.fx, (static_cast<double>(y) - k.cy) / k.fy, 1.0};
}

}  // namespace

std::uint32_t pack_voxel(double tsdf, double weight) {
  const auto units =
      static_cast<std::int32_t>(std::trunc(std::clamp(tsdf, -1.0, 1.0) * kTsdfScale));
  const auto w = static_cast<std::uint32_t>(std::clamp(weight, 0.0, 65535.0));
  return (static_cast<std::uint32_t>(units) & 0xFFFFu) | (w << 16);
}

double voxel_tsdf(std::uint32_t voxel) {
  return tsdf_units(voxel) / kTsdfScale;
}

std::uint32_t voxel_weight(std::uint32_t voxel) {
  return voxel >> 16;
}

std::vector<std::int32_t> brick_map_reference(std::span<const std::uint32_t> voxels,
                                              const VolumeDesc& volume) {
  const Grid g = make_grid(voxels, volume);
  if (volume.resolution % kBrickVoxels != 0) {
    throw Error("kfusion brick map: volume resolution " + std::to_string(volume.resolution) +
                " is not a multiple of 8");
  }
  const int side = g.resolution / static_cast<int>(kBrickVoxels);
  const int b = static_cast<int>(kBrickVoxels);
  std::vector<std::int32_t> bricks(static_cast<std::size_t>(side) * side * side);
  for (int bz = 0; bz < side; ++bz) {
    for (int by = 0; by < side; ++by) {
      for (int bx = 0; bx < side; ++bx) {
        double least = 32767;  // above any int16 tsdf
        for (int z = bz * b; z <= std::min((bz + 1) * b, g.resolution - 1); ++z) {
          for (int y = by * b; y <= std::min((by + 1) * b, g.resolution - 1); ++y) {
            for (int x = bx * b; x <= std::min((bx + 1) * b, g.resolution - 1); ++x) {
              least = std::min(least, g.units(x, y, z));
            }
          }
        }
        bricks[bx + (by + static_cast<std::size_t>(bz) * side) * side] =
            least >= kBrickFreeUnits ? kBrickFree : kBrickOccupied;
      }
    }
  }
  return bricks;
}

VoxelProjection project_voxel(const VolumeDesc& volume, const CameraK& k,
                              const glm::dmat4& camera_from_world, std::uint32_t x, std::uint32_t y,
                              std::uint32_t z) {
  const double voxel_m = static_cast<double>(volume.size_m) / volume.resolution;
  const glm::dvec4 world((x + 0.5) * voxel_m, (y + 0.5) * voxel_m, (z + 0.5) * voxel_m, 1.0);
  const glm::dvec3 c(camera_from_world * world);
  VoxelProjection p;
  p.camera_m = c;
  // SLAMBench projects with K and divides: (fx x + cx z) / z + 0.5.
  p.pixel = {(k.fx * c.x + k.cx * c.z) / c.z + 0.5, (k.fy * c.y + k.cy * c.z) / c.z + 0.5};
  return p;
}

void integrate_reference(std::span<std::uint32_t> voxels, const VolumeDesc& volume,
                         std::span<const float> depth_m, std::uint32_t width, std::uint32_t height,
                         const CameraK& k, const glm::dmat4& camera_from_world, double mu_m,
                         double max_weight) {
  const std::size_t r = volume.resolution;
  make_grid(voxels, volume);
  check_map(depth_m.size(), width, height, "the depth map");
  for (std::uint32_t z = 0; z < r; ++z) {
    for (std::uint32_t y = 0; y < r; ++y) {
      for (std::uint32_t x = 0; x < r; ++x) {
        const VoxelProjection p = project_voxel(volume, k, camera_from_world, x, y, z);
        const glm::dvec3& pos = p.camera_m;
        if (pos.z < 0.0001) {
          continue;
        }
        if (p.pixel.x < 0 || p.pixel.x > width - 1.0 || p.pixel.y < 0 || p.pixel.y > height - 1.0) {
          continue;
        }
        const auto px = static_cast<std::size_t>(p.pixel.x);
        const auto py = static_cast<std::size_t>(p.pixel.y);
        const double depth = depth_m[px + py * width];
        if (depth == 0) {
          continue;
        }
        const double diff = (depth - pos.z) * std::sqrt(1.0 + (pos.x / pos.z) * (pos.x / pos.z) +
                                                        (pos.y / pos.z) * (pos.y / pos.z));
        if (diff > -mu_m) {
          const double sdf = std::min(1.0, diff / mu_m);
          std::uint32_t& voxel = voxels[x + (y + z * r) * r];
          const double tsdf = voxel_tsdf(voxel);
          const double weight = voxel_weight(voxel);
          const double updated = std::clamp((weight * tsdf + sdf) / (weight + 1.0), -1.0, 1.0);
          voxel = pack_voxel(updated, std::min(weight + 1.0, max_weight));
        }
      }
    }
  }
}

double volume_interp_reference(std::span<const std::uint32_t> voxels, const VolumeDesc& volume,
                               const glm::dvec3& position_m) {
  const Grid g = make_grid(voxels, volume);
  const glm::dvec3 scaled = position_m * (g.resolution / g.size_m) - 0.5;
  const glm::dvec3 base_f = glm::floor(scaled);
  const glm::dvec3 f = scaled - base_f;
  const glm::ivec3 base(base_f);
  const int x0 = g.clamp_index(base.x), x1 = g.clamp_index(base.x + 1);
  const int y0 = g.clamp_index(base.y), y1 = g.clamp_index(base.y + 1);
  const int z0 = g.clamp_index(base.z), z1 = g.clamp_index(base.z + 1);
  const double c00 = lerp(g.units(x0, y0, z0), g.units(x1, y0, z0), f.x);
  const double c10 = lerp(g.units(x0, y1, z0), g.units(x1, y1, z0), f.x);
  const double c01 = lerp(g.units(x0, y0, z1), g.units(x1, y0, z1), f.x);
  const double c11 = lerp(g.units(x0, y1, z1), g.units(x1, y1, z1), f.x);
  return lerp(lerp(c00, c10, f.y), lerp(c01, c11, f.y), f.z) / kTsdfScale;
}

glm::dvec3 volume_grad_reference(std::span<const std::uint32_t> voxels, const VolumeDesc& volume,
                                 const glm::dvec3& position_m) {
  const Grid g = make_grid(voxels, volume);
  const glm::dvec3 scaled = position_m * (g.resolution / g.size_m) - 0.5;
  const glm::dvec3 base_f = glm::floor(scaled);
  const glm::dvec3 f = scaled - base_f;
  const glm::ivec3 base(base_f);
  // Per axis: the samples base - 1, base, base + 1, base + 2, clamped to the volume.
  auto idx = [&](int i) {
    return glm::ivec4(g.clamp_index(i - 1), g.clamp_index(i), g.clamp_index(i + 1),
                      g.clamp_index(i + 2));
  };
  const glm::ivec4 ix = idx(base.x), iy = idx(base.y), iz = idx(base.z);
  // The central difference along `axis` at corner (cx, cy, cz) of the cell, cx etc. in {0, 1}.
  auto central = [&](int axis, int cx, int cy, int cz) {
    glm::ivec3 lo(ix[1 + cx], iy[1 + cy], iz[1 + cz]);
    glm::ivec3 hi = lo;
    const glm::ivec4& along = axis == 0 ? ix : axis == 1 ? iy : iz;
    const int corner = axis == 0 ? cx : axis == 1 ? cy : cz;
    lo[axis] = along[corner];      // base - 1 or base
    hi[axis] = along[corner + 2];  // base + 1 or base + 2
    return g.units(hi.x, hi.y, hi.z) - g.units(lo.x, lo.y, lo.z);
  };
  glm::dvec3 gradient;
  for (int axis = 0; axis < 3; ++axis) {
    auto at = [&](int cx, int cy, int cz) { return central(axis, cx, cy, cz); };
    gradient[axis] = lerp(
        lerp(lerp(at(0, 0, 0), at(1, 0, 0), f.x), lerp(at(0, 1, 0), at(1, 1, 0), f.x), f.y),
        lerp(lerp(at(0, 0, 1), at(1, 0, 1), f.x), lerp(at(0, 1, 1), at(1, 1, 1), f.x), f.y), f.z);
  }
  return gradient * (g.size_m / g.resolution * 0.5 / kTsdfScale);
}

double raycast_ray_reference(std::span<const std::uint32_t> voxels, const VolumeDesc& volume,
                             const glm::dvec3& origin, const glm::dvec3& direction, double near_m,
                             double far_m, double step_m, double largestep_m) {
  const double tiny = 1e-20;
  glm::dvec3 d = direction;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < tiny) {
      d[i] = d[i] < 0 ? -tiny : tiny;
    }
  }
  const glm::dvec3 inv = 1.0 / d;
  const glm::dvec3 tbot = -inv * origin;
  const glm::dvec3 ttop = inv * (glm::dvec3(volume.size_m) - origin);
  const glm::dvec3 tmin = glm::min(ttop, tbot);
  const glm::dvec3 tmax = glm::max(ttop, tbot);
  const double t_near = std::max({tmin.x, tmin.y, tmin.z, near_m});
  const double t_far = std::min({tmax.x, tmax.y, tmax.z, far_m});
  if (!(t_near < t_far)) {
    return 0;
  }
  // SLAMBench's loop as written: its first iteration samples t_near again.
  double t = t_near;
  double stepsize = largestep_m;
  double f_t = volume_interp_reference(voxels, volume, origin + direction * t);
  double f_tt = 0;
  if (f_t > 0) {
    for (; t < t_far; t += stepsize) {
      f_tt = volume_interp_reference(voxels, volume, origin + direction * t);
      if (f_tt < 0) {
        break;
      }
      if (f_tt < 0.8) {
        stepsize = step_m;
      }
      f_t = f_tt;
    }
    if (f_tt < 0) {
      return t + stepsize * f_tt / (f_t - f_tt);
    }
  }
  return 0;
}

void raycast_reference(std::span<glm::vec4> vertex, std::span<glm::vec4> normal,
                       std::uint32_t width, std::uint32_t height,
                       std::span<const std::uint32_t> voxels, const VolumeDesc& volume,
                       const glm::dmat4& world_from_camera, const RaycastPush& params) {
  check_map(vertex.size(), width, height, "the vertex map");
  check_map(normal.size(), width, height, "the normal map");
  const glm::dvec3 origin(world_from_camera[3]);
  const glm::dmat3 rotation(world_from_camera);
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const std::size_t i = x + static_cast<std::size_t>(y) * width;
      const glm::dvec3 direction = rotation * pixel_ray(params.k, x, y);
      const double t = raycast_ray_reference(voxels, volume, origin, direction, params.near_m,
                                             params.far_m, params.step_m, params.largestep_m);
      if (t > 0) {
        const glm::dvec3 hit = origin + direction * t;
        vertex[i] = glm::vec4(glm::vec3(hit), 0.0f);
        const glm::dvec3 g = volume_grad_reference(voxels, volume, hit);
        const double length = glm::length(g);
        normal[i] = length == 0 ? glm::vec4(kInvalidNormal, 0, 0, 0)
                                : glm::vec4(glm::vec3(g / length), 0.0f);
      } else {
        vertex[i] = glm::vec4(0.0f);
        normal[i] = glm::vec4(kInvalidNormal, 0, 0, 0);
      }
    }
  }
}

std::vector<std::uint32_t> render_volume_reference(std::uint32_t width, std::uint32_t height,
                                                   std::span<const std::uint32_t> voxels,
                                                   const VolumeDesc& volume,
                                                   const glm::dmat4& world_from_camera,
                                                   const RenderVolumePush& params,
                                                   Shading shading) {
  const RaycastPush& ray = params.ray;
  const glm::dvec3 origin(world_from_camera[3]);
  const glm::dmat3 rotation(world_from_camera);
  const glm::dvec3 light(params.light_m);
  const glm::dvec3 ambient(params.ambient);
  std::vector<std::uint32_t> out(static_cast<std::size_t>(width) * height);
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const glm::dvec3 direction = rotation * pixel_ray(ray.k, x, y);
      const double t = raycast_ray_reference(voxels, volume, origin, direction, ray.near_m,
                                             ray.far_m, ray.step_m, ray.largestep_m);
      glm::uvec3 colour(0);
      if (t > 0) {
        const glm::dvec3 hit = origin + direction * t;
        const glm::dvec3 g = volume_grad_reference(voxels, volume, hit);
        if (glm::length(g) > 0) {
          const glm::dvec3 n = glm::normalize(g);
          if (shading == Shading::Normals) {
            colour = glm::uvec3(glm::clamp(n * 128.0 + 128.0, 0.0, 255.0));
          } else {
            const double lambert = std::max(glm::dot(n, glm::normalize(light - hit)), 0.0);
            colour = glm::uvec3(glm::clamp(glm::dvec3(lambert) + ambient, 0.0, 1.0) * 255.0);
          }
        }
      }
      out[x + static_cast<std::size_t>(y) * width] = pack_rgba(colour.r, colour.g, colour.b);
    }
  }
  return out;
}

glm::uvec3 gs2rgb_reference(double h) {
  const double v = 0.75, m = 0.25, sv = 0.6667;
  h *= 6.0;
  const int sextant = static_cast<int>(h);
  const double fract = h - sextant;
  const double vsf = v * sv * fract;
  const double mid1 = m + vsf;
  const double mid2 = v - vsf;
  glm::dvec3 rgb(0);
  switch (sextant) {
    case 0:
      rgb = {v, mid1, m};
      break;
    case 1:
      rgb = {mid2, v, m};
      break;
    case 2:
      rgb = {m, v, mid1};
      break;
    case 3:
      rgb = {m, mid2, v};
      break;
    case 4:
      rgb = {mid1, m, v};
      break;
    case 5:
      rgb = {v, m, mid2};
      break;
    default:
      break;
  }
  return glm::uvec3(rgb * 255.0);
}

std::vector<std::uint32_t> render_depth_reference(std::span<const float> depth_m, double near_m,
                                                  double far_m) {
  std::vector<std::uint32_t> out(depth_m.size());
  for (std::size_t i = 0; i < depth_m.size(); ++i) {
    const double d = depth_m[i];
    glm::uvec3 c;
    if (d < near_m) {
      c = glm::uvec3(255);
    } else if (d > far_m) {
      c = glm::uvec3(0);
    } else {
      c = gs2rgb_reference((d - near_m) / (far_m - near_m));
    }
    out[i] = pack_rgba(c.r, c.g, c.b);
  }
  return out;
}

std::vector<std::uint32_t> render_track_reference(std::span<const TrackData> track) {
  std::vector<std::uint32_t> out(track.size());
  for (std::size_t i = 0; i < track.size(); ++i) {
    switch (track[i].result) {
      case kTrackOk:
        out[i] = pack_rgba(128, 128, 128);
        break;
      case kTrackNoInput:
        out[i] = pack_rgba(0, 0, 0);
        break;
      case kTrackNotInImage:
        out[i] = pack_rgba(255, 0, 0);
        break;
      case kTrackNoReference:
        out[i] = pack_rgba(0, 255, 0);
        break;
      case kTrackTooFar:
        out[i] = pack_rgba(0, 0, 255);
        break;
      case kTrackWrongNormal:
        out[i] = pack_rgba(255, 255, 0);
        break;
      default:
        out[i] = pack_rgba(255, 128, 128);
        break;
    }
  }
  return out;
}

}  // namespace vkslam::kfusion
