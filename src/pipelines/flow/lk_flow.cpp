#include "pipelines/flow/lk_flow.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "util/error.hpp"
#include "vk/buffer.hpp"

namespace vkslam::flow {
namespace {

// 64 along x: lavapipe vectorises 8 lanes along x and runs a workgroup on one thread.
constexpr std::uint32_t kLocalX = 64;
// lk_track's lanes a point (a power of two: its reduction halves them).
constexpr std::uint32_t kTrackLanes = 32;
constexpr int kMaxSide = 16384;
constexpr int kMaxWindow = 63;
constexpr int kMaxLevel = 12;
constexpr std::size_t kMaxPoints = 65535;  // the least maxComputeWorkGroupCount[0]
constexpr std::size_t kPointsHeader = 16;  // lk_track's Points: count and padding

std::string describe(ImageSize size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

std::size_t area(ImageSize size) {
  return static_cast<std::size_t>(size.width) * static_cast<std::size_t>(size.height);
}

vk::Groups image_groups(ImageSize size) {
  return {vk::groups_for(static_cast<std::uint32_t>(size.width), kLocalX),
          static_cast<std::uint32_t>(size.height), 1};
}

}  // namespace

void check_params(const LkParams& params) {
  if (params.window < 3 || params.window > kMaxWindow) {
    throw Error("optical flow: window " + std::to_string(params.window) + " is out of range (3.." +
                std::to_string(kMaxWindow) + ")");
  }
  if (params.max_level < 0 || params.max_level > kMaxLevel) {
    throw Error("optical flow: max level " + std::to_string(params.max_level) +
                " is out of range (0.." + std::to_string(kMaxLevel) + ")");
  }
  if (params.max_iterations < 1 || params.max_iterations > 1000) {
    throw Error("optical flow: " + std::to_string(params.max_iterations) +
                " iterations is out of range (1..1000)");
  }
  if (!(params.epsilon > 0) || !(params.min_eigen >= 0)) {
    throw Error("optical flow: epsilon must be positive and the eigenvalue threshold not negative");
  }
}

int pyramid_levels(ImageSize image, const LkParams& params) {
  int levels = 1;
  ImageSize size = image;
  while (levels <= params.max_level) {
    size = {(size.width + 1) / 2, (size.height + 1) / 2};
    if (size.width < params.window || size.height < params.window) {
      break;
    }
    ++levels;
  }
  return levels;
}

std::vector<LevelPlace> pyramid_layout(ImageSize image, int levels) {
  std::vector<LevelPlace> places;
  std::size_t offset = 0;
  ImageSize size = image;
  for (int l = 0; l < levels; ++l) {
    places.push_back({size, offset});
    offset += area(size);
    size = {(size.width + 1) / 2, (size.height + 1) / 2};
  }
  return places;
}

vk::KernelDesc unpack_gray_desc(ImageSize image) {
  vk::KernelDesc d = vk::image_kernel_desc("flow/unpack_gray", 2, kLocalX, 1);
  d.spec.set(2, static_cast<std::uint32_t>(image.width))
      .set(3, static_cast<std::uint32_t>(image.height));
  return d;
}

vk::KernelDesc pyr_down_desc() {
  vk::KernelDesc d = vk::image_kernel_desc("flow/pyr_down", 1, kLocalX, 1);
  d.push_constant_bytes = sizeof(PyrDownPush);
  return d;
}

vk::KernelDesc scharr_desc() {
  vk::KernelDesc d = vk::image_kernel_desc("flow/scharr", 2, kLocalX, 1);
  d.push_constant_bytes = sizeof(ScharrPush);
  return d;
}

vk::KernelDesc lk_track_desc(ImageSize image, int levels, const LkParams& params) {
  vk::KernelDesc d;
  d.shader = "flow/lk_track";
  d.storage_buffers = 5;
  d.workgroup_invocations = kTrackLanes;
  d.bram_bytes = kTrackLanes * 16;  // the reduction's vec4 a lane
  const auto samples = static_cast<std::uint32_t>(params.window * params.window);
  d.spec.set(0, kTrackLanes)
      .set(1, static_cast<std::uint32_t>(image.width))
      .set(2, static_cast<std::uint32_t>(image.height))
      .set(3, static_cast<std::uint32_t>(levels))
      .set(4, static_cast<std::uint32_t>(params.window))
      .set(5, static_cast<std::uint32_t>(params.max_iterations))
      .set(6, static_cast<float>(params.epsilon))
      .set(7, static_cast<float>(params.min_eigen))
      .set(8, (samples + kTrackLanes - 1) / kTrackLanes);
  return d;
}

struct PyramidalLk::Impl {
  Impl(vk::Context& context, ImageSize image, std::size_t max_points, const LkParams& params,
       int levels)
      : layout(pyramid_layout(image, levels)),
        pyramid_floats(layout.back().offset + area(layout.back().size)),
        previous_gray(context, "flow/previous_gray", (area(image) + 3) / 4 * 4, vk::Tier::Host),
        current_gray(context, "flow/current_gray", (area(image) + 3) / 4 * 4, vk::Tier::Host),
        previous_pyramid(context, "flow/previous_pyramid", pyramid_floats * 4, vk::Tier::Dram),
        current_pyramid(context, "flow/current_pyramid", pyramid_floats * 4, vk::Tier::Dram),
        gradients(context, "flow/gradients", pyramid_floats * 8, vk::Tier::Dram),
        points(context, "flow/points", kPointsHeader + max_points * 8, vk::Tier::Host),
        tracks(context, "flow/tracks", max_points * sizeof(Track), vk::Tier::Host),
        unpack_kernel(context, unpack_gray_desc(image)),
        pyr_down_kernel(context, pyr_down_desc()),
        scharr_kernel(context, scharr_desc()),
        track_kernel(context, lk_track_desc(image, levels, params)),
        graph(context, "flow") {
    previous_gray.fill(0);
    current_gray.fill(0);
    points.fill(0);
    const char* names[2] = {"previous", "current"};
    vk::Buffer* grays[2] = {&previous_gray, &current_gray};
    vk::Buffer* pyramids[2] = {&previous_pyramid, &current_pyramid};
    for (int f = 0; f < 2; ++f) {
      graph
          .dispatch(std::string("flow/unpack_gray ") + names[f], unpack_kernel, image_groups(image))
          .read(0, *grays[f])
          .write(1, *pyramids[f]);
      for (int l = 1; l < levels; ++l) {
        const LevelPlace& src = layout[l - 1];
        const LevelPlace& dst = layout[l];
        const PyrDownPush push{static_cast<std::uint32_t>(src.size.width),
                               static_cast<std::uint32_t>(src.size.height),
                               static_cast<std::uint32_t>(src.offset),
                               static_cast<std::uint32_t>(dst.size.width),
                               static_cast<std::uint32_t>(dst.size.height),
                               static_cast<std::uint32_t>(dst.offset)};
        graph
            .dispatch(std::string("flow/pyr_down ") + names[f] + " " + std::to_string(l),
                      pyr_down_kernel, image_groups(dst.size))
            .read_write(0, *pyramids[f])
            .push(push);
      }
    }
    for (int l = 0; l < levels; ++l) {
      const LevelPlace& place = layout[l];
      const ScharrPush push{static_cast<std::uint32_t>(place.size.width),
                            static_cast<std::uint32_t>(place.size.height),
                            static_cast<std::uint32_t>(place.offset)};
      graph.dispatch("flow/scharr " + std::to_string(l), scharr_kernel, image_groups(place.size))
          .read(0, previous_pyramid)
          .write(1, gradients)
          .push(push);
    }
    // One workgroup a point, and each run dispatches as many as it has points (set_groups): on
    // lavapipe an idle workgroup costs about half a busy one.
    track_node = &graph
                      .dispatch("flow/lk_track", track_kernel,
                                {static_cast<std::uint32_t>(max_points), 1, 1})
                      .read(0, previous_pyramid)
                      .read(1, gradients)
                      .read(2, current_pyramid)
                      .read(3, points)
                      .write(4, tracks);
    graph.record();
  }

  std::vector<cv::Mat> download_pyramid(const vk::Buffer& buffer, int channels) const {
    std::vector<cv::Mat> levels;
    for (const LevelPlace& place : layout) {
      cv::Mat level(place.size.height, place.size.width, CV_32FC(channels));
      buffer.download(level.data, area(place.size) * 4 * channels, place.offset * 4 * channels);
      levels.push_back(level);
    }
    return levels;
  }

  std::vector<LevelPlace> layout;
  std::size_t pyramid_floats;
  vk::Buffer previous_gray, current_gray, previous_pyramid, current_pyramid, gradients, points,
      tracks;
  vk::Kernel unpack_kernel, pyr_down_kernel, scharr_kernel, track_kernel;
  vk::Graph graph;
  const vk::Node* track_node = nullptr;
};

PyramidalLk::PyramidalLk(vk::Context& context, ImageSize image, std::size_t max_points,
                         LkParams params)
    : image_(image), max_points_(max_points), params_(params) {
  if (image.width <= 0 || image.height <= 0 || image.width > kMaxSide || image.height > kMaxSide) {
    throw Error("optical flow: image size " + describe(image) + " is out of range (1.." +
                std::to_string(kMaxSide) + ")");
  }
  if (max_points == 0 || max_points > kMaxPoints) {
    throw Error("optical flow: " + std::to_string(max_points) +
                " points a frame is out of range (1.." + std::to_string(kMaxPoints) + ")");
  }
  check_params(params);
  levels_ = pyramid_levels(image, params);
  impl_ = std::make_unique<Impl>(context, image, max_points, params, levels_);
}

PyramidalLk::~PyramidalLk() = default;

const vk::Graph& PyramidalLk::graph() const {
  return impl_->graph;
}

namespace {

void upload_gray(vk::Buffer& buffer, const cv::Mat& gray, ImageSize size, const char* which) {
  if (gray.type() != CV_8UC1 || gray.cols != size.width || gray.rows != size.height) {
    throw Error(std::string("optical flow: the ") + which + " frame must be a " + describe(size) +
                " 8-bit grey image, got " + std::to_string(gray.cols) + "x" +
                std::to_string(gray.rows) + " of type " + std::to_string(gray.type()));
  }
  std::vector<std::uint8_t> bytes(buffer.size(), 0);
  for (int y = 0; y < gray.rows; ++y) {
    std::memcpy(bytes.data() + static_cast<std::size_t>(y) * size.width, gray.ptr(y),
                static_cast<std::size_t>(size.width));
  }
  buffer.upload(bytes.data(), bytes.size());
}

}  // namespace

FlowResult PyramidalLk::track(const cv::Mat& previous, const cv::Mat& current,
                              const std::vector<cv::Point2f>& points) {
  if (points.size() > max_points_) {
    throw Error("optical flow: " + std::to_string(points.size()) + " points, but it was made for " +
                std::to_string(max_points_) + " a frame");
  }
  upload_gray(impl_->previous_gray, previous, image_, "previous");
  upload_gray(impl_->current_gray, current, image_, "current");
  FlowResult result;
  if (points.empty()) {
    return result;
  }
  std::vector<std::uint32_t> header{static_cast<std::uint32_t>(points.size()), 0, 0, 0};
  impl_->points.upload(header.data(), kPointsHeader);
  impl_->points.upload(points.data(), points.size() * 8, kPointsHeader);
  impl_->graph.set_groups(*impl_->track_node, {static_cast<std::uint32_t>(points.size()), 1, 1});
  impl_->graph.run();
  const auto tracks = impl_->tracks.download_as<Track>(points.size());
  result.tracked.reserve(points.size());
  result.found.reserve(points.size());
  result.min_eigen.reserve(points.size());
  for (const Track& t : tracks) {
    result.tracked.emplace_back(t.x, t.y);
    result.found.push_back(t.found == 1 ? 1 : 0);
    result.min_eigen.push_back(t.min_eigen);
  }
  return result;
}

std::vector<cv::Mat> PyramidalLk::previous_pyramid() const {
  return impl_->download_pyramid(impl_->previous_pyramid, 1);
}

std::vector<cv::Mat> PyramidalLk::current_pyramid() const {
  return impl_->download_pyramid(impl_->current_pyramid, 1);
}

std::vector<cv::Mat> PyramidalLk::gradients() const {
  return impl_->download_pyramid(impl_->gradients, 2);
}

void PyramidalLk::poison_outputs(std::uint32_t word) {
  for (vk::Buffer* b :
       {&impl_->previous_pyramid, &impl_->current_pyramid, &impl_->gradients, &impl_->tracks}) {
    b->fill(word);
  }
}

}  // namespace vkslam::flow
