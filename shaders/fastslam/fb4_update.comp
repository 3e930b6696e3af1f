#version 450
// FB4 estimation: for each matched landmark of each particle, its pixel predicted from the
// sampled pose, the importance weight's factor N(z; h, Gs P Gs^T + Gl C Gl^T + R) added to the
// log weight (its Mahalanobis term capped at the gate), then the EKF update of
// (theta, phi, rho) and its covariance: Z = Gl C Gl^T + R, K = C Gl^T Z^-1, x += K (z - h),
// C -= K Gl C. One invocation per particle.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;
#include "fastslam.glsl"

layout(std430, binding = 1) buffer Poses { vec4 poses[]; };
layout(std430, binding = 2) readonly buffer Covariances { vec4 covariances[]; };
layout(std430, binding = 3) buffer Map { Landmark map[]; };
layout(std430, binding = 4) readonly buffer Observations { Observation observations[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= params.particles) {
    return;
  }
  vec4 p = poses[i];
  vec4 c0 = covariances[2u * i], c1 = covariances[2u * i + 1u];
  mat3 pc = mat3(c0.x, c0.y, c0.z, c0.y, c0.w, c1.x, c0.z, c1.x, c1.y);
  float r = params.pixel_sigma * params.pixel_sigma;
  float log_w = p.w;
  for (uint k = 0u; k < params.observation_count; ++k) {
    Observation o = observations[k];
    if (o.is_new != 0u) {
      continue;
    }
    uint index = o.slot * params.particles + i;
    Landmark lm = map[index];
    vec2 z;
    mat3x2 gs, gl;
    if (lm.c.w == 0.0) {
      continue;
    }
    if (!project(p.xyz, lm, z, gs, gl)) {
      log_w -= 0.5 * params.gate;
      continue;
    }
    mat3 cl = landmark_covariance(lm);
    mat2 zc = gl * cl * transpose(gl) + mat2(r, 0.0, 0.0, r);
    mat2 lc = gs * pc * transpose(gs) + zc;
    vec2 innovation = vec2(o.u, o.v) - z;
    float m2 = dot(innovation, inverse(lc) * innovation);
    log_w -= 0.5 * min(m2, params.gate) + 0.5 * log(4.0 * kPi * kPi * determinant(lc));
    mat2x3 gain = cl * transpose(gl) * inverse(zc);
    vec3 x = vec3(lm.a.zw, lm.b.x) + gain * innovation;
    cl -= gain * gl * cl;
    lm.a.zw = x.xy;
    lm.b.x = x.z;
    set_landmark_covariance(lm, cl);
    map[index] = lm;
  }
  poses[i].w = log_w;
}
