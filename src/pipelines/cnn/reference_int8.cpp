#include "pipelines/cnn/reference_int8.hpp"

#include <algorithm>
#include <cmath>

#include "util/error.hpp"

namespace vkslam::cnn {

std::vector<std::int8_t> quantize_values(std::span<const float> values, int fraction) {
  const float scale = std::ldexp(1.0f, fraction);
  std::vector<std::int8_t> q(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const float r = std::floor(values[i] * scale + 0.5f);
    q[i] = static_cast<std::int8_t>(std::clamp(r, -128.0f, 127.0f));
  }
  return q;
}

std::vector<float> dequantize_values(std::span<const std::int8_t> values, int fraction) {
  std::vector<float> x(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    x[i] = std::ldexp(static_cast<float>(values[i]), -fraction);
  }
  return x;
}

ResizeTaps resize_taps(int in_size, int out_size, ResizeMode mode, ResizeCoordinates coordinates) {
  // The mapped coordinate in integers, as the fp32 reference (reference.hpp) takes it.
  ResizeTaps taps;
  for (int o = 0; o < out_size; ++o) {
    if (mode == ResizeMode::Nearest) {
      long long s = 0;
      switch (coordinates) {
        case ResizeCoordinates::Asymmetric:
          s = static_cast<long long>(o) * in_size / out_size;
          break;
        case ResizeCoordinates::HalfPixel:
          s = static_cast<long long>(2 * o + 1) * in_size / (2LL * out_size);
          break;
        case ResizeCoordinates::AlignCorners:
          s = out_size > 1 ? (2LL * o * (in_size - 1) + (out_size - 1)) / (2LL * (out_size - 1))
                           : 0;
          break;
      }
      const int i = static_cast<int>(std::clamp<long long>(s, 0, in_size - 1));
      taps.i0.push_back(i);
      taps.i1.push_back(i);
      taps.w1.push_back(0);
      continue;
    }
    long long num = 0;
    long long den = 1;
    switch (coordinates) {
      case ResizeCoordinates::Asymmetric:
        num = static_cast<long long>(o) * in_size;
        den = out_size;
        break;
      case ResizeCoordinates::HalfPixel:
        num = static_cast<long long>(2 * o + 1) * in_size - out_size;
        den = 2LL * out_size;
        break;
      case ResizeCoordinates::AlignCorners:
        num = out_size > 1 ? static_cast<long long>(o) * (in_size - 1) : 0;
        den = out_size > 1 ? out_size - 1 : 1;
        break;
    }
    int i0 = 0;
    int i1 = std::min(1, in_size - 1);
    std::int32_t w1 = 0;
    if (num > 0) {
      const long long whole = num / den;
      if (whole >= in_size - 1) {
        i0 = i1 = in_size - 1;
      } else {
        i0 = static_cast<int>(whole);
        i1 = i0 + 1;
        // round((num - whole den) / den * 2^11) half up, in integers
        w1 = static_cast<std::int32_t>(((num - whole * den) * (2LL << kResizeWeightBits) + den) /
                                       (2 * den));
      }
    }
    taps.i0.push_back(i0);
    taps.i1.push_back(i1);
    taps.w1.push_back(w1);
  }
  return taps;
}

std::int32_t divide_round(std::int32_t a, std::int32_t b) {
  const std::int32_t num = 2 * a + b;
  const std::int32_t den = 2 * b;
  std::int32_t q = num / den;
  if (num % den != 0 && num < 0) {
    --q;
  }
  return q;
}

namespace {

std::int8_t finish(std::int32_t acc, int shift, Activation activation, std::int32_t relu6_limit) {
  std::int32_t v = std::clamp(shift_round(acc, shift), kInt8Min, kInt8Max);
  if (activation == Activation::Relu) {
    v = std::max(v, 0);
  } else if (activation == Activation::Relu6) {
    v = std::clamp(v, 0, relu6_limit);
  }
  return static_cast<std::int8_t>(v);
}

struct Plane {
  int c, h, w;
};

Plane plane_of(const Network& network, int tensor) {
  const Shape& s = network.tensors[tensor].shape;
  return {s.c, s.h, s.w};
}

void conv(const QuantizedNetwork& qn, const Layer& layer, const QuantizedLayer& ql, Int8Values& v) {
  const Network& net = qn.network;
  const Plane in = plane_of(net, layer.inputs[0]);
  const Plane out = plane_of(net, layer.outputs[0]);
  const Shape wshape = net.tensors[layer.inputs[1]].shape;
  const auto& x = v.q[layer.inputs[0]];
  auto& y = v.q[layer.outputs[0]];
  y.assign(static_cast<std::size_t>(out.c) * out.h * out.w, 0);
  const int in_per_group = in.c / layer.groups;
  const int out_per_group = out.c / layer.groups;
  for (int oc = 0; oc < out.c; ++oc) {
    const int group = oc / out_per_group;
    for (int oy = 0; oy < out.h; ++oy) {
      for (int ox = 0; ox < out.w; ++ox) {
        std::int32_t acc = ql.bias[oc];
        for (int icl = 0; icl < in_per_group; ++icl) {
          const int ic = group * in_per_group + icl;
          for (int ky = 0; ky < wshape.h; ++ky) {
            const int iy = oy * layer.stride_h - layer.pad_top + ky * layer.dilation_h;
            if (iy < 0 || iy >= in.h) {
              continue;
            }
            for (int kx = 0; kx < wshape.w; ++kx) {
              const int ix = ox * layer.stride_w - layer.pad_left + kx * layer.dilation_w;
              if (ix < 0 || ix >= in.w) {
                continue;
              }
              const std::int32_t w =
                  ql.weights[((static_cast<std::size_t>(oc) * wshape.c + icl) * wshape.h + ky) *
                                 wshape.w +
                             kx];
              acc += w * x[(static_cast<std::size_t>(ic) * in.h + iy) * in.w + ix];
            }
          }
        }
        y[(static_cast<std::size_t>(oc) * out.h + oy) * out.w + ox] =
            finish(acc, ql.shift[oc], layer.activation, ql.relu6_limit);
      }
    }
  }
}

void conv_transpose(const QuantizedNetwork& qn, const Layer& layer, const QuantizedLayer& ql,
                    Int8Values& v) {
  const Network& net = qn.network;
  const Plane in = plane_of(net, layer.inputs[0]);
  const Plane out = plane_of(net, layer.outputs[0]);
  const Shape wshape = net.tensors[layer.inputs[1]].shape;  // [C_in, C_out / g, kH, kW]
  const auto& x = v.q[layer.inputs[0]];
  auto& y = v.q[layer.outputs[0]];
  y.assign(static_cast<std::size_t>(out.c) * out.h * out.w, 0);
  const int in_per_group = in.c / layer.groups;
  const int out_per_group = wshape.c;
  for (int oc = 0; oc < out.c; ++oc) {
    const int group = oc / out_per_group;
    const int ocl = oc % out_per_group;
    for (int oy = 0; oy < out.h; ++oy) {
      for (int ox = 0; ox < out.w; ++ox) {
        std::int32_t acc = ql.bias[oc];
        for (int icl = 0; icl < in_per_group; ++icl) {
          const int ic = group * in_per_group + icl;
          for (int ky = 0; ky < wshape.h; ++ky) {
            const int ty = oy + layer.pad_top - ky * layer.dilation_h;
            if (ty < 0 || ty % layer.stride_h != 0 || ty / layer.stride_h >= in.h) {
              continue;
            }
            const int iy = ty / layer.stride_h;
            for (int kx = 0; kx < wshape.w; ++kx) {
              const int tx = ox + layer.pad_left - kx * layer.dilation_w;
              if (tx < 0 || tx % layer.stride_w != 0 || tx / layer.stride_w >= in.w) {
                continue;
              }
              const int ix = tx / layer.stride_w;
              const std::int32_t w =
                  ql.weights[((static_cast<std::size_t>(ic) * wshape.c + ocl) * wshape.h + ky) *
                                 wshape.w +
                             kx];
              acc += w * x[(static_cast<std::size_t>(ic) * in.h + iy) * in.w + ix];
            }
          }
        }
        y[(static_cast<std::size_t>(oc) * out.h + oy) * out.w + ox] =
            finish(acc, ql.shift[oc], layer.activation, ql.relu6_limit);
      }
    }
  }
}

void fully_connected(const QuantizedNetwork& qn, const Layer& layer, const QuantizedLayer& ql,
                     Int8Values& v) {
  const auto& x = v.q[layer.inputs[0]];
  const int outputs = qn.network.tensors[layer.outputs[0]].shape.c;
  auto& y = v.q[layer.outputs[0]];
  y.assign(outputs, 0);
  for (int o = 0; o < outputs; ++o) {
    std::int32_t acc = ql.bias[o];
    for (std::size_t i = 0; i < x.size(); ++i) {
      acc += static_cast<std::int32_t>(ql.weights[o * x.size() + i]) * x[i];
    }
    y[o] = finish(acc, ql.shift[o], layer.activation, ql.relu6_limit);
  }
}

void max_pool(const QuantizedNetwork& qn, const Layer& layer, Int8Values& v) {
  const Plane in = plane_of(qn.network, layer.inputs[0]);
  const Plane out = plane_of(qn.network, layer.outputs[0]);
  const auto& x = v.q[layer.inputs[0]];
  auto& y = v.q[layer.outputs[0]];
  y.assign(static_cast<std::size_t>(out.c) * out.h * out.w, 0);
  std::vector<std::int32_t>* indices = nullptr;
  if (layer.outputs.size() > 1) {
    indices = &v.index[layer.outputs[1]];
    indices->assign(y.size(), 0);
  }
  for (int c = 0; c < out.c; ++c) {
    for (int oy = 0; oy < out.h; ++oy) {
      for (int ox = 0; ox < out.w; ++ox) {
        int best = -1000;
        int best_index = 0;
        for (int ky = 0; ky < layer.kernel_h; ++ky) {
          const int iy = oy * layer.stride_h - layer.pad_top + ky;
          if (iy < 0 || iy >= in.h) {
            continue;
          }
          for (int kx = 0; kx < layer.kernel_w; ++kx) {
            const int ix = ox * layer.stride_w - layer.pad_left + kx;
            if (ix < 0 || ix >= in.w) {
              continue;
            }
            const int value = x[(static_cast<std::size_t>(c) * in.h + iy) * in.w + ix];
            if (value > best) {
              best = value;
              best_index = iy * in.w + ix;
            }
          }
        }
        const std::size_t o = (static_cast<std::size_t>(c) * out.h + oy) * out.w + ox;
        y[o] = static_cast<std::int8_t>(best);
        if (indices) {
          (*indices)[o] = best_index;
        }
      }
    }
  }
}

void max_unpool(const QuantizedNetwork& qn, const Layer& layer, Int8Values& v) {
  const Plane in = plane_of(qn.network, layer.inputs[0]);
  const Plane out = plane_of(qn.network, layer.outputs[0]);
  const auto& x = v.q[layer.inputs[0]];
  const auto& index = v.index[layer.inputs[1]];
  auto& y = v.q[layer.outputs[0]];
  y.assign(static_cast<std::size_t>(out.c) * out.h * out.w, 0);
  for (int c = 0; c < in.c; ++c) {
    for (int iy = 0; iy < in.h; ++iy) {
      for (int ix = 0; ix < in.w; ++ix) {
        const std::size_t i = (static_cast<std::size_t>(c) * in.h + iy) * in.w + ix;
        const int target = index[i];
        const int ty = target / out.w;
        const int tx = target % out.w;
        const int y0 = iy * layer.stride_h - layer.pad_top;
        const int x0 = ix * layer.stride_w - layer.pad_left;
        if (target < 0 || ty >= out.h || ty < y0 || ty >= y0 + layer.kernel_h || tx < x0 ||
            tx >= x0 + layer.kernel_w) {
          continue;  // only indices within the input's own window are honoured
        }
        y[static_cast<std::size_t>(c) * out.h * out.w + target] = x[i];
      }
    }
  }
}

void average_pool(const QuantizedNetwork& qn, const Layer& layer, const QuantizedLayer& ql,
                  Int8Values& v) {
  const int shift = ql.shift.empty() ? 0 : ql.shift[0];
  const Plane in = plane_of(qn.network, layer.inputs[0]);
  const Plane out = plane_of(qn.network, layer.outputs[0]);
  const bool global = layer.type == OpType::GlobalAveragePool;
  const int kh = global ? in.h : layer.kernel_h;
  const int kw = global ? in.w : layer.kernel_w;
  const int sh = global ? 1 : layer.stride_h;
  const int sw = global ? 1 : layer.stride_w;
  const int pt = global ? 0 : layer.pad_top;
  const int pl = global ? 0 : layer.pad_left;
  const auto& x = v.q[layer.inputs[0]];
  auto& y = v.q[layer.outputs[0]];
  y.assign(static_cast<std::size_t>(out.c) * out.h * out.w, 0);
  for (int c = 0; c < out.c; ++c) {
    for (int oy = 0; oy < out.h; ++oy) {
      for (int ox = 0; ox < out.w; ++ox) {
        std::int32_t sum = 0;
        std::int32_t count = 0;
        for (int ky = 0; ky < kh; ++ky) {
          const int iy = oy * sh - pt + ky;
          for (int kx = 0; kx < kw; ++kx) {
            const int ix = ox * sw - pl + kx;
            if (iy < 0 || iy >= in.h || ix < 0 || ix >= in.w) {
              count += layer.count_include_pad && !global ? 1 : 0;
              continue;
            }
            sum += x[(static_cast<std::size_t>(c) * in.h + iy) * in.w + ix];
            ++count;
          }
        }
        y[(static_cast<std::size_t>(c) * out.h + oy) * out.w + ox] =
            saturate_int8(divide_round(sum * (1 << shift), std::max(count, 1)));
      }
    }
  }
}

void resize(const QuantizedNetwork& qn, const Layer& layer, Int8Values& v) {
  const Plane in = plane_of(qn.network, layer.inputs[0]);
  const Plane out = plane_of(qn.network, layer.outputs[0]);
  const ResizeTaps ty = resize_taps(in.h, out.h, layer.resize_mode, layer.resize_coordinates);
  const ResizeTaps tx = resize_taps(in.w, out.w, layer.resize_mode, layer.resize_coordinates);
  const auto& x = v.q[layer.inputs[0]];
  auto& y = v.q[layer.outputs[0]];
  y.assign(static_cast<std::size_t>(out.c) * out.h * out.w, 0);
  constexpr int one = 1 << kResizeWeightBits;
  for (int c = 0; c < out.c; ++c) {
    const auto at = [&](int iy, int ix) -> std::int32_t {
      return x[(static_cast<std::size_t>(c) * in.h + iy) * in.w + ix];
    };
    for (int oy = 0; oy < out.h; ++oy) {
      for (int ox = 0; ox < out.w; ++ox) {
        std::int8_t value;
        if (layer.resize_mode == ResizeMode::Nearest) {
          value = static_cast<std::int8_t>(at(ty.i0[oy], tx.i0[ox]));
        } else {
          const std::int32_t top =
              at(ty.i0[oy], tx.i0[ox]) * (one - tx.w1[ox]) + at(ty.i0[oy], tx.i1[ox]) * tx.w1[ox];
          const std::int32_t bottom =
              at(ty.i1[oy], tx.i0[ox]) * (one - tx.w1[ox]) + at(ty.i1[oy], tx.i1[ox]) * tx.w1[ox];
          value = saturate_int8(
              shift_round(top * (one - ty.w1[oy]) + bottom * ty.w1[oy], 2 * kResizeWeightBits));
        }
        y[(static_cast<std::size_t>(c) * out.h + oy) * out.w + ox] = value;
      }
    }
  }
}

void elementwise(const QuantizedNetwork& qn, const Layer& layer, const QuantizedLayer& ql,
                 Int8Values& v) {
  const Plane out = plane_of(qn.network, layer.outputs[0]);
  const Plane b_plane = plane_of(qn.network, layer.inputs[1]);
  const auto& a = v.q[layer.inputs[0]];
  const auto& b = v.q[layer.inputs[1]];
  auto& y = v.q[layer.outputs[0]];
  y.assign(a.size(), 0);
  const std::size_t plane = static_cast<std::size_t>(out.h) * out.w;
  const bool broadcast = b_plane.h * b_plane.w == 1 && plane != 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::int32_t bi = broadcast ? b[i / plane] : b[i];
    if (layer.type == OpType::Add) {
      const std::int32_t sum = a[i] * (1 << ql.shift[0]) + bi * (1 << ql.shift[1]);
      y[i] = finish(sum, ql.shift[2], layer.activation, ql.relu6_limit);
    } else {
      y[i] = finish(a[i] * bi, ql.shift[0], layer.activation, ql.relu6_limit);
    }
  }
}

void concat(const QuantizedNetwork& qn, const Layer& layer, const QuantizedLayer& ql,
            Int8Values& v) {
  auto& y = v.q[layer.outputs[0]];
  y.clear();
  for (std::size_t k = 0; k < layer.inputs.size(); ++k) {
    for (std::int8_t q : v.q[layer.inputs[k]]) {
      y.push_back(saturate_int8(shift_round(q, ql.shift[k])));
    }
  }
  (void)qn;
}

void lookup(const Layer& layer, const QuantizedLayer& ql, Int8Values& v) {
  const auto& x = v.q[layer.inputs[0]];
  auto& y = v.q[layer.outputs[0]];
  y.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    y[i] = ql.lookup[x[i] + 128];
  }
}

void argmax(const QuantizedNetwork& qn, const Layer& layer, Int8Values& v) {
  const Plane in = plane_of(qn.network, layer.inputs[0]);
  const auto& x = v.q[layer.inputs[0]];
  auto& y = v.index[layer.outputs[0]];
  const std::size_t plane = static_cast<std::size_t>(in.h) * in.w;
  y.assign(plane, 0);
  for (std::size_t p = 0; p < plane; ++p) {
    int best = x[p];
    for (int c = 1; c < in.c; ++c) {
      if (x[c * plane + p] > best) {
        best = x[c * plane + p];
        y[p] = c;
      }
    }
  }
}

}  // namespace

void reference_int8_layer(const QuantizedNetwork& qn, std::size_t index, Int8Values& v) {
  const Layer& layer = qn.network.layers[index];
  const QuantizedLayer& ql = qn.layers[index];
  switch (layer.type) {
    case OpType::Conv:
      return conv(qn, layer, ql, v);
    case OpType::ConvTranspose:
      return conv_transpose(qn, layer, ql, v);
    case OpType::FullyConnected:
      return fully_connected(qn, layer, ql, v);
    case OpType::MaxPool:
      return max_pool(qn, layer, v);
    case OpType::MaxUnpool:
      return max_unpool(qn, layer, v);
    case OpType::AveragePool:
    case OpType::GlobalAveragePool:
      return average_pool(qn, layer, ql, v);
    case OpType::Resize:
      return resize(qn, layer, v);
    case OpType::Add:
    case OpType::Mul:
      return elementwise(qn, layer, ql, v);
    case OpType::Concat:
      return concat(qn, layer, ql, v);
    case OpType::Activation:
      return lookup(layer, ql, v);
    case OpType::ArgMax:
      return argmax(qn, layer, v);
    case OpType::BatchNorm:
      break;
  }
  throw Error("int8 reference: layer '" + layer.name + "' (" + op_name(layer.type) +
              ") has no int8 form");
}

Int8Values reference_int8(const QuantizedNetwork& qn,
                          const std::vector<std::vector<float>>& inputs) {
  const Network& net = qn.network;
  if (inputs.size() != net.inputs.size()) {
    throw Error("int8 reference of '" + net.name + "': " + std::to_string(inputs.size()) +
                " inputs for " + std::to_string(net.inputs.size()));
  }
  Int8Values v;
  v.q.resize(net.tensors.size());
  v.index.resize(net.tensors.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const int t = net.inputs[i];
    if (static_cast<std::int64_t>(inputs[i].size()) != net.tensors[t].shape.elements()) {
      throw Error("int8 reference of '" + net.name + "': input '" + net.tensors[t].name + "' has " +
                  std::to_string(inputs[i].size()) + " values");
    }
    v.q[t] = quantize_values(inputs[i], qn.fraction[t]);
  }
  for (std::size_t l = 0; l < net.layers.size(); ++l) {
    reference_int8_layer(qn, l, v);
  }
  return v;
}

std::vector<std::vector<float>> int8_outputs(const QuantizedNetwork& qn, const Int8Values& values) {
  std::vector<std::vector<float>> outputs;
  for (int t : qn.network.outputs) {
    if (qn.index_tensor[t]) {
      outputs.emplace_back(values.index[t].begin(), values.index[t].end());
    } else {
      outputs.push_back(dequantize_values(values.q[t], qn.fraction[t]));
    }
  }
  return outputs;
}

}  // namespace vkslam::cnn
