// Where the moving-consistency check's flow runs: the GPU's tracks against OpenCV's on a
// rendered walking pair (and the whole check's flags with either), auto's trial (the host's
// tracks until it decides, then the faster place by its own medians), and the errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "slam/datasets/tum_rgbd.hpp"
#include "slam/dsslam/check_flow.hpp"
#include "slam/dsslam/moving_consistency.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "support/cli.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam::slam::dsslam {
namespace {

struct GrayPair {
  cv::Mat previous, current;
};

// Consecutive frames of a 320x240 walking_xyz-like sequence, grey.
std::vector<GrayPair> rendered_pairs(const test::TempDir& dir, std::uint32_t frames) {
  synth::WorldConfig config;
  config.camera = {481.2 / 2, 480.0 / 2, 159.5, 119.5, 320, 240};
  config.frames = frames;
  config.motion = synth::Motion::Xyz;
  config.people_action = synth::PeopleAction::Pacing;
  config.seed = 5;
  write_synthetic_sequence(test::context(), config, dir / "seq", true);
  const TumRgbdDataset dataset(dir / "seq");
  std::vector<GrayPair> pairs;
  cv::Mat last;
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    cv::Mat gray;
    cv::cvtColor(dataset.frame(i).rgb, gray, cv::COLOR_BGR2GRAY);
    if (!last.empty()) {
      pairs.push_back({last, gray});
    }
    last = gray;
  }
  return pairs;
}

std::vector<cv::Point2f> check_corners(const cv::Mat& gray, const MovingCheckOptions& o) {
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(gray, corners, o.max_corners, o.corner_quality, o.corner_min_distance_px,
                          cv::noArray(), 3, o.harris, 0.04);
  return corners;
}

TEST(CheckFlow, GpuTracksMatchTheHostsOnARenderedPair) {
  const test::TempDir dir;
  const std::vector<GrayPair> pairs = rendered_pairs(dir, 3);
  const MovingCheckOptions options;
  CheckFlow gpu(FlowPlace::Gpu, &test::context(), pairs[0].previous.size(), options);
  ASSERT_EQ(gpu.running(), FlowPlace::Gpu);
  for (const GrayPair& pair : pairs) {
    const std::vector<cv::Point2f> corners = check_corners(pair.previous, options);
    ASSERT_GT(corners.size(), 200u);
    const FlowTracks host = host_flow(pair.previous, pair.current, corners, options);
    const FlowTracks device = gpu.track(pair.previous, pair.current, corners);
    ASSERT_EQ(device.tracked.size(), corners.size());
    std::size_t agree = 0;
    std::vector<double> difference;
    for (std::size_t i = 0; i < corners.size(); ++i) {
      agree += host.found[i] == device.found[i];
      if (host.found[i] && device.found[i]) {
        difference.push_back(cv::norm(host.tracked[i] - device.tracked[i]));
      }
    }
    EXPECT_GE(agree, corners.size() * 98 / 100);
    std::sort(difference.begin(), difference.end());
    EXPECT_LT(difference[difference.size() / 2], 0.005);
    // Most agree to a hundredth of a pixel; windows on a straight edge (the aperture problem)
    // slide along it with OpenCV's 8-bit pyramid and 14-bit weights, by up to a few tenths.
    EXPECT_LT(difference[difference.size() * 8 / 10], 0.01);
    EXPECT_LT(difference[difference.size() * 95 / 100], 0.5);

    // The whole check decides alike with either flow.
    const MovingCheckResult a = moving_consistency_check(pair.previous, pair.current, options);
    const MovingCheckResult b =
        moving_consistency_check(pair.previous, pair.current, options, &gpu);
    ASSERT_TRUE(a.checked() && b.checked());
    EXPECT_EQ(a.model, b.model);
    const auto moving_count = [](const MovingCheckResult& r) {
      return static_cast<double>(std::count(r.moving.begin(), r.moving.end(), 1));
    };
    EXPECT_NEAR(moving_count(b), moving_count(a), 0.05 * a.moving.size() + 3);
    EXPECT_NEAR(static_cast<double>(b.previous.size()), static_cast<double>(a.previous.size()),
                0.02 * static_cast<double>(a.previous.size()) + 2);
  }
}

TEST(CheckFlow, AutoUsesTheHostsTracksUntilItHasTimedBothThenTheFaster) {
  const test::TempDir dir;
  const std::vector<GrayPair> pairs = rendered_pairs(dir, CheckFlow::kTrials + 2);
  const MovingCheckOptions options;
  CheckFlow flow(FlowPlace::Auto, &test::context(), pairs[0].previous.size(), options);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    SCOPED_TRACE("pair " + std::to_string(k));
    const std::vector<cv::Point2f> corners = check_corners(pairs[k].previous, options);
    const bool trial = k < CheckFlow::kTrials;
    EXPECT_EQ(flow.deciding(), trial);
    const FlowTracks tracks = flow.track(pairs[k].previous, pairs[k].current, corners);
    EXPECT_EQ(flow.trials(), std::min(k + 1, CheckFlow::kTrials));
    if (trial) {
      const FlowTracks host = host_flow(pairs[k].previous, pairs[k].current, corners, options);
      EXPECT_EQ(tracks.tracked, host.tracked);
      EXPECT_EQ(tracks.found, host.found);
    }
  }
  EXPECT_FALSE(flow.deciding());
  EXPECT_EQ(flow.requested(), FlowPlace::Auto);
  EXPECT_GT(flow.host_trial_ms(), 0);
  EXPECT_GT(flow.gpu_trial_ms(), 0);
  EXPECT_EQ(flow.running(),
            flow.gpu_trial_ms() < flow.host_trial_ms() ? FlowPlace::Gpu : FlowPlace::Host);
}

TEST(CheckFlow, NamesAndErrors) {
  EXPECT_EQ(parse_flow_place("auto"), FlowPlace::Auto);
  EXPECT_EQ(parse_flow_place("host"), FlowPlace::Host);
  EXPECT_EQ(parse_flow_place("gpu"), FlowPlace::Gpu);
  EXPECT_STREQ(flow_place_name(FlowPlace::Gpu), "gpu");
  try {
    parse_flow_place("fpga");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--flow fpga"), std::string::npos) << e.what();
  }
  const MovingCheckOptions options;
  const CheckFlow host(FlowPlace::Host, nullptr, {64, 48}, options);  // needs no device
  EXPECT_EQ(host.running(), FlowPlace::Host);
  EXPECT_FALSE(host.deciding());
  EXPECT_THROW(CheckFlow(FlowPlace::Gpu, nullptr, {64, 48}, options), Error);
}

}  // namespace
}  // namespace vkslam::slam::dsslam
