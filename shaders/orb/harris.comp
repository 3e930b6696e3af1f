#version 450
// ORB's HarrisResponses on the candidates retainBest kept from FAST (fast key >= the level's FAST
// threshold): over the 7x7 block centred on the keypoint, Ix and Iy are OpenCV's integer
// Sobel-like sums of the 3x3 neighbourhood ((right - left) * 2 + the diagonals' differences),
// a = sum Ix^2, b = sum Iy^2, c = sum Ix Iy exactly in integers, and the response is
//   ((float) a * b - (float) c * c - k ((float) a + b)^2) * scale^4, scale = 1 / (4 * 7 * 255)
// in float, in OpenCV's order, without contraction to fused multiply-adds (`precise`), so it is
// OpenCV's float bit for bit. Written as an order-preserving key into word 2 (0 for candidates
// that were cut). The 9x9 window is read into registers first, three words a row.
layout(local_size_x = 64) in;
layout(constant_id = 0) const float HARRIS_K = 0.04;
layout(constant_id = 1) const float SCALE_SQ_SQ = 1.0;  // scale^4 as OpenCV rounds it

layout(std430, binding = 0) readonly buffer Level { uint level[]; };
layout(std430, binding = 1) buffer Candidates { uvec4 candidates[]; };
layout(std430, binding = 2) readonly buffer Stats { uint stats[]; };

layout(push_constant) uniform Push {
  uint border;
  uint stride;
  uint capacity;
  uint stats_base;  // [0] candidate count, [1] FAST threshold
} pc;

uint orderable_key(float value) {
  uint bits = floatBitsToUint(value == 0.0 ? 0.0 : value);
  return (bits & 0x80000000u) != 0u ? ~bits : (bits | 0x80000000u);
}

void main() {
  uint count = min(stats[pc.stats_base], pc.capacity);
  uint cut = stats[pc.stats_base + 1u];
  uint step = gl_NumWorkGroups.x * 64u;
  for (uint i = gl_GlobalInvocationID.x; i < count; i += step) {
    uvec4 c = candidates[i];
    if (c.y < cut) {
      candidates[i].z = 0u;
      continue;
    }
    uint x = c.x & 0xFFFFu, y = c.x >> 16;
    // The 9x9 window: rows y-4 .. y+4, columns x-4 .. x+4 (bordered coordinates below), read
    // as three words a row (the stride is a multiple of 4, so every row has the same alignment).
    uint base = (y + pc.border - 4u) * pc.stride + x + pc.border - 4u;
    uint shift = (base & 3u) * 8u;
    uint row_word = base >> 2;
    uint stride_words = pc.stride >> 2;
    int w[9][9];
    for (uint r = 0u; r < 9u; ++r) {
      uint w0 = level[row_word], w1 = level[row_word + 1u], w2 = level[row_word + 2u];
      row_word += stride_words;
      // Bytes 0..3, 4..7 and 8 of the window row.
      uint lo = shift == 0u ? w0 : (w0 >> shift) | (w1 << (32u - shift));
      uint mid = shift == 0u ? w1 : (w1 >> shift) | (w2 << (32u - shift));
      uint hi = w2 >> shift;
      for (uint q = 0u; q < 4u; ++q) {
        w[r][q] = int(bitfieldExtract(lo, int(8u * q), 8));
        w[r][q + 4u] = int(bitfieldExtract(mid, int(8u * q), 8));
      }
      w[r][8] = int(hi & 0xFFu);
    }
    int a = 0, b = 0, cc = 0;
    for (uint r = 1u; r < 8u; ++r) {
      for (uint q = 1u; q < 8u; ++q) {
        int ix = (w[r][q + 1u] - w[r][q - 1u]) * 2 + (w[r - 1u][q + 1u] - w[r - 1u][q - 1u]) +
                 (w[r + 1u][q + 1u] - w[r + 1u][q - 1u]);
        int iy = (w[r + 1u][q] - w[r - 1u][q]) * 2 + (w[r + 1u][q - 1u] - w[r - 1u][q - 1u]) +
                 (w[r + 1u][q + 1u] - w[r - 1u][q + 1u]);
        a += ix * ix;
        b += iy * iy;
        cc += ix * iy;
      }
    }
    precise float fa = float(a);
    precise float fb = float(b);
    precise float fc = float(cc);
    precise float s = fa + fb;
    precise float det = fa * fb - fc * fc;
    precise float trace_term = HARRIS_K * s * s;
    precise float response = (det - trace_term) * SCALE_SQ_SQ;
    candidates[i].z = orderable_key(response);
  }
}
