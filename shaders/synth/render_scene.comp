#version 450
// Renders the synthetic room by analytic ray casting: the room's walls, floor and ceiling,
// furniture boxes, pictures and people made of capsules. One invocation per pixel writes depth
// along the optical axis, the cosine of the incidence angle (for the sensor model), RGB and the
// person label. src/pipelines/synth/reference.cpp is the double-precision CPU reference.
#extension GL_GOOGLE_include_directive : require
#include "hash.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(constant_id = 0) const uint WIDTH = 640;
layout(constant_id = 1) const uint HEIGHT = 480;
layout(constant_id = 2) const float FX = 481.2;
layout(constant_id = 3) const float FY = 480.0;
layout(constant_id = 4) const float CX = 319.5;
layout(constant_id = 5) const float CY = 239.5;

struct Box {
  vec4 center_material;  // centre, material id
  vec4 half_extent;      // half extents
  vec4 rotation;         // cos and sin of the yaw about z
};
struct Capsule {
  vec4 a_radius;  // end a, radius
  vec4 b_tag;     // end b, person * 8 + body part
};

layout(std430, binding = 0) readonly buffer SceneBuffer {
  vec4 room_size;
  vec4 light;
  // box count, texture seed, clothes (0 striped, 1 patterned), walls (0 patchwork, 1 plain)
  uvec4 counts;
  Box boxes[];
} scene;

layout(std430, binding = 1) readonly buffer FrameBuffer {
  mat4 world_from_camera;
  uvec4 info;  // frame index, capsule count, noise on, noise seed
  Capsule capsules[];
} frame;

layout(std430, binding = 2) writeonly buffer DepthBuffer { float depth_m[]; };
layout(std430, binding = 3) writeonly buffer CosBuffer { float cos_incidence[]; };
layout(std430, binding = 4) writeonly buffer RgbBuffer { uint rgb[]; };
layout(std430, binding = 5) writeonly buffer LabelBuffer { uint label[]; };

const float FAR = 1e9;
const float EPS_T = 1e-4;
const uint FLOOR = 0u, CEILING = 1u, WALL0 = 2u, WOOD = 6u, FABRIC = 7u, PAINT = 8u,
           PICTURE = 9u, BOOKS = 10u, PERSON = 16u;
const uint HEAD = 0u, TORSO = 1u, ARM = 2u, THIGH = 3u, SHIN = 4u;

struct Hit {
  float t;
  vec3 n;
  vec2 uv;
  uint material;
  uint variant;
  uint person;
};

void hit_room(vec3 o, vec3 d, inout Hit h) {
  vec3 room = scene.room_size.xyz;
  float best = FAR;
  int axis = 0;
  for (int i = 0; i < 3; ++i) {
    float ti = FAR;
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
  vec3 p = o + best * d;
  h.t = best;
  h.n = vec3(0.0);
  h.n[axis] = d[axis] > 0.0 ? -1.0 : 1.0;
  h.variant = 0u;
  h.person = 0u;
  if (axis == 2) {
    h.material = d.z < 0.0 ? FLOOR : CEILING;
    h.uv = p.xy;
  } else if (axis == 0) {
    h.material = d.x < 0.0 ? WALL0 : WALL0 + 1u;
    h.uv = p.yz;
  } else {
    h.material = d.y < 0.0 ? WALL0 + 2u : WALL0 + 3u;
    h.uv = p.xz;
  }
}

// Slab test in the box's frame, branch-free over the three axes.
void hit_box(vec3 o, vec3 d, uint index, inout Hit h) {
  Box b = scene.boxes[index];
  vec3 c = b.center_material.xyz;
  float cy = b.rotation.x, sy = b.rotation.y;
  vec3 ow = o - c;
  vec3 ol = vec3(cy * ow.x + sy * ow.y, -sy * ow.x + cy * ow.y, ow.z);
  vec3 dl = vec3(cy * d.x + sy * d.y, -sy * d.x + cy * d.y, d.z);
  vec3 safe = mix(vec3(1e-12), dl, greaterThan(abs(dl), vec3(1e-12)));
  vec3 inv = 1.0 / safe;
  vec3 he = b.half_extent.xyz;
  vec3 t0 = (-he - ol) * inv;
  vec3 t1 = (he - ol) * inv;
  vec3 lo = min(t0, t1);
  vec3 hi = max(t0, t1);
  float t_near = max(max(lo.x, lo.y), lo.z);
  float t_far = min(min(hi.x, hi.y), hi.z);
  if (t_near > t_far || t_near <= EPS_T || t_near >= h.t) {
    return;
  }
  int axis = lo.x == t_near ? 0 : (lo.y == t_near ? 1 : 2);
  h.t = t_near;
  vec3 nl = vec3(0.0);
  nl[axis] = dl[axis] > 0.0 ? -1.0 : 1.0;
  h.n = vec3(cy * nl.x - sy * nl.y, sy * nl.x + cy * nl.y, nl.z);
  vec3 pl = ol + t_near * dl;
  h.uv = axis == 2 ? pl.xy : (axis == 0 ? pl.yz : pl.xz);
  h.material = uint(b.center_material.w);
  h.variant = index + 1u;
  h.person = 0u;
}

float sphere_t(vec3 o, vec3 d, vec3 center, float r) {
  vec3 oc = o - center;
  float b = dot(oc, d);
  float c = dot(oc, oc) - r * r;
  float disc = b * b - c;
  if (disc < 0.0) {
    return FAR;
  }
  float t = -b - sqrt(disc);
  return t > EPS_T ? t : FAR;
}

void hit_capsule(vec3 o, vec3 d, uint index, inout Hit h) {
  Capsule cap = frame.capsules[index];
  vec3 a = cap.a_radius.xyz;
  vec3 b = cap.b_tag.xyz;
  float r = cap.a_radius.w;
  vec3 ba = b - a;
  vec3 oa = o - a;
  float baba = dot(ba, ba);
  float t = sphere_t(o, d, a, r);
  if (baba > 1e-10) {
    t = min(t, sphere_t(o, d, b, r));
    float bard = dot(ba, d), baoa = dot(ba, oa), rdoa = dot(d, oa), oaoa = dot(oa, oa);
    float qa = baba - bard * bard;
    float qb = baba * rdoa - baoa * bard;
    float qc = baba * oaoa - baoa * baoa - r * r * baba;
    float disc = qb * qb - qa * qc;
    if (qa > 1e-10 && disc >= 0.0) {
      float tb = (-qb - sqrt(disc)) / qa;
      float y = baoa + tb * bard;
      if (tb > EPS_T && y > 0.0 && y < baba) {
        t = min(t, tb);
      }
    }
  }
  if (t >= h.t) {
    return;
  }
  vec3 p = o + t * d;
  float s = baba > 1e-10 ? clamp(dot(p - a, ba) / baba, 0.0, 1.0) : 0.0;
  h.t = t;
  h.n = normalize(p - (a + s * ba));
  h.uv = vec2(p.z, s);
  uint tag = uint(cap.b_tag.w);
  h.person = tag / 8u;
  h.material = PERSON + tag % 8u;
  h.variant = h.person;
}

vec3 hash_color(uint h) {
  return vec3(unit_float(h), unit_float(pcg_hash(h ^ 0x68bc21ebu)),
              unit_float(pcg_hash(h ^ 0x02e5be93u)));
}

float value_noise(vec2 p, uint seed) {
  vec2 i = floor(p);
  vec2 f = p - i;
  int x = int(i.x), y = int(i.y);
  float v00 = unit_float(hash3(uint(x), uint(y), seed));
  float v10 = unit_float(hash3(uint(x + 1), uint(y), seed));
  float v01 = unit_float(hash3(uint(x), uint(y + 1), seed));
  float v11 = unit_float(hash3(uint(x + 1), uint(y + 1), seed));
  vec2 w = f * f * (3.0 - 2.0 * f);
  return mix(mix(v00, v10, w.x), mix(v01, v11, w.x), w.y);
}

// Cells of random colour, each with a rectangle of another colour and dark seams: corners
// everywhere, at a scale set by `cell` (metres).
vec3 patchwork(vec2 uv, float cell, uint seed, float lo, float span) {
  vec2 q = uv / cell;
  vec2 i = floor(q);
  vec2 f = q - i;
  uint h = hash3(uint(int(i.x)), uint(int(i.y)), seed);
  vec3 color = lo + span * hash_color(h);
  vec2 r0 = 0.1 + 0.35 * vec2(unit_float(pcg_hash(h + 1u)), unit_float(pcg_hash(h + 2u)));
  vec2 r1 = r0 + 0.2 + 0.3 * vec2(unit_float(pcg_hash(h + 3u)), unit_float(pcg_hash(h + 4u)));
  if (f.x > r0.x && f.y > r0.y && f.x < r1.x && f.y < r1.y) {
    color = lo + span * hash_color(pcg_hash(h + 5u));
  }
  if (f.x < 0.04 || f.y < 0.04) {
    color *= 0.45;
  }
  return color;
}

vec3 albedo(Hit h, vec3 p) {
  uint seed = hash3(scene.counts.y, h.material, h.variant);
  vec2 uv = h.uv;
  vec3 c;
  if (h.material == FLOOR) {
    vec2 q = uv / 0.5;
    vec2 f = q - floor(q);
    uint tile = hash3(uint(int(floor(q.x))), uint(int(floor(q.y))), seed);
    c = vec3(0.55, 0.5, 0.42) * (0.7 + 0.5 * unit_float(tile));
    vec2 s = floor(uv / 0.06);
    if (unit_float(hash3(uint(int(s.x)), uint(int(s.y)), seed ^ 0x51u)) < 0.15) {
      c *= 0.45;
    }
    if (f.x < 0.04 || f.y < 0.04) {
      c = vec3(0.18);
    }
  } else if (h.material < WOOD && scene.counts.w == 1u) {
    // Plain paint: no grain either, only a shading across the wall a few metres wide.
    vec3 paint = h.material == CEILING ? vec3(0.8) : 0.55 + 0.3 * hash_color(seed);
    return paint * (0.92 + 0.16 * value_noise(uv * 1.5, seed));
  } else if (h.material == CEILING) {
    c = patchwork(uv, 0.6, seed, 0.55, 0.35);
  } else if (h.material < WOOD) {
    c = patchwork(uv, 0.35, seed, 0.25, 0.6);
  } else if (h.material == WOOD) {
    float grain = value_noise(uv * vec2(3.0, 12.0), seed);
    c = vec3(0.5, 0.33, 0.18) * (0.75 + 0.25 * sin(uv.x * 45.0 + 8.0 * grain));
    c = mix(c, patchwork(uv, 0.2, seed, 0.1, 0.5), 0.35);
  } else if (h.material == FABRIC) {
    vec2 q = floor(uv / 0.08);
    bool odd = ((int(q.x) + int(q.y)) & 1) != 0;
    c = 0.15 + 0.6 * hash_color(odd ? seed : pcg_hash(seed));
  } else if (h.material == PAINT) {
    c = patchwork(uv, 0.15, seed, 0.15, 0.7);
  } else if (h.material == PICTURE) {
    c = patchwork(uv, 0.12, seed, 0.0, 1.0);
  } else if (h.material == BOOKS) {
    float book = floor(uv.x / 0.035);
    uint hb = hash3(uint(int(book)), 7u, seed);
    c = 0.1 + 0.8 * hash_color(hb);
    if (uv.y > 0.1 - 0.08 * unit_float(pcg_hash(hb))) {
      c = vec3(0.12);
    }
  } else {
    uint part = h.material - PERSON;
    uint ph = hash3(h.person, scene.counts.y, 77u);
    if (part == HEAD) {
      c = vec3(0.85, 0.62, 0.5) * (0.8 + 0.3 * unit_float(ph));
      if (h.n.z > 0.35) {
        c = vec3(0.2, 0.12, 0.08);
      }
    } else if (part == TORSO || part == ARM) {
      vec3 shirt = 0.2 + 0.7 * hash_color(ph);
      vec3 stripe = 0.1 + 0.5 * hash_color(pcg_hash(ph));
      if (scene.counts.z == 1u) {  // patterned: cells 8 cm round the body and 8 cm high
        c = patchwork(vec2(0.15 * atan(h.n.y, h.n.x), p.z), 0.08, ph, 0.1, 0.8);
      } else {
        c = fract(p.z / 0.08) < 0.5 ? shirt : stripe;
      }
    } else {
      c = 0.08 + 0.35 * hash_color(pcg_hash(ph + 9u));
    }
  }
  float grain = value_noise(uv * 60.0, seed ^ 0xabcu);
  return c * (0.85 + 0.3 * grain);
}

void main() {
  uvec2 pixel = gl_GlobalInvocationID.xy;
  if (pixel.x >= WIDTH || pixel.y >= HEIGHT) {
    return;
  }
  uint i = pixel.y * WIDTH + pixel.x;
  vec3 ray_camera = vec3((float(pixel.x) - CX) / FX, (float(pixel.y) - CY) / FY, 1.0);
  float ray_length = length(ray_camera);
  vec3 o = frame.world_from_camera[3].xyz;
  vec3 d = normalize(mat3(frame.world_from_camera) * ray_camera);

  Hit h;
  hit_room(o, d, h);
  uint box_count = scene.counts.x;
  for (uint b = 0u; b < box_count; ++b) {
    hit_box(o, d, b, h);
  }
  uint capsule_count = frame.info.y;
  for (uint c = 0u; c < capsule_count; ++c) {
    hit_capsule(o, d, c, h);
  }

  vec3 p = o + h.t * d;
  vec3 to_light = scene.light.xyz - p;
  float light_distance = length(to_light);
  float lambert = max(dot(h.n, to_light / light_distance), 0.0);
  float intensity = 0.35 + 0.75 * lambert / (1.0 + 0.08 * light_distance * light_distance);
  vec3 color = clamp(albedo(h, p) * intensity, 0.0, 1.0);
  uvec3 c8 = uvec3(round(color * 255.0));

  depth_m[i] = h.t / ray_length;
  cos_incidence[i] = abs(dot(h.n, d));
  rgb[i] = c8.r | (c8.g << 8u) | (c8.b << 16u);
  label[i] = h.person;
}
