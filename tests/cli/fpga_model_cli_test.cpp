// `vkslam fpga-model` run as a user would.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

using testing::HasSubstr;

int line_count(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST(FpgaModelCli, PrintsTheTable) {
  const CommandResult r = run_vkslam({"fpga-model"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("kfusion/integrate"));
  EXPECT_THAT(r.out, HasSubstr("kfusion/bilateral_filter"));
  EXPECT_THAT(r.out, HasSubstr("model/paper"));
  EXPECT_THAT(r.out, HasSubstr("64.144"));
  EXPECT_THAT(r.out, HasSubstr("preprocessing"));  // the bilateral filter's note
  EXPECT_EQ(r.err, "");
}

TEST(FpgaModelCli, JsonHasTheDesigns) {
  const CommandResult r = run_vkslam({"fpga-model", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json json = nlohmann::json::parse(r.out);
  ASSERT_TRUE(json.is_array());
  std::set<std::string> names;
  for (const nlohmann::json& row : json) {
    names.insert(row.at("design").get<std::string>());
    EXPECT_GT(row.at("model_ms").get<double>(), 0);
    EXPECT_TRUE(row.contains("paper_ms"));
    EXPECT_TRUE(row.contains("bound"));
    EXPECT_TRUE(row.contains("initiation_interval"));
  }
  EXPECT_TRUE(names.count("kfusion/integrate"));
  EXPECT_TRUE(names.count("kfusion/bilateral_filter"));
}

// --measure runs the seeds' pipelines on this device: every KinectFusion and ORB design gets its
// node's GPU time, and without --measure none has one.
TEST(FpgaModelCli, MeasurePutsTheVulkanTimeBesideEachDesign) {
  const CommandResult r = run_vkslam({"fpga-model", "--measure", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, testing::Not(testing::HasSubstr(kValidation)));
  const nlohmann::json json = nlohmann::json::parse(r.out);
  std::set<std::string> measured;
  for (const nlohmann::json& row : json) {
    const std::string name = row.at("design").get<std::string>();
    if (name.rfind("kfusion/", 0) == 0 || name.rfind("orb/", 0) == 0) {
      ASSERT_TRUE(row.at("measured_vulkan_ms").is_number()) << name;
      EXPECT_GT(row.at("measured_vulkan_ms").get<double>(), 0.0) << name;
      measured.insert(name);
    }
  }
  for (const char* node : {"kfusion/integrate", "kfusion/raycast", "kfusion/bilateral_filter",
                           "kfusion/frame", "orb/extract", "orb/rbrief", "orb/fast_detect"}) {
    EXPECT_TRUE(measured.count(node)) << node;
  }
  const CommandResult plain = run_vkslam({"fpga-model", "--json"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  for (const nlohmann::json& row : nlohmann::json::parse(plain.out)) {
    EXPECT_TRUE(row.at("measured_vulkan_ms").is_null());
  }
}

// HiLo's Table 1 beside its design: the FPGA's time as the paper time, the i9's and the ARM's in
// what that time covers.
TEST(FpgaModelCli, SaysWhatThePapersTimesCover) {
  const CommandResult r = run_vkslam({"fpga-model", "--design", "orb/extract"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, testing::HasSubstr("17.659"));
  EXPECT_THAT(r.out, testing::HasSubstr("what the paper's times cover"));
  EXPECT_THAT(r.out, testing::HasSubstr("0.04291 s on a 2.3 GHz 8-core Intel Core i9"));
  EXPECT_THAT(r.out, testing::HasSubstr("0.148055 s on the PYNQ's 667 MHz dual-core ARM"));
}

TEST(FpgaModelCli, FiltersByBoardAndDesign) {
  const CommandResult r =
      run_vkslam({"fpga-model", "--json", "--board", "zcu102", "--design", "integrate"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json json = nlohmann::json::parse(r.out);
  ASSERT_EQ(json.size(), 3u);  // 100, 250 and 300 MHz
  for (const nlohmann::json& row : json) {
    EXPECT_EQ(row.at("board"), "zcu102");
    EXPECT_EQ(row.at("design"), "kfusion/integrate");
  }
}

TEST(FpgaModelCli, UnknownBoardIsOneLineAndExitTwo) {
  const CommandResult r = run_vkslam({"fpga-model", "--board", "virtex7"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("virtex7"));
  EXPECT_EQ(r.out, "");
}

TEST(FpgaModelCli, UnknownDesignIsOneLineAndExitTwo) {
  const CommandResult r = run_vkslam({"fpga-model", "--design", "no-such-kernel"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("no-such-kernel"));
}

TEST(FpgaModelCli, HelpNamesTheOptions) {
  const CommandResult r = run_vkslam({"fpga-model", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--json"));
  EXPECT_THAT(r.out, HasSubstr("--board"));
  EXPECT_THAT(r.out, HasSubstr("--design"));
}

}  // namespace
}  // namespace vkslam::test
