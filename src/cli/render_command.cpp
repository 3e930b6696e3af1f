// `vkslam render`: off-screen renders of a saved TSDF volume to PNG, from a TUM trajectory's poses
// or an orbit around the volume (the same command line as tools/offscreen_render).
#include <memory>

#include "cli/command.hpp"
#include "cli/render_options.hpp"

namespace vkslam::cli {
namespace {

const Registration registration{{
    "render",
    "Render a saved TSDF volume off-screen to PNG: shaded, normals and depth, from a trajectory's "
    "poses or an orbit",
    [](CLI::App& app) {
      auto options = std::make_shared<RenderOptions>();
      options->add_to(app);
      return [options] { return options->run(); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
