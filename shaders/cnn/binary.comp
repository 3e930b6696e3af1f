#version 450
#extension GL_GOOGLE_include_directive : require
// Elementwise add or multiply; the second input broadcasts along each axis where its size is 1
// (a [1, C, 1, 1] channel scale, a scalar). Then the fused activation.
#include "cnn_activation.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int C = 1;
layout(constant_id = 2) const int H = 1;
layout(constant_id = 3) const int W = 1;
layout(constant_id = 4) const int BC = 1;
layout(constant_id = 5) const int BH = 1;
layout(constant_id = 6) const int BW = 1;
layout(constant_id = 7) const bool MULTIPLY = false;
layout(constant_id = 8) const int ACT = 0;

layout(std430, binding = 0) readonly buffer A { float a[]; };
layout(std430, binding = 1) readonly buffer B { float b[]; };
layout(std430, binding = 2) writeonly buffer Output { float output_values[]; };

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= C * H * W) return;
  const int c = i / (H * W);
  const int y = (i / W) % H;
  const int x = i % W;
  const int j = ((BC == 1 ? 0 : c) * BH + (BH == 1 ? 0 : y)) * BW + (BW == 1 ? 0 : x);
  const float v = MULTIPLY ? a[i] * b[j] : a[i] + b[j];
  output_values[i] = cnn_activate(ACT, v);
}
