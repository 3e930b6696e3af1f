#version 450
// Max pooling with indices: per output, the maximum over its window (padding never wins) and
// its flat position y * IW + x in the input plane, the first maximum in row-major window order
// on ties, stored as a float (OpenCV dnn's convention).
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

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) writeonly buffer Output { float output_values[]; };
layout(std430, binding = 2) writeonly buffer Indices { float indices[]; };

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= C * OH * OW) return;
  const int c = i / (OH * OW);
  const int oy = (i / OW) % OH;
  const int ox = i % OW;
  float best = 0.0;
  int best_index = -1;
  [[unroll]] for (int ky = 0; ky < KH; ++ky) {
    const int iy = oy * SH - PT + ky * DH;
    [[unroll]] for (int kx = 0; kx < KW; ++kx) {
      const int ix = ox * SW - PL + kx * DW;
      if (iy >= 0 && iy < IH && ix >= 0 && ix < IW) {
        const float v = input_values[(c * IH + iy) * IW + ix];
        if (best_index < 0 || v > best) {
          best = v;
          best_index = iy * IW + ix;
        }
      }
    }
  }
  output_values[i] = best;
  indices[i] = float(best_index);
}
