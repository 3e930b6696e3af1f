#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// int8 max unpooling as a gather: each output pixel takes the value of the last input (in
// row-major order) whose window contains it and whose index points at it; 0 where none does.
// The same as scattering the inputs in order when every index lies in its own window (MaxPool
// of the same geometry); one output word (4 x) of one channel an invocation.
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
layout(std430, binding = 0) readonly buffer Input { uint in_words[]; };
layout(std430, binding = 1) readonly buffer Indices { int indices[]; };
layout(std430, binding = 2) writeonly buffer Output { uint out_words[]; };
const int RW_IN = (W_IN + 3) / 4;
const int RW_OUT = (W_OUT + 3) / 4;
// The first input coordinate whose window (start i * S - P, size K) reaches o.
int first_window(int o, int k, int s, int p) { return max(0, (o + p - k + s) / s); }
void main() {
  const int id = int(linear_invocation(64));
  if (id >= C * H_OUT * RW_OUT) {
    return;
  }
  const int wx = id % RW_OUT;
  const int oy = (id / RW_OUT) % H_OUT;
  const int c = id / (RW_OUT * H_OUT);
  ivec4 value = ivec4(0);
  const int iy1 = min(H_IN - 1, (oy + PT) / SH);
  [[unroll]] for (int l = 0; l < 4; ++l) {
    const int ox = 4 * wx + l;
    if (ox >= W_OUT) {
      continue;
    }
    const int target = oy * W_OUT + ox;
    const int ix1 = min(W_IN - 1, (ox + PL) / SW);
    for (int iy = first_window(oy, KH, SH, PT); iy <= iy1; ++iy) {
      for (int ix = first_window(ox, KW, SW, PL); ix <= ix1; ++ix) {
        if (indices[(c * H_IN + iy) * W_IN + ix] == target) {
          value[l] = lane_i8(in_words[(c * H_IN + iy) * RW_IN + (ix >> 2)], ix & 3);
        }
      }
    }
  }
  out_words[id] = pack_i8(value);
}
