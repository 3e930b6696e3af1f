#version 450
// SLAMBench's reduceKernel, first pass: each workgroup sums the TrackData of a tile of
// REDUCE_LOCAL_SIZE * ITEMS_PER_INVOCATION rows into the 32 values of types.hpp:
//   [0] error^2, [1..6] J^T e, [7..27] J^T J upper triangle row by row,
//   [28] inliers, [29] too far, [30] wrong normal, [31] other failures
// (8 vec4, laid out in kfusion_tracking.glsl). Each invocation adds its ITEMS_PER_INVOCATION
// rows in order, then the workgroup adds its 64 invocations in a tree; reduce_final.comp adds
// the workgroups' partial sums.
#extension GL_GOOGLE_include_directive : require
#include "kfusion_tracking.glsl"

layout(local_size_x = REDUCE_LOCAL_SIZE) in;
layout(constant_id = 0) const uint COUNT = 76800;  // TrackData rows: the level's pixels
layout(constant_id = 1) const uint ITEMS_PER_INVOCATION = 16;

// TrackData as two uvec4: (error, J0, J1, J2), (J3, J4, J5, result).
layout(std430, binding = 0) readonly buffer TrackInput { uvec4 track_words[]; };
layout(std430, binding = 1) writeonly buffer Partials { vec4 partials[]; };  // 8 a workgroup

void main() {
  vec4 sums[REDUCE_VEC4S];
  for (uint k = 0u; k < REDUCE_VEC4S; ++k) {
    sums[k] = vec4(0.0);
  }
  const uint tile = gl_WorkGroupID.x * REDUCE_LOCAL_SIZE * ITEMS_PER_INVOCATION;
  for (uint m = 0u; m < ITEMS_PER_INVOCATION; ++m) {
    const uint row = tile + m * REDUCE_LOCAL_SIZE + gl_LocalInvocationIndex;
    const bool present = row < COUNT;
    const uint index = min(row, COUNT - 1u);
    const uvec4 a = track_words[2u * index];
    const uvec4 b = track_words[2u * index + 1u];
    const int result = present ? int(b.w) : int(0x80000000u);  // absent rows count nowhere
    const bool inlier = result >= 1;
    // Failure rows may hold anything (SLAMBench leaves them unwritten): select, never multiply.
    const vec4 eJt = inlier ? uintBitsToFloat(a) : vec4(0.0);  // e, J0, J1, J2
    const vec3 Jr = inlier ? uintBitsToFloat(b.xyz) : vec3(0.0);  // J3, J4, J5
    const float e = eJt.x;
    const vec3 Jt = eJt.yzw;

    sums[0] += e * eJt;
    sums[1] += vec4(e * Jr, Jt.x * Jt.x);
    sums[2] += Jt.x * vec4(Jt.yz, Jr.xy);
    sums[3] += vec4(Jt.x * Jr.z, Jt.y * vec3(Jt.yz, Jr.x));
    sums[4] += vec4(Jt.y * Jr.yz, Jt.z * vec2(Jt.z, Jr.x));
    sums[5] += vec4(Jt.z * Jr.yz, Jr.x * Jr.xy);
    sums[6] += vec4(Jr.x * Jr.z, Jr.y * Jr.yz, Jr.z * Jr.z);
    sums[7] += vec4(inlier ? 1.0 : 0.0, result == -4 ? 1.0 : 0.0, result == -5 ? 1.0 : 0.0,
                    (result > -4 && result < 1) ? 1.0 : 0.0);
  }
  const vec4 total = workgroup_tree_sum(sums);
  if (gl_LocalInvocationIndex < REDUCE_VEC4S) {
    partials[gl_WorkGroupID.x * REDUCE_VEC4S + gl_LocalInvocationIndex] = total;
  }
}
