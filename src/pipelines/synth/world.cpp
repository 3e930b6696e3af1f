#include "pipelines/synth/world.hpp"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "util/error.hpp"

namespace vkslam::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The table in the middle of the room: the camera paths circle it and the people walk round it.
glm::dvec3 table_center(const Scene& scene) {
  return {scene.room_size.x * 0.5, scene.room_size.y * 0.5, 0.0};
}

// world_from_camera for a camera at `eye` looking at `target`, turned by `roll` about its axis.
glm::dmat4 look_at(const glm::dvec3& eye, const glm::dvec3& target, double roll) {
  const glm::dvec3 up(0, 0, 1);
  const glm::dvec3 z = glm::normalize(target - eye);
  glm::dvec3 x = glm::normalize(glm::cross(z, up));
  glm::dvec3 y = glm::cross(z, x);
  const double c = std::cos(roll), s = std::sin(roll);
  const glm::dvec3 xr = c * x + s * y;
  const glm::dvec3 yr = -s * x + c * y;
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(xr, 0);
  m[1] = glm::dvec4(yr, 0);
  m[2] = glm::dvec4(z, 0);
  m[3] = glm::dvec4(eye, 1);
  return m;
}

// A fixed orientation turned by yaw (about world z), pitch (about the camera x) and roll.
glm::dmat4 oriented(const glm::dvec3& eye, const glm::dvec3& look_dir, double yaw, double pitch,
                    double roll) {
  const double base_yaw = std::atan2(look_dir.y, look_dir.x) + yaw;
  const double base_pitch = std::atan2(look_dir.z, std::hypot(look_dir.x, look_dir.y)) + pitch;
  const glm::dvec3 dir(std::cos(base_pitch) * std::cos(base_yaw),
                       std::cos(base_pitch) * std::sin(base_yaw), std::sin(base_pitch));
  return look_at(eye, eye + dir, roll);
}

// Small multi-frequency sway of a hand holding the camera (metres, radians).
glm::dvec3 hand_sway(double t, double amplitude) {
  return amplitude * glm::dvec3(std::sin(2.1 * t) + 0.5 * std::sin(5.3 * t + 1.0),
                                std::sin(1.7 * t + 2.0) + 0.5 * std::sin(4.1 * t),
                                std::sin(2.9 * t + 0.5) + 0.5 * std::sin(6.7 * t + 2.0));
}

void add(std::vector<SceneBox>& boxes, glm::vec3 center, glm::vec3 half, std::uint32_t material,
         float yaw = 0.0f) {
  boxes.push_back({center, yaw, half, material});
}

struct Joint {
  glm::dvec3 position;
};

void limb(std::vector<Capsule>& out, const glm::dvec3& a, const glm::dvec3& b, double radius,
          std::uint32_t person, BodyPart part) {
  out.push_back({glm::vec3(a), static_cast<float>(radius), glm::vec3(b), person, part});
}

// A direction in the body's sagittal plane: `angle` from straight down towards forward.
glm::dvec3 swing(const glm::dvec3& forward, double angle) {
  return std::cos(angle) * glm::dvec3(0, 0, -1) + std::sin(angle) * forward;
}

void add_body(std::vector<Capsule>& out, std::uint32_t person, const glm::dvec3& pelvis,
              double heading, double gait_phase, bool sitting, double t) {
  const glm::dvec3 up(0, 0, 1);
  const glm::dvec3 forward(std::cos(heading), std::sin(heading), 0);
  const glm::dvec3 left(-std::sin(heading), std::cos(heading), 0);

  const double lean = sitting ? 0.08 * std::sin(0.9 * t + person) : 0.05;
  const glm::dvec3 torso_top = pelvis + 0.45 * up + lean * forward;
  limb(out, pelvis + 0.05 * up, torso_top, 0.15, person, kTorso);
  const double head_turn = sitting ? 0.35 * std::sin(0.8 * t + 1.7 * person) : 0.0;
  const glm::dvec3 head =
      torso_top + 0.25 * up + 0.03 * (std::cos(head_turn) * forward + std::sin(head_turn) * left);
  limb(out, head, head, 0.11, person, kHead);

  for (int side : {-1, 1}) {
    const double opposite = side > 0 ? 0.0 : kPi;
    // Arms swing against the legs when walking; seated people gesture.
    const glm::dvec3 shoulder = torso_top + 0.21 * side * left - 0.02 * up;
    double upper, lower;
    if (sitting) {
      upper = 0.5 + 0.35 * std::sin(1.3 * t + 2.1 * person + opposite);
      lower = upper + 0.9 + 0.3 * std::sin(1.9 * t + person + side);
    } else {
      upper = -0.35 * std::sin(gait_phase + opposite);
      lower = upper + 0.25;
    }
    const glm::dvec3 elbow = shoulder + 0.30 * swing(forward, upper);
    const glm::dvec3 hand = elbow + 0.28 * swing(forward, lower);
    limb(out, shoulder, elbow, 0.05, person, kArm);
    limb(out, elbow, hand, 0.045, person, kArm);

    const glm::dvec3 hip = pelvis + 0.10 * side * left;
    double thigh, shin;
    if (sitting) {
      thigh = kPi / 2;
      shin = 0.1 * std::sin(0.6 * t + side);
    } else {
      thigh = 0.45 * std::sin(gait_phase + opposite);
      shin = thigh - 0.55 * std::max(0.0, std::sin(gait_phase + opposite + kPi / 2));
    }
    const glm::dvec3 knee = hip + 0.45 * swing(forward, thigh);
    const glm::dvec3 ankle = knee + 0.45 * swing(forward, shin);
    limb(out, hip, knee, 0.075, person, kThigh);
    limb(out, knee, ankle, 0.06, person, kShin);
  }
}

// Chair k (0..3) around the table: position of its seat centre and the direction a sitter faces.
void chair(const Scene& scene, std::uint32_t k, glm::dvec3* seat, double* facing) {
  const glm::dvec3 c = table_center(scene);
  const double side = (k % 2 == 0) ? -1.0 : 1.0;
  const double row = (k / 2 % 2 == 0) ? -1.0 : 1.0;
  *seat = c + glm::dvec3(0.45 * side, 0.75 * row, 0.45);
  *facing = row < 0 ? kPi / 2 : -kPi / 2;
}

}  // namespace

Motion parse_motion(const std::string& name) {
  if (name == "handheld") {
    return Motion::Handheld;
  }
  if (name == "static") {
    return Motion::Static;
  }
  if (name == "xyz") {
    return Motion::Xyz;
  }
  if (name == "rpy") {
    return Motion::Rpy;
  }
  if (name == "halfsphere") {
    return Motion::Halfsphere;
  }
  throw Error("--motion " + name + ": unknown motion (handheld, static, xyz, rpy, halfsphere)");
}

PeopleAction parse_people_action(const std::string& name) {
  if (name == "walking") {
    return PeopleAction::Walking;
  }
  if (name == "sitting") {
    return PeopleAction::Sitting;
  }
  if (name == "pacing") {
    return PeopleAction::Pacing;
  }
  throw Error("--people-action " + name + ": unknown action (walking, sitting, pacing)");
}

Clothes parse_clothes(const std::string& name) {
  if (name == "striped") {
    return Clothes::Striped;
  }
  if (name == "patterned") {
    return Clothes::Patterned;
  }
  throw Error("--clothes " + name + ": unknown clothes (striped, patterned)");
}

Walls parse_walls(const std::string& name) {
  if (name == "patchwork") {
    return Walls::Patchwork;
  }
  if (name == "plain") {
    return Walls::Plain;
  }
  throw Error("--walls " + name + ": unknown walls (patchwork, plain)");
}

const char* motion_name(Motion motion) {
  switch (motion) {
    case Motion::Handheld:
      return "handheld";
    case Motion::Static:
      return "static";
    case Motion::Xyz:
      return "xyz";
    case Motion::Rpy:
      return "rpy";
    case Motion::Halfsphere:
      return "halfsphere";
  }
  return "?";
}

const char* people_action_name(PeopleAction action) {
  switch (action) {
    case PeopleAction::Walking:
      return "walking";
    case PeopleAction::Sitting:
      return "sitting";
    case PeopleAction::Pacing:
      return "pacing";
  }
  return "?";
}

const char* clothes_name(Clothes clothes) {
  return clothes == Clothes::Patterned ? "patterned" : "striped";
}

const char* walls_name(Walls walls) {
  return walls == Walls::Plain ? "plain" : "patchwork";
}

Scene make_scene(std::uint32_t seed) {
  std::mt19937 rng(seed * 2654435761u + 12345u);
  std::uniform_real_distribution<float> jitter(-1.0f, 1.0f);
  Scene scene;
  scene.room_size = {6.0f, 5.0f, 2.8f};
  scene.light = {3.0f + 0.5f * jitter(rng), 2.5f + 0.5f * jitter(rng), 2.6f};
  scene.texture_seed = seed;
  const glm::vec3 room = scene.room_size;
  const glm::vec3 c(room.x / 2, room.y / 2, 0);
  auto& b = scene.boxes;

  // Table: top and four legs.
  add(b, c + glm::vec3(0, 0, 0.73f), {0.8f, 0.45f, 0.025f}, kWood);
  for (float sx : {-1.0f, 1.0f}) {
    for (float sy : {-1.0f, 1.0f}) {
      add(b, c + glm::vec3(0.72f * sx, 0.38f * sy, 0.355f), {0.03f, 0.03f, 0.355f}, kWood);
    }
  }
  // Four chairs: seat, post and back.
  for (std::uint32_t k = 0; k < 4; ++k) {
    glm::dvec3 seat;
    double facing;
    chair(scene, k, &seat, &facing);
    const glm::vec3 s(seat);
    const float back = facing > 0 ? -1.0f : 1.0f;
    add(b, {s.x, s.y, 0.43f}, {0.22f, 0.22f, 0.025f}, kPaint);
    add(b, {s.x, s.y, 0.205f}, {0.03f, 0.03f, 0.205f}, kPaint);
    add(b, {s.x, s.y + back * 0.21f, 0.72f}, {0.22f, 0.02f, 0.27f}, kPaint);
  }
  // Bookshelf on the x=0 wall, with rows of books.
  const float shelf_y = 1.6f + 0.2f * jitter(rng);
  add(b, {0.2f, shelf_y, 1.0f}, {0.2f, 0.9f, 1.0f}, kWood);
  for (int row = 0; row < 4; ++row) {
    add(b, {0.42f, shelf_y, 0.3f + 0.45f * row}, {0.03f, 0.85f, 0.15f}, kBooks);
  }
  // Cabinet and a sofa (seat and back) along the far walls.
  add(b, {room.x - 0.35f, room.y - 0.9f + 0.2f * jitter(rng), 0.5f}, {0.3f, 0.5f, 0.5f}, kPaint,
      0.05f * jitter(rng));
  add(b, {c.x + 0.3f * jitter(rng), room.y - 0.4f, 0.22f}, {1.0f, 0.38f, 0.22f}, kFabric);
  add(b, {c.x, room.y - 0.1f, 0.55f}, {1.0f, 0.1f, 0.4f}, kFabric);
  // A low box in a corner and a tall plant-stand-like column.
  add(b, {room.x - 0.5f, 0.5f, 0.3f}, {0.35f, 0.35f, 0.3f}, kWood, 0.3f + 0.2f * jitter(rng));
  add(b, {0.5f, room.y - 0.5f, 0.6f}, {0.15f, 0.15f, 0.6f}, kPaint, 0.4f);
  // Pictures on every wall.
  add(b, {2.0f + 0.3f * jitter(rng), 0.012f, 1.55f}, {0.5f, 0.012f, 0.35f}, kPicture);
  add(b, {4.3f + 0.2f * jitter(rng), 0.012f, 1.4f}, {0.3f, 0.012f, 0.4f}, kPicture);
  add(b, {room.x - 0.012f, 2.2f + 0.3f * jitter(rng), 1.5f}, {0.012f, 0.6f, 0.4f}, kPicture);
  add(b, {c.x + 1.8f, room.y - 0.012f, 1.6f}, {0.35f, 0.012f, 0.3f}, kPicture);
  add(b, {0.012f, shelf_y + 1.5f, 1.5f}, {0.012f, 0.35f, 0.45f}, kPicture);
  return scene;
}

glm::dmat4 camera_pose(const Scene& scene, Motion motion, double t_s, double speed) {
  const double t = t_s * speed;
  const glm::dvec3 c = table_center(scene);
  // The camera stands near the y=0 wall and looks across the room at the table, where the people
  // walk, as the TUM fr3 walking and sitting sequences look at their desk.
  const glm::dvec3 station(c.x, 0.45, 1.45);
  const glm::dvec3 across(0.0, 1.0, -0.2);
  switch (motion) {
    case Motion::Static:
      return oriented(station + hand_sway(t, 0.0015), across, 0.002 * std::sin(1.3 * t),
                      0.002 * std::sin(1.1 * t), 0.0);
    case Motion::Xyz: {
      // Along the three axes at one orientation, about as fast as TUM's fr3 walking_xyz (5.8 m in
      // 28.8 s).
      const glm::dvec3 eye =
          station +
          glm::dvec3(0.20 * std::sin(2 * kPi * t / 6.0), 0.12 * std::sin(2 * kPi * t / 4.3),
                     0.095 * std::sin(2 * kPi * t / 5.1)) +
          hand_sway(t, 0.002);
      return oriented(eye, across, 0.0, 0.0, 0.0);
    }
    case Motion::Rpy: {
      // Turned about a point 30 cm behind the camera (the holder's arm), so that the optical
      // centre travels about as fast as in TUM's fr3 walking_rpy (2.7 m in 30.6 s).
      const double pivot_to_camera = 0.30;
      glm::dmat4 pose =
          oriented(station, across, 0.30 * std::sin(2 * kPi * t / 6.0),
                   0.20 * std::sin(2 * kPi * t / 4.7), 0.25 * std::sin(2 * kPi * t / 5.3));
      const glm::dvec3 forward(pose[2]);
      pose[3] = glm::dvec4(
          station + pivot_to_camera * (forward - glm::normalize(across)) + hand_sway(t, 0.004),
          1.0);
      return pose;
    }
    case Motion::Halfsphere: {
      // TUM's fr3 half sphere, about a metre across: the camera sweeps over a sphere of 0.5 m
      // radius centred behind the station, and turns half as far as it sweeps, so that the people
      // and the table stay in view.
      const double radius = 0.5;
      const double azimuth = 0.6 * std::sin(2 * kPi * t / 8.0);
      const double elevation = 0.35 * std::sin(2 * kPi * t / 4.8 + 0.7);
      const double heading = std::atan2(across.y, across.x) + azimuth;
      const glm::dvec3 outward(std::cos(elevation) * std::cos(heading),
                               std::cos(elevation) * std::sin(heading), std::sin(elevation));
      const glm::dvec3 centre =
          station - radius * glm::normalize(glm::dvec3(across.x, across.y, 0));
      return oriented(centre + radius * outward + hand_sway(t, 0.002), across, 0.5 * azimuth,
                      0.5 * elevation, 0.05 * std::sin(2 * kPi * t / 5.3));
    }
    case Motion::Handheld:
    default: {
      const glm::dvec3 eye =
          glm::dvec3(c.x + 1.3 * std::sin(0.3 * t), 0.45 + 0.1 * std::sin(0.23 * t),
                     1.45 + 0.05 * std::sin(0.9 * t)) +
          hand_sway(t, 0.004);
      return oriented(eye, across, 0.5 * std::sin(0.27 * t + 0.3), 0.08 * std::sin(0.41 * t),
                      0.04 * std::sin(0.8 * t));
    }
  }
}

std::vector<Capsule> pose_people(const Scene& scene, std::uint32_t people, PeopleAction action,
                                 double t_s, double speed, std::uint32_t seed) {
  const double t = t_s * speed;
  const glm::dvec3 c = table_center(scene);
  std::vector<Capsule> capsules;
  std::mt19937 rng(seed * 747796405u + 99u);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::uint32_t k = 0; k < people; ++k) {
    const std::uint32_t person = k + 1;
    const double phase0 = unit(rng) * 2 * kPi;
    const double walk_speed = 0.8 + 0.2 * unit(rng);  // m/s
    if (action == PeopleAction::Sitting && k < 4) {
      glm::dvec3 seat;
      double facing;
      chair(scene, k, &seat, &facing);
      add_body(capsules, person, seat + glm::dvec3(0, 0, 0.1), facing, 0.0, true, t + phase0);
      continue;
    }
    if (action == PeopleAction::Pacing) {
      // To and fro along x over a 2.4 m stretch, a triangle wave; the lines lie 1.2 m and 1.8 m
      // from the station every fr3-like camera stands at (y = 0.45).
      const double half_length = 1.2;
      const double line_y = 0.45 + 1.2 + 0.6 * (k % 3);
      const double distance = walk_speed * t + phase0 / (2 * kPi) * 4 * half_length;
      const double lap = std::fmod(distance, 4 * half_length);
      const bool outward = lap < 2 * half_length;
      const double x = outward ? lap - half_length : 3 * half_length - lap;
      const double heading = outward ? 0.0 : kPi;
      const double gait_phase = 2 * kPi * distance / 1.3;
      const glm::dvec3 pelvis(c.x + x, line_y, 0.93 + 0.02 * std::cos(2 * gait_phase));
      add_body(capsules, person, pelvis, heading, gait_phase, false, t);
      continue;
    }
    // Round the table on an ellipse between the camera's path and the walls.
    const double rx = 2.05 + 0.2 * (k % 3);
    const double ry = 1.35 + 0.1 * (k % 3);
    const double direction = (k % 2 == 0) ? 1.0 : -1.0;
    const double distance = walk_speed * t;
    const double u = phase0 + direction * distance / (0.5 * (rx + ry));
    const glm::dvec3 ground = c + glm::dvec3(rx * std::cos(u), ry * std::sin(u), 0);
    const double heading = std::atan2(direction * ry * std::cos(u), -direction * rx * std::sin(u));
    const double gait_phase = 2 * kPi * distance / 1.3;
    const glm::dvec3 pelvis = ground + glm::dvec3(0, 0, 0.93 + 0.02 * std::cos(2 * gait_phase));
    add_body(capsules, person, pelvis, heading, gait_phase, false, t);
  }
  return capsules;
}

}  // namespace vkslam::synth
