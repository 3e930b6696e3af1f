#pragma once
// vkslam::DynamicFilter: removes people (or any target the mask marks) from a depth map, the
// dynamic-filtering seed's section 3.2-3.3 on Vulkan compute graphs:
//   maskI = person map resampled to the depth size (bilinear, half-pixel centres, clamped edges)
//           above person_threshold (1 = person)
//   maskf = the mean of maskI over each pixel's kernel_width x kernel_height window, clipped to
//           the image (eq. 4; the window starts kernel/2 pixels before the pixel)
//   maskg = maskf > beta (eq. 5): the expanded mask, which also covers the person's outline
//   depth out = depth where not maskg, else 0 (eq. 6)
//
// Units: depth in metres (CV_32F), or raw units (CV_16U) with depth_units_per_metre; the output
// depth is always metres. Pixels without depth are 0 in and out.
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>

#include "vkslam/context.hpp"
#include "vkslam/error.hpp"
#include "vkslam/graph.hpp"

namespace vkslam {

namespace dynfilter {
class DynamicFilter;
}

struct DynamicFilterParams {
  // eq. 4's mean filter, pixels, 1..255; 0 scales the side to the depth width, as the seed says
  // kw and kh should follow the resolution: its 25 x 25 at 640 px wide, 13 at 320.
  int kernel_width = 0;
  int kernel_height = 0;
  // beta of eq. 5, in [0, 1): removed where the window's share of person pixels exceeds it. At
  // 0.1 a straight outline grows by about 0.4 kernel_width.
  float beta = 0.1f;
  // A probability above this is a person pixel, in [0, 1); an 8-bit mask's nonzero pixels are
  // person pixels whatever it is.
  float person_threshold = 0.5f;
  // Raw units per metre of CV_16U depth: 1000 (millimetres), 5000 (TUM RGB-D). Unused for CV_32F.
  double depth_units_per_metre = 1000;
};

struct FilteredDepth {
  cv::Mat depth_m;        // CV_32FC1 at the depth size, metres; 0 where removed or without data
  cv::Mat expanded_mask;  // CV_8UC1 at the depth size, 255 where removed (maskg)
};

class DynamicFilter {
 public:
  // Person maps of person_width x person_height (a network's probability map, or a mask), depth
  // maps of depth_width x depth_height, on `context` (which must outlive this object). Throws
  // vkslam::Error naming the bad parameter or an empty size.
  DynamicFilter(Context& context, std::uint32_t person_width, std::uint32_t person_height,
                std::uint32_t depth_width, std::uint32_t depth_height,
                const DynamicFilterParams& params = {});
  ~DynamicFilter();
  DynamicFilter(const DynamicFilter&) = delete;
  DynamicFilter& operator=(const DynamicFilter&) = delete;

  // `person`: CV_32FC1 probabilities in [0, 1], or CV_8UC1 with nonzero = person, of the person
  // size; `depth`: CV_32FC1 metres or CV_16UC1 raw units, of the depth size. Throws vkslam::Error
  // for another size or type.
  FilteredDepth apply(const cv::Mat& person, const cv::Mat& depth);

  const DynamicFilterParams& params() const { return params_; }
  // GPU time of the latest apply() in milliseconds (0 without timestamps).
  double last_gpu_ms() const;
  // The filter's graph (mask_resize, mean_filter_rows, mean_filter_cols, apply_mask).
  GraphInfo graph() const;

 private:
  DynamicFilterParams params_;
  std::unique_ptr<dynfilter::DynamicFilter> impl_;
};

}  // namespace vkslam
