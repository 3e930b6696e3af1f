#include "slam/segmentation/segmentation_run.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "slam/datasets/image_io.hpp"
#include "slam/viz/viz.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/progress.hpp"
#include "util/stats.hpp"

namespace vkslam::slam {
namespace {

namespace fs = std::filesystem;

bool is_image(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp";
}

}  // namespace

std::vector<fs::path> list_images(const fs::path& image_or_dir) {
  if (fs::is_regular_file(image_or_dir))
    return {image_or_dir};
  if (!fs::is_directory(image_or_dir)) {
    throw Error(image_or_dir.string() + ": no such image or folder");
  }
  std::vector<fs::path> images;
  for (const auto& entry : fs::directory_iterator(image_or_dir)) {
    if (entry.is_regular_file() && is_image(entry.path()))
      images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end());
  if (images.empty()) {
    throw Error(image_or_dir.string() + ": no .png, .jpg or .bmp images in the folder");
  }
  return images;
}

cv::Mat person_mask(const cnn::Segmentation& segmentation, const SegmentationModel& model) {
  if (!segmentation.person_probability.empty()) {
    cv::Mat mask;
    cv::compare(segmentation.person_probability, 0.5, mask, cv::CMP_GT);
    return mask;
  }
  cv::Mat mask;
  cv::compare(segmentation.classes, model.options.person_class, mask, cv::CMP_EQ);
  return mask;
}

cv::Mat mask_overlay(const cv::Mat& image, const cv::Mat& mask, bool labels) {
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = image;
  }
  return viz::label_overlay(bgr, labels ? mask : mask / 255);
}

SegmentRunSummary run_segmentation(ModelSegmenter& segmenter, const std::vector<fs::path>& images,
                                   const SegmentRunOptions& options, const fs::path& out_dir) {
  const SegmentationModel& model = segmenter.model();
  const bool labels = options.labels || !model.person();
  util::StagedDirectory out(out_dir);
  util::Progress progress("segment", images.size());
  progress.set_quiet(options.quiet);
  SegmentRunSummary summary;
  std::vector<double> gpu_ms;
  for (const fs::path& path : images) {
    const cv::Mat image = read_image(path, cv::IMREAD_COLOR);
    const cnn::Segmentation s = segmenter.segment(image);
    gpu_ms.push_back(segmenter.last_gpu_ms());
    cv::Mat mask = labels ? s.classes : person_mask(s, model);
    if (!labels) {
      summary.person_fraction.push_back(static_cast<double>(cv::countNonZero(mask)) /
                                        static_cast<double>(mask.total()));
    }
    const std::string name = path.stem().string();
    const auto mask_png = viz::encode_png(mask);
    const auto overlay_png = viz::encode_png(mask_overlay(image, mask, labels));
    util::write_file_atomic(out.path() / (name + ".mask.png"), mask_png);
    util::write_file_atomic(out.path() / (name + ".overlay.png"), overlay_png);
    if (summary.first_overlay_png.empty()) {
      summary.first_overlay_png = overlay_png;
      summary.first_mask_png = mask_png;
    }
    progress.advance();
  }
  progress.finish();
  summary.images = images.size();
  summary.median_gpu_ms = util::median(gpu_ms);
  summary.node_timings = segmenter.timings();
  std::string csv = "node,median_ms,total_ms,runs\n";
  for (const vk::NodeTiming& t : summary.node_timings) {
    char row[256];
    std::snprintf(row, sizeof(row), "%s,%.4f,%.4f,%zu\n", t.name.c_str(), t.median_ms, t.total_ms,
                  t.runs);
    csv += row;
  }
  util::write_text_atomic(out.path() / "timings.csv", csv);
  out.commit();
  return summary;
}

}  // namespace vkslam::slam
