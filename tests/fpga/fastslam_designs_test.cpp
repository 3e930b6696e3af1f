// The FastSLAM 2.0 seed's designs (fastslam2-opencl-fpga.txt) on the Arria 10 SX660: Table V as
// the seed prints it, every block modelled on its board, notes exactly where model and paper
// part, and the model growing with the particles.
#include "fpga/fastslam_designs.hpp"

#include <gtest/gtest.h>

namespace vkslam::fpga {
namespace {

TEST(FastSlamDesigns, TableVAsInTheSeed) {
  EXPECT_DOUBLE_EQ((*fastslam_table_v_ms(65536))[5], 61.14);
  EXPECT_DOUBLE_EQ((*fastslam_table_v_ms(65536))[0], 47.73);
  EXPECT_DOUBLE_EQ((*fastslam_table_v_ms(4096))[1], 2.16);
  EXPECT_DOUBLE_EQ((*fastslam_table_v_ms(16))[4], 0.25);
  EXPECT_FALSE(fastslam_table_v_ms(100).has_value());
  // the rows add up to the seed's totals within its rounding
  for (std::int64_t n : fastslam_table_particles) {
    const auto row = *fastslam_table_v_ms(n);
    EXPECT_NEAR(row[0] + row[1] + row[2] + row[3] + row[4], row[5], 0.015) << n;
  }
}

TEST(FastSlamDesigns, EveryBlockModelsAndNotesWhereItDiffers) {
  for (std::int64_t n : fastslam_table_particles) {
    const auto designs = fastslam_designs(n, 14, 0.6);
    ASSERT_EQ(designs.size(), 5u);
    for (const Design& d : designs) {
      SCOPED_TRACE(d.label());
      EXPECT_EQ(d.annotation.board, "arria10-sx660");
      EXPECT_EQ(d.annotation.clock_mhz, 100);
      ASSERT_TRUE(d.reported_ms.has_value());
      const ModelResult r = model(d);
      EXPECT_GT(r.time_ms, 0);
      const auto ratio = model_to_paper_ratio(d, r);
      ASSERT_TRUE(ratio.has_value());
      EXPECT_EQ(differs_beyond_agreement(*ratio), !d.note.empty());
    }
  }
  EXPECT_FALSE(fastslam_designs(100, 14, 0.6)[0].reported_ms.has_value());
}

TEST(FastSlamDesigns, ModelGrowsWithParticlesAndMatches) {
  const double small = model(fastslam_designs(1024, 14, 1)[1]).time_ms;
  const double large = model(fastslam_designs(65536, 14, 1)[1]).time_ms;
  EXPECT_NEAR(large / small, 64.0, 1.0);  // FB3: a work-item a cycle, particles x matched
  EXPECT_GT(model(fastslam_designs(1024, 28, 1)[2]).time_ms,
            1.9 * model(fastslam_designs(1024, 14, 1)[2]).time_ms);
}

}  // namespace
}  // namespace vkslam::fpga
