#include "pipelines/fastslam/types.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vkslam::fastslam {

WeightSummary combine_partial_sums(const PartialSum* partials, std::uint32_t count) {
  WeightSummary s;
  double m = -std::numeric_limits<double>::infinity();
  for (std::uint32_t k = 0; k < count; ++k) {
    if (partials[k].sum > 0 && partials[k].max_log_weight > m) {
      m = partials[k].max_log_weight;
      s.best = partials[k].best;
    }
  }
  s.max_log_weight = m;
  for (std::uint32_t k = 0; k < count; ++k) {
    if (partials[k].sum > 0) {
      const double scale = std::exp(double(partials[k].max_log_weight) - m);
      s.total += scale * partials[k].sum;
      s.total_squares += scale * scale * partials[k].sum_squares;
    }
  }
  s.n_eff = s.total_squares > 0 ? s.total * s.total / s.total_squares : 0;
  return s;
}

}  // namespace vkslam::fastslam
