// `vkslam orb` run as a user would, checked against cv::ORB (Debian's OpenCV) on the same image
// with the same parameters: OUT.yml read back with cv::FileStorage, --keypoints, --draw, --bench,
// and every bad input as one line with exit code 2 and no output written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "support/cli.hpp"
#include "support/random.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

// A photo-like image: shapes of random greys over a gradient, blurred, with noise. Rectangles are
// as small as the circles: one spanning the image would wipe out the texture under it, and about
// one image in ten then had fewer corners than the test needs.
cv::Mat scene(std::mt19937& rng, int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  cv::randu(image, 60, 120);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 8);
  std::uniform_int_distribution<int> x(0, width), y(0, height), r(4, width / 8), c(0, 255);
  std::uniform_int_distribution<int> side(-width / 8, width / 8);
  for (int s = 0; s < 150; ++s) {
    const cv::Scalar colour(c(rng), c(rng), c(rng));
    if (s % 2) {
      const cv::Point corner(x(rng), y(rng));
      cv::rectangle(image, corner, corner + cv::Point(side(rng), side(rng)), colour, cv::FILLED);
    } else {
      cv::circle(image, cv::Point(x(rng), y(rng)), r(rng), colour, cv::FILLED);
    }
  }
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0.7);
  cv::Mat noise(image.size(), image.type());
  cv::randn(noise, 0, 4);
  image += noise;
  return image;
}

using Key = std::tuple<int, float, float>;
Key key_of(const cv::KeyPoint& k) {
  return {k.octave, k.pt.x, k.pt.y};
}

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};

Features read_features(const fs::path& path) {
  cv::FileStorage storage(path.string(), cv::FileStorage::READ);
  EXPECT_TRUE(storage.isOpened()) << path;
  Features f;
  cv::read(storage["keypoints"], f.keypoints);
  storage["descriptors"] >> f.descriptors;
  return f;
}

// The share of `ours` at OpenCV's (octave, x, y) and, of those, with OpenCV's descriptor.
std::pair<double, double> agreement(const Features& opencv, const Features& ours) {
  std::map<Key, int> index;
  for (std::size_t i = 0; i < opencv.keypoints.size(); ++i) {
    index[key_of(opencv.keypoints[i])] = static_cast<int>(i);
  }
  std::size_t common = 0, identical = 0;
  for (std::size_t i = 0; i < ours.keypoints.size(); ++i) {
    const auto it = index.find(key_of(ours.keypoints[i]));
    if (it != index.end()) {
      ++common;
      identical += cv::norm(ours.descriptors.row(static_cast<int>(i)),
                            opencv.descriptors.row(it->second), cv::NORM_HAMMING) == 0;
    }
  }
  return {static_cast<double>(common) / std::max<std::size_t>(opencv.keypoints.size(), 1),
          static_cast<double>(identical) / std::max<std::size_t>(common, 1)};
}

struct Fixture {
  TempDir dir;
  fs::path image = dir / "scene.png";
  cv::Mat gray;
  Fixture() {
    std::mt19937 rng(vkslam::test::fresh_seed());
    const cv::Mat colour = scene(rng, 400, 300);
    cv::imwrite(image.string(), colour);
    cv::cvtColor(colour, gray, cv::COLOR_BGR2GRAY);  // as cv::ORB makes a colour image grey
  }
};

TEST(OrbCli, WritesOpenCvsKeypointsAndDescriptorsAndDrawsThem) {
  const Fixture f;
  const CommandResult r =
      run_vkslam({"orb", f.image.string(), "--out", (f.dir / "out.yml").string(), "--draw",
                  (f.dir / "drawn.png").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("keypoints"));
  const Features ours = read_features(f.dir / "out.yml");
  ASSERT_EQ(ours.descriptors.rows, static_cast<int>(ours.keypoints.size()));
  ASSERT_EQ(ours.descriptors.cols, 32);
  ASSERT_EQ(ours.descriptors.type(), CV_8UC1);
  Features opencv;
  cv::ORB::create()->detectAndCompute(f.gray, cv::noArray(), opencv.keypoints, opencv.descriptors);
  ASSERT_GT(opencv.keypoints.size(), 100u);
  EXPECT_EQ(ours.keypoints.size(), opencv.keypoints.size());
  const auto [overlap, identical] = agreement(opencv, ours);
  EXPECT_GE(overlap, 0.95);
  EXPECT_GE(identical, 0.995);
  const cv::Mat drawn = cv::imread((f.dir / "drawn.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(drawn.size(), f.gray.size());
  EXPECT_EQ(drawn.channels(), 3);
}

TEST(OrbCli, SeedSettingsAndFastScoreAsOpenCv) {
  const Fixture f;
  const CommandResult r = run_vkslam(
      {"orb", f.image.string(), "--nfeatures", "3989", "--scale-factor", "1.2", "--levels", "8",
       "--edge-threshold", "15", "--patch-size", "31", "--fast-threshold", "20", "--score", "fast",
       "--out", (f.dir / "out.json").string(), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  Features opencv;
  cv::ORB::create(3989, 1.2f, 8, 15, 0, 2, cv::ORB::FAST_SCORE, 31, 20)
      ->detectAndCompute(f.gray, cv::noArray(), opencv.keypoints, opencv.descriptors);
  const auto [overlap, identical] = agreement(opencv, read_features(f.dir / "out.json"));
  EXPECT_GE(overlap, 0.95);
  EXPECT_GE(identical, 0.995);
}

TEST(OrbCli, DescribesGivenKeypoints) {
  const Fixture f;
  Features opencv;
  const cv::Ptr<cv::ORB> orb = cv::ORB::create();
  orb->detect(f.gray, opencv.keypoints);
  {
    cv::FileStorage storage((f.dir / "in.yml").string(), cv::FileStorage::WRITE);
    cv::write(storage, "keypoints", opencv.keypoints);
  }
  orb->compute(f.gray, opencv.keypoints, opencv.descriptors);
  const CommandResult r =
      run_vkslam({"orb", f.image.string(), "--keypoints", (f.dir / "in.yml").string(), "--out",
                  (f.dir / "out.yml").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Features ours = read_features(f.dir / "out.yml");
  ASSERT_EQ(ours.keypoints.size(), opencv.keypoints.size());
  const auto [overlap, identical] = agreement(opencv, ours);
  EXPECT_EQ(overlap, 1.0);
  EXPECT_GE(identical, 0.995);
}

TEST(OrbCli, BenchPrintsTheMedianLastAndWritesNothing) {
  const Fixture f;
  const CommandResult r = run_vkslam({"orb", f.image.string(), "--bench", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string last = r.out.substr(0, r.out.size() - 1);
  last = last.substr(last.rfind('\n') + 1);
  ASSERT_EQ(last.rfind("median_ms=", 0), 0u) << r.out;
  EXPECT_GT(std::stod(last.substr(10)), 0.0);
  EXPECT_THAT(r.out, HasSubstr("rbrief_ms="));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(f.dir.path())) {
    ++files;
  }
  EXPECT_EQ(files, 1u);  // the image alone
}

TEST(OrbCli, BadInputsAreOneLineAndWriteNothing) {
  const Fixture f;
  const std::string out = (f.dir / "out.yml").string();
  {
    std::ofstream corrupt(f.dir / "corrupt.png", std::ios::binary);
    corrupt << "\x89PNG\r\n\x1a\n not really a png";
  }
  cv::imwrite((f.dir / "deep.png").string(), cv::Mat(64, 64, CV_16UC1, cv::Scalar(1000)));
  {
    std::ofstream text(f.dir / "text.yml");
    text << "this is not FileStorage\n";
  }
  {
    cv::FileStorage storage((f.dir / "empty.yml").string(), cv::FileStorage::WRITE);
    storage << "other" << 1;
  }
  const std::string image = f.image.string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"orb", (f.dir / "missing.png").string(), "--out", out}, "missing.png"},
      {{"orb", (f.dir / "corrupt.png").string(), "--out", out}, "corrupt.png"},
      {{"orb", (f.dir / "deep.png").string(), "--out", out}, "16-bit"},
      {{"orb", image, "--keypoints", (f.dir / "none.yml").string(), "--out", out}, "none.yml"},
      {{"orb", image, "--keypoints", (f.dir / "text.yml").string(), "--out", out}, "text.yml"},
      {{"orb", image, "--keypoints", (f.dir / "empty.yml").string(), "--out", out}, "keypoints"},
      {{"orb", image, "--out", (f.dir / "out.txt").string()}, "out.txt"},
      {{"orb", image, "--out", out, "--wta-k", "3"}, "WTA"},
      {{"orb", image, "--out", out, "--patch-size", "19"}, "patch"},
      {{"orb", image, "--out", out, "--nfeatures", "0"}, "--nfeatures"},
      {{"orb", image, "--out", out, "--score", "sift"}, "--score"},
      {{"orb", image}, "--out"},
      {{"orb", image, "--out", (f.dir / "no" / "such" / "dir.yml").string()}, "dir.yml"},
  };
  for (const auto& [args, what] : cases) {
    SCOPED_TRACE(args[1] + " " + what);
    expect_one_line_error(run_vkslam(args), what);
    EXPECT_FALSE(fs::exists(out));
  }
  for (const auto& e : fs::directory_iterator(f.dir.path())) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
  }
}

}  // namespace
}  // namespace vkslam::test
