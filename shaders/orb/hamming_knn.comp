#version 450
// Brute-force Hamming k-NN (k = 2) of 256-bit descriptors, as cv::BFMatcher(NORM_HAMMING)
// knnMatch: for each query, the two train descriptors nearest in Hamming distance, scanned in
// train order with strict comparisons, so of equal distances the lower train index comes first.
// Each workgroup stages TILE train descriptors in shared memory (the Bram tier), then each
// invocation compares its query against the tile.
// Output: two cv::DMatch-compatible records per query slot (queryIdx, trainIdx, imgIdx 0,
// distance as float); trainIdx -1 where there is no such neighbour.
// REVERSE swaps the roles of the two sets (and of the two counts): train descriptors as queries.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint REVERSE = 0;
const uint TILE = 64u;  // == local_size_x (checked by the host)

struct Match {
  int query;
  int train;
  int image;
  float distance;
};

layout(std430, binding = 0) readonly buffer Queries { uvec4 queries[]; };  // 2 per descriptor
layout(std430, binding = 1) readonly buffer Train { uvec4 train[]; };
layout(std430, binding = 2) readonly buffer Params {
  uint query_count;
  uint train_count;
  float ratio;
  uint cross_check;
} params;
layout(std430, binding = 3) writeonly buffer Matches { Match matches[]; };

shared uvec4 tile[TILE * 2u];

void main() {
  const uint q = gl_GlobalInvocationID.x;
  const uint nq = REVERSE == 0u ? params.query_count : params.train_count;
  const uint nt = REVERSE == 0u ? params.train_count : params.query_count;
  if (gl_WorkGroupID.x * TILE >= nq) {
    return;  // the whole workgroup is past the count: uniform, so no barrier is skipped by some
  }
  const bool in_range = q < nq;
  uvec4 d0 = uvec4(0u), d1 = uvec4(0u);
  if (in_range) {
    d0 = queries[2u * q];
    d1 = queries[2u * q + 1u];
  }
  uint best = 0xffffffffu, second = 0xffffffffu;
  int best_index = -1, second_index = -1;
  for (uint base = 0u; base < nt; base += TILE) {
    const uint j = base + gl_LocalInvocationIndex;
    if (j < nt) {
      tile[2u * gl_LocalInvocationIndex] = train[2u * j];
      tile[2u * gl_LocalInvocationIndex + 1u] = train[2u * j + 1u];
    }
    barrier();
    const uint n = min(TILE, nt - base);
    if (in_range) {
      for (uint i = 0u; i < n; ++i) {
        const uvec4 x0 = d0 ^ tile[2u * i];
        const uvec4 x1 = d1 ^ tile[2u * i + 1u];
        const ivec4 c = bitCount(x0) + bitCount(x1);
        const uint d = uint(c.x + c.y + c.z + c.w);
        if (d < best) {
          second = best;
          second_index = best_index;
          best = d;
          best_index = int(base + i);
        } else if (d < second) {
          second = d;
          second_index = int(base + i);
        }
      }
    }
    barrier();
  }
  if (in_range) {
    matches[2u * q] = Match(int(q), best_index, 0, best_index < 0 ? 0.0 : float(best));
    matches[2u * q + 1u] = Match(int(q), second_index, 0, second_index < 0 ? 0.0 : float(second));
  }
}
