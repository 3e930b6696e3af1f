#include "pipelines/flow/lk_flow_reference.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace vkslam::flow {
namespace {

int reflect101(int p, int len) {
  return cv::borderInterpolate(p, len, cv::BORDER_REFLECT_101);
}

struct Sampler {
  const cv::Mat& image;  // CV_64FC1 or CV_64FC2
  template <typename T>
  T at(int x, int y) const {
    return image.at<T>(std::clamp(y, 0, image.rows - 1), std::clamp(x, 0, image.cols - 1));
  }
  // Bilinear at integer corner p with the weights of its fraction.
  template <typename T>
  T bilinear(int x, int y, const std::array<double, 4>& w) const {
    return w[0] * at<T>(x, y) + w[1] * at<T>(x + 1, y) + w[2] * at<T>(x, y + 1) +
           w[3] * at<T>(x + 1, y + 1);
  }
};

std::array<double, 4> weights(double fx, double fy) {
  return {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
}

bool outside(int x, int y, int window, const cv::Mat& level) {
  return x < -window || x >= level.cols || y < -window || y >= level.rows;
}

}  // namespace

std::vector<cv::Mat> pyramid_reference(const cv::Mat& gray, int levels) {
  std::vector<cv::Mat> pyramid;
  cv::Mat level;
  gray.convertTo(level, CV_64F);
  pyramid.push_back(level);
  constexpr std::array<double, 5> taps{1, 4, 6, 4, 1};
  for (int l = 1; l < levels; ++l) {
    const cv::Mat& src = pyramid.back();
    cv::Mat dst((src.rows + 1) / 2, (src.cols + 1) / 2, CV_64F);
    for (int y = 0; y < dst.rows; ++y) {
      for (int x = 0; x < dst.cols; ++x) {
        double sum = 0;
        for (int j = 0; j < 5; ++j) {
          const int sy = reflect101(2 * y + j - 2, src.rows);
          for (int i = 0; i < 5; ++i) {
            sum += taps[j] * taps[i] * src.at<double>(sy, reflect101(2 * x + i - 2, src.cols));
          }
        }
        dst.at<double>(y, x) = sum / 256.0;
      }
    }
    pyramid.push_back(dst);
  }
  return pyramid;
}

cv::Mat scharr_reference(const cv::Mat& level) {
  cv::Mat out(level.rows, level.cols, CV_64FC2);
  const auto v = [&](int x, int y) {
    return level.at<double>(reflect101(y, level.rows), reflect101(x, level.cols));
  };
  for (int y = 0; y < level.rows; ++y) {
    for (int x = 0; x < level.cols; ++x) {
      const double gx = 3 * (v(x + 1, y - 1) - v(x - 1, y - 1)) + 10 * (v(x + 1, y) - v(x - 1, y)) +
                        3 * (v(x + 1, y + 1) - v(x - 1, y + 1));
      const double gy = 3 * (v(x - 1, y + 1) - v(x - 1, y - 1)) + 10 * (v(x, y + 1) - v(x, y - 1)) +
                        3 * (v(x + 1, y + 1) - v(x + 1, y - 1));
      out.at<cv::Vec2d>(y, x) = cv::Vec2d(gx, gy) / 32.0;
    }
  }
  return out;
}

std::vector<TrackReference> lk_track_reference(const std::vector<cv::Mat>& previous,
                                               const std::vector<cv::Mat>& gradients,
                                               const std::vector<cv::Mat>& current,
                                               const std::vector<cv::Point2f>& points,
                                               const LkParams& params) {
  const int levels = static_cast<int>(previous.size());
  const int win = params.window;
  const double half_win = (win - 1) * 0.5;
  const auto samples = static_cast<std::size_t>(win) * static_cast<std::size_t>(win);
  std::vector<TrackReference> out;
  out.reserve(points.size());
  std::vector<double> window(samples);
  std::vector<cv::Vec2d> window_gradient(samples);
  for (const cv::Point2f& point : points) {
    TrackReference track;
    track.found = true;
    cv::Point2d estimate;
    for (int l = levels - 1; l >= 0; --l) {
      const Sampler prev{previous[l]}, grad{gradients[l]}, cur{current[l]};
      const double scale = 1.0 / static_cast<double>(1 << l);
      const cv::Point2d at(point.x * scale, point.y * scale);
      estimate = l == levels - 1 ? at : estimate * 2.0;
      const cv::Point2d corner = at - cv::Point2d(half_win, half_win);
      const int cx = static_cast<int>(std::floor(corner.x));
      const int cy = static_cast<int>(std::floor(corner.y));
      if (outside(cx, cy, win, previous[l])) {
        track.found = track.found && l > 0;
        continue;
      }
      const auto w = weights(corner.x - cx, corner.y - cy);
      double a11 = 0, a12 = 0, a22 = 0;
      for (std::size_t s = 0; s < samples; ++s) {
        const int x = cx + static_cast<int>(s % win), y = cy + static_cast<int>(s / win);
        window[s] = prev.bilinear<double>(x, y, w);
        window_gradient[s] = grad.bilinear<cv::Vec2d>(x, y, w);
        const cv::Vec2d& g = window_gradient[s];
        a11 += g[0] * g[0];
        a12 += g[0] * g[1];
        a22 += g[1] * g[1];
      }
      const double det = a11 * a22 - a12 * a12;
      const double min_eigen = (a11 + a22 - std::sqrt((a11 - a22) * (a11 - a22) + 4 * a12 * a12)) /
                               (2.0 * static_cast<double>(samples));
      if (l == 0) {
        track.min_eigen = min_eigen;
      }
      if (!(min_eigen >= params.min_eigen) || !(det > 0)) {
        track.found = track.found && l > 0;
        continue;
      }
      cv::Point2d next = estimate - cv::Point2d(half_win, half_win);
      cv::Point2d last_step;
      for (int j = 0; j < params.max_iterations; ++j) {
        const int nx = static_cast<int>(std::floor(next.x));
        const int ny = static_cast<int>(std::floor(next.y));
        if (outside(nx, ny, win, current[l])) {
          track.found = track.found && l > 0;
          break;
        }
        const auto wn = weights(next.x - nx, next.y - ny);
        double b1 = 0, b2 = 0;
        for (std::size_t s = 0; s < samples; ++s) {
          const int x = nx + static_cast<int>(s % win), y = ny + static_cast<int>(s / win);
          const double diff = cur.bilinear<double>(x, y, wn) - window[s];
          b1 += diff * window_gradient[s][0];
          b2 += diff * window_gradient[s][1];
        }
        const cv::Point2d step((a12 * b2 - a22 * b1) / det, (a12 * b1 - a11 * b2) / det);
        next += step;
        estimate = next + cv::Point2d(half_win, half_win);
        if (step.dot(step) <= params.epsilon * params.epsilon) {
          break;
        }
        if (j > 0 && std::abs(step.x + last_step.x) < 0.01 &&
            std::abs(step.y + last_step.y) < 0.01) {
          estimate -= step * 0.5;
          break;
        }
        last_step = step;
      }
    }
    track.position = estimate;
    out.push_back(track);
  }
  return out;
}

std::vector<TrackReference> track_reference(const cv::Mat& previous, const cv::Mat& current,
                                            const std::vector<cv::Point2f>& points,
                                            const LkParams& params) {
  const int levels = pyramid_levels({previous.cols, previous.rows}, params);
  const std::vector<cv::Mat> prev = pyramid_reference(previous, levels);
  const std::vector<cv::Mat> cur = pyramid_reference(current, levels);
  std::vector<cv::Mat> gradients;
  gradients.reserve(prev.size());
  for (const cv::Mat& level : prev) {
    gradients.push_back(scharr_reference(level));
  }
  return lk_track_reference(prev, gradients, cur, points, params);
}

}  // namespace vkslam::flow
