#include "slam/datasets/image_io.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::slam {
namespace {

std::uint32_t big_endian_u32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

// Drops a PNG's iCCP chunks in place. vkslam takes every image as sRGB, and libpng prints a
// warning on stderr for each profile it finds wrong (python3-skimage's astronaut.png has one). A
// chunk is its 4-byte length, 4-byte type, data and 4-byte CRC; the walk stops at a chunk that
// runs off the end, and leaves it for the decoder to refuse.
void drop_colour_profiles(std::vector<std::uint8_t>& png) {
  static constexpr std::uint8_t kProfile[4] = {'i', 'C', 'C', 'P'};
  std::size_t at = 8;
  while (at + 12 <= png.size()) {
    const std::size_t length = big_endian_u32(png.data() + at);
    if (length > png.size() - at - 12) {
      return;
    }
    const auto chunk = png.begin() + static_cast<std::ptrdiff_t>(at);
    if (std::equal(kProfile, kProfile + 4, chunk + 4)) {
      png.erase(chunk, chunk + static_cast<std::ptrdiff_t>(12 + length));
    } else {
      at += 12 + length;
    }
  }
}

}  // namespace

cv::Mat read_image(const std::filesystem::path& path, int flags) {
  std::vector<std::uint8_t> bytes = util::read_file(path);
  // A PNG ends with its IEND chunk. Checking first gives a clearer message for a truncated file,
  // and keeps libpng from printing its own complaint on stderr.
  static constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static constexpr std::uint8_t kPngEnd[12] = {0,   0,   0,    0,    'I',  'E',
                                               'N', 'D', 0xae, 0x42, 0x60, 0x82};
  const bool png = bytes.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, bytes.begin());
  if (png && (bytes.size() < 8 + 12 || !std::equal(kPngEnd, kPngEnd + 12, bytes.end() - 12))) {
    throw Error(path.string() + ": not a readable image (truncated PNG: no IEND chunk at the end)");
  }
  if (png) {
    drop_colour_profiles(bytes);
  }
  cv::Mat image;
  if (!bytes.empty()) {
    image = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1,
                                 const_cast<std::uint8_t*>(bytes.data())),
                         flags);
  }
  if (image.empty()) {
    throw Error(path.string() + ": not a readable image (truncated or corrupt?)");
  }
  return image;
}

void write_png(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes)) {
    throw Error(path.string() + ": cannot encode a " + describe_mat_type(image) + " image as PNG");
  }
  util::write_file_atomic(path, bytes);
}

std::string describe_mat_type(const cv::Mat& image) {
  if (image.empty()) {
    return "empty";
  }
  const char* depth = "?";
  switch (image.depth()) {
    case CV_8U:
      depth = "8-bit";
      break;
    case CV_8S:
      depth = "8-bit signed";
      break;
    case CV_16U:
      depth = "16-bit";
      break;
    case CV_16S:
      depth = "16-bit signed";
      break;
    case CV_32S:
      depth = "32-bit integer";
      break;
    case CV_32F:
      depth = "32-bit float";
      break;
    case CV_64F:
      depth = "64-bit float";
      break;
    default:
      break;
  }
  return std::string(depth) + " " + std::to_string(image.channels()) + "-channel";
}

std::string folder_name(const std::filesystem::path& folder) {
  const std::filesystem::path normal = folder.lexically_normal();
  return normal.has_filename() ? normal.filename().string()
                               : normal.parent_path().filename().string();
}

std::string describe_size(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace vkslam::slam
