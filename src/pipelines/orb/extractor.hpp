#pragma once
// The whole ORB extractor, a drop-in for cv::ORB's detectAndCompute with the same parameters:
// the detection graph (detector.hpp: pyramid, FAST, Harris, the per-level budget, orientation)
// then the description graph (descriptor.hpp: the levels packed into one buffer, the 7x7 sigma 2
// blur, rotated BRIEF). Between the two the host reads the kept keypoints back, orders them as
// cv::ORB does and turns each angle into the cos/sin pair the rBRIEF kernel rotates by (GPU
// trigonometry would not round as OpenCV's does).
//
// The seed's two cooperating paths map onto the two graphs: FAST detection, then blur,
// orientation and descriptor; the levels travel between them as one packed Dram buffer that
// copy nodes fill from the pyramid's level buffers.
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipelines/orb/descriptor.hpp"
#include "pipelines/orb/detector.hpp"
#include "pipelines/orb/types.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"

namespace vkslam::orb {

struct OrbFeatures {
  std::vector<cv::KeyPoint> keypoints;  // level-0 coordinates, as cv::ORB returns them
  cv::Mat descriptors;                  // keypoints.size() x 32, CV_8U
};

// The GPU time of the latest extract() or compute(), per kernel (the nodes of each kernel
// summed over levels) and in all, from timestamps; empty where the device has none.
struct OrbTimings {
  std::map<std::string, double> kernel_ms;
  double gpu_ms = 0;
};

class OrbExtractor {
 public:
  // For images of `image` size, 8-bit grey. Throws vkslam::Error on bad parameters (naming
  // them), WTA_K other than 2 or a patch size other than 31 (the learned pattern's).
  OrbExtractor(vk::Context& context, const OrbParams& params, LevelSize image);
  ~OrbExtractor();
  OrbExtractor(const OrbExtractor&) = delete;
  OrbExtractor& operator=(const OrbExtractor&) = delete;

  // Detects and describes, as cv::ORB::detectAndCompute(gray, noArray(), keypoints, descriptors).
  // Throws vkslam::Error for an image of the wrong size or type.
  OrbFeatures extract(const cv::Mat& gray);
  // Describes the given keypoints (level-0 coordinates; octave picks the level, angle the
  // rotation), as cv::ORB::compute: keypoints it cannot describe (too near a level's edge, an
  // octave the pyramid lacks) are removed from `keypoints`, as OpenCV removes them.
  cv::Mat compute(const cv::Mat& gray, std::vector<cv::KeyPoint>& keypoints);

  const OrbParams& params() const { return detector_.params(); }
  LevelSize image_size() const { return image_; }
  const OrbTimings& last_timings() const { return timings_; }
  // The detection graph and the description graph, for reports.
  std::vector<const vk::Graph*> graphs() const;

 private:
  cv::Mat describe(std::vector<cv::KeyPoint>& keypoints);
  void collect_timings();

  LevelSize image_;
  OrbDetector detector_;
  OrbDescriptor descriptor_;
  vk::Graph describe_graph_;
  OrbTimings timings_;
};

}  // namespace vkslam::orb
