#include "vkslam/network.hpp"

#include <optional>

#include "api/access.hpp"
#include "pipelines/cnn/quantization.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "pipelines/cnn/runtime_int8.hpp"
#include "slam/segmentation/segmentation_model.hpp"

namespace vkslam {
namespace detail {

struct NetworkImpl {
  std::string spec;
  NetworkSchedule schedule = NetworkSchedule::Fused;
  std::vector<TensorSpec> inputs, outputs;
  std::optional<cnn::NetworkRuntime> fp32;
  std::unique_ptr<cnn::Int8Runtime> int8;

  const cnn::Network& network() const { return int8 ? int8->network().network : fp32->network(); }
  const vk::Graph& graph() const { return int8 ? int8->graph() : fp32->graph(); }
};

}  // namespace detail

namespace {

std::vector<TensorSpec> specs_of(const cnn::Network& network, const std::vector<int>& tensors) {
  std::vector<TensorSpec> out;
  for (int t : tensors) {
    const cnn::Tensor& tensor = network.tensors[t];
    out.push_back({tensor.name, tensor.shape.n, tensor.shape.c, tensor.shape.h, tensor.shape.w});
  }
  return out;
}

// `what` names the vectors in the message ("input", "calibration input 2").
void check_inputs(const std::string& spec, const std::vector<TensorSpec>& specs,
                  const std::vector<std::vector<float>>& inputs, const std::string& what) {
  if (inputs.size() != specs.size()) {
    throw Error("Network " + spec + ": " + what + " has " + std::to_string(inputs.size()) +
                " tensors, the network takes " + std::to_string(specs.size()));
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const TensorSpec& s = specs[i];
    if (inputs[i].size() != s.elements()) {
      throw Error("Network " + spec + ": " + what + " '" + s.name + "' has " +
                  std::to_string(inputs[i].size()) + " values, its shape " + std::to_string(s.n) +
                  "x" + std::to_string(s.c) + "x" + std::to_string(s.h) + "x" +
                  std::to_string(s.w) + " takes " + std::to_string(s.elements()));
    }
  }
}

}  // namespace

Network::Network(Context& context, const std::string& model_spec, const NetworkParams& params)
    : impl_(std::make_unique<detail::NetworkImpl>()) {
  vk::Context& runtime = detail::ContextAccess::runtime(context);
  impl_->spec = model_spec;
  impl_->schedule = params.schedule;
  cnn::Network network = slam::load_segmentation_model(model_spec).network;
  impl_->inputs = specs_of(network, network.inputs);
  impl_->outputs = specs_of(network, network.outputs);
  if (params.precision == Precision::Fp32) {
    cnn::RuntimeOptions options;
    options.schedule = params.schedule == NetworkSchedule::Fused ? cnn::Schedule::Fused
                                                                 : cnn::Schedule::LayerByLayer;
    impl_->fp32.emplace(runtime, std::move(network), options);
    return;
  }
  if (params.calibration_inputs.empty()) {
    throw Error("Network " + model_spec +
                ": int8 precision needs calibration inputs (NetworkParams::calibration_inputs)");
  }
  for (std::size_t k = 0; k < params.calibration_inputs.size(); ++k) {
    check_inputs(model_spec, impl_->inputs, params.calibration_inputs[k],
                 "calibration input " + std::to_string(k));
  }
  impl_->int8 = std::make_unique<cnn::Int8Runtime>(
      runtime, cnn::calibrate(network, params.calibration_inputs, cnn::gpu_fp32_forward(runtime)),
      params.schedule == NetworkSchedule::Fused ? cnn::Int8Schedule::Fused
                                                : cnn::Int8Schedule::Unfused);
}

Network::~Network() = default;

const std::vector<TensorSpec>& Network::inputs() const {
  return impl_->inputs;
}
const std::vector<TensorSpec>& Network::outputs() const {
  return impl_->outputs;
}

std::vector<std::vector<float>> Network::run(const std::vector<std::vector<float>>& inputs) {
  check_inputs(impl_->spec, impl_->inputs, inputs, "input");
  if (impl_->int8) {
    return impl_->int8->run(inputs);
  }
  cnn::NetworkRuntime& fp32 = *impl_->fp32;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    fp32.set_input(i, inputs[i]);
  }
  fp32.run();
  std::vector<std::vector<float>> out;
  for (std::size_t i = 0; i < impl_->outputs.size(); ++i) {
    out.push_back(fp32.read_output(i));
  }
  return out;
}

const std::string& Network::model_spec() const {
  return impl_->spec;
}
Precision Network::precision() const {
  return impl_->int8 ? Precision::Int8 : Precision::Fp32;
}
NetworkSchedule Network::schedule() const {
  return impl_->schedule;
}

std::string Network::mode_sequence() const {
  std::vector<std::string> modes;
  if (impl_->int8) {
    modes = impl_->int8->conv_modes();
  } else {
    // The fp32 runtime names the mode each convolution has in the fused plan, also when it runs
    // layer by layer; here the mode says how it runs.
    for (const cnn::Step& step : impl_->fp32->steps()) {
      if (step.convolution) {
        modes.emplace_back(impl_->schedule == NetworkSchedule::Fused ? cnn::mode_code(step.mode)
                                                                     : "00");
      }
    }
  }
  std::string out;
  for (const std::string& mode : modes) {
    out += (out.empty() ? "" : "-") + mode;
  }
  return out;
}

int Network::layer_count() const {
  return static_cast<int>(impl_->network().layers.size());
}
double Network::last_gpu_ms() const {
  return impl_->graph().last_run_ms();
}
GraphInfo Network::graph() const {
  return detail::describe_graph(impl_->graph());
}

}  // namespace vkslam
