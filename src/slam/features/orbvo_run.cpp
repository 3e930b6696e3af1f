#include "slam/features/orbvo_run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <sstream>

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

std::string timestamp_name(double t) {
  char name[64];
  std::snprintf(name, sizeof(name), "%.6f", t);
  return name;
}

std::string number(double v, const char* format = "%.4f") {
  char text[32];
  std::snprintf(text, sizeof(text), format, v);
  return text;
}

// What timings.csv keeps of a frame.
struct Row {
  std::size_t frame;
  double timestamp;
  OdometryFrameResult r;  // without its images (frame, reference reset)
};

cv::Mat to_bgr(const cv::Mat& gray) {
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace

cv::Mat draw_feature_matches(const OdometryFrameResult& result) {
  if (!result.frame || !result.reference) {
    throw Error("matches picture: the frame was not matched against a keyframe");
  }
  const FrameFeatures& a = *result.frame;
  const FrameFeatures& b = *result.reference;
  cv::Mat left = to_bgr(a.gray), right = to_bgr(b.gray);
  cv::Mat canvas(std::max(left.rows, right.rows), left.cols + right.cols, CV_8UC3,
                 cv::Scalar(0, 0, 0));
  left.copyTo(canvas(cv::Rect(0, 0, left.cols, left.rows)));
  right.copyTo(canvas(cv::Rect(left.cols, 0, right.cols, right.rows)));
  const cv::Point2f shift(static_cast<float>(left.cols), 0);
  for (const cv::KeyPoint& kp : a.keypoints) {
    cv::circle(canvas, kp.pt, 2, cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
  }
  for (const cv::KeyPoint& kp : b.keypoints) {
    cv::circle(canvas, kp.pt + shift, 2, cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
  }
  for (int pass = 0; pass < 2; ++pass) {  // outliers first, inliers over them
    for (std::size_t k = 0; k < result.matched.size(); ++k) {
      const bool inlier = k < result.inlier_mask.size() && result.inlier_mask[k];
      if (inlier != (pass == 1)) {
        continue;
      }
      const cv::DMatch& m = result.matched[k];
      const cv::Point2f p = a.keypoints.at(static_cast<std::size_t>(m.queryIdx)).pt;
      const cv::Point2f q = b.keypoints.at(static_cast<std::size_t>(m.trainIdx)).pt + shift;
      const cv::Scalar color = inlier ? cv::Scalar(60, 200, 60) : cv::Scalar(40, 40, 220);
      cv::line(canvas, p, q, color, 1, cv::LINE_AA);
      cv::circle(canvas, p, 3, color, 1, cv::LINE_AA);
      cv::circle(canvas, q, 3, color, 1, cv::LINE_AA);
    }
  }
  return viz::montage({canvas},
                      {"frame " + std::to_string(a.index) + " (left) and keyframe " +
                       std::to_string(b.index) + " (right): " + std::to_string(result.inliers) +
                       " inliers of " + std::to_string(result.matches) + " matches"},
                      1);
}

OrbvoRunSummary run_orbvo(FeatureFrontend& frontend, const Dataset& dataset,
                          const OrbvoRunOptions& options, const fs::path& out_dir,
                          const vk::Context* context) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t frames = options.max_frames
                                 ? std::min<std::size_t>(options.max_frames, dataset.size())
                                 : dataset.size();
  if (frames == 0) {
    throw Error(dataset.name() + ": no frames");
  }
  Intrinsics camera;
  if (options.camera) {
    camera = *options.camera;
  } else if (const auto k = dataset.intrinsics()) {
    camera = *k;
  } else {
    throw Error(dataset.name() + ": the dataset states no camera; give --camera fx,fy,cx,cy");
  }

  util::StagedDirectory out(out_dir);
  FeatureOdometry odometry(frontend, camera, options.odometry);
  util::Progress progress("orbvo", frames);
  progress.set_quiet(options.quiet);
  OrbvoRunSummary summary;
  summary.frontend = frontend.name();
  std::vector<StampedPose> estimate, truth;
  std::vector<Row> rows;
  std::optional<OdometryFrameResult> shown;              // the frame whose matches the report shows
  std::map<std::string, std::vector<double>> kernel_ms;  // a GPU frontend's, per frame
  for (std::size_t i = 0; i < frames; ++i) {
    const RgbdFrame frame = dataset.frame(i);
    const std::string what = dataset.name() + " frame " + std::to_string(i);
    if (frame.rgb.empty()) {
      throw Error(what + ": no colour image (feature odometry needs one)");
    }
    if (frame.rgb.size() != frame.depth_m.size()) {
      throw Error(what + ": colour is " + std::to_string(frame.rgb.cols) + "x" +
                  std::to_string(frame.rgb.rows) + " but depth " +
                  std::to_string(frame.depth_m.cols) + "x" + std::to_string(frame.depth_m.rows));
    }
    OdometryFrameResult r = odometry.track(frame.rgb, frame.depth_m);
    for (const auto& [kernel, ms] : frontend.last_kernel_ms()) {
      kernel_ms[kernel].push_back(ms);
    }
    summary.tracked += r.tracked;
    summary.lost += r.lost;
    estimate.push_back({frame.timestamp, r.world_from_camera});
    if (frame.T_world_camera) {
      truth.push_back({frame.timestamp, *frame.T_world_camera});
    }
    if (r.tracked && r.reference && (!shown || shown->index < frames / 2)) {
      shown = r;
    }
    r.frame.reset();
    r.reference.reset();
    r.matched.clear();
    r.inlier_mask.clear();
    rows.push_back({i, frame.timestamp, std::move(r)});
    progress.advance();
  }
  progress.finish();
  summary.frames = static_cast<std::uint32_t>(frames);
  summary.keyframes = static_cast<std::uint32_t>(odometry.keyframes());

  std::ostringstream csv;
  csv << "frame,timestamp,extract_ms,match_ms,ransac_ms,total_ms,keypoints,with_depth,matches,"
         "inliers,tracked,keyframe\n";
  std::vector<double> extract, match, ransac, total, keypoints, inliers;
  for (const Row& row : rows) {
    const OdometryFrameResult& r = row.r;
    csv << row.frame << "," << timestamp_name(row.timestamp) << "," << number(r.extract_ms) << ","
        << number(r.match_ms) << "," << number(r.ransac_ms) << "," << number(r.total_ms) << ","
        << r.keypoints << "," << r.with_depth << "," << r.matches << "," << r.inliers << ","
        << r.tracked << "," << r.keyframe << "\n";
    extract.push_back(r.extract_ms);
    total.push_back(r.total_ms);
    keypoints.push_back(static_cast<double>(r.keypoints));
    if (r.matched_to_keyframe) {
      match.push_back(r.match_ms);
      ransac.push_back(r.ransac_ms);
    }
    if (r.tracked) {
      inliers.push_back(static_cast<double>(r.inliers));
    }
  }
  util::write_text_atomic(out.path() / "timings.csv", csv.str());
  write_tum_trajectory(out.path() / "trajectory.txt", estimate);
  summary.median_extract_ms = util::median(extract);
  summary.median_match_ms = util::median(match);
  summary.median_ransac_ms = util::median(ransac);
  summary.median_total_ms = util::median(total);
  summary.median_keypoints = util::median(keypoints);
  summary.median_inliers = util::median(inliers);
  for (const auto& [kernel, ms] : kernel_ms) {
    summary.median_kernel_ms[kernel] = util::median(ms);
  }
  if (truth.size() >= 3) {
    summary.evaluation = evaluate_trajectory(truth, estimate, {});
  }
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  util::HtmlReport report("vkslam ORB odometry report: " + dataset.name());
  if (context) {
    report::add_device_section(report, *context);
  }
  report.section("Run");
  const FeatureOdometryOptions& o = options.odometry;
  char rule[96];
  if (o.ransac_by_sensor_noise) {
    std::snprintf(rule, sizeof(rule), "within each pair's sensor noise (chi-square %.3f)",
                  o.ransac.chi2_threshold);
  } else {
    std::snprintf(rule, sizeof(rule), "within %.3f m", o.ransac.inlier_threshold_m);
  }
  const std::string ransac_rule = rule;
  char line[1024];
  std::snprintf(
      line, sizeof(line),
      "%u frames, frontend %s; tracked %u, lost %u, %u keyframes; %.1f s wall (%.2f frames/s). "
      "Median per frame: %.0f keypoints, %.0f inliers, extract %.2f ms, match %.2f ms, RANSAC "
      "%.2f ms, total %.2f ms. Depth %.2f-%.2f m, RANSAC inliers %s, lost under %zu "
      "inliers; a new keyframe under %zu inliers or beyond %.2f m or %.1f deg from the last, "
      "unless one of the last %zu keyframes (each pose is refined against them all) passes.",
      summary.frames, summary.frontend.c_str(), summary.tracked, summary.lost, summary.keyframes,
      summary.wall_s, summary.frames / summary.wall_s, summary.median_keypoints,
      summary.median_inliers, summary.median_extract_ms, summary.median_match_ms,
      summary.median_ransac_ms, summary.median_total_ms, o.min_depth_m, o.max_depth_m,
      ransac_rule.c_str(), o.min_inliers, o.keyframe_min_inliers, o.keyframe_max_translation_m,
      o.keyframe_max_rotation_deg, o.recent_keyframes);
  report.paragraph(line);
  if (summary.evaluation) {
    const auto& e = *summary.evaluation;
    report::add_accuracy_section(report, e);
    summary.trajectory_png =
        viz::encode_png(viz::trajectory_plot(truth, estimate, e.T_gt_est, "odometry"));
    report.image_png(summary.trajectory_png,
                     "Ground truth and the odometry trajectory aligned onto it (Umeyama)");
  } else {
    report.paragraph("The dataset has no ground truth for these frames: no accuracy measured.");
  }
  if (shown) {
    summary.matches_png = viz::encode_png(draw_feature_matches(*shown));
    report.section("Matches");
    report.image_png(summary.matches_png,
                     "A frame from the middle of the run against its keyframe: RANSAC inliers in "
                     "green, rejected matches in red, unmatched keypoints with depth in grey");
  }
  if (!summary.median_kernel_ms.empty()) {
    report.section("GPU time per kernel (median per frame)");
    std::vector<std::vector<std::string>> table;
    for (const auto& [kernel, ms] : summary.median_kernel_ms) {
      table.push_back({kernel, report::format_ms(ms)});
    }
    report.table({"node", "median ms"}, table);
    report::add_fpga_section(report, summary.median_kernel_ms, "orb/");
  }
  util::write_text_atomic(out.path() / "report.html", report.html());
  out.commit();
  return summary;
}

}  // namespace vkslam::slam
