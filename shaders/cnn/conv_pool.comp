#version 450
#extension GL_GOOGLE_include_directive : require
// Mode 01 of the DS-SLAM seed's configurable pipeline: convolution and max pooling in one
// dispatch. The convolution's outputs stay in registers (the seed's channel between its conv
// and pooling kernels); only the pooled values and their indices leave the workgroup. The
// pooling window is POOL x POOL with stride POOL and no padding; each invocation computes the
// POOL rows of PX conv outputs that make PX / POOL pooled outputs. Indices are y * OW + x in the
// conv output plane, the first maximum in row-major window order on ties, as max_pool.comp.
#include "cnn_conv.glsl"

layout(constant_id = 19) const int POOL = 2;
layout(constant_id = 20) const int PH = 1;  // pooled output
layout(constant_id = 21) const int PW = 1;

layout(std430, binding = 3) writeonly buffer Pooled { float pooled[]; };
layout(std430, binding = 4) writeonly buffer Indices { float indices[]; };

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
    [[unroll]] for (int q = 0; q < PXP; ++q) {
      if (pc0 + q < PW) {
        const int i = (c * PH + py) * PW + pc0 + q;
        pooled[i] = best[o * PXP + q];
        indices[i] = float(best_index[o * PXP + q]);
      }
    }
  }
}
