#include "pipelines/dynfilter/dynamic_filter.hpp"

#include <algorithm>
#include <cstring>

#include "util/error.hpp"
#include "vk/buffer.hpp"

namespace vkslam::dynfilter {
namespace {

// 64 along x: lavapipe vectorises 8 lanes along x and runs a workgroup on one thread.
constexpr std::uint32_t kLocalX = 64;
constexpr int kMaxSide = 16384;
constexpr int kMaxKernel = 255;

std::string describe(MapSize size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

void check_size(MapSize size, const char* what) {
  if (size.width <= 0 || size.height <= 0 || size.width > kMaxSide || size.height > kMaxSide) {
    throw Error(std::string("dynamic filter: ") + what + " size " + describe(size) +
                " is out of range (1.." + std::to_string(kMaxSide) + ")");
  }
}

std::size_t pixels(MapSize size) {
  return static_cast<std::size_t>(size.width) * size.height;
}

}  // namespace

void check_config(const DynamicFilterConfig& config) {
  if (config.kernel_w < 0 || config.kernel_h < 0 || config.kernel_w > kMaxKernel ||
      config.kernel_h > kMaxKernel) {
    throw Error("dynamic filter: mean filter " + std::to_string(config.kernel_w) + "x" +
                std::to_string(config.kernel_h) + " is out of range (1.." +
                std::to_string(kMaxKernel) + " a side, or 0 to scale it to the depth map)");
  }
  if (!(config.beta >= 0.0f && config.beta < 1.0f)) {
    throw Error("dynamic filter: threshold beta " + std::to_string(config.beta) +
                " must be in [0, 1)");
  }
  if (!(config.person_threshold >= 0.0f && config.person_threshold < 1.0f)) {
    throw Error("dynamic filter: person threshold " + std::to_string(config.person_threshold) +
                " must be in [0, 1)");
  }
}

int scaled_kernel_side(int depth_width) {
  return std::max(3, 2 * (12 * depth_width / 640) + 1);
}

DynamicFilterConfig resolved(DynamicFilterConfig config, MapSize depth_size) {
  for (int* side : {&config.kernel_w, &config.kernel_h}) {
    if (*side == 0) {
      *side = std::min(kMaxKernel, scaled_kernel_side(depth_size.width));
    }
  }
  return config;
}

vk::KernelDesc mask_resize_desc(MapSize person_size, MapSize depth_size, float person_threshold) {
  vk::KernelDesc d = vk::image_kernel_desc("dynfilter/mask_resize", 2, kLocalX, 1);
  d.spec.set(2, static_cast<std::uint32_t>(person_size.width))
      .set(3, static_cast<std::uint32_t>(person_size.height))
      .set(4, static_cast<std::uint32_t>(depth_size.width))
      .set(5, static_cast<std::uint32_t>(depth_size.height))
      .set(6, person_threshold);
  return d;
}

vk::KernelDesc mean_filter_rows_desc(MapSize depth_size, int kernel_w) {
  vk::KernelDesc d = vk::image_kernel_desc("dynfilter/mean_filter_rows", 2, kLocalX, 1);
  d.spec.set(2, static_cast<std::uint32_t>(depth_size.width))
      .set(3, static_cast<std::uint32_t>(depth_size.height))
      .set(4, kernel_w);
  return d;
}

vk::KernelDesc mean_filter_cols_desc(MapSize depth_size, int kernel_w, int kernel_h) {
  vk::KernelDesc d = vk::image_kernel_desc("dynfilter/mean_filter_cols", 2, kLocalX, 1);
  d.spec.set(2, static_cast<std::uint32_t>(depth_size.width))
      .set(3, static_cast<std::uint32_t>(depth_size.height))
      .set(4, kernel_w)
      .set(5, kernel_h);
  return d;
}

vk::KernelDesc apply_mask_desc(MapSize depth_size, float beta) {
  vk::KernelDesc d = vk::image_kernel_desc("dynfilter/apply_mask", 4, kLocalX, 1);
  d.spec.set(2, static_cast<std::uint32_t>(depth_size.width))
      .set(3, static_cast<std::uint32_t>(depth_size.height))
      .set(4, beta);
  return d;
}

vk::Groups stage_groups(MapSize depth_size) {
  return {vk::groups_for(static_cast<std::uint32_t>(depth_size.width), kLocalX),
          static_cast<std::uint32_t>(depth_size.height), 1};
}

struct DynamicFilter::Impl {
  Impl(vk::Context& context, MapSize person_size, MapSize depth_size,
       const DynamicFilterConfig& config)
      : person(context, "dynfilter/person", pixels(person_size) * 4, vk::Tier::Host),
        depth(context, "dynfilter/depth_m", pixels(depth_size) * 4, vk::Tier::Host),
        mask_i(context, "dynfilter/mask_i", pixels(depth_size) * 4, vk::Tier::Dram),
        row_sums(context, "dynfilter/row_sums", pixels(depth_size) * 4, vk::Tier::Channel),
        mask_f(context, "dynfilter/mask_f", pixels(depth_size) * 4, vk::Tier::Dram),
        filtered(context, "dynfilter/depth_filtered_m", pixels(depth_size) * 4, vk::Tier::Host),
        expanded(context, "dynfilter/expanded_mask", pixels(depth_size) * 4, vk::Tier::Host),
        resize_kernel(context, mask_resize_desc(person_size, depth_size, config.person_threshold)),
        rows_kernel(context, mean_filter_rows_desc(depth_size, config.kernel_w)),
        cols_kernel(context, mean_filter_cols_desc(depth_size, config.kernel_w, config.kernel_h)),
        apply_kernel(context, apply_mask_desc(depth_size, config.beta)),
        graph(context, "dynfilter") {
    const vk::Groups groups = stage_groups(depth_size);
    graph.dispatch("dynfilter/mask_resize", resize_kernel, groups).read(0, person).write(1, mask_i);
    graph.dispatch("dynfilter/mean_filter_rows", rows_kernel, groups)
        .read(0, mask_i)
        .write(1, row_sums);
    graph.dispatch("dynfilter/mean_filter_cols", cols_kernel, groups)
        .read(0, row_sums)
        .write(1, mask_f);
    graph.dispatch("dynfilter/apply_mask", apply_kernel, groups)
        .read(0, mask_f)
        .read(1, depth)
        .write(2, filtered)
        .write(3, expanded);
    graph.record();
  }

  vk::Buffer person, depth, mask_i, row_sums, mask_f, filtered, expanded;
  vk::Kernel resize_kernel, rows_kernel, cols_kernel, apply_kernel;
  vk::Graph graph;
};

DynamicFilter::DynamicFilter(vk::Context& context, MapSize person_size, MapSize depth_size,
                             DynamicFilterConfig config)
    : person_size_(person_size), depth_size_(depth_size) {
  check_size(person_size, "person map");
  check_size(depth_size, "depth map");
  check_config(config);
  config_ = resolved(config, depth_size);
  impl_ = std::make_unique<Impl>(context, person_size, depth_size, config_);
}

DynamicFilter::~DynamicFilter() = default;

const vk::Graph& DynamicFilter::graph() const {
  return impl_->graph;
}

FilteredDepth DynamicFilter::apply(const cv::Mat& person, const cv::Mat& depth_m) {
  if (person.cols != person_size_.width || person.rows != person_size_.height ||
      (person.type() != CV_32FC1 && person.type() != CV_8UC1)) {
    throw Error("dynamic filter: person map must be " + describe(person_size_) +
                " float probabilities or 8-bit mask, got " + std::to_string(person.cols) + "x" +
                std::to_string(person.rows) + " of type " + std::to_string(person.type()));
  }
  if (depth_m.cols != depth_size_.width || depth_m.rows != depth_size_.height ||
      depth_m.type() != CV_32FC1) {
    throw Error("dynamic filter: depth must be " + describe(depth_size_) + " float metres, got " +
                std::to_string(depth_m.cols) + "x" + std::to_string(depth_m.rows) + " of type " +
                std::to_string(depth_m.type()));
  }
  cv::Mat probability;
  if (person.type() == CV_8UC1) {
    cv::Mat(person > 0).convertTo(probability, CV_32F, 1.0 / 255.0);
  } else {
    probability = person.isContinuous() ? person : person.clone();
  }
  const cv::Mat depth = depth_m.isContinuous() ? depth_m : depth_m.clone();
  impl_->person.upload(probability.ptr<float>(), pixels(person_size_) * 4);
  impl_->depth.upload(depth.ptr<float>(), pixels(depth_size_) * 4);
  impl_->graph.run();

  FilteredDepth out;
  out.depth_m.create(depth_size_.height, depth_size_.width, CV_32FC1);
  impl_->filtered.download(out.depth_m.ptr<float>(), pixels(depth_size_) * 4);
  const auto expanded = impl_->expanded.download_as<std::uint32_t>(pixels(depth_size_));
  out.expanded_mask.create(depth_size_.height, depth_size_.width, CV_8UC1);
  for (std::size_t i = 0; i < expanded.size(); ++i) {
    out.expanded_mask.data[i] = static_cast<std::uint8_t>(expanded[i]);
  }
  return out;
}

}  // namespace vkslam::dynfilter
