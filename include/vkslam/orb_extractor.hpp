#pragma once
// vkslam::OrbExtractor: ORB features (FAST corners ranked by Harris, oriented by the intensity
// centroid, rotated BRIEF descriptors over an image pyramid) on Vulkan compute graphs, a drop-in
// for cv::ORB: same parameters, same defaults, and the same keypoints and descriptors as
// cv::ORB::detectAndCompute on the same image (OpenCV 4.6's algorithm), though not necessarily
// in the same order within the vector. The pipeline's tests ask for at least 95% of the
// keypoints in common and 99.5% of their descriptors identical; on OpenCV's sample photographs
// and vkslam's synthetic frames all are.
//
// Units: pixels of the full-resolution image (level 0) for keypoint positions and sizes, degrees
// in [0, 360) for angles (clockwise in image coordinates, as OpenCV), octave = pyramid level.
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vkslam/context.hpp"
#include "vkslam/error.hpp"
#include "vkslam/graph.hpp"

namespace vkslam {

namespace orb {
class OrbExtractor;
}

// cv::ORB::create's parameters, with its names (in snake case), defaults and meanings.
struct OrbExtractorParams {
  int nfeatures = 500;        // the most keypoints kept, shared among the levels geometrically
  float scale_factor = 1.2f;  // pyramid decimation ratio, > 1
  int nlevels = 8;            // pyramid levels, >= 1
  int edge_threshold = 31;    // border in pixels where no keypoint is detected, >= 0
  int first_level = 0;        // the level the input image is; levels before it are upsampled
  int wta_k = 2;              // points per BRIEF comparison: only 2 is supported
  bool fast_score = false;    // rank by FAST score (cv::ORB::FAST_SCORE) instead of Harris
  int patch_size = 31;        // orientation patch and descriptor diameter: only 31 is supported
  int fast_threshold = 20;    // FAST intensity threshold, 0..255
};

struct OrbFeatureSet {
  std::vector<cv::KeyPoint> keypoints;  // as cv::ORB: pt, size, angle, response, octave
  cv::Mat descriptors;                  // keypoints.size() x 32, CV_8U: 256-bit descriptors
};

class OrbExtractor {
 public:
  // For 8-bit grey images of width x height pixels, on `context` (which must outlive this
  // object). Throws vkslam::Error naming the bad parameter (the ones cv::ORB asserts on), for
  // wta_k other than 2 or patch_size other than 31, or for an image too small for the pyramid.
  OrbExtractor(Context& context, std::uint32_t width, std::uint32_t height,
               const OrbExtractorParams& params = {});
  ~OrbExtractor();
  OrbExtractor(const OrbExtractor&) = delete;
  OrbExtractor& operator=(const OrbExtractor&) = delete;

  // Detects and describes, as cv::ORB::detectAndCompute(image, noArray(), ...). `image` is
  // CV_8UC1 of the size given at construction; a CV_8UC3 (BGR) or CV_8UC4 (BGRA) image is
  // converted to grey first, as cv::cvtColor does. Throws vkslam::Error for another size or type.
  OrbFeatureSet detect_and_compute(const cv::Mat& image);
  // Describes the given keypoints, as cv::ORB::compute: keypoints it cannot describe (too near
  // a level's edge, an octave the pyramid lacks) are removed from `keypoints`. Returns the
  // keypoints.size() x 32 CV_8U descriptors, row i for keypoints[i].
  cv::Mat compute(const cv::Mat& image, std::vector<cv::KeyPoint>& keypoints);

  const OrbExtractorParams& params() const { return params_; }
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  // GPU time of the latest detect_and_compute or compute in milliseconds (0 without
  // timestamps).
  double last_gpu_ms() const;
  // The detection and description graphs with their per-node times and traffic so far.
  std::vector<GraphInfo> graphs() const;

 private:
  OrbExtractorParams params_;
  std::uint32_t width_, height_;
  std::unique_ptr<orb::OrbExtractor> impl_;
};

}  // namespace vkslam
