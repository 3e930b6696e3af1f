// offscreen_render: a saved TSDF volume to PNG off-screen (shaded, normals, depth per view), from
// a TUM trajectory's poses or an orbit around the volume. Exit codes as vkslam's: 0 success, 2 bad
// input or no Vulkan device, 1 internal error.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "cli/render_options.hpp"
#include "util/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "offscreen_render: renders a saved TSDF volume (volume.tsdf) off-screen to PNG: shaded, "
      "normals and depth per view, from a TUM trajectory's poses or an orbit around the volume.",
      "offscreen_render"};
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return "offscreen_render: " + std::string(e.what()) + " (see --help)\n";
  });
  vkslam::cli::RenderOptions options;
  options.add_to(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return options.run();
  } catch (const vkslam::Error& e) {
    std::fprintf(stderr, "offscreen_render: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "offscreen_render: internal error: %s\n", e.what());
    return 1;
  }
}
