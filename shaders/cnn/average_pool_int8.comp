#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// int8 average pooling (windowed or global): the int32 window sum, shifted up to the output's
// fraction length, divided by the count with rounding half up; padding counts in the divisor when COUNT_PAD. One word an invocation.
#include "cnn_int8.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const int C = 1;
layout(constant_id = 1) const int H_IN = 1;
layout(constant_id = 2) const int W_IN = 1;
layout(constant_id = 3) const int H_OUT = 1;
layout(constant_id = 4) const int W_OUT = 1;
layout(constant_id = 5) const int KH = 1;
layout(constant_id = 6) const int KW = 1;
layout(constant_id = 7) const int SH = 1;
layout(constant_id = 8) const int SW = 1;
layout(constant_id = 9) const int PT = 0;
layout(constant_id = 10) const int PL = 0;
layout(constant_id = 11) const int COUNT_PAD = 0;
layout(constant_id = 12) const int SHIFT_UP = 0;  // f_out - f_in, 0..8
layout(std430, binding = 0) readonly buffer Input { uint in_words[]; };
layout(std430, binding = 1) writeonly buffer Output { uint out_words[]; };
const int RW_IN = (W_IN + 3) / 4;
const int RW_OUT = (W_OUT + 3) / 4;
int divide_round(int a, int b) {
  const int num = 2 * a + b;
  const int den = 2 * b;
  int q = num / den;
  if (num % den != 0 && num < 0) {
    q -= 1;
  }
  return q;
}
void main() {
  const int id = int(linear_invocation(64));
  if (id >= C * H_OUT * RW_OUT) {
    return;
  }
  const int wx = id % RW_OUT;
  const int oy = (id / RW_OUT) % H_OUT;
  const int c = id / (RW_OUT * H_OUT);
  ivec4 value = ivec4(0);
  [[unroll]] for (int l = 0; l < 4; ++l) {
    const int ox = 4 * wx + l;
    if (ox >= W_OUT) {
      continue;
    }
    int sum = 0;
    int count = 0;
    for (int ky = 0; ky < KH; ++ky) {
      const int iy = oy * SH - PT + ky;
      for (int kx = 0; kx < KW; ++kx) {
        const int ix = ox * SW - PL + kx;
        if (iy < 0 || iy >= H_IN || ix < 0 || ix >= W_IN) {
          count += COUNT_PAD;
          continue;
        }
        sum += lane_i8(in_words[(c * H_IN + iy) * RW_IN + (ix >> 2)], ix & 3);
        count += 1;
      }
    }
    value[l] = clamp(divide_round(sum * (1 << SHIFT_UP), max(count, 1)), -128, 127);
  }
  out_words[id] = pack_i8(value);
}
