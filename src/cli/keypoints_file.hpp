#pragma once
// The keypoints and descriptors files of `vkslam orb`: OpenCV FileStorage (YAML, XML or JSON, by
// the extension) with a 'keypoints' list as cv::write writes it and a 'descriptors' matrix.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vkslam::cli {

// The 'keypoints' list of a FileStorage file. Throws vkslam::Error naming the file for a missing
// file, one FileStorage cannot parse, no 'keypoints' entry, or entries that are not keypoints.
std::vector<cv::KeyPoint> read_keypoints(const std::string& path);

// Written whole (atomically). Throws vkslam::Error for an extension FileStorage does not write.
void write_features(const std::string& path, const std::vector<cv::KeyPoint>& keypoints,
                    const cv::Mat& descriptors);

}  // namespace vkslam::cli
