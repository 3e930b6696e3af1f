// The moving-consistency check's flow on the current Vulkan device (flow::PyramidalLk) against
// OpenCV's cv::calcOpticalFlowPyrLK (Debian's 4.6, on the CPU) with the same parameters (DS-SLAM's
// check: window 21, 3 levels above the image, 30 iterations, epsilon 0.01), on the same pairs of
// consecutive frames and the same corners, in the same process, interleaved pair by pair (the
// order swapped every other pair).
//
// The pairs: kFrames consecutive frames of the synthetic world's default handheld sequence (two
// people walking, noise on), rendered at the benchmark's argument's width (640: ICL-NUIM's
// camera; 320: the same halved), cv::cvtColor BGR2GRAY; the corners are the check's
// (cv::goodFeaturesToTrack: up to 1000, quality 0.01, 8 px apart, Harris) in the earlier frame.
//
// One benchmark iteration is every pair once through both, after one untimed warm-up call of
// each. Counters, medians over the pairs of the repetition (with --benchmark_repetitions, the
// aggregates' median is over the repetitions):
//   vk_wall_ms     vkslam: wall time of track() (upload, the graph, download)
//   vk_gpu_ms, <kernel>_ms   vkslam: GPU time (timestamps), in all and per kernel
//   cv_wall_ms     OpenCV: wall time of calcOpticalFlowPyrLK
//   ratio = cv_wall_ms / vk_wall_ms (above 1: vkslam is faster); ratio_gpu = cv_wall_ms / vk_gpu_ms
//   points         corners tracked a pair
//   found_agree    the share of points both call found or both lost (pooled)
//   median_diff_px the median distance between the two positions where both found the point
// Run:
//   build/bin/vkslam_bench --benchmark_filter=LkFlow --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <map>
#include <opencv2/core/ocl.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <string>
#include <vector>

#include "peer_timing.hpp"
#include "pipelines/flow/lk_flow.hpp"
#include "pipelines/synth/renderer.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"

namespace vkslam {
namespace {

using bench::Clock;
using bench::ms_since;
constexpr std::uint32_t kFrames = 11;

vk::Context& flow_context() {
  static vk::Context context;
  return context;
}

std::vector<cv::Mat> render_images(int width) {
  synth::WorldConfig world;  // ICL-NUIM's camera, handheld, two people walking, noise on
  world.frames = kFrames;
  const double scale = width / static_cast<double>(world.camera.width);
  world.camera = {world.camera.fx * scale,
                  world.camera.fy * scale,
                  (world.camera.cx + 0.5) * scale - 0.5,
                  (world.camera.cy + 0.5) * scale - 0.5,
                  static_cast<std::uint32_t>(width),
                  static_cast<std::uint32_t>(std::lround(world.camera.height * scale))};
  synth::SyntheticRenderer renderer(flow_context(), world);
  std::vector<cv::Mat> gray;
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    cv::Mat g;
    cv::cvtColor(renderer.render(i).rgb_bgr, g, cv::COLOR_BGR2GRAY);
    gray.push_back(g);
  }
  return gray;
}

void BM_LkFlow(benchmark::State& state) {
  cv::ocl::setUseOpenCL(false);  // the CPU implementation, whatever OpenCL the machine has
  const std::vector<cv::Mat> gray = render_images(static_cast<int>(state.range(0)));
  const flow::LkParams params;  // DS-SLAM's check's, as MovingCheckOptions sets them
  const std::size_t pairs = gray.size() - 1;
  std::vector<std::vector<cv::Point2f>> corners(pairs);
  for (std::size_t p = 0; p < pairs; ++p) {
    cv::goodFeaturesToTrack(gray[p], corners[p], 1000, 0.01, 8, cv::noArray(), 3, true, 0.04);
  }
  flow::PyramidalLk lk(flow_context(), {gray[0].cols, gray[0].rows}, 1000, params);
  const cv::Size window(params.window, params.window);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                  params.max_iterations, params.epsilon);
  std::vector<flow::FlowResult> ours(pairs);
  std::vector<std::vector<cv::Point2f>> theirs(pairs);
  std::vector<std::vector<std::uint8_t>> status(pairs);
  std::vector<float> error;
  // Warm-up, untimed: the graph's first run, OpenCV's first allocations.
  lk.track(gray[0], gray[1], corners[0]);
  cv::calcOpticalFlowPyrLK(gray[0], gray[1], corners[0], theirs[0], status[0], error, window,
                           params.max_level, criteria);

  std::vector<double> vk_ms, vk_gpu_ms, cv_ms, points;
  std::map<std::string, std::vector<double>> kernel_ms;
  for (auto _ : state) {
    for (std::size_t p = 0; p < pairs; ++p) {
      const auto run_ours = [&] {
        const auto start = Clock::now();
        ours[p] = lk.track(gray[p], gray[p + 1], corners[p]);
        vk_ms.push_back(ms_since(start));
        std::map<std::string, double> by_kernel;
        for (const vk::NodeTiming& t : lk.graph().timings()) {
          // "flow/pyr_down current 2" -> "pyr_down"
          const std::string name = t.name.substr(5, t.name.find(' ') - 5);
          by_kernel[name] += t.last_ms;
        }
        for (const auto& [k, v] : by_kernel) {
          kernel_ms[k].push_back(v);
        }
        vk_gpu_ms.push_back(lk.graph().last_run_ms());
      };
      const auto run_theirs = [&] {
        const auto start = Clock::now();
        cv::calcOpticalFlowPyrLK(gray[p], gray[p + 1], corners[p], theirs[p], status[p], error,
                                 window, params.max_level, criteria);
        cv_ms.push_back(ms_since(start));
      };
      bench::alternate(p, run_ours, run_theirs);
      points.push_back(static_cast<double>(corners[p].size()));
    }
  }
  // Outside the timing: the last iteration's tracks against each other.
  double total = 0, agree = 0;
  std::vector<double> difference;
  for (std::size_t p = 0; p < pairs; ++p) {
    for (std::size_t i = 0; i < corners[p].size(); ++i) {
      total += 1;
      agree += ours[p].found[i] == status[p][i];
      if (ours[p].found[i] && status[p][i]) {
        difference.push_back(cv::norm(ours[p].tracked[i] - theirs[p][i]));
      }
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * pairs));
  bench::set_time_counters(state, vk_ms, vk_gpu_ms, kernel_ms, cv_ms);
  state.counters["points"] = util::median(points);
  state.counters["found_agree"] = agree / std::max(1.0, total);
  state.counters["median_diff_px"] = util::median(difference);
  state.SetLabel(flow_context().info().name +
                 " vs OpenCV " CV_VERSION " calcOpticalFlowPyrLK (CPU, " +
                 std::to_string(cv::getNumThreads()) + " threads), " + std::to_string(pairs) +
                 " pairs of the handheld sequence, " + std::to_string(gray[0].cols) + "x" +
                 std::to_string(gray[0].rows));
}
BENCHMARK(BM_LkFlow)
    ->Arg(320)
    ->Arg(640)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace vkslam
