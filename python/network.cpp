// vkslam.Network (include/vkslam/network.hpp) on numpy: inputs float32 arrays of each input's
// NCHW shape (any array of that many values is taken, cast to float32), outputs float32 arrays of
// the network's NCHW output shapes.
#include "vkslam/network.hpp"

#include "binding.hpp"
#include "graph_dict.hpp"

namespace vkslam::python {
namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

py::dict spec_dict(const TensorSpec& s) {
  py::dict d;
  d["name"] = s.name;
  d["shape"] = py::make_tuple(s.n, s.c, s.h, s.w);
  return d;
}

py::list spec_list(const std::vector<TensorSpec>& specs) {
  py::list out;
  for (const TensorSpec& s : specs) {
    out.append(spec_dict(s));
  }
  return out;
}

// One array, or a list or tuple of them: one per network input.
std::vector<std::vector<float>> input_vectors(const py::object& arrays, const std::string& what) {
  std::vector<py::object> items;
  if (py::isinstance<py::list>(arrays) || py::isinstance<py::tuple>(arrays)) {
    for (const py::handle item : arrays) {
      items.push_back(py::reinterpret_borrow<py::object>(item));
    }
  } else {
    items.push_back(arrays);
  }
  std::vector<std::vector<float>> out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    FloatArray a;
    bool converted = true;
    try {
      a = items[i].cast<FloatArray>();
    } catch (const py::cast_error&) {
      converted = false;
    } catch (const py::error_already_set&) {  // numpy could not convert it
      converted = false;
    }
    if (!converted) {
      throw Error(what + " " + std::to_string(i) + ": not an array of numbers");
    }
    out.emplace_back(a.data(), a.data() + a.size());
  }
  return out;
}

NetworkParams params_of(const std::string& model, const std::string& precision,
                        const std::string& schedule, const py::list& calibration_inputs) {
  NetworkParams params;
  if (precision == "int8") {
    params.precision = Precision::Int8;
  } else if (precision != "fp32") {
    throw Error("Network " + model + ": precision must be fp32 or int8, got " + precision);
  }
  if (schedule == "layer_by_layer") {
    params.schedule = NetworkSchedule::LayerByLayer;
  } else if (schedule != "fused") {
    throw Error("Network " + model + ": schedule must be fused or layer_by_layer, got " + schedule);
  }
  for (const py::handle inputs : calibration_inputs) {
    params.calibration_inputs.push_back(input_vectors(py::reinterpret_borrow<py::object>(inputs),
                                                      "Network: calibration input tensor"));
  }
  return params;
}

void bind(py::module_& m) {
  py::class_<Network>(m, "Network",
                      "Any model the CNN runtime runs (.onnx, .tflite or builtin:...), on raw NCHW "
                      "float32 tensors, in fp32 or int8, fused or layer by layer.")
      .def(py::init([](Context& context, const std::string& model, const std::string& precision,
                       const std::string& schedule, const py::list& calibration_inputs) {
             return std::make_unique<Network>(
                 context, model, params_of(model, precision, schedule, calibration_inputs));
           }),
           py::arg("context"), py::arg("model"), py::kw_only(), py::arg("precision") = "fp32",
           py::arg("schedule") = "fused", py::arg("calibration_inputs") = py::list(),
           py::keep_alive<1, 2>(),
           "precision 'fp32' or 'int8'; schedule 'fused' or 'layer_by_layer'; int8 needs "
           "calibration_inputs: a list of inputs as run() takes them.")
      .def_property_readonly("inputs", [](const Network& n) { return spec_list(n.inputs()); })
      .def_property_readonly("outputs", [](const Network& n) { return spec_list(n.outputs()); })
      .def(
          "run",
          [](Network& network, const py::object& inputs) {
            const std::vector<std::vector<float>> values =
                input_vectors(inputs, "Network.run: input tensor");
            std::vector<std::vector<float>> outputs;
            {
              py::gil_scoped_release release;
              outputs = network.run(values);
            }
            py::list out;
            for (std::size_t i = 0; i < outputs.size(); ++i) {
              const TensorSpec& s = network.outputs()[i];
              FloatArray a({s.n, s.c, s.h, s.w});
              std::copy(outputs[i].begin(), outputs[i].end(), a.mutable_data());
              out.append(a);
            }
            return out;
          },
          py::arg("inputs"),
          "inputs: one array per network input (or one array for a one-input network), each "
          "holding its NCHW shape's values. Returns a list of float32 arrays of the output "
          "shapes (an ArgMax output holds class indices).")
      .def_property_readonly("model", &Network::model_spec)
      .def_property_readonly(
          "precision",
          [](const Network& n) { return n.precision() == Precision::Int8 ? "int8" : "fp32"; })
      .def_property_readonly("schedule",
                             [](const Network& n) {
                               return n.schedule() == NetworkSchedule::Fused ? "fused"
                                                                             : "layer_by_layer";
                             })
      .def_property_readonly("mode_sequence", &Network::mode_sequence)
      .def_property_readonly("layer_count", &Network::layer_count)
      .def_property_readonly("last_gpu_ms", &Network::last_gpu_ms)
      .def("graph", [](const Network& n) { return graph_list({n.graph()})[0]; });
}

const Register registration{10, bind};

}  // namespace
}  // namespace vkslam::python
