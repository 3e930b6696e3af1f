// The HiLo seed's ORB extractor on the PYNQ-Z1 (hilo-orb-pynq.txt), written from its text: three
// streaming IPs made with Vitis HLS, Gaussian filter, Extractor and Descriptor, at 125 MHz
// (sec. 4.2), fed "at a rate of one pixel per cycle" (sec. 3.6) by DMA from the ARM, on a 640x480
// 8-bit grey frame (sec. 4.1). The pixel stream takes two cooperating routes: FAST detection (the
// Extractor) and the Gaussian smoothing, orientation and rBRIEF (the Gaussian filter and the
// Descriptor), kept in step by a FIFO; every pixel is read once (sec. 3.6).
//
// The seed gives no iteration latencies, so each IP's pipeline depth is the fill of its sliding
// window, the lines it must cache before its first output: 3 lines and 3 pixels for the 7x7
// Gaussian and FAST's radius-3 circle, 18 lines and 18 pixels for the 37x37 descriptor window
// (sec. 3.6).
#include "fpga/catalogue.hpp"

namespace vkslam::fpga {
namespace {

constexpr std::int64_t width = 640;
constexpr std::int64_t height = 480;
constexpr std::int64_t pixels = width * height;
constexpr double clock_mhz = 125;

constexpr std::int64_t window_fill(std::int64_t radius) {
  return radius * width + radius;
}

Annotation streaming_ip(std::int64_t window_radius) {
  Annotation a;
  a.board = "pynq-z1";
  a.clock_mhz = clock_mhz;
  a.trip_count = pixels;
  a.initiation_interval = 1;  // one pixel a cycle
  a.pipeline_depth_cycles = static_cast<int>(window_fill(window_radius));
  a.schedule = Schedule::Streaming;
  a.port_width_bytes = 1;  // an 8-bit pixel a beat on the AXI stream
  return a;
}

Design design(std::string name, std::string variant, Annotation annotation, std::string reference) {
  Design d;
  d.name = std::move(name);
  d.variant = std::move(variant);
  d.seed = "hilo-orb-pynq.txt";
  d.annotation = std::move(annotation);
  d.reference = std::move(reference);
  return d;
}

}  // namespace

std::vector<Design> orb_designs() {
  std::vector<Design> designs;
  {
    Annotation a = streaming_ip(3);
    a.transfers = {{"frame in over DMA, a pixel a beat", pixels, 1, Direction::Read}};
    designs.push_back(design("orb/gaussian_blur", "Gaussian filter IP: 7x7 line buffer, II=1",
                             std::move(a), "sec. 3.5.1, 3.6, 4.2"));
  }
  {
    Annotation a = streaming_ip(3);
    a.transfers = {{"frame in over DMA, a pixel a beat", pixels, 1, Direction::Read}};
    designs.push_back(design("orb/fast_detect", "Extractor IP: FAST on the radius-3 circle, II=1",
                             std::move(a), "sec. 3.5.2, 3.6, 4.2"));
  }
  {
    // The Descriptor takes the smoothed stream from the Gaussian filter on the fabric, not from
    // DRAM; its descriptors go back over DMA, but the seed does not say how many.
    Annotation a = streaming_ip(18);
    designs.push_back(design("orb/rbrief",
                             "Descriptor IP: orientation and rBRIEF on a 37x37 window, II=1",
                             std::move(a), "sec. 3.5.3, 3.6, 4.2"));
  }
  {
    // The three IPs run side by side on one pass of the stream: the deepest window sets the
    // latency, the two DMA channels (filter and extractor) carry the frame. The PYNQ-Z1's
    // effective DMA bandwidth is derived from this very measurement (board.cpp), so the model
    // meets the paper by construction through its memory term; the informative part is the
    // compute term, 2.55 ms (307,200 pixels at one a cycle plus the 37x37 window's fill): the IPs
    // could take a frame seven times faster than PYNQ's Python DMA calls feed them.
    Annotation a = streaming_ip(18);
    a.transfers = {{"frame to the Gaussian filter over DMA", pixels, 1, Direction::Read},
                   {"frame to the Extractor over DMA", pixels, 1, Direction::Read}};
    Design d = design("orb/extract", "three streaming IPs with DMA in and out, 125 MHz",
                      std::move(a), "sec. 4.2-4.3, Table 1");
    d.reported_ms = 17.659;
    d.reported_scope =
        "feature extraction on a 640x480 grey frame, called from Python on the ARM (Table 1: "
        "FPGA 0.017659 s; the same extraction takes 0.04291 s on a 2.3 GHz 8-core Intel Core i9 "
        "and 0.148055 s on the PYNQ's 667 MHz dual-core ARM, 8.38x the FPGA's time)";
    designs.push_back(d);
  }
  return designs;
}

}  // namespace vkslam::fpga
