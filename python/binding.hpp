#pragma once
// What the binding files share: self-registration (each file binds one public header) and the
// conversions between numpy arrays and OpenCV matrices.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vkslam/error.hpp"

namespace vkslam::python {

namespace py = pybind11;

// A binding file's registration: `bind` runs when the module is imported, in `order` (lower
// first: types used by others, such as Context at 0, before the front types at 10).
struct Binding {
  int order;
  void (*bind)(py::module_&);
};
std::vector<Binding>& bindings();
struct Register {
  Register(int order, void (*bind)(py::module_&)) { bindings().push_back({order, bind}); }
};

// A 2-D (rows x cols) or 3-D (rows x cols x channels) array as a cv::Mat header over its data,
// made C-contiguous first (`keep` holds that array: keep it alive while the Mat is used). Throws
// vkslam::Error naming `what` when the dtype is not in `dtypes` or the shape does not fit.
cv::Mat mat_view(const py::array& array, const std::string& what,
                 const std::vector<std::string>& dtypes, py::array& keep);
// A copy of a CV_8U/CV_16U/CV_32F matrix as an array: rows x cols, or rows x cols x channels.
py::array to_array(const cv::Mat& mat);
// A 4x4 array of any real dtype as a pose; Throws vkslam::Error naming `what` for another shape.
cv::Matx44d to_pose(const py::handle& array, const std::string& what);
py::array pose_array(const cv::Matx44d& pose);

}  // namespace vkslam::python
