#version 450
#extension GL_EXT_control_flow_attributes : require
// FAST-9 on one pyramid level with OpenCV's non-maximum suppression and ORB's border filter,
// as cv::FAST(img, kps, threshold, true, TYPE_9_16) then KeyPointsFilter::runByImageBorder:
//
//  - a pixel is a corner when 9 contiguous pixels of the 16-pixel Bresenham circle of radius 3
//    are all brighter than centre + threshold or all darker than centre - threshold; pixels
//    within 3 of the level's edge are never tested (score 0 there);
//  - its score is cornerScore<16>: the largest t for which it is still a corner, minus one,
//    i.e. max over the 16 arcs of 9 of min over the arc of |centre - pixel| (one side), less 1;
//  - it is kept when its score is strictly greater than each of its 8 neighbours' (0 where the
//    neighbour is no corner), and when edge <= x < width - edge and edge <= y < height - edge.
//
// The seed's FPGA detector streams the image through line buffers and a 7x7 window. Here each
// invocation streams WPI words (4 WPI pixels) of the bordered level down a strip of STRIP rows,
// with the line buffer in registers: per row it reads its words and one either side (its pixels,
// the 1-pixel ring either side for suppression and the circle's 3 beyond), keeps the last 7 rows,
// scores its pixels and the ring (NPIX), and suppresses with the score rows before and after
// (WPI 1 measured no slower than 2 on lavapipe: more invocations, 1.5x the ring's scoring).
// No shared memory and no barriers: on a CPU device (lavapipe) a workgroup is one thread, and
// buffer reads are cached. Only pixels that can be kept (edge <= x, y < size - edge) and their
// ring are scored. Kept corners are appended to the level's candidate list
// (x | y << 16, score + 1, 0, 0) with an atomic counter.
layout(local_size_x = 64) in;  // the host's kFastLocal
layout(constant_id = 0) const int THRESHOLD = 20;
layout(constant_id = 1) const int EDGE = 31;
const int STRIP = 32;  // rows an invocation; the host's kFastStrip
const int WPI = 1;     // words an invocation; the host's kFastWords
const int WIN = WPI + 2;        // words of a window row
const int NPIX = 4 * WPI + 2;   // pixels scored a row: the invocation's and one either side

layout(std430, binding = 0) readonly buffer Level { uint level[]; };
layout(std430, binding = 1) writeonly buffer Candidates { uvec4 candidates[]; };
layout(std430, binding = 2) buffer Stats { uint stats[]; };

layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint border;
  uint stride;      // bytes a row
  uint capacity;    // candidates
  uint stats_base;  // this level's first word in stats: [0] is the candidate count
} pc;

const ivec2 CIRCLE[16] = ivec2[16](ivec2(0, 3), ivec2(1, 3), ivec2(2, 2), ivec2(3, 1),
                                   ivec2(3, 0), ivec2(3, -1), ivec2(2, -2), ivec2(1, -3),
                                   ivec2(0, -3), ivec2(-1, -3), ivec2(-2, -2), ivec2(-3, -1),
                                   ivec2(-3, 0), ivec2(-3, 1), ivec2(-2, 2), ivec2(-1, 3));

// True when the 16-bit cyclic mask has 9 contiguous set bits.
bool has_arc9(uint mask) {
  uint m = mask | (mask << 16);
  m &= m >> 1;  // runs of 2
  m &= m >> 2;  // runs of 4
  m &= m >> 4;  // runs of 8
  m &= m >> 1;  // runs of 9
  return (m & 0xFFFFu) != 0u;
}

// The largest smallest-value over the 16 cyclic arcs of 9 in e[0..15] (e[k + 16] = e[k]).
int best_arc9(int e[25]) {
  int m2[24], m4[22], m8[18];
  [[unroll]] for (int i = 0; i < 24; ++i) {
    m2[i] = min(e[i], e[i + 1]);
  }
  [[unroll]] for (int i = 0; i < 22; ++i) {
    m4[i] = min(m2[i], m2[i + 2]);
  }
  [[unroll]] for (int i = 0; i < 18; ++i) {
    m8[i] = min(m4[i], m4[i + 4]);
  }
  int best = -1000;
  [[unroll]] for (int i = 0; i < 16; ++i) {
    best = max(best, min(m8[i], e[i + 8]));
  }
  return best;
}

// win[r][c]: the pixels (bytes 4w - 4 .. 4w + 4 WPI + 3) of bordered rows y - 3 .. y + 3.
int win_pixel(uint win[7][WIN], int r, int c) {
  return int(bitfieldExtract(win[r][c >> 2], 8 * (c & 3), 8));
}

// The FAST score of pixel j (0..NPIX-1: bytes 4w - 1 .. 4w + 4 WPI) of the window's centre row, 0 if no
// corner or within 3 of the level's edge (inside false). The corner test is two 16-bit masks
// (darker than v - t, brighter than v + t) searched for 9 contiguous bits; only corners pay for
// the score.
int fast_score(uint win[7][WIN], int j, bool inside) {
  const int v = win_pixel(win, 3, 3 + j);
  int d[16];
  uint dark = 0u, bright = 0u;
  [[unroll]] for (int k = 0; k < 16; ++k) {
    d[k] = v - win_pixel(win, 3 + CIRCLE[k].y, 3 + j + CIRCLE[k].x);
    dark |= d[k] > THRESHOLD ? (1u << k) : 0u;
    bright |= -d[k] > THRESHOLD ? (1u << k) : 0u;
  }
  if (!inside || (!has_arc9(dark) && !has_arc9(bright))) {
    return 0;
  }
  // cornerScore<16>: max(threshold, best arc on either side) - 1; a corner's best exceeds t.
  int e[25], f[25];
  [[unroll]] for (int k = 0; k < 25; ++k) {
    e[k] = d[k & 15];
    f[k] = -d[k & 15];
  }
  int best = max(best_arc9(e), best_arc9(f));
  return max(best, THRESHOLD) - 1;
}

void main() {
  const int w = int(gl_GlobalInvocationID.x) * WPI;
  const int b = int(pc.border);
  const int width = int(pc.width), height = int(pc.height);
  const int stride_words = int(pc.stride >> 2);
  const int x0 = 4 * w - b;  // interior x of the word's first pixel
  const int y_begin = max(int(gl_WorkGroupID.y) * STRIP, EDGE);
  const int y_end = min(int(gl_WorkGroupID.y) * STRIP + STRIP, height - EDGE);
  if (w >= stride_words || x0 + 4 * WPI - 1 < EDGE || x0 >= width - EDGE || y_begin >= y_end) {
    return;
  }
  const int last_row = height + 2 * b - 1;
  int words[WIN];
  [[unroll]] for (int c = 0; c < WIN; ++c) {
    words[c] = clamp(w - 1 + c, 0, stride_words - 1);
  }
  // Which of the NPIX pixels are tested at all (x within 3 of the edge never is).
  bool column_inside[NPIX];
  [[unroll]] for (int j = 0; j < NPIX; ++j) {
    const int x = x0 - 1 + j;
    column_inside[j] = x >= 3 && x <= width - 4;
  }

  // win holds bordered rows y_row - 3 .. y_row + 3 of the score row y_row being computed.
  uint win[7][WIN];
  [[unroll]] for (int r = 0; r < 6; ++r) {
    // Interior rows y_begin - 4 .. y_begin + 1 into win[1..6].
    const int row = clamp(y_begin - 4 + r + b, 0, last_row) * stride_words;
    [[unroll]] for (int c = 0; c < WIN; ++c) {
      win[r + 1][c] = level[row + words[c]];
    }
  }
  int prev[NPIX], cur[NPIX], next[NPIX];
  [[unroll]] for (int j = 0; j < NPIX; ++j) {
    cur[j] = 0;
  }
  // Score rows y_begin - 1 and y_begin.
  [[unroll]] for (int s = 0; s < 2; ++s) {
    const int y = y_begin - 1 + s;
    [[unroll]] for (int r = 0; r < 6; ++r) {
      win[r] = win[r + 1];
    }
    const int row = clamp(y + 3 + b, 0, last_row) * stride_words;
    [[unroll]] for (int c = 0; c < WIN; ++c) {
      win[6][c] = level[row + words[c]];
    }
    const bool row_inside = y >= 3 && y <= height - 4;
    [[unroll]] for (int j = 0; j < NPIX; ++j) {
      prev[j] = cur[j];
      cur[j] = fast_score(win, j, row_inside && column_inside[j]);
    }
  }
  for (int y = y_begin; y < y_end; ++y) {
    // Score row y + 1.
    [[unroll]] for (int r = 0; r < 6; ++r) {
      win[r] = win[r + 1];
    }
    const int row = clamp(y + 4 + b, 0, last_row) * stride_words;
    [[unroll]] for (int c = 0; c < WIN; ++c) {
      win[6][c] = level[row + words[c]];
    }
    const bool row_inside = y + 1 >= 3 && y + 1 <= height - 4;
    [[unroll]] for (int j = 0; j < NPIX; ++j) {
      next[j] = fast_score(win, j, row_inside && column_inside[j]);
    }
    // Suppression of row y's 4 WPI pixels (j = 1..4 WPI).
    [[unroll]] for (int j = 1; j <= 4 * WPI; ++j) {
      const int x = x0 - 1 + j;
      const int s = cur[j];
      // A corner of score 0 (threshold 0) never beats its neighbours' scores of 0 or more.
      const bool keep = s > 0 && x >= EDGE && x < width - EDGE && s > cur[j - 1] &&
                        s > cur[j + 1] && s > prev[j - 1] && s > prev[j] && s > prev[j + 1] &&
                        s > next[j - 1] && s > next[j] && s > next[j + 1];
      if (keep) {
        const uint index = atomicAdd(stats[pc.stats_base], 1u);
        if (index < pc.capacity) {
          candidates[index] = uvec4(uint(x) | (uint(y) << 16), uint(s) + 1u, 0u, 0u);
        }
      }
    }
    [[unroll]] for (int j = 0; j < NPIX; ++j) {
      prev[j] = cur[j];
      cur[j] = next[j];
    }
  }
}
