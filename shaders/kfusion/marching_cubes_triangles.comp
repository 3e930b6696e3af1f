#version 450
// marching_cubes_triangles: the faces of marching cubes (src/pipelines/kfusion/marching_cubes.hpp),
// one invocation per triangle. Its slot holds (cell index, case | triangle << 8)
// (marching_cubes_compact); the invocation overwrites it with the triangle's vertex indices. The
// vertex on a cell edge belongs to the voxel owning that grid edge: its column's first vertex
// (marching_cubes_scan), plus the voxel's first vertex within the column and the edges of its mask
// before this one (marching_cubes_classify's code). The table winds towards the inside corners,
// so each triangle is written reversed: counter-clockwise seen from outside.

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint RESOLUTION = 256;

layout(std430, binding = 0) readonly buffer TableBuffer { uint tables[]; };
layout(std430, binding = 1) readonly buffer ColumnOffsetBuffer { uvec2 column_offsets[]; };
layout(std430, binding = 2) readonly buffer CodeBuffer { uint codes[]; };
layout(std430, binding = 3) readonly buffer TotalsBuffer { uvec4 totals; };  // y: triangles
layout(std430, binding = 4) buffer TriangleBuffer { uint triangle_words[]; };  // 3 a face

const uint EDGE_INFO = 512u;  // marching_cubes.cpp's packed_tables()

// The vertex index of cell edge e of the cell whose first voxel is `cell` (an index).
uint edge_vertex(uint cell, uint e) {
  uint info = tables[EDGE_INFO + e];
  uint owner = cell + (info & 1u) + ((info >> 1u) & 1u) * RESOLUTION +
               ((info >> 2u) & 1u) * RESOLUTION * RESOLUTION;
  uint axis = info >> 3u;
  uint code = codes[owner];
  uint column = owner % (RESOLUTION * RESOLUTION);
  return column_offsets[column].x + ((code >> 11u) & 0xFFFu) +
         uint(bitCount(code & ((1u << axis) - 1u)));
}

void main() {
  uint id = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u;
  if (id >= totals.y) {
    return;
  }
  uint o = 3u * id;
  uint cell = triangle_words[o];
  uint info = triangle_words[o + 1u];
  uint cube = info & 0xFFu;
  uint t = info >> 8u;
  uint first = tables[2u * cube];
  uint second = tables[2u * cube + 1u];
  uint v[3];
  for (uint j = 0u; j < 3u; ++j) {
    uint n = 3u * t + j;
    uint e = ((n < 8u ? first : second) >> (4u * (n & 7u))) & 15u;
    v[j] = edge_vertex(cell, e);
  }
  triangle_words[o] = v[0];
  triangle_words[o + 1u] = v[2];
  triangle_words[o + 2u] = v[1];
}
