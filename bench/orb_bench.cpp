// The ORB pipeline on the current Vulkan device against OpenCV's (Debian's 4.6, on the CPU) with
// the same parameters, on the same images, in the same process, interleaved image by image (the
// order swapped every other image) so that both see the machine's load alike.
//
// BM_OrbExtract: OrbExtractor::extract against cv::ORB::detectAndCompute (no mask) at the
// hilo-orb-pynq seed's settings (3989 features, scale factor 1.2, 8 levels, edge threshold 15,
// patch 31, FAST threshold 20, Harris score); BM_OrbExtractDefaults the same at cv::ORB's
// defaults (500 features, edge threshold 31). BM_OrbMatch: OrbMatcher against
// cv::BFMatcher(NORM_HAMMING) between consecutive frames' descriptors (query frame i, train frame
// i - 1; OpenCV's at the seed's settings, so that both match the very same rows): k = 2 k-NN with
// Lowe's ratio test at 0.8 (OpenCV: knnMatch, then the test on the host, as applications write
// it), and cross-check (OpenCV: BFMatcher(NORM_HAMMING, true).match).
//
// The images: kFrames consecutive frames of the synthetic world's default handheld sequence
// (synth::SyntheticRenderer, 640x480, ICL-NUIM's camera, two people, noise on), cv::cvtColor
// BGR2GRAY, as tests/pipelines/orb/orb_images.hpp's rendered_frame.
//
// OpenCV runs with its default threads (cv::setNumThreads is not called: cv::getNumThreads(),
// both cores here, shown in the label) and without OpenCL; lavapipe uses its own threads.
// One benchmark iteration is every image (every pair) once through both; before the first, one
// untimed warm-up call of each. Counters, medians over the images (pairs) of the repetition; with
// --benchmark_repetitions the aggregates' median is the median over repetitions:
//   vk_wall_ms      vkslam: wall time of extract() (upload, both graphs, download, the host work
//                   between them: upload to download)
//   vk_gpu_ms, <kernel>_ms   vkslam: GPU time (timestamps, last_timings()), in all and per kernel
//   cv_wall_ms      OpenCV: wall time of detectAndCompute
//   ratio = cv_wall_ms / vk_wall_ms (above 1: vkslam is faster); ratio_gpu = cv_wall_ms / vk_gpu_ms
//   vk_keypoints, cv_keypoints   the counts
//   same_key_frac   vkslam keypoints whose (octave, x, y) OpenCV also returns, over vkslam's,
//                   pooled over the images of the last iteration
//   identical_frac  of those, the ones whose descriptor is identical too, over vkslam's (pooled)
// BM_OrbMatch's: vk_knn_ms, cv_knn_ms, ratio_knn (k-NN + ratio test), vk_cross_ms, cv_cross_ms,
// ratio_cross, the GPU time per kernel (knn_<kernel>_ms, cross_<kernel>_ms), the match counts,
// knn_same_frac / cross_same_frac (vkslam matches with OpenCV's query, train and distance, over
// the larger count) and knn_agree / cross_agree (the fraction of pairs whose lists are identical).
// Run:
//   build/bin/vkslam_bench --benchmark_filter=Orb --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <map>
#include <opencv2/core/ocl.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "peer_timing.hpp"
#include "pipelines/orb/extractor.hpp"
#include "pipelines/orb/matcher.hpp"
#include "pipelines/synth/renderer.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"

namespace vkslam {
namespace {

using bench::Clock;
using bench::ms_since;
constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr std::uint32_t kFrames = 10;
constexpr float kRatio = 0.8f;

vk::Context& orb_context() {
  static vk::Context context;
  return context;
}

// The hilo-orb-pynq seed's settings (as tests/pipelines/orb/extractor_test.cpp).
orb::OrbParams seed_params() {
  orb::OrbParams p;
  p.nfeatures = 3989;
  p.scale_factor = 1.2f;
  p.nlevels = 8;
  p.edge_threshold = 15;
  p.patch_size = 31;
  p.fast_threshold = 20;
  p.score = orb::ScoreType::Harris;
  return p;
}

cv::Ptr<cv::ORB> opencv_orb(const orb::OrbParams& p) {
  return cv::ORB::create(
      p.nfeatures, p.scale_factor, p.nlevels, p.edge_threshold, p.first_level, p.wta_k,
      p.score == orb::ScoreType::Harris ? cv::ORB::HARRIS_SCORE : cv::ORB::FAST_SCORE, p.patch_size,
      p.fast_threshold);
}

std::string source_name() {
  return std::to_string(kFrames) + " frames of the synthetic handheld sequence, " +
         std::to_string(kWidth) + "x" + std::to_string(kHeight) + " grey";
}

std::vector<cv::Mat> render_images() {
  synth::WorldConfig world;  // 640x480, ICL-NUIM's camera, handheld, two people, noise on
  world.frames = kFrames;
  synth::SyntheticRenderer renderer(orb_context(), world);
  std::vector<cv::Mat> gray;
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    const synth::RenderedFrame frame = renderer.render(i);
    cv::Mat g;
    cv::cvtColor(frame.rgb_bgr, g, cv::COLOR_BGR2GRAY);
    gray.push_back(g);
  }
  return gray;
}

const std::vector<cv::Mat>& images() {
  static const std::vector<cv::Mat> gray = render_images();
  return gray;
}

// OpenCV's descriptors of every image at the seed's settings: what BM_OrbMatch matches.
const std::vector<cv::Mat>& seed_descriptors() {
  static const std::vector<cv::Mat> descriptors = [] {
    cv::ocl::setUseOpenCL(false);
    const cv::Ptr<cv::ORB> orb = opencv_orb(seed_params());
    std::vector<cv::Mat> out;
    for (const cv::Mat& g : images()) {
      std::vector<cv::KeyPoint> keys;
      cv::Mat d;
      orb->detectAndCompute(g, cv::noArray(), keys, d);
      out.push_back(d);
    }
    return out;
  }();
  return descriptors;
}

std::string peer_name(const char* what) {
  return std::string("OpenCV " CV_VERSION " ") + what + " (CPU, " +
         std::to_string(cv::getNumThreads()) + " threads)";
}

// "orb/hamming_knn" -> "hamming_knn".
std::string node_label(const std::string& node) {
  const std::size_t slash = node.find('/');
  return slash == std::string::npos ? node : node.substr(slash + 1);
}

struct KeyAgreement {
  std::size_t same_key = 0;   // vkslam keypoints whose (octave, x, y) OpenCV returns too
  std::size_t identical = 0;  // of those, with the same descriptor
};

KeyAgreement compare_keys(const std::vector<cv::KeyPoint>& cv_keys, const cv::Mat& cv_desc,
                          const std::vector<cv::KeyPoint>& keys, const cv::Mat& desc) {
  using Key = std::tuple<int, float, float>;  // octave, x, y
  std::map<Key, int> index;
  for (std::size_t i = 0; i < cv_keys.size(); ++i) {
    index[{cv_keys[i].octave, cv_keys[i].pt.x, cv_keys[i].pt.y}] = static_cast<int>(i);
  }
  std::size_t same = 0, identical = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto it = index.find({keys[i].octave, keys[i].pt.x, keys[i].pt.y});
    if (it == index.end()) {
      continue;
    }
    ++same;
    identical +=
        cv::norm(desc.row(static_cast<int>(i)), cv_desc.row(it->second), cv::NORM_HAMMING) == 0;
  }
  return {same, identical};
}

void run_extract(benchmark::State& state, const orb::OrbParams& params) {
  cv::ocl::setUseOpenCL(false);  // the CPU implementation, whatever OpenCL the machine has
  const std::vector<cv::Mat>& gray = images();
  orb::OrbExtractor extractor(
      orb_context(), params,
      {static_cast<std::uint32_t>(kWidth), static_cast<std::uint32_t>(kHeight)});
  const cv::Ptr<cv::ORB> orb = opencv_orb(params);
  std::vector<orb::OrbFeatures> ours(gray.size()), theirs(gray.size());
  // Warm-up, untimed: the first run of each graph, OpenCV's first allocations.
  extractor.extract(gray.front());
  orb->detectAndCompute(gray.front(), cv::noArray(), theirs.front().keypoints,
                        theirs.front().descriptors);

  std::vector<double> vk_ms, vk_gpu_ms, cv_ms;
  std::map<std::string, std::vector<double>> kernel_ms;
  for (auto _ : state) {
    for (std::size_t i = 0; i < gray.size(); ++i) {
      const auto run_ours = [&] {
        const auto start = Clock::now();
        ours[i] = extractor.extract(gray[i]);
        vk_ms.push_back(ms_since(start));
        const orb::OrbTimings& t = extractor.last_timings();
        vk_gpu_ms.push_back(t.gpu_ms);
        for (const auto& [k, v] : t.kernel_ms) {
          kernel_ms[k].push_back(v);
        }
      };
      const auto run_theirs = [&] {
        const auto start = Clock::now();
        orb->detectAndCompute(gray[i], cv::noArray(), theirs[i].keypoints, theirs[i].descriptors);
        cv_ms.push_back(ms_since(start));
      };
      bench::alternate(i, run_ours, run_theirs);
    }
  }
  // Outside the timing: the last iteration's features against each other.
  std::vector<double> vk_keys, cv_keys;
  double total_keys = 0, same_key = 0, identical = 0;
  for (std::size_t i = 0; i < gray.size(); ++i) {
    vk_keys.push_back(static_cast<double>(ours[i].keypoints.size()));
    cv_keys.push_back(static_cast<double>(theirs[i].keypoints.size()));
    const KeyAgreement a = compare_keys(theirs[i].keypoints, theirs[i].descriptors,
                                        ours[i].keypoints, ours[i].descriptors);
    total_keys += static_cast<double>(ours[i].keypoints.size());
    same_key += static_cast<double>(a.same_key);
    identical += static_cast<double>(a.identical);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * gray.size()));
  bench::set_time_counters(state, vk_ms, vk_gpu_ms, kernel_ms, cv_ms);
  state.counters["vk_keypoints"] = util::median(vk_keys);
  state.counters["cv_keypoints"] = util::median(cv_keys);
  state.counters["same_key_frac"] = same_key / std::max(1.0, total_keys);
  state.counters["identical_frac"] = identical / std::max(1.0, total_keys);
  state.SetLabel(orb_context().info().name + " vs " + peer_name("ORB") + ", " +
                 std::to_string(params.nfeatures) + " features, " + source_name());
}

void BM_OrbExtract(benchmark::State& state) {
  run_extract(state, seed_params());
}
void BM_OrbExtractDefaults(benchmark::State& state) {
  run_extract(state, orb::OrbParams{});  // cv::ORB::create's defaults
}
BENCHMARK(BM_OrbExtract)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OrbExtractDefaults)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// vkslam's matches with OpenCV's (query, train, distance), over the larger count; `agree` is set
// when the two lists are identical.
double same_matches(const std::vector<cv::DMatch>& ours, const std::vector<cv::DMatch>& theirs,
                    bool& agree) {
  std::map<int, std::pair<int, float>> index;
  for (const cv::DMatch& m : theirs) {
    index[m.queryIdx] = {m.trainIdx, m.distance};
  }
  std::size_t same = 0;
  for (const cv::DMatch& m : ours) {
    const auto it = index.find(m.queryIdx);
    same += it != index.end() && it->second.first == m.trainIdx && it->second.second == m.distance;
  }
  agree = ours.size() == theirs.size() && same == ours.size();
  const double n = static_cast<double>(std::max<std::size_t>({1, ours.size(), theirs.size()}));
  return static_cast<double>(same) / n;
}

void BM_OrbMatch(benchmark::State& state) {
  const std::vector<cv::Mat>& desc = seed_descriptors();
  orb::OrbMatcher matcher(orb_context(), 4096);
  const cv::BFMatcher knn_peer(cv::NORM_HAMMING, false);
  const cv::BFMatcher cross_peer(cv::NORM_HAMMING, true);
  const auto cv_ratio = [&](const cv::Mat& query, const cv::Mat& train) {
    std::vector<std::vector<cv::DMatch>> knn;
    knn_peer.knnMatch(query, train, knn, 2);
    std::vector<cv::DMatch> kept;
    for (const auto& m : knn) {
      if (m.size() == 1 || (m.size() == 2 && m[0].distance < kRatio * m[1].distance)) {
        kept.push_back(m[0]);
      }
    }
    return kept;
  };
  const auto cv_cross = [&](const cv::Mat& query, const cv::Mat& train) {
    std::vector<cv::DMatch> out;
    cross_peer.match(query, train, out);
    return out;
  };
  const std::size_t pairs = desc.size() - 1;
  std::vector<std::vector<cv::DMatch>> vk_knn(pairs), vk_cross(pairs), cv_knn(pairs), cv_cr(pairs);
  // Warm-up, untimed: both of the matcher's graphs, OpenCV's first allocations.
  matcher.match(desc[1], desc[0], kRatio, false);
  matcher.match(desc[1], desc[0], 1.0f, true);
  cv_ratio(desc[1], desc[0]);
  cv_cross(desc[1], desc[0]);

  std::vector<double> vk_knn_ms, vk_cross_ms, cv_knn_ms, cv_cross_ms;
  std::map<std::string, std::vector<double>> kernel_ms;
  const auto gpu_times = [&](const std::string& prefix) {
    for (const vk::NodeTiming& t : matcher.last_graph()->timings()) {
      kernel_ms[prefix + node_label(t.name)].push_back(t.last_ms);
    }
  };
  for (auto _ : state) {
    for (std::size_t p = 0; p < pairs; ++p) {
      const cv::Mat& query = desc[p + 1];
      const cv::Mat& train = desc[p];
      const auto run_ours = [&] {
        auto start = Clock::now();
        vk_knn[p] = matcher.match(query, train, kRatio, false);
        vk_knn_ms.push_back(ms_since(start));
        gpu_times("knn_");
        start = Clock::now();
        vk_cross[p] = matcher.match(query, train, 1.0f, true);
        vk_cross_ms.push_back(ms_since(start));
        gpu_times("cross_");
      };
      const auto run_theirs = [&] {
        auto start = Clock::now();
        cv_knn[p] = cv_ratio(query, train);
        cv_knn_ms.push_back(ms_since(start));
        start = Clock::now();
        cv_cr[p] = cv_cross(query, train);
        cv_cross_ms.push_back(ms_since(start));
      };
      bench::alternate(p, run_ours, run_theirs);
    }
  }
  // Outside the timing: the last iteration's matches against each other.
  std::vector<double> knn_count, cross_count, knn_same, cross_same, queries;
  double knn_agree = 0, cross_agree = 0;
  for (std::size_t p = 0; p < pairs; ++p) {
    bool agree = false;
    knn_same.push_back(same_matches(vk_knn[p], cv_knn[p], agree));
    knn_agree += agree;
    cross_same.push_back(same_matches(vk_cross[p], cv_cr[p], agree));
    cross_agree += agree;
    knn_count.push_back(static_cast<double>(vk_knn[p].size()));
    cross_count.push_back(static_cast<double>(vk_cross[p].size()));
    queries.push_back(desc[p + 1].rows);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * pairs));
  state.counters["descriptors"] = util::median(queries);
  state.counters["vk_knn_ms"] = util::median(vk_knn_ms);
  state.counters["cv_knn_ms"] = util::median(cv_knn_ms);
  state.counters["ratio_knn"] = util::median(cv_knn_ms) / util::median(vk_knn_ms);
  state.counters["vk_cross_ms"] = util::median(vk_cross_ms);
  state.counters["cv_cross_ms"] = util::median(cv_cross_ms);
  state.counters["ratio_cross"] = util::median(cv_cross_ms) / util::median(vk_cross_ms);
  for (const auto& [k, v] : kernel_ms) {
    state.counters[k + "_ms"] = util::median(v);
  }
  state.counters["knn_matches"] = util::median(knn_count);
  state.counters["cross_matches"] = util::median(cross_count);
  state.counters["knn_same_frac"] = util::median(knn_same);
  state.counters["cross_same_frac"] = util::median(cross_same);
  state.counters["knn_agree"] = knn_agree / static_cast<double>(pairs);
  state.counters["cross_agree"] = cross_agree / static_cast<double>(pairs);
  state.SetLabel(orb_context().info().name + " vs " + peer_name("BFMatcher(NORM_HAMMING)") + ", " +
                 std::to_string(pairs) + " consecutive pairs of " + source_name() +
                 ", OpenCV's seed-setting descriptors");
}
BENCHMARK(BM_OrbMatch)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace vkslam
