#version 450
// Max unpooling: each output pixel gathers from the pooling windows that contain it, taking the
// value of the last window (row-major) whose index points at it, else 0: the scatter
// out[index] = value of reference.cpp for indices that lie in their own window, as a pooling
// of this geometry produces them.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int C = 1;
layout(constant_id = 2) const int IH = 1;  // pooled input
layout(constant_id = 3) const int IW = 1;
layout(constant_id = 4) const int UH = 1;  // unpooled output
layout(constant_id = 5) const int UW = 1;
layout(constant_id = 6) const int KH = 1;
layout(constant_id = 7) const int KW = 1;
layout(constant_id = 8) const int SH = 1;
layout(constant_id = 9) const int SW = 1;
layout(constant_id = 10) const int PT = 0;
layout(constant_id = 11) const int PL = 0;

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) readonly buffer Indices { float indices[]; };
layout(std430, binding = 2) writeonly buffer Output { float output_values[]; };

// The first and last window (inclusive) along an axis whose [w * S - P, w * S - P + K) holds y.
ivec2 windows(int y, int K, int S, int P, int n) {
  const int t = y + P;
  const int last = min(t / S, n - 1);
  const int first = t - K + 1 <= 0 ? 0 : (t - K + S) / S;
  return ivec2(first, last);
}

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= C * UH * UW) return;
  const int c = i / (UH * UW);
  const int at = i % (UH * UW);
  const int y = at / UW, x = at % UW;
  const ivec2 wy = windows(y, KH, SH, PT, IH);
  const ivec2 wx = windows(x, KW, SW, PL, IW);
  float value = 0.0;
  for (int py = wy.x; py <= wy.y; ++py) {
    for (int px = wx.x; px <= wx.y; ++px) {
      const int k = (c * IH + py) * IW + px;
      if (int(indices[k]) == at) value = input_values[k];
    }
  }
  output_values[i] = value;
}
