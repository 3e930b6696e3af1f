#include "util/stats.hpp"

#include <algorithm>

namespace vkslam::util {

double median(std::vector<double> values) {
  if (values.empty()) {
    return 0;
  }
  const std::size_t n = values.size();
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n / 2),
                   values.end());
  const double upper = values[n / 2];
  if (n % 2) {
    return upper;
  }
  const double lower =
      *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n / 2));
  return 0.5 * (lower + upper);
}

}  // namespace vkslam::util
