// PLY meshes as vkslam writes and reads them: the input is mesh.ply. Read, and written back and
// read again (what is read must be what was written).
#include <cstdlib>
#include <cstring>

#include "fuzz_support.hpp"
#include "pipelines/kfusion/ply.hpp"
#include "util/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vkslam::kfusion;
  const std::filesystem::path file = vkslam::fuzz::scratch_dir() / "mesh.ply";
  vkslam::fuzz::write_bytes(file, vkslam::fuzz::as_text(data, size));
  Mesh mesh;
  try {
    mesh = read_ply(file);
  } catch (const vkslam::Error&) {
    return 0;
  }
  const std::filesystem::path again = vkslam::fuzz::scratch_dir() / "again.ply";
  write_ply(again, mesh);
  const Mesh back = read_ply(again);
  if (back.vertices.size() != mesh.vertices.size() || back.triangles != mesh.triangles ||
      std::memcmp(back.vertices.data(), mesh.vertices.data(),
                  mesh.vertices.size() * sizeof(MeshVertex)) != 0) {
    std::abort();
  }
  return 0;
}
