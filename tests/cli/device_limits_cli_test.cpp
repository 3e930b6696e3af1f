// A workload too large for the device, through the CLI: one line saying what to lower, exit
// code 2, no output folder (docs/reliability.md, "Device limits").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

TEST(DeviceLimitsCli, KfusionVolumeTooLargeForTheDeviceSaysWhatToLower) {
  const TempDir dir;
  const fs::path seq = dir / "seq";
  const CommandResult synth =
      run_vkslam({"synth", "--out", seq.string(), "--frames", "2", "--width", "64", "--height",
                  "48", "--people", "0", "--quiet"});
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  const CommandResult r =
      run_vkslam({"kfusion", "--dataset", seq.string(), "--out", (dir / "out").string(), "--quiet",
                  "--volume-resolution", "1024"});
  expect_one_line_error(r, "1024^3");
  EXPECT_THAT(r.err, HasSubstr("TSDF volume"));
  EXPECT_THAT(r.err, HasSubstr("lower --volume-resolution to"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace vkslam::test
