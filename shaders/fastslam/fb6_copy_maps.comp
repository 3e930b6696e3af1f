#version 450
// FB6: each particle's map copied from its ancestor's into the second map buffer (no in-place
// race). One invocation per (particle, landmark slot).
#extension GL_GOOGLE_include_directive : require
layout(local_size_x_id = 0) in;
#include "fastslam.glsl"

layout(std430, binding = 1) readonly buffer Ancestors { uint ancestors[]; };
layout(std430, binding = 2) readonly buffer Map { Landmark map[]; };
layout(std430, binding = 3) writeonly buffer NextMap { Landmark next_map[]; };

void main() {
  uint slot = gl_GlobalInvocationID.x;
  uint i = gl_GlobalInvocationID.y + 65535u * gl_GlobalInvocationID.z;
  uint l = params.landmark_capacity;
  if (slot >= l || i >= params.particles) {
    return;
  }
  next_map[i * l + slot] = map[ancestors[i] * l + slot];
}
