#version 450
// reduceKernel, second pass: one workgroup adds the GROUPS partial sums of reduce.comp (each
// invocation a strided share of them in order, then the tree), so the host reads 32 floats.
#extension GL_GOOGLE_include_directive : require
#include "kfusion_tracking.glsl"

layout(local_size_x = REDUCE_LOCAL_SIZE) in;
layout(constant_id = 0) const uint GROUPS = 75;

layout(std430, binding = 0) readonly buffer Partials { vec4 partials[]; };
layout(std430, binding = 1) writeonly buffer Reduction { vec4 reduction[REDUCE_VEC4S]; };

void main() {
  vec4 sums[REDUCE_VEC4S];
  for (uint k = 0u; k < REDUCE_VEC4S; ++k) {
    sums[k] = vec4(0.0);
  }
  for (uint g = gl_LocalInvocationIndex; g < GROUPS; g += REDUCE_LOCAL_SIZE) {
    for (uint k = 0u; k < REDUCE_VEC4S; ++k) {
      sums[k] += partials[g * REDUCE_VEC4S + k];
    }
  }
  const vec4 total = workgroup_tree_sum(sums);
  if (gl_LocalInvocationIndex < REDUCE_VEC4S) {
    reduction[gl_LocalInvocationIndex] = total;
  }
}
