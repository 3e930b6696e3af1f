#pragma once
// The synthetic world's options, shared by `vkslam synth` and `vkslam demo`.
#include <CLI/CLI.hpp>
#include <string>

#include "pipelines/synth/world.hpp"

namespace vkslam::cli {

struct WorldOptions {
  synth::WorldConfig config;
  std::string motion = "handheld";
  std::string people_action = "walking";
  std::string clothes = "striped";
  std::string walls = "patchwork";
  std::string noise = "on";
  double fx = 0, fy = 0, cx = -1, cy = -1;  // 0 / -1: ICL-NUIM's, scaled to the image size

  void add_to(CLI::App& app);
  // Resolves the names and the intrinsics; throws vkslam::Error for a bad combination.
  synth::WorldConfig resolve() const;
};

}  // namespace vkslam::cli
