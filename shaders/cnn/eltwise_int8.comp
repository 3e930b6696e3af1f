#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Add or Mul of two int8 tensors (the second may be [1, C, 1, 1]), one word an invocation.
// Add: both shifted up to the larger fraction length (SHIFT_A, SHIFT_B), summed, requantized by
// SHIFT_OUT. Mul: the product requantized by SHIFT_OUT. Then ReLU / ReLU6.
#include "cnn_int8.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const int C = 1;
layout(constant_id = 1) const int H = 1;
layout(constant_id = 2) const int W = 1;
layout(constant_id = 3) const int MUL = 0;
layout(constant_id = 4) const int BROADCAST = 0;
layout(constant_id = 5) const int SHIFT_A = 0;
layout(constant_id = 6) const int SHIFT_B = 0;
layout(constant_id = 7) const int SHIFT_OUT = 0;
layout(constant_id = 8) const int ACT = 0;
layout(constant_id = 9) const int RELU6 = 127;
layout(std430, binding = 0) readonly buffer A { uint a_words[]; };
layout(std430, binding = 1) readonly buffer B { uint b_words[]; };
layout(std430, binding = 2) writeonly buffer Output { uint out_words[]; };
const int RW = (W + 3) / 4;
void main() {
  const int id = int(linear_invocation(64));
  if (id >= C * H * RW) {
    return;
  }
  const int c = id / (H * RW);
  const uint a = a_words[id];
  const uint bw = BROADCAST != 0 ? 0u : b_words[id];
  const int bc = BROADCAST != 0 ? lane_i8(b_words[c], 0) : 0;
  ivec4 q;
  [[unroll]] for (int l = 0; l < 4; ++l) {
    const int x = lane_i8(a, l);
    const int y = BROADCAST != 0 ? bc : lane_i8(bw, l);
    const int acc = MUL != 0 ? x * y : x * (1 << SHIFT_A) + y * (1 << SHIFT_B);
    q[l] = finish_i8(acc, SHIFT_OUT, ACT, RELU6);
  }
  if (W % 4 != 0) {
    const int valid = W - 4 * (id % RW);
    [[unroll]] for (int l = 0; l < 4; ++l) {
      q[l] = l < valid ? q[l] : 0;
    }
  }
  out_words[id] = pack_i8(q);
}
