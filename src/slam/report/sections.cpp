#include "slam/report/sections.hpp"

#include <cstdio>

#include "fpga/catalogue.hpp"
#include "fpga/report.hpp"

namespace vkslam::slam::report {

std::string format_ms(double ms) {
  char text[32];
  std::snprintf(text, sizeof(text), ms < 10 ? "%.3f" : "%.1f", ms);
  return text;
}

std::string format_bytes(double bytes) {
  char text[32];
  if (bytes >= 1048576.0) {
    std::snprintf(text, sizeof(text), "%.2f MiB", bytes / 1048576.0);
  } else if (bytes >= 1024.0) {
    std::snprintf(text, sizeof(text), "%.1f KiB", bytes / 1024.0);
  } else {
    std::snprintf(text, sizeof(text), "%.0f B", bytes);
  }
  return text;
}

void add_device_section(util::HtmlReport& report, const vk::Context& context) {
  const vk::DeviceInfo& d = context.info();
  report.section("Device");
  report.table(
      {"device", "type", "driver", "shared memory (Bram limit)", "subgroup", "timestamps",
       "device memory"},
      {{d.name, vk::device_type_name(d.type), d.driver_name + " " + d.driver_info,
        format_bytes(d.max_shared_memory_bytes), std::to_string(d.subgroup_size),
        d.timestamps ? "yes" : "no",
        format_bytes(static_cast<double>(d.device_local_bytes)) +
            (d.device_local_host_visible ? ", host-visible (no staging)" : ", staged copies")}});
}

void add_graph_section(util::HtmlReport& report, const vk::Graph& graph) {
  report.section("Dataflow graph '" + graph.name() + "'");
  const auto timings = graph.timings();
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 0; i < graph.nodes().size(); ++i) {
    const vk::Node& node = graph.nodes()[i];
    std::string bindings;
    for (const vk::Node::Use& u : node.uses()) {
      const char* access = u.access == vk::Access::Read    ? "reads"
                           : u.access == vk::Access::Write ? "writes"
                                                           : "updates";
      bindings += (bindings.empty() ? "" : "; ") + std::string(access) + " " + u.buffer->name() +
                  " (" + vk::tier_name(u.buffer->tier()) + ")";
    }
    const vk::Groups g = node.groups();
    rows.push_back({node.name(), node.kernel() ? node.kernel()->name() : "copy",
                    (node.indirect() ? "at most " : "") + std::to_string(g.x) + "x" +
                        std::to_string(g.y) + "x" + std::to_string(g.z),
                    bindings, format_ms(timings[i].median_ms), std::to_string(timings[i].runs)});
  }
  report.table({"node", "kernel", "workgroups", "bindings (tier)", "median ms", "runs"}, rows);

  const vk::TierTraffic t = graph.traffic();
  report.paragraph("Bytes one run moves per tier: Dram " + format_bytes(double(t[vk::Tier::Dram])) +
                   ", Bram " + format_bytes(double(t[vk::Tier::Bram])) + ", Channel " +
                   format_bytes(double(t[vk::Tier::Channel])) + ", Host " +
                   format_bytes(double(t[vk::Tier::Host])) + ".");
  std::vector<std::vector<std::string>> barrier_rows;
  for (const vk::PlannedBarrier& b : graph.barriers()) {
    const std::string before = b.before_node < graph.nodes().size()
                                   ? graph.nodes()[b.before_node].name()
                                   : "the host (after the run)";
    barrier_rows.push_back(
        {before, b.buffer, vk::hazard_name(b.hazard), b.across_replays ? "yes" : "no"});
  }
  report.paragraph("Barriers derived from the declared reads and writes:");
  report.table({"before", "buffer", "hazard", "orders the next replay"}, barrier_rows);
}

void add_accuracy_section(util::HtmlReport& report, const TrajectoryEvaluation& evaluation) {
  const auto row = [](const char* metric, const ErrorStatistics& e) {
    const auto number = [](double v) {
      char text[32];
      std::snprintf(text, sizeof(text), "%.4f", v);
      return std::string(text);
    };
    return std::vector<std::string>{
        metric,          number(e.rmse_m), number(e.mean_m),       number(e.median_m),
        number(e.std_m), number(e.max_m),  std::to_string(e.count)};
  };
  report.section("Accuracy against the ground truth");
  report.table({"metric", "RMSE m", "mean m", "median m", "S.D. m", "max m", "pairs"},
               {row("ATE", evaluation.ate), row("RPE (1 frame)", evaluation.rpe)});
}

void add_fpga_section(util::HtmlReport& report,
                      const std::map<std::string, double>& measured_vulkan_ms,
                      const std::string& node_prefix) {
  report.section("FPGA designs: paper, model and Vulkan");
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> notes;
  for (const fpga::Design& design : fpga::catalogue()) {
    if (design.name.rfind(node_prefix, 0) != 0) {
      continue;
    }
    if (design.reported_ms && !design.reported_scope.empty()) {
      notes.push_back(design.label() + ", the paper's time: " + design.reported_scope);
    }
    std::optional<double> measured;
    if (auto it = measured_vulkan_ms.find(design.name); it != measured_vulkan_ms.end()) {
      measured = it->second;
    }
    const fpga::ReportRow row = fpga::report_row(design, measured);
    char clock[32];
    std::snprintf(clock, sizeof(clock), "%.0f MHz", design.annotation.clock_mhz);
    rows.push_back({design.name, design.variant, row.board_name, clock,
                    std::to_string(design.annotation.initiation_interval),
                    format_ms(row.model.time_ms), row.model.bound,
                    design.reported_ms ? format_ms(*design.reported_ms) : "-",
                    row.ratio ? format_ms(*row.ratio) : "-",
                    measured ? format_ms(*measured) : "not run here"});
    if (!row.note.empty()) {
      notes.push_back(design.label() + ": " + row.note);
    }
  }
  report.table({"node", "design", "board", "clock", "II", "model ms", "bound", "paper ms",
                "model/paper", "Vulkan ms"},
               rows);
  for (const std::string& note : notes) {
    report.paragraph(note);
  }
}

}  // namespace vkslam::slam::report
