#version 450
// KeyPointsFilter::retainBest's cut for one level: the k-th largest key among the level's
// candidates, written as the level's threshold; the candidates kept are those whose key is at or
// above it, which is the set retainBest keeps (the best k and every one tied with the k-th).
// Fewer than k+1 valid keys keep them all (threshold 1); k = 0 keeps none (threshold ~0).
//
// Keys are word FIELD of each candidate (1: FAST score + 1, 2: Harris response as an
// order-preserving uint); 0 marks a candidate that is not in the running. One workgroup finds
// the k-th largest by radix selection, 8 bits a pass from the top, with the pass's 256-bin
// histogram in shared memory (the Bram tier): four reads of the list, no sort.
layout(local_size_x = 256) in;
layout(constant_id = 0) const uint FIELD = 1;

layout(std430, binding = 0) readonly buffer Candidates { uvec4 candidates[]; };
layout(std430, binding = 1) buffer Stats { uint stats[]; };

layout(push_constant) uniform Push {
  uint capacity;
  uint stats_base;  // [0] the candidate count; the threshold goes to [FIELD]
  uint k;
} pc;

shared uint histogram[256];
shared uint valid_count;
shared uint prefix;
shared uint remaining;

void main() {
  uint lid = gl_LocalInvocationIndex;
  uint count = min(stats[pc.stats_base], pc.capacity);
  if (lid == 0u) {
    valid_count = 0u;
    prefix = 0u;
    remaining = pc.k;
  }
  barrier();
  uint mine = 0u;
  for (uint i = lid; i < count; i += 256u) {
    mine += candidates[i][FIELD] != 0u ? 1u : 0u;
  }
  atomicAdd(valid_count, mine);
  barrier();
  if (valid_count <= pc.k || pc.k == 0u) {
    if (lid == 0u) {
      stats[pc.stats_base + FIELD] = pc.k == 0u ? 0xFFFFFFFFu : 1u;
    }
    return;
  }
  uint mask = 0u;
  for (int shift = 24; shift >= 0; shift -= 8) {
    histogram[lid] = 0u;
    barrier();
    uint want = prefix;
    for (uint i = lid; i < count; i += 256u) {
      uint key = candidates[i][FIELD];
      if (key != 0u && (key & mask) == want) {
        atomicAdd(histogram[(key >> uint(shift)) & 0xFFu], 1u);
      }
    }
    barrier();
    if (lid == 0u) {
      uint above = 0u;
      uint need = remaining;
      for (int b = 255; b >= 0; --b) {
        uint h = histogram[b];
        if (above + h >= need) {
          prefix = want | (uint(b) << uint(shift));
          remaining = need - above;
          break;
        }
        above += h;
      }
    }
    mask |= 0xFFu << uint(shift);
    barrier();
  }
  if (lid == 0u) {
    stats[pc.stats_base + FIELD] = prefix;
  }
}
