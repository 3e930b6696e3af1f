#include "slam/dense/kfusion_run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "pipelines/kfusion/marching_cubes.hpp"
#include "pipelines/kfusion/ply.hpp"
#include "pipelines/kfusion/volume_renderer.hpp"
#include "slam/datasets/image_io.hpp"
#include "slam/eval/trajectory.hpp"
#include "slam/report/sections.hpp"
#include "slam/viz/trajectory_plot.hpp"
#include "slam/viz/viz.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/html_report.hpp"
#include "util/progress.hpp"
#include "util/stats.hpp"

namespace vkslam::slam {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRenderCaption =
    "The last render: input depth (0.4-4 m), the tracking result per pixel (grey: inlier, black: "
    "no input, red: outside the reference, green: no reference surface, blue: too far, yellow: "
    "normals differ) and the volume shaded from the current pose";

std::string timestamp_name(double t) {
  char name[64];
  std::snprintf(name, sizeof(name), "%.6f", t);
  return name;
}

// Person masks from every source the options name, combined (any marks the pixel), at the size
// the first source gives (a network's output size, or the depth's for the 8-bit masks); none
// when no source is set.
cv::Mat person_map(const KfusionRunOptions& options, const RgbdFrame& frame,
                   const std::string& what) {
  cv::Mat person;
  const auto combine = [&](const cv::Mat& mask, const std::string& source) {
    if (mask.type() != CV_8UC1 || mask.size() != frame.depth_m.size()) {
      throw Error(source + ": mask is not an 8-bit image of the depth's size (" +
                  std::to_string(frame.depth_m.cols) + "x" + std::to_string(frame.depth_m.rows) +
                  ")");
    }
    cv::Mat marked;
    cv::Mat(mask > 0).convertTo(marked, CV_32F, 1.0 / 255.0);
    person = person.empty() ? marked : cv::max(person, marked);
  };
  if (options.filter_dynamic_with_dataset_masks) {
    if (frame.mask.empty()) {
      throw Error(what + ": --filter-dynamic mask but the dataset has no mask for this frame");
    }
    combine(frame.mask, what);
  }
  if (options.mask_dir) {
    const fs::path mask_path = *options.mask_dir / (timestamp_name(frame.timestamp) + ".png");
    combine(read_image(mask_path, cv::IMREAD_GRAYSCALE), mask_path.string());
  }
  if (options.segment_person) {
    cv::Mat probability = options.segment_person(frame);
    if (!person.empty()) {
      cv::resize(probability, probability, person.size(), 0, 0, cv::INTER_LINEAR);
      person = cv::max(person, probability);
    } else {
      person = probability;
    }
  }
  return person;
}

// The dynamic filter at work on one frame: the person map, the expanded mask over the depth, and
// the depth KinectFusion gets.
cv::Mat filtered_montage(const cv::Mat& person, const cv::Mat& depth_m,
                         const dynfilter::FilteredDepth& filtered) {
  cv::Mat person_bgr;
  cv::Mat person_8u;
  cv::resize(person, person_8u, depth_m.size(), 0, 0, cv::INTER_LINEAR);
  person_8u.convertTo(person_8u, CV_8U, 255.0);
  cv::cvtColor(person_8u, person_bgr, cv::COLOR_GRAY2BGR);
  cv::Mat labels = filtered.expanded_mask / 255;
  const cv::Mat expanded = viz::label_overlay(viz::depth_colormap(depth_m, 4.0), labels);
  return viz::montage({person_bgr, expanded, viz::depth_colormap(filtered.depth_m, 4.0)},
                      {"person map", "expanded mask over the depth", "depth KinectFusion gets"}, 3);
}

// The input depth at compute size, as mm2meters samples it: pixel (x * ratio, y * ratio).
cv::Mat sample_at_compute_size(const cv::Mat& depth_m, std::uint32_t ratio) {
  cv::Mat out(depth_m.rows / static_cast<int>(ratio), depth_m.cols / static_cast<int>(ratio),
              CV_32FC1);
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      out.at<float>(y, x) =
          depth_m.at<float>(y * static_cast<int>(ratio), x * static_cast<int>(ratio));
    }
  }
  return out;
}

std::string csv_number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4f", v);
  return text;
}

// The final map seen from outside, as `vkslam render --orbit 12` sees it: from above the first
// camera and 30 degrees to either side of it (the side the sequence looked at), shaded; none when
// the volume holds no surface.
std::vector<std::uint8_t> render_map_from_outside(vk::Context& context,
                                                  const kfusion::VolumeFile& volume) {
  const std::optional<kfusion::Box> surface = kfusion::surface_box(volume);
  if (!surface) {
    return {};
  }
  kfusion::Orbit orbit;
  orbit.views = 12;
  orbit.elevation_deg = 35;
  kfusion::RenderSettings settings;
  settings.size = {480, 360};
  settings.camera = kfusion::icl_nuim_camera(480, 360);
  orbit.radius_m =
      kfusion::orbit_fit_radius(volume.volume, surface, settings.camera, settings.size, orbit);
  const std::vector<Eigen::Isometry3d> ring = kfusion::orbit_poses(volume.volume, orbit);
  const std::vector<Eigen::Isometry3d> views{ring[11], ring[0], ring[1]};
  kfusion::VolumeRenderer renderer(context, volume, kfusion::resolve(settings, volume, views));
  std::vector<cv::Mat> images;
  for (const Eigen::Isometry3d& view : views) {
    images.push_back(renderer.render(view).shaded);
  }
  return viz::encode_png(
      viz::montage(images, {"-30 deg", "behind the first camera", "+30 deg"}, 3));
}

}  // namespace

KfusionRunSummary run_kfusion(vk::Context& context, const Dataset& dataset,
                              const KfusionRunOptions& options, const fs::path& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t frames = options.max_frames
                                 ? std::min<std::size_t>(options.max_frames, dataset.size())
                                 : dataset.size();
  if (frames == 0) {
    throw Error(dataset.name() + ": no frames");
  }
  const RgbdFrame first = dataset.frame(0);
  kfusion::KinectFusionConfig config = options.config;
  config.input = {static_cast<std::uint32_t>(first.depth_m.cols),
                  static_cast<std::uint32_t>(first.depth_m.rows)};
  if (options.camera) {
    config.input_camera = *options.camera;
  } else if (const auto k = dataset.intrinsics()) {
    config.input_camera = {static_cast<float>(k->fx), static_cast<float>(k->fy),
                           static_cast<float>(k->cx), static_cast<float>(k->cy)};
  } else {
    throw Error(dataset.name() + ": the dataset states no camera; give --camera fx,fy,cx,cy");
  }
  if (config.input.width % config.compute_size_ratio ||
      config.input.height % config.compute_size_ratio) {
    throw Error("--compute-size-ratio " + std::to_string(config.compute_size_ratio) +
                " does not divide the " + std::to_string(config.input.width) + "x" +
                std::to_string(config.input.height) + " frames of " + dataset.name());
  }
  std::vector<StampedPose> known;
  if (options.poses) {
    known = read_tum_trajectory(*options.poses);
    if (known.empty()) {
      throw Error(options.poses->string() + ": no poses");
    }
  }

  util::StagedDirectory out(out_dir);
  fs::create_directories(out.path() / "renders");
  kfusion::KinectFusion kf(context, config);
  const std::uint32_t render_every =
      options.render_every ? options.render_every : config.rendering_rate;

  std::vector<StampedPose> estimate, truth;
  std::vector<kfusion::FrameResult> results;
  std::optional<Eigen::Isometry3d> first_known;
  util::Progress progress("kfusion", frames);
  progress.set_quiet(options.quiet);
  KfusionRunSummary summary;
  cv::Mat last_renders;
  std::optional<dynfilter::DynamicFilter> dynamic_filter;
  cv::Mat last_filtered;
  std::vector<double> filter_ms;
  for (std::size_t i = 0; i < frames; ++i) {
    RgbdFrame frame = i == 0 ? first : dataset.frame(i);
    const std::string what = dataset.name() + " frame " + std::to_string(i);
    if (frame.depth_m.size() != first.depth_m.size()) {
      throw Error(what + ": depth is " + std::to_string(frame.depth_m.cols) + "x" +
                  std::to_string(frame.depth_m.rows) + ", the first frame's was " +
                  std::to_string(first.depth_m.cols) + "x" + std::to_string(first.depth_m.rows));
    }
    if (const cv::Mat person = person_map(options, frame, what); !person.empty()) {
      const dynfilter::MapSize person_size{person.cols, person.rows};
      if (!dynamic_filter || dynamic_filter->person_size() != person_size) {
        dynamic_filter.emplace(context, person_size,
                               dynfilter::MapSize{frame.depth_m.cols, frame.depth_m.rows},
                               options.dynamic_filter);
      }
      const dynfilter::FilteredDepth filtered = dynamic_filter->apply(person, frame.depth_m);
      filter_ms.push_back(dynamic_filter->graph().last_run_ms());
      if (i % render_every == 0 || last_filtered.empty()) {
        last_filtered = filtered_montage(person, frame.depth_m, filtered);
        util::write_file_atomic(out.path() / "renders" / ("filtered_" + std::to_string(i) + ".png"),
                                viz::encode_png(last_filtered));
      }
      frame.depth_m = filtered.depth_m;
    }
    std::optional<Eigen::Isometry3d> pose;
    if (!known.empty()) {
      const auto at = pose_at_time(known, frame.timestamp, 0.02);
      if (!at) {
        throw Error(options.poses->string() + ": no pose within 0.02 s of " + what +
                    " (t = " + timestamp_name(frame.timestamp) + ")");
      }
      if (!first_known) {
        first_known = *at;
      }
      pose = kf.initial_pose() * first_known->inverse() * *at;
    }
    const kfusion::FrameResult r = kf.process(frame.depth_m, pose);
    if (r.tracked) {
      ++summary.tracked;
    } else if (i > 3) {
      ++summary.lost;
    }
    estimate.push_back({frame.timestamp, r.world_from_camera});
    if (frame.T_world_camera) {
      truth.push_back({frame.timestamp, *frame.T_world_camera});
    }
    if (r.rendered && i % render_every == 0) {
      last_renders = viz::montage({kf.render_depth(), kf.render_track(), kf.render_volume()},
                                  {"input depth", "tracking", "volume"}, 3);
      util::write_file_atomic(out.path() / "renders" / ("frame_" + std::to_string(i) + ".png"),
                              viz::encode_png(last_renders));
    }
    results.push_back(r);
    progress.advance();
  }
  progress.finish();
  summary.frames = static_cast<std::uint32_t>(frames);

  // timings.csv: a row a frame, a column a kernel (GPU timestamps, ms).
  std::vector<std::string> kernels;
  for (const auto& [kernel, ms] : results.front().kernel_ms) {
    kernels.push_back(kernel);
  }
  std::ostringstream csv;
  csv << "frame,timestamp,tracked,integrated,icp_iterations";
  for (const std::string& k : kernels) {
    csv << "," << k << "_ms";
  }
  csv << ",total_ms\n";
  std::map<std::string, std::vector<double>> per_kernel;
  std::vector<double> totals;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    csv << r.frame << "," << timestamp_name(estimate[i].timestamp) << "," << r.tracked << ","
        << r.integrated << "," << r.icp_iterations;
    for (const std::string& k : kernels) {
      const double ms = r.kernel_ms.count(k) ? r.kernel_ms.at(k) : 0.0;
      csv << "," << csv_number(ms);
      per_kernel[k].push_back(ms);
    }
    csv << "," << csv_number(r.gpu_ms) << "\n";
    totals.push_back(r.gpu_ms);
  }
  util::write_text_atomic(out.path() / "timings.csv", csv.str());
  write_tum_trajectory(out.path() / "trajectory.txt", estimate);
  {
    const kfusion::VolumeFile volume = kf.volume_file();
    kfusion::write_volume_file(out.path() / "volume.tsdf", volume);
    const kfusion::Mesh mesh = kfusion::extract_mesh(context, volume.volume, volume.voxels);
    kfusion::write_ply(out.path() / "mesh.ply", mesh);
    summary.mesh_vertices = mesh.vertices.size();
    summary.mesh_triangles = mesh.triangles.size();
    summary.map_png = render_map_from_outside(context, volume);
  }
  summary.median_frame_gpu_ms = util::median(totals);
  for (const auto& [k, v] : per_kernel) {
    summary.median_kernel_ms[k] = util::median(v);
  }

  if (truth.size() >= 3 && options.poses == std::nullopt) {
    summary.evaluation = evaluate_trajectory(truth, estimate, {});
  }
  if (!known.empty()) {
    // The map against the input: raycast every 10th frame's pose, compare with its depth.
    std::vector<double> errors;
    for (std::size_t i = 0; i < frames; i += 10) {
      const RgbdFrame frame = dataset.frame(i);
      const cv::Mat input = sample_at_compute_size(frame.depth_m, config.compute_size_ratio);
      const cv::Mat cast = kf.raycast_depth(estimate[i].T_world_camera);
      for (int y = 0; y < input.rows; ++y) {
        for (int x = 0; x < input.cols; ++x) {
          const float a = input.at<float>(y, x), b = cast.at<float>(y, x);
          if (a > 0 && b > 0) {
            errors.push_back(std::abs(double(a) - double(b)));
          }
        }
      }
    }
    if (!errors.empty()) {
      summary.median_depth_error_m = util::median(errors);
    }
  }
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  util::HtmlReport report("vkslam KinectFusion report: " + dataset.name());
  report::add_device_section(report, context);
  report.section("Run");
  char line[512];
  std::snprintf(
      line, sizeof(line),
      "%u frames of %ux%u, compute size %ux%u (ratio %u), volume %u^3 over %.2f m, mu "
      "%.3f m, pyramid iterations %s; tracked %u, lost %u; %.1f s wall (%.2f frames/s); "
      "median GPU time per frame %.1f ms.",
      summary.frames, config.input.width, config.input.height, kf.compute_size().width,
      kf.compute_size().height, config.compute_size_ratio, config.volume.resolution,
      config.volume.size_m, config.mu_m,
      [&] {
        std::string s;
        for (int it : config.pyramid_iterations) {
          s += (s.empty() ? "" : ",") + std::to_string(it);
        }
        return s;
      }()
          .c_str(),
      summary.tracked, summary.lost, summary.wall_s, summary.frames / summary.wall_s,
      summary.median_frame_gpu_ms);
  report.paragraph(line);
  if (options.poses) {
    report.paragraph("Mapped at the known poses of " + options.poses->string() + " (no tracking).");
  }
  if (!last_filtered.empty()) {
    summary.filtered_png = viz::encode_png(last_filtered);
    summary.median_dynamic_filter_ms = util::median(filter_ms);
    const auto& f = dynamic_filter->config();
    report.section("Dynamic-object filtering");
    report.paragraph("Person masks expanded by a " + std::to_string(f.kernel_w) + "x" +
                     std::to_string(f.kernel_h) + " mean filter and a threshold of " +
                     csv_number(f.beta) +
                     " (the dynamic-filtering seed's eq. 4-5), inverted and multiplied into the "
                     "depth (eq. 6) before KinectFusion tracks and integrates it; the filter's "
                     "four stages took a median " +
                     report::format_ms(summary.median_dynamic_filter_ms) + " ms of GPU a frame.");
    report.image_png(summary.filtered_png, "The last filtered frame");
  }
  if (summary.evaluation) {
    const auto& e = *summary.evaluation;
    report::add_accuracy_section(report, e);
    summary.trajectory_png =
        viz::encode_png(viz::trajectory_plot(truth, estimate, e.T_gt_est, "KinectFusion"));
    report.image_png(summary.trajectory_png,
                     "Ground truth and the KinectFusion trajectory aligned onto it (Umeyama)");
  }
  if (summary.median_depth_error_m) {
    report.paragraph(
        "Raycast of the final map from every 10th known pose against that frame's "
        "depth: median absolute error " +
        csv_number(*summary.median_depth_error_m * 1000) + " mm over valid pixels.");
  }
  report.paragraph("mesh.ply: marching cubes of the final volume on the GPU, " +
                   std::to_string(summary.mesh_vertices) + " vertices, " +
                   std::to_string(summary.mesh_triangles) + " triangles.");
  if (!summary.map_png.empty()) {
    report.image_png(summary.map_png,
                     "The final volume from outside (vkslam render --orbit; shaded, observed "
                     "surfaces only)");
  }
  if (!last_renders.empty()) {
    summary.last_render_png = viz::encode_png(last_renders);
    report.image_png(summary.last_render_png, kRenderCaption);
  }
  report.section("GPU time per kernel (median per frame)");
  std::vector<std::vector<std::string>> rows;
  std::map<std::string, double> measured;
  for (const auto& [k, ms] : summary.median_kernel_ms) {
    rows.push_back({k, report::format_ms(ms)});
    measured["kfusion/" + k] = ms;
  }
  rows.push_back({"whole frame", report::format_ms(summary.median_frame_gpu_ms)});
  measured["kfusion/frame"] = summary.median_frame_gpu_ms;
  report.table({"kernel", "median ms"}, rows);
  report::add_fpga_section(report, measured, "kfusion/");
  for (const vk::Graph* g : kf.graphs()) {
    report::add_graph_section(report, *g);
  }
  util::write_text_atomic(out.path() / "report.html", report.html());
  out.commit();
  return summary;
}

}  // namespace vkslam::slam
