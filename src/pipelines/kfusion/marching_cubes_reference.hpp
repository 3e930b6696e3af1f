#pragma once
// The CPU reference of marching cubes (marching_cubes.hpp), in double precision, written
// directly from the definitions there: each cell's validity from its eight weights, each edge's
// vertex where it has a sign change and a seen cell, the same order of vertices and triangles.
// The oracle of the GPU's tests.
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "pipelines/kfusion/marching_cubes.hpp"
#include "pipelines/kfusion/types.hpp"

namespace vkslam::kfusion {

struct ReferenceMesh {
  std::vector<glm::dvec3> positions_m;
  std::vector<glm::dvec3> normals;    // unit
  std::vector<glm::uvec3> triangles;  // counter-clockwise seen from outside
};

// Throws vkslam::Error when `voxels` does not hold resolution^3 voxels.
ReferenceMesh marching_cubes_reference(std::span<const std::uint32_t> voxels,
                                       const VolumeDesc& volume);

// The float mesh of a reference mesh, for writing and comparisons.
Mesh to_mesh(const ReferenceMesh& mesh);

}  // namespace vkslam::kfusion
