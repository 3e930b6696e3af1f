#pragma once
// PNG reading and writing with vkslam's error messages and atomic writes (internal to the readers).
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

namespace vkslam::slam {

// Decodes an image file with cv::imdecode `flags`, a PNG without its colour profiles (images are
// taken as sRGB). Throws vkslam::Error naming the file if it is missing or not a decodable image.
cv::Mat read_image(const std::filesystem::path& path, int flags);

// Encodes `image` as PNG and writes it atomically.
void write_png(const std::filesystem::path& path, const cv::Mat& image);

// "16-bit 1-channel", for messages about a Mat of the wrong kind.
std::string describe_mat_type(const cv::Mat& image);

// The last component of a folder path, also when it ends in a slash.
std::string folder_name(const std::filesystem::path& folder);

// "640x480"
std::string describe_size(int width, int height);

}  // namespace vkslam::slam
