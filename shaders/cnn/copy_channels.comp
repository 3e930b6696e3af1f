#version 450
// Concatenation along channels, one input at a time: NCHW with a batch of one makes each input
// a contiguous run of the output, starting at OFFSET.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int COUNT = 1;
layout(constant_id = 2) const int OFFSET = 0;

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) buffer Output { float output_values[]; };

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= COUNT) return;
  output_values[OFFSET + i] = input_values[i];
}
