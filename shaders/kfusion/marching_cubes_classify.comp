#version 450
// marching_cubes_classify: the first pass of marching cubes over the TSDF volume
// (src/pipelines/kfusion/marching_cubes.hpp). For every voxel it writes a code:
//   bits 0..2    edge mask: bit a set where the grid edge from it towards +x, +y or +z carries a
//                vertex (its ends differ in sign and one of the four cells around it is valid)
//   bits 3..10   the case of its cell (the cell from it towards +x+y+z), 0 where that cell is not
//                valid (a voxel outside the volume or unseen), so it makes no triangles
//   bits 11..22  the index of its first vertex within its column (at most 3 * 1024 - 3)
// and for every column of voxels along z: its vertex and triangle counts and the range of z
// where its codes are not zero.
//
// Register tiling: an invocation owns 4 adjacent columns x0..x0+3 of one y row (a workgroup 256
// voxels along x) and walks them along z. The window it needs, x0-1..x0+4 by y-1..y+1, slides
// along z as bit masks per slice: `seen` (weight > 0; outside the volume counts as unseen) and
// `inside` (tsdf < 0), 6 bits a row, rows 8 bits apart. A row is one aligned uvec4 load and two
// words where the resolution is a multiple of 4. The cells that are valid, the edges with a sign
// change and the cases of all 4 columns then come from a few shifts and ands of those masks.

#extension GL_EXT_control_flow_attributes : require

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint RESOLUTION = 256;
const uint LAST = RESOLUTION - 1u;
const bool ALIGNED = (RESOLUTION % 4u) == 0u;

layout(std430, binding = 0) readonly buffer VolumeWords { uint voxels[]; };
layout(std430, binding = 0) readonly buffer VolumeQuads { uvec4 voxel_quads[]; };
layout(std430, binding = 1) readonly buffer TableBuffer { uint tables[]; };
layout(std430, binding = 2) writeonly buffer CodeWords { uint codes[]; };
layout(std430, binding = 2) writeonly buffer CodeQuads { uvec4 code_quads[]; };
// Per column: vertices, triangles, first z, last z + 1 (first = last + 1 = 0: nothing).
layout(std430, binding = 3) writeonly buffer ColumnCountBuffer { uvec4 column_counts[]; };

// Row yy of slice z, columns x0-1..x0+4, into bits shift..shift+5 of the masks.
void load_row(int x0, int yy, int z, uint shift, inout uint seen, inout uint inside) {
  bool row_in = z <= int(LAST) && yy >= 0 && yy <= int(LAST);
  uint base = (uint(clamp(yy, 0, int(LAST))) + uint(min(z, int(LAST))) * RESOLUTION) * RESOLUTION;
  uint v[6];
  v[0] = voxels[base + uint(max(x0 - 1, 0))];
  if (ALIGNED) {
    uvec4 q = voxel_quads[(base + uint(x0)) >> 2u];
    v[1] = q.x;
    v[2] = q.y;
    v[3] = q.z;
    v[4] = q.w;
  } else {
    [[unroll]] for (int k = 0; k < 4; ++k) {
      v[1 + k] = voxels[base + uint(min(x0 + k, int(LAST)))];
    }
  }
  v[5] = voxels[base + uint(min(x0 + 4, int(LAST)))];
  [[unroll]] for (int c = 0; c < 6; ++c) {
    int xc = x0 - 1 + c;
    bool in_volume = row_in && xc >= 0 && xc <= int(LAST);
    seen |= in_volume && (v[c] >> 16u) != 0u ? 1u << (uint(c) + shift) : 0u;
    inside |= ((v[c] >> 15u) & 1u) << (uint(c) + shift);
  }
}

void load_slice(int x0, int y, int z, out uint seen, out uint inside) {
  seen = 0u;
  inside = 0u;
  load_row(x0, y - 1, z, 0u, seen, inside);
  load_row(x0, y, z, 8u, seen, inside);
  load_row(x0, y + 1, z, 16u, seen, inside);
}

// Bit c + 8 r: the cell square of columns c, c+1 and rows r, r+1 of the window is all seen.
uint seen_squares(uint s) { return s & (s >> 1u) & (s >> 8u) & (s >> 9u) & 0x1F1Fu; }

uint bit_at(uint mask, uint bit) { return (mask >> bit) & 1u; }

void main() {
  int x0 = int(gl_GlobalInvocationID.x) * 4;
  uint y = gl_GlobalInvocationID.y;
  if (x0 >= int(RESOLUTION) || y >= RESOLUTION) {
    return;
  }
  uint seen_cur, inside_cur;
  load_slice(x0, int(y), 0, seen_cur, inside_cur);
  uint squares_prev = 0u;  // slice -1 is outside the volume
  uint squares_cur = seen_squares(seen_cur);
  uvec4 vertex_count = uvec4(0u), triangle_count = uvec4(0u);
  uvec4 z_first = uvec4(RESOLUTION), z_end = uvec4(0u);
  uint index = uint(x0) + y * RESOLUTION;
  for (uint z = 0u; z < RESOLUTION; ++z, index += RESOLUTION * RESOLUTION) {
    uint seen_next, inside_next;
    load_slice(x0, int(y), int(z) + 1, seen_next, inside_next);
    uint squares_next = seen_squares(seen_next);
    uint cells = squares_cur & squares_next;             // valid cells of slice z
    uint either = cells | (squares_prev & squares_cur);  // or of slice z - 1
    uint row1 = (inside_cur >> 8u) & 0x3Fu, row2 = (inside_cur >> 16u) & 0x3Fu;
    uint row1_next = (inside_next >> 8u) & 0x3Fu, row2_next = (inside_next >> 16u) & 0x3Fu;
    // Bit c = column x0 - 1 + c; the voxels are c = 1..4, so every mask ends shifted by 1.
    uint x_cells = (either | (either >> 8u)) & 0x1Fu;           // cells (x, y-1..y, z-1..z)
    uint y_cells = (either >> 8u) & 0x1Fu;                      // cells (x, y, z-1..z)
    uint z_cells = (cells | (cells >> 8u)) & 0x1Fu;             // cells (x, y-1..y, z)
    uint x_edges = ((row1 ^ (row1 >> 1u)) & x_cells) >> 1u;
    uint y_edges = ((row1 ^ row2) & (y_cells | (y_cells << 1u))) >> 1u;
    uint z_edges = ((row1 ^ row1_next) & (z_cells | (z_cells << 1u))) >> 1u;
    uint own_cells = ((cells >> 8u) & 0x1Fu) >> 1u;             // cell (x, y, z)
    uvec4 code;
    [[unroll]] for (uint k = 0u; k < 4u; ++k) {
      uint c = k + 1u;
      uint mask = bit_at(x_edges, k) | (bit_at(y_edges, k) << 1u) | (bit_at(z_edges, k) << 2u);
      // Corners in marching_cubes.hpp's order: (0,0) (1,0) (1,1) (0,1) of rows y, y+1, then z+1.
      uint cube = bit_at(row1, c) | (bit_at(row1, c + 1u) << 1u) | (bit_at(row2, c + 1u) << 2u) |
                  (bit_at(row2, c) << 3u) | (bit_at(row1_next, c) << 4u) |
                  (bit_at(row1_next, c + 1u) << 5u) | (bit_at(row2_next, c + 1u) << 6u) |
                  (bit_at(row2_next, c) << 7u);
      cube = bit_at(own_cells, k) != 0u ? cube : 0u;
      code[k] = mask | (cube << 3u) | (vertex_count[k] << 11u);
      vertex_count[k] += uint(bitCount(mask));
      triangle_count[k] += tables[2u * cube + 1u] >> 28u;
      bool any = (code[k] & 0x7FFu) != 0u;
      z_first[k] = any ? min(z_first[k], z) : z_first[k];
      z_end[k] = any ? z + 1u : z_end[k];
    }
    if (ALIGNED) {
      code_quads[index >> 2u] = code;
    } else {
      [[unroll]] for (uint k = 0u; k < 4u; ++k) {
        if (uint(x0) + k < RESOLUTION) {
          codes[index + k] = code[k];
        }
      }
    }
    squares_prev = squares_cur;
    squares_cur = squares_next;
    inside_cur = inside_next;
  }
  [[unroll]] for (uint k = 0u; k < 4u; ++k) {
    if (uint(x0) + k < RESOLUTION) {
      column_counts[uint(x0) + k + y * RESOLUTION] =
          uvec4(vertex_count[k], triangle_count[k], min(z_first[k], z_end[k]), z_end[k]);
    }
  }
}
