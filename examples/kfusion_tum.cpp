// KinectFusion over a TUM RGB-D folder (depth.txt, depth/*.png, optional intrinsics.txt as
// `vkslam synth` writes it), writing the reconstructed surface as a PLY mesh.
//   kfusion_tum <tum folder> <mesh.ply> [max frames] [volume resolution]
#include <vkslam/vkslam.hpp>

#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s <tum folder> <mesh.ply> [max frames] [volume resolution]\n",
                 argv[0]);
    return 2;
  }
  const std::string folder = argv[1];
  const std::size_t max_frames = argc > 3 ? std::stoul(argv[3]) : 0;
  try {
    // depth.txt: "timestamp filename" lines, '#' comments.
    std::vector<std::string> depth_files;
    std::ifstream list(folder + "/depth.txt");
    if (!list)
      throw vkslam::Error(folder + "/depth.txt: cannot be read");
    for (std::string line; std::getline(list, line);) {
      std::istringstream fields(line);
      std::string timestamp, file;
      if (line.empty() || line[0] == '#' || !(fields >> timestamp >> file))
        continue;
      depth_files.push_back(folder + "/" + file);
    }
    if (max_frames > 0 && depth_files.size() > max_frames)
      depth_files.resize(max_frames);
    if (depth_files.empty())
      throw vkslam::Error(folder + "/depth.txt: no frames");

    const cv::Mat first = cv::imread(depth_files[0], cv::IMREAD_UNCHANGED);
    if (first.empty())
      throw vkslam::Error(depth_files[0] + ": cannot be read");

    vkslam::KinectFusionConfig config;
    config.width = first.cols;
    config.height = first.rows;
    config.depth_units_per_metre = 5000;  // TUM's depth PNGs
    // TUM's default camera (freiburg): 525 px at 640x480, scaled; intrinsics.txt overrides.
    config.fx = config.fy = 525.0f * first.cols / 640.0f;
    config.cx = (first.cols - 1) / 2.0f;
    config.cy = (first.rows - 1) / 2.0f;
    std::ifstream intrinsics(folder + "/intrinsics.txt");
    for (std::string line; std::getline(intrinsics, line);) {
      if (!line.empty() && line[0] != '#') {
        std::istringstream(line) >> config.fx >> config.fy >> config.cx >> config.cy;
        break;
      }
    }
    if (config.width % 2 == 0 && config.height % 2 == 0)
      config.compute_size_ratio = 2;
    if (argc > 4)
      config.volume_resolution = std::stoul(argv[4]);

    vkslam::Context context;
    vkslam::KinectFusion kfusion(context, config);
    std::printf("KinectFusion on %s, %zu frames of %ux%u\n", context.device().name.c_str(),
                depth_files.size(), config.width, config.height);
    std::size_t tracked = 0;
    for (const std::string& file : depth_files) {
      const cv::Mat depth = cv::imread(file, cv::IMREAD_UNCHANGED);  // CV_16UC1
      if (depth.empty())
        throw vkslam::Error(file + ": cannot be read");
      const vkslam::KinectFusionFrame frame = kfusion.process(depth);
      tracked += frame.tracked;
    }
    const cv::Matx44d pose = kfusion.pose();
    std::printf("tracked %zu of %zu frames; last camera at (%.3f, %.3f, %.3f) m\n", tracked,
                depth_files.size(), pose(0, 3), pose(1, 3), pose(2, 3));

    const vkslam::KinectFusionMesh mesh = kfusion.mesh();
    kfusion.write_mesh_ply(argv[2]);
    std::printf("wrote %s: %zu vertices, %zu triangles\n", argv[2], mesh.vertices_m.size(),
                mesh.triangles.size());
  } catch (const vkslam::Error& e) {
    std::fprintf(stderr, "kfusion_tum: %s\n", e.what());
    return 2;
  }
  return 0;
}
