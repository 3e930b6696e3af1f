#include "cli/keypoints_file.hpp"

#include <cctype>
#include <filesystem>
#include <string_view>

#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::cli {
namespace fs = std::filesystem;

namespace {

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == ':' ||
         c == '.';
}

// Whether an XML declaration (`<?xml name="value" ...?>`) is well formed. OpenCV 4.6's
// FileStorage XML parser dereferences null on some malformed ones (found by fuzz_orb_keypoints:
// fuzz/corpus/orb_keypoints/regression-xml-declaration), so they are refused before it reads them.
bool xml_declaration_well_formed(std::string_view text) {
  std::size_t i = std::string_view("<?xml").size();
  while (true) {
    const std::size_t start = i;
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
      ++i;
    if (text.substr(i, 2) == "?>")
      return true;
    if (i == start)
      return false;  // attributes are separated by white space
    const std::size_t name = i;
    while (i < text.size() && is_name_char(text[i]))
      ++i;
    if (i == name || i + 1 >= text.size() || text[i] != '=' ||
        (text[i + 1] != '"' && text[i + 1] != '\''))
      return false;
    const char quote = text[i + 1];
    const std::size_t close = text.find(quote, i + 2);
    if (close == std::string_view::npos ||
        text.substr(i + 2, close - i - 2).find_first_of("<>\r\n") != std::string_view::npos)
      return false;
    i = close + 1;
  }
}

}  // namespace

std::vector<cv::KeyPoint> read_keypoints(const std::string& path) {
  if (!fs::is_regular_file(path)) {
    throw Error(path + ": no such keypoints file");
  }
  const std::string text = util::read_text(path);
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text.compare(first, 5, "<?xml") == 0 &&
      !xml_declaration_well_formed(std::string_view(text).substr(first))) {
    throw Error(path + ": a malformed XML declaration (expected <?xml version=\"1.0\"?>)");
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
