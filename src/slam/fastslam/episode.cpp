#include "slam/fastslam/episode.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "slam/eval/trajectory.hpp"
#include "slam/fastslam/frames.hpp"
#include "slam/viz/viz.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/progress.hpp"
#include "vk/context.hpp"

namespace vkslam::slam::fastslam {
namespace {

std::vector<StampedPose> stamped(const std::vector<RobotPose>& poses, double step_s) {
  std::vector<StampedPose> out;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    StampedPose s;
    s.timestamp = double(k) * step_s;
    s.T_world_camera = Eigen::Translation3d(poses[k].x, poses[k].y, 0.0) *
                       Eigen::AngleAxisd(poses[k].yaw, Eigen::Vector3d::UnitZ());
    out.push_back(s);
  }
  return out;
}

}  // namespace

ObservationMode parse_observation_mode(const std::string& name) {
  if (name == "measurements") {
    return ObservationMode::Measurements;
  }
  if (name == "images") {
    return ObservationMode::Images;
  }
  throw Error("--mode: '" + name + "' is not a mode (images or measurements)");
}

std::array<double, kBlocks> EpisodeResult::mean_fb_ms() const {
  std::array<double, kBlocks> mean{};
  for (const StepTiming& t : timings) {
    for (int k = 0; k < kBlocks; ++k) {
      mean[k] += t.fb_ms[k];
    }
  }
  for (double& m : mean) {
    m /= std::max<std::size_t>(timings.size(), 1);
  }
  return mean;
}

double EpisodeResult::mean_total_ms() const {
  double sum = 0;
  for (double m : mean_fb_ms()) {
    sum += m;
  }
  return sum;
}

EpisodeResult run_episode(vk::Context* context, const World& world, const EpisodeOptions& options) {
  if (options.steps == 0) {
    throw Error("--steps must be at least 1");
  }
  const Episode episode = simulate(world, options.steps);
  EpisodeResult result;
  result.truth = episode.truth;
  result.distance_m = episode.distance_m;
  result.particles = options.filter.particles;
  result.device = options.filter.backend == Backend::Cpu || context == nullptr
                      ? "CPU reference (double)"
                      : context->info().name;
  std::unique_ptr<ImageFrontend> frontend;
  std::uint32_t capacity = std::uint32_t(world.landmarks.size());
  if (options.mode == ObservationMode::Images) {
    if (context == nullptr) {
      throw Error("--mode images renders frames on the GPU and needs a Vulkan device");
    }
    frontend = std::make_unique<ImageFrontend>(*context, world);
    capacity = frontend->capacity();
  }
  FastSlamFilter filter(context, world, options.filter, episode.truth[0], capacity);
  result.estimate.push_back(episode.truth[0]);
  util::Progress progress("fastslam " + std::to_string(options.filter.particles) + " particles",
                          options.steps, "steps");
  progress.set_quiet(!options.progress);
  for (std::uint32_t k = 1; k <= options.steps; ++k) {
    RobotPose estimate;
    if (frontend) {
      frontend->render(episode.truth[k]);
      estimate = filter.step(episode.encoders[k - 1], frontend->associate());
    } else {
      estimate = filter.step(episode.encoders[k - 1],
                             known_association(episode.measured[k], options.filter.max_matched,
                                               options.filter.max_new));
    }
    result.estimate.push_back(estimate);
    result.timings.push_back(filter.last_timing());
    result.mean_matched += filter.last_matched() / double(options.steps);
    result.mean_new += filter.last_new() / double(options.steps);
    progress.advance();
  }
  progress.finish();
  double sum2 = 0;
  for (std::size_t k = 0; k < result.truth.size(); ++k) {
    sum2 += std::pow(result.truth[k].x - result.estimate[k].x, 2) +
            std::pow(result.truth[k].y - result.estimate[k].y, 2);
  }
  result.rmse_m = std::sqrt(sum2 / double(result.truth.size()));
  result.map_points = filter.best_map_points();
  result.resamples = filter.resamples();
  return result;
}

cv::Mat episode_plot(const World& world, const EpisodeResult& result) {
  const double margin = 0.5;
  const double scale = 800.0 / (world.room_width_m + 2 * margin);
  const int width = 800;
  const int height = int(std::ceil((world.room_depth_m + 2 * margin) * scale)) + 40;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto px = [&](double x, double y) {
    return cv::Point(int(std::lround((x + margin) * scale)),
                     int(std::lround(height - 40 - (y + margin) * scale)));
  };
  cv::rectangle(img, px(0, 0), px(world.room_width_m, world.room_depth_m), cv::Scalar(0, 0, 0), 2);
  for (const auto& l : world.landmarks) {
    cv::circle(img, px(l.x(), l.y()), 4, cv::Scalar(150, 150, 150), cv::FILLED, cv::LINE_AA);
  }
  for (const auto& l : result.map_points) {
    cv::drawMarker(img, px(l.x(), l.y()), cv::Scalar(200, 80, 0), cv::MARKER_CROSS, 9, 2);
  }
  const auto draw_path = [&](const std::vector<RobotPose>& path, cv::Scalar colour) {
    for (std::size_t k = 1; k < path.size(); ++k) {
      cv::line(img, px(path[k - 1].x, path[k - 1].y), px(path[k].x, path[k].y), colour, 2,
               cv::LINE_AA);
    }
  };
  draw_path(result.truth, cv::Scalar(0, 160, 0));
  draw_path(result.estimate, cv::Scalar(0, 0, 220));
  char caption[256];
  std::snprintf(caption, sizeof(caption),
                "FastSLAM 2.0, %u particles: truth (green), estimate (red), map (blue); RMSE "
                "%.3f m over %.1f m",
                result.particles, result.rmse_m, result.distance_m);
  cv::putText(img, caption, cv::Point(10, height - 14), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

void write_episode(const std::filesystem::path& folder, const World& world,
                   const EpisodeResult& result) {
  write_tum_trajectory(folder / "trajectory.txt", stamped(result.estimate, world.step_s));
  write_tum_trajectory(folder / "groundtruth.txt", stamped(result.truth, world.step_s));
  std::ostringstream ply;
  ply << "ply\nformat ascii 1.0\ncomment the best particle's landmarks (FastSLAM 2.0)\nelement "
         "vertex "
      << result.map_points.size() << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "end_header\n";
  for (const auto& p : result.map_points) {
    ply << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  }
  util::write_text_atomic(folder / "map.ply", ply.str());
  std::ostringstream csv;
  csv << "step,fb1_ms,fb2_ms,fb3_ms,fb4_ms,fb5_ms,fb6_ms,total_ms\n";
  for (std::size_t k = 0; k < result.timings.size(); ++k) {
    csv << k + 1;
    for (double ms : result.timings[k].fb_ms) {
      csv << ',' << ms;
    }
    csv << ',' << result.timings[k].total_ms() << '\n';
  }
  util::write_text_atomic(folder / "timings.csv", csv.str());
  util::write_file_atomic(folder / "plot.png", viz::encode_png(episode_plot(world, result)));
  nlohmann::json s;
  s["particles"] = result.particles;
  s["steps"] = result.timings.size();
  s["device"] = result.device;
  s["rmse_m"] = result.rmse_m;
  s["distance_m"] = result.distance_m;
  s["rmse_fraction_of_distance"] = result.rmse_m / std::max(result.distance_m, 1e-9);
  s["resamples"] = result.resamples;
  s["mean_matched_landmarks"] = result.mean_matched;
  s["mean_new_landmarks"] = result.mean_new;
  const auto mean = result.mean_fb_ms();
  for (int k = 0; k < kBlocks; ++k) {
    s["mean_fb" + std::to_string(k + 1) + "_ms"] = mean[k];
  }
  s["mean_total_ms"] = result.mean_total_ms();
  util::write_text_atomic(folder / "summary.json", s.dump(2) + "\n");
}

DemoEpisode run_demo_episode(vk::Context& context, const std::filesystem::path& folder,
                             std::uint32_t particles, std::uint32_t steps) {
  std::filesystem::create_directories(folder);
  const World world = builtin_world();
  EpisodeOptions options;
  options.filter.particles = particles;
  options.steps = steps;
  options.progress = false;
  const EpisodeResult result = run_episode(&context, world, options);
  write_episode(folder, world, result);
  DemoEpisode demo;
  demo.plot_png = folder / "plot.png";
  demo.rmse_m = result.rmse_m;
  demo.distance_m = result.distance_m;
  const auto mean = result.mean_fb_ms();
  std::ostringstream md;
  md << "| block | mean ms per step (" << result.device << ", " << particles << " particles) |\n"
     << "|---|---|\n";
  const char* names[kBlocks] = {"FB1 prediction",    "FB2 association (host)", "FB3 proposal",
                                "FB4 EKF + weights", "FB5 initialization",     "FB6 resampling"};
  char line[128];
  for (int k = 0; k < kBlocks; ++k) {
    std::snprintf(line, sizeof(line), "| %s | %.3f |\n", names[k], mean[k]);
    md << line;
  }
  std::snprintf(line, sizeof(line), "| total | %.3f |\n", result.mean_total_ms());
  md << line;
  demo.timing_table_md = md.str();
  return demo;
}

}  // namespace vkslam::slam::fastslam
