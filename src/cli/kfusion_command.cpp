// `vkslam kfusion`: KinectFusion (SLAMBench's kernels on the graph runtime) over a dataset.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/command.hpp"
#include "cli/dataset_options.hpp"
#include "cli/number_list.hpp"
#include "slam/datasets/dataset.hpp"
#include "slam/dense/kfusion_run.hpp"
#include "slam/segmentation/model_segmenter.hpp"
#include "util/error.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

struct KfusionOptions {
  std::string dataset;
  std::string format = "auto";
  std::string out;
  std::string init_pose = "0.5,0.5,0";
  std::string pyramid = "10,5,4";
  std::string camera;
  std::string poses;
  std::string mask_dir;
  std::string filter_dynamic = "none";
  std::string model = "builtin:person";
  std::string precision = "fp32";
  std::string calibration;
  slam::KfusionRunOptions run;
  bool json = false;
};

// The network that finds the people for --filter-dynamic segment; int8 is calibrated on up to
// eight of the dataset's colour frames unless --calibration names a folder.
std::unique_ptr<slam::ModelSegmenter> make_segmenter(vk::Context& context,
                                                     const slam::Dataset& dataset,
                                                     const KfusionOptions& o) {
  slam::SegmentationModel model = slam::load_segmentation_model(o.model);
  if (!model.person()) {
    throw Error(o.model +
                ": the model has no person output (one channel or a person_class in "
                "its model card)");
  }
  if (!model.missing_card_notice.empty() && !o.run.quiet) {
    std::fprintf(stderr, "kfusion: note: %s\n", model.missing_card_notice.c_str());
  }
  const cnn::Precision precision =
      o.precision == "int8" ? cnn::Precision::Int8 : cnn::Precision::Fp32;
  std::vector<cv::Mat> calibration;
  if (precision == cnn::Precision::Int8) {
    if (!o.calibration.empty()) {
      calibration = slam::read_calibration_images(o.calibration);
    } else {
      const std::size_t n = std::min(dataset.size(), slam::kMaxCalibrationImages);
      for (std::size_t i = 0; i < n; ++i) {
        calibration.push_back(dataset.frame(i * dataset.size() / n).rgb);
      }
    }
  }
  return std::make_unique<slam::ModelSegmenter>(context, model, precision, std::move(calibration));
}

int run(KfusionOptions& o) {
  kfusion::KinectFusionConfig& c = o.run.config;
  const auto pos = parse_number_list(o.init_pose, 3, "--init-pose");
  c.initial_pos_factor = {static_cast<float>(pos[0]), static_cast<float>(pos[1]),
                          static_cast<float>(pos[2])};
  c.pyramid_iterations.clear();
  for (double it : parse_number_list(o.pyramid, 0, "--pyramid-levels")) {
    c.pyramid_iterations.push_back(static_cast<int>(it));
  }
  if (!o.camera.empty()) {
    const auto k = parse_number_list(o.camera, 4, "--camera");
    o.run.camera = kfusion::CameraK{static_cast<float>(k[0]), static_cast<float>(k[1]),
                                    static_cast<float>(k[2]), static_cast<float>(k[3])};
  }
  if (!o.poses.empty()) {
    o.run.poses = o.poses;
  }
  if (!o.mask_dir.empty()) {
    o.run.mask_dir = o.mask_dir;
  }
  o.run.filter_dynamic_with_dataset_masks = o.filter_dynamic == "mask";
  o.run.quiet = o.run.quiet || o.json;

  const auto dataset = slam::open_dataset(o.dataset, o.format);
  vk::Context context;
  std::unique_ptr<slam::ModelSegmenter> segmenter;
  if (o.filter_dynamic == "segment") {
    segmenter = make_segmenter(context, *dataset, o);
    o.run.segment_person = [&segmenter](const slam::RgbdFrame& frame) {
      return segmenter->segment(frame.rgb).person_probability;
    };
  }
  const slam::KfusionRunSummary s = slam::run_kfusion(context, *dataset, o.run, o.out);

  nlohmann::json j = {{"out", o.out},
                      {"frames", s.frames},
                      {"tracked", s.tracked},
                      {"lost", s.lost},
                      {"wall_s", s.wall_s},
                      {"median_frame_gpu_ms", s.median_frame_gpu_ms},
                      {"median_kernel_ms", s.median_kernel_ms},
                      {"mesh_vertices", s.mesh_vertices},
                      {"mesh_triangles", s.mesh_triangles},
                      {"device", context.info().name}};
  if (s.evaluation) {
    j["ate"] = {{"rmse", s.evaluation->ate.rmse_m},
                {"mean", s.evaluation->ate.mean_m},
                {"median", s.evaluation->ate.median_m},
                {"std", s.evaluation->ate.std_m}};
    j["rpe"] = {{"rmse", s.evaluation->rpe.rmse_m},
                {"mean", s.evaluation->rpe.mean_m},
                {"median", s.evaluation->rpe.median_m},
                {"std", s.evaluation->rpe.std_m}};
  }
  if (s.median_depth_error_m) {
    j["median_depth_error_m"] = *s.median_depth_error_m;
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf(
      "kfusion: %u frames, %u tracked, %u lost, %.1f s (%.2f frames/s), median GPU %.1f "
      "ms/frame on %s\n",
      s.frames, s.tracked, s.lost, s.wall_s, s.frames / s.wall_s, s.median_frame_gpu_ms,
      context.info().name.c_str());
  if (s.evaluation) {
    std::printf("ATE RMSE %.4f m, RPE RMSE %.4f m over %zu poses\n", s.evaluation->ate.rmse_m,
                s.evaluation->rpe.rmse_m, s.evaluation->ate.count);
  }
  if (s.median_depth_error_m) {
    std::printf("map vs input depth: median |error| %.2f mm\n", *s.median_depth_error_m * 1000);
  }
  std::printf("wrote %s/{trajectory.txt,timings.csv,volume.tsdf,mesh.ply,report.html,renders/}\n",
              o.out.c_str());
  return 0;
}

const Registration registration{{
    "kfusion",
    "KinectFusion (SLAMBench's kernels as one dataflow graph) over a TUM, ICL-NUIM or .raw dataset",
    [](CLI::App& app) {
      auto o = std::make_shared<KfusionOptions>();
      kfusion::KinectFusionConfig& c = o->run.config;
      add_dataset_options(app, o->dataset, o->format, o->out);
      app.add_option("--compute-size-ratio", c.compute_size_ratio, "Input size / compute size")
          ->check(CLI::Range(1u, 8u))
          ->capture_default_str();
      app.add_option("--volume-resolution", c.volume.resolution, "Voxels per side")
          ->check(CLI::Range(16u, 1024u))
          ->capture_default_str();
      app.add_option("--volume-size", c.volume.size_m, "Metres per side of the volume")
          ->check(CLI::Range(0.1f, 100.0f))
          ->capture_default_str();
      app.add_option("--init-pose", o->init_pose,
                     "First camera position as fractions of the volume size: x,y,z")
          ->capture_default_str();
      app.add_option("--tracking-rate", c.tracking_rate, "Track every N frames")
          ->check(CLI::Range(1u, 1000u))
          ->capture_default_str();
      app.add_option("--integration-rate", c.integration_rate, "Integrate every N frames")
          ->check(CLI::Range(1u, 1000u))
          ->capture_default_str();
      app.add_option("--rendering-rate", c.rendering_rate, "Render every N frames")
          ->check(CLI::Range(1u, 1000u))
          ->capture_default_str();
      app.add_option("--pyramid-levels", o->pyramid,
                     "ICP iterations per pyramid level, finest first")
          ->capture_default_str();
      app.add_option("--icp-threshold", c.icp_threshold, "ICP convergence threshold")
          ->check(CLI::Range(0.0, 1.0))
          ->capture_default_str();
      app.add_option("--mu", c.mu_m, "TSDF truncation distance in metres")
          ->check(CLI::Range(0.001f, 10.0f))
          ->capture_default_str();
      app.add_option("--camera", o->camera,
                     "fx,fy,cx,cy at the input size (default: the dataset's)");
      app.add_option("--poses", o->poses, "TUM trajectory: map at these poses, no tracking");
      app.add_option("--mask-dir", o->mask_dir,
                     "Folder of <timestamp>.png person masks: depth under them (expanded) is "
                     "zeroed");
      app.add_option("--filter-dynamic", o->filter_dynamic,
                     "none; mask: zero depth under the dataset's own person masks, expanded; "
                     "segment: under the people a network (--model) finds, expanded")
          ->check(CLI::IsMember({"none", "mask", "segment"}))
          ->capture_default_str();
      app.add_option("--model", o->model,
                     "--filter-dynamic segment: an .onnx/.tflite person model or a built-in")
          ->capture_default_str();
      app.add_option("--precision", o->precision, "--filter-dynamic segment: fp32 or int8")
          ->check(CLI::IsMember({"fp32", "int8"}))
          ->capture_default_str();
      app.add_option("--calibration", o->calibration,
                     "int8: a folder of images to calibrate on (default: 8 of the dataset's "
                     "frames)");
      auto& f = o->run.dynamic_filter;
      app.add_option("--mask-kernel", f.kernel_w,
                     "Side of the mean filter that expands person masks, pixels (kw = kh; 0: the "
                     "seed's 25 at 640 px wide, scaled to the depth map)")
          ->check(CLI::Range(0, 255))
          ->capture_default_str()
          ->each([&f](const std::string& v) { f.kernel_h = std::stoi(v); });
      app.add_option("--mask-threshold", f.beta,
                     "Expanded mask: a pixel is removed where the share of person pixels in its "
                     "window exceeds this")
          ->check(CLI::Range(0.0f, 0.999f))
          ->capture_default_str();
      app.add_option("--frames", o->run.max_frames, "Process at most N frames (0: all)")
          ->check(CLI::Range(0u, 10000000u));
      app.add_flag("--quiet", o->run.quiet, "No progress on stderr");
      app.add_flag("--json", o->json, "Print the summary as JSON");
      return [o] { return run(*o); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
