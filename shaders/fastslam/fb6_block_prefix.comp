#version 450
// FB6 resampling, first pass of the prefix sum: weights w = exp(lw - M) (M the largest log
// weight), promoted to double, and their inclusive prefix sum within each workgroup's block of
// particles (a Hillis-Steele scan in shared memory), plus each block's total.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_float64 : require
layout(local_size_x_id = 0) in;
#include "fastslam.glsl"

layout(std430, binding = 1) readonly buffer Poses { vec4 poses[]; };
layout(std430, binding = 2) readonly buffer Resample {
  float max_log_weight;
  float offset;  // the systematic draw u0 in [0, 1)
} resample;
layout(std430, binding = 3) writeonly buffer Prefix { double prefix[]; };
layout(std430, binding = 4) writeonly buffer BlockTotals { double block_totals[]; };

const uint kBlock = gl_WorkGroupSize.x;
shared double scan[2][gl_WorkGroupSize.x];

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint t = gl_LocalInvocationID.x;
  double w = i < params.particles ? double(exp(poses[i].w - resample.max_log_weight)) : 0.0lf;
  scan[0][t] = w;
  barrier();
  uint from = 0u;
  for (uint stride = 1u; stride < kBlock; stride <<= 1u) {
    double v = scan[from][t];
    if (t >= stride) {
      v += scan[from][t - stride];
    }
    scan[1u - from][t] = v;
    from = 1u - from;
    barrier();
  }
  if (i < params.particles) {
    prefix[i] = scan[from][t];
  }
  if (t == kBlock - 1u) {
    block_totals[gl_WorkGroupID.x] = scan[from][t];
  }
}
