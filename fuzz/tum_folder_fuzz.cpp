// A TUM RGB-D folder: the input is its lists (rgb.txt, depth.txt, associations.txt,
// groundtruth.txt, intrinsics.txt, mask.txt, mask_id.txt; see fuzz_support.hpp for the cut),
// beside fixed images the lists may name: rgb/a.png, depth/a.png, mask/a.png, mask_id/a.png (8x6,
// of their kinds), depth/small.png (4x3), depth/u8.png (8-bit) and rgb/bad.png (not an image).
// The folder is opened and every frame (at most 16) loaded.
#include <opencv2/imgcodecs.hpp>

#include "fuzz_support.hpp"
#include "slam/datasets/tum_rgbd.hpp"
#include "util/error.hpp"

namespace {
namespace fs = std::filesystem;

const fs::path& folder() {
  static const fs::path dir = [] {
    const fs::path d = vkslam::fuzz::scratch_dir() / "tum";
    for (const char* sub : {"rgb", "depth", "mask", "mask_id"})
      fs::create_directories(d / sub);
    cv::imwrite((d / "rgb/a.png").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30)));
    cv::imwrite((d / "depth/a.png").string(), cv::Mat(6, 8, CV_16UC1, cv::Scalar(5000)));
    cv::imwrite((d / "mask/a.png").string(), cv::Mat(6, 8, CV_8UC1, cv::Scalar(255)));
    cv::imwrite((d / "mask_id/a.png").string(), cv::Mat(6, 8, CV_8UC1, cv::Scalar(1)));
    cv::imwrite((d / "depth/small.png").string(), cv::Mat(3, 4, CV_16UC1, cv::Scalar(5000)));
    cv::imwrite((d / "depth/u8.png").string(), cv::Mat(6, 8, CV_8UC1, cv::Scalar(7)));
    vkslam::fuzz::write_bytes(d / "rgb/bad.png", "\x89PNG\r\n\x1a\n not really");
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path& dir = folder();
  vkslam::fuzz::write_parts(dir, vkslam::fuzz::as_text(data, size),
                            {"rgb.txt", "depth.txt", "associations.txt", "groundtruth.txt",
                             "intrinsics.txt", "mask.txt", "mask_id.txt"});
  try {
    vkslam::slam::TumRgbdDataset dataset(dir);
    for (std::size_t i = 0; i < dataset.size() && i < 16; ++i) {
      (void)dataset.frame(i);
    }
    (void)dataset.intrinsics();
  } catch (const vkslam::Error&) {
  }
  return 0;
}
