#include "fpga/report.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <set>

#include "util/error.hpp"

namespace vkslam::fpga {
namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string format(const char* pattern, double value) {
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

const char* schedule_name(Schedule schedule) {
  return schedule == Schedule::Streaming ? "streaming" : "load_compute_store";
}

nlohmann::ordered_json optional_number(const std::optional<double>& value) {
  return value ? nlohmann::ordered_json(*value) : nlohmann::ordered_json(nullptr);
}

}  // namespace

ReportRow report_row(const Design& design, std::optional<double> measured_vulkan_ms) {
  const Board& board = find_board(design.annotation.board);
  ReportRow row;
  row.design = design;
  row.board_name = board.name;
  row.board_bandwidth_mb_s = board.effective_dram_bandwidth_mb_s;
  row.model = model(design);
  row.ratio = model_to_paper_ratio(design, row.model);
  row.measured_vulkan_ms = measured_vulkan_ms;
  if (row.ratio && differs_beyond_agreement(*row.ratio)) {
    row.note = design.note.empty() ? "model and paper differ beyond 2x; no explanation recorded"
                                   : design.note;
  }
  return row;
}

std::vector<Design> select_designs(const std::vector<Design>& designs, std::string_view board_id,
                                   std::string_view design_filter) {
  std::string board;
  if (!board_id.empty()) {
    board = find_board(board_id).id;
  }
  const std::string wanted = lower(design_filter);
  std::vector<Design> selected;
  bool any_name_matches = wanted.empty();
  for (const Design& design : designs) {
    const bool name_matches = lower(design.label()).find(wanted) != std::string::npos;
    any_name_matches = any_name_matches || name_matches;
    if (name_matches && (board.empty() || design.annotation.board == board)) {
      selected.push_back(design);
    }
  }
  if (!any_name_matches) {
    std::set<std::string> names;
    for (const Design& design : designs) {
      names.insert(design.name);
    }
    std::string known;
    for (const std::string& name : names) {
      known += (known.empty() ? "" : ", ") + name;
    }
    throw Error("no design matches '" + std::string(design_filter) + "' (designs: " + known + ")");
  }
  return selected;
}

nlohmann::ordered_json to_json(const ReportRow& row) {
  const Design& d = row.design;
  const Annotation& a = d.annotation;
  const ModelResult& m = row.model;
  return {
      {"design", d.name},
      {"variant", d.variant},
      {"seed", d.seed},
      {"board", a.board},
      {"board_name", row.board_name},
      {"board_bandwidth_mb_s", row.board_bandwidth_mb_s},
      {"clock_mhz", a.clock_mhz},
      {"initiation_interval", a.initiation_interval},
      {"trip_count", a.trip_count},
      {"outer_trip_count", a.outer_trip_count},
      {"unroll", a.unroll},
      {"parallel_units", a.parallel_units},
      {"pipeline_depth_cycles", a.pipeline_depth_cycles},
      {"schedule", schedule_name(a.schedule)},
      {"compute_cycles", m.compute_cycles},
      {"port_cycles", m.port_cycles},
      {"dram_cycles", m.dram_cycles},
      {"memory_cycles", m.memory_cycles},
      {"fixed_cycles", m.fixed_cycles},
      {"total_cycles", m.total_cycles},
      {"model_ms", m.time_ms},
      {"bound", m.bound},
      {"dram_bytes", m.dram_bytes},
      {"bursts_per_unit", m.bursts_per_unit},
      {"paper_ms", optional_number(d.reported_ms)},
      {"paper_scope", d.reported_scope},
      {"reference", d.reference},
      {"model_to_paper", optional_number(row.ratio)},
      {"measured_vulkan_ms", optional_number(row.measured_vulkan_ms)},
      {"note", row.note},
  };
}

nlohmann::ordered_json to_json(const std::vector<ReportRow>& rows) {
  nlohmann::ordered_json array = nlohmann::ordered_json::array();
  for (const ReportRow& row : rows) {
    array.push_back(to_json(row));
  }
  return array;
}

std::string format_table(const std::vector<ReportRow>& rows) {
  const bool any_measured = std::any_of(rows.begin(), rows.end(), [](const ReportRow& row) {
    return row.measured_vulkan_ms.has_value();
  });
  std::vector<std::string> header = {"design", "variant",  "board",      "MHz",
                                     "II",     "trip",     "cycles",     "model_ms",
                                     "bound",  "paper_ms", "model/paper"};
  if (any_measured) {
    header.push_back("vulkan_ms");
  }
  std::vector<std::vector<std::string>> cells;
  std::vector<std::string> notes;
  for (const ReportRow& row : rows) {
    const Annotation& a = row.design.annotation;
    std::string trip = std::to_string(a.trip_count);
    if (a.outer_trip_count > 1) {
      trip = std::to_string(a.outer_trip_count) + "x" + trip;
    }
    std::string ratio = row.ratio ? format("%.2f", *row.ratio) : "-";
    if (!row.note.empty()) {
      notes.push_back(row.design.label() + ": " + row.note);
      ratio += " [" + std::to_string(notes.size()) + "]";
    }
    std::vector<std::string> line = {
        row.design.name,
        row.design.variant,
        a.board,
        format("%g", a.clock_mhz),
        std::to_string(a.initiation_interval),
        trip,
        format("%.0f", row.model.total_cycles),
        format("%.3f", row.model.time_ms),
        row.model.bound,
        row.design.reported_ms ? format("%.3f", *row.design.reported_ms) : "-",
        ratio,
    };
    if (any_measured) {
      line.push_back(row.measured_vulkan_ms ? format("%.3f", *row.measured_vulkan_ms) : "-");
    }
    cells.push_back(std::move(line));
  }

  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    width[c] = header[c].size();
    for (const auto& line : cells) {
      width[c] = std::max(width[c], line[c].size());
    }
  }
  std::string out;
  auto append_line = [&](const std::vector<std::string>& line) {
    std::string text;
    for (std::size_t c = 0; c < line.size(); ++c) {
      text += line[c];
      if (c + 1 < line.size()) {
        text += std::string(width[c] - line[c].size() + 2, ' ');
      }
    }
    out += text + "\n";
  };
  append_line(header);
  for (const auto& line : cells) {
    append_line(line);
  }
  if (rows.empty()) {
    out += "(no annotated designs)\n";
  }
  for (std::size_t i = 0; i < notes.size(); ++i) {
    out += "\n[" + std::to_string(i + 1) + "] " + notes[i] + "\n";
  }
  bool scope_header = false;
  for (const ReportRow& row : rows) {
    if (row.design.reported_ms && !row.design.reported_scope.empty()) {
      if (!scope_header) {
        out += "\nwhat the paper's times cover:\n";
        scope_header = true;
      }
      out += "  " + row.design.label() + ": " + row.design.reported_scope + "\n";
    }
  }

  std::vector<std::string> board_ids;
  for (const ReportRow& row : rows) {
    if (std::find(board_ids.begin(), board_ids.end(), row.design.annotation.board) ==
        board_ids.end()) {
      board_ids.push_back(row.design.annotation.board);
    }
  }
  if (!board_ids.empty()) {
    out += "\neffective DRAM bandwidth, the model's one free number per board:\n";
  }
  for (const std::string& id : board_ids) {
    const Board& board = find_board(id);
    out += "  " + board.id + " (" + board.name +
           "): " + format("%.1f", board.effective_dram_bandwidth_mb_s) + " MB/s, " +
           board.bandwidth_source + "\n";
  }
  return out;
}

}  // namespace vkslam::fpga
