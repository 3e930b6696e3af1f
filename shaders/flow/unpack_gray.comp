#version 450
// Level 0 of a Lucas-Kanade pyramid: the 8-bit grey frame (bytes packed four to a uint, byte i
// in bits 8 (i % 4) of word i / 4, rows tightly packed) as floats in [0, 255], at the start of
// the pyramid buffer. One invocation per pixel.
layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const uint WIDTH = 640;
layout(constant_id = 3) const uint HEIGHT = 480;

layout(std430, binding = 0) readonly buffer Gray { uint gray[]; };
layout(std430, binding = 1) writeonly buffer Pyramid { float pyramid[]; };

void main() {
  const uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= WIDTH || p.y >= HEIGHT) {
    return;
  }
  const uint i = p.y * WIDTH + p.x;
  pyramid[i] = float(bitfieldExtract(gray[i >> 2], int((i & 3u) * 8u), 8));
}
