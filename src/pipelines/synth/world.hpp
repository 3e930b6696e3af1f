#pragma once
// The synthetic RGB-D world: a textured indoor room with furniture and pictures, a hand-held
// camera trajectory and people walking (or sitting) as articulated capsules. Everything here is
// host-side description; renderer.hpp draws it through the graph runtime.
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace vkslam::synth {

// Pinhole camera, x right, y down, z forward; pixel (u, v) is centred at (u, v).
struct Camera {
  double fx = 481.2, fy = 480.0, cx = 319.5, cy = 239.5;  // ICL-NUIM
  std::uint32_t width = 640, height = 480;
};

// Camera motions that mirror TUM RGB-D fr3 sequences, plus a general hand-held path.
enum class Motion { Handheld, Static, Xyz, Rpy, Halfsphere };
// Walking: round the table. Sitting: on the chairs, gesturing. Pacing: walking to and fro across
// the camera's view close to it (1.2-1.8 m from the camera's station, behind the table for the
// half-sphere path), so that they cover a good part of the picture as in TUM fr3 walking_*.
enum class PeopleAction { Walking, Sitting, Pacing };
// What the people wear on torso and arms. Striped: bands 8 cm high in two colours, which give
// corners only where a band meets the outline. Patterned: the walls' patchwork of 8 cm cells
// around the body, corners everywhere, as a check shirt gives a feature detector in TUM.
enum class Clothes { Striped, Patterned };
// The room's walls and ceiling. Patchwork: cells of random colour with seams, corners everywhere.
// Plain: painted, with only a faint shading across them, as in TUM's fr3 office, whose features
// lie on the furniture, the floor, the pictures and the people.
enum class Walls { Patchwork, Plain };

Motion parse_motion(const std::string& name);  // throws vkslam::Error naming the value
PeopleAction parse_people_action(const std::string& name);
Clothes parse_clothes(const std::string& name);
Walls parse_walls(const std::string& name);
const char* motion_name(Motion motion);
const char* people_action_name(PeopleAction action);
const char* clothes_name(Clothes clothes);
const char* walls_name(Walls walls);

struct WorldConfig {
  Camera camera;
  std::uint32_t frames = 60;
  double fps = 30.0;
  std::uint32_t seed = 1;
  std::uint32_t people = 2;
  Motion motion = Motion::Handheld;
  PeopleAction people_action = PeopleAction::Walking;
  Clothes clothes = Clothes::Striped;
  Walls walls = Walls::Patchwork;
  bool noise = true;
  double speed = 1.0;              // scales the camera's and the people's motion
  double first_timestamp = 1.0e9;  // seconds, as TUM's Unix-time stamps
};

// Material ids shared with shaders/synth/render_scene.comp.
enum Material : std::uint32_t {
  kFloor = 0,
  kCeiling = 1,
  kWall0 = 2,  // 2..5: the walls at x=0, x=W, y=0, y=D
  kWood = 6,
  kFabric = 7,
  kPaint = 8,
  kPicture = 9,
  kBooks = 10,
};

// A box turned by `yaw` about the vertical axis through its centre.
struct SceneBox {
  glm::vec3 center;
  float yaw;
  glm::vec3 half_extent;
  std::uint32_t material;
};

// A capsule of the body of person `person` (1-based); part is a BodyPart.
enum BodyPart : std::uint32_t { kHead = 0, kTorso = 1, kArm = 2, kThigh = 3, kShin = 4 };
struct Capsule {
  glm::vec3 a;
  float radius;
  glm::vec3 b;
  std::uint32_t person;
  std::uint32_t part;
};

struct Scene {
  glm::vec3 room_size;  // metres; the room spans [0, room_size] with z up
  glm::vec3 light;      // a point light near the ceiling
  std::vector<SceneBox> boxes;
  std::uint32_t texture_seed = 0;
  Clothes clothes = Clothes::Striped;
  Walls walls = Walls::Patchwork;
};

Scene make_scene(std::uint32_t seed);

// The camera pose at time t (seconds): world_from_camera, camera axes x right, y down, z forward.
glm::dmat4 camera_pose(const Scene& scene, Motion motion, double t_s, double speed);

// The people's capsules at time t.
std::vector<Capsule> pose_people(const Scene& scene, std::uint32_t people, PeopleAction action,
                                 double t_s, double speed, std::uint32_t seed);

}  // namespace vkslam::synth
