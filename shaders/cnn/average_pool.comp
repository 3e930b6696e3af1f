#version 450
// Windowed average pooling; count_include_pad says whether window positions in the padding
// count in the divisor (positions past the padding never do).
#extension GL_EXT_control_flow_attributes : require
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int C = 1;
layout(constant_id = 2) const int IH = 1;
layout(constant_id = 3) const int IW = 1;
layout(constant_id = 4) const int OH = 1;
layout(constant_id = 5) const int OW = 1;
layout(constant_id = 6) const int KH = 1;
layout(constant_id = 7) const int KW = 1;
layout(constant_id = 8) const int SH = 1;
layout(constant_id = 9) const int SW = 1;
layout(constant_id = 10) const int PT = 0;
layout(constant_id = 11) const int PL = 0;
layout(constant_id = 12) const int DH = 1;
layout(constant_id = 13) const int DW = 1;
layout(constant_id = 14) const int PB = 0;
layout(constant_id = 15) const int PR = 0;
layout(constant_id = 16) const bool COUNT_PAD = false;

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) writeonly buffer Output { float output_values[]; };

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= C * OH * OW) return;
  const int c = i / (OH * OW);
  const int oy = (i / OW) % OH;
  const int ox = i % OW;
  float sum = 0.0;
  int count = 0, padded = 0;
  [[unroll]] for (int ky = 0; ky < KH; ++ky) {
    const int iy = oy * SH - PT + ky * DH;
    [[unroll]] for (int kx = 0; kx < KW; ++kx) {
      const int ix = ox * SW - PL + kx * DW;
      if (iy >= -PT && iy < IH + PB && ix >= -PL && ix < IW + PR) ++padded;
      if (iy >= 0 && iy < IH && ix >= 0 && ix < IW) {
        sum += input_values[(c * IH + iy) * IW + ix];
        ++count;
      }
    }
  }
  output_values[i] = sum / float(COUNT_PAD ? padded : count);
}
