#pragma once
// The simulated world of the FastSLAM run: a planar room with point landmarks on its walls and
// furniture, a differential-drive robot driving a loop with a forward monocular camera, its wheel
// encoder readings with slip noise, and per step either the landmarks' projected pixels with
// noise and known association (measurement mode) or camera frames (images mode, frames.hpp).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace vkslam::slam::fastslam {

struct RobotPose {
  double x = 0, y = 0, yaw = 0;
};

struct CameraModel {
  double fx = 400, fy = 400, cx = 319.5, cy = 239.5;
  std::uint32_t width = 640, height = 480;
  double height_m = 0.5;  // above the floor, looking along the robot's heading
};

struct Measurement {
  std::uint32_t landmark = 0;
  double u = 0, v = 0;
};

struct World {
  double room_width_m = 8, room_depth_m = 6;
  std::vector<Eigen::Vector3d> landmarks;  // world frame, z up
  CameraModel camera;
  double wheel_base_m = 0.3;
  double metres_per_tick = 1e-3;
  // Encoder noise: this plus slip_fraction of the reading (wheels on a real floor slip by several
  // per cent of the distance).
  double slip_sigma_ticks = 1.0;
  double slip_fraction = 0.08;
  double pixel_sigma = 3.0;  // a corner detector's error on a real monocular frame, pixels
  double max_range_m = 3.5;  // past this a patch is too small to match: about 3 in view a frame
  double step_s = 0.1;
  // The path: an ellipse about (cx, cy) with radii (a, b), driven anticlockwise.
  double path_cx = 4, path_cy = 3, path_a = 2.3, path_b = 1.6, step_m = 0.04;
  std::uint32_t seed = 7;
};

// The built-in room: 8 x 6 m, landmarks every ~0.8 m along the walls at random heights and on two
// pieces of furniture.
World builtin_world();
// A JSON world: {"room": [w, d], "landmarks": [[x, y, z], ...], optional "path":
// {"center": [x, y], "radii": [a, b], "step_m": s}, "seed"}. Errors name the file and field.
World load_world(const std::filesystem::path& path);

// The ground truth and the sensor readings of `steps` steps (step 0 is the start pose).
struct Episode {
  std::vector<RobotPose> truth;                    // steps + 1 poses
  std::vector<std::array<double, 2>> encoders;     // ticks (left, right) of step k = 1..steps
  std::vector<std::vector<Measurement>> measured;  // per pose, noisy pixels of visible landmarks
  double distance_m = 0;
};
Episode simulate(const World& world, std::uint32_t steps);

// The pixel of a world point seen from a robot pose; false when behind, outside the image, or
// beyond the range.
bool project_point(const World& world, const RobotPose& pose, const Eigen::Vector3d& point,
                   double& u, double& v);

}  // namespace vkslam::slam::fastslam
