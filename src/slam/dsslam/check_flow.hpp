#pragma once
// Where the moving-consistency check's pyramidal Lucas-Kanade runs: on the host (OpenCV's
// cv::calcOpticalFlowPyrLK) or on the Vulkan device (flow::PyramidalLk, one workgroup a point),
// as the user says or, with `auto`, wherever it is faster on this machine: the first kTrials
// checks run both, each timed from its inputs to its results on the host (upload, graph and
// download for the device), and the place with the smaller median runs from then on. Until it
// has decided, the host's tracks are the ones used, so that the trial does not change a run.
//
// On lavapipe the device is the same CPU cores, and OpenCV's fixed-point SIMD code is some 15
// times faster (docs/benchmarks.md, "The check's flow on the device"). On a discrete GPU it has
// not been measured; the trial measures it wherever it runs.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "slam/dsslam/moving_consistency.hpp"

namespace vkslam::vk {
class Context;
class Graph;
}  // namespace vkslam::vk
namespace vkslam::flow {
class PyramidalLk;
}

namespace vkslam::slam::dsslam {

enum class FlowPlace { Auto, Host, Gpu };
FlowPlace parse_flow_place(const std::string& name);  // auto, host, gpu; vkslam::Error otherwise
const char* flow_place_name(FlowPlace place);

struct FlowTracks {
  std::vector<cv::Point2f> tracked;  // per corner
  std::vector<std::uint8_t> found;   // 1 where tracked
};

// The check's flow with OpenCV: its window, levels, 30 iterations, epsilon 0.01.
FlowTracks host_flow(const cv::Mat& previous, const cv::Mat& current,
                     const std::vector<cv::Point2f>& corners, const MovingCheckOptions& options);

class CheckFlow {
 public:
  static constexpr std::size_t kTrials = 5;

  // Frames of `image` size, at most options.max_corners corners a check. `context` is needed for
  // Gpu and Auto (vkslam::Error without it).
  CheckFlow(FlowPlace place, vk::Context* context, cv::Size image,
            const MovingCheckOptions& options);
  ~CheckFlow();
  CheckFlow(const CheckFlow&) = delete;
  CheckFlow& operator=(const CheckFlow&) = delete;

  FlowTracks track(const cv::Mat& previous, const cv::Mat& current,
                   const std::vector<cv::Point2f>& corners);

  FlowPlace requested() const { return requested_; }
  // Host or Gpu: where the tracks come from now (Host while Auto is deciding).
  FlowPlace running() const { return running_; }
  bool deciding() const { return requested_ == FlowPlace::Auto && !decided_; }
  // Auto's trial: the checks timed so far and the medians of each place, milliseconds.
  std::size_t trials() const { return host_ms_.size(); }
  double host_trial_ms() const;
  double gpu_trial_ms() const;
  // The flow graph, once it has run (for its node times); null before, and with Host.
  const vk::Graph* graph() const;

 private:
  FlowTracks gpu_flow(const cv::Mat& previous, const cv::Mat& current,
                      const std::vector<cv::Point2f>& corners);

  FlowPlace requested_;
  FlowPlace running_;
  bool decided_ = false;
  MovingCheckOptions options_;
  std::unique_ptr<flow::PyramidalLk> device_;
  std::vector<double> host_ms_, gpu_ms_;
};

}  // namespace vkslam::slam::dsslam
