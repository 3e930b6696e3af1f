// The public API (include/vkslam) through libvkslam, as a library user links it: the ORB facade
// against cv::ORB on a photograph, KinectFusion's two depth encodings against each other and its
// mesh against the PLY it writes, the pose checks, and the errors' messages. Validation is on
// for every context; any message fails the test.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <tuple>
#include <vkslam/vkslam.hpp>

#include "api_support.hpp"

namespace {

using vkslam_api_test::error_of;
using vkslam_api_test::validated;

TEST(PublicApi, ShadersAreFoundBesideTheLibrary) {
  const std::filesystem::path dir = vkslam::shader_dir();
  EXPECT_TRUE(std::filesystem::exists(dir / "orb" / "rbrief.spv")) << dir;
  EXPECT_EQ(dir.filename(), "shaders");
  EXPECT_EQ(dir.parent_path().filename(), "vkslam");
}

// Keypoints of `ours` found in `theirs` at the same (octave, x, y) with the same angle and
// descriptor.
std::size_t identical_features(const std::vector<cv::KeyPoint>& ours, const cv::Mat& our_rows,
                               const std::vector<cv::KeyPoint>& theirs, const cv::Mat& their_rows) {
  std::map<std::tuple<int, float, float>, int> index;
  for (int i = 0; i < static_cast<int>(theirs.size()); ++i) {
    index[{theirs[i].octave, theirs[i].pt.x, theirs[i].pt.y}] = i;
  }
  std::size_t identical = 0;
  for (int i = 0; i < static_cast<int>(ours.size()); ++i) {
    const auto found = index.find({ours[i].octave, ours[i].pt.x, ours[i].pt.y});
    identical += found != index.end() && ours[i].angle == theirs[found->second].angle &&
                 cv::norm(our_rows.row(i), their_rows.row(found->second), cv::NORM_HAMMING) == 0;
  }
  return identical;
}

TEST(PublicApi, OrbExtractorEqualsCvOrbOnAPhotograph) {
  const cv::Mat photo = cv::imread("/usr/share/doc/opencv-doc/examples/data/baboon.jpg");
  ASSERT_FALSE(photo.empty()) << "OpenCV's sample photographs are missing: run scripts/bootstrap";
  cv::Mat bgr, grey;
  cv::resize(photo, bgr, cv::Size(256, 200), 0, 0, cv::INTER_AREA);
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);

  vkslam::Context context(validated());
  vkslam::OrbExtractorParams params;
  params.nfeatures = 400;
  vkslam::OrbExtractor orb(context, grey.cols, grey.rows, params);
  const vkslam::OrbFeatureSet features = orb.detect_and_compute(grey);

  std::vector<cv::KeyPoint> expected;
  cv::Mat expected_descriptors;
  cv::ORB::create(400)->detectAndCompute(grey, cv::noArray(), expected, expected_descriptors);
  // The same keypoints with the same angles and descriptors, perhaps in another order.
  ASSERT_EQ(features.keypoints.size(), expected.size());
  ASSERT_GT(expected.size(), 100u);
  EXPECT_EQ(
      identical_features(features.keypoints, features.descriptors, expected, expected_descriptors),
      expected.size());

  // A BGR image is converted as cv::cvtColor converts it.
  const vkslam::OrbFeatureSet from_bgr = orb.detect_and_compute(bgr);
  EXPECT_EQ(
      identical_features(from_bgr.keypoints, from_bgr.descriptors, expected, expected_descriptors),
      expected.size());

  const std::vector<vkslam::GraphInfo> graphs = orb.graphs();
  ASSERT_EQ(graphs.size(), 2u);
  EXPECT_EQ(graphs[0].runs, 2u);
  EXPECT_FALSE(graphs[0].nodes.empty());
  EXPECT_GT(graphs[0].barriers, 0u);
  // harris and orient dispatch the workgroups the device counts; everything else as recorded.
  for (const vkslam::NodeInfo& node : graphs[0].nodes) {
    const bool per_candidate = node.kernel == "orb/harris" || node.kernel == "orb/orient";
    EXPECT_EQ(node.indirect, per_candidate) << node.name;
  }
  EXPECT_EQ(context.validation_messages(), 0u);

  EXPECT_EQ(error_of([&] { orb.detect_and_compute(cv::Mat(10, 12, CV_8UC1)); }),
            "OrbExtractor: the image is 12x10, expected 256x200");
  EXPECT_EQ(error_of([&] { orb.detect_and_compute(cv::Mat(200, 256, CV_16UC1)); }),
            "OrbExtractor: the image must be 8-bit grey, BGR or BGRA (CV_8UC1, CV_8UC3 or "
            "CV_8UC4), got CV_16UC1");
  params.wta_k = 5;
  EXPECT_EQ(error_of([&] { vkslam::OrbExtractor(context, 64, 64, params); }),
            "ORB parameters: wta_k 5 must be 2, 3 or 4");
}

// A camera 1.2 m from a wall with a slanted box on it, random missing pixels.
cv::Mat wall_depth_m(int width, int height, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  cv::Mat depth(height, width, CV_32FC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      float z = 1.2f;
      if (x > width / 3 && x < 2 * width / 3 && y > height / 4 && y < 3 * height / 4) {
        z = 0.9f + 0.002f * x;
      }
      depth.at<float>(y, x) = u(rng) < 0.05f ? 0.0f : std::round(z * 1000) / 1000;
    }
  }
  return depth;
}

vkslam::KinectFusionConfig small_config() {
  vkslam::KinectFusionConfig config;
  config.width = 80;
  config.height = 60;
  config.fx = config.fy = 60;
  config.cx = 39.5f;
  config.cy = 29.5f;
  config.volume_resolution = 64;
  config.volume_size_m = 2.4f;
  config.integration_rate = 1;
  return config;
}

TEST(PublicApi, KinectFusionTakesMillimetresAsMetresAndMeshesWhatItWrites) {
  vkslam::Context context(validated());
  const cv::Mat depth_m = wall_depth_m(80, 60, 17);
  cv::Mat depth_mm;
  depth_m.convertTo(depth_mm, CV_16U, 1000);

  vkslam::KinectFusion metres(context, small_config());
  vkslam::KinectFusionConfig mm_config = small_config();
  mm_config.depth_units_per_metre = 1000;
  vkslam::KinectFusion millimetres(context, mm_config);
  vkslam::KinectFusionFrame a, b;
  for (int i = 0; i < 3; ++i) {
    a = metres.process(depth_m);
    b = millimetres.process(depth_mm);
  }
  EXPECT_EQ(metres.frames(), 3u);
  EXPECT_EQ(a.frame, 2u);
  EXPECT_TRUE(a.integrated);
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(a.world_from_camera.val[i], b.world_from_camera.val[i]) << i;
  }
  // A static camera stays where it started.
  EXPECT_LT(cv::norm(metres.pose() - metres.initial_pose(), cv::NORM_INF), 2e-3);

  const vkslam::KinectFusionMesh mesh = metres.mesh();
  ASSERT_GT(mesh.vertices_m.size(), 100u);
  ASSERT_EQ(mesh.normals.size(), mesh.vertices_m.size());
  for (const cv::Vec3f& v : mesh.vertices_m) {  // the wall at 1.2 m, the box from 0.9 m
    ASSERT_GT(v[2], 0.85f);
    ASSERT_LT(v[2], 1.3f);
  }
  const std::filesystem::path ply =
      std::filesystem::temp_directory_path() / ("vkslam-api-" + std::to_string(getpid()) + ".ply");
  metres.write_mesh_ply(ply.string());
  std::ifstream in(ply, std::ios::binary);
  std::string header(300, '\0');
  in.read(header.data(), header.size());
  std::filesystem::remove(ply);
  EXPECT_NE(header.find("element vertex " + std::to_string(mesh.vertices_m.size()) + "\n"),
            std::string::npos);
  EXPECT_NE(header.find("element face " + std::to_string(mesh.triangles.size()) + "\n"),
            std::string::npos);

  const cv::Mat raycast = metres.raycast_depth(metres.initial_pose());
  EXPECT_EQ(raycast.type(), CV_32FC1);
  EXPECT_EQ(raycast.size(), cv::Size(80, 60));
  EXPECT_NEAR(raycast.at<float>(5, 5), 1.2f, 2.4f / 64);
  EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(PublicApi, KinectFusionErrorsNameTheInput) {
  vkslam::Context context(validated());
  vkslam::KinectFusion kf(context, small_config());
  EXPECT_EQ(error_of([&] { kf.process(cv::Mat(60, 80, CV_64FC1, 1.0)); }),
            "KinectFusion: frame 0: depth must be CV_16UC1 raw units or CV_32FC1 metres, got "
            "type CV_64FC1");
  EXPECT_EQ(error_of([&] { kf.process(cv::Mat(61, 80, CV_32FC1, 1.0f)); }),
            "KinectFusion: frame 0 is 80x61, expected 80x60");
  cv::Matx44d sheared = kf.initial_pose();
  sheared(0, 1) = 0.1;
  EXPECT_EQ(error_of([&] { kf.process(wall_depth_m(80, 60, 1), sheared); }),
            "KinectFusion: frame 0: the pose: the upper-left 3x3 is not a rotation (orthonormal, "
            "determinant 1)");
  cv::Matx44d projective = kf.initial_pose();
  projective(3, 2) = 0.5;
  EXPECT_EQ(error_of([&] { kf.raycast_depth(projective); }),
            "KinectFusion: raycast pose: the last row must be 0 0 0 1");
  EXPECT_EQ(kf.frames(), 0u);

  vkslam::KinectFusionConfig bad = small_config();
  bad.compute_size_ratio = 3;
  EXPECT_NE(error_of([&] { vkslam::KinectFusion(context, bad); }).find("compute-size ratio 3"),
            std::string::npos);
  bad = small_config();
  bad.volume_resolution = 4;
  EXPECT_EQ(error_of([&] { vkslam::KinectFusion(context, bad); }),
            "KinectFusion: volume_resolution 4 is outside 8..1024 voxels");
  bad = small_config();
  bad.depth_units_per_metre = 0;
  EXPECT_EQ(error_of([&] { vkslam::KinectFusion(context, bad); }),
            "KinectFusion: depth_units_per_metre must be positive");
}

}  // namespace
