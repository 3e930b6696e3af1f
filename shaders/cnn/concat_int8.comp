#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// One input of a channel concatenation: its words shifted down to the output's fraction length
// (SHIFT) and written at channel OFFSET of the output; one word an invocation.
#include "cnn_int8.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const int WORDS = 1;   // of the input
layout(constant_id = 1) const int OFFSET = 0;  // words before the input's first channel
layout(constant_id = 2) const int SHIFT = 0;
layout(std430, binding = 0) readonly buffer Input { uint in_words[]; };
layout(std430, binding = 1) writeonly buffer Output { uint out_words[]; };
void main() {
  const int id = int(linear_invocation(64));
  if (id >= WORDS) {
    return;
  }
  const uint word = in_words[id];
  ivec4 q;
  [[unroll]] for (int l = 0; l < 4; ++l) {
    q[l] = clamp(shift_round(lane_i8(word, l), SHIFT), -128, 127);
  }
  out_words[OFFSET + id] = pack_i8(q);
}
