#pragma once
// RGB-D sequences from disk, whatever their format: TUM RGB-D folders, ICL-NUIM folders in the
// POV-Ray native format, and SLAMBench .raw files. Every reader checks its input when opened and
// when a frame is loaded, and throws vkslam::Error naming the file and the line or byte offset.
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace vkslam::slam {

// Pinhole intrinsics in pixels, for the camera convention x right, y down, z forward.
struct Intrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  int width = 0;
  int height = 0;
};

// ICL-NUIM's camera (481.2, 480, 319.5, 239.5 at 640x480), also the synthetic world's default.
Intrinsics icl_nuim_intrinsics();

// intrinsics.txt: '#' comments, then one line `fx fy cx cy width height`.
Intrinsics read_intrinsics_file(const std::filesystem::path& path);
std::string format_intrinsics_file(const Intrinsics& intrinsics);

struct RgbdFrame {
  double timestamp = 0.0;      // seconds: that of the depth image
  double rgb_timestamp = 0.0;  // seconds: that of the colour image (equal where there is one clock)
  cv::Mat depth_m;             // CV_32FC1, metres along the optical axis (z), 0 = no data
  cv::Mat rgb;                 // CV_8UC3, in OpenCV's BGR order
  cv::Mat mask;                // CV_8UC1, 255 = person, 0 = not; empty if the dataset has none
  cv::Mat person_id;           // CV_8UC1, 0 = none, k = person k; empty if the dataset has none
  std::optional<Eigen::Isometry3d> T_world_camera;  // ground truth, where the dataset has it
};

class Dataset {
 public:
  virtual ~Dataset() = default;
  virtual std::string name() const = 0;
  virtual std::size_t size() const = 0;
  // Loads frame i (0 <= i < size()). Throws vkslam::Error for a missing or corrupt frame file.
  virtual RgbdFrame frame(std::size_t i) const = 0;
  // The camera, where the dataset states it or its format implies it.
  virtual std::optional<Intrinsics> intrinsics() const = 0;
};

// Opens a TUM RGB-D folder (rgb.txt or associations.txt inside), an ICL-NUIM folder
// (scene_00_0000.depth inside) or a SLAMBench .raw file, by what `path` holds.
std::unique_ptr<Dataset> open_dataset(const std::filesystem::path& path);
// The same with the format named: "tum", "iclnuim", "raw", or "auto" (by what `path` holds).
std::unique_ptr<Dataset> open_dataset(const std::filesystem::path& path, const std::string& format);

}  // namespace vkslam::slam
