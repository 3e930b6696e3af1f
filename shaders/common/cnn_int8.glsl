// The 8-bit dynamic fixed point of the CNN runtime (src/pipelines/cnn/quantization.hpp):
// requantization by shift with rounding half up and saturation, and the int8 tensor layout.
// src/pipelines/cnn/reference_int8.cpp is the CPU form of the same rules.
//
// Layout of an int8 tensor: channel planes of H rows; each row ROW_WORDS = ceil(W / 4) uint
// words, 4 int8 a word, x = 4 * word + lane at bits 8 * lane (padding lanes hold 0). Rows never
// share a word, so every invocation writes whole words. Index tensors (MaxPool indices, ArgMax)
// are int32, dense NCHW.
#ifndef VKSLAM_CNN_INT8_GLSL
#define VKSLAM_CNN_INT8_GLSL

const int ACT_NONE = 0;
const int ACT_RELU = 1;
const int ACT_RELU6 = 2;

int row_words(int w) { return (w + 3) >> 2; }

int lane_i8(uint word, int lane) { return bitfieldExtract(int(word), 8 * lane, 8); }

uint pack_i8(ivec4 v) {
  return uint(v.x & 255) | (uint(v.y & 255) << 8) | (uint(v.z & 255) << 16) |
         (uint(v.w & 255) << 24);
}

// (v + 2^(s-1)) >> s for s > 0 (wrapping int32, arithmetic shift); a saturating left shift else.
int shift_round(int v, int s) {
  if (s > 0) {
    return (v + (1 << (s - 1))) >> s;
  }
  return clamp(v, -128, 127) << min(-s, 8);
}

int finish_i8(int acc, int s, int act, int relu6_limit) {
  int v = clamp(shift_round(acc, s), -128, 127);
  if (act == ACT_RELU) {
    v = max(v, 0);
  } else if (act == ACT_RELU6) {
    v = clamp(v, 0, relu6_limit);
  }
  return v;
}

// An invocation index over a dispatch split into (x, y) workgroups of LOCAL invocations.
uint linear_invocation(uint local_size) {
  return gl_GlobalInvocationID.y * gl_NumWorkGroups.x * local_size + gl_GlobalInvocationID.x;
}

#endif
