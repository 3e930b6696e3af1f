#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// The network input into int8: q = clamp(floor(x * 2^F + 0.5), -128, 127) in float (x * 2^F is
// exact), one output word (4 x) an invocation. Input: dense NCHW float.
#include "cnn_int8.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const int C = 1;
layout(constant_id = 1) const int H = 1;
layout(constant_id = 2) const int W = 1;
layout(constant_id = 3) const int F = 0;
layout(std430, binding = 0) readonly buffer Input { float x[]; };
layout(std430, binding = 1) writeonly buffer Output { uint out_words[]; };
const int RW = (W + 3) / 4;
void main() {
  const int id = int(linear_invocation(64));
  if (id >= C * H * RW) {
    return;
  }
  const int wx = id % RW;
  const int row = id / RW;  // c * H + y
  const float scale = F >= 0 ? float(1 << F) : 1.0 / float(1 << -F);
  ivec4 q = ivec4(0);
  [[unroll]] for (int l = 0; l < 4; ++l) {
    const int xx = 4 * wx + l;
    if (xx < W) {
      q[l] = int(clamp(floor(x[row * W + xx] * scale + 0.5), -128.0, 127.0));
    }
  }
  out_words[id] = pack_i8(q);
}
