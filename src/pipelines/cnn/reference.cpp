#include "pipelines/cnn/reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

constexpr double kUnit = 1.0 / 16777216.0;  // u = 2^-24

std::string layer_label(const Layer& layer) {
  return std::string(op_name(layer.type)) + " layer '" + layer.name + "'";
}

const HostTensor& input_of(const Layer& layer, const std::vector<HostTensor>& tensors, int i) {
  if (i >= static_cast<int>(layer.inputs.size())) {
    throw Error("CNN reference: " + layer_label(layer) + " lacks input " + std::to_string(i));
  }
  const HostTensor& t = tensors.at(layer.inputs[i]);
  if (static_cast<std::int64_t>(t.data.size()) != t.shape.elements()) {
    throw Error("CNN reference: " + layer_label(layer) + " input " + std::to_string(i) +
                " has no values");
  }
  return t;
}

HostTensor make_output(const Network& network, const Layer& layer, int i) {
  HostTensor t;
  t.shape = network.tensors.at(layer.outputs.at(i)).shape;
  t.data.assign(static_cast<std::size_t>(t.shape.elements()), 0.0);
  return t;
}

struct Bounded {
  double value;
  double bound;
};

// The activation of a value that carries a bound, with the bound carried through the
// activation's Lipschitz constant plus its own rounding.
Bounded activate_bounded(Activation activation, Bounded x) {
  const double y = activate(activation, x.value);
  switch (activation) {
    case Activation::None:
    case Activation::Relu:
    case Activation::Relu6:
      return {y, x.bound};
    case Activation::HardSwish:
      return {y, 1.5 * x.bound + 8 * kUnit * (std::abs(y) + std::abs(x.value))};
    case Activation::Sigmoid:
      // exp's own error in GLSL is a few ulp of its argument's range; 2^-19 absolute covers the
      // float evaluation of 1 / (1 + exp(-x)) on (0, 1).
      return {y, 0.25 * x.bound + 0x1p-19};
  }
  return {y, x.bound};
}

void conv(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
          std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  const HostTensor& w = input_of(layer, tensors, 1);
  const bool has_bias = layer.inputs.size() > 2;
  const HostTensor* b = has_bias ? &input_of(layer, tensors, 2) : nullptr;
  HostTensor y = make_output(network, layer, 0);
  HostTensor yb = y;
  const int c_in = x.shape.c, h = x.shape.h, wd = x.shape.w;
  const int c_out = y.shape.c, oh = y.shape.h, ow = y.shape.w;
  const int g = layer.groups;
  const int icg = c_in / g, ocg = c_out / g;
  const int kh = layer.kernel_h, kw = layer.kernel_w;
  const double gamma = float_gamma(icg * kh * kw + 1);
  for (int oc = 0; oc < c_out; ++oc) {
    const int group = oc / ocg;
    for (int oy = 0; oy < oh; ++oy) {
      for (int ox = 0; ox < ow; ++ox) {
        double sum = has_bias ? b->data[oc] : 0.0;
        double magnitude = std::abs(sum);
        for (int ic = 0; ic < icg; ++ic) {
          const int c = group * icg + ic;
          for (int ky = 0; ky < kh; ++ky) {
            const int iy = oy * layer.stride_h - layer.pad_top + ky * layer.dilation_h;
            if (iy < 0 || iy >= h)
              continue;
            for (int kx = 0; kx < kw; ++kx) {
              const int ix = ox * layer.stride_w - layer.pad_left + kx * layer.dilation_w;
              if (ix < 0 || ix >= wd)
                continue;
              const double term = x.data[(std::size_t(c) * h + iy) * wd + ix] *
                                  w.data[((std::size_t(oc) * icg + ic) * kh + ky) * kw + kx];
              sum += term;
              magnitude += std::abs(term);
            }
          }
        }
        const Bounded out = activate_bounded(layer.activation, {sum, gamma * magnitude});
        const std::size_t i = (std::size_t(oc) * oh + oy) * ow + ox;
        y.data[i] = out.value;
        yb.data[i] = out.bound;
      }
    }
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (bounds)
    (*bounds)[layer.outputs[0]] = std::move(yb);
}

void conv_transpose(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
                    std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  const HostTensor& w = input_of(layer, tensors, 1);
  const bool has_bias = layer.inputs.size() > 2;
  const HostTensor* b = has_bias ? &input_of(layer, tensors, 2) : nullptr;
  HostTensor y = make_output(network, layer, 0);
  const int c_in = x.shape.c, h = x.shape.h, wd = x.shape.w;
  const int c_out = y.shape.c, oh = y.shape.h, ow = y.shape.w;
  const int g = layer.groups;
  const int icg = c_in / g, ocg = c_out / g;
  const int kh = layer.kernel_h, kw = layer.kernel_w;
  std::vector<double> magnitude(y.data.size(), 0.0);
  std::vector<int> terms(y.data.size(), 0);
  for (int oc = 0; oc < c_out; ++oc) {
    const double bias = has_bias ? b->data[oc] : 0.0;
    for (std::size_t i = 0; i < std::size_t(oh) * ow; ++i) {
      y.data[std::size_t(oc) * oh * ow + i] = bias;
      magnitude[std::size_t(oc) * oh * ow + i] = std::abs(bias);
    }
  }
  // The scatter form: every input pixel adds its kernel-weighted value to the outputs it covers.
  for (int c = 0; c < c_in; ++c) {
    const int group = c / icg;
    for (int iy = 0; iy < h; ++iy) {
      for (int ix = 0; ix < wd; ++ix) {
        const double v = x.data[(std::size_t(c) * h + iy) * wd + ix];
        for (int o = 0; o < ocg; ++o) {
          const int oc = group * ocg + o;
          for (int ky = 0; ky < kh; ++ky) {
            const int oy = iy * layer.stride_h - layer.pad_top + ky * layer.dilation_h;
            if (oy < 0 || oy >= oh)
              continue;
            for (int kx = 0; kx < kw; ++kx) {
              const int ox = ix * layer.stride_w - layer.pad_left + kx * layer.dilation_w;
              if (ox < 0 || ox >= ow)
                continue;
              const double term = v * w.data[((std::size_t(c) * ocg + o) * kh + ky) * kw + kx];
              const std::size_t i = (std::size_t(oc) * oh + oy) * ow + ox;
              y.data[i] += term;
              magnitude[i] += std::abs(term);
              ++terms[i];
            }
          }
        }
      }
    }
  }
  HostTensor yb = y;
  for (std::size_t i = 0; i < y.data.size(); ++i) {
    const Bounded out =
        activate_bounded(layer.activation, {y.data[i], float_gamma(terms[i] + 1) * magnitude[i]});
    y.data[i] = out.value;
    yb.data[i] = out.bound;
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (bounds)
    (*bounds)[layer.outputs[0]] = std::move(yb);
}

void batch_norm(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
                std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  const HostTensor& scale = input_of(layer, tensors, 1);
  const HostTensor& bias = input_of(layer, tensors, 2);
  const HostTensor& mean = input_of(layer, tensors, 3);
  const HostTensor& var = input_of(layer, tensors, 4);
  HostTensor y = make_output(network, layer, 0);
  HostTensor yb = y;
  const std::size_t plane = std::size_t(x.shape.h) * x.shape.w;
  for (int c = 0; c < x.shape.c; ++c) {
    const double a = scale.data[c] / std::sqrt(var.data[c] + double(layer.epsilon));
    for (std::size_t i = 0; i < plane; ++i) {
      const std::size_t k = c * plane + i;
      const double v = a * (x.data[k] - mean.data[c]) + bias.data[c];
      // The GPU folds to y = x a' + b' with a', b' rounded on the host from float inputs.
      const double bound =
          8 * kUnit *
          (std::abs(a * x.data[k]) + std::abs(a * mean.data[c]) + std::abs(bias.data[c]));
      const Bounded out = activate_bounded(layer.activation, {v, bound});
      y.data[k] = out.value;
      yb.data[k] = out.bound;
    }
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (bounds)
    (*bounds)[layer.outputs[0]] = std::move(yb);
}

void activation(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
                std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  HostTensor y = make_output(network, layer, 0);
  HostTensor yb = y;
  for (std::size_t i = 0; i < y.data.size(); ++i) {
    const Bounded out = activate_bounded(layer.activation, {x.data[i], 0.0});
    y.data[i] = out.value;
    yb.data[i] = out.bound;
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (bounds)
    (*bounds)[layer.outputs[0]] = std::move(yb);
}

void max_pool(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
              std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  HostTensor y = make_output(network, layer, 0);
  const bool with_indices = layer.outputs.size() > 1;
  HostTensor indices = with_indices ? make_output(network, layer, 1) : HostTensor{};
  const int h = x.shape.h, w = x.shape.w, oh = y.shape.h, ow = y.shape.w;
  for (int c = 0; c < x.shape.c; ++c) {
    for (int oy = 0; oy < oh; ++oy) {
      for (int ox = 0; ox < ow; ++ox) {
        double best = -std::numeric_limits<double>::infinity();
        int best_index = -1;
        for (int ky = 0; ky < layer.kernel_h; ++ky) {
          const int iy = oy * layer.stride_h - layer.pad_top + ky * layer.dilation_h;
          if (iy < 0 || iy >= h)
            continue;
          for (int kx = 0; kx < layer.kernel_w; ++kx) {
            const int ix = ox * layer.stride_w - layer.pad_left + kx * layer.dilation_w;
            if (ix < 0 || ix >= w)
              continue;
            const double v = x.data[(std::size_t(c) * h + iy) * w + ix];
            if (best_index < 0 || v > best) {
              best = v;
              best_index = iy * w + ix;
            }
          }
        }
        if (best_index < 0) {
          throw Error("CNN reference: " + layer_label(layer) + " has a window with no input");
        }
        const std::size_t i = (std::size_t(c) * oh + oy) * ow + ox;
        y.data[i] = best;
        if (with_indices)
          indices.data[i] = best_index;
      }
    }
  }
  if (bounds) {
    (*bounds)[layer.outputs[0]] = HostTensor{y.shape, std::vector<double>(y.data.size(), 0.0)};
    if (with_indices) {
      (*bounds)[layer.outputs[1]] =
          HostTensor{indices.shape, std::vector<double>(indices.data.size(), 0.0)};
    }
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (with_indices)
    tensors[layer.outputs[1]] = std::move(indices);
}

void max_unpool(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
                std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  const HostTensor& indices = input_of(layer, tensors, 1);
  HostTensor y = make_output(network, layer, 0);
  const std::size_t plane_in = std::size_t(x.shape.h) * x.shape.w;
  const std::size_t plane_out = std::size_t(y.shape.h) * y.shape.w;
  for (int c = 0; c < x.shape.c; ++c) {
    for (std::size_t i = 0; i < plane_in; ++i) {
      const double index = indices.data[c * plane_in + i];
      if (!(index >= 0) || index >= double(plane_out) || index != std::floor(index)) {
        throw Error("CNN reference: " + layer_label(layer) + " has index " + std::to_string(index) +
                    " outside its " + std::to_string(y.shape.h) + "x" + std::to_string(y.shape.w) +
                    " output plane");
      }
      y.data[c * plane_out + static_cast<std::size_t>(index)] = x.data[c * plane_in + i];
    }
  }
  if (bounds) {
    (*bounds)[layer.outputs[0]] = HostTensor{y.shape, std::vector<double>(y.data.size(), 0.0)};
  }
  tensors[layer.outputs[0]] = std::move(y);
}

void average_pool(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
                  std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  HostTensor y = make_output(network, layer, 0);
  HostTensor yb = y;
  const int h = x.shape.h, w = x.shape.w, oh = y.shape.h, ow = y.shape.w;
  for (int c = 0; c < x.shape.c; ++c) {
    for (int oy = 0; oy < oh; ++oy) {
      for (int ox = 0; ox < ow; ++ox) {
        double sum = 0, magnitude = 0;
        int count = 0, padded_count = 0;
        for (int ky = 0; ky < layer.kernel_h; ++ky) {
          const int iy = oy * layer.stride_h - layer.pad_top + ky * layer.dilation_h;
          for (int kx = 0; kx < layer.kernel_w; ++kx) {
            const int ix = ox * layer.stride_w - layer.pad_left + kx * layer.dilation_w;
            // Positions in the padding count for count_include_pad; past it they never do.
            const bool in_pad = iy >= -layer.pad_top && iy < h + layer.pad_bottom &&
                                ix >= -layer.pad_left && ix < w + layer.pad_right;
            if (in_pad)
              ++padded_count;
            if (iy < 0 || iy >= h || ix < 0 || ix >= w)
              continue;
            const double v = x.data[(std::size_t(c) * h + iy) * w + ix];
            sum += v;
            magnitude += std::abs(v);
            ++count;
          }
        }
        const int divisor = layer.count_include_pad ? padded_count : count;
        if (divisor == 0) {
          throw Error("CNN reference: " + layer_label(layer) + " has a window with no input");
        }
        const std::size_t i = (std::size_t(c) * oh + oy) * ow + ox;
        y.data[i] = sum / divisor;
        yb.data[i] = float_gamma(count + 2) * magnitude / divisor;
      }
    }
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (bounds)
    (*bounds)[layer.outputs[0]] = std::move(yb);
}

void global_average_pool(const Network& network, const Layer& layer,
                         std::vector<HostTensor>& tensors, std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  HostTensor y = make_output(network, layer, 0);
  HostTensor yb = y;
  const std::size_t plane = std::size_t(x.shape.h) * x.shape.w;
  for (int c = 0; c < x.shape.c; ++c) {
    double sum = 0, magnitude = 0;
    for (std::size_t i = 0; i < plane; ++i) {
      sum += x.data[c * plane + i];
      magnitude += std::abs(x.data[c * plane + i]);
    }
    y.data[c] = sum / double(plane);
    yb.data[c] = float_gamma(double(plane) + 2) * magnitude / double(plane);
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (bounds)
    (*bounds)[layer.outputs[0]] = std::move(yb);
}

// The nearest source index along one axis (see reference.hpp), in integers.
int nearest_source(ResizeCoordinates mode, int x, int in, int out) {
  long long s = 0;
  switch (mode) {
    case ResizeCoordinates::Asymmetric:
      s = (static_cast<long long>(x) * in) / out;
      break;
    case ResizeCoordinates::HalfPixel:
      s = (static_cast<long long>(2 * x + 1) * in) / (2LL * out);
      break;
    case ResizeCoordinates::AlignCorners:
      s = out > 1 ? (2LL * x * (in - 1) + (out - 1)) / (2LL * (out - 1)) : 0;
      break;
  }
  return static_cast<int>(std::clamp<long long>(s, 0, in - 1));
}

// The bilinear source coordinate along one axis as a rational num / den, clamped to [0, in-1].
struct Tap {
  int i0, i1;
  double frac;
};
Tap bilinear_source(ResizeCoordinates mode, int x, int in, int out) {
  long long num = 0, den = 1;
  switch (mode) {
    case ResizeCoordinates::Asymmetric:
      num = static_cast<long long>(x) * in;
      den = out;
      break;
    case ResizeCoordinates::HalfPixel:
      num = static_cast<long long>(2 * x + 1) * in - out;
      den = 2LL * out;
      break;
    case ResizeCoordinates::AlignCorners:
      num = out > 1 ? static_cast<long long>(x) * (in - 1) : 0;
      den = out > 1 ? out - 1 : 1;
      break;
  }
  if (num <= 0)
    return {0, std::min(1, in - 1), 0.0};
  long long i0 = num / den;
  if (i0 >= in - 1)
    return {in - 1, in - 1, 0.0};
  return {static_cast<int>(i0), static_cast<int>(i0 + 1), double(num - i0 * den) / double(den)};
}

void resize(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
            std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  HostTensor y = make_output(network, layer, 0);
  HostTensor yb = y;
  const int h = x.shape.h, w = x.shape.w, oh = y.shape.h, ow = y.shape.w;
  for (int c = 0; c < x.shape.c; ++c) {
    const double* plane = x.data.data() + std::size_t(c) * h * w;
    for (int oy = 0; oy < oh; ++oy) {
      for (int ox = 0; ox < ow; ++ox) {
        const std::size_t i = (std::size_t(c) * oh + oy) * ow + ox;
        if (layer.resize_mode == ResizeMode::Nearest) {
          const int sy = nearest_source(layer.resize_coordinates, oy, h, oh);
          const int sx = nearest_source(layer.resize_coordinates, ox, w, ow);
          y.data[i] = plane[std::size_t(sy) * w + sx];
          yb.data[i] = 0;
        } else {
          const Tap ty = bilinear_source(layer.resize_coordinates, oy, h, oh);
          const Tap tx = bilinear_source(layer.resize_coordinates, ox, w, ow);
          const double v00 = plane[std::size_t(ty.i0) * w + tx.i0];
          const double v01 = plane[std::size_t(ty.i0) * w + tx.i1];
          const double v10 = plane[std::size_t(ty.i1) * w + tx.i0];
          const double v11 = plane[std::size_t(ty.i1) * w + tx.i1];
          const double top = v00 + tx.frac * (v01 - v00);
          const double bottom = v10 + tx.frac * (v11 - v10);
          y.data[i] = top + ty.frac * (bottom - top);
          // Two-step lerps in float, each weight rounded once from an exact rational: a few
          // roundings of values no larger than the four taps.
          const double magnitude = std::abs(v00) + std::abs(v01) + std::abs(v10) + std::abs(v11);
          yb.data[i] = float_gamma(16) * magnitude;
        }
      }
    }
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (bounds)
    (*bounds)[layer.outputs[0]] = std::move(yb);
}

void concat(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
            std::vector<HostTensor>* bounds) {
  HostTensor y = make_output(network, layer, 0);
  std::size_t offset = 0;
  for (std::size_t k = 0; k < layer.inputs.size(); ++k) {
    const HostTensor& x = input_of(layer, tensors, static_cast<int>(k));
    std::copy(x.data.begin(), x.data.end(), y.data.begin() + static_cast<std::ptrdiff_t>(offset));
    offset += x.data.size();
  }
  if (bounds) {
    (*bounds)[layer.outputs[0]] = HostTensor{y.shape, std::vector<double>(y.data.size(), 0.0)};
  }
  tensors[layer.outputs[0]] = std::move(y);
}

void binary(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
            std::vector<HostTensor>* bounds) {
  const HostTensor& a = input_of(layer, tensors, 0);
  const HostTensor& b = input_of(layer, tensors, 1);
  HostTensor y = make_output(network, layer, 0);
  HostTensor yb = y;
  const Shape s = y.shape;
  for (int c = 0; c < s.c; ++c) {
    for (int yy = 0; yy < s.h; ++yy) {
      for (int xx = 0; xx < s.w; ++xx) {
        const double va = a.data[(std::size_t(c) * s.h + yy) * s.w + xx];
        const int bc = b.shape.c == 1 ? 0 : c, by = b.shape.h == 1 ? 0 : yy,
                  bx = b.shape.w == 1 ? 0 : xx;
        const double vb = b.data[(std::size_t(bc) * b.shape.h + by) * b.shape.w + bx];
        const double v = layer.type == OpType::Add ? va + vb : va * vb;
        const std::size_t i = (std::size_t(c) * s.h + yy) * s.w + xx;
        const Bounded out = activate_bounded(layer.activation, {v, kUnit * std::abs(v)});
        y.data[i] = out.value;
        yb.data[i] = out.bound;
      }
    }
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (bounds)
    (*bounds)[layer.outputs[0]] = std::move(yb);
}

void fully_connected(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
                     std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  const HostTensor& w = input_of(layer, tensors, 1);
  const bool has_bias = layer.inputs.size() > 2;
  const HostTensor* b = has_bias ? &input_of(layer, tensors, 2) : nullptr;
  HostTensor y = make_output(network, layer, 0);
  HostTensor yb = y;
  const std::size_t n = x.data.size();
  for (int o = 0; o < y.shape.c; ++o) {
    double sum = has_bias ? b->data[o] : 0.0;
    double magnitude = std::abs(sum);
    for (std::size_t i = 0; i < n; ++i) {
      const double term = x.data[i] * w.data[o * n + i];
      sum += term;
      magnitude += std::abs(term);
    }
    const Bounded out =
        activate_bounded(layer.activation, {sum, float_gamma(double(n) + 1) * magnitude});
    y.data[o] = out.value;
    yb.data[o] = out.bound;
  }
  tensors[layer.outputs[0]] = std::move(y);
  if (bounds)
    (*bounds)[layer.outputs[0]] = std::move(yb);
}

void arg_max(const Network& network, const Layer& layer, std::vector<HostTensor>& tensors,
             std::vector<HostTensor>* bounds) {
  const HostTensor& x = input_of(layer, tensors, 0);
  HostTensor y = make_output(network, layer, 0);
  const std::size_t plane = std::size_t(x.shape.h) * x.shape.w;
  for (std::size_t i = 0; i < plane; ++i) {
    int best = 0;
    for (int c = 1; c < x.shape.c; ++c) {
      if (x.data[c * plane + i] > x.data[best * plane + i])
        best = c;
    }
    y.data[i] = best;
  }
  if (bounds) {
    (*bounds)[layer.outputs[0]] = HostTensor{y.shape, std::vector<double>(y.data.size(), 0.0)};
  }
  tensors[layer.outputs[0]] = std::move(y);
}

}  // namespace

double float_gamma(double n) {
  return n * kUnit / (1.0 - n * kUnit);
}

double activate(Activation activation, double x) {
  switch (activation) {
    case Activation::None:
      return x;
    case Activation::Relu:
      return std::max(x, 0.0);
    case Activation::Relu6:
      return std::clamp(x, 0.0, 6.0);
    case Activation::HardSwish:
      return x * std::clamp(x + 3.0, 0.0, 6.0) / 6.0;
    case Activation::Sigmoid:
      return 1.0 / (1.0 + std::exp(-x));
  }
  return x;
}

void run_reference_layer(const Network& network, const Layer& layer,
                         std::vector<HostTensor>& tensors, std::vector<HostTensor>* bounds) {
  if (bounds && bounds->size() != tensors.size())
    bounds->resize(tensors.size());
  switch (layer.type) {
    case OpType::Conv:
      return conv(network, layer, tensors, bounds);
    case OpType::ConvTranspose:
      return conv_transpose(network, layer, tensors, bounds);
    case OpType::BatchNorm:
      return batch_norm(network, layer, tensors, bounds);
    case OpType::Activation:
      return activation(network, layer, tensors, bounds);
    case OpType::MaxPool:
      return max_pool(network, layer, tensors, bounds);
    case OpType::MaxUnpool:
      return max_unpool(network, layer, tensors, bounds);
    case OpType::AveragePool:
      return average_pool(network, layer, tensors, bounds);
    case OpType::GlobalAveragePool:
      return global_average_pool(network, layer, tensors, bounds);
    case OpType::Resize:
      return resize(network, layer, tensors, bounds);
    case OpType::Concat:
      return concat(network, layer, tensors, bounds);
    case OpType::Add:
    case OpType::Mul:
      return binary(network, layer, tensors, bounds);
    case OpType::FullyConnected:
      return fully_connected(network, layer, tensors, bounds);
    case OpType::ArgMax:
      return arg_max(network, layer, tensors, bounds);
  }
  throw Error("CNN reference: " + layer_label(layer) + " is not supported");
}

std::vector<HostTensor> run_reference(const Network& network,
                                      const std::vector<HostTensor>& inputs) {
  if (inputs.size() != network.inputs.size()) {
    throw Error("CNN reference: network '" + network.name + "' takes " +
                std::to_string(network.inputs.size()) + " inputs, got " +
                std::to_string(inputs.size()));
  }
  std::vector<HostTensor> tensors(network.tensors.size());
  for (std::size_t t = 0; t < network.tensors.size(); ++t) {
    const Tensor& tensor = network.tensors[t];
    if (tensor.constant) {
      tensors[t].shape = tensor.shape;
      tensors[t].data.assign(tensor.data.begin(), tensor.data.end());
    }
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const Tensor& tensor = network.tensors.at(network.inputs[i]);
    if (!(inputs[i].shape == tensor.shape) ||
        static_cast<std::int64_t>(inputs[i].data.size()) != tensor.shape.elements()) {
      throw Error("CNN reference: input '" + tensor.name + "' has the wrong shape or size");
    }
    tensors[network.inputs[i]] = inputs[i];
  }
  for (const Layer& layer : network.layers) {
    run_reference_layer(network, layer, tensors);
  }
  return tensors;
}

}  // namespace vkslam::cnn
