// The module `vkslam`: vkslam.Error (a RuntimeError carrying vkslam::Error's message) and the
// bindings every file of this folder registers.
#include <algorithm>
#include <cstring>

#include "binding.hpp"
#include "vkslam/version.hpp"

namespace vkslam::python {

std::vector<Binding>& bindings() {
  static std::vector<Binding> all;
  return all;
}

cv::Mat mat_view(const py::array& array, const std::string& what,
                 const std::vector<std::string>& dtypes, py::array& keep) {
  const std::string dtype = py::str(array.dtype()).cast<std::string>();
  if (std::find(dtypes.begin(), dtypes.end(), dtype) == dtypes.end()) {
    std::string accepted;
    for (const std::string& d : dtypes) {
      accepted += (accepted.empty() ? "" : " or ") + d;
    }
    throw Error(what + ": dtype must be " + accepted + ", got " + dtype);
  }
  if (array.ndim() != 2 && array.ndim() != 3) {
    throw Error(what + ": expected a rows x cols (or rows x cols x channels) array, got " +
                std::to_string(array.ndim()) + " dimensions");
  }
  const int channels = array.ndim() == 3 ? static_cast<int>(array.shape(2)) : 1;
  if (channels < 1 || channels > 4) {
    throw Error(what + ": " + std::to_string(channels) + " channels, expected 1 to 4");
  }
  keep = py::array::ensure(array, py::array::c_style);
  int depth = CV_8U;
  if (dtype == "uint16") {
    depth = CV_16U;
  } else if (dtype == "float32") {
    depth = CV_32F;
  }
  return cv::Mat(static_cast<int>(keep.shape(0)), static_cast<int>(keep.shape(1)),
                 CV_MAKETYPE(depth, channels), const_cast<void*>(keep.data()));
}

py::array to_array(const cv::Mat& mat) {
  std::vector<py::ssize_t> shape{mat.rows, mat.cols};
  if (mat.channels() > 1) {
    shape.push_back(mat.channels());
  }
  const py::dtype dtype = [&] {
    switch (mat.depth()) {
      case CV_8U:
        return py::dtype::of<std::uint8_t>();
      case CV_16U:
        return py::dtype::of<std::uint16_t>();
      case CV_32F:
        return py::dtype::of<float>();
      case CV_32S:
        return py::dtype::of<std::int32_t>();
      default:
        throw Error("internal: no numpy dtype for OpenCV type " + cv::typeToString(mat.type()));
    }
  }();
  py::array out(dtype, shape);
  const std::size_t row_bytes = mat.cols * mat.elemSize();
  auto* dst = static_cast<std::uint8_t*>(out.mutable_data());
  for (int y = 0; y < mat.rows; ++y) {
    std::memcpy(dst + y * row_bytes, mat.ptr(y), row_bytes);
  }
  return out;
}

cv::Matx44d to_pose(const py::handle& object, const std::string& what) {
  py::array array = py::array::ensure(object);
  if (!array || array.ndim() != 2 || array.shape(0) != 4 || array.shape(1) != 4) {
    throw Error(what + ": expected a 4x4 array");
  }
  const char kind = array.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw Error(what + ": expected a real 4x4 array, got dtype " +
                py::str(array.dtype()).cast<std::string>());
  }
  const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  cv::Matx44d pose;
  std::memcpy(pose.val, values.data(), sizeof(pose.val));
  return pose;
}

py::array pose_array(const cv::Matx44d& pose) {
  py::array_t<double> out({4, 4});
  std::memcpy(out.mutable_data(), pose.val, sizeof(pose.val));
  return out;
}

}  // namespace vkslam::python

PYBIND11_MODULE(vkslam, m) {
  namespace py = pybind11;
  m.doc() =
      "vkslam: SLAM pipelines as Vulkan compute graphs (KinectFusion, ORB, Network, Segmenter, "
      "DynamicFilter, FastSlam) on numpy arrays";
  m.attr("__version__") = VKSLAM_VERSION_STRING;
  py::register_exception<vkslam::Error>(m, "Error", PyExc_RuntimeError);
  auto& all = vkslam::python::bindings();
  std::stable_sort(all.begin(), all.end(),
                   [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& binding : all) {
    binding.bind(m);
  }
}
