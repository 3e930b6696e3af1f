#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// The class of each pixel from int8 logits: the first channel with the largest value, as int32.
#include "cnn_int8.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const int C = 1;
layout(constant_id = 1) const int H = 1;
layout(constant_id = 2) const int W = 1;
layout(std430, binding = 0) readonly buffer Input { uint in_words[]; };
layout(std430, binding = 1) writeonly buffer Output { int classes[]; };
const int RW = (W + 3) / 4;
void main() {
  const int id = int(linear_invocation(64));
  if (id >= H * W) {
    return;
  }
  const int x = id % W;
  const int y = id / W;
  int best = -1000;
  int best_c = 0;
  for (int c = 0; c < C; ++c) {
    const int q = lane_i8(in_words[(c * H + y) * RW + (x >> 2)], x & 3);
    if (q > best) {
      best = q;
      best_c = c;
    }
  }
  classes[id] = best_c;
}
