#pragma once
// GraphInfo (include/vkslam/graph.hpp) as a list of dicts: name, nodes (name, kernel, groups,
// indirect, last_ms, median_ms, total_ms, runs, dram/bram/channel/host_bytes), barriers, runs,
// last_run_ms.
#include <vector>

#include "binding.hpp"
#include "vkslam/graph.hpp"

namespace vkslam::python {

py::list graph_list(const std::vector<GraphInfo>& graphs);

}  // namespace vkslam::python
