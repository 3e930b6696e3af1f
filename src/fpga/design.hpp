#pragma once
// A published FPGA design of one graph node: its annotation for the timing model, and the time
// the paper reports for it where the seed gives one.
#include <optional>
#include <string>

#include "fpga/model.hpp"

namespace vkslam::fpga {

// Model and paper "agree" within this factor either way; outside it a design carries a note.
inline constexpr double agreement_factor = 2.0;

struct Design {
  std::string name;     // the graph node it annotates: "kfusion/integrate"
  std::string variant;  // which of the seed's versions: "final: 4 IPs, II=1, unroll 2"
  std::string seed;     // the seed file: "kinectfusion-zynq-hls.txt"
  Annotation annotation;
  std::optional<double> reported_ms;  // the paper's time for this design at this clock
  std::string reported_scope;         // what that time covers, where it is more than this node
  std::string reference;              // where in the seed: "sec. 3.5, Figs. 3.13, 3.17"
  std::string note;                   // why model and paper differ by more than agreement_factor

  // "kfusion/integrate [final: ...] on zcu102 at 300 MHz", for messages.
  std::string label() const;
};

// A time a seed publishes for the same work on another platform (a CPU, a GPU, an embedded GPU
// board), shown beside the FPGA design and the measured time of the node it covers.
struct PublishedTime {
  std::string node;      // the graph node or network it covers: "segnet/network"
  std::string platform;  // "NVIDIA Quadro P4000 GPU"
  std::string setting;   // input size, precision, what differs from our run
  double time_ms = 0;
  std::string seed;
  std::string reference;  // "Table 3"
};

// The model of the design on its board (one of boards()). Errors name the design.
ModelResult model(const Design& design);

// model / paper, or nothing where the paper reports no time.
std::optional<double> model_to_paper_ratio(const Design& design, const ModelResult& result);

// Whether a ratio lies outside [1 / agreement_factor, agreement_factor].
bool differs_beyond_agreement(double ratio);

}  // namespace vkslam::fpga
