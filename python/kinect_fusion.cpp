// vkslam.KinectFusionConfig and vkslam.KinectFusion (include/vkslam/kinect_fusion.hpp) on numpy:
// depth uint16 (raw units) or float32 (metres), poses 4x4 float64, renders uint8 BGR.
#include "vkslam/kinect_fusion.hpp"
#include <cstring>

#include "binding.hpp"
#include "graph_dict.hpp"

namespace vkslam::python {
namespace {

py::dict frame_dict(const KinectFusionFrame& f) {
  py::dict out;
  out["frame"] = f.frame;
  out["tracked"] = f.tracked;
  out["integrated"] = f.integrated;
  out["rendered"] = f.rendered;
  out["icp_iterations"] = f.icp_iterations;
  out["pose"] = pose_array(f.world_from_camera);
  out["gpu_ms"] = f.gpu_ms;
  return out;
}

template <class T, int N>
py::array_t<T> rows(const std::vector<cv::Vec<T, N>>& items) {
  py::array_t<T> out({static_cast<py::ssize_t>(items.size()), static_cast<py::ssize_t>(N)});
  if (!items.empty()) {
    std::memcpy(out.mutable_data(), items.data(), items.size() * sizeof(items[0]));
  }
  return out;
}

void bind(py::module_& m) {
  using Config = KinectFusionConfig;
  py::class_<Config>(m, "KinectFusionConfig",
                     "SLAMBench's KinectFusion parameters; keyword arguments set any of them.")
      .def(py::init([](const py::kwargs& kwargs) {
        auto config = std::make_unique<Config>();
        py::object self = py::cast(config.get(), py::return_value_policy::reference);
        for (const auto& [key, value] : kwargs) {
          if (!py::hasattr(self, key)) {
            throw Error("KinectFusionConfig: no parameter '" + key.cast<std::string>() + "'");
          }
          py::setattr(self, key, value);
        }
        return config;
      }))
      .def_readwrite("width", &Config::width, "input depth width in pixels")
      .def_readwrite("height", &Config::height, "input depth height in pixels")
      .def_readwrite("fx", &Config::fx, "focal length x in pixels, at the input size")
      .def_readwrite("fy", &Config::fy, "focal length y in pixels")
      .def_readwrite("cx", &Config::cx, "principal point x in pixels")
      .def_readwrite("cy", &Config::cy, "principal point y in pixels")
      .def_readwrite("depth_units_per_metre", &Config::depth_units_per_metre,
                     "raw units per metre of uint16 depth: 1000 (mm), 5000 (TUM PNGs)")
      .def_readwrite("compute_size_ratio", &Config::compute_size_ratio)
      .def_readwrite("volume_resolution", &Config::volume_resolution, "voxels per side")
      .def_readwrite("volume_size_m", &Config::volume_size_m, "metres per side")
      .def_property(
          "initial_position_factor",
          [](const Config& c) {
            return py::make_tuple(c.initial_position_factor[0], c.initial_position_factor[1],
                                  c.initial_position_factor[2]);
          },
          [](Config& c, const std::vector<float>& v) {
            if (v.size() != 3) {
              throw Error("KinectFusionConfig: initial_position_factor needs 3 numbers");
            }
            std::copy(v.begin(), v.end(), c.initial_position_factor);
          },
          "the first camera's position as fractions of the volume size (x, y, z)")
      .def_readwrite("tracking_rate", &Config::tracking_rate)
      .def_readwrite("integration_rate", &Config::integration_rate)
      .def_readwrite("rendering_rate", &Config::rendering_rate)
      .def_readwrite("pyramid_iterations", &Config::pyramid_iterations,
                     "ICP iterations per pyramid level, finest first")
      .def_readwrite("icp_threshold", &Config::icp_threshold)
      .def_readwrite("mu_m", &Config::mu_m, "TSDF truncation distance in metres");

  py::class_<KinectFusion>(m, "KinectFusion",
                           "Dense RGB-D SLAM (SLAMBench's KinectFusion) on Vulkan compute graphs.")
      .def(py::init<Context&, const KinectFusionConfig&>(), py::arg("context"), py::arg("config"),
           py::keep_alive<1, 2>())
      .def(
          "process",
          [](KinectFusion& kf, const py::array& depth, const py::object& pose) {
            py::array keep;
            const cv::Mat mat =
                mat_view(depth, "KinectFusion.process: depth", {"uint16", "float32"}, keep);
            if (mat.channels() != 1) {
              throw Error("KinectFusion.process: depth must be rows x cols, one channel");
            }
            std::optional<cv::Matx44d> known;
            if (!pose.is_none())
              known = to_pose(pose, "KinectFusion.process: pose");
            KinectFusionFrame frame;
            {
              py::gil_scoped_release release;
              frame = kf.process(mat, known);
            }
            return frame_dict(frame);
          },
          py::arg("depth"), py::arg("pose") = py::none(),
          "Processes one depth frame (uint16 raw units or float32 metres, height x width). "
          "Tracks, then fuses; with pose (4x4 world_from_camera) fuses at that pose. Returns a "
          "dict: frame, tracked, integrated, rendered, icp_iterations, pose, gpu_ms.")
      .def_property_readonly("pose", [](const KinectFusion& kf) { return pose_array(kf.pose()); })
      .def_property_readonly("initial_pose",
                             [](const KinectFusion& kf) { return pose_array(kf.initial_pose()); })
      .def_property_readonly("frames", &KinectFusion::frames)
      .def("render_depth", [](const KinectFusion& kf) { return to_array(kf.render_depth()); })
      .def("render_track", [](const KinectFusion& kf) { return to_array(kf.render_track()); })
      .def(
          "render_volume", [](const KinectFusion& kf) { return to_array(kf.render_volume()); },
          "The volume raycast and shaded from the latest pose: rows x cols x 3 uint8, BGR.")
      .def(
          "raycast_depth",
          [](KinectFusion& kf, const py::object& pose) {
            return to_array(kf.raycast_depth(to_pose(pose, "KinectFusion.raycast_depth: pose")));
          },
          py::arg("pose"), "Depth in metres (float32, compute size) of the volume from pose.")
      .def(
          "mesh",
          [](const KinectFusion& kf) {
            const KinectFusionMesh mesh = kf.mesh();
            py::dict out;
            out["vertices"] = rows(mesh.vertices_m);
            out["normals"] = rows(mesh.normals);
            out["triangles"] = rows(mesh.triangles);
            return out;
          },
          "Marching cubes of the volume: dict of vertices (N x 3 float32, metres), normals "
          "(N x 3 float32) and triangles (M x 3 int32 vertex indices).")
      .def("write_mesh_ply", &KinectFusion::write_mesh_ply, py::arg("path"))
      .def("graphs", [](const KinectFusion& kf) { return graph_list(kf.graphs()); });
}

const Register registration{10, bind};

}  // namespace
}  // namespace vkslam::python
