#pragma once
// Triangle meshes as PLY (Greg Turk's polygon file format), binary little-endian:
//
//   ply
//   format binary_little_endian 1.0
//   comment vkslam marching cubes mesh, metres, volume frame
//   element vertex <V>
//   property float x / y / z / nx / ny / nz        (one line each)
//   element face <F>
//   property list uchar int vertex_indices
//   end_header
//
// then V records of 6 floats (24 bytes) and F records of a uchar 3 and 3 int32 (13 bytes).
#include <filesystem>

#include "pipelines/kfusion/marching_cubes.hpp"

namespace vkslam::kfusion {

// Writes atomically (a temporary sibling renamed into place). Throws vkslam::Error naming the
// path when it cannot write, or when an index does not fit the format's int.
void write_ply(const std::filesystem::path& path, const Mesh& mesh);

// Reads what write_ply writes (comments anywhere in the header are allowed; nothing else
// differs). Throws vkslam::Error naming the path and what is wrong: magic, format, an element or
// property it does not expect, a face that is not a triangle, an index out of range, the size.
Mesh read_ply(const std::filesystem::path& path);

}  // namespace vkslam::kfusion
