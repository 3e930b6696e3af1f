#include "pipelines/dynfilter/dynamic_filter_reference.hpp"

#include <algorithm>
#include <cmath>

namespace vkslam::dynfilter::reference {

std::vector<double> bilinear(const std::vector<float>& person, MapSize in, MapSize out) {
  std::vector<double> values(static_cast<std::size_t>(out.width) * out.height);
  const auto at = [&](int x, int y) {
    x = std::clamp(x, 0, in.width - 1);
    y = std::clamp(y, 0, in.height - 1);
    return double{person[static_cast<std::size_t>(y) * in.width + x]};
  };
  const double sx = static_cast<double>(in.width) / out.width;
  const double sy = static_cast<double>(in.height) / out.height;
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const double u = std::max((x + 0.5) * sx - 0.5, 0.0);
      const double v = std::max((y + 0.5) * sy - 0.5, 0.0);
      const int qx = static_cast<int>(std::floor(u)), qy = static_cast<int>(std::floor(v));
      const double fx = u - qx, fy = v - qy;
      const double top = at(qx, qy) * (1 - fx) + at(qx + 1, qy) * fx;
      const double bottom = at(qx, qy + 1) * (1 - fx) + at(qx + 1, qy + 1) * fx;
      const double value = top * (1 - fy) + bottom * fy;
      values[static_cast<std::size_t>(y) * out.width + x] = value;
    }
  }
  return values;
}

std::vector<float> mask_resize(const std::vector<float>& person, MapSize in, MapSize out,
                               float person_threshold) {
  std::vector<float> mask;
  for (double value : bilinear(person, in, out)) {
    mask.push_back(value > person_threshold ? 1.0f : 0.0f);
  }
  return mask;
}

std::vector<double> mean_filter(const std::vector<float>& mask_i, MapSize size, int kernel_w,
                                int kernel_h) {
  std::vector<double> mean(mask_i.size());
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      double sum = 0;
      int count = 0;
      for (int v = std::max(y - kernel_h / 2, 0);
           v <= std::min(y - kernel_h / 2 + kernel_h - 1, size.height - 1); ++v) {
        for (int u = std::max(x - kernel_w / 2, 0);
             u <= std::min(x - kernel_w / 2 + kernel_w - 1, size.width - 1); ++u) {
          sum += mask_i[static_cast<std::size_t>(v) * size.width + u];
          ++count;
        }
      }
      mean[static_cast<std::size_t>(y) * size.width + x] = sum / count;
    }
  }
  return mean;
}

Applied apply_mask(const std::vector<double>& mask_f, const std::vector<float>& depth_m,
                   float beta) {
  Applied out;
  out.depth_filtered_m.resize(mask_f.size());
  out.expanded_mask.resize(mask_f.size());
  for (std::size_t i = 0; i < mask_f.size(); ++i) {
    const bool removed = mask_f[i] > beta;
    out.depth_filtered_m[i] = removed ? 0.0f : depth_m[i];
    out.expanded_mask[i] = removed ? 255u : 0u;
  }
  return out;
}

}  // namespace vkslam::dynfilter::reference
