#pragma once
// Report sections every pipeline's report shares: the device, a dataflow graph with its
// measured node times, tiers and barriers, and the FPGA model beside the paper and Vulkan.
#include <map>
#include <string>

#include "util/html_report.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"

namespace vkslam::slam::report {

void add_device_section(util::HtmlReport& report, const vk::Context& context);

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
