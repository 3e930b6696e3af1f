// The DS-SLAM seed's SegNet designs: 26 convolutions in the seed's mode sequence, each mode moving
// what its pipeline moves through DRAM, and the whole network modelled near the paper's 155 ms.
#include <gtest/gtest.h>

#include <string>

#include "fpga/catalogue.hpp"

namespace vkslam::fpga {
namespace {

const Transfer* find_transfer(const Design& d, const std::string& what) {
  for (const Transfer& t : d.annotation.transfers) {
    if (t.what.find(what) != std::string::npos)
      return &t;
  }
  return nullptr;
}

TEST(SegnetDesigns, TwentySixConvolutionsInTheSeedsModeSequence) {
  const std::vector<Design> designs = segnet_designs();
  ASSERT_EQ(designs.size(), 27u);
  const std::string sequence =
      "00-01-00-01-00-00-01-00-00-01-00-00-11-00-00-10-00-00-10-00-00-10-00-10-00-00";
  std::int64_t macs = 0;
  for (int i = 0; i < 26; ++i) {
    const Design& d = designs[i];
    EXPECT_EQ(d.name, "segnet/conv" + std::to_string(i + 1));
    const std::string mode = sequence.substr(3 * i, 2);
    EXPECT_EQ(d.variant.substr(0, 7), "mode " + mode) << d.name;
    macs += d.annotation.trip_count;
    const bool indices_out = find_transfer(d, "pooling indices") != nullptr &&
                             find_transfer(d, "pooling indices")->direction == Direction::Write;
    const bool indices_in = find_transfer(d, "read ahead") != nullptr;
    EXPECT_EQ(indices_out, mode == "01") << d.name;
    EXPECT_EQ(indices_in, mode == "10") << d.name;
    if (mode == "10") {  // the unpooled map is four times the conv's output
      const Transfer* out = find_transfer(d, "unpooled feature map");
      ASSERT_NE(out, nullptr);
      EXPECT_GE(out->bytes, 4 * find_transfer(d, "read ahead")->bytes) << d.name;
    }
  }
  // VGG16's 13 convolutions at 360 x 480 are 52.9 G MACs (15.35 G at 224 x 224, scaled by the
  // pixels with the floor at 45 / 2); the decoder mirrors them with narrower outputs.
  EXPECT_GT(macs, 95'000'000'000);
  EXPECT_LT(macs, 115'000'000'000);
  const Design& whole = designs.back();
  EXPECT_EQ(whole.name, "segnet/network");
  EXPECT_EQ(whole.annotation.trip_count, macs);
  ASSERT_TRUE(whole.reported_ms.has_value());
  EXPECT_EQ(*whole.reported_ms, 155.0);
  const ModelResult r = model(whole);
  const auto ratio = model_to_paper_ratio(whole, r);
  ASSERT_TRUE(ratio.has_value());
  EXPECT_FALSE(differs_beyond_agreement(*ratio)) << r.time_ms << " ms modelled";
}

TEST(SegnetDesigns, PublishedTimesOnOtherPlatforms) {
  int segnet = 0, person = 0;
  for (const PublishedTime& t : published_times()) {
    EXPECT_GT(t.time_ms, 0) << t.platform;
    segnet += t.node == "segnet/network";
    person += t.node == "person_net/network";
  }
  EXPECT_EQ(segnet, 2);  // the i7-8750H and the P4000
  EXPECT_EQ(person, 5);  // Table 7's Jetson AGX Xavier rows
}

}  // namespace
}  // namespace vkslam::fpga
