// The keypoints input of `vkslam orb --keypoints` (OpenCV FileStorage YAML, XML or JSON with a
// 'keypoints' list): read, then filtered and turned into the descriptor kernel's records as
// OrbExtractor::compute does for a 64x48 image with OpenCV ORB's defaults (host side only).
#include "cli/keypoints_file.hpp"
#include "fuzz_support.hpp"
#include "pipelines/orb/descriptor.hpp"
#include "util/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vkslam;
  static const orb::PackedPyramid layout = orb::opencv_levels({64, 48}, 8, 1.2f, 31, 31);
  const std::filesystem::path file = fuzz::scratch_dir() / "keypoints.yml";
  fuzz::write_bytes(file, fuzz::as_text(data, size));
  try {
    const std::vector<cv::KeyPoint> keypoints = cli::read_keypoints(file.string());
    for (const cv::KeyPoint& k : keypoints) {
      const float border = 31.f;
      if (k.pt.x >= border && k.pt.x < 64.f - border && k.pt.y >= border && k.pt.y < 48.f - border)
        (void)orb::rbrief_keypoint(k, layout);
    }
  } catch (const Error&) {
  }
  return 0;
}
