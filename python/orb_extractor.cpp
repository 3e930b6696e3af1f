// vkslam.OrbExtractor (include/vkslam/orb_extractor.hpp) on numpy: images uint8 (grey, BGR or
// BGRA), keypoints as dicts, descriptors N x 32 uint8.
#include "vkslam/orb_extractor.hpp"
#include "binding.hpp"
#include "graph_dict.hpp"

namespace vkslam::python {
namespace {

py::list keypoint_list(const std::vector<cv::KeyPoint>& keypoints) {
  py::list out;
  for (const cv::KeyPoint& k : keypoints) {
    py::dict d;
    d["x"] = k.pt.x;
    d["y"] = k.pt.y;
    d["size"] = k.size;
    d["angle"] = k.angle;
    d["response"] = k.response;
    d["octave"] = k.octave;
    out.append(d);
  }
  return out;
}

std::vector<cv::KeyPoint> keypoints_from(const py::iterable& items) {
  std::vector<cv::KeyPoint> out;
  for (const py::handle item : items) {
    const py::dict d = py::reinterpret_borrow<py::object>(item).cast<py::dict>();
    cv::KeyPoint k;
    k.pt.x = d["x"].cast<float>();
    k.pt.y = d["y"].cast<float>();
    k.size = d.contains("size") ? d["size"].cast<float>() : 31.0f;
    k.angle = d.contains("angle") ? d["angle"].cast<float>() : -1.0f;
    k.response = d.contains("response") ? d["response"].cast<float>() : 0.0f;
    k.octave = d.contains("octave") ? d["octave"].cast<int>() : 0;
    out.push_back(k);
  }
  return out;
}

cv::Mat image_view(const py::array& image, const char* what, py::array& keep) {
  return mat_view(image, what, {"uint8"}, keep);
}

void bind(py::module_& m) {
  py::class_<OrbExtractor>(m, "OrbExtractor",
                           "ORB features on Vulkan compute graphs, the same as cv2.ORB's.")
      .def(py::init([](Context& context, std::uint32_t width, std::uint32_t height, int nfeatures,
                       float scale_factor, int nlevels, int edge_threshold, int first_level,
                       int wta_k, bool fast_score, int patch_size, int fast_threshold) {
             OrbExtractorParams p;
             p.nfeatures = nfeatures;
             p.scale_factor = scale_factor;
             p.nlevels = nlevels;
             p.edge_threshold = edge_threshold;
             p.first_level = first_level;
             p.wta_k = wta_k;
             p.fast_score = fast_score;
             p.patch_size = patch_size;
             p.fast_threshold = fast_threshold;
             return std::make_unique<OrbExtractor>(context, width, height, p);
           }),
           py::arg("context"), py::arg("width"), py::arg("height"), py::kw_only(),
           py::arg("nfeatures") = 500, py::arg("scale_factor") = 1.2f, py::arg("nlevels") = 8,
           py::arg("edge_threshold") = 31, py::arg("first_level") = 0, py::arg("wta_k") = 2,
           py::arg("fast_score") = false, py::arg("patch_size") = 31,
           py::arg("fast_threshold") = 20, py::keep_alive<1, 2>(),
           "For width x height images; the parameters are cv2.ORB_create's.")
      .def(
          "detect_and_compute",
          [](OrbExtractor& orb, const py::array& image) {
            py::array keep;
            const cv::Mat mat = image_view(image, "OrbExtractor.detect_and_compute: image", keep);
            OrbFeatureSet features;
            {
              py::gil_scoped_release release;
              features = orb.detect_and_compute(mat);
            }
            return py::make_tuple(keypoint_list(features.keypoints),
                                  to_array(features.descriptors.empty() ? cv::Mat(0, 32, CV_8U)
                                                                        : features.descriptors));
          },
          py::arg("image"),
          "As cv2.ORB.detectAndCompute: (keypoints, descriptors), keypoints a list of dicts "
          "(x, y, size, angle, response, octave), descriptors N x 32 uint8.")
      .def(
          "compute",
          [](OrbExtractor& orb, const py::array& image, const py::iterable& keypoints) {
            py::array keep;
            const cv::Mat mat = image_view(image, "OrbExtractor.compute: image", keep);
            std::vector<cv::KeyPoint> kept = keypoints_from(keypoints);
            cv::Mat descriptors;
            {
              py::gil_scoped_release release;
              descriptors = orb.compute(mat, kept);
            }
            return py::make_tuple(
                keypoint_list(kept),
                to_array(descriptors.empty() ? cv::Mat(0, 32, CV_8U) : descriptors));
          },
          py::arg("image"), py::arg("keypoints"),
          "As cv2.ORB.compute: describes the keypoints it can, returns (kept, descriptors).")
      .def_property_readonly("width", &OrbExtractor::width)
      .def_property_readonly("height", &OrbExtractor::height)
      .def_property_readonly("last_gpu_ms", &OrbExtractor::last_gpu_ms)
      .def("graphs", [](const OrbExtractor& orb) { return graph_list(orb.graphs()); });
}

const Register registration{10, bind};

}  // namespace
}  // namespace vkslam::python
