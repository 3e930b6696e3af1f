#pragma once
// ORB's image pyramid on the GPU, as OpenCV 4.6's ORB builds it (detectAndCompute): the first
// level is the input image; each later level is cv::resize(previous level, INTER_LINEAR_EXACT)
// and levels before first_level are cv::resize(input); every level then gets a BORDER_REFLECT_101
// border of level_border(params) pixels a side (cv::copyMakeBorder), which FAST, Harris, the
// orientation patch and the descriptor's rotated pattern read without bounds checks.
//
//   pyramid_level (one node a level)  input (Host) or level l-1 (Dram) -> level l (Dram)
//
// Layout of a level buffer (what the descriptor stage reads): types.hpp's LevelLayout: one
// buffer a level, bytes packed four to a uint32 (byte i = bits 8 (i % 4) of word i / 4),
// row-major, `stride` bytes a row (a multiple of 4), height + 2 border rows, interior pixel (x, y)
// at byte (y + border) * stride + x + border; the border is the reflect-101 ring; bytes past
// width + 2 border in a row are 0. The input image is uploaded tightly packed (width bytes a row,
// no border) into a Host-tier buffer.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipelines/orb/types.hpp"
#include "vk/buffer.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::orb {

// INTER_LINEAR_EXACT's taps along one axis for a src -> dst resize: per output index the source
// index and the weight of the index after it in 1/256 (the index itself weighs 256 - weight), as
// OpenCV's interpolationLinear::getCoeffs in softdouble and ufixedpoint16. Outputs left of the
// source's first sample take (0, 0), right of its last (src - 1, 0), as OpenCV clamps them.
struct ResizeTap {
  std::uint32_t offset = 0;
  std::uint32_t weight = 0;
};
std::vector<ResizeTap> linear_exact_taps(std::uint32_t src, std::uint32_t dst);
// The identity (a copy): offset i, weight 0.
std::vector<ResizeTap> identity_taps(std::uint32_t size);

// cv::borderInterpolate(p, len, BORDER_REFLECT_101).
int reflect101(int p, int len);

struct PyramidLevelPush {
  std::uint32_t src_width, src_height, src_border, src_stride;
  std::uint32_t dst_width, dst_height, dst_border, dst_stride, dst_rows;
};
static_assert(sizeof(PyramidLevelPush) == 36);
vk::KernelDesc pyramid_level_desc();

class PyramidStage {
 public:
  PyramidStage(vk::Context& context, const OrbParams& params, LevelSize image);

  void add_nodes(vk::Graph& graph);

  const OrbParams& params() const { return params_; }
  LevelSize image_size() const { return image_; }
  const std::vector<LevelLayout>& layouts() const { return layouts_; }
  int levels() const { return static_cast<int>(layouts_.size()); }
  vk::Buffer& input() { return input_; }
  vk::Buffer& level(int l) { return levels_.at(l); }
  const vk::Buffer& level(int l) const { return levels_.at(l); }

  // Uploads a CV_8UC1 image of the configured size (any step) into input().
  void upload(const cv::Mat& gray);
  // Level l's bytes (the whole bordered buffer, LevelLayout order), read back.
  std::vector<std::uint8_t> download_level(int l) const;
  // Level l's interior as a CV_8UC1 Mat, or the whole bordered level.
  cv::Mat level_mat(int l, bool with_border = false) const;
  void poison_outputs(std::uint32_t word);

 private:
  OrbParams params_;
  LevelSize image_;
  std::vector<LevelLayout> layouts_;
  vk::Kernel kernel_;
  vk::Buffer input_;
  std::vector<vk::Buffer> levels_;
  std::vector<vk::Buffer> taps_;
  bool added_ = false;
};

}  // namespace vkslam::orb
