#version 450
// The workgroups of 64 that cover the positive elements of `src`, at least one, written as a
// VkDispatchIndirectCommand: a count the device makes, for the indirect-dispatch tests.
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer In { float src[]; };
layout(std430, binding = 1) writeonly buffer Args { uint args[]; };
layout(push_constant) uniform Params {
  uint n;
} params;

shared uint positive;

void main() {
  if (gl_LocalInvocationIndex == 0u) {
    positive = 0u;
  }
  barrier();
  uint mine = 0u;
  for (uint i = gl_LocalInvocationIndex; i < params.n; i += 64u) {
    mine += src[i] > 0.0 ? 1u : 0u;
  }
  atomicAdd(positive, mine);
  barrier();
  if (gl_LocalInvocationIndex == 0u) {
    args[0] = max((positive + 63u) / 64u, 1u);
    args[1] = 1u;
    args[2] = 1u;
  }
}
