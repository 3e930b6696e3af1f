#version 450
// The workgroups harris and orient need at each level: as many as cover the level's FAST
// candidates at GROUP_SIZE an invocation each, at least one and at most MAX_GROUPS (beyond that
// their invocations stride through the list). Written per level as a VkDispatchIndirectCommand,
// so that they dispatch for the candidates found, not for the most a level could hold.
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint GROUP_SIZE = 64;
layout(constant_id = 1) const uint MAX_GROUPS = 64;

layout(std430, binding = 0) readonly buffer Stats { uint stats[]; };
layout(std430, binding = 1) writeonly buffer Args { uint args[]; };

layout(push_constant) uniform Push {
  uint levels;
  uint stats_words_per_level;  // [0] of each level's words: its candidate count
} pc;

void main() {
  uint l = gl_GlobalInvocationID.x;
  if (l >= pc.levels) {
    return;
  }
  uint count = stats[l * pc.stats_words_per_level];
  args[3u * l] = clamp((count + GROUP_SIZE - 1u) / GROUP_SIZE, 1u, MAX_GROUPS);
  args[3u * l + 1u] = 1u;
  args[3u * l + 2u] = 1u;
}
