#pragma once
// CPU references of the matcher kernels (shaders/orb/hamming_knn.comp, match_filter.comp).
#include <vector>

#include <opencv2/core.hpp>

#include "pipelines/orb/matcher.hpp"

namespace vkslam::orb {

// Two records per query: the nearest and second-nearest train rows (trainIdx -1 when absent).
std::vector<MatchRecord> hamming_knn_reference(const cv::Mat& query, const cv::Mat& train);
// One record per query (trainIdx -1 when rejected), from both k-NN lists.
std::vector<MatchRecord> match_filter_reference(const std::vector<MatchRecord>& query_knn,
                                                const std::vector<MatchRecord>& train_knn,
                                                float ratio, bool cross_check);

}  // namespace vkslam::orb
