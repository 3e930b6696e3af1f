// vkslam.Context, vkslam.list_devices, vkslam.shader_dir (include/vkslam/context.hpp) and the
// graph reports (include/vkslam/graph.hpp) as dicts.
#include "vkslam/context.hpp"
#include "binding.hpp"
#include "graph_dict.hpp"

namespace vkslam::python {
namespace {

py::dict device_dict(const DeviceInfo& d) {
  py::dict out;
  out["index"] = d.index;
  out["name"] = d.name;
  out["type"] = d.type;
  out["driver"] = d.driver;
  out["api_version"] = d.api_version;
  out["shared_memory_bytes"] = d.shared_memory_bytes;
  out["device_local_bytes"] = d.device_local_bytes;
  out["timestamps"] = d.timestamps;
  out["usable"] = d.usable;
  return out;
}

void bind(py::module_& m) {
  py::class_<Context>(m, "Context",
                      "The Vulkan device every front type runs on; keep it alive while they run.")
      .def(py::init([](std::optional<bool> validation, std::optional<std::string> device,
                       std::optional<bool> force_staging) {
             ContextOptions options = ContextOptions::from_environment();
             if (validation)
               options.validation = *validation;
             if (device)
               options.device = *device;
             if (force_staging)
               options.force_staging = *force_staging;
             return std::make_unique<Context>(options);
           }),
           py::arg("validation") = py::none(), py::arg("device") = py::none(),
           py::arg("force_staging") = py::none(),
           "Opens a device. None takes the environment's setting (VKSLAM_VALIDATION, "
           "VKSLAM_DEVICE: an index or a name substring, VKSLAM_FORCE_STAGING). Raises "
           "vkslam.Error when there is no usable Vulkan device.")
      .def_property_readonly(
          "device", [](const Context& c) { return device_dict(c.device()); },
          "The chosen device as a dict (index, name, type, driver, ...).")
      .def_property_readonly("validation", &Context::validation)
      .def_property_readonly("validation_messages", &Context::validation_messages,
                             "Validation messages so far (0 when validation is off).");
  m.def(
      "list_devices",
      [] {
        py::list out;
        for (const DeviceInfo& d : list_devices())
          out.append(device_dict(d));
        return out;
      },
      "Every Vulkan device as a dict (index, name, type, driver, usable, ...).");
  m.def("shader_dir", &shader_dir, "The folder the compiled shaders are read from.");
}

const Register registration{0, bind};

}  // namespace

py::list graph_list(const std::vector<GraphInfo>& graphs) {
  py::list out;
  for (const GraphInfo& g : graphs) {
    py::list nodes;
    for (const NodeInfo& n : g.nodes) {
      py::dict node;
      node["name"] = n.name;
      node["kernel"] = n.kernel;
      node["groups"] = py::make_tuple(n.groups[0], n.groups[1], n.groups[2]);
      node["indirect"] = n.indirect;
      node["last_ms"] = n.last_ms;
      node["median_ms"] = n.median_ms;
      node["total_ms"] = n.total_ms;
      node["runs"] = n.runs;
      node["dram_bytes"] = n.dram_bytes;
      node["bram_bytes"] = n.bram_bytes;
      node["channel_bytes"] = n.channel_bytes;
      node["host_bytes"] = n.host_bytes;
      nodes.append(node);
    }
    py::dict graph;
    graph["name"] = g.name;
    graph["nodes"] = nodes;
    graph["barriers"] = g.barriers;
    graph["runs"] = g.runs;
    graph["last_run_ms"] = g.last_run_ms;
    out.append(graph);
  }
  return out;
}

}  // namespace vkslam::python
