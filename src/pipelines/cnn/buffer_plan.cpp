#include "pipelines/cnn/buffer_plan.hpp"

#include <algorithm>
#include <numeric>

#include "util/error.hpp"

namespace vkslam::cnn {

BufferPlan plan_buffers(const std::vector<LiveTensor>& tensors) {
  std::vector<int> order(tensors.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return tensors[a].first_step < tensors[b].first_step; });
  BufferPlan plan;
  plan.buffer_of.assign(tensors.size(), -1);
  std::vector<int> busy_until;  // per buffer: the last step of its tensor
  for (int t : order) {
    const LiveTensor& tensor = tensors[t];
    if (tensor.last_step < tensor.first_step) {
      throw Error("CNN buffer plan: tensor " + std::to_string(t) + " is read before it is written");
    }
    int chosen = -1;
    for (std::size_t b = 0; b < plan.buffer_bytes.size(); ++b) {
      if (plan.buffer_pool[b] != tensor.pool || busy_until[b] >= tensor.first_step) {
        continue;
      }
      if (chosen < 0 || plan.buffer_bytes[b] > plan.buffer_bytes[chosen]) {
        chosen = static_cast<int>(b);
      }
    }
    if (chosen < 0) {
      chosen = static_cast<int>(plan.buffer_bytes.size());
      plan.buffer_bytes.push_back(0);
      plan.buffer_pool.push_back(tensor.pool);
      busy_until.push_back(0);
    }
    plan.buffer_bytes[chosen] = std::max(plan.buffer_bytes[chosen], tensor.bytes);
    busy_until[chosen] = tensor.last_step;
    plan.buffer_of[t] = chosen;
  }
  return plan;
}

}  // namespace vkslam::cnn
