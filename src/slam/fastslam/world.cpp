#include "slam/fastslam/world.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::slam::fastslam {
namespace {

constexpr double kPi = std::numbers::pi;

double wrap(double a) {
  return a - 2 * kPi * std::floor((a + kPi) / (2 * kPi));
}

void add_wall(std::vector<Eigen::Vector3d>& out, std::mt19937& rng, Eigen::Vector2d a,
              Eigen::Vector2d b, double spacing) {
  std::uniform_real_distribution<double> height(0.25, 1.9), jitter(-0.15, 0.15);
  const double length = (b - a).norm();
  const int count = int(length / spacing);
  for (int k = 0; k < count; ++k) {
    const double t = (k + 0.5 + jitter(rng)) / count;
    const Eigen::Vector2d p = a + t * (b - a);
    out.emplace_back(p.x(), p.y(), height(rng));
  }
}

}  // namespace

World builtin_world() {
  World w;
  std::mt19937 rng(w.seed);
  const double W = w.room_width_m, D = w.room_depth_m;
  // 0.8 m apart: 40 landmarks, so 65,536 particles' maps (48 B a landmark) stay within
  // lavapipe's 128 MiB storage-buffer range
  add_wall(w.landmarks, rng, {0, 0}, {W, 0}, 0.8);
  add_wall(w.landmarks, rng, {W, 0}, {W, D}, 0.8);
  add_wall(w.landmarks, rng, {W, D}, {0, D}, 0.8);
  add_wall(w.landmarks, rng, {0, D}, {0, 0}, 0.8);
  // a cupboard face and a table edge, away from the path
  add_wall(w.landmarks, rng, {0.6, 0.5}, {0.6, 1.8}, 0.45);
  add_wall(w.landmarks, rng, {7.2, 4.2}, {6.0, 5.4}, 0.45);
  return w;
}

World load_world(const std::filesystem::path& path) {
  const std::string text = util::read_text(path);
  World w;
  w.landmarks.clear();
  const std::string name = path.string();
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (!j.contains("room") || !j["room"].is_array() || j["room"].size() != 2) {
      throw Error(name + ": \"room\" must be [width_m, depth_m]");
    }
    w.room_width_m = j["room"][0].get<double>();
    w.room_depth_m = j["room"][1].get<double>();
    if (!(w.room_width_m > 0.5) || !(w.room_depth_m > 0.5)) {
      throw Error(name + ": \"room\" sides must be above 0.5 m");
    }
    if (!j.contains("landmarks") || !j["landmarks"].is_array() || j["landmarks"].empty()) {
      throw Error(name + ": \"landmarks\" must be a non-empty list of [x, y, z]");
    }
    for (const auto& l : j["landmarks"]) {
      if (!l.is_array() || l.size() != 3) {
        throw Error(name + ": every landmark must be [x, y, z]");
      }
      w.landmarks.emplace_back(l[0].get<double>(), l[1].get<double>(), l[2].get<double>());
    }
    if (w.landmarks.size() > 4096) {
      throw Error(name + ": at most 4096 landmarks");
    }
    if (j.contains("path")) {
      const auto& p = j["path"];
      w.path_cx = p.at("center").at(0).get<double>();
      w.path_cy = p.at("center").at(1).get<double>();
      w.path_a = p.at("radii").at(0).get<double>();
      w.path_b = p.at("radii").at(1).get<double>();
      if (p.contains("step_m")) {
        w.step_m = p["step_m"].get<double>();
      }
      if (!(w.path_a > 0.1) || !(w.path_b > 0.1) || !(w.step_m > 0) || w.step_m > 0.5) {
        throw Error(name + ": \"path\" radii must be above 0.1 m and step_m in (0, 0.5]");
      }
    }
    if (j.contains("seed")) {
      w.seed = j["seed"].get<std::uint32_t>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(name + ": not a FastSLAM world (" + e.what() + ")");
  }
  return w;
}

bool project_point(const World& world, const RobotPose& pose, const Eigen::Vector3d& point,
                   double& u, double& v) {
  const double dx = point.x() - pose.x, dy = point.y() - pose.y;
  const double dz = point.z() - world.camera.height_m;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double forward = c * dx + s * dy, left = -s * dx + c * dy;
  if (forward < 0.2 || std::hypot(dx, dy, dz) > world.max_range_m) {
    return false;
  }
  u = world.camera.cx + world.camera.fx * (-left) / forward;
  v = world.camera.cy + world.camera.fy * (-dz) / forward;
  return u >= 4 && v >= 4 && u <= world.camera.width - 5.0 && v <= world.camera.height - 5.0;
}

Episode simulate(const World& world, std::uint32_t steps) {
  Episode e;
  std::mt19937 rng(world.seed * 7919u + 1);
  std::normal_distribution<double> g(0.0, 1.0);
  // The ideal path: arc-length steps along the ellipse, tangent heading.
  const auto ellipse = [&](double t) {
    return Eigen::Vector2d(world.path_cx + world.path_a * std::cos(t),
                           world.path_cy + world.path_b * std::sin(t));
  };
  const auto heading = [&](double t) {
    return std::atan2(world.path_b * std::cos(t), -world.path_a * std::sin(t));
  };
  double t = -kPi / 2;
  RobotPose pose{ellipse(t).x(), ellipse(t).y(), heading(t)};
  e.truth.push_back(pose);
  for (std::uint32_t k = 0; k < steps; ++k) {
    const double speed = std::hypot(world.path_a * std::sin(t), world.path_b * std::cos(t));
    const double t_next = t + world.step_m / speed;
    const double dyaw = wrap(heading(t_next) - heading(t));
    const double b = world.wheel_base_m;
    const double dl = world.step_m - 0.5 * dyaw * b, dr = world.step_m + 0.5 * dyaw * b;
    // the true motion, then what the encoders read of it
    const double alpha = pose.yaw + 0.5 * dyaw;
    pose.x += world.step_m * std::cos(alpha);
    pose.y += world.step_m * std::sin(alpha);
    pose.yaw = wrap(pose.yaw + dyaw);
    e.truth.push_back(pose);
    e.distance_m += world.step_m;
    const double tl = dl / world.metres_per_tick, tr = dr / world.metres_per_tick;
    const double sl = world.slip_sigma_ticks + world.slip_fraction * std::abs(tl);
    const double sr = world.slip_sigma_ticks + world.slip_fraction * std::abs(tr);
    e.encoders.push_back({tl + sl * g(rng), tr + sr * g(rng)});
    t = t_next;
  }
  for (const RobotPose& p : e.truth) {
    std::vector<Measurement> seen;
    for (std::uint32_t l = 0; l < world.landmarks.size(); ++l) {
      double u = 0, v = 0;
      if (project_point(world, p, world.landmarks[l], u, v)) {
        seen.push_back({l, u + world.pixel_sigma * g(rng), v + world.pixel_sigma * g(rng)});
      }
    }
    e.measured.push_back(std::move(seen));
  }
  return e;
}

}  // namespace vkslam::slam::fastslam
