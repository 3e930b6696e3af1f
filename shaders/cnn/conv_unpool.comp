#version 450
#extension GL_GOOGLE_include_directive : require
// Mode 10 of the DS-SLAM seed's configurable pipeline: convolution and max unpooling in one
// dispatch, with the pooling indices read ahead from the encoder's pooling layer (the seed's
// pre-read). Each conv output goes straight from registers to its POOL x POOL window of the
// unpooled output: the value where the window's index points, zeros elsewhere, and zeros in the
// rows and columns no window covers. Exact for indices of a pooling of the same window (each
// lies in its own window), which is what the runtime fuses.
#include "cnn_conv.glsl"

layout(constant_id = 19) const int POOL = 2;
layout(constant_id = 20) const int UH = 1;  // unpooled output
layout(constant_id = 21) const int UW = 1;

layout(std430, binding = 3) readonly buffer Indices { float indices[]; };
layout(std430, binding = 4) writeonly buffer Unpooled { float unpooled[]; };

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
    const int plane = c * UH * UW;
    [[unroll]] for (int p = 0; p < PX; ++p) {
      const int ox = ox0 + p;
      if (ox >= OW) continue;
      const int index = int(indices[(c * OH + oy) * OW + ox]);
      [[unroll]] for (int dy = 0; dy < POOL; ++dy) {
        [[unroll]] for (int dx = 0; dx < POOL; ++dx) {
          const int at = (oy * POOL + dy) * UW + ox * POOL + dx;
          unpooled[plane + at] = index == at ? acc[o * PX + p] : 0.0;
        }
      }
      // The uncovered bottom rows under this window, and right columns beside it.
      if (oy == OH - 1) {
        for (int y = OH * POOL; y < UH; ++y) {
          [[unroll]] for (int dx = 0; dx < POOL; ++dx) {
            unpooled[plane + y * UW + ox * POOL + dx] = 0.0;
          }
        }
      }
      if (ox == OW - 1) {
        const int y_end = oy == OH - 1 ? UH : oy * POOL + POOL;
        for (int y = oy * POOL; y < y_end; ++y) {
          for (int x = OW * POOL; x < UW; ++x) {
            unpooled[plane + y * UW + x] = 0.0;
          }
        }
      }
    }
  }
}
