// The catalogue's designs against the papers' times and the seeds' statements.
#include "fpga/catalogue.hpp"

#include <gtest/gtest.h>

#include "util/error.hpp"

namespace vkslam::fpga {
namespace {

const Design& find_design(const std::string& name, const std::string& variant_part,
                          const std::string& board, double clock_mhz) {
  for (const Design& design : catalogue()) {
    if (design.name == name && design.variant.find(variant_part) != std::string::npos &&
        design.annotation.board == board && design.annotation.clock_mhz == clock_mhz) {
      return design;
    }
  }
  throw std::runtime_error("no design " + name + " " + variant_part);
}

TEST(FpgaCatalogue, EveryDesignModelsOnItsBoard) {
  ASSERT_FALSE(catalogue().empty());
  for (const Design& design : catalogue()) {
    SCOPED_TRACE(design.label());
    EXPECT_NE(design.name.find('/'), std::string::npos);  // "<pipeline>/<node>"
    EXPECT_FALSE(design.seed.empty());
    EXPECT_FALSE(design.reference.empty());
    const ModelResult r = model(design);
    EXPECT_GT(r.time_ms, 0);
    EXPECT_TRUE(r.bound == "compute" || r.bound == "memory");
  }
}

TEST(FpgaCatalogue, ModelAgreesWithThePaperOrSaysWhyNot) {
  int reported = 0;
  for (const Design& design : catalogue()) {
    SCOPED_TRACE(design.label());
    const std::optional<double> ratio = model_to_paper_ratio(design, model(design));
    if (!ratio) {
      EXPECT_TRUE(design.note.empty()) << "a note without a paper time to explain";
      continue;
    }
    ++reported;
    if (differs_beyond_agreement(*ratio)) {
      EXPECT_FALSE(design.note.empty()) << "model/paper " << *ratio << " needs a note";
    } else {
      EXPECT_TRUE(design.note.empty()) << "stale note: model/paper is " << *ratio;
    }
  }
  EXPECT_GE(reported, 2);
}

TEST(FpgaCatalogue, ReportedTimesAsInTheKinectFusionSeed) {
  int reported = 0;
  for (const Design& design : kinectfusion_designs()) {
    reported += design.reported_ms.has_value() ? 1 : 0;
  }
  EXPECT_EQ(reported, 7);
  const auto paper_ms = [](const std::string& name, const std::string& variant, double mhz) {
    return find_design(name, variant, "zcu102", mhz).reported_ms.value();
  };
  EXPECT_DOUBLE_EQ(paper_ms("kfusion/integrate", "4 IPs", 300), 64.144);     // sec. 3.5
  EXPECT_DOUBLE_EQ(paper_ms("kfusion/bilateral_filter", "II=3", 300), 8.4);  // sec. 3.4
  // Sec. 3.6: the raycasting step, both at 100 MHz, the only clock the raycast was tested at.
  EXPECT_DOUBLE_EQ(paper_ms("kfusion/raycast", "160x4 tile", 100), 1925.8);
  EXPECT_DOUBLE_EQ(paper_ms("kfusion/raycast", "prefetch a ray", 100), 3328.5);
  // Sec. 3.7: the whole frame, 0.38167 s (0.3816 s in the abstract), 2.63 FPS.
  const Design& frame = find_design("kfusion/frame", "", "zcu102", 300);
  EXPECT_DOUBLE_EQ(frame.reported_ms.value(), 381.67);
  EXPECT_NEAR(*frame.reported_ms, 381.7, 0.05);
  EXPECT_NEAR(1000 / *frame.reported_ms, 2.63, 0.011);  // 2.620: the seed's FPS rounds up
  EXPECT_NE(frame.reported_scope.find("2.63 FPS"), std::string::npos);
  // Table 3.1's HLS latencies in cycles, put at 100 MHz.
  EXPECT_DOUBLE_EQ(paper_ms("kfusion/mm2meters", "one sample", 100) * 100e3, 76'838);
  EXPECT_DOUBLE_EQ(paper_ms("kfusion/mm2meters", "a row a burst", 100) * 100e3, 318'036);
}

// HiLo's Table 1 (hilo-orb-pynq.txt): the FPGA's 17.659 ms fixes the PYNQ-Z1's DMA bandwidth, so
// the model must reproduce it; the IPs' compute is a pixel a cycle at 125 MHz.
TEST(FpgaCatalogue, OrbExtractionAsInTheHiloSeed) {
  const Design& extract = find_design("orb/extract", "", "pynq-z1", 125);
  EXPECT_DOUBLE_EQ(extract.reported_ms.value(), 17.659);
  EXPECT_NE(extract.reported_scope.find("0.04291 s"), std::string::npos);
  EXPECT_NE(extract.reported_scope.find("0.148055 s"), std::string::npos);
  const ModelResult r = model(extract);
  EXPECT_NEAR(r.time_ms, 17.659, 17.659 * 0.01);
  EXPECT_EQ(r.bound, "memory");
  EXPECT_DOUBLE_EQ(r.compute_cycles, 640.0 * 480.0 + 18 * 640 + 18);
  for (const char* node : {"orb/gaussian_blur", "orb/fast_detect", "orb/rbrief"}) {
    SCOPED_TRACE(node);
    const std::vector<Design> ips = designs_for_node(node);
    ASSERT_EQ(ips.size(), 1u);
    EXPECT_EQ(ips[0].annotation.initiation_interval, 1);
    EXPECT_EQ(ips[0].annotation.trip_count, 640 * 480);
    EXPECT_LT(model(ips[0]).time_ms, extract.reported_ms.value());
  }
}

// The ZCU102's bandwidth is derived from this result, so the model must reproduce it.
TEST(FpgaCatalogue, IntegrateReproducesTheResultThatFixesTheZcu102Bandwidth) {
  const Design& design = find_design("kfusion/integrate", "4 IPs", "zcu102", 300);
  const ModelResult r = model(design);
  EXPECT_NEAR(r.time_ms, 64.144, 64.144 * 1e-3);
  EXPECT_EQ(r.bound, "memory");
  EXPECT_DOUBLE_EQ(r.compute_cycles, 16384.0 * (40 + 128));
  EXPECT_DOUBLE_EQ(r.dram_bytes, 2.0 * 256 * 256 * 256 * 4 + 4.0 * 320 * 240 * 4);
}

TEST(FpgaCatalogue, IntegrateFollowsTheSeedsStructure) {
  const Annotation& a = find_design("kfusion/integrate", "4 IPs", "zcu102", 300).annotation;
  EXPECT_EQ(a.initiation_interval, 1);
  EXPECT_EQ(a.unroll, 2);
  EXPECT_EQ(a.parallel_units, 4);
  EXPECT_EQ(a.burst_length_beats, 256);
  EXPECT_EQ(a.outer_trip_count * a.trip_count, 256 * 256 * 256);
  EXPECT_EQ(a.schedule, Schedule::LoadComputeStore);

  // Slower clocks are slower, and at 100 MHz the model cannot reach the paper's 64.144 ms.
  const double at_100 = model(find_design("kfusion/integrate", "4 IPs", "zcu102", 100)).time_ms;
  const double at_250 = model(find_design("kfusion/integrate", "4 IPs", "zcu102", 250)).time_ms;
  const double at_300 = model(find_design("kfusion/integrate", "4 IPs", "zcu102", 300)).time_ms;
  EXPECT_GT(at_100, at_250);
  EXPECT_GE(at_250, at_300);
  EXPECT_GT(at_100, 64.144);
}

TEST(FpgaCatalogue, BilateralFilterIiHistoryGetsFaster) {
  const Design& ii25 = find_design("kfusion/bilateral_filter", "II=25", "zcu102", 100);
  const Design& ii13 = find_design("kfusion/bilateral_filter", "II=13", "zcu102", 100);
  const Design& ii3 = find_design("kfusion/bilateral_filter", "II=3", "zcu102", 100);
  EXPECT_EQ(ii3.annotation.trip_count * ii3.annotation.outer_trip_count, 320 * 240);
  EXPECT_GT(model(ii25).time_ms, model(ii13).time_ms);
  EXPECT_GT(model(ii13).time_ms, model(ii3).time_ms);
  // The final filter's compute term is 240 rows of (40 + 3 x 320) cycles.
  EXPECT_DOUBLE_EQ(model(ii3).compute_cycles, 240.0 * (40 + 3 * 320));
}

TEST(FpgaCatalogue, ZedBoardDesignsStayAtItsClockLimit) {
  int count = 0;
  for (const Design& design : catalogue()) {
    if (design.annotation.board == "zedboard") {
      ++count;
      EXPECT_LE(design.annotation.clock_mhz, 125) << design.label();
      EXPECT_EQ(design.annotation.parallel_units, 1) << design.label();
    }
  }
  EXPECT_EQ(count, 3);  // bilateral filter, integrate, raycast
}

TEST(FpgaCatalogue, DesignsForANode) {
  EXPECT_EQ(designs_for_node("kfusion/integrate").size(), 4u);
  EXPECT_EQ(designs_for_node("kfusion/raycast").size(), 4u);  // 3 on the ZCU102, 1 ZedBoard
  EXPECT_EQ(designs_for_node("kfusion/mm2meters").size(), 2u);
  EXPECT_EQ(designs_for_node("kfusion/frame").size(), 1u);
  EXPECT_TRUE(designs_for_node("kfusion/raycast_unknown").empty());
}

TEST(FpgaCatalogue, ErrorsNameTheDesign) {
  Design design = catalogue().front();
  design.annotation.initiation_interval = 0;
  try {
    model(design);
    FAIL() << "II=0 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(design.name), std::string::npos) << e.what();
  }
  design = catalogue().front();
  design.annotation.board = "nowhere";
  EXPECT_THROW(model(design), Error);
}

}  // namespace
}  // namespace vkslam::fpga
