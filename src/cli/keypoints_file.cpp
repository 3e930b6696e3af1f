#include "cli/keypoints_file.hpp"

#include <cctype>
#include <filesystem>
#include <string_view>

#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::cli {
namespace fs = std::filesystem;

namespace {

// Whether every attribute in the tags of an XML text has a quoted value (`name="v"`). OpenCV
// 4.6's FileStorage XML parser dereferences null on an unquoted one (found by
// fuzz_orb_keypoints: fuzz/corpus/orb_keypoints/regression-xml-*), so such files are refused
// before it reads them.
bool xml_attributes_quoted(std::string_view text) {
  bool in_tag = false;
  char quote = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote) {
      quote = c == quote ? 0 : quote;
    } else if (!in_tag) {
      if (text.substr(i, 4) == "<!--") {
        const std::size_t end = text.find("-->", i + 4);
        if (end == std::string_view::npos)
          return true;  // OpenCV reports an unclosed comment itself
        i = end + 2;
      } else {
        in_tag = c == '<';
      }
    } else if (c == '>') {
      in_tag = false;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '=') {
      if (i + 1 >= text.size() || (text[i + 1] != '"' && text[i + 1] != '\''))
        return false;
    }
  }
  return true;
}

}  // namespace

std::vector<cv::KeyPoint> read_keypoints(const std::string& path) {
  if (!fs::is_regular_file(path)) {
    throw Error(path + ": no such keypoints file");
  }
  const std::string text = util::read_text(path);
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '<' && !xml_attributes_quoted(text)) {
    throw Error(path + ": malformed XML (an attribute without a quoted value)");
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
