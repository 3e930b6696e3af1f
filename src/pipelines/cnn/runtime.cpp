#include "pipelines/cnn/runtime.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "pipelines/cnn/buffer_plan.hpp"
#include "util/error.hpp"
#include "vk/limits.hpp"

namespace vkslam::cnn {
namespace {

constexpr std::uint32_t kLocal = 64;        // invocations a workgroup (8 lanes x 8 on lavapipe)
constexpr std::uint32_t kGridWidth = 4096;  // workgroups along x before the grid wraps

std::size_t tensor_bytes(const Tensor& t) {
  return static_cast<std::size_t>(t.shape.elements()) * sizeof(float);
}

int next_power_of_two(int v) {
  int p = 1;
  while (p < v) {
    p *= 2;
  }
  return p;
}

bool square_pool(const Layer& l) {
  return l.kernel_h == l.kernel_w && l.stride_h == l.kernel_h && l.stride_w == l.kernel_w &&
         l.pad_top == 0 && l.pad_left == 0 && l.pad_bottom == 0 && l.pad_right == 0 &&
         l.dilation_h == 1 && l.dilation_w == 1;
}

struct Uses {
  std::vector<std::vector<int>> readers;  // per tensor, the layers that read it
  std::vector<int> producer;              // per tensor, the layer that writes it, or -1
  std::vector<bool> network_output;
};

Uses find_uses(const Network& network) {
  Uses uses;
  uses.readers.resize(network.tensors.size());
  uses.producer.assign(network.tensors.size(), -1);
  uses.network_output.assign(network.tensors.size(), false);
  for (std::size_t l = 0; l < network.layers.size(); ++l) {
    for (int t : network.layers[l].inputs) {
      uses.readers[t].push_back(static_cast<int>(l));
    }
    for (int t : network.layers[l].outputs) {
      uses.producer[t] = static_cast<int>(l);
    }
  }
  for (int t : network.outputs) {
    uses.network_output[t] = true;
  }
  return uses;
}

// The layer that alone reads tensor t, or -1.
int only_reader(const Uses& uses, int t) {
  if (uses.network_output[t] || uses.readers[t].size() != 1) {
    return -1;
  }
  return uses.readers[t][0];
}

struct ModeMatch {
  PipelineMode mode = PipelineMode::Conv;
  int pool = -1;
  int unpool = -1;
};

// How convolution layer `l` attaches to the pooling after it (modes 01, 11) or to the
// unpooling after it (mode 10); 00 otherwise.
ModeMatch match_mode(const Network& network, const Uses& uses, int l) {
  const Layer& conv = network.layers[l];
  ModeMatch match;
  if (conv.type != OpType::Conv) {
    return match;
  }
  const int t = conv.outputs[0];
  const int next = only_reader(uses, t);
  if (next < 0) {
    return match;
  }
  const Layer& m = network.layers[next];
  if (m.type == OpType::MaxPool && square_pool(m) && m.outputs.size() == 2 && m.inputs[0] == t) {
    match.mode = PipelineMode::ConvPool;
    match.pool = next;
    const int values = m.outputs[0], indices = m.outputs[1];
    const int u = only_reader(uses, values);
    if (u >= 0 && only_reader(uses, indices) == u) {
      const Layer& unpool = network.layers[u];
      if (unpool.type == OpType::MaxUnpool && unpool.inputs[0] == values &&
          unpool.inputs[1] == indices && square_pool(unpool) && unpool.kernel_h == m.kernel_h &&
          network.tensors[unpool.outputs[0]].shape == network.tensors[t].shape) {
        match.mode = PipelineMode::ConvPoolUnpool;
        match.unpool = u;
      }
    }
    return match;
  }
  if (m.type == OpType::MaxUnpool && m.inputs[0] == t && square_pool(m)) {
    const int pool = uses.producer[m.inputs[1]];
    if (pool >= 0) {
      const Layer& p = network.layers[pool];
      if (p.type == OpType::MaxPool && square_pool(p) && p.kernel_h == m.kernel_h &&
          p.outputs.size() == 2 && p.outputs[1] == m.inputs[1] &&
          network.tensors[p.inputs[0]].shape == network.tensors[m.outputs[0]].shape) {
        match.mode = PipelineMode::ConvUnpool;
        match.unpool = next;
      }
    }
  }
  return match;
}

vk::KernelDesc elementwise_desc(const std::string& shader, std::uint32_t buffers) {
  vk::KernelDesc desc;
  desc.shader = "cnn/" + shader;
  desc.storage_buffers = buffers;
  desc.workgroup_invocations = kLocal;
  desc.spec.set(0, kLocal);
  return desc;
}

}  // namespace

const char* schedule_name(Schedule schedule) {
  return schedule == Schedule::Fused ? "fused" : "layer-by-layer";
}

const char* mode_code(PipelineMode mode) {
  switch (mode) {
    case PipelineMode::Conv:
      return "00";
    case PipelineMode::ConvPool:
      return "01";
    case PipelineMode::ConvUnpool:
      return "10";
    case PipelineMode::ConvPoolUnpool:
      return "11";
  }
  return "??";
}

struct NetworkRuntime::Slot {
  vk::Tier tier = vk::Tier::Dram;
  std::size_t bytes = 0;
  vk::Buffer buffer;
};

NetworkRuntime::NetworkRuntime(vk::Context& context, Network network, RuntimeOptions options)
    : context_(&context), network_(std::move(network)), options_(options) {
  if (options_.conv_channel_tile < 1 || options_.conv_pixel_tile < 1) {
    throw Error("CNN runtime: the convolution tile must be positive");
  }
  infer_shapes(network_);
  if (options_.fold_batch_norm) {
    fold_batch_norm(network_);
    infer_shapes(network_);
  }
  if (network_.inputs.empty() || network_.outputs.empty()) {
    throw Error("CNN runtime: network '" + network_.name + "' has no inputs or no outputs");
  }
  plan_steps();
  allocate();
  build();
}

NetworkRuntime::~NetworkRuntime() = default;

void NetworkRuntime::plan_steps() {
  const Uses uses = find_uses(network_);
  tensor_channel_.assign(network_.tensors.size(), false);
  std::vector<bool> taken(network_.layers.size(), false);
  for (std::size_t l = 0; l < network_.layers.size(); ++l) {
    if (taken[l]) {
      continue;
    }
    const Layer& layer = network_.layers[l];
    Step step;
    step.layers.push_back(static_cast<int>(l));
    step.name = "cnn/" + std::string(op_name(layer.type)) + " " + layer.name;
    if (layer.type == OpType::Conv || layer.type == OpType::FullyConnected) {
      const Tensor& w = network_.tensors[layer.inputs[1]];
      const Tensor& y = network_.tensors[layer.outputs[0]];
      step.flops = 2.0 * double(w.shape.elements()) * double(y.shape.h) * y.shape.w;
    }
    if (layer.type == OpType::Conv) {
      step.convolution = true;
      const ModeMatch match = match_mode(network_, uses, static_cast<int>(l));
      step.mode = match.mode;
      if (match.mode == PipelineMode::ConvPool || match.mode == PipelineMode::ConvPoolUnpool) {
        tensor_channel_[layer.outputs[0]] = true;
      }
      if (match.mode == PipelineMode::ConvPoolUnpool) {
        for (int t : network_.layers[match.pool].outputs) {
          tensor_channel_[t] = true;
        }
      }
      if (match.mode == PipelineMode::ConvUnpool) {
        tensor_channel_[layer.outputs[0]] = true;
      }
      if (options_.schedule == Schedule::Fused && match.mode != PipelineMode::Conv) {
        for (int part : {match.pool, match.unpool}) {
          if (part < 0) {
            continue;
          }
          step.layers.push_back(part);
          taken[part] = true;
          step.name += " + " + std::string(op_name(network_.layers[part].type)) + " " +
                       network_.layers[part].name;
        }
        step.name = "cnn/mode" + std::string(mode_code(match.mode)) + " " +
                    step.name.substr(std::string("cnn/Conv ").size());
      }
    }
    steps_.push_back(std::move(step));
  }
}

std::string NetworkRuntime::mode_sequence() const {
  std::string out;
  for (const Step& step : steps_) {
    if (!step.convolution) {
      continue;
    }
    if (!out.empty()) {
      out += "-";
    }
    out += mode_code(step.mode);
  }
  return out;
}

void NetworkRuntime::allocate() {
  const std::size_t n = network_.tensors.size();
  tensor_slot_.assign(n, -1);
  tensor_input_.assign(n, -1);
  for (std::size_t i = 0; i < network_.inputs.size(); ++i) {
    tensor_input_[network_.inputs[i]] = static_cast<int>(i);
  }
  // Per step, the tensors it reads from and writes to memory (a fused step's inner tensors stay
  // in registers).
  std::vector<std::vector<int>> reads(steps_.size()), writes(steps_.size());
  std::vector<int> last_read(n, -1);
  for (std::size_t s = 0; s < steps_.size(); ++s) {
    std::vector<int> inner;
    for (int l : steps_[s].layers) {
      for (int t : network_.layers[l].inputs) {
        if (network_.tensors[t].constant) {
          continue;
        }
        if (std::find(inner.begin(), inner.end(), t) != inner.end()) {
          continue;
        }
        reads[s].push_back(t);
        last_read[t] = static_cast<int>(s);
      }
      for (int t : network_.layers[l].outputs) {
        inner.push_back(t);
      }
    }
    const Step& step = steps_[s];
    if (step.layers.size() == 1) {
      writes[s] = network_.layers[step.layers[0]].outputs;
    } else if (step.mode == PipelineMode::ConvPool) {
      writes[s] = network_.layers[step.layers[1]].outputs;
    } else {
      writes[s] = network_.layers[step.layers.back()].outputs;
    }
  }
  std::vector<bool> network_output(n, false);
  for (int t : network_.outputs) {
    network_output[t] = true;
  }
  std::vector<LiveTensor> lives;
  std::vector<int> live_tensor;  // per life, its tensor
  for (std::size_t s = 0; s < steps_.size(); ++s) {
    for (int t : writes[s]) {
      if (tensor_slot_[t] >= 0 || tensor_input_[t] >= 0) {
        throw Error("CNN runtime: tensor '" + network_.tensors[t].name +
                    "' is written by more than one layer");
      }
      LiveTensor life;
      life.first_step = static_cast<int>(s);
      life.last_step = std::max(life.first_step, last_read[t]);
      if (network_output[t] || options_.keep_all_tensors) {
        life.last_step = kLivesToTheEnd;
      }
      life.bytes = tensor_bytes(network_.tensors[t]);
      life.pool = tensor_channel_[t] ? 1 : 0;
      tensor_slot_[t] = static_cast<int>(lives.size());  // marks it written
      lives.push_back(life);
      live_tensor.push_back(t);
    }
  }
  const BufferPlan plan = plan_buffers(lives);
  for (std::size_t i = 0; i < lives.size(); ++i) {
    tensor_slot_[live_tensor[i]] = plan.buffer_of[i];
  }
  for (std::size_t k = 0; k < plan.buffer_bytes.size(); ++k) {
    slots_.push_back(std::make_unique<Slot>());
    slots_.back()->tier = plan.buffer_pool[k] == 1 ? vk::Tier::Channel : vk::Tier::Dram;
    slots_.back()->bytes = plan.buffer_bytes[k];
  }
  check_device_fits();
  for (int input : network_.inputs) {
    const Tensor& t = network_.tensors[input];
    inputs_.emplace_back(*context_, "cnn input " + t.name,
                         std::max<std::size_t>(4, tensor_bytes(t)), vk::Tier::Host);
  }
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    Slot& slot = *slots_[k];
    slot.buffer = vk::Buffer(
        *context_, "cnn activations " + std::to_string(k) + " (" + vk::tier_name(slot.tier) + ")",
        std::max<std::size_t>(4, slot.bytes), slot.tier);
  }
  for (int t : network_.outputs) {
    if (tensor_slot_[t] < 0 && tensor_input_[t] < 0) {
      throw Error("CNN runtime: output '" + network_.tensors[t].name + "' is never written");
    }
  }
}

void NetworkRuntime::check_device_fits() const {
  std::uint64_t largest = 0;
  std::uint64_t total = 0;
  for (int input : network_.inputs) {
    largest = std::max<std::uint64_t>(largest, tensor_bytes(network_.tensors[input]));
  }
  for (const auto& slot : slots_) {
    largest = std::max<std::uint64_t>(largest, slot->bytes);
    total += slot->bytes;
  }
  for (const Tensor& t : network_.tensors) {
    if (t.constant) {
      largest = std::max<std::uint64_t>(largest, t.data.size() * 4);
      total += t.data.size() * 4;
    }
  }
  std::string input = "its input";
  if (!network_.inputs.empty()) {
    const Tensor& t = network_.tensors[network_.inputs[0]];
    input = "its input '" + t.name + "' (" + std::to_string(t.shape.n) + "x" +
            std::to_string(t.shape.c) + "x" + std::to_string(t.shape.h) + "x" +
            std::to_string(t.shape.w) + ")";
  }
  vk::require_memory(*context_, "CNN network '" + network_.name + "'", largest, total,
                     "lower " + input + " or the layers' channel counts");
}

vk::Buffer& NetworkRuntime::buffer_of(int tensor) {
  if (tensor_input_[tensor] >= 0) {
    return inputs_[tensor_input_[tensor]];
  }
  if (tensor_slot_[tensor] < 0) {
    throw Error("CNN runtime: tensor '" + network_.tensors[tensor].name + "' has no buffer");
  }
  return slots_[tensor_slot_[tensor]]->buffer;
}

const vk::Kernel& NetworkRuntime::make_kernel(vk::KernelDesc desc) {
  kernels_.push_back(std::make_unique<vk::Kernel>(*context_, std::move(desc)));
  return *kernels_.back();
}

void NetworkRuntime::build() {
  graph_ = std::make_unique<vk::Graph>(*context_, "cnn " + network_.name);
  for (const Step& step : steps_) {
    const OpType type = network_.layers[step.layers[0]].type;
    if (type == OpType::Conv || type == OpType::FullyConnected) {
      add_conv_step(step);
    } else {
      add_layer_step(step);
    }
  }
  graph_->record();
}

void NetworkRuntime::add_conv_step(const Step& step) {
  const Layer& conv = network_.layers[step.layers[0]];
  const bool fc = conv.type == OpType::FullyConnected;
  const Tensor& x = network_.tensors[conv.inputs[0]];
  const Tensor& w = network_.tensors[conv.inputs[1]];
  const Tensor& y = network_.tensors[conv.outputs[0]];
  const int groups = fc ? 1 : conv.groups;
  const int c_in = fc ? static_cast<int>(x.shape.elements()) : x.shape.c;
  const int icg = c_in / groups, c_out = y.shape.c, ocg = c_out / groups;
  const int kh = fc ? 1 : conv.kernel_h, kw = fc ? 1 : conv.kernel_w;
  const int ih = fc ? 1 : x.shape.h, iw = fc ? 1 : x.shape.w;
  const int oh = y.shape.h, ow = y.shape.w;
  const int oct = std::min(options_.conv_channel_tile, next_power_of_two(ocg));
  const int blocks = (ocg + oct - 1) / oct;
  const int pool = step.layers.size() > 1 ? network_.layers[step.layers[1]].kernel_h : 1;
  const int px = step.mode == PipelineMode::ConvPool || step.mode == PipelineMode::ConvPoolUnpool
                     ? pool * std::max(1, options_.conv_pixel_tile / pool)
                     : options_.conv_pixel_tile;

  // Packed weights and bias (cnn_conv.glsl gives the layout), zero past each group's channels.
  const std::size_t total_blocks = std::size_t(groups) * blocks;
  const int ocs = (oct + 3) / 4 * 4;  // the vec4-padded channel stride of the packing
  std::vector<float> packed(total_blocks * kh * kw * icg * ocs, 0.0f);
  std::vector<float> bias(total_blocks * oct, 0.0f);
  const bool has_bias = conv.inputs.size() > 2;
  for (int g = 0; g < groups; ++g) {
    for (int b = 0; b < blocks; ++b) {
      const std::size_t block = std::size_t(g) * blocks + b;
      for (int o = 0; o < oct; ++o) {
        const int c = b * oct + o;
        if (c >= ocg) {
          continue;
        }
        const int oc = g * ocg + c;
        if (has_bias) {
          bias[block * oct + o] = network_.tensors[conv.inputs[2]].data[oc];
        }
        for (int ky = 0; ky < kh; ++ky) {
          for (int kx = 0; kx < kw; ++kx) {
            for (int ic = 0; ic < icg; ++ic) {
              packed[((((block * kh + ky) * kw + kx) * icg + ic) * ocs) + o] =
                  w.data[((std::size_t(oc) * icg + ic) * kh + ky) * kw + kx];
            }
          }
        }
      }
    }
  }
  constants_.emplace_back(*context_, "cnn weights " + conv.name, packed.size() * 4, vk::Tier::Dram);
  vk::Buffer& weight_buffer = constants_.back();
  weight_buffer.upload(std::span<const float>(packed));
  constants_.emplace_back(*context_, "cnn bias " + conv.name, bias.size() * 4, vk::Tier::Dram);
  vk::Buffer& bias_buffer = constants_.back();
  bias_buffer.upload(std::span<const float>(bias));

  vk::KernelDesc desc;
  desc.workgroup_invocations = kLocal;
  desc.spec.set(0, kLocal)
      .set(1, icg)
      .set(2, ih)
      .set(3, iw)
      .set(4, ocg)
      .set(5, oh)
      .set(6, ow)
      .set(7, kh)
      .set(8, kw)
      .set(9, fc ? 1 : conv.stride_h)
      .set(10, fc ? 1 : conv.stride_w)
      .set(11, fc ? 0 : conv.pad_top)
      .set(12, fc ? 0 : conv.pad_left)
      .set(13, fc ? 1 : conv.dilation_h)
      .set(14, fc ? 1 : conv.dilation_w)
      .set(15, blocks)
      .set(16, static_cast<int>(conv.activation))
      .set(17, oct)
      .set(18, px);
  int tiles = 0;
  const Layer* pool_layer = step.layers.size() > 1 ? &network_.layers[step.layers[1]] : nullptr;
  const Layer* last = &network_.layers[step.layers.back()];
  switch (step.layers.size() == 1 ? PipelineMode::Conv : step.mode) {
    case PipelineMode::Conv:
      desc.shader = "cnn/conv";
      desc.storage_buffers = 4;
      tiles = oh * ((ow + px - 1) / px);
      break;
    case PipelineMode::ConvPool:
    case PipelineMode::ConvPoolUnpool: {
      const Shape pooled = network_.tensors[pool_layer->outputs[0]].shape;
      desc.shader = step.mode == PipelineMode::ConvPool ? "cnn/conv_pool" : "cnn/conv_pool_unpool";
      desc.storage_buffers = step.mode == PipelineMode::ConvPool ? 5 : 4;
      desc.spec.set(19, pool).set(20, pooled.h).set(21, pooled.w);
      const int pxp = px / pool;
      tiles = pooled.h * ((pooled.w + pxp - 1) / pxp);
      break;
    }
    case PipelineMode::ConvUnpool: {
      const Shape unpooled = network_.tensors[last->outputs[0]].shape;
      desc.shader = "cnn/conv_unpool";
      desc.storage_buffers = 5;
      desc.spec.set(19, last->kernel_h).set(20, unpooled.h).set(21, unpooled.w);
      tiles = oh * ((ow + px - 1) / px);
      break;
    }
  }
  const vk::Kernel& kernel = make_kernel(std::move(desc));
  vk::Node& node = graph_->dispatch(step.name, kernel,
                                    {vk::groups_for(static_cast<std::uint32_t>(tiles), kLocal),
                                     static_cast<std::uint32_t>(total_blocks), 1});
  node.read(0, buffer_of(conv.inputs[0]), tensor_bytes(x))
      .read(1, weight_buffer)
      .read(2, bias_buffer);
  if (step.layers.size() == 1) {
    node.write(3, buffer_of(conv.outputs[0]), tensor_bytes(y));
  } else if (step.mode == PipelineMode::ConvPool) {
    const Tensor& values = network_.tensors[pool_layer->outputs[0]];
    node.write(3, buffer_of(pool_layer->outputs[0]), tensor_bytes(values))
        .write(4, buffer_of(pool_layer->outputs[1]), tensor_bytes(values));
  } else if (step.mode == PipelineMode::ConvPoolUnpool) {
    node.write(3, buffer_of(last->outputs[0]), tensor_bytes(network_.tensors[last->outputs[0]]));
  } else {
    node.read(3, buffer_of(last->inputs[1]), tensor_bytes(network_.tensors[last->inputs[1]]))
        .write(4, buffer_of(last->outputs[0]), tensor_bytes(network_.tensors[last->outputs[0]]));
  }
}

void NetworkRuntime::add_layer_step(const Step& step) {
  const Layer& layer = network_.layers[step.layers[0]];
  const Tensor& x = network_.tensors[layer.inputs[0]];
  const Tensor& y = network_.tensors[layer.outputs[0]];
  // One invocation an element; past kGridWidth workgroups the grid wraps into rows (the
  // shaders index y * width + x), as devices allow only 65535 groups along an axis.
  const auto items = [](std::int64_t n) {
    const std::uint32_t groups = vk::groups_for(static_cast<std::uint32_t>(n), kLocal);
    return groups <= kGridWidth ? vk::Groups{groups, 1, 1}
                                : vk::Groups{kGridWidth, vk::groups_for(groups, kGridWidth), 1};
  };
  const auto constant = [&](const std::string& what,
                            const std::vector<float>& values) -> vk::Buffer& {
    constants_.emplace_back(*context_, "cnn " + what + " " + layer.name,
                            std::max<std::size_t>(4, values.size() * 4), vk::Tier::Dram);
    if (!values.empty()) {
      constants_.back().upload(std::span<const float>(values));
    }
    return constants_.back();
  };
  const int act = static_cast<int>(layer.activation);
  switch (layer.type) {
    case OpType::ConvTranspose: {
      const int groups = layer.groups;
      vk::KernelDesc desc = elementwise_desc("conv_transpose", 4);
      desc.spec.set(1, x.shape.c / groups)
          .set(2, x.shape.h)
          .set(3, x.shape.w)
          .set(4, y.shape.c / groups)
          .set(5, y.shape.h)
          .set(6, y.shape.w)
          .set(7, layer.kernel_h)
          .set(8, layer.kernel_w)
          .set(9, layer.stride_h)
          .set(10, layer.stride_w)
          .set(11, layer.pad_top)
          .set(12, layer.pad_left)
          .set(13, layer.dilation_h)
          .set(14, layer.dilation_w)
          .set(15, groups)
          .set(16, act);
      std::vector<float> bias(y.shape.c, 0.0f);
      if (layer.inputs.size() > 2) {
        bias = network_.tensors[layer.inputs[2]].data;
      }
      vk::Buffer& wb = constant("weights", network_.tensors[layer.inputs[1]].data);
      vk::Buffer& bb = constant("bias", bias);
      graph_->dispatch(step.name, make_kernel(std::move(desc)), items(y.shape.elements()))
          .read(0, buffer_of(layer.inputs[0]), tensor_bytes(x))
          .read(1, wb)
          .read(2, bb)
          .write(3, buffer_of(layer.outputs[0]), tensor_bytes(y));
      return;
    }
    case OpType::BatchNorm: {
      const int c = x.shape.c;
      std::vector<float> affine(2 * std::size_t(c));
      const auto& t = network_.tensors;
      for (int k = 0; k < c; ++k) {
        const double a = double(t[layer.inputs[1]].data[k]) /
                         std::sqrt(double(t[layer.inputs[4]].data[k]) + double(layer.epsilon));
        affine[k] = static_cast<float>(a);
        affine[c + k] = static_cast<float>(double(t[layer.inputs[2]].data[k]) -
                                           double(t[layer.inputs[3]].data[k]) * a);
      }
      vk::KernelDesc desc = elementwise_desc("batch_norm", 3);
      desc.spec.set(1, c).set(2, x.shape.h * x.shape.w).set(3, act);
      vk::Buffer& ab = constant("affine", affine);
      graph_->dispatch(step.name, make_kernel(std::move(desc)), items(y.shape.elements()))
          .read(0, buffer_of(layer.inputs[0]), tensor_bytes(x))
          .read(1, ab)
          .write(2, buffer_of(layer.outputs[0]), tensor_bytes(y));
      return;
    }
    case OpType::Activation: {
      vk::KernelDesc desc = elementwise_desc("activation", 2);
      desc.spec.set(1, static_cast<int>(y.shape.elements())).set(2, act);
      graph_->dispatch(step.name, make_kernel(std::move(desc)), items(y.shape.elements()))
          .read(0, buffer_of(layer.inputs[0]), tensor_bytes(x))
          .write(1, buffer_of(layer.outputs[0]), tensor_bytes(y));
      return;
    }
    case OpType::MaxPool:
    case OpType::AveragePool: {
      const bool max = layer.type == OpType::MaxPool;
      vk::KernelDesc desc = elementwise_desc(max ? "max_pool" : "average_pool", max ? 3 : 2);
      desc.spec.set(1, x.shape.c)
          .set(2, x.shape.h)
          .set(3, x.shape.w)
          .set(4, y.shape.h)
          .set(5, y.shape.w)
          .set(6, layer.kernel_h)
          .set(7, layer.kernel_w)
          .set(8, layer.stride_h)
          .set(9, layer.stride_w)
          .set(10, layer.pad_top)
          .set(11, layer.pad_left)
          .set(12, layer.dilation_h)
          .set(13, layer.dilation_w);
      if (!max) {
        desc.spec.set(14, layer.pad_bottom)
            .set(15, layer.pad_right)
            .set(16, static_cast<std::uint32_t>(layer.count_include_pad));
      }
      vk::Node& node =
          graph_->dispatch(step.name, make_kernel(std::move(desc)), items(y.shape.elements()))
              .read(0, buffer_of(layer.inputs[0]), tensor_bytes(x))
              .write(1, buffer_of(layer.outputs[0]), tensor_bytes(y));
      if (max) {
        if (layer.outputs.size() > 1) {
          node.write(2, buffer_of(layer.outputs[1]), tensor_bytes(y));
        } else {
          constants_.emplace_back(*context_, "cnn unused indices " + layer.name, tensor_bytes(y),
                                  vk::Tier::Dram);
          node.write(2, constants_.back());
        }
      }
      return;
    }
    case OpType::MaxUnpool: {
      vk::KernelDesc desc = elementwise_desc("max_unpool", 3);
      desc.spec.set(1, x.shape.c)
          .set(2, x.shape.h)
          .set(3, x.shape.w)
          .set(4, y.shape.h)
          .set(5, y.shape.w)
          .set(6, layer.kernel_h)
          .set(7, layer.kernel_w)
          .set(8, layer.stride_h)
          .set(9, layer.stride_w)
          .set(10, layer.pad_top)
          .set(11, layer.pad_left);
      graph_->dispatch(step.name, make_kernel(std::move(desc)), items(y.shape.elements()))
          .read(0, buffer_of(layer.inputs[0]), tensor_bytes(x))
          .read(1, buffer_of(layer.inputs[1]), tensor_bytes(x))
          .write(2, buffer_of(layer.outputs[0]), tensor_bytes(y));
      return;
    }
    case OpType::GlobalAveragePool: {
      vk::KernelDesc desc = elementwise_desc("global_average_pool", 2);
      desc.spec.set(1, x.shape.c).set(2, x.shape.h * x.shape.w);
      graph_->dispatch(step.name, make_kernel(std::move(desc)), items(x.shape.c))
          .read(0, buffer_of(layer.inputs[0]), tensor_bytes(x))
          .write(1, buffer_of(layer.outputs[0]), tensor_bytes(y));
      return;
    }
    case OpType::Resize: {
      vk::KernelDesc desc = elementwise_desc("resize", 2);
      desc.spec.set(1, x.shape.c)
          .set(2, x.shape.h)
          .set(3, x.shape.w)
          .set(4, y.shape.h)
          .set(5, y.shape.w)
          .set(6, static_cast<std::uint32_t>(layer.resize_mode == ResizeMode::Bilinear))
          .set(7, static_cast<int>(layer.resize_coordinates));
      graph_->dispatch(step.name, make_kernel(std::move(desc)), items(y.shape.elements()))
          .read(0, buffer_of(layer.inputs[0]), tensor_bytes(x))
          .write(1, buffer_of(layer.outputs[0]), tensor_bytes(y));
      return;
    }
    case OpType::Concat: {
      std::int64_t offset = 0;
      for (std::size_t i = 0; i < layer.inputs.size(); ++i) {
        const Tensor& part = network_.tensors[layer.inputs[i]];
        vk::KernelDesc desc = elementwise_desc("copy_channels", 2);
        desc.spec.set(1, static_cast<int>(part.shape.elements())).set(2, static_cast<int>(offset));
        graph_
            ->dispatch(step.name + " part " + std::to_string(i), make_kernel(std::move(desc)),
                       items(part.shape.elements()))
            .read(0, buffer_of(layer.inputs[i]), tensor_bytes(part))
            .write(1, buffer_of(layer.outputs[0]), tensor_bytes(y));
        offset += part.shape.elements();
      }
      return;
    }
    case OpType::Add:
    case OpType::Mul: {
      const Tensor& b = network_.tensors[layer.inputs[1]];
      vk::KernelDesc desc = elementwise_desc("binary", 3);
      desc.spec.set(1, y.shape.c)
          .set(2, y.shape.h)
          .set(3, y.shape.w)
          .set(4, b.shape.c)
          .set(5, b.shape.h)
          .set(6, b.shape.w)
          .set(7, static_cast<std::uint32_t>(layer.type == OpType::Mul))
          .set(8, act);
      vk::Node& node =
          graph_->dispatch(step.name, make_kernel(std::move(desc)), items(y.shape.elements()));
      node.read(0, buffer_of(layer.inputs[0]), tensor_bytes(x));
      if (b.constant) {
        node.read(1, constant("operand", b.data));
      } else {
        node.read(1, buffer_of(layer.inputs[1]), tensor_bytes(b));
      }
      node.write(2, buffer_of(layer.outputs[0]), tensor_bytes(y));
      return;
    }
    case OpType::ArgMax: {
      vk::KernelDesc desc = elementwise_desc("argmax", 2);
      desc.spec.set(1, x.shape.c).set(2, x.shape.h * x.shape.w);
      graph_->dispatch(step.name, make_kernel(std::move(desc)), items(y.shape.elements()))
          .read(0, buffer_of(layer.inputs[0]), tensor_bytes(x))
          .write(1, buffer_of(layer.outputs[0]), tensor_bytes(y));
      return;
    }
    case OpType::Conv:
    case OpType::FullyConnected:
      break;
  }
  throw Error("CNN runtime: layer '" + layer.name + "' (" + op_name(layer.type) +
              ") is not supported");
}

void NetworkRuntime::set_input(std::size_t i, std::span<const float> values) {
  if (i >= inputs_.size()) {
    throw Error("CNN runtime: network '" + network_.name + "' has no input " + std::to_string(i));
  }
  const Tensor& t = network_.tensors[network_.inputs[i]];
  if (static_cast<std::int64_t>(values.size()) != t.shape.elements()) {
    throw Error("CNN runtime: input '" + t.name + "' takes " + std::to_string(t.shape.elements()) +
                " values, got " + std::to_string(values.size()));
  }
  inputs_[i].upload(values);
}

void NetworkRuntime::run() {
  graph_->run();
}

bool NetworkRuntime::readable(int tensor) const {
  if (tensor < 0 || tensor >= static_cast<int>(network_.tensors.size())) {
    return false;
  }
  if (tensor_input_[tensor] >= 0) {
    return true;
  }
  if (tensor_slot_[tensor] < 0) {
    return false;
  }
  if (options_.keep_all_tensors) {
    return true;
  }
  return std::find(network_.outputs.begin(), network_.outputs.end(), tensor) !=
         network_.outputs.end();
}

std::vector<float> NetworkRuntime::read(int tensor) const {
  if (!readable(tensor)) {
    throw Error("CNN runtime: tensor " + std::to_string(tensor) +
                " is not kept after a run (an output, or any tensor with keep_all_tensors)");
  }
  const Tensor& t = network_.tensors[tensor];
  const vk::Buffer& buffer = tensor_input_[tensor] >= 0 ? inputs_[tensor_input_[tensor]]
                                                        : slots_[tensor_slot_[tensor]]->buffer;
  return buffer.download_as<float>(static_cast<std::size_t>(t.shape.elements()));
}

std::vector<float> NetworkRuntime::read_output(std::size_t i) const {
  return read(network_.outputs.at(i));
}

void NetworkRuntime::poison(std::uint32_t word) {
  for (auto& slot : slots_) {
    slot->buffer.fill(word);
  }
}

std::size_t NetworkRuntime::activation_bytes() const {
  std::size_t bytes = 0;
  for (const auto& slot : slots_) {
    bytes += slot->buffer.size();
  }
  return bytes;
}

std::size_t NetworkRuntime::weight_bytes() const {
  std::size_t bytes = 0;
  for (const auto& b : constants_) {
    bytes += b.size();
  }
  return bytes;
}

}  // namespace vkslam::cnn
