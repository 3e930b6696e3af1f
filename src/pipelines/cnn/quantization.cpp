#include "pipelines/cnn/quantization.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipelines/cnn/reference.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::cnn {

int fraction_for_max(double max_abs, int max_fraction) {
  if (!(max_abs > 0) || !std::isfinite(max_abs)) {
    return max_fraction;
  }
  int f = static_cast<int>(std::floor(std::log2(kInt8Max / max_abs)));
  // log2 may round across an integer: make max_abs * 2^f <= 127 hold exactly.
  while (std::ldexp(max_abs, f) > kInt8Max) {
    --f;
  }
  while (std::ldexp(max_abs, f + 1) <= kInt8Max) {
    ++f;
  }
  return std::clamp(f, kMinFraction, max_fraction);
}

std::int32_t shift_round(std::int32_t value, int shift) {
  if (shift > 0) {
    // Wrapping 32-bit addition, as the shaders' int arithmetic.
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(value) + (1u << (shift - 1))) >>
           shift;
  }
  const std::int32_t clamped = std::clamp(value, kInt8Min, kInt8Max);
  return clamped * (1 << std::min(-shift, 8));
}

std::int8_t saturate_int8(std::int32_t value) {
  return static_cast<std::int8_t>(std::clamp(value, kInt8Min, kInt8Max));
}

namespace {

bool lookup_activation(Activation activation) {
  return activation == Activation::HardSwish || activation == Activation::Sigmoid;
}

// Rounds half away from zero (eq. 2's round) and saturates to the given range.
std::int32_t round_saturate(double value, double limit) {
  return static_cast<std::int32_t>(std::clamp(std::round(value), -limit, limit));
}

int filters_of(const Network& network, const Layer& layer) {
  const Shape& weight = network.tensors[layer.inputs[1]].shape;
  if (layer.type == OpType::ConvTranspose) {
    return weight.c * layer.groups;
  }
  return weight.n;
}

// The index in the weight tensor of every weight of output channel `oc`.
std::vector<std::size_t> filter_weights(const Network& network, const Layer& layer, int oc) {
  const Shape& weight = network.tensors[layer.inputs[1]].shape;
  std::vector<std::size_t> indices;
  if (layer.type == OpType::ConvTranspose) {
    // [C_in, C_out / groups, kH, kW]
    const int out_per_group = weight.c;
    const int in_per_group = weight.n / layer.groups;
    const int group = oc / out_per_group;
    const int local = oc % out_per_group;
    const std::size_t taps = static_cast<std::size_t>(weight.h) * weight.w;
    for (int ic = group * in_per_group; ic < (group + 1) * in_per_group; ++ic) {
      const std::size_t base = (static_cast<std::size_t>(ic) * out_per_group + local) * taps;
      for (std::size_t t = 0; t < taps; ++t) {
        indices.push_back(base + t);
      }
    }
    return indices;
  }
  const std::size_t per_filter = static_cast<std::size_t>(weight.c) * weight.h * weight.w;
  for (std::size_t i = 0; i < per_filter; ++i) {
    indices.push_back(static_cast<std::size_t>(oc) * per_filter + i);
  }
  return indices;
}

struct FilterGroup {
  int fraction;
  std::vector<int> filters;
};

// Groups filters by their own eq. 1 fraction, then merges neighbouring groups (the cheapest merge
// first: filters moved times bits lost) until at most max_groups remain.
std::vector<FilterGroup> group_filters(const std::vector<double>& filter_max_abs, int max_groups) {
  std::map<int, std::vector<int>, std::greater<>> by_fraction;
  for (int oc = 0; oc < static_cast<int>(filter_max_abs.size()); ++oc) {
    by_fraction[fraction_for_max(filter_max_abs[oc], kMaxWeightFraction)].push_back(oc);
  }
  std::vector<FilterGroup> groups;  // fractions descending
  groups.reserve(by_fraction.size());
  for (auto& [fraction, filters] : by_fraction) {
    groups.push_back({fraction, std::move(filters)});
  }
  while (static_cast<int>(groups.size()) > std::max(max_groups, 1)) {
    std::size_t best = 0;
    long best_cost = -1;
    for (std::size_t g = 0; g + 1 < groups.size(); ++g) {
      const long cost = static_cast<long>(groups[g].filters.size()) *
                        (groups[g].fraction - groups[g + 1].fraction);
      if (best_cost < 0 || cost < best_cost) {
        best_cost = cost;
        best = g;
      }
    }
    auto& keep = groups[best + 1];
    keep.filters.insert(keep.filters.end(), groups[best].filters.begin(),
                        groups[best].filters.end());
    std::sort(keep.filters.begin(), keep.filters.end());
    groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return groups;
}

void quantize_weighted_layer(const Network& network, const Layer& layer,
                             const std::vector<int>& fraction, const QuantizationOptions& options,
                             QuantizedLayer& out) {
  const Tensor& weight = network.tensors[layer.inputs[1]];
  const int filters = filters_of(network, layer);
  const int f_in = fraction[layer.inputs[0]];
  const int f_out = fraction[layer.outputs[0]];
  std::vector<std::vector<std::size_t>> members(filters);
  std::vector<double> filter_max(filters, 0.0);
  for (int oc = 0; oc < filters; ++oc) {
    members[oc] = filter_weights(network, layer, oc);
    for (std::size_t i : members[oc]) {
      filter_max[oc] = std::max(filter_max[oc], std::abs(static_cast<double>(weight.data[i])));
    }
  }
  const std::vector<FilterGroup> groups = group_filters(filter_max, options.max_filter_groups);
  out.weights.assign(weight.data.size(), 0);
  out.filter_group.assign(filters, 0);
  out.group_fraction.clear();
  out.bias.assign(filters, 0);
  out.shift.assign(filters, 0);
  const bool has_bias = layer.inputs.size() > 2 && layer.inputs[2] >= 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    // The requantization shift must stay within kMaxShift.
    const int f_w = std::min(groups[g].fraction, kMaxShift + f_out - f_in);
    out.group_fraction.push_back(f_w);
    for (int oc : groups[g].filters) {
      out.filter_group[oc] = static_cast<int>(g);
      std::int64_t magnitude = 0;
      for (std::size_t i : members[oc]) {
        out.weights[i] = static_cast<std::int8_t>(
            round_saturate(std::ldexp(static_cast<double>(weight.data[i]), f_w), kInt8Max));
        magnitude += std::abs(out.weights[i]);
      }
      if (has_bias) {
        const double bias = network.tensors[layer.inputs[2]].data[oc];
        out.bias[oc] = round_saturate(std::ldexp(bias, f_in + f_w), kMaxBias);
      }
      out.shift[oc] = f_in + f_w - f_out;
      // int32 accumulation must not overflow: |sum| <= 128 * sum |w'| + |bias|.
      if (magnitude * 128 + std::abs(static_cast<std::int64_t>(out.bias[oc])) >= (1ll << 31)) {
        throw Error("int8 quantization: layer '" + layer.name +
                    "' can overflow its int32 accumulator (output channel " + std::to_string(oc) +
                    ")");
      }
    }
  }
  if (layer.activation == Activation::Relu6) {
    out.relu6_limit = round_saturate(std::ldexp(6.0, f_out), kInt8Max);
  }
}

bool keeps_input_fraction(OpType type) {
  switch (type) {
    case OpType::MaxPool:
    case OpType::MaxUnpool:
    case OpType::Resize:
      return true;
    default:
      return false;
  }
}

}  // namespace

Network prepare_for_int8(const Network& network) {
  Network prepared = network;
  infer_shapes(prepared);
  fold_batch_norm(prepared);
  std::vector<Layer> layers;
  for (Layer layer : prepared.layers) {
    if (layer.type == OpType::BatchNorm) {
      // y = scale (x - mean) / sqrt(var + eps) + bias as a depthwise 1x1 convolution.
      const int channels = prepared.tensors[layer.inputs[0]].shape.c;
      const auto& scale = prepared.tensors[layer.inputs[1]].data;
      const auto& bias = prepared.tensors[layer.inputs[2]].data;
      const auto& mean = prepared.tensors[layer.inputs[3]].data;
      const auto& variance = prepared.tensors[layer.inputs[4]].data;
      Tensor weight{layer.name + ".int8_weight", Shape{channels, 1, 1, 1}, {}, true};
      Tensor shift{layer.name + ".int8_bias", Shape{1, channels, 1, 1}, {}, true};
      for (int c = 0; c < channels; ++c) {
        const double k = scale[c] / std::sqrt(static_cast<double>(variance[c]) + layer.epsilon);
        weight.data.push_back(static_cast<float>(k));
        shift.data.push_back(static_cast<float>(bias[c] - k * mean[c]));
      }
      Layer conv;
      conv.type = OpType::Conv;
      conv.name = layer.name;
      conv.groups = channels;
      conv.activation = layer.activation;
      conv.inputs = {layer.inputs[0], prepared.add_tensor(std::move(weight)),
                     prepared.add_tensor(std::move(shift))};
      conv.outputs = layer.outputs;
      layer = conv;
    }
    if (layer.type != OpType::Activation && lookup_activation(layer.activation)) {
      // The activation becomes its own layer so the pre-activation values get a fraction length.
      const int output = layer.outputs[0];
      Tensor pre{prepared.tensors[output].name + ".pre_activation", {}, {}, false};
      const int pre_index = prepared.add_tensor(std::move(pre));
      Layer activation;
      activation.type = OpType::Activation;
      activation.name = layer.name + ".activation";
      activation.activation = layer.activation;
      activation.inputs = {pre_index};
      activation.outputs = {output};
      layer.activation = Activation::None;
      layer.outputs[0] = pre_index;
      layers.push_back(layer);
      layers.push_back(activation);
      continue;
    }
    layers.push_back(layer);
  }
  prepared.layers = std::move(layers);
  infer_shapes(prepared);
  return prepared;
}

void accumulate_calibration(const Network& prepared, const std::vector<std::vector<float>>& values,
                            CalibrationStats& stats, double quantile) {
  if (values.size() != prepared.tensors.size()) {
    throw Error("int8 calibration: the fp32 run gave " + std::to_string(values.size()) +
                " tensors, the network has " + std::to_string(prepared.tensors.size()));
  }
  stats.max_abs.resize(prepared.tensors.size(), 0.0);
  for (std::size_t t = 0; t < values.size(); ++t) {
    if (prepared.tensors[t].constant) {
      continue;
    }
    if (values[t].empty()) {
      continue;
    }
    double range = 0;
    if (quantile >= 1.0) {
      for (float v : values[t]) {
        range = std::max(range, std::abs(static_cast<double>(v)));
      }
    } else {
      std::vector<float> magnitude(values[t].size());
      std::transform(values[t].begin(), values[t].end(), magnitude.begin(),
                     [](float v) { return std::abs(v); });
      // The smallest |x| that at least `quantile` of the values do not exceed: on a tensor of
      // fewer than 1 / (1 - quantile) values, its largest.
      const double n = static_cast<double>(magnitude.size());
      const auto k = static_cast<std::size_t>(
          std::clamp(std::ceil(std::clamp(quantile, 0.0, 1.0) * n) - 1.0, 0.0, n - 1.0));
      std::nth_element(magnitude.begin(), magnitude.begin() + static_cast<std::ptrdiff_t>(k),
                       magnitude.end());
      range = magnitude[k];
    }
    stats.max_abs[t] = std::max(stats.max_abs[t], range);
  }
  ++stats.images;
}

QuantizedNetwork quantize(const Network& prepared, const CalibrationStats& stats,
                          const QuantizationOptions& options) {
  if (stats.images == 0 || stats.max_abs.size() != prepared.tensors.size()) {
    throw Error("int8 quantization of '" + prepared.name + "': no calibration run");
  }
  std::vector<int> fraction(prepared.tensors.size(), 0);
  for (std::size_t t = 0; t < fraction.size(); ++t) {
    fraction[t] = fraction_for_max(stats.max_abs[t], kMaxActivationFraction);
  }
  return quantize_with_fractions(prepared, fraction, options);
}

QuantizedNetwork quantize_with_fractions(const Network& prepared,
                                         const std::vector<int>& tensor_fraction,
                                         const QuantizationOptions& options) {
  if (tensor_fraction.size() != prepared.tensors.size()) {
    throw Error("int8 quantization of '" + prepared.name +
                "': " + std::to_string(tensor_fraction.size()) + " fraction lengths for " +
                std::to_string(prepared.tensors.size()) + " tensors");
  }
  QuantizedNetwork q;
  q.network = prepared;
  q.fraction = tensor_fraction;
  q.index_tensor.assign(prepared.tensors.size(), false);
  q.layers.resize(prepared.layers.size());
  for (std::size_t t = 0; t < prepared.tensors.size(); ++t) {
    if (prepared.tensors[t].constant) {
      q.fraction[t] = 0;
    } else {
      q.fraction[t] = std::clamp(q.fraction[t], kMinFraction, kMaxActivationFraction);
    }
  }
  // Forced fraction lengths, in layer order (a layer's output is the next layer's input).
  for (const Layer& layer : prepared.layers) {
    const int out = layer.outputs[0];
    if (layer.type == OpType::MaxPool && layer.outputs.size() > 1) {
      q.index_tensor[layer.outputs[1]] = true;
      q.fraction[layer.outputs[1]] = 0;
    }
    if (layer.type == OpType::ArgMax) {
      q.index_tensor[out] = true;
      q.fraction[out] = 0;
    } else if (keeps_input_fraction(layer.type)) {
      q.fraction[out] = q.fraction[layer.inputs[0]];
    } else if (layer.type == OpType::AveragePool || layer.type == OpType::GlobalAveragePool) {
      // At least the input's fraction, at most 8 more, and 2 count 128 2^d < 2^31 (int32).
      const Shape& in = prepared.tensors[layer.inputs[0]].shape;
      const int count =
          layer.type == OpType::GlobalAveragePool ? in.h * in.w : layer.kernel_h * layer.kernel_w;
      const int most = std::min(8, 22 - static_cast<int>(std::ceil(std::log2(count))));
      const int f_in = q.fraction[layer.inputs[0]];
      q.fraction[out] = std::clamp(q.fraction[out], f_in, f_in + std::max(most, 0));
    } else if (layer.type == OpType::Concat) {
      int f = kMaxActivationFraction;
      for (int input : layer.inputs) {
        f = std::min(f, q.fraction[input]);
      }
      q.fraction[out] = f;
    }
  }
  for (std::size_t l = 0; l < prepared.layers.size(); ++l) {
    const Layer& layer = prepared.layers[l];
    QuantizedLayer& ql = q.layers[l];
    const int f_out = q.fraction[layer.outputs[0]];
    switch (layer.type) {
      case OpType::Conv:
      case OpType::ConvTranspose:
      case OpType::FullyConnected:
        quantize_weighted_layer(prepared, layer, q.fraction, options, ql);
        break;
      case OpType::Activation: {
        const int f_in = q.fraction[layer.inputs[0]];
        ql.lookup.resize(256);
        for (int i = 0; i < 256; ++i) {
          const double x = std::ldexp(static_cast<double>(i - 128), -f_in);
          const double y = std::ldexp(activate(layer.activation, x), f_out);
          ql.lookup[i] =
              saturate_int8(static_cast<std::int32_t>(std::clamp(std::floor(y + 0.5), -1e6, 1e6)));
        }
        break;
      }
      case OpType::Add: {
        if (prepared.tensors[layer.inputs[1]].constant ||
            prepared.tensors[layer.inputs[0]].constant) {
          throw Error("int8 quantization: layer '" + layer.name +
                      "' (Add) has a constant operand, which the int8 path does not take");
        }
        const int fa = q.fraction[layer.inputs[0]];
        const int fb = q.fraction[layer.inputs[1]];
        const int aligned = std::max(fa, fb);
        // Aligning is a left shift of an int8: at most 16 bits keeps the sum within int32.
        ql.shift = {aligned - fa, aligned - fb, aligned - f_out};
        if (aligned - std::min(fa, fb) > 16) {
          throw Error("int8 quantization: layer '" + layer.name +
                      "' adds tensors whose fraction lengths differ by more than 16");
        }
        break;
      }
      case OpType::Mul:
        if (prepared.tensors[layer.inputs[1]].constant ||
            prepared.tensors[layer.inputs[0]].constant) {
          throw Error("int8 quantization: layer '" + layer.name +
                      "' (Mul) has a constant operand, which the int8 path does not take");
        }
        ql.shift = {q.fraction[layer.inputs[0]] + q.fraction[layer.inputs[1]] - f_out};
        break;
      case OpType::AveragePool:
      case OpType::GlobalAveragePool:
        ql.shift = {f_out - q.fraction[layer.inputs[0]]};  // the sum's left shift, 0..8
        break;
      case OpType::Concat:
        for (int input : layer.inputs) {
          ql.shift.push_back(q.fraction[input] - f_out);
        }
        break;
      case OpType::BatchNorm:
        throw Error("int8 quantization: BatchNorm '" + layer.name + "' was not prepared");
      default:
        break;
    }
    if (layer.activation == Activation::Relu6) {
      ql.relu6_limit = round_saturate(std::ldexp(6.0, f_out), kInt8Max);
    }
    for (int s : ql.shift) {
      if (s > kMaxShift) {
        throw Error("int8 quantization: layer '" + layer.name + "' needs a shift of " +
                    std::to_string(s) + " bits (more than " + std::to_string(kMaxShift) + ")");
      }
    }
  }
  return q;
}

Fp32Forward cpu_fp32_forward() {
  return [](const Network& network, const std::vector<std::vector<float>>& inputs) {
    std::vector<HostTensor> host;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      host.push_back({network.tensors[network.inputs.at(i)].shape,
                      std::vector<double>(inputs[i].begin(), inputs[i].end())});
    }
    std::vector<std::vector<float>> values;
    for (const HostTensor& tensor : run_reference(network, host)) {
      values.emplace_back(tensor.data.begin(), tensor.data.end());
    }
    return values;
  };
}

Fp32Forward gpu_fp32_forward(vk::Context& context) {
  struct Cache {
    const Network* network = nullptr;
    std::string name;
    std::size_t tensors = 0;
    std::unique_ptr<NetworkRuntime> runtime;
  };
  auto cache = std::make_shared<Cache>();
  return [&context, cache](const Network& network, const std::vector<std::vector<float>>& inputs) {
    if (!cache->runtime || cache->network != &network || cache->name != network.name ||
        cache->tensors != network.tensors.size()) {
      RuntimeOptions options;
      options.schedule = Schedule::LayerByLayer;
      options.keep_all_tensors = true;
      options.fold_batch_norm = false;  // keep the tensors indexed as the caller's network
      cache->runtime = std::make_unique<NetworkRuntime>(context, network, options);
      cache->network = &network;
      cache->name = network.name;
      cache->tensors = network.tensors.size();
    }
    NetworkRuntime& runtime = *cache->runtime;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      runtime.set_input(i, inputs[i]);
    }
    runtime.run();
    std::vector<std::vector<float>> values(network.tensors.size());
    for (std::size_t t = 0; t < values.size(); ++t) {
      if (!network.tensors[t].constant && runtime.readable(static_cast<int>(t))) {
        values[t] = runtime.read(static_cast<int>(t));
      }
    }
    return values;
  };
}

QuantizedNetwork calibrate(const Network& network,
                           std::span<const std::vector<std::vector<float>>> calibration_inputs,
                           const Fp32Forward& forward, const QuantizationOptions& options) {
  if (calibration_inputs.empty()) {
    throw Error("int8 calibration of '" + network.name + "': no calibration input");
  }
  const Network prepared = prepare_for_int8(network);
  CalibrationStats stats;
  for (const auto& inputs : calibration_inputs) {
    accumulate_calibration(prepared, forward(prepared, inputs), stats, options.activation_quantile);
  }
  return quantize(prepared, stats, options);
}

std::vector<float> preprocess_rgb_unit(const cv::Mat& bgr, const Shape& input) {
  if (input.c != 3) {
    throw Error("image preprocessing: the network input has " + std::to_string(input.c) +
                " channels, an RGB image 3");
  }
  cv::Mat resized;
  cv::resize(bgr, resized, cv::Size(input.w, input.h), 0, 0, cv::INTER_LINEAR);
  std::vector<float> values(static_cast<std::size_t>(3) * input.h * input.w);
  const std::size_t plane = static_cast<std::size_t>(input.h) * input.w;
  for (int y = 0; y < input.h; ++y) {
    for (int x = 0; x < input.w; ++x) {
      const cv::Vec3b pixel = resized.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        values[c * plane + static_cast<std::size_t>(y) * input.w + x] = pixel[2 - c] / 255.0f;
      }
    }
  }
  return values;
}

QuantizedNetwork calibrate_from_folder(const Network& network, const std::filesystem::path& folder,
                                       const Preprocess& preprocess, const Fp32Forward& forward,
                                       const QuantizationOptions& options) {
  if (!std::filesystem::is_directory(folder)) {
    throw Error("--calibration " + folder.string() + ": not a folder");
  }
  if (network.inputs.size() != 1) {
    throw Error("int8 calibration from images: network '" + network.name + "' has " +
                std::to_string(network.inputs.size()) + " inputs, not one");
  }
  std::vector<std::filesystem::path> images;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (entry.is_regular_file() &&
        (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp")) {
      images.push_back(entry.path());
    }
  }
  std::sort(images.begin(), images.end());
  if (images.empty()) {
    throw Error("--calibration " + folder.string() + ": no image (png, jpg, bmp) in the folder");
  }
  Network shaped = network;
  infer_shapes(shaped);
  const Shape input = shaped.tensors[shaped.inputs[0]].shape;
  std::vector<std::vector<std::vector<float>>> inputs;
  for (const auto& path : images) {
    const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (bgr.empty()) {
      throw Error("--calibration: " + path.string() + " is not a readable image");
    }
    inputs.push_back({preprocess(bgr, input)});
  }
  return calibrate(network, inputs, forward, options);
}

void save_fractions(const QuantizedNetwork& quantized, const std::filesystem::path& path) {
  nlohmann::ordered_json fractions = nlohmann::ordered_json::object();
  for (std::size_t t = 0; t < quantized.network.tensors.size(); ++t) {
    const Tensor& tensor = quantized.network.tensors[t];
    if (!tensor.constant && !quantized.index_tensor[t]) {
      fractions[tensor.name] = quantized.fraction[t];
    }
  }
  nlohmann::ordered_json doc;
  doc["format"] = "vkslam-int8-fractions";
  doc["version"] = 1;
  doc["network"] = quantized.network.name;
  doc["fractions"] = fractions;
  util::write_text_atomic(path, doc.dump(2) + "\n");
}

QuantizedNetwork load_fractions(const Network& network, const std::filesystem::path& path,
                                const QuantizationOptions& options) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(util::read_text(path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path.string() + ": not a fraction-length file (" + e.what() + ")");
  }
  if (!doc.is_object() || !doc.contains("format") || doc["format"] != "vkslam-int8-fractions" ||
      !doc.contains("fractions") || !doc["fractions"].is_object()) {
    throw Error(path.string() + ": not a vkslam-int8-fractions file");
  }
  const Network prepared = prepare_for_int8(network);
  std::vector<int> fraction(prepared.tensors.size(), 0);
  const auto& fractions = doc["fractions"];
  for (std::size_t t = 0; t < prepared.tensors.size(); ++t) {
    const Tensor& tensor = prepared.tensors[t];
    if (tensor.constant) {
      continue;
    }
    const auto it = fractions.find(tensor.name);
    if (it == fractions.end()) {
      bool index = false;
      for (const Layer& layer : prepared.layers) {
        index = index ||
                (layer.type == OpType::ArgMax && layer.outputs[0] == static_cast<int>(t)) ||
                (layer.type == OpType::MaxPool && layer.outputs.size() > 1 &&
                 layer.outputs[1] == static_cast<int>(t));
      }
      if (index) {
        continue;
      }
      throw Error(path.string() + ": no fraction length for tensor '" + tensor.name + "'");
    }
    if (!it->is_number_integer()) {
      throw Error(path.string() + ": the fraction length of '" + tensor.name +
                  "' is not an integer");
    }
    fraction[t] = it->get<int>();
  }
  return quantize_with_fractions(prepared, fraction, options);
}

}  // namespace vkslam::cnn
