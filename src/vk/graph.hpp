#pragma once
// The dataflow graph: kernels joined by buffers. Nodes declare what they read and write; the
// graph derives every pipeline barrier from those declarations, records one command buffer that
// is replayed frame after frame, times every node with timestamp queries and counts the bytes
// each run moves per memory tier.
#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "vk/buffer.hpp"
#include "vk/kernel.hpp"

namespace vkslam::vk {

class Context;

enum class Access : std::uint8_t { Read = 1, Write = 2, ReadWrite = 3 };
enum class Hazard { ReadAfterWrite, WriteAfterRead, WriteAfterWrite };
const char* hazard_name(Hazard hazard);

struct Groups {
  std::uint32_t x = 1, y = 1, z = 1;
};
constexpr std::uint32_t groups_for(std::uint32_t items, std::uint32_t per_group) {
  return (items + per_group - 1) / per_group;
}

constexpr std::size_t kWholeBuffer = std::numeric_limits<std::size_t>::max();

// A barrier the graph put into its command buffer, kept so tests and reports can see it.
struct PlannedBarrier {
  std::size_t before_node = 0;  // the node it precedes; == node count for the final host barrier
  std::string buffer;
  VkBuffer handle = VK_NULL_HANDLE;
  Hazard hazard = Hazard::ReadAfterWrite;
  VkPipelineStageFlags src_stage = 0;
  VkPipelineStageFlags dst_stage = 0;
  VkAccessFlags src_access = 0;
  VkAccessFlags dst_access = 0;
  bool across_replays = false;  // orders this node after the previous replay's accesses
};

// Bytes one run of the graph moves, indexed by Tier.
struct TierTraffic {
  std::array<std::uint64_t, 4> bytes{};
  std::uint64_t& operator[](Tier tier) { return bytes[static_cast<std::size_t>(tier)]; }
  std::uint64_t operator[](Tier tier) const { return bytes[static_cast<std::size_t>(tier)]; }
};

struct NodeTiming {
  std::string name;
  double last_ms = 0;    // the latest run
  double median_ms = 0;  // over the latest runs (up to Graph::kMedianWindow)
  double total_ms = 0;   // the sum over every run so far
  std::size_t runs = 0;
};

class Node {
 public:
  struct Use {
    std::uint32_t binding;  // kIndirectArgs: the dispatch's workgroup counts, not a binding
    Buffer* buffer;
    Access access;
    std::uint64_t bytes;
  };
  static constexpr std::uint32_t kIndirectArgs = std::numeric_limits<std::uint32_t>::max();

  Node& read(std::uint32_t binding, const Buffer& buffer, std::size_t bytes = kWholeBuffer);
  Node& write(std::uint32_t binding, Buffer& buffer, std::size_t bytes = kWholeBuffer);
  Node& read_write(std::uint32_t binding, Buffer& buffer, std::size_t bytes = kWholeBuffer);
  // Bytes a run moves through the node's shared memory (line buffers, windows, ping-pong).
  Node& bram(std::uint64_t bytes);

  template <class T>
  Node& push(const T& constants) {
    static_assert(std::is_trivially_copyable_v<T>, "push constants must be trivially copyable");
    push_.resize(sizeof(T));
    std::memcpy(push_.data(), &constants, sizeof(T));
    return *this;
  }

  const std::string& name() const { return name_; }
  const std::vector<Use>& uses() const { return uses_; }
  const Kernel* kernel() const { return kernel_; }
  // The workgroups it dispatches; for an indirect dispatch, the most it may.
  Groups groups() const { return groups_; }
  bool indirect() const { return indirect_args_ != nullptr; }
  std::uint64_t bram_bytes() const { return bram_bytes_; }
  TierTraffic traffic() const;

 private:
  friend class Graph;
  Node& use(std::uint32_t binding, Buffer& buffer, Access access, std::size_t bytes);

  std::string name_;
  const Kernel* kernel_ = nullptr;  // null for a copy node
  std::size_t copy_offset_ = 0;     // a copy node's destination offset
  Groups groups_;
  const Buffer* indirect_args_ = nullptr;  // an indirect dispatch's workgroup counts
  std::size_t indirect_offset_ = 0;
  std::vector<Use> uses_;
  std::vector<std::uint8_t> push_;
  std::uint64_t bram_bytes_ = 0;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  bool recorded_ = false;
};

class Graph {
 public:
  static constexpr std::size_t kMedianWindow = 1024;  // runs a node's median is taken over

  Graph(Context& context, std::string name);
  ~Graph();
  Graph(const Graph&) = delete;
  Graph& operator=(const Graph&) = delete;

  // Adds a dispatch of `kernel` over `groups` workgroups. Bind every binding of the kernel.
  Node& dispatch(std::string name, const Kernel& kernel, Groups groups);
  // Adds a dispatch of `kernel` whose workgroups the device decides: an earlier node of the graph
  // writes them to `args` at byte `offset` (a VkDispatchIndirectCommand, three uint32: x, y, z),
  // within `most`, which the reports and models take for its size. For a kernel with one
  // invocation an item whose count the device makes (the candidates a detector finds), so that
  // it dispatches only as many workgroups as there are items, without a trip to the host.
  Node& dispatch_indirect(std::string name, const Kernel& kernel, const Buffer& args,
                          std::size_t offset, Groups most);
  // Adds a copy of the whole of `source` into `destination` from byte `destination_offset` (for
  // example a Host-tier buffer into a Dram one, or a level into its place in a packed pyramid).
  Node& copy(std::string name, const Buffer& source, Buffer& destination,
             std::size_t destination_offset = 0);

  // Checks the nodes, derives the barriers and records the command buffer. Called by the first
  // run() if not called before; no node may be added afterwards.
  void record();
  // Submits the recorded command buffer, waits for it and reads the node timestamps.
  void run();
  // Changes how many workgroups a dispatch node of this graph runs from the next run on, which
  // records the command buffer again (its barriers and bindings stay): a kernel with one
  // workgroup an item, where the items a run has vary, dispatches only those there are. Not for
  // an indirect dispatch, whose groups the device sets.
  void set_groups(const Node& node, Groups groups);

  const std::string& name() const { return name_; }
  const std::deque<Node>& nodes() const { return nodes_; }
  const std::vector<PlannedBarrier>& barriers() const { return barriers_; }
  // Per node, in graph order. Empty times where the device has no timestamps.
  std::vector<NodeTiming> timings() const;
  double last_run_ms() const;  // the sum of the last run's node times
  TierTraffic traffic() const;
  std::size_t runs() const { return runs_; }

 private:
  void plan_barriers();
  void create_descriptors();
  void record_commands();
  void check_groups(const std::string& node, Groups groups) const;

  Context* context_;
  std::string name_;
  std::deque<Node> nodes_;
  std::vector<PlannedBarrier> barriers_;
  // Per node: the latest kMedianWindow times (a ring), and the sums over every run. Bounded, so
  // that a graph replayed for hours keeps a flat memory footprint.
  struct NodeHistory {
    std::vector<double> recent;
    std::size_t next = 0;
    double last_ms = 0;
    double total_ms = 0;
    std::size_t runs = 0;
  };
  std::vector<NodeHistory> node_ms_;
  std::size_t runs_ = 0;
  bool recorded_ = false;
  bool commands_stale_ = false;  // a node's groups changed since the command buffer was recorded
  VkDescriptorPool descriptor_pool_ = VK_NULL_HANDLE;
  VkQueryPool query_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer command_buffer_ = VK_NULL_HANDLE;
};

}  // namespace vkslam::vk
