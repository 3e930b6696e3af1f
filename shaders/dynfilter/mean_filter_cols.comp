#version 450
// Eq. (4)'s mean filter, second pass: each pixel's sum of the row sums over the KH rows of its
// column window, divided by the number of window pixels inside the image (the window is clipped
// at the border, not padded), giving maskf in [0, 1]. One invocation per pixel.
layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const uint WIDTH = 640;
layout(constant_id = 3) const uint HEIGHT = 480;
layout(constant_id = 4) const int KW = 25;
layout(constant_id = 5) const int KH = 25;

layout(std430, binding = 0) readonly buffer RowSumBuffer { float row_sums[]; };
layout(std430, binding = 1) writeonly buffer MeanBuffer { float mask_f[]; };

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= WIDTH || p.y >= HEIGHT) {
    return;
  }
  int first = max(int(p.y) - KH / 2, 0);
  int last = min(int(p.y) - KH / 2 + KH - 1, int(HEIGHT) - 1);
  float sum = 0.0;
  for (int y = first; y <= last; ++y) {
    sum += row_sums[uint(y) * WIDTH + p.x];
  }
  int columns = min(int(p.x) - KW / 2 + KW - 1, int(WIDTH) - 1) - max(int(p.x) - KW / 2, 0) + 1;
  mask_f[p.y * WIDTH + p.x] = sum / float(columns * (last - first + 1));
}
