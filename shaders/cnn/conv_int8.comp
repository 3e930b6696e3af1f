#version 450
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
// int8 convolution (any kernel, stride, padding, dilation, groups; transposed too) with int32
// accumulation, requantized by its output channel's group shift, and the seed's fused modes:
//   MODE 0  conv                        an invocation: one output word (4 x) of 4 channels
//   MODE 1  conv + 2x2/2 max pool       one pooled word; indices out when WRITE_INDICES
//   MODE 2  conv + 2x2/2 max unpool     4 conv values of a row, scattered by the indices the
//                                       host pre-read (binding 5) into 2 rows x 2 words
//   MODE 3  conv + pool + unpool        2 pooled values; the index never leaves the invocation
// The intermediate values of the fused modes stay in registers (the seed's channels).
// Weights: 4 output channels a word, [C_OUT / 4][CPG][KH][KW] words (transposed convolutions are
// repacked to the same order by the host). See shaders/common/cnn_int8.glsl for the layout.
#include "cnn_int8.glsl"

layout(local_size_x = 64) in;
layout(constant_id = 0) const int C_IN = 1;
layout(constant_id = 1) const int H_IN = 1;
layout(constant_id = 2) const int W_IN = 1;
layout(constant_id = 3) const int C_OUT = 1;
layout(constant_id = 4) const int H_C = 1;  // the convolution's output
layout(constant_id = 5) const int W_C = 1;
layout(constant_id = 6) const int KH = 1;
layout(constant_id = 7) const int KW = 1;
layout(constant_id = 8) const int SH = 1;
layout(constant_id = 9) const int SW = 1;
layout(constant_id = 10) const int PT = 0;
layout(constant_id = 11) const int PL = 0;
layout(constant_id = 12) const int DH = 1;
layout(constant_id = 13) const int DW = 1;
layout(constant_id = 14) const int CPG = 1;  // input channels per group
layout(constant_id = 15) const int OPG = 1;  // output channels per group
layout(constant_id = 16) const int ACT = 0;
layout(constant_id = 17) const int RELU6 = 127;
layout(constant_id = 18) const int MODE = 0;
layout(constant_id = 19) const int H_OUT = 1;  // the tensor written
layout(constant_id = 20) const int W_OUT = 1;
layout(constant_id = 21) const int WRITE_INDICES = 0;
layout(constant_id = 22) const int TRANSPOSED = 0;
layout(constant_id = 23) const int SAME_GROUP = 0;  // OPG % 4 == 0: a word's 4 channels share inputs

layout(std430, binding = 0) readonly buffer Input { uint in_words[]; };
layout(std430, binding = 1) readonly buffer Weights { uint weights[]; };
layout(std430, binding = 2) readonly buffer Bias { int bias[]; };
layout(std430, binding = 3) readonly buffer Shift { int shifts[]; };
layout(std430, binding = 4) writeonly buffer Output { uint out_words[]; };
layout(std430, binding = 5) buffer Indices { int indices[]; };

const int RW_IN = (W_IN + 3) / 4;
const int RW_OUT = (W_OUT + 3) / 4;
const int TILES = (C_OUT + 3) / 4;

int load_input(int c, int y, int x) {
  return lane_i8(in_words[(c * H_IN + y) * RW_IN + (x >> 2)], x & 3);
}

// The input row (or column) tap k of output coordinate o reads, or -1.
int tap(int o, int k, int stride, int pad, int dilation, int size) {
  if (TRANSPOSED != 0) {
    int t = o + pad - k * dilation;
    if (t < 0 || t % stride != 0 || t / stride >= size) {
      return -1;
    }
    return t / stride;
  }
  int i = o * stride - pad + k * dilation;
  return (i < 0 || i >= size) ? -1 : i;
}

// Accumulators of 4 conv positions (cy[p], cx[p]) x 4 output channels (tile): acc[p][lane].
void conv4(int tile, ivec4 cy, ivec4 cx, out ivec4 acc[4]) {
  const int oc0 = 4 * tile;
  ivec4 ic0;
  [[unroll]] for (int j = 0; j < 4; ++j) {
    ic0[j] = (min(oc0 + j, C_OUT - 1) / OPG) * CPG;
  }
  const ivec4 b = ivec4(bias[oc0], bias[oc0 + 1], bias[oc0 + 2], bias[oc0 + 3]);
  [[unroll]] for (int p = 0; p < 4; ++p) {
    acc[p] = b;
  }
  for (int icl = 0; icl < CPG; ++icl) {
    for (int ky = 0; ky < KH; ++ky) {
      ivec4 iy;
      [[unroll]] for (int p = 0; p < 4; ++p) {
        iy[p] = tap(cy[p], ky, SH, PT, DH, H_IN);
      }
      for (int kx = 0; kx < KW; ++kx) {
        const uint wword = weights[((tile * CPG + icl) * KH + ky) * KW + kx];
        const ivec4 w = ivec4(lane_i8(wword, 0), lane_i8(wword, 1), lane_i8(wword, 2),
                              lane_i8(wword, 3));
        [[unroll]] for (int p = 0; p < 4; ++p) {
          const int ix = tap(cx[p], kx, SW, PL, DW, W_IN);
          if (iy[p] < 0 || ix < 0) {
            continue;
          }
          if (SAME_GROUP != 0) {
            acc[p] += w * load_input(ic0.x + icl, iy[p], ix);
          } else {
            [[unroll]] for (int j = 0; j < 4; ++j) {
              acc[p][j] += w[j] * load_input(ic0[j] + icl, iy[p], ix);
            }
          }
        }
      }
    }
  }
}

ivec4 requantize(int tile, ivec4 acc) {
  ivec4 v;
  [[unroll]] for (int j = 0; j < 4; ++j) {
    v[j] = finish_i8(acc[j], shifts[4 * tile + j], ACT, RELU6);
  }
  return v;
}

// The max of a 2x2 window of 4 channels and its position (0..3, row-major, first maximum).
void pool4(ivec4 q[4], out ivec4 best, out ivec4 at) {
  best = q[0];
  at = ivec4(0);
  [[unroll]] for (int p = 1; p < 4; ++p) {
    [[unroll]] for (int j = 0; j < 4; ++j) {
      if (q[p][j] > best[j]) {
        best[j] = q[p][j];
        at[j] = p;
      }
    }
  }
}

void conv_window(int tile, int py, int px, out ivec4 best, out ivec4 at) {
  ivec4 acc[4];
  conv4(tile, ivec4(2 * py, 2 * py, 2 * py + 1, 2 * py + 1),
        ivec4(2 * px, 2 * px + 1, 2 * px, 2 * px + 1), acc);
  ivec4 q[4];
  [[unroll]] for (int p = 0; p < 4; ++p) {
    q[p] = requantize(tile, acc[p]);
  }
  pool4(q, best, at);
}

void main() {
  const int id = int(linear_invocation(64));
  if (MODE == 0 || MODE == 1) {
    const int wx = id % RW_OUT;
    const int oy = (id / RW_OUT) % H_OUT;
    const int tile = id / (RW_OUT * H_OUT);
    if (tile >= TILES) {
      return;
    }
    ivec4 value[4];  // [position][lane]
    if (MODE == 0) {
      ivec4 acc[4];
      conv4(tile, ivec4(oy), ivec4(4 * wx) + ivec4(0, 1, 2, 3), acc);
      [[unroll]] for (int p = 0; p < 4; ++p) {
        value[p] = 4 * wx + p < W_OUT ? requantize(tile, acc[p]) : ivec4(0);
      }
    } else {
      [[unroll]] for (int p = 0; p < 4; ++p) {
        const int px = 4 * wx + p;
        value[p] = ivec4(0);
        if (px < W_OUT) {
          ivec4 at;
          conv_window(tile, oy, px, value[p], at);
          if (WRITE_INDICES != 0) {
            [[unroll]] for (int j = 0; j < 4; ++j) {
              if (4 * tile + j < C_OUT) {
                indices[((4 * tile + j) * H_OUT + oy) * W_OUT + px] =
                    (2 * oy + (at[j] >> 1)) * W_C + 2 * px + (at[j] & 1);
              }
            }
          }
        }
      }
    }
    [[unroll]] for (int j = 0; j < 4; ++j) {
      if (4 * tile + j < C_OUT) {
        out_words[((4 * tile + j) * H_OUT + oy) * RW_OUT + wx] =
            pack_i8(ivec4(value[0][j], value[1][j], value[2][j], value[3][j]));
      }
    }
    return;
  }
  const int pairs = (H_OUT + 1) / 2;
  if (MODE == 3) {
    // Output rows 2r, 2r+1, word wx: pooled (r, 2wx) and (r, 2wx + 1).
    const int wx = id % RW_OUT;
    const int r = (id / RW_OUT) % pairs;
    const int tile = id / (RW_OUT * pairs);
    if (tile >= TILES) {
      return;
    }
    ivec4 rows[2][4];  // [dy][lane][x within the word]
    [[unroll]] for (int dy = 0; dy < 2; ++dy) {
      [[unroll]] for (int j = 0; j < 4; ++j) {
        rows[dy][j] = ivec4(0);
      }
    }
    [[unroll]] for (int q = 0; q < 2; ++q) {
      const int px = 2 * wx + q;
      if (px < W_C / 2 && r < H_C / 2) {
        ivec4 best, at;
        conv_window(tile, r, px, best, at);
        [[unroll]] for (int j = 0; j < 4; ++j) {
          const int dy = at[j] >> 1;
          const int lane = 2 * q + (at[j] & 1);
          [[unroll]] for (int d = 0; d < 2; ++d) {
            [[unroll]] for (int l = 0; l < 4; ++l) {
              if (d == dy && l == lane) {
                rows[d][j][l] = best[j];
              }
            }
          }
        }
      }
    }
    [[unroll]] for (int dy = 0; dy < 2; ++dy) {
      if (2 * r + dy < H_OUT) {
        [[unroll]] for (int j = 0; j < 4; ++j) {
          if (4 * tile + j < C_OUT) {
            out_words[((4 * tile + j) * H_OUT + 2 * r + dy) * RW_OUT + wx] = pack_i8(rows[dy][j]);
          }
        }
      }
    }
    return;
  }
  // MODE 2: conv row r, x 4k..4k+3 -> output rows 2r, 2r+1, words 2k, 2k+1.
  const int halves = (RW_OUT + 1) / 2;
  const int k = id % halves;
  const int r = (id / halves) % pairs;
  const int tile = id / (halves * pairs);
  if (tile >= TILES) {
    return;
  }
  ivec4 acc[4];
  conv4(tile, ivec4(r), ivec4(4 * k) + ivec4(0, 1, 2, 3), acc);
  ivec4 rows[2][2][4];  // [dy][word][lane] of 4 x
  [[unroll]] for (int dy = 0; dy < 2; ++dy) {
    [[unroll]] for (int w = 0; w < 2; ++w) {
      [[unroll]] for (int j = 0; j < 4; ++j) {
        rows[dy][w][j] = ivec4(0);
      }
    }
  }
  [[unroll]] for (int p = 0; p < 4; ++p) {
    const int cx = 4 * k + p;
    if (cx < W_C && r < H_C) {
      const ivec4 v = requantize(tile, acc[p]);
      [[unroll]] for (int j = 0; j < 4; ++j) {
        const int oc = 4 * tile + j;
        if (oc < C_OUT) {
          const int target = indices[(oc * H_C + r) * W_C + cx];
          const int ty = target / W_OUT;
          const int tx = target % W_OUT;
          if (target >= 0 && ty < H_OUT && (ty >> 1) == r && (tx >> 1) == cx) {
            const int dy = ty - 2 * r;
            const int local = tx - 8 * k;  // 0..7
            [[unroll]] for (int d = 0; d < 2; ++d) {
              [[unroll]] for (int w = 0; w < 2; ++w) {
                [[unroll]] for (int l = 0; l < 4; ++l) {
                  if (d == dy && 4 * w + l == local) {
                    rows[d][w][j][l] = v[j];
                  }
                }
              }
            }
          }
        }
      }
    }
  }
  [[unroll]] for (int dy = 0; dy < 2; ++dy) {
    [[unroll]] for (int w = 0; w < 2; ++w) {
      if (2 * r + dy < H_OUT && 2 * k + w < RW_OUT) {
        [[unroll]] for (int j = 0; j < 4; ++j) {
          if (4 * tile + j < C_OUT) {
            out_words[((4 * tile + j) * H_OUT + 2 * r + dy) * RW_OUT + 2 * k + w] =
                pack_i8(rows[dy][w][j]);
          }
        }
      }
    }
  }
}
