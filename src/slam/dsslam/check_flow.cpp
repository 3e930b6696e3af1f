#include "slam/dsslam/check_flow.hpp"

#include <algorithm>
#include <chrono>
#include <opencv2/video/tracking.hpp>
#include <utility>

#include "pipelines/flow/lk_flow.hpp"
#include "util/error.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

namespace vkslam::slam::dsslam {
namespace {

constexpr int kIterations = 30;
constexpr double kEpsilon = 0.01;

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

FlowPlace parse_flow_place(const std::string& name) {
  if (name == "auto") {
    return FlowPlace::Auto;
  }
  if (name == "host") {
    return FlowPlace::Host;
  }
  if (name == "gpu") {
    return FlowPlace::Gpu;
  }
  throw Error("--flow " + name + ": unknown place (auto, host, gpu)");
}

const char* flow_place_name(FlowPlace place) {
  switch (place) {
    case FlowPlace::Host:
      return "host";
    case FlowPlace::Gpu:
      return "gpu";
    case FlowPlace::Auto:
      break;
  }
  return "auto";
}

FlowTracks host_flow(const cv::Mat& previous, const cv::Mat& current,
                     const std::vector<cv::Point2f>& corners, const MovingCheckOptions& options) {
  FlowTracks out;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(
      previous, current, corners, out.tracked, out.found, error,
      cv::Size(options.flow_window_px, options.flow_window_px), options.flow_levels,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, kIterations, kEpsilon));
  return out;
}

CheckFlow::CheckFlow(FlowPlace place, vk::Context* context, cv::Size image,
                     const MovingCheckOptions& options)
    : requested_(place),
      running_(place == FlowPlace::Gpu ? FlowPlace::Gpu : FlowPlace::Host),
      options_(options) {
  if (place == FlowPlace::Host) {
    return;
  }
  if (!context) {
    throw Error(std::string("--flow ") + flow_place_name(place) + ": needs a Vulkan context");
  }
  flow::LkParams params;
  params.window = options.flow_window_px;
  params.max_level = options.flow_levels;
  params.max_iterations = kIterations;
  params.epsilon = kEpsilon;
  device_ = std::make_unique<flow::PyramidalLk>(
      *context, flow::ImageSize{image.width, image.height},
      static_cast<std::size_t>(std::max(1, options.max_corners)), params);
}

CheckFlow::~CheckFlow() = default;

FlowTracks CheckFlow::gpu_flow(const cv::Mat& previous, const cv::Mat& current,
                               const std::vector<cv::Point2f>& corners) {
  flow::FlowResult r = device_->track(previous, current, corners);
  return {std::move(r.tracked), std::move(r.found)};
}

FlowTracks CheckFlow::track(const cv::Mat& previous, const cv::Mat& current,
                            const std::vector<cv::Point2f>& corners) {
  if (!deciding()) {
    return running_ == FlowPlace::Gpu ? gpu_flow(previous, current, corners)
                                      : host_flow(previous, current, corners, options_);
  }
  // Both, in alternating order, so that neither always runs on a warmer cache.
  FlowTracks host;
  const auto time_host = [&] {
    const auto start = Clock::now();
    host = host_flow(previous, current, corners, options_);
    host_ms_.push_back(ms_since(start));
  };
  const auto time_gpu = [&] {
    const auto start = Clock::now();
    gpu_flow(previous, current, corners);
    gpu_ms_.push_back(ms_since(start));
  };
  if (host_ms_.size() % 2 == 0) {
    time_host();
    time_gpu();
  } else {
    time_gpu();
    time_host();
  }
  if (host_ms_.size() >= kTrials) {
    decided_ = true;
    running_ = gpu_trial_ms() < host_trial_ms() ? FlowPlace::Gpu : FlowPlace::Host;
  }
  return host;
}

double CheckFlow::host_trial_ms() const {
  return util::median(host_ms_);
}

double CheckFlow::gpu_trial_ms() const {
  return util::median(gpu_ms_);
}

const vk::Graph* CheckFlow::graph() const {
  return device_ && device_->graph().runs() > 0 ? &device_->graph() : nullptr;
}

}  // namespace vkslam::slam::dsslam
