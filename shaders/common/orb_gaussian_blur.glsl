// The body of shaders/orb/gaussian_blur.comp and gaussian_blur_f32.comp (see there); the including
// file defines float fma_exact(float a, float b, float c) before including this.
//
// One invocation blurs one word (4 pixels) of STRIP_ROWS consecutive rows, as the FPGA's line
// buffers would, but with the line buffer in registers: it slides down its column of words,
// reading each source row once (the word and its two neighbours: the 3-pixel apron), runs the
// row pass for the 4 pixels into a 7-row ring and the column pass from the ring. No shared memory
// and no barriers: on a CPU device (lavapipe) a workgroup is one thread, and staging a tile costs
// more than the cached buffer reads. The arithmetic is the same, operation for operation.
#extension GL_EXT_control_flow_attributes : require
const uint LOCAL_X = 64u;     // == local_size_x; the host's kBlurLocalX
const uint STRIP_ROWS = 64u;  // the host's kBlurStripRows
layout(local_size_x = 64, local_size_y = 1) in;
layout(constant_id = 2) const uint ARITHMETIC = 0;
// The fixed-point kernel (taps 0..3; the kernel is symmetric).
layout(constant_id = 3) const uint K0 = 18;
layout(constant_id = 4) const uint K1 = 34;
layout(constant_id = 5) const uint K2 = 48;
layout(constant_id = 6) const uint K3 = 56;
// The float kernel (taps 0..3).
layout(constant_id = 7) const float F0 = 0.0701593;
layout(constant_id = 8) const float F1 = 0.131075;
layout(constant_id = 9) const float F2 = 0.190713;
layout(constant_id = 10) const float F3 = 0.216106;

layout(std430, binding = 0) readonly buffer Source { uint src[]; };
layout(std430, binding = 1) writeonly buffer Destination { uint dst[]; };
layout(push_constant) uniform Push {
  uint offset_words;  // the bordered level's first word
  uint stride_words;  // words per row
  uint width;         // the level image, without border
  uint height;
  uint border;        // pixels a side, >= 3
} push;

uint fixed_k(int i) {
  const int j = i < 3 ? i : 6 - i;
  return j == 0 ? K0 : (j == 1 ? K1 : (j == 2 ? K2 : K3));
}

float float_k(int i) {
  const int j = i < 3 ? i : 6 - i;
  return j == 0 ? F0 : (j == 1 ? F1 : (j == 2 ? F2 : F3));
}

// The row pass of the word's 4 pixels in source row y (clamped into the level: clamped values
// only feed border pixels), as uint or float bits.
uvec4 row_pass(uint w, int y, uint full_height) {
  const uint row = push.offset_words +
                   uint(clamp(y, 0, int(full_height) - 1)) * push.stride_words;
  const uint last = push.stride_words - 1u;
  const uint left = src[row + (w == 0u ? 0u : w - 1u)];
  const uint centre = src[row + w];
  const uint right = src[row + min(w + 1u, last)];
  // Bytes 4w - 4 .. 4w + 7 of the row: p[i] is pixel 4w - 4 + i.
  uint p[12];
  [[unroll]] for (int i = 0; i < 4; ++i) {
    p[i] = bitfieldExtract(left, 8 * i, 8);
    p[i + 4] = bitfieldExtract(centre, 8 * i, 8);
    p[i + 8] = bitfieldExtract(right, 8 * i, 8);
  }
  uvec4 h;
  [[unroll]] for (int b = 0; b < 4; ++b) {
    // Pixel 4w + b has taps 4w + b - 3 .. 4w + b + 3: p[b + 1 .. b + 7].
    if (ARITHMETIC == 0u) {
      uint s = 0u;
      [[unroll]] for (int t = 0; t < 7; ++t) {
        s += fixed_k(t) * p[b + 1 + t];
      }
      h[b] = s;
    } else {
      precise float s = float(p[b + 1]) * float_k(0);
      [[unroll]] for (int t = 1; t < 7; ++t) {
        s = fma_exact(float(p[b + 1 + t]), float_k(t), s);
      }
      h[b] = floatBitsToUint(s);
    }
  }
  return h;
}

void main() {
  const uint w = gl_GlobalInvocationID.x;
  const uint row0 = gl_WorkGroupID.y * STRIP_ROWS;
  const uint full_height = push.height + 2u * push.border;
  if (w >= push.stride_words || row0 >= full_height) {
    return;
  }
  const uint row_end = min(row0 + STRIP_ROWS, full_height);
  // Rows [blur_begin, blur_end) of the strip are interior and the word holds interior pixels:
  // they are blurred; the rest of the strip (the border) is copied.
  const bool interior_x = 4u * w + 3u >= push.border && 4u * w < push.border + push.width;
  const uint blur_begin = clamp(push.border, row0, row_end);
  const uint blur_end = interior_x ? clamp(push.border + push.height, blur_begin, row_end)
                                   : blur_begin;
  for (uint y = row0; y < blur_begin; ++y) {
    const uint at = push.offset_words + y * push.stride_words + w;
    dst[at] = src[at];
  }
  // ring[j] is the row pass of source row y - 3 + j for output row y.
  uvec4 ring[7];
  if (blur_begin < blur_end) {
    [[unroll]] for (int j = 0; j < 6; ++j) {
      ring[j + 1] = row_pass(w, int(blur_begin) - 3 + j, full_height);
    }
  }
  for (uint y = blur_begin; y < blur_end; ++y) {
    [[unroll]] for (int j = 0; j < 6; ++j) {
      ring[j] = ring[j + 1];
    }
    ring[6] = row_pass(w, int(y) + 3, full_height);
    const uint at = push.offset_words + y * push.stride_words + w;
    uint word = src[at];
    [[unroll]] for (uint b = 0u; b < 4u; ++b) {
      const uint x = 4u * w + b;
      uint value;
      if (ARITHMETIC == 0u) {
        uint s = 0u;
        [[unroll]] for (int j = 0; j < 7; ++j) {
          s += fixed_k(j) * ring[j][b];
        }
        value = (s + 32768u) >> 16;
      } else {
        precise float s = float_k(3) * uintBitsToFloat(ring[3][b]);
        [[unroll]] for (int j = 1; j <= 3; ++j) {
          precise float pair = uintBitsToFloat(ring[3 + j][b]) + uintBitsToFloat(ring[3 - j][b]);
          s = fma_exact(pair, float_k(3 + j), s);
        }
        value = uint(clamp(roundEven(s), 0.0, 255.0));
      }
      if (x >= push.border && x < push.border + push.width) {
        word = bitfieldInsert(word, value, int(8u * b), 8);
      }
    }
    dst[at] = word;
  }
  for (uint y = blur_end; y < row_end; ++y) {
    const uint at = push.offset_words + y * push.stride_words + w;
    dst[at] = src[at];
  }
}
