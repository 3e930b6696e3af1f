#include "pipelines/orb/detector_reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipelines/orb/pyramid_reference.hpp"
#include "util/error.hpp"

namespace vkslam::orb {
namespace {

// The Bresenham circle of radius 3 in FAST's order (cyclic order is what matters).
constexpr int kCircle[16][2] = {{0, 3},  {1, 3},  {2, 2},  {3, 1},   {3, 0},   {3, -1},
                                {2, -2}, {1, -3}, {0, -3}, {-1, -3}, {-2, -2}, {-3, -1},
                                {-3, 0}, {-3, 1}, {-2, 2}, {-1, 3}};

}  // namespace

int fast_score_reference(const cv::Mat& image, int x, int y, int threshold) {
  const int v = image.at<std::uint8_t>(y, x);
  int d[16];
  for (int k = 0; k < 16; ++k) {
    d[k] = v - image.at<std::uint8_t>(y + kCircle[k][1], x + kCircle[k][0]);
  }
  // Corner: 9 contiguous pixels all darker than v - t (d > t) or all brighter than v + t
  // (-d > t). Score: the largest t for which that holds, minus one (cornerScore<16>).
  int best = 0;
  for (int s = 0; s < 16; ++s) {
    int dark = std::numeric_limits<int>::max(), bright = dark;
    for (int k = 0; k < 9; ++k) {
      dark = std::min(dark, d[(s + k) % 16]);
      bright = std::min(bright, -d[(s + k) % 16]);
    }
    best = std::max(best, std::max(dark, bright));
  }
  return best > threshold ? best - 1 : 0;
}

std::vector<FastCorner> fast_reference(const cv::Mat& level, int threshold, int edge) {
  const int w = level.cols, h = level.rows;
  cv::Mat scores = cv::Mat::zeros(h, w, CV_32SC1);
  for (int y = 3; y < h - 3; ++y) {
    for (int x = 3; x < w - 3; ++x) {
      scores.at<int>(y, x) = fast_score_reference(level, x, y, threshold);
    }
  }
  std::vector<FastCorner> corners;
  if (h <= 2 * edge || w <= 2 * edge) {
    return corners;  // runByImageBorder clears all
  }
  for (int y = std::max(3, edge); y < std::min(h - 3, h - edge); ++y) {
    for (int x = std::max(3, edge); x < std::min(w - 3, w - edge); ++x) {
      const int s = scores.at<int>(y, x);
      if (s == 0) {
        continue;  // no corner, or one of score 0 that cannot beat its neighbours
      }
      bool max = true;
      for (int dy = -1; dy <= 1 && max; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx || dy) && !(s > scores.at<int>(y + dy, x + dx))) {
            max = false;
            break;
          }
        }
      }
      if (max) {
        corners.push_back({x, y, s});
      }
    }
  }
  return corners;
}

float harris_scale_sq_sq(int block_size) {
  float scale = 1.f / ((1 << 2) * block_size * 255.f);
  return scale * scale * scale * scale;
}

float harris_response_reference(const cv::Mat& bordered, int border, int x, int y) {
  const int r = kHarrisBlockSize / 2;
  auto at = [&](int px, int py) -> int {
    return bordered.at<std::uint8_t>(py + border, px + border);
  };
  int a = 0, b = 0, c = 0;
  for (int j = -r; j <= r; ++j) {
    for (int i = -r; i <= r; ++i) {
      const int px = x + i, py = y + j;
      const int ix = (at(px + 1, py) - at(px - 1, py)) * 2 +
                     (at(px + 1, py - 1) - at(px - 1, py - 1)) +
                     (at(px + 1, py + 1) - at(px - 1, py + 1));
      const int iy = (at(px, py + 1) - at(px, py - 1)) * 2 +
                     (at(px - 1, py + 1) - at(px - 1, py - 1)) +
                     (at(px + 1, py + 1) - at(px + 1, py - 1));
      a += ix * ix;
      b += iy * iy;
      c += ix * iy;
    }
  }
  // OpenCV's float expression, in its order.
  const float fa = static_cast<float>(a), fb = static_cast<float>(b), fc = static_cast<float>(c);
  const volatile float det = fa * fb - fc * fc;
  const volatile float s = fa + fb;
  const volatile float trace_term = kHarrisK * s * s;
  return (det - trace_term) * harris_scale_sq_sq();
}

std::array<float, 4> fast_atan2_constants() {
  const float degrees = static_cast<float>(180 / CV_PI);
  return {0.9997878412794807f * degrees, -0.3258083974640975f * degrees,
          0.1555786518463281f * degrees, -0.04432655554792128f * degrees};
}

float fast_atan2_reference(float y, float x) {
  const auto p = fast_atan2_constants();
  const float eps = static_cast<float>(std::numeric_limits<double>::epsilon());
  const float ax = std::abs(x), ay = std::abs(y);
  float a;
  if (ax >= ay) {
    const volatile float c = ay / (ax + eps);
    const volatile float c2 = c * c;
    a = (((p[3] * c2 + p[2]) * c2 + p[1]) * c2 + p[0]) * c;
  } else {
    const volatile float c = ax / (ay + eps);
    const volatile float c2 = c * c;
    a = 90.f - (((p[3] * c2 + p[2]) * c2 + p[1]) * c2 + p[0]) * c;
  }
  if (x < 0) {
    a = 180.f - a;
  }
  if (y < 0) {
    a = 360.f - a;
  }
  return a;
}

float ic_angle_reference(const cv::Mat& bordered, int border, int x, int y,
                         const std::vector<int>& umax, int half_patch) {
  auto at = [&](int px, int py) -> int {
    return bordered.at<std::uint8_t>(py + border, px + border);
  };
  int m01 = 0, m10 = 0;
  for (int u = -half_patch; u <= half_patch; ++u) {
    m10 += u * at(x + u, y);
  }
  for (int v = 1; v <= half_patch; ++v) {
    int v_sum = 0;
    const int d = umax[v];
    for (int u = -d; u <= d; ++u) {
      const int plus = at(x + u, y + v), minus = at(x + u, y - v);
      v_sum += plus - minus;
      m10 += u * (plus + minus);
    }
    m01 += v * v_sum;
  }
  return fast_atan2_reference(static_cast<float>(m01), static_cast<float>(m10));
}

float retain_best_cut(std::vector<float> responses, int n) {
  if (n < 0 || responses.size() <= static_cast<std::size_t>(n)) {
    return -std::numeric_limits<float>::infinity();
  }
  if (n == 0) {
    return std::numeric_limits<float>::infinity();  // nothing is >= +inf among finite scores
  }
  std::nth_element(responses.begin(), responses.begin() + (n - 1), responses.end(),
                   std::greater<float>());
  return responses[n - 1];
}

std::vector<cv::KeyPoint> detect_reference(const cv::Mat& gray, const OrbParams& params) {
  if (gray.type() != CV_8UC1 || gray.empty()) {
    throw Error("ORB reference: needs a non-empty 8-bit grey image");
  }
  const LevelSize image{static_cast<std::uint32_t>(gray.cols),
                        static_cast<std::uint32_t>(gray.rows)};
  const auto layouts = level_layouts(params, image);
  const auto levels = pyramid_reference_mats(gray, params);
  const auto per_level = features_per_level(params);
  const auto umax = patch_row_ends(params.patch_size);
  const int half_patch = params.patch_size / 2;
  std::vector<cv::KeyPoint> out;
  for (int l = 0; l < params.nlevels; ++l) {
    const int b = static_cast<int>(layouts[l].border);
    const cv::Mat interior = levels[l](cv::Rect(b, b, static_cast<int>(layouts[l].size.width),
                                                static_cast<int>(layouts[l].size.height)));
    const auto corners = fast_reference(interior, params.fast_threshold, params.edge_threshold);
    const int n = per_level[l];
    struct Scored {
      FastCorner corner;
      float response;
    };
    std::vector<Scored> kept;
    std::vector<float> fast_scores;
    for (const auto& c : corners) {
      fast_scores.push_back(static_cast<float>(c.score));
    }
    const bool harris = params.score == ScoreType::Harris;
    const float fast_cut = retain_best_cut(fast_scores, harris ? 2 * n : n);
    for (const auto& c : corners) {
      if (static_cast<float>(c.score) >= fast_cut) {
        kept.push_back({c, harris ? harris_response_reference(levels[l], b, c.x, c.y)
                                  : static_cast<float>(c.score)});
      }
    }
    if (harris) {
      std::vector<float> responses;
      for (const auto& k : kept) {
        responses.push_back(k.response);
      }
      const float cut = retain_best_cut(responses, n);
      std::erase_if(kept, [&](const Scored& k) { return !(k.response >= cut); });
    }
    std::sort(kept.begin(), kept.end(), [](const Scored& a, const Scored& b) {
      if (a.response != b.response) {
        return a.response > b.response;
      }
      return a.corner.y != b.corner.y ? a.corner.y < b.corner.y : a.corner.x < b.corner.x;
    });
    const float scale = layouts[l].scale;
    for (const auto& k : kept) {
      cv::KeyPoint kp;
      kp.pt = cv::Point2f(static_cast<float>(k.corner.x) * scale,
                          static_cast<float>(k.corner.y) * scale);
      kp.size = static_cast<float>(params.patch_size) * scale;
      kp.angle = ic_angle_reference(levels[l], b, k.corner.x, k.corner.y, umax, half_patch);
      kp.response = k.response;
      kp.octave = l;
      kp.class_id = -1;
      out.push_back(kp);
    }
  }
  return out;
}

}  // namespace vkslam::orb
