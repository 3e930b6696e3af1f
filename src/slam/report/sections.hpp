#pragma once
// Report sections every pipeline's report shares: the device, a dataflow graph with its
// measured node times, tiers and barriers, the FPGA model beside the paper and Vulkan, and a
// trajectory's accuracy against the ground truth.
#include <map>
#include <string>

#include "slam/eval/evaluate.hpp"
#include "util/html_report.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"

namespace vkslam::slam::report {

void add_device_section(util::HtmlReport& report, const vk::Context& context);

// "Accuracy against the ground truth": ATE and RPE (RMSE, mean, median, S.D., max in metres, to
// 0.1 mm, and the pairs).
void add_accuracy_section(util::HtmlReport& report, const TrajectoryEvaluation& evaluation);

// Nodes (kernel, workgroups, bindings with tiers, median time), bytes per tier, and the
// barriers the graph derived.
void add_graph_section(util::HtmlReport& report, const vk::Graph& graph);

// The designs of the FPGA catalogue whose node starts with `node_prefix` (all by default): the
// paper's time and what it covers, the model's and, where a graph node of that name was measured
// here, the Vulkan time (median ms by node name).
void add_fpga_section(util::HtmlReport& report,
                      const std::map<std::string, double>& measured_vulkan_ms,
                      const std::string& node_prefix = "");

std::string format_ms(double ms);
std::string format_bytes(double bytes);

}  // namespace vkslam::slam::report
