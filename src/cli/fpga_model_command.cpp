// `vkslam fpga-model`: every annotated FPGA design of the seeds, the model's time beside the
// paper's and, with --measure, beside the Vulkan time of the same graph node on this device.
#include <cstdio>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "cli/command.hpp"
#include "fpga/catalogue.hpp"
#include "fpga/report.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "pipelines/cnn/segnet.hpp"
#include "pipelines/kfusion/kinect_fusion.hpp"
#include "pipelines/orb/extractor.hpp"
#include "pipelines/synth/renderer.hpp"
#include "util/error.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

struct Options {
  bool json = false;
  bool measure = false;
  std::string board;
  std::string design;
};

constexpr std::uint32_t kMeasuredFrames = 12;
constexpr std::uint32_t kSteadyFrom = 4;  // KinectFusion's first four frames are not tracked

// Runs the seeds' pipelines at the seeds' settings on frames of the synthetic world (640x480,
// xyz motion, no people, noise on) and returns each graph node's median GPU time by the name the
// catalogue annotates: KinectFusion at SLAMBench's (compute ratio 2, 256^3 over 4.8 m,
// integration every frame) and ORB at HiLo's (3989 features, scale 1.2, 8 levels, edge 15).
std::map<std::string, double> measure_seed_pipelines(vk::Context& context) {
  synth::WorldConfig world;
  world.people = 0;
  world.motion = synth::Motion::Xyz;
  synth::SyntheticRenderer renderer(context, world);
  kfusion::KinectFusionConfig kf_config;
  kf_config.input = {world.camera.width, world.camera.height};
  kf_config.input_camera = {
      static_cast<float>(world.camera.fx), static_cast<float>(world.camera.fy),
      static_cast<float>(world.camera.cx), static_cast<float>(world.camera.cy)};
  kf_config.compute_size_ratio = 2;
  kf_config.integration_rate = 1;
  kfusion::KinectFusion kf(context, kf_config);
  orb::OrbParams orb_params;
  orb_params.nfeatures = 3989;
  orb_params.edge_threshold = 15;
  orb::OrbExtractor orb(context, orb_params, {world.camera.width, world.camera.height});

  std::map<std::string, std::vector<double>> samples;
  for (std::uint32_t i = 0; i < kMeasuredFrames; ++i) {
    const synth::RenderedFrame frame = renderer.render(i);
    cv::Mat depth_m;
    frame.depth_u16.convertTo(depth_m, CV_32FC1, 1.0 / 5000.0);
    const kfusion::FrameResult r = kf.process(depth_m);
    cv::Mat gray;
    cv::cvtColor(frame.rgb_bgr, gray, cv::COLOR_BGR2GRAY);
    orb.extract(gray);
    if (i < kSteadyFrom) {
      continue;
    }
    for (const auto& [kernel, ms] : r.kernel_ms) {
      samples["kfusion/" + kernel].push_back(ms);
    }
    samples["kfusion/frame"].push_back(r.gpu_ms);
    for (const auto& [kernel, ms] : orb.last_timings().kernel_ms) {
      samples["orb/" + kernel].push_back(ms);
    }
    samples["orb/extract"].push_back(orb.last_timings().gpu_ms);
  }
  std::map<std::string, double> medians;
  for (const auto& [node, ms] : samples) {
    medians[node] = util::median(ms);
  }
  return medians;
}

// SegNet at the seed's 360x480 input, fp32 with the seed's fused mode sequence and random
// weights (timing does not depend on their values), one timed run after a warm-up. The i-th
// convolution step is the node of the design segnet/conv<i>; segnet/network is the whole run.
std::map<std::string, double> measure_segnet(vk::Context& context) {
  cnn::SegNetOptions segnet;
  cnn::NetworkRuntime runtime(context, cnn::build_segnet(segnet));
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> value(-1, 1);
  std::vector<float> image(3ULL * segnet.height * segnet.width);
  for (float& v : image) {
    v = value(rng);
  }
  std::map<std::string, double> measured;
  for (int pass = 0; pass < 2; ++pass) {
    std::fprintf(stderr, "fpga-model: SegNet %dx%d on %s, %s run (about 1-2 minutes on a CPU)\n",
                 segnet.height, segnet.width, context.info().name.c_str(),
                 pass == 0 ? "warm-up" : "timed");
    runtime.set_input(0, image);
    runtime.run();
  }
  const std::vector<vk::NodeTiming> timings = runtime.graph().timings();
  int conv = 0;
  for (std::size_t i = 0; i < runtime.steps().size() && i < timings.size(); ++i) {
    if (runtime.steps()[i].convolution) {
      measured["segnet/conv" + std::to_string(++conv)] = timings[i].last_ms;
    }
  }
  measured["segnet/network"] = runtime.graph().last_run_ms();
  return measured;
}

bool selects(const std::vector<fpga::Design>& designs, const std::string& prefix) {
  for (const fpga::Design& design : designs) {
    if (design.name.starts_with(prefix)) {
      return true;
    }
  }
  return false;
}

int run(const Options& options) {
  const std::vector<fpga::Design> designs =
      fpga::select_designs(fpga::catalogue(), options.board, options.design);
  std::map<std::string, double> measured;
  std::string device;
  // SegNet takes minutes on a CPU device: measured only when a filter asks for its designs.
  const bool filtered = !options.board.empty() || !options.design.empty();
  const bool segnet = filtered && selects(designs, "segnet/");
  const bool seed_pipelines = selects(designs, "kfusion/") || selects(designs, "orb/");
  if (options.measure) {
    vk::Context context;
    device = context.info().name;
    if (!context.info().timestamps) {
      throw Error("--measure: " + device + " has no compute-queue timestamps to time kernels by");
    }
    if (seed_pipelines) {
      measured = measure_seed_pipelines(context);
    }
    if (segnet) {
      measured.merge(measure_segnet(context));
    }
  }
  std::vector<fpga::ReportRow> rows;
  for (const fpga::Design& design : designs) {
    const auto it = measured.find(design.name);
    rows.push_back(fpga::report_row(
        design, it == measured.end() ? std::nullopt : std::optional<double>(it->second)));
  }
  const std::string text =
      options.json ? fpga::to_json(rows).dump(2) + "\n" : fpga::format_table(rows);
  std::fputs(text.c_str(), stdout);
  if (options.measure && !options.json && seed_pipelines) {
    std::printf(
        "vulkan_ms: median GPU time of the node on %s over frames %u-%u of the synthetic world "
        "(640x480), at the seeds' settings\n",
        device.c_str(), kSteadyFrom, kMeasuredFrames - 1);
  }
  if (options.measure && !options.json && !segnet && selects(designs, "segnet/")) {
    std::printf(
        "segnet/* not measured: add --design segnet (SegNet at 360x480 takes minutes on a "
        "CPU device)\n");
  }
  if (options.measure && !options.json && segnet) {
    std::printf(
        "vulkan_ms of segnet/*: fp32 SegNet at 360x480 in the seed's fused modes, random "
        "weights, one run after a warm-up (the FPGA runs 8-bit)\n");
  }
  return 0;
}

const Registration registration{{
    "fpga-model",
    "Print each annotated FPGA design of the seeds: board, clock, II, trip count, the modelled "
    "cycles and ms and what bounds them, beside the paper's reported ms",
    [](CLI::App& app) {
      auto options = std::make_shared<Options>();
      app.add_flag("--json", options->json, "Print a JSON array of objects, one per design");
      app.add_flag("--measure", options->measure,
                   "Also run the selected designs' pipelines (KinectFusion, ORB, SegNet) at the "
                   "seeds' settings on the current Vulkan device and put each node's measured "
                   "GPU time beside its design (SegNet only with --design or --board selecting it: "
                   "it takes minutes on a CPU device)");
      app.add_option("--board", options->board,
                     "Only designs on this board: zcu102, zedboard, pynq-z1, arria10-gx1150, "
                     "arria10-sx660");
      app.add_option(
          "--design", options->design,
          "Only designs whose name, variant, board or clock contains this text (e.g. integrate, "
          "II=13)");
      return [options] { return run(*options); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
