#pragma once
// Off-screen renders of a saved TSDF volume: the options and the run shared by `vkslam render`
// (render_command.cpp) and tools/offscreen_render, so both take the same command line and write
// the same folder (kfusion::render_views, src/pipelines/kfusion/volume_renderer.hpp).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

namespace vkslam::cli {

struct RenderOptions {
  std::string volume;
  std::string out;
  std::string poses;
  std::uint32_t orbit = 0;
  double radius_m = 0;  // 0: fit the surface
  double elevation_deg = 20;
  std::string up;  // x,y,z; empty: the volume's -y
  std::uint32_t every = 1;
  std::uint32_t width = 640, height = 480;
  std::optional<double> fx, fy, cx, cy;  // none: ICL-NUIM's, scaled to the image size
  float near_m = 0.4f;
  float far_m = 0;  // 0: the farthest the volume gets
  std::string depth_range;
  std::string light = "camera";
  std::string light_position;
  bool keep_unobserved = false;
  bool turntable = false;
  bool depth16 = false;
  bool quiet = false;
  bool json = false;
  std::uint32_t bench = 0;

  void add_to(CLI::App& app);
  // Reads the volume and the poses, renders, prints the summary (or the bench). Throws
  // vkslam::Error naming the input that is wrong; nothing is written then.
  int run() const;
};

}  // namespace vkslam::cli
