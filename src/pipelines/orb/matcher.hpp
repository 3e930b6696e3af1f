#pragma once
// GPU matching of 256-bit ORB descriptors, as cv::BFMatcher(NORM_HAMMING): brute-force Hamming
// k-NN (k = 2), then Lowe's ratio test and cross-check, one shader each in shaders/orb/:
//
//   hamming_knn          query, train descriptors, params (Host) -> query k-NN (Dram)
//   hamming_knn_reverse  the same with the sets swapped -> train k-NN (Dram)   (cross-check only)
//   match_filter         query k-NN, train k-NN, params -> one match per query (Host)
//
// Records are cv::DMatch-compatible (queryIdx, trainIdx, imgIdx, distance: 16 bytes). Ties go to
// the lower index, as OpenCV's batchDistance. Cross-check is mutual best (OpenCV 4.6): query q's
// nearest train descriptor j is kept only when j's nearest query is q. The ratio test keeps a
// match when distance < ratio * the query's second-nearest distance (or when there is no second);
// ratio >= 1 turns it off. Counts, the ratio and the cross-check flag are per call, in a Host-tier
// params buffer, so each graph is recorded once per capacity.
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "vk/buffer.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::orb {

struct MatchRecord {
  std::int32_t query;
  std::int32_t train;  // -1: none
  std::int32_t image;
  float distance;
};
static_assert(sizeof(MatchRecord) == sizeof(cv::DMatch));

struct MatchParams {
  std::uint32_t query_count;
  std::uint32_t train_count;
  float ratio;
  std::uint32_t cross_check;
};
static_assert(sizeof(MatchParams) == 16);

// hamming_knn: bindings 0 queries uint32[8 n], 1 train uint32[8 m], 2 params, 3 matches
// MatchRecord[2 n], write (the two nearest per query; with reverse, the roles of the sets and
// counts swap). Dispatch over the capacity of the query side.
vk::KernelDesc hamming_knn_desc(bool reverse);
vk::Groups hamming_knn_groups(std::uint32_t queries);
std::uint32_t hamming_knn_bram_bytes();
// match_filter: bindings 0 query k-NN, 1 train k-NN, 2 params, 3 matches MatchRecord[n], write.
vk::KernelDesc match_filter_desc();
vk::Groups match_filter_groups(std::uint32_t queries);

class OrbMatcher {
 public:
  // Room for `capacity` descriptors a side; grows (re-recording its graphs) when a call needs more.
  explicit OrbMatcher(vk::Context& context, std::uint32_t capacity = 4096);
  ~OrbMatcher();

  // N x 32 CV_8U descriptors each. One match per query that passes, in query order.
  std::vector<cv::DMatch> match(const cv::Mat& query, const cv::Mat& train, float ratio = 1.0f,
                                bool cross_check = false);
  // The two nearest train descriptors per query (fewer when train has fewer), as knnMatch(k = 2).
  std::vector<std::vector<cv::DMatch>> knn_match(const cv::Mat& query, const cv::Mat& train);

  std::uint32_t capacity() const { return capacity_; }
  // The graph of the last call (null before the first).
  const vk::Graph* last_graph() const { return last_; }

 private:
  struct Resources;
  void ensure(std::uint32_t count);
  void run(const cv::Mat& query, const cv::Mat& train, float ratio, bool cross_check);

  vk::Context* context_;
  std::uint32_t capacity_ = 0;
  std::unique_ptr<Resources> res_;
  const vk::Graph* last_ = nullptr;
};

}  // namespace vkslam::orb
