// `vkslam orb`: the ORB extractor on the GPU, a drop-in for cv::ORB: keypoints and descriptors
// of one image to OpenCV FileStorage YAML, optionally drawn on the image.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "cli/command.hpp"
#include "cli/keypoints_file.hpp"
#include "pipelines/orb/extractor.hpp"
#include "slam/datasets/image_io.hpp"
#include "slam/viz/viz.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

namespace fs = std::filesystem;

struct OrbOptions {
  std::string image;
  orb::OrbParams params;
  std::string score = "harris";
  std::string keypoints;
  std::string out;
  std::string draw;
  std::uint32_t bench = 0;
  bool quiet = false;
};

// As cv::ORB takes an image: 8-bit grey as it is, colour through COLOR_BGR2GRAY.
cv::Mat read_gray(const std::string& path) {
  cv::Mat image = slam::read_image(path, cv::IMREAD_UNCHANGED);
  if (image.depth() != CV_8U) {
    throw Error(path + ": " + std::to_string(image.elemSize1() * 8) +
                "-bit samples; ORB takes 8-bit images");
  }
  cv::Mat gray;
  switch (image.channels()) {
    case 1:
      return image;
    case 3:
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
      return gray;
    case 4:
      cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
      return gray;
    default:
      throw Error(path + ": " + std::to_string(image.channels()) + " channels; expected 1, 3 or 4");
  }
}

int run(OrbOptions& o) {
  if (o.out.empty() && o.bench == 0) {
    throw Error("--out is required (unless --bench)");
  }
  o.params.score = o.score == "fast" ? orb::ScoreType::Fast : orb::ScoreType::Harris;
  orb::check_params(o.params);
  const cv::Mat gray = read_gray(o.image);
  std::vector<cv::KeyPoint> given;
  if (!o.keypoints.empty()) {
    given = read_keypoints(o.keypoints);
  }
  vk::Context context;
  orb::OrbExtractor extractor(
      context, o.params,
      {static_cast<std::uint32_t>(gray.cols), static_cast<std::uint32_t>(gray.rows)});
  const auto extract = [&] {
    orb::OrbFeatures f;
    if (o.keypoints.empty()) {
      f = extractor.extract(gray);
    } else {
      f.keypoints = given;
      f.descriptors = extractor.compute(gray, f.keypoints);
    }
    return f;
  };

  if (o.bench > 0) {
    extract();  // warm-up: pipelines, first-use allocations
    std::vector<double> wall_ms;
    std::map<std::string, std::vector<double>> kernel_ms;
    for (std::uint32_t i = 0; i < o.bench; ++i) {
      const auto start = std::chrono::steady_clock::now();
      extract();
      wall_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
      for (const auto& [kernel, ms] : extractor.last_timings().kernel_ms) {
        kernel_ms[kernel].push_back(ms);
      }
    }
    for (const auto& [kernel, ms] : kernel_ms) {
      std::printf("%s_ms=%.3f\n", kernel.c_str(), util::median(ms));
    }
    std::printf("device=%s\nmedian_ms=%.3f\n", context.info().name.c_str(), util::median(wall_ms));
    return 0;
  }

  const orb::OrbFeatures f = extract();
  write_features(o.out, f.keypoints, f.descriptors);
  if (!o.draw.empty()) {
    cv::Mat drawn;
    cv::drawKeypoints(gray, f.keypoints, drawn, cv::Scalar(0, 255, 0),
                      cv::DrawMatchesFlags::DRAW_RICH_KEYPOINTS);
    util::write_file_atomic(o.draw, slam::viz::encode_png(drawn));
  }
  if (!o.quiet) {
    std::printf("orb: %zu keypoints in %.1f ms GPU on %s; wrote %s%s%s\n", f.keypoints.size(),
                extractor.last_timings().gpu_ms, context.info().name.c_str(), o.out.c_str(),
                o.draw.empty() ? "" : " and ", o.draw.c_str());
  }
  return 0;
}

const Registration registration{{
    "orb",
    "ORB keypoints and descriptors of an image on the GPU, as cv::ORB computes them, to OpenCV "
    "FileStorage",
    [](CLI::App& app) {
      auto o = std::make_shared<OrbOptions>();
      orb::OrbParams& p = o->params;
      app.add_option("image", o->image, "The image (any format OpenCV reads; colour is made grey)")
          ->required();
      app.add_option("--nfeatures", p.nfeatures, "The most features to keep")
          ->check(CLI::Range(1, 1000000))
          ->capture_default_str();
      app.add_option("--scale-factor", p.scale_factor, "Pyramid decimation ratio, above 1")
          ->check(CLI::Range(1.001f, 4.0f))
          ->capture_default_str();
      app.add_option("--levels", p.nlevels, "Pyramid levels")
          ->check(CLI::Range(1, 16))
          ->capture_default_str();
      app.add_option("--edge-threshold", p.edge_threshold,
                     "Border in pixels where no features are detected")
          ->check(CLI::Range(0, 1000))
          ->capture_default_str();
      app.add_option("--first-level", p.first_level, "The level the input image is")
          ->check(CLI::Range(0, 15))
          ->capture_default_str();
      app.add_option("--wta-k", p.wta_k, "Points each descriptor element compares (only 2)")
          ->capture_default_str();
      app.add_option("--score", o->score, "Keypoint ranking: harris or fast")
          ->check(CLI::IsMember({"harris", "fast"}))
          ->capture_default_str();
      app.add_option("--patch-size", p.patch_size,
                     "Patch diameter of the orientation and descriptor (only 31)")
          ->capture_default_str();
      app.add_option("--fast-threshold", p.fast_threshold, "FAST's intensity threshold")
          ->check(CLI::Range(0, 255))
          ->capture_default_str();
      app.add_option("--keypoints", o->keypoints,
                     "Describe these keypoints (FileStorage with a 'keypoints' list) instead of "
                     "detecting");
      app.add_option("--out", o->out,
                     "Output: FileStorage (.yml, .xml, .json) with 'keypoints' and 'descriptors'");
      app.add_option("--draw", o->draw, "Also draw the keypoints, size and angle, to this PNG");
      app.add_option("--bench", o->bench,
                     "Extract N times after a warm-up; print per-kernel GPU and median_ms (upload "
                     "to download) and write nothing")
          ->check(CLI::Range(1u, 100000u));
      app.add_flag("--quiet", o->quiet, "No summary line");
      return [o] { return run(*o); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
