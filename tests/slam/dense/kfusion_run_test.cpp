// KinectFusion end to end (slam::run_kfusion) on small synthetic TUM sequences: tracking accuracy
// against the ground truth, mapping at known poses, the files it writes, dynamic filtering.
//
// The sequences are 320x240 (compute ratio 2, so 160x120 inside), 30 frames of the xyz motion,
// noise on, fused into a 128^3 volume over 4.8 m (3.75 cm voxels): a quarter of the issue's
// pixels and twice its voxel size, to stay within seconds on lavapipe.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "pipelines/kfusion/ply.hpp"
#include "pipelines/kfusion/volume_file.hpp"
#include "slam/datasets/dataset.hpp"
#include "slam/dense/kfusion_run.hpp"
#include "slam/eval/evaluate.hpp"
#include "slam/eval/trajectory.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "support/cli.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"
#include "util/stats.hpp"

namespace vkslam {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kFrames = 30;
constexpr std::uint32_t kWidth = 320, kHeight = 240;
constexpr std::uint32_t kResolution = 128;
constexpr float kVolumeM = 4.8f;
constexpr double kMuM = 0.1;

// The bound, ATE RMSE <= 2 cm, is for 256^3 (1.875 cm voxels) at a 320x240 compute size;
// it is kept here although the voxels are twice as large and the compute image has a quarter of
// the pixels (on this sequence the run measures about 0.6 cm). It fails an estimate that does
// not follow the camera: over these 30 frames the xyz motion moves the camera 0.22 m in x, 0.15 m
// in y and 0.11 m in z, whose RMS distance from the centroid (the ATE of a standing estimate after
// the alignment) is about 8 cm.
constexpr double kAteBoundM = 0.02;

// The depth timestamps of a TUM folder, read straight from depth.txt.
std::vector<double> depth_timestamps(const fs::path& dir) {
  std::vector<double> stamps;
  for (const std::string& line : test::non_empty_lines(test::slurp(dir / "depth.txt"))) {
    if (line[0] != '#') {
      stamps.push_back(std::stod(test::split(line, ' ').at(0)));
    }
  }
  return stamps;
}

synth::WorldConfig sequence_config(std::uint32_t people) {
  synth::WorldConfig config;
  config.camera = {481.2 / 2, 480.0 / 2, (kWidth - 1) / 2.0, (kHeight - 1) / 2.0, kWidth, kHeight};
  config.frames = kFrames;
  config.people = people;
  config.motion = synth::Motion::Xyz;
  config.noise = true;
  config.seed = 5;
  return config;
}

fs::path write_sequence(const test::TempDir& dir, std::uint32_t people) {
  const fs::path out = dir / "seq";
  slam::write_synthetic_sequence(test::context(), sequence_config(people), out, true);
  return out;
}

slam::KfusionRunOptions small_options() {
  slam::KfusionRunOptions o;
  o.config.compute_size_ratio = 2;
  o.config.volume = {kResolution, kVolumeM};
  o.config.integration_rate = 1;
  o.quiet = true;
  return o;
}

// The saved volume as a signed distance field in metres: trilinear between voxel centres, none
// where a corner was never observed.
struct Tsdf {
  kfusion::VolumeFile file;

  std::optional<double> distance_m(const Eigen::Vector3d& p) const {
    const int r = static_cast<int>(file.volume.resolution);
    const Eigen::Vector3d scaled =
        p * (r / static_cast<double>(file.volume.size_m)) - Eigen::Vector3d::Constant(0.5);
    const Eigen::Vector3d base = scaled.array().floor();
    const Eigen::Vector3d f = scaled - base;
    const int x0 = static_cast<int>(base.x()), y0 = static_cast<int>(base.y()),
              z0 = static_cast<int>(base.z());
    if (x0 < 0 || y0 < 0 || z0 < 0 || x0 + 1 >= r || y0 + 1 >= r || z0 + 1 >= r) {
      return std::nullopt;
    }
    double sum = 0;
    for (int c = 0; c < 8; ++c) {
      const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
      const std::uint32_t v =
          file.voxels[static_cast<std::size_t>(x0 + dx) + static_cast<std::size_t>(y0 + dy) * r +
                      static_cast<std::size_t>(z0 + dz) * r * r];
      if ((v >> 16) == 0) {
        return std::nullopt;
      }
      const double tsdf = static_cast<std::int16_t>(v & 0xFFFFu) / 32766.0;
      sum += tsdf * (dx ? f.x() : 1 - f.x()) * (dy ? f.y() : 1 - f.y()) * (dz ? f.z() : 1 - f.z());
    }
    return sum * file.mu_m;
  }
};

// The camera poses of the sequence in the volume frame, as the issue places the first camera:
// at (0.5, 0.5, 0) times the volume size, looking along +z, then moving as the ground truth.
std::vector<Eigen::Isometry3d> truth_in_volume(const fs::path& dir) {
  const std::vector<slam::StampedPose> gt = slam::read_tum_trajectory(dir / "groundtruth.txt");
  Eigen::Isometry3d first = Eigen::Isometry3d::Identity();
  first.translation() = Eigen::Vector3d(0.5, 0.5, 0.0) * kVolumeM;
  std::vector<Eigen::Isometry3d> poses;
  for (const slam::StampedPose& p : gt) {
    poses.push_back(first * gt.front().T_world_camera.inverse() * p.T_world_camera);
  }
  return poses;
}

TEST(KfusionRun, TracksTheXyzSequenceWithoutLosingFrames) {
  const test::TempDir dir;
  const fs::path seq = write_sequence(dir, 0);
  const auto dataset = slam::open_dataset(seq);
  const slam::KfusionRunSummary s =
      slam::run_kfusion(test::context(), *dataset, small_options(), dir / "out");

  EXPECT_EQ(s.frames, kFrames);
  EXPECT_EQ(s.lost, 0u);
  // Frames 0-3 integrate at the initial pose; every frame after is tracked.
  EXPECT_GE(s.tracked, kFrames - 4);
  ASSERT_TRUE(s.evaluation.has_value());
  EXPECT_LT(s.evaluation->ate.rmse_m, kAteBoundM);
  EXPECT_EQ(s.evaluation->ate.count, kFrames);

  // The same accuracy from the files, measured here against groundtruth.txt.
  const auto gt = slam::read_tum_trajectory(seq / "groundtruth.txt");
  const auto est = slam::read_tum_trajectory(dir / "out" / "trajectory.txt");
  const slam::TrajectoryEvaluation e = slam::evaluate_trajectory(gt, est);
  EXPECT_LT(e.ate.rmse_m, kAteBoundM);
  EXPECT_NEAR(e.ate.rmse_m, s.evaluation->ate.rmse_m, 1e-6);
  std::printf("ATE RMSE %.4f m, RPE RMSE %.4f m, %u tracked, median GPU %.1f ms/frame\n",
              e.ate.rmse_m, e.rpe.rmse_m, s.tracked, s.median_frame_gpu_ms);
}

TEST(KfusionRun, WritesOutputsThatParse) {
  const test::TempDir dir;
  const fs::path seq = write_sequence(dir, 0);
  const auto dataset = slam::open_dataset(seq);
  const fs::path out = dir / "out";
  const slam::KfusionRunSummary s =
      slam::run_kfusion(test::context(), *dataset, small_options(), out);

  // trajectory.txt: a pose per frame at the dataset's depth timestamps.
  const std::vector<double> stamps = depth_timestamps(seq);
  ASSERT_EQ(stamps.size(), kFrames);
  const auto trajectory = slam::read_tum_trajectory(out / "trajectory.txt");
  ASSERT_EQ(trajectory.size(), kFrames);
  for (std::size_t i = 0; i < kFrames; ++i) {
    EXPECT_NEAR(trajectory[i].timestamp, stamps[i], 1e-6) << "frame " << i;
  }

  // timings.csv: a header naming total_ms, a row per frame of finite numbers, total_ms the sum of
  // the kernel columns.
  const std::vector<std::string> rows = test::non_empty_lines(test::slurp(out / "timings.csv"));
  ASSERT_EQ(rows.size(), kFrames + 1);
  const std::vector<std::string> header = test::split(rows[0], ',');
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header.front(), "frame");
  EXPECT_EQ(header.back(), "total_ms");
  for (const char* kernel : {"integrate_ms", "raycast_ms", "bilateral_filter_ms", "track_ms"}) {
    EXPECT_NE(std::find(header.begin(), header.end(), kernel), header.end())
        << kernel << " missing from " << rows[0];
  }
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> fields = test::split(rows[i], ',');
    ASSERT_EQ(fields.size(), header.size()) << rows[i];
    EXPECT_EQ(std::stoul(fields[0]), i - 1);
    double sum = 0;
    std::size_t kernels = 0;
    for (std::size_t c = 0; c + 1 < header.size(); ++c) {
      if (header[c].size() > 3 && header[c].ends_with("_ms")) {
        const double ms = std::stod(fields[c]);
        EXPECT_TRUE(std::isfinite(ms) && ms >= 0) << header[c] << " = " << fields[c];
        sum += ms;
        ++kernels;
      }
    }
    const double total = std::stod(fields.back());
    EXPECT_GT(total, 0) << rows[i];
    EXPECT_NEAR(total, sum, 1e-4 * (kernels + 1)) << rows[i];
  }

  // volume.tsdf: the run's volume, observed voxels, the last pose.
  const kfusion::VolumeFile volume = kfusion::read_volume_file(out / "volume.tsdf");
  EXPECT_EQ(volume.volume.resolution, kResolution);
  EXPECT_FLOAT_EQ(volume.volume.size_m, kVolumeM);
  EXPECT_NEAR(volume.mu_m, kMuM, 1e-6);
  ASSERT_EQ(volume.voxels.size(), std::size_t{kResolution} * kResolution * kResolution);
  std::size_t observed = 0, over_weight = 0;
  for (std::uint32_t v : volume.voxels) {
    observed += (v >> 16) > 0;
    over_weight += (v >> 16) > 100;
  }
  EXPECT_GT(observed, volume.voxels.size() / 100);
  EXPECT_EQ(over_weight, 0u);
  EXPECT_LT((volume.world_from_camera.matrix() - trajectory.back().T_world_camera.matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-5);

  // report.html: the ATE table with the run's RMSE.
  const std::string html = test::slurp(out / "report.html");
  ASSERT_TRUE(s.evaluation.has_value());
  char rmse[32];
  std::snprintf(rmse, sizeof(rmse), "%.4f", s.evaluation->ate.rmse_m);
  EXPECT_NE(html.find("<td>ATE</td><td>" + std::string(rmse) + "</td>"), std::string::npos)
      << "no ATE row with " << rmse;
  EXPECT_NE(html.find("RMSE"), std::string::npos);
  EXPECT_TRUE(fs::is_directory(out / "renders"));
  EXPECT_FALSE(fs::is_empty(out / "renders"));
}

// Mapping at the ground-truth poses: the map reproduces the input depth, by the run's raycast and
// by the saved volume's signed distance at the input's back-projected points, checked here.
TEST(KfusionRun, KnownPosesReproduceTheInputDepth) {
  const test::TempDir dir;
  const fs::path seq = write_sequence(dir, 0);
  const auto dataset = slam::open_dataset(seq);
  slam::KfusionRunOptions options = small_options();
  options.poses = seq / "groundtruth.txt";
  const fs::path out = dir / "out";
  const slam::KfusionRunSummary s = slam::run_kfusion(test::context(), *dataset, options, out);

  ASSERT_TRUE(s.median_depth_error_m.has_value());
  EXPECT_LT(*s.median_depth_error_m, 0.01);
  EXPECT_FALSE(s.evaluation.has_value());  // the ground truth was the input

  // The trajectory is the given one, placed in the volume frame.
  const std::vector<Eigen::Isometry3d> truth = truth_in_volume(seq);
  const auto trajectory = slam::read_tum_trajectory(out / "trajectory.txt");
  ASSERT_EQ(trajectory.size(), kFrames);
  ASSERT_EQ(truth.size(), kFrames);
  for (std::size_t i = 0; i < kFrames; ++i) {
    EXPECT_LT((trajectory[i].T_world_camera.matrix() - truth[i].matrix()).cwiseAbs().maxCoeff(),
              1e-5)
        << "frame " << i;
  }

  // |TSDF| at the input's surface points, every 5th frame, every 2nd pixel of the compute image.
  const Tsdf tsdf{kfusion::read_volume_file(out / "volume.tsdf")};
  const auto k = dataset->intrinsics();
  ASSERT_TRUE(k.has_value());
  std::vector<double> errors;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < kFrames; i += 5) {
    const cv::Mat depth = dataset->frame(i).depth_m;
    for (int y = 0; y < depth.rows; y += 4) {
      for (int x = 0; x < depth.cols; x += 4) {
        const double z = depth.at<float>(y, x);
        if (!(z > 0.4 && z < 4.0)) {
          continue;
        }
        ++valid;
        const Eigen::Vector3d c((x - k->cx) * z / k->fx, (y - k->cy) * z / k->fy, z);
        if (const auto d = tsdf.distance_m(truth[i] * c)) {
          errors.push_back(std::abs(*d));
        }
      }
    }
  }
  ASSERT_GT(valid, 1000u);
  EXPECT_GT(errors.size(), valid * 9 / 10) << "input points outside the observed volume";
  EXPECT_LT(util::median(errors), 0.01);
  std::printf("raycast median |error| %.2f mm; saved TSDF at input points: median %.2f mm\n",
              *s.median_depth_error_m * 1000, util::median(errors) * 1000);

  // mesh.ply: the zero level set of the saved volume, so its vertices sit where the TSDF,
  // interpolated here, is zero; its normals are unit length.
  const kfusion::Mesh mesh = kfusion::read_ply(out / "mesh.ply");
  ASSERT_EQ(mesh.vertices.size(), s.mesh_vertices);
  ASSERT_EQ(mesh.triangles.size(), s.mesh_triangles);
  ASSERT_GT(mesh.triangles.size(), 1000u);
  std::vector<double> on_surface;
  for (std::size_t i = 0; i < mesh.vertices.size(); i += 7) {
    const kfusion::MeshVertex& v = mesh.vertices[i];
    EXPECT_NEAR(glm::length(v.normal), 1.0, 1e-4);
    if (const auto d =
            tsdf.distance_m(Eigen::Vector3d(v.position_m.x, v.position_m.y, v.position_m.z))) {
      on_surface.push_back(std::abs(*d));
    }
  }
  ASSERT_GT(on_surface.size(), mesh.vertices.size() / 14);
  // A tenth of a voxel: the edge interpolation is linear, the trilinear field nearly so.
  EXPECT_LT(util::median(on_surface), 0.1 * kVolumeM / kResolution);
}

// People walking through the view, their depth zeroed by the dataset's masks: tracking holds, and
// it is better than without the masks, where the people pull the ICP off the static scene.
TEST(KfusionRun, FilterDynamicMaskTracksWithPeople) {
  const test::TempDir dir;
  const fs::path seq = write_sequence(dir, 2);
  const auto dataset = slam::open_dataset(seq);
  // The people must be in view for the test to mean anything.
  std::size_t person_pixels = 0;
  for (std::size_t i = 0; i < kFrames; i += 5) {
    person_pixels += static_cast<std::size_t>(cv::countNonZero(dataset->frame(i).mask));
  }
  ASSERT_GT(person_pixels, std::size_t{kWidth} * kHeight / 100);

  slam::KfusionRunOptions options = small_options();
  options.filter_dynamic_with_dataset_masks = true;
  const slam::KfusionRunSummary masked =
      slam::run_kfusion(test::context(), *dataset, options, dir / "masked");
  EXPECT_EQ(masked.lost, 0u);
  EXPECT_GE(masked.tracked, kFrames - 4);
  ASSERT_TRUE(masked.evaluation.has_value());
  EXPECT_LT(masked.evaluation->ate.rmse_m, kAteBoundM);
  EXPECT_FALSE(masked.filtered_png.empty());
  EXPECT_TRUE(fs::exists(dir / "masked" / "renders" / "filtered_0.png"));

  options.filter_dynamic_with_dataset_masks = false;
  const slam::KfusionRunSummary unmasked =
      slam::run_kfusion(test::context(), *dataset, options, dir / "unmasked");
  ASSERT_TRUE(unmasked.evaluation.has_value());
  EXPECT_LT(masked.evaluation->ate.rmse_m, unmasked.evaluation->ate.rmse_m);
  EXPECT_TRUE(unmasked.filtered_png.empty());
  std::printf("with people: ATE RMSE %.4f m masked, %.4f m not\n", masked.evaluation->ate.rmse_m,
              unmasked.evaluation->ate.rmse_m);
}

// --mask-dir: depth under the masks is zeroed before tracking and integration, so masks that
// cover every pixel leave the volume unobserved; a missing mask names its file.
TEST(KfusionRun, MaskDirZeroesDepthUnderTheMasks) {
  const test::TempDir dir;
  synth::WorldConfig config = sequence_config(0);
  config.frames = 6;
  const fs::path seq = dir / "seq";
  slam::write_synthetic_sequence(test::context(), config, seq, true);
  const auto dataset = slam::open_dataset(seq);
  const fs::path masks = dir / "masks";
  fs::create_directories(masks);
  const cv::Mat all(static_cast<int>(kHeight), static_cast<int>(kWidth), CV_8UC1, cv::Scalar(255));
  for (double t : depth_timestamps(seq)) {
    char name[64];
    std::snprintf(name, sizeof(name), "%.6f.png", t);
    ASSERT_TRUE(cv::imwrite((masks / name).string(), all));
  }
  slam::KfusionRunOptions options = small_options();
  options.mask_dir = masks;
  slam::run_kfusion(test::context(), *dataset, options, dir / "out");
  const kfusion::VolumeFile volume = kfusion::read_volume_file(dir / "out" / "volume.tsdf");
  const std::size_t observed = static_cast<std::size_t>(std::count_if(
      volume.voxels.begin(), volume.voxels.end(), [](std::uint32_t v) { return (v >> 16) > 0; }));
  EXPECT_EQ(observed, 0u);

  // The same run with one mask gone fails, naming it, and leaves the earlier result.
  const fs::path gone = masks / fs::directory_iterator(masks)->path().filename();
  fs::remove(gone);
  try {
    slam::run_kfusion(test::context(), *dataset, options, dir / "out");
    ADD_FAILURE() << "no error for the missing mask " << gone;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(gone.filename().string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "volume.tsdf"));
}

}  // namespace
}  // namespace vkslam
