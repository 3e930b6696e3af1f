#pragma once
// The synthetic world's renderer: the runtime's first client. A two-node graph, recorded once
// and replayed per frame:
//   render_scene  (scene: Dram, frame parameters: Host) -> depth_m, cos_incidence: Channel,
//                                                          rgb, label: Dram
//   kinect_noise  (depth_m, cos_incidence: Channel)     -> depth_u16: Dram
#include <cstdint>
#include <glm/glm.hpp>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "pipelines/synth/world.hpp"
#include "vk/buffer.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::synth {

struct RenderedFrame {
  std::uint32_t index = 0;
  double timestamp = 0;
  glm::dmat4 world_from_camera{1.0};
  cv::Mat rgb_bgr;    // CV_8UC3
  cv::Mat depth_u16;  // CV_16UC1, 5000 per metre, 0 = no data
  cv::Mat mask;       // CV_8UC1, 255 where a person is the nearest surface
  cv::Mat person_id;  // CV_8UC1, 0 none, k = person k
};

// The GPU layout of the per-frame parameter buffer (std430, shaders/synth/*.comp).
struct FrameParams {
  float world_from_camera[16];  // column-major
  std::uint32_t frame_index;
  std::uint32_t capsule_count;
  std::uint32_t noise_on;
  std::uint32_t noise_seed;
};
struct GpuCapsule {
  float a_radius[4];
  float b_tag[4];
};

class SyntheticRenderer {
 public:
  SyntheticRenderer(vk::Context& context, const WorldConfig& config);
  // The same with a scene of the caller's (for worlds other than make_scene's room).
  SyntheticRenderer(vk::Context& context, const WorldConfig& config, Scene scene);

  // Frame i of the configured sequence (camera trajectory and people at t = i / fps).
  RenderedFrame render(std::uint32_t frame_index);
  // Any view of the scene: for tests, and for sequences that set their own poses.
  RenderedFrame render_view(std::uint32_t frame_index, const glm::dmat4& world_from_camera,
                            std::span<const Capsule> capsules);

  // Fills every output buffer with `word`, so a test sees any element the graph fails to write.
  void poison_outputs(std::uint32_t word);

  // The last view's noise-free depth (metres along z) and incidence cosines, as the GPU wrote them.
  std::vector<float> depth_m() const;
  std::vector<float> cos_incidence() const;

  const Scene& scene() const { return scene_; }
  const WorldConfig& config() const { return config_; }
  const vk::Graph& graph() const { return graph_; }
  std::uint32_t max_capsules() const { return max_capsules_; }

 private:
  WorldConfig config_;
  Scene scene_;
  std::uint32_t max_capsules_;
  std::size_t pixels_;
  vk::Kernel render_kernel_;
  vk::Kernel noise_kernel_;
  vk::Buffer scene_buffer_;
  vk::Buffer frame_buffer_;
  vk::Buffer depth_m_;
  vk::Buffer cos_incidence_;
  vk::Buffer rgb_;
  vk::Buffer label_;
  vk::Buffer depth_u16_;
  vk::Graph graph_;
};

// The GPU layout of the scene buffer: header then boxes.
std::vector<std::uint8_t> pack_scene(const Scene& scene);
std::vector<GpuCapsule> pack_capsules(std::span<const Capsule> capsules);

}  // namespace vkslam::synth
