// vkslam: published FPGA accelerators for SLAM as Vulkan compute dataflow graphs.
// Exit codes: 0 success, 2 bad input or no Vulkan device, 1 internal error.
#include <cstdio>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "cli/app.hpp"
#include "util/error.hpp"

namespace {

// Each frame allocates and frees image-sized temporaries (OpenCV's corner and flow buffers, frame
// copies). By glibc's defaults the freed top of the heap goes back to the kernel and the next
// frame faults it in again page by page: that made cv::cornerHarris take 5.2 ms instead of 0.40
// at 320x240, and the moving-consistency check 8.8 ms instead of 4.2 (docs/benchmarks.md). So
// freed memory is kept for reuse.
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // blocks under 32 MiB come from the heap, not mmap
  mallopt(M_TRIM_THRESHOLD, 1 << 30);   // and the heap gives back only beyond 1 GiB free
#endif
}

int run_cli(int argc, char** argv) {
  if (argc > 1) {
    const std::string unknown = vkslam::cli::unknown_subcommand_message(argv[1]);
    if (!unknown.empty()) {
      std::fprintf(stderr, "%s\n", unknown.c_str());
      return 2;
    }
  }
  vkslam::cli::CliApp cli = vkslam::cli::build_app();
  CLI::App& app = *cli.app;
  const auto& actions = cli.actions;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  for (const auto& [sub, action] : actions) {
    if (sub->parsed()) {
      try {
        return action();
      } catch (const vkslam::Error& e) {
        std::fprintf(stderr, "vkslam %s: %s\n", sub->get_name().c_str(), e.what());
        return 2;
      } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "vkslam %s: internal error: %s\n", sub->get_name().c_str(), e.what());
        return 1;
      }
    }
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_memory();
  try {
    return run_cli(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vkslam: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "vkslam: internal error\n");
  }
  return 1;
}
