#include "cli/odometry_options.hpp"

#include <string>

#include "util/error.hpp"

namespace vkslam::cli {

void add_odometry_options(CLI::App& app, slam::FeatureOdometryOptions& d, OdometryFlags& flags) {
  app.add_flag("--metric-ransac", flags.metric_ransac,
               "RANSAC's inliers within --inlier-threshold metres, not within each pair's "
               "pixel and depth noise by chi-square");
  app.add_option("--inlier-threshold", d.ransac.inlier_threshold_m,
                 "RANSAC inlier distance in metres, with --metric-ransac")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  app.add_option("--ransac-iterations", d.ransac.max_iterations, "RANSAC iterations at most")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}))
      ->capture_default_str();
  app.add_flag("--unweighted", flags.unweighted,
               "RANSAC's least squares as plain Umeyama (not weighted by the depth noise model)");
  app.add_option("--min-inliers", d.min_inliers, "Inliers under which a frame is lost")
      ->check(CLI::Range(std::size_t{3}, std::size_t{100000}))
      ->capture_default_str();
  app.add_option("--keyframe-inliers", d.keyframe_min_inliers,
                 "Inliers under which the frame becomes the keyframe")
      ->check(CLI::Range(std::size_t{3}, std::size_t{100000}))
      ->capture_default_str();
  app.add_option("--recent-keyframes", d.recent_keyframes,
                 "Keyframes tracked, the current one included: each pose is refined against all "
                 "of them, and one is reused before a new one is made (1: the current keyframe "
                 "only)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}))
      ->capture_default_str();
  app.add_option("--keyframe-translation", d.keyframe_max_translation_m,
                 "Metres from the keyframe beyond which the frame becomes the keyframe")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--keyframe-rotation", d.keyframe_max_rotation_deg,
                 "Degrees from the keyframe beyond which the frame becomes the keyframe")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  app.add_option("--guided-radius", d.guided_radius_px,
                 "Match within this radius (px) of where the constant-velocity motion puts each "
                 "keypoint in the keyframe (0: against the whole keyframe)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app.add_option("--min-depth", d.min_depth_m, "Keypoints nearer than this have no depth")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--max-depth", d.max_depth_m, "Keypoints farther than this have no depth")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  app.add_option("--depth-edge", d.max_depth_step,
                 "Keypoints whose 3x3 depth varies by more than this fraction are not used "
                 "(0: keep them)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
}

void apply_odometry_flags(const OdometryFlags& flags, slam::FeatureOdometryOptions& d) {
  if (d.max_depth_m <= d.min_depth_m) {
    throw Error("--max-depth " + std::to_string(d.max_depth_m) +
                ": must be more than --min-depth " + std::to_string(d.min_depth_m));
  }
  d.ransac_by_sensor_noise = !flags.metric_ransac;
  d.weight_by_depth_noise = !flags.unweighted;
}

}  // namespace vkslam::cli
