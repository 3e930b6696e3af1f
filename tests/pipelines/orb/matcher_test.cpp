// The ORB matcher: hamming_knn and match_filter against their CPU references on fresh random
// descriptors with the outputs poisoned first, and OrbMatcher against cv::BFMatcher(NORM_HAMMING)
// (knnMatch k = 2, the ratio test over it, and crossCheck) on the same descriptors.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include <opencv2/features2d.hpp>

#include "pipelines/orb/brief_pattern.hpp"
#include "pipelines/orb/matcher.hpp"
#include "pipelines/orb/matcher_reference.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "vk/graph.hpp"

namespace vkslam {
namespace {

using orb::MatchParams;
using orb::MatchRecord;

constexpr std::uint32_t kPoison = 0xA5A5A5A5u;

// Descriptors like real ones: a few "scenes" of random bits, each row one of them with a
// fraction of its bits flipped, and exact duplicates, so there are near neighbours and ties.
cv::Mat random_descriptors(std::mt19937& rng, int rows, const cv::Mat& base = cv::Mat()) {
  cv::Mat d(rows, orb::kDescriptorBytes, CV_8UC1);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int r = 0; r < rows; ++r) {
    const bool from_base = !base.empty() && u(rng) < 0.7;
    const int b = from_base ? static_cast<int>(u(rng) * base.rows) : 0;
    const double flip = 0.02 + 0.3 * u(rng);
    for (int c = 0; c < orb::kDescriptorBytes; ++c) {
      std::uint8_t v =
          from_base ? base.at<std::uint8_t>(b, c) : static_cast<std::uint8_t>(byte(rng));
      for (int bit = 0; bit < 8; ++bit) {
        if (from_base && u(rng) < flip) {
          v ^= static_cast<std::uint8_t>(1u << bit);
        }
      }
      d.at<std::uint8_t>(r, c) = v;
    }
    if (r > 0 && u(rng) < 0.05) {
      d.row(r - 1).copyTo(d.row(r));  // a duplicate: equal distances
    }
  }
  return d;
}

bool same_record(const MatchRecord& a, const MatchRecord& b) {
  return a.query == b.query && a.train == b.train && a.image == b.image &&
         (a.train < 0 || a.distance == b.distance);
}

TEST(OrbMatcher, KernelsMatchReferences) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  vk::Context& context = test::context();
  for (const auto& [nq, nt] :
       {std::pair{1, 1}, std::pair{77, 1}, std::pair{130, 257}, std::pair{600, 64}}) {
    const std::uint32_t capacity = 640;
    const cv::Mat train = random_descriptors(rng, nt);
    const cv::Mat query = random_descriptors(rng, nq, train);
    const float ratio = std::uniform_real_distribution<float>(0.6f, 1.0f)(rng);
    vk::Kernel knn(context, orb::hamming_knn_desc(false));
    vk::Kernel knn_reverse(context, orb::hamming_knn_desc(true));
    vk::Kernel filter(context, orb::match_filter_desc());
    vk::Buffer qb(context, "query", 32 * capacity, vk::Tier::Host);
    vk::Buffer tb(context, "train", 32 * capacity, vk::Tier::Host);
    vk::Buffer params(context, "params", sizeof(MatchParams), vk::Tier::Host);
    vk::Buffer qk(context, "query knn", 32 * capacity, vk::Tier::Dram);
    vk::Buffer tk(context, "train knn", 32 * capacity, vk::Tier::Dram);
    vk::Buffer out(context, "matches", 16 * capacity, vk::Tier::Host);
    qb.upload(query.data, query.total());
    tb.upload(train.data, train.total());
    const MatchParams p{static_cast<std::uint32_t>(nq), static_cast<std::uint32_t>(nt), ratio, 1};
    params.upload(&p, sizeof(p));
    for (vk::Buffer* b : {&qk, &tk, &out}) {
      b->fill(kPoison);
    }
    vk::Graph graph(context, "matcher test");
    graph.dispatch("knn", knn, orb::hamming_knn_groups(capacity))
        .read(0, qb)
        .read(1, tb)
        .read(2, params)
        .write(3, qk);
    graph.dispatch("knn reverse", knn_reverse, orb::hamming_knn_groups(capacity))
        .read(0, tb)
        .read(1, qb)
        .read(2, params)
        .write(3, tk);
    graph.dispatch("filter", filter, orb::match_filter_groups(capacity))
        .read(0, qk)
        .read(1, tk)
        .read(2, params)
        .write(3, out);
    graph.run();

    const auto q_expected = orb::hamming_knn_reference(query, train);
    const auto t_expected = orb::hamming_knn_reference(train, query);
    const auto q_gpu = qk.download_as<MatchRecord>(2 * nq);
    const auto t_gpu = tk.download_as<MatchRecord>(2 * nt);
    for (int i = 0; i < 2 * nq; ++i) {
      ASSERT_TRUE(same_record(q_gpu[i], q_expected[i])) << "query knn " << i;
    }
    for (int i = 0; i < 2 * nt; ++i) {
      ASSERT_TRUE(same_record(t_gpu[i], t_expected[i])) << "train knn " << i;
    }
    const auto m_expected = orb::match_filter_reference(q_expected, t_expected, ratio, true);
    const auto m_gpu = out.download_as<MatchRecord>(nq);
    for (int i = 0; i < nq; ++i) {
      ASSERT_TRUE(same_record(m_gpu[i], m_expected[i])) << "match " << i;
    }
    // Nothing past the counts is written.
    const auto rest = out.download_as<std::uint32_t>(4 * (capacity - nq), 16 * nq);
    for (std::uint32_t w : rest) {
      ASSERT_EQ(w, kPoison);
    }
  }
}

// Ties aside (equal distances may order differently in OpenCV's SIMD paths), the same neighbour
// distances and, where the distances are unique, the same indices.
void expect_same_knn(const std::vector<std::vector<cv::DMatch>>& gpu,
                     const std::vector<std::vector<cv::DMatch>>& cv, int& ties) {
  ASSERT_EQ(gpu.size(), cv.size());
  for (std::size_t q = 0; q < gpu.size(); ++q) {
    ASSERT_EQ(gpu[q].size(), cv[q].size()) << q;
    for (std::size_t k = 0; k < gpu[q].size(); ++k) {
      EXPECT_EQ(gpu[q][k].queryIdx, cv[q][k].queryIdx);
      EXPECT_EQ(gpu[q][k].imgIdx, cv[q][k].imgIdx);
      EXPECT_EQ(gpu[q][k].distance, cv[q][k].distance) << q << " " << k;
      if (gpu[q][k].trainIdx != cv[q][k].trainIdx) {
        ++ties;
      }
    }
  }
}

TEST(OrbMatcher, MatchesBFMatcher) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  orb::OrbMatcher matcher(test::context(), 256);  // grows below
  for (const auto& [nq, nt] :
       {std::pair{500, 700}, std::pair{3989, 3500}, std::pair{1, 2}, std::pair{40, 1}}) {
    const cv::Mat train = random_descriptors(rng, nt);
    const cv::Mat query = random_descriptors(rng, nq, train);
    cv::BFMatcher bf(cv::NORM_HAMMING, false);
    std::vector<std::vector<cv::DMatch>> cv_knn;
    bf.knnMatch(query, train, cv_knn, 2);
    const auto gpu_knn = matcher.knn_match(query, train);
    int ties = 0;
    expect_same_knn(gpu_knn, cv_knn, ties);

    // The ratio test over knnMatch, as applications write it.
    const float ratio = 0.8f;
    std::vector<cv::DMatch> cv_ratio;
    for (const auto& m : cv_knn) {
      if (m.size() == 1 || (m.size() == 2 && m[0].distance < ratio * m[1].distance)) {
        cv_ratio.push_back(m[0]);
      }
    }
    const auto gpu_ratio = matcher.match(query, train, ratio, false);
    ASSERT_EQ(gpu_ratio.size(), cv_ratio.size());
    for (std::size_t i = 0; i < cv_ratio.size(); ++i) {
      EXPECT_EQ(gpu_ratio[i].queryIdx, cv_ratio[i].queryIdx);
      EXPECT_EQ(gpu_ratio[i].distance, cv_ratio[i].distance);
      ties += gpu_ratio[i].trainIdx != cv_ratio[i].trainIdx;
    }

    cv::BFMatcher cross(cv::NORM_HAMMING, true);
    std::vector<cv::DMatch> cv_cross;
    cross.match(query, train, cv_cross);
    const auto gpu_cross = matcher.match(query, train, 1.0f, true);
    ASSERT_EQ(gpu_cross.size(), cv_cross.size());
    for (std::size_t i = 0; i < cv_cross.size(); ++i) {
      EXPECT_EQ(gpu_cross[i].queryIdx, cv_cross[i].queryIdx);
      EXPECT_EQ(gpu_cross[i].distance, cv_cross[i].distance);
      ties += gpu_cross[i].trainIdx != cv_cross[i].trainIdx;
    }
    EXPECT_EQ(ties, 0) << nq << " x " << nt;
    for (const vk::NodeTiming& t : matcher.last_graph()->timings()) {
      std::printf("  %d x %d: %s %.2f ms\n", nq, nt, t.name.c_str(), t.last_ms);
    }
  }
  EXPECT_GE(matcher.capacity(), 3989u);
  ASSERT_NE(matcher.last_graph(), nullptr);
  EXPECT_EQ(matcher.last_graph()->nodes().size(), 3u);
}

// The barriers the cross-check graph must hold: the filter after both k-NN nodes.
TEST(OrbMatcher, GraphOrdersTheFilterAfterTheKnn) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  orb::OrbMatcher matcher(test::context(), 64);
  const cv::Mat d = random_descriptors(rng, 10);
  matcher.match(d, d, 1.0f, true);
  const vk::Graph& graph = *matcher.last_graph();
  ASSERT_EQ(graph.nodes().size(), 3u);
  const auto has = [&](std::size_t node, const std::string& buffer) {
    for (const vk::PlannedBarrier& b : graph.barriers()) {
      if (b.before_node == node && b.buffer == buffer && b.hazard == vk::Hazard::ReadAfterWrite &&
          !b.across_replays) {
        return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(has(2, "orb query knn"));
  EXPECT_TRUE(has(2, "orb train knn"));
}

TEST(OrbMatcher, RejectsBadInput) {
  orb::OrbMatcher matcher(test::context(), 16);
  const cv::Mat good(4, 32, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(matcher.match(cv::Mat(4, 16, CV_8UC1), good), Error);
  EXPECT_THROW(matcher.match(good, cv::Mat(4, 32, CV_32F)), Error);
  EXPECT_THROW(matcher.match(good, good, 0.0f), Error);
  EXPECT_TRUE(matcher.match(cv::Mat(), good).empty());
  EXPECT_EQ(matcher.knn_match(good, cv::Mat()).size(), 4u);
}

}  // namespace
}  // namespace vkslam
