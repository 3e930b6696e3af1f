// The TSDF volume file (docs/formats.md): the input is volume.tsdf. Read, and written back and
// read again (what is read must be what was written).
#include <cstdlib>

#include "fuzz_support.hpp"
#include "pipelines/kfusion/volume_file.hpp"
#include "util/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vkslam::kfusion;
  const std::filesystem::path file = vkslam::fuzz::scratch_dir() / "volume.tsdf";
  vkslam::fuzz::write_bytes(file, vkslam::fuzz::as_text(data, size));
  VolumeFile volume;
  try {
    volume = read_volume_file(file);
  } catch (const vkslam::Error&) {
    return 0;
  }
  const std::filesystem::path again = vkslam::fuzz::scratch_dir() / "again.tsdf";
  write_volume_file(again, volume);
  const VolumeFile back = read_volume_file(again);
  if (back.voxels != volume.voxels || back.volume.resolution != volume.volume.resolution) {
    std::abort();
  }
  return 0;
}
