#pragma once
// One FastSLAM run over the simulated world, its outputs (trajectory.txt and groundtruth.txt in
// TUM format, map.ply, timings.csv, plot.png, summary.json) and the short episode `vkslam demo`
// can call.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "slam/fastslam/filter.hpp"
#include "slam/fastslam/world.hpp"

namespace vkslam::vk {
class Context;
}

namespace vkslam::slam::fastslam {

enum class ObservationMode { Measurements, Images };
ObservationMode parse_observation_mode(const std::string& name);  // throws vkslam::Error

struct EpisodeOptions {
  FilterConfig filter;
  std::uint32_t steps = 500;
  ObservationMode mode = ObservationMode::Measurements;
  bool progress = true;
};

struct EpisodeResult {
  std::vector<RobotPose> truth;     // steps + 1, the first the start
  std::vector<RobotPose> estimate;  // the same steps
  std::vector<StepTiming> timings;  // per step
  std::vector<Eigen::Vector3d> map_points;
  double rmse_m = 0;      // position RMSE over every step
  double distance_m = 0;  // travelled
  std::uint32_t resamples = 0;
  std::uint32_t particles = 0;
  double mean_matched = 0, mean_new = 0;  // landmarks a step
  std::string device;
  // Mean milliseconds a step of each block, FB1..FB6, and their sum.
  std::array<double, kBlocks> mean_fb_ms() const;
  double mean_total_ms() const;
};

EpisodeResult run_episode(vk::Context* context, const World& world, const EpisodeOptions& options);

// Writes every output into `folder` (which must exist); files are written atomically.
void write_episode(const std::filesystem::path& folder, const World& world,
                   const EpisodeResult& result);

// A top view of the room: true landmarks (grey), the best particle's map (blue), the true path
// (green) and the estimate (red).
cv::Mat episode_plot(const World& world, const EpisodeResult& result);

// For `vkslam demo`: a short episode on the built-in world into `folder` (created), returning the
// plot's path and a markdown table of the mean time per step of each block.
struct DemoEpisode {
  std::filesystem::path plot_png;
  std::string timing_table_md;
  double rmse_m = 0;
  double distance_m = 0;
};
DemoEpisode run_demo_episode(vk::Context& context, const std::filesystem::path& folder,
                             std::uint32_t particles = 256, std::uint32_t steps = 150);

}  // namespace vkslam::slam::fastslam
