#include "pipelines/kfusion/volume_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "pipelines/kfusion/rgba_image.hpp"
#include "pipelines/kfusion/volume_reference.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/progress.hpp"

namespace vkslam::kfusion {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kPixelLocalX = 64;
constexpr double kIclWidth = 640.0, kIclHeight = 480.0;
constexpr double kDepth16PerMetre = 5000.0;  // TUM RGB-D's depth scale

std::string number(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

bool finite(const Eigen::Isometry3d& pose) {
  return pose.matrix().allFinite();
}

glm::dmat4 to_glm(const Eigen::Isometry3d& pose) {
  glm::dmat4 g(1.0);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      g[c][r] = pose.matrix()(r, c);
    }
  }
  return g;
}

// Camera z of every corner of `box` over every view: [min, max].
std::pair<double, double> depth_span(const Box& box, std::span<const Eigen::Isometry3d> views) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Isometry3d& view : views) {
    const Eigen::Isometry3d camera_from_world = view.inverse();
    for (int i = 0; i < 8; ++i) {
      const double z = (camera_from_world * box.corner(i)).z();
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  return {lo, hi};
}

std::vector<std::uint8_t> png(const cv::Mat& image, const std::string& what) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes)) {
    throw Error(what + ": PNG encoding failed");
  }
  return bytes;
}

std::string view_name(const char* prefix, std::size_t view) {
  char name[64];
  std::snprintf(name, sizeof(name), "%s_%04zu.png", prefix, view);
  return name;
}

cv::Mat captioned(const cv::Mat& image, const std::string& caption) {
  cv::Mat out = image.clone();
  const double scale = std::max(0.35, image.cols / 640.0 * 0.6);
  const int thickness = std::max(1, static_cast<int>(std::lround(scale * 1.5)));
  const cv::Point at(6, 6 + static_cast<int>(std::lround(20 * scale)));
  cv::putText(out, caption, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), thickness + 2,
              cv::LINE_AA);
  cv::putText(out, caption, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255),
              thickness, cv::LINE_AA);
  return out;
}

void check_pixels(std::uint32_t width, std::uint32_t height, const char* kernel) {
  if (width == 0 || height == 0 || width > 8192 || height > 8192) {
    throw Error(std::string(kernel) + ": image size " + std::to_string(width) + "x" +
                std::to_string(height) + " is out of range (1..8192)");
  }
}

std::string tum_line(double timestamp, const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.rotation());
  const Eigen::Vector3d t = pose.translation();
  char line[256];
  std::snprintf(line, sizeof(line), "%.6f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", timestamp, t.x(),
                t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  return line;
}

}  // namespace

// ---- vertex_depth ----------------------------------------------------------------------------

vk::KernelDesc vertex_depth_desc(const VolumeDesc& volume, std::uint32_t width,
                                 std::uint32_t height, bool observed_only) {
  check_pixels(width, height, "kfusion/vertex_depth");
  if (volume.resolution < 1 || volume.resolution > 2048 || !(volume.size_m > 0)) {
    throw Error("kfusion/vertex_depth: volume of " + std::to_string(volume.resolution) +
                "^3 voxels over " + number(volume.size_m) + " m is out of range");
  }
  vk::KernelDesc desc;
  desc.shader = "kfusion/vertex_depth";
  desc.storage_buffers = 4;
  desc.workgroup_invocations = kPixelLocalX;
  desc.spec.set(0, volume.resolution)
      .set(1, volume.size_m)
      .set(2, width)
      .set(3, height)
      .set(4, observed_only ? 1u : 0u);
  return desc;
}

std::vector<float> vertex_depth_reference(std::span<const glm::vec4> vertex,
                                          const glm::dmat4& camera_from_world,
                                          std::span<const std::uint32_t> voxels,
                                          const VolumeDesc& volume, bool observed_only) {
  const std::int64_t r = volume.resolution;
  if (voxels.size() != static_cast<std::size_t>(r * r * r)) {
    throw Error("vertex_depth reference: " + std::to_string(voxels.size()) + " voxels for a " +
                std::to_string(r) + "^3 volume");
  }
  const auto observed = [&](const glm::dvec3& p) {
    const glm::dvec3 scaled = p * (static_cast<double>(r) / volume.size_m) - 0.5;
    const glm::ivec3 base(glm::floor(scaled));
    for (int dz = 0; dz < 2; ++dz) {
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          const glm::ivec3 v = glm::clamp(base + glm::ivec3(dx, dy, dz), glm::ivec3(0),
                                          glm::ivec3(static_cast<int>(r) - 1));
          if ((voxels[v.x + (v.y + v.z * r) * r] >> 16) == 0) {
            return false;
          }
        }
      }
    }
    return true;
  };
  std::vector<float> depth(vertex.size());
  for (std::size_t i = 0; i < vertex.size(); ++i) {
    const glm::dvec3 v(vertex[i]);
    depth[i] = v == glm::dvec3(0.0) || (observed_only && !observed(v))
                   ? 0.0f
                   : static_cast<float>((camera_from_world * glm::dvec4(v, 1.0)).z);
  }
  return depth;
}

// ---- mask_rgba -------------------------------------------------------------------------------

vk::KernelDesc mask_rgba_desc(std::uint32_t width, std::uint32_t height) {
  check_pixels(width, height, "kfusion/mask_rgba");
  vk::KernelDesc desc;
  desc.shader = "kfusion/mask_rgba";
  desc.storage_buffers = 2;
  desc.workgroup_invocations = kPixelLocalX;
  desc.spec.set(0, width).set(1, height);
  return desc;
}

void mask_rgba_reference(std::span<const float> depth_m, std::span<std::uint32_t> rgba) {
  if (depth_m.size() != rgba.size()) {
    throw Error("mask_rgba reference: " + std::to_string(depth_m.size()) + " depths for " +
                std::to_string(rgba.size()) + " pixels");
  }
  for (std::size_t i = 0; i < rgba.size(); ++i) {
    if (!(depth_m[i] > 0.0f)) {
      rgba[i] = pack_rgba(0, 0, 0);
    }
  }
}

// ---- cameras and views -----------------------------------------------------------------------

CameraK icl_nuim_camera(std::uint32_t width, std::uint32_t height) {
  const double sx = width / kIclWidth, sy = height / kIclHeight;
  return {static_cast<float>(481.2 * sx), static_cast<float>(480.0 * sy),
          static_cast<float>(319.5 * sx), static_cast<float>(239.5 * sy)};
}

Box volume_box(const VolumeDesc& volume) {
  return {Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(volume.size_m)};
}

std::optional<Box> surface_box(const VolumeFile& file) {
  const std::uint32_t r = file.volume.resolution;
  if (file.voxels.size() != std::size_t{r} * r * r) {
    throw Error("volume: " + std::to_string(file.voxels.size()) + " voxels for a " +
                std::to_string(r) + "^3 volume");
  }
  int lo[3] = {static_cast<int>(r), static_cast<int>(r), static_cast<int>(r)};
  int hi[3] = {-1, -1, -1};
  std::size_t i = 0;
  for (std::uint32_t z = 0; z < r; ++z) {
    for (std::uint32_t y = 0; y < r; ++y) {
      for (std::uint32_t x = 0; x < r; ++x, ++i) {
        const std::uint32_t v = file.voxels[i];
        const auto units = static_cast<std::int16_t>(v & 0xFFFFu);
        if ((v >> 16) == 0 || units >= 32766 || units <= -32766) {
          continue;
        }
        const int p[3] = {static_cast<int>(x), static_cast<int>(y), static_cast<int>(z)};
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], p[a]);
          hi[a] = std::max(hi[a], p[a]);
        }
      }
    }
  }
  if (hi[0] < 0) {
    return std::nullopt;
  }
  // Voxel i's centre is (i + 0.5) * voxel; its trilinear cell reaches the neighbouring centres.
  const double voxel = file.volume.voxel_m();
  Box box;
  for (int a = 0; a < 3; ++a) {
    box.min[a] = std::max(0.0, (lo[a] - 0.5) * voxel);
    box.max[a] = std::min(static_cast<double>(file.volume.size_m), (hi[a] + 1.5) * voxel);
  }
  return box;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = target - eye;
  if (!(forward.norm() > 1e-9)) {
    throw Error("look_at: the camera stands on its target");
  }
  if (!(up.norm() > 1e-9) || !up.allFinite()) {
    throw Error("look_at: the up direction is not a direction");
  }
  const Eigen::Vector3d z = forward.normalized();
  // The image's y axis points down: x = down x z, y = z x x.
  const Eigen::Vector3d x_raw = (-up.normalized()).cross(z);
  if (!(x_raw.norm() > 1e-6)) {
    throw Error("look_at: the camera looks along the up direction");
  }
  const Eigen::Vector3d x = x_raw.normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

std::vector<Eigen::Isometry3d> orbit_poses(const VolumeDesc& volume, const Orbit& orbit) {
  if (orbit.views == 0 || orbit.views > 100000) {
    throw Error("orbit: views must be 1..100000, not " + std::to_string(orbit.views));
  }
  if (!(orbit.radius_m > 0) || !std::isfinite(orbit.radius_m)) {
    throw Error("orbit: radius must be positive, not " + number(orbit.radius_m) + " m");
  }
  if (!(std::abs(orbit.elevation_deg) <= 89.0)) {
    throw Error("orbit: elevation must lie within -89..89 degrees, not " +
                number(orbit.elevation_deg));
  }
  if (!(orbit.up.norm() > 1e-9) || !orbit.up.allFinite()) {
    throw Error("orbit: the up direction is not a direction");
  }
  // An orthonormal frame (right, up, back) for the circle. For the default up (-y) it is
  // (+x, -y, -z): view 0 on the -z side, azimuth towards +x.
  const Eigen::Vector3d up = orbit.up.normalized();
  const Eigen::Vector3d reference =
      std::abs(up.z()) < 0.9 ? Eigen::Vector3d(0, 0, -1) : Eigen::Vector3d(1, 0, 0);
  const Eigen::Vector3d back = (reference - reference.dot(up) * up).normalized();
  const Eigen::Vector3d right = up.cross(back);
  const Eigen::Vector3d centre = volume_box(volume).centre();
  const double elevation = orbit.elevation_deg * std::numbers::pi / 180.0;
  std::vector<Eigen::Isometry3d> poses;
  for (std::uint32_t i = 0; i < orbit.views; ++i) {
    const double azimuth = 2.0 * std::numbers::pi * i / orbit.views;
    const Eigen::Vector3d offset =
        std::cos(elevation) * (std::sin(azimuth) * right + std::cos(azimuth) * back) +
        std::sin(elevation) * up;
    poses.push_back(look_at(centre + orbit.radius_m * offset, centre, up));
  }
  return poses;
}

double orbit_fit_radius(const VolumeDesc& volume, const std::optional<Box>& box, const CameraK& k,
                        ImageSize size, const Orbit& orbit) {
  const Box b = box ? *box : volume_box(volume);
  const Eigen::Vector3d centre = volume_box(volume).centre();
  double bound = 0;
  for (int i = 0; i < 8; ++i) {
    bound = std::max(bound, (b.corner(i) - centre).norm());
  }
  const double margin_x = 0.05 * size.width, margin_y = 0.05 * size.height;
  const auto fits = [&](double radius) {
    Orbit o = orbit;
    o.radius_m = radius;
    for (const Eigen::Isometry3d& pose : orbit_poses(volume, o)) {
      const Eigen::Isometry3d camera_from_world = pose.inverse();
      for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d p = camera_from_world * b.corner(i);
        if (!(p.z() > kNearPlaneM)) {
          return false;
        }
        const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
        if (u < margin_x - 0.5 || u > size.width - 0.5 - margin_x || v < margin_y - 0.5 ||
            v > size.height - 0.5 - margin_y) {
          return false;
        }
      }
    }
    return true;
  };
  // Far enough, every corner lies near the optical axis; a principal point outside the middle of
  // the image may never fit: then the farthest tried.
  double lo = bound + kNearPlaneM, hi = std::max(lo, 1.0);
  for (int i = 0; i < 40 && !fits(hi); ++i) {
    hi *= 2;
  }
  if (fits(lo)) {
    return lo;
  }
  while (hi - lo > 0.005 * hi) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? hi : lo) = mid;
  }
  return hi;
}

// ---- the renderer ----------------------------------------------------------------------------

RenderSettings resolve(RenderSettings s, const VolumeFile& volume,
                       std::span<const Eigen::Isometry3d> views) {
  if (s.size.width == 0 || s.size.height == 0 || s.size.width > 8192 || s.size.height > 8192) {
    throw Error("image size " + std::to_string(s.size.width) + "x" + std::to_string(s.size.height) +
                " is out of range (1..8192 a side)");
  }
  const CameraK& k = s.camera;
  if (!(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.fx) || !std::isfinite(k.fy) ||
      !std::isfinite(k.cx) || !std::isfinite(k.cy)) {
    throw Error("camera fx " + number(k.fx) + " fy " + number(k.fy) + " cx " + number(k.cx) +
                " cy " + number(k.cy) + ": fx and fy must be positive, all finite");
  }
  if (!(s.near_m >= 0) || !std::isfinite(s.near_m)) {
    throw Error("near plane " + number(s.near_m) + " m must be a number >= 0");
  }
  if (s.light_m && (!std::isfinite(s.light_m->x) || !std::isfinite(s.light_m->y) ||
                    !std::isfinite(s.light_m->z))) {
    throw Error("light position must be finite");
  }
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (!finite(views[i])) {
      throw Error("view " + std::to_string(i) + ": the pose is not finite");
    }
  }
  if (s.far_m == 0) {
    const double far = views.empty() ? 0.0 : depth_span(volume_box(volume.volume), views).second;
    s.far_m = static_cast<float>(std::max<double>(far, s.near_m) + volume.volume.voxel_m());
  }
  if (!(s.far_m > s.near_m) || !std::isfinite(s.far_m)) {
    throw Error("far plane " + number(s.far_m) + " m must lie beyond the near plane " +
                number(s.near_m) + " m");
  }
  if (s.depth_near_m == 0 && s.depth_far_m == 0) {
    const Box box = surface_box(volume).value_or(volume_box(volume.volume));
    const auto [lo, hi] =
        views.empty() ? std::pair<double, double>{s.near_m, s.far_m} : depth_span(box, views);
    s.depth_near_m = static_cast<float>(std::max<double>(lo, s.near_m));
    s.depth_far_m = static_cast<float>(std::min<double>(hi, s.far_m));
    if (!(s.depth_far_m > s.depth_near_m)) {  // the surface lies behind every camera
      s.depth_near_m = s.near_m;
      s.depth_far_m = s.far_m;
    }
  }
  if (!(s.depth_near_m >= 0) || !(s.depth_far_m > s.depth_near_m) ||
      !std::isfinite(s.depth_far_m)) {
    throw Error("depth range " + number(s.depth_near_m) + ".." + number(s.depth_far_m) +
                " m must be two increasing numbers >= 0");
  }
  if (!s.light_m) {
    s.light_m = s.light == Light::Fixed
                    ? kLightM
                    : kCameraLightPerDepth * (0.5f * (s.depth_near_m + s.depth_far_m));
  }
  return s;
}

struct VolumeRenderer::Impl {
  Impl(vk::Context& context, const VolumeFile& file, const RenderSettings& s)
      : context(context),
        volume_desc(file.volume),
        ray((check(file, s), make_ray(file, s))),
        volume(context, "render volume", file.voxels.size() * 4, vk::Tier::Dram),
        bricks(context, "render bricks", std::size_t{brick_count(file.volume)} * 4, vk::Tier::Dram),
        view(context, "render view", sizeof(ViewParams), vk::Tier::Host),
        vertex(context, "render vertex", s.size.pixels() * 16, vk::Tier::Dram),
        normal(context, "render normal", s.size.pixels() * 16, vk::Tier::Dram),
        depth_m(context, "render depth_m", s.size.pixels() * 4, vk::Tier::Dram),
        depth_rgba(context, "render depth rgba", s.size.pixels() * 4, vk::Tier::Dram),
        normals_rgba(context, "render normals rgba", s.size.pixels() * 4, vk::Tier::Dram),
        shaded_rgba(context, "render shaded rgba", s.size.pixels() * 4, vk::Tier::Dram),
        raycast_kernel(context, raycast_desc(file.volume, s.size.width, s.size.height)),
        vertex_depth_kernel(
            context, vertex_depth_desc(file.volume, s.size.width, s.size.height, s.observed_only)),
        mask_kernel(context, mask_rgba_desc(s.size.width, s.size.height)),
        render_depth_kernel(context, render_depth_desc(s.size.width, s.size.height)),
        normals_kernel(context, render_volume_desc(file.volume, s.size.width, s.size.height,
                                                   Shading::Normals)),
        lambert_kernel(context, render_volume_desc(file.volume, s.size.width, s.size.height,
                                                   Shading::Lambert)),
        geometry(context, "volume render geometry") {
    volume.upload(std::span<const std::uint32_t>(file.voxels));
    const std::vector<std::int32_t> map = brick_map_reference(file.voxels, file.volume);
    bricks.upload(std::span<const std::int32_t>(map));

    const std::uint32_t w = s.size.width, h = s.size.height;
    geometry.dispatch("kfusion/raycast", raycast_kernel, ray_groups(w, h))
        .read(0, volume)
        .read(1, bricks)
        .read(2, view)
        .write(3, vertex)
        .write(4, normal)
        .push(ray);
    geometry.dispatch("kfusion/vertex_depth", vertex_depth_kernel, pixel_groups(w, h))
        .read(0, volume)
        .read(1, vertex)
        .read(2, view)
        .write(3, depth_m);
    geometry.dispatch("kfusion/render_depth", render_depth_kernel, pixel_groups(w, h))
        .read(0, depth_m)
        .write(1, depth_rgba)
        .push(RenderDepthPush{s.depth_near_m, s.depth_far_m});
    geometry.dispatch("kfusion/render_volume normals", normals_kernel, ray_groups(w, h))
        .read(0, volume)
        .read(1, bricks)
        .read(2, view)
        .write(3, normals_rgba)
        .push(shade_push(glm::vec3(0)));
    geometry.dispatch("kfusion/mask_rgba normals", mask_kernel, pixel_groups(w, h))
        .read(0, depth_m)
        .read_write(1, normals_rgba);
    geometry.record();
  }

  static void check(const VolumeFile& file, const RenderSettings& s) {
    const std::uint64_t r = file.volume.resolution;
    if (file.voxels.size() != r * r * r) {
      throw Error("volume: " + std::to_string(file.voxels.size()) + " voxels for a " +
                  std::to_string(r) + "^3 volume");
    }
    if (!(s.far_m > s.near_m) || !(s.depth_far_m > s.depth_near_m) || !s.light_m) {
      throw Error("volume renderer: settings are not resolved (far plane, depth range, light)");
    }
  }

  static RaycastPush make_ray(const VolumeFile& file, const RenderSettings& s) {
    RaycastPush push = raycast_push(file.volume, s.camera, file.mu_m);
    push.near_m = s.near_m;
    push.far_m = s.far_m;
    return push;
  }

  RenderVolumePush shade_push(const glm::vec3& light_world) const {
    RenderVolumePush push;
    push.ray = ray;
    push.light_m = glm::vec4(light_world, 0.0f);
    return push;
  }

  // The Lambert graph, recorded again whenever its light moves.
  void prepare_shading(const glm::vec3& light_world, ImageSize size) {
    if (shading && shading_light == light_world) {
      return;
    }
    shading.reset();
    shading = std::make_unique<vk::Graph>(context, "volume render shading");
    shading
        ->dispatch("kfusion/render_volume lambert", lambert_kernel,
                   ray_groups(size.width, size.height))
        .read(0, volume)
        .read(1, bricks)
        .read(2, view)
        .write(3, shaded_rgba)
        .push(shade_push(light_world));
    shading
        ->dispatch("kfusion/mask_rgba shaded", mask_kernel, pixel_groups(size.width, size.height))
        .read(0, depth_m)
        .read_write(1, shaded_rgba);
    shading->record();
    shading_light = light_world;
  }

  vk::Context& context;
  VolumeDesc volume_desc;
  RaycastPush ray;
  vk::Buffer volume, bricks, view, vertex, normal, depth_m, depth_rgba, normals_rgba, shaded_rgba;
  vk::Kernel raycast_kernel, vertex_depth_kernel, mask_kernel, render_depth_kernel, normals_kernel,
      lambert_kernel;
  vk::Graph geometry;
  std::unique_ptr<vk::Graph> shading;
  glm::vec3 shading_light{0.0f};
};

VolumeRenderer::VolumeRenderer(vk::Context& context, const VolumeFile& volume,
                               const RenderSettings& settings)
    : settings_(settings), impl_(std::make_unique<Impl>(context, volume, settings)) {}

VolumeRenderer::~VolumeRenderer() = default;

RenderedView VolumeRenderer::render(const Eigen::Isometry3d& world_from_camera) {
  if (!finite(world_from_camera)) {
    throw Error("volume renderer: the pose is not finite");
  }
  Impl& s = *impl_;
  const ViewParams params = make_view_params(world_from_camera);
  s.view.upload(&params, sizeof(params));
  const glm::vec3 light =
      settings_.light == Light::Fixed
          ? *settings_.light_m
          : glm::vec3(to_glm(world_from_camera) * glm::dvec4(glm::dvec3(*settings_.light_m), 1.0));
  s.prepare_shading(light, settings_.size);
  s.geometry.run();
  s.shading->run();

  const ImageSize size = settings_.size;
  RenderedView out;
  out.shaded = rgba_to_bgr(s.shaded_rgba.download_as<std::uint32_t>(size.pixels()), size);
  out.normals = rgba_to_bgr(s.normals_rgba.download_as<std::uint32_t>(size.pixels()), size);
  out.depth = rgba_to_bgr(s.depth_rgba.download_as<std::uint32_t>(size.pixels()), size);
  out.depth_m = cv::Mat(static_cast<int>(size.height), static_cast<int>(size.width), CV_32FC1);
  s.depth_m.download(out.depth_m.ptr<float>(), size.pixels() * 4);
  return out;
}

double VolumeRenderer::last_render_ms() const {
  return impl_->geometry.last_run_ms() + (impl_->shading ? impl_->shading->last_run_ms() : 0.0);
}

std::vector<const vk::Graph*> VolumeRenderer::graphs() const {
  std::vector<const vk::Graph*> all{&impl_->geometry};
  if (impl_->shading) {
    all.push_back(impl_->shading.get());
  }
  return all;
}

// ---- a folder of renders ---------------------------------------------------------------------

RenderJobSummary render_views(vk::Context& context, const VolumeFile& volume, const RenderJob& job,
                              const fs::path& out_dir) {
  if (job.poses.empty()) {
    throw Error("no views to render");
  }
  if (job.timestamps.size() != job.poses.size()) {
    throw Error("render: " + std::to_string(job.timestamps.size()) + " timestamps for " +
                std::to_string(job.poses.size()) + " poses");
  }
  const auto start = std::chrono::steady_clock::now();
  RenderJobSummary summary;
  summary.settings = resolve(job.settings, volume, job.poses);
  VolumeRenderer renderer(context, volume, summary.settings);

  util::StagedDirectory out(out_dir);
  if (job.turntable) {
    fs::create_directories(out.path() / "turntable");
  }
  util::Progress progress("render", job.poses.size(), "views");
  progress.set_quiet(job.quiet);
  std::vector<double> gpu_ms;
  std::string poses =
      "# the rendered views: world_from_camera in the volume's frame\n"
      "# timestamp tx ty tz qx qy qz qw\n";
  for (std::size_t i = 0; i < job.poses.size(); ++i) {
    const RenderedView view = renderer.render(job.poses[i]);
    gpu_ms.push_back(renderer.last_render_ms());
    const std::string what = out_dir.string() + " view " + std::to_string(i);
    util::write_file_atomic(out.path() / view_name("shaded", i), png(view.shaded, what));
    util::write_file_atomic(out.path() / view_name("normals", i), png(view.normals, what));
    util::write_file_atomic(out.path() / view_name("depth", i), png(view.depth, what));
    if (job.depth16) {
      cv::Mat units;
      view.depth_m.convertTo(units, CV_16UC1, kDepth16PerMetre);  // rounds and saturates
      util::write_file_atomic(out.path() / view_name("depth16", i), png(units, what));
    }
    if (job.turntable) {
      cv::Mat row;
      cv::hconcat(
          std::vector<cv::Mat>{captioned(view.shaded, "shaded"), captioned(view.normals, "normals"),
                               captioned(view.depth, "depth")},
          row);
      util::write_file_atomic(out.path() / "turntable" / view_name("frame", i), png(row, what));
    }
    poses += tum_line(job.timestamps[i], job.poses[i]);
    progress.advance();
  }
  progress.finish();
  util::write_text_atomic(out.path() / "poses.txt", poses);

  std::vector<double> sorted = gpu_ms;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  summary.median_view_gpu_ms = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  summary.views = job.poses.size();
  summary.device = context.info().name;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const RenderSettings& s = summary.settings;
  const nlohmann::json j = {
      {"views", summary.views},
      {"width", s.size.width},
      {"height", s.size.height},
      {"camera",
       {{"fx", s.camera.fx}, {"fy", s.camera.fy}, {"cx", s.camera.cx}, {"cy", s.camera.cy}}},
      {"near_m", s.near_m},
      {"far_m", s.far_m},
      {"depth_range_m", {s.depth_near_m, s.depth_far_m}},
      {"light", s.light == Light::Camera ? "camera" : "fixed"},
      {"light_m", {s.light_m->x, s.light_m->y, s.light_m->z}},
      {"observed_only", s.observed_only},
      {"volume",
       {{"resolution", volume.volume.resolution},
        {"size_m", volume.volume.size_m},
        {"mu_m", volume.mu_m}}},
      {"device", summary.device},
      {"median_view_gpu_ms", summary.median_view_gpu_ms},
      {"wall_s", summary.wall_s},
      {"files",
       {{"shaded", "shaded_NNNN.png: Lambert shading, black where no surface"},
        {"normals", "normals_NNNN.png: world normal * 128 + 128 as RGB"},
        {"depth", "depth_NNNN.png: depth on SLAMBench's ramp over depth_range_m, white = none"},
        {"poses", "poses.txt: the views, TUM trajectory, volume frame"}}}};
  util::write_text_atomic(out.path() / "render.json", j.dump(2) + "\n");
  out.commit();
  return summary;
}

}  // namespace vkslam::kfusion
