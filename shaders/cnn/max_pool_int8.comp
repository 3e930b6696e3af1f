#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// int8 max pooling (any window, stride, padding; padding never wins), one output word (4 x) of
// one channel an invocation; the first maximum in row-major window order; indices y * W + x of
// the input plane when WRITE_INDICES.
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
layout(constant_id = 11) const int WRITE_INDICES = 0;
layout(std430, binding = 0) readonly buffer Input { uint in_words[]; };
layout(std430, binding = 1) writeonly buffer Output { uint out_words[]; };
layout(std430, binding = 2) writeonly buffer Indices { int indices[]; };
const int RW_IN = (W_IN + 3) / 4;
const int RW_OUT = (W_OUT + 3) / 4;
void main() {
  const int id = int(linear_invocation(64));
  if (id >= C * H_OUT * RW_OUT) {
    return;
  }
  const int wx = id % RW_OUT;
  const int oy = (id / RW_OUT) % H_OUT;
  const int c = id / (RW_OUT * H_OUT);
  ivec4 best = ivec4(0);
  [[unroll]] for (int l = 0; l < 4; ++l) {
    const int ox = 4 * wx + l;
    if (ox >= W_OUT) {
      continue;
    }
    int value = -1000;
    int at = 0;
    for (int ky = 0; ky < KH; ++ky) {
      const int iy = oy * SH - PT + ky;
      if (iy < 0 || iy >= H_IN) {
        continue;
      }
      for (int kx = 0; kx < KW; ++kx) {
        const int ix = ox * SW - PL + kx;
        if (ix < 0 || ix >= W_IN) {
          continue;
        }
        const int q = lane_i8(in_words[(c * H_IN + iy) * RW_IN + (ix >> 2)], ix & 3);
        if (q > value) {
          value = q;
          at = iy * W_IN + ix;
        }
      }
    }
    best[l] = value;
    if (WRITE_INDICES != 0) {
      indices[(c * H_OUT + oy) * W_OUT + ox] = at;
    }
  }
  out_words[id] = pack_i8(best);
}
