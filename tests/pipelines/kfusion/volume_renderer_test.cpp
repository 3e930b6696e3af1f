// The off-screen volume renderer (volume_renderer.hpp): vertex_depth against its CPU reference, the
// rendered depth, normals and shading of an analytic sphere over a floor against the analytic
// surface, the orbit's poses, the resolved settings and the folder render_views writes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pipelines/kfusion/volume.hpp"
#include "pipelines/kfusion/volume_file.hpp"
#include "pipelines/kfusion/volume_renderer.hpp"
#include "support/cli.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/buffer.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam {
namespace {

namespace fs = std::filesystem;
using kfusion::CameraK;
using kfusion::VolumeFile;

constexpr std::uint32_t kNanPoison = 0x7FC00000u;

std::mt19937 make_rng() {
  const unsigned seed = vkslam::test::fresh_seed();
  std::printf("seed %u\n", seed);
  return std::mt19937(seed);
}

// ---- vertex_depth ----------------------------------------------------------------------------

glm::dmat4 to_glm(const Eigen::Isometry3d& pose) {
  glm::dmat4 g(1.0);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      g[c][r] = pose.matrix()(r, c);
    }
  }
  return g;
}

// Fresh random vertices (some misses, some outside the volume, where the indices clamp) over a
// volume of random weights, a quarter unobserved; both with and without observed_only.
TEST(KfusionRender, VertexDepthMatchesTheCpuReference) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const kfusion::VolumeDesc volume{16, 2.4f};
  std::vector<std::uint32_t> voxels(16 * 16 * 16);
  for (std::uint32_t& v : voxels) {
    v = (u(rng) < -0.5 ? 0u : static_cast<std::uint32_t>(1 + 50 * (u(rng) + 1))) << 16 |
        static_cast<std::uint16_t>(static_cast<std::int16_t>(30000 * u(rng)));
  }
  const std::uint32_t width = 37, height = 23;  // not a multiple of the workgroup
  const std::size_t pixels = std::size_t{width} * height;
  const double voxel = 2.4 / 16;
  std::vector<glm::vec4> vertex(pixels);
  for (glm::vec4& v : vertex) {
    if (u(rng) < -0.6) {
      v = glm::vec4(0.0f);
      continue;
    }
    // Keep clear of the cell boundaries (voxel centres), where float and double may disagree on
    // the cell.
    for (;;) {
      v = glm::vec4(1.2 + 1.4 * u(rng), 1.2 + 1.4 * u(rng), 1.2 + 1.4 * u(rng), 0.0);
      bool clear = true;
      for (int a = 0; a < 3; ++a) {
        const double f = v[a] / voxel - 0.5;
        clear = clear && std::abs(f - std::round(f)) > 1e-3;
      }
      if (clear) {
        break;
      }
    }
  }
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(3.0 * u(rng), axis).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(1.2 + u(rng), 1.2 + u(rng), u(rng));

  vk::Context& context = test::context();
  vk::Buffer volume_buffer(context, "volume", voxels.size() * 4, vk::Tier::Dram);
  vk::Buffer vertex_buffer(context, "vertex", pixels * 16, vk::Tier::Dram);
  vk::Buffer view(context, "view", sizeof(kfusion::ViewParams), vk::Tier::Host);
  vk::Buffer depth(context, "depth_m", pixels * 4, vk::Tier::Dram);
  volume_buffer.upload(std::span<const std::uint32_t>(voxels));
  vertex_buffer.upload(std::span<const glm::vec4>(vertex));
  const kfusion::ViewParams params = kfusion::make_view_params(pose);
  view.upload(&params, sizeof(params));
  for (const bool observed_only : {false, true}) {
    SCOPED_TRACE(observed_only ? "observed only" : "every hit");
    vk::Kernel kernel(context, kfusion::vertex_depth_desc(volume, width, height, observed_only));
    depth.fill(kNanPoison);
    vk::Graph graph(context, "vertex_depth");
    graph.dispatch("kfusion/vertex_depth", kernel, kfusion::pixel_groups(width, height))
        .read(0, volume_buffer)
        .read(1, vertex_buffer)
        .read(2, view)
        .write(3, depth);
    graph.run();
    const std::vector<float> got = depth.download_as<float>(pixels);
    const std::vector<float> want = kfusion::vertex_depth_reference(vertex, to_glm(pose.inverse()),
                                                                    voxels, volume, observed_only);
    std::size_t zeros = 0;
    for (std::size_t i = 0; i < pixels; ++i) {
      ASSERT_FALSE(std::isnan(got[i])) << "pixel " << i << " unwritten";
      // Coordinates of a few metres in float carry ~5e-7 m; the float matrix as much again.
      EXPECT_NEAR(got[i], want[i], 1e-5) << "pixel " << i;
      EXPECT_EQ(got[i] == 0.0f, want[i] == 0.0f) << "pixel " << i;
      zeros += want[i] == 0.0f;
    }
    // Misses give 0 either way; observed_only blanks many more (a cell of 8 random voxels is
    // fully observed with probability 0.75^8 = 0.1).
    EXPECT_GT(zeros, observed_only ? pixels / 2 : pixels / 10);
    EXPECT_LT(zeros, observed_only ? pixels : pixels / 2);
  }
}

TEST(KfusionRender, MaskRgbaMatchesTheCpuReference) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::uint32_t width = 29, height = 11;
  const std::size_t pixels = std::size_t{width} * height;
  std::vector<float> depth(pixels);
  std::vector<std::uint32_t> rgba(pixels);
  for (std::size_t i = 0; i < pixels; ++i) {
    const double x = u(rng);
    depth[i] = x < -0.3 ? 0.0f : x < -0.2 ? -0.5f : static_cast<float>(2 + x);
    rgba[i] = static_cast<std::uint32_t>(rng());
  }
  vk::Context& context = test::context();
  vk::Kernel kernel(context, kfusion::mask_rgba_desc(width, height));
  vk::Buffer depth_buffer(context, "depth_m", pixels * 4, vk::Tier::Dram);
  vk::Buffer image(context, "rgba", pixels * 4, vk::Tier::Dram);
  depth_buffer.upload(std::span<const float>(depth));
  image.upload(std::span<const std::uint32_t>(rgba));
  vk::Graph graph(context, "mask_rgba");
  graph.dispatch("kfusion/mask_rgba", kernel, kfusion::pixel_groups(width, height))
      .read(0, depth_buffer)
      .read_write(1, image);
  graph.run();
  const std::vector<std::uint32_t> got = image.download_as<std::uint32_t>(pixels);
  std::vector<std::uint32_t> want = rgba;
  kfusion::mask_rgba_reference(depth, want);
  std::size_t blanked = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    EXPECT_EQ(got[i], want[i]) << "pixel " << i;
    blanked += want[i] != rgba[i];
    EXPECT_EQ(want[i] == rgba[i] || want[i] == 0xFF000000u, true);
  }
  EXPECT_GT(blanked, pixels / 5);
}

// ---- an analytic scene -----------------------------------------------------------------------

// A sphere floating above a floor (the plane y = floor_y, the volume's y pointing down) in a
// 2.4 m volume of 96^3 voxels (2.5 cm), sampled as clamp(sdf / mu, -1, 1) at the voxel centres,
// weight 1, in types.hpp's encoding written out here rather than taken from the code under test.
struct Scene {
  Eigen::Vector3d centre{1.2, 1.3, 1.4};
  double radius = 0.45;
  double floor_y = 1.85;
  kfusion::VolumeDesc volume{96, 2.4f};
  double mu = 0.1;

  double sdf(const Eigen::Vector3d& p) const {
    return std::min((p - centre).norm() - radius, floor_y - p.y());
  }
  double voxel() const { return static_cast<double>(volume.size_m) / volume.resolution; }

  VolumeFile file() const {
    VolumeFile f;
    f.volume = volume;
    f.mu_m = static_cast<float>(mu);
    const std::uint32_t r = volume.resolution;
    f.voxels.resize(std::size_t{r} * r * r);
    std::size_t i = 0;
    for (std::uint32_t z = 0; z < r; ++z) {
      for (std::uint32_t y = 0; y < r; ++y) {
        for (std::uint32_t x = 0; x < r; ++x, ++i) {
          const Eigen::Vector3d p =
              (Eigen::Vector3d(x, y, z) + Eigen::Vector3d::Constant(0.5)) * voxel();
          const double tsdf = std::clamp(sdf(p) / mu, -1.0, 1.0);
          const auto units = static_cast<std::int16_t>(std::lround(tsdf * 32766.0));
          f.voxels[i] = static_cast<std::uint16_t>(units) | (1u << 16);
        }
      }
    }
    return f;
  }

  enum Object { kNone = 0, kSphere = 1, kFloor = 2 };
  struct Hit {
    Object object = kNone;
    double t = 0;  // along a ray with unit camera z: the depth
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  };

  // The first surface along origin + t * direction for t >= near inside the volume.
  Hit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                double near) const {
    Hit best;
    best.t = std::numeric_limits<double>::infinity();
    const Eigen::Vector3d oc = origin - centre;
    const double a = direction.squaredNorm(), b = 2 * oc.dot(direction);
    const double c = oc.squaredNorm() - radius * radius;
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      if (t >= near) {
        best = {kSphere, t, origin + t * direction, (origin + t * direction - centre) / radius};
      }
    }
    if (direction.y() > 0) {
      const double t = (floor_y - origin.y()) / direction.y();
      const Eigen::Vector3d p = origin + t * direction;
      if (t >= near && t < best.t && p.x() >= 0 && p.x() <= volume.size_m && p.z() >= 0 &&
          p.z() <= volume.size_m) {
        best = {kFloor, t, p, Eigen::Vector3d(0, -1, 0)};
      }
    }
    if (best.object == kNone) {
      best.t = 0;
    }
    return best;
  }
};

// A camera at eye looking at target, image y down along the volume's +y: built here from the
// axes, independent of kfusion::look_at.
Eigen::Isometry3d camera_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d(0, 1, 0).cross(z).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() << x, z.cross(x), z;
  pose.translation() = eye;
  return pose;
}

struct Rendered {
  Scene scene;
  CameraK k{130.0f, 128.0f, 79.5f, 59.5f};
  kfusion::ImageSize size{160, 120};
  Eigen::Isometry3d pose;
  kfusion::RenderSettings settings;
  kfusion::RenderedView view;
  std::vector<Scene::Hit> hits;  // the analytic surface per pixel
  std::vector<bool> clear;       // pixels whose 3x3 neighbourhood sees the same object

  Scene::Hit at(int x, int y) const { return hits[x + static_cast<std::size_t>(y) * size.width]; }
};

Rendered render_scene(kfusion::Light light, std::optional<glm::vec3> light_m = std::nullopt) {
  Rendered r;
  r.pose = camera_at({1.35, 0.75, 0.05}, {1.2, 1.45, 1.4});
  const VolumeFile file = r.scene.file();
  kfusion::RenderSettings s;
  s.size = r.size;
  s.camera = r.k;
  s.light = light;
  s.light_m = light_m;
  r.settings = kfusion::resolve(s, file, std::span<const Eigen::Isometry3d>(&r.pose, 1));
  kfusion::VolumeRenderer renderer(test::context(), file, r.settings);
  r.view = renderer.render(r.pose);

  const int w = static_cast<int>(r.size.width), h = static_cast<int>(r.size.height);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector3d ray((x - r.k.cx) / r.k.fx, (y - r.k.cy) / r.k.fy, 1.0);
      r.hits.push_back(
          r.scene.intersect(r.pose.translation(), r.pose.linear() * ray, r.settings.near_m));
    }
  }
  r.clear.assign(r.hits.size(), false);
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      bool same = true;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          same = same && r.at(x + dx, y + dy).object == r.at(x, y).object;
        }
      }
      // Within two voxels of the volume's faces the interpolation clamps.
      const Scene::Hit hit = r.at(x, y);
      const double margin = 2 * r.scene.voxel();
      const bool near_face =
          hit.object != Scene::kNone &&
          (hit.point.minCoeff() < margin || hit.point.maxCoeff() > r.scene.volume.size_m - margin);
      r.clear[x + static_cast<std::size_t>(y) * w] = same && !near_face;
    }
  }
  return r;
}

TEST(KfusionRender, DepthMatchesTheAnalyticSphereAndFloor) {
  const Rendered r = render_scene(kfusion::Light::Camera);
  ASSERT_EQ(r.view.depth_m.type(), CV_32FC1);
  ASSERT_EQ(r.view.depth_m.cols, 160);
  ASSERT_EQ(r.view.depth_m.rows, 120);
  const double voxel = r.scene.voxel();
  std::size_t sphere = 0, floor = 0, wrong = 0;
  double worst = 0;
  for (int y = 0; y < r.view.depth_m.rows; ++y) {
    for (int x = 0; x < r.view.depth_m.cols; ++x) {
      if (!r.clear[x + static_cast<std::size_t>(y) * r.size.width]) {
        continue;
      }
      const Scene::Hit hit = r.at(x, y);
      const double got = r.view.depth_m.at<float>(y, x);
      if (hit.object == Scene::kNone) {
        wrong += got != 0.0;
        continue;
      }
      sphere += hit.object == Scene::kSphere;
      floor += hit.object == Scene::kFloor;
      // The depth error along the ray is the surface's offset along its normal divided by the
      // cosine of the incidence; the offset (trilinear interpolation of the exact distance,
      // ~h^2 / (8 r) on the sphere, exact on the floor, plus the linear refinement) stays under
      // 0.05 voxel. Allow 0.1 voxel over the cosine.
      const Eigen::Vector3d ray = (hit.point - r.pose.translation()).normalized();
      const double cosine = std::abs(ray.dot(hit.normal));
      if (cosine < 0.2) {
        continue;  // grazing: the depth is ill-conditioned
      }
      const double ray_per_depth = (hit.point - r.pose.translation()).norm() / hit.t;
      const double error_voxels = std::abs(got - hit.t) * ray_per_depth * cosine / voxel;
      worst = std::max(worst, error_voxels);
      if (error_voxels > 0.1) {
        ++wrong;
        ADD_FAILURE() << "pixel " << x << "," << y << ": depth " << got << " m, analytic " << hit.t
                      << " m (" << error_voxels << " voxel)";
      }
    }
  }
  std::printf("sphere %zu px, floor %zu px, worst %.4f voxel\n", sphere, floor, worst);
  EXPECT_EQ(wrong, 0u);
  // The view holds both objects in quantity: the comparison covers something.
  EXPECT_GT(sphere, 2000u);
  EXPECT_GT(floor, 2000u);
}

TEST(KfusionRender, ImagesAreNonEmptyExactlyWhereTheSurfaceIs) {
  const Rendered r = render_scene(kfusion::Light::Camera);
  for (const cv::Mat* image : {&r.view.shaded, &r.view.normals, &r.view.depth}) {
    ASSERT_EQ(image->type(), CV_8UC3);
    ASSERT_EQ(image->cols, 160);
    ASSERT_EQ(image->rows, 120);
  }
  const cv::Vec3b black(0, 0, 0), white(255, 255, 255);
  std::size_t surface = 0, empty = 0, wrong = 0;
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) {
      if (!r.clear[x + static_cast<std::size_t>(y) * r.size.width]) {
        continue;
      }
      const bool hit = r.at(x, y).object != Scene::kNone;
      (hit ? surface : empty)++;
      const bool shaded = r.view.shaded.at<cv::Vec3b>(y, x) != black;
      const bool normals = r.view.normals.at<cv::Vec3b>(y, x) != black;
      const bool depth = r.view.depth.at<cv::Vec3b>(y, x) != white;
      const bool depth_m = r.view.depth_m.at<float>(y, x) > 0;
      if (shaded != hit || normals != hit || depth != hit || depth_m != hit) {
        ++wrong;
        ADD_FAILURE() << "pixel " << x << "," << y << (hit ? " on" : " off")
                      << " the surface: shaded " << shaded << " normals " << normals
                      << " depth colour " << depth << " depth " << depth_m;
      }
    }
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_GT(surface, 4000u);
  EXPECT_GT(empty, 1000u);  // the sky above the floor's far edge
}

// The normal colours (render_volume's n * 128 + 128) and the Lambert shading (its light and
// ambient) against the analytic normal and SLAMBench's shading formula, for a light moving with
// the camera and for one fixed in the volume.
TEST(KfusionRender, NormalsAndShadingMatchTheAnalyticSurface) {
  const glm::vec3 offset(0.4f, -0.6f, -0.2f);
  const glm::vec3 fixed(2.0f, 0.2f, 0.3f);
  for (const kfusion::Light light : {kfusion::Light::Camera, kfusion::Light::Fixed}) {
    const bool camera = light == kfusion::Light::Camera;
    SCOPED_TRACE(camera ? "camera light" : "fixed light");
    const Rendered r = render_scene(light, camera ? offset : fixed);
    const Eigen::Vector3d light_world =
        camera ? Eigen::Vector3d(r.pose * Eigen::Vector3d(offset.x, offset.y, offset.z))
               : Eigen::Vector3d(fixed.x, fixed.y, fixed.z);
    std::size_t checked = 0, normal_off = 0, shade_off = 0;
    for (int y = 0; y < 120; ++y) {
      for (int x = 0; x < 160; ++x) {
        const Scene::Hit hit = r.at(x, y);
        if (!r.clear[x + static_cast<std::size_t>(y) * r.size.width] ||
            hit.object == Scene::kNone) {
          continue;
        }
        ++checked;
        // The gradient's direction is within ~1 degree of the true normal: under 3 levels.
        const cv::Vec3b n = r.view.normals.at<cv::Vec3b>(y, x);
        for (int a = 0; a < 3; ++a) {
          const double want = std::clamp(hit.normal[a] * 128.0 + 128.0, 0.0, 255.0);
          if (std::abs(n[2 - a] - want) > 3.0) {
            ++normal_off;
          }
        }
        const double lambert =
            std::max(0.0, hit.normal.dot((light_world - hit.point).normalized()));
        const double want = std::clamp(lambert + 0.1, 0.0, 1.0) * 255.0;
        const cv::Vec3b c = r.view.shaded.at<cv::Vec3b>(y, x);
        if (std::abs(c[0] - want) > 4.0 || c[0] != c[1] || c[1] != c[2]) {
          ++shade_off;
        }
      }
    }
    EXPECT_GT(checked, 4000u);
    EXPECT_LE(normal_off, checked / 200) << "of " << checked << " pixels";
    EXPECT_LE(shade_off, checked / 200) << "of " << checked << " pixels";
  }
}

// A wall observed from the front only, as kfusion integrates it: voxels in front of it and up to
// mu behind it carry weight 1, those farther behind were never seen (tsdf 1, weight 0: kfusion's
// empty voxel). From the front both modes see the wall at its analytic depth; from behind,
// SLAMBench's raycast finds the back of the band, which observed_only blanks.
TEST(KfusionRender, ObservedOnlyBlanksSurfacesSeenFromUnobservedSpace) {
  VolumeFile file;
  file.volume = {48, 2.4f};
  file.mu_m = 0.1f;
  const double wall_z = 1.2, h = 2.4 / 48;
  file.voxels.resize(48 * 48 * 48);
  for (std::size_t i = 0; i < file.voxels.size(); ++i) {
    const std::size_t slice = i / (48 * 48);
    const double z = (static_cast<double>(slice) + 0.5) * h;
    const double sdf = wall_z - z;
    file.voxels[i] = sdf > -0.1 ? static_cast<std::uint16_t>(static_cast<std::int16_t>(
                                      std::lround(std::clamp(sdf / 0.1, -1.0, 1.0) * 32766))) |
                                      (1u << 16)
                                : 0x00007FFEu;
  }
  const Eigen::Isometry3d front = camera_at({1.2, 1.2, 0.2}, {1.2, 1.2, 2.0});
  const Eigen::Isometry3d back = camera_at({1.2, 1.2, 2.3}, {1.2, 1.2, 0.5});
  for (const bool observed_only : {true, false}) {
    SCOPED_TRACE(observed_only ? "observed only" : "keep unobserved");
    kfusion::RenderSettings s;
    s.size = {64, 48};
    s.camera = {50.0f, 50.0f, 31.5f, 23.5f};  // sees +-0.6 m of the wall from 1 m: inside it
    s.observed_only = observed_only;
    const Eigen::Isometry3d both[] = {front, back};
    const kfusion::RenderSettings resolved = kfusion::resolve(s, file, both);
    kfusion::VolumeRenderer renderer(test::context(), file, resolved);
    const kfusion::RenderedView seen = renderer.render(front);
    const kfusion::RenderedView behind = renderer.render(back);
    std::size_t front_hits = 0, back_hits = 0, back_shaded = 0;
    for (int y = 0; y < 48; ++y) {
      for (int x = 0; x < 64; ++x) {
        const float d = seen.depth_m.at<float>(y, x);
        front_hits += d > 0;
        EXPECT_NEAR(d, wall_z - 0.2, 0.05 * h) << x << "," << y;
        back_hits += behind.depth_m.at<float>(y, x) > 0;
        back_shaded += behind.shaded.at<cv::Vec3b>(y, x) != cv::Vec3b(0, 0, 0);
      }
    }
    EXPECT_EQ(front_hits, 64u * 48);
    if (observed_only) {
      EXPECT_EQ(back_hits, 0u);
      EXPECT_EQ(back_shaded, 0u);
    } else {
      // SLAMBench's answer: a surface at the back of the band, mu behind the wall.
      EXPECT_EQ(back_hits, 64u * 48);
      EXPECT_EQ(back_shaded, 64u * 48);
      EXPECT_NEAR(behind.depth_m.at<float>(24, 32), 2.3 - wall_z - 0.1, 1.5 * h);
    }
  }
}

// ---- views -----------------------------------------------------------------------------------

TEST(KfusionRender, OrbitPosesLookAtTheCentre) {
  const kfusion::VolumeDesc volume{64, 3.2f};
  const Eigen::Vector3d centre = Eigen::Vector3d::Constant(volume.size_m / 2.0);  // 3.2f / 2
  kfusion::Orbit orbit;
  orbit.views = 12;
  orbit.radius_m = 3.0;
  orbit.elevation_deg = 25.0;
  const std::vector<Eigen::Isometry3d> poses = kfusion::orbit_poses(volume, orbit);
  ASSERT_EQ(poses.size(), 12u);
  const double elevation = 25.0 * std::numbers::pi / 180.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    SCOPED_TRACE("view " + std::to_string(i));
    const Eigen::Matrix3d R = poses[i].linear();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    // The centre lies on the optical axis, radius ahead.
    const Eigen::Vector3d c = poses[i].inverse() * centre;
    EXPECT_NEAR(c.x(), 0.0, 1e-9);
    EXPECT_NEAR(c.y(), 0.0, 1e-9);
    EXPECT_NEAR(c.z(), 3.0, 1e-9);
    // Raised by the elevation (up is -y), on the circle at azimuth 30 degrees a view, from -z
    // towards +x.
    const Eigen::Vector3d eye = poses[i].translation() - centre;
    EXPECT_NEAR(-eye.y(), 3.0 * std::sin(elevation), 1e-9);
    const double azimuth = 2 * std::numbers::pi * static_cast<double>(i) / 12;
    const double horizontal = 3.0 * std::cos(elevation);
    EXPECT_NEAR(eye.x(), horizontal * std::sin(azimuth), 1e-9);
    EXPECT_NEAR(eye.z(), -horizontal * std::cos(azimuth), 1e-9);
    // No roll: the image's x axis is level and its up (-y) points up.
    EXPECT_NEAR(R.col(0).y(), 0.0, 1e-12);
    EXPECT_GT(-R.col(1).dot(Eigen::Vector3d(0, -1, 0)), 0.5);
  }
  // View 0 looks along +z, as kfusion's first camera (raised, so tilted down by the elevation).
  EXPECT_NEAR(poses[0].linear().col(0).x(), 1.0, 1e-12);

  orbit.views = 0;
  EXPECT_THROW(kfusion::orbit_poses(volume, orbit), Error);
  orbit.views = 4;
  orbit.radius_m = 0;
  EXPECT_THROW(kfusion::orbit_poses(volume, orbit), Error);
  orbit.radius_m = 2;
  orbit.elevation_deg = 90;
  EXPECT_THROW(kfusion::orbit_poses(volume, orbit), Error);
  orbit.elevation_deg = 10;
  orbit.up = Eigen::Vector3d::Zero();
  EXPECT_THROW(kfusion::orbit_poses(volume, orbit), Error);
  EXPECT_THROW(kfusion::look_at(centre, centre), Error);
  EXPECT_THROW(kfusion::look_at(centre, centre + Eigen::Vector3d(0, 1, 0)), Error);
}

// An orbit about another up direction (a volume whose first camera was tilted): the same circle
// about that axis, the image's up along it.
TEST(KfusionRender, OrbitAboutAGivenUpDirection) {
  const kfusion::VolumeDesc volume{64, 3.2f};
  const Eigen::Vector3d centre = Eigen::Vector3d::Constant(volume.size_m / 2.0);  // 3.2f / 2
  const Eigen::Vector3d up = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  kfusion::Orbit orbit;
  orbit.views = 7;
  orbit.radius_m = 2.5;
  orbit.elevation_deg = -15.0;
  orbit.up = 3.0 * up;  // any length
  const std::vector<Eigen::Isometry3d> poses = kfusion::orbit_poses(volume, orbit);
  ASSERT_EQ(poses.size(), 7u);
  std::vector<Eigen::Vector3d> horizontal;
  for (const Eigen::Isometry3d& pose : poses) {
    const Eigen::Vector3d c = pose.inverse() * centre;
    EXPECT_NEAR(c.head<2>().norm(), 0.0, 1e-9);
    EXPECT_NEAR(c.z(), 2.5, 1e-9);
    const Eigen::Vector3d eye = pose.translation() - centre;
    EXPECT_NEAR(eye.dot(up), 2.5 * std::sin(-15.0 * std::numbers::pi / 180.0), 1e-9);
    EXPECT_NEAR(pose.linear().col(0).dot(up), 0.0, 1e-12);  // no roll
    EXPECT_GT(-pose.linear().col(1).dot(up), 0.5);
    horizontal.push_back((eye - eye.dot(up) * up).normalized());
  }
  // Equally spaced, turning anticlockwise about up (as the default orbit turns from -z to +x
  // about -y).
  for (std::size_t i = 0; i + 1 < horizontal.size(); ++i) {
    const Eigen::Vector3d a = horizontal[i], b = horizontal[i + 1];
    EXPECT_NEAR(std::atan2(a.cross(b).dot(up), a.dot(b)), 2 * std::numbers::pi / 7, 1e-9);
  }
}

TEST(KfusionRender, FittedOrbitSeesTheWholeSurface) {
  const Scene scene;
  const VolumeFile file = scene.file();
  const std::optional<kfusion::Box> box = kfusion::surface_box(file);
  ASSERT_TRUE(box);
  // The band |sdf| < mu: the floor's spans the volume in x and z, from the sphere's top (less mu)
  // down to the floor (plus mu) in y; within a voxel, as the band is sampled at voxel centres.
  const double h = scene.voxel(), size = scene.volume.size_m;
  EXPECT_NEAR(box->min.x(), 0.0, h);
  EXPECT_NEAR(box->max.x(), size, h);
  EXPECT_NEAR(box->min.z(), 0.0, h);
  EXPECT_NEAR(box->max.z(), size, h);
  EXPECT_NEAR(box->min.y(), scene.centre.y() - scene.radius - scene.mu, 1.5 * h);
  EXPECT_NEAR(box->max.y(), scene.floor_y + scene.mu, 1.5 * h);

  // Fitted, every corner of the box projects into the image from every view; 3% closer, some
  // corner leaves the middle 90% the fit keeps to.
  const CameraK k = kfusion::icl_nuim_camera(320, 240);
  for (const double elevation : {-30.0, 0.0, 40.0}) {
    SCOPED_TRACE("elevation " + std::to_string(elevation));
    const kfusion::Orbit orbit{16, 0.0, elevation};
    const double radius = kfusion::orbit_fit_radius(file.volume, box, k, {320, 240}, orbit);
    const auto worst_margin = [&](double r) {
      double worst = 1e9;
      for (const Eigen::Isometry3d& pose : kfusion::orbit_poses(file.volume, {16, r, elevation})) {
        for (int i = 0; i < 8; ++i) {
          const Eigen::Vector3d p = pose.inverse() * box->corner(i);
          const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
          worst = std::min({worst, p.z() > 0 ? 1.0 : -1.0, (u + 0.5) / 320, (319.5 - u) / 320,
                            (v + 0.5) / 240, (239.5 - v) / 240});
        }
      }
      return worst;  // the least distance of a corner from the image's edge, in image sizes
    };
    EXPECT_GE(worst_margin(radius), 0.05 - 1e-9);
    EXPECT_LT(worst_margin(0.97 * radius), 0.05);
  }

  VolumeFile empty = file;
  std::fill(empty.voxels.begin(), empty.voxels.end(), 0x00007FFEu);  // tsdf 1, weight 0
  EXPECT_FALSE(kfusion::surface_box(empty));
}

TEST(KfusionRender, IclNuimCameraScalesWithTheImage) {
  const CameraK full = kfusion::icl_nuim_camera(640, 480);
  EXPECT_FLOAT_EQ(full.fx, 481.2f);
  EXPECT_FLOAT_EQ(full.fy, 480.0f);
  EXPECT_FLOAT_EQ(full.cx, 319.5f);
  EXPECT_FLOAT_EQ(full.cy, 239.5f);
  const CameraK half = kfusion::icl_nuim_camera(320, 240);  // kfusion's compute camera at ratio 2
  EXPECT_FLOAT_EQ(half.fx, 240.6f);
  EXPECT_FLOAT_EQ(half.fy, 240.0f);
  EXPECT_FLOAT_EQ(half.cx, 159.75f);
  EXPECT_FLOAT_EQ(half.cy, 119.75f);
}

TEST(KfusionRender, ResolveFillsThePlanesAndRejectsBadSettings) {
  const Scene scene;
  const VolumeFile file = scene.file();
  const Eigen::Isometry3d pose = camera_at({1.2, 0.6, -0.5}, {1.2, 1.4, 1.4});
  const std::span<const Eigen::Isometry3d> views(&pose, 1);
  const kfusion::RenderSettings s = kfusion::resolve({}, file, views);
  // The far plane reaches the volume's farthest corner; the depth range spans the surface band.
  double far = 0;
  for (int i = 0; i < 8; ++i) {
    far = std::max(far, (pose.inverse() * kfusion::volume_box(file.volume).corner(i)).z());
  }
  EXPECT_GE(s.far_m, far);
  EXPECT_LT(s.far_m, far + 0.1);
  EXPECT_FLOAT_EQ(s.near_m, kfusion::kNearPlaneM);
  EXPECT_GE(s.depth_near_m, s.near_m);
  EXPECT_GT(s.depth_far_m, s.depth_near_m);
  EXPECT_LE(s.depth_far_m, s.far_m);
  // Every analytic depth in view falls inside the depth range.
  const CameraK k = s.camera;
  for (int y = 0; y < 480; y += 7) {
    for (int x = 0; x < 640; x += 7) {
      const Scene::Hit hit = scene.intersect(
          pose.translation(),
          pose.linear() * Eigen::Vector3d((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1), s.near_m);
      if (hit.object != Scene::kNone) {
        EXPECT_GE(hit.t, s.depth_near_m - 1e-6);
        EXPECT_LE(hit.t, s.depth_far_m + 1e-6);
      }
    }
  }
  // The light: off the camera (up and to the left) by default; SLAMBench's when fixed.
  ASSERT_TRUE(s.light_m);
  EXPECT_LT(s.light_m->x, -0.1f);
  EXPECT_LT(s.light_m->y, -0.1f);
  kfusion::RenderSettings fixed;
  fixed.light = kfusion::Light::Fixed;
  EXPECT_EQ(*kfusion::resolve(fixed, file, views).light_m, kfusion::kLightM);
  // Given planes and ranges are kept.
  kfusion::RenderSettings given;
  given.far_m = 9.0f;
  given.depth_near_m = 1.0f;
  given.depth_far_m = 2.0f;
  const kfusion::RenderSettings kept = kfusion::resolve(given, file, views);
  EXPECT_EQ(kept.far_m, 9.0f);
  EXPECT_EQ(kept.depth_near_m, 1.0f);
  EXPECT_EQ(kept.depth_far_m, 2.0f);

  const auto rejects = [&](auto edit) {
    kfusion::RenderSettings bad;
    edit(bad);
    EXPECT_THROW(kfusion::resolve(bad, file, views), Error);
  };
  rejects([](kfusion::RenderSettings& b) { b.size = {0, 480}; });
  rejects([](kfusion::RenderSettings& b) { b.size = {640, 9000}; });
  rejects([](kfusion::RenderSettings& b) { b.camera.fx = 0; });
  rejects([](kfusion::RenderSettings& b) { b.camera.cy = NAN; });
  rejects([](kfusion::RenderSettings& b) { b.near_m = -1; });
  rejects([](kfusion::RenderSettings& b) { b.far_m = 0.2f; });
  rejects([](kfusion::RenderSettings& b) {
    b.depth_near_m = 2;
    b.depth_far_m = 1;
  });
  Eigen::Isometry3d nan_pose = pose;
  nan_pose.translation().x() = NAN;
  EXPECT_THROW(kfusion::resolve({}, file, std::span<const Eigen::Isometry3d>(&nan_pose, 1)), Error);
}

// ---- a folder --------------------------------------------------------------------------------

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(KfusionRender, RenderViewsWritesEveryViewOrNothing) {
  const Scene scene;
  const VolumeFile file = scene.file();
  test::TempDir tmp;
  kfusion::RenderJob job;
  job.poses = kfusion::orbit_poses(file.volume, {3, 3.0, 20.0});
  job.timestamps = {10.0, 11.5, 12.0};
  job.settings.size = {64, 48};
  job.settings.camera = kfusion::icl_nuim_camera(64, 48);
  job.turntable = true;
  job.depth16 = true;
  job.quiet = true;
  const kfusion::RenderJobSummary s =
      kfusion::render_views(test::context(), file, job, tmp / "out");
  EXPECT_EQ(s.views, 3u);
  EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"out"});
  EXPECT_EQ(entries(tmp / "out"),
            (std::vector<std::string>{"depth16_0000.png", "depth16_0001.png", "depth16_0002.png",
                                      "depth_0000.png", "depth_0001.png", "depth_0002.png",
                                      "normals_0000.png", "normals_0001.png", "normals_0002.png",
                                      "poses.txt", "render.json", "shaded_0000.png",
                                      "shaded_0001.png", "shaded_0002.png", "turntable"}));
  EXPECT_EQ(entries(tmp / "out" / "turntable"),
            (std::vector<std::string>{"frame_0000.png", "frame_0001.png", "frame_0002.png"}));

  // The images decode at the size asked, and the 16-bit depth is 5000 per metre of the depth the
  // renderer returns for the same view.
  kfusion::VolumeRenderer renderer(test::context(), file, s.settings);
  const kfusion::RenderedView view = renderer.render(job.poses[1]);
  const cv::Mat shaded = cv::imread((tmp / "out" / "shaded_0001.png").string(), cv::IMREAD_COLOR);
  ASSERT_EQ(shaded.cols, 64);
  ASSERT_EQ(shaded.rows, 48);
  EXPECT_EQ(cv::norm(shaded, view.shaded, cv::NORM_INF), 0.0);
  const cv::Mat depth16 =
      cv::imread((tmp / "out" / "depth16_0001.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth16.type(), CV_16UC1);
  std::size_t surface = 0;
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      const float d = view.depth_m.at<float>(y, x);
      surface += d > 0;
      EXPECT_NEAR(depth16.at<std::uint16_t>(y, x), d * 5000.0, 0.5 + 1e-3);
    }
  }
  EXPECT_GT(surface, 500u);
  const cv::Mat turntable =
      cv::imread((tmp / "out" / "turntable" / "frame_0002.png").string(), cv::IMREAD_COLOR);
  EXPECT_EQ(turntable.cols, 3 * 64);
  EXPECT_EQ(turntable.rows, 48);

  // poses.txt: the views, TUM format, with the timestamps given.
  std::ifstream in(tmp / "out" / "poses.txt");
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') {
      continue;
    }
    std::istringstream fields(line);
    std::vector<double> row;
    for (double v; fields >> v;) {
      row.push_back(v);
    }
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_EQ(rows[i].size(), 8u);
    EXPECT_DOUBLE_EQ(rows[i][0], job.timestamps[i]);
    const Eigen::Quaterniond q(rows[i][7], rows[i][4], rows[i][5], rows[i][6]);
    EXPECT_LT((q.toRotationMatrix() - job.poses[i].linear()).norm(), 1e-7);
    EXPECT_LT(
        (Eigen::Vector3d(rows[i][1], rows[i][2], rows[i][3]) - job.poses[i].translation()).norm(),
        1e-7);
  }

  // A bad job writes nothing, not even a staging folder; an earlier result stays.
  kfusion::RenderJob bad = job;
  bad.settings.camera.fx = -1;
  EXPECT_THROW(kfusion::render_views(test::context(), file, bad, tmp / "out"), Error);
  EXPECT_THROW(kfusion::render_views(test::context(), file, bad, tmp / "other"), Error);
  bad = job;
  bad.poses.clear();
  bad.timestamps.clear();
  EXPECT_THROW(kfusion::render_views(test::context(), file, bad, tmp / "other"), Error);
  std::ofstream(tmp / "file") << "x";
  EXPECT_THROW(kfusion::render_views(test::context(), file, job, tmp / "file" / "out"), Error);
  EXPECT_EQ(entries(tmp.path()), (std::vector<std::string>{"file", "out"}));
  EXPECT_EQ(entries(tmp / "out").size(), 15u);
}

}  // namespace
}  // namespace vkslam
