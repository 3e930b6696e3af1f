#pragma once
// The CPU reference of the dynamic filter's stages, in double precision, with the same inputs and
// outputs as the shaders (row-major maps).
#include <cstdint>
#include <vector>

#include "pipelines/dynfilter/dynamic_filter.hpp"

namespace vkslam::dynfilter::reference {

// The probabilities resampled to `out`: bilinear, half-pixel centres, clamped edges.
std::vector<double> bilinear(const std::vector<float>& person, MapSize in, MapSize out);
// maskI (0/1): the resampled probability above the threshold.
std::vector<float> mask_resize(const std::vector<float>& person, MapSize in, MapSize out,
                               float person_threshold);
// Eq. 4: the mean of maskI over each pixel's kw x kh window clipped to the image.
std::vector<double> mean_filter(const std::vector<float>& mask_i, MapSize size, int kernel_w,
                                int kernel_h);
struct Applied {
  std::vector<float> depth_filtered_m;
  std::vector<std::uint32_t> expanded_mask;  // 255 where removed
};
// Eq. 5 and 6.
Applied apply_mask(const std::vector<double>& mask_f, const std::vector<float>& depth_m,
                   float beta);

}  // namespace vkslam::dynfilter::reference
