#version 450
// Zeroes ORB's per-level counters (candidates, thresholds, output counts) before a run.
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint WORDS = 64;
layout(std430, binding = 0) writeonly buffer Stats { uint stats[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < WORDS) {
    stats[i] = 0u;
  }
}
