// vkslam.DynamicFilter (include/vkslam/dynamic_filter.hpp) on numpy: person maps float32
// probabilities or uint8 masks, depth float32 metres or uint16 raw units; results H x W arrays.
#include "vkslam/dynamic_filter.hpp"

#include "binding.hpp"
#include "graph_dict.hpp"

namespace vkslam::python {
namespace {

void bind(py::module_& m) {
  py::class_<DynamicFilter>(m, "DynamicFilter",
                            "Removes people from depth maps: the person mask expanded by a mean "
                            "filter (eq. 4), thresholded (eq. 5) and cut out of the depth (eq. 6).")
      .def(py::init([](Context& context, std::uint32_t person_width, std::uint32_t person_height,
                       std::uint32_t depth_width, std::uint32_t depth_height, int kernel_width,
                       int kernel_height, float beta, float person_threshold,
                       double depth_units_per_metre) {
             DynamicFilterParams p;
             p.kernel_width = kernel_width;
             p.kernel_height = kernel_height;
             p.beta = beta;
             p.person_threshold = person_threshold;
             p.depth_units_per_metre = depth_units_per_metre;
             return std::make_unique<DynamicFilter>(context, person_width, person_height,
                                                    depth_width, depth_height, p);
           }),
           py::arg("context"), py::arg("person_width"), py::arg("person_height"),
           py::arg("depth_width"), py::arg("depth_height"), py::kw_only(),
           py::arg("kernel_width") = 0, py::arg("kernel_height") = 0, py::arg("beta") = 0.1f,
           py::arg("person_threshold") = 0.5f, py::arg("depth_units_per_metre") = 1000.0,
           py::keep_alive<1, 2>(),
           "Person maps of person_width x person_height, depth maps of depth_width x "
           "depth_height.")
      .def(
          "apply",
          [](DynamicFilter& filter, const py::array& person, const py::array& depth) {
            py::array keep_person, keep_depth;
            const cv::Mat p =
                mat_view(person, "DynamicFilter.apply: person", {"float32", "uint8"}, keep_person);
            const cv::Mat d =
                mat_view(depth, "DynamicFilter.apply: depth", {"float32", "uint16"}, keep_depth);
            FilteredDepth out;
            {
              py::gil_scoped_release release;
              out = filter.apply(p, d);
            }
            return py::make_tuple(to_array(out.depth_m), to_array(out.expanded_mask));
          },
          py::arg("person"), py::arg("depth"),
          "person: H x W float32 probabilities or uint8 mask (nonzero = person); depth: float32 "
          "metres or uint16 raw units. Returns (depth_m float32 metres with the removed pixels "
          "0, expanded_mask uint8 255 where removed).")
      .def_property_readonly("last_gpu_ms", &DynamicFilter::last_gpu_ms)
      .def("graph", [](const DynamicFilter& f) { return graph_list({f.graph()})[0]; });
}

const Register registration{10, bind};

}  // namespace
}  // namespace vkslam::python
