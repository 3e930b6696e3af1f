#include "vk/graph.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "util/error.hpp"
#include "util/stats.hpp"
#include "vk/check.hpp"
#include "vk/context.hpp"

namespace vkslam::vk {
namespace {

bool reads(Access a) {
  return (static_cast<int>(a) & static_cast<int>(Access::Read)) != 0;
}
bool writes(Access a) {
  return (static_cast<int>(a) & static_cast<int>(Access::Write)) != 0;
}

// How a node touches memory: the pipeline stage and the access bits of its reads and writes.
struct StageAccess {
  VkPipelineStageFlags stage;
  VkAccessFlags read;
  VkAccessFlags write;
};

StageAccess stage_access(const Node& node, const Node::Use& use) {
  if (use.binding == Node::kIndirectArgs) {
    return {VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_INDIRECT_COMMAND_READ_BIT, 0};
  }
  if (node.kernel() == nullptr) {
    return {VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT,
            VK_ACCESS_TRANSFER_WRITE_BIT};
  }
  return {VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT,
          VK_ACCESS_SHADER_WRITE_BIT};
}

// What the graph knows of a buffer between nodes: the last write and the reads since.
struct BufferState {
  VkPipelineStageFlags write_stage = 0;
  VkAccessFlags write_access = 0;
  VkPipelineStageFlags reads_since_write = 0;
  VkPipelineStageFlags visible_to = 0;  // stages the last write was already made visible to
};

using StateMap = std::map<const Buffer*, BufferState>;

std::vector<PlannedBarrier> plan_pass(const std::deque<Node>& nodes, StateMap& state) {
  std::vector<PlannedBarrier> planned;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    for (const Node::Use& use : nodes[i].uses()) {
      const StageAccess sa = stage_access(nodes[i], use);
      BufferState& st = state[use.buffer];
      PlannedBarrier b;
      b.before_node = i;
      b.buffer = use.buffer->name();
      b.handle = use.buffer->handle();
      b.dst_stage = sa.stage;
      bool raw = false;
      bool war = false;
      bool waw = false;
      if (reads(use.access) && st.write_stage != 0 && (st.visible_to & sa.stage) == 0) {
        raw = true;
        b.src_stage |= st.write_stage;
        b.src_access |= st.write_access;
        b.dst_access |= sa.read;
      }
      if (writes(use.access)) {
        if (st.reads_since_write != 0) {
          war = true;  // an execution dependency: nothing written needs making visible
          b.src_stage |= st.reads_since_write;
          b.dst_access |= sa.write;
        } else if (st.write_stage != 0) {
          waw = true;
          b.src_stage |= st.write_stage;
          b.src_access |= st.write_access;
          b.dst_access |= sa.write;
        }
      }
      if (raw || war || waw) {
        b.hazard =
            raw ? Hazard::ReadAfterWrite : (waw ? Hazard::WriteAfterWrite : Hazard::WriteAfterRead);
        planned.push_back(b);
      }
      if (writes(use.access)) {
        st.write_stage = sa.stage;
        st.write_access = sa.write;
        st.reads_since_write = 0;
        st.visible_to = 0;
      } else {
        if (raw) {
          st.visible_to |= sa.stage;
        }
        st.reads_since_write |= sa.stage;
      }
    }
  }
  return planned;
}

void record_barriers(VkCommandBuffer cmd, const std::vector<const PlannedBarrier*>& group) {
  if (group.empty()) {
    return;
  }
  VkPipelineStageFlags src = 0;
  VkPipelineStageFlags dst = 0;
  std::vector<VkBufferMemoryBarrier> barriers;
  for (const PlannedBarrier* p : group) {
    src |= p->src_stage;
    dst |= p->dst_stage;
    VkBufferMemoryBarrier b{};
    b.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER;
    b.srcAccessMask = p->src_access;
    b.dstAccessMask = p->dst_access;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.buffer = p->handle;
    b.offset = 0;
    b.size = VK_WHOLE_SIZE;
    barriers.push_back(b);
  }
  vkCmdPipelineBarrier(cmd, src, dst, 0, 0, nullptr, static_cast<std::uint32_t>(barriers.size()),
                       barriers.data(), 0, nullptr);
}

}  // namespace

const char* hazard_name(Hazard hazard) {
  switch (hazard) {
    case Hazard::ReadAfterWrite:
      return "read after write";
    case Hazard::WriteAfterRead:
      return "write after read";
    case Hazard::WriteAfterWrite:
      return "write after write";
  }
  return "?";
}

Node& Node::use(std::uint32_t binding, Buffer& buffer, Access access, std::size_t bytes) {
  if (recorded_) {
    throw Error("node '" + name_ + "': cannot change a node after the graph was recorded");
  }
  for (const Use& u : uses_) {
    if (u.buffer == &buffer) {
      throw Error("node '" + name_ + "': buffer '" + buffer.name() +
                  "' is bound twice; use read_write for in-place access");
    }
    if (kernel_ && u.binding == binding) {
      throw Error("node '" + name_ + "': binding " + std::to_string(binding) + " is bound twice");
    }
  }
  if (kernel_ && binding != kIndirectArgs && binding >= kernel_->desc().storage_buffers) {
    throw Error("node '" + name_ + "': binding " + std::to_string(binding) + " but kernel '" +
                kernel_->name() + "' has " + std::to_string(kernel_->desc().storage_buffers));
  }
  const std::uint64_t counted = bytes == kWholeBuffer ? buffer.size() : bytes;
  uses_.push_back({binding, &buffer, access, counted});
  return *this;
}

Node& Node::read(std::uint32_t binding, const Buffer& buffer, std::size_t bytes) {
  // The graph never writes through a read binding; the const_cast only lets one Use type hold it.
  return use(binding, const_cast<Buffer&>(buffer), Access::Read, bytes);
}
Node& Node::write(std::uint32_t binding, Buffer& buffer, std::size_t bytes) {
  return use(binding, buffer, Access::Write, bytes);
}
Node& Node::read_write(std::uint32_t binding, Buffer& buffer, std::size_t bytes) {
  return use(binding, buffer, Access::ReadWrite, bytes);
}
Node& Node::bram(std::uint64_t bytes) {
  bram_bytes_ += bytes;
  return *this;
}

TierTraffic Node::traffic() const {
  TierTraffic t;
  for (const Use& u : uses_) {
    const std::uint64_t times = (reads(u.access) ? 1 : 0) + (writes(u.access) ? 1 : 0);
    t[u.buffer->tier()] += times * u.bytes;
  }
  t[Tier::Bram] += bram_bytes_;
  return t;
}

Graph::Graph(Context& context, std::string name) : context_(&context), name_(std::move(name)) {
  ++context.live().graphs;
}

Graph::~Graph() {
  --context_->live().graphs;
  VkDevice device = context_->device();
  if (command_buffer_) {
    vkFreeCommandBuffers(device, context_->command_pool(), 1, &command_buffer_);
  }
  if (query_pool_) {
    vkDestroyQueryPool(device, query_pool_, nullptr);
  }
  if (descriptor_pool_) {
    vkDestroyDescriptorPool(device, descriptor_pool_, nullptr);
  }
}

void Graph::check_groups(const std::string& node, Groups groups) const {
  const DeviceInfo& info = context_->info();
  const std::uint32_t g[3] = {groups.x, groups.y, groups.z};
  for (int i = 0; i < 3; ++i) {
    if (g[i] == 0 || g[i] > info.max_workgroup_count[i]) {
      throw Error("graph '" + name_ + "', node '" + node + "': " + std::to_string(g[i]) +
                  " workgroups along axis " + std::to_string(i) + " (device allows 1.." +
                  std::to_string(info.max_workgroup_count[i]) + ", maxComputeWorkGroupCount)" +
                  (g[i] == 0 ? std::string()
                             : ": lower the image size, volume resolution or network size"));
    }
  }
}

Node& Graph::dispatch(std::string name, const Kernel& kernel, Groups groups) {
  if (recorded_) {
    throw Error("graph '" + name_ + "': cannot add node '" + name + "' after recording");
  }
  check_groups(name, groups);
  Node& node = nodes_.emplace_back();
  node.name_ = std::move(name);
  node.kernel_ = &kernel;
  node.groups_ = groups;
  return node;
}

Node& Graph::dispatch_indirect(std::string name, const Kernel& kernel, const Buffer& args,
                               std::size_t offset, Groups most) {
  constexpr std::size_t kCommand = sizeof(VkDispatchIndirectCommand);
  if (offset % 4 != 0 || offset > args.size() || args.size() - offset < kCommand) {
    throw Error("graph '" + name_ + "', node '" + name + "': workgroup counts at byte " +
                std::to_string(offset) + " of '" + args.name() + "' (" +
                std::to_string(args.size()) +
                " bytes): they take 12 bytes at a multiple of 4 within the buffer");
  }
  Node& node = dispatch(std::move(name), kernel, most);
  node.indirect_args_ = &args;
  node.indirect_offset_ = offset;
  node.use(Node::kIndirectArgs, const_cast<Buffer&>(args), Access::Read, kCommand);
  return node;
}

Node& Graph::copy(std::string name, const Buffer& source, Buffer& destination,
                  std::size_t destination_offset) {
  if (recorded_) {
    throw Error("graph '" + name_ + "': cannot add node '" + name + "' after recording");
  }
  if (destination_offset > destination.size() ||
      source.size() > destination.size() - destination_offset) {
    throw Error("graph '" + name_ + "', node '" + name + "': copy of " +
                std::to_string(source.size()) + " bytes into '" + destination.name() + "' of " +
                std::to_string(destination.size()) + " at offset " +
                std::to_string(destination_offset));
  }
  Node& node = nodes_.emplace_back();
  node.name_ = std::move(name);
  node.copy_offset_ = destination_offset;
  node.read(0, source).write(1, destination, source.size());
  return node;
}

void Graph::plan_barriers() {
  // A first pass over one replay leaves the state a replay ends in; planning again from that
  // state adds the barriers that order each replay after the one before it.
  StateMap state;
  const std::vector<PlannedBarrier> within = plan_pass(nodes_, state);
  barriers_ = plan_pass(nodes_, state);
  for (PlannedBarrier& b : barriers_) {
    const bool same_in_first_pass =
        std::any_of(within.begin(), within.end(), [&](const PlannedBarrier& w) {
          return w.before_node == b.before_node && w.buffer == b.buffer &&
                 w.src_stage == b.src_stage && w.src_access == b.src_access;
        });
    b.across_replays = !same_in_first_pass;
  }
  // The host reads mapped buffers after the run: make the last writes visible to it.
  for (const auto& [buffer, st] : state) {
    if (st.write_stage != 0 && buffer->host_visible()) {
      PlannedBarrier b;
      b.before_node = nodes_.size();
      b.buffer = buffer->name();
      b.handle = buffer->handle();
      b.hazard = Hazard::ReadAfterWrite;
      b.src_stage = st.write_stage;
      b.dst_stage = VK_PIPELINE_STAGE_HOST_BIT;
      b.src_access = st.write_access;
      b.dst_access = VK_ACCESS_HOST_READ_BIT;
      barriers_.push_back(b);
    }
  }
}

void Graph::create_descriptors() {
  std::uint32_t sets = 0;
  std::uint32_t descriptors = 0;
  for (const Node& node : nodes_) {
    if (node.kernel_) {
      ++sets;
      descriptors += node.kernel_->desc().storage_buffers;
    }
  }
  if (sets == 0) {
    return;
  }
  VkDevice device = context_->device();
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, std::max(descriptors, 1u)};
  VkDescriptorPoolCreateInfo pool_info{};
  pool_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  pool_info.maxSets = sets;
  pool_info.poolSizeCount = 1;
  pool_info.pPoolSizes = &size;
  check(vkCreateDescriptorPool(device, &pool_info, nullptr, &descriptor_pool_),
        "graph '" + name_ + "': vkCreateDescriptorPool");
  for (Node& node : nodes_) {
    if (!node.kernel_) {
      continue;
    }
    VkDescriptorSetLayout layout = node.kernel_->set_layout();
    VkDescriptorSetAllocateInfo alloc{};
    alloc.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    alloc.descriptorPool = descriptor_pool_;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &layout;
    check(vkAllocateDescriptorSets(device, &alloc, &node.set_),
          "graph '" + name_ + "': vkAllocateDescriptorSets");
    // Reserved up front: each write points at its info.
    std::vector<VkDescriptorBufferInfo> infos;
    infos.reserve(node.uses_.size());
    std::vector<VkWriteDescriptorSet> writes_;
    for (const Node::Use& use : node.uses_) {
      if (use.binding == Node::kIndirectArgs) {
        continue;
      }
      infos.push_back({use.buffer->handle(), 0, VK_WHOLE_SIZE});
      VkWriteDescriptorSet& w = writes_.emplace_back();
      w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      w.dstSet = node.set_;
      w.dstBinding = use.binding;
      w.descriptorCount = 1;
      w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      w.pBufferInfo = &infos.back();
    }
    vkUpdateDescriptorSets(device, static_cast<std::uint32_t>(writes_.size()), writes_.data(), 0,
                           nullptr);
  }
}

void Graph::record() {
  if (recorded_) {
    return;
  }
  if (nodes_.empty()) {
    throw Error("graph '" + name_ + "' has no nodes");
  }
  for (Node& node : nodes_) {
    if (node.kernel_) {
      const KernelDesc& desc = node.kernel_->desc();
      const auto bound = static_cast<std::size_t>(
          std::count_if(node.uses_.begin(), node.uses_.end(),
                        [](const Node::Use& u) { return u.binding != Node::kIndirectArgs; }));
      if (bound != desc.storage_buffers) {
        throw Error("graph '" + name_ + "', node '" + node.name_ + "': binds " +
                    std::to_string(bound) + " of the " + std::to_string(desc.storage_buffers) +
                    " buffers kernel '" + node.kernel_->name() + "' needs");
      }
      if (node.push_.size() != desc.push_constant_bytes) {
        throw Error("graph '" + name_ + "', node '" + node.name_ + "': " +
                    std::to_string(node.push_.size()) + " bytes of push constants, kernel '" +
                    node.kernel_->name() + "' takes " + std::to_string(desc.push_constant_bytes));
      }
    }
    node.recorded_ = true;
  }
  recorded_ = true;
  plan_barriers();
  create_descriptors();

  VkDevice device = context_->device();
  const bool timestamps = context_->info().timestamps;
  const auto query_count = static_cast<std::uint32_t>(2 * nodes_.size());
  if (timestamps) {
    VkQueryPoolCreateInfo query_info{};
    query_info.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
    query_info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    query_info.queryCount = query_count;
    check(vkCreateQueryPool(device, &query_info, nullptr, &query_pool_),
          "graph '" + name_ + "': vkCreateQueryPool");
  }

  VkCommandBufferAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  alloc.commandPool = context_->command_pool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  check(vkAllocateCommandBuffers(device, &alloc, &command_buffer_),
        "graph '" + name_ + "': vkAllocateCommandBuffers");
  record_commands();
  node_ms_.assign(nodes_.size(), {});
}

// Records the nodes and their barriers into the command buffer, anew (the last run has ended).
void Graph::record_commands() {
  const bool timestamps = query_pool_ != VK_NULL_HANDLE;
  const auto query_count = static_cast<std::uint32_t>(2 * nodes_.size());
  check(vkResetCommandBuffer(command_buffer_, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  check(vkBeginCommandBuffer(command_buffer_, &begin), "vkBeginCommandBuffer");

  std::vector<std::vector<const PlannedBarrier*>> before(nodes_.size() + 1);
  for (const PlannedBarrier& b : barriers_) {
    before[b.before_node].push_back(&b);
  }

  VkCommandBuffer cmd = command_buffer_;
  if (timestamps) {
    vkCmdResetQueryPool(cmd, query_pool_, 0, query_count);
  }
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& node = nodes_[i];
    record_barriers(cmd, before[i]);
    if (timestamps) {
      vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, query_pool_,
                          static_cast<std::uint32_t>(2 * i));
    }
    if (node.kernel_) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, node.kernel_->pipeline());
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, node.kernel_->layout(), 0, 1,
                              &node.set_, 0, nullptr);
      if (!node.push_.empty()) {
        vkCmdPushConstants(cmd, node.kernel_->layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                           static_cast<std::uint32_t>(node.push_.size()), node.push_.data());
      }
      if (node.indirect()) {
        vkCmdDispatchIndirect(cmd, node.indirect_args_->handle(), node.indirect_offset_);
      } else {
        vkCmdDispatch(cmd, node.groups_.x, node.groups_.y, node.groups_.z);
      }
    } else {
      const Node::Use& src = node.uses_[0];
      const Node::Use& dst = node.uses_[1];
      VkBufferCopy region{0, node.copy_offset_, src.buffer->size()};
      vkCmdCopyBuffer(cmd, src.buffer->handle(), dst.buffer->handle(), 1, &region);
    }
    if (timestamps) {
      vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, query_pool_,
                          static_cast<std::uint32_t>(2 * i + 1));
    }
  }
  record_barriers(cmd, before[nodes_.size()]);
  check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
  commands_stale_ = false;
}

void Graph::set_groups(const Node& node, Groups groups) {
  const auto it =
      std::find_if(nodes_.begin(), nodes_.end(), [&](const Node& n) { return &n == &node; });
  if (it == nodes_.end() || !it->kernel_) {
    throw Error("graph '" + name_ + "': node '" + node.name() + "' is no dispatch of this graph");
  }
  if (it->indirect()) {
    throw Error("graph '" + name_ + "': node '" + node.name() +
                "' is an indirect dispatch; the device sets its workgroups");
  }
  check_groups(it->name_, groups);
  if (it->groups_.x != groups.x || it->groups_.y != groups.y || it->groups_.z != groups.z) {
    it->groups_ = groups;
    commands_stale_ = recorded_;
  }
}

void Graph::run() {
  record();
  if (commands_stale_) {
    record_commands();
  }
  context_->submit_and_wait(command_buffer_);
  ++runs_;
  if (!query_pool_) {
    return;
  }
  std::vector<std::uint64_t> ticks(2 * nodes_.size());
  check(vkGetQueryPoolResults(
            context_->device(), query_pool_, 0, static_cast<std::uint32_t>(ticks.size()),
            ticks.size() * sizeof(std::uint64_t), ticks.data(), sizeof(std::uint64_t),
            VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
        "graph '" + name_ + "': vkGetQueryPoolResults");
  const double ms_per_tick = context_->info().timestamp_period_ns * 1e-6;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const std::uint64_t begin = ticks[2 * i];
    const std::uint64_t end = ticks[2 * i + 1];
    const double ms = end >= begin ? static_cast<double>(end - begin) * ms_per_tick : 0.0;
    NodeHistory& h = node_ms_[i];
    if (h.recent.size() < kMedianWindow) {
      h.recent.push_back(ms);
    } else {
      h.recent[h.next] = ms;
    }
    h.next = (h.next + 1) % kMedianWindow;
    h.last_ms = ms;
    h.total_ms += ms;
    ++h.runs;
  }
}

std::vector<NodeTiming> Graph::timings() const {
  std::vector<NodeTiming> out;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    NodeTiming t;
    t.name = nodes_[i].name();
    if (i < node_ms_.size() && node_ms_[i].runs > 0) {
      const NodeHistory& h = node_ms_[i];
      t.last_ms = h.last_ms;
      t.median_ms = util::median(h.recent);
      t.total_ms = h.total_ms;
      t.runs = h.runs;
    }
    out.push_back(t);
  }
  return out;
}

double Graph::last_run_ms() const {
  double total = 0;
  for (const NodeHistory& h : node_ms_) {
    total += h.last_ms;
  }
  return total;
}

TierTraffic Graph::traffic() const {
  TierTraffic total;
  for (const Node& node : nodes_) {
    const TierTraffic t = node.traffic();
    for (std::size_t i = 0; i < total.bytes.size(); ++i) {
      total.bytes[i] += t.bytes[i];
    }
  }
  return total;
}

}  // namespace vkslam::vk
