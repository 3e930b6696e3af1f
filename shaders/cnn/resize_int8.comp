#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// int8 resize from per-axis tap tables (the host's resize_taps): nearest copies tap i0;
// bilinear weighs i0, i1 by 2048 - w1, w1 per axis (Q11) and shifts the sum by 22, rounding half
// up. Taps: [i0, i1, w1] for each output x, then for each output y. One word an invocation.
#include "cnn_int8.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const int C = 1;
layout(constant_id = 1) const int H_IN = 1;
layout(constant_id = 2) const int W_IN = 1;
layout(constant_id = 3) const int H_OUT = 1;
layout(constant_id = 4) const int W_OUT = 1;
layout(constant_id = 5) const int BILINEAR = 0;
layout(std430, binding = 0) readonly buffer Input { uint in_words[]; };
layout(std430, binding = 1) readonly buffer Taps { int taps[]; };
layout(std430, binding = 2) writeonly buffer Output { uint out_words[]; };
const int RW_IN = (W_IN + 3) / 4;
const int RW_OUT = (W_OUT + 3) / 4;
int at(int c, int y, int x) {
  return lane_i8(in_words[(c * H_IN + y) * RW_IN + (x >> 2)], x & 3);
}
void main() {
  const int id = int(linear_invocation(64));
  if (id >= C * H_OUT * RW_OUT) {
    return;
  }
  const int wx = id % RW_OUT;
  const int oy = (id / RW_OUT) % H_OUT;
  const int c = id / (RW_OUT * H_OUT);
  const int y0 = taps[3 * (W_OUT + oy)];
  const int y1 = taps[3 * (W_OUT + oy) + 1];
  const int wy = taps[3 * (W_OUT + oy) + 2];
  ivec4 value = ivec4(0);
  [[unroll]] for (int l = 0; l < 4; ++l) {
    const int ox = 4 * wx + l;
    if (ox >= W_OUT) {
      continue;
    }
    const int x0 = taps[3 * ox];
    if (BILINEAR == 0) {
      value[l] = at(c, y0, x0);
      continue;
    }
    const int x1 = taps[3 * ox + 1];
    const int wxx = taps[3 * ox + 2];
    const int top = at(c, y0, x0) * (2048 - wxx) + at(c, y0, x1) * wxx;
    const int bottom = at(c, y1, x0) * (2048 - wxx) + at(c, y1, x1) * wxx;
    value[l] = clamp(shift_round(top * (2048 - wy) + bottom * wy, 22), -128, 127);
  }
  out_words[id] = pack_i8(value);
}
