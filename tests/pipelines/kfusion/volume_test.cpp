// The volume kernels (integrate, raycast, render_volume, render_depth, render_track) against their
// double-precision CPU references on fresh random inputs, raycast against an analytic surface, and
// the mapping round trip: integrate a known plane, raycast it back.
#include <gtest/gtest.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "pipelines/kfusion/volume.hpp"
#include "pipelines/kfusion/volume_reference.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/buffer.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam {
namespace {

using kfusion::CameraK;
using kfusion::RaycastPush;
using kfusion::TrackData;
using kfusion::ViewParams;
using kfusion::VolumeDesc;

constexpr std::uint32_t kPoison = 0xDEADBEEFu;
constexpr std::uint32_t kNanPoison = 0x7FC00000u;  // a quiet NaN

std::mt19937 make_rng() {
  const unsigned seed = vkslam::test::fresh_seed();
  std::printf("seed %u\n", seed);
  return std::mt19937(seed);
}

// A camera at `eye` looking at `target` (camera z forward, x right, y down), rolled by `roll`.
glm::dmat4 look_at(const glm::dvec3& eye, const glm::dvec3& target, double roll) {
  const glm::dvec3 z = glm::normalize(target - eye);
  const glm::dvec3 helper = std::abs(z.y) < 0.9 ? glm::dvec3(0, -1, 0) : glm::dvec3(1, 0, 0);
  const glm::dvec3 x0 = glm::normalize(glm::cross(helper, z));
  const glm::dvec3 y0 = glm::cross(z, x0);
  const glm::dvec3 x = std::cos(roll) * x0 + std::sin(roll) * y0;
  const glm::dvec3 y = -std::sin(roll) * x0 + std::cos(roll) * y0;
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(x, 0);
  m[1] = glm::dvec4(y, 0);
  m[2] = glm::dvec4(z, 0);
  m[3] = glm::dvec4(eye, 1);
  return m;
}

glm::dvec3 pixel_ray(const CameraK& k, double x, double y) {
  return {(x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0};
}

double voxel_m(const VolumeDesc& v) {
  return static_cast<double>(v.size_m) / v.resolution;
}

std::size_t voxel_count(const VolumeDesc& v) {
  return static_cast<std::size_t>(v.resolution) * v.resolution * v.resolution;
}

// ---- integrate -----------------------------------------------------------------------------

// The volume and its brick map after integrate.
struct Fused {
  std::vector<std::uint32_t> voxels;
  std::vector<std::int32_t> bricks;
};

Fused run_integrate(const VolumeDesc& volume, const Fused& prior, const std::vector<float>& depth,
                    std::uint32_t width, std::uint32_t height, const CameraK& k,
                    const glm::dmat4& world_from_camera, float mu_m, int repeats = 1) {
  vk::Context& context = test::context();
  vk::Kernel kernel(context, kfusion::integrate_desc(volume, width, height));
  vk::Buffer voxels(context, "volume", prior.voxels.size() * 4, vk::Tier::Dram);
  vk::Buffer bricks(context, "bricks", prior.bricks.size() * 4, vk::Tier::Dram);
  vk::Buffer depth_buffer(context, "depth_m", depth.size() * 4, vk::Tier::Dram);
  vk::Buffer view(context, "view", sizeof(ViewParams), vk::Tier::Host);
  voxels.upload(std::span<const std::uint32_t>(prior.voxels));
  bricks.upload(std::span<const std::int32_t>(prior.bricks));
  depth_buffer.upload(std::span<const float>(depth));
  const ViewParams params = kfusion::make_view_params(world_from_camera);
  view.upload(&params, sizeof(params));
  kfusion::IntegratePush push;
  push.k = k;
  push.mu_m = mu_m;
  vk::Graph graph(context, "integrate");
  graph.dispatch("kfusion/integrate", kernel, kfusion::integrate_groups(volume))
      .read_write(0, voxels)
      .read_write(1, bricks)
      .read(2, depth_buffer)
      .read(3, view)
      .push(push);
  for (int i = 0; i < repeats; ++i) {
    graph.run();
  }
  return {voxels.download_as<std::uint32_t>(prior.voxels.size()),
          bricks.download_as<std::int32_t>(prior.bricks.size())};
}

// The brick map's promise (volume.hpp): a free brick has no voxel under kBrickFreeUnits in its
// region. Returns the bricks that break it, and counts the bricks that are free.
std::size_t broken_bricks(const Fused& fused, const VolumeDesc& volume, std::size_t& free) {
  const std::vector<std::int32_t> exact = kfusion::brick_map_reference(fused.voxels, volume);
  std::size_t broken = 0;
  free = 0;
  for (std::size_t b = 0; b < exact.size(); ++b) {
    if (fused.bricks[b] == kfusion::kBrickFree) {
      ++free;
      broken += exact[b] != kfusion::kBrickFree;
    } else if (fused.bricks[b] != kfusion::kBrickOccupied) {
      ++broken;  // neither value
    }
  }
  return broken;
}

// A voxel whose result single and double precision may legitimately disagree on: its projection
// lies within kEdgePx of a pixel edge (so the GPU may read the neighbouring depth, or decide
// differently whether it is inside the image), or its sdf lies within float rounding of -mu.
// The projection's float error: camera coordinates of a few metres carry ~3e-7 m, which moves
// u = fx x / z + cx by fx * 3e-7 * (1 + |x / z|) / z, under 1e-4 px here; 1e-3 px leaves margin.
constexpr double kEdgePx = 1e-3;

bool ambiguous_voxel(const VolumeDesc& volume, const std::vector<float>& depth, std::uint32_t width,
                     std::uint32_t height, const CameraK& k, const glm::dmat4& camera_from_world,
                     double mu_m, std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  const kfusion::VoxelProjection p = kfusion::project_voxel(volume, k, camera_from_world, x, y, z);
  if (p.camera_m.z < 0.001) {
    return true;
  }
  for (int a = 0; a < 2; ++a) {
    if (std::abs(p.pixel[a] - std::round(p.pixel[a])) < kEdgePx) {
      return true;
    }
  }
  if (p.pixel.x < 0 || p.pixel.x > width - 1.0 || p.pixel.y < 0 || p.pixel.y > height - 1.0) {
    return false;
  }
  const double d =
      depth[static_cast<std::size_t>(p.pixel.x) + static_cast<std::size_t>(p.pixel.y) * width];
  const glm::dvec3& c = p.camera_m;
  const double diff =
      (d - c.z) * std::sqrt(1 + (c.x / c.z) * (c.x / c.z) + (c.y / c.z) * (c.y / c.z));
  // float rounding of diff: a few ulp of metres-sized values, ~1e-6 m.
  return std::abs(diff + mu_m) < 1e-5;
}

// Integrate against its reference: a random depth map (with holes) from a random pose into a
// 64^3 volume of random prior content (random tsdf and weights 0..max, so a voxel the kernel fails
// to update keeps a value the reference changed). Voxels the reference leaves alone must be bit
// for bit unchanged. Every other trial the prior is mostly free space (tsdf 1) with random
// voxels in a tenth of it, so that the brick map has free bricks for integrate to keep honest.
TEST(KfusionVolume, IntegrateMatchesTheCpuReference) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const VolumeDesc volume{64, 2.0f};
  const float mu_m = 0.1f;
  for (int trial = 0; trial < 3; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const std::uint32_t width = 80, height = 60;
    const CameraK k{static_cast<float>(55 + 15 * u(rng)), static_cast<float>(55 + 15 * u(rng)),
                    static_cast<float>(37 + 5 * u(rng)), static_cast<float>(27 + 5 * u(rng))};
    // A camera 1..2.5 m from the volume centre (inside or outside the volume), looking near it.
    const glm::dvec3 centre(1.0);
    const double theta = u(rng) * 6.2832, phi = (u(rng) - 0.5) * 2.0;
    const glm::dvec3 dir(std::cos(phi) * std::cos(theta), std::sin(phi),
                         std::cos(phi) * std::sin(theta));
    const glm::dvec3 eye = centre + dir * (1.0 + 1.5 * u(rng));
    const glm::dvec3 target = centre + glm::dvec3(u(rng), u(rng), u(rng)) * 0.6 - 0.3;
    const glm::dmat4 world_from_camera = look_at(eye, target, (u(rng) - 0.5) * 1.0);
    const glm::dmat4 camera_from_world = glm::inverse(world_from_camera);
    const double centre_depth = glm::length(target - eye);

    std::vector<float> depth(width * height);
    for (float& d : depth) {
      d = u(rng) < 0.15 ? 0.0f : static_cast<float>(centre_depth + (u(rng) - 0.5) * 2.0);
      d = std::max(d, 0.0f);
    }
    const bool mostly_free = trial % 2 == 1;
    const std::uint32_t side = volume.resolution / kfusion::kBrickVoxels;
    std::vector<bool> random_brick(kfusion::brick_count(volume), true);
    if (mostly_free) {
      for (std::size_t b = 0; b < random_brick.size(); ++b) {
        random_brick[b] = u(rng) < 0.1;
      }
    }
    std::vector<std::uint32_t> prior(voxel_count(volume));
    for (std::size_t i = 0; i < prior.size(); ++i) {
      const std::size_t r = volume.resolution;
      const std::size_t b =
          (i % r) / 8 + ((i / r) % r) / 8 * side + (i / (r * r)) / 8 * side * side;
      const double tsdf = random_brick[b] ? u(rng) * 2 - 1 : 1.0;
      prior[i] = kfusion::pack_voxel(tsdf, std::floor(u(rng) * 101));
    }
    std::vector<std::uint32_t> expected = prior;
    kfusion::integrate_reference(expected, volume, depth, width, height, k, camera_from_world, mu_m,
                                 kfusion::kMaxWeight);
    const Fused before{prior, kfusion::brick_map_reference(prior, volume)};
    const Fused fused =
        run_integrate(volume, before, depth, width, height, k, world_from_camera, mu_m);
    const std::vector<std::uint32_t>& got = fused.voxels;
    std::size_t free = 0, free_before = 0;
    EXPECT_EQ(broken_bricks(fused, volume, free), 0u);
    EXPECT_EQ(broken_bricks(before, volume, free_before), 0u);
    for (std::size_t b = 0; b < fused.bricks.size(); ++b) {
      ASSERT_LE(fused.bricks[b], before.bricks[b]) << "brick " << b << " was raised";
    }
    if (mostly_free) {
      // Otherwise the check above shows nothing: integrate must have lowered free bricks.
      EXPECT_GT(free_before, free + 10);
    }

    std::size_t updated = 0, untouched_changed = 0, rounding = 0, mismatched = 0, unexplained = 0,
                ambiguous = 0;
    const std::uint32_t r = volume.resolution;
    for (std::uint32_t z = 0; z < r; ++z) {
      for (std::uint32_t y = 0; y < r; ++y) {
        for (std::uint32_t x = 0; x < r; ++x) {
          const std::size_t i = x + (y + static_cast<std::size_t>(z) * r) * r;
          const bool amb =
              ambiguous_voxel(volume, depth, width, height, k, camera_from_world, mu_m, x, y, z);
          ambiguous += amb;
          updated += expected[i] != prior[i];
          if (got[i] == expected[i]) {
            continue;
          }
          // tsdf tolerance, in int16 units: sdf = diff / mu in float carries ~1e-6 m / 0.1 m =
          // 1e-5 (0.33 units), the running average adds a few ulp, and truncation toward zero
          // turns any error into up to one more unit: 2 units (6e-5).
          const int dt =
              std::abs(static_cast<int>(static_cast<std::int16_t>(got[i] & 0xFFFF)) -
                       static_cast<int>(static_cast<std::int16_t>(expected[i] & 0xFFFF)));
          if ((got[i] >> 16) == (expected[i] >> 16) && dt <= 2 && expected[i] != prior[i]) {
            ++rounding;
            continue;
          }
          ++mismatched;
          if (expected[i] == prior[i] && !amb) {
            ++untouched_changed;
          }
          if (!amb) {
            ++unexplained;
            if (unexplained <= 5) {
              ADD_FAILURE() << "voxel " << x << "," << y << "," << z << ": got tsdf "
                            << kfusion::voxel_tsdf(got[i]) << " weight "
                            << kfusion::voxel_weight(got[i]) << ", expected "
                            << kfusion::voxel_tsdf(expected[i]) << " weight "
                            << kfusion::voxel_weight(expected[i]) << " (prior "
                            << kfusion::voxel_tsdf(prior[i]) << ", "
                            << kfusion::voxel_weight(prior[i]) << ")";
            }
          }
        }
      }
    }
    std::printf(
        "trial %d: %zu updated, %zu within rounding, %zu mismatched (%zu near an edge), bricks "
        "free %zu before, %zu after of %zu\n",
        trial, updated, rounding, mismatched, ambiguous, free_before, free, fused.bricks.size());
    // The test means something only if the view covers a good part of the volume.
    EXPECT_GT(updated, voxel_count(volume) / 50);
    EXPECT_EQ(unexplained, 0u);
    EXPECT_EQ(untouched_changed, 0u);
    // Near-edge voxels are ~2 * 2 * 1e-3 of the voxels in view; mismatches must be a small part.
    EXPECT_LE(mismatched, updated / 1000 + 2);
  }
}

// ---- the analytic scene for raycast --------------------------------------------------------

// A sphere in front of a tilted plane, as a signed distance (positive in free space).
struct AnalyticScene {
  glm::dvec3 centre;
  double radius;
  glm::dvec3 plane_point;
  glm::dvec3 plane_normal;  // unit, towards the camera

  double sdf(const glm::dvec3& p) const {
    return std::min(glm::length(p - centre) - radius, glm::dot(p - plane_point, plane_normal));
  }
  glm::dvec3 normal(const glm::dvec3& p) const {
    const double s = glm::length(p - centre) - radius;
    const double q = glm::dot(p - plane_point, plane_normal);
    return s < q ? glm::normalize(p - centre) : plane_normal;
  }
  // The first t > 0 where origin + t * dir meets the surface, 0 if none. `grazing` is set when the
  // ray passes within `margin` of the sphere's silhouette.
  double intersect(const glm::dvec3& o, const glm::dvec3& d, double margin, bool& grazing) const {
    double best = 0;
    const glm::dvec3 oc = o - centre;
    const double a = glm::dot(d, d), b = glm::dot(oc, d), c = glm::dot(oc, oc) - radius * radius;
    const double miss_distance = glm::length(oc - d * (b / a));  // of the line from the centre
    grazing = std::abs(miss_distance - radius) < margin;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      if (t > 0) {
        best = t;
      }
    }
    const double dn = glm::dot(d, plane_normal);
    if (dn != 0) {
      const double t = glm::dot(plane_point - o, plane_normal) / dn;
      if (t > 0 && (best == 0 || t < best)) {
        best = t;
      }
    }
    return best;
  }
};

AnalyticScene random_scene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  AnalyticScene s;
  s.centre = glm::dvec3(0.8 + 0.06 * u(rng), 0.8 + 0.06 * u(rng), 0.85 + 0.05 * u(rng));
  s.radius = 0.3 + 0.04 * u(rng);
  s.plane_point = glm::dvec3(0.8, 0.8, 1.4 + 0.03 * u(rng));
  s.plane_normal = glm::normalize(glm::dvec3(0.15 * u(rng), 0.15 * u(rng), -1.0));
  return s;
}

std::vector<std::uint32_t> sample_volume(const AnalyticScene& scene, const VolumeDesc& volume,
                                         double mu_m) {
  std::vector<std::uint32_t> voxels(voxel_count(volume));
  const std::uint32_t r = volume.resolution;
  const double h = voxel_m(volume);
  for (std::uint32_t z = 0; z < r; ++z) {
    for (std::uint32_t y = 0; y < r; ++y) {
      for (std::uint32_t x = 0; x < r; ++x) {
        const glm::dvec3 p((x + 0.5) * h, (y + 0.5) * h, (z + 0.5) * h);
        voxels[x + (y + static_cast<std::size_t>(z) * r) * r] =
            kfusion::pack_voxel(std::clamp(scene.sdf(p) / mu_m, -1.0, 1.0), 1);
      }
    }
  }
  return voxels;
}

struct RaycastSetup {
  VolumeDesc volume{64, 1.6f};
  double mu_m = 0.1;
  std::uint32_t width = 160, height = 120;
  CameraK k{130.0f, 130.0f, 79.5f, 59.5f};
  AnalyticScene scene;
  glm::dmat4 world_from_camera{1.0};
  std::vector<std::uint32_t> voxels;
  std::vector<std::int32_t> bricks;
};

RaycastSetup random_raycast_setup(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RaycastSetup s;
  s.scene = random_scene(rng);
  const glm::dvec3 eye(0.8 + 0.1 * u(rng), 0.8 + 0.1 * u(rng), -0.35 + 0.05 * u(rng));
  const glm::dvec3 target(0.8 + 0.1 * u(rng), 0.8 + 0.1 * u(rng), 1.0);
  s.world_from_camera = look_at(eye, target, 0.3 * u(rng));
  s.voxels = sample_volume(s.scene, s.volume, s.mu_m);
  s.bricks = kfusion::brick_map_reference(s.voxels, s.volume);
  return s;
}

struct RaycastMaps {
  std::vector<glm::vec4> vertex, normal;
};

RaycastMaps run_raycast(const RaycastSetup& s, kfusion::RayTile tile = {},
                        const RaycastPush* push = nullptr) {
  vk::Context& context = test::context();
  vk::Kernel kernel(context, kfusion::raycast_desc(s.volume, s.width, s.height, tile));
  const std::size_t pixels = static_cast<std::size_t>(s.width) * s.height;
  vk::Buffer voxels(context, "volume", s.voxels.size() * 4, vk::Tier::Dram);
  vk::Buffer bricks(context, "bricks", s.bricks.size() * 4, vk::Tier::Dram);
  vk::Buffer view(context, "view", sizeof(ViewParams), vk::Tier::Host);
  vk::Buffer vertex(context, "vertex", pixels * 16, vk::Tier::Dram);
  vk::Buffer normal(context, "normal", pixels * 16, vk::Tier::Dram);
  voxels.upload(std::span<const std::uint32_t>(s.voxels));
  bricks.upload(std::span<const std::int32_t>(s.bricks));
  const ViewParams params = kfusion::make_view_params(s.world_from_camera);
  view.upload(&params, sizeof(params));
  vertex.fill(kNanPoison);
  normal.fill(kNanPoison);
  vk::Graph graph(context, "raycast");
  graph.dispatch("kfusion/raycast", kernel, kfusion::ray_groups(s.width, s.height, tile))
      .read(0, voxels)
      .read(1, bricks)
      .read(2, view)
      .write(3, vertex)
      .write(4, normal)
      .push(push ? *push : kfusion::raycast_push(s.volume, s.k, static_cast<float>(s.mu_m)));
  graph.run();
  return {vertex.download_as<glm::vec4>(pixels), normal.download_as<glm::vec4>(pixels)};
}

bool is_hit(const glm::vec4& vertex, const glm::vec4& normal) {
  return !(vertex.x == 0 && vertex.y == 0 && vertex.z == 0) || normal.x != kfusion::kInvalidNormal;
}

bool inside(const VolumeDesc& volume, const glm::dvec3& p, double margin_m) {
  for (int a = 0; a < 3; ++a) {
    if (p[a] < margin_m || p[a] > volume.size_m - margin_m) {
      return false;
    }
  }
  return true;
}

// Raycast against the surface it was given, an independent oracle: a sphere in front of a tilted
// plane sampled into the volume as clamp(sdf / mu, -1, 1).
TEST(KfusionVolume, RaycastFindsTheAnalyticSurface) {
  std::mt19937 rng = make_rng();
  for (int trial = 0; trial < 2; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const RaycastSetup s = random_raycast_setup(rng);
    const RaycastMaps got = run_raycast(s);
    const double h = voxel_m(s.volume);
    const glm::dvec3 origin(s.world_from_camera[3]);
    const glm::dmat3 rotation(s.world_from_camera);
    std::size_t hits = 0, checked = 0, off_surface = 0, normal_off = 0, wrong_hit = 0;
    double worst = 0;
    for (std::uint32_t y = 0; y < s.height; ++y) {
      for (std::uint32_t x = 0; x < s.width; ++x) {
        const std::size_t i = x + static_cast<std::size_t>(y) * s.width;
        ASSERT_FALSE(std::isnan(got.vertex[i].x) || std::isnan(got.normal[i].x))
            << "pixel " << x << "," << y << " unwritten";
        const glm::dvec3 dir = rotation * pixel_ray(s.k, x, y);
        bool grazing = false;
        const double t_true = s.scene.intersect(origin, dir, 2 * h, grazing);
        const glm::dvec3 p_true = origin + dir * t_true;
        const bool hit = is_hit(got.vertex[i], got.normal[i]);
        // Hit or miss must agree where the true surface point is clearly inside the volume and
        // the ray does not graze the sphere; elsewhere either is right.
        const bool clear_hit = t_true > 0 && inside(s.volume, p_true, 2 * h) && !grazing;
        const bool clear_miss = (t_true == 0 || !inside(s.volume, p_true, -2 * h)) && !grazing;
        if ((clear_hit && !hit) || (clear_miss && hit)) {
          ++wrong_hit;
        }
        if (!hit) {
          continue;
        }
        ++hits;
        const glm::dvec3 v(got.vertex[i]);
        if (!inside(s.volume, v, h)) {
          continue;  // within a voxel of the boundary the interpolation clamps
        }
        ++checked;
        const double e = std::abs(s.scene.sdf(v)) / h;
        worst = std::max(worst, e);
        // The trilinear interpolation of the sampled distance is off by about h^2 / (8 r) per
        // axis on the sphere (r = 0.3 m: 0.03 voxel) and exact on the plane; the linear
        // refinement over one step adds as much again. 0.1 voxel leaves margin; the edge where
        // sphere and plane meet in min() is farther than mu from both, so it never matters.
        if (e > 0.1) {
          ++off_surface;
        }
        const glm::dvec3 n(got.normal[i]);
        // The gradient is a central difference two voxels wide: on the sphere it is within
        // ~(h / r)^2 of radial, under 1 degree; allow 3 degrees (cos 0.9986). It reaches two
        // voxels, so within two of the boundary the clamped indices bend it.
        if (inside(s.volume, v, 2 * h) && glm::dot(n, s.scene.normal(v)) < 0.9986) {
          ++normal_off;
        }
      }
    }
    std::printf("trial %d: %zu hits, %zu checked, worst |sdf| %.4f voxel\n", trial, hits, checked,
                worst);
    EXPECT_GT(checked, static_cast<std::size_t>(s.width) * s.height / 2);
    EXPECT_EQ(off_surface, 0u) << "worst " << worst << " voxel";
    EXPECT_EQ(normal_off, 0u);
    EXPECT_EQ(wrong_hit, 0u);
  }
}

// The brick map only saves reads: raycasting with it and with a map that skips nothing gives the
// same bits, on the analytic scene and on one fused by integrate.
bool same_maps(const RaycastMaps& a, const RaycastMaps& b) {
  return std::memcmp(a.vertex.data(), b.vertex.data(), a.vertex.size() * 16) == 0 &&
         std::memcmp(a.normal.data(), b.normal.data(), a.normal.size() * 16) == 0;
}

TEST(KfusionVolume, RaycastGivesTheSameBitsWithAndWithoutTheBrickMap) {
  std::mt19937 rng = make_rng();
  RaycastSetup s = random_raycast_setup(rng);
  std::size_t free = 0;
  for (std::int32_t b : s.bricks) {
    free += b == kfusion::kBrickFree;
  }
  ASSERT_GT(free, s.bricks.size() / 2) << "the map would skip little: the test shows nothing";
  // With SLAMBench's large step (0.75 mu) the crossing rarely comes right after a sample the map
  // skipped, whose f the refinement then needs; with 2 mu it often does.
  RaycastPush long_steps = kfusion::raycast_push(s.volume, s.k, static_cast<float>(s.mu_m));
  long_steps.largestep_m = static_cast<float>(2 * s.mu_m);
  const RaycastMaps with_map = run_raycast(s);
  const RaycastMaps long_with_map = run_raycast(s, {}, &long_steps);
  s.bricks.assign(s.bricks.size(), kfusion::kBrickOccupied);
  EXPECT_TRUE(same_maps(with_map, run_raycast(s)));
  EXPECT_TRUE(same_maps(long_with_map, run_raycast(s, {}, &long_steps)));

  // A scene fused from depth maps of the analytic one, seen from two poses.
  const RaycastSetup t = random_raycast_setup(rng);
  Fused fused{std::vector<std::uint32_t>(voxel_count(t.volume), kfusion::pack_voxel(1.0, 0)),
              std::vector<std::int32_t>(kfusion::brick_count(t.volume), kfusion::kBrickFree)};
  for (int view = 0; view < 2; ++view) {
    const glm::dmat4 pose =
        glm::translate(glm::dmat4(1.0), glm::dvec3(0.1 * view, -0.05 * view, 0)) *
        t.world_from_camera;
    const glm::dvec3 origin(pose[3]);
    std::vector<float> depth(t.width * t.height);
    for (std::uint32_t y = 0; y < t.height; ++y) {
      for (std::uint32_t x = 0; x < t.width; ++x) {
        bool grazing = false;
        const double z =
            t.scene.intersect(origin, glm::dmat3(pose) * pixel_ray(t.k, x, y), 0, grazing);
        depth[x + y * t.width] = static_cast<float>(z);
      }
    }
    fused = run_integrate(t.volume, fused, depth, t.width, t.height, t.k, pose,
                          static_cast<float>(t.mu_m));
  }
  RaycastSetup u = t;
  u.voxels = fused.voxels;
  u.bricks = fused.bricks;
  const RaycastMaps fused_with_map = run_raycast(u);
  u.bricks.assign(u.bricks.size(), kfusion::kBrickOccupied);
  EXPECT_TRUE(same_maps(fused_with_map, run_raycast(u)));
}

TEST(KfusionVolume, RaycastMatchesTheCpuReference) {
  std::mt19937 rng = make_rng();
  const kfusion::RayTile tiles[] = {{32, 4}, {160, 4}, {8, 8}};
  for (int trial = 0; trial < 3; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const RaycastSetup s = random_raycast_setup(rng);
    const kfusion::RayTile tile = tiles[trial];
    const RaycastMaps got = run_raycast(s, tile);
    const std::size_t pixels = static_cast<std::size_t>(s.width) * s.height;
    std::vector<glm::vec4> vertex(pixels), normal(pixels);
    kfusion::raycast_reference(vertex, normal, s.width, s.height, s.voxels, s.volume,
                               s.world_from_camera,
                               kfusion::raycast_push(s.volume, s.k, static_cast<float>(s.mu_m)));
    const double h = voxel_m(s.volume);
    std::size_t both = 0, disagree = 0, far_vertex = 0, close_vertex = 0, normal_off = 0;
    for (std::size_t i = 0; i < pixels; ++i) {
      const bool hit_gpu = is_hit(got.vertex[i], got.normal[i]);
      const bool hit_cpu = is_hit(vertex[i], normal[i]);
      if (hit_gpu != hit_cpu) {
        ++disagree;
        continue;
      }
      if (!hit_gpu) {
        EXPECT_EQ(got.vertex[i], glm::vec4(0.0f)) << "pixel " << i;
        EXPECT_EQ(got.normal[i], glm::vec4(kfusion::kInvalidNormal, 0, 0, 0)) << "pixel " << i;
        continue;
      }
      ++both;
      const double d = glm::length(glm::dvec3(got.vertex[i]) - glm::dvec3(vertex[i])) / h;
      // Same samples, float against double: t accumulates ~1e-6 m over the march. Where a sample
      // lands within rounding of f = 0.8 (the switch to small steps) or of f = 0 the two walks
      // differ; they still find the same surface, within the refinement's 0.1 voxel.
      close_vertex += d < 1e-3;
      far_vertex += d > 0.1;
      if (glm::dot(glm::dvec3(got.normal[i]), glm::dvec3(normal[i])) < 0.9999) {
        ++normal_off;
      }
    }
    EXPECT_GT(both, pixels / 2);
    EXPECT_LE(disagree, pixels / 1000) << "hit/miss disagreements (rays grazing a surface)";
    EXPECT_GE(close_vertex, both * 99 / 100);
    EXPECT_EQ(far_vertex, 0u);
    EXPECT_LE(normal_off, both / 100);
  }
}

// ---- render_volume --------------------------------------------------------------------------

std::vector<std::uint32_t> run_render_volume(const RaycastSetup& s, kfusion::Shading shading,
                                             const kfusion::RenderVolumePush& push) {
  vk::Context& context = test::context();
  vk::Kernel kernel(context, kfusion::render_volume_desc(s.volume, s.width, s.height, shading));
  const std::size_t pixels = static_cast<std::size_t>(s.width) * s.height;
  vk::Buffer voxels(context, "volume", s.voxels.size() * 4, vk::Tier::Dram);
  vk::Buffer bricks(context, "bricks", s.bricks.size() * 4, vk::Tier::Dram);
  vk::Buffer view(context, "view", sizeof(ViewParams), vk::Tier::Host);
  vk::Buffer rgba(context, "rgba", pixels * 4, vk::Tier::Dram);
  voxels.upload(std::span<const std::uint32_t>(s.voxels));
  bricks.upload(std::span<const std::int32_t>(s.bricks));
  const ViewParams params = kfusion::make_view_params(s.world_from_camera);
  view.upload(&params, sizeof(params));
  rgba.fill(kPoison);
  vk::Graph graph(context, "render_volume");
  graph.dispatch("kfusion/render_volume", kernel, kfusion::ray_groups(s.width, s.height))
      .read(0, voxels)
      .read(1, bricks)
      .read(2, view)
      .write(3, rgba)
      .push(push);
  graph.run();
  return rgba.download_as<std::uint32_t>(pixels);
}

int max_channel_difference(std::uint32_t a, std::uint32_t b) {
  int worst = 0;
  for (int shift = 0; shift < 32; shift += 8) {
    worst = std::max(worst, std::abs(static_cast<int>((a >> shift) & 0xFF) -
                                     static_cast<int>((b >> shift) & 0xFF)));
  }
  return worst;
}

TEST(KfusionVolume, RenderVolumeMatchesTheCpuReference) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (kfusion::Shading shading : {kfusion::Shading::Lambert, kfusion::Shading::Normals}) {
    SCOPED_TRACE(shading == kfusion::Shading::Lambert ? "Lambert" : "normals");
    const RaycastSetup s = random_raycast_setup(rng);
    kfusion::RenderVolumePush push =
        kfusion::render_volume_push(s.volume, s.k, static_cast<float>(s.mu_m));
    // A light near the camera, so most of the surface is lit, and a random ambient.
    push.light_m = glm::vec4(
        glm::vec3(s.world_from_camera[3]) + glm::vec3(u(rng), u(rng), u(rng)) * 0.3f, 0.0f);
    push.ambient = glm::vec4(glm::vec3(0.1f + 0.1f * static_cast<float>(u(rng))), 0.0f);
    const std::vector<std::uint32_t> got = run_render_volume(s, shading, push);
    const std::vector<std::uint32_t> expected = kfusion::render_volume_reference(
        s.width, s.height, s.voxels, s.volume, s.world_from_camera, push, shading);
    std::size_t off = 0, lit = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_NE(got[i], kPoison) << "pixel " << i << " unwritten";
      // Colours are truncated to 0..255 from float against double: within one level, except
      // where the GPU and CPU walks disagree on a hit (rays grazing a surface).
      off += max_channel_difference(got[i], expected[i]) > 1;
      lit += (expected[i] & 0xFFFFFF) != 0;
    }
    EXPECT_GT(lit, got.size() / 2);
    EXPECT_LE(off, got.size() / 1000);
  }
}

// ---- render_depth, render_track --------------------------------------------------------------

TEST(KfusionVolume, RenderDepthMatchesTheCpuReference) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  vk::Context& context = test::context();
  const std::uint32_t width = 160, height = 120;
  const std::size_t pixels = width * height;
  std::vector<float> depth(pixels);
  for (float& d : depth) {
    d = u(rng) < 0.1f ? 0.0f : u(rng) * 5.0f;
  }
  // Exactly the near plane, just inside and outside both planes.
  depth[0] = kfusion::kNearPlaneM;
  depth[1] = std::nextafter(kfusion::kNearPlaneM, 0.0f);
  depth[2] = std::nextafter(kfusion::kFarPlaneM, 0.0f);
  depth[3] = std::nextafter(kfusion::kFarPlaneM, 10.0f);
  vk::Kernel kernel(context, kfusion::render_depth_desc(width, height));
  vk::Buffer depth_buffer(context, "depth_m", pixels * 4, vk::Tier::Dram);
  vk::Buffer rgba(context, "rgba", pixels * 4 + 4, vk::Tier::Dram);
  depth_buffer.upload(std::span<const float>(depth));
  rgba.fill(kPoison);
  vk::Graph graph(context, "render_depth");
  graph.dispatch("kfusion/render_depth", kernel, kfusion::pixel_groups(width, height))
      .read(0, depth_buffer)
      .write(1, rgba)
      .push(kfusion::RenderDepthPush{});
  graph.run();
  const auto got = rgba.download_as<std::uint32_t>(pixels + 1);
  const auto expected =
      kfusion::render_depth_reference(depth, kfusion::kNearPlaneM, kfusion::kFarPlaneM);
  for (std::size_t i = 0; i < pixels; ++i) {
    // gs2rgb's ramp in float against double, truncated to 0..255: one level at most. The ramp is
    // continuous across its sextants, so a sextant decided differently moves it by no more.
    ASSERT_LE(max_channel_difference(got[i], expected[i]), 1)
        << "pixel " << i << " depth " << depth[i] << ": got " << std::hex << got[i] << " expected "
        << expected[i];
  }
  EXPECT_EQ(got[0], kfusion::pack_rgba(191, 63, 63));  // the ramp's start, (0.75, 0.25, 0.25)
  EXPECT_EQ(got[1], kfusion::pack_rgba(255, 255, 255));
  EXPECT_EQ(got[3], kfusion::pack_rgba(0, 0, 0));
  EXPECT_EQ(got[pixels], kPoison) << "wrote past the image";
}

TEST(KfusionVolume, RenderTrackMatchesTheCpuReference) {
  std::mt19937 rng = make_rng();
  vk::Context& context = test::context();
  const std::uint32_t width = 80, height = 60;
  const std::size_t pixels = width * height;
  std::vector<TrackData> track(pixels);
  std::uniform_int_distribution<int> code(-7, 2);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (TrackData& t : track) {
    t.error = u(rng);
    for (float& j : t.J) {
      j = u(rng);
    }
    t.result = code(rng);
  }
  vk::Kernel kernel(context, kfusion::render_track_desc(width, height));
  vk::Buffer track_buffer(context, "track", pixels * sizeof(TrackData), vk::Tier::Dram);
  vk::Buffer rgba(context, "rgba", pixels * 4, vk::Tier::Dram);
  track_buffer.upload(std::span<const TrackData>(track));
  rgba.fill(kPoison);
  vk::Graph graph(context, "render_track");
  graph.dispatch("kfusion/render_track", kernel, kfusion::pixel_groups(width, height))
      .read(0, track_buffer)
      .write(1, rgba);
  graph.run();
  const auto got = rgba.download_as<std::uint32_t>(pixels);
  const auto expected = kfusion::render_track_reference(track);
  for (std::size_t i = 0; i < pixels; ++i) {
    ASSERT_EQ(got[i], expected[i]) << "pixel " << i << " result " << track[i].result;
  }
  // SLAMBench's colours, independently of the reference.
  const auto colour_of = [&](int result) {
    for (std::size_t i = 0; i < pixels; ++i) {
      if (track[i].result == result) {
        return got[i];
      }
    }
    return kPoison;
  };
  EXPECT_EQ(colour_of(kfusion::kTrackOk), kfusion::pack_rgba(128, 128, 128));
  EXPECT_EQ(colour_of(kfusion::kTrackNotInImage), kfusion::pack_rgba(255, 0, 0));
  EXPECT_EQ(colour_of(kfusion::kTrackWrongNormal), kfusion::pack_rgba(255, 255, 0));
  EXPECT_EQ(colour_of(0), kfusion::pack_rgba(255, 128, 128));
}

// ---- the mapping round trip ----------------------------------------------------------------

// Integrating the depth map of a known plane from a known pose, then raycasting from that pose,
// gives back the depth map.
TEST(KfusionVolume, IntegrateThenRaycastReproducesThePlaneDepth) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const VolumeDesc volume{64, 1.6f};
  const float mu_m = 0.1f;
  const std::uint32_t width = 160, height = 120;
  const CameraK k{130.0f, 130.0f, 79.5f, 59.5f};
  const glm::dvec3 eye(0.8 + 0.1 * u(rng), 0.8 + 0.1 * u(rng), -0.3);
  const glm::dmat4 world_from_camera =
      look_at(eye, glm::dvec3(0.8 + 0.1 * u(rng), 0.8 + 0.1 * u(rng), 1.0), 0.3 * u(rng));
  const glm::dvec3 plane_point(0.8, 0.8, 1.0 + 0.1 * u(rng));
  const glm::dvec3 plane_normal = glm::normalize(glm::dvec3(0.4 * u(rng), 0.4 * u(rng), -1.0));
  const glm::dvec3 origin(world_from_camera[3]);
  const glm::dmat3 rotation(world_from_camera);

  // The plane's depth (camera z) through each pixel centre.
  std::vector<float> depth(width * height);
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const glm::dvec3 dir = rotation * pixel_ray(k, x, y);
      const double t = glm::dot(plane_point - origin, plane_normal) / glm::dot(dir, plane_normal);
      depth[x + y * width] = t > 0 ? static_cast<float>(t) : 0.0f;
    }
  }
  // SLAMBench's initial volume: tsdf 1, weight 0.
  const Fused empty{std::vector<std::uint32_t>(voxel_count(volume), kfusion::pack_voxel(1.0, 0)),
                    std::vector<std::int32_t>(kfusion::brick_count(volume), kfusion::kBrickFree)};
  RaycastSetup s;
  s.volume = volume;
  s.mu_m = mu_m;
  s.width = width;
  s.height = height;
  s.k = k;
  s.world_from_camera = world_from_camera;
  const Fused fused =
      run_integrate(volume, empty, depth, width, height, k, world_from_camera, mu_m, 3);
  std::size_t free = 0;
  EXPECT_EQ(broken_bricks(fused, volume, free), 0u);
  EXPECT_LT(free, kfusion::brick_count(volume)) << "the plane lowered no brick";
  s.voxels = fused.voxels;
  s.bricks = fused.bricks;
  const RaycastMaps maps = run_raycast(s);

  const double h = voxel_m(volume);
  const glm::dmat4 camera_from_world = glm::inverse(world_from_camera);
  std::vector<double> errors;
  std::size_t missing = 0;
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const std::size_t i = x + y * width;
      const glm::dvec3 dir = rotation * pixel_ray(k, x, y);
      const glm::dvec3 p_true = origin + dir * static_cast<double>(depth[i]);
      if (depth[i] == 0 || !inside(volume, p_true, 2 * h)) {
        continue;
      }
      // Voxels that project outside the image are never updated and keep tsdf 1; the samples
      // and the gradient at a surface point reach two voxels around it, so the pixels that see
      // such voxels are within two voxels' footprint (fx * 2h / depth) of the image edge.
      const double margin_px = k.fx * 2 * h / depth[i] + 1;
      if (x < margin_px || y < margin_px || x > width - 1 - margin_px ||
          y > height - 1 - margin_px) {
        continue;
      }
      if (!is_hit(maps.vertex[i], maps.normal[i])) {
        ++missing;
        continue;
      }
      const double z = (camera_from_world * glm::dvec4(glm::dvec3(maps.vertex[i]), 1.0)).z;
      errors.push_back(std::abs(z - depth[i]));
    }
  }
  ASSERT_GT(errors.size(), width * height / 3u);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2], worst = errors.back();
  std::printf("%zu pixels: median %.2f mm, worst %.2f mm (voxel %.1f mm)\n", errors.size(),
              median * 1e3, worst * 1e3, h * 1e3);
  EXPECT_EQ(missing, 0u);
  // Each voxel holds the distance along the ray to its nearest pixel's depth: half a pixel
  // (depth / fx, 5 mm at 1.3 m) to the side, which on a plane tilted by up to 30 degrees moves the
  // depth by 1.5 mm. The trilinear interpolation and linear refinement of a linear field are
  // exact. A quarter voxel is 6 mm.
  EXPECT_LT(worst, h / 4);
}

// ---- timings (run by hand: --gtest_also_run_disabled_tests) ------------------------------------

// ---- shapes and errors -----------------------------------------------------------------------

TEST(KfusionVolume, RejectsShapesItCannotRun) {
  EXPECT_THROW(kfusion::integrate_desc({0, 4.8f}, 320, 240), Error);
  EXPECT_THROW(kfusion::integrate_desc({256, 0.0f}, 320, 240), Error);
  EXPECT_THROW(kfusion::raycast_desc({256, 4.8f}, 0, 240), Error);
  EXPECT_THROW(kfusion::raycast_desc({256, 4.8f}, 320, 240, {12, 4}), Error);
  EXPECT_THROW(
      kfusion::render_volume_desc({256, 4.8f}, 320, 240, kfusion::Shading::Lambert, {64, 32}),
      Error);
  EXPECT_THROW(kfusion::render_depth_desc(320, 9000), Error);
  try {
    kfusion::raycast_desc({256, 4.8f}, 320, 240, {12, 4});
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("12x4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vkslam
