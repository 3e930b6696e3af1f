#version 450
#extension GL_GOOGLE_include_directive : require
// Mode 00 of the DS-SLAM seed's configurable pipeline: convolution (batch norm folded into the
// weights, the activation fused) from one activation buffer into the other. Also the fully
// connected layer, as a 1x1 convolution of the flattened input.
#include "cnn_conv.glsl"

layout(std430, binding = 3) writeonly buffer Output { float output_values[]; };

void main() {
  const int row_tiles = (OW + PX - 1) / PX;
  const int tile = int(gl_GlobalInvocationID.x);
  if (tile >= OH * row_tiles) return;
  const int oy = tile / row_tiles;
  const int ox0 = (tile - oy * row_tiles) * PX;
  const int block = int(gl_WorkGroupID.y);
  conv_tile(block, oy, ox0);
  [[unroll]] for (int o = 0; o < OCT; ++o) {
    const int c = output_channel(block, o);
    if (c < 0) continue;
    [[unroll]] for (int p = 0; p < PX; ++p) {
      if (ox0 + p < OW) {
        output_values[(c * OH + oy) * OW + ox0 + p] = acc[o * PX + p];
      }
    }
  }
}
