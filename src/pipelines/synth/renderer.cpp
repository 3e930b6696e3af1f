#include "pipelines/synth/renderer.hpp"

#include <cmath>
#include <cstring>

#include "util/error.hpp"

namespace vkslam::synth {
namespace {

constexpr std::uint32_t kLocalSize = 8;
constexpr std::uint32_t kCapsulesPerPerson = 10;

vk::KernelDesc render_desc(const Camera& camera) {
  vk::KernelDesc desc;
  desc.shader = "synth/render_scene";
  desc.storage_buffers = 6;
  desc.workgroup_invocations = kLocalSize * kLocalSize;
  desc.spec.set(0, camera.width)
      .set(1, camera.height)
      .set(2, static_cast<float>(camera.fx))
      .set(3, static_cast<float>(camera.fy))
      .set(4, static_cast<float>(camera.cx))
      .set(5, static_cast<float>(camera.cy));
  return desc;
}

vk::KernelDesc noise_desc(const Camera& camera) {
  vk::KernelDesc desc;
  desc.shader = "synth/kinect_noise";
  desc.storage_buffers = 4;
  desc.workgroup_invocations = kLocalSize * kLocalSize;
  desc.spec.set(0, camera.width).set(1, camera.height);
  return desc;
}

void check_config(const WorldConfig& config) {
  const Camera& c = config.camera;
  if (c.width == 0 || c.height == 0 || c.width > 8192 || c.height > 8192) {
    throw Error("image size " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                " is out of range (1..8192)");
  }
  if (!(c.fx > 0) || !(c.fy > 0)) {
    throw Error("focal lengths must be positive");
  }
  if (config.people > 25) {
    throw Error("--people " + std::to_string(config.people) +
                ": at most 25 (person ids are 8-bit)");
  }
}

}  // namespace

std::vector<std::uint8_t> pack_scene(const Scene& scene) {
  std::vector<float> words;
  auto push4 = [&](float a, float b, float c, float d) { words.insert(words.end(), {a, b, c, d}); };
  push4(scene.room_size.x, scene.room_size.y, scene.room_size.z, 0);
  push4(scene.light.x, scene.light.y, scene.light.z, 0);
  std::uint32_t counts[4] = {static_cast<std::uint32_t>(scene.boxes.size()), scene.texture_seed,
                             scene.clothes == Clothes::Patterned ? 1u : 0u,
                             scene.walls == Walls::Plain ? 1u : 0u};
  float count_words[4];
  std::memcpy(count_words, counts, sizeof(counts));
  push4(count_words[0], count_words[1], count_words[2], count_words[3]);
  for (const SceneBox& b : scene.boxes) {
    push4(b.center.x, b.center.y, b.center.z, static_cast<float>(b.material));
    push4(b.half_extent.x, b.half_extent.y, b.half_extent.z, 0);
    push4(std::cos(b.yaw), std::sin(b.yaw), 0, 0);
  }
  std::vector<std::uint8_t> bytes(words.size() * 4);
  std::memcpy(bytes.data(), words.data(), bytes.size());
  return bytes;
}

std::vector<GpuCapsule> pack_capsules(std::span<const Capsule> capsules) {
  std::vector<GpuCapsule> out;
  for (const Capsule& c : capsules) {
    out.push_back({{c.a.x, c.a.y, c.a.z, c.radius},
                   {c.b.x, c.b.y, c.b.z, static_cast<float>(c.person * 8 + c.part)}});
  }
  return out;
}

SyntheticRenderer::SyntheticRenderer(vk::Context& context, const WorldConfig& config)
    : SyntheticRenderer(context, config, [&] {
        Scene scene = make_scene(config.seed);
        scene.clothes = config.clothes;
        scene.walls = config.walls;
        return scene;
      }()) {}

SyntheticRenderer::SyntheticRenderer(vk::Context& context, const WorldConfig& config, Scene scene)
    : config_((check_config(config), config)),
      scene_(std::move(scene)),
      max_capsules_(std::max(1u, config.people * kCapsulesPerPerson)),
      pixels_(std::size_t{config.camera.width} * config.camera.height),
      render_kernel_(context, render_desc(config.camera)),
      noise_kernel_(context, noise_desc(config.camera)),
      scene_buffer_(context, "synth scene", pack_scene(scene_).size(), vk::Tier::Dram),
      frame_buffer_(context, "synth frame parameters",
                    sizeof(FrameParams) + max_capsules_ * sizeof(GpuCapsule), vk::Tier::Host),
      depth_m_(context, "synth depth_m", pixels_ * 4, vk::Tier::Channel),
      cos_incidence_(context, "synth cos_incidence", pixels_ * 4, vk::Tier::Channel),
      rgb_(context, "synth rgb", pixels_ * 4, vk::Tier::Dram),
      label_(context, "synth label", pixels_ * 4, vk::Tier::Dram),
      depth_u16_(context, "synth depth_u16", pixels_ * 4, vk::Tier::Dram),
      graph_(context, "synth") {
  const std::vector<std::uint8_t> scene_bytes = pack_scene(scene_);
  scene_buffer_.upload(scene_bytes.data(), scene_bytes.size());
  frame_buffer_.fill(0);

  const vk::Groups groups{vk::groups_for(config_.camera.width, kLocalSize),
                          vk::groups_for(config_.camera.height, kLocalSize)};
  graph_.dispatch("synth/render_scene", render_kernel_, groups)
      .read(0, scene_buffer_)
      .read(1, frame_buffer_)
      .write(2, depth_m_)
      .write(3, cos_incidence_)
      .write(4, rgb_)
      .write(5, label_);
  graph_.dispatch("synth/kinect_noise", noise_kernel_, groups)
      .read(0, depth_m_)
      .read(1, cos_incidence_)
      .read(2, frame_buffer_, sizeof(FrameParams))
      .write(3, depth_u16_);
  graph_.record();
}

RenderedFrame SyntheticRenderer::render(std::uint32_t frame_index) {
  const double t = frame_index / config_.fps;
  const glm::dmat4 pose = camera_pose(scene_, config_.motion, t, config_.speed);
  const std::vector<Capsule> people =
      pose_people(scene_, config_.people, config_.people_action, t, config_.speed, config_.seed);
  RenderedFrame frame = render_view(frame_index, pose, people);
  frame.timestamp = config_.first_timestamp + t;
  return frame;
}

RenderedFrame SyntheticRenderer::render_view(std::uint32_t frame_index,
                                             const glm::dmat4& world_from_camera,
                                             std::span<const Capsule> capsules) {
  if (capsules.size() > max_capsules_) {
    throw Error("synth: " + std::to_string(capsules.size()) + " capsules, the renderer holds " +
                std::to_string(max_capsules_));
  }
  FrameParams params{};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      params.world_from_camera[c * 4 + r] = static_cast<float>(world_from_camera[c][r]);
    }
  }
  params.frame_index = frame_index;
  params.capsule_count = static_cast<std::uint32_t>(capsules.size());
  params.noise_on = config_.noise ? 1u : 0u;
  params.noise_seed = config_.seed;
  frame_buffer_.upload(&params, sizeof(params));
  const std::vector<GpuCapsule> packed = pack_capsules(capsules);
  frame_buffer_.upload(packed.data(), packed.size() * sizeof(GpuCapsule), sizeof(FrameParams));

  graph_.run();

  const int w = static_cast<int>(config_.camera.width);
  const int h = static_cast<int>(config_.camera.height);
  const std::vector<std::uint32_t> rgb = rgb_.download_as<std::uint32_t>(pixels_);
  const std::vector<std::uint32_t> label = label_.download_as<std::uint32_t>(pixels_);
  const std::vector<std::uint32_t> depth = depth_u16_.download_as<std::uint32_t>(pixels_);

  RenderedFrame frame;
  frame.index = frame_index;
  frame.world_from_camera = world_from_camera;
  frame.rgb_bgr.create(h, w, CV_8UC3);
  frame.depth_u16.create(h, w, CV_16UC1);
  frame.mask.create(h, w, CV_8UC1);
  frame.person_id.create(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    auto* bgr = frame.rgb_bgr.ptr<cv::Vec3b>(y);
    auto* d = frame.depth_u16.ptr<std::uint16_t>(y);
    auto* m = frame.mask.ptr<std::uint8_t>(y);
    auto* id = frame.person_id.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const std::uint32_t c = rgb[i];
      bgr[x] = cv::Vec3b(static_cast<std::uint8_t>((c >> 16) & 0xFF),
                         static_cast<std::uint8_t>((c >> 8) & 0xFF),
                         static_cast<std::uint8_t>(c & 0xFF));
      d[x] = static_cast<std::uint16_t>(depth[i]);
      id[x] = static_cast<std::uint8_t>(label[i]);
      m[x] = label[i] != 0 ? 255 : 0;
    }
  }
  return frame;
}

void SyntheticRenderer::poison_outputs(std::uint32_t word) {
  for (vk::Buffer* b : {&depth_m_, &cos_incidence_, &rgb_, &label_, &depth_u16_}) {
    b->fill(word);
  }
}

std::vector<float> SyntheticRenderer::depth_m() const {
  return depth_m_.download_as<float>(pixels_);
}

std::vector<float> SyntheticRenderer::cos_incidence() const {
  return cos_incidence_.download_as<float>(pixels_);
}

}  // namespace vkslam::synth
