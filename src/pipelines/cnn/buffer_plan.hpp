#pragma once
// Which activation tensors may share a device buffer: the seed's ping-pong buffers, generalised
// to any graph. A tensor lives from the step that writes it to the last step that reads it; two
// tensors share a buffer only when their lives do not overlap and they are in the same pool (for
// example the same memory tier). Both CNN runtimes plan their activations with it.
#include <cstddef>
#include <limits>
#include <vector>

namespace vkslam::cnn {

inline constexpr int kLivesToTheEnd = std::numeric_limits<int>::max();

struct LiveTensor {
  int first_step = 0;  // the step that writes it
  int last_step = 0;   // the last step that reads it (first_step if none; kLivesToTheEnd to pin)
  std::size_t bytes = 0;
  int pool = 0;
};

struct BufferPlan {
  std::vector<int> buffer_of;  // per tensor, its buffer
  std::vector<std::size_t> buffer_bytes;
  std::vector<int> buffer_pool;
};

// Greedy in step order: a tensor takes the largest free buffer of its pool, or a new one; a
// buffer is free again after the step that last reads its tensor. A step's inputs and outputs
// never share a buffer.
BufferPlan plan_buffers(const std::vector<LiveTensor>& tensors);

}  // namespace vkslam::cnn
