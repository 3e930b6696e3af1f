// The convolution core of the CNN runtime, shared by the four pipeline modes of the DS-SLAM
// seed (conv.comp: 00, conv_pool.comp: 01, conv_unpool.comp: 10, conv_pool_unpool.comp: 11), so
// every mode computes each output with the same operations in the same order: the fused and
// unfused schedules give identical bits.
//
// One invocation computes a register tile of OCT output channels x PX consecutive output
// pixels of one row: per kernel tap and input channel, PX input loads and OCT weight loads (the
// same for every lane of the workgroup, since the lanes differ in pixels only) feed OCT * PX
// fused multiply-adds. The sum is bias + taps in (ky, kx, input channel) order, one fma each.
//
// Weights are packed by the host, stationary for the whole run, in vec4s (one load brings four
// output channels' weights; lavapipe loads lane by lane, so fewer, wider loads pay):
//   weight[(((block * KH + ky) * KW + kx) * ICG + ic) * OCV + o / 4][o % 4], OCV = ceil(OCT / 4)
// where block counts OCT-channel blocks over all groups (group = block / BLOCKS) and channels
// past the group's OCG are zero; bias[block * OCT + o], zero-padded alike.
#extension GL_EXT_control_flow_attributes : require
#include "cnn_activation.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int ICG = 1;  // input channels per group
layout(constant_id = 2) const int IH = 1;
layout(constant_id = 3) const int IW = 1;
layout(constant_id = 4) const int OCG = 1;  // output channels per group
layout(constant_id = 5) const int OH = 1;   // conv output
layout(constant_id = 6) const int OW = 1;
layout(constant_id = 7) const int KH = 1;
layout(constant_id = 8) const int KW = 1;
layout(constant_id = 9) const int SH = 1;
layout(constant_id = 10) const int SW = 1;
layout(constant_id = 11) const int PT = 0;
layout(constant_id = 12) const int PL = 0;
layout(constant_id = 13) const int DH = 1;
layout(constant_id = 14) const int DW = 1;
layout(constant_id = 15) const int BLOCKS = 1;  // OCT-channel blocks per group
layout(constant_id = 16) const int ACT = 0;     // cnn::Activation
layout(constant_id = 17) const int OCT = 4;     // output channels an invocation computes
layout(constant_id = 18) const int PX = 4;      // output pixels (along a row) it computes

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) readonly buffer Weight { vec4 weight[]; };
layout(std430, binding = 2) readonly buffer Bias { float bias[]; };


// The tile conv_tile computes: acc[o * PX + p] for output channel block * OCT + o (within the
// packed blocks), output row oy, column ox0 + p, activated. Columns past OW hold a clamped,
// unused value. (A private array rather than an out parameter: glslang 12 will not match an
// out parameter sized by specialization constants.)
float acc[OCT * PX];
const int OCV = (OCT + 3) / 4;

void conv_tile(int block, int oy, int ox0) {
  const int group = block / BLOCKS;
  [[unroll]] for (int o = 0; o < OCT; ++o) {
    [[unroll]] for (int p = 0; p < PX; ++p) {
      acc[o * PX + p] = bias[block * OCT + o];
    }
  }
  const int plane = IH * IW;
  const int channel0 = group * ICG * plane;
  [[unroll]] for (int ky = 0; ky < KH; ++ky) {
    const int iy = oy * SH - PT + ky * DH;
    const bool row_ok = iy >= 0 && iy < IH;
    [[unroll]] for (int kx = 0; kx < KW; ++kx) {
      int offset[PX];
      bool ok[PX];
      [[unroll]] for (int p = 0; p < PX; ++p) {
        const int ix = (ox0 + p) * SW - PL + kx * DW;
        ok[p] = row_ok && ix >= 0 && ix < IW;
        offset[p] = channel0 + (ok[p] ? iy * IW + ix : 0);
      }
      int w = ((block * KH + ky) * KW + kx) * ICG * OCV;
      // Not unrolled: lavapipe compiles a fully unrolled channel loop very slowly (minutes).
      [[dont_unroll]] for (int ic = 0; ic < ICG; ++ic) {
        float x[PX];
        [[unroll]] for (int p = 0; p < PX; ++p) {
          const float v = input_values[offset[p]];
          x[p] = ok[p] ? v : 0.0;
          offset[p] += plane;
        }
        [[unroll]] for (int v = 0; v < OCV; ++v) {
          const vec4 wv = weight[w + v];
          [[unroll]] for (int k = 0; k < 4; ++k) {
            const int o = v * 4 + k;
            if (o < OCT) {
              [[unroll]] for (int p = 0; p < PX; ++p) {
                acc[o * PX + p] = fma(x[p], wv[k], acc[o * PX + p]);
              }
            }
          }
        }
        w += OCV;
      }
    }
  }
  [[unroll]] for (int i = 0; i < OCT * PX; ++i) {
    acc[i] = cnn_activate(ACT, acc[i]);
  }
}

// The output channel of tile channel o of a block, or -1 past the group's channels.
int output_channel(int block, int o) {
  const int group = block / BLOCKS;
  const int c = (block - group * BLOCKS) * OCT + o;
  return c < OCG ? group * OCG + c : -1;
}
