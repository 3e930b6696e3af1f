#pragma once
// The FastSLAM 2.0 functional blocks of the seed (fastslam2-opencl-fpga.txt, Fig. 1) as graphs
// over all particles, one shader each in shaders/fastslam/:
//
//   FB1 fastslam/fb1_predict        params (Host), poses (Dram) -> poses, covariances P (Dram)
//   FB3 fastslam/fb3_proposal       + map, observations (Host) -> poses (sampled from the proposal)
//   FB4 fastslam/fb4_update         -> map (EKF of the matched landmarks), poses' log weights
//   FB5 fastslam/fb5_initialize     -> map (inverse-depth initialization of new landmarks)
//   FB6 fastslam/fb6_partial_sums   poses -> K sub-task sums of the weights and squares (Host)
//       fastslam/fb6_block_prefix   poses -> per-block inclusive prefix of the weights (double)
//       fastslam/fb6_block_scan     -> block offsets and the total
//       fastslam/fb6_ancestors      -> ancestors, the resampled poses (second pose buffer)
//       fastslam/fb6_copy_maps      map, ancestors -> the second map buffer
//
// FB2 (FAST and ZMSSD matching, on the host as in the seed) lives in src/slam/fastslam. Poses and
// maps are ping-pong pairs; resampling writes the other one and flips, so no copy races itself.
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pipelines/fastslam/types.hpp"
#include "vk/buffer.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::fastslam {

class FastSlamBlocks {
 public:
  FastSlamBlocks(vk::Context& context, std::uint32_t particles, std::uint32_t landmark_capacity,
                 std::uint32_t max_observations);
  ~FastSlamBlocks();

  std::uint32_t particles() const { return particles_; }
  std::uint32_t landmark_capacity() const { return landmark_capacity_; }

  // Uploads all particles' poses and clears every map slot (unused).
  void reset(std::span<const Pose> poses);
  // Maps are slot-major on the device; these take and give them particle-major
  // (particle i's slot s at i * capacity + s).
  void set_map(std::span<const Landmark> map);
  void set_covariances(std::span<const PoseCovariance> c);  // for tests of FB3-FB5 alone
  // The step's parameters; particles and landmark_capacity are filled in here.
  void set_params(FilterParams params);
  void set_observations(std::span<const Observation> observations);

  void predict();     // FB1
  void proposal();    // FB3
  void update();      // FB4
  void initialize();  // FB5
  // FB6: the K sub-task sums, read back and combined in double.
  WeightSummary weight_summary();
  std::vector<PartialSum> partial_sums() const;  // the last weight_summary()'s K results
  // FB6: systematic resampling with draw u0 in [0, 1), the maps copied from the ancestors.
  void resample(const WeightSummary& summary, float offset);

  std::vector<Pose> poses() const;
  Pose pose(std::uint32_t particle) const;
  std::vector<PoseCovariance> covariances() const;
  std::vector<Landmark> map() const;
  std::vector<Landmark> particle_map(std::uint32_t particle) const;
  std::vector<std::uint32_t> ancestors() const;  // of the last resample()
  // Fills every kernel-written buffer with `word` (tests).
  void poison(std::uint32_t word);

  // GPU milliseconds of each block's last run, "fb1".."fb6" (fb6: sums plus resampling, if any).
  const std::map<std::string, double>& last_ms() const { return last_ms_; }
  void clear_timings() { last_ms_.clear(); }
  // The graphs, for the FPGA model and reports: fb1 fb3 fb4 fb5 fb6_sums fb6_resample.
  std::vector<const vk::Graph*> graphs() const;

 private:
  struct Resources;
  std::uint32_t particles_;
  std::uint32_t landmark_capacity_;
  std::uint32_t max_observations_;
  std::unique_ptr<Resources> res_;
  int current_ = 0;  // which of the ping-pong pair holds the particles
  std::map<std::string, double> last_ms_;
};

}  // namespace vkslam::fastslam
