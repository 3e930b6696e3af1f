#version 450
// FB6 resampling, second pass: the exclusive prefix of the block totals (a few hundred at most:
// one invocation walks them in double), and the grand total after the last block.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_float64 : require
layout(local_size_x = 1) in;
#include "fastslam.glsl"

layout(std430, binding = 1) readonly buffer BlockTotals { double block_totals[]; };
layout(std430, binding = 2) writeonly buffer BlockOffsets { double block_offsets[]; };
layout(constant_id = 0) const uint BLOCK = 256u;

void main() {
  uint blocks = (params.particles + BLOCK - 1u) / BLOCK;
  double sum = 0.0lf;
  for (uint b = 0u; b < blocks; ++b) {
    block_offsets[b] = sum;
    sum += block_totals[b];
  }
  block_offsets[blocks] = sum;
}
