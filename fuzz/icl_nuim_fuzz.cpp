// An ICL-NUIM folder: the input is scene_00_0000.depth, scene_00_0000.txt, intrinsics.txt,
// scene_00_0001.depth and scene_00_0001.txt (cut as fuzz_support.hpp says), beside fixed 8x6
// colour images scene_00_0000.png and scene_00_0001.png. Opened as a folder, every frame loaded;
// and each camera file read on its own and turned into a pose.
#include <opencv2/imgcodecs.hpp>

#include "fuzz_support.hpp"
#include "slam/datasets/icl_nuim.hpp"
#include "util/error.hpp"

namespace {
namespace fs = std::filesystem;

const fs::path& folder() {
  static const fs::path dir = [] {
    const fs::path d = vkslam::fuzz::scratch_dir() / "iclnuim";
    fs::create_directories(d);
    for (const char* png : {"scene_00_0000.png", "scene_00_0001.png"})
      cv::imwrite((d / png).string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30)));
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vkslam::slam;
  const fs::path& dir = folder();
  vkslam::fuzz::write_parts(dir, vkslam::fuzz::as_text(data, size),
                            {"scene_00_0000.depth", "scene_00_0000.txt", "intrinsics.txt",
                             "scene_00_0001.depth", "scene_00_0001.txt"});
  try {
    IclNuimDataset dataset(dir);
    for (std::size_t i = 0; i < dataset.size(); ++i) {
      (void)dataset.frame(i);
    }
  } catch (const vkslam::Error&) {
  }
  for (const char* camera : {"scene_00_0000.txt", "scene_00_0001.txt"}) {
    try {
      (void)povray_camera_pose(read_povray_camera(dir / camera));
    } catch (const vkslam::Error&) {
    }
  }
  return 0;
}
