#include "pipelines/kfusion/ply.hpp"

#include <bit>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::kfusion {
namespace {

constexpr const char* kVertexProperties[6] = {"x", "y", "z", "nx", "ny", "nz"};
constexpr std::size_t kVertexBytes = 24;
constexpr std::size_t kFaceBytes = 13;
constexpr std::size_t kMaxHeaderBytes = 4096;

std::string header(std::size_t vertices, std::size_t faces) {
  std::string h = "ply\nformat binary_little_endian 1.0\n";
  h += "comment vkslam marching cubes mesh, metres, volume frame\n";
  h += "element vertex " + std::to_string(vertices) + "\n";
  for (const char* p : kVertexProperties) {
    h += std::string("property float ") + p + "\n";
  }
  h += "element face " + std::to_string(faces) + "\n";
  h += "property list uchar int vertex_indices\nend_header\n";
  return h;
}

void put_u32(std::uint8_t* out, std::uint32_t word) {
  for (int b = 0; b < 4; ++b) {
    out[b] = static_cast<std::uint8_t>((word >> (8 * b)) & 0xFFu);
  }
}

std::uint32_t get_u32(const std::uint8_t* in) {
  return std::uint32_t{in[0]} | (std::uint32_t{in[1]} << 8) | (std::uint32_t{in[2]} << 16) |
         (std::uint32_t{in[3]} << 24);
}

void put_float(std::uint8_t* out, float value) {
  put_u32(out, std::bit_cast<std::uint32_t>(value));
}
float get_float(const std::uint8_t* in) {
  return std::bit_cast<float>(get_u32(in));
}

// The header's lines in order, comments dropped.
std::vector<std::string> header_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("comment", 0) == 0 && (line.size() == 7 || line[7] == ' ')) {
      continue;
    }
    lines.push_back(line);
  }
  return lines;
}

std::size_t parse_count(const std::string& line, const std::string& prefix,
                        const std::string& where) {
  if (line.rfind(prefix, 0) != 0) {
    throw Error(where + ": expected '" + prefix + "<count>' in the header, found '" + line + "'");
  }
  const std::string digits = line.substr(prefix.size());
  if (digits.empty() || digits.size() > 12 ||
      digits.find_first_not_of("0123456789") != std::string::npos) {
    throw Error(where + ": bad count in header line '" + line + "'");
  }
  return static_cast<std::size_t>(std::stoull(digits));
}

}  // namespace

void write_ply(const std::filesystem::path& path, const Mesh& mesh) {
  const std::size_t v = mesh.vertices.size();
  if (v > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw Error(path.string() + ": " + std::to_string(v) +
                " vertices are more than PLY's int indices can address");
  }
  const std::string head = header(v, mesh.triangles.size());
  std::vector<std::uint8_t> bytes(head.size() + v * kVertexBytes +
                                  mesh.triangles.size() * kFaceBytes);
  std::memcpy(bytes.data(), head.data(), head.size());
  std::uint8_t* out = bytes.data() + head.size();
  for (const MeshVertex& vertex : mesh.vertices) {
    for (int i = 0; i < 3; ++i) {
      put_float(out + 4 * i, vertex.position_m[i]);
      put_float(out + 12 + 4 * i, vertex.normal[i]);
    }
    out += kVertexBytes;
  }
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const glm::uvec3& t = mesh.triangles[f];
    out[0] = 3;
    for (int i = 0; i < 3; ++i) {
      if (t[i] >= v) {
        throw Error(path.string() + ": face " + std::to_string(f) + " refers to vertex " +
                    std::to_string(t[i]) + " of " + std::to_string(v));
      }
      put_u32(out + 1 + 4 * i, t[i]);
    }
    out += kFaceBytes;
  }
  util::write_file_atomic(path, bytes);
}

Mesh read_ply(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = util::read_file(path);
  const std::string where = path.string();
  const std::string head(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(std::min(
                                                            bytes.size(), kMaxHeaderBytes)));
  if (head.rfind("ply\n", 0) != 0) {
    throw Error(where + ": not a PLY file (no 'ply' magic line)");
  }
  const std::size_t end = head.find("end_header\n");
  if (end == std::string::npos) {
    throw Error(where + ": header has no end_header line in its first 4096 bytes");
  }
  const std::vector<std::string> lines = header_lines(head.substr(0, end));
  // ply, format, element vertex, 6 properties, element face, the list property.
  if (lines.size() != 11) {
    throw Error(where +
                ": expected the header of a vertex and normal mesh (11 lines besides "
                "comments), found " +
                std::to_string(lines.size()));
  }
  if (lines[1] != "format binary_little_endian 1.0") {
    throw Error(where + ": format '" + lines[1] + "', expected binary_little_endian 1.0");
  }
  const std::size_t vertex_count = parse_count(lines[2], "element vertex ", where);
  for (int i = 0; i < 6; ++i) {
    const std::string expected = std::string("property float ") + kVertexProperties[i];
    if (lines[3 + i] != expected) {
      throw Error(where + ": vertex property '" + lines[3 + i] + "', expected '" + expected + "'");
    }
  }
  const std::size_t face_count = parse_count(lines[9], "element face ", where);
  if (lines[10] != "property list uchar int vertex_indices") {
    throw Error(where + ": face property '" + lines[10] +
                "', expected 'property list uchar int vertex_indices'");
  }
  const std::size_t body = end + std::string("end_header\n").size();
  const std::size_t expected_size = body + vertex_count * kVertexBytes + face_count * kFaceBytes;
  if (bytes.size() != expected_size) {
    throw Error(where + ": " + std::to_string(bytes.size()) + " bytes, expected " +
                std::to_string(expected_size) + " for " + std::to_string(vertex_count) +
                " vertices and " + std::to_string(face_count) + " triangles");
  }
  Mesh mesh;
  mesh.vertices.resize(vertex_count);
  const std::uint8_t* in = bytes.data() + body;
  for (MeshVertex& vertex : mesh.vertices) {
    for (int i = 0; i < 3; ++i) {
      vertex.position_m[i] = get_float(in + 4 * i);
      vertex.normal[i] = get_float(in + 12 + 4 * i);
    }
    in += kVertexBytes;
  }
  mesh.triangles.resize(face_count);
  for (std::size_t f = 0; f < face_count; ++f) {
    if (in[0] != 3) {
      throw Error(where + ": face " + std::to_string(f) + " has " + std::to_string(in[0]) +
                  " vertices, expected a triangle");
    }
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t index = get_u32(in + 1 + 4 * i);
      if (index >= vertex_count) {
        throw Error(where + ": face " + std::to_string(f) + " refers to vertex " +
                    std::to_string(static_cast<std::int32_t>(index)) + " of " +
                    std::to_string(vertex_count));
      }
      mesh.triangles[f][i] = index;
    }
    in += kFaceBytes;
  }
  return mesh;
}

}  // namespace vkslam::kfusion
