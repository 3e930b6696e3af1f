#pragma once
// Pyramidal Lucas-Kanade optical flow on the GPU (the flow stage of DS-SLAM's moving-consistency
// check), the same scheme as cv::calcOpticalFlowPyrLK in floating point:
//
//   unpack_gray (x2)    previous, current frame (Host, bytes) -> level 0 of their pyramids (Dram)
//   pyr_down (x2 a level)  level l - 1 -> level l of the same pyramid: cv::pyrDown's 5 x 5
//                       Gaussian and decimation, in float
//   scharr (a level)    previous pyramid -> its gradients (Dram)
//   lk_track            both pyramids, the gradients, the points (Host) -> the tracked points,
//                       found flags and level-0 minimum eigenvalues (Host); one workgroup a point
//
// A pyramid is one buffer: level l (each side half of level l - 1's, rounded up, as pyrDown
// rounds) follows the levels below it, row-major floats in [0, 255]. The levels used are those up
// to `max_level` whose sides are at least the window (as cv::buildOpticalFlowPyramid caps them).
//
// Where it differs from OpenCV (whose results it is compared with, not bit-matched): the
// pyramids are not rounded to bytes, the interpolation is in float instead of 14-bit fixed
// point, window samples outside a level take the nearest edge pixel instead of a reflected one,
// and the eigenvalue test is in grey levels: `min_eigen` is cv's minEigThreshold times 1024 (its
// gradients are 32 times these, its sums scaled by 2^-20).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "vk/context.hpp"
#include "vk/graph.hpp"
#include "vk/kernel.hpp"

namespace vkslam::flow {

struct LkParams {
  int window = 21;                 // pixels a side, odd or even (cv's winSize)
  int max_level = 3;               // levels above the image (cv's maxLevel)
  int max_iterations = 30;         // per level (cv's TermCriteria COUNT)
  double epsilon = 0.01;           // a step under this many pixels ends a level (cv's EPS)
  double min_eigen = 1e-4 * 1024;  // per window sample, grey levels^2 per pixel^2
};

struct ImageSize {
  int width = 0;
  int height = 0;
};

// Throws vkslam::Error naming the bad parameter.
void check_params(const LkParams& params);
// The pyramid's levels, the image included: 1 + the levels up to max_level whose sides stay at
// least the window.
int pyramid_levels(ImageSize image, const LkParams& params);
// Level l's size and its first float in a pyramid buffer.
struct LevelPlace {
  ImageSize size;
  std::size_t offset = 0;
};
std::vector<LevelPlace> pyramid_layout(ImageSize image, int levels);

// The kernels (bindings in the order the shaders declare them).
vk::KernelDesc unpack_gray_desc(ImageSize image);
vk::KernelDesc pyr_down_desc();
vk::KernelDesc scharr_desc();
vk::KernelDesc lk_track_desc(ImageSize image, int levels, const LkParams& params);

struct PyrDownPush {
  std::uint32_t src_width, src_height, src_offset;
  std::uint32_t dst_width, dst_height, dst_offset;
};
static_assert(sizeof(PyrDownPush) == 24);

struct ScharrPush {
  std::uint32_t width, height, offset;
};
static_assert(sizeof(ScharrPush) == 12);

// One tracked point, as lk_track writes it.
struct Track {
  float x = 0, y = 0;
  std::uint32_t found = 0;
  float min_eigen = 0;
};
static_assert(sizeof(Track) == 16);

struct FlowResult {
  std::vector<cv::Point2f> tracked;  // per input point, in the current frame
  std::vector<std::uint8_t> found;   // 1 where tracked (cv's status)
  std::vector<float> min_eigen;      // at level 0; 0 where the point was lost above it
};

class PyramidalLk {
 public:
  // Frames of `image` size; at most `max_points` points a call. Throws vkslam::Error on bad
  // sizes or parameters.
  PyramidalLk(vk::Context& context, ImageSize image, std::size_t max_points, LkParams params = {});
  ~PyramidalLk();
  PyramidalLk(const PyramidalLk&) = delete;
  PyramidalLk& operator=(const PyramidalLk&) = delete;

  // Tracks `points` of `previous` into `current` (CV_8UC1, the configured size). Throws
  // vkslam::Error on a wrong image or too many points.
  FlowResult track(const cv::Mat& previous, const cv::Mat& current,
                   const std::vector<cv::Point2f>& points);

  ImageSize image_size() const { return image_; }
  std::size_t max_points() const { return max_points_; }
  const LkParams& params() const { return params_; }
  int levels() const { return levels_; }
  const vk::Graph& graph() const;
  // The last call's pyramids and gradients, level by level (CV_32FC1, CV_32FC2), for tests.
  std::vector<cv::Mat> previous_pyramid() const;
  std::vector<cv::Mat> current_pyramid() const;
  std::vector<cv::Mat> gradients() const;
  // Fills every buffer the graph writes with `word`, so a test sees what a run did not write.
  void poison_outputs(std::uint32_t word);

 private:
  struct Impl;
  ImageSize image_;
  std::size_t max_points_;
  LkParams params_;
  int levels_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkslam::flow
