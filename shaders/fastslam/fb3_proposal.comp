#version 450
// FB3 particle update: the FastSLAM 2.0 proposal, built incrementally over the matched landmarks
// (each one an EKF step of the pose given that landmark, relinearised at the running mean:
// S = Gs Sigma Gs^T + Gl C Gl^T + R, K = Sigma Gs^T S^-1, mu += K (z - h(mu)),
// Sigma -= K Gs Sigma), then the pose sampled from N(mu, Sigma) with three counter-based normals.
// One invocation per particle; particles without matched landmarks keep the FB1 pose.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;
#include "fastslam.glsl"

layout(std430, binding = 1) buffer Poses { vec4 poses[]; };
layout(std430, binding = 2) readonly buffer Covariances { vec4 covariances[]; };
layout(std430, binding = 3) readonly buffer Map { Landmark map[]; };
layout(std430, binding = 4) readonly buffer Observations { Observation observations[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= params.particles) {
    return;
  }
  vec4 p = poses[i];
  vec4 c0 = covariances[2u * i], c1 = covariances[2u * i + 1u];
  vec3 mu = p.xyz;
  mat3 sigma = mat3(c0.x, c0.y, c0.z, c0.y, c0.w, c1.x, c0.z, c1.x, c1.y);
  float r = params.pixel_sigma * params.pixel_sigma;
  bool any = false;
  for (uint k = 0u; k < params.observation_count; ++k) {
    Observation o = observations[k];
    if (o.is_new != 0u) {
      continue;
    }
    Landmark lm = map[o.slot * params.particles + i];
    vec2 z;
    mat3x2 gs, gl;
    if (lm.c.w == 0.0 || !project(mu, lm, z, gs, gl)) {
      continue;
    }
    mat2 s = gs * sigma * transpose(gs) + gl * landmark_covariance(lm) * transpose(gl) +
             mat2(r, 0.0, 0.0, r);
    mat2x3 gain = sigma * transpose(gs) * inverse(s);
    mu += gain * (vec2(o.u, o.v) - z);
    mu.z = wrap_angle(mu.z);
    sigma -= gain * gs * sigma;
    sigma = 0.5 * (sigma + transpose(sigma));
    any = true;
  }
  if (!any) {
    return;
  }
  // Cholesky factor of sigma, clamped where rounding leaves a pivot below zero.
  float l00 = sqrt(max(sigma[0][0], 0.0));
  float l10 = l00 > 0.0 ? sigma[0][1] / l00 : 0.0;
  float l20 = l00 > 0.0 ? sigma[0][2] / l00 : 0.0;
  float l11 = sqrt(max(sigma[1][1] - l10 * l10, 0.0));
  float l21 = l11 > 0.0 ? (sigma[1][2] - l20 * l10) / l11 : 0.0;
  float l22 = sqrt(max(sigma[2][2] - l20 * l20 - l21 * l21, 0.0));
  float n0 = box_muller(counter_uniform(params.step, i, 4u), counter_uniform(params.step, i, 5u));
  float n1 = box_muller(counter_uniform(params.step, i, 6u), counter_uniform(params.step, i, 7u));
  float n2 = box_muller(counter_uniform(params.step, i, 8u), counter_uniform(params.step, i, 9u));
  vec3 sample_pose = mu + vec3(l00 * n0, l10 * n0 + l11 * n1, l20 * n0 + l21 * n1 + l22 * n2);
  sample_pose.z = wrap_angle(sample_pose.z);
  poses[i] = vec4(sample_pose, p.w);
}
