#include "pipelines/orb/pyramid.hpp"

#include <cmath>
#include <cstring>
#include <span>
#include <string>

#include "util/error.hpp"

namespace vkslam::orb {
namespace {

constexpr std::uint32_t kLocalX = 64;  // words (4 pixels each) of a destination row
constexpr std::uint32_t kLocalY = 1;
constexpr std::uint32_t kStripRows = 64;  // destination rows an invocation writes

std::vector<std::uint32_t> pack_taps(const std::vector<ResizeTap>& x,
                                     const std::vector<ResizeTap>& y) {
  std::vector<std::uint32_t> words;
  words.reserve(x.size() + y.size());
  for (const auto* taps : {&x, &y}) {
    for (const ResizeTap& t : *taps) {
      words.push_back(t.offset | (t.weight << 16));
    }
  }
  return words;
}

}  // namespace

std::vector<ResizeTap> linear_exact_taps(std::uint32_t src, std::uint32_t dst) {
  if (src == 0 || dst == 0) {
    throw Error("ORB resize: empty source or destination");
  }
  // OpenCV: inv_scale = dst / src (double), scale = 1 / inv_scale (softdouble: IEEE double),
  // fval = scale * (i + 0.5) - 0.5, the weight cvRound((fval - floor) * 256), ties to even.
  const double inv_scale = static_cast<double>(dst) / static_cast<double>(src);
  const double scale = 1.0 / inv_scale;
  std::vector<ResizeTap> taps(dst);
  for (std::uint32_t i = 0; i < dst; ++i) {
    const double fval = scale * (static_cast<double>(i) + 0.5) - 0.5;
    const double floor_val = std::floor(fval);
    const auto ival = static_cast<long long>(floor_val);
    if (ival >= 0 && src > 1) {
      if (ival < static_cast<long long>(src) - 1) {
        taps[i].offset = static_cast<std::uint32_t>(ival);
        taps[i].weight = static_cast<std::uint32_t>(std::nearbyint((fval - floor_val) * 256.0));
      } else {
        taps[i] = {src - 1, 0};
      }
    } else {
      taps[i] = {0, 0};
    }
  }
  return taps;
}

std::vector<ResizeTap> identity_taps(std::uint32_t size) {
  std::vector<ResizeTap> taps(size);
  for (std::uint32_t i = 0; i < size; ++i) {
    taps[i] = {i, 0};
  }
  return taps;
}

int reflect101(int p, int len) {
  if (len == 1) {
    return 0;
  }
  while (p < 0 || p >= len) {
    p = p < 0 ? -p : 2 * len - 2 - p;
  }
  return p;
}

vk::KernelDesc pyramid_level_desc() {
  vk::KernelDesc desc = vk::image_kernel_desc("orb/pyramid_level", 3, kLocalX, kLocalY);
  desc.push_constant_bytes = sizeof(PyramidLevelPush);
  desc.spec.set(2, kStripRows);
  return desc;
}

PyramidStage::PyramidStage(vk::Context& context, const OrbParams& params, LevelSize image)
    : params_(params),
      image_(image),
      layouts_(level_layouts(params, image)),
      kernel_(context, pyramid_level_desc()),
      input_(context, "orb input", (std::size_t{image.width} * image.height + 3) / 4 * 4,
             vk::Tier::Host) {
  for (int l = 0; l < levels(); ++l) {
    const LevelLayout& dst = layouts_[l];
    levels_.emplace_back(context, "orb level " + std::to_string(l), dst.bytes(), vk::Tier::Dram);
    std::vector<ResizeTap> tx, ty;
    if (l == params.first_level) {
      tx = identity_taps(dst.size.width);
      ty = identity_taps(dst.size.height);
    } else {
      const LevelSize src = l < params.first_level ? image : layouts_[l - 1].size;
      tx = linear_exact_taps(src.width, dst.size.width);
      ty = linear_exact_taps(src.height, dst.size.height);
    }
    const std::vector<std::uint32_t> words = pack_taps(tx, ty);
    taps_.emplace_back(context, "orb resize taps " + std::to_string(l), words.size() * 4,
                       vk::Tier::Dram);
    taps_.back().upload(std::span<const std::uint32_t>(words));
  }
  input_.fill(0);
}

void PyramidStage::add_nodes(vk::Graph& graph) {
  if (added_) {
    throw Error("ORB pyramid: its nodes are already in a graph");
  }
  added_ = true;
  for (int l = 0; l < levels(); ++l) {
    const LevelLayout& dst = layouts_[l];
    const bool from_input = l <= params_.first_level;
    PyramidLevelPush push{};
    if (from_input) {
      push.src_width = image_.width;
      push.src_height = image_.height;
      push.src_border = 0;
      push.src_stride = image_.width;
    } else {
      const LevelLayout& src = layouts_[l - 1];
      push.src_width = src.size.width;
      push.src_height = src.size.height;
      push.src_border = src.border;
      push.src_stride = src.stride;
    }
    push.dst_width = dst.size.width;
    push.dst_height = dst.size.height;
    push.dst_border = dst.border;
    push.dst_stride = dst.stride;
    push.dst_rows = dst.rows;
    graph
        .dispatch("orb/pyramid_level " + std::to_string(l), kernel_,
                  {vk::groups_for(dst.stride / 4, kLocalX),
                   vk::groups_for(dst.rows, kLocalY * kStripRows), 1})
        .read(0, from_input ? input_ : levels_[l - 1])
        .write(1, levels_[l])
        .read(2, taps_[l])
        .push(push);
  }
}

void PyramidStage::upload(const cv::Mat& gray) {
  if (gray.type() != CV_8UC1 || gray.cols != static_cast<int>(image_.width) ||
      gray.rows != static_cast<int>(image_.height)) {
    throw Error("ORB: expected a " + std::to_string(image_.width) + "x" +
                std::to_string(image_.height) + " 8-bit grey image, got " +
                std::to_string(gray.cols) + "x" + std::to_string(gray.rows) + " of type " +
                std::to_string(gray.type()));
  }
  std::vector<std::uint8_t> bytes(input_.size(), 0);
  for (int y = 0; y < gray.rows; ++y) {
    std::memcpy(bytes.data() + std::size_t(y) * image_.width, gray.ptr(y), image_.width);
  }
  input_.upload(bytes.data(), bytes.size());
}

std::vector<std::uint8_t> PyramidStage::download_level(int l) const {
  const vk::Buffer& buffer = level(l);
  return buffer.download_as<std::uint8_t>(buffer.size());
}

cv::Mat PyramidStage::level_mat(int l, bool with_border) const {
  const LevelLayout& layout = layouts_.at(l);
  std::vector<std::uint8_t> bytes = download_level(l);
  cv::Mat whole(static_cast<int>(layout.rows), static_cast<int>(layout.stride), CV_8UC1,
                bytes.data());
  const int b = static_cast<int>(layout.border);
  const int w = static_cast<int>(layout.size.width), h = static_cast<int>(layout.size.height);
  const cv::Rect rect = with_border ? cv::Rect(0, 0, w + 2 * b, h + 2 * b) : cv::Rect(b, b, w, h);
  return whole(rect).clone();
}

void PyramidStage::poison_outputs(std::uint32_t word) {
  for (auto& buffer : levels_) {
    buffer.fill(word);
  }
}

}  // namespace vkslam::orb
