#version 450
#extension GL_GOOGLE_include_directive : require
// A batch norm that could not be folded into a convolution: y = x a + b per channel, with
// a = scale / sqrt(var + eps) and b = bias - mean a computed by the host, then the activation.
#include "cnn_activation.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int C = 1;
layout(constant_id = 2) const int PLANE = 1;
layout(constant_id = 3) const int ACT = 0;

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) readonly buffer Affine { float affine[]; };  // a[C], then b[C]
layout(std430, binding = 2) writeonly buffer Output { float output_values[]; };

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= C * PLANE) return;
  const int c = i / PLANE;
  output_values[i] = cnn_activate(ACT, fma(input_values[i], affine[c], affine[C + c]));
}
