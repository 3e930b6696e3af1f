#version 450
// FB6, the seed's Fig. 2: the total weight and the sum of squared weights as K sub-tasks, sub-task
// k taking the particles whose id % K == k. Weights are kept as logarithms, so each sub-task first
// finds its largest log weight m_k, then sums exp(lw - m_k) and exp(2 (lw - m_k)) with Kahan
// compensation. The host combines the K results in double: W = sum_k exp(m_k - M) s1_k.
// Output per sub-task: (m_k, s1_k, s2_k, the index of its largest weight).
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint SUBTASKS = 256u;
#include "fastslam.glsl"

layout(std430, binding = 1) readonly buffer Poses { vec4 poses[]; };
layout(std430, binding = 2) writeonly buffer Partials { vec4 partials[]; };

void main() {
  uint k = gl_GlobalInvocationID.x;
  if (k >= SUBTASKS) {
    return;
  }
  uint n = params.particles;
  float m = -3.0e38;
  uint best = k;
  for (uint i = k; i < n; i += SUBTASKS) {
    float lw = poses[i].w;
    if (lw > m) {
      m = lw;
      best = i;
    }
  }
  precise float s1 = 0.0, c1 = 0.0, s2 = 0.0, c2 = 0.0;
  for (uint i = k; i < n; i += SUBTASKS) {
    float e = exp(poses[i].w - m);
    precise float y1 = e - c1;
    precise float t1 = s1 + y1;
    c1 = (t1 - s1) - y1;
    s1 = t1;
    precise float y2 = e * e - c2;
    precise float t2 = s2 + y2;
    c2 = (t2 - s2) - y2;
    s2 = t2;
  }
  partials[k] = vec4(m, s1, s2, uintBitsToFloat(best));
}
