#pragma once
// CPU references of ORB's detection, in OpenCV 4.6's exact arithmetic: integers where OpenCV is
// integer (FAST, Harris sums, the intensity centroid) and float in OpenCV's order where it is
// float (the Harris response, fastAtan2), so GPU, reference and OpenCV agree bit for bit.
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipelines/orb/types.hpp"

namespace vkslam::orb {

constexpr float kHarrisK = 0.04f;    // orb.cpp's HARRIS_K
constexpr int kHarrisBlockSize = 7;  // the block computeKeyPoints passes to HarrisResponses

struct FastCorner {
  int x = 0, y = 0;
  int score = 0;  // cornerScore<16>
  bool operator==(const FastCorner&) const = default;
};

// cornerScore<16> at (x, y) of a CV_8UC1 image when it is a FAST-9 corner for `threshold`
// (else 0); (x, y) at least 3 pixels inside.
int fast_score_reference(const cv::Mat& image, int x, int y, int threshold);
// cv::FAST(level, kps, threshold, true) then KeyPointsFilter::runByImageBorder(kps, size, edge),
// in FAST's order (row by row, left to right).
std::vector<FastCorner> fast_reference(const cv::Mat& level, int threshold, int edge);

// scale^4 of HarrisResponses, scale = 1 / (4 * block * 255), in float as OpenCV rounds it.
float harris_scale_sq_sq(int block_size = kHarrisBlockSize);
// HarrisResponses at level pixel (x, y); `bordered` is the level with its border of `border`.
float harris_response_reference(const cv::Mat& bordered, int border, int x, int y);

// The atan2_p1..p7 constants of cv::fastAtan2 as OpenCV rounds them (degrees).
std::array<float, 4> fast_atan2_constants();
// cv::fastAtan2(y, x): degrees in [0, 360).
float fast_atan2_reference(float y, float x);
// IC_Angle at level pixel (x, y) with the circular patch of radius half_patch.
float ic_angle_reference(const cv::Mat& bordered, int border, int x, int y,
                         const std::vector<int>& umax, int half_patch);

// KeyPointsFilter::retainBest's kept set for n: every response >= the n-th largest (all when
// there are at most n; none when n == 0). Returns the cut, or -inf when all are kept.
float retain_best_cut(std::vector<float> responses, int n);

// ORB's detection (cv::ORB::detect with these parameters) on a CV_8UC1 image: keypoints level
// by level, within a level by response (descending), then y, then x.
std::vector<cv::KeyPoint> detect_reference(const cv::Mat& gray, const OrbParams& params);

}  // namespace vkslam::orb
