#version 450
// FB1 prediction (the seed's eq. 1-2): each particle's pose moved by the wheel encoders with
// slip noise n = n + 4 sqrt(-2 log e1) cos(2 pi e2) epsilon_g, and the covariance P of the pose
// this step's encoder noise gives (P = J Q J^T, J the motion model's Jacobian with respect to the
// two wheel distances). One invocation per particle.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;
#include "fastslam.glsl"

layout(std430, binding = 1) buffer Poses { vec4 poses[]; };  // x, y, yaw, log weight
layout(std430, binding = 2) writeonly buffer Covariances { vec4 covariances[]; };  // 2 a particle

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= params.particles) {
    return;
  }
  float e[4];
  for (uint k = 0u; k < 4u; ++k) {
    e[k] = params.noise_mode == 0u ? counter_uniform(params.step, i, k) : table_uniform(i, k);
  }
  float nl = params.encoder_left + 4.0 * box_muller(e[0], e[1]) * params.slip_ticks;
  float nr = params.encoder_right + 4.0 * box_muller(e[2], e[3]) * params.slip_ticks;
  float dl = nl * params.metres_per_tick, dr = nr * params.metres_per_tick;
  float b = params.wheel_base_m;
  vec4 p = poses[i];
  float d = 0.5 * (dl + dr);
  float alpha = p.z + 0.5 * (dr - dl) / b;
  float ca = cos(alpha), sa = sin(alpha);
  p.x += d * ca;
  p.y += d * sa;
  p.z = wrap_angle(p.z + (dr - dl) / b);
  poses[i] = p;

  float sigma = 4.0 * params.slip_ticks * params.metres_per_tick;
  float q = sigma * sigma;
  vec3 jl = vec3(0.5 * ca + d * sa / (2.0 * b), 0.5 * sa - d * ca / (2.0 * b), -1.0 / b);
  vec3 jr = vec3(0.5 * ca - d * sa / (2.0 * b), 0.5 * sa + d * ca / (2.0 * b), 1.0 / b);
  mat3 cov = q * (outerProduct(jl, jl) + outerProduct(jr, jr));
  float f = params.pose_floor;
  covariances[2u * i] = vec4(cov[0][0] + f, cov[0][1], cov[0][2], cov[1][1] + f);
  covariances[2u * i + 1u] = vec4(cov[1][2], cov[2][2] + f, 0.0, 0.0);
}
