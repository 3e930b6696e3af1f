// vkslam.FastSlam (include/vkslam/fastslam.hpp): an episode on the built-in world; poses as
// N x 3 float64 arrays (x m, y m, theta rad).
#include "vkslam/fastslam.hpp"

#include <cstring>

#include "binding.hpp"

namespace vkslam::python {
namespace {

py::array_t<double> rows(const std::vector<cv::Vec3d>& items) {
  py::array_t<double> out({static_cast<py::ssize_t>(items.size()), py::ssize_t{3}});
  if (!items.empty()) {
    std::memcpy(out.mutable_data(), items.data(), items.size() * sizeof(items[0]));
  }
  return out;
}

void bind(py::module_& m) {
  py::class_<FastSlam>(m, "FastSlam",
                       "FastSLAM 2.0 on Vulkan compute graphs over vkslam's built-in simulated "
                       "room.")
      .def(py::init([](Context& context, std::uint32_t particles, std::uint32_t steps,
                       const std::string& mode, std::uint32_t seed, double resample_threshold) {
             FastSlamParams p;
             p.particles = particles;
             p.steps = steps;
             if (mode == "images") {
               p.observations = FastSlamObservations::Images;
             } else if (mode != "measurements") {
               throw Error("FastSlam: mode must be measurements or images, got " + mode);
             }
             p.seed = seed;
             p.resample_threshold = resample_threshold;
             return std::make_unique<FastSlam>(context, p);
           }),
           py::arg("context"), py::kw_only(), py::arg("particles") = 256, py::arg("steps") = 150,
           py::arg("mode") = "measurements", py::arg("seed") = 1,
           py::arg("resample_threshold") = 0.5, py::keep_alive<1, 2>(),
           "mode 'measurements' (noisy projected landmarks, known association) or 'images' "
           "(rendered camera frames).")
      .def(
          "run",
          [](FastSlam& slam) {
            FastSlamEpisode e;
            {
              py::gil_scoped_release release;
              e = slam.run();
            }
            py::dict out;
            out["trajectory"] = rows(e.trajectory);
            out["ground_truth"] = rows(e.ground_truth);
            out["map_points"] = rows(e.map_points);
            out["rmse_m"] = e.rmse_m;
            out["distance_m"] = e.distance_m;
            out["resamples"] = e.resamples;
            py::dict blocks;
            for (int k = 0; k < 6; ++k) {
              blocks[py::str(FastSlam::block_names()[k])] = e.mean_block_ms[k];
            }
            out["mean_block_ms"] = blocks;
            out["mean_step_ms"] = e.mean_step_ms;
            return out;
          },
          "Runs an episode: a dict with trajectory and ground_truth ((steps + 1) x 3 float64: "
          "x m, y m, theta rad), map_points (M x 3 metres), rmse_m, distance_m, resamples, "
          "mean_block_ms (block name -> mean ms a step) and mean_step_ms.");
}

const Register registration{10, bind};

}  // namespace
}  // namespace vkslam::python
