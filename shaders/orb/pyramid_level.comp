#version 450
#extension GL_EXT_control_flow_attributes : require
// One level of ORB's image pyramid, as OpenCV 4.6's ORB builds it: cv::resize INTER_LINEAR_EXACT
// of the previous level (or of the input image for the first level and the levels before it),
// then cv::copyMakeBorder BORDER_REFLECT_101 of `border` pixels a side.
//
// INTER_LINEAR_EXACT's fixed point: per output column a source column and a 1/256 weight w of
// the column after it (host tables, exact), so a row is h = (256 - w) s[o] + w s[o + 1] in 8.8;
// per output row the same, and the pixel is ((256 - w) h[o] + w h[o + 1] + 2^15) >> 16. Outputs
// OpenCV clamps to the first or last source column or row have w = 0 and that offset, which
// gives the same value. The copy of the input into the first level is the same with identity
// tables. The border needs no second pass: a border pixel is the resize of the interior pixel
// BORDER_REFLECT_101 maps it to.
//
// Images are bytes packed four to a uint (byte i in bits 8 (i % 4) of word i / 4); each
// invocation writes one word of the destination (four pixels of a row) in each of STRIP rows,
// its x taps read once and each source row's horizontal pass reused by the next output row.
layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const uint STRIP = 16;  // rows an invocation writes, down its column

layout(std430, binding = 0) readonly buffer Source { uint src[]; };
layout(std430, binding = 1) writeonly buffer Destination { uint dst[]; };
// dst_width x-taps then dst_height y-taps: offset | weight << 16.
layout(std430, binding = 2) readonly buffer Taps { uint taps[]; };

layout(push_constant) uniform Push {
  uint src_width;
  uint src_height;
  uint src_border;
  uint src_stride;  // bytes a row
  uint dst_width;
  uint dst_height;
  uint dst_border;
  uint dst_stride;  // bytes a row, a multiple of 4
  uint dst_rows;    // dst_height + 2 dst_border
} pc;

// cv::borderInterpolate for BORDER_REFLECT_101 (gfedcb|abcdefgh|gfedcba).
int reflect101(int p, int len) {
  if (len == 1) {
    return 0;
  }
  while (p < 0 || p >= len) {
    p = p < 0 ? -p : 2 * len - 2 - p;
  }
  return p;
}

uint src_byte(uint i) {
  return bitfieldExtract(src[min(i >> 2, uint(src.length()) - 1u)], int((i & 3u) * 8u), 8);
}

uint pick(uint w0, uint w1, uint w2, uint r) {
  const uint word = r < 4u ? w0 : (r < 8u ? w1 : w2);
  return bitfieldExtract(word, int((r & 3u) * 8u), 8);
}

// The horizontal pass of source row y at the word's 4 output columns (8.8 fixed point): source
// bytes o[k] and o[k] + 1 (the latter weighing 0 where OpenCV reads only o[k]; it is read anyway,
// clamped to the buffer, and multiplied by 0). The columns are read as the 3 words from the one
// holding the leftmost, which covers them unless the downscale is steep.
uvec4 hline(uvec4 o, uvec4 w, uint omin, uint omax, uint y) {
  const uint row = (y + pc.src_border) * pc.src_stride + pc.src_border;
  const uint first = row + omin;
  const uint rel = first & 3u;
  uvec4 h;
  if (omax + 1u - omin + rel < 12u) {
    const uint last = uint(src.length()) - 1u, word = first >> 2;
    const uint w0 = src[word], w1 = src[min(word + 1u, last)], w2 = src[min(word + 2u, last)];
    [[unroll]] for (int k = 0; k < 4; ++k) {
      const uint r = o[k] - omin + rel;
      h[k] = (256u - w[k]) * pick(w0, w1, w2, r) + w[k] * pick(w0, w1, w2, r + 1u);
    }
  } else {
    [[unroll]] for (int k = 0; k < 4; ++k) {
      h[k] = (256u - w[k]) * src_byte(row + o[k]) + w[k] * src_byte(row + o[k] + 1u);
    }
  }
  return h;
}

void main() {
  const uint word_x = gl_GlobalInvocationID.x;
  const uint row0 = gl_GlobalInvocationID.y * STRIP;
  if (word_x * 4u >= pc.dst_stride || row0 >= pc.dst_rows) {
    return;
  }
  // The word's x taps; bytes past the padded width (row padding) are 0.
  const uint padded_width = pc.dst_width + 2u * pc.dst_border;
  uvec4 o = uvec4(0u), w = uvec4(0u);
  uint omin = 0xFFFFFFFFu, omax = 0u, valid = 0u;
  [[unroll]] for (int k = 0; k < 4; ++k) {
    const uint bx = word_x * 4u + uint(k);
    if (bx < padded_width) {
      const int x = reflect101(int(bx) - int(pc.dst_border), int(pc.dst_width));
      const uint tap_x = taps[uint(x)];
      o[k] = tap_x & 0xFFFFu;
      w[k] = tap_x >> 16;
      valid |= 1u << k;
    }
  }
  [[unroll]] for (int k = 0; k < 4; ++k) {
    if ((valid & (1u << k)) == 0u) {
      o[k] = o[0];
      w[k] = 0u;
    }
    omin = min(omin, o[k]);
    omax = max(omax, o[k]);
  }
  // The last two source rows' horizontal passes, for the rows the next output row shares.
  uint cached_y0 = 0xFFFFFFFFu, cached_y1 = 0xFFFFFFFFu;
  uvec4 cached_h0 = uvec4(0u), cached_h1 = uvec4(0u);
  const uint rows = min(STRIP, pc.dst_rows - row0);
  for (uint i = 0u; i < rows; ++i) {
    const uint row = row0 + i;
    const int y = reflect101(int(row) - int(pc.dst_border), int(pc.dst_height));
    const uint tap_y = taps[pc.dst_width + uint(y)];
    const uint oy = tap_y & 0xFFFFu, wy = tap_y >> 16;
    // Row oy + 1 weighs 0 where OpenCV reads only oy; it is clamped into the source.
    const uint oy1 = min(oy + 1u, pc.src_height - 1u);
    uvec4 h0, h1;
    if (oy == cached_y1) {
      h0 = cached_h1;
    } else if (oy == cached_y0) {
      h0 = cached_h0;
    } else {
      h0 = hline(o, w, omin, omax, oy);
    }
    if (oy1 == oy) {
      h1 = h0;
    } else if (oy1 == cached_y1) {
      h1 = cached_h1;
    } else {
      h1 = hline(o, w, omin, omax, oy1);
    }
    cached_y0 = oy;
    cached_h0 = h0;
    cached_y1 = oy1;
    cached_h1 = h1;
    uint word = 0u;
    [[unroll]] for (int k = 0; k < 4; ++k) {
      const uint value = ((256u - wy) * h0[k] + wy * h1[k] + 32768u) >> 16;
      word |= (valid & (1u << k)) != 0u ? min(value, 255u) << (8u * uint(k)) : 0u;
    }
    dst[row * (pc.dst_stride >> 2) + word_x] = word;
  }
}
