#pragma once
// The learned rBRIEF test pattern of ORB (Rublee et al. 2011) for a 31x31 patch, as OpenCV ships
// it: 256 binary tests, each a pair of points (x1, y1), (x2, y2) relative to the keypoint centre,
// all within [-13, 12]. Test t compares I(p1) < I(p2) and sets bit t % 8 of descriptor byte
// t / 8 (least significant bit first).
#include <array>
#include <cstdint>

namespace vkslam::orb {

constexpr int kBriefTests = 256;
constexpr int kBriefPatchSize = 31;
constexpr int kDescriptorBytes = kBriefTests / 8;  // 32
constexpr int kDescriptorWords = kDescriptorBytes / 4;

// 4 values per test: x1, y1, x2, y2.
const std::array<std::int8_t, 4 * kBriefTests>& brief_pattern_31();

}  // namespace vkslam::orb
