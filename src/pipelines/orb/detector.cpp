#include "pipelines/orb/detector.hpp"

#include <algorithm>
#include <cstring>
#include <span>
#include <string>

#include "pipelines/orb/detector_reference.hpp"
#include "util/error.hpp"

namespace vkslam::orb {
namespace {

constexpr std::uint32_t kFastLocal = 64;  // fast_detect.comp's local_size_x
constexpr std::uint32_t kFastWords = 1;   // its WPI: words of a row an invocation streams
constexpr std::uint32_t kFastStrip = 32;  // its STRIP: rows an invocation streams
constexpr std::uint32_t kSelectBram = 256 * 4 + 3 * 4;  // select_kth.comp's shared memory
constexpr std::uint64_t kSelectPasses = 4;              // its radix passes, a histogram each
constexpr std::uint32_t kPerKeypointLocal = 64;         // harris.comp, orient.comp
constexpr std::uint32_t kMaxPerKeypointGroups = 64;     // they loop over the list (grid stride)

std::uint32_t per_keypoint_groups(std::uint32_t capacity) {
  return std::min(vk::groups_for(capacity, kPerKeypointLocal), kMaxPerKeypointGroups);
}

struct CandidateGroupsPush {
  std::uint32_t levels, stats_words_per_level;
};

vk::KernelDesc candidate_groups_desc() {
  vk::KernelDesc desc;
  desc.shader = "orb/candidate_groups";
  desc.storage_buffers = 2;
  desc.push_constant_bytes = sizeof(CandidateGroupsPush);
  desc.workgroup_invocations = 64;
  desc.spec.set(0, kPerKeypointLocal).set(1, kMaxPerKeypointGroups);
  return desc;
}

float bits_to_float(std::uint32_t bits) {
  float f = 0;
  std::memcpy(&f, &bits, 4);
  return f;
}

}  // namespace

std::uint32_t candidate_capacity(LevelSize size) {
  return std::max<std::uint32_t>(1, ((size.width + 1) / 2) * ((size.height + 1) / 2));
}

vk::KernelDesc fast_detect_desc(const OrbParams& params) {
  vk::KernelDesc desc;
  desc.shader = "orb/fast_detect";
  desc.storage_buffers = 3;
  desc.push_constant_bytes = sizeof(FastDetectPush);
  desc.workgroup_invocations = kFastLocal;
  desc.spec.set(0, params.fast_threshold).set(1, params.edge_threshold);
  return desc;
}

vk::KernelDesc select_kth_desc(std::uint32_t field) {
  vk::KernelDesc desc;
  desc.shader = "orb/select_kth";
  desc.storage_buffers = 2;
  desc.push_constant_bytes = sizeof(SelectPush);
  desc.workgroup_invocations = 256;
  desc.bram_bytes = kSelectBram;
  desc.spec.set(0, field);
  return desc;
}

vk::KernelDesc harris_desc() {
  vk::KernelDesc desc;
  desc.shader = "orb/harris";
  desc.storage_buffers = 3;
  desc.push_constant_bytes = sizeof(HarrisPush);
  desc.workgroup_invocations = kPerKeypointLocal;
  desc.spec.set(0, kHarrisK).set(1, harris_scale_sq_sq());
  return desc;
}

vk::KernelDesc orient_desc(const OrbParams& params) {
  const auto p = fast_atan2_constants();
  vk::KernelDesc desc;
  desc.shader = "orb/orient";
  desc.storage_buffers = 5;
  desc.push_constant_bytes = sizeof(OrientPush);
  desc.workgroup_invocations = kPerKeypointLocal;
  desc.spec.set(0, params.score == ScoreType::Harris ? 2u : 1u)
      .set(1, params.patch_size / 2)
      .set(2, p[0])
      .set(3, p[1])
      .set(4, p[2])
      .set(5, p[3]);
  return desc;
}

namespace {

std::vector<int> checked_features_per_level(const OrbParams& params) {
  check_params(params);
  return features_per_level(params);
}

vk::KernelDesc clear_desc(std::uint32_t words) {
  vk::KernelDesc desc;
  desc.shader = "orb/clear";
  desc.storage_buffers = 1;
  desc.workgroup_invocations = 64;
  desc.spec.set(0, words);
  return desc;
}

}  // namespace

OrbDetector::OrbDetector(vk::Context& context, const OrbParams& params, LevelSize image)
    : params_(params),
      per_level_(checked_features_per_level(params)),
      pyramid_(context, params, image),
      clear_(context, clear_desc(params.nlevels * kStatsWordsPerLevel)),
      fast_(context, fast_detect_desc(params)),
      select_fast_(context, select_kth_desc(1)),
      select_harris_(context, select_kth_desc(2)),
      harris_(context, harris_desc()),
      orient_(context, orient_desc(params)),
      candidate_groups_(context, candidate_groups_desc()),
      stats_(context, "orb stats", params.nlevels * kStatsWordsPerLevel * 4, vk::Tier::Channel),
      candidate_groups_args_(context, "orb candidate workgroups",
                             params.nlevels * sizeof(VkDispatchIndirectCommand), vk::Tier::Channel),
      umax_(context, "orb patch row ends", (params.patch_size / 2 + 2) * 4, vk::Tier::Dram),
      graph_(context, "orb detect") {
  const std::vector<int> umax = patch_row_ends(params.patch_size);
  umax_.upload(std::span<const int>(umax));
  const bool harris = params.score == ScoreType::Harris;
  for (int l = 0; l < levels(); ++l) {
    const LevelLayout& layout = layouts()[l];
    capacity_.push_back(candidate_capacity(layout.size));
    candidates_.emplace_back(context, "orb candidates " + std::to_string(l),
                             std::size_t{capacity_[l]} * sizeof(GpuCandidate), vk::Tier::Channel);
    keypoints_.emplace_back(context, "orb keypoints " + std::to_string(l),
                            std::size_t{capacity_[l]} * sizeof(GpuKeypoint), vk::Tier::Host);
  }

  graph_.dispatch("orb/clear", clear_, {vk::groups_for(params.nlevels * kStatsWordsPerLevel, 64)})
      .write(0, stats_);
  pyramid_.add_nodes(graph_);
  for (int l = 0; l < levels(); ++l) {
    const LevelLayout& layout = layouts()[l];
    const vk::Groups strips{vk::groups_for(layout.stride / 4, kFastLocal * kFastWords),
                            vk::groups_for(layout.size.height, kFastStrip), 1};
    graph_.dispatch("orb/fast_detect " + std::to_string(l), fast_, strips)
        .read(0, pyramid_.level(l))
        .write(1, candidates_[l])
        .read_write(2, stats_)
        .push(FastDetectPush{layout.size.width, layout.size.height, layout.border, layout.stride,
                             capacity_[l], static_cast<std::uint32_t>(l) * kStatsWordsPerLevel});
  }
  graph_.dispatch("orb/candidate_groups", candidate_groups_, {vk::groups_for(levels(), 64)})
      .read(0, stats_)
      .write(1, candidate_groups_args_)
      .push(CandidateGroupsPush{static_cast<std::uint32_t>(levels()), kStatsWordsPerLevel});
  for (int l = 0; l < levels(); ++l) {
    const LevelLayout& layout = layouts()[l];
    const std::string suffix = " " + std::to_string(l);
    const std::uint32_t base = static_cast<std::uint32_t>(l) * kStatsWordsPerLevel;
    const std::size_t args_offset = std::size_t(l) * sizeof(VkDispatchIndirectCommand);
    const vk::Groups most{per_keypoint_groups(capacity_[l])};
    const auto n = static_cast<std::uint32_t>(per_level_[l]);
    graph_.dispatch("orb/select_fast" + suffix, select_fast_, {1})
        .read(0, candidates_[l])
        .read_write(1, stats_)
        .bram(kSelectPasses * kSelectBram)
        .push(SelectPush{capacity_[l], base, harris ? 2 * n : n});
    if (harris) {
      graph_
          .dispatch_indirect("orb/harris" + suffix, harris_, candidate_groups_args_, args_offset,
                             most)
          .read(0, pyramid_.level(l))
          .read_write(1, candidates_[l])
          .read(2, stats_)
          .push(HarrisPush{layout.border, layout.stride, capacity_[l], base});
      graph_.dispatch("orb/select_harris" + suffix, select_harris_, {1})
          .read(0, candidates_[l])
          .read_write(1, stats_)
          .bram(kSelectPasses * kSelectBram)
          .push(SelectPush{capacity_[l], base, n});
    }
    graph_
        .dispatch_indirect("orb/orient" + suffix, orient_, candidate_groups_args_, args_offset,
                           most)
        .read(0, pyramid_.level(l))
        .read(1, candidates_[l])
        .read_write(2, stats_)
        .read(3, umax_)
        .write(4, keypoints_[l])
        .push(OrientPush{layout.border, layout.stride, capacity_[l], base,
                         static_cast<std::uint32_t>(l)});
  }
  graph_.record();
}

std::vector<cv::KeyPoint> OrbDetector::detect(const cv::Mat& gray) {
  pyramid_.upload(gray);
  graph_.run();
  const std::vector<std::uint32_t> words = stats();
  std::vector<cv::KeyPoint> out;
  for (int l = 0; l < levels(); ++l) {
    const std::uint32_t* s = &words[std::size_t(l) * kStatsWordsPerLevel];
    if (s[0] > capacity_[l] || s[3] > capacity_[l]) {
      throw Error("ORB level " + std::to_string(l) + ": " + std::to_string(s[0]) +
                  " FAST candidates overflowed the list of " + std::to_string(capacity_[l]));
    }
    std::vector<GpuKeypoint> records = kept(l);
    std::sort(records.begin(), records.end(), [](const GpuKeypoint& a, const GpuKeypoint& b) {
      const float ra = bits_to_float(a.response), rb = bits_to_float(b.response);
      if (ra != rb) {
        return ra > rb;
      }
      const std::uint32_t ya = a.xy >> 16, yb = b.xy >> 16;
      return ya != yb ? ya < yb : (a.xy & 0xFFFFu) < (b.xy & 0xFFFFu);
    });
    const float scale = layouts()[l].scale;
    for (const GpuKeypoint& r : records) {
      cv::KeyPoint kp;
      kp.pt = cv::Point2f(static_cast<float>(r.xy & 0xFFFFu) * scale,
                          static_cast<float>(r.xy >> 16) * scale);
      kp.size = static_cast<float>(params_.patch_size) * scale;
      kp.angle = bits_to_float(r.angle);
      kp.response = bits_to_float(r.response);
      kp.octave = static_cast<int>(r.level);
      kp.class_id = -1;
      out.push_back(kp);
    }
  }
  return out;
}

std::vector<std::uint32_t> OrbDetector::stats() const {
  return stats_.download_as<std::uint32_t>(std::size_t(levels()) * kStatsWordsPerLevel);
}

std::vector<GpuCandidate> OrbDetector::candidates(int level) const {
  const std::uint32_t count =
      std::min(stats()[std::size_t(level) * kStatsWordsPerLevel], capacity_.at(level));
  return candidates_.at(level).download_as<GpuCandidate>(count);
}

std::vector<GpuKeypoint> OrbDetector::kept(int level) const {
  const std::uint32_t count =
      std::min(stats()[std::size_t(level) * kStatsWordsPerLevel + 3], capacity_.at(level));
  return keypoints_.at(level).download_as<GpuKeypoint>(count);
}

std::vector<std::uint32_t> OrbDetector::candidate_groups() const {
  const std::vector<VkDispatchIndirectCommand> args =
      candidate_groups_args_.download_as<VkDispatchIndirectCommand>(std::size_t(levels()));
  std::vector<std::uint32_t> x;
  x.reserve(args.size());
  for (const VkDispatchIndirectCommand& command : args) {
    x.push_back(command.x);
  }
  return x;
}

void OrbDetector::poison_outputs(std::uint32_t word) {
  pyramid_.poison_outputs(word);
  stats_.fill(word);
  candidate_groups_args_.fill(word);
  for (auto& b : candidates_) {
    b.fill(word);
  }
  for (auto& b : keypoints_) {
    b.fill(word);
  }
}

}  // namespace vkslam::orb
