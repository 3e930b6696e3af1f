#pragma once
// Images mode: the world's landmarks as distinct textured patches in a room rendered through the
// synthetic renderer (src/pipelines/synth) from the robot's camera, and FB2 as the seed runs it on
// the host: FAST corners on the frame, the map's landmarks projected with the best particle's
// pose, each matched by ZMSSD of its first-sight patch against the corners near its projection;
// unmatched strong corners become new landmarks.
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "slam/fastslam/filter.hpp"
#include "slam/fastslam/world.hpp"

namespace vkslam::vk {
class Context;
}
namespace vkslam::synth {
class SyntheticRenderer;
struct Scene;
}  // namespace vkslam::synth

namespace vkslam::slam::fastslam {

struct FrontendConfig {
  std::uint32_t capacity = 320;  // landmark slots
  int fast_threshold = 20;
  int patch_radius = 5;  // ZMSSD patches are (2r+1)^2
  double search_radius_px = 30;
  double max_zmssd_per_pixel = 250;   // squared grey levels, after removing each patch's mean
  std::uint32_t target_matched = 14;  // new landmarks only while fewer are matched
  std::uint32_t max_new = 4;
  double new_spacing_px = 40;
};

// The renderer's scene for a world: its room, a light, and a thin textured patch at every landmark
// facing the room's centre.
synth::Scene landmark_scene(const World& world);

class ImageFrontend {
 public:
  ImageFrontend(vk::Context& context, const World& world, FrontendConfig config = {});
  ~ImageFrontend();

  std::uint32_t capacity() const { return config_.capacity; }
  // Renders the camera frame at the robot's true pose (the camera, not part of FB2's time).
  void render(const RobotPose& truth);
  const cv::Mat& gray() const { return gray_; }
  // FB2 for the filter: detection, projection and ZMSSD matching against the last frame.
  Associate associate();
  std::uint32_t landmarks_created() const { return next_slot_; }

 private:
  std::vector<Observation> match(const std::vector<Landmark>& best_map, const RobotPose& best);

  const World* world_;
  FrontendConfig config_;
  std::unique_ptr<synth::SyntheticRenderer> renderer_;
  std::uint32_t frame_ = 0;
  cv::Mat gray_;
  std::vector<cv::Mat> templates_;  // per slot, CV_32F, zero mean
  std::uint32_t next_slot_ = 0;
};

}  // namespace vkslam::slam::fastslam
