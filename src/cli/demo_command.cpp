// `vkslam demo`: the main job on the built-in synthetic default. Renders a short dynamic
// sequence through the graph runtime, reads it back, and writes vkslam-out/report.html with the
// frames, depth, masks, a plan of the trajectories, the graph's timings and the FPGA model.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/command.hpp"
#include "cli/world_options.hpp"
#include "fpga/catalogue.hpp"
#include "slam/datasets/dataset.hpp"
#include "slam/datasets/image_io.hpp"
#include "slam/dense/kfusion_run.hpp"
#include "slam/dsslam/dsslam_run.hpp"
#include "slam/fastslam/episode.hpp"
#include "slam/features/orbvo_run.hpp"
#include "slam/features/vulkan_frontend.hpp"
#include "slam/report/sections.hpp"
#include "slam/segmentation/model_segmenter.hpp"
#include "slam/segmentation/segmentation_run.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "slam/viz/viz.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/html_report.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

namespace fs = std::filesystem;
namespace viz = slam::viz;

struct DemoOptions {
  WorldOptions world;
  std::string out = "vkslam-out";
};

std::vector<viz::Footprint> footprints(const synth::Scene& scene) {
  std::vector<viz::Footprint> out;
  for (const synth::SceneBox& b : scene.boxes) {
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    viz::Footprint f;
    for (auto [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const double x = sx * b.half_extent.x, y = sy * b.half_extent.y;
      f.corners.emplace_back(b.center.x + c * x - s * y, b.center.y + s * x + c * y);
    }
    out.push_back(f);
  }
  return out;
}

cv::Mat trajectory_plan(const synth::SyntheticRenderer& renderer) {
  const synth::WorldConfig& config = renderer.config();
  const synth::Scene& scene = renderer.scene();
  viz::Path camera{"camera", {}, cv::Scalar(200, 80, 20), {}};
  std::vector<viz::Path> people;
  const cv::Scalar palette[] = {
      {40, 40, 220}, {40, 160, 40}, {0, 140, 230}, {170, 40, 170}, {120, 120, 0}};
  for (std::uint32_t k = 0; k < config.people; ++k) {
    people.push_back({"person " + std::to_string(k + 1), {}, palette[k % 5], {}});
  }
  for (std::uint32_t i = 0; i < config.frames; ++i) {
    const double t = i / config.fps;
    const glm::dmat4 pose = synth::camera_pose(scene, config.motion, t, config.speed);
    camera.points.emplace_back(pose[3].x, pose[3].y);
    const Eigen::Vector2d forward(pose[2].x, pose[2].y);
    camera.headings.push_back(forward.norm() > 1e-9 ? forward.normalized() : forward);
    const auto capsules = synth::pose_people(scene, config.people, config.people_action, t,
                                             config.speed, config.seed);
    for (const synth::Capsule& c : capsules) {
      if (c.part == synth::kTorso) {
        people[c.person - 1].points.emplace_back(c.a.x, c.a.y);
      }
    }
  }
  std::vector<viz::Path> paths{camera};
  paths.insert(paths.end(), people.begin(), people.end());
  return viz::top_down_plan({0, 0}, {scene.room_size.x, scene.room_size.y}, footprints(scene),
                            paths, 900, "Top view: room, furniture, camera and people paths");
}

// Debian's python3-skimage ships these photographs: one of a person to segment, the others (no
// one in them but the cameraman) to calibrate int8 on.
const fs::path kPhotoDir = "/usr/lib/python3/dist-packages/skimage/data";
constexpr const char* kPersonPhoto = "astronaut.png";
constexpr const char* kCalibrationPhotos[] = {"camera.png", "coffee.png", "chelsea.png",
                                              "motorcycle_left.png"};

double person_iou(const cv::Mat& a, const cv::Mat& b) {
  const double both = cv::countNonZero(a & b);
  const double either = cv::countNonZero(a | b);
  return either > 0 ? both / either : 1.0;
}

// MediaPipe's selfie segmentation on a photograph, in fp32 and in int8; the section says why when
// the model (fetched at set-up) or the photograph is missing.
void segment_photograph(vk::Context& context, util::HtmlReport& report, const fs::path& out_dir) {
  report.section("Segmentation of a photograph");
  try {
    const fs::path photo_path = kPhotoDir / kPersonPhoto;
    const cv::Mat photo = slam::read_image(photo_path, cv::IMREAD_COLOR);
    const slam::SegmentationModel model = slam::load_segmentation_model("builtin:selfie");
    slam::ModelSegmenter fp32(context, model);
    const cv::Mat mask_fp32 = slam::person_mask(fp32.segment(photo), model);
    std::vector<fs::path> calibration_paths;
    for (const char* name : kCalibrationPhotos) {
      calibration_paths.push_back(kPhotoDir / name);
    }
    slam::ModelSegmenter int8(context, model, cnn::Precision::Int8,
                              slam::read_calibration_images(calibration_paths));
    const cv::Mat mask_int8 = slam::person_mask(int8.segment(photo), model);
    const double agree = 1.0 - static_cast<double>(cv::countNonZero(mask_fp32 != mask_int8)) /
                                   static_cast<double>(mask_fp32.total());
    const cv::Mat overlays = viz::montage(
        {slam::mask_overlay(photo, mask_fp32, false), slam::mask_overlay(photo, mask_int8, false)},
        {"fp32 person mask", "int8 person mask"}, 2);
    const auto png = viz::encode_png(overlays);
    util::write_file_atomic(out_dir / "segmentation_photo.png", png);
    char line[640];
    std::snprintf(line, sizeof(line),
                  "%s on %s (%dx%d; python3-skimage), imported from TFLite into vkslam's CNN "
                  "runtime: %.1f ms GPU in fp32, %.1f ms in the DS-SLAM seed's 8-bit dynamic "
                  "fixed point (calibrated on %zu other photographs, fused modes); the two "
                  "masks agree on %.2f%% of the pixels.",
                  model.description.c_str(), kPersonPhoto, photo.cols, photo.rows,
                  fp32.last_gpu_ms(), int8.last_gpu_ms(), calibration_paths.size(), 100 * agree);
    report.paragraph(line);
    report.image_png(png, "The person MediaPipe's network finds, fp32 and int8");
  } catch (const Error& e) {
    report.paragraph(std::string("Skipped: ") + e.what());
  }
}

// The synthetic world's person network on every frame (fp32), its masks against the world's
// ground truth; they feed KinectFusion's dynamic filter through `segment_person`.
struct SequenceSegmentation {
  std::unique_ptr<slam::ModelSegmenter> segmenter;
  std::vector<double> iou;
  std::vector<double> gpu_ms;
  cv::Mat overlay;  // a frame with people in it, the network's mask over it
  std::size_t frames = 0;
};

int run(const DemoOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const synth::WorldConfig config = options.world.resolve();
  vk::Context context;
  util::StagedDirectory out(options.out);
  std::printf("vkslam demo on %s: rendering %u synthetic frames with %u people\n",
              context.info().name.c_str(), config.frames, config.people);

  synth::SyntheticRenderer renderer(context, config);
  const fs::path sequence_dir = out.path() / "synthetic";
  const slam::SyntheticSequenceStats stats =
      slam::write_synthetic_sequence(renderer, sequence_dir, false);

  // Read the sequence back as a user's tools would.
  const auto dataset = slam::open_dataset(sequence_dir);
  std::vector<cv::Mat> tiles;
  std::vector<std::string> captions;
  const std::size_t n = dataset->size();
  for (std::size_t i : {std::size_t{0}, n / 2, n - 1}) {
    const slam::RgbdFrame frame = dataset->frame(i);
    tiles.push_back(frame.rgb);
    tiles.push_back(viz::depth_colormap(frame.depth_m, 7.0));
    tiles.push_back(viz::label_overlay(frame.rgb, frame.person_id));
    captions.push_back("frame " + std::to_string(i) + ": RGB");
    captions.push_back("depth (0-7 m, black = no data)");
    captions.push_back("person masks");
  }
  const cv::Mat frames = viz::montage(tiles, captions, 3);
  const cv::Mat plan = trajectory_plan(renderer);
  const std::vector<std::uint8_t> frames_png = viz::encode_png(frames);
  const std::vector<std::uint8_t> plan_png = viz::encode_png(plan);
  util::write_file_atomic(out.path() / "frames.png", frames_png);
  util::write_file_atomic(out.path() / "plan.png", plan_png);

  util::HtmlReport report("vkslam demo report");
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof(date), "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  report.paragraph(std::string("Written ") + date +
                   " by `vkslam demo`: the built-in synthetic dynamic scene, rendered by "
                   "compute shaders through vkslam's dataflow-graph runtime.");
  slam::report::add_device_section(report, context);

  report.section("Synthetic RGB-D world");
  char summary[512];
  std::snprintf(summary, sizeof(summary),
                "%u frames at %ux%u (fx %.1f, fy %.1f, cx %.1f, cy %.1f), %u people %s, camera "
                "motion '%s', depth noise %s, seed %u. Written as a TUM RGB-D folder "
                "(synthetic/) in %.1f s: %.1f frames/s including PNG encoding.",
                config.frames, config.camera.width, config.camera.height, config.camera.fx,
                config.camera.fy, config.camera.cx, config.camera.cy, config.people,
                synth::people_action_name(config.people_action), synth::motion_name(config.motion),
                config.noise ? "on" : "off", config.seed, stats.wall_s,
                stats.frames / stats.wall_s);
  report.paragraph(summary);
  report.image_png(frames_png,
                   "Frames read back through the TUM reader: colour, depth and "
                   "the person masks (each person its own colour)");
  report.image_png(plan_png,
                   "The room from above with the camera's path (ticks: viewing "
                   "direction) and the people's paths");
  slam::report::add_graph_section(report, renderer.graph());

  // KinectFusion on the same sequence, the people's depth removed with the world's masks.
  slam::KfusionRunOptions kfusion;
  kfusion.config.compute_size_ratio =
      config.camera.width % 2 == 0 && config.camera.height % 2 == 0 ? 2 : 1;
  kfusion.config.integration_rate = 1;
  SequenceSegmentation people;
  people.segmenter = std::make_unique<slam::ModelSegmenter>(
      context, slam::load_segmentation_model("builtin:person"));
  kfusion.segment_person = [&people](const slam::RgbdFrame& frame) {
    const cnn::Segmentation s = people.segmenter->segment(frame.rgb);
    people.gpu_ms.push_back(people.segmenter->last_gpu_ms());
    const cv::Mat mask = slam::person_mask(s, people.segmenter->model());
    if (!frame.mask.empty() && cv::countNonZero(frame.mask) > 0) {
      people.iou.push_back(person_iou(mask, frame.mask > 0));
      if (people.overlay.empty() || people.frames == 10) {
        people.overlay = slam::mask_overlay(frame.rgb, mask, false);
      }
    }
    ++people.frames;
    return s.person_probability;
  };
  const slam::KfusionRunSummary kf =
      slam::run_kfusion(context, *dataset, kfusion, out.path() / "kfusion");
  report.section("People found by the person network");
  char seg_line[640];
  std::snprintf(seg_line, sizeof(seg_line),
                "%s (tools/train_person_model.py; models/person) on each of the %zu frames: a "
                "median %.1f ms of GPU a frame; person IoU against the world's ground-truth "
                "masks %.3f (median over the %zu frames with people in view). Its masks go "
                "through the dynamic filter (a 25x25 mean filter, threshold 0.1: eq. 4-6) before "
                "KinectFusion sees the depth.",
                people.segmenter->model().description.c_str(), people.frames,
                util::median(people.gpu_ms), people.iou.empty() ? 0.0 : util::median(people.iou),
                people.iou.size());
  report.paragraph(seg_line);
  if (!people.overlay.empty()) {
    report.image_png(viz::encode_png(people.overlay), "The network's person mask on a frame");
  }
  if (!kf.filtered_png.empty()) {
    report.image_png(kf.filtered_png,
                     "The dynamic filter: the network's person map, the expanded mask over the "
                     "depth, and the depth KinectFusion integrates");
  }
  std::vector<std::vector<std::string>> anchors;
  for (const fpga::PublishedTime& t : fpga::published_times()) {
    anchors.push_back({t.node, t.platform, t.setting, slam::report::format_ms(t.time_ms),
                       t.seed + ", " + t.reference});
  }
  report.paragraph("The seeds' published times for their networks on other platforms:");
  report.table({"network", "platform", "setting", "ms", "source"}, anchors);
  segment_photograph(context, report, out.path());
  report.section("KinectFusion on the sequence");
  char kf_line[512];
  std::snprintf(kf_line, sizeof(kf_line),
                "SLAMBench's KinectFusion kernels as Vulkan graphs (compute-size ratio %u, "
                "256^3 volume over 4.8 m, integration every frame), the depth under the person "
                "network's expanded masks zeroed first (the dynamic-filtering seed's eq. 6). %u "
                "frames, %u tracked, "
                "%u lost; median GPU time %.1f ms a frame. Full report: kfusion/report.html.",
                kfusion.config.compute_size_ratio, kf.frames, kf.tracked, kf.lost,
                kf.median_frame_gpu_ms);
  report.paragraph(kf_line);
  if (kf.evaluation) {
    const auto& e = *kf.evaluation;
    slam::report::add_accuracy_section(report, e);
  }
  if (!kf.trajectory_png.empty()) {
    report.image_png(kf.trajectory_png, "KinectFusion's trajectory aligned onto the ground truth");
  }
  if (!kf.map_png.empty()) {
    report.image_png(kf.map_png, "KinectFusion's final volume from outside (shaded)");
  }
  if (!kf.last_render_png.empty()) {
    report.image_png(kf.last_render_png,
                     "KinectFusion's last render: input depth, tracking result, volume");
  }

  // ORB on the GPU (the HiLo seed's extractor, bit-identical to cv::ORB) and RGB-D feature
  // odometry on the same sequence.
  slam::VulkanOrbFrontend orb(context);
  cv::Mat first_gray;
  cv::cvtColor(dataset->frame(0).rgb, first_gray, cv::COLOR_BGR2GRAY);
  const slam::Features first = orb.extract(first_gray);
  cv::Mat drawn;
  cv::drawKeypoints(first_gray, first.keypoints, drawn, cv::Scalar(0, 255, 0),
                    cv::DrawMatchesFlags::DRAW_RICH_KEYPOINTS);
  slam::OrbvoRunOptions orbvo_options;
  const slam::OrbvoRunSummary vo =
      slam::run_orbvo(orb, *dataset, orbvo_options, out.path() / "orbvo", &context);
  report.section("ORB features and RGB-D odometry");
  char vo_line[512];
  std::snprintf(vo_line, sizeof(vo_line),
                "The ORB extractor on the GPU (pyramid, FAST, Harris, orientation, rotated BRIEF; "
                "the same keypoints and descriptors as cv::ORB) and the GPU Hamming matcher, then "
                "3-point RANSAC and Umeyama on the depth: %u frames, %u tracked, %u lost, %u "
                "keyframes, median %.0f keypoints and %.0f inliers, extraction %.1f ms a frame. "
                "Full report: orbvo/report.html.",
                vo.frames, vo.tracked, vo.lost, vo.keyframes, vo.median_keypoints,
                vo.median_inliers, vo.median_extract_ms);
  report.paragraph(vo_line);
  report.image_png(slam::viz::encode_png(drawn),
                   std::to_string(first.keypoints.size()) +
                       " ORB keypoints of the first frame (circle: size, line: angle)");
  if (vo.evaluation) {
    char accuracy[128];
    std::snprintf(accuracy, sizeof(accuracy), "ATE RMSE %.1f mm, RPE RMSE %.1f mm over %zu poses.",
                  vo.evaluation->ate.rmse_m * 1000, vo.evaluation->rpe.rmse_m * 1000,
                  vo.evaluation->ate.count);
    report.paragraph(accuracy);
  }
  if (!vo.trajectory_png.empty()) {
    report.image_png(vo.trajectory_png, "The odometry's trajectory aligned onto the ground truth");
  }
  if (!vo.matches_png.empty()) {
    report.image_png(vo.matches_png, "A frame's matches to its keyframe (inliers of RANSAC)");
  }

  // DS-SLAM on a short walking sequence (two people in patterned clothes pacing close to the
  // camera in a room with plain walls, as the table's): the odometry without filtering and with
  // the person network's masks, side by side.
  synth::WorldConfig walking = config;
  // 90 frames at 320x240 for a full demo; a small demo (the tests') keeps its own small frames.
  walking.frames = config.frames >= 30 ? 90 : 10;
  walking.people = 2;
  walking.motion = synth::Motion::Xyz;
  walking.people_action = synth::PeopleAction::Pacing;
  walking.clothes = synth::Clothes::Patterned;
  walking.walls = synth::Walls::Plain;
  if (config.camera.width >= 320 && config.camera.height >= 240) {
    walking.camera = {481.2 / 2, 480.0 / 2, 159.5, 119.5, 320, 240};
  }
  slam::write_synthetic_sequence(context, walking, out.path() / "dsslam" / "walking", true);
  const auto walking_dataset = slam::open_dataset(out.path() / "dsslam" / "walking");
  slam::dsslam::DsslamRunOptions ds;
  ds.quiet = true;
  ds.segmentation = "none";
  const slam::dsslam::DsslamRunSummary ds_none =
      slam::dsslam::run_dsslam(*walking_dataset, ds, out.path() / "dsslam" / "none", &context);
  ds.segmentation = "oracle";
  const slam::dsslam::DsslamRunSummary ds_oracle =
      slam::dsslam::run_dsslam(*walking_dataset, ds, out.path() / "dsslam" / "oracle", &context);
  ds.segmentation = "builtin:person";
  const slam::dsslam::DsslamRunSummary ds_net =
      slam::dsslam::run_dsslam(*walking_dataset, ds, out.path() / "dsslam" / "network", &context);
  report.section("DS-SLAM in a dynamic scene");
  {
    const auto ate = [](const slam::dsslam::DsslamRunSummary& r) {
      return r.evaluation ? r.evaluation->ate.rmse_m : 0.0;
    };
    char ds_line[768];
    std::snprintf(
        ds_line, sizeof(ds_line),
        "%u frames at %ux%u of two people in patterned clothes pacing close to the camera, in "
        "a room with plain walls (xyz motion). ORB odometry without filtering: ATE RMSE %.1f mm; "
        "with DS-SLAM's moving-consistency check and the world's person masks: %.1f mm; with the "
        "person network's masks (run on a second queue in parallel with tracking, median overlap "
        "%.1f of %.1f ms): %.1f mm, median %.0f of %.0f features removed. Full reports: "
        "dsslam/{none,oracle,network}/report.html.",
        ds_net.frames, walking.camera.width, walking.camera.height, ate(ds_none) * 1000,
        ate(ds_oracle) * 1000, ds_net.median_overlap_ms, ds_net.median_segment_ms,
        ate(ds_net) * 1000, ds_net.median_removed, ds_net.median_keypoints);
    report.paragraph(ds_line);
    if (!ds_none.trajectory_png.empty() && !ds_oracle.trajectory_png.empty() &&
        !ds_net.trajectory_png.empty()) {
      const cv::Mat a = cv::imdecode(ds_none.trajectory_png, cv::IMREAD_COLOR);
      cv::Mat b = cv::imdecode(ds_oracle.trajectory_png, cv::IMREAD_COLOR);
      cv::Mat c = cv::imdecode(ds_net.trajectory_png, cv::IMREAD_COLOR);
      cv::resize(b, b, a.size());
      cv::resize(c, c, a.size());
      report.image_png(
          slam::viz::encode_png(slam::viz::montage(
              {a, b, c}, {"no filtering", "DS-SLAM, world's masks", "DS-SLAM, network"}, 3)),
          "The walking sequence's odometry without (left) and with DS-SLAM filtering");
    }
    if (!ds_net.features_png.empty()) {
      report.image_png(ds_net.features_png,
                       "Features kept (green) and removed (red) in the expanded dynamic regions");
    }
  }

  // FastSLAM 2.0's functional blocks over all particles, on its own simulated room.
  const slam::fastslam::DemoEpisode episode =
      slam::fastslam::run_demo_episode(context, out.path() / "fastslam");
  report.section("FastSLAM 2.0");
  char fs_line[512];
  std::snprintf(fs_line, sizeof(fs_line),
                "The FastSLAM seed's functional blocks FB1, FB3-FB6 as kernels over 256 particles "
                "(FB2, the association, on the host) for 150 steps of a differential-drive robot "
                "in the simulated room: trajectory RMSE %.1f cm over %.1f m travelled. Outputs: "
                "fastslam/ (trajectory, map PLY, timings).",
                episode.rmse_m * 100, episode.distance_m);
  report.paragraph(fs_line);
  report.image_png(util::read_file(episode.plot_png),
                   "Estimated and true paths with the landmarks of the best particle");
  report.preformatted(episode.timing_table_md);

  std::map<std::string, double> measured = vo.median_kernel_ms;
  for (const vk::NodeTiming& t : renderer.graph().timings()) {
    measured[t.name] = t.median_ms;
  }
  for (const auto& [kernel, ms] : kf.median_kernel_ms) {
    measured["kfusion/" + kernel] = ms;
  }
  measured["kfusion/frame"] = kf.median_frame_gpu_ms;
  slam::report::add_fpga_section(report, measured);
  report.paragraph(
      "Vulkan times are medians per frame on this device from GPU timestamps. The synthetic "
      "renderer has no FPGA design (it is the test data of every pipeline).");
  util::write_text_atomic(out.path() / "report.html", report.html());
  out.commit();

  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s/report.html, frames.png, plan.png and synthetic/ (TUM RGB-D) in %.1f s\n",
              options.out.c_str(), wall_s);
  std::printf("render_scene %.1f ms, kinect_noise %.1f ms per frame on %s\n", stats.render_scene_ms,
              stats.kinect_noise_ms, context.info().name.c_str());
  std::printf("kinectfusion: %u frames, %u tracked, %u lost, median GPU %.1f ms a frame", kf.frames,
              kf.tracked, kf.lost, kf.median_frame_gpu_ms);
  if (kf.evaluation) {
    std::printf(", ATE RMSE %.1f mm", kf.evaluation->ate.rmse_m * 1000);
  }
  std::printf("; kfusion/ has its report, trajectory, volume.tsdf and mesh.ply\n");
  std::printf(
      "orb odometry: %u frames, %u tracked, %u lost, median %.0f keypoints, %.1f ms "
      "extraction a frame",
      vo.frames, vo.tracked, vo.lost, vo.median_keypoints, vo.median_extract_ms);
  if (vo.evaluation) {
    std::printf(", ATE RMSE %.1f mm", vo.evaluation->ate.rmse_m * 1000);
  }
  std::printf("; orbvo/ has its report and trajectory\n");
  if (ds_none.evaluation && ds_net.evaluation) {
    std::printf(
        "dsslam (walking, %u frames): ATE RMSE %.1f mm without filtering, %.1f mm with the "
        "world's masks, %.1f mm with the person network; dsslam/ has the runs\n",
        walking.frames, ds_none.evaluation->ate.rmse_m * 1000,
        ds_oracle.evaluation ? ds_oracle.evaluation->ate.rmse_m * 1000 : 0.0,
        ds_net.evaluation->ate.rmse_m * 1000);
  }
  if (!people.iou.empty()) {
    std::printf("person network: median IoU %.3f against the world's masks over %zu frames\n",
                util::median(people.iou), people.iou.size());
  }
  std::printf(
      "fastslam: 256 particles, 150 steps, RMSE %.1f cm over %.1f m; fastslam/ has its "
      "outputs\n",
      episode.rmse_m * 100, episode.distance_m);
  return 0;
}

const Registration registration{{
    "demo",
    "The main job: render a synthetic dynamic RGB-D sequence and write vkslam-out/report.html",
    [](CLI::App& app) {
      auto options = std::make_shared<DemoOptions>();
      options->world.config.frames = 30;
      app.add_option("--out", options->out, "Output folder")->capture_default_str();
      options->world.add_to(app);
      return [options] { return run(*options); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
