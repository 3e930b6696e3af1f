#include "pipelines/cnn/runtime_int8.hpp"

#include <algorithm>
#include <span>

#include "pipelines/cnn/buffer_plan.hpp"
#include "pipelines/cnn/reference_int8.hpp"
#include "util/error.hpp"
#include "vk/context.hpp"

namespace vkslam::cnn {
namespace {

constexpr std::uint32_t kLocal = 64;  // local_size_x of every int8 shader
constexpr std::uint32_t kPoison = 0xDEADDEADu;

int row_words(int w) {
  return (w + 3) / 4;
}

// A dispatch of `invocations`, split over y where x would pass the device's group limit.
vk::Groups groups_of(std::uint64_t invocations) {
  const std::uint64_t groups = std::max<std::uint64_t>(1, (invocations + kLocal - 1) / kLocal);
  const std::uint64_t x = std::min<std::uint64_t>(groups, 65535);
  return {static_cast<std::uint32_t>(x), static_cast<std::uint32_t>((groups + x - 1) / x), 1};
}

int use_count(const Network& network, int tensor) {
  int uses = 0;
  for (const Layer& layer : network.layers) {
    uses += static_cast<int>(std::count(layer.inputs.begin(), layer.inputs.end(), tensor));
  }
  uses += static_cast<int>(std::count(network.outputs.begin(), network.outputs.end(), tensor));
  return uses;
}

// The layer after `from` reading `tensor` as input `slot`, when it is the tensor's only use.
const Layer* only_consumer(const Network& network, std::size_t from, int tensor, int slot) {
  if (use_count(network, tensor) != 1) {
    return nullptr;
  }
  for (std::size_t l = from + 1; l < network.layers.size(); ++l) {
    const Layer& layer = network.layers[l];
    if (static_cast<int>(layer.inputs.size()) > slot && layer.inputs[slot] == tensor) {
      return &layer;
    }
  }
  return nullptr;
}

bool window_2x2(const Layer& layer) {
  return layer.kernel_h == 2 && layer.kernel_w == 2 && layer.stride_h == 2 && layer.stride_w == 2 &&
         layer.pad_top == 0 && layer.pad_left == 0 && layer.pad_bottom == 0 && layer.pad_right == 0;
}

std::size_t layer_index(const Network& network, const Layer* layer) {
  return static_cast<std::size_t>(layer - network.layers.data());
}

}  // namespace

std::size_t int8_tensor_bytes(const Shape& shape) {
  return std::max<std::size_t>(
      4, static_cast<std::size_t>(shape.c) * shape.h * row_words(shape.w) * 4);
}

std::vector<std::int8_t> unpack_int8_tensor(const Shape& shape,
                                            const std::vector<std::uint32_t>& words) {
  std::vector<std::int8_t> q(static_cast<std::size_t>(shape.elements()));
  const int rw = row_words(shape.w);
  for (int c = 0; c < shape.c; ++c) {
    for (int y = 0; y < shape.h; ++y) {
      for (int x = 0; x < shape.w; ++x) {
        const std::uint32_t word = words[(static_cast<std::size_t>(c) * shape.h + y) * rw + x / 4];
        q[(static_cast<std::size_t>(c) * shape.h + y) * shape.w + x] =
            static_cast<std::int8_t>((word >> (8 * (x % 4))) & 0xFFu);
      }
    }
  }
  return q;
}

Int8Runtime::Int8Runtime(vk::Context& context, QuantizedNetwork network, Int8Schedule schedule,
                         bool keep_all_tensors)
    : context_(&context), network_(std::move(network)), graph_(context, "cnn_int8") {
  build(schedule, keep_all_tensors);
  graph_.record();
}

vk::Buffer& Int8Runtime::new_buffer(const std::string& name, std::size_t bytes, vk::Tier tier) {
  return buffers_.emplace_back(*context_, name, std::max<std::size_t>(bytes, 4), tier);
}

vk::Kernel& Int8Runtime::new_kernel(vk::KernelDesc desc) {
  desc.workgroup_invocations = kLocal;
  return kernels_.emplace_back(*context_, std::move(desc));
}

vk::Buffer& Int8Runtime::upload_words(const std::string& name,
                                      const std::vector<std::int32_t>& words) {
  vk::Buffer& buffer = new_buffer(name, words.size() * 4, vk::Tier::Dram);
  if (!words.empty()) {
    buffer.upload(std::span<const std::int32_t>(words));
  }
  return buffer;
}

void Int8Runtime::build(Int8Schedule schedule, bool keep_all_tensors) {
  const Network& net = network_.network;
  tensor_buffer_.assign(net.tensors.size(), nullptr);
  dummy_ = &new_buffer("cnn_int8/unused", 4, vk::Tier::Dram);
  std::vector<bool> on_chip(net.tensors.size(), false);
  // The fused schedule's plan: per layer, the mode of the convolution that absorbs it.
  std::vector<int> mode(net.layers.size(), -1);
  std::vector<const Layer*> fused_pool(net.layers.size(), nullptr);
  std::vector<const Layer*> fused_unpool(net.layers.size(), nullptr);
  std::vector<bool> absorbed(net.layers.size(), false);
  for (std::size_t l = 0; l < net.layers.size(); ++l) {
    const Layer& layer = net.layers[l];
    if (layer.type != OpType::Conv && layer.type != OpType::ConvTranspose &&
        layer.type != OpType::FullyConnected) {
      continue;
    }
    mode[l] = 0;
    if (schedule != Int8Schedule::Fused || layer.type == OpType::FullyConnected) {
      continue;
    }
    const int out = layer.outputs[0];
    const Shape conv_shape = net.tensors[out].shape;
    const Layer* next = only_consumer(net, l, out, 0);
    if (next && next->type == OpType::MaxPool && window_2x2(*next)) {
      mode[l] = 1;
      fused_pool[l] = next;
      const int pooled = next->outputs[0];
      const int pool_indices = next->outputs.size() > 1 ? next->outputs[1] : -1;
      const Layer* unpool = only_consumer(net, layer_index(net, next), pooled, 0);
      if (unpool && unpool->type == OpType::MaxUnpool && window_2x2(*unpool) && pool_indices >= 0 &&
          unpool->inputs[1] == pool_indices && use_count(net, pool_indices) == 1 &&
          net.tensors[unpool->outputs[0]].shape == conv_shape) {
        mode[l] = 3;
        fused_unpool[l] = unpool;
        on_chip[pooled] = on_chip[pool_indices] = true;
        absorbed[layer_index(net, unpool)] = true;
      }
      on_chip[out] = true;
      absorbed[layer_index(net, next)] = true;
    } else if (next && next->type == OpType::MaxUnpool && window_2x2(*next)) {
      mode[l] = 2;
      fused_unpool[l] = next;
      on_chip[out] = true;
      absorbed[layer_index(net, next)] = true;
    }
  }
  // Only tensors some layer writes (folding leaves the old convolution outputs unused).
  std::vector<bool> produced(net.tensors.size(), false);
  for (int t : net.inputs) {
    produced[t] = true;
  }
  for (const Layer& layer : net.layers) {
    for (int t : layer.outputs) {
      produced[t] = true;
    }
  }
  // Each tensor in memory lives from the step (layer) that writes it to the last that reads it;
  // a fused layer's step is its convolution's. Inputs (quantized before every layer) and outputs
  // keep their buffers.
  std::vector<int> step_of(net.layers.size());
  for (std::size_t l = 0; l < net.layers.size(); ++l) {
    step_of[l] = static_cast<int>(l);
  }
  for (std::size_t l = 0; l < net.layers.size(); ++l) {
    for (const Layer* fused : {fused_pool[l], fused_unpool[l]}) {
      if (fused) {
        step_of[layer_index(net, fused)] = static_cast<int>(l);
      }
    }
  }
  const auto in_memory = [&](int t) {
    return !net.tensors[t].constant && !on_chip[t] && produced[t];
  };
  std::vector<int> first(net.tensors.size(), -1), last(net.tensors.size(), -1);
  for (std::size_t l = 0; l < net.layers.size(); ++l) {
    for (int t : net.layers[l].outputs) {
      if (in_memory(t)) {
        first[t] = last[t] = step_of[l];
      }
    }
  }
  for (std::size_t l = 0; l < net.layers.size(); ++l) {
    for (int t : net.layers[l].inputs) {
      if (in_memory(t)) {
        last[t] = std::max(last[t], step_of[l]);
      }
    }
  }
  for (int t : net.inputs) {
    first[t] = -1;
    last[t] = kLivesToTheEnd;
  }
  for (int t : net.outputs) {
    last[t] = kLivesToTheEnd;
  }
  std::vector<LiveTensor> lives;
  std::vector<int> live_tensor;
  own_buffer_.assign(net.tensors.size(), false);
  for (std::size_t t = 0; t < net.tensors.size(); ++t) {
    if (!in_memory(static_cast<int>(t))) {
      continue;
    }
    LiveTensor life;
    life.first_step = first[t];
    life.last_step = keep_all_tensors ? kLivesToTheEnd : last[t];
    life.bytes = network_.index_tensor[t]
                     ? static_cast<std::size_t>(net.tensors[t].shape.elements()) * 4
                     : int8_tensor_bytes(net.tensors[t].shape);
    own_buffer_[t] = life.last_step == kLivesToTheEnd;
    lives.push_back(life);
    live_tensor.push_back(static_cast<int>(t));
  }
  const BufferPlan plan = plan_buffers(lives);
  for (std::size_t b = 0; b < plan.buffer_bytes.size(); ++b) {
    activation_buffers_.push_back(&new_buffer("cnn_int8/activations " + std::to_string(b),
                                              plan.buffer_bytes[b], vk::Tier::Dram));
  }
  for (std::size_t i = 0; i < lives.size(); ++i) {
    tensor_buffer_[live_tensor[i]] = activation_buffers_[plan.buffer_of[i]];
  }
  for (int t : net.inputs) {
    const Shape& s = net.tensors[t].shape;
    vk::Buffer& staging = new_buffer("cnn_int8/" + net.tensors[t].name + ".float",
                                     static_cast<std::size_t>(s.elements()) * 4, vk::Tier::Host);
    input_staging_.push_back(&staging);
    vk::KernelDesc desc;
    desc.shader = "cnn/quantize_int8";
    desc.storage_buffers = 2;
    desc.spec.set(0, s.c).set(1, s.h).set(2, s.w).set(3, network_.fraction[t]);
    vk::Kernel& kernel = new_kernel(std::move(desc));
    graph_
        .dispatch("cnn_int8/quantize " + net.tensors[t].name, kernel,
                  groups_of(static_cast<std::uint64_t>(s.c) * s.h * row_words(s.w)))
        .read(0, staging)
        .write(1, *tensor_buffer_[t]);
  }
  for (std::size_t l = 0; l < net.layers.size(); ++l) {
    if (absorbed[l]) {
      continue;
    }
    if (mode[l] >= 0) {
      int written = net.layers[l].outputs[0];
      if (mode[l] == 1) {
        written = fused_pool[l]->outputs[0];
      } else if (mode[l] >= 2) {
        written = fused_unpool[l]->outputs[0];
      }
      add_conv(l, mode[l], written, fused_pool[l], fused_unpool[l]);
      static const char* names[] = {"00", "01", "10", "11"};
      conv_modes_.push_back(names[mode[l]]);
    } else {
      add_layer(l);
    }
  }
  for (int t : net.outputs) {
    const Shape& s = net.tensors[t].shape;
    if (!tensor_buffer_[t]) {
      throw Error("int8 runtime: output '" + net.tensors[t].name + "' is not in memory");
    }
    if (network_.index_tensor[t]) {
      output_buffer_.push_back(tensor_buffer_[t]);
      continue;
    }
    vk::Buffer& out = new_buffer("cnn_int8/" + net.tensors[t].name + ".float",
                                 static_cast<std::size_t>(s.elements()) * 4, vk::Tier::Host);
    output_buffer_.push_back(&out);
    vk::KernelDesc desc;
    desc.shader = "cnn/dequantize_int8";
    desc.storage_buffers = 2;
    desc.spec.set(0, s.c).set(1, s.h).set(2, s.w).set(3, network_.fraction[t]);
    vk::Kernel& kernel = new_kernel(std::move(desc));
    graph_
        .dispatch("cnn_int8/dequantize " + net.tensors[t].name, kernel,
                  groups_of(static_cast<std::uint64_t>(s.elements())))
        .read(0, *tensor_buffer_[t])
        .write(1, out);
  }
}

void Int8Runtime::add_conv(std::size_t l, int mode, int written, const Layer* pool,
                           const Layer* unpool) {
  const Network& net = network_.network;
  const Layer& layer = net.layers[l];
  const QuantizedLayer& ql = network_.layers[l];
  const Shape in = net.tensors[layer.inputs[0]].shape;
  const Shape conv_out = net.tensors[layer.outputs[0]].shape;
  const Shape out = net.tensors[written].shape;
  const bool fc = layer.type == OpType::FullyConnected;
  const bool transposed = layer.type == OpType::ConvTranspose;
  const int c_out = conv_out.c;
  const int groups = fc ? 1 : layer.groups;
  const int cpg = in.c / groups;
  const int opg = c_out / groups;
  const int kh = fc ? in.h : layer.kernel_h;
  const int kw = fc ? in.w : layer.kernel_w;
  const int tiles = (c_out + 3) / 4;
  const Shape wshape = net.tensors[layer.inputs[1]].shape;

  // Weights: 4 output channels a word, [tile][icl][ky][kx].
  std::vector<std::int32_t> words(static_cast<std::size_t>(tiles) * cpg * kh * kw, 0);
  for (int oc = 0; oc < c_out; ++oc) {
    const int group = oc / opg;
    for (int icl = 0; icl < cpg; ++icl) {
      for (int ky = 0; ky < kh; ++ky) {
        for (int kx = 0; kx < kw; ++kx) {
          std::size_t source;
          if (transposed) {
            const int ic = group * cpg + icl;
            source = ((static_cast<std::size_t>(ic) * wshape.c + oc % opg) * kh + ky) * kw + kx;
          } else {
            source = ((static_cast<std::size_t>(oc) * cpg + icl) * kh + ky) * kw + kx;
          }
          const auto byte =
              static_cast<std::uint32_t>(static_cast<std::uint8_t>(ql.weights[source]));
          auto& word = words[((static_cast<std::size_t>(oc / 4) * cpg + icl) * kh + ky) * kw + kx];
          word = static_cast<std::int32_t>(static_cast<std::uint32_t>(word) |
                                           (byte << (8 * (oc % 4))));
        }
      }
    }
  }
  std::vector<std::int32_t> bias(static_cast<std::size_t>(tiles) * 4, 0);
  std::vector<std::int32_t> shift(static_cast<std::size_t>(tiles) * 4, 0);
  std::copy(ql.bias.begin(), ql.bias.end(), bias.begin());
  std::copy(ql.shift.begin(), ql.shift.end(), shift.begin());
  vk::Buffer& weight_buffer = upload_words("cnn_int8/" + layer.name + ".weights", words);
  vk::Buffer& bias_buffer = upload_words("cnn_int8/" + layer.name + ".bias", bias);
  vk::Buffer& shift_buffer = upload_words("cnn_int8/" + layer.name + ".shift", shift);

  const int act = layer.activation == Activation::Relu    ? 1
                  : layer.activation == Activation::Relu6 ? 2
                                                          : 0;
  vk::KernelDesc desc;
  desc.shader = "cnn/conv_int8";
  desc.storage_buffers = 6;
  desc.spec.set(0, in.c)
      .set(1, in.h)
      .set(2, in.w)
      .set(3, c_out)
      .set(4, conv_out.h)
      .set(5, conv_out.w)
      .set(6, kh)
      .set(7, kw)
      .set(8, fc ? 1 : layer.stride_h)
      .set(9, fc ? 1 : layer.stride_w)
      .set(10, fc ? 0 : layer.pad_top)
      .set(11, fc ? 0 : layer.pad_left)
      .set(12, fc ? 1 : layer.dilation_h)
      .set(13, fc ? 1 : layer.dilation_w)
      .set(14, cpg)
      .set(15, opg)
      .set(16, act)
      .set(17, ql.relu6_limit)
      .set(18, mode)
      .set(19, out.h)
      .set(20, out.w);
  const bool write_indices = mode == 1 && pool->outputs.size() > 1;
  desc.spec.set(21, write_indices ? 1 : 0)
      .set(22, transposed ? 1 : 0)
      .set(23, opg % 4 == 0 ? 1 : 0);
  vk::Kernel& kernel = new_kernel(std::move(desc));

  const std::uint64_t rw = static_cast<std::uint64_t>(row_words(out.w));
  const std::uint64_t pairs = (static_cast<std::uint64_t>(out.h) + 1) / 2;
  std::uint64_t invocations = static_cast<std::uint64_t>(tiles) * out.h * rw;
  if (mode == 2) {
    invocations = static_cast<std::uint64_t>(tiles) * pairs * ((rw + 1) / 2);
  } else if (mode == 3) {
    invocations = static_cast<std::uint64_t>(tiles) * pairs * rw;
  }
  static const char* mode_names[] = {"00 conv", "01 conv+pool", "10 conv+unpool",
                                     "11 conv+pool+unpool"};
  vk::Node& node = graph_.dispatch("cnn_int8/" + layer.name + " (" + mode_names[mode] + ")", kernel,
                                   groups_of(invocations));
  node.read(0, *tensor_buffer_[layer.inputs[0]])
      .read(1, weight_buffer)
      .read(2, bias_buffer)
      .read(3, shift_buffer)
      .write(4, *tensor_buffer_[written]);
  if (write_indices) {
    node.write(5, *tensor_buffer_[pool->outputs[1]]);
  } else if (mode == 2) {
    node.read(5, *tensor_buffer_[unpool->inputs[1]]);
  } else {
    node.read(5, *dummy_);
  }
}

void Int8Runtime::add_layer(std::size_t l) {
  const Network& net = network_.network;
  const Layer& layer = net.layers[l];
  const QuantizedLayer& ql = network_.layers[l];
  const Shape in = net.tensors[layer.inputs[0]].shape;
  const Shape out = net.tensors[layer.outputs[0]].shape;
  const std::string name = "cnn_int8/" + layer.name;
  const std::uint64_t out_words =
      static_cast<std::uint64_t>(out.c) * out.h * static_cast<std::uint64_t>(row_words(out.w));
  vk::Buffer& input = *tensor_buffer_[layer.inputs[0]];
  vk::Buffer& output = *tensor_buffer_[layer.outputs[0]];
  vk::KernelDesc desc;
  switch (layer.type) {
    case OpType::MaxPool: {
      const bool indices = layer.outputs.size() > 1;
      desc.shader = "cnn/max_pool_int8";
      desc.storage_buffers = 3;
      desc.spec.set(0, in.c).set(1, in.h).set(2, in.w).set(3, out.h).set(4, out.w);
      desc.spec.set(5, layer.kernel_h).set(6, layer.kernel_w).set(7, layer.stride_h);
      desc.spec.set(8, layer.stride_w).set(9, layer.pad_top).set(10, layer.pad_left);
      desc.spec.set(11, indices ? 1 : 0);
      vk::Node& node = graph_.dispatch(name, new_kernel(std::move(desc)), groups_of(out_words));
      node.read(0, input).write(1, output);
      if (indices) {
        node.write(2, *tensor_buffer_[layer.outputs[1]]);
      } else {
        node.read(2, *dummy_);
      }
      return;
    }
    case OpType::MaxUnpool:
      desc.shader = "cnn/max_unpool_int8";
      desc.storage_buffers = 3;
      desc.spec.set(0, in.c).set(1, in.h).set(2, in.w).set(3, out.h).set(4, out.w);
      desc.spec.set(5, layer.kernel_h).set(6, layer.kernel_w).set(7, layer.stride_h);
      desc.spec.set(8, layer.stride_w).set(9, layer.pad_top).set(10, layer.pad_left);
      graph_.dispatch(name, new_kernel(std::move(desc)), groups_of(out_words))
          .read(0, input)
          .read(1, *tensor_buffer_[layer.inputs[1]])
          .write(2, output);
      return;
    case OpType::AveragePool:
    case OpType::GlobalAveragePool: {
      const bool global = layer.type == OpType::GlobalAveragePool;
      desc.shader = "cnn/average_pool_int8";
      desc.storage_buffers = 2;
      desc.spec.set(0, in.c).set(1, in.h).set(2, in.w).set(3, out.h).set(4, out.w);
      desc.spec.set(5, global ? in.h : layer.kernel_h).set(6, global ? in.w : layer.kernel_w);
      desc.spec.set(7, global ? 1 : layer.stride_h).set(8, global ? 1 : layer.stride_w);
      desc.spec.set(9, global ? 0 : layer.pad_top).set(10, global ? 0 : layer.pad_left);
      desc.spec.set(11, !global && layer.count_include_pad ? 1 : 0);
      desc.spec.set(12, ql.shift.empty() ? 0 : ql.shift[0]);
      graph_.dispatch(name, new_kernel(std::move(desc)), groups_of(out_words))
          .read(0, input)
          .write(1, output);
      return;
    }
    case OpType::Resize: {
      const ResizeTaps tx = resize_taps(in.w, out.w, layer.resize_mode, layer.resize_coordinates);
      const ResizeTaps ty = resize_taps(in.h, out.h, layer.resize_mode, layer.resize_coordinates);
      std::vector<std::int32_t> taps;
      for (const ResizeTaps* t : {&tx, &ty}) {
        for (std::size_t i = 0; i < t->i0.size(); ++i) {
          taps.insert(taps.end(), {t->i0[i], t->i1[i], t->w1[i]});
        }
      }
      vk::Buffer& tap_buffer = upload_words(name + ".taps", taps);
      desc.shader = "cnn/resize_int8";
      desc.storage_buffers = 3;
      desc.spec.set(0, in.c).set(1, in.h).set(2, in.w).set(3, out.h).set(4, out.w);
      desc.spec.set(5, layer.resize_mode == ResizeMode::Bilinear ? 1 : 0);
      graph_.dispatch(name, new_kernel(std::move(desc)), groups_of(out_words))
          .read(0, input)
          .read(1, tap_buffer)
          .write(2, output);
      return;
    }
    case OpType::Add:
    case OpType::Mul: {
      const Shape b = net.tensors[layer.inputs[1]].shape;
      const bool mul = layer.type == OpType::Mul;
      desc.shader = "cnn/eltwise_int8";
      desc.storage_buffers = 3;
      desc.spec.set(0, out.c).set(1, out.h).set(2, out.w).set(3, mul ? 1 : 0);
      desc.spec.set(4, (b.h * b.w == 1 && out.h * out.w != 1) ? 1 : 0);
      desc.spec.set(5, mul ? 0 : ql.shift[0]).set(6, mul ? 0 : ql.shift[1]);
      desc.spec.set(7, mul ? ql.shift[0] : ql.shift[2]);
      desc.spec.set(8, layer.activation == Activation::Relu    ? 1
                       : layer.activation == Activation::Relu6 ? 2
                                                               : 0);
      desc.spec.set(9, ql.relu6_limit);
      graph_.dispatch(name, new_kernel(std::move(desc)), groups_of(out_words))
          .read(0, input)
          .read(1, *tensor_buffer_[layer.inputs[1]])
          .write(2, output);
      return;
    }
    case OpType::Concat: {
      int channel = 0;
      for (std::size_t k = 0; k < layer.inputs.size(); ++k) {
        const Shape s = net.tensors[layer.inputs[k]].shape;
        const int words = s.c * s.h * row_words(s.w);
        vk::KernelDesc part;
        part.shader = "cnn/concat_int8";
        part.storage_buffers = 2;
        part.spec.set(0, words).set(1, channel * s.h * row_words(s.w)).set(2, ql.shift[k]);
        // Each part writes its own channels: declared as read-write so the parts stay ordered.
        graph_
            .dispatch(name + " part " + std::to_string(k), new_kernel(std::move(part)),
                      groups_of(static_cast<std::uint64_t>(words)))
            .read(0, *tensor_buffer_[layer.inputs[k]])
            .read_write(1, output);
        channel += s.c;
      }
      return;
    }
    case OpType::Activation: {
      std::vector<std::int32_t> table(ql.lookup.begin(), ql.lookup.end());
      vk::Buffer& table_buffer = upload_words(name + ".table", table);
      desc.shader = "cnn/lookup_int8";
      desc.storage_buffers = 3;
      desc.spec.set(0, static_cast<int>(out_words));
      graph_.dispatch(name, new_kernel(std::move(desc)), groups_of(out_words))
          .read(0, input)
          .read(1, table_buffer)
          .write(2, output);
      return;
    }
    case OpType::ArgMax:
      desc.shader = "cnn/argmax_int8";
      desc.storage_buffers = 2;
      desc.spec.set(0, in.c).set(1, in.h).set(2, in.w);
      graph_
          .dispatch(name, new_kernel(std::move(desc)),
                    groups_of(static_cast<std::uint64_t>(in.h) * in.w))
          .read(0, input)
          .write(1, output);
      return;
    default:
      throw Error("int8 runtime: layer '" + layer.name + "' (" + op_name(layer.type) +
                  ") has no int8 kernel");
  }
}

std::vector<std::vector<float>> Int8Runtime::run(const std::vector<std::vector<float>>& inputs) {
  const Network& net = network_.network;
  if (inputs.size() != net.inputs.size()) {
    throw Error("int8 runtime of '" + net.name + "': " + std::to_string(inputs.size()) +
                " inputs for " + std::to_string(net.inputs.size()));
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const Tensor& tensor = net.tensors[net.inputs[i]];
    if (static_cast<std::int64_t>(inputs[i].size()) != tensor.shape.elements()) {
      throw Error("int8 runtime of '" + net.name + "': input '" + tensor.name + "' has " +
                  std::to_string(inputs[i].size()) + " values, its shape " +
                  std::to_string(tensor.shape.elements()));
    }
    input_staging_[i]->upload(std::span<const float>(inputs[i]));
  }
  graph_.run();
  std::vector<std::vector<float>> outputs;
  for (std::size_t o = 0; o < net.outputs.size(); ++o) {
    const int t = net.outputs[o];
    const auto count = static_cast<std::size_t>(net.tensors[t].shape.elements());
    if (network_.index_tensor[t]) {
      const auto index = output_buffer_[o]->download_as<std::int32_t>(count);
      outputs.emplace_back(index.begin(), index.end());
    } else {
      outputs.push_back(output_buffer_[o]->download_as<float>(count));
    }
  }
  return outputs;
}

bool Int8Runtime::materialized(int tensor) const {
  return tensor >= 0 && tensor < static_cast<int>(tensor_buffer_.size()) &&
         tensor_buffer_[tensor] != nullptr && own_buffer_[tensor];
}

std::size_t Int8Runtime::activation_bytes() const {
  std::size_t bytes = 0;
  for (const vk::Buffer* buffer : activation_buffers_) {
    bytes += buffer->size();
  }
  return bytes;
}

std::vector<std::int8_t> Int8Runtime::tensor_int8(int tensor) const {
  if (!materialized(tensor) || network_.index_tensor[tensor]) {
    throw Error("int8 runtime: tensor " + std::to_string(tensor) +
                " is not an int8 tensor in memory");
  }
  const Shape& s = network_.network.tensors[tensor].shape;
  const vk::Buffer& buffer = *tensor_buffer_[tensor];
  return unpack_int8_tensor(s, buffer.download_as<std::uint32_t>(buffer.size() / 4));
}

std::vector<std::int32_t> Int8Runtime::tensor_index(int tensor) const {
  if (!materialized(tensor) || !network_.index_tensor[tensor]) {
    throw Error("int8 runtime: tensor " + std::to_string(tensor) +
                " is not an index tensor in memory");
  }
  const Shape& s = network_.network.tensors[tensor].shape;
  return tensor_buffer_[tensor]->download_as<std::int32_t>(static_cast<std::size_t>(s.elements()));
}

void Int8Runtime::poison() {
  for (vk::Buffer* buffer : activation_buffers_) {
    buffer->fill(kPoison);
  }
  for (vk::Buffer* buffer : output_buffer_) {
    buffer->fill(kPoison);
  }
}

}  // namespace vkslam::cnn
