#version 450
// Eq. (4)'s mean filter, first pass: each pixel's sum of maskI over the KW pixels of its row
// window [x - KW / 2, x - KW / 2 + KW - 1], clipped to the image. The sums are whole numbers, so
// float holds them exactly. One invocation per pixel.
layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const uint WIDTH = 640;
layout(constant_id = 3) const uint HEIGHT = 480;
layout(constant_id = 4) const int KW = 25;

layout(std430, binding = 0) readonly buffer MaskBuffer { float mask_i[]; };
layout(std430, binding = 1) writeonly buffer RowSumBuffer { float row_sums[]; };

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= WIDTH || p.y >= HEIGHT) {
    return;
  }
  int first = max(int(p.x) - KW / 2, 0);
  int last = min(int(p.x) - KW / 2 + KW - 1, int(WIDTH) - 1);
  uint row = p.y * WIDTH;
  float sum = 0.0;
  for (int x = first; x <= last; ++x) {
    sum += mask_i[row + uint(x)];
  }
  row_sums[row + p.x] = sum;
}
