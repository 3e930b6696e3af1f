#version 450
// FB5 inverse-depth initialization of new landmarks in every particle's map: anchor = the
// particle's camera position, azimuth and elevation of the pixel's ray, inverse depth rho_init;
// covariance J R J^T from the pixel noise, plus the particle's yaw variance on the azimuth, and
// rho_sigma^2 on the inverse depth. One invocation per particle.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;
#include "fastslam.glsl"

layout(std430, binding = 1) readonly buffer Poses { vec4 poses[]; };
layout(std430, binding = 2) readonly buffer Covariances { vec4 covariances[]; };
layout(std430, binding = 3) buffer Map { Landmark map[]; };
layout(std430, binding = 4) readonly buffer Observations { Observation observations[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= params.particles) {
    return;
  }
  vec4 p = poses[i];
  float yaw_variance = covariances[2u * i + 1u].y;
  float r = params.pixel_sigma * params.pixel_sigma;
  for (uint k = 0u; k < params.observation_count; ++k) {
    Observation o = observations[k];
    if (o.is_new == 0u) {
      continue;
    }
    float xn = (o.u - params.cx) / params.fx;
    float yn = (o.v - params.cy) / params.fy;
    float rr = 1.0 + xn * xn;
    float rn = sqrt(rr);
    float theta = wrap_angle(p.z - atan(xn));
    float phi = atan(-yn, rn);
    float dth_du = -1.0 / (params.fx * rr);
    float q = rr + yn * yn;
    float dph_du = yn * xn / (rn * q) / params.fx;
    float dph_dv = -rn / q / params.fy;
    Landmark lm;
    lm.a = vec4(p.x, p.y, theta, phi);
    float c00 = r * dth_du * dth_du + yaw_variance;
    float c01 = r * dth_du * dph_du;
    float c11 = r * (dph_du * dph_du + dph_dv * dph_dv);
    lm.b = vec4(params.rho_init, c00, c01, 0.0);
    lm.c = vec4(c11, 0.0, params.rho_sigma * params.rho_sigma, 1.0);
    map[o.slot * params.particles + i] = lm;
  }
}
