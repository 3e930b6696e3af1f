#version 450
// Global average pooling: one invocation per channel sums its plane in order.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int C = 1;
layout(constant_id = 2) const int PLANE = 1;

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) writeonly buffer Output { float output_values[]; };

void main() {
  const int c = int(gl_GlobalInvocationID.x);
  if (c >= C) return;
  float sum = 0.0;
  for (int i = 0; i < PLANE; ++i) sum += input_values[c * PLANE + i];
  output_values[c] = sum / float(PLANE);
}
