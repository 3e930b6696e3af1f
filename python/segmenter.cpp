// vkslam.Segmenter (include/vkslam/segmenter.hpp) on numpy: images uint8 H x W x 3 in OpenCV's
// BGR order (or H x W x 4 BGRA, or H x W grey), results H x W arrays.
#include "vkslam/segmenter.hpp"

#include "binding.hpp"
#include "graph_dict.hpp"

namespace vkslam::python {
namespace {

py::dict segmentation_dict(const Segmentation& s) {
  py::dict out;
  out["classes"] = to_array(s.classes);
  out["person_probability"] =
      s.person_probability.empty() ? py::object(py::none()) : to_array(s.person_probability);
  out["person_mask"] = s.person_mask.empty() ? py::object(py::none()) : to_array(s.person_mask);
  return out;
}

void bind(py::module_& m) {
  py::class_<Segmenter>(m, "Segmenter",
                        "A segmentation network (.onnx, .tflite or builtin:person, builtin:selfie, "
                        "builtin:selfie-landscape, builtin:segnet) on Vulkan compute graphs.")
      .def(py::init([](Context& context, const std::string& model, const std::string& precision,
                       const std::vector<py::array>& calibration_images) {
             SegmenterParams params;
             if (precision == "int8") {
               params.precision = SegmenterPrecision::Int8;
             } else if (precision != "fp32") {
               throw Error("Segmenter: precision must be fp32 or int8, got " + precision);
             }
             for (std::size_t i = 0; i < calibration_images.size(); ++i) {
               py::array keep;
               const cv::Mat view =
                   mat_view(calibration_images[i],
                            "Segmenter: calibration image " + std::to_string(i), {"uint8"}, keep);
               params.calibration_images.push_back(view.clone());
             }
             return std::make_unique<Segmenter>(context, model, params);
           }),
           py::arg("context"), py::arg("model") = "builtin:person", py::kw_only(),
           py::arg("precision") = "fp32", py::arg("calibration_images") = std::vector<py::array>{},
           py::keep_alive<1, 2>(),
           "precision 'fp32' or 'int8'; int8 needs calibration_images (uint8 BGR arrays).")
      .def(
          "segment",
          [](Segmenter& segmenter, const py::array& image) {
            py::array keep;
            const cv::Mat mat = mat_view(image, "Segmenter.segment: image", {"uint8"}, keep);
            Segmentation s;
            {
              py::gil_scoped_release release;
              s = segmenter.segment(mat);
            }
            return segmentation_dict(s);
          },
          py::arg("image"),
          "image: uint8 H x W x 3 BGR (OpenCV's order; H x W x 4 BGRA or H x W grey also). "
          "Returns a dict: classes (H x W uint8), person_probability (H x W float32 in [0, 1]) "
          "and person_mask (H x W uint8, 255 = person), the last two None without a person "
          "class.")
      .def_property_readonly("model", &Segmenter::model_spec)
      .def_property_readonly("description", &Segmenter::description)
      .def_property_readonly("labels", &Segmenter::labels)
      .def_property_readonly("has_person", &Segmenter::has_person)
      .def_property_readonly("random_weights", &Segmenter::random_weights)
      .def_property_readonly("precision",
                             [](const Segmenter& s) {
                               return s.precision() == SegmenterPrecision::Int8 ? "int8" : "fp32";
                             })
      .def_property_readonly("input_width", &Segmenter::input_width)
      .def_property_readonly("input_height", &Segmenter::input_height)
      .def_property_readonly("last_gpu_ms", &Segmenter::last_gpu_ms)
      .def("graph", [](const Segmenter& s) { return graph_list({s.graph()})[0]; });
}

const Register registration{10, bind};

}  // namespace
}  // namespace vkslam::python
