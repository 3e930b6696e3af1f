#include "slam/datasets/dataset.hpp"

#include <cmath>
#include <cstdio>

#include "slam/datasets/icl_nuim.hpp"
#include "slam/datasets/slambench_raw.hpp"
#include "slam/datasets/tum_rgbd.hpp"
#include "slam/eval/tum_text.hpp"
#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::slam {
namespace fs = std::filesystem;

Intrinsics icl_nuim_intrinsics() {
  return {481.2, 480.0, 319.5, 239.5, 640, 480};
}

Intrinsics read_intrinsics_file(const fs::path& path) {
  const std::string name = path.string();
  const std::string text = util::read_text(path);  // the records' fields point into it
  const std::vector<TextRecord> records = split_tum_text(text);
  if (records.empty()) {
    throw Error(name + ": no `fx fy cx cy width height` line");
  }
  if (records.size() > 1) {
    throw Error(line_location(name, records[1].line_number) +
                ": expected one line `fx fy cx cy width height`, found a second");
  }
  const TextRecord& record = records.front();
  const std::string where = line_location(name, record.line_number);
  if (record.fields.size() != 6) {
    throw Error(where + ": expected 6 fields (fx fy cx cy width height), found " +
                std::to_string(record.fields.size()));
  }
  double v[6];
  for (std::size_t i = 0; i < 6; ++i) {
    v[i] = parse_number_field(record.fields[i], i + 1, where);
  }
  if (!(v[0] > 0 && v[1] > 0)) {
    throw Error(where + ": focal lengths must be positive");
  }
  for (int i : {4, 5}) {
    if (!(v[i] >= 1 && v[i] <= 65536 && v[i] == std::floor(v[i]))) {
      throw Error(where + ": field " + std::to_string(i + 1) + " ('" +
                  std::string(record.fields[i]) + "') is not an image size in pixels");
    }
  }
  return {v[0], v[1], v[2], v[3], static_cast<int>(v[4]), static_cast<int>(v[5])};
}

std::string format_intrinsics_file(const Intrinsics& intrinsics) {
  char line[256];
  std::snprintf(line, sizeof line, "%.17g %.17g %.17g %.17g %d %d\n", intrinsics.fx, intrinsics.fy,
                intrinsics.cx, intrinsics.cy, intrinsics.width, intrinsics.height);
  return std::string(
             "# pinhole camera, pixels; x right, y down, z forward\n"
             "# fx fy cx cy width height\n") +
         line;
}

std::unique_ptr<Dataset> open_dataset(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw Error(path.string() + ": no such file or folder");
  }
  if (fs::is_directory(path, ec)) {
    if (fs::exists(path / "rgb.txt", ec) || fs::exists(path / "associations.txt", ec)) {
      return std::make_unique<TumRgbdDataset>(path);
    }
    if (fs::exists(path / "scene_00_0000.depth", ec)) {
      return std::make_unique<IclNuimDataset>(path);
    }
    throw Error(path.string() +
                ": not a dataset folder (no rgb.txt or associations.txt as in TUM RGB-D, no "
                "scene_00_0000.depth as in ICL-NUIM)");
  }
  if (path.extension() == ".raw") {
    return std::make_unique<SlambenchRawDataset>(path);
  }
  throw Error(path.string() +
              ": not a dataset (expected a TUM RGB-D or ICL-NUIM folder or a SLAMBench .raw file)");
}

std::unique_ptr<Dataset> open_dataset(const fs::path& path, const std::string& format) {
  if (format == "tum") {
    return std::make_unique<TumRgbdDataset>(path);
  }
  if (format == "iclnuim") {
    return std::make_unique<IclNuimDataset>(path);
  }
  if (format == "raw") {
    return std::make_unique<SlambenchRawDataset>(path);
  }
  if (format != "auto") {
    throw Error("dataset format '" + format + "': expected auto, tum, iclnuim or raw");
  }
  return open_dataset(path);
}

}  // namespace vkslam::slam
