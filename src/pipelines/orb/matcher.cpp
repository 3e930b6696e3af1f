#include "pipelines/orb/matcher.hpp"

#include <algorithm>
#include <string>

#include "pipelines/orb/brief_pattern.hpp"
#include "util/error.hpp"

namespace vkslam::orb {
namespace {

constexpr std::uint32_t kKnnLocal = 64;  // == TILE in hamming_knn.comp
constexpr std::uint32_t kFilterLocal = 64;
constexpr std::uint32_t kMaxCapacity = 1u << 20;

void check_descriptors(const cv::Mat& d, const char* what) {
  if (d.empty()) {
    return;
  }
  if (d.type() != CV_8UC1 || d.cols != kDescriptorBytes) {
    throw Error(std::string("ORB matcher: the ") + what +
                " descriptors must be N x 32 CV_8U (got " + std::to_string(d.rows) + " x " +
                std::to_string(d.cols) + ", type " + std::to_string(d.type()) + ")");
  }
}

}  // namespace

vk::KernelDesc hamming_knn_desc(bool reverse) {
  vk::KernelDesc desc;
  desc.shader = "orb/hamming_knn";
  desc.storage_buffers = 4;
  desc.workgroup_invocations = kKnnLocal;
  desc.bram_bytes = hamming_knn_bram_bytes();
  desc.spec.set(0, kKnnLocal).set(1, reverse ? 1u : 0u);
  return desc;
}

vk::Groups hamming_knn_groups(std::uint32_t queries) {
  return {vk::groups_for(queries, kKnnLocal), 1, 1};
}

std::uint32_t hamming_knn_bram_bytes() {
  return kKnnLocal * kDescriptorBytes;
}

vk::KernelDesc match_filter_desc() {
  vk::KernelDesc desc;
  desc.shader = "orb/match_filter";
  desc.storage_buffers = 4;
  desc.workgroup_invocations = kFilterLocal;
  desc.spec.set(0, kFilterLocal);
  return desc;
}

vk::Groups match_filter_groups(std::uint32_t queries) {
  return {vk::groups_for(queries, kFilterLocal), 1, 1};
}

struct OrbMatcher::Resources {
  Resources(vk::Context& context, std::uint32_t capacity)
      : knn(context, hamming_knn_desc(false)),
        knn_reverse(context, hamming_knn_desc(true)),
        filter(context, match_filter_desc()),
        query(context, "orb match query", std::size_t{kDescriptorBytes} * capacity, vk::Tier::Host),
        train(context, "orb match train", std::size_t{kDescriptorBytes} * capacity, vk::Tier::Host),
        params(context, "orb match params", sizeof(MatchParams), vk::Tier::Host),
        query_knn(context, "orb query knn", 2 * sizeof(MatchRecord) * capacity, vk::Tier::Dram),
        train_knn(context, "orb train knn", 2 * sizeof(MatchRecord) * capacity, vk::Tier::Dram),
        matches(context, "orb matches", sizeof(MatchRecord) * capacity, vk::Tier::Host),
        plain(context, "orb match"),
        cross(context, "orb match cross-check") {
    for (vk::Buffer* b : {&query, &train, &params, &query_knn, &train_knn, &matches}) {
      b->fill(0);
    }
    const vk::Groups groups = hamming_knn_groups(capacity);
    const std::uint64_t tile_bytes = std::uint64_t{kDescriptorBytes} * capacity;
    // Every graph: the forward k-NN and the filter; cross adds the reverse k-NN between them.
    for (vk::Graph* g : {&plain, &cross}) {
      g->dispatch("orb/hamming_knn", knn, groups)
          .read(0, query)
          .read(1, train)
          .read(2, params)
          .write(3, query_knn)
          .bram(tile_bytes * vk::groups_for(capacity, kKnnLocal));
      if (g == &cross) {
        g->dispatch("orb/hamming_knn_reverse", knn_reverse, groups)
            .read(0, train)
            .read(1, query)
            .read(2, params)
            .write(3, train_knn)
            .bram(tile_bytes * vk::groups_for(capacity, kKnnLocal));
      }
      g->dispatch("orb/match_filter", filter, match_filter_groups(capacity))
          .read(0, query_knn)
          .read(1, train_knn)
          .read(2, params)
          .write(3, matches);
      g->record();
    }
  }
  vk::Kernel knn;
  vk::Kernel knn_reverse;
  vk::Kernel filter;
  vk::Buffer query;
  vk::Buffer train;
  vk::Buffer params;
  vk::Buffer query_knn;
  vk::Buffer train_knn;
  vk::Buffer matches;
  vk::Graph plain;
  vk::Graph cross;
};

OrbMatcher::OrbMatcher(vk::Context& context, std::uint32_t capacity) : context_(&context) {
  ensure(std::max<std::uint32_t>(capacity, 1));
}

OrbMatcher::~OrbMatcher() = default;

void OrbMatcher::ensure(std::uint32_t count) {
  if (count > kMaxCapacity) {
    throw Error("ORB matcher: " + std::to_string(count) + " descriptors; at most " +
                std::to_string(kMaxCapacity) + " are supported");
  }
  if (res_ && count <= capacity_) {
    return;
  }
  const std::uint32_t capacity = std::max(count, capacity_ * 2);
  last_ = nullptr;
  res_.reset();
  res_ = std::make_unique<Resources>(*context_, capacity);
  capacity_ = capacity;
}

void OrbMatcher::run(const cv::Mat& query, const cv::Mat& train, float ratio, bool cross_check) {
  ensure(static_cast<std::uint32_t>(std::max(query.rows, train.rows)));
  const cv::Mat q = query.isContinuous() ? query : query.clone();
  const cv::Mat t = train.isContinuous() ? train : train.clone();
  res_->query.upload(q.data, q.total());
  res_->train.upload(t.data, t.total());
  const MatchParams params{static_cast<std::uint32_t>(q.rows), static_cast<std::uint32_t>(t.rows),
                           ratio, cross_check ? 1u : 0u};
  res_->params.upload(&params, sizeof(params));
  vk::Graph& graph = cross_check ? res_->cross : res_->plain;
  graph.run();
  last_ = &graph;
}

std::vector<cv::DMatch> OrbMatcher::match(const cv::Mat& query, const cv::Mat& train, float ratio,
                                          bool cross_check) {
  check_descriptors(query, "query");
  check_descriptors(train, "train");
  if (!(ratio > 0)) {
    throw Error("ORB matcher: the ratio must be positive");
  }
  if (query.rows == 0 || train.rows == 0) {
    return {};
  }
  run(query, train, ratio, cross_check);
  const auto records = res_->matches.download_as<MatchRecord>(query.rows);
  std::vector<cv::DMatch> out;
  for (const MatchRecord& r : records) {
    if (r.train >= 0) {
      out.emplace_back(r.query, r.train, r.image, r.distance);
    }
  }
  return out;
}

std::vector<std::vector<cv::DMatch>> OrbMatcher::knn_match(const cv::Mat& query,
                                                           const cv::Mat& train) {
  check_descriptors(query, "query");
  check_descriptors(train, "train");
  std::vector<std::vector<cv::DMatch>> out(query.rows);
  if (query.rows == 0 || train.rows == 0) {
    return out;
  }
  run(query, train, 1.0f, false);
  const auto records = res_->query_knn.download_as<MatchRecord>(2 * std::size_t(query.rows));
  for (int i = 0; i < query.rows; ++i) {
    for (int k = 0; k < 2; ++k) {
      const MatchRecord& r = records[2 * i + k];
      if (r.train >= 0) {
        out[i].emplace_back(r.query, r.train, r.image, r.distance);
      }
    }
  }
  return out;
}

}  // namespace vkslam::orb
