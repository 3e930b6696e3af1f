#version 450
// FB6: each particle's map copied from its ancestor's into the second map buffer (no in-place
// race). One invocation per (particle, landmark slot); maps are slot-major, so consecutive
// invocations write consecutive particles.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;
#include "fastslam.glsl"

layout(std430, binding = 1) readonly buffer Ancestors { uint ancestors[]; };
layout(std430, binding = 2) readonly buffer Map { Landmark map[]; };
layout(std430, binding = 3) writeonly buffer NextMap { Landmark next_map[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint slot = gl_GlobalInvocationID.y;
  uint n = params.particles;
  if (i >= n || slot >= params.landmark_capacity) {
    return;
  }
  next_map[slot * n + i] = map[slot * n + ancestors[i]];
}
