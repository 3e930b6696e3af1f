#version 450
#extension GL_EXT_control_flow_attributes : require
// ORB's ICAngles on the keypoints the last retainBest kept (key in word FIELD at or above the
// level's threshold): the intensity centroid over the circular patch of radius HALF_PATCH
// (rows v = -HALF_PATCH .. HALF_PATCH, columns -umax[|v|] .. umax[|v|]), m_10 = sum u I and
// m_01 = sum v I in integers, and angle = cv::fastAtan2(m_01, m_10) in degrees: OpenCV's
// polynomial, its constants (rounded as OpenCV rounds them, from the host) and its order of
// operations, without fused multiply-adds. The angle is taken on the level image before any
// blur. Each kept keypoint is appended to the level's output list (Host tier):
// (x | y << 16, response bits, angle bits, level), counted in the level's stats word 3.
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint FIELD = 2;  // 2: Harris score, 1: FAST score
layout(constant_id = 1) const int HALF_PATCH = 15;
layout(constant_id = 2) const float P1 = 57.2836;
layout(constant_id = 3) const float P3 = -18.6674;
layout(constant_id = 4) const float P5 = 8.91400;
layout(constant_id = 5) const float P7 = -2.53972;

layout(std430, binding = 0) readonly buffer Level { uint level[]; };
layout(std430, binding = 1) readonly buffer Candidates { uvec4 candidates[]; };
layout(std430, binding = 2) buffer Stats { uint stats[]; };
layout(std430, binding = 3) readonly buffer RowEnds { int umax[]; };
layout(std430, binding = 4) writeonly buffer Keypoints { uvec4 keypoints[]; };

layout(push_constant) uniform Push {
  uint border;
  uint stride;
  uint capacity;
  uint stats_base;  // [0] candidate count, [FIELD] threshold, [3] output count
  uint level_index;
} pc;

// Words covering the 2 HALF_PATCH + 1 columns of a patch row at any alignment.
const int WORDS = (2 * HALF_PATCH + 1 + 3 + 3) / 4;

float from_orderable_key(uint key) {
  return uintBitsToFloat((key & 0x80000000u) != 0u ? (key & 0x7FFFFFFFu) : ~key);
}

// cv::fastAtan2 (mathfuncs_core: atan_f32), degrees in [0, 360).
float fast_atan2(float y, float x) {
  const float DBL_EPSILON_F = uintBitsToFloat(0x25800000u);  // (float) DBL_EPSILON = 2^-52
  precise float ax = abs(x), ay = abs(y);
  precise float a, c, c2;
  if (ax >= ay) {
    c = ay / (ax + DBL_EPSILON_F);
    c2 = c * c;
    a = (((P7 * c2 + P5) * c2 + P3) * c2 + P1) * c;
  } else {
    c = ax / (ay + DBL_EPSILON_F);
    c2 = c * c;
    a = 90.0 - (((P7 * c2 + P5) * c2 + P3) * c2 + P1) * c;
  }
  if (x < 0.0) {
    a = 180.0 - a;
  }
  if (y < 0.0) {
    a = 360.0 - a;
  }
  return a;
}

void main() {
  uint count = min(stats[pc.stats_base], pc.capacity);
  uint cut = stats[pc.stats_base + FIELD];
  uint step = gl_NumWorkGroups.x * 64u;
  for (uint i = gl_GlobalInvocationID.x; i < count; i += step) {
    uvec4 c = candidates[i];
    uint key = FIELD == 2u ? c.z : c.y;
    if (key == 0u || key < cut) {
      continue;
    }
    int x = int(c.x & 0xFFFFu), y = int(c.x >> 16);
    int stride = int(pc.stride);
    int centre = (y + int(pc.border)) * stride + x + int(pc.border);
    // Each patch row is read as WORDS words from the word holding column -HALF_PATCH (rows share
    // the alignment: the stride is a multiple of 4); columns outside -d .. d are masked off.
    int first = centre - HALF_PATCH;
    int word0 = first >> 2;
    int u0 = 4 * word0 - first - HALF_PATCH;  // column u of byte 0 of word0
    int m01 = 0, m10 = 0;
    for (int k = 0; k < WORDS; ++k) {
      uint centre_word = level[word0 + k];
      [[unroll]] for (int j = 0; j < 4; ++j) {
        int u = u0 + 4 * k + j;
        int value = int(bitfieldExtract(centre_word, 8 * j, 8));
        m10 += abs(u) <= HALF_PATCH ? u * value : 0;
      }
    }
    for (int v = 1; v <= HALF_PATCH; ++v) {
      int v_sum = 0;
      int d = umax[v];
      int plus_word = word0 + v * (stride >> 2), minus_word = word0 - v * (stride >> 2);
      for (int k = 0; k < WORDS; ++k) {
        uint pw = level[plus_word + k], mw = level[minus_word + k];
        [[unroll]] for (int j = 0; j < 4; ++j) {
          int u = u0 + 4 * k + j;
          bool in_patch = abs(u) <= d;
          int plus = in_patch ? int(bitfieldExtract(pw, 8 * j, 8)) : 0;
          int minus = in_patch ? int(bitfieldExtract(mw, 8 * j, 8)) : 0;
          v_sum += plus - minus;
          m10 += u * (plus + minus);
        }
      }
      m01 += v * v_sum;
    }
    float angle = fast_atan2(float(m01), float(m10));
    float response = FIELD == 2u ? from_orderable_key(c.z) : float(c.y - 1u);
    uint out_index = atomicAdd(stats[pc.stats_base + 3u], 1u);
    if (out_index < pc.capacity) {
      keypoints[out_index] =
          uvec4(c.x, floatBitsToUint(response), floatBitsToUint(angle), pc.level_index);
    }
  }
}
