// `vkslam orbvo`: RGB-D feature odometry (ORB, 3-point RANSAC, Umeyama) over a dataset.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli/command.hpp"
#include "cli/dataset_options.hpp"
#include "cli/number_list.hpp"
#include "cli/odometry_options.hpp"
#include "slam/datasets/dataset.hpp"
#include "slam/features/opencv_frontend.hpp"
#include "slam/features/orbvo_run.hpp"
#include "slam/features/vulkan_frontend.hpp"
#include "util/error.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

struct OrbvoOptions {
  std::string dataset;
  std::string format = "auto";
  std::string out;
  std::string frontend = "vulkan";
  std::string camera;
  slam::OrbOptions orb;
  slam::MatchOptions match;
  slam::OrbvoRunOptions run;
  bool no_cross_check = false;
  OdometryFlags odometry_flags;
  bool json = false;
};

// The frontends `--frontend` names: vkslam's GPU one (a Vulkan device in `context`) or its
// OpenCV peer.
std::unique_ptr<slam::FeatureFrontend> make_frontend(const OrbvoOptions& o,
                                                     std::optional<vk::Context>& context) {
  if (o.frontend == "vulkan") {
    context.emplace();
    return std::make_unique<slam::VulkanOrbFrontend>(*context, o.orb, o.match);
  }
  if (o.frontend == "opencv") {
    return std::make_unique<slam::OpencvOrbFrontend>(o.orb, o.match);
  }
  throw Error("--frontend " + o.frontend + ": unknown frontend");
}

int run(OrbvoOptions& o) {
  apply_odometry_flags(o.odometry_flags, o.run.odometry);
  o.match.cross_check = !o.no_cross_check;
  o.run.quiet = o.run.quiet || o.json;
  const auto dataset = slam::open_dataset(o.dataset, o.format);
  if (!o.camera.empty()) {
    const auto k = parse_number_list(o.camera, 4, "--camera");
    slam::Intrinsics camera = dataset->intrinsics().value_or(slam::Intrinsics{});
    camera.fx = k[0];
    camera.fy = k[1];
    camera.cx = k[2];
    camera.cy = k[3];
    if (!(camera.fx > 0 && camera.fy > 0)) {
      throw Error("--camera " + o.camera + ": focal lengths must be positive");
    }
    o.run.camera = camera;
  }
  std::optional<vk::Context> context;
  const std::unique_ptr<slam::FeatureFrontend> frontend = make_frontend(o, context);
  const slam::OrbvoRunSummary s =
      slam::run_orbvo(*frontend, *dataset, o.run, o.out, context ? &*context : nullptr);

  nlohmann::json j = {{"out", o.out},
                      {"frontend", s.frontend},
                      {"frames", s.frames},
                      {"tracked", s.tracked},
                      {"lost", s.lost},
                      {"keyframes", s.keyframes},
                      {"wall_s", s.wall_s},
                      {"median_keypoints", s.median_keypoints},
                      {"median_inliers", s.median_inliers},
                      {"median_ms",
                       {{"extract", s.median_extract_ms},
                        {"match", s.median_match_ms},
                        {"ransac", s.median_ransac_ms},
                        {"total", s.median_total_ms}}},
                      {"median_kernel_ms", s.median_kernel_ms}};
  if (context) {
    j["device"] = context->info().name;
  }
  if (s.evaluation) {
    j["ate"] = {{"rmse", s.evaluation->ate.rmse_m},
                {"mean", s.evaluation->ate.mean_m},
                {"median", s.evaluation->ate.median_m},
                {"std", s.evaluation->ate.std_m},
                {"max", s.evaluation->ate.max_m}};
    j["rpe"] = {{"rmse", s.evaluation->rpe.rmse_m},
                {"mean", s.evaluation->rpe.mean_m},
                {"median", s.evaluation->rpe.median_m},
                {"std", s.evaluation->rpe.std_m}};
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf(
      "orbvo: %u frames, %u tracked, %u lost, %u keyframes, %.1f s (%.2f frames/s), frontend %s; "
      "median %.0f keypoints, %.0f inliers, %.2f ms/frame\n",
      s.frames, s.tracked, s.lost, s.keyframes, s.wall_s, s.frames / s.wall_s, s.frontend.c_str(),
      s.median_keypoints, s.median_inliers, s.median_total_ms);
  if (s.evaluation) {
    std::printf("ATE RMSE %.4f m, RPE RMSE %.4f m over %zu poses\n", s.evaluation->ate.rmse_m,
                s.evaluation->rpe.rmse_m, s.evaluation->ate.count);
  }
  std::printf("wrote %s/{trajectory.txt,timings.csv,report.html}\n", o.out.c_str());
  return 0;
}

const Registration registration{{
    "orbvo",
    "RGB-D feature odometry (ORB, 3-point RANSAC, Umeyama) over a TUM, ICL-NUIM or .raw dataset",
    [](CLI::App& app) {
      auto o = std::make_shared<OrbvoOptions>();
      slam::FeatureOdometryOptions& d = o->run.odometry;
      add_dataset_options(app, o->dataset, o->format, o->out);
      app.add_option("--frontend", o->frontend,
                     "Feature extractor and matcher: vulkan (vkslam's ORB and matcher on the GPU) "
                     "or opencv (cv::ORB, cv::BFMatcher; the same results on the CPU)")
          ->check(CLI::IsMember({"vulkan", "opencv"}))
          ->capture_default_str();
      app.add_option("--nfeatures", o->orb.features, "ORB keypoints per frame at most")
          ->check(CLI::Range(10, 100000))
          ->capture_default_str();
      app.add_option("--scale-factor", o->orb.scale_factor, "ORB pyramid scale between levels")
          ->check(CLI::Range(1.01f, 4.0f))
          ->capture_default_str();
      app.add_option("--levels", o->orb.levels, "ORB pyramid levels")
          ->check(CLI::Range(1, 16))
          ->capture_default_str();
      app.add_option("--edge-threshold", o->orb.edge_threshold,
                     "ORB's border without keypoints, pixels")
          ->check(CLI::Range(3, 1000))
          ->capture_default_str();
      app.add_option("--fast-threshold", o->orb.fast_threshold, "FAST corner threshold")
          ->check(CLI::Range(1, 254))
          ->capture_default_str();
      app.add_option("--ratio", o->match.ratio, "Lowe's ratio test for matches")
          ->check(CLI::Range(0.1, 1.0))
          ->capture_default_str();
      app.add_option("--max-distance", o->match.max_distance,
                     "Hamming distance over which a match is dropped")
          ->check(CLI::Range(0, 256))
          ->capture_default_str();
      app.add_flag("--no-cross-check", o->no_cross_check, "Keep matches that are not mutual");
      add_odometry_options(app, d, o->odometry_flags);
      app.add_option("--seed", d.ransac.seed, "RANSAC random seed")->capture_default_str();
      app.add_option("--camera", o->camera,
                     "fx,fy,cx,cy at the image size (default: the dataset's)");
      app.add_option("--frames", o->run.max_frames, "Process at most N frames (0: all)")
          ->check(CLI::Range(0u, 10000000u));
      app.add_flag("--quiet", o->run.quiet, "No progress on stderr");
      app.add_flag("--json", o->json, "Print the summary as JSON");
      return [o] { return run(*o); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
