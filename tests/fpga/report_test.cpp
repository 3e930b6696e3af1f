// Report rows: model beside paper and measured Vulkan time, filters, JSON and the text table.
#include "fpga/report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fpga/catalogue.hpp"
#include "util/error.hpp"

namespace vkslam::fpga {
namespace {

Design reported_design(double reported_ms) {
  Design design = designs_for_node("kfusion/integrate").front();
  design.reported_ms = reported_ms;
  design.note = "the reason";
  return design;
}

TEST(FpgaReport, RowPutsModelBesidePaperAndVulkan) {
  const Design design = reported_design(10);
  const ModelResult m = model(design);
  const ReportRow row = report_row(design, 3.5);
  EXPECT_DOUBLE_EQ(row.model.time_ms, m.time_ms);
  ASSERT_TRUE(row.ratio.has_value());
  EXPECT_DOUBLE_EQ(*row.ratio, m.time_ms / 10);
  EXPECT_EQ(row.measured_vulkan_ms, 3.5);
  EXPECT_EQ(row.board_name, find_board(design.annotation.board).name);
}

TEST(FpgaReport, NoteOnlyWhereModelAndPaperDifferBeyondTwofold) {
  const double model_ms = model(reported_design(1)).time_ms;
  EXPECT_EQ(report_row(reported_design(model_ms * 1.9)).note, "");
  EXPECT_EQ(report_row(reported_design(model_ms / 1.9)).note, "");
  EXPECT_EQ(report_row(reported_design(model_ms * 2.1)).note, "the reason");
  EXPECT_EQ(report_row(reported_design(model_ms / 2.1)).note, "the reason");

  Design unexplained = reported_design(model_ms * 10);
  unexplained.note.clear();
  EXPECT_THAT(report_row(unexplained).note, testing::HasSubstr("no explanation"));

  Design unreported = reported_design(1);
  unreported.reported_ms.reset();
  const ReportRow row = report_row(unreported);
  EXPECT_FALSE(row.ratio.has_value());
  EXPECT_EQ(row.note, "");
}

TEST(FpgaReport, SelectByBoardAndDesign) {
  const std::vector<Design>& all = catalogue();
  EXPECT_EQ(select_designs(all, "", "").size(), all.size());
  for (const Design& design : select_designs(all, "ZedBoard", "")) {
    EXPECT_EQ(design.annotation.board, "zedboard");
  }
  for (const Design& design : select_designs(all, "", "INTEGRATE")) {
    EXPECT_EQ(design.name, "kfusion/integrate");
  }
  EXPECT_EQ(select_designs(all, "zedboard", "integrate").size(), 1u);
  EXPECT_EQ(select_designs(all, "", "II=25").size(), 1u);  // variants match too
  for (const Design& design : select_designs(all, "arria10-gx1150", "")) {
    EXPECT_EQ(design.name.rfind("segnet/", 0), 0u) << design.name;
  }
  EXPECT_THAT([&] { select_designs(all, "nope", ""); },
              testing::ThrowsMessage<Error>(testing::HasSubstr("unknown board 'nope'")));
  EXPECT_THAT([&] { select_designs(all, "", "nope"); },
              testing::ThrowsMessage<Error>(testing::HasSubstr("no design matches 'nope'")));
}

TEST(FpgaReport, JsonCarriesTheModelAndThePaper) {
  const nlohmann::ordered_json json = to_json(report_row(reported_design(64), 2.0));
  EXPECT_EQ(json.at("design"), "kfusion/integrate");
  EXPECT_EQ(json.at("board"), "zcu102");
  EXPECT_EQ(json.at("initiation_interval"), 1);
  EXPECT_EQ(json.at("schedule"), "load_compute_store");
  EXPECT_DOUBLE_EQ(json.at("paper_ms").get<double>(), 64);
  EXPECT_DOUBLE_EQ(json.at("measured_vulkan_ms").get<double>(), 2.0);
  for (const char* key :
       {"clock_mhz", "trip_count", "compute_cycles", "memory_cycles", "fixed_cycles",
        "total_cycles", "model_ms", "bound", "model_to_paper", "reference", "note"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  Design unreported = reported_design(1);
  unreported.reported_ms.reset();
  const nlohmann::ordered_json without = to_json(report_row(unreported));
  EXPECT_TRUE(without.at("paper_ms").is_null());
  EXPECT_TRUE(without.at("model_to_paper").is_null());
  EXPECT_TRUE(without.at("measured_vulkan_ms").is_null());
}

TEST(FpgaReport, TableHasARowADesignAndTheNotes) {
  std::vector<ReportRow> rows;
  for (const Design& design : catalogue()) {
    rows.push_back(report_row(design));
  }
  const std::string table = format_table(rows);
  EXPECT_THAT(table, testing::HasSubstr("kfusion/integrate"));
  EXPECT_THAT(table, testing::HasSubstr("kfusion/bilateral_filter"));
  EXPECT_THAT(table, testing::HasSubstr("[1] kfusion/bilateral_filter"));  // its 8.4 ms note
  EXPECT_THAT(table, testing::HasSubstr("MB/s"));
  EXPECT_THAT(table, testing::Not(testing::HasSubstr("vulkan_ms")));
  rows.front().measured_vulkan_ms = 1.25;
  EXPECT_THAT(format_table(rows), testing::HasSubstr("vulkan_ms"));
  EXPECT_THAT(format_table({}), testing::HasSubstr("no annotated designs"));
}

}  // namespace
}  // namespace vkslam::fpga
