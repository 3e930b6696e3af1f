#include "slam/dsslam/dsslam_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <future>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "pipelines/kfusion/volume_file.hpp"
#include "pipelines/kfusion/volume_renderer.hpp"
#include "slam/dense/kfusion_run.hpp"
#include "slam/dsslam/semantic_removal.hpp"
#include "slam/eval/trajectory.hpp"
#include "slam/features/vulkan_frontend.hpp"
#include "slam/report/sections.hpp"
#include "slam/segmentation/model_segmenter.hpp"
#include "slam/segmentation/segmentation_run.hpp"
#include "slam/viz/trajectory_plot.hpp"
#include "slam/viz/viz.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/html_report.hpp"
#include "util/progress.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

namespace vkslam::slam::dsslam {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

std::string number(double v, const char* format = "%.4f") {
  char text[40];
  std::snprintf(text, sizeof(text), format, v);
  return text;
}

std::string timestamp_name(double t) {
  return number(t, "%.6f");
}

// The network on a Vulkan context of its own: a second device queue with its own fence, so that
// its submission for frame k runs while the tracking context's work for frame k does.
class SegmentationThread {
 public:
  SegmentationThread(const SegmentationModel& model, cnn::Precision precision,
                     std::vector<cv::Mat> calibration)
      : context_(), segmenter_(context_, model, precision, std::move(calibration)) {}

  struct Result {
    cv::Mat person;  // CV_8UC1 at the image's size, 255 = person
    Clock::time_point start, end;
    double gpu_ms = 0;
  };

  void start(const cv::Mat& bgr) {
    pending_ = std::async(std::launch::async, [this, bgr] {
      Result r;
      r.start = Clock::now();
      const cnn::Segmentation s = segmenter_.segment(bgr);
      r.person = person_mask(s, segmenter_.model());
      r.gpu_ms = segmenter_.last_gpu_ms();
      r.end = Clock::now();
      return r;
    });
  }
  Result wait() { return pending_.get(); }
  const ModelSegmenter& segmenter() const { return segmenter_; }
  const vk::Context& context() const { return context_; }

 private:
  vk::Context context_;
  ModelSegmenter segmenter_;
  std::future<Result> pending_;
};

struct FrameRow {
  std::size_t frame = 0;
  double timestamp = 0;
  double moving_check_ms = 0, extract_ms = 0, wait_ms = 0, removal_ms = 0, match_ms = 0,
         ransac_ms = 0, track_ms = 0, frame_ms = 0;
  double moving_corners_ms = 0, moving_flow_ms = 0, moving_models_ms = 0;  // of the check
  double segment_start_ms = 0, segment_end_ms = 0, segment_ms = 0, segment_gpu_ms = 0,
         overlap_ms = 0, expansion_gpu_ms = 0;
  std::size_t corners = 0, tracked_points = 0, moving_points = 0, regions = 0, dynamic_regions = 0,
              keypoints = 0, removed = 0, with_depth = 0, inliers = 0;
  MotionModel moving_model = MotionModel::None;
  std::optional<std::size_t> inliers_on_people;    // ground truth, where the dataset has masks
  std::optional<std::size_t> keypoints_on_people;  // likewise, of all extracted
  std::optional<double> person_pixels_share;       // likewise
  bool tracked = false, keyframe = false;
};

std::vector<StampedPose> read_poses(const fs::path& path) {
  return read_tum_trajectory(path);
}

// The final volume of a KinectFusion run seen from its first camera pose.
cv::Mat render_from_start(vk::Context& context, const fs::path& run_dir, const Intrinsics& k) {
  const kfusion::VolumeFile volume = kfusion::read_volume_file(run_dir / "volume.tsdf");
  const std::vector<StampedPose> poses = read_poses(run_dir / "trajectory.txt");
  if (poses.empty()) {
    throw Error((run_dir / "trajectory.txt").string() + ": no poses");
  }
  kfusion::RenderSettings settings;
  settings.size = {static_cast<std::uint32_t>(k.width), static_cast<std::uint32_t>(k.height)};
  settings.camera = {static_cast<float>(k.fx), static_cast<float>(k.fy), static_cast<float>(k.cx),
                     static_cast<float>(k.cy)};
  const std::vector<Eigen::Isometry3d> views{poses.front().T_world_camera};
  kfusion::VolumeRenderer renderer(context, volume, kfusion::resolve(settings, volume, views));
  return renderer.render(views.front()).shaded;
}

bool on_mask(const cv::Point2f& p, const cv::Mat& mask) {
  const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, mask.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(p.y)), 0, mask.rows - 1);
  return mask.at<std::uint8_t>(y, x) != 0;
}

}  // namespace

std::size_t inliers_on_mask(const OdometryFrameResult& r, const cv::Mat& person_mask) {
  std::size_t on = 0;
  if (!r.frame) {
    return on;
  }
  for (std::size_t m = 0; m < r.matched.size() && m < r.inlier_mask.size(); ++m) {
    if (r.inlier_mask[m]) {
      on += on_mask(r.frame->keypoints[static_cast<std::size_t>(r.matched[m].queryIdx)].pt,
                    person_mask);
    }
  }
  return on;
}

std::size_t keypoints_on_mask(const std::vector<cv::KeyPoint>& keypoints,
                              const cv::Mat& person_mask) {
  return static_cast<std::size_t>(
      std::count_if(keypoints.begin(), keypoints.end(),
                    [&](const cv::KeyPoint& k) { return on_mask(k.pt, person_mask); }));
}

cv::Mat draw_kept_and_removed(const cv::Mat& bgr, const std::vector<cv::KeyPoint>& kept,
                              const std::vector<cv::KeyPoint>& removed, const cv::Mat& removal_mask,
                              const std::vector<cv::Point2f>& moving_points) {
  cv::Mat canvas = bgr.clone();
  if (!removal_mask.empty()) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(removal_mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(canvas, contours, -1, cv::Scalar(0, 220, 255), 1, cv::LINE_AA);
  }
  for (const cv::KeyPoint& kp : kept) {
    cv::circle(canvas, kp.pt, 2, cv::Scalar(60, 220, 60), 1, cv::LINE_AA);
  }
  for (const cv::KeyPoint& kp : removed) {
    cv::circle(canvas, kp.pt, 2, cv::Scalar(40, 40, 230), 1, cv::LINE_AA);
  }
  for (const cv::Point2f& p : moving_points) {
    cv::drawMarker(canvas, cv::Point(cvRound(p.x), cvRound(p.y)), cv::Scalar(255, 0, 255),
                   cv::MARKER_TILTED_CROSS, 5, 1, cv::LINE_8);
  }
  return canvas;
}

DsslamRunSummary run_dsslam(const Dataset& dataset, const DsslamRunOptions& options,
                            const fs::path& out_dir, vk::Context* shared_context) {
  const auto run_start = Clock::now();
  if (options.moving_baseline_frames < 1) {
    throw Error(
        "moving-consistency baseline: 0 frames; it must be at least 1 (the previous frame)");
  }
  const std::size_t frames = options.max_frames
                                 ? std::min<std::size_t>(options.max_frames, dataset.size())
                                 : dataset.size();
  if (frames == 0) {
    throw Error(dataset.name() + ": no frames");
  }
  const std::optional<Intrinsics> camera = dataset.intrinsics();
  if (!camera) {
    throw Error(dataset.name() + ": the dataset states no camera (intrinsics.txt)");
  }
  const bool oracle = options.segmentation == "oracle";
  const bool none = options.segmentation == "none";
  const RgbdFrame first = dataset.frame(0);
  if (oracle && first.mask.empty()) {
    throw Error(dataset.name() +
                ": --segmentation oracle needs the dataset's person masks (a mask/ folder)");
  }
  if (first.rgb.empty()) {
    throw Error(dataset.name() + " frame 0: no colour image (feature odometry needs one)");
  }
  std::unique_ptr<SegmentationThread> network;
  if (!oracle && !none) {
    const SegmentationModel model = load_segmentation_model(options.segmentation);
    if (!model.person()) {
      throw Error(options.segmentation +
                  ": the model has no person output (one channel or a person_class in its model "
                  "card)");
    }
    if (!model.missing_card_notice.empty() && !options.quiet) {
      std::fprintf(stderr, "dsslam: note: %s\n", model.missing_card_notice.c_str());
    }
    std::vector<cv::Mat> calibration;
    if (options.precision == cnn::Precision::Int8) {
      const std::size_t n = std::min<std::size_t>(kMaxCalibrationImages, frames);
      for (std::size_t k = 0; k < n; ++k) {
        calibration.push_back(dataset.frame(k * frames / n).rgb);
      }
    }
    network = std::make_unique<SegmentationThread>(model, options.precision, calibration);
  }

  std::optional<vk::Context> own_context;
  if (!shared_context) {
    own_context.emplace();
  }
  vk::Context& context = shared_context ? *shared_context : *own_context;
  util::StagedDirectory out(out_dir);
  fs::create_directories(out.path() / "features");
  VulkanOrbFrontend orb(context, options.orb, options.match);
  std::function<cv::Mat()> removal_mask;
  SemanticFrontend frontend(orb, [&] { return removal_mask ? removal_mask() : cv::Mat(); });
  FeatureOdometry odometry(frontend, *camera, options.odometry);
  const dynfilter::MapSize depth_size{first.depth_m.cols, first.depth_m.rows};
  dynfilter::DynamicFilter expansion(context, depth_size, depth_size, options.expansion);
  std::optional<CheckFlow> check_flow;
  if (!none) {
    check_flow.emplace(options.flow, &context, first.rgb.size(), options.moving);
  }

  DsslamRunSummary summary;
  summary.dataset = dataset.name();
  summary.segmentation = options.segmentation;
  summary.precision = network ? cnn::precision_name(options.precision) : "-";
  summary.device = context.info().name;
  util::Progress progress("dsslam", frames);
  progress.set_quiet(options.quiet);
  std::vector<StampedPose> estimate, truth;
  std::vector<FrameRow> rows;
  std::map<double, cv::Mat> dynamic_masks;  // per timestamp, for the dense path
  std::vector<cv::Mat> drawn;
  std::vector<std::string> drawn_captions;
  std::deque<cv::Mat> earlier_grays;  // the last moving_baseline_frames frames, oldest first
  // A frame without a moving-consistency check (the first, or one without a fundamental matrix)
  // has no evidence of its own: it takes the last checked frame's decision. The first frame
  // therefore removes nobody: people sitting still are good static features, and a walker's are
  // rejected by RANSAC until the check catches them on the next frame.
  bool people_moving = false;
  std::optional<std::size_t> last_seen_moving;  // the last frame whose check saw people move
  const std::size_t draw_every =
      std::max<std::size_t>(1, frames / std::max<std::uint32_t>(1, options.feature_frames));

  for (std::size_t i = 0; i < frames; ++i) {
    const auto frame_start = Clock::now();
    const RgbdFrame frame = i == 0 ? first : dataset.frame(i);
    const std::string what = dataset.name() + " frame " + std::to_string(i);
    if (frame.rgb.size() != frame.depth_m.size() || frame.rgb.size() != first.rgb.size()) {
      throw Error(what + ": colour and depth must be " + std::to_string(first.rgb.cols) + "x" +
                  std::to_string(first.rgb.rows));
    }
    if (oracle && frame.mask.empty()) {
      throw Error(what + ": no person mask in the dataset's mask/ folder");
    }
    FrameRow row;
    row.frame = i;
    row.timestamp = frame.timestamp;
    if (network) {
      network->start(frame.rgb);
    }
    const auto track_start = Clock::now();
    cv::Mat gray;
    cv::cvtColor(frame.rgb, gray, cv::COLOR_BGR2GRAY);
    MovingCheckResult moving;
    if (!none && !earlier_grays.empty()) {
      moving = moving_consistency_check(earlier_grays.front(), gray, options.moving, &*check_flow);
    }
    row.moving_check_ms = ms_between(track_start, Clock::now());
    row.moving_corners_ms = moving.corners_ms;
    row.moving_flow_ms = moving.flow_ms;
    row.moving_models_ms = moving.models_ms;
    row.corners = moving.corners;
    row.tracked_points = moving.previous.size();
    const std::vector<cv::Point2f> moving_points = moving.moving_points();
    row.moving_points = moving_points.size();
    row.moving_model = moving.model;

    cv::Mat expanded;
    Clock::time_point wait_start = Clock::now();
    std::optional<SegmentationThread::Result> segmented;
    removal_mask = [&]() -> cv::Mat {
      if (none) {
        return {};
      }
      wait_start = Clock::now();
      cv::Mat person;
      if (network) {
        segmented = network->wait();
        person = segmented->person;
      } else {
        person = frame.mask;
      }
      const auto got = Clock::now();
      row.wait_ms = ms_between(wait_start, got);
      int regions = 0, dynamic_regions = 0;
      const bool remembered =
          last_seen_moving && i - *last_seen_moving <= options.moving_memory_frames;
      cv::Mat dynamic =
          dynamic_person_regions(person, moving_points, options.min_moving_points,
                                 !moving.checked() && people_moving, &regions, &dynamic_regions);
      if (moving.checked() && regions > 0) {
        people_moving = dynamic_regions > 0;
      }
      if (moving.checked() && dynamic_regions > 0) {
        last_seen_moving = i;
      } else if (remembered && dynamic_regions == 0) {
        dynamic = dynamic_person_regions(person, {}, options.min_moving_points, true, &regions,
                                         &dynamic_regions);
      }
      row.regions = static_cast<std::size_t>(regions);
      row.dynamic_regions = static_cast<std::size_t>(dynamic_regions);
      if (dynamic_regions == 0) {
        return {};
      }
      expanded = expansion.apply(dynamic, frame.depth_m).expanded_mask;
      row.expansion_gpu_ms = expansion.graph().last_run_ms();
      dynamic_masks[frame.timestamp] = dynamic;
      return expanded;
    };
    const OdometryFrameResult r = odometry.track(frame.rgb, frame.depth_m);
    if (network && !segmented) {  // no mask was asked for: still collect the frame's result
      segmented = network->wait();
    }
    const auto track_end = Clock::now();
    removal_mask = nullptr;
    row.extract_ms = frontend.last_inner_extract_ms();
    row.removal_ms = frontend.last_removal_ms();
    row.match_ms = r.match_ms;
    row.ransac_ms = r.ransac_ms;
    row.track_ms = ms_between(track_start, track_end) - row.wait_ms;
    row.keypoints = frontend.last_kept().size() + frontend.last_removed().size();
    row.removed = frontend.last_removed().size();
    row.with_depth = r.with_depth;
    row.inliers = r.inliers;
    row.tracked = r.tracked;
    row.keyframe = r.keyframe;
    if (!frame.mask.empty()) {
      row.inliers_on_people = r.tracked ? inliers_on_mask(r, frame.mask) : 0;
      row.keypoints_on_people = keypoints_on_mask(frontend.last_kept(), frame.mask) +
                                keypoints_on_mask(frontend.last_removed(), frame.mask);
      row.person_pixels_share = static_cast<double>(cv::countNonZero(frame.mask)) /
                                static_cast<double>(frame.mask.total());
      summary.has_person_masks = true;
    }
    if (segmented) {
      row.segment_start_ms = ms_between(frame_start, segmented->start);
      row.segment_end_ms = ms_between(frame_start, segmented->end);
      row.segment_ms = row.segment_end_ms - row.segment_start_ms;
      row.segment_gpu_ms = segmented->gpu_ms;
      // Tracking work done while the network ran: [track_start, wait_start] against its span.
      const auto a = std::max(track_start, segmented->start);
      const auto b = std::min(wait_start, segmented->end);
      row.overlap_ms = b > a ? ms_between(a, b) : 0.0;
    }
    summary.tracked += r.tracked;
    summary.lost += r.lost;
    if (row.dynamic_regions > 0) {
      ++summary.frames_with_dynamic_regions;
    }
    summary.frames_tested_by_homography += row.moving_model == MotionModel::Homography;
    summary.frames_tested_by_fundamental += row.moving_model == MotionModel::Fundamental;
    estimate.push_back({frame.timestamp, r.world_from_camera});
    if (frame.T_world_camera) {
      truth.push_back({frame.timestamp, *frame.T_world_camera});
    }
    if (i % draw_every == draw_every / 2 && drawn.size() < options.feature_frames) {
      const cv::Mat picture = draw_kept_and_removed(
          frame.rgb, frontend.last_kept(), frontend.last_removed(), expanded, moving_points);
      util::write_file_atomic(out.path() / "features" / ("frame_" + std::to_string(i) + ".png"),
                              viz::encode_png(picture));
      drawn.push_back(picture);
      drawn_captions.push_back("frame " + std::to_string(i) + ": " +
                               std::to_string(frontend.last_kept().size()) + " kept, " +
                               std::to_string(frontend.last_removed().size()) + " removed, " +
                               std::to_string(moving_points.size()) + " moving points");
    }
    earlier_grays.push_back(gray);
    if (earlier_grays.size() > options.moving_baseline_frames) {
      earlier_grays.pop_front();
    }
    row.frame_ms = ms_between(frame_start, Clock::now());
    rows.push_back(row);
    progress.advance();
  }
  progress.finish();
  summary.frames = static_cast<std::uint32_t>(frames);
  summary.keyframes = static_cast<std::uint32_t>(odometry.keyframes());
  summary.flow_place = check_flow ? flow_place_name(check_flow->running()) : "-";
  summary.flow_requested = check_flow ? flow_place_name(check_flow->requested()) : "-";
  if (check_flow && check_flow->trials() > 0) {
    summary.flow_trials = check_flow->trials();
    summary.flow_trial_host_ms = check_flow->host_trial_ms();
    summary.flow_trial_gpu_ms = check_flow->gpu_trial_ms();
  }

  std::ostringstream csv;
  csv << "frame,timestamp,moving_check_ms,moving_corners_ms,moving_flow_ms,moving_models_ms,"
         "extract_ms,wait_ms,removal_ms,match_ms,ransac_ms,"
         "track_ms,segment_start_ms,segment_end_ms,segment_ms,segment_gpu_ms,overlap_ms,"
         "expansion_gpu_ms,frame_ms,corners,tracked_points,moving_model,moving_points,regions,"
         "dynamic_regions,keypoints,removed,with_depth,inliers,inliers_on_people,"
         "keypoints_on_people,person_pixels,tracked,keyframe\n";
  std::map<std::string, std::vector<double>> series;
  for (const FrameRow& w : rows) {
    csv << w.frame << "," << timestamp_name(w.timestamp) << "," << number(w.moving_check_ms) << ","
        << number(w.moving_corners_ms) << "," << number(w.moving_flow_ms) << ","
        << number(w.moving_models_ms) << "," << number(w.extract_ms) << "," << number(w.wait_ms)
        << "," << number(w.removal_ms) << "," << number(w.match_ms) << "," << number(w.ransac_ms)
        << "," << number(w.track_ms) << "," << number(w.segment_start_ms) << ","
        << number(w.segment_end_ms) << "," << number(w.segment_ms) << ","
        << number(w.segment_gpu_ms) << "," << number(w.overlap_ms) << ","
        << number(w.expansion_gpu_ms) << "," << number(w.frame_ms) << "," << w.corners << ","
        << w.tracked_points << "," << motion_model_name(w.moving_model) << "," << w.moving_points
        << "," << w.regions << "," << w.dynamic_regions << "," << w.keypoints << "," << w.removed
        << "," << w.with_depth << "," << w.inliers << ","
        << (w.inliers_on_people ? std::to_string(*w.inliers_on_people) : std::string()) << ","
        << (w.keypoints_on_people ? std::to_string(*w.keypoints_on_people) : std::string()) << ","
        << (w.person_pixels_share ? number(*w.person_pixels_share) : std::string()) << ","
        << w.tracked << "," << w.keyframe << "\n";
    if (w.inliers_on_people && w.inliers > 0) {
      const double share = static_cast<double>(*w.inliers_on_people) / w.inliers;
      series["share_on_people"].push_back(share);
      summary.frames_resting_on_people += share > 0.25;
    }
    if (w.keypoints_on_people && w.keypoints > 0) {
      series["keypoints_on_people"].push_back(static_cast<double>(*w.keypoints_on_people) /
                                              static_cast<double>(w.keypoints));
    }
    if (w.person_pixels_share) {
      series["person_pixels"].push_back(*w.person_pixels_share);
    }
    series["moving"].push_back(w.moving_check_ms);
    series["moving_corners"].push_back(w.moving_corners_ms);
    series["moving_flow"].push_back(w.moving_flow_ms);
    series["moving_models"].push_back(w.moving_models_ms);
    series["extract"].push_back(w.extract_ms);
    series["wait"].push_back(w.wait_ms);
    series["removal"].push_back(w.removal_ms);
    series["match"].push_back(w.match_ms);
    series["track"].push_back(w.track_ms);
    series["frame"].push_back(w.frame_ms);
    series["segment"].push_back(w.segment_ms);
    series["overlap"].push_back(w.overlap_ms);
    series["keypoints"].push_back(static_cast<double>(w.keypoints));
    series["removed"].push_back(static_cast<double>(w.removed));
    series["moving_points"].push_back(static_cast<double>(w.moving_points));
    if (w.tracked) {
      series["inliers"].push_back(static_cast<double>(w.inliers));
    }
  }
  const auto med = [&](const char* name) {
    return series[name].empty() ? 0.0 : util::median(series[name]);
  };
  summary.median_moving_check_ms = med("moving");
  summary.median_moving_corners_ms = med("moving_corners");
  summary.median_moving_flow_ms = med("moving_flow");
  summary.median_moving_models_ms = med("moving_models");
  summary.median_extract_ms = med("extract");
  summary.median_wait_ms = med("wait");
  summary.median_removal_ms = med("removal");
  summary.median_match_ms = med("match");
  summary.median_track_ms = med("track");
  summary.median_frame_ms = med("frame");
  summary.median_segment_ms = med("segment");
  summary.median_overlap_ms = med("overlap");
  summary.median_keypoints = med("keypoints");
  summary.median_removed = med("removed");
  summary.median_moving_points = med("moving_points");
  summary.median_inliers = med("inliers");
  summary.median_share_of_keypoints_on_people = med("keypoints_on_people");
  summary.median_share_of_pixels_on_people = med("person_pixels");
  for (const double share : series["share_on_people"]) {
    summary.mean_share_of_inliers_on_people += share / series["share_on_people"].size();
  }
  util::write_text_atomic(out.path() / "timings.csv", csv.str());
  write_tum_trajectory(out.path() / "trajectory.txt", estimate);
  if (truth.size() >= 3) {
    summary.evaluation = evaluate_trajectory(truth, estimate, {});
  }

  if (options.dense) {
    KfusionRunOptions filtered;
    filtered.quiet = options.quiet;
    filtered.max_frames = static_cast<std::uint32_t>(frames);
    filtered.dynamic_filter = options.expansion;
    if (!none) {
      filtered.segment_person = [&](const RgbdFrame& f) -> cv::Mat {
        cv::Mat probability;
        const auto it = dynamic_masks.find(f.timestamp);
        if (it == dynamic_masks.end()) {
          return cv::Mat::zeros(f.depth_m.size(), CV_32FC1);
        }
        it->second.convertTo(probability, CV_32F, 1.0 / 255.0);
        return probability;
      };
    }
    KfusionRunOptions unfiltered = filtered;
    unfiltered.segment_person = nullptr;
    const KfusionRunSummary with = run_kfusion(context, dataset, filtered, out.path() / "dense");
    const KfusionRunSummary without =
        run_kfusion(context, dataset, unfiltered, out.path() / "dense_unfiltered");
    summary.dense_evaluation = with.evaluation;
    summary.dense_unfiltered_evaluation = without.evaluation;
    Intrinsics k = *camera;
    k.width = first.rgb.cols;
    k.height = first.rgb.rows;
    const cv::Mat a = render_from_start(context, out.path() / "dense", k);
    const cv::Mat b = render_from_start(context, out.path() / "dense_unfiltered", k);
    summary.dense_png = viz::encode_png(viz::montage(
        {first.rgb, a, b},
        {"first frame", "final volume, dynamic filter on", "final volume, no filter"}, 3));
    util::write_file_atomic(out.path() / "dense_from_start.png", summary.dense_png);
  }
  summary.wall_s = ms_between(run_start, Clock::now()) / 1000.0;

  util::HtmlReport report("vkslam DS-SLAM report: " + dataset.name());
  report::add_device_section(report, context);
  report.section("Run");
  char line[1024];
  std::snprintf(
      line, sizeof(line),
      "%u frames, segmentation %s (precision %s); tracked %u, lost %u, %u keyframes; %.1f s wall. "
      "Dynamic person regions in %u frames. Median per frame: %.0f keypoints, %.0f removed, %.0f "
      "inliers, %.0f moving points of the moving-consistency check (%s test: distance over %.2f "
      "px; the homography's prediction decided in %u frames, the epipolar line in %u). "
      "With at least %d moving points on the person mask, every person region is removed, "
      "expanded by a %dx%d mean filter over %.2f.",
      summary.frames, summary.segmentation.c_str(), summary.precision.c_str(), summary.tracked,
      summary.lost, summary.keyframes, summary.wall_s, summary.frames_with_dynamic_regions,
      summary.median_keypoints, summary.median_removed, summary.median_inliers,
      summary.median_moving_points, motion_test_name(options.moving.test),
      options.moving.moving_threshold_px, summary.frames_tested_by_homography,
      summary.frames_tested_by_fundamental, options.min_moving_points, expansion.config().kernel_w,
      expansion.config().kernel_h, static_cast<double>(options.expansion.beta));
  report.paragraph(line);
  if (options.moving_baseline_frames > 1) {
    std::snprintf(line, sizeof(line),
                  "The moving-consistency check tracks the corners of the frame %u frames back "
                  "(fewer in the first frames) into each frame (--moving-baseline).",
                  options.moving_baseline_frames);
    report.paragraph(line);
  }
  if (options.moving_memory_frames > 0) {
    std::snprintf(line, sizeof(line),
                  "People seen moving stay dynamic for %u frames after the check last saw them "
                  "move (--moving-memory).",
                  options.moving_memory_frames);
    report.paragraph(line);
  }
  if (summary.has_person_masks) {
    std::snprintf(line, sizeof(line),
                  "Against the dataset's person masks (ground truth): people cover %.1f%% of a "
                  "frame's pixels and hold %.1f%% of its keypoints (medians); %.1f%% of a frame's "
                  "inliers lie on people on average, and %u frames have more than a quarter of "
                  "them there (their pose rests on people).",
                  100.0 * summary.median_share_of_pixels_on_people,
                  100.0 * summary.median_share_of_keypoints_on_people,
                  100.0 * summary.mean_share_of_inliers_on_people,
                  summary.frames_resting_on_people);
    report.paragraph(line);
  }
  const std::string flow_where = summary.flow_place == "gpu"
                                     ? "GPU (flow/lk_track)"
                                     : (summary.flow_place == "host" ? "host (OpenCV)" : "-");
  report.section("Time per frame (median, ms)");
  report.table(
      {"stage", "thread", "where", "median ms"},
      {{"moving-consistency check", "tracking", "host (OpenCV)",
        report::format_ms(summary.median_moving_check_ms)},
       {"- of it, corners (Harris)", "tracking", "host (OpenCV)",
        report::format_ms(summary.median_moving_corners_ms)},
       {"- of it, flow (pyramidal Lucas-Kanade)", "tracking", flow_where,
        report::format_ms(summary.median_moving_flow_ms)},
       {"- of it, H and F by RANSAC, distances", "tracking", "host (OpenCV)",
        report::format_ms(summary.median_moving_models_ms)},
       {"ORB extraction", "tracking", "GPU", report::format_ms(summary.median_extract_ms)},
       {"wait for the mask", "tracking", "-", report::format_ms(summary.median_wait_ms)},
       {"removal", "tracking", "host", report::format_ms(summary.median_removal_ms)},
       {"matching", "tracking", "GPU", report::format_ms(summary.median_match_ms)},
       {"tracking in all (no wait)", "tracking", "-", report::format_ms(summary.median_track_ms)},
       {"segmentation", "segmentation", network ? "GPU, own queue" : "-",
        report::format_ms(summary.median_segment_ms)},
       {"overlap of the two", "-", "-", report::format_ms(summary.median_overlap_ms)},
       {"frame", "-", "-", report::format_ms(summary.median_frame_ms)}});
  report.paragraph(
      "The network for frame k is submitted on a Vulkan context of its own (its own queue and "
      "fence) before frame k's tracking starts; tracking waits for its mask only after the "
      "moving-consistency check and ORB extraction. 'overlap' is the time both ran at once; "
      "timings.csv has every frame's start and end of the segmentation, relative to the frame's "
      "start.");
  if (summary.flow_requested == "auto") {
    std::snprintf(line, sizeof(line),
                  "The check's flow ran on the %s (--flow auto): over the first %zu checks, which "
                  "ran it in both places and used the host's tracks, its median was %.2f ms on "
                  "the host (OpenCV) and %.2f ms on the GPU (upload, graph and readback).%s",
                  summary.flow_place == "gpu" ? "GPU" : "host", summary.flow_trials,
                  summary.flow_trial_host_ms, summary.flow_trial_gpu_ms,
                  summary.flow_trials < CheckFlow::kTrials
                      ? " The run ended before the trial did: it stayed on the host."
                      : "");
    report.paragraph(line);
  }
  if (const vk::Graph* flow_graph = check_flow ? check_flow->graph() : nullptr) {
    report::add_graph_section(report, *flow_graph);
  }
  if (summary.evaluation) {
    report::add_accuracy_section(report, *summary.evaluation);
    summary.trajectory_png = viz::encode_png(
        viz::trajectory_plot(truth, estimate, summary.evaluation->T_gt_est, "DS-SLAM odometry"));
    report.image_png(summary.trajectory_png,
                     "Ground truth and the odometry trajectory aligned onto it (Umeyama)");
  }
  if (!drawn.empty()) {
    summary.features_png = viz::encode_png(viz::montage(drawn, drawn_captions, 2));
    report.section("Kept and removed features");
    report.image_png(summary.features_png,
                     "ORB features kept (green) and removed (red) inside the expanded dynamic "
                     "person regions (yellow outline); the moving-consistency check's moving "
                     "points (magenta crosses)");
  }
  if (!summary.dense_png.empty()) {
    report.section("Dense map (KinectFusion)");
    std::string text =
        "KinectFusion with the depth under the expanded dynamic masks zeroed "
        "(dense/) and without (dense_unfiltered/).";
    if (summary.dense_evaluation && summary.dense_unfiltered_evaluation) {
      text += " ATE RMSE " + number(summary.dense_evaluation->ate.rmse_m) + " m filtered, " +
              number(summary.dense_unfiltered_evaluation->ate.rmse_m) + " m unfiltered.";
    }
    report.paragraph(text);
    report.image_png(summary.dense_png, "The final volumes rendered from the first camera pose");
  }
  util::write_text_atomic(out.path() / "report.html", report.html());
  out.commit();
  return summary;
}

}  // namespace vkslam::slam::dsslam
