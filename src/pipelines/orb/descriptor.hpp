#pragma once
// The descriptor path of an OpenCV-compatible ORB extractor (OpenCV 4.6's orb.cpp, WTA_K = 2,
// patch 31): the 7x7 Gaussian blur of every pyramid level and the rotated-BRIEF descriptor of
// every keypoint, one shader each in shaders/orb/:
//
//   gaussian_blur l   levels (Dram) -> blurred (Dram), level l's words; l = 0 .. levels-1
//   rbrief            blurred (Dram), keypoints (Host), pattern (Dram) -> descriptors (Host)
//
// The level buffer. Every level is stored with its border, uint8 pixels packed 4 per uint32
// (little-endian: the lowest byte is the leftmost pixel), row-major: bordered pixel (x, y),
// 0 <= x < width + 2 border, 0 <= y < height + 2 border, is byte offset + y * stride + x of the
// buffer, with offset and stride multiples of 4 (PackedLevel). Levels may sit anywhere in one
// buffer as long as they do not overlap. gaussian_blur reads the levels and writes the blurred
// copy at the same addresses (interior blurred, border copied); rbrief samples the blurred copy.
// To run on another stage's pyramid buffer, give OrbDescriptor that buffer's LevelLayouts and bind
// it with add_nodes(graph, levels_buffer).
//
// OpenCV's layout (opencv_levels): level l is cvRound(cols / s) x cvRound(rows / s) with
// s = (float)pow(scale_factor, l), resized from level l-1 with INTER_LINEAR_EXACT, and its border
// is border = max(edge_threshold, max(ceil(patch_size / 2 * sqrt 2), 4)) + 1 pixels of
// BORDER_REFLECT_101 (copyMakeBorder). The blur then reads that border for its taps, as
// GaussianBlur on ORB's ROI does.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "pipelines/orb/brief_pattern.hpp"
#include "vk/buffer.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::orb {

constexpr int kMaxLevels = 8;
constexpr int kBlurRadius = 3;  // 7x7
constexpr double kBlurSigma = 2.0;

struct PackedLevel {
  std::uint32_t width = 0;  // the level image, without border
  std::uint32_t height = 0;
  std::uint32_t border = 0;  // pixels on each side
  std::uint32_t stride = 0;  // bytes per row: a multiple of 4, >= width + 2 border
  std::uint32_t offset = 0;  // byte of bordered pixel (0, 0): a multiple of 4
  std::uint32_t bordered_width() const { return width + 2 * border; }
  std::uint32_t bordered_height() const { return height + 2 * border; }
  std::size_t end() const { return offset + std::size_t{stride} * bordered_height(); }
  // The byte of interior pixel (0, 0).
  std::uint32_t origin() const { return offset + border * stride + border; }
};

struct PackedPyramid {
  std::vector<PackedLevel> levels;
  std::vector<float> scales;  // level l's scale relative to level 0 (OpenCV's layerScale)
  std::size_t bytes() const;  // the end of the last level, rounded up to a word
};

// OpenCV ORB's border for an edge threshold and patch size.
std::uint32_t opencv_border(int edge_threshold, int patch_size);
// OpenCV ORB's level sizes and scales, each level with that border, stored back to back.
PackedPyramid opencv_levels(cv::Size image, int levels, float scale_factor, int edge_threshold,
                            int patch_size);
// Checks a layout (sizes, alignment, border >= 3, no overlap, at most kMaxLevels levels).
void check_layout(const PackedPyramid& layout);

// ---- gaussian_blur --------------------------------------------------------------------------
// The arithmetic of the blur (shaders/orb/gaussian_blur.comp): FixedPoint is cv::GaussianBlur on
// a whole CV_8U image (the bit-exact ufixedpoint16 path), Float the sepFilter2D float path it
// takes on an ROI with BORDER_REFLECT_101 (not isolated), which is what ORB's in-place blur of
// each level's ROI runs.
enum class BlurArithmetic : std::uint32_t { FixedPoint = 0, Float = 1 };

// OpenCV's 7-tap Gaussian (sigma 2): the float kernel of getGaussianKernel(7, 2, CV_32F), and
// the fixed-point kernel with 8 fraction bits (rounded with error diffusion, summing to 256).
std::array<float, 2 * kBlurRadius + 1> gaussian_kernel_float();
std::array<std::uint32_t, 2 * kBlurRadius + 1> gaussian_kernel_fixed();

// Bindings: 0 levels  uint32[], read
//           1 blurred uint32[], write: the level's words only
struct GaussianBlurPush {
  std::uint32_t offset_words;
  std::uint32_t stride_words;
  std::uint32_t width;
  std::uint32_t height;
  std::uint32_t border;
};
static_assert(sizeof(GaussianBlurPush) == 20);
// shaders/orb/gaussian_blur where the device has shaderFloat64 (its exact fused multiply-add),
// else gaussian_blur_f32 (Float then differs from OpenCV in about 1e-5 of pixels).
vk::KernelDesc gaussian_blur_desc(const vk::Context& context, BlurArithmetic arithmetic);
bool has_shader_float64(const vk::Context& context);
vk::Groups gaussian_blur_groups(const PackedLevel& level);
GaussianBlurPush gaussian_blur_push(const PackedLevel& level);

// ---- rbrief ---------------------------------------------------------------------------------
// Bindings: 0 blurred     uint32[], read: the level buffer
//           1 keypoints   {uint count, 3 pad, RbriefKeypoint[max_keypoints]}, read
//           2 pattern     uint32[256]: test t's x1, y1, x2, y2 as int8, the lowest byte first
//           3 descriptors uint32[8 * max_keypoints], write: 32 bytes a keypoint, OpenCV's order
struct RbriefKeypoint {
  std::int32_t x;  // the centre on its level: cvRound(pt * (1 / scale)), interior coordinates
  std::int32_t y;
  std::uint32_t level;
  float cos_a;  // (float)cos(angle in radians), the radians as float(angle * float(pi / 180))
  float sin_a;
  std::uint32_t reserved;
};
static_assert(sizeof(RbriefKeypoint) == 24);
constexpr std::size_t kKeypointHeaderBytes = 16;
struct RbriefPush {
  std::uint32_t origin[kMaxLevels];
  std::uint32_t stride[kMaxLevels];
  std::uint32_t width[kMaxLevels];
  std::uint32_t height_border[kMaxLevels];  // height | border << 16
};
static_assert(sizeof(RbriefPush) == 128);
vk::KernelDesc rbrief_desc(std::uint32_t max_keypoints);
vk::Groups rbrief_groups(std::uint32_t max_keypoints);
RbriefPush rbrief_push(const PackedPyramid& layout);
// The pattern as binding 2 holds it.
std::vector<std::uint32_t> packed_pattern();
// OpenCV's keypoint -> the kernel's record (octave, pt / scale rounded, angle's cos and sin).
// Throws vkslam::Error for an octave outside the layout.
RbriefKeypoint rbrief_keypoint(const cv::KeyPoint& keypoint, const PackedPyramid& layout);

// ---- the front type -------------------------------------------------------------------------
struct DescriptorConfig {
  PackedPyramid layout;
  std::uint32_t max_keypoints = 4096;
  int wta_k = 2;                                // only 2
  int patch_size = 31;                          // only 31 (the learned pattern)
  BlurArithmetic blur = BlurArithmetic::Float;  // what ORB computes
};
// OpenCV ORB's defaults (nlevels 8, scale 1.2, edge 31, patch 31) at an image size.
DescriptorConfig opencv_descriptor_config(cv::Size image, int levels = 8, float scale_factor = 1.2f,
                                          int edge_threshold = 31, int patch_size = 31,
                                          std::uint32_t max_keypoints = 4096);

class OrbDescriptor {
 public:
  OrbDescriptor(vk::Context& context, DescriptorConfig config);
  ~OrbDescriptor();

  // Appends gaussian_blur (per level) and rbrief to a graph, reading `levels` (a level buffer
  // in config().layout; by default the own one). Once per graph.
  void add_nodes(vk::Graph& graph, const vk::Buffer& levels);

  // Uploads bordered levels (CV_8UC1, bordered_height x bordered_width each, in layout order).
  void upload_levels(const std::vector<cv::Mat>& bordered);
  // Writes keypoints into the Host-tier keypoint buffer (at most max_keypoints).
  void upload_keypoints(const std::vector<cv::KeyPoint>& keypoints);
  // Uploads the keypoints, runs the own graph (blur + rbrief on the own level buffer) and
  // returns keypoints.size() x 32 CV_8U descriptors.
  cv::Mat compute(const std::vector<cv::KeyPoint>& keypoints);

  const DescriptorConfig& config() const { return config_; }
  vk::Buffer& levels() { return levels_; }
  vk::Buffer& blurred() { return blurred_; }
  vk::Buffer& keypoints() { return keypoints_; }
  vk::Buffer& descriptors() { return descriptors_; }
  const vk::Graph& graph() const { return *graph_; }
  // The blurred level l, bordered, from the blurred buffer.
  cv::Mat download_blurred(int level) const;
  cv::Mat download_descriptors(std::size_t count) const;

 private:
  vk::Context* context_;
  DescriptorConfig config_;
  vk::Kernel blur_;
  vk::Kernel rbrief_;
  vk::Buffer levels_;
  vk::Buffer blurred_;
  vk::Buffer keypoints_;
  vk::Buffer pattern_;
  vk::Buffer descriptors_;
  std::unique_ptr<vk::Graph> graph_;
  std::size_t uploaded_ = 0;
};

// Packs a bordered level into a level buffer image (bytes, at level.offset) and back.
void pack_level(const cv::Mat& bordered, const PackedLevel& level,
                std::vector<std::uint8_t>& bytes);
cv::Mat unpack_level(const std::vector<std::uint8_t>& bytes, const PackedLevel& level);

}  // namespace vkslam::orb
