#version 450
#extension GL_GOOGLE_include_directive : require
// Mode 11 of the DS-SLAM seed's configurable pipeline: convolution, max pooling and max
// unpooling in one dispatch; the pooled values and their indices never leave the invocation's
// registers (the seed passes them through a channel, not DRAM). The output has the conv
// output's shape: each POOL x POOL window holds its maximum at the first maximum's position
// (row-major order on ties, as max_pool.comp) and zeros elsewhere; rows and columns the pooling
// drops are zeros.
#include "cnn_conv.glsl"

layout(constant_id = 19) const int POOL = 2;
layout(constant_id = 20) const int PH = 1;  // pooled size
layout(constant_id = 21) const int PW = 1;

layout(std430, binding = 3) writeonly buffer Unpooled { float unpooled[]; };

const int PXP = PX / POOL;

void main() {
  const int row_tiles = (PW + PXP - 1) / PXP;
  const int tile = int(gl_GlobalInvocationID.x);
  if (tile >= PH * row_tiles) return;
  const int py = tile / row_tiles;
  const int pc0 = (tile - py * row_tiles) * PXP;
  const int block = int(gl_WorkGroupID.y);
  float best[OCT * PXP];
  int best_index[OCT * PXP];
  [[unroll]] for (int dy = 0; dy < POOL; ++dy) {
    const int oy = py * POOL + dy;
    conv_tile(block, oy, pc0 * POOL);
    [[unroll]] for (int o = 0; o < OCT; ++o) {
      [[unroll]] for (int q = 0; q < PXP; ++q) {
        [[unroll]] for (int dx = 0; dx < POOL; ++dx) {
          const float v = acc[o * PX + q * POOL + dx];
          const int index = oy * OW + (pc0 + q) * POOL + dx;
          if ((dy == 0 && dx == 0) || v > best[o * PXP + q]) {
            best[o * PXP + q] = v;
            best_index[o * PXP + q] = index;
          }
        }
      }
    }
  }
  [[unroll]] for (int o = 0; o < OCT; ++o) {
    const int c = output_channel(block, o);
    if (c < 0) continue;
    const int plane = c * OH * OW;
    [[unroll]] for (int q = 0; q < PXP; ++q) {
      const int px = pc0 + q;
      if (px >= PW) continue;
      [[unroll]] for (int dy = 0; dy < POOL; ++dy) {
        [[unroll]] for (int dx = 0; dx < POOL; ++dx) {
          const int at = (py * POOL + dy) * OW + px * POOL + dx;
          unpooled[plane + at] = best_index[o * PXP + q] == at ? best[o * PXP + q] : 0.0;
        }
      }
      if (py == PH - 1) {
        for (int y = PH * POOL; y < OH; ++y) {
          [[unroll]] for (int dx = 0; dx < POOL; ++dx) {
            unpooled[plane + y * OW + px * POOL + dx] = 0.0;
          }
        }
      }
      if (px == PW - 1) {
        const int y_end = py == PH - 1 ? OH : py * POOL + POOL;
        for (int y = py * POOL; y < y_end; ++y) {
          for (int x = PW * POOL; x < OW; ++x) {
            unpooled[plane + y * OW + x] = 0.0;
          }
        }
      }
    }
  }
}
