#include "slam/datasets/icl_nuim.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <vector>

#include "slam/datasets/image_io.hpp"
#include "slam/eval/tum_text.hpp"
#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam::slam {
namespace fs = std::filesystem;

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) {
    s.remove_prefix(1);
  }
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) {
    s.remove_suffix(1);
  }
  return s;
}

// `[x, y, z]'` (the trailing transpose optional) to a vector.
Eigen::Vector3d parse_povray_vector(std::string_view value, const std::string& where,
                                    std::string_view name) {
  if (!value.empty() && value.back() == '\'') {
    value.remove_suffix(1);
  }
  value = trim(value);
  if (value.size() < 2 || value.front() != '[' || value.back() != ']') {
    throw Error(where + ": " + std::string(name) + " should be a vector [x, y, z]'");
  }
  value = value.substr(1, value.size() - 2);
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = value.find(',');
    if ((i < 2) != (comma != std::string_view::npos)) {
      throw Error(where + ": " + std::string(name) + " should have 3 components");
    }
    const std::string_view component = trim(value.substr(0, comma));
    v[i] = parse_number_field(component, static_cast<std::size_t>(i) + 1, where);
    value = i < 2 ? value.substr(comma + 1) : std::string_view{};
  }
  return v;
}

}  // namespace

PovrayCamera read_povray_camera(const fs::path& path) {
  const std::string name = path.string();
  const std::string text = util::read_text(path);
  std::map<std::string, Eigen::Vector3d> vectors;
  std::size_t line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      end = text.size();
    }
    std::string_view line = trim(std::string_view(text).substr(start, end - start));
    start = end + 1;
    ++line_number;
    if (line.empty() || line.front() == '%' || line.front() == '#') {
      continue;
    }
    const std::string where = line_location(name, line_number);
    const std::size_t equals = line.find('=');
    if (equals == std::string_view::npos) {
      throw Error(where + ": expected `name = value;`");
    }
    const std::string key(trim(line.substr(0, equals)));
    std::string_view value = trim(line.substr(equals + 1));
    if (!value.empty() && value.back() == ';') {
      value.remove_suffix(1);
    }
    if (key == "cam_pos" || key == "cam_dir" || key == "cam_up") {
      if (vectors.count(key) != 0) {
        throw Error(where + ": " + key + " given twice");
      }
      vectors[key] = parse_povray_vector(trim(value), where, key);
    }
  }
  for (const char* key : {"cam_pos", "cam_dir", "cam_up"}) {
    if (vectors.count(key) == 0) {
      throw Error(name + ": no " + key + " line (not a POV-Ray camera file?)");
    }
  }
  return {vectors["cam_pos"], vectors["cam_dir"], vectors["cam_up"]};
}

Eigen::Isometry3d povray_camera_pose(const PovrayCamera& camera) {
  if (!(camera.direction.norm() > 1e-9)) {
    throw Error("POV-Ray camera: cam_dir is zero");
  }
  const Eigen::Vector3d forward = camera.direction.normalized();
  const Eigen::Vector3d up_off_axis = camera.up - camera.up.dot(forward) * forward;
  if (!(up_off_axis.norm() > 1e-6 * std::max(1.0, camera.up.norm()))) {
    throw Error("POV-Ray camera: cam_up is zero or parallel to cam_dir");
  }
  const Eigen::Vector3d up = up_off_axis.normalized();
  // In POV-Ray's left-handed world, image right is up x direction with the usual cross product.
  const Eigen::Vector3d right = up.cross(forward);
  Eigen::Matrix3d R_povray_icl;  // ICL camera axes (x right, y up, z forward) in POV-Ray's world
  R_povray_icl << right, up, forward;
  const Eigen::Matrix3d flip_y = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  T_world_camera.linear() = flip_y * R_povray_icl * flip_y;
  T_world_camera.translation() = flip_y * camera.position;
  return T_world_camera;
}

cv::Mat read_icl_nuim_depth(const fs::path& path, const Intrinsics& intrinsics) {
  const std::string name = path.string();
  const std::string text = util::read_text(path);
  const std::size_t expected =
      static_cast<std::size_t>(intrinsics.width) * static_cast<std::size_t>(intrinsics.height);
  // Values go to a vector no larger than the text can fill (a value takes two bytes at least), so
  // a short or corrupt file costs what it holds, not a whole frame; the image is made at the end.
  std::vector<float> values;
  values.reserve(std::min(expected, text.size() / 2 + 1));
  const char* const begin = text.data();
  const char* const end = begin + text.size();
  const char* p = begin;
  while (true) {
    while (p < end && std::isspace(static_cast<unsigned char>(*p))) {
      ++p;
    }
    if (p == end) {
      break;
    }
    const std::size_t offset = static_cast<std::size_t>(p - begin);
    if (values.size() == expected) {
      throw Error(name + ": byte " + std::to_string(offset) + ": more than " +
                  std::to_string(expected) + " values (" +
                  describe_size(intrinsics.width, intrinsics.height) + ")");
    }
    double ray_m = 0.0;
    const auto [next, error] = std::from_chars(p, end, ray_m);
    const bool separated = next == end || std::isspace(static_cast<unsigned char>(*next));
    if (error != std::errc() || !separated) {
      const char* token_end = p;
      while (token_end < end && !std::isspace(static_cast<unsigned char>(*token_end)) &&
             token_end - p < 32) {
        ++token_end;
      }
      throw Error(name + ": byte " + std::to_string(offset) + ": '" + std::string(p, token_end) +
                  "' is not a number");
    }
    if (!std::isfinite(ray_m) || ray_m < 0.0) {
      throw Error(name + ": byte " + std::to_string(offset) + ": ray length " +
                  std::string(p, next) + " is not a finite distance >= 0");
    }
    const int u = static_cast<int>(values.size() % static_cast<std::size_t>(intrinsics.width));
    const int v = static_cast<int>(values.size() / static_cast<std::size_t>(intrinsics.width));
    const double x = (u - intrinsics.cx) / intrinsics.fx;
    const double y = (v - intrinsics.cy) / intrinsics.fy;
    values.push_back(static_cast<float>(ray_m / std::sqrt(x * x + y * y + 1.0)));
    p = next;
  }
  if (values.size() != expected) {
    throw Error(name + ": " + std::to_string(values.size()) + " values, expected " +
                std::to_string(expected) + " (" +
                describe_size(intrinsics.width, intrinsics.height) + "): truncated?");
  }
  return cv::Mat(intrinsics.height, intrinsics.width, CV_32FC1, values.data()).clone();
}

IclNuimDataset::IclNuimDataset(const fs::path& folder)
    : folder_(folder), intrinsics_(icl_nuim_intrinsics()) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) {
    throw Error(folder.string() + ": no such folder");
  }
  if (!fs::is_directory(folder, ec)) {
    throw Error(folder.string() + ": not a folder (expected an ICL-NUIM folder)");
  }
  static const std::regex depth_name(R"(scene_00_(\d+)\.depth)");
  std::map<int, fs::path> depth_files;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, ec)) {
    const std::string file = entry.path().filename().string();
    std::smatch match;
    if (std::regex_match(file, match, depth_name)) {
      const std::string digits = match[1].str();
      if (digits.size() > 9) {
        throw Error(entry.path().string() + ": frame number too long");
      }
      const int number = std::stoi(digits);
      if (depth_files.count(number) != 0) {
        throw Error(entry.path().string() + ": frame " + std::to_string(number) +
                    " also given as " + depth_files[number].string());
      }
      depth_files[number] = entry.path();
    }
  }
  if (ec) {
    throw Error(folder.string() + ": cannot list (" + ec.message() + ")");
  }
  if (depth_files.empty()) {
    throw Error(folder.string() + ": no scene_00_NNNN.depth files (not an ICL-NUIM folder)");
  }
  int expected_number = depth_files.begin()->first;
  bool has_cameras = false;
  for (const auto& [number, depth] : depth_files) {
    if (number != expected_number) {
      char missing[64];
      std::snprintf(missing, sizeof missing, "scene_00_%04d.depth", expected_number);
      throw Error((folder / missing).string() + ": missing frame (frames " +
                  std::to_string(depth_files.begin()->first) + " to " +
                  std::to_string(depth_files.rbegin()->first) + " are present around it)");
    }
    FrameFiles files;
    files.number = number;
    files.depth = depth;
    files.rgb = fs::path(depth).replace_extension(".png");
    const fs::path camera = fs::path(depth).replace_extension(".txt");
    if (!fs::is_regular_file(files.rgb, ec)) {
      throw Error(files.rgb.string() + ": no such file (the colour image of " +
                  depth.filename().string() + ")");
    }
    const bool has_camera = fs::is_regular_file(camera, ec);
    if (frames_.empty()) {
      has_cameras = has_camera;
    } else if (has_camera && !has_cameras) {
      throw Error(fs::path(frames_.front().depth).replace_extension(".txt").string() +
                  ": no such file (the camera of the first frame; " + camera.filename().string() +
                  " exists)");
    } else if (!has_camera && has_cameras) {
      throw Error(camera.string() + ": no such file (the camera of " + depth.filename().string() +
                  "; earlier frames have one)");
    }
    if (has_camera) {
      files.camera = camera;
    }
    frames_.push_back(std::move(files));
    ++expected_number;
  }
  const fs::path intrinsics_file = folder / "intrinsics.txt";
  if (fs::exists(intrinsics_file, ec)) {
    intrinsics_ = read_intrinsics_file(intrinsics_file);
  }
}

std::string IclNuimDataset::name() const {
  return "ICL-NUIM " + folder_name(folder_);
}

RgbdFrame IclNuimDataset::frame(std::size_t i) const {
  if (i >= frames_.size()) {
    throw std::out_of_range("ICL-NUIM frame " + std::to_string(i) + " of " +
                            std::to_string(frames_.size()));
  }
  const FrameFiles& files = frames_[i];
  RgbdFrame frame;
  frame.timestamp = files.number;
  frame.rgb_timestamp = files.number;
  frame.depth_m = read_icl_nuim_depth(files.depth, intrinsics_);
  frame.rgb = read_image(files.rgb, cv::IMREAD_COLOR);
  if (frame.rgb.size() != frame.depth_m.size()) {
    throw Error(files.rgb.string() + ": colour image is " +
                describe_size(frame.rgb.cols, frame.rgb.rows) + ", the depth " +
                describe_size(frame.depth_m.cols, frame.depth_m.rows));
  }
  if (!files.camera.empty()) {
    try {
      frame.T_world_camera = povray_camera_pose(read_povray_camera(files.camera));
    } catch (const Error& e) {
      const std::string message = e.what();
      if (message.rfind(files.camera.string(), 0) == 0) {
        throw;
      }
      throw Error(files.camera.string() + ": " + message);
    }
  }
  return frame;
}

}  // namespace vkslam::slam
