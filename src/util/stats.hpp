#pragma once
// Small statistics every report and benchmark needs.
#include <vector>

namespace vkslam::util {

// The median (the mean of the two middle values for an even count); 0 for no values.
double median(std::vector<double> values);

}  // namespace vkslam::util
