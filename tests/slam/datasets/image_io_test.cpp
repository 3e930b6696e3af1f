// read_image on PNGs with a colour profile: the pixels come out as they went in, and libpng has
// nothing to say on stderr about a profile it finds wrong.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "slam/datasets/image_io.hpp"
#include "support/cli.hpp"
#include "support/random.hpp"
#include "util/files.hpp"

namespace vkslam {
namespace {

// CRC-32 as the PNG specification defines it (polynomial 0xEDB88320, reflected).
std::uint32_t png_crc(const std::vector<std::uint8_t>& bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
  }
  return crc ^ 0xffffffffu;
}

void append_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) {
    out.push_back(static_cast<std::uint8_t>(v >> shift));
  }
}

// `png` with an iCCP chunk after IHDR whose profile is not one: a name, compression method 0,
// and bytes that do not inflate to an ICC profile. Its CRC is right, so only the profile is wrong.
std::vector<std::uint8_t> with_a_wrong_profile(const std::vector<std::uint8_t>& png) {
  std::vector<std::uint8_t> type_and_data = {'i', 'C', 'C', 'P'};
  for (const char c : std::string("wrong profile")) {
    type_and_data.push_back(static_cast<std::uint8_t>(c));
  }
  type_and_data.push_back(0);  // the name's terminator
  type_and_data.push_back(0);  // deflate
  for (int k = 0; k < 40; ++k) {
    type_and_data.push_back(static_cast<std::uint8_t>(k * 37));
  }
  std::vector<std::uint8_t> chunk;
  append_u32(chunk, static_cast<std::uint32_t>(type_and_data.size() - 4));
  chunk.insert(chunk.end(), type_and_data.begin(), type_and_data.end());
  append_u32(chunk, png_crc(type_and_data));
  const std::size_t after_ihdr = 8 + 12 + 13;
  std::vector<std::uint8_t> out(png.begin(), png.begin() + after_ihdr);
  out.insert(out.end(), chunk.begin(), chunk.end());
  out.insert(out.end(), png.begin() + after_ihdr, png.end());
  return out;
}

TEST(ReadImage, DropsAColourProfileThatLibpngWouldWarnAbout) {
  const unsigned seed = vkslam::test::fresh_seed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  cv::RNG rng(seed);
  cv::Mat image(17, 23, CV_8UC3);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", image, png));
  const std::vector<std::uint8_t> profiled = with_a_wrong_profile(png);
  const test::TempDir dir;
  util::write_file_atomic(dir / "profiled.png", profiled);

  // The chunk is one libpng complains about when OpenCV decodes it directly.
  testing::internal::CaptureStderr();
  const cv::Mat direct = cv::imdecode(profiled, cv::IMREAD_COLOR);
  const std::string libpng_says = testing::internal::GetCapturedStderr();
  ASSERT_FALSE(direct.empty());
  EXPECT_NE(libpng_says.find("iCCP"), std::string::npos) << libpng_says;

  testing::internal::CaptureStderr();
  const cv::Mat read = slam::read_image(dir / "profiled.png", cv::IMREAD_COLOR);
  const std::string stderr_text = testing::internal::GetCapturedStderr();
  EXPECT_EQ(stderr_text, "");
  ASSERT_EQ(read.size(), image.size());
  ASSERT_EQ(read.type(), image.type());
  EXPECT_EQ(cv::norm(read, image, cv::NORM_INF), 0.0);
}

TEST(ReadImage, AChunkRunningPastTheEndIsStillRefused) {
  cv::Mat image(9, 11, CV_8UC1, cv::Scalar(7));
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", image, png));
  // IDAT claims a length far past the file; IEND is still where it should be.
  std::vector<std::uint8_t> broken = png;
  const std::size_t idat = 8 + 12 + 13;
  broken[idat] = 0x7f;
  const test::TempDir dir;
  util::write_file_atomic(dir / "broken.png", broken);
  try {
    slam::read_image(dir / "broken.png", cv::IMREAD_GRAYSCALE);
    ADD_FAILURE() << "a corrupt PNG was decoded";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("broken.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vkslam
