// Marching cubes over the TSDF volume: the table's own consistency, the GPU against its double
// CPU reference (an analytic sphere and box, and noise), independent oracles (a sphere's mesh lies
// on the sphere, is closed with the topology of a sphere, and faces outward; noise inside an
// outside boundary gives a closed mesh; unseen cells make no faces), and PLY output.
#include <gtest/gtest.h>
#include <time.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "pipelines/kfusion/marching_cubes.hpp"
#include "pipelines/kfusion/marching_cubes_reference.hpp"
#include "pipelines/kfusion/ply.hpp"
#include "pipelines/kfusion/volume_reference.hpp"
#include "support/cli.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "vk/buffer.hpp"

namespace vkslam {
namespace {

using kfusion::Mesh;
using kfusion::VolumeDesc;

constexpr std::uint32_t kPoison = 0xDEADBEEFu;

std::mt19937 make_rng() {
  const unsigned seed = vkslam::test::fresh_seed();
  std::printf("seed %u\n", seed);
  return std::mt19937(seed);
}

std::size_t voxel_count(const VolumeDesc& v) {
  return static_cast<std::size_t>(v.resolution) * v.resolution * v.resolution;
}

double voxel_m(const VolumeDesc& v) {
  return static_cast<double>(v.size_m) / v.resolution;
}

glm::dvec3 voxel_centre(const VolumeDesc& v, std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return (glm::dvec3(x, y, z) + 0.5) * voxel_m(v);
}

// A volume sampled from a signed distance (metres, positive outside), truncated at mu, with the
// weight `weight(x, y, z)`.
template <class Sdf, class Weight>
std::vector<std::uint32_t> sample(const VolumeDesc& v, double mu_m, Sdf sdf, Weight weight) {
  std::vector<std::uint32_t> voxels(voxel_count(v));
  const std::uint32_t r = v.resolution;
  for (std::uint32_t z = 0; z < r; ++z) {
    for (std::uint32_t y = 0; y < r; ++y) {
      for (std::uint32_t x = 0; x < r; ++x) {
        const double d = sdf(voxel_centre(v, x, y, z));
        voxels[x + (y + static_cast<std::size_t>(z) * r) * r] =
            kfusion::pack_voxel(std::clamp(d / mu_m, -1.0, 1.0), weight(x, y, z));
      }
    }
  }
  return voxels;
}

struct Sphere {
  glm::dvec3 centre;
  double radius;
  double operator()(const glm::dvec3& p) const { return glm::length(p - centre) - radius; }
};

// A box of half extents `half` rotated by `rotation` (box frame to volume frame).
struct Box {
  glm::dvec3 centre, half;
  glm::dmat3 rotation;
  double operator()(const glm::dvec3& p) const {
    const glm::dvec3 q = glm::abs(glm::transpose(rotation) * (p - centre)) - half;
    return glm::length(glm::max(q, 0.0)) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
  }
};

glm::dmat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  glm::dvec4 q(n(rng), n(rng), n(rng), n(rng));
  q = glm::normalize(q);
  const double w = q.x, x = q.y, y = q.z, z = q.w;
  return glm::transpose(
      glm::dmat3(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)));
}

Mesh run_gpu(const VolumeDesc& v, const std::vector<std::uint32_t>& voxels) {
  vk::Context& context = test::context();
  vk::Buffer buffer(context, "volume", voxels.size() * 4, vk::Tier::Dram);
  buffer.upload(std::span<const std::uint32_t>(voxels));
  kfusion::MarchingCubes cubes(context, v, buffer, {kPoison});
  return cubes.extract();
}

// The float tolerance of a GPU vertex against the double reference.
//  position: (p + 0.5 + t) * voxel: t = a / (a - b) from exact integers (GLSL division: 2.5 ulp),
//    one rounding in the sum, one in voxel = size / R and one in the product: under 6 ulp of the
//    coordinate, and coordinates are below size_m. Allowed: 8 ulp of size_m.
//  normal: the interpolated gradient is an exact integer vector on both sides; the GPU rounds
//    each component once or twice (3 ulp), the dot product, inverse square root and the scaling
//    add about 5 ulp: under 1e-6 per component. Allowed: 2e-6.
struct Tolerance {
  double position_m;
  double normal = 2e-6;
};
Tolerance tolerance_for(const VolumeDesc& v) {
  return {8.0 * std::ldexp(1.0, -24) * static_cast<double>(v.size_m)};
}

void expect_matches_reference(const Mesh& got, const kfusion::ReferenceMesh& want,
                              const VolumeDesc& v, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(got.vertices.size(), want.positions_m.size());
  ASSERT_EQ(got.triangles.size(), want.triangles.size());
  const Tolerance tol = tolerance_for(v);
  std::size_t bad = 0;
  double worst_position = 0, worst_normal = 0;
  for (std::size_t i = 0; i < got.vertices.size(); ++i) {
    const double dp = glm::length(glm::dvec3(got.vertices[i].position_m) - want.positions_m[i]);
    const glm::dvec3 dn = glm::abs(glm::dvec3(got.vertices[i].normal) - want.normals[i]);
    const double dnmax = std::max(dn.x, std::max(dn.y, dn.z));
    worst_position = std::max(worst_position, dp);
    worst_normal = std::max(worst_normal, dnmax);
    const glm::dvec3 dpa = glm::abs(glm::dvec3(got.vertices[i].position_m) - want.positions_m[i]);
    if ((std::max(dpa.x, std::max(dpa.y, dpa.z)) > tol.position_m || dnmax > tol.normal ||
         !std::isfinite(dp) || !std::isfinite(dnmax)) &&
        ++bad <= 5) {
      ADD_FAILURE() << "vertex " << i << ": got (" << got.vertices[i].position_m.x << ", "
                    << got.vertices[i].position_m.y << ", " << got.vertices[i].position_m.z
                    << ") normal (" << got.vertices[i].normal.x << ", " << got.vertices[i].normal.y
                    << ", " << got.vertices[i].normal.z << "), expected (" << want.positions_m[i].x
                    << ", " << want.positions_m[i].y << ", " << want.positions_m[i].z
                    << ") normal (" << want.normals[i].x << ", " << want.normals[i].y << ", "
                    << want.normals[i].z << ")";
    }
  }
  std::size_t bad_faces = 0;
  for (std::size_t f = 0; f < got.triangles.size(); ++f) {
    if (got.triangles[f] != want.triangles[f] && ++bad_faces <= 5) {
      ADD_FAILURE() << "face " << f << ": got " << got.triangles[f].x << " " << got.triangles[f].y
                    << " " << got.triangles[f].z << ", expected " << want.triangles[f].x << " "
                    << want.triangles[f].y << " " << want.triangles[f].z;
    }
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(bad_faces, 0u);
  std::printf(
      "%s: %zu vertices, %zu triangles; worst position error %.3g m (allowed %.3g), "
      "worst normal component error %.3g\n",
      what.c_str(), got.vertices.size(), got.triangles.size(), worst_position, tol.position_m,
      worst_normal);
}

// Every vertex is used by a face.
std::size_t unused_vertices(const Mesh& mesh) {
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const glm::uvec3& t : mesh.triangles) {
    for (int i = 0; i < 3; ++i) {
      if (t[i] < used.size()) {
        used[t[i]] = true;
      }
    }
  }
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), false));
}

struct Topology {
  std::size_t edges = 0;       // undirected
  std::size_t bad_edges = 0;   // directed edges seen other than once, or without their reverse
  std::size_t degenerate = 0;  // faces repeating a vertex
  long long euler = 0;         // V - E + F
};

// Closed and consistently oriented: every directed edge appears once and its reverse once, so
// every edge is shared by exactly two faces that traverse it in opposite directions.
Topology topology(const Mesh& mesh) {
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(mesh.triangles.size() * 3);
  Topology t;
  for (const glm::uvec3& f : mesh.triangles) {
    if (f.x == f.y || f.y == f.z || f.x == f.z) {
      ++t.degenerate;
    }
    for (int i = 0; i < 3; ++i) {
      const std::uint64_t a = f[i], b = f[(i + 1) % 3];
      ++directed[(a << 32) | b];
    }
  }
  for (const auto& [key, count] : directed) {
    const std::uint64_t reverse = (key << 32) | (key >> 32);
    const auto found = directed.find(reverse);
    if (count != 1 || found == directed.end() || found->second != 1) {
      ++t.bad_edges;
    }
  }
  t.edges = directed.size() / 2;
  t.euler = static_cast<long long>(mesh.vertices.size()) - static_cast<long long>(t.edges) +
            static_cast<long long>(mesh.triangles.size());
  return t;
}

// ---- the table -----------------------------------------------------------------------------

glm::dvec3 edge_midpoint(int e) {
  return 0.5 * glm::dvec3(kfusion::kCubeCorners[kfusion::kCubeEdges[e][0]] +
                          kfusion::kCubeCorners[kfusion::kCubeEdges[e][1]]);
}

// The boundary segments a case puts on the cell face `axis` = `side` (directed as its triangles
// run), in cell coordinates shifted by `shift` along the axis.
std::set<std::pair<std::array<double, 3>, std::array<double, 3>>> face_segments(
    std::uint32_t cube_case, int axis, int side, double shift) {
  const kfusion::CubeCase& k = kfusion::cube_case_triangles(cube_case);
  std::set<std::pair<int, int>> directed;
  for (std::uint32_t t = 0; t < k.count; ++t) {
    for (int i = 0; i < 3; ++i) {
      directed.insert({k.edges[3 * t + i], k.edges[3 * t + (i + 1) % 3]});
    }
  }
  std::set<std::pair<std::array<double, 3>, std::array<double, 3>>> out;
  for (const auto& [a, b] : directed) {
    glm::dvec3 pa = edge_midpoint(a), pb = edge_midpoint(b);
    if (pa[axis] != side || pb[axis] != side || directed.count({b, a})) {
      continue;
    }
    pa[axis] += shift;
    pb[axis] += shift;
    out.insert({{pa.x, pa.y, pa.z}, {pb.x, pb.y, pb.z}});
  }
  return out;
}

TEST(KfusionMesh, TableUsesTheCutEdgesAndNeighbouringCellsAgreeOnEveryFace) {
  for (std::uint32_t c = 0; c < 256; ++c) {
    const kfusion::CubeCase& k = kfusion::cube_case_triangles(c);
    std::set<int> used, cut;
    std::set<std::pair<int, int>> directed;
    for (std::uint32_t n = 0; n < 3 * k.count; ++n) {
      used.insert(k.edges[n]);
    }
    for (std::uint32_t t = 0; t < k.count; ++t) {
      for (int i = 0; i < 3; ++i) {
        EXPECT_TRUE(directed.insert({k.edges[3 * t + i], k.edges[3 * t + (i + 1) % 3]}).second)
            << "case " << c << " runs an edge twice the same way";
      }
    }
    for (int e = 0; e < 12; ++e) {
      if (((c >> kfusion::kCubeEdges[e][0]) & 1) != ((c >> kfusion::kCubeEdges[e][1]) & 1)) {
        cut.insert(e);
      }
    }
    EXPECT_EQ(used, cut) << "case " << c;
  }
  // Cell A at the origin and cell B next to it along `axis`: wherever their shared corners agree,
  // A's segments on the shared face are B's reversed (so the mesh is closed and oriented).
  std::size_t pairs = 0, mismatches = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (std::uint32_t a = 0; a < 256; ++a) {
      for (std::uint32_t b = 0; b < 256; ++b) {
        bool shared = true;
        for (int i = 0; i < 8 && shared; ++i) {
          glm::ivec3 p = kfusion::kCubeCorners[i];
          if (p[axis] != 1) {
            continue;
          }
          p[axis] = 0;
          const int j = static_cast<int>(
              std::find(kfusion::kCubeCorners.begin(), kfusion::kCubeCorners.end(), p) -
              kfusion::kCubeCorners.begin());
          shared = ((a >> i) & 1) == ((b >> j) & 1);
        }
        if (!shared) {
          continue;
        }
        ++pairs;
        auto from_a = face_segments(a, axis, 1, 0.0);
        std::set<std::pair<std::array<double, 3>, std::array<double, 3>>> from_b;
        for (const auto& [p, q] : face_segments(b, axis, 0, 1.0)) {
          from_b.insert({q, p});
        }
        mismatches += from_a != from_b;
      }
    }
  }
  EXPECT_EQ(pairs, 3u * 256u * 16u);
  EXPECT_EQ(mismatches, 0u);
}

// ---- GPU against the reference -------------------------------------------------------------

TEST(KfusionMesh, MatchesTheCpuReferenceOnASphereABoxAndNoise) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto random_weight = [&](double unseen) {
    return [&rng, unseen](std::uint32_t, std::uint32_t, std::uint32_t) {
      std::uniform_real_distribution<double> w(0.0, 1.0);
      return w(rng) < unseen ? 0.0 : std::floor(1 + 99 * w(rng));
    };
  };
  {
    // Resolution 70: not a multiple of 4 (classify's unaligned path), and two workgroups along x
    // in compact, the second mostly masked off.
    const VolumeDesc v{70, 1.4f};
    const Sphere sphere{glm::dvec3(0.7) + (glm::dvec3(u(rng), u(rng), u(rng)) - 0.5) * 0.2,
                        0.35 + 0.1 * u(rng)};
    const auto voxels = sample(v, 0.1, sphere, random_weight(0.02));
    expect_matches_reference(run_gpu(v, voxels), kfusion::marching_cubes_reference(voxels, v), v,
                             "sphere 70^3");
  }
  {
    // A rotated box reaching out of the volume on one side (open there), resolution 37.
    const VolumeDesc v{37, 2.0f};
    const Box box{glm::dvec3(1.0, 1.0, 1.3) + (glm::dvec3(u(rng), u(rng), u(rng)) - 0.5) * 0.2,
                  glm::dvec3(0.5 + 0.2 * u(rng), 0.4 + 0.2 * u(rng), 0.9), random_rotation(rng)};
    const auto voxels = sample(v, 0.15, box, random_weight(0.0));
    expect_matches_reference(run_gpu(v, voxels), kfusion::marching_cubes_reference(voxels, v), v,
                             "box 37^3");
  }
  // Noise: every int16 value (-32768 included), a fifth of the voxels unseen, weights up to 65535:
  // every case, ambiguous faces, zero gradients. Also the smallest volumes, and sizes that are
  // not a multiple of 4 (classify's unaligned path).
  for (std::uint32_t resolution : {24u, 2u, 3u, 5u, 13u}) {
    const VolumeDesc v{resolution, 0.9f};
    std::vector<std::uint32_t> voxels(voxel_count(v));
    std::uniform_int_distribution<std::uint32_t> bits(0, 0xFFFFu);
    for (std::uint32_t& voxel : voxels) {
      // The smallest volumes all seen, or they would rarely have a valid cell.
      const std::uint32_t weight =
          u(rng) < (resolution <= 5 ? 0.0 : 0.2) ? 0 : std::max(1u, bits(rng));
      voxel = bits(rng) | (weight << 16);
    }
    // Some voxels of exactly 0 and of the extremes.
    for (std::size_t i = 0; i < voxels.size() / 50; ++i) {
      const std::uint32_t values[] = {0x0000u, 0x8000u, 0x7FFFu, 0x8001u};
      voxels[rng() % voxels.size()] = values[i % 4] | (1u << 16);
    }
    const Mesh got = run_gpu(v, voxels);
    expect_matches_reference(got, kfusion::marching_cubes_reference(voxels, v), v,
                             "noise " + std::to_string(resolution) + "^3");
    EXPECT_EQ(unused_vertices(got), 0u);
  }
}

TEST(KfusionMesh, KeepsMatchingAsTheVolumeChangesAndTheOutputGrows) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  vk::Context& context = test::context();
  const VolumeDesc v{40, 1.0f};
  vk::Buffer buffer(context, "volume", voxel_count(v) * 4, vk::Tier::Dram);
  kfusion::MarchingCubes cubes(context, v, buffer, {kPoison});
  const double radii[] = {0.15, 0.4, 0.25, 0.0};
  std::size_t previous = 0;
  for (double radius : radii) {
    const Sphere sphere{glm::dvec3(0.5) + (glm::dvec3(u(rng), u(rng), u(rng)) - 0.5) * 0.05,
                        radius};
    const auto voxels =
        sample(v, 0.1, sphere, [](std::uint32_t, std::uint32_t, std::uint32_t) { return 5.0; });
    buffer.upload(std::span<const std::uint32_t>(voxels));
    const Mesh got = cubes.extract();
    expect_matches_reference(got, kfusion::marching_cubes_reference(voxels, v), v,
                             "radius " + std::to_string(radius));
    EXPECT_NE(got.triangles.size(), previous);
    previous = got.triangles.size();
    EXPECT_EQ(cubes.graphs().size(), 2u);
    EXPECT_GT(cubes.last_run_ms(), 0.0);
  }
  EXPECT_EQ(previous, 0u);  // radius 0: no surface
}

// ---- independent oracles -------------------------------------------------------------------

TEST(KfusionMesh, SphereMeshLiesOnTheSphereIsClosedAndFacesOutward) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const VolumeDesc v{64, 1.6f};
  const double h = voxel_m(v);
  const Sphere sphere{glm::dvec3(0.8) + (glm::dvec3(u(rng), u(rng), u(rng)) - 0.5) * 0.1,
                      0.45 + 0.1 * u(rng)};
  const auto voxels =
      sample(v, 0.1, sphere, [](std::uint32_t, std::uint32_t, std::uint32_t) { return 1.0; });
  const Mesh mesh = run_gpu(v, voxels);
  ASSERT_GT(mesh.triangles.size(), 1000u);

  // On the sphere: linear interpolation of the distance along an edge of length h that the
  // surface crosses misses by at most about h^2 / (8 r) (0.007 voxel here); the int16 storage adds
  // mu / 32766 (1e-4 voxel). Allowed: 0.02 voxel.
  double worst = 0, worst_angle_cos = 1;
  for (const kfusion::MeshVertex& vertex : mesh.vertices) {
    const glm::dvec3 p(vertex.position_m);
    worst = std::max(worst, std::abs(sphere(p)));
    worst_angle_cos = std::min(
        worst_angle_cos, glm::dot(glm::dvec3(vertex.normal), glm::normalize(p - sphere.centre)));
  }
  std::printf("%zu vertices: worst distance from the sphere %.4f voxel, worst normal cos %.6f\n",
              mesh.vertices.size(), worst / h, worst_angle_cos);
  EXPECT_LT(worst, 0.02 * h);
  // Normals point outward, along the radius: central differences of the sampled distance are
  // radial to O((h / r)^2); 0.999 allows 2.6 degrees.
  EXPECT_GT(worst_angle_cos, 0.999);

  // Closed, oriented, one piece of genus 0: V - E + F = 2.
  const Topology t = topology(mesh);
  EXPECT_EQ(t.bad_edges, 0u);
  EXPECT_EQ(t.degenerate, 0u);
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(unused_vertices(mesh), 0u);

  // Faces wind counter-clockwise seen from outside: each face's right-hand normal points away from
  // the centre, and the enclosed volume (divergence theorem) is the sphere's, positive.
  std::size_t inward = 0;
  double volume = 0;
  for (const glm::uvec3& f : mesh.triangles) {
    const glm::dvec3 a(mesh.vertices[f.x].position_m), b(mesh.vertices[f.y].position_m),
        c(mesh.vertices[f.z].position_m);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    volume += glm::dot(a - sphere.centre, glm::cross(b - sphere.centre, c - sphere.centre)) / 6.0;
    if (glm::length(n) > 1e-6 * h * h && glm::dot(n, (a + b + c) / 3.0 - sphere.centre) <= 0) {
      ++inward;
    }
  }
  const double expected = 4.0 / 3.0 * 3.14159265358979 * std::pow(sphere.radius, 3);
  std::printf("enclosed volume %.6f m^3, the sphere's %.6f\n", volume, expected);
  EXPECT_EQ(inward, 0u);
  EXPECT_NEAR(volume, expected, 0.01 * expected);
}

TEST(KfusionMesh, NoiseInsideAnOutsideBoundaryGivesAClosedMesh) {
  std::mt19937 rng = make_rng();
  const VolumeDesc v{20, 1.0f};
  const std::uint32_t r = v.resolution;
  std::vector<std::uint32_t> voxels(voxel_count(v));
  std::uniform_int_distribution<std::uint32_t> bits(0, 0xFFFFu);
  for (std::uint32_t z = 0; z < r; ++z) {
    for (std::uint32_t y = 0; y < r; ++y) {
      for (std::uint32_t x = 0; x < r; ++x) {
        const bool boundary = x == 0 || y == 0 || z == 0 || x == r - 1 || y == r - 1 || z == r - 1;
        const std::uint32_t units = boundary ? bits(rng) & 0x7FFFu : bits(rng);
        voxels[x + (y + z * r) * r] = units | ((1 + bits(rng) % 100) << 16);
      }
    }
  }
  const Mesh mesh = run_gpu(v, voxels);
  ASSERT_GT(mesh.triangles.size(), 5000u);
  const Topology t = topology(mesh);
  std::printf("%zu vertices, %zu edges, %zu faces\n", mesh.vertices.size(), t.edges,
              mesh.triangles.size());
  EXPECT_EQ(t.bad_edges, 0u);
  EXPECT_EQ(t.degenerate, 0u);
  EXPECT_EQ(unused_vertices(mesh), 0u);
}

// The cells of a face: the cell holding its centroid (both cells where it lies on a cell face).
// The vertices are floats, so a centroid on a cell face can land up to about 1e-6 voxels to
// either side of it.
bool face_cell_is_seen(const glm::dvec3& centroid, const VolumeDesc& v,
                       const std::vector<std::uint32_t>& voxels) {
  const double h = voxel_m(v);
  const glm::dvec3 g = centroid / h - 0.5;  // voxel coordinates
  constexpr double kOnFace = 1e-5;
  std::vector<int> candidates[3];
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(g[a]);
    candidates[a].push_back(static_cast<int>(f));
    if (g[a] - f < kOnFace) {
      candidates[a].push_back(static_cast<int>(f) - 1);
    }
    if (f + 1 - g[a] < kOnFace) {
      candidates[a].push_back(static_cast<int>(f) + 1);
    }
  }
  const int r = static_cast<int>(v.resolution);
  for (int cx : candidates[0]) {
    for (int cy : candidates[1]) {
      for (int cz : candidates[2]) {
        bool seen = cx >= 0 && cy >= 0 && cz >= 0 && cx + 1 < r && cy + 1 < r && cz + 1 < r;
        for (int i = 0; i < 8 && seen; ++i) {
          const glm::ivec3 p = glm::ivec3(cx, cy, cz) + kfusion::kCubeCorners[i];
          const std::size_t side = static_cast<std::size_t>(r);
          const std::size_t at =
              (std::size_t(p.z) * side + std::size_t(p.y)) * side + std::size_t(p.x);
          seen = (voxels[at] >> 16) != 0;
        }
        if (seen) {
          return true;
        }
      }
    }
  }
  return false;
}

TEST(KfusionMesh, CellsTouchingUnseenVoxelsMakeNoFaces) {
  std::mt19937 rng = make_rng();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const VolumeDesc v{48, 1.2f};
  const double h = voxel_m(v);
  const Sphere sphere{glm::dvec3(0.6), 0.35 + 0.05 * u(rng)};
  // Unseen: everything beyond a plane x > cut, and scattered voxels.
  const double cut_m = 0.6 + 0.1 * (u(rng) - 0.5);
  std::vector<char> scattered(voxel_count(v));
  for (char& s : scattered) {
    s = u(rng) < 0.01;
  }
  const auto seen_all =
      sample(v, 0.1, sphere, [](std::uint32_t, std::uint32_t, std::uint32_t) { return 3.0; });
  const auto voxels =
      sample(v, 0.1, sphere, [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
        const bool unseen =
            voxel_centre(v, x, y, z).x > cut_m ||
            scattered[x + (y + static_cast<std::size_t>(z) * v.resolution) * v.resolution];
        return unseen ? 0.0 : 3.0;
      });
  const Mesh all = run_gpu(v, seen_all);
  const Mesh part = run_gpu(v, voxels);
  ASSERT_GT(part.triangles.size(), 100u);
  EXPECT_LT(part.triangles.size(), all.triangles.size() * 3 / 4);
  std::size_t in_unseen = 0;
  double max_x = 0;
  for (const glm::uvec3& f : part.triangles) {
    const glm::dvec3 centroid =
        (glm::dvec3(part.vertices[f.x].position_m) + glm::dvec3(part.vertices[f.y].position_m) +
         glm::dvec3(part.vertices[f.z].position_m)) /
        3.0;
    in_unseen += !face_cell_is_seen(centroid, v, voxels);
  }
  for (const kfusion::MeshVertex& vertex : part.vertices) {
    max_x = std::max(max_x, static_cast<double>(vertex.position_m.x));
  }
  EXPECT_EQ(in_unseen, 0u);
  // No vertex beyond the last seen voxel centre before the cut.
  EXPECT_LE(max_x, cut_m + 1e-9);
  EXPECT_GT(max_x, cut_m - 2 * h);
  EXPECT_EQ(unused_vertices(part), 0u);

  // A volume seen nowhere has no mesh, whatever its tsdf.
  const auto unseen =
      sample(v, 0.1, sphere, [](std::uint32_t, std::uint32_t, std::uint32_t) { return 0.0; });
  const Mesh none = run_gpu(v, unseen);
  EXPECT_TRUE(none.vertices.empty());
  EXPECT_TRUE(none.triangles.empty());
}

// ---- PLY -----------------------------------------------------------------------------------

Mesh random_mesh(std::mt19937& rng, std::size_t vertices, std::size_t faces) {
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  Mesh mesh;
  for (std::size_t i = 0; i < vertices; ++i) {
    mesh.vertices.push_back({{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}});
  }
  std::uniform_int_distribution<std::uint32_t> index(0, static_cast<std::uint32_t>(vertices - 1));
  for (std::size_t f = 0; f < faces; ++f) {
    mesh.triangles.emplace_back(index(rng), index(rng), index(rng));
  }
  return mesh;
}

TEST(KfusionMesh, PlyRoundTripsWithTheExactHeader) {
  std::mt19937 rng = make_rng();
  test::TempDir dir;
  const Mesh mesh = random_mesh(rng, 1234, 2345);
  const auto path = dir / "mesh.ply";
  kfusion::write_ply(path, mesh);
  const std::vector<std::uint8_t> bytes = util::read_file(path);
  const std::string expected_header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment vkslam marching cubes mesh, metres, volume frame\n"
      "element vertex 1234\n"
      "property float x\n"
      "property float y\n"
      "property float z\n"
      "property float nx\n"
      "property float ny\n"
      "property float nz\n"
      "element face 2345\n"
      "property list uchar int vertex_indices\n"
      "end_header\n";
  ASSERT_EQ(bytes.size(), expected_header.size() + 1234 * 24 + 2345 * 13);
  EXPECT_EQ(std::string(bytes.begin(),
                        bytes.begin() + static_cast<std::ptrdiff_t>(expected_header.size())),
            expected_header);
  // The body, decoded by hand: vertex 1's ny (little-endian float at 24 + 16) and face 2.
  const std::uint8_t* body = bytes.data() + expected_header.size();
  auto le32 = [](const std::uint8_t* p) {
    return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
           std::uint32_t{p[3]} << 24;
  };
  EXPECT_EQ(le32(body + 24 + 16), std::bit_cast<std::uint32_t>(mesh.vertices[1].normal.y));
  const std::uint8_t* face2 = body + 1234 * 24 + 2 * 13;
  EXPECT_EQ(face2[0], 3);
  EXPECT_EQ(le32(face2 + 1), mesh.triangles[2].x);
  EXPECT_EQ(le32(face2 + 5), mesh.triangles[2].y);
  EXPECT_EQ(le32(face2 + 9), mesh.triangles[2].z);

  const Mesh back = kfusion::read_ply(path);
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  ASSERT_EQ(back.triangles.size(), mesh.triangles.size());
  EXPECT_EQ(std::memcmp(back.vertices.data(), mesh.vertices.data(),
                        mesh.vertices.size() * sizeof(kfusion::MeshVertex)),
            0);
  EXPECT_EQ(back.triangles, mesh.triangles);

  // Written in place of an older file, leaving nothing else in the folder; an empty mesh too.
  kfusion::write_ply(path, Mesh{});
  EXPECT_TRUE(kfusion::read_ply(path).vertices.empty());
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    ++files;
  }
  EXPECT_EQ(files, 1u);
}

TEST(KfusionMesh, PlyOfTheGpuMeshRoundTrips) {
  test::TempDir dir;
  const VolumeDesc v{32, 1.0f};
  const auto voxels = sample(v, 0.1, Sphere{glm::dvec3(0.5), 0.3},
                             [](std::uint32_t, std::uint32_t, std::uint32_t) { return 1.0; });
  const Mesh mesh = kfusion::extract_mesh(test::context(), v, voxels);
  ASSERT_FALSE(mesh.triangles.empty());
  kfusion::write_ply(dir / "sphere.ply", mesh);
  const Mesh back = kfusion::read_ply(dir / "sphere.ply");
  EXPECT_EQ(back.triangles, mesh.triangles);
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  EXPECT_EQ(std::memcmp(back.vertices.data(), mesh.vertices.data(),
                        mesh.vertices.size() * sizeof(kfusion::MeshVertex)),
            0);
}

std::string read_error(const std::filesystem::path& path) {
  try {
    kfusion::read_ply(path);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error reading " << path;
  return {};
}

TEST(KfusionMesh, PlyReaderRejectsBadFilesNamingThem) {
  std::mt19937 rng = make_rng();
  test::TempDir dir;
  const Mesh mesh = random_mesh(rng, 10, 7);
  const auto good = dir / "good.ply";
  kfusion::write_ply(good, mesh);
  const std::vector<std::uint8_t> bytes = util::read_file(good);
  const std::string text(bytes.begin(), bytes.end());
  const std::size_t body = text.find("end_header\n") + 11;

  auto write = [&](const std::string& name, const std::string& content) {
    auto path = dir / name;
    util::write_text_atomic(path, content);
    return path;
  };
  auto replace = [&](std::string s, const std::string& from, const std::string& to) {
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  struct Case {
    std::filesystem::path path;
    std::string needle;
  };
  std::string bad_face = text;
  bad_face[body + 10 * 24 + 13] = 4;  // face 1 claims 4 vertices
  std::string bad_index = text;
  bad_index[body + 10 * 24 + 1] = 10;  // face 0's first index: 10 of 10 vertices
  bad_index[body + 10 * 24 + 2] = bad_index[body + 10 * 24 + 3] = bad_index[body + 10 * 24 + 4] = 0;
  const Case cases[] = {
      {write("truncated.ply", text.substr(0, text.size() - 1)), "bytes, expected"},
      {write("ascii.ply", replace(text, "binary_little_endian", "ascii")), "format"},
      {write("big.ply", replace(text, "binary_little_endian", "binary_big_endian")), "format"},
      {write("quad.ply", bad_face), "expected a triangle"},
      {write("index.ply", bad_index), "refers to vertex 10"},
      {write("noend.ply", replace(text, "end_header", "end_headr")), "end_header"},
      {write("notply.ply", "hello\n"), "not a PLY"},
      {write("double.ply", replace(text, "property float nz", "property double nz")), "nz"},
      {write("count.ply", replace(text, "element vertex 10", "element vertex ten")), "count"},
  };
  for (const Case& c : cases) {
    const std::string message = read_error(c.path);
    EXPECT_NE(message.find(c.path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(c.needle), std::string::npos) << message;
  }
  EXPECT_NE(read_error(dir / "missing.ply").find("missing.ply"), std::string::npos);
  EXPECT_THROW(kfusion::write_ply(dir / "nofolder" / "x.ply", mesh), Error);
  Mesh out_of_range = mesh;
  out_of_range.triangles[3].y = 10;
  EXPECT_THROW(kfusion::write_ply(dir / "range.ply", out_of_range), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "range.ply"));
}

// ---- shapes and errors ---------------------------------------------------------------------

TEST(KfusionMesh, RejectsVolumesItCannotMesh) {
  vk::Context& context = test::context();
  vk::Buffer small(context, "small volume", 8 * 8 * 8 * 4, vk::Tier::Dram);
  EXPECT_THROW({ kfusion::MarchingCubes cubes(context, VolumeDesc{1, 1.0f}, small); }, Error);
  EXPECT_THROW({ kfusion::MarchingCubes cubes(context, VolumeDesc{8, 0.0f}, small); }, Error);
  try {
    kfusion::MarchingCubes cubes(context, VolumeDesc{9, 1.0f}, small);
    ADD_FAILURE() << "no error for a buffer of the wrong size";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("small volume"), std::string::npos) << e.what();
  }
  const std::vector<std::uint32_t> voxels(100);
  EXPECT_THROW(kfusion::extract_mesh(context, {8, 1.0f}, voxels), Error);
  EXPECT_THROW(kfusion::marching_cubes_reference(voxels, {8, 1.0f}), Error);
}

}  // namespace
}  // namespace vkslam
