#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// An activation on int8 as a 256-entry table from q_in to q_out (computed by the host in
// double), one word an invocation.
#include "cnn_int8.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const int WORDS = 1;
layout(std430, binding = 0) readonly buffer Input { uint in_words[]; };
layout(std430, binding = 1) readonly buffer Table { int table[256]; };
layout(std430, binding = 2) writeonly buffer Output { uint out_words[]; };
void main() {
  const int id = int(linear_invocation(64));
  if (id >= WORDS) {
    return;
  }
  const uint word = in_words[id];
  ivec4 q;
  [[unroll]] for (int l = 0; l < 4; ++l) {
    q[l] = table[lane_i8(word, l) + 128];
  }
  out_words[id] = pack_i8(q);
}
