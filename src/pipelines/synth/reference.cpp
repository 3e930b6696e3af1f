#include "pipelines/synth/reference.hpp"

#include <algorithm>
#include <cmath>

namespace vkslam::synth {
namespace {

using glm::dvec2;
using glm::dvec3;

constexpr double kFar = 1e9;
constexpr double kEpsT = 1e-4;
constexpr std::uint32_t kPerson = 16;

struct Hit {
  double t = kFar;
  dvec3 n{0.0};
  dvec2 uv{0.0};
  std::uint32_t material = 0;
  std::uint32_t variant = 0;
  std::uint32_t person = 0;
};

std::uint32_t as_uint(double floored) {
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(floored));
}

void hit_room(const Scene& scene, const dvec3& o, const dvec3& d, Hit& h) {
  const dvec3 room(scene.room_size);
  double best = kFar;
  int axis = 0;
  for (int i = 0; i < 3; ++i) {
    double ti = kFar;
    if (d[i] > 1e-12) {
      ti = (room[i] - o[i]) / d[i];
    } else if (d[i] < -1e-12) {
      ti = -o[i] / d[i];
    }
    if (ti < best) {
      best = ti;
      axis = i;
    }
  }
  const dvec3 p = o + best * d;
  h.t = best;
  h.n = dvec3(0.0);
  h.n[axis] = d[axis] > 0 ? -1.0 : 1.0;
  h.variant = 0;
  h.person = 0;
  if (axis == 2) {
    h.material = d.z < 0 ? kFloor : kCeiling;
    h.uv = dvec2(p.x, p.y);
  } else if (axis == 0) {
    h.material = d.x < 0 ? kWall0 : kWall0 + 1;
    h.uv = dvec2(p.y, p.z);
  } else {
    h.material = d.y < 0 ? kWall0 + 2 : kWall0 + 3;
    h.uv = dvec2(p.x, p.z);
  }
}

void hit_box(const SceneBox& b, std::uint32_t index, const dvec3& o, const dvec3& d, Hit& h) {
  const dvec3 c(b.center);
  const double cy = std::cos(double(b.yaw)), sy = std::sin(double(b.yaw));
  const dvec3 ow = o - c;
  const dvec3 ol(cy * ow.x + sy * ow.y, -sy * ow.x + cy * ow.y, ow.z);
  const dvec3 dl(cy * d.x + sy * d.y, -sy * d.x + cy * d.y, d.z);
  const dvec3 he(b.half_extent);
  double t_near = -kFar, t_far = kFar;
  int axis = 0;
  for (int i = 0; i < 3; ++i) {
    const double safe = std::abs(dl[i]) > 1e-12 ? dl[i] : 1e-12;
    double t0 = (-he[i] - ol[i]) / safe;
    double t1 = (he[i] - ol[i]) / safe;
    if (t0 > t1) {
      std::swap(t0, t1);
    }
    if (t0 > t_near) {
      t_near = t0;
      axis = i;
    }
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far || t_near <= kEpsT || t_near >= h.t) {
    return;
  }
  h.t = t_near;
  dvec3 nl(0.0);
  nl[axis] = dl[axis] > 0 ? -1.0 : 1.0;
  h.n = dvec3(cy * nl.x - sy * nl.y, sy * nl.x + cy * nl.y, nl.z);
  const dvec3 pl = ol + t_near * dl;
  h.uv = axis == 2 ? dvec2(pl.x, pl.y) : (axis == 0 ? dvec2(pl.y, pl.z) : dvec2(pl.x, pl.z));
  h.material = b.material;
  h.variant = index + 1;
  h.person = 0;
}

double sphere_t(const dvec3& o, const dvec3& d, const dvec3& center, double r) {
  const dvec3 oc = o - center;
  const double b = glm::dot(oc, d);
  const double c = glm::dot(oc, oc) - r * r;
  const double disc = b * b - c;
  if (disc < 0) {
    return kFar;
  }
  const double t = -b - std::sqrt(disc);
  return t > kEpsT ? t : kFar;
}

void hit_capsule(const Capsule& cap, const dvec3& o, const dvec3& d, Hit& h) {
  const dvec3 a(cap.a), b(cap.b);
  const double r = cap.radius;
  const dvec3 ba = b - a, oa = o - a;
  const double baba = glm::dot(ba, ba);
  double t = sphere_t(o, d, a, r);
  if (baba > 1e-10) {
    t = std::min(t, sphere_t(o, d, b, r));
    const double bard = glm::dot(ba, d), baoa = glm::dot(ba, oa), rdoa = glm::dot(d, oa),
                 oaoa = glm::dot(oa, oa);
    const double qa = baba - bard * bard;
    const double qb = baba * rdoa - baoa * bard;
    const double qc = baba * oaoa - baoa * baoa - r * r * baba;
    const double disc = qb * qb - qa * qc;
    if (qa > 1e-10 && disc >= 0) {
      const double tb = (-qb - std::sqrt(disc)) / qa;
      const double y = baoa + tb * bard;
      if (tb > kEpsT && y > 0 && y < baba) {
        t = std::min(t, tb);
      }
    }
  }
  if (t >= h.t) {
    return;
  }
  const dvec3 p = o + t * d;
  const double s = baba > 1e-10 ? std::clamp(glm::dot(p - a, ba) / baba, 0.0, 1.0) : 0.0;
  h.t = t;
  h.n = glm::normalize(p - (a + s * ba));
  h.uv = dvec2(p.z, s);
  h.person = cap.person;
  h.material = kPerson + cap.part;
  h.variant = cap.person;
}

dvec3 hash_color(std::uint32_t h) {
  return {unit_float(h), unit_float(pcg_hash(h ^ 0x68bc21ebu)),
          unit_float(pcg_hash(h ^ 0x02e5be93u))};
}

double value_noise(dvec2 p, std::uint32_t seed) {
  const dvec2 i = glm::floor(p);
  const dvec2 f = p - i;
  const auto x = static_cast<std::int32_t>(i.x), y = static_cast<std::int32_t>(i.y);
  auto u = [](std::int32_t v) { return static_cast<std::uint32_t>(v); };
  const double v00 = unit_float(hash3(u(x), u(y), seed));
  const double v10 = unit_float(hash3(u(x + 1), u(y), seed));
  const double v01 = unit_float(hash3(u(x), u(y + 1), seed));
  const double v11 = unit_float(hash3(u(x + 1), u(y + 1), seed));
  const dvec2 w = f * f * (3.0 - 2.0 * f);
  return glm::mix(glm::mix(v00, v10, w.x), glm::mix(v01, v11, w.x), w.y);
}

dvec3 patchwork(dvec2 uv, double cell, std::uint32_t seed, double lo, double span) {
  const dvec2 q = uv / cell;
  const dvec2 i = glm::floor(q);
  const dvec2 f = q - i;
  const std::uint32_t h = hash3(as_uint(i.x), as_uint(i.y), seed);
  dvec3 color = lo + span * hash_color(h);
  const dvec2 r0 = 0.1 + 0.35 * dvec2(unit_float(pcg_hash(h + 1)), unit_float(pcg_hash(h + 2)));
  const dvec2 r1 = r0 + 0.2 + 0.3 * dvec2(unit_float(pcg_hash(h + 3)), unit_float(pcg_hash(h + 4)));
  if (f.x > r0.x && f.y > r0.y && f.x < r1.x && f.y < r1.y) {
    color = lo + span * hash_color(pcg_hash(h + 5));
  }
  if (f.x < 0.04 || f.y < 0.04) {
    color *= 0.45;
  }
  return color;
}

dvec3 albedo(const Scene& scene, const Hit& h, const dvec3& p) {
  const std::uint32_t seed = hash3(scene.texture_seed, h.material, h.variant);
  const dvec2 uv = h.uv;
  dvec3 c;
  if (h.material == kFloor) {
    const dvec2 q = uv / 0.5;
    const dvec2 f = q - glm::floor(q);
    const std::uint32_t tile = hash3(as_uint(std::floor(q.x)), as_uint(std::floor(q.y)), seed);
    c = dvec3(0.55, 0.5, 0.42) * (0.7 + 0.5 * unit_float(tile));
    const dvec2 s = glm::floor(uv / 0.06);
    if (unit_float(hash3(as_uint(s.x), as_uint(s.y), seed ^ 0x51u)) < 0.15) {
      c *= 0.45;
    }
    if (f.x < 0.04 || f.y < 0.04) {
      c = dvec3(0.18);
    }
  } else if (h.material < kWood && scene.walls == Walls::Plain) {
    const dvec3 paint = h.material == kCeiling ? dvec3(0.8) : 0.55 + 0.3 * hash_color(seed);
    return paint * (0.92 + 0.16 * value_noise(uv * 1.5, seed));
  } else if (h.material == kCeiling) {
    c = patchwork(uv, 0.6, seed, 0.55, 0.35);
  } else if (h.material < kWood) {
    c = patchwork(uv, 0.35, seed, 0.25, 0.6);
  } else if (h.material == kWood) {
    const double grain = value_noise(uv * dvec2(3.0, 12.0), seed);
    c = dvec3(0.5, 0.33, 0.18) * (0.75 + 0.25 * std::sin(uv.x * 45.0 + 8.0 * grain));
    c = glm::mix(c, patchwork(uv, 0.2, seed, 0.1, 0.5), 0.35);
  } else if (h.material == kFabric) {
    const dvec2 q = glm::floor(uv / 0.08);
    const bool odd = ((static_cast<std::int32_t>(q.x) + static_cast<std::int32_t>(q.y)) & 1) != 0;
    c = 0.15 + 0.6 * hash_color(odd ? seed : pcg_hash(seed));
  } else if (h.material == kPaint) {
    c = patchwork(uv, 0.15, seed, 0.15, 0.7);
  } else if (h.material == kPicture) {
    c = patchwork(uv, 0.12, seed, 0.0, 1.0);
  } else if (h.material == kBooks) {
    const double book = std::floor(uv.x / 0.035);
    const std::uint32_t hb = hash3(as_uint(book), 7u, seed);
    c = 0.1 + 0.8 * hash_color(hb);
    if (uv.y > 0.1 - 0.08 * unit_float(pcg_hash(hb))) {
      c = dvec3(0.12);
    }
  } else {
    const std::uint32_t part = h.material - kPerson;
    const std::uint32_t ph = hash3(h.person, scene.texture_seed, 77u);
    if (part == kHead) {
      c = dvec3(0.85, 0.62, 0.5) * (0.8 + 0.3 * unit_float(ph));
      if (h.n.z > 0.35) {
        c = dvec3(0.2, 0.12, 0.08);
      }
    } else if (part == kTorso || part == kArm) {
      const dvec3 shirt = 0.2 + 0.7 * hash_color(ph);
      const dvec3 stripe = 0.1 + 0.5 * hash_color(pcg_hash(ph));
      if (scene.clothes == Clothes::Patterned) {
        c = patchwork(dvec2(0.15 * std::atan2(h.n.y, h.n.x), p.z), 0.08, ph, 0.1, 0.8);
      } else {
        const double z = p.z / 0.08;
        c = (z - std::floor(z)) < 0.5 ? shirt : stripe;
      }
    } else {
      c = 0.08 + 0.35 * hash_color(pcg_hash(ph + 9u));
    }
  }
  const double grain = value_noise(uv * 60.0, seed ^ 0xabcu);
  return c * (0.85 + 0.3 * grain);
}

}  // namespace

std::uint32_t pcg_hash(std::uint32_t v) {
  const std::uint32_t state = v * 747796405u + 2891336453u;
  const std::uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

std::uint32_t hash3(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  return pcg_hash(a ^ pcg_hash(b ^ pcg_hash(c)));
}

double unit_float(std::uint32_t h) {
  return static_cast<double>(h >> 8u) * (1.0 / 16777216.0);
}

ReferenceView render_scene_reference(const Scene& scene, const Camera& camera,
                                     const glm::dmat4& world_from_camera,
                                     std::span<const Capsule> capsules) {
  const std::size_t n = std::size_t{camera.width} * camera.height;
  ReferenceView view;
  view.depth_m.resize(n);
  view.cos_incidence.resize(n);
  view.rgb.resize(n);
  view.label.resize(n);
  const dvec3 o(world_from_camera[3]);
  const glm::dmat3 rotation(world_from_camera);
  for (std::uint32_t y = 0; y < camera.height; ++y) {
    for (std::uint32_t x = 0; x < camera.width; ++x) {
      const std::size_t i = std::size_t{y} * camera.width + x;
      const dvec3 ray_camera((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
      const dvec3 d = glm::normalize(rotation * ray_camera);
      Hit h;
      hit_room(scene, o, d, h);
      for (std::uint32_t b = 0; b < scene.boxes.size(); ++b) {
        hit_box(scene.boxes[b], b, o, d, h);
      }
      for (const Capsule& c : capsules) {
        hit_capsule(c, o, d, h);
      }
      const dvec3 p = o + h.t * d;
      const dvec3 to_light = dvec3(scene.light) - p;
      const double light_distance = glm::length(to_light);
      const double lambert = std::max(glm::dot(h.n, to_light / light_distance), 0.0);
      const double intensity =
          0.35 + 0.75 * lambert / (1.0 + 0.08 * light_distance * light_distance);
      const dvec3 color = glm::clamp(albedo(scene, h, p) * intensity, 0.0, 1.0);
      const auto c8 = [](double v) { return static_cast<std::uint32_t>(std::round(v * 255.0)); };
      view.depth_m[i] = h.t / glm::length(ray_camera);
      view.cos_incidence[i] = std::abs(glm::dot(h.n, d));
      view.rgb[i] = c8(color.r) | (c8(color.g) << 8) | (c8(color.b) << 16);
      view.label[i] = h.person;
    }
  }
  return view;
}

std::vector<std::uint32_t> kinect_noise_reference(std::span<const float> depth_m,
                                                  std::span<const float> cos_incidence,
                                                  const Camera& camera, std::uint32_t frame_index,
                                                  bool noise_on, std::uint32_t seed) {
  const std::uint32_t w = camera.width, h_px = camera.height;
  std::vector<std::uint32_t> out(std::size_t{w} * h_px);
  const auto to_units = [](double z) {
    return static_cast<std::uint32_t>(std::clamp(std::round(z * 5000.0), 0.0, 65535.0));
  };
  for (std::uint32_t y = 0; y < h_px; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) {
      const std::uint32_t i = y * w + x;
      const double z = depth_m[i];
      if (!noise_on) {
        out[i] = to_units(z);
        continue;
      }
      const std::uint32_t h = hash3(i, frame_index, seed);
      bool missing = z < 0.4 || z > 6.5 || cos_incidence[i] < 0.2;
      const std::uint32_t left = x > 0 ? i - 1 : i;
      const std::uint32_t right = x + 1 < w ? i + 1 : i;
      const std::uint32_t up = y > 0 ? i - w : i;
      const std::uint32_t down = y + 1 < h_px ? i + w : i;
      const double jump =
          std::max(std::max(std::abs(depth_m[left] - z), std::abs(depth_m[right] - z)),
                   std::max(std::abs(depth_m[up] - z), std::abs(depth_m[down] - z)));
      if (jump > 0.05 + 0.04 * z && unit_float(pcg_hash(h ^ 0x2545f491u)) < 0.6) {
        missing = true;
      }
      if (unit_float(pcg_hash(h ^ 0x9e3779b9u)) < 0.005) {
        missing = true;
      }
      if (missing) {
        out[i] = 0;
        continue;
      }
      const double u1 = std::max(unit_float(h), 1.0 / 16777216.0);
      const double u2 = unit_float(pcg_hash(h ^ 0x85ebca6bu));
      const double gaussian = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.28318530718 * u2);
      const double sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
      out[i] = to_units(z + sigma * gaussian);
    }
  }
  return out;
}

}  // namespace vkslam::synth
