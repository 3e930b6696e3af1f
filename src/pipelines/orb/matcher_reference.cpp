#include "pipelines/orb/matcher_reference.hpp"

#include <bit>
#include <cstdint>
#include <cstring>

#include "pipelines/orb/brief_pattern.hpp"

namespace vkslam::orb {

std::vector<MatchRecord> hamming_knn_reference(const cv::Mat& query, const cv::Mat& train) {
  std::vector<MatchRecord> out(2 * std::size_t(query.rows));
  for (int q = 0; q < query.rows; ++q) {
    std::uint32_t best = UINT32_MAX, second = UINT32_MAX;
    int best_index = -1, second_index = -1;
    for (int j = 0; j < train.rows; ++j) {
      std::uint32_t d = 0;
      for (int w = 0; w < kDescriptorWords; ++w) {
        std::uint32_t a, b;
        std::memcpy(&a, query.ptr(q) + 4 * w, 4);
        std::memcpy(&b, train.ptr(j) + 4 * w, 4);
        d += static_cast<std::uint32_t>(std::popcount(a ^ b));
      }
      if (d < best) {
        second = best;
        second_index = best_index;
        best = d;
        best_index = j;
      } else if (d < second) {
        second = d;
        second_index = j;
      }
    }
    out[2 * q] = {q, best_index, 0, best_index < 0 ? 0.f : float(best)};
    out[2 * q + 1] = {q, second_index, 0, second_index < 0 ? 0.f : float(second)};
  }
  return out;
}

std::vector<MatchRecord> match_filter_reference(const std::vector<MatchRecord>& query_knn,
                                                const std::vector<MatchRecord>& train_knn,
                                                float ratio, bool cross_check) {
  const std::size_t n = query_knn.size() / 2;
  std::vector<MatchRecord> out(n);
  for (std::size_t q = 0; q < n; ++q) {
    const MatchRecord& best = query_knn[2 * q];
    const MatchRecord& second = query_knn[2 * q + 1];
    int train = best.train;
    if (cross_check && train >= 0 && train_knn[2 * std::size_t(train)].train != int(q)) {
      train = -1;
    }
    if (train >= 0 && ratio < 1.0f && second.train >= 0 &&
        !(best.distance < ratio * second.distance)) {
      train = -1;
    }
    out[q] = {int(q), train, 0, train < 0 ? 0.f : best.distance};
  }
  return out;
}

}  // namespace vkslam::orb
