#include "pipelines/kfusion/marching_cubes_reference.hpp"

#include <cmath>
#include <cstdlib>
#include <string>
#include <unordered_map>

#include "util/error.hpp"

namespace vkslam::kfusion {
namespace {

class Grid {
 public:
  Grid(std::span<const std::uint32_t> voxels, const VolumeDesc& volume)
      : voxels_(voxels), r_(static_cast<int>(volume.resolution)) {}

  int resolution() const { return r_; }
  bool contains(const glm::ivec3& p) const {
    return p.x >= 0 && p.y >= 0 && p.z >= 0 && p.x < r_ && p.y < r_ && p.z < r_;
  }
  std::size_t index(const glm::ivec3& p) const {
    const std::size_t r = static_cast<std::size_t>(r_);
    return static_cast<std::size_t>(p.x) +
           (static_cast<std::size_t>(p.y) + static_cast<std::size_t>(p.z) * r) * r;
  }
  std::int64_t units(const glm::ivec3& p) const {
    return static_cast<std::int16_t>(voxels_[index(p)] & 0xFFFFu);
  }
  bool seen(const glm::ivec3& p) const { return contains(p) && (voxels_[index(p)] >> 16) != 0; }
  bool inside(const glm::ivec3& p) const { return units(p) < 0; }

  // A cell exists when all its corners are in the volume, and is valid when all are seen.
  bool cell_valid(const glm::ivec3& c) const {
    for (const glm::ivec3& corner : kCubeCorners) {
      if (!seen(c + corner)) {
        return false;
      }
    }
    return true;
  }

  // The edge from p along `axis` carries a vertex: its ends are on opposite sides and one of the
  // (up to) four cells around it is valid.
  bool edge_active(const glm::ivec3& p, int axis) const {
    glm::ivec3 q = p;
    q[axis] += 1;
    if (!contains(q) || inside(p) == inside(q)) {
      return false;
    }
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int du = -1; du <= 0; ++du) {
      for (int dv = -1; dv <= 0; ++dv) {
        glm::ivec3 c = p;
        c[u] += du;
        c[v] += dv;
        if (cell_valid(c)) {
          return true;
        }
      }
    }
    return false;
  }

  // Central differences of the tsdf units, where a neighbour outside the volume or unseen is
  // replaced by p's own value.
  glm::i64vec3 gradient(const glm::ivec3& p) const {
    const std::int64_t centre = units(p);
    glm::i64vec3 g;
    for (int axis = 0; axis < 3; ++axis) {
      glm::ivec3 plus = p, minus = p;
      plus[axis] += 1;
      minus[axis] -= 1;
      const std::int64_t f_plus = seen(plus) ? units(plus) : centre;
      const std::int64_t f_minus = seen(minus) ? units(minus) : centre;
      g[axis] = f_plus - f_minus;
    }
    return g;
  }

 private:
  std::span<const std::uint32_t> voxels_;
  int r_;
};

}  // namespace

ReferenceMesh marching_cubes_reference(std::span<const std::uint32_t> voxels,
                                       const VolumeDesc& volume) {
  const std::size_t r = volume.resolution;
  if (volume.resolution < 2 || voxels.size() != r * r * r) {
    throw Error("kfusion marching cubes reference: " + std::to_string(voxels.size()) +
                " voxels for a volume of " + std::to_string(r) + "^3");
  }
  const Grid grid(voxels, volume);
  const int n = grid.resolution();
  const double voxel_m = static_cast<double>(volume.size_m) / n;
  ReferenceMesh mesh;
  std::unordered_map<std::size_t, std::uint32_t> edge_vertex;  // 3 * voxel index + axis

  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      for (int z = 0; z < n; ++z) {
        const glm::ivec3 p0(x, y, z);
        for (int axis = 0; axis < 3; ++axis) {
          if (!grid.edge_active(p0, axis)) {
            continue;
          }
          glm::ivec3 p1 = p0;
          p1[axis] += 1;
          const std::int64_t a = grid.units(p0), b = grid.units(p1);
          const double t = static_cast<double>(a) / static_cast<double>(a - b);
          glm::dvec3 position = glm::dvec3(p0) + 0.5;
          position[axis] += t;
          // (1 - t) g0 + t g1, times |a| + |b| = |a - b|: exact in integers.
          const glm::i64vec3 g = std::abs(b) * grid.gradient(p0) + std::abs(a) * grid.gradient(p1);
          glm::dvec3 normal(0.0);
          if (g == glm::i64vec3(0)) {
            normal[axis] = a < 0 ? 1.0 : -1.0;
          } else {
            normal = glm::normalize(glm::dvec3(g));
          }
          edge_vertex[3 * grid.index(p0) + static_cast<std::size_t>(axis)] =
              static_cast<std::uint32_t>(mesh.positions_m.size());
          mesh.positions_m.push_back(position * voxel_m);
          mesh.normals.push_back(normal);
        }
      }
    }
  }

  for (int y = 0; y + 1 < n; ++y) {
    for (int x = 0; x + 1 < n; ++x) {
      for (int z = 0; z + 1 < n; ++z) {
        const glm::ivec3 cell(x, y, z);
        if (!grid.cell_valid(cell)) {
          continue;
        }
        std::uint32_t cube = 0;
        for (int i = 0; i < 8; ++i) {
          cube |= grid.inside(cell + kCubeCorners[i]) ? 1u << i : 0u;
        }
        const CubeCase& k = cube_case_triangles(cube);
        std::uint32_t index[15];
        for (std::uint32_t j = 0; j < 3 * k.count; ++j) {
          const auto& ends = kCubeEdges[k.edges[j]];
          const glm::ivec3 a = cell + kCubeCorners[ends[0]];
          const glm::ivec3 b = cell + kCubeCorners[ends[1]];
          const glm::ivec3 owner = glm::min(a, b);
          const int axis = a.x != b.x ? 0 : (a.y != b.y ? 1 : 2);
          const auto found =
              edge_vertex.find(3 * grid.index(owner) + static_cast<std::size_t>(axis));
          if (found == edge_vertex.end()) {
            throw Error("kfusion marching cubes reference: an edge of a valid cell has no vertex");
          }
          index[j] = found->second;
        }
        for (std::uint32_t t = 0; t < k.count; ++t) {
          // The table winds towards the inside corners: reversed, counter-clockwise from outside.
          mesh.triangles.emplace_back(index[3 * t], index[3 * t + 2], index[3 * t + 1]);
        }
      }
    }
  }
  return mesh;
}

Mesh to_mesh(const ReferenceMesh& mesh) {
  Mesh out;
  out.vertices.resize(mesh.positions_m.size());
  for (std::size_t i = 0; i < mesh.positions_m.size(); ++i) {
    out.vertices[i] = {glm::vec3(mesh.positions_m[i]), glm::vec3(mesh.normals[i])};
  }
  out.triangles = mesh.triangles;
  return out;
}

}  // namespace vkslam::kfusion
