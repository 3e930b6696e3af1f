#include "pipelines/orb/descriptor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <string>

#include "util/error.hpp"

namespace vkslam::orb {
namespace {

// The blur's shape (orb_gaussian_blur.glsl's LOCAL_X and STRIP_ROWS, fixed in the shader): an
// invocation a word (4 pixels) of a strip of 64 rows, its line buffer in registers.
constexpr std::uint32_t kBlurLocalX = 64;  // words along x
constexpr std::uint32_t kBlurStripRows = 64;
constexpr std::uint32_t kRbriefLocal = 64;
constexpr std::uint32_t kMaxSide = 16384;
constexpr std::uint32_t kMaxBorder = 255;

std::string level_text(std::size_t l) {
  return "ORB pyramid level " + std::to_string(l);
}

// OpenCV's getGaussianKernelBitExact for n = 7: x runs over the odd numbers 1 - n .. n - 1 and
// the exponent is x^2 * (-0.125 / sigma^2); the taps are normalised by one reciprocal.
std::array<double, 2 * kBlurRadius + 1> gaussian_kernel_double() {
  constexpr int n = 2 * kBlurRadius + 1;
  const double scale2 = -0.125 / (kBlurSigma * kBlurSigma);
  std::array<double, n> values{};
  double sum = 0;
  for (int i = 0, x = 1 - n; i < kBlurRadius; ++i, x += 2) {
    values[i] = std::exp(double(x * x) * scale2);
    sum += values[i];
  }
  sum = sum * 2 + 1;
  const double mul = 1 / sum;
  std::array<double, n> k{};
  for (int i = 0; i < kBlurRadius; ++i) {
    k[i] = values[i] * mul;
    k[n - 1 - i] = k[i];
  }
  k[kBlurRadius] = mul;
  return k;
}

}  // namespace

std::size_t PackedPyramid::bytes() const {
  std::size_t end = 0;
  for (const PackedLevel& level : levels) {
    end = std::max(end, level.end());
  }
  return (end + 3) / 4 * 4;
}

std::uint32_t opencv_border(int edge_threshold, int patch_size) {
  if (edge_threshold < 0 || patch_size < 2) {
    throw Error("ORB: edge threshold " + std::to_string(edge_threshold) + " and patch size " +
                std::to_string(patch_size) + " are out of range");
  }
  const int half = patch_size / 2;
  const int desc_patch = static_cast<int>(std::ceil(half * std::sqrt(2.0)));
  return static_cast<std::uint32_t>(std::max(edge_threshold, std::max(desc_patch, 9 / 2)) + 1);
}

PackedPyramid opencv_levels(cv::Size image, int levels, float scale_factor, int edge_threshold,
                            int patch_size) {
  if (image.width <= 0 || image.height <= 0) {
    throw Error("ORB: the image is empty");
  }
  if (levels < 1 || levels > kMaxLevels) {
    throw Error("ORB: " + std::to_string(levels) + " pyramid levels; 1 to " +
                std::to_string(kMaxLevels) + " are supported");
  }
  if (!(scale_factor > 1.0)) {
    throw Error("ORB: the scale factor must be greater than 1");
  }
  const std::uint32_t border = opencv_border(edge_threshold, patch_size);
  PackedPyramid layout;
  std::uint32_t offset = 0;
  for (int l = 0; l < levels; ++l) {
    const float scale = static_cast<float>(std::pow(double(scale_factor), double(l)));
    PackedLevel level;
    level.width = static_cast<std::uint32_t>(cvRound(image.width / scale));
    level.height = static_cast<std::uint32_t>(cvRound(image.height / scale));
    if (level.width == 0 || level.height == 0) {
      throw Error(level_text(l) + " of a " + std::to_string(image.width) + "x" +
                  std::to_string(image.height) + " image would be empty");
    }
    level.border = border;
    level.stride = (level.bordered_width() + 3) / 4 * 4;
    level.offset = offset;
    offset = static_cast<std::uint32_t>(level.end());
    layout.levels.push_back(level);
    layout.scales.push_back(scale);
  }
  check_layout(layout);
  return layout;
}

void check_layout(const PackedPyramid& layout) {
  if (layout.levels.empty() || layout.levels.size() > kMaxLevels) {
    throw Error("ORB: " + std::to_string(layout.levels.size()) + " pyramid levels; 1 to " +
                std::to_string(kMaxLevels) + " are supported");
  }
  if (layout.scales.size() != layout.levels.size()) {
    throw Error("ORB: " + std::to_string(layout.scales.size()) + " level scales for " +
                std::to_string(layout.levels.size()) + " levels");
  }
  for (std::size_t l = 0; l < layout.levels.size(); ++l) {
    const PackedLevel& level = layout.levels[l];
    if (level.width == 0 || level.height == 0 || level.bordered_width() > kMaxSide ||
        level.bordered_height() > kMaxSide) {
      throw Error(level_text(l) + ": size " + std::to_string(level.width) + "x" +
                  std::to_string(level.height) + " is out of range");
    }
    if (level.border < kBlurRadius || level.border > kMaxBorder) {
      throw Error(level_text(l) + ": a border of " + std::to_string(level.border) +
                  " pixels; the 7x7 blur needs 3 to 255");
    }
    if (level.stride % 4 != 0 || level.offset % 4 != 0 || level.stride < level.bordered_width()) {
      throw Error(level_text(l) + ": stride " + std::to_string(level.stride) + " and offset " +
                  std::to_string(level.offset) +
                  " must be multiples of 4, the stride at least the bordered width");
    }
    if (!(layout.scales[l] > 0)) {
      throw Error(level_text(l) + ": the scale must be positive");
    }
    for (std::size_t m = 0; m < l; ++m) {
      const PackedLevel& other = layout.levels[m];
      if (level.offset < other.end() && other.offset < level.end()) {
        throw Error(level_text(l) + " overlaps level " + std::to_string(m) +
                    " in the level buffer");
      }
    }
  }
  if (layout.bytes() >= (std::size_t{1} << 31)) {
    throw Error("ORB: the level buffer would exceed 2 GiB");
  }
}

// ---- gaussian_blur ------------------------------------------------------------------------------

std::array<float, 2 * kBlurRadius + 1> gaussian_kernel_float() {
  const auto k = gaussian_kernel_double();
  std::array<float, 2 * kBlurRadius + 1> f{};
  for (std::size_t i = 0; i < k.size(); ++i) {
    f[i] = static_cast<float>(k[i]);
  }
  return f;
}

std::array<std::uint32_t, 2 * kBlurRadius + 1> gaussian_kernel_fixed() {
  // Rounded to 8 fraction bits with the rounding error carried to the next tap (outside in); the
  // centre takes what is left of 256.
  const auto k = gaussian_kernel_double();
  std::array<std::uint32_t, 2 * kBlurRadius + 1> fixed{};
  double error = 0;
  std::uint32_t sum = 0;
  for (int i = 0; i < kBlurRadius; ++i) {
    const double adjusted = k[i] * 256 + error;
    const auto v = static_cast<std::int64_t>(std::nearbyint(adjusted));
    error = adjusted - double(v);
    fixed[i] = fixed[2 * kBlurRadius - i] = static_cast<std::uint32_t>(v);
    sum += 2 * static_cast<std::uint32_t>(v);
  }
  fixed[kBlurRadius] = 256 - sum;
  return fixed;
}

bool has_shader_float64(const vk::Context& context) {
  VkPhysicalDeviceFeatures features{};
  vkGetPhysicalDeviceFeatures(context.physical_device(), &features);
  return features.shaderFloat64 == VK_TRUE;
}

vk::KernelDesc gaussian_blur_desc(const vk::Context& context, BlurArithmetic arithmetic) {
  vk::KernelDesc desc;
  desc.shader = has_shader_float64(context) ? "orb/gaussian_blur" : "orb/gaussian_blur_f32";
  desc.storage_buffers = 2;
  desc.push_constant_bytes = sizeof(GaussianBlurPush);
  desc.workgroup_invocations = kBlurLocalX;
  const auto fixed = gaussian_kernel_fixed();
  const auto f = gaussian_kernel_float();
  desc.spec.set(2, static_cast<std::uint32_t>(arithmetic));
  for (std::uint32_t i = 0; i <= kBlurRadius; ++i) {
    desc.spec.set(3 + i, fixed[i]);
    desc.spec.set(7 + i, f[i]);
  }
  return desc;
}

vk::Groups gaussian_blur_groups(const PackedLevel& level) {
  return {vk::groups_for(level.stride / 4, kBlurLocalX),
          vk::groups_for(level.bordered_height(), kBlurStripRows), 1};
}

GaussianBlurPush gaussian_blur_push(const PackedLevel& level) {
  return {level.offset / 4, level.stride / 4, level.width, level.height, level.border};
}

// ---- rbrief -------------------------------------------------------------------------------------

vk::KernelDesc rbrief_desc(std::uint32_t max_keypoints) {
  if (max_keypoints == 0) {
    throw Error("ORB descriptors: room for at least one keypoint is needed");
  }
  vk::KernelDesc desc;
  desc.shader = "orb/rbrief";
  desc.storage_buffers = 4;
  desc.push_constant_bytes = sizeof(RbriefPush);
  desc.workgroup_invocations = kRbriefLocal;
  desc.spec.set(0, kRbriefLocal).set(1, max_keypoints);
  return desc;
}

vk::Groups rbrief_groups(std::uint32_t max_keypoints) {
  return {vk::groups_for(max_keypoints, kRbriefLocal), 1, 1};
}

RbriefPush rbrief_push(const PackedPyramid& layout) {
  check_layout(layout);
  RbriefPush push{};
  for (std::size_t l = 0; l < layout.levels.size(); ++l) {
    const PackedLevel& level = layout.levels[l];
    push.origin[l] = level.origin();
    push.stride[l] = level.stride;
    push.width[l] = level.width;
    push.height_border[l] = level.height | (level.border << 16);
  }
  return push;
}

std::vector<std::uint32_t> packed_pattern() {
  const auto& pattern = brief_pattern_31();
  std::vector<std::uint32_t> words(kBriefTests);
  for (int t = 0; t < kBriefTests; ++t) {
    std::uint32_t w = 0;
    for (int k = 0; k < 4; ++k) {
      w |= std::uint32_t{static_cast<std::uint8_t>(pattern[4 * t + k])} << (8 * k);
    }
    words[t] = w;
  }
  return words;
}

RbriefKeypoint rbrief_keypoint(const cv::KeyPoint& keypoint, const PackedPyramid& layout) {
  if (keypoint.octave < 0 || keypoint.octave >= static_cast<int>(layout.levels.size())) {
    throw Error("ORB descriptors: a keypoint of octave " + std::to_string(keypoint.octave) +
                " for a pyramid of " + std::to_string(layout.levels.size()) + " levels");
  }
  const float scale = 1.f / layout.scales[keypoint.octave];
  const float angle = keypoint.angle * static_cast<float>(CV_PI / 180.f);
  RbriefKeypoint k{};
  k.x = cvRound(keypoint.pt.x * scale);
  k.y = cvRound(keypoint.pt.y * scale);
  k.level = static_cast<std::uint32_t>(keypoint.octave);
  k.cos_a = std::cos(angle);
  k.sin_a = std::sin(angle);
  return k;
}

// ---- the front type ---------------------------------------------------------------------------

DescriptorConfig opencv_descriptor_config(cv::Size image, int levels, float scale_factor,
                                          int edge_threshold, int patch_size,
                                          std::uint32_t max_keypoints) {
  DescriptorConfig config;
  config.layout = opencv_levels(image, levels, scale_factor, edge_threshold, patch_size);
  config.max_keypoints = max_keypoints;
  config.patch_size = patch_size;
  return config;
}

namespace {

const DescriptorConfig& checked(const DescriptorConfig& config) {
  if (config.wta_k != 2) {
    throw Error("ORB descriptors: WTA_K " + std::to_string(config.wta_k) +
                " is not supported (only 2)");
  }
  if (config.patch_size != kBriefPatchSize) {
    throw Error("ORB descriptors: patch size " + std::to_string(config.patch_size) +
                " is not supported (only 31, the learned pattern)");
  }
  check_layout(config.layout);
  return config;
}

}  // namespace

OrbDescriptor::OrbDescriptor(vk::Context& context, DescriptorConfig config)
    : context_(&context),
      config_(checked(config)),
      blur_(context, gaussian_blur_desc(context, config_.blur)),
      rbrief_(context, rbrief_desc(config_.max_keypoints)),
      levels_(context, "orb levels", config_.layout.bytes(), vk::Tier::Dram),
      blurred_(context, "orb blurred levels", config_.layout.bytes(), vk::Tier::Dram),
      keypoints_(context, "orb keypoints",
                 kKeypointHeaderBytes + sizeof(RbriefKeypoint) * config_.max_keypoints,
                 vk::Tier::Host),
      pattern_(context, "orb brief pattern", kBriefTests * 4, vk::Tier::Dram),
      descriptors_(context, "orb descriptors",
                   std::size_t{kDescriptorBytes} * config_.max_keypoints, vk::Tier::Host) {
  const std::vector<std::uint32_t> pattern = packed_pattern();
  pattern_.upload(std::span<const std::uint32_t>(pattern));
  levels_.fill(0);
  blurred_.fill(0);
  keypoints_.fill(0);
  descriptors_.fill(0);
}

OrbDescriptor::~OrbDescriptor() = default;

void OrbDescriptor::add_nodes(vk::Graph& graph, const vk::Buffer& levels) {
  if (levels.size() < config_.layout.bytes()) {
    throw Error("ORB descriptors: level buffer '" + levels.name() + "' holds " +
                std::to_string(levels.size()) + " bytes, the layout needs " +
                std::to_string(config_.layout.bytes()));
  }
  for (std::size_t l = 0; l < config_.layout.levels.size(); ++l) {
    const PackedLevel& level = config_.layout.levels[l];
    const std::size_t bytes = level.end() - level.offset;
    graph.dispatch("orb/gaussian_blur " + std::to_string(l), blur_, gaussian_blur_groups(level))
        .read(0, levels, bytes)
        .write(1, blurred_, bytes)
        .push(gaussian_blur_push(level));
  }
  graph.dispatch("orb/rbrief", rbrief_, rbrief_groups(config_.max_keypoints))
      .read(0, blurred_)
      .read(1, keypoints_)
      .read(2, pattern_)
      .write(3, descriptors_)
      .push(rbrief_push(config_.layout));
}

void pack_level(const cv::Mat& bordered, const PackedLevel& level,
                std::vector<std::uint8_t>& bytes) {
  if (bordered.type() != CV_8UC1 || bordered.cols != static_cast<int>(level.bordered_width()) ||
      bordered.rows != static_cast<int>(level.bordered_height())) {
    throw Error("ORB level: a " + std::to_string(bordered.cols) + "x" +
                std::to_string(bordered.rows) + " image (type " + std::to_string(bordered.type()) +
                ") for a bordered " + std::to_string(level.bordered_width()) + "x" +
                std::to_string(level.bordered_height()) + " CV_8UC1 level");
  }
  if (bytes.size() < level.end()) {
    bytes.resize(level.end(), 0);
  }
  for (int y = 0; y < bordered.rows; ++y) {
    std::memcpy(bytes.data() + level.offset + std::size_t{level.stride} * y, bordered.ptr(y),
                bordered.cols);
  }
}

cv::Mat unpack_level(const std::vector<std::uint8_t>& bytes, const PackedLevel& level) {
  if (bytes.size() < level.end()) {
    throw Error("ORB level: the level buffer is too small for the level");
  }
  cv::Mat out(static_cast<int>(level.bordered_height()), static_cast<int>(level.bordered_width()),
              CV_8UC1);
  for (int y = 0; y < out.rows; ++y) {
    std::memcpy(out.ptr(y), bytes.data() + level.offset + std::size_t{level.stride} * y, out.cols);
  }
  return out;
}

void OrbDescriptor::upload_levels(const std::vector<cv::Mat>& bordered) {
  if (bordered.size() != config_.layout.levels.size()) {
    throw Error("ORB descriptors: " + std::to_string(bordered.size()) + " level images for " +
                std::to_string(config_.layout.levels.size()) + " levels");
  }
  std::vector<std::uint8_t> bytes(config_.layout.bytes(), 0);
  for (std::size_t l = 0; l < bordered.size(); ++l) {
    pack_level(bordered[l], config_.layout.levels[l], bytes);
  }
  levels_.upload(bytes.data(), bytes.size());
}

void OrbDescriptor::upload_keypoints(const std::vector<cv::KeyPoint>& keypoints) {
  if (keypoints.size() > config_.max_keypoints) {
    throw Error("ORB descriptors: " + std::to_string(keypoints.size()) + " keypoints, room for " +
                std::to_string(config_.max_keypoints));
  }
  std::vector<RbriefKeypoint> records;
  records.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) {
    records.push_back(rbrief_keypoint(k, config_.layout));
  }
  const std::uint32_t header[4] = {static_cast<std::uint32_t>(records.size()), 0, 0, 0};
  keypoints_.upload(header, sizeof(header));
  if (!records.empty()) {
    keypoints_.upload(records.data(), records.size() * sizeof(RbriefKeypoint),
                      kKeypointHeaderBytes);
  }
  uploaded_ = records.size();
}

cv::Mat OrbDescriptor::compute(const std::vector<cv::KeyPoint>& keypoints) {
  upload_keypoints(keypoints);
  if (!graph_) {
    graph_ = std::make_unique<vk::Graph>(*context_, "orb descriptors");
    add_nodes(*graph_, levels_);
    graph_->record();
  }
  graph_->run();
  return download_descriptors(uploaded_);
}

cv::Mat OrbDescriptor::download_blurred(int level) const {
  if (level < 0 || level >= static_cast<int>(config_.layout.levels.size())) {
    throw Error("ORB descriptors: no level " + std::to_string(level));
  }
  std::vector<std::uint8_t> bytes(config_.layout.bytes());
  blurred_.download(bytes.data(), bytes.size());
  return unpack_level(bytes, config_.layout.levels[level]);
}

cv::Mat OrbDescriptor::download_descriptors(std::size_t count) const {
  if (count > config_.max_keypoints) {
    throw Error("ORB descriptors: " + std::to_string(count) + " descriptors, room for " +
                std::to_string(config_.max_keypoints));
  }
  cv::Mat out(static_cast<int>(count), kDescriptorBytes, CV_8UC1);
  if (count > 0) {
    descriptors_.download(out.data, count * kDescriptorBytes);
  }
  return out;
}

}  // namespace vkslam::orb
