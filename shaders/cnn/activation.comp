#version 450
#extension GL_GOOGLE_include_directive : require
// An activation on its own, elementwise.
#include "cnn_activation.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int COUNT = 1;
layout(constant_id = 2) const int ACT = 0;

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) writeonly buffer Output { float output_values[]; };

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= COUNT) return;
  output_values[i] = cnn_activate(ACT, input_values[i]);
}
