#include "pipelines/orb/types.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "util/error.hpp"

namespace vkslam::orb {

void check_params(const OrbParams& p) {
  auto fail = [](const std::string& what) { throw Error("ORB parameters: " + what); };
  if (p.nfeatures < 0) {
    fail("nfeatures " + std::to_string(p.nfeatures) + " is negative");
  }
  if (!(p.scale_factor > 1.0f) || !std::isfinite(p.scale_factor)) {
    fail("scale_factor " + std::to_string(p.scale_factor) + " must be greater than 1");
  }
  if (p.nlevels < 1 || p.nlevels > 32) {
    fail("nlevels " + std::to_string(p.nlevels) + " is out of range (1..32)");
  }
  if (p.edge_threshold < 0) {
    fail("edge_threshold " + std::to_string(p.edge_threshold) + " is negative");
  }
  if (p.first_level < 0 || p.first_level >= p.nlevels) {
    fail("first_level " + std::to_string(p.first_level) + " must be in 0..nlevels-1");
  }
  if (p.wta_k != 2 && p.wta_k != 3 && p.wta_k != 4) {
    fail("wta_k " + std::to_string(p.wta_k) + " must be 2, 3 or 4");
  }
  if (p.patch_size < 2 || p.patch_size > 255) {
    fail("patch_size " + std::to_string(p.patch_size) + " is out of range (2..255)");
  }
  if (p.fast_threshold < 0 || p.fast_threshold > 255) {
    fail("fast_threshold " + std::to_string(p.fast_threshold) + " is out of range (0..255)");
  }
  if (p.score != ScoreType::Harris && p.score != ScoreType::Fast) {
    fail("unknown score type");
  }
}

float level_scale(const OrbParams& params, int level) {
  return static_cast<float>(std::pow(static_cast<double>(params.scale_factor),
                                     static_cast<double>(level - params.first_level)));
}

std::vector<LevelSize> level_sizes(const OrbParams& params, LevelSize image) {
  std::vector<LevelSize> sizes;
  for (int level = 0; level < params.nlevels; ++level) {
    const float scale = level_scale(params, level);
    // cvRound of a float: to nearest, ties to even (lrintf under the default rounding mode).
    const long w = std::lrint(static_cast<float>(static_cast<int>(image.width)) / scale);
    const long h = std::lrint(static_cast<float>(static_cast<int>(image.height)) / scale);
    sizes.push_back(
        {static_cast<std::uint32_t>(std::max(w, 0L)), static_cast<std::uint32_t>(std::max(h, 0L))});
  }
  return sizes;
}

int level_border(const OrbParams& params) {
  const int half_patch = params.patch_size / 2;
  const int desc_patch = static_cast<int>(std::ceil(half_patch * std::sqrt(2.0)));
  constexpr int kHarrisBlockSize = 9;
  return std::max(params.edge_threshold, std::max(desc_patch, kHarrisBlockSize / 2)) + 1;
}

std::vector<int> features_per_level(const OrbParams& params) {
  const int n = params.nlevels;
  std::vector<int> per_level(n);
  const float factor = static_cast<float>(1.0 / params.scale_factor);
  float desired =
      params.nfeatures * (1 - factor) /
      (1 - static_cast<float>(std::pow(static_cast<double>(factor), static_cast<double>(n))));
  int sum = 0;
  for (int level = 0; level < n - 1; ++level) {
    per_level[level] = static_cast<int>(std::lrint(desired));
    sum += per_level[level];
    desired *= factor;
  }
  per_level[n - 1] = std::max(params.nfeatures - sum, 0);
  return per_level;
}

std::vector<int> patch_row_ends(int patch_size) {
  const int half = patch_size / 2;
  std::vector<int> umax(half + 2, 0);
  const int vmax = static_cast<int>(std::floor(half * std::sqrt(2.f) / 2 + 1));
  const int vmin = static_cast<int>(std::ceil(half * std::sqrt(2.f) / 2));
  for (int v = 0; v <= vmax && v < static_cast<int>(umax.size()); ++v) {
    umax[v] = static_cast<int>(std::lrint(std::sqrt(static_cast<double>(half) * half - v * v)));
  }
  // Symmetric about the diagonal, as OpenCV makes it.
  for (int v = half, v0 = 0; v >= vmin; --v) {
    while (umax[v0] == umax[v0 + 1]) {
      ++v0;
    }
    umax[v] = v0;
    ++v0;
  }
  return umax;
}

std::vector<LevelLayout> level_layouts(const OrbParams& params, LevelSize image) {
  check_params(params);
  if (image.width == 0 || image.height == 0 || image.width > 16384 || image.height > 16384) {
    throw Error("ORB: image size " + std::to_string(image.width) + "x" +
                std::to_string(image.height) + " is out of range (1..16384)");
  }
  const auto sizes = level_sizes(params, image);
  const auto border = static_cast<std::uint32_t>(level_border(params));
  std::vector<LevelLayout> layouts;
  for (int level = 0; level < params.nlevels; ++level) {
    const LevelSize s = sizes[level];
    if (s.width < 2 || s.height < 2) {
      throw Error("ORB: level " + std::to_string(level) + " of a " + std::to_string(image.width) +
                  "x" + std::to_string(image.height) + " image would be " +
                  std::to_string(s.width) + "x" + std::to_string(s.height) +
                  " (fewer levels or a smaller scale factor)");
    }
    LevelLayout l;
    l.size = s;
    l.border = border;
    l.stride = (s.width + 2 * border + 3) / 4 * 4;
    l.rows = s.height + 2 * border;
    l.scale = level_scale(params, level);
    layouts.push_back(l);
  }
  return layouts;
}

std::uint32_t orderable_key(float value) {
  if (value == 0.0f) {
    value = 0.0f;  // -0 and +0 are one key
  }
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, 4);
  return (bits & 0x80000000u) ? ~bits : (bits | 0x80000000u);
}

float from_orderable_key(std::uint32_t key) {
  const std::uint32_t bits = (key & 0x80000000u) ? (key & 0x7FFFFFFFu) : ~key;
  float value = 0;
  std::memcpy(&value, &bits, 4);
  return value;
}

}  // namespace vkslam::orb
