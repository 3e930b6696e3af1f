// `vkslam segment`: a segmentation network (ONNX, TFLite or built-in) on the GPU over an image or
// a folder of images: person masks (or class maps), overlays and per-layer GPU times.
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/command.hpp"
#include "slam/datasets/image_io.hpp"
#include "slam/segmentation/model_segmenter.hpp"
#include "slam/segmentation/segmentation_run.hpp"
#include "util/error.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

struct SegmentOptions {
  std::string input;
  std::string model;
  std::string out;
  std::string precision = "fp32";
  std::string calibration;
  std::uint32_t bench = 0;
  slam::SegmentRunOptions run;
  bool json = false;
};

int run(SegmentOptions& o) {
  if (o.out.empty() && o.bench == 0) {
    throw Error("--out is required (unless --bench)");
  }
  const auto images = slam::list_images(o.input);
  // Read before the network is built, so that an unreadable input fails at once.
  const cv::Mat first_image = slam::read_image(images.front(), cv::IMREAD_COLOR);
  const slam::SegmentationModel model = slam::load_segmentation_model(o.model);
  const cnn::Precision precision =
      o.precision == "int8" ? cnn::Precision::Int8 : cnn::Precision::Fp32;
  std::vector<cv::Mat> calibration;
  if (precision == cnn::Precision::Int8) {
    calibration = o.calibration.empty() ? slam::read_calibration_images(images)
                                        : slam::read_calibration_images(o.calibration);
  }
  vk::Context context;
  slam::ModelSegmenter segmenter(context, model, precision, std::move(calibration));
  if (model.random_weights) {
    std::fprintf(stderr, "segment: %s has random weights: its masks mean nothing\n",
                 o.model.c_str());
  }
  if (!model.missing_card_notice.empty() && !o.run.quiet) {
    std::fprintf(stderr, "segment: note: %s\n", model.missing_card_notice.c_str());
  }

  if (o.bench > 0) {
    const cv::Mat& image = first_image;
    segmenter.segment(image);  // warm-up
    std::vector<double> wall_ms, gpu_ms;
    for (std::uint32_t i = 0; i < o.bench; ++i) {
      const auto start = std::chrono::steady_clock::now();
      segmenter.segment(image);
      wall_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
      gpu_ms.push_back(segmenter.last_gpu_ms());
    }
    std::printf("model=%s\nprecision=%s\ndevice=%s\ngpu_ms=%.3f\nmedian_ms=%.3f\n",
                model.description.c_str(), segmenter.precision_name(), context.info().name.c_str(),
                util::median(gpu_ms), util::median(wall_ms));
    return 0;
  }

  o.run.quiet = o.run.quiet || o.json;
  const slam::SegmentRunSummary s = slam::run_segmentation(segmenter, images, o.run, o.out);
  if (o.json) {
    nlohmann::json j = {{"out", o.out},
                        {"model", model.description},
                        {"precision", segmenter.precision_name()},
                        {"device", context.info().name},
                        {"images", s.images},
                        {"median_gpu_ms", s.median_gpu_ms},
                        {"person_fraction", s.person_fraction}};
    std::printf("%s\n", j.dump(2).c_str());
  } else if (!o.run.quiet) {
    std::printf("segment: %zu images with %s (%s) on %s, median %.1f ms GPU each; wrote %s\n",
                s.images, model.description.c_str(), segmenter.precision_name(),
                context.info().name.c_str(), s.median_gpu_ms, o.out.c_str());
  }
  return 0;
}

const Registration registration{{
    "segment",
    "Segment people (or classes) in images with an ONNX, TFLite or built-in network on the GPU: "
    "masks, overlays and per-layer timings",
    [](CLI::App& app) {
      auto o = std::make_shared<SegmentOptions>();
      app.add_option("input", o->input, "An image, or a folder of .png/.jpg images")->required();
      app.add_option("--model", o->model,
                     "An .onnx or .tflite file (with an optional <file>.json model card), or "
                     "builtin:person, builtin:selfie, builtin:selfie-landscape, builtin:segnet")
          ->required();
      app.add_option("--out", o->out,
                     "Output folder: <name>.mask.png, <name>.overlay.png, timings.csv (replaced "
                     "only when complete)");
      app.add_option("--precision", o->precision,
                     "fp32, or int8: the DS-SLAM seed's 8-bit dynamic fixed point")
          ->check(CLI::IsMember({"fp32", "int8"}))
          ->capture_default_str();
      app.add_option("--calibration", o->calibration,
                     "int8: a folder of images to choose the fraction lengths on (default: up "
                     "to 8 of the input images)");
      app.add_flag("--labels", o->run.labels,
                   "Masks hold the class index (default for models without a person output)");
      app.add_option("--bench", o->bench,
                     "Segment the first image N times after a warm-up; print median_ms and write "
                     "nothing")
          ->check(CLI::Range(1u, 100000u));
      app.add_flag("--quiet", o->run.quiet, "No progress or summary");
      app.add_flag("--json", o->json, "Print the summary as JSON");
      return [o] { return run(*o); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
