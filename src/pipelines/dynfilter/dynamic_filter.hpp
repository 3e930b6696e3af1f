#pragma once
// Dynamic-object filtering of a depth map (the dynamic-filtering seed's section 3.2-3.3, eq. 4-6)
// as four graph stages that run after the segmentation network:
//
//   mask_resize       person probability (network size, Host) -> maskI (depth size, Dram)
//   mean_filter_rows  maskI -> row sums (Channel)
//   mean_filter_cols  row sums -> maskf, eq. 4's kw x kh mean (Dram)
//   apply_mask        maskf, depth -> maskg = maskf > beta (eq. 5), inverted, times the depth
//                     (eq. 6): filtered depth (Host) and the expanded mask (Host)
//
// Expanding the mask by the mean filter also removes the person's outline, where features and
// mixed depths form between the person and the background.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::dynfilter {

struct DynamicFilterConfig {
  // kw and kh: the mean filter's width and height, pixels; 0 scales the side to the depth map (see
  // scaled_kernel_side).
  int kernel_w = 0;
  int kernel_h = 0;
  // beta_th of eq. 5: a pixel is removed where the window's share of target pixels exceeds it. At
  // 0.1 a straight outline grows by about 0.4 kw.
  float beta = 0.1f;
  // A network's person probability above this marks maskI (a 0/1 mask passes unchanged).
  float person_threshold = 0.5f;
};

struct MapSize {
  int width = 0;
  int height = 0;
  bool operator==(const MapSize&) const = default;
};

// Throws vkslam::Error naming the bad setting.
void check_config(const DynamicFilterConfig& config);

// The seed uses a 25 x 25 window on 640-pixel-wide masks and says kw and kh should follow the
// mask's resolution: the odd side whose half is 12 px per 640 px of `depth_width` (25 at 640, 13 at
// 320), at least 3.
int scaled_kernel_side(int depth_width);
// `config` with each side of 0 replaced by scaled_kernel_side(depth_size.width).
DynamicFilterConfig resolved(DynamicFilterConfig config, MapSize depth_size);

// The stages' kernels (bindings in the order the shaders declare them) and their dispatch size:
// every stage runs one invocation per depth pixel.
vk::KernelDesc mask_resize_desc(MapSize person_size, MapSize depth_size, float person_threshold);
vk::KernelDesc mean_filter_rows_desc(MapSize depth_size, int kernel_w);
vk::KernelDesc mean_filter_cols_desc(MapSize depth_size, int kernel_w, int kernel_h);
vk::KernelDesc apply_mask_desc(MapSize depth_size, float beta);
vk::Groups stage_groups(MapSize depth_size);

struct FilteredDepth {
  cv::Mat depth_m;        // CV_32FC1 at the depth size, 0 where removed or where there was none
  cv::Mat expanded_mask;  // CV_8UC1 at the depth size, 255 where removed (maskg)
};

class DynamicFilter {
 public:
  // `person_size`: the size of the probability map the network gives (or of the 0/1 masks).
  DynamicFilter(vk::Context& context, MapSize person_size, MapSize depth_size,
                DynamicFilterConfig config = {});
  ~DynamicFilter();
  DynamicFilter(const DynamicFilter&) = delete;
  DynamicFilter& operator=(const DynamicFilter&) = delete;

  // `person`: CV_32FC1 probabilities in [0, 1], or CV_8UC1 with nonzero = person, at the person
  // size; `depth_m`: CV_32FC1 at the depth size. Throws vkslam::Error on a wrong size or type.
  FilteredDepth apply(const cv::Mat& person, const cv::Mat& depth_m);

  const DynamicFilterConfig& config() const { return config_; }  // resolved (see above)
  MapSize person_size() const { return person_size_; }
  MapSize depth_size() const { return depth_size_; }
  const vk::Graph& graph() const;

 private:
  struct Impl;
  DynamicFilterConfig config_;
  MapSize person_size_;
  MapSize depth_size_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkslam::dynfilter
