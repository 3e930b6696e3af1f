#pragma once
// Runs KinectFusion over a dataset and writes what `vkslam kfusion` promises: trajectory.txt,
// timings.csv, renders/, volume.tsdf, mesh.ply and report.html, into a folder swapped in when
// complete.
#include <filesystem>
#include <functional>
#include <optional>

#include "pipelines/dynfilter/dynamic_filter.hpp"
#include "pipelines/kfusion/kinect_fusion.hpp"
#include "slam/datasets/dataset.hpp"
#include "slam/eval/evaluate.hpp"
#include "vk/context.hpp"

namespace vkslam::slam {

struct KfusionRunOptions {
  kfusion::KinectFusionConfig config;          // input size taken from the dataset
  std::optional<kfusion::CameraK> camera;      // else the dataset's intrinsics
  std::optional<std::filesystem::path> poses;  // map at these poses instead of tracking
  // Person masks, expanded and applied to the depth by the dynamic filter before KinectFusion
  // sees it: from a folder of <timestamp>.png, from the dataset's own mask/ folder, or a person
  // probability map that a segmentation network computes for the frame.
  std::optional<std::filesystem::path> mask_dir;
  bool filter_dynamic_with_dataset_masks = false;
  std::function<cv::Mat(const RgbdFrame&)> segment_person;
  dynfilter::DynamicFilterConfig dynamic_filter;  // the expansion
  std::uint32_t max_frames = 0;                   // 0: all
  std::uint32_t render_every = 0;  // write renders every N frames (0: the rendering rate)
  bool quiet = false;
};

struct KfusionRunSummary {
  std::uint32_t frames = 0;
  std::uint32_t tracked = 0;
  std::uint32_t lost = 0;  // frames tracking was attempted on and check_pose rejected
  double wall_s = 0;
  double median_frame_gpu_ms = 0;
  std::map<std::string, double> median_kernel_ms;
  std::optional<TrajectoryEvaluation> evaluation;  // against the dataset's ground truth
  std::optional<double> median_depth_error_m;      // --poses: raycast vs input depth
  std::size_t mesh_vertices = 0;                   // mesh.ply
  std::size_t mesh_triangles = 0;
  std::vector<std::uint8_t> last_render_png;  // depth, tracking and volume renders
  std::vector<std::uint8_t> trajectory_png;   // ground truth and estimate from above
  std::vector<std::uint8_t> map_png;          // the final volume from three orbit views
  std::vector<std::uint8_t> filtered_png;     // the last filtered frame: mask, expansion, depth
  double median_dynamic_filter_ms = 0;        // GPU time of the dynamic filter's graph a frame
};

KfusionRunSummary run_kfusion(vk::Context& context, const Dataset& dataset,
                              const KfusionRunOptions& options,
                              const std::filesystem::path& out_dir);

}  // namespace vkslam::slam
