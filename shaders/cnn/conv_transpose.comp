#version 450
#extension GL_GOOGLE_include_directive : require
// Transposed convolution in its gather form: each output sums the inputs whose kernel taps land
// on it, iy = (oy + PT - ky * DH) / SH where that divides exactly. Weights in ONNX's layout
// [C_in, C_out / groups, KH, KW]; the bias is zero where the layer has none.
#extension GL_EXT_control_flow_attributes : require
#include "cnn_activation.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int ICG = 1;
layout(constant_id = 2) const int IH = 1;
layout(constant_id = 3) const int IW = 1;
layout(constant_id = 4) const int OCG = 1;
layout(constant_id = 5) const int OH = 1;
layout(constant_id = 6) const int OW = 1;
layout(constant_id = 7) const int KH = 1;
layout(constant_id = 8) const int KW = 1;
layout(constant_id = 9) const int SH = 1;
layout(constant_id = 10) const int SW = 1;
layout(constant_id = 11) const int PT = 0;
layout(constant_id = 12) const int PL = 0;
layout(constant_id = 13) const int DH = 1;
layout(constant_id = 14) const int DW = 1;
layout(constant_id = 15) const int GROUPS = 1;
layout(constant_id = 16) const int ACT = 0;

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) readonly buffer Weight { float weight[]; };
layout(std430, binding = 2) readonly buffer Bias { float bias[]; };
layout(std430, binding = 3) writeonly buffer Output { float output_values[]; };

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= GROUPS * OCG * OH * OW) return;
  const int oc = i / (OH * OW);
  const int oy = (i / OW) % OH;
  const int ox = i % OW;
  const int g = oc / OCG, o = oc - g * OCG;
  float acc = bias[oc];
  [[unroll]] for (int ky = 0; ky < KH; ++ky) {
    const int ty = oy + PT - ky * DH;
    const int iy = ty / SH;
    if (ty < 0 || iy * SH != ty || iy >= IH) continue;
    [[unroll]] for (int kx = 0; kx < KW; ++kx) {
      const int tx = ox + PL - kx * DW;
      const int ix = tx / SW;
      if (tx < 0 || ix * SW != tx || ix >= IW) continue;
      for (int ic = 0; ic < ICG; ++ic) {
        const int c = g * ICG + ic;
        acc = fma(input_values[(c * IH + iy) * IW + ix],
                  weight[((c * OCG + o) * KH + ky) * KW + kx], acc);
      }
    }
  }
  output_values[i] = cnn_activate(ACT, acc);
}
