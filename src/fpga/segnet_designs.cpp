// The DS-SLAM seed's SegNet accelerator on the HERO platform's Arria 10 GX 1150
// (ds-slam-segnet-fpga.txt), written from its text: 8-bit dynamic fixed point, 202 MHz, all 1518
// DSPs on convolution (Table 2), weights read once per layer and kept stationary, input maps
// read in batches through ping-pong buffers while the convolution units work (sec. 4.3), so a
// layer's transfers overlap its computation (a streaming schedule), DRAM at the stated 1234 MB/s.
// Each of the 26 convolutions runs in one of the four pipeline modes of the seed's sequence:
//   00 conv; 01 conv + max pool, pooled map and indices to DRAM; 10 conv + unpool, indices read
//   ahead from DRAM, the unpooled map written; 11 conv + pool + unpool, indices on chip.
//
// Facts the seed does not state, and what the model assumes instead:
// - the input size: 360 x 480, SegNet's own (the seed gives none);
// - the classes: 21 (DS-SLAM's SegNet is trained on PASCAL VOC: 20 classes and background);
// - MACs a DSP completes a cycle: 2 (an Arria 10 variable-precision DSP block holds two 18 x 19
//   multipliers, each takes one 8-bit product);
// - the pipeline depth: the 3 x 3 window's line-buffer fill, two rows and two pixels;
// - indices: one byte per pooled value (the position in its 2 x 2 window).
#include <array>
#include <string>
#include <tuple>

#include "fpga/catalogue.hpp"

namespace vkslam::fpga {
namespace {

constexpr double kClockMhz = 202;
constexpr int kDsps = 1518;
constexpr int kMacsPerDspCycle = 2;
constexpr std::int64_t kHeight = 360;
constexpr std::int64_t kWidth = 480;
constexpr std::int64_t kClasses = 21;
constexpr const char* kModes =
    "00-01-00-01-00-00-01-00-00-01-00-00-11-00-00-10-00-00-10-00-00-10-00-10-00-00";

struct ConvLayer {
  std::int64_t c_in, c_out, height, width;
  std::string mode;
  std::int64_t unpooled_height, unpooled_width;  // mode 10: the map the unpooling fills
};

// VGG16's 13 convolutions, then the mirrored decoder; the maps halve at each pool (floor) and
// return to the encoder's sizes at each unpool.
std::vector<ConvLayer> segnet_layers() {
  const std::array<std::vector<std::int64_t>, 5> encoder = {
      {{64, 64}, {128, 128}, {256, 256, 256}, {512, 512, 512}, {512, 512, 512}}};
  const std::array<std::vector<std::int64_t>, 5> decoder = {
      {{512, 512, 512}, {512, 512, 256}, {256, 256, 128}, {128, 64}, {64, kClasses}}};
  std::vector<ConvLayer> layers;
  std::vector<std::pair<std::int64_t, std::int64_t>> sizes;  // each encoder stage's map
  std::int64_t c = 3, h = kHeight, w = kWidth;
  for (const auto& stage : encoder) {
    sizes.emplace_back(h, w);
    for (std::int64_t c_out : stage) {
      layers.push_back({c, c_out, h, w, "00", 0, 0});
      c = c_out;
    }
    h /= 2;
    w /= 2;
  }
  // Pool 5 and unpool 5 meet in conv 13's mode 11: the decoder starts at stage 5's size.
  std::tie(h, w) = sizes.back();
  for (std::size_t s = 0; s < decoder.size(); ++s) {
    for (std::int64_t c_out : decoder[s]) {
      layers.push_back({c, c_out, h, w, "00", 0, 0});
      c = c_out;
    }
    if (s + 1 < decoder.size()) {
      std::tie(h, w) = sizes[sizes.size() - 2 - s];
      layers.back().unpooled_height = h;
      layers.back().unpooled_width = w;
    }
  }
  for (std::size_t i = 0; i < layers.size(); ++i) {
    layers[i].mode = std::string(kModes + 3 * i, 2);
  }
  return layers;
}

Annotation conv_annotation(const ConvLayer& l) {
  Annotation a;
  a.board = "arria10-gx1150";
  a.clock_mhz = kClockMhz;
  a.trip_count = l.height * l.width * l.c_out * l.c_in * 9;  // MACs
  a.initiation_interval = 1;
  a.unroll = kDsps * kMacsPerDspCycle;
  a.pipeline_depth_cycles = static_cast<int>(2 * l.width + 2);
  a.schedule = Schedule::Streaming;
  a.port_width_bytes = 64;
  const std::int64_t out = l.c_out * l.height * l.width;
  const std::int64_t pooled = l.c_out * (l.height / 2) * (l.width / 2);
  a.transfers = {{"weights, biases and fraction lengths, read once (stationary)",
                  l.c_out * l.c_in * 9 + 5 * l.c_out, 1, Direction::Read},
                 {"input feature map (int8, ping-pong batches)", l.c_in * l.height * l.width, 1,
                  Direction::Read}};
  if (l.mode == "00") {
    a.transfers.push_back({"output feature map", out, 1, Direction::Write});
  } else if (l.mode == "01") {
    a.transfers.push_back({"pooled feature map", pooled, 1, Direction::Write});
    a.transfers.push_back({"pooling indices", pooled, 1, Direction::Write});
  } else if (l.mode == "10") {
    a.transfers.push_back({"pooling indices, read ahead", out, 1, Direction::Read});
    a.transfers.push_back({"unpooled feature map", l.c_out * l.unpooled_height * l.unpooled_width,
                           1, Direction::Write});
  } else {  // 11: pooled and unpooled on chip, the indices never leave it
    a.transfers.push_back({"unpooled feature map", out, 1, Direction::Write});
  }
  return a;
}

Design design(std::string name, std::string variant, Annotation annotation, std::string reference) {
  Design d;
  d.name = std::move(name);
  d.variant = std::move(variant);
  d.seed = "ds-slam-segnet-fpga.txt";
  d.annotation = std::move(annotation);
  d.reference = std::move(reference);
  return d;
}

}  // namespace

std::vector<Design> segnet_designs() {
  std::vector<Design> designs;
  const std::vector<ConvLayer> layers = segnet_layers();
  Annotation whole;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const ConvLayer& l = layers[i];
    Annotation a = conv_annotation(l);
    whole.trip_count += a.trip_count;
    for (const Transfer& t : a.transfers) {
      whole.transfers.push_back(
          {"conv " + std::to_string(i + 1) + ": " + t.what, t.bytes, t.count, t.direction});
    }
    designs.push_back(design("segnet/conv" + std::to_string(i + 1),
                             "mode " + l.mode + ", " + std::to_string(l.c_in) + "->" +
                                 std::to_string(l.c_out) + " at " + std::to_string(l.height) + "x" +
                                 std::to_string(l.width) + ", 3036 MACs a cycle",
                             std::move(a), "sec. 4.2-4.3, Fig. 5, Table 2"));
  }
  // The whole network as one pass: the sum of the layers' work and traffic. Streaming across
  // layers overstates the overlap a little (each layer waits for the one before it).
  const Annotation& first = designs.front().annotation;
  whole.board = first.board;
  whole.clock_mhz = first.clock_mhz;
  whole.initiation_interval = 1;
  whole.unroll = first.unroll;
  whole.pipeline_depth_cycles = first.pipeline_depth_cycles;
  whole.schedule = Schedule::Streaming;
  whole.port_width_bytes = first.port_width_bytes;
  Design d = design("segnet/network", "26 convolutions in the mode sequence, 8-bit, 202 MHz",
                    std::move(whole), "sec. 4.3, 5.2, Tables 1 and 3");
  d.reported_ms = 155;
  d.reported_scope =
      "the semantic segmentation thread on the HERO's Arria 10 (Table 3: 155 ms; the whole "
      "DS-SLAM frame 190 ms, 5.3 fps; the same SegNet takes 2582 ms on an Intel i7-8750H CPU and "
      "37.6 ms on an NVIDIA Quadro P4000 GPU, where the whole frame takes 59.4 ms)";
  designs.push_back(std::move(d));
  return designs;
}

const std::vector<PublishedTime>& published_times() {
  static const std::vector<PublishedTime> all = {
      {"segnet/network", "Intel Core i7-8750H CPU", "SegNet, float", 2582,
       "ds-slam-segnet-fpga.txt", "Tables 1 and 3"},
      {"segnet/network", "NVIDIA Quadro P4000 GPU", "SegNet, float", 37.6,
       "ds-slam-segnet-fpga.txt", "Tables 1 and 3"},
      {"person_net/network", "NVIDIA Jetson AGX Xavier, TensorRT fp32", "384 x 640, 8 classes",
       1000.0 / 121, "dynamic-filtering-segmentation.txt", "Table 7 (121 fps)"},
      {"person_net/network", "NVIDIA Jetson AGX Xavier, TensorRT fp16", "384 x 640, 8 classes",
       1000.0 / 222, "dynamic-filtering-segmentation.txt", "Table 7 (222 fps)"},
      {"person_net/network", "NVIDIA Jetson AGX Xavier, TensorRT fp32", "512 x 1024", 1000.0 / 63,
       "dynamic-filtering-segmentation.txt", "Table 7 (63 fps)"},
      {"person_net/network", "NVIDIA Jetson AGX Xavier, TensorRT fp32", "320 x 512", 1000.0 / 174,
       "dynamic-filtering-segmentation.txt", "Table 7 (174 fps)"},
      {"person_net/network", "NVIDIA Jetson AGX Xavier, TensorRT fp32", "240 x 480", 1000.0 / 254,
       "dynamic-filtering-segmentation.txt", "Table 7 (254 fps)"},
  };
  return all;
}

}  // namespace vkslam::fpga
