#version 450
// Argmax over channels per pixel (the seed's replacement for softmax), the first maximum on
// ties, stored as a float.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int C = 1;
layout(constant_id = 2) const int PLANE = 1;

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) writeonly buffer Output { float output_values[]; };

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= PLANE) return;
  float best = input_values[i];
  int best_c = 0;
  for (int c = 1; c < C; ++c) {
    const float v = input_values[c * PLANE + i];
    if (v > best) {
      best = v;
      best_c = c;
    }
  }
  output_values[i] = float(best_c);
}
