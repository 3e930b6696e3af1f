#pragma once
// The mesh of the TSDF volume's zero level set by marching cubes (Lorensen & Cline, 1987), with
// the 256-case triangle table Paul Bourke published (Cory Gene Bloyd's), on the GPU. Shaders:
// shaders/kfusion/marching_cubes_{classify,scan,compact,vertices,triangles}.comp; CPU reference:
// marching_cubes_reference.hpp; PLY output: ply.hpp.
//
// The grid is the voxel centres: voxel (x, y, z) sits at ((x, y, z) + 0.5) * voxel size in the
// volume frame, and cell (x, y, z) is the cube between voxels (x..x+1, y..y+1, z..z+1). A voxel is
// inside where its stored tsdf is < 0 (the int16, so the classification is exact on any device).
// A cell with a voxel of weight 0 makes no faces: the volume has not seen it. A vertex sits on
// each grid edge whose two voxels are on opposite sides and that belongs to at least one such
// seen cell, so vertices are shared between cells (the mesh is indexed) and none is unused.
//
//   position  linear interpolation of the tsdf along the edge: t = a / (a - b) from voxel a to b
//   normal    the TSDF gradient, interpolated along the edge with the same t and normalised: at
//             each voxel central differences of the tsdf, one-sided where a neighbour is outside
//             the volume or has weight 0 (that voxel's own value stands in, as SLAMBench clamps).
//             It points out of the surface, towards free space (increasing tsdf). Where the
//             interpolated gradient is exactly zero, the edge's direction from its inside voxel to
//             its outside one.
//   faces     counter-clockwise seen from outside (their right-hand normal points out).
//
// Order (the same on the GPU and in the reference): vertices by the voxel that owns their edge
// (the edge towards +x, +y or +z of that voxel), voxels by column x + y * R then z, and within a
// voxel x, y, z; triangles by cell in the same order, then in the table's order.
//
// The GPU schedule: two graphs with a read-back of the totals between them. Every pass that walks
// the volume walks columns along z; one-invocation-per-item passes do the per-vertex and
// per-triangle work, since a masked-off lane costs as much as a busy one on lavapipe.
//   count     classify: 4 adjacent columns an invocation; their 6x3 window of voxels slides along z
//             as bit masks (seen, inside), from which a few shifts and ands give each edge's
//             activity and each cell's case. Writes each voxel's code (edge mask, cell case, first
//             vertex within its column) and each column's vertex and triangle counts and the z
//             range where it has any.
//             scan: one workgroup; exclusive prefix sums of the column counts, and the totals,
//             with overflow detection.
//   generate  compact: each column, over its z range only, lists its vertices' edges and its
//             triangles' cells in the output slots, from its offsets.
//             vertices, triangles: one invocation per vertex and per triangle, each overwriting
//             its slot with the result.
// Output buffers are sized from the totals; the generate graph is rebuilt only when they grow.
#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "pipelines/kfusion/types.hpp"
#include "vk/buffer.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"

namespace vkslam::kfusion {

// One vertex, as PLY stores it: x y z nx ny nz, float.
struct MeshVertex {
  glm::vec3 position_m;  // volume frame
  glm::vec3 normal;      // unit, outward
};
static_assert(sizeof(MeshVertex) == 24);

struct Mesh {
  std::vector<MeshVertex> vertices;
  std::vector<glm::uvec3> triangles;  // vertex indices, counter-clockwise seen from outside
};

// ---- the tables (facts of the algorithm, shared by the shaders and the reference) ----------

// Cell corner i at offset kCubeCorners[i] from the cell's first voxel; a case has bit i set
// where corner i is inside.
inline constexpr std::array<glm::ivec3, 8> kCubeCorners = {
    {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
// Cell edge e joins corners kCubeEdges[e][0] and kCubeEdges[e][1].
inline constexpr std::array<std::array<int, 2>, 12> kCubeEdges = {{{0, 1},
                                                                   {1, 2},
                                                                   {2, 3},
                                                                   {3, 0},
                                                                   {4, 5},
                                                                   {5, 6},
                                                                   {6, 7},
                                                                   {7, 4},
                                                                   {0, 4},
                                                                   {1, 5},
                                                                   {2, 6},
                                                                   {3, 7}}};

// The triangles of one case: `count` triangles, cell edges edges[3 t .. 3 t + 2], in the
// table's winding (which faces the inside corners; the mesh reverses it).
struct CubeCase {
  std::uint32_t count = 0;
  std::array<std::uint8_t, 15> edges{};
};
const CubeCase& cube_case_triangles(std::uint32_t cube_case);

// ---- the GPU extraction --------------------------------------------------------------------

struct MarchingCubesOptions {
  // Tests: fill every intermediate and output buffer with this word before each extraction, so
  // an element the kernels fail to write shows.
  std::optional<std::uint32_t> poison;
};

class MarchingCubes {
 public:
  // `volume` holds resolution^3 voxels (types.hpp's encoding) and must outlive this object.
  // Throws vkslam::Error for a volume it cannot mesh (resolution 2..1024, positive size).
  MarchingCubes(vk::Context& context, const VolumeDesc& desc, const vk::Buffer& volume,
                MarchingCubesOptions options = {});
  ~MarchingCubes();
  MarchingCubes(const MarchingCubes&) = delete;
  MarchingCubes& operator=(const MarchingCubes&) = delete;

  // Meshes the volume's current content. Throws vkslam::Error when the mesh would exceed what
  // the device's buffers or 32-bit counts hold.
  Mesh extract();

  // The graphs of the latest extract(): count, then generate (absent before the first mesh
  // with a vertex), for timings and reports.
  std::vector<const vk::Graph*> graphs() const;
  // GPU time of the latest extract(), both graphs.
  double last_run_ms() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Uploads `voxels` into a device buffer and meshes it once: for a volume held on the host, such
// as VolumeFile::voxels.
Mesh extract_mesh(vk::Context& context, const VolumeDesc& desc,
                  std::span<const std::uint32_t> voxels);

}  // namespace vkslam::kfusion
