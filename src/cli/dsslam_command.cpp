// `vkslam dsslam`: RGB-D feature odometry with DS-SLAM's removal of dynamic features (moving-
// consistency check, person masks from the dataset or a network in parallel), optionally with
// the KinectFusion map filtered the same way.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/dataset_options.hpp"
#include "cli/odometry_options.hpp"
#include "slam/datasets/dataset.hpp"
#include "slam/dsslam/dsslam_run.hpp"
#include "util/error.hpp"

namespace vkslam::cli {
namespace {

struct DsslamOptions {
  std::string dataset;
  std::string format = "auto";
  std::string out;
  std::string precision = "fp32";
  std::string moving_test = "auto";
  std::string flow = "auto";
  slam::dsslam::DsslamRunOptions run;
  OdometryFlags odometry_flags;
  bool json = false;
};

nlohmann::json stats(const slam::ErrorStatistics& s) {
  return {{"rmse", s.rmse_m}, {"mean", s.mean_m}, {"median", s.median_m}, {"std", s.std_m}};
}

int run(DsslamOptions& o) {
  apply_odometry_flags(o.odometry_flags, o.run.odometry);
  o.run.precision = o.precision == "int8" ? cnn::Precision::Int8 : cnn::Precision::Fp32;
  o.run.moving.test = slam::dsslam::parse_motion_test(o.moving_test);
  o.run.flow = slam::dsslam::parse_flow_place(o.flow);
  o.run.quiet = o.run.quiet || o.json;
  const auto dataset = slam::open_dataset(o.dataset, o.format);
  const slam::dsslam::DsslamRunSummary s = slam::dsslam::run_dsslam(*dataset, o.run, o.out);
  nlohmann::json j = {{"out", o.out},
                      {"segmentation", s.segmentation},
                      {"precision", s.precision},
                      {"device", s.device},
                      {"frames", s.frames},
                      {"tracked", s.tracked},
                      {"lost", s.lost},
                      {"keyframes", s.keyframes},
                      {"wall_s", s.wall_s},
                      {"frames_with_dynamic_regions", s.frames_with_dynamic_regions},
                      {"frames_tested_by_homography", s.frames_tested_by_homography},
                      {"frames_tested_by_fundamental", s.frames_tested_by_fundamental},
                      {"flow",
                       {{"place", s.flow_place},
                        {"requested", s.flow_requested},
                        {"trials", s.flow_trials},
                        {"trial_host_ms", s.flow_trial_host_ms},
                        {"trial_gpu_ms", s.flow_trial_gpu_ms}}},
                      {"median_keypoints", s.median_keypoints},
                      {"median_removed", s.median_removed},
                      {"median_ms",
                       {{"moving_check", s.median_moving_check_ms},
                        {"moving_corners", s.median_moving_corners_ms},
                        {"moving_flow", s.median_moving_flow_ms},
                        {"moving_models", s.median_moving_models_ms},
                        {"extract", s.median_extract_ms},
                        {"wait", s.median_wait_ms},
                        {"track", s.median_track_ms},
                        {"segment", s.median_segment_ms},
                        {"overlap", s.median_overlap_ms},
                        {"frame", s.median_frame_ms}}}};
  if (s.has_person_masks) {
    j["frames_resting_on_people"] = s.frames_resting_on_people;
    j["mean_share_of_inliers_on_people"] = s.mean_share_of_inliers_on_people;
    j["median_share_of_keypoints_on_people"] = s.median_share_of_keypoints_on_people;
    j["median_share_of_pixels_on_people"] = s.median_share_of_pixels_on_people;
  }
  if (s.evaluation) {
    j["ate"] = stats(s.evaluation->ate);
    j["rpe"] = stats(s.evaluation->rpe);
  }
  if (s.dense_evaluation) {
    j["dense_ate"] = stats(s.dense_evaluation->ate);
  }
  if (s.dense_unfiltered_evaluation) {
    j["dense_unfiltered_ate"] = stats(s.dense_unfiltered_evaluation->ate);
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf(
      "dsslam: %u frames, %u tracked, %u lost, %u keyframes, %.1f s; segmentation %s; median "
      "%.0f keypoints, %.0f removed; dynamic regions in %u frames%s\n",
      s.frames, s.tracked, s.lost, s.keyframes, s.wall_s, s.segmentation.c_str(),
      s.median_keypoints, s.median_removed, s.frames_with_dynamic_regions,
      s.flow_place == "-" ? "" : ("; the check's flow on the " + s.flow_place).c_str());
  if (s.evaluation) {
    std::printf("ATE RMSE %.4f m, RPE RMSE %.4f m\n", s.evaluation->ate.rmse_m,
                s.evaluation->rpe.rmse_m);
  }
  if (s.dense_evaluation && s.dense_unfiltered_evaluation) {
    std::printf("dense: ATE RMSE %.4f m filtered, %.4f m unfiltered\n",
                s.dense_evaluation->ate.rmse_m, s.dense_unfiltered_evaluation->ate.rmse_m);
  }
  std::printf("wrote %s/{trajectory.txt,timings.csv,report.html,features/%s}\n", o.out.c_str(),
              o.run.dense ? ",dense/,dense_unfiltered/,dense_from_start.png" : "");
  return 0;
}

const Registration registration{{
    "dsslam",
    "DS-SLAM: feature odometry with moving-consistency check and semantic removal of dynamic "
    "features (person masks from the dataset or a network run in parallel); --dense adds "
    "KinectFusion with dynamic filtering",
    [](CLI::App& app) {
      auto o = std::make_shared<DsslamOptions>();
      slam::dsslam::DsslamRunOptions& r = o->run;
      add_dataset_options(app, o->dataset, o->format, o->out);
      app.add_option("--segmentation", r.segmentation,
                     "Person masks: oracle (the dataset's mask/ folder), none (no filtering), or "
                     "a model (builtin:person, file.onnx, file.tflite)")
          ->capture_default_str();
      app.add_option("--precision", o->precision,
                     "The network's precision: fp32, or int8 (calibrated on the first frames)")
          ->check(CLI::IsMember({"fp32", "int8"}))
          ->capture_default_str();
      app.add_flag("--dense", r.dense,
                   "Also build the KinectFusion map with and without the dynamic filter and "
                   "render both from the first pose");
      app.add_option("--moving-threshold", r.moving.moving_threshold_px,
                     "Distance (px) from the epipolar line, or from the homography's prediction, "
                     "over which a tracked point is moving")
          ->check(CLI::Range(0.01, 100.0))
          ->capture_default_str();
      app.add_option("--moving-test", o->moving_test,
                     "auto: the homography's prediction where it maps most tracked points (a "
                     "still or turning camera), else the epipolar distance; epipolar: the "
                     "epipolar distance always, as DS-SLAM")
          ->check(CLI::IsMember({"auto", "epipolar"}))
          ->capture_default_str();
      app.add_option("--flow", o->flow,
                     "Where the check's pyramidal Lucas-Kanade runs: host (OpenCV), gpu (the "
                     "flow graph), or auto (times both on the first checks, keeps the faster)")
          ->check(CLI::IsMember({"auto", "host", "gpu"}))
          ->capture_default_str();
      app.add_option("--min-moving-points", r.min_moving_points,
                     "Moving points on people that make the person mask dynamic")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      app.add_option("--moving-baseline", r.moving_baseline_frames,
                     "Frames back whose corners the moving-consistency check tracks into each "
                     "frame (1: the previous frame, as DS-SLAM; more catches people who move "
                     "under a pixel a frame)")
          ->check(CLI::Range(std::uint32_t{1}, std::uint32_t{1000}))
          ->capture_default_str();
      app.add_option("--moving-memory", r.moving_memory_frames,
                     "Frames for which people seen moving stay dynamic after the check last saw "
                     "them move (0: each frame's check alone, as DS-SLAM)")
          ->check(CLI::Range(0u, 100000u))
          ->capture_default_str();
      app.add_option("--expand-kernel", r.expansion.kernel_w,
                     "The mask expansion's mean filter size (pixels, square; 0: the seed's 25 "
                     "at 640 px wide, scaled to the image)")
          ->check(CLI::Range(0, 255))
          ->capture_default_str();
      app.add_option("--expand-beta", r.expansion.beta,
                     "The mask expansion's threshold on the mean-filtered mask")
          ->check(CLI::Range(0.0f, 1.0f))
          ->capture_default_str();
      add_odometry_options(app, r.odometry, o->odometry_flags);
      app.add_option("--seed", r.odometry.ransac.seed, "RANSAC random seed")->capture_default_str();
      app.add_option("--nfeatures", r.orb.features, "ORB keypoints per frame at most")
          ->check(CLI::Range(10, 100000))
          ->capture_default_str();
      app.add_option("--frames", r.max_frames, "Process at most N frames (0: all)")
          ->check(CLI::Range(0u, 10000000u));
      app.add_flag("--quiet", r.quiet, "No progress on stderr");
      app.add_flag("--json", o->json, "Print the summary as JSON");
      return [o] {
        o->run.expansion.kernel_h = o->run.expansion.kernel_w;
        return run(*o);
      };
    },
}};

}  // namespace
}  // namespace vkslam::cli
