#include "pipelines/fastslam/blocks.hpp"

#include <algorithm>
#include <array>
#include <string>

#include "util/error.hpp"

namespace vkslam::fastslam {
namespace {

constexpr std::uint32_t kLocal = 64;
constexpr std::uint32_t kMaxParticles = 1u << 20;
constexpr std::uint32_t kMaxLandmarks = 4096;

vk::KernelDesc desc(const std::string& name, std::uint32_t buffers, std::uint32_t local = kLocal) {
  vk::KernelDesc d;
  d.shader = "fastslam/" + name;
  d.storage_buffers = buffers;
  d.workgroup_invocations = local;
  d.spec.set(0, local);
  return d;
}

}  // namespace

struct FastSlamBlocks::Resources {
  Resources(vk::Context& c, std::uint32_t n, std::uint32_t l, std::uint32_t m)
      : fb1(c, desc("fb1_predict", 3)),
        fb3(c, desc("fb3_proposal", 5)),
        fb4(c, desc("fb4_update", 5)),
        fb5(c, desc("fb5_initialize", 5)),
        fb6_sums(c,
                 [] {
                   vk::KernelDesc d = desc("fb6_partial_sums", 3);
                   d.spec.set(1, kSubtasks);
                   return d;
                 }()),
        fb6_prefix(c,
                   [] {
                     vk::KernelDesc d = desc("fb6_block_prefix", 5, kBlock);
                     d.bram_bytes = 2 * kBlock * sizeof(double);
                     return d;
                   }()),
        fb6_scan(c,
                 [] {
                   vk::KernelDesc d;
                   d.shader = "fastslam/fb6_block_scan";
                   d.storage_buffers = 3;
                   d.workgroup_invocations = 1;
                   d.spec.set(0, kBlock);
                   return d;
                 }()),
        fb6_ancestors(c,
                      [] {
                        vk::KernelDesc d = desc("fb6_ancestors", 7);
                        d.spec.set(1, kBlock);
                        return d;
                      }()),
        fb6_copy(c, desc("fb6_copy_maps", 4)),
        params(c, "fastslam params", sizeof(FilterParams), vk::Tier::Host),
        observations(c, "fastslam observations", sizeof(Observation) * std::max(m, 1u),
                     vk::Tier::Host),
        covariances(c, "fastslam pose covariances", sizeof(PoseCovariance) * n, vk::Tier::Dram),
        partials(c, "fastslam fb6 partial sums", sizeof(PartialSum) * kSubtasks, vk::Tier::Host),
        resample_params(c, "fastslam resample params", 16, vk::Tier::Host),
        prefix(c, "fastslam weight prefix", sizeof(double) * n, vk::Tier::Dram),
        block_totals(c, "fastslam block totals", sizeof(double) * vk::groups_for(n, kBlock),
                     vk::Tier::Dram),
        block_offsets(c, "fastslam block offsets", sizeof(double) * (vk::groups_for(n, kBlock) + 1),
                      vk::Tier::Dram),
        ancestors(c, "fastslam ancestors", sizeof(std::uint32_t) * n, vk::Tier::Dram) {
    for (int k = 0; k < 2; ++k) {
      poses[k] =
          vk::Buffer(c, "fastslam poses " + std::to_string(k), sizeof(Pose) * n, vk::Tier::Dram);
      maps[k] = vk::Buffer(c, "fastslam map " + std::to_string(k),
                           sizeof(Landmark) * std::size_t(n) * l, vk::Tier::Dram);
    }
    const vk::Groups per_particle{vk::groups_for(n, kLocal), 1, 1};
    for (int k = 0; k < 2; ++k) {
      vk::Buffer& pose = poses[k];
      vk::Buffer& map = maps[k];
      graph_fb1[k] = std::make_unique<vk::Graph>(c, "fastslam fb1");
      graph_fb1[k]
          ->dispatch("fastslam/fb1_predict", fb1, per_particle)
          .read(0, params)
          .read_write(1, pose)
          .write(2, covariances);
      graph_fb3[k] = std::make_unique<vk::Graph>(c, "fastslam fb3");
      graph_fb3[k]
          ->dispatch("fastslam/fb3_proposal", fb3, per_particle)
          .read(0, params)
          .read_write(1, pose)
          .read(2, covariances)
          .read(3, map)
          .read(4, observations);
      graph_fb4[k] = std::make_unique<vk::Graph>(c, "fastslam fb4");
      graph_fb4[k]
          ->dispatch("fastslam/fb4_update", fb4, per_particle)
          .read(0, params)
          .read_write(1, pose)
          .read(2, covariances)
          .read_write(3, map)
          .read(4, observations);
      graph_fb5[k] = std::make_unique<vk::Graph>(c, "fastslam fb5");
      graph_fb5[k]
          ->dispatch("fastslam/fb5_initialize", fb5, per_particle)
          .read(0, params)
          .read(1, pose)
          .read(2, covariances)
          .read_write(3, map)
          .read(4, observations);
      graph_sums[k] = std::make_unique<vk::Graph>(c, "fastslam fb6 sums");
      graph_sums[k]
          ->dispatch("fastslam/fb6_partial_sums", fb6_sums,
                     {vk::groups_for(kSubtasks, kLocal), 1, 1})
          .read(0, params)
          .read(1, pose)
          .write(2, partials);
      vk::Buffer& next_pose = poses[1 - k];
      vk::Buffer& next_map = maps[1 - k];
      graph_resample[k] = std::make_unique<vk::Graph>(c, "fastslam fb6 resample");
      vk::Graph& g = *graph_resample[k];
      g.dispatch("fastslam/fb6_block_prefix", fb6_prefix, {vk::groups_for(n, kBlock), 1, 1})
          .read(0, params)
          .read(1, pose)
          .read(2, resample_params)
          .write(3, prefix)
          .write(4, block_totals)
          .bram(std::uint64_t{2} * kBlock * sizeof(double) * vk::groups_for(n, kBlock));
      g.dispatch("fastslam/fb6_block_scan", fb6_scan, {1, 1, 1})
          .read(0, params)
          .read(1, block_totals)
          .write(2, block_offsets);
      g.dispatch("fastslam/fb6_ancestors", fb6_ancestors, per_particle)
          .read(0, params)
          .read(1, pose)
          .read(2, resample_params)
          .read(3, prefix)
          .read(4, block_offsets)
          .write(5, ancestors)
          .write(6, next_pose);
      g.dispatch("fastslam/fb6_copy_maps", fb6_copy, {vk::groups_for(n, kLocal), l, 1})
          .read(0, params)
          .read(1, ancestors)
          .read(2, map)
          .write(3, next_map);
      for (vk::Graph* graph : {graph_fb1[k].get(), graph_fb3[k].get(), graph_fb4[k].get(),
                               graph_fb5[k].get(), graph_sums[k].get(), &g}) {
        graph->record();
      }
    }
  }

  vk::Kernel fb1, fb3, fb4, fb5, fb6_sums, fb6_prefix, fb6_scan, fb6_ancestors, fb6_copy;
  vk::Buffer params, observations, covariances, partials, resample_params, prefix, block_totals,
      block_offsets, ancestors;
  std::array<vk::Buffer, 2> poses, maps;
  std::array<std::unique_ptr<vk::Graph>, 2> graph_fb1, graph_fb3, graph_fb4, graph_fb5, graph_sums,
      graph_resample;
};

FastSlamBlocks::FastSlamBlocks(vk::Context& context, std::uint32_t particles,
                               std::uint32_t landmark_capacity, std::uint32_t max_observations)
    : particles_(particles),
      landmark_capacity_(landmark_capacity),
      max_observations_(max_observations) {
  if (particles == 0 || particles > kMaxParticles) {
    throw Error("FastSLAM: --particles must be 1.." + std::to_string(kMaxParticles) + " (got " +
                std::to_string(particles) + ")");
  }
  if (landmark_capacity == 0 || landmark_capacity > kMaxLandmarks) {
    throw Error("FastSLAM: the landmark capacity must be 1.." + std::to_string(kMaxLandmarks) +
                " (got " + std::to_string(landmark_capacity) + ")");
  }
  res_ = std::make_unique<Resources>(context, particles, landmark_capacity, max_observations);
  res_->params.fill(0);
  res_->observations.fill(0);
  res_->covariances.fill(0);
  res_->partials.fill(0);
  res_->resample_params.fill(0);
  res_->prefix.fill(0);
  res_->block_totals.fill(0);
  res_->block_offsets.fill(0);
  res_->ancestors.fill(0);
  for (int k = 0; k < 2; ++k) {
    res_->poses[k].fill(0);
    res_->maps[k].fill(0);
  }
}

FastSlamBlocks::~FastSlamBlocks() = default;

void FastSlamBlocks::reset(std::span<const Pose> poses) {
  if (poses.size() != particles_) {
    throw Error("FastSLAM: " + std::to_string(poses.size()) + " initial poses for " +
                std::to_string(particles_) + " particles");
  }
  current_ = 0;
  res_->poses[0].upload(poses);
  res_->maps[0].fill(0);
}

void FastSlamBlocks::set_map(std::span<const Landmark> map) {
  if (map.size() != std::size_t(particles_) * landmark_capacity_) {
    throw Error("FastSLAM: a map of " + std::to_string(map.size()) + " slots; expected " +
                std::to_string(std::size_t(particles_) * landmark_capacity_));
  }
  // particle-major in, slot-major on the device
  std::vector<Landmark> slot_major(map.size());
  for (std::size_t i = 0; i < particles_; ++i) {
    for (std::size_t s = 0; s < landmark_capacity_; ++s) {
      slot_major[s * particles_ + i] = map[i * landmark_capacity_ + s];
    }
  }
  res_->maps[current_].upload(std::span<const Landmark>(slot_major));
}

void FastSlamBlocks::set_covariances(std::span<const PoseCovariance> c) {
  res_->covariances.upload(c.subspan(0, std::min<std::size_t>(c.size(), particles_)));
}

void FastSlamBlocks::set_params(FilterParams params) {
  params.particles = particles_;
  params.landmark_capacity = landmark_capacity_;
  if (params.observation_count > max_observations_) {
    throw Error("FastSLAM: " + std::to_string(params.observation_count) +
                " observations; at most " + std::to_string(max_observations_));
  }
  res_->params.upload(&params, sizeof(params));
}

void FastSlamBlocks::set_observations(std::span<const Observation> observations) {
  if (observations.size() > max_observations_) {
    throw Error("FastSLAM: " + std::to_string(observations.size()) + " observations; at most " +
                std::to_string(max_observations_));
  }
  for (const Observation& o : observations) {
    if (o.slot >= landmark_capacity_) {
      throw Error("FastSLAM: observation of landmark slot " + std::to_string(o.slot) +
                  " beyond the capacity " + std::to_string(landmark_capacity_));
    }
  }
  if (!observations.empty()) {
    res_->observations.upload(observations);
  }
}

void FastSlamBlocks::predict() {
  res_->graph_fb1[current_]->run();
  last_ms_["fb1"] = res_->graph_fb1[current_]->last_run_ms();
}

void FastSlamBlocks::proposal() {
  res_->graph_fb3[current_]->run();
  last_ms_["fb3"] = res_->graph_fb3[current_]->last_run_ms();
}

void FastSlamBlocks::update() {
  res_->graph_fb4[current_]->run();
  last_ms_["fb4"] = res_->graph_fb4[current_]->last_run_ms();
}

void FastSlamBlocks::initialize() {
  res_->graph_fb5[current_]->run();
  last_ms_["fb5"] = res_->graph_fb5[current_]->last_run_ms();
}

WeightSummary FastSlamBlocks::weight_summary() {
  res_->graph_sums[current_]->run();
  last_ms_["fb6"] = res_->graph_sums[current_]->last_run_ms();
  const auto partials = this->partial_sums();
  return combine_partial_sums(partials.data(), std::uint32_t(partials.size()));
}

std::vector<PartialSum> FastSlamBlocks::partial_sums() const {
  return res_->partials.download_as<PartialSum>(kSubtasks);
}

void FastSlamBlocks::resample(const WeightSummary& summary, float offset) {
  const float resample_params[4] = {float(summary.max_log_weight), offset, 0.0f, 0.0f};
  res_->resample_params.upload(resample_params, sizeof(resample_params));
  res_->graph_resample[current_]->run();
  last_ms_["fb6"] += res_->graph_resample[current_]->last_run_ms();
  current_ = 1 - current_;
}

std::vector<Pose> FastSlamBlocks::poses() const {
  return res_->poses[current_].download_as<Pose>(particles_);
}

Pose FastSlamBlocks::pose(std::uint32_t particle) const {
  return res_->poses[current_].download_as<Pose>(1, sizeof(Pose) * particle)[0];
}

std::vector<PoseCovariance> FastSlamBlocks::covariances() const {
  return res_->covariances.download_as<PoseCovariance>(particles_);
}

std::vector<Landmark> FastSlamBlocks::map() const {
  const auto slot_major =
      res_->maps[current_].download_as<Landmark>(std::size_t(particles_) * landmark_capacity_);
  std::vector<Landmark> map(slot_major.size());
  for (std::size_t i = 0; i < particles_; ++i) {
    for (std::size_t s = 0; s < landmark_capacity_; ++s) {
      map[i * landmark_capacity_ + s] = slot_major[s * particles_ + i];
    }
  }
  return map;
}

std::vector<Landmark> FastSlamBlocks::particle_map(std::uint32_t particle) const {
  std::vector<Landmark> map(landmark_capacity_);
  for (std::size_t s = 0; s < landmark_capacity_; ++s) {
    res_->maps[current_].download(&map[s], sizeof(Landmark),
                                  sizeof(Landmark) * (s * particles_ + particle));
  }
  return map;
}

std::vector<std::uint32_t> FastSlamBlocks::ancestors() const {
  return res_->ancestors.download_as<std::uint32_t>(particles_);
}

void FastSlamBlocks::poison(std::uint32_t word) {
  res_->covariances.fill(word);
  res_->partials.fill(word);
  res_->prefix.fill(word);
  res_->block_totals.fill(word);
  res_->block_offsets.fill(word);
  res_->ancestors.fill(word);
  res_->poses[1 - current_].fill(word);
  res_->maps[1 - current_].fill(word);
}

std::vector<const vk::Graph*> FastSlamBlocks::graphs() const {
  const int k = current_;
  return {res_->graph_fb1[k].get(), res_->graph_fb3[k].get(),  res_->graph_fb4[k].get(),
          res_->graph_fb5[k].get(), res_->graph_sums[k].get(), res_->graph_resample[k].get()};
}

}  // namespace vkslam::fastslam
