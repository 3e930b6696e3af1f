// `vkslam fastslam`: FastSLAM 2.0 (fastslam2-opencl-fpga.txt) over the simulated room, FB1 and
// FB3-FB6 as Vulkan kernels over all particles, FB2 on the host. Writes the trajectory and ground
// truth (TUM), the best particle's map (PLY), per-block timings (CSV), a plot and a summary.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/command.hpp"
#include "slam/fastslam/episode.hpp"
#include "slam/fastslam/world.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

namespace sf = slam::fastslam;

struct FastSlamOptions {
  std::uint32_t particles = 1024;
  std::uint32_t steps = 500;
  std::string world = "builtin";
  std::string mode = "images";
  std::string noise = "counter";
  std::string backend = "gpu";
  std::string estimate = "mean";
  std::uint32_t seed = 1;
  std::string out;
  std::uint32_t bench = 0;
  bool quiet = false;
};

int run(const FastSlamOptions& o) {
  if (o.out.empty() && o.bench == 0) {
    throw Error("--out is required (unless --bench)");
  }
  const sf::World world = o.world == "builtin" ? sf::builtin_world() : sf::load_world(o.world);
  sf::EpisodeOptions options;
  options.mode = sf::parse_observation_mode(o.mode);
  options.filter.particles = o.particles;
  options.filter.seed = o.seed;
  options.filter.noise =
      o.noise == "table" ? fastslam::NoiseMode::Table : fastslam::NoiseMode::Counter;
  options.filter.backend = o.backend == "cpu" ? sf::Backend::Cpu : sf::Backend::Gpu;
  options.filter.estimator =
      o.estimate == "best" ? sf::Estimator::BestParticle : sf::Estimator::WeightedMean;
  options.steps = o.bench > 0 ? o.bench + 1 : o.steps;
  options.progress = !o.quiet;
  std::unique_ptr<vk::Context> context;
  if (options.filter.backend == sf::Backend::Gpu || options.mode == sf::ObservationMode::Images) {
    context = std::make_unique<vk::Context>();
  }
  std::unique_ptr<util::StagedDirectory> out;
  if (!o.out.empty() && o.bench == 0) {
    out = std::make_unique<util::StagedDirectory>(o.out);
  }
  const sf::EpisodeResult result = sf::run_episode(context.get(), world, options);

  if (o.bench > 0) {
    // the first step is the warm-up
    std::vector<double> wall, fb[sf::kBlocks];
    for (std::size_t k = 1; k < result.timings.size(); ++k) {
      wall.push_back(result.timings[k].wall_ms);
      for (int b = 0; b < sf::kBlocks; ++b) {
        fb[b].push_back(result.timings[k].fb_ms[b]);
      }
    }
    for (int b = 0; b < sf::kBlocks; ++b) {
      std::printf("fb%d_ms=%.3f\n", b + 1, util::median(fb[b]));
    }
    std::printf("particles=%u\ndevice=%s\nmedian_ms=%.3f\n", o.particles, result.device.c_str(),
                util::median(wall));
    return 0;
  }
  sf::write_episode(out->path(), world, result);
  out->commit();
  if (!o.quiet) {
    const auto mean = result.mean_fb_ms();
    std::printf(
        "fastslam: %u particles, %u steps (%s) on %s: RMSE %.3f m over %.1f m (%.2f%%), %u "
        "resamplings; mean ms a step FB1 %.2f FB2 %.2f FB3 %.2f FB4 %.2f FB5 %.2f FB6 %.2f; wrote "
        "%s\n",
        o.particles, o.steps, o.mode.c_str(), result.device.c_str(), result.rmse_m,
        result.distance_m, 100 * result.rmse_m / std::max(result.distance_m, 1e-9),
        result.resamples, mean[0], mean[1], mean[2], mean[3], mean[4], mean[5], o.out.c_str());
  }
  return 0;
}

const Registration registration{{
    "fastslam",
    "FastSLAM 2.0 with monocular inverse-depth landmarks and odometry, FB1-FB6 over all particles "
    "on the GPU, over the simulated room",
    [](CLI::App& app) {
      auto o = std::make_shared<FastSlamOptions>();
      app.add_option("--particles", o->particles, "Particles")
          ->check(CLI::Range(1u, 1u << 20))
          ->capture_default_str();
      app.add_option("--steps", o->steps, "Filter steps")
          ->check(CLI::Range(1u, 1000000u))
          ->capture_default_str();
      app.add_option("--world", o->world, "builtin, or a JSON world file (docs/formats.md)")
          ->capture_default_str();
      app.add_option("--mode", o->mode,
                     "images: rendered frames, FAST + ZMSSD matching; measurements: projected "
                     "landmark pixels with noise and known association")
          ->check(CLI::IsMember({"images", "measurements"}))
          ->capture_default_str();
      app.add_option("--noise", o->noise,
                     "FB1 noise: counter (keyed by step, particle, draw) or table (the seed's 60 "
                     "host values combined by particle id)")
          ->check(CLI::IsMember({"counter", "table"}))
          ->capture_default_str();
      app.add_option("--backend", o->backend, "gpu (Vulkan kernels) or cpu (the double reference)")
          ->check(CLI::IsMember({"gpu", "cpu"}))
          ->capture_default_str();
      app.add_option("--estimate", o->estimate,
                     "The reported pose a step: mean (the particles' weighted mean) or best (the "
                     "particle with the largest weight)")
          ->check(CLI::IsMember({"mean", "best"}))
          ->capture_default_str();
      app.add_option("--seed", o->seed, "Seed of the filter's noise")->capture_default_str();
      app.add_option("--out", o->out,
                     "Output folder: trajectory.txt, groundtruth.txt, map.ply, timings.csv, "
                     "plot.png, summary.json");
      app.add_option("--bench", o->bench,
                     "Run N timed steps after one warm-up step; print each block's median and "
                     "median_ms (wall time a step) last; write nothing")
          ->check(CLI::Range(1u, 100000u));
      app.add_flag("--quiet", o->quiet, "No progress or summary line");
      return [o] { return run(*o); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
