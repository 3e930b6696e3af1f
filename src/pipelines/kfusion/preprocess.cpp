#include "pipelines/kfusion/preprocess.hpp"

#include <cmath>
#include <span>

#include "util/error.hpp"

namespace vkslam::kfusion {
namespace {

// Workgroup shapes (spec constants 0 and 1 of every shader here). Lavapipe runs a workgroup on one
// thread, 8 lanes along x; at 320x240 the shapes from 8x8 to 128x1 measured within noise of each
// other on one lavapipe thread, so rows of 64 along x, and 8x8 for the 2D stencil of normals.
struct LocalSize {
  std::uint32_t x, y;
};
constexpr LocalSize kPointwiseLocal{64, 1};  // mm2meters, depth2vertex, half_sample
// bilateral_filter: each invocation filters kBilateralRows pixels, one above the other.
constexpr LocalSize kBilateralLocal{64, 1};
constexpr std::uint32_t kBilateralRows = 2;  // bilateral_filter.comp's ROWS
constexpr LocalSize kNormalLocal{8, 8};      // vertex2normal

constexpr std::uint32_t kMaxSide = 16384;

void check_size(ImageSize size, const char* what) {
  if (size.width == 0 || size.height == 0 || size.width > kMaxSide || size.height > kMaxSide) {
    throw Error(std::string(what) + ": image size " + std::to_string(size.width) + "x" +
                std::to_string(size.height) + " is out of range (1.." + std::to_string(kMaxSide) +
                ")");
  }
}

vk::Groups groups_over(ImageSize size, LocalSize local) {
  return {vk::groups_for(size.width, local.x), vk::groups_for(size.height, local.y), 1};
}

}  // namespace

ImageSize compute_size(ImageSize input, std::uint32_t ratio) {
  check_size(input, "depth input");
  if (ratio == 0 || input.width % ratio != 0 || input.height % ratio != 0) {
    throw Error("compute-size ratio " + std::to_string(ratio) + " does not divide the input " +
                std::to_string(input.width) + "x" + std::to_string(input.height));
  }
  return {input.width / ratio, input.height / ratio};
}

std::vector<ImageSize> pyramid_sizes(ImageSize level0, int levels) {
  check_size(level0, "pyramid level 0");
  if (levels < 1 || levels > 8) {
    throw Error("pyramid of " + std::to_string(levels) + " levels: 1 to 8 are supported");
  }
  std::vector<ImageSize> sizes{level0};
  for (int l = 1; l < levels; ++l) {
    const ImageSize half{sizes.back().width / 2, sizes.back().height / 2};
    if (half.width == 0 || half.height == 0) {
      throw Error("pyramid level " + std::to_string(l) + " of a " + std::to_string(level0.width) +
                  "x" + std::to_string(level0.height) + " image would be empty");
    }
    sizes.push_back(half);
  }
  return sizes;
}

CameraK camera_at_level(const CameraK& k, int level) {
  const float s = 1.0f / static_cast<float>(1 << level);
  return {k.fx * s, k.fy * s, k.cx * s, k.cy * s};
}

ImageSize padded_size(ImageSize compute) {
  return {compute.width + 2 * kDepthPad, compute.height + 2 * kDepthPad};
}

std::array<float, 2 * kBilateralRadius + 1> bilateral_gaussian(float delta) {
  if (!(delta > 0)) {
    throw Error("bilateral filter: the spatial delta must be positive");
  }
  std::array<float, 2 * kBilateralRadius + 1> g{};
  for (int i = 0; i < static_cast<int>(g.size()); ++i) {
    const float x = static_cast<float>(i - kBilateralRadius);
    g[i] = std::exp(-(x * x) / (2 * delta * delta));
  }
  return g;
}

// ---- mm2meters ----------------------------------------------------------------------------------

std::size_t depth_raw_bytes(ImageSize input) {
  return (input.pixels() + 1) / 2 * 4;
}

vk::KernelDesc mm2meters_desc(ImageSize input, std::uint32_t ratio) {
  const ImageSize out = compute_size(input, ratio);
  vk::KernelDesc desc =
      vk::image_kernel_desc("kfusion/mm2meters", 3, kPointwiseLocal.x, kPointwiseLocal.y);
  desc.push_constant_bytes = sizeof(Mm2MetersPush);
  desc.spec.set(2, input.width).set(3, out.width).set(4, out.height).set(5, ratio);
  return desc;
}

vk::Groups mm2meters_groups(ImageSize compute) {
  return groups_over(padded_size(compute), kPointwiseLocal);
}

std::vector<std::uint32_t> pack_depth_units(const std::vector<std::uint16_t>& depth_units) {
  std::vector<std::uint32_t> words((depth_units.size() + 1) / 2, 0);
  for (std::size_t i = 0; i < depth_units.size(); ++i) {
    words[i / 2] |= std::uint32_t{depth_units[i]} << (16 * (i % 2));
  }
  return words;
}

// ---- bilateral_filter ---------------------------------------------------------------------------

vk::KernelDesc bilateral_filter_desc(ImageSize compute, float e_delta, float gaussian_delta) {
  check_size(compute, "bilateral filter");
  if (!(e_delta > 0)) {
    throw Error("bilateral filter: e_delta must be positive");
  }
  const auto g = bilateral_gaussian(gaussian_delta);
  vk::KernelDesc desc =
      vk::image_kernel_desc("kfusion/bilateral_filter", 2, kBilateralLocal.x, kBilateralLocal.y);
  desc.spec.set(2, compute.width).set(3, compute.height);
  for (std::uint32_t i = 0; i < g.size(); ++i) {
    desc.spec.set(4 + i, g[i]);
  }
  desc.spec.set(9, e_delta);
  return desc;
}

vk::Groups bilateral_filter_groups(ImageSize compute) {
  return groups_over({compute.width, vk::groups_for(compute.height, kBilateralRows)},
                     kBilateralLocal);
}

// ---- half_sample_robust -------------------------------------------------------------------------

vk::KernelDesc half_sample_desc(ImageSize input, float e_d) {
  check_size(input, "half sample");
  const ImageSize out{input.width / 2, input.height / 2};
  if (out.width == 0 || out.height == 0) {
    throw Error("half sample: a " + std::to_string(input.width) + "x" +
                std::to_string(input.height) + " image has no half");
  }
  vk::KernelDesc desc =
      vk::image_kernel_desc("kfusion/half_sample_robust", 2, kPointwiseLocal.x, kPointwiseLocal.y);
  desc.spec.set(2, input.width).set(3, out.width).set(4, out.height).set(5, e_d);
  return desc;
}

vk::Groups half_sample_groups(ImageSize input) {
  return groups_over({input.width / 2, input.height / 2}, kPointwiseLocal);
}

// ---- depth2vertex -------------------------------------------------------------------------------

Depth2VertexPush depth2vertex_push(const CameraK& k) {
  if (!(k.fx > 0) || !(k.fy > 0)) {
    throw Error("depth2vertex: focal lengths must be positive");
  }
  // In double, so each entry is K^-1's entry rounded once.
  return {static_cast<float>(1.0 / k.fx), static_cast<float>(1.0 / k.fy),
          static_cast<float>(-double(k.cx) / k.fx), static_cast<float>(-double(k.cy) / k.fy)};
}

vk::KernelDesc depth2vertex_desc(ImageSize size) {
  check_size(size, "depth2vertex");
  vk::KernelDesc desc =
      vk::image_kernel_desc("kfusion/depth2vertex", 2, kPointwiseLocal.x, kPointwiseLocal.y);
  desc.push_constant_bytes = sizeof(Depth2VertexPush);
  desc.spec.set(2, size.width).set(3, size.height);
  return desc;
}

vk::Groups depth2vertex_groups(ImageSize size) {
  return groups_over(size, kPointwiseLocal);
}

// ---- vertex2normal ------------------------------------------------------------------------------

vk::KernelDesc vertex2normal_desc(ImageSize size) {
  check_size(size, "vertex2normal");
  vk::KernelDesc desc =
      vk::image_kernel_desc("kfusion/vertex2normal", 2, kNormalLocal.x, kNormalLocal.y);
  desc.spec.set(2, size.width).set(3, size.height);
  return desc;
}

vk::Groups vertex2normal_groups(ImageSize size) {
  return groups_over(size, kNormalLocal);
}

// ---- the stage ----------------------------------------------------------------------------------

namespace {

std::vector<ImageSize> stage_sizes(const PreprocessConfig& config) {
  return pyramid_sizes(compute_size(config.input, config.compute_size_ratio),
                       config.pyramid_levels);
}

std::string level_name(const char* what, int level) {
  return std::string("kfusion ") + what + " level " + std::to_string(level);
}

}  // namespace

PreprocessStage::PreprocessStage(vk::Context& context, const PreprocessConfig& config)
    : config_(config),
      sizes_(stage_sizes(config)),
      mm2meters_(context, mm2meters_desc(config.input, config.compute_size_ratio)),
      bilateral_(context, bilateral_filter_desc(sizes_[0], config.e_delta, config.gaussian_delta)),
      depth_raw_(context, "kfusion depth_raw", depth_raw_bytes(config.input), vk::Tier::Host),
      depth_m_(context, "kfusion depth_m", sizes_[0].pixels() * 4, vk::Tier::Dram),
      depth_padded_m_(context, "kfusion depth_padded_m", padded_size(sizes_[0]).pixels() * 4,
                      vk::Tier::Channel) {
  depth2vertex_push(config.camera);  // checks the camera before anything is built on it
  const int levels = static_cast<int>(sizes_.size());
  for (int l = 0; l < levels; ++l) {
    if (l > 0) {
      half_sample_.emplace_back(
          context, half_sample_desc(sizes_[l - 1], kHalfSampleRangeFactor * config.e_delta));
    }
    depth2vertex_.emplace_back(context, depth2vertex_desc(sizes_[l]));
    vertex2normal_.emplace_back(context, vertex2normal_desc(sizes_[l]));
    level_depth_.emplace_back(context, level_name("depth", l), sizes_[l].pixels() * 4,
                              vk::Tier::Dram);
    vertex_.emplace_back(context, level_name("vertex", l), sizes_[l].pixels() * 16, vk::Tier::Dram);
    normal_.emplace_back(context, level_name("normal", l), sizes_[l].pixels() * 16, vk::Tier::Dram);
  }
  depth_raw_.fill(0);
}

void PreprocessStage::add_nodes(vk::Graph& graph) {
  if (added_) {
    throw Error("kfusion preprocessing: its nodes are already in a graph");
  }
  added_ = true;
  graph.dispatch("kfusion/mm2meters", mm2meters_, mm2meters_groups(sizes_[0]))
      .read(0, depth_raw_)
      .write(1, depth_m_)
      .write(2, depth_padded_m_)
      .push(Mm2MetersPush{config_.metres_per_unit});
  graph.dispatch("kfusion/bilateral_filter", bilateral_, bilateral_filter_groups(sizes_[0]))
      .read(0, depth_padded_m_)
      .write(1, level_depth_[0]);
  for (int l = 1; l < levels(); ++l) {
    graph
        .dispatch("kfusion/half_sample_robust " + std::to_string(l), half_sample_[l - 1],
                  half_sample_groups(sizes_[l - 1]))
        .read(0, level_depth_[l - 1])
        .write(1, level_depth_[l]);
  }
  for (int l = 0; l < levels(); ++l) {
    graph
        .dispatch("kfusion/depth2vertex " + std::to_string(l), depth2vertex_[l],
                  depth2vertex_groups(sizes_[l]))
        .read(0, level_depth_[l])
        .write(1, vertex_[l])
        .push(depth2vertex_push(camera_at_level(config_.camera, l)));
    graph
        .dispatch("kfusion/vertex2normal " + std::to_string(l), vertex2normal_[l],
                  vertex2normal_groups(sizes_[l]))
        .read(0, vertex_[l])
        .write(1, normal_[l]);
  }
}

void PreprocessStage::upload_depth(const std::vector<std::uint16_t>& depth_units) {
  if (depth_units.size() != config_.input.pixels()) {
    throw Error("kfusion preprocessing: " + std::to_string(depth_units.size()) +
                " depth values for a " + std::to_string(config_.input.width) + "x" +
                std::to_string(config_.input.height) + " input");
  }
  const std::vector<std::uint32_t> words = pack_depth_units(depth_units);
  depth_raw_.upload(std::span<const std::uint32_t>(words));
}

void PreprocessStage::poison_outputs(std::uint32_t word) {
  depth_m_.fill(word);
  depth_padded_m_.fill(word);
  for (int l = 0; l < levels(); ++l) {
    level_depth_[l].fill(word);
    vertex_[l].fill(word);
    normal_[l].fill(word);
  }
}

}  // namespace vkslam::kfusion
