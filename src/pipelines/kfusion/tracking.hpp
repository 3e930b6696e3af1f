#pragma once
// KinectFusion tracking (SLAMBench's trackKernel, reduceKernel, updatePoseKernel and
// checkPoseKernel): projective point-to-plane ICP, coarse to fine over the input pyramid.
//
// Per pyramid level one graph, recorded once and replayed per ICP iteration:
//   track         (input vertex, normal: Dram, reference vertex, normal: Dram,
//                  TrackParams: Host)                                  -> TrackData: Dram
//   reduce        (TrackData: Dram; 8 KiB Bram tree)                   -> partial sums: Channel
//   reduce_final  (partial sums: Channel; 8 KiB Bram tree)             -> 32 floats: Host
// Between runs the host solves the 6x6 system in double (Eigen), updates the pose and rewrites
// the TrackParams buffer.
//
// Poses are camera-to-world (SLAMBench's pose), Eigen::Matrix4d, metres.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <span>
#include <vector>

#include "pipelines/kfusion/types.hpp"
#include "util/se3.hpp"
#include "vk/buffer.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::kfusion {

using Reduction = std::array<float, kReduceSize>;
using Twist = util::Twist;  // (translation m, rotation rad), TooN's SE3 order

// SLAMBench's defaults (constant_parameters.h and default_parameters.h of SLAMBench 1.x).
struct TrackingConfig {
  float dist_threshold_m = 0.1f;  // trackKernel: farther reference points are no match
  float normal_threshold = 0.8f;  // trackKernel: least cosine between the normals
  double icp_threshold = 1e-5;    // updatePoseKernel: converged when |x| falls below
  double track_threshold = 0.15;  // checkPoseKernel: least inliers / compute-size pixels
  double max_residual_m = 2e-2;   // checkPoseKernel: largest RMS point-to-plane residual
  std::vector<int> pyramid_iterations{10, 5, 4};  // level 0 (full size) first
};

// Binding 4 of track: a Host-tier buffer rewritten before every ICP iteration. std430.
struct TrackParams {
  glm::mat4 world_from_camera;  // Ttrack: the current estimate of the input camera's pose
  glm::mat4 reference_view;     // K * inverse(raycast pose): world to reference pixels
};
static_assert(sizeof(TrackParams) == 128);
TrackParams make_track_params(const Eigen::Matrix4d& world_from_camera,
                              const Eigen::Matrix4d& reference_view);

// track. Specialization constants 0..5: input width, height, reference width, height,
// distance threshold (m), normal threshold. 8x8 workgroups over the input level.
// Bindings: 0 input vertex (vec4, camera frame), 1 input normal (vec4), 2 reference vertex
// (vec4, world frame), 3 reference normal (vec4), 4 TrackParams (Host), 5 TrackData output,
// one row per input pixel (input width * height rows, row-major; SLAMBench strides by the
// reference width instead). No push constants.
constexpr std::uint32_t kTrackLocalSize = 8;
vk::KernelDesc track_desc(std::uint32_t in_width, std::uint32_t in_height, std::uint32_t ref_width,
                          std::uint32_t ref_height, const TrackingConfig& config);
vk::Groups track_groups(std::uint32_t in_width, std::uint32_t in_height);

// reduce: 64 invocations a workgroup, each adding kReduceItemsPerInvocation rows in order, then
// a 6-level tree in shared memory. Specialization constants: 0 rows, 1 items per invocation.
// Bindings: 0 TrackData (rows), 1 partial sums (32 floats per workgroup). No push constants.
// reduce_final: one workgroup of 64; invocation t adds partials t, t + 64, ... in order, then
// the tree. Specialization constant 0: workgroups of reduce. Bindings: 0 partial sums,
// 1 the 32 sums (Reduction). No push constants.
constexpr std::uint32_t kReduceLocalSize = 64;
constexpr std::uint32_t kReduceItemsPerInvocation = 16;
constexpr std::uint32_t kReduceBramBytes = kReduceSize * kReduceLocalSize * 4;
std::uint32_t reduce_groups(std::uint32_t rows);
vk::KernelDesc reduce_desc(std::uint32_t rows);
vk::KernelDesc reduce_final_desc(std::uint32_t rows);
// Bytes one workgroup moves through the tree's shared memory: stores, then per level 2 loads and
// a store per addition, then the 32 totals.
std::uint64_t reduce_bram_bytes_per_group();
// The most float additions any reduced value passes through: in-order rows, tree, in-order
// partials, tree. Precision: each of the 28 sums is then within gamma_(depth + 1) * sum |term|
// of the exact sum (one rounding of the product, depth additions; Higham 2002, 4.2), with
// gamma_k = k u / (1 - k u), u = 2^-24. At 320x240 the depth is 16 + 6 + 2 + 6 = 30, so the
// bound is 1.9e-6 of the sum of magnitudes (SLAMBench's float OpenMP sums run in order over
// thousands of rows). The four counts are integers below 2^24, summed exactly.
std::uint32_t reduce_summation_depth(std::uint32_t rows);

// SLAMBench's getCameraMatrix: [fx 0 cx 0; 0 fy cy 0; 0 0 1 0; 0 0 0 1].
Eigen::Matrix4d camera_matrix(const CameraK& k);
// K * inverse(raycast pose), the matrix track projects the moved input vertices with.
Eigen::Matrix4d reference_view(const CameraK& k, const Eigen::Matrix4d& raycast_pose);

// SLAMBench's solve(): J^T J x = J^T e by SVD, singular values under 1e-6 of the largest taken
// as zero (TooN's backsub(b, 1e6)).
Twist solve_icp(const Reduction& reduction);
// updatePoseKernel: pose = exp(x) * pose (util::se3_exp); true when |x| < icp_threshold
// (converged).
bool update_pose(Eigen::Matrix4d& pose, const Reduction& reduction, double icp_threshold);
// checkPoseKernel: rejects the frame when the RMS residual sqrt(error / inliers) exceeds
// max_residual_m or inliers / (width * height) is under track_threshold (width, height: the
// compute size), and then restores old_pose. Returns whether the frame is tracked.
bool check_pose(Eigen::Matrix4d& pose, const Eigen::Matrix4d& old_pose, const Reduction& reduction,
                std::uint32_t width, std::uint32_t height, const TrackingConfig& config);

// One pyramid level of the input: vertex and normal maps (vec4 per pixel, camera frame).
struct TrackLevelInput {
  const vk::Buffer* vertex = nullptr;
  const vk::Buffer* normal = nullptr;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
};

struct TrackingOutcome {
  bool tracked = false;   // check_pose accepted the pose
  int iterations = 0;     // ICP iterations run, all levels
  Reduction reduction{};  // the last iteration's sums (level 0)
};

// SLAMBench's Kfusion::tracking() after the pyramid is built: the level graphs and the loop.
class IcpTracker {
 public:
  // levels[0] is the full compute size, equal to the reference maps' size; level l is
  // (width >> l, height >> l). The buffers must outlive the tracker.
  IcpTracker(vk::Context& context, std::span<const TrackLevelInput> levels,
             const vk::Buffer& reference_vertex, const vk::Buffer& reference_normal,
             TrackingConfig config = {});
  IcpTracker(const IcpTracker&) = delete;  // the graphs point at the members
  IcpTracker& operator=(const IcpTracker&) = delete;

  // ICP from `pose` (the previous frame's) against the reference maps raycast at raycast_pose
  // with camera k (compute size), coarse level first; then check_pose, which restores the old
  // pose on failure.
  TrackingOutcome track(Eigen::Matrix4d& pose, const Eigen::Matrix4d& raycast_pose,
                        const CameraK& k);
  // One iteration's device work at a level: track at `pose`, reduce, read back the 32 sums.
  Reduction track_and_reduce(std::size_t level, const Eigen::Matrix4d& pose,
                             const Eigen::Matrix4d& view);

  std::size_t levels() const { return levels_.size(); }
  const TrackingConfig& config() const { return config_; }
  // The level's TrackData (width * height rows) after its latest run; level 0 is what
  // renderTrack draws.
  const vk::Buffer& track_data(std::size_t level) const;
  vk::Buffer& track_data(std::size_t level);
  const vk::Graph& graph(std::size_t level) const;
  // Fills every buffer the graphs write with `word`, so a test sees any row left unwritten.
  void poison_outputs(std::uint32_t word);

 private:
  struct Level {
    Level(vk::Context& context, const TrackLevelInput& input, std::uint32_t ref_width,
          std::uint32_t ref_height, const TrackingConfig& config, std::size_t index);
    TrackLevelInput input;
    vk::Kernel track;
    vk::Kernel reduce;
    vk::Kernel reduce_final;
    vk::Buffer track_data;
    vk::Buffer partials;
    vk::Buffer reduction;
    std::unique_ptr<vk::Graph> graph;
  };

  TrackingConfig config_;
  std::uint32_t ref_width_ = 0;
  std::uint32_t ref_height_ = 0;
  vk::Buffer params_;
  std::vector<std::unique_ptr<Level>> levels_;
};

}  // namespace vkslam::kfusion
