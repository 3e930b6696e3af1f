#include "cli/keypoints_file.hpp"

#include <filesystem>

#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::cli {
namespace fs = std::filesystem;

std::vector<cv::KeyPoint> read_keypoints(const std::string& path) {
  if (!fs::is_regular_file(path)) {
    throw Error(path + ": no such keypoints file");
  }
  std::vector<cv::KeyPoint> keypoints;
  try {
    cv::FileStorage storage(path, cv::FileStorage::READ);
    if (!storage.isOpened()) {
      throw Error(path + ": not an OpenCV FileStorage file (YAML, XML or JSON)");
    }
    const cv::FileNode node = storage["keypoints"];
    if (node.empty()) {
      throw Error(path + ": no 'keypoints' entry");
    }
    cv::read(node, keypoints);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot read its keypoints (" + e.err + ")");
  }
  return keypoints;
}

// OUT.yml as cv::FileStorage writes it (the format follows the extension), written whole.
void write_features(const std::string& path, const std::vector<cv::KeyPoint>& keypoints,
                    const cv::Mat& descriptors) {
  const std::string extension = fs::path(path).extension().string();
  if (extension != ".yml" && extension != ".yaml" && extension != ".xml" && extension != ".json") {
    throw Error(path + ": the output must end in .yml, .yaml, .xml or .json (cv::FileStorage)");
  }
  cv::FileStorage storage(extension, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  cv::write(storage, "keypoints", keypoints);
  storage << "descriptors" << descriptors;
  util::write_text_atomic(path, storage.releaseAndGetString());
}

}  // namespace vkslam::cli
