#include "cli/world_options.hpp"

#include "util/error.hpp"

namespace vkslam::cli {

void WorldOptions::add_to(CLI::App& app) {
  synth::WorldConfig& c = config;
  app.add_option("--frames", c.frames, "Number of frames")
      ->check(CLI::Range(1u, 100000u))
      ->capture_default_str();
  app.add_option("--width", c.camera.width, "Image width in pixels")
      ->check(CLI::Range(16u, 8192u))
      ->capture_default_str();
  app.add_option("--height", c.camera.height, "Image height in pixels")
      ->check(CLI::Range(16u, 8192u))
      ->capture_default_str();
  app.add_option("--fx", fx, "Focal length x in pixels (default: ICL-NUIM's 481.2, scaled)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--fy", fy, "Focal length y in pixels (default: ICL-NUIM's 480, scaled)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--cx", cx, "Principal point x (default: (width-1)/2)")
      ->check(CLI::Range(0.0, 8192.0));
  app.add_option("--cy", cy, "Principal point y (default: (height-1)/2)")
      ->check(CLI::Range(0.0, 8192.0));
  app.add_option("--seed", c.seed, "Seed of the room's layout, textures, people and noise")
      ->capture_default_str();
  app.add_option("--people", c.people, "Number of people in the room")
      ->check(CLI::Range(0u, 25u))
      ->capture_default_str();
  app.add_option("--motion", motion,
                 "Camera motion: handheld, or as TUM fr3: static, xyz, rpy, halfsphere")
      ->check(CLI::IsMember({"handheld", "static", "xyz", "rpy", "halfsphere"}))
      ->capture_default_str();
  app.add_option("--people-action", people_action,
                 "What the people do: walking (round the table), sitting, or pacing (to and fro "
                 "across the camera's view, close to it, as in TUM fr3 walking_*)")
      ->check(CLI::IsMember({"walking", "sitting", "pacing"}))
      ->capture_default_str();
  app.add_option("--clothes", clothes,
                 "What the people wear: striped (bands, few corners) or patterned (a patchwork "
                 "of 8 cm cells, corners all over, as a check shirt)")
      ->check(CLI::IsMember({"striped", "patterned"}))
      ->capture_default_str();
  app.add_option("--walls", walls,
                 "The room's walls and ceiling: patchwork (cells with seams, corners all over) or "
                 "plain (painted, as TUM fr3's office: the corners lie on furniture, floor, "
                 "pictures and people)")
      ->check(CLI::IsMember({"patchwork", "plain"}))
      ->capture_default_str();
  app.add_option("--noise", noise, "Kinect-like depth noise and missing data: on or off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--speed", c.speed, "Speed of the camera and the people (1 = normal)")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  app.add_option("--fps", c.fps, "Frames per second of the sequence's timestamps")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
}

synth::WorldConfig WorldOptions::resolve() const {
  synth::WorldConfig c = config;
  c.motion = synth::parse_motion(motion);
  c.people_action = synth::parse_people_action(people_action);
  c.clothes = synth::parse_clothes(clothes);
  c.walls = synth::parse_walls(walls);
  c.noise = noise == "on";
  const double sx = c.camera.width / 640.0;
  const double sy = c.camera.height / 480.0;
  c.camera.fx = fx > 0 ? fx : 481.2 * sx;
  c.camera.fy = fy > 0 ? fy : 480.0 * sy;
  c.camera.cx = cx >= 0 ? cx : (c.camera.width - 1) / 2.0;
  c.camera.cy = cy >= 0 ? cy : (c.camera.height - 1) / 2.0;
  if (c.camera.cx >= c.camera.width || c.camera.cy >= c.camera.height) {
    throw Error("principal point (" + std::to_string(c.camera.cx) + ", " +
                std::to_string(c.camera.cy) + ") lies outside the " +
                std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) + " image");
  }
  return c;
}

}  // namespace vkslam::cli
