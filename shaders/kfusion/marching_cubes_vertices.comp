#version 450
// marching_cubes_vertices: the vertices of marching cubes (src/pipelines/kfusion/marching_cubes.hpp),
// one invocation per vertex. Its slot holds the edge (voxel index << 2 | axis,
// marching_cubes_compact); the invocation overwrites the slot with x y z nx ny nz.
//
// On the edge from voxel p0 (tsdf units a) to p1 = p0 + e (units b), one inside and one not:
//   position = (p0 + 0.5 + t e) * voxel size, t = a / (a - b)
//   normal   = normalize(|b| g(p0) + |a| g(p1)), the gradient interpolated with t, scaled by
//              |a - b|; g are central differences of the int16 units (one-sided where a neighbour
//              is outside or unseen), so the sum is an exact integer below 2^32, formed without
//              overflow in 32-bit ints and rounded once to float. Where it is exactly zero, the
//              edge's direction from its inside voxel to its outside one.

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint RESOLUTION = 256;
layout(constant_id = 1) const float SIZE_M = 4.8;

layout(std430, binding = 0) readonly buffer VolumeBuffer { uint voxels[]; };
layout(std430, binding = 1) readonly buffer TotalsBuffer { uvec4 totals; };  // x: vertices
layout(std430, binding = 2) buffer VertexBuffer { uint vertex_words[]; };    // 6 a vertex

int units(uint voxel) { return int(voxel << 16u) >> 16; }

// The units of neighbour q of a voxel whose own units are `centre`: the voxel's value where q is
// outside the volume or unseen.
int neighbour_units(ivec3 q, int centre) {
  const int last = int(RESOLUTION) - 1;
  bool in_volume = all(greaterThanEqual(q, ivec3(0))) && all(lessThanEqual(q, ivec3(last)));
  ivec3 c = clamp(q, ivec3(0), ivec3(last));
  uint v = voxels[uint(c.x) + (uint(c.y) + uint(c.z) * RESOLUTION) * RESOLUTION];
  return in_volume && (v >> 16u) != 0u ? units(v) : centre;
}

ivec3 gradient(ivec3 p, int centre) {
  return ivec3(
      neighbour_units(p + ivec3(1, 0, 0), centre) - neighbour_units(p - ivec3(1, 0, 0), centre),
      neighbour_units(p + ivec3(0, 1, 0), centre) - neighbour_units(p - ivec3(0, 1, 0), centre),
      neighbour_units(p + ivec3(0, 0, 1), centre) - neighbour_units(p - ivec3(0, 0, 1), centre));
}

// w0 * g0 + w1 * g1 for w <= 32768 and |g| <= 65535: each product fits an int32 and the sum is
// split as 2 * hi + lo so it never overflows; exact until the final rounding to float.
float weighted_sum(int w0, int g0, int w1, int g1) {
  int p = w0 * g0;
  int q = w1 * g1;
  int hi = (p >> 1) + (q >> 1);
  int lo = (p & 1) + (q & 1);
  return float(hi) * 2.0 + float(lo);
}

void main() {
  uint id = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u;
  if (id >= totals.x) {
    return;
  }
  uint edge = vertex_words[6u * id];
  uint index = edge >> 2u;
  uint axis = edge & 3u;
  ivec3 p0 = ivec3(index % RESOLUTION, (index / RESOLUTION) % RESOLUTION,
                   index / (RESOLUTION * RESOLUTION));
  ivec3 e = ivec3(axis == 0u ? 1 : 0, axis == 1u ? 1 : 0, axis == 2u ? 1 : 0);
  ivec3 p1 = p0 + e;
  int a = units(voxels[index]);
  int b = units(voxels[uint(p1.x) + (uint(p1.y) + uint(p1.z) * RESOLUTION) * RESOLUTION]);
  ivec3 g0 = gradient(p0, a);
  ivec3 g1 = gradient(p1, b);
  const float voxel_m = SIZE_M / float(RESOLUTION);
  float t = float(a) / float(a - b);
  vec3 position = (vec3(p0) + 0.5 + t * vec3(e)) * voxel_m;
  int w0 = abs(b), w1 = abs(a);
  vec3 n = vec3(weighted_sum(w0, g0.x, w1, g1.x), weighted_sum(w0, g0.y, w1, g1.y),
                weighted_sum(w0, g0.z, w1, g1.z));
  n = n == vec3(0.0) ? vec3(e) * (a < 0 ? 1.0 : -1.0) : normalize(n);
  uint o = 6u * id;
  vertex_words[o] = floatBitsToUint(position.x);
  vertex_words[o + 1u] = floatBitsToUint(position.y);
  vertex_words[o + 2u] = floatBitsToUint(position.z);
  vertex_words[o + 3u] = floatBitsToUint(n.x);
  vertex_words[o + 4u] = floatBitsToUint(n.y);
  vertex_words[o + 5u] = floatBitsToUint(n.z);
}
