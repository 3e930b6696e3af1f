// KinectFusion tracking: the workgroup tree sum that reduce.comp and reduce_final.comp share.
// The 32 sums of src/pipelines/kfusion/types.hpp (kReduceSize) are held as 8 vec4:
//   [0] e^2, eJ0, eJ1, eJ2       [1] eJ3, eJ4, eJ5, J0J0     [2] J0J1, J0J2, J0J3, J0J4
//   [3] J0J5, J1J1, J1J2, J1J3   [4] J1J4, J1J5, J2J2, J2J3  [5] J2J4, J2J5, J3J3, J3J4
//   [6] J3J5, J4J4, J4J5, J5J5   [7] inliers, too far, wrong normal, other failures
// which is the order of types.hpp: error, J^T e, J^T J upper triangle row by row, counts.
#ifndef VKSLAM_KFUSION_TRACKING_GLSL
#define VKSLAM_KFUSION_TRACKING_GLSL

#define REDUCE_VEC4S 8
#define REDUCE_LOCAL_SIZE 64

// The Bram tier: 8 vec4 x 64 invocations, 8 KiB (tracking.cpp declares it as bram_bytes).
shared vec4 reduce_tree[REDUCE_VEC4S][REDUCE_LOCAL_SIZE];

// Sums `sums` over the workgroup's 64 invocations in a balanced binary tree (6 levels, so every
// total is 6 float additions deep). Invocation k < 8 gets the total of sums[k]. Each level's
// 8 * stride vec4 additions are spread over all 64 invocations rather than over the first
// `stride`, so no lane idles while a few others do the work.
vec4 workgroup_tree_sum(vec4 sums[REDUCE_VEC4S]) {
  const uint t = gl_LocalInvocationIndex;
  for (uint k = 0u; k < REDUCE_VEC4S; ++k) {
    reduce_tree[k][t] = sums[k];
  }
  barrier();
  for (uint stride = REDUCE_LOCAL_SIZE / 2u; stride > 0u; stride >>= 1u) {
    for (uint item = t; item < REDUCE_VEC4S * stride; item += REDUCE_LOCAL_SIZE) {
      const uint k = item / stride;
      const uint j = item % stride;
      reduce_tree[k][j] += reduce_tree[k][j + stride];
    }
    barrier();
  }
  return t < REDUCE_VEC4S ? reduce_tree[t][0] : vec4(0.0);
}

#endif
