// ORB's detection: each kernel against its CPU reference on fresh random images with the
// outputs poisoned first (FAST candidates, Harris responses and the retainBest cuts, the
// orientations), the references against OpenCV's own functions (cv::FAST, cv::fastAtan2), and
// the whole detector against cv::ORB::detect with the same parameters on a rendered frame, a
// photo-like procedural image and the seed's settings at 640x480.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>

#include "orb_images.hpp"
#include "pipelines/orb/detector.hpp"
#include "pipelines/orb/detector_reference.hpp"
#include "pipelines/orb/pyramid_reference.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/graph.hpp"

namespace vkslam {
namespace {

using orb::OrbParams;
using orb::ScoreType;
using test::photo_like;
using test::rendered_frame;

constexpr std::uint32_t kPoison = 0xA5A5A5A5u;

double angle_difference(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

// The references against OpenCV's functions they restate.
TEST(OrbDetector, FastReferenceIsOpenCvsFast) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 6; ++trial) {
    const cv::Mat image = photo_like(rng, 160 + rng() % 200, 120 + rng() % 150);
    const int threshold = 5 + static_cast<int>(rng() % 40);
    const int edge = static_cast<int>(rng() % 32);
    std::vector<cv::KeyPoint> want;
    cv::FAST(image, want, threshold, true);
    cv::KeyPointsFilter::runByImageBorder(want, image.size(), edge);
    const auto got = orb::fast_reference(image, threshold, edge);
    ASSERT_EQ(got.size(), want.size()) << "threshold " << threshold << " edge " << edge;
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].x, static_cast<int>(want[i].pt.x));
      ASSERT_EQ(got[i].y, static_cast<int>(want[i].pt.y));
      ASSERT_EQ(static_cast<float>(got[i].score), want[i].response);
    }
  }
}

TEST(OrbDetector, FastAtan2ReferenceIsOpenCvs) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::uniform_int_distribution<int> moment(-400000, 400000);
  for (int i = 0; i < 200000; ++i) {
    const float y = static_cast<float>(i % 7 == 0 ? 0 : moment(rng));
    const float x = static_cast<float>(i % 11 == 0 ? 0 : moment(rng));
    ASSERT_EQ(orb::fast_atan2_reference(y, x), cv::fastAtan2(y, x)) << y << ", " << x;
  }
}

struct Detected {
  double gpu_ms = 0;  // the graph's last run, summed over its nodes
  std::vector<cv::KeyPoint> keypoints;
  std::vector<std::vector<orb::GpuCandidate>> candidates;
  std::vector<std::uint32_t> stats;
  std::vector<std::uint32_t> candidate_groups;  // the workgroups harris and orient ran, per level
};

Detected run_detector(const OrbParams& params, const cv::Mat& image) {
  orb::OrbDetector detector(
      test::context(), params,
      {static_cast<std::uint32_t>(image.cols), static_cast<std::uint32_t>(image.rows)});
  detector.poison_outputs(kPoison);
  Detected d;
  d.keypoints = detector.detect(image);
  for (int l = 0; l < detector.levels(); ++l) {
    d.candidates.push_back(detector.candidates(l));
  }
  d.stats = detector.stats();
  d.candidate_groups = detector.candidate_groups();
  d.gpu_ms = detector.graph().last_run_ms();
  return d;
}

OrbParams random_params(std::mt19937& rng) {
  OrbParams p;
  p.nfeatures = 50 + static_cast<int>(rng() % 800);
  p.scale_factor = 1.15f + static_cast<float>(rng() % 50) / 100.0f;
  p.nlevels = 2 + static_cast<int>(rng() % 5);
  p.edge_threshold = 8 + static_cast<int>(rng() % 30);
  p.patch_size = 9 + static_cast<int>(rng() % 30);
  p.fast_threshold = 8 + static_cast<int>(rng() % 30);
  p.score = rng() % 3 == 0 ? ScoreType::Fast : ScoreType::Harris;
  return p;
}

// fast_detect: the candidate set of every level (position and score) is the reference's.
TEST(OrbDetector, FastCandidatesMatchTheCpuReference) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 3; ++trial) {
    const OrbParams params = random_params(rng);
    const cv::Mat image = photo_like(rng, 200 + rng() % 250, 160 + rng() % 160);
    const Detected d = run_detector(params, image);
    const auto levels = orb::pyramid_reference_mats(image, params);
    const auto layouts = orb::level_layouts(
        params, {static_cast<std::uint32_t>(image.cols), static_cast<std::uint32_t>(image.rows)});
    for (int l = 0; l < params.nlevels; ++l) {
      const int b = static_cast<int>(layouts[l].border);
      const cv::Mat interior = levels[l](cv::Rect(b, b, static_cast<int>(layouts[l].size.width),
                                                  static_cast<int>(layouts[l].size.height)));
      auto want = orb::fast_reference(interior, params.fast_threshold, params.edge_threshold);
      std::vector<orb::FastCorner> got;
      for (const auto& c : d.candidates[l]) {
        got.push_back({static_cast<int>(c.xy & 0xFFFF), static_cast<int>(c.xy >> 16),
                       static_cast<int>(c.fast) - 1});
      }
      auto order = [](const orb::FastCorner& a, const orb::FastCorner& b) {
        return std::tie(a.y, a.x) < std::tie(b.y, b.x);
      };
      std::sort(got.begin(), got.end(), order);
      std::sort(want.begin(), want.end(), order);
      EXPECT_EQ(d.stats[l * orb::kStatsWordsPerLevel], want.size()) << "level " << l;
      EXPECT_TRUE(got == want) << "level " << l << ": " << got.size() << " vs " << want.size();
      // harris and orient dispatch 64 invocations a workgroup, for the candidates there are, in
      // 1 to 64 workgroups (beyond, they stride).
      const auto groups = std::clamp<std::size_t>((want.size() + 63) / 64, 1, 64);
      EXPECT_EQ(d.candidate_groups.at(l), groups) << "level " << l << ", " << want.size();
      if (params.score != ScoreType::Harris) {
        continue;
      }
      // select_fast's cut (retainBest(2n) on FAST scores) and harris on its survivors.
      std::vector<float> scores;
      scores.reserve(want.size());
      for (const auto& c : want) {
        scores.push_back(static_cast<float>(c.score));
      }
      const float cut = orb::retain_best_cut(scores, 2 * orb::features_per_level(params)[l]);
      std::size_t scored = 0;
      for (const auto& c : d.candidates[l]) {
        const int x = static_cast<int>(c.xy & 0xFFFF), y = static_cast<int>(c.xy >> 16);
        const bool survives = static_cast<float>(static_cast<int>(c.fast) - 1) >= cut;
        ASSERT_EQ(c.harris != 0, survives) << "level " << l << " (" << x << ", " << y << ")";
        if (survives) {
          ++scored;
          ASSERT_EQ(orb::from_orderable_key(c.harris),
                    orb::harris_response_reference(levels[l], b, x, y))
              << "level " << l << " (" << x << ", " << y << ")";
        }
      }
      EXPECT_LE(std::min<std::size_t>(want.size(), 2 * orb::features_per_level(params)[l]), scored);
    }
  }
}

// The whole chain (Harris, both retainBest cuts, orientation, scaling) against the reference:
// the same keypoints in the same order with bit-equal responses; angles to 1e-3 degree (the GPU
// division may differ from IEEE's by ulps).
TEST(OrbDetector, KeypointsMatchTheCpuReference) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 4; ++trial) {
    OrbParams params = random_params(rng);
    params.score = trial % 2 ? ScoreType::Fast : ScoreType::Harris;
    const cv::Mat image = photo_like(rng, 220 + rng() % 300, 180 + rng() % 200);
    const Detected d = run_detector(params, image);
    const auto want = orb::detect_reference(image, params);
    ASSERT_EQ(d.keypoints.size(), want.size()) << "score " << static_cast<int>(params.score);
    double worst_angle = 0;
    for (std::size_t i = 0; i < want.size(); ++i) {
      const cv::KeyPoint& g = d.keypoints[i];
      const cv::KeyPoint& w = want[i];
      ASSERT_EQ(g.octave, w.octave) << i;
      ASSERT_EQ(g.pt.x, w.pt.x) << i;
      ASSERT_EQ(g.pt.y, w.pt.y) << i;
      ASSERT_EQ(g.response, w.response) << i;
      ASSERT_EQ(g.size, w.size) << i;
      worst_angle = std::max(worst_angle, angle_difference(g.angle, w.angle));
    }
    EXPECT_LT(worst_angle, 1e-3);
    // The kept counts: at least min(found, n) per level (ties may add more).
    const auto per_level = orb::features_per_level(params);
    for (int l = 0; l < params.nlevels; ++l) {
      const std::uint32_t found = d.stats[l * orb::kStatsWordsPerLevel];
      const std::uint32_t kept = d.stats[l * orb::kStatsWordsPerLevel + 3];
      EXPECT_GE(kept, std::min<std::uint32_t>(found, per_level[l])) << "level " << l;
    }
  }
}

// One detector, one recorded graph, several images: each run starts from cleared counters.
TEST(OrbDetector, ReplaysOnNewImages) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  OrbParams params;
  params.nfeatures = 700;
  orb::OrbDetector detector(test::context(), params, {400, 300});
  detector.poison_outputs(kPoison);
  for (int run = 0; run < 3; ++run) {
    const cv::Mat image = photo_like(rng, 400, 300);
    const auto got = detector.detect(image);
    const auto want = orb::detect_reference(image, params);
    ASSERT_EQ(got.size(), want.size()) << "run " << run;
    for (std::size_t i = 0; i < want.size(); ++i) {
      ASSERT_EQ(got[i].pt, want[i].pt) << "run " << run << " keypoint " << i;
      ASSERT_EQ(got[i].octave, want[i].octave);
      ASSERT_LT(angle_difference(got[i].angle, want[i].angle), 1e-3);
    }
  }
  EXPECT_EQ(detector.graph().runs(), 3u);
}

struct Agreement {
  std::size_t ours = 0, theirs = 0, matched = 0;
  std::size_t other_response = 0, other_size = 0;  // matched, but a field differs
  double worst_angle = 0;
  double overlap() const { return theirs ? double(matched) / double(theirs) : 1.0; }
};

Agreement compare_with_opencv(const std::vector<cv::KeyPoint>& ours,
                              const std::vector<cv::KeyPoint>& theirs) {
  std::map<std::tuple<int, long, long>, const cv::KeyPoint*> index;
  for (const auto& k : theirs) {
    index[{k.octave, std::lround(k.pt.x * 1000), std::lround(k.pt.y * 1000)}] = &k;
  }
  Agreement a;
  a.ours = ours.size();
  a.theirs = theirs.size();
  for (const auto& k : ours) {
    const auto it = index.find({k.octave, std::lround(k.pt.x * 1000), std::lround(k.pt.y * 1000)});
    if (it != index.end()) {
      ++a.matched;
      a.other_response += k.response != it->second->response;
      a.other_size += k.size != it->second->size;
      a.worst_angle = std::max(a.worst_angle, angle_difference(k.angle, it->second->angle));
    }
  }
  return a;
}

void expect_opencv_agreement(const OrbParams& params, const cv::Mat& image, const char* what) {
  const Detected d = run_detector(params, image);
  auto orb = cv::ORB::create(
      params.nfeatures, params.scale_factor, params.nlevels, params.edge_threshold,
      params.first_level, params.wta_k,
      params.score == ScoreType::Harris ? cv::ORB::HARRIS_SCORE : cv::ORB::FAST_SCORE,
      params.patch_size, params.fast_threshold);
  std::vector<cv::KeyPoint> theirs;
  orb->detect(image, theirs);
  const Agreement gpu = compare_with_opencv(d.keypoints, theirs);
  const Agreement cpu = compare_with_opencv(orb::detect_reference(image, params), theirs);
  std::printf(
      "%s: OpenCV %zu keypoints, GPU %zu (%zu matched, overlap %.4f, worst angle %.6f "
      "deg, graph %.1f ms), CPU reference %zu (overlap %.4f)\n",
      what, gpu.theirs, gpu.ours, gpu.matched, gpu.overlap(), gpu.worst_angle, d.gpu_ms, cpu.ours,
      cpu.overlap());
  EXPECT_EQ(gpu.other_response, 0u) << what << ": responses differ from OpenCV's";
  EXPECT_EQ(gpu.other_size, 0u) << what << ": sizes differ from OpenCV's";
  EXPECT_GE(gpu.overlap(), 0.95) << what;
  EXPECT_GE(double(gpu.matched) / std::max<std::size_t>(gpu.ours, 1), 0.95) << what;
  EXPECT_LT(gpu.worst_angle, 0.05) << what;
}

TEST(OrbDetector, MatchesOpenCvOnARenderedFrame) {
  expect_opencv_agreement(OrbParams{}, rendered_frame(4, 12), "rendered frame, defaults");
}

TEST(OrbDetector, MatchesOpenCvOnAPhotoLikeImage) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  expect_opencv_agreement(OrbParams{}, photo_like(rng, 640, 480), "photo-like, defaults");
  OrbParams fast;
  fast.score = ScoreType::Fast;
  fast.nfeatures = 1000;
  expect_opencv_agreement(fast, photo_like(rng, 512, 384), "photo-like, FAST score");
  OrbParams upsampled;  // levels before first_level are the input enlarged
  upsampled.first_level = 2;
  upsampled.nlevels = 6;
  upsampled.nfeatures = 800;
  expect_opencv_agreement(upsampled, photo_like(rng, 320, 240), "photo-like, first level 2");
}

// With the default Harris score and enough corners, OpenCV keeps exactly features_per_level a
// level (no float ties): the per-octave counts of cv::ORB's output check the geometric series.
TEST(OrbDetector, FeaturesPerLevelAreOpenCvs) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  const cv::Mat image = photo_like(rng, 640, 480);
  auto orb = cv::ORB::create();
  std::vector<cv::KeyPoint> theirs;
  orb->detect(image, theirs);
  std::vector<int> counts(8, 0);
  for (const auto& k : theirs) {
    ++counts.at(k.octave);
  }
  EXPECT_EQ(counts, orb::features_per_level(OrbParams{}));
}

// The graph keeps the seed's streaming structure visible: the retainBest cut's histograms in
// shared memory (Bram; FAST's sliding window lives in registers, three rows of scores), the
// candidate lists as Channel-tier streams, the keypoints back over the Host tier, and a barrier
// from each level's FAST node to its cut.
TEST(OrbDetector, GraphDeclaresTiersAndBarriers) {
  orb::OrbDetector detector(test::context(), OrbParams{}, {320, 240});
  std::mt19937 rng(1);
  detector.detect(photo_like(rng, 320, 240));
  const vk::TierTraffic traffic = detector.graph().traffic();
  EXPECT_GT(traffic[vk::Tier::Bram], 0u);
  for (const vk::Node& node : detector.graph().nodes()) {
    if (node.name().rfind("orb/select_", 0) == 0) {
      EXPECT_GT(node.bram_bytes(), 0u) << node.name();
    }
  }
  EXPECT_GT(traffic[vk::Tier::Channel], 0u);
  EXPECT_GT(traffic[vk::Tier::Host], 0u);
  const auto& nodes = detector.graph().nodes();
  std::size_t select0 = nodes.size();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].name() == "orb/select_fast 0") {
      select0 = i;
    }
  }
  ASSERT_LT(select0, nodes.size());
  bool found = false;
  for (const auto& b : detector.graph().barriers()) {
    found |= b.before_node == select0 && b.buffer == "orb candidates 0" &&
             b.hazard == vk::Hazard::ReadAfterWrite && !b.across_replays;
  }
  EXPECT_TRUE(found);
}

// The seed's settings (HiLo ORB on PYNQ): 3989 features, scale 1.2, 8 levels, edge threshold 15,
// patch 31, FAST threshold 20, FAST score, at 640x480; and the same with the Harris score.
TEST(OrbDetector, MatchesOpenCvWithTheSeedSettings) {
  OrbParams seed;
  seed.nfeatures = 3989;
  seed.edge_threshold = 15;
  seed.score = ScoreType::Fast;
  std::mt19937 rng(vkslam::test::fresh_seed());
  expect_opencv_agreement(seed, rendered_frame(9, 30), "seed settings, rendered frame");
  expect_opencv_agreement(seed, photo_like(rng, 640, 480), "seed settings, photo-like");
  seed.score = ScoreType::Harris;
  expect_opencv_agreement(seed, photo_like(rng, 640, 480), "seed settings + Harris, photo-like");
}

TEST(OrbDetector, RejectsBadInput) {
  orb::OrbDetector detector(test::context(), OrbParams{}, {320, 240});
  EXPECT_THROW(detector.detect(cv::Mat(240, 321, CV_8UC1, cv::Scalar(0))), Error);
  OrbParams bad;
  bad.fast_threshold = -1;
  EXPECT_THROW(orb::OrbDetector(test::context(), bad, {320, 240}), Error);
  // A flat image has no corners: nothing is detected and nothing overflows.
  EXPECT_TRUE(detector.detect(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128))).empty());
}

}  // namespace
}  // namespace vkslam
