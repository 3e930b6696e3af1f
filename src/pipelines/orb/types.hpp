#pragma once
// ORB's parameters with cv::ORB's defaults and meanings, the pyramid geometry OpenCV 4.6's
// orb.cpp derives from them (level scales and sizes, the border, the features per level, the
// circular patch's row ends) and the keypoint records the GPU writes.
#include <cstdint>
#include <vector>

namespace vkslam::orb {

enum class ScoreType : std::uint32_t { Harris = 0, Fast = 1 };  // cv::ORB::HARRIS_SCORE, FAST_SCORE

// cv::ORB::create's parameters, same names, defaults and meanings.
struct OrbParams {
  int nfeatures = 500;
  float scale_factor = 1.2f;
  int nlevels = 8;
  int edge_threshold = 31;  // keypoints closer than this to a level's edge are dropped
  int first_level = 0;      // the level the input image is (levels before it are upsampled)
  int wta_k = 2;            // the descriptor's; kept here so the one struct describes cv::ORB
  ScoreType score = ScoreType::Harris;
  int patch_size = 31;  // the orientation patch's and descriptor's diameter
  int fast_threshold = 20;
};

// Throws vkslam::Error with one line naming the bad parameter (OpenCV asserts on the same ones).
void check_params(const OrbParams& params);

struct LevelSize {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  bool operator==(const LevelSize&) const = default;
};

// The level scale, as OpenCV's getScale: (float) pow((double) scale_factor, level - first_level).
float level_scale(const OrbParams& params, int level);
// Level sizes: cvRound(cols / scale), cvRound(rows / scale) in float, as detectAndCompute.
std::vector<LevelSize> level_sizes(const OrbParams& params, LevelSize image);
// The border every level image carries on each side (reflect-101), as detectAndCompute:
// max(edge_threshold, max(ceil(patch_size / 2 * sqrt 2), 4)) + 1.
int level_border(const OrbParams& params);
// Features to keep per level: OpenCV's geometric series in float, cvRound per level, the last
// level the remainder (never negative).
std::vector<int> features_per_level(const OrbParams& params);
// The end of each row of the circular patch of radius patch_size / 2 (OpenCV's umax), made
// symmetric as OpenCV does; patch_size / 2 + 2 entries.
std::vector<int> patch_row_ends(int patch_size);

// One level image in its own buffer: bytes, row-major, `stride` bytes a row (a multiple of 4, so
// a row starts on a word), rows = height + 2 * border. The interior pixel (x, y) is the byte at
// (y + border) * stride + x + border; the border ring of `border` pixels a side is the interior
// reflected as cv::BORDER_REFLECT_101; bytes past width + 2 * border in a row are zero. In the
// shaders the buffer is uint[], byte i in bits 8 * (i % 4) of word i / 4 (little-endian bytes).
struct LevelLayout {
  LevelSize size;            // the interior
  std::uint32_t border = 0;  // pixels a side
  std::uint32_t stride = 0;  // bytes a row
  std::uint32_t rows = 0;    // height + 2 * border
  float scale = 1;           // level_scale
  std::uint32_t bytes() const { return stride * rows; }
  std::uint32_t offset(std::uint32_t x, std::uint32_t y) const {  // of interior pixel (x, y)
    return (y + border) * stride + x + border;
  }
};
std::vector<LevelLayout> level_layouts(const OrbParams& params, LevelSize image);

// A FAST candidate of one level as the GPU keeps it (16 bytes, std430 uvec4):
//   xy:     x | y << 16, integer coordinates of the level's interior
//   fast:   the FAST score (cornerScore<16>) + 1
//   harris: the Harris response as orderable_key (0: not scored, cut by the FAST retainBest)
struct GpuCandidate {
  std::uint32_t xy;
  std::uint32_t fast;
  std::uint32_t harris;
  std::uint32_t unused;
};
static_assert(sizeof(GpuCandidate) == 16);

// A kept keypoint as the GPU writes it for the host (16 bytes, std430 uvec4):
//   xy:       as above, level coordinates
//   response: float bits: the Harris response (ScoreType::Harris) or the FAST score (Fast)
//   angle:    float bits: degrees in [0, 360), as cv::fastAtan2
//   level:    the pyramid level (cv::KeyPoint::octave)
struct GpuKeypoint {
  std::uint32_t xy;
  std::uint32_t response;
  std::uint32_t angle;
  std::uint32_t level;
};
static_assert(sizeof(GpuKeypoint) == 16);

// Maps a float to a uint whose unsigned order is the float's order (for radix selection).
std::uint32_t orderable_key(float value);
float from_orderable_key(std::uint32_t key);

}  // namespace vkslam::orb
