#include "cli/render_options.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "cli/number_list.hpp"
#include "pipelines/kfusion/volume_file.hpp"
#include "pipelines/kfusion/volume_renderer.hpp"
#include "slam/eval/trajectory.hpp"
#include "util/error.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

kfusion::RenderSettings settings_from(const RenderOptions& o) {
  kfusion::RenderSettings s;
  s.size = {o.width, o.height};
  const kfusion::CameraK icl = kfusion::icl_nuim_camera(o.width, o.height);
  s.camera = {static_cast<float>(o.fx.value_or(icl.fx)), static_cast<float>(o.fy.value_or(icl.fy)),
              static_cast<float>(o.cx.value_or(icl.cx)), static_cast<float>(o.cy.value_or(icl.cy))};
  s.near_m = o.near_m;
  s.far_m = o.far_m;
  if (!o.depth_range.empty()) {
    const auto range = parse_number_list(o.depth_range, 2, "--depth-range");
    s.depth_near_m = static_cast<float>(range[0]);
    s.depth_far_m = static_cast<float>(range[1]);
    if (!(s.depth_far_m > s.depth_near_m) || s.depth_near_m < 0) {
      throw Error("--depth-range " + o.depth_range + ": expected near,far with 0 <= near < far");
    }
  }
  s.observed_only = !o.keep_unobserved;
  s.light = o.light == "fixed" ? kfusion::Light::Fixed : kfusion::Light::Camera;
  if (!o.light_position.empty()) {
    const auto p = parse_number_list(o.light_position, 3, "--light-position");
    s.light_m = {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
  }
  return s;
}

}  // namespace

void RenderOptions::add_to(CLI::App& app) {
  app.add_option("--volume", volume, "The TSDF volume (volume.tsdf, as vkslam kfusion writes)")
      ->required();
  app.add_option("--out", out, "Output folder of PNGs (replaced only when complete)");
  auto* poses_option =
      app.add_option("--poses", poses,
                     "TUM trajectory of the views: world_from_camera in the volume's frame, as "
                     "vkslam kfusion's trajectory.txt");
  auto* orbit_option = app.add_option("--orbit", orbit, "N views on a circle around the volume")
                           ->check(CLI::Range(1u, 100000u));
  poses_option->excludes(orbit_option);
  orbit_option->excludes(poses_option);
  app.add_option("--radius", radius_m, "Orbit radius in metres (default: fit the surface)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--elevation", elevation_deg, "Orbit elevation in degrees above the x-z plane")
      ->check(CLI::Range(-89.0, 89.0))
      ->capture_default_str();
  app.add_option("--up", up,
                 "x,y,z: the orbit's up direction in the volume's frame (default 0,-1,0: up for "
                 "a level first camera)");
  app.add_option("--every", every, "Render every K-th view")
      ->check(CLI::Range(1u, 1000000u))
      ->capture_default_str();
  app.add_option("--width", width, "Image width in pixels")
      ->check(CLI::Range(1u, 8192u))
      ->capture_default_str();
  app.add_option("--height", height, "Image height in pixels")
      ->check(CLI::Range(1u, 8192u))
      ->capture_default_str();
  app.add_option("--fx", fx, "Focal length x in pixels (default: ICL-NUIM's 481.2, scaled)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--fy", fy, "Focal length y in pixels (default: ICL-NUIM's 480, scaled)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--cx", cx, "Principal point x (default: ICL-NUIM's 319.5, scaled)")
      ->check(CLI::Range(-1e5, 1e5));
  app.add_option("--cy", cy, "Principal point y (default: ICL-NUIM's 239.5, scaled)")
      ->check(CLI::Range(-1e5, 1e5));
  app.add_option("--near", near_m, "Rays start this far along the camera's z, metres")
      ->check(CLI::Range(0.0f, 1000.0f))
      ->capture_default_str();
  app.add_option("--far", far_m, "Rays end here, metres (default: the farthest volume corner)")
      ->check(CLI::Range(0.0f, 10000.0f));
  app.add_option("--depth-range", depth_range,
                 "near,far of the depth colours in metres (default: the surface's range)");
  app.add_option("--light", light,
                 "camera: a light moving with the camera; fixed: a light fixed in the volume")
      ->check(CLI::IsMember({"camera", "fixed"}))
      ->capture_default_str();
  app.add_option("--light-position", light_position,
                 "x,y,z of the light, metres: in the camera's frame (--light camera; default up "
                 "and left by half the middle depth) or the volume's (--light fixed; default "
                 "SLAMBench's 1,1,-1)");
  app.add_flag("--keep-unobserved", keep_unobserved,
               "Keep the surfaces SLAMBench's raycast finds where never-observed space meets the "
               "band behind an observed surface (kfusion's renders show them; default: blank)");
  app.add_flag("--turntable", turntable,
               "Also turntable/frame_NNNN.png: shaded, normals and depth side by side");
  app.add_flag("--depth16", depth16, "Also depth16_NNNN.png: 16-bit depth, 5000 per metre (TUM)");
  app.add_flag("--quiet", quiet, "No progress on stderr");
  app.add_flag("--json", json, "Print the summary as JSON");
  app.add_option("--bench", bench,
                 "Render the first view N times after a warm-up; print median_ms (no output)")
      ->check(CLI::Range(1u, 100000u));
}

int RenderOptions::run() const {
  if (poses.empty() && orbit == 0) {
    throw Error("give the views: --poses traj.txt or --orbit N");
  }
  if (out.empty() && bench == 0) {
    throw Error("--out is required (unless --bench)");
  }
  kfusion::RenderSettings settings = settings_from(*this);
  const kfusion::VolumeFile file = kfusion::read_volume_file(volume);
  try {  // a volume the kernels cannot take (resolution), named by its file
    (void)kfusion::raycast_desc(file.volume, settings.size.width, settings.size.height);
  } catch (const Error& e) {
    throw Error(volume + ": " + e.what());
  }

  kfusion::RenderJob job;
  if (!poses.empty()) {
    const std::vector<slam::StampedPose> trajectory = slam::read_tum_trajectory(poses);
    for (std::size_t i = 0; i < trajectory.size(); i += every) {
      job.poses.push_back(trajectory[i].T_world_camera);
      job.timestamps.push_back(trajectory[i].timestamp);
    }
    if (job.poses.empty()) {
      throw Error(poses + ": no poses");
    }
  } else {
    kfusion::Orbit o;
    o.views = orbit;
    o.elevation_deg = elevation_deg;
    if (!up.empty()) {
      const auto u = parse_number_list(up, 3, "--up");
      o.up = Eigen::Vector3d(u[0], u[1], u[2]);
      if (!(o.up.norm() > 0)) {
        throw Error("--up " + up + ": expected a direction, not 0,0,0");
      }
    }
    o.radius_m = radius_m > 0 ? radius_m
                              : kfusion::orbit_fit_radius(file.volume, kfusion::surface_box(file),
                                                          settings.camera, settings.size, o);
    const std::vector<Eigen::Isometry3d> all = kfusion::orbit_poses(file.volume, o);
    for (std::size_t i = 0; i < all.size(); i += every) {
      job.poses.push_back(all[i]);
      job.timestamps.push_back(static_cast<double>(i));
    }
  }
  // Every setting is checked before the device is opened: a bad one fails fast, writing nothing.
  job.settings = kfusion::resolve(settings, file, job.poses);
  job.turntable = turntable;
  job.depth16 = depth16;
  job.quiet = quiet || json;

  vk::Context context;
  if (bench > 0) {
    const kfusion::RenderSettings& resolved = job.settings;
    kfusion::VolumeRenderer renderer(context, file, resolved);
    renderer.render(job.poses.front());  // warm-up
    std::vector<double> wall_ms, gpu_ms;
    for (std::uint32_t i = 0; i < bench; ++i) {
      const auto start = std::chrono::steady_clock::now();
      renderer.render(job.poses.front());
      wall_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
      gpu_ms.push_back(renderer.last_render_ms());
    }
    std::printf("device=%s\n", context.info().name.c_str());
    std::printf("size=%ux%u\n", resolved.size.width, resolved.size.height);
    std::printf("median_gpu_ms=%.3f\n", util::median(gpu_ms));
    std::printf("median_ms=%.3f\n", util::median(wall_ms));
    return 0;
  }

  const kfusion::RenderJobSummary s = kfusion::render_views(context, file, job, out);
  if (json) {
    const nlohmann::json j = {{"out", out},
                              {"views", s.views},
                              {"width", s.settings.size.width},
                              {"height", s.settings.size.height},
                              {"far_m", s.settings.far_m},
                              {"depth_range_m", {s.settings.depth_near_m, s.settings.depth_far_m}},
                              {"wall_s", s.wall_s},
                              {"median_view_gpu_ms", s.median_view_gpu_ms},
                              {"device", s.device}};
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("rendered %zu views (%ux%u) of %s in %.1f s, median GPU %.1f ms a view on %s\n",
              s.views, s.settings.size.width, s.settings.size.height, volume.c_str(), s.wall_s,
              s.median_view_gpu_ms, s.device.c_str());
  std::printf("wrote %s/{shaded,normals,depth}_NNNN.png%s%s, poses.txt, render.json\n", out.c_str(),
              depth16 ? ", depth16_NNNN.png" : "", turntable ? ", turntable/" : "");
  return 0;
}

}  // namespace vkslam::cli
