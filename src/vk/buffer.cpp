#include "vk/buffer.hpp"

#include <cstring>
#include <utility>

#include "util/error.hpp"
#include "vk/check.hpp"
#include "vk/context.hpp"

namespace vkslam::vk {
namespace {

std::string mib(std::size_t bytes) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return text;
}

// Makes transfers and shader accesses on either side of a staging copy ordered with each other.
void full_barrier(VkCommandBuffer cmd) {
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                       0, 1, &barrier, 0, nullptr, 0, nullptr);
}

}  // namespace

const char* tier_name(Tier tier) {
  switch (tier) {
    case Tier::Dram:
      return "Dram";
    case Tier::Bram:
      return "Bram";
    case Tier::Channel:
      return "Channel";
    case Tier::Host:
      return "Host";
  }
  return "?";
}

Buffer::Buffer(Context& context, std::string name, std::size_t size_bytes, Tier tier)
    : context_(&context), name_(std::move(name)), size_(size_bytes), tier_(tier) {
  const DeviceInfo& info = context.info();
  const std::string what = "buffer '" + name_ + "' (" + mib(size_) + ", " + tier_name(tier) + ")";
  if (tier == Tier::Bram) {
    throw Error(what +
                ": the Bram tier is workgroup shared memory, declared on a node with "
                "Node::bram(), not a buffer");
  }
  if (size_ == 0) {
    throw Error(what + ": size is zero");
  }
  constexpr const char* lower = "; lower the image size, volume resolution or network size";
  if (size_ > info.max_storage_buffer_range) {
    throw Error(what + ": larger than this device's maxStorageBufferRange (" +
                mib(info.max_storage_buffer_range) + ")" + lower);
  }
  if (tier != Tier::Host && info.device_local_bytes > 0) {
    if (size_ > info.device_local_bytes) {
      throw Error(what + ": larger than this device's memory (" + mib(info.device_local_bytes) +
                  ")" + lower);
    }
    const LiveObjects& live = context.live();
    if (live.device_bytes + size_ > info.device_local_bytes) {
      throw Error(what + ": with the " + mib(live.device_bytes) + " the other " +
                  std::to_string(live.buffers) + " buffers hold, more than this device's memory (" +
                  mib(info.device_local_bytes) + ")" + lower);
    }
  }

  VkBufferCreateInfo create{};
  create.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  create.size = size_;
  // Any buffer may hold the workgroup counts of an indirect dispatch (Graph::dispatch_indirect).
  create.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                 VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
  create.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  if (const VkResult created = vkCreateBuffer(context.device(), &create, nullptr, &buffer_);
      created != VK_SUCCESS) {
    buffer_ = VK_NULL_HANDLE;
    check(created, what + ": vkCreateBuffer");
  }

  VkMemoryRequirements requirements{};
  vkGetBufferMemoryRequirements(context.device(), buffer_, &requirements);
  std::optional<std::uint32_t> type;
  if (tier == Tier::Host) {
    type = context.find_memory_type(
        requirements.memoryTypeBits,
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
        VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
  } else {
    type =
        context.find_memory_type(requirements.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (!type) {
      type = context.find_memory_type(requirements.memoryTypeBits, 0);
    }
  }
  if (!type) {
    release();
    throw Error(what + ": no suitable memory type on " + info.name);
  }

  VkMemoryAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  alloc.allocationSize = requirements.size;
  alloc.memoryTypeIndex = *type;
  const VkResult result = vkAllocateMemory(context.device(), &alloc, nullptr, &memory_);
  if (result != VK_SUCCESS) {
    memory_ = VK_NULL_HANDLE;
    release();
    check(result, what + " on " + info.name);
  }
  LiveObjects& live = context.live();
  ++live.buffers;
  (tier == Tier::Host ? live.host_bytes : live.device_bytes) += size_;
  try {  // the destructor does not run for a constructor that throws
    check(vkBindBufferMemory(context.device(), buffer_, memory_, 0), what + ": vkBindBufferMemory");
    const VkMemoryPropertyFlags flags = context.memory_type_flags(*type);
    const bool may_map = tier == Tier::Host || !context.force_staging();
    if (may_map && (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) &&
        (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)) {
      check(vkMapMemory(context.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_),
            what + ": vkMapMemory");
    }
  } catch (...) {
    release();
    throw;
  }
}

Buffer::~Buffer() {
  release();
}

Buffer::Buffer(Buffer&& other) noexcept {
  *this = std::move(other);
}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    release();
    context_ = std::exchange(other.context_, nullptr);
    name_ = std::move(other.name_);
    size_ = std::exchange(other.size_, 0);
    tier_ = other.tier_;
    buffer_ = std::exchange(other.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(other.memory_, VK_NULL_HANDLE);
    mapped_ = std::exchange(other.mapped_, nullptr);
  }
  return *this;
}

void Buffer::release() {
  if (context_ == nullptr) {
    return;
  }
  if (buffer_) {
    vkDestroyBuffer(context_->device(), buffer_, nullptr);
  }
  if (memory_) {
    vkFreeMemory(context_->device(), memory_, nullptr);
    LiveObjects& live = context_->live();
    --live.buffers;
    (tier_ == Tier::Host ? live.host_bytes : live.device_bytes) -= size_;
  }
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
}

void Buffer::check_range(std::size_t bytes, std::size_t offset, const char* what) const {
  if (offset > size_ || bytes > size_ - offset) {
    throw Error("buffer '" + name_ + "': " + what + " of " + std::to_string(bytes) +
                " bytes at offset " + std::to_string(offset) + " exceeds its " +
                std::to_string(size_) + " bytes");
  }
}

void Buffer::upload(const void* data, std::size_t bytes, std::size_t offset) {
  check_range(bytes, offset, "upload");
  if (bytes == 0) {
    return;
  }
  if (mapped_) {
    std::memcpy(static_cast<std::uint8_t*>(mapped_) + offset, data, bytes);
    return;
  }
  Buffer staging(*context_, name_ + " (staging)", bytes, Tier::Host);
  std::memcpy(staging.mapped(), data, bytes);
  context_->submit_now([&](VkCommandBuffer cmd) {
    full_barrier(cmd);
    VkBufferCopy region{0, offset, bytes};
    vkCmdCopyBuffer(cmd, staging.handle(), buffer_, 1, &region);
    full_barrier(cmd);
  });
}

void Buffer::download(void* data, std::size_t bytes, std::size_t offset) const {
  check_range(bytes, offset, "download");
  if (bytes == 0) {
    return;
  }
  if (mapped_) {
    std::memcpy(data, static_cast<const std::uint8_t*>(mapped_) + offset, bytes);
    return;
  }
  Buffer staging(*context_, name_ + " (staging)", bytes, Tier::Host);
  context_->submit_now([&](VkCommandBuffer cmd) {
    full_barrier(cmd);
    VkBufferCopy region{offset, 0, bytes};
    vkCmdCopyBuffer(cmd, buffer_, staging.handle(), 1, &region);
    VkMemoryBarrier to_host{};
    to_host.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
    to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                         &to_host, 0, nullptr, 0, nullptr);
  });
  std::memcpy(data, staging.mapped(), bytes);
}

void Buffer::fill(std::uint32_t word) {
  if (mapped_ && size_ % 4 == 0) {
    auto* words = static_cast<std::uint32_t*>(mapped_);
    for (std::size_t i = 0; i < size_ / 4; ++i) {
      words[i] = word;
    }
    return;
  }
  context_->submit_now([&](VkCommandBuffer cmd) {
    full_barrier(cmd);
    vkCmdFillBuffer(cmd, buffer_, 0, VK_WHOLE_SIZE, word);
    full_barrier(cmd);
  });
}

}  // namespace vkslam::vk
