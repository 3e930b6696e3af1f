#version 450
// FB6 systematic resampling: output particle i takes the first ancestor j whose cumulative weight
// exceeds (i + u0) W / N, found by binary search over the block offsets and then within the block;
// its pose is copied with the log weight reset to 0.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_float64 : require
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint BLOCK = 256u;
#include "fastslam.glsl"

layout(std430, binding = 1) readonly buffer Poses { vec4 poses[]; };
layout(std430, binding = 2) readonly buffer Resample {
  float max_log_weight;
  float offset;
} resample;
layout(std430, binding = 3) readonly buffer Prefix { double prefix[]; };
layout(std430, binding = 4) readonly buffer BlockOffsets { double block_offsets[]; };
layout(std430, binding = 5) writeonly buffer Ancestors { uint ancestors[]; };
layout(std430, binding = 6) writeonly buffer NextPoses { vec4 next_poses[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint n = params.particles;
  if (i >= n) {
    return;
  }
  uint blocks = (n + BLOCK - 1u) / BLOCK;
  double total = block_offsets[blocks];
  double target = (double(i) + double(resample.offset)) * total / double(n);
  // the last block whose offset is <= target
  uint lo = 0u, hi = blocks - 1u;
  while (lo < hi) {
    uint mid = (lo + hi + 1u) / 2u;
    if (block_offsets[mid] <= target) {
      lo = mid;
    } else {
      hi = mid - 1u;
    }
  }
  double base = block_offsets[lo];
  uint first = lo * BLOCK;
  uint last = min(first + BLOCK, n) - 1u;
  // the first j in the block with base + prefix[j] > target (else the block's last)
  uint a = first, b = last;
  while (a < b) {
    uint mid = (a + b) / 2u;
    if (base + prefix[mid] > target) {
      b = mid;
    } else {
      a = mid + 1u;
    }
  }
  ancestors[i] = a;
  next_poses[i] = vec4(poses[a].xyz, 0.0);
}
