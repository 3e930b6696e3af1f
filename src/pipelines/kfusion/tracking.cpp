#include "pipelines/kfusion/tracking.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "util/error.hpp"

namespace vkslam::kfusion {
namespace {

constexpr std::size_t kMapElementBytes = sizeof(glm::vec4);

glm::mat4 to_glm(const Eigen::Matrix4d& m) {
  glm::mat4 out(1.0f);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      out[c][r] = static_cast<float>(m(r, c));
    }
  }
  return out;
}

void check_map(const vk::Buffer& buffer, std::uint32_t width, std::uint32_t height,
               const std::string& what) {
  const std::size_t needed = std::size_t{width} * height * kMapElementBytes;
  if (buffer.size() < needed) {
    throw Error("kfusion tracking: " + what + " (" + buffer.name() + ") holds " +
                std::to_string(buffer.size()) + " bytes, a " + std::to_string(width) + "x" +
                std::to_string(height) + " map needs " + std::to_string(needed));
  }
}

}  // namespace

TrackParams make_track_params(const Eigen::Matrix4d& world_from_camera,
                              const Eigen::Matrix4d& reference_view) {
  return {to_glm(world_from_camera), to_glm(reference_view)};
}

vk::KernelDesc track_desc(std::uint32_t in_width, std::uint32_t in_height, std::uint32_t ref_width,
                          std::uint32_t ref_height, const TrackingConfig& config) {
  vk::KernelDesc desc;
  desc.shader = "kfusion/track";
  desc.storage_buffers = 6;
  desc.workgroup_invocations = kTrackLocalSize * kTrackLocalSize;
  desc.spec.set(0, in_width)
      .set(1, in_height)
      .set(2, ref_width)
      .set(3, ref_height)
      .set(4, config.dist_threshold_m)
      .set(5, config.normal_threshold);
  return desc;
}

vk::Groups track_groups(std::uint32_t in_width, std::uint32_t in_height) {
  return {vk::groups_for(in_width, kTrackLocalSize), vk::groups_for(in_height, kTrackLocalSize)};
}

std::uint32_t reduce_groups(std::uint32_t rows) {
  return vk::groups_for(rows, kReduceLocalSize * kReduceItemsPerInvocation);
}

vk::KernelDesc reduce_desc(std::uint32_t rows) {
  vk::KernelDesc desc;
  desc.shader = "kfusion/reduce";
  desc.storage_buffers = 2;
  desc.workgroup_invocations = kReduceLocalSize;
  desc.bram_bytes = kReduceBramBytes;
  desc.spec.set(0, rows).set(1, kReduceItemsPerInvocation);
  return desc;
}

vk::KernelDesc reduce_final_desc(std::uint32_t rows) {
  vk::KernelDesc desc;
  desc.shader = "kfusion/reduce_final";
  desc.storage_buffers = 2;
  desc.workgroup_invocations = kReduceLocalSize;
  desc.bram_bytes = kReduceBramBytes;
  desc.spec.set(0, reduce_groups(rows));
  return desc;
}

std::uint64_t reduce_bram_bytes_per_group() {
  // In vec4s: the stores, then per tree addition two loads and a store, then the totals.
  const std::uint64_t vec4s = kReduceSize / 4;
  const std::uint64_t additions = vec4s * (kReduceLocalSize - 1);
  return 16 * (vec4s * kReduceLocalSize + 3 * additions + vec4s);
}

std::uint32_t reduce_summation_depth(std::uint32_t rows) {
  std::uint32_t tree = 0;
  while ((1u << tree) < kReduceLocalSize) {
    ++tree;
  }
  const std::uint32_t groups = reduce_groups(rows);
  return kReduceItemsPerInvocation + tree + vk::groups_for(groups, kReduceLocalSize) + tree;
}

Eigen::Matrix4d camera_matrix(const CameraK& k) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = k.fx;
  m(1, 1) = k.fy;
  m(0, 2) = k.cx;
  m(1, 2) = k.cy;
  return m;
}

Eigen::Matrix4d reference_view(const CameraK& k, const Eigen::Matrix4d& raycast_pose) {
  return camera_matrix(k) * raycast_pose.inverse();
}

Twist solve_icp(const Reduction& reduction) {
  Twist b;
  for (int i = 0; i < 6; ++i) {
    b(i) = reduction[1 + i];
  }
  Eigen::Matrix<double, 6, 6> jtj;
  int slot = 7;
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) {
      jtj(r, c) = jtj(c, r) = reduction[slot++];
    }
  }
  Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(jtj, Eigen::ComputeFullU | Eigen::ComputeFullV);
  svd.setThreshold(1e-6);
  return svd.solve(b);
}

bool update_pose(Eigen::Matrix4d& pose, const Reduction& reduction, double icp_threshold) {
  const Twist x = solve_icp(reduction);
  if (!x.allFinite()) {
    return true;  // nothing sensible to apply; check_pose rejects such sums
  }
  pose = util::se3_exp(x).matrix() * pose;
  return x.norm() < icp_threshold;
}

bool check_pose(Eigen::Matrix4d& pose, const Eigen::Matrix4d& old_pose, const Reduction& reduction,
                std::uint32_t width, std::uint32_t height, const TrackingConfig& config) {
  const double error = reduction[0];
  const double inliers = reduction[28];
  const double pixels = static_cast<double>(width) * height;
  const bool tracked = inliers > 0 && std::isfinite(error) &&
                       std::sqrt(error / inliers) <= config.max_residual_m &&
                       inliers / pixels >= config.track_threshold;
  if (!tracked) {
    pose = old_pose;
  }
  return tracked;
}

IcpTracker::Level::Level(vk::Context& context, const TrackLevelInput& level_input,
                         std::uint32_t ref_width, std::uint32_t ref_height,
                         const TrackingConfig& config, std::size_t index)
    : input(level_input),
      track(context, track_desc(input.width, input.height, ref_width, ref_height, config)),
      reduce(context, reduce_desc(input.width * input.height)),
      reduce_final(context, reduce_final_desc(input.width * input.height)),
      track_data(context, "kfusion track data " + std::to_string(index),
                 std::size_t{input.width} * input.height * sizeof(TrackData), vk::Tier::Dram),
      partials(context, "kfusion reduce partials " + std::to_string(index),
               std::size_t{reduce_groups(input.width * input.height)} * kReduceSize * 4,
               vk::Tier::Channel),
      reduction(context, "kfusion reduction " + std::to_string(index), kReduceSize * 4,
                vk::Tier::Host),
      graph(std::make_unique<vk::Graph>(context, "kfusion track " + std::to_string(index))) {}

IcpTracker::IcpTracker(vk::Context& context, std::span<const TrackLevelInput> levels,
                       const vk::Buffer& reference_vertex, const vk::Buffer& reference_normal,
                       TrackingConfig config)
    : config_(std::move(config)),
      params_(context, "kfusion track parameters", sizeof(TrackParams), vk::Tier::Host) {
  if (levels.empty()) {
    throw Error("kfusion tracking: no pyramid levels");
  }
  if (config_.pyramid_iterations.size() != levels.size()) {
    throw Error("kfusion tracking: " + std::to_string(config_.pyramid_iterations.size()) +
                " pyramid iteration counts for " + std::to_string(levels.size()) + " levels");
  }
  ref_width_ = levels[0].width;
  ref_height_ = levels[0].height;
  check_map(reference_vertex, ref_width_, ref_height_, "the reference vertex map");
  check_map(reference_normal, ref_width_, ref_height_, "the reference normal map");
  params_.fill(0);
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const TrackLevelInput& in = levels[l];
    const std::string name = "level " + std::to_string(l);
    if (in.vertex == nullptr || in.normal == nullptr || in.width == 0 || in.height == 0) {
      throw Error("kfusion tracking: " + name + " has no maps");
    }
    check_map(*in.vertex, in.width, in.height, name + "'s vertex map");
    check_map(*in.normal, in.width, in.height, name + "'s normal map");
    levels_.push_back(std::make_unique<Level>(context, in, ref_width_, ref_height_, config_, l));

    Level& level = *levels_.back();
    const std::uint32_t rows = in.width * in.height;
    const std::size_t level_map_bytes = std::size_t{rows} * kMapElementBytes;
    const std::size_t ref_map_bytes = std::size_t{ref_width_} * ref_height_ * kMapElementBytes;
    const std::uint32_t groups = reduce_groups(rows);
    level.graph->dispatch("kfusion/track", level.track, track_groups(in.width, in.height))
        .read(0, *in.vertex, level_map_bytes)
        .read(1, *in.normal, level_map_bytes)
        .read(2, reference_vertex, ref_map_bytes)
        .read(3, reference_normal, ref_map_bytes)
        .read(4, params_)
        .write(5, level.track_data);
    level.graph->dispatch("kfusion/reduce", level.reduce, {groups})
        .read(0, level.track_data)
        .write(1, level.partials)
        .bram(groups * reduce_bram_bytes_per_group());
    level.graph->dispatch("kfusion/reduce_final", level.reduce_final, {1})
        .read(0, level.partials)
        .write(1, level.reduction)
        .bram(reduce_bram_bytes_per_group());
    level.graph->record();
  }
}

Reduction IcpTracker::track_and_reduce(std::size_t level, const Eigen::Matrix4d& pose,
                                       const Eigen::Matrix4d& view) {
  Level& l = *levels_.at(level);
  const TrackParams params = make_track_params(pose, view);
  params_.upload(&params, sizeof(params));
  l.graph->run();
  Reduction out{};
  l.reduction.download(out.data(), sizeof(out));
  return out;
}

TrackingOutcome IcpTracker::track(Eigen::Matrix4d& pose, const Eigen::Matrix4d& raycast_pose,
                                  const CameraK& k) {
  const Eigen::Matrix4d old_pose = pose;
  const Eigen::Matrix4d view = reference_view(k, raycast_pose);
  TrackingOutcome outcome;
  for (std::size_t level = levels_.size(); level-- > 0;) {
    for (int i = 0; i < config_.pyramid_iterations[level]; ++i) {
      outcome.reduction = track_and_reduce(level, pose, view);
      ++outcome.iterations;
      if (update_pose(pose, outcome.reduction, config_.icp_threshold)) {
        break;
      }
    }
  }
  outcome.tracked = check_pose(pose, old_pose, outcome.reduction, ref_width_, ref_height_, config_);
  return outcome;
}

const vk::Buffer& IcpTracker::track_data(std::size_t level) const {
  return levels_.at(level)->track_data;
}
vk::Buffer& IcpTracker::track_data(std::size_t level) {
  return levels_.at(level)->track_data;
}
const vk::Graph& IcpTracker::graph(std::size_t level) const {
  return *levels_.at(level)->graph;
}

void IcpTracker::poison_outputs(std::uint32_t word) {
  for (auto& level : levels_) {
    level->track_data.fill(word);
    level->partials.fill(word);
    level->reduction.fill(word);
  }
}

}  // namespace vkslam::kfusion
