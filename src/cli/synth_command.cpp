// `vkslam synth`: renders the synthetic RGB-D world to a TUM RGB-D folder.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/world_options.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

struct SynthOptions {
  WorldOptions world;
  std::string out;
  bool json = false;
  bool quiet = false;
  std::uint32_t bench = 0;
};

int bench(vk::Context& context, const synth::WorldConfig& config, std::uint32_t repetitions) {
  synth::SyntheticRenderer renderer(context, config);
  renderer.render(0);  // warm-up
  std::vector<double> ms;
  for (std::uint32_t i = 0; i < repetitions; ++i) {
    const auto start = std::chrono::steady_clock::now();
    renderer.render(i + 1);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
  }
  std::sort(ms.begin(), ms.end());
  const double median =
      ms.size() % 2 ? ms[ms.size() / 2] : 0.5 * (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]);
  std::printf("device=%s\n", context.info().name.c_str());
  std::printf("median_ms=%.3f\n", median);
  return 0;
}

int run(const SynthOptions& options) {
  const synth::WorldConfig config = options.world.resolve();
  vk::Context context;
  if (options.bench > 0) {
    return bench(context, config, options.bench);
  }
  const slam::SyntheticSequenceStats stats =
      slam::write_synthetic_sequence(context, config, options.out, options.quiet || options.json);
  if (options.json) {
    nlohmann::json j = {{"out", options.out},
                        {"frames", stats.frames},
                        {"width", config.camera.width},
                        {"height", config.camera.height},
                        {"people", config.people},
                        {"motion", synth::motion_name(config.motion)},
                        {"clothes", synth::clothes_name(config.clothes)},
                        {"walls", synth::walls_name(config.walls)},
                        {"device", context.info().name},
                        {"wall_s", stats.wall_s},
                        {"frames_per_s", stats.frames / stats.wall_s},
                        {"gpu_ms_per_frame", stats.gpu_ms_per_frame},
                        {"render_scene_ms", stats.render_scene_ms},
                        {"kinect_noise_ms", stats.kinect_noise_ms}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf(
        "wrote %u frames (%ux%u, %u people in %s clothes, %s walls, %s camera) to %s in %.1f s: "
        "%.1f frames/s\n"
        "GPU per frame on %s: render_scene %.2f ms, kinect_noise %.2f ms\n",
        stats.frames, config.camera.width, config.camera.height, config.people,
        synth::clothes_name(config.clothes), synth::walls_name(config.walls),
        synth::motion_name(config.motion), options.out.c_str(), stats.wall_s,
        stats.frames / stats.wall_s, context.info().name.c_str(), stats.render_scene_ms,
        stats.kinect_noise_ms);
  }
  return 0;
}

const Registration registration{{
    "synth",
    "Render the synthetic RGB-D world (room, furniture, walking people) to a TUM RGB-D folder",
    [](CLI::App& app) {
      auto options = std::make_shared<SynthOptions>();
      app.add_option("--out", options->out, "Output folder (replaced only when complete)");
      options->world.add_to(app);
      app.add_flag("--json", options->json, "Print the summary as JSON");
      app.add_flag("--quiet", options->quiet, "No progress on stderr");
      app.add_option("--bench", options->bench,
                     "Render N frames in memory after a warm-up; print median_ms (no output)")
          ->check(CLI::Range(1u, 100000u));
      return [options, &app]() {
        if (options->bench == 0 && options->out.empty()) {
          throw CLI::RequiredError("--out");
        }
        (void)app;
        return run(*options);
      };
    },
}};

}  // namespace
}  // namespace vkslam::cli
