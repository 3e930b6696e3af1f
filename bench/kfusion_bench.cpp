// KinectFusion on the current Vulkan device against OpenCV's TSDF volume (opencv2/rgbd,
// cv::kinfu::makeVolume), on the same machine, the same frames and the same poses, in one run.
//
// BM_KfusionTrack (tracking) and BM_KfusionMap (mapping at the ground-truth poses) run the
// sequence through vkslam's KinectFusion at SLAMBench's settings (640x480 input, compute ratio 2
// so 320x240, 256^3 over 4.8 m, integration rate 1, rendering rate 4, pyramid 10,5,4) and, after
// each frame, OpenCV's TSDF volume of the same resolution and size (truncation distance mu =
// 0.1 m, max weight 100, raycast step 0.75 mu as SLAMBench's large step, on the CPU with OpenCV's
// threads) on the same 320x240 depth (sampled as mm2meters samples it) at the pose KinectFusion
// used: integrate, then raycast. Interleaved, both see the machine's load alike.
// Counters, medians over the frames from 4 on (frames 0-3 integrate untracked), a kernel's over
// the frames it ran in:
//   frame_wall_ms, frame_gpu_ms, <kernel>_ms   vkslam: wall time of process(), GPU time
//                                              (timestamps, FrameResult::kernel_ms), per kernel
//   cv_integrate_ms, cv_raycast_ms, cv_frame_ms   OpenCV: wall time of each call, their sum
//   ratio_frame = cv_frame_ms / frame_wall_ms; ratio_integrate, ratio_raycast: OpenCV's wall time
//   over vkslam's kernel GPU time (above 1: vkslam is faster)
//   depth_err_mm, cv_depth_err_mm   after the run, median |raycast z - input depth| of the last
//                                   frame; ate_cm   ATE RMSE against the ground truth
// BM_OpenCvTsdf/<cm>: OpenCV alone, its volume moved along z (0: KinectFusion's placement; 25:
// every camera in front of the volume, see docs/benchmarks.md).
//
// The frames: the synthetic world (synth::SyntheticRenderer, 640x480, no people, noise on, xyz
// motion), or a 640x480 TUM folder written by `vkslam synth` given in
// VKSLAM_BENCH_KFUSION_DATASET. The number of frames: VKSLAM_BENCH_KFUSION_FRAMES (default 40).
// One benchmark iteration is the whole sequence through fresh volumes. Run:
//   build/bin/vkslam_bench --benchmark_filter='Kfusion|OpenCv' --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "peer_timing.hpp"
#include "pipelines/kfusion/kinect_fusion.hpp"
#include "pipelines/synth/renderer.hpp"
#include "slam/datasets/dataset.hpp"
#include "slam/eval/evaluate.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

#ifdef VKSLAM_HAVE_OPENCV_RGBD
#include <opencv2/core/ocl.hpp>
#include <opencv2/rgbd/volume.hpp>
#endif

namespace vkslam {
namespace {

using bench::Clock;
using bench::ms_since;
constexpr std::size_t kSteadyFrom = 4;  // frames 0-3 integrate at the initial pose, untracked

vk::Context& kfusion_context() {
  static vk::Context context;
  return context;
}

kfusion::KinectFusionConfig bench_config() {
  kfusion::KinectFusionConfig c;
  c.input = {640, 480};
  c.compute_size_ratio = 2;
  c.volume = {256, 4.8f};
  c.integration_rate = 1;
  return c;
}

struct Sequence {
  std::string source;
  kfusion::CameraK camera{};                    // at the input size
  std::vector<cv::Mat> depth_m;                 // CV_32FC1, input size
  std::vector<double> timestamps;               // seconds
  std::vector<Eigen::Isometry3d> truth;         // world_from_camera, the dataset's frame
  std::vector<Eigen::Isometry3d> truth_volume;  // the same in the volume frame
};

Eigen::Isometry3d to_eigen(const glm::dmat4& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      t.matrix()(r, c) = m[c][r];
    }
  }
  return t;
}

std::size_t frame_count() {
  const char* env = std::getenv("VKSLAM_BENCH_KFUSION_FRAMES");
  return env ? std::max<std::size_t>(8, std::strtoul(env, nullptr, 10)) : 40;
}

Sequence load_sequence() {
  Sequence s;
  const std::size_t frames = frame_count();
  if (const char* dir = std::getenv("VKSLAM_BENCH_KFUSION_DATASET")) {
    const auto dataset = slam::open_dataset(dir);
    const auto k = dataset->intrinsics();
    if (!k || k->width != 640 || k->height != 480) {
      throw std::runtime_error(std::string(dir) + ": the benchmark needs 640x480 with intrinsics");
    }
    s.source = dataset->name();
    s.camera = {static_cast<float>(k->fx), static_cast<float>(k->fy), static_cast<float>(k->cx),
                static_cast<float>(k->cy)};
    for (std::size_t i = 0; i < std::min(frames, dataset->size()); ++i) {
      slam::RgbdFrame f = dataset->frame(i);
      s.depth_m.push_back(f.depth_m);
      s.timestamps.push_back(f.timestamp);
      s.truth.push_back(f.T_world_camera.value_or(Eigen::Isometry3d::Identity()));
    }
  } else {
    synth::WorldConfig world;  // 640x480, ICL-NUIM's camera
    world.people = 0;
    world.noise = true;
    world.motion = synth::Motion::Xyz;
    world.frames = static_cast<std::uint32_t>(frames);
    synth::SyntheticRenderer renderer(kfusion_context(), world);
    s.source = "synthetic xyz, 640x480, no people, noise on";
    s.camera = {static_cast<float>(world.camera.fx), static_cast<float>(world.camera.fy),
                static_cast<float>(world.camera.cx), static_cast<float>(world.camera.cy)};
    for (std::uint32_t i = 0; i < frames; ++i) {
      const synth::RenderedFrame f = renderer.render(i);
      cv::Mat depth;
      f.depth_u16.convertTo(depth, CV_32F, 1.0 / 5000.0);
      s.depth_m.push_back(depth);
      s.timestamps.push_back(f.timestamp);
      s.truth.push_back(to_eigen(f.world_from_camera));
    }
  }
  // The volume frame as KinectFusion places it: the first camera at init-pose * size, along +z.
  const kfusion::KinectFusionConfig c = bench_config();
  Eigen::Isometry3d first = Eigen::Isometry3d::Identity();
  first.translation() =
      c.volume.size_m *
      Eigen::Vector3d(c.initial_pos_factor.x, c.initial_pos_factor.y, c.initial_pos_factor.z);
  for (const Eigen::Isometry3d& t : s.truth) {
    s.truth_volume.push_back(first * s.truth.front().inverse() * t);
  }
  return s;
}

const Sequence& sequence() {
  static const Sequence s = load_sequence();
  return s;
}

double mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) {
    sum += x;
  }
  return v.empty() ? 0 : sum / static_cast<double>(v.size());
}

// The input depth at compute size as mm2meters samples it: pixel (x * ratio, y * ratio).
cv::Mat subsample(const cv::Mat& depth_m, int ratio) {
  cv::Mat out(depth_m.rows / ratio, depth_m.cols / ratio, CV_32FC1);
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      out.at<float>(y, x) = depth_m.at<float>(y * ratio, x * ratio);
    }
  }
  return out;
}

// The median |z - input depth| in millimetres over pixels where both have a value: how well a
// map reproduces the frame it was raycast for. `z_channel` picks z out of `cast`'s channels.
double median_depth_error_mm(const cv::Mat& cast, int z_channel, const cv::Mat& input) {
  std::vector<double> errors;
  const int channels = cast.channels();
  for (int y = 0; y < cast.rows; ++y) {
    const float* row = cast.ptr<float>(y);
    for (int x = 0; x < cast.cols; ++x) {
      const float z = row[x * channels + z_channel], in = input.at<float>(y, x);
      if (std::isfinite(z) && z > 0 && in > 0) {
        errors.push_back(std::abs(double(z) - in) * 1000);
      }
    }
  }
  return util::median(errors);
}

#ifdef VKSLAM_HAVE_OPENCV_RGBD
cv::Matx44f to_matx(const Eigen::Isometry3d& t) {
  cv::Matx44f m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      m(r, c) = static_cast<float>(t.matrix()(r, c));
    }
  }
  return m;
}

// OpenCV's TSDF volume (CPU) at KinectFusion's resolution and size, fed KinectFusion's frames at
// compute size: per frame integrate and raycast at a pose, as KinectFusion does them.
class OpenCvPeer {
 public:
  explicit OpenCvPeer(const kfusion::KinectFusionConfig& config, const kfusion::CameraK& input,
                      float volume_z_m = 0.0f)
      : k_(kfusion::compute_camera(input, config.compute_size_ratio)),
        intr_(k_.fx, k_.fy, k_.cx, k_.cy),
        size_(static_cast<int>(config.input.width / config.compute_size_ratio),
              static_cast<int>(config.input.height / config.compute_size_ratio)) {
    cv::ocl::setUseOpenCL(false);  // the CPU implementation, whatever OpenCL the machine has
    const int res = static_cast<int>(config.volume.resolution);
    cv::Matx44f volume_pose = cv::Matx44f::eye();
    volume_pose(2, 3) = volume_z_m;
    volume_ =
        cv::kinfu::makeVolume(cv::kinfu::VolumeType::TSDF, config.volume.voxel_m(), volume_pose,
                              0.75f /* of mu per raycast step */, config.mu_m, 100 /* max weight */,
                              0.0f /* no depth truncation */, cv::Vec3i(res, res, res));
  }

  // Integrates `depth` (CV_32FC1 metres at compute size) at `pose` (world_from_camera in the
  // volume frame), raycasts from it; returns {integrate ms, raycast ms}.
  std::pair<double, double> frame(const cv::Mat& depth, const Eigen::Isometry3d& pose) {
    const cv::Matx44f m = to_matx(pose);
    const auto t0 = Clock::now();
    volume_->integrate(depth, 1.0f, m, intr_, frame_++);
    const auto t1 = Clock::now();
    volume_->raycast(m, intr_, size_, points_, normals_);
    const auto t2 = Clock::now();
    return {std::chrono::duration<double, std::milli>(t1 - t0).count(),
            std::chrono::duration<double, std::milli>(t2 - t1).count()};
  }
  // The last raycast's points (camera frame, z third) against `depth`.
  double depth_error_mm(const cv::Mat& depth) const {
    return median_depth_error_mm(points_, 2, depth);
  }
  static std::string name() {
    return "OpenCV " CV_VERSION " TSDFVolume (CPU, " + std::to_string(cv::getNumThreads()) +
           " threads)";
  }

 private:
  kfusion::CameraK k_;
  cv::kinfu::Intr intr_;
  cv::Size size_;
  cv::Ptr<cv::kinfu::Volume> volume_;
  cv::Mat points_, normals_;
  int frame_ = 0;
};
#endif

// Runs the sequence once through a fresh KinectFusion (one benchmark iteration), and after each
// of its frames OpenCV's TSDF integrate + raycast of the same depth at the same pose (the one
// KinectFusion tracked, or the given one), so that both see the same machine at the same time.
void run_kfusion(benchmark::State& state, bool known_poses) {
  const Sequence& seq = sequence();
  kfusion::KinectFusionConfig config = bench_config();
  config.input_camera = seq.camera;
  const int ratio = static_cast<int>(config.compute_size_ratio);
  std::vector<cv::Mat> small;  // the frames at compute size, for OpenCV and the depth check
  for (const cv::Mat& d : seq.depth_m) {
    small.push_back(subsample(d, ratio));
  }
  std::vector<double> wall_ms, gpu_ms, depth_error_mm;
  std::map<std::string, std::vector<double>> kernel_ms;
  std::vector<double> ate_cm;
  std::size_t lost = 0;
#ifdef VKSLAM_HAVE_OPENCV_RGBD
  std::vector<double> cv_integrate_ms, cv_raycast_ms, cv_frame_ms, cv_depth_error_mm;
#endif
  for (auto _ : state) {
    state.PauseTiming();
    auto kf = std::make_unique<kfusion::KinectFusion>(kfusion_context(), config);
#ifdef VKSLAM_HAVE_OPENCV_RGBD
    auto peer = std::make_unique<OpenCvPeer>(config, seq.camera);
#endif
    std::vector<slam::StampedPose> truth, estimate;
    state.ResumeTiming();
    for (std::size_t i = 0; i < seq.depth_m.size(); ++i) {
      const auto start = Clock::now();
      const kfusion::FrameResult r = kf->process(
          seq.depth_m[i], known_poses ? std::optional(seq.truth_volume[i]) : std::nullopt);
      const double ms = ms_since(start);
#ifdef VKSLAM_HAVE_OPENCV_RGBD
      const auto [integrate, raycast] = peer->frame(small[i], r.world_from_camera);
#endif
      if (i >= kSteadyFrom) {
        lost += !r.tracked;
        wall_ms.push_back(ms);
        gpu_ms.push_back(r.gpu_ms);
        for (const auto& [k, v] : r.kernel_ms) {
          if (v > 0) {
            kernel_ms[k].push_back(v);
          }
        }
#ifdef VKSLAM_HAVE_OPENCV_RGBD
        cv_integrate_ms.push_back(integrate);
        cv_raycast_ms.push_back(raycast);
        cv_frame_ms.push_back(integrate + raycast);
#endif
      }
      truth.push_back({seq.timestamps[i], seq.truth[i]});
      estimate.push_back({seq.timestamps[i], r.world_from_camera});
    }
    // Outside the timing: each map against the last frame, raycast from the last pose.
    state.PauseTiming();
    depth_error_mm.push_back(median_depth_error_mm(kf->raycast_depth(kf->pose()), 0, small.back()));
#ifdef VKSLAM_HAVE_OPENCV_RGBD
    cv_depth_error_mm.push_back(peer->depth_error_mm(small.back()));
#endif
    if (!known_poses) {
      ate_cm.push_back(slam::evaluate_trajectory(truth, estimate).ate.rmse_m * 100);
    }
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * seq.depth_m.size()));
  state.counters["frame_wall_ms"] = util::median(wall_ms);
  state.counters["frame_wall_mean_ms"] = mean(wall_ms);
  state.counters["frame_gpu_ms"] = util::median(gpu_ms);
  for (const auto& [k, v] : kernel_ms) {
    state.counters[k + "_ms"] = util::median(v);
  }
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["depth_err_mm"] = util::median(depth_error_mm);
  if (!known_poses) {
    state.counters["ate_cm"] = util::median(ate_cm);
  }
  std::string label = kfusion_context().info().name;
#ifdef VKSLAM_HAVE_OPENCV_RGBD
  state.counters["cv_integrate_ms"] = util::median(cv_integrate_ms);
  state.counters["cv_raycast_ms"] = util::median(cv_raycast_ms);
  state.counters["cv_frame_ms"] = util::median(cv_frame_ms);
  state.counters["cv_depth_err_mm"] = util::median(cv_depth_error_mm);
  // OpenCV's time over vkslam's: above 1, vkslam is faster.
  state.counters["ratio_frame"] = util::median(cv_frame_ms) / util::median(wall_ms);
  state.counters["ratio_integrate"] =
      util::median(cv_integrate_ms) / util::median(kernel_ms["integrate"]);
  state.counters["ratio_raycast"] =
      util::median(cv_raycast_ms) / util::median(kernel_ms["raycast"]);
  label += " vs " + OpenCvPeer::name();
#endif
  state.SetLabel(label + ", " + std::to_string(seq.depth_m.size()) + " frames of " + seq.source);
}

void BM_KfusionTrack(benchmark::State& state) {
  run_kfusion(state, false);
}
void BM_KfusionMap(benchmark::State& state) {
  run_kfusion(state, true);
}
// One iteration is the whole sequence (its frames in items_per_second).
BENCHMARK(BM_KfusionTrack)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_KfusionMap)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef VKSLAM_HAVE_OPENCV_RGBD
// OpenCV alone at the ground-truth poses, its volume moved along z by the argument (cm): 0 is
// KinectFusion's placement, 25 keeps every camera of the sequence in front of the volume.
void BM_OpenCvTsdf(benchmark::State& state) {
  const Sequence& seq = sequence();
  const kfusion::KinectFusionConfig config = bench_config();
  const int ratio = static_cast<int>(config.compute_size_ratio);
  std::vector<cv::Mat> small;
  for (const cv::Mat& d : seq.depth_m) {
    small.push_back(subsample(d, ratio));
  }
  std::vector<double> integrate_ms, raycast_ms, frame_ms, depth_error_mm;
  for (auto _ : state) {
    state.PauseTiming();
    OpenCvPeer peer(config, seq.camera, static_cast<float>(state.range(0)) / 100.0f);
    state.ResumeTiming();
    for (std::size_t i = 0; i < small.size(); ++i) {
      const auto [integrate, raycast] = peer.frame(small[i], seq.truth_volume[i]);
      if (i >= kSteadyFrom) {
        integrate_ms.push_back(integrate);
        raycast_ms.push_back(raycast);
        frame_ms.push_back(integrate + raycast);
      }
    }
    state.PauseTiming();
    depth_error_mm.push_back(peer.depth_error_mm(small.back()));
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * small.size()));
  state.counters["cv_integrate_ms"] = util::median(integrate_ms);
  state.counters["cv_raycast_ms"] = util::median(raycast_ms);
  state.counters["cv_frame_ms"] = util::median(frame_ms);
  state.counters["cv_depth_err_mm"] = util::median(depth_error_mm);
  state.SetLabel(OpenCvPeer::name() + ", volume at z " + std::to_string(state.range(0)) + " cm, " +
                 std::to_string(small.size()) + " frames of " + seq.source);
}
BENCHMARK(BM_OpenCvTsdf)
    ->Arg(0)
    ->Arg(25)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
#endif

}  // namespace
}  // namespace vkslam
