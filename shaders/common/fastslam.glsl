// FastSLAM 2.0 (fastslam2-opencl-fpga.txt): the buffer layouts, the counter-based noise and the
// monocular inverse-depth measurement model shared by shaders/fastslam/*.comp.
// src/pipelines/fastslam/reference.cpp computes the same in double precision.
#ifndef VKSLAM_FASTSLAM_GLSL
#define VKSLAM_FASTSLAM_GLSL

#include "hash.glsl"

const float kPi = 3.14159265358979;
const uint kNoiseTableSize = 60u;

// One landmark of one particle's map (maps are slot-major: slot s of particle i at s * N + i, so
// the lanes of a workgroup, consecutive particles, read consecutive landmarks): anchor (x0, y0) = the camera position at first sight (at the
// camera height), azimuth theta, elevation phi, inverse depth rho, and the 3x3 EKF covariance of
// (theta, phi, rho) (upper triangle). used = 1 once initialized.
struct Landmark {
  vec4 a;  // x0, y0, theta, phi
  vec4 b;  // rho, c00, c01, c02
  vec4 c;  // c11, c12, c22, used
};

struct Observation {
  uint slot;    // the landmark's slot in every particle's map
  uint is_new;  // 1: initialize it (FB5); 0: a matched landmark (FB3, FB4)
  float u, v;   // pixel
};

layout(std430, binding = 0) readonly buffer Params {
  uint particles;
  uint landmark_capacity;
  uint step;
  uint noise_mode;  // 0: counter-based (step, particle, draw); 1: the 60-value host table
  uint seed;
  uint observation_count;
  uint resample_pad0;
  uint resample_pad1;
  float encoder_left;  // ticks this step
  float encoder_right;
  float metres_per_tick;
  float wheel_base_m;
  float slip_ticks;  // the seed's epsilon_g
  float camera_height_m;
  float fx;
  float fy;
  float cx;
  float cy;
  float pixel_sigma;
  float rho_init;
  float rho_sigma;
  float pose_floor;  // variance added to the prediction's covariance diagonal
  float gate;        // the largest Mahalanobis distance squared a landmark adds to -2 log w
  float pad;
  float noise_table[kNoiseTableSize];
} params;

// A uniform in (0, 1) for (step, particle, draw): the same bits on the host.
float counter_uniform(uint step, uint particle, uint draw) {
  uint h = hash3(params.seed ^ step * 0x9E3779B9u, particle, draw);
  return (float(h >> 8u) + 0.5) * (1.0 / 16777216.0);
}

// The seed's FB1 randomization: a small table of host random numbers made private to each
// particle by its id. Two table entries picked by the id are added, with the id's golden-ratio
// fraction, modulo 1.
float table_uniform(uint particle, uint draw) {
  uint i = (particle + 7u * draw) % kNoiseTableSize;
  uint j = (particle / kNoiseTableSize + 13u * draw + 1u) % kNoiseTableSize;
  float golden = fract(float(particle % 4096u) * 0.61803398875);
  float x = fract(params.noise_table[i] + params.noise_table[j] + golden);
  return clamp(x, 1.0 / 16777216.0, 1.0 - 1.0 / 16777216.0);
}

float box_muller(float e1, float e2) { return sqrt(-2.0 * log(e1)) * cos(2.0 * kPi * e2); }

// The pinhole projection of a landmark from pose (x, y, yaw) with the camera at height h looking
// along the robot's heading, and its Jacobians with respect to the pose (gs) and to
// (theta, phi, rho) (gl). Returns false behind the camera.
// d = rho (anchor - camera) + m(theta, phi) points at the landmark (scaled by rho);
// camera axes: x right = -robot y, y down = -z, z forward = robot x.
bool project(vec3 pose, Landmark lm, out vec2 z, out mat3x2 gs, out mat3x2 gl) {
  float th = lm.a.z, ph = lm.a.w, rho = lm.b.x;
  float cph = cos(ph), sph = sin(ph), cth = cos(th), sth = sin(th);
  vec3 m = vec3(cph * cth, cph * sth, sph);
  vec3 delta = vec3(lm.a.x - pose.x, lm.a.y - pose.y, 0.0);
  vec3 d = rho * delta + m;
  float c = cos(pose.z), s = sin(pose.z);
  // dc = Rcw d with rows (s, -c, 0), (0, 0, -1), (c, s, 0)
  vec3 dc = vec3(s * d.x - c * d.y, -d.z, c * d.x + s * d.y);
  if (dc.z < 1e-3) {
    z = vec2(0.0);
    gs = mat3x2(0.0);
    gl = mat3x2(0.0);
    return false;
  }
  float iz = 1.0 / dc.z;
  z = vec2(params.cx + params.fx * dc.x * iz, params.cy + params.fy * dc.y * iz);
  // d(u, v) / d(dc): rows (fx/z, 0, -fx x/z^2), (0, fy/z, -fy y/z^2)
  vec3 du = vec3(params.fx * iz, 0.0, -params.fx * dc.x * iz * iz);
  vec3 dv = vec3(0.0, params.fy * iz, -params.fy * dc.y * iz * iz);
  // d(dc)/d(pose): x, y move d by -rho along x, y; yaw turns Rcw
  vec3 dc_dx = vec3(s * -rho, 0.0, c * -rho);
  vec3 dc_dy = vec3(-c * -rho, 0.0, s * -rho);
  vec3 dc_dyaw = vec3(c * d.x + s * d.y, 0.0, -s * d.x + c * d.y);
  gs = mat3x2(vec2(dot(du, dc_dx), dot(dv, dc_dx)), vec2(dot(du, dc_dy), dot(dv, dc_dy)),
              vec2(dot(du, dc_dyaw), dot(dv, dc_dyaw)));
  vec3 dm_dth = vec3(-cph * sth, cph * cth, 0.0);
  vec3 dm_dph = vec3(-sph * cth, -sph * sth, cph);
  vec3 dd_drho = delta;
  vec3 r0 = vec3(s * dm_dth.x - c * dm_dth.y, -dm_dth.z, c * dm_dth.x + s * dm_dth.y);
  vec3 r1 = vec3(s * dm_dph.x - c * dm_dph.y, -dm_dph.z, c * dm_dph.x + s * dm_dph.y);
  vec3 r2 = vec3(s * dd_drho.x - c * dd_drho.y, -dd_drho.z, c * dd_drho.x + s * dd_drho.y);
  gl = mat3x2(vec2(dot(du, r0), dot(dv, r0)), vec2(dot(du, r1), dot(dv, r1)),
              vec2(dot(du, r2), dot(dv, r2)));
  return true;
}

mat3 landmark_covariance(Landmark lm) {
  return mat3(lm.b.y, lm.b.z, lm.b.w, lm.b.z, lm.c.x, lm.c.y, lm.b.w, lm.c.y, lm.c.z);
}

void set_landmark_covariance(inout Landmark lm, mat3 cv) {
  lm.b.yzw = vec3(cv[0][0], 0.5 * (cv[0][1] + cv[1][0]), 0.5 * (cv[0][2] + cv[2][0]));
  lm.c.xyz = vec3(cv[1][1], 0.5 * (cv[1][2] + cv[2][1]), cv[2][2]);
}

float wrap_angle(float a) { return a - 2.0 * kPi * floor((a + kPi) / (2.0 * kPi)); }

#endif
