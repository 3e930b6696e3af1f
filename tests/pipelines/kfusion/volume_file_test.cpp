#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "pipelines/kfusion/volume_file.hpp"
#include "support/cli.hpp"
#include "support/random.hpp"
#include "util/error.hpp"
#include "util/files.hpp"

namespace vkslam {
namespace {

kfusion::VolumeFile random_volume(std::uint32_t resolution) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  kfusion::VolumeFile v;
  v.volume = {resolution, 2.4f};
  v.mu_m = 0.05f;
  v.world_from_camera = Eigen::Translation3d(0.1, 0.2, 0.3) *
                        Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized());
  v.voxels.resize(std::size_t{resolution} * resolution * resolution);
  for (auto& w : v.voxels) {
    w = rng();
  }
  return v;
}

std::string expect_error(const std::filesystem::path& path) {
  try {
    kfusion::read_volume_file(path);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << path;
  return {};
}

TEST(KfusionVolumeFile, RoundTripsEveryField) {
  test::TempDir dir;
  const auto v = random_volume(16);
  kfusion::write_volume_file(dir / "v.tsdf", v);
  const auto r = kfusion::read_volume_file(dir / "v.tsdf");
  EXPECT_EQ(r.volume.resolution, 16u);
  EXPECT_FLOAT_EQ(r.volume.size_m, 2.4f);
  EXPECT_FLOAT_EQ(r.mu_m, 0.05f);
  EXPECT_LT((r.world_from_camera.matrix() - v.world_from_camera.matrix()).norm(), 1e-12);
  EXPECT_EQ(r.voxels, v.voxels);
}

TEST(KfusionVolumeFile, RejectsTruncatedAndCorruptFilesNamingThem) {
  test::TempDir dir;
  kfusion::write_volume_file(dir / "v.tsdf", random_volume(8));
  std::vector<std::uint8_t> bytes = util::read_file(dir / "v.tsdf");

  std::vector<std::uint8_t> truncated(bytes.begin(), bytes.end() - 5);
  util::write_file_atomic(dir / "truncated.tsdf", truncated);
  EXPECT_NE(expect_error(dir / "truncated.tsdf").find("truncated.tsdf"), std::string::npos);

  std::vector<std::uint8_t> magic = bytes;
  magic[0] = 'X';
  util::write_file_atomic(dir / "magic.tsdf", magic);
  EXPECT_NE(expect_error(dir / "magic.tsdf").find("magic"), std::string::npos);

  std::string text(bytes.begin(), bytes.end());
  const std::string v2 = "vkslam-tsdf 2";
  text.replace(0, v2.size(), v2);
  util::write_text_atomic(dir / "version.tsdf", text);
  EXPECT_NE(expect_error(dir / "version.tsdf").find("version"), std::string::npos);

  std::string no_end(bytes.begin(), bytes.end());
  no_end.replace(no_end.find("end_header"), 10, "end_heade_");
  util::write_text_atomic(dir / "noend.tsdf", no_end);
  EXPECT_NE(expect_error(dir / "noend.tsdf").find("end_header"), std::string::npos);

  EXPECT_NE(expect_error(dir / "missing.tsdf").find("no such file"), std::string::npos);
}

TEST(KfusionVolumeFile, RefusesToWriteAVolumeOfTheWrongSize) {
  test::TempDir dir;
  auto v = random_volume(8);
  v.voxels.pop_back();
  EXPECT_THROW(kfusion::write_volume_file(dir / "v.tsdf", v), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "v.tsdf"));
}

}  // namespace
}  // namespace vkslam
