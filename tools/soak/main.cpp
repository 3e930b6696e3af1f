// vkslam_soak: long runs that must not leak. A KinectFusion run over a looping synthetic depth
// sequence and a segmentation run through the built-in person network, sampling the process's
// resident memory (VmRSS) and the live Vulkan objects of the wrappers (vk::LiveObjects) every
// few frames. Writes <out>/soak.csv and <out>/soak.png and fails (exit 1) when, after the
// warm-up, resident memory grows by more than --max-growth-mib or any object count changes.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "pipelines/cnn/segmenter.hpp"
#include "pipelines/kfusion/kinect_fusion.hpp"
#include "pipelines/synth/renderer.hpp"
#include "slam/segmentation/segmentation_model.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/progress.hpp"
#include "vk/context.hpp"

namespace {

using namespace vkslam;

struct Options {
  std::string out = "soak-out";
  std::uint32_t kfusion_frames = 10000;
  std::uint32_t segment_frames = 3000;
  std::uint32_t width = 80;
  std::uint32_t height = 60;
  std::uint32_t sequence_frames = 60;  // rendered once, played forwards then backwards
  std::uint32_t volume_resolution = 64;
  std::uint32_t sample_every = 100;
  double warmup_fraction = 0.1;
  double max_growth_mib = 4.0;
};

// Resident memory of this process in KiB, from /proc/self/status.
long resident_kib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) {
      return std::stol(line.substr(6));
    }
  }
  throw Error("/proc/self/status: no VmRSS line");
}

struct Sample {
  std::string phase;
  std::uint32_t frame = 0;
  double seconds = 0;
  long rss_kib = 0;
  vk::LiveObjects live;
};

struct PhaseResult {
  std::string phase;
  std::uint32_t frames = 0;
  double seconds = 0;
  long warm_rss_kib = 0;  // the first sample after the warm-up
  long max_rss_kib = 0;   // the largest sample after it
  long end_rss_kib = 0;
  bool objects_flat = true;
  std::string objects_change;
};

void write_csv(const std::filesystem::path& path, const std::vector<Sample>& samples) {
  std::ostringstream csv;
  csv << "phase,frame,seconds,rss_kib,buffers,kernels,graphs,device_bytes,host_bytes\n";
  for (const Sample& s : samples) {
    csv << s.phase << ',' << s.frame << ',' << s.seconds << ',' << s.rss_kib << ','
        << s.live.buffers << ',' << s.live.kernels << ',' << s.live.graphs << ','
        << s.live.device_bytes << ',' << s.live.host_bytes << '\n';
  }
  util::write_text_atomic(path, csv.str());
}

// Runs `step(frame)` `frames` times, sampling every `every` frames (and after the last). The
// CSV is rewritten at every sample, so a run stopped early still leaves its figures.
PhaseResult run_phase(const std::string& phase, vk::Context& context, std::uint32_t frames,
                      const Options& o, const std::function<void(std::uint32_t)>& step,
                      std::vector<Sample>& samples) {
  const std::filesystem::path csv_path = std::filesystem::path(o.out) / "soak.csv";
  const auto start = std::chrono::steady_clock::now();
  const std::uint32_t warmup = std::max<std::uint32_t>(
      o.sample_every, static_cast<std::uint32_t>(frames * o.warmup_fraction));
  PhaseResult result;
  result.phase = phase;
  result.frames = frames;
  bool warm = false;
  vk::LiveObjects warm_live;
  util::Progress progress("soak " + phase, frames);
  for (std::uint32_t f = 0; f < frames; ++f) {
    step(f);
    progress.advance();
    const std::uint32_t done = f + 1;
    if (done % o.sample_every != 0 && done != frames) {
      continue;
    }
    Sample s;
    s.phase = phase;
    s.frame = done;
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    s.rss_kib = resident_kib();
    s.live = context.live();
    samples.push_back(s);
    write_csv(csv_path, samples);
    if (done < warmup) {
      continue;
    }
    if (!warm) {
      warm = true;
      warm_live = s.live;
      result.warm_rss_kib = s.rss_kib;
    }
    result.max_rss_kib = std::max(result.max_rss_kib, s.rss_kib);
    result.end_rss_kib = s.rss_kib;
    const vk::LiveObjects& l = s.live;
    if (result.objects_flat &&
        (l.buffers != warm_live.buffers || l.kernels != warm_live.kernels ||
         l.graphs != warm_live.graphs || l.device_bytes != warm_live.device_bytes ||
         l.host_bytes != warm_live.host_bytes)) {
      result.objects_flat = false;
      std::ostringstream change;
      change << "at frame " << done << ": buffers " << warm_live.buffers << " -> " << l.buffers
             << ", kernels " << warm_live.kernels << " -> " << l.kernels << ", graphs "
             << warm_live.graphs << " -> " << l.graphs << ", device bytes "
             << warm_live.device_bytes << " -> " << l.device_bytes << ", host bytes "
             << warm_live.host_bytes << " -> " << l.host_bytes;
      result.objects_change = change.str();
    }
  }
  progress.finish();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

// Frame f of a sequence of n frames played forwards, then backwards, and again.
std::uint32_t ping_pong(std::uint32_t f, std::uint32_t n) {
  if (n <= 1) {
    return 0;
  }
  const std::uint32_t period = 2 * (n - 1);
  const std::uint32_t p = f % period;
  return p < n ? p : period - p;
}

// One panel per phase: resident memory (MiB, blue) and live buffers + kernels + graphs (red,
// right axis) against the frame.
void write_plot(const std::filesystem::path& path, const std::vector<Sample>& samples,
                const std::vector<PhaseResult>& phases) {
  const int panel_w = 640;
  const int panel_h = 360;
  const int margin = 60;
  cv::Mat canvas(panel_h, panel_w * static_cast<int>(phases.size()), CV_8UC3,
                 cv::Scalar(255, 255, 255));
  for (std::size_t p = 0; p < phases.size(); ++p) {
    std::vector<const Sample*> points;
    for (const Sample& s : samples) {
      if (s.phase == phases[p].phase) {
        points.push_back(&s);
      }
    }
    if (points.empty()) {
      continue;
    }
    const int x0 = static_cast<int>(p) * panel_w + margin;
    const int x1 = static_cast<int>(p + 1) * panel_w - margin;
    const int y0 = panel_h - margin;
    const int y1 = 40;
    double rss_lo = 1e30, rss_hi = 0, obj_hi = 1;
    for (const Sample* s : points) {
      rss_lo = std::min(rss_lo, s->rss_kib / 1024.0);
      rss_hi = std::max(rss_hi, s->rss_kib / 1024.0);
      obj_hi = std::max<double>(obj_hi, s->live.buffers + s->live.kernels + s->live.graphs);
    }
    rss_lo = std::max(0.0, std::floor(rss_lo / 10) * 10 - 10);
    rss_hi = std::ceil(rss_hi / 10) * 10 + 10;
    obj_hi = std::ceil(obj_hi * 1.25);
    const double frames = phases[p].frames;
    const auto px = [&](double frame) { return x0 + (x1 - x0) * frame / frames; };
    const auto py = [&](double v, double lo, double hi) {
      return y0 - (y0 - y1) * (v - lo) / (hi - lo);
    };
    cv::rectangle(canvas, {x0, y1}, {x1, y0}, cv::Scalar(0, 0, 0));
    const auto text = [&](const std::string& t, int x, int y, cv::Scalar colour) {
      cv::putText(canvas, t, {x, y}, cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
    };
    text(phases[p].phase + ": resident MiB (blue), live Vulkan objects (red) per frame", x0 - 40,
         20, cv::Scalar(0, 0, 0));
    for (int i = 0; i <= 4; ++i) {
      const double rss = rss_lo + (rss_hi - rss_lo) * i / 4;
      const double obj = obj_hi * i / 4;
      const int y = static_cast<int>(py(rss, rss_lo, rss_hi));
      cv::line(canvas, {x0, y}, {x1, y}, cv::Scalar(225, 225, 225));
      text(std::to_string(static_cast<int>(rss)), x0 - 40, y + 4, cv::Scalar(180, 60, 0));
      text(std::to_string(static_cast<int>(obj)), x1 + 6, y + 4, cv::Scalar(0, 0, 200));
      const int x = static_cast<int>(px(frames * i / 4));
      text(std::to_string(static_cast<int>(frames * i / 4)), x - 12, y0 + 16, cv::Scalar(0, 0, 0));
    }
    for (std::size_t i = 1; i < points.size(); ++i) {
      const Sample& a = *points[i - 1];
      const Sample& b = *points[i];
      cv::line(
          canvas,
          {static_cast<int>(px(a.frame)), static_cast<int>(py(a.rss_kib / 1024.0, rss_lo, rss_hi))},
          {static_cast<int>(px(b.frame)), static_cast<int>(py(b.rss_kib / 1024.0, rss_lo, rss_hi))},
          cv::Scalar(180, 60, 0), 2, cv::LINE_AA);
      const double oa = a.live.buffers + a.live.kernels + a.live.graphs;
      const double ob = b.live.buffers + b.live.kernels + b.live.graphs;
      cv::line(canvas, {static_cast<int>(px(a.frame)), static_cast<int>(py(oa, 0, obj_hi))},
               {static_cast<int>(px(b.frame)), static_cast<int>(py(ob, 0, obj_hi))},
               cv::Scalar(0, 0, 200), 1, cv::LINE_AA);
    }
  }
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", canvas, png)) {
    throw Error(path.string() + ": PNG encoding failed");
  }
  util::write_file_atomic(path, png);
}

PhaseResult soak_kfusion(vk::Context& context, const Options& o, std::vector<Sample>& samples) {
  synth::WorldConfig world;
  world.camera.width = o.width;
  world.camera.height = o.height;
  const double scale = o.width / 640.0;
  world.camera.fx = 481.2 * scale;
  world.camera.fy = 480.0 * o.height / 480.0;
  world.camera.cx = (o.width - 1) / 2.0;
  world.camera.cy = (o.height - 1) / 2.0;
  world.frames = o.sequence_frames;
  std::vector<cv::Mat> depth_m;
  {
    synth::SyntheticRenderer renderer(context, world);
    for (std::uint32_t i = 0; i < o.sequence_frames; ++i) {
      cv::Mat depth;
      renderer.render(i).depth_u16.convertTo(depth, CV_32F, 1.0 / 5000.0);
      depth_m.push_back(depth);
    }
  }
  kfusion::KinectFusionConfig config;
  config.input = {o.width, o.height};
  config.input_camera = {static_cast<float>(world.camera.fx), static_cast<float>(world.camera.fy),
                         static_cast<float>(world.camera.cx), static_cast<float>(world.camera.cy)};
  config.volume.resolution = o.volume_resolution;
  kfusion::KinectFusion kf(context, config);
  return run_phase(
      "kfusion", context, o.kfusion_frames, o,
      [&](std::uint32_t f) { (void)kf.process(depth_m[ping_pong(f, o.sequence_frames)]); },
      samples);
}

PhaseResult soak_segment(vk::Context& context, const Options& o, std::vector<Sample>& samples) {
  slam::SegmentationModel model = slam::load_segmentation_model("builtin:person");
  cnn::Segmenter segmenter(context, model.network, model.options);
  const cnn::Shape input = segmenter.input_shape();
  synth::WorldConfig world;
  world.camera.width = static_cast<std::uint32_t>(input.w);
  world.camera.height = static_cast<std::uint32_t>(input.h);
  world.camera.fx = 481.2 * input.w / 640.0;
  world.camera.fy = 480.0 * input.h / 480.0;
  world.camera.cx = (input.w - 1) / 2.0;
  world.camera.cy = (input.h - 1) / 2.0;
  world.frames = o.sequence_frames;
  world.people = 3;
  std::vector<cv::Mat> rgb;
  {
    synth::SyntheticRenderer renderer(context, world);
    for (std::uint32_t i = 0; i < o.sequence_frames; ++i) {
      rgb.push_back(renderer.render(i).rgb_bgr.clone());
    }
  }
  return run_phase(
      "segment", context, o.segment_frames, o,
      [&](std::uint32_t f) { (void)segmenter.segment(rgb[ping_pong(f, o.sequence_frames)]); },
      samples);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "Soak: long KinectFusion and segmentation runs; fails when memory or Vulkan objects grow"};
  app.add_option("--out", o.out, "Output folder (soak.csv, soak.png)")->capture_default_str();
  app.add_option("--kfusion-frames", o.kfusion_frames, "KinectFusion frames (0 skips it)")
      ->capture_default_str();
  app.add_option("--segment-frames", o.segment_frames, "Segmentation frames (0 skips it)")
      ->capture_default_str();
  app.add_option("--width", o.width, "KinectFusion input width")
      ->check(CLI::Range(16u, 640u))
      ->capture_default_str();
  app.add_option("--height", o.height, "KinectFusion input height")
      ->check(CLI::Range(16u, 480u))
      ->capture_default_str();
  app.add_option("--sequence-frames", o.sequence_frames, "Frames of the looping sequence")
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
  app.add_option("--volume-resolution", o.volume_resolution, "KinectFusion voxels per side")
      ->check(CLI::Range(16u, 512u))
      ->capture_default_str();
  app.add_option("--sample-every", o.sample_every, "Frames between samples")
      ->check(CLI::Range(1u, 100000u))
      ->capture_default_str();
  app.add_option("--warmup", o.warmup_fraction, "Fraction of each run before the baseline")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  app.add_option("--max-growth-mib", o.max_growth_mib,
                 "Largest allowed growth of resident memory after the warm-up")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    std::filesystem::create_directories(o.out);
    vk::Context context;
    std::vector<Sample> samples;
    std::vector<PhaseResult> phases;
    if (o.kfusion_frames > 0) {
      phases.push_back(soak_kfusion(context, o, samples));
    }
    if (o.segment_frames > 0) {
      phases.push_back(soak_segment(context, o, samples));
    }
    const std::filesystem::path out(o.out);
    write_plot(out / "soak.png", samples, phases);
    bool ok = true;
    for (const PhaseResult& r : phases) {
      const double growth = (r.max_rss_kib - r.warm_rss_kib) / 1024.0;
      const bool flat = growth <= o.max_growth_mib && r.objects_flat;
      ok = ok && flat;
      std::printf(
          "%s: %u frames in %.1f s (%.2f ms/frame); resident %.1f MiB after warm-up, max %.1f, "
          "end %.1f (growth %.2f MiB, limit %.1f); Vulkan objects %s: %s\n",
          r.phase.c_str(), r.frames, r.seconds, 1e3 * r.seconds / std::max(1u, r.frames),
          r.warm_rss_kib / 1024.0, r.max_rss_kib / 1024.0, r.end_rss_kib / 1024.0, growth,
          o.max_growth_mib, r.objects_flat ? "flat" : "changed",
          r.objects_flat ? "ok" : r.objects_change.c_str());
      std::printf("%s: %s\n", r.phase.c_str(), flat ? "FLAT" : "GROWS");
    }
    std::printf("wrote %s/soak.csv and %s/soak.png\n", o.out.c_str(), o.out.c_str());
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vkslam_soak: %s\n", e.what());
    return 2;
  }
}
