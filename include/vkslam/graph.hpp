#pragma once
// vkslam::GraphInfo: what the dataflow-graph runtime reports about one graph of a front type.
// Each pipeline is a few graphs of compute kernels joined by buffers (KinectFusion: preprocess,
// one tracking graph per pyramid level, integrate, raycast, render; ORB: detect, describe). The
// runtime derives every barrier from what the nodes read and write, records each graph once and
// replays it per frame, timing every node with GPU timestamps. Front types return a snapshot of
// their graphs from graphs(); the snapshot does not change when the front type runs on.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vkslam {

// One node: a kernel dispatch or a buffer copy.
struct NodeInfo {
  std::string name;    // the node's name in its graph, for example "bilateral_filter" or "fast 3"
  std::string kernel;  // the shader it dispatches ("kfusion/bilateral_filter"), "" for a copy
  std::uint32_t groups[3] = {1, 1, 1};  // workgroups dispatched along x, y, z
  bool indirect = false;  // the device sets the workgroups of each replay; groups are the most
  // GPU times in milliseconds from timestamps (all 0 where the device has none).
  double last_ms = 0;    // of the latest replay
  double median_ms = 0;  // over every replay so far
  double total_ms = 0;   // summed over every replay so far
  std::size_t runs = 0;  // replays so far
  // Bytes one replay moves, by the memory tier of the FPGA designs the graph re-expresses:
  std::uint64_t dram_bytes = 0;     // device buffers (the FPGA's DDR)
  std::uint64_t bram_bytes = 0;     // workgroup shared memory (on-chip line buffers, windows)
  std::uint64_t channel_bytes = 0;  // buffers standing for a stream between two kernels
  std::uint64_t host_bytes = 0;     // host-visible buffers the host reads or writes
};

struct GraphInfo {
  std::string name;             // for example "kfusion preprocess", "orb detect"
  std::vector<NodeInfo> nodes;  // in execution order
  std::size_t barriers = 0;     // pipeline barriers the runtime derived for one replay
  std::size_t runs = 0;         // replays so far
  double last_run_ms = 0;       // the latest replay, the sum of its node times
};

}  // namespace vkslam
