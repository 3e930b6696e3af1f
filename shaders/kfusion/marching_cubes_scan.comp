#version 450
// marching_cubes_scan: exclusive prefix sums of the per-column vertex and triangle counts of
// marching_cubes_classify, so each column knows where its vertices and triangles start, and the
// totals (the host sizes the output from them). One workgroup: each invocation sums a contiguous
// run of columns, invocation 0 scans the 256 partial sums in shared memory, then each invocation
// writes its run's offsets. A sum that wraps past 2^32 sets the overflow flag.
//
// totals: x vertices, y triangles, z overflow (non-zero if either total wrapped), w 0.

layout(local_size_x = 256, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint COUNT = 65536;  // columns: resolution^2

// Per column: vertices, triangles, and z range (marching_cubes_classify); only xy is summed.
layout(std430, binding = 0) readonly buffer ColumnCountBuffer { uvec4 column_counts[]; };
layout(std430, binding = 1) writeonly buffer ColumnOffsetBuffer { uvec2 column_offsets[]; };
layout(std430, binding = 2) writeonly buffer TotalsBuffer { uvec4 totals; };

const uint LOCAL = 256u;
shared uvec2 partial[LOCAL];
shared uint carried[LOCAL];

void main() {
  uint i = gl_LocalInvocationIndex;
  uint per = (COUNT + LOCAL - 1u) / LOCAL;
  uint begin = min(i * per, COUNT);
  uint end = min(begin + per, COUNT);
  uvec2 sum = uvec2(0u);
  uint overflow = 0u;
  for (uint j = begin; j < end; ++j) {
    uvec2 carry;
    sum = uaddCarry(sum, column_counts[j].xy, carry);
    overflow |= carry.x | carry.y;
  }
  partial[i] = sum;
  carried[i] = overflow;
  barrier();
  if (i == 0u) {
    uvec2 run = uvec2(0u);
    uint any_overflow = 0u;
    for (uint k = 0u; k < LOCAL; ++k) {
      uvec2 s = partial[k];
      partial[k] = run;
      uvec2 carry;
      run = uaddCarry(run, s, carry);
      any_overflow |= carry.x | carry.y | carried[k];
    }
    totals = uvec4(run, any_overflow, 0u);
  }
  barrier();
  uvec2 run = partial[i];
  for (uint j = begin; j < end; ++j) {
    column_offsets[j] = run;
    run += column_counts[j].xy;
  }
}
