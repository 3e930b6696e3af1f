#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// A network output back to float: x = q * 2^-F (exact), dense NCHW, one element an invocation.
#include "cnn_int8.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const int C = 1;
layout(constant_id = 1) const int H = 1;
layout(constant_id = 2) const int W = 1;
layout(constant_id = 3) const int F = 0;
layout(std430, binding = 0) readonly buffer Input { uint in_words[]; };
layout(std430, binding = 1) writeonly buffer Output { float y[]; };
const int RW = (W + 3) / 4;
void main() {
  const int id = int(linear_invocation(64));
  if (id >= C * H * W) {
    return;
  }
  const int xx = id % W;
  const int row = id / W;
  const float scale = F >= 0 ? 1.0 / float(1 << F) : float(1 << -F);
  y[id] = float(lane_i8(in_words[row * RW + (xx >> 2)], xx & 3)) * scale;
}
