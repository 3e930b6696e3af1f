#include "vkslam/dynamic_filter.hpp"

#include <cmath>

#include "api/access.hpp"
#include "pipelines/dynfilter/dynamic_filter.hpp"

namespace vkslam {
namespace {

constexpr const char* kInternal = "dynamic filter: ";
constexpr const char* kFront = "DynamicFilter: ";

dynfilter::DynamicFilterConfig runtime_config(const DynamicFilterParams& p) {
  dynfilter::DynamicFilterConfig c;
  c.kernel_w = p.kernel_width;
  c.kernel_h = p.kernel_height;
  c.beta = p.beta;
  c.person_threshold = p.person_threshold;
  return c;
}

std::string size_text(std::uint32_t w, std::uint32_t h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

DynamicFilter::DynamicFilter(Context& context, std::uint32_t person_width,
                             std::uint32_t person_height, std::uint32_t depth_width,
                             std::uint32_t depth_height, const DynamicFilterParams& params)
    : params_(params) {
  if (person_width == 0 || person_height == 0) {
    throw Error("DynamicFilter: the person map size " + size_text(person_width, person_height) +
                " is empty");
  }
  if (depth_width == 0 || depth_height == 0) {
    throw Error("DynamicFilter: the depth size " + size_text(depth_width, depth_height) +
                " is empty");
  }
  if (!(params.depth_units_per_metre > 0) || !std::isfinite(params.depth_units_per_metre)) {
    throw Error("DynamicFilter: depth_units_per_metre " +
                std::to_string(params.depth_units_per_metre) + " must be positive");
  }
  impl_ = detail::with_front_name(kInternal, kFront, [&] {
    return std::make_unique<dynfilter::DynamicFilter>(
        detail::ContextAccess::runtime(context),
        dynfilter::MapSize{static_cast<int>(person_width), static_cast<int>(person_height)},
        dynfilter::MapSize{static_cast<int>(depth_width), static_cast<int>(depth_height)},
        runtime_config(params));
  });
}

DynamicFilter::~DynamicFilter() = default;

FilteredDepth DynamicFilter::apply(const cv::Mat& person, const cv::Mat& depth) {
  cv::Mat depth_m;
  if (depth.type() == CV_16UC1) {
    depth.convertTo(depth_m, CV_32F, 1.0 / params_.depth_units_per_metre);
  } else if (depth.type() == CV_32FC1) {
    depth_m = depth;
  } else {
    throw Error("DynamicFilter: depth must be CV_32FC1 metres or CV_16UC1 raw units, got " +
                cv::typeToString(depth.type()));
  }
  if (person.type() != CV_32FC1 && person.type() != CV_8UC1) {
    throw Error(
        "DynamicFilter: the person map must be CV_32FC1 probabilities or a CV_8UC1 mask, "
        "got " +
        cv::typeToString(person.type()));
  }
  dynfilter::FilteredDepth out =
      detail::with_front_name(kInternal, kFront, [&] { return impl_->apply(person, depth_m); });
  return {std::move(out.depth_m), std::move(out.expanded_mask)};
}

double DynamicFilter::last_gpu_ms() const {
  return impl_->graph().last_run_ms();
}

GraphInfo DynamicFilter::graph() const {
  return detail::describe_graph(impl_->graph());
}

}  // namespace vkslam
