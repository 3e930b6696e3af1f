#pragma once
// ORB's detection on the GPU, OpenCV 4.6's cv::ORB::detect kernel for kernel, one graph
// recorded once and replayed per image, in this order (a line with l runs for every level before
// the next line; the four lines after candidate_groups run level by level, the four for level 0
// first):
//
//   clear                      -> stats (Channel): per level counters and thresholds
//   pyramid_level l            input (Host) / level l-1 -> level l (Dram)      pyramid.hpp
//   fast_detect l              level l -> candidates l (Channel), stats        FAST-9 + 3x3 NMS
//                                         + runByImageBorder; line buffer in registers
//   candidate_groups           stats -> the workgroups harris l and orient l dispatch (indirect):
//                                         enough for each level's candidates
//   select_kth l (FAST)        candidates l -> stats: retainBest's cut (2n for Harris, n for FAST)
//   harris l (Harris only)     level l, candidates l -> Harris keys of the survivors
//   select_kth l (Harris only) candidates l -> stats: retainBest(n) on the Harris responses
//   orient l                   level l, candidates l -> keypoints l (Host): ICAngles + fastAtan2
//
// Candidates are appended with atomics in no particular order; retainBest's cut is found by a
// radix selection on the GPU (select_kth.comp), and since OpenCV keeps every keypoint at or above
// the k-th largest response, the kept set does not depend on the order. The host only reads the
// kept keypoints back, orders them (level, response descending, y, x) and scales them to level 0
// as OpenCV does: pt * scale, size = patch_size * scale, octave = level.
//
// stats words per level (kStatsWordsPerLevel, at level * kStatsWordsPerLevel):
//   [0] candidates found  [1] FAST cut (score + 1)  [2] Harris cut (orderable key)  [3] kept
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipelines/orb/pyramid.hpp"
#include "pipelines/orb/types.hpp"
#include "vk/buffer.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::orb {

constexpr std::uint32_t kStatsWordsPerLevel = 8;

struct FastDetectPush {
  std::uint32_t width, height, border, stride, capacity, stats_base;
};
struct SelectPush {
  std::uint32_t capacity, stats_base, k;
};
struct HarrisPush {
  std::uint32_t border, stride, capacity, stats_base;
};
struct OrientPush {
  std::uint32_t border, stride, capacity, stats_base, level;
};

vk::KernelDesc fast_detect_desc(const OrbParams& params);
vk::KernelDesc select_kth_desc(std::uint32_t field);  // 1: FAST key, 2: Harris key
vk::KernelDesc harris_desc();
vk::KernelDesc orient_desc(const OrbParams& params);
// Candidates a level can hold: strict 3x3 maxima are never adjacent, so one per 2x2 block.
std::uint32_t candidate_capacity(LevelSize size);

class OrbDetector {
 public:
  OrbDetector(vk::Context& context, const OrbParams& params, LevelSize image);

  // Uploads the image, runs the graph and returns the keypoints as cv::ORB::detect would
  // (order: level, then response descending, then y, then x). Throws vkslam::Error for an image
  // of the wrong size or type.
  std::vector<cv::KeyPoint> detect(const cv::Mat& gray);

  const OrbParams& params() const { return params_; }
  const std::vector<LevelLayout>& layouts() const { return pyramid_.layouts(); }
  const std::vector<int>& features_per_level() const { return per_level_; }
  int levels() const { return pyramid_.levels(); }

  // The pyramid levels with their borders (layout in pyramid.hpp / LevelLayout); valid after
  // detect() until the next one. The descriptor stage reads these.
  vk::Buffer& level_image(int level) { return pyramid_.level(level); }
  PyramidStage& pyramid() { return pyramid_; }
  // The kept keypoints of a level as the GPU wrote them (GpuKeypoint, level coordinates, in no
  // particular order; the count is stats word 3 of the level), for a GPU descriptor stage.
  vk::Buffer& keypoint_buffer(int level) { return keypoints_.at(level); }
  vk::Buffer& stats_buffer() { return stats_; }
  vk::Graph& graph() { return graph_; }
  const vk::Graph& graph() const { return graph_; }

  // For tests: the last run's FAST candidates of a level (unordered) and the stats words.
  std::vector<GpuCandidate> candidates(int level) const;
  std::vector<std::uint32_t> stats() const;
  std::vector<GpuKeypoint> kept(int level) const;
  std::vector<std::uint32_t> candidate_groups() const;  // harris's and orient's, per level
  void poison_outputs(std::uint32_t word);

 private:
  OrbParams params_;
  std::vector<int> per_level_;
  PyramidStage pyramid_;
  vk::Kernel clear_;
  vk::Kernel fast_;
  vk::Kernel select_fast_;
  vk::Kernel select_harris_;
  vk::Kernel harris_;
  vk::Kernel orient_;
  vk::Kernel candidate_groups_;
  vk::Buffer stats_;
  vk::Buffer candidate_groups_args_;  // a VkDispatchIndirectCommand per level
  vk::Buffer umax_;
  std::vector<vk::Buffer> candidates_;
  std::vector<vk::Buffer> keypoints_;
  std::vector<std::uint32_t> capacity_;
  vk::Graph graph_;
};

}  // namespace vkslam::orb
