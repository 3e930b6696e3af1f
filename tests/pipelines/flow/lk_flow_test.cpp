// Pyramidal Lucas-Kanade on the GPU against its double-precision CPU reference (each stage, on
// fresh random images, the outputs poisoned first), against the known motion of a warped image,
// and against OpenCV's calcOpticalFlowPyrLK as the independent peer; and its errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "pipelines/flow/lk_flow.hpp"
#include "pipelines/flow/lk_flow_reference.hpp"
#include "pipelines/synth/renderer.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam::flow {
namespace {

constexpr std::uint32_t kPoison = 0x7fc0dead;  // a NaN

// Blobs of grey at several scales: texture for corners and smooth enough for the flow.
cv::Mat random_texture(cv::Size size, std::mt19937& rng) {
  cv::Mat image(size, CV_32F, cv::Scalar(0));
  std::normal_distribution<float> noise(0, 1);
  for (double sigma : {1.5, 4.0, 10.0}) {
    cv::Mat layer(size, CV_32F);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        layer.at<float>(y, x) = noise(rng);
      }
    }
    cv::GaussianBlur(layer, layer, {}, sigma);
    cv::normalize(layer, layer, 0, 1, cv::NORM_MINMAX);
    image += layer;
  }
  cv::Mat out;
  cv::normalize(image, image, 20, 235, cv::NORM_MINMAX);
  image.convertTo(out, CV_8U);
  return out;
}

// `image` moved by a small rotation about its centre and a shift (INTER_CUBIC), and the motion.
cv::Mat warped(const cv::Mat& image, double degrees, cv::Point2d shift, cv::Matx23d& motion) {
  const cv::Point2f centre(image.cols * 0.5f, image.rows * 0.5f);
  cv::Mat m = cv::getRotationMatrix2D(centre, degrees, 1.0);
  m.at<double>(0, 2) += shift.x;
  m.at<double>(1, 2) += shift.y;
  motion = cv::Matx23d(m);
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT_101);
  return out;
}

cv::Point2d moved(const cv::Matx23d& m, cv::Point2f p) {
  return {m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2), m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)};
}

std::vector<cv::Point2f> corners_of(const cv::Mat& gray, int max_corners) {
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(gray, corners, max_corners, 0.01, 8, cv::noArray(), 3, true, 0.04);
  return corners;
}

double max_abs_difference(const cv::Mat& gpu, const cv::Mat& reference) {
  cv::Mat g;
  gpu.convertTo(g, CV_64F);
  return cv::norm(g, reference, cv::NORM_INF);
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Tracked {
  FlowResult gpu;
  std::vector<TrackReference> reference;
};

// The points of a 320x240 pair tracked at the default parameters by the graph (its outputs
// poisoned first) and by the reference.
Tracked gpu_and_reference(const cv::Mat& previous, const cv::Mat& current,
                          const std::vector<cv::Point2f>& points) {
  const LkParams params;
  PyramidalLk lk(test::context(), {320, 240}, 1000, params);
  lk.poison_outputs(kPoison);
  return {lk.track(previous, current, points), track_reference(previous, current, points, params)};
}

TEST(PyramidalLk, PyramidAndGradientsMatchTheReference) {
  std::mt19937 rng(31);
  // Odd sides, so that every level rounds up and reflects at an odd edge.
  const cv::Size size(197, 133);
  const cv::Mat previous = random_texture(size, rng), current = random_texture(size, rng);
  LkParams params;
  params.window = 15;
  PyramidalLk lk(test::context(), {size.width, size.height}, 16, params);
  ASSERT_EQ(lk.levels(), 4);  // 197 -> 99 -> 50 -> 25 (>= 15) -> 13 (< 15)
  lk.poison_outputs(kPoison);
  lk.track(previous, current, {{100.0f, 60.0f}});
  const std::vector<cv::Mat> prev_ref = pyramid_reference(previous, lk.levels());
  const std::vector<cv::Mat> cur_ref = pyramid_reference(current, lk.levels());
  const std::vector<cv::Mat> prev = lk.previous_pyramid(), cur = lk.current_pyramid(),
                             grad = lk.gradients();
  ASSERT_EQ(prev.size(), prev_ref.size());
  for (int l = 0; l < lk.levels(); ++l) {
    SCOPED_TRACE("level " + std::to_string(l));
    ASSERT_EQ(prev[l].size(), prev_ref[l].size());
    EXPECT_LT(max_abs_difference(prev[l], prev_ref[l]), 1e-3);
    EXPECT_LT(max_abs_difference(cur[l], cur_ref[l]), 1e-3);
    EXPECT_LT(max_abs_difference(grad[l], scharr_reference(prev_ref[l])), 1e-3);
  }
  // The definitions are cv::pyrDown's and cv::Scharr's (/ 32), up to pyrDown's rounding to bytes.
  cv::Mat level1;
  cv::pyrDown(previous, level1);
  EXPECT_LE(max_abs_difference(level1, prev_ref[1]), 0.5 + 1e-9);
  cv::Mat gx;
  cv::Scharr(previous, gx, CV_64F, 1, 0, 1.0 / 32.0, 0, cv::BORDER_REFLECT_101);
  std::vector<cv::Mat> channels;
  cv::split(scharr_reference(prev_ref[0]), channels);
  EXPECT_LT(cv::norm(gx, channels[0], cv::NORM_INF), 1e-9);
}

TEST(PyramidalLk, TracksMatchTheReferenceAndTheTrueMotion) {
  std::mt19937 rng(47);
  const cv::Mat previous = random_texture({320, 240}, rng);
  cv::Matx23d motion;
  const cv::Mat current = warped(previous, 1.5, {6.3, -4.7}, motion);
  const std::vector<cv::Point2f> points = corners_of(previous, 500);
  ASSERT_GT(points.size(), 200u);
  const auto [gpu, ref] = gpu_and_reference(previous, current, points);
  ASSERT_EQ(gpu.tracked.size(), points.size());
  std::size_t agree = 0, close = 0, both = 0, interior = 0;
  std::vector<double> truth_error;
  for (std::size_t i = 0; i < points.size(); ++i) {
    agree += (gpu.found[i] == 1) == ref[i].found;
    if (!(gpu.found[i] && ref[i].found)) {
      continue;
    }
    ++both;
    const double d =
        std::hypot(gpu.tracked[i].x - ref[i].position.x, gpu.tracked[i].y - ref[i].position.y);
    close += d < 0.01;
    EXPECT_NEAR(gpu.min_eigen[i], ref[i].min_eigen, 1e-3 * ref[i].min_eigen + 1e-4);
    const cv::Point2d truth = moved(motion, points[i]);
    if (truth.x > 20 && truth.y > 20 && truth.x < 300 && truth.y < 220 && points[i].x > 20 &&
        points[i].y > 20 && points[i].x < 300 && points[i].y < 220) {
      ++interior;
      truth_error.push_back(std::hypot(gpu.tracked[i].x - truth.x, gpu.tracked[i].y - truth.y));
    }
  }
  EXPECT_GE(agree, points.size() * 99 / 100);
  EXPECT_GE(close, both * 98 / 100);
  ASSERT_GT(interior, 100u);
  EXPECT_LT(median(truth_error), 0.1);
}

// One graph, runs of different point counts (it dispatches a workgroup a point): each run's
// tracks are its own points', none left over from a run with fewer or more.
TEST(PyramidalLk, EachRunTracksAllItsPointsWhateverTheLastRunHad) {
  std::mt19937 rng(53);
  const cv::Mat previous = random_texture({320, 240}, rng);
  cv::Matx23d motion;
  const cv::Mat current = warped(previous, -2.0, {-3.1, 5.2}, motion);
  std::vector<cv::Point2f> corners = corners_of(previous, 600);
  ASSERT_GT(corners.size(), 300u);
  std::shuffle(corners.begin(), corners.end(), rng);
  const LkParams params;
  PyramidalLk lk(test::context(), {320, 240}, 1000, params);
  for (const std::size_t count :
       {std::size_t{300}, std::size_t{40}, std::size_t{1}, corners.size(), std::size_t{7}}) {
    SCOPED_TRACE(std::to_string(count) + " points");
    const std::vector<cv::Point2f> points(corners.end() - static_cast<std::ptrdiff_t>(count),
                                          corners.end());
    lk.poison_outputs(kPoison);
    const FlowResult gpu = lk.track(previous, current, points);
    const std::vector<TrackReference> ref = track_reference(previous, current, points, params);
    ASSERT_EQ(gpu.tracked.size(), count);
    std::size_t agree = 0, close = 0, both = 0;
    for (std::size_t i = 0; i < count; ++i) {
      agree += (gpu.found[i] == 1) == ref[i].found;
      if (gpu.found[i] && ref[i].found) {
        ++both;
        close += std::hypot(gpu.tracked[i].x - ref[i].position.x,
                            gpu.tracked[i].y - ref[i].position.y) < 0.01;
      }
    }
    EXPECT_GE(agree, count * 98 / 100);
    EXPECT_GE(close, both * 97 / 100);
    EXPECT_GE(both, count * 9 / 10);
  }
}

// Rendered frames have straight edges, where the window's normal matrix is nearly singular:
// float against double must still agree there.
TEST(PyramidalLk, TracksOfRenderedFramesMatchTheReference) {
  synth::WorldConfig world;  // the default handheld sequence with two people walking, halved
  world.camera = {481.2 / 2, 480.0 / 2, 159.5, 119.5, 320, 240};
  world.frames = 2;
  synth::SyntheticRenderer renderer(test::context(), world);
  cv::Mat previous, current;
  cv::cvtColor(renderer.render(0).rgb_bgr, previous, cv::COLOR_BGR2GRAY);
  cv::cvtColor(renderer.render(1).rgb_bgr, current, cv::COLOR_BGR2GRAY);
  const std::vector<cv::Point2f> points = corners_of(previous, 1000);
  ASSERT_GT(points.size(), 200u);
  const auto [gpu, ref] = gpu_and_reference(previous, current, points);
  std::size_t agree = 0;
  std::vector<double> difference;
  for (std::size_t i = 0; i < points.size(); ++i) {
    agree += (gpu.found[i] == 1) == ref[i].found;
    if (gpu.found[i] && ref[i].found) {
      difference.push_back(
          std::hypot(gpu.tracked[i].x - ref[i].position.x, gpu.tracked[i].y - ref[i].position.y));
    }
  }
  EXPECT_GE(agree, points.size() * 99 / 100);
  std::sort(difference.begin(), difference.end());
  EXPECT_LT(difference[difference.size() * 95 / 100], 0.01);
  EXPECT_LT(difference.back(), 0.5);
}

TEST(PyramidalLk, AgreesWithOpenCvsLucasKanade) {
  std::mt19937 rng(59);
  const cv::Mat previous = random_texture({320, 240}, rng);
  cv::Matx23d motion;
  // 14 px: beyond the window's reach at level 0, so the pyramid has to carry it.
  const cv::Mat current = warped(previous, -2.0, {14.0, 9.0}, motion);
  const std::vector<cv::Point2f> points = corners_of(previous, 1000);
  const LkParams params;
  PyramidalLk lk(test::context(), {320, 240}, 1000, params);
  lk.poison_outputs(kPoison);
  const FlowResult gpu = lk.track(previous, current, points);
  std::vector<cv::Point2f> cv_tracked;
  std::vector<std::uint8_t> cv_status;
  std::vector<float> cv_error;
  cv::calcOpticalFlowPyrLK(previous, current, points, cv_tracked, cv_status, cv_error,
                           cv::Size(params.window, params.window), params.max_level,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                            params.max_iterations, params.epsilon));
  // Where a point leaves the image they differ by design (edge pixels against reflected ones),
  // so the found flags are compared where the true motion keeps the window inside.
  std::size_t inside = 0, agree = 0;
  std::vector<double> difference, gpu_error, cv_truth_error;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2d destination = moved(motion, points[i]);
    if (destination.x > params.window && destination.y > params.window &&
        destination.x < 320 - params.window && destination.y < 240 - params.window) {
      ++inside;
      agree += gpu.found[i] == cv_status[i];
    }
    if (gpu.found[i] && cv_status[i]) {
      difference.push_back(
          std::hypot(gpu.tracked[i].x - cv_tracked[i].x, gpu.tracked[i].y - cv_tracked[i].y));
      gpu_error.push_back(
          std::hypot(gpu.tracked[i].x - destination.x, gpu.tracked[i].y - destination.y));
      cv_truth_error.push_back(
          std::hypot(cv_tracked[i].x - destination.x, cv_tracked[i].y - destination.y));
    }
  }
  ASSERT_GT(difference.size(), 200u);
  EXPECT_GE(agree, inside * 99 / 100);
  EXPECT_LT(median(difference), 0.05);
  // As close to the truth as OpenCV is, give or take a hundredth of a pixel.
  EXPECT_LT(median(gpu_error), median(cv_truth_error) + 0.01);
}

TEST(PyramidalLk, LosesPointsOnFlatPatchesAndOutsideTheImage) {
  std::mt19937 rng(61);
  cv::Mat previous = random_texture({160, 120}, rng);
  previous(cv::Rect(40, 30, 60, 60)).setTo(128);  // no gradient in a window at its centre
  const cv::Mat current = previous.clone();
  const std::vector<cv::Point2f> points{{70.0f, 60.0f}, {-40.0f, 50.0f}, {20.0f, 100.0f}};
  LkParams params;
  params.max_level = 0;
  PyramidalLk lk(test::context(), {160, 120}, 8, params);
  lk.poison_outputs(kPoison);
  const FlowResult gpu = lk.track(previous, current, points);
  const std::vector<TrackReference> ref = track_reference(previous, current, points, params);
  ASSERT_EQ(gpu.found.size(), 3u);
  EXPECT_EQ(gpu.found[0], 0);
  EXPECT_FALSE(ref[0].found);
  EXPECT_EQ(gpu.found[1], 0);
  EXPECT_FALSE(ref[1].found);
  EXPECT_EQ(gpu.found[2], 1);
  EXPECT_TRUE(ref[2].found);
  EXPECT_NEAR(gpu.tracked[2].x, 20.0f, 0.01);
  EXPECT_NEAR(gpu.tracked[2].y, 100.0f, 0.01);
}

TEST(PyramidalLk, RejectsBadInputNamingIt) {
  vk::Context& context = test::context();
  const auto message = [](const auto& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([&] {
              PyramidalLk(context, {0, 10}, 10);
            }).find("image size 0x10"),
            std::string::npos);
  EXPECT_NE(message([&] {
              PyramidalLk(context, {64, 48}, 0);
            }).find("0 points"),
            std::string::npos);
  LkParams even_bigger;
  even_bigger.window = 99;
  EXPECT_NE(message([&] {
              PyramidalLk(context, {64, 48}, 4, even_bigger);
            }).find("window 99"),
            std::string::npos);
  PyramidalLk lk(context, {64, 48}, 2);
  const cv::Mat right(48, 64, CV_8UC1, cv::Scalar(0)), wrong(48, 63, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(message([&] {
              lk.track(wrong, right, {{1.0f, 1.0f}});
            }).find("previous frame must be a 64x48"),
            std::string::npos);
  EXPECT_NE(message([&] {
              lk.track(right, right, {{1, 1}, {2, 2}, {3, 3}});
            }).find("3 points"),
            std::string::npos);
}

}  // namespace
}  // namespace vkslam::flow
