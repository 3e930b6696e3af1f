#version 450
// marching_cubes_compact: lists the work of marching cubes densely, so the kernels that do it
// (marching_cubes_vertices, marching_cubes_triangles) run one invocation per vertex and per
// triangle instead of masking off the voxels that have none. Each invocation walks its column
// along z from the column's offsets (marching_cubes_scan) and reads each voxel's code
// (marching_cubes_classify), only over the z range where the column's codes are not zero:
//   for each edge in the mask, vertex slot word 0 = voxel index << 2 | axis
//   for each triangle of the cell's case, triangle slot words 0, 1 = cell index, case | triangle << 8
// The slots are the output buffers themselves; the next kernels overwrite them in place.

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint RESOLUTION = 256;

layout(std430, binding = 0) readonly buffer TableBuffer { uint tables[]; };
layout(std430, binding = 1) readonly buffer ColumnOffsetBuffer { uvec2 column_offsets[]; };
layout(std430, binding = 2) readonly buffer CodeBuffer { uint codes[]; };
layout(std430, binding = 3) writeonly buffer VertexBuffer { uint vertex_words[]; };  // 6 a vertex
layout(std430, binding = 4) writeonly buffer TriangleBuffer { uint triangle_words[]; };  // 3 a face
// Per column: vertices, triangles, first z, last z + 1 (marching_cubes_classify).
layout(std430, binding = 5) readonly buffer ColumnCountBuffer { uvec4 column_counts[]; };

void main() {
  uint x = gl_GlobalInvocationID.x;
  uint y = gl_GlobalInvocationID.y;
  if (x >= RESOLUTION || y >= RESOLUTION) {
    return;
  }
  uvec2 next = column_offsets[x + y * RESOLUTION];
  uvec2 range = column_counts[x + y * RESOLUTION].zw;
  uint index = x + (y + range.x * RESOLUTION) * RESOLUTION;
  for (uint z = range.x; z < range.y; ++z, index += RESOLUTION * RESOLUTION) {
    uint code = codes[index];
    for (uint axis = 0u; axis < 3u; ++axis) {
      if ((code & (1u << axis)) != 0u) {
        vertex_words[6u * next.x] = (index << 2u) | axis;
        ++next.x;
      }
    }
    uint cube = (code >> 3u) & 0xFFu;
    uint count = tables[2u * cube + 1u] >> 28u;
    for (uint t = 0u; t < count; ++t) {
      triangle_words[3u * next.y] = index;
      triangle_words[3u * next.y + 1u] = cube | (t << 8u);
      ++next.y;
    }
  }
}
